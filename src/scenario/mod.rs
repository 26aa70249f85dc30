//! The top stage of a run: a scenario (TOML) names a tyre and a road; this stage loads them
//! (the only file I/O of a run before its outputs) and hands the contact stage immutable
//! inputs ([`ContactInputs`]), which [`Simulation::new`] checks and builds on.
//!
//! ```text
//! scenario file ──► Scenario (parameters) ─┐
//!                   load_inputs ──► ContactInputs { modal base, road } ──► Simulation::new ──► run
//! ```
//!
//! The scenario's parameter types (`[contact]`, `[output]`, `[wheel]`, …) live in [`params`],
//! the documented default scenario in `default.toml` beside it ([`DEFAULT_SCENARIO`]); the
//! main ones are re-exported here. [`Simulation::prepare`] is the one-call form (load, then
//! build).

pub mod params;

pub use params::{
    apply_overrides, ContactParams, Footprint, McapOutput, OutputParams, RoadRef, RoadSpecToml, Scenario, SolverPath, DEFAULT_SCENARIO,
};
pub use crate::contact::ContactInputs;

use crate::contact::simulate::Simulation;
use crate::modal_base::load_model;
use crate::road::{compose_road, load_road};
use crate::Error;

/// Load the scenario's modal base and road: the file paths are resolved against the
/// scenario's directory; an inline road is composed.
pub fn load_inputs(sc: &Scenario) -> Result<ContactInputs, Error> {
    let tyre = if sc.tyre.ends_with(".toml") || sc.tyre.ends_with(".npz") {
        sc.resolve(&sc.tyre).to_string_lossy().into_owned()
    } else {
        sc.tyre.clone()
    };
    let base = load_model(&tyre)?;
    let road = match &sc.road {
        RoadRef::Path(p) => load_road(&sc.resolve(p))?,
        RoadRef::Inline(_) => compose_road(&sc.inline_road().expect("an inline road")?)?,
    };
    Ok(ContactInputs { base, road })
}

impl Simulation {
    /// Load the scenario's inputs ([`load_inputs`]) and prepare the run
    /// ([`Simulation::new`]): everything is checked and built before the first step.
    pub fn prepare(scenario: Scenario) -> Result<Simulation, Error> {
        let inputs = load_inputs(&scenario)?;
        Simulation::new(scenario, inputs)
    }
}
