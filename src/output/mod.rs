//! Outputs: CSV tables, plots and MCAP logs. Every file is written atomically (temporary file, then
//! rename), so an interrupted run never leaves a truncated file that looks complete.

pub mod comfort;
pub mod exchange;
pub mod hub;
pub mod frequency_plots;
pub mod mcap;
pub mod nvh_plots;
pub mod plot;
pub mod spectrum;
mod table;

pub use table::{write_csv, CsvTable};

use std::path::PathBuf;

/// Errors of the output stage.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Plot { path: PathBuf, message: String },
}
