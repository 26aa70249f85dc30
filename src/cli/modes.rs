//! `rolltyre modes MODEL`.
use clap::Args;

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Built-in model (ring-analytic, ring-fe, ring-fe-foundation), a .toml model file, or a
    /// saved .npz modal base.
    pub model: String,
}

pub fn run(_a: ModesArgs) -> Result<(), crate::Error> {
    Ok(())
}
