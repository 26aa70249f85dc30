//! Frequency domain: receptance, dispersion, Green's functions (issue 3).
