//! The top-level error: one variant per pipeline stage, each carrying the stage's own enum.
//!
//! Exit codes (documented in the README): `0` success, `1` the simulation failed (a numerical
//! failure such as a solver that did not converge), `2` bad input (anything a user typed or a
//! file contains), `130` interrupted.

/// Every error `rolltyre` reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    ModalBase(#[from] crate::modal_base::ModalBaseError),
    #[error(transparent)]
    Rotation(#[from] crate::rotation::RotationError),
    #[error(transparent)]
    Road(#[from] crate::road::RoadError),
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error(transparent)]
    Scenario(#[from] crate::scenario::params::ScenarioError),
    #[error(transparent)]
    Contact(#[from] crate::contact::ContactError),
    #[error(transparent)]
    Frequency(#[from] crate::frequency::FrequencyError),
    /// A command-line argument that could not be understood.
    #[error("{0}")]
    Usage(String),
    /// Writing to standard output failed (a full disk behind `> file`); exit code 1.
    #[error("standard output: {0}")]
    Stdout(std::io::Error),
    /// Stopped by Ctrl-C (exit code 130).
    #[error(transparent)]
    Interrupted(#[from] crate::interrupt::Interrupted),
}

impl Error {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        if self.is_interrupted() {
            return 130;
        }
        if self.is_existing_output() {
            return 2; // the user's choice of output, not a failure of the run
        }
        match self {
            Error::Stdout(_) => 1,
            Error::Road(crate::road::RoadError::Write { .. }) => 1,
            Error::Rotation(e) if e.is_numerical() => 1,
            Error::ModalBase(e) if e.is_numerical() => 1,
            Error::Contact(e) if e.is_numerical() => 1,
            Error::Frequency(e) if e.is_numerical() => 1,
            Error::Output(crate::output::OutputError::Io { .. }) => 1,
            _ => 2,
        }
    }

    /// True when the cause is a Ctrl-C (an abandoned write carries it inside an `io::Error`).
    fn is_interrupted(&self) -> bool {
        // (`#[error(transparent)]` hands `source()` on to the inner error's source, so the
        // variant itself is matched here, and wrapped ones below)
        if matches!(self, Error::Interrupted(_)) {
            return true;
        }
        let mut e: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(cur) = e {
            if cur.downcast_ref::<crate::interrupt::Interrupted>().is_some() {
                return true;
            }
            if let Some(inner) = cur.downcast_ref::<std::io::Error>().and_then(|io| io.get_ref()) {
                if inner.downcast_ref::<crate::interrupt::Interrupted>().is_some() {
                    return true;
                }
            }
            e = cur.source();
        }
        false
    }

    /// True when the cause is an output that exists and may not be overwritten.
    fn is_existing_output(&self) -> bool {
        let mut e: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(cur) = e {
            if cur.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::AlreadyExists) {
                return true;
            }
            e = cur.source();
        }
        false
    }
}
