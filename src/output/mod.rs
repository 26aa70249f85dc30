//! Outputs, the last stage of the pipeline (modal_base ► rotation ► frequency ► contact ►
//! **output**): the hub wrench as CSV and exchange files, its spectra (Welch PSD, ⅓-octave
//! bands, orders), plots and MCAP logs, written from a run's
//! [`RunResult`](crate::contact::result::RunResult) and from the frequency stage's results.
//! Every file is written atomically (temporary file, then rename), so an interrupted run never
//! leaves a truncated file that looks complete.

pub mod comfort;
pub mod exchange;
pub mod hub;
pub mod frequency_plots;
pub mod mcap;
pub mod nvh_plots;
pub mod plot;
pub mod response;
pub mod ride;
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

impl OutputError {
    /// The `map_err` of an I/O failure on `path`: `.map_err(OutputError::io(path))`.
    pub fn io(path: &std::path::Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
        move |source| OutputError::Io { path: path.to_path_buf(), source }
    }
}
