//! The result of one rolling run, as the writers read it: the contact stage's hand-over to
//! `output` (pipeline: … ► contact ► **result** ► output).
//!
//! [`RunResult`] holds the run's [`RunOutput`] and, borrowed from the prepared
//! [`Simulation`], exactly what the files report about the run: the scenario as run, the modal
//! base (its name, modes, nodes and lines for the logged surface), the road under the tyre, the
//! contact points, the static state, the spin and speed, and the preparation's checks. It is
//! built once after the run ([`Simulation::result`]); the summary, the CSV and exchange files,
//! `response.npz` and the MCAP log take it and nothing else of the simulation, so a writer can
//! neither step the run nor depend on how it was stepped.

use super::preload::StaticState;
use crate::scenario::params::{NormalMode, Scenario};
use super::simulate::{RunOutput, Simulation};
use super::stability::Stability;
use super::ContactPoints;
use crate::modal_base::ModalBase;
use crate::road::Road;

/// A moving hub's figures that the summary reports (`[hub]` prescribed or quarter car).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingHub {
    /// Sprung mass (quarter car: load_n / g − unsprung mass), kg; 0 for prescribed motion.
    pub sprung_mass_kg: f64,
    /// The tyre model's own mass (part of the unsprung mass), kg.
    pub tyre_mass_kg: f64,
}

/// What the writers read of a finished (or cut short) run.
#[derive(Debug, Clone, Copy)]
pub struct RunResult<'a> {
    /// The records, contact forces, frames and probes the run produced.
    pub output: &'a RunOutput,
    /// The scenario as run (its text, timing, output settings, road offset).
    pub scenario: &'a Scenario,
    /// The modal base: name, modes Φ, nodes and circumferential lines.
    pub base: &'a ModalBase,
    /// The road (the logged profile under the tyre).
    pub road: &'a Road,
    /// The contact points (their nodes, positions and spacing).
    pub points: &'a ContactPoints,
    /// The static state the run starts from (hub height, load, forces).
    pub statics: &'a StaticState,
    /// Travel speed v, m/s, and the (initial) spin Ω about +z of e1, rad/s.
    pub speed_m_per_s: f64,
    pub omega_rad_per_s: f64,
    /// Road coordinate of the hub at t = 0, m.
    pub s0_m: f64,
    /// The wheel turns freely (`[wheel] spin = "free"`), rather than at a prescribed spin.
    pub free_wheel: bool,
    /// Contact direction (`contact.normal`).
    pub normal_mode: NormalMode,
    /// The contact step's stability figures.
    pub stability: Stability,
    pub critical_speed_kmh: Option<f64>,
    pub highest_frequency_hz: f64,
    /// The preparation's warnings.
    pub warnings: &'a [String],
    /// Labels of the probes' columns (`NODE:DIR`), in the order of [`RunOutput::probes`].
    pub probe_labels: &'a [String],
    /// The moving hub, when `[hub]` is not fixed.
    pub moving_hub: Option<MovingHub>,
}

impl Simulation {
    /// The result of a run of this simulation that produced `output`, for the writers.
    pub fn result<'a>(&'a self, output: &'a RunOutput) -> RunResult<'a> {
        RunResult {
            output,
            scenario: &self.scenario,
            base: &self.base,
            road: &self.road,
            points: &self.points,
            statics: &self.statics,
            speed_m_per_s: self.speed_m_per_s,
            omega_rad_per_s: self.omega_rad_per_s,
            s0_m: self.s0_m,
            free_wheel: self.free_spin.is_some(),
            normal_mode: self.normal_mode,
            stability: self.stability,
            critical_speed_kmh: self.critical_speed_kmh,
            highest_frequency_hz: self.highest_frequency_hz,
            warnings: &self.warnings,
            probe_labels: &self.probe_labels,
            moving_hub: self.hub.as_ref().map(|h| MovingHub { sprung_mass_kg: h.sprung_mass_kg, tyre_mass_kg: h.participation.tyre_mass_kg }),
        }
    }
}
