//! Roads: profiles and surfaces the tyre rolls over (issue 4).

/// Errors of the road stage.
#[derive(Debug, thiserror::Error)]
pub enum RoadError {
    #[error("{0}")]
    Invalid(String),
}
