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
use crate::contact::SharedModel;
use crate::modal_base::{load_model, ModalBase};
use crate::road::{compose_road, load_road, Road};
use crate::Error;

/// The scenario's tyre as `load_model` takes it: a file resolved against the scenario's
/// directory, else a built-in name.
fn tyre_spec(sc: &Scenario) -> String {
    if sc.tyre.ends_with(".toml") || sc.tyre.ends_with(".npz") {
        sc.resolve(&sc.tyre).to_string_lossy().into_owned()
    } else {
        sc.tyre.clone()
    }
}

/// What identifies the scenario's road: its resolved path, or an inline road's TOML.
fn road_key(sc: &Scenario) -> String {
    match &sc.road {
        RoadRef::Path(p) => format!("path:{}", sc.resolve(p).display()),
        RoadRef::Inline(t) => format!("inline:{}", toml::Value::Table(t.0.clone())),
    }
}

fn load_scenario_road(sc: &Scenario) -> Result<Road, Error> {
    Ok(match &sc.road {
        RoadRef::Path(p) => load_road(&sc.resolve(p))?,
        RoadRef::Inline(_) => compose_road(&sc.inline_road().expect("an inline road")?)?,
    })
}

/// Load the scenario's modal base and road: the file paths are resolved against the
/// scenario's directory; an inline road is composed.
pub fn load_inputs(sc: &Scenario) -> Result<ContactInputs, Error> {
    let base = load_model(&tyre_spec(sc))?;
    let road = load_scenario_road(sc)?;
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

/// Prepare many runs (a sweep's speeds × roads), in parallel on the current rayon pool, with
/// what they share done once: each distinct tyre is loaded (an FE ring's eigen-solve) and
/// its rotating model built ([`crate::contact::SharedModel`]) once, each distinct road read
/// once, and every run is then prepared from copies. The result for each scenario is the
/// simulation [`Simulation::prepare`] gives it (`tests/contact.rs` compares a sweep's run with
/// its single simulation byte for byte); where a shared load fails, the runs that need it
/// are prepared on their own, which reports the error as a single run would.
pub fn prepare_all(scenarios: &[Scenario]) -> Vec<Result<Simulation, Error>> {
    use rayon::prelude::*;
    use std::collections::HashMap;
    // Each distinct tyre with the first scenario that names it builds the shared base and
    // model (a run whose formulation, damping or prestress differ builds its own model:
    // `SharedModel::fits`); each distinct road is read once.
    let tyres = first_of_each(scenarios.iter().map(tyre_spec));
    let roads = first_of_each(scenarios.iter().map(road_key));
    // The tyres and the roads are built side by side: a sweep of one tyre would otherwise
    // build it on one core while the other waits.
    let (shared_tyres, shared_roads): (HashMap<String, Option<(ModalBase, SharedModel)>>, HashMap<String, Option<Road>>) = rayon::join(
        || {
            tyres
                .par_iter()
                .map(|(key, k)| {
                    let sc = &scenarios[*k];
                    let built = load_model(key).ok().and_then(|base| SharedModel::build(sc, &base).ok().map(|m| (base, m)));
                    (key.clone(), built)
                })
                .collect()
        },
        || roads.par_iter().map(|(key, k)| (key.clone(), load_scenario_road(&scenarios[*k]).ok())).collect(),
    );
    scenarios
        .par_iter()
        .map(|sc| match (&shared_tyres[&tyre_spec(sc)], &shared_roads[&road_key(sc)]) {
            (Some((base, model)), Some(road)) => Simulation::new_with(sc.clone(), ContactInputs { base: base.clone(), road: road.clone() }, Some(model)),
            _ => Simulation::prepare(sc.clone()),
        })
        .collect()
}

/// The distinct keys in order, each with the index of its first occurrence.
fn first_of_each(keys: impl Iterator<Item = String>) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for (k, key) in keys.enumerate() {
        if !out.iter().any(|(seen, _)| *seen == key) {
            out.push((key, k));
        }
    }
    out
}
