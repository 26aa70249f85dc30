//! `rolltyre campbell MODEL`.
use clap::Args;

#[derive(Debug, Args)]
pub struct CampbellArgs {
    /// Built-in model (ring-analytic, ring-fe, ring-fe-foundation), a .toml model file, or a
    /// saved .npz modal base.
    pub model: String,
}

pub fn run(_a: CampbellArgs) -> Result<(), crate::Error> {
    Ok(())
}
