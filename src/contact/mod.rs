//! Time-domain contact (issue 5).
