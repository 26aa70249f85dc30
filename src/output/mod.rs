//! Outputs: CSV tables and plots.

use std::path::PathBuf;

/// Errors of the output stage.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Plot { path: PathBuf, message: String },
}
