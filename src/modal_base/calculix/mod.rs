//! CalculiX (ccx 2.20) as a source of 3D modal bases: deck generation for revolved tyre
//! sections, a runner for `ccx`, and the importer of its results (DESIGN.md §3).
//!
//! ```text
//! mesh             ──► SectionGrid                   (the cross-section, from params::TorusParams
//!                                                     or params::SectionParams)
//! ground           ──► GroundBlock                   (the flat ground of a loaded deck,
//!                                                     from params::GroundParams)
//! deck::build_deck ──► JOB.inp, JOB_mat.inp, JOB.revolve.json
//! run::run_ccx     ──► JOB.frd, JOB.dat, JOB.eig     (modes, reactions, static states)
//!                      JOB_mat.mas/.sti/.dof         (mass and stiffness, free DOFs)
//! import::import   ──► ModalBase (then format::save to .npz)
//! ```
//!
//! Every reader returns [`CalculixError::Parse`] with the file and line on bad input; none
//! panics.

pub mod deck;
pub mod frd;
pub mod ground;
pub mod import;
pub mod matrices;
pub mod mesh;
pub mod params;
pub mod run;

use std::path::PathBuf;

/// Errors of the CalculiX stage.
#[derive(Debug, thiserror::Error)]
pub enum CalculixError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}:{line}: {message}")]
    Parse { path: PathBuf, line: usize, message: String },
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    #[error("deck: {0}")]
    Deck(String),
    #[error("{path}: field '{field}': {message}")]
    Params { path: PathBuf, field: String, message: String },
    #[error("ccx not found: install it (apt-get install calculix-ccx) or set ROLLTYRE_CCX to the binary")]
    NotFound,
    #[error("ccx failed on {job}: {message}")]
    Failed { job: String, message: String },
    #[error("import of {job}: {message}")]
    Import { job: String, message: String },
}

impl CalculixError {
    /// True for failures of the computation (exit code 1), false for bad input (2).
    pub fn is_numerical(&self) -> bool {
        matches!(self, CalculixError::Failed { .. } | CalculixError::NotFound)
    }
}
