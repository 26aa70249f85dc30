//! The orchestrator of one rolling run (rapier's pipeline): [`Simulation`] holds what
//! preparation built ([`Simulation::new`] in `prepare`, or [`Simulation::prepare`] from the
//! scenario stage, which also loads the inputs); [`Simulation::run_partial`] drives a
//! [`Stepper`] through the steps and collects the outputs.
//!
//! Stages: `prepare` (checks and building, before any step) → `stepper` (state, one `step`)
//! with its `guards` → outputs ([`RunOutput`]). `residual` adds the truncated modes' static
//! compliance where asked.

use super::foh::{FohModal, OutputRows};
use super::preload::StaticState;
pub use super::residual::ResidualFlexibility;
use super::friction::BrushSetup;
use crate::scenario::params::{NormalMode, Scenario};
use super::stability::Stability;
use super::stepper::Stepper;
use super::{ContactPoints, PenaltyLaw};
use crate::modal_base::{Damping, ModalBase};
use crate::road::{FootprintMode, Road};
use crate::rotation::RotatingModel;
use crate::Error;
use faer::c64;
use std::sync::atomic::{AtomicBool, Ordering};


/// One output sample (t > 0), ISO 8855 axes, force and moment of the tyre on the hub.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubRecord {
    pub t_s: f64,
    /// [fx, fy, fz] N and [mx, my, mz] N·m: forces from the rim reactions or the momentum
    /// balance (`hub_force`), moments from the rim reactions.
    pub wrench: [f64; 6],
    /// Total normal contact force, N (≥ 0).
    pub contact_force_n: f64,
    /// Extent along x of the points in contact (plus one spacing), m.
    pub contact_length_m: f64,
    pub points_in_contact: usize,
    pub newton_iterations: usize,
    /// Vertical force (ISO Z) from the momentum balance, N: the check on `wrench[2]`.
    pub fz_momentum_n: f64,
    /// Longitudinal force (ISO X) from the momentum balance, N.
    pub fx_momentum_n: f64,
    /// The hub's motion when it moves (`[hub]` prescribed or quarter car); `None` for a fixed hub.
    pub hub: Option<super::hub::HubSample>,
    /// Total tangential (friction) force on the tyre along the road's longitudinal tangent, N.
    pub shear_force_n: f64,
    /// Friction dissipation of the step (sliding tread elements), W.
    pub friction_power_w: f64,
    /// The wheel's spin, angle and slip, with friction or a free wheel; `None` otherwise.
    pub wheel: Option<WheelSample>,
}

/// The wheel's rotation at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelSample {
    /// Ω about +z of e1, rad/s (forward rolling is Ω < 0; the scenario's sign).
    pub speed_rad_per_s: f64,
    /// The rim's angle φ = ∫Ω dt from the start, rad (order analysis).
    pub angle_rad: f64,
    /// Longitudinal slip ratio κ = −Ω r / v − 1 (r the model's rolling radius, so κ = 0 at the
    /// default prescribed spin −v/r; κ > 0 drives, κ < 0 brakes; 0 at v = 0).
    pub slip_ratio: f64,
    /// The drive torque on the wheel, N·m (> 0 drives; 0 for a prescribed spin, which takes
    /// whatever torque it needs: the hub's My).
    pub torque_nm: f64,
    /// The road's moment on the tyre about the axle on the points' deformed positions, ISO 8855
    /// (about the hub's y, left), N·m. The hub's My (the linear rim reactions) differs from it by
    /// the second-order moment of the patch's deformation.
    pub contact_moment_nm: f64,
}

impl WheelSample {
    /// The values in the order of `hub.csv`'s wheel columns and the `/wheel/spin` channel
    /// ([`crate::output::hub::WHEEL_HEADER`]).
    pub fn fields(&self) -> [f64; 5] {
        [self.speed_rad_per_s, self.angle_rad, self.slip_ratio, self.torque_nm, self.contact_moment_nm]
    }

    /// The slip ratio at spin Ω, speed v and rolling radius r.
    pub fn slip(omega: f64, v: f64, r: f64) -> f64 {
        if v > 0.0 {
            -omega * r / v - 1.0
        } else {
            0.0
        }
    }
}

/// Full-tyre response frames: modal coordinates at the frame rate (u = Φ η).
#[derive(Debug, Clone)]
pub struct Frames {
    pub t_s: Vec<f64>,
    /// frames × m, row-major.
    pub eta: Vec<f64>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub records: Vec<HubRecord>,
    /// Contact forces per point at every step (steps × Nc), for the logs.
    pub forces: Vec<f64>,
    /// Tangential forces per point at every step (steps × nt·Nc), empty without friction.
    pub shear: Vec<f64>,
    pub frames: Option<Frames>,
    /// Probe displacements (steps × probes), m.
    pub probes: Vec<f64>,
    /// Simulated time of the last finished step when the run was cut short (interrupt, or the
    /// numerical failure in `stopped_by`), if it was.
    pub cut_short_at_s: Option<f64>,
    /// The error that stopped the run early, if one did (the records before it are valid).
    pub stopped_by: Option<String>,
    pub newton_total: usize,
    pub newton_max: usize,
    pub newton_worst_residual_n: f64,
    pub wall_s: f64,
    /// The coupled run's full state x = [q; q̇] at every step (steps × N), when
    /// [`Simulation::record_state`] is set (energy checks); empty otherwise.
    pub states: Vec<f64>,
    /// How often the step skipped the points that could not reach the road
    /// ([`super::reach`]); `None` where it computed every point.
    pub reach: Option<super::reach::ReachStats>,
}

/// A prepared run.
pub struct Simulation {
    pub scenario: Scenario,
    pub base: ModalBase,
    pub model: RotatingModel,
    pub points: ContactPoints,
    pub law: PenaltyLaw,
    pub damping: Damping,
    pub speed_m_per_s: f64,
    pub omega_rad_per_s: f64,
    pub dt_s: f64,
    pub n_steps: usize,
    pub road: Road,
    /// Road coordinate of the hub at t = 0, m.
    pub s0_m: f64,
    pub statics: StaticState,
    pub foh: FohModal,
    /// Green's-function path: the patch's discrete Green's functions (vertical, first-order
    /// hold, by oversampled inverse FFT) and the static remainder `(H_s − h₀) F_s`.
    pub green: Option<(crate::frequency::GreenFunctions, Vec<f64>)>,
    /// Residual flexibility of the patch (`[contact] residual_flexibility = true`).
    pub residual: Option<ResidualFlexibility>,
    pub critical_speed_kmh: Option<f64>,
    pub highest_frequency_hz: f64,
    pub warnings: Vec<String>,
    pub probe_labels: Vec<String>,
    /// The coupled tyre-and-hub system when the hub moves (`[hub]` not fixed).
    pub hub: Option<super::hub::HubRun>,
    /// Record the coupled run's full state at every step into [`RunOutput::states`].
    pub record_state: bool,
    /// Compute the response and the road at every patch point at every step, instead of
    /// skipping the points that cannot reach the road ([`super::reach`]): the oracle of that
    /// skipping (same forces), for tests and benches.
    pub every_point: bool,
    pub(super) footprint: FootprintMode,
    pub(super) half_length_m: f64,
    /// Rim reactions (6 rows, empty when the base has none), momentum balance (x, y) and
    /// probes, each `Re(a · z)` on the modal state.
    pub(super) rim_rows: OutputRows,
    pub(super) mom_rows: OutputRows,
    /// The contact forces' direct part of the momentum balance, per axis and point.
    pub(super) mom_force: [Vec<f64>; 3],
    /// The hub force comes from the momentum balance (`hub_force`), not the rim reactions.
    pub(super) use_momentum: bool,
    pub(super) probe_rows: OutputRows,
    /// With friction: the points' Cartesian ∂u/∂θ (dirs·Nc rows, the Cartesian blocks'
    /// order), for the brush's material rate; empty without.
    pub(super) deriv_rows: OutputRows,
    /// Force directions per point in the step: 1 (+y), 2 (blocks [y; x]) or 3 ([y; x; z]).
    pub dirs: usize,
    pub normal_mode: NormalMode,
    /// Penalty law per point (per unit area × tributary area), when given.
    pub laws: Option<Vec<PenaltyLaw>>,
    /// The brush (friction), when μ > 0.
    pub brush: Option<BrushSetup>,
    /// The static forces in the step's blocks (D·Nc; the vertical block holds them).
    pub forces_static_cart: Vec<f64>,
    /// The step's stability figures (checked before the run).
    pub stability: Stability,
    /// A free wheel's state at the start (`[wheel] spin = "free"`).
    pub free_spin: Option<crate::wheel::FreeSpin>,
    /// A loaded base's FE state (contact/loaded.rs): the modal offset η_ref that the state
    /// carries beyond the base's geometry, its hub height and its forces.
    pub fe_reference: Option<super::loaded::FeReference>,
    /// What each probe's row gives at η_ref (subtracted: probes report the displacement from
    /// the base's geometry), m; empty without a loaded base.
    pub probe_offset: Vec<f64>,
}

impl Simulation {
    /// The initial modal state: the step's own fixed point under the static forces (the
    /// static equilibrium η = K⁻¹CᵀF, η̇ = 0, as the discretised model represents it).
    pub fn initial_state(&self) -> Vec<c64> {
        self.foh.fixed_point(&self.forces_static_cart)
    }

    /// Tangential components per point in the general solve: 2 (longitudinal and lateral) with
    /// lateral DOFs, else 1.
    pub fn tangent_dirs(&self) -> usize {
        if self.dirs == 3 {
            2
        } else {
            1
        }
    }

    /// The road height under contact point i, m: averaged or enveloped over the point's
    /// footprint (`contact.footprint`), with the hub at road coordinate `s_hub`.
    pub(super) fn road_under_point(&self, i: usize, s_hub: f64) -> f64 {
        let sc = &self.scenario;
        self.road.footprint_height_m(s_hub + self.points.x_m[i], sc.road_offset_m + self.points.z_m[i], self.half_length_m, sc.contact.footprint_half_width_m, self.footprint)
    }

    /// Step the run. `interrupt` is polled every 256 steps; `progress(t)` is called about a
    /// hundred times.
    pub fn run(&self, interrupt: Option<&AtomicBool>, progress: impl FnMut(f64)) -> Result<RunOutput, Error> {
        match self.run_partial(interrupt, progress) {
            (_, Some(e)) => Err(e),
            (out, None) => Ok(out),
        }
    }

    /// Step the run, keeping what was finished when a step fails: the output up to the last
    /// good step (with `cut_short_at_s` and `stopped_by` set) and the error that stopped it.
    pub fn run_partial(&self, interrupt: Option<&AtomicBool>, mut progress: impl FnMut(f64)) -> (RunOutput, Option<Error>) {
        let start = std::time::Instant::now();
        let sc = &self.scenario;
        let nc = self.points.len();
        let mut stepper = Stepper::new(self);
        let mut records = Vec::with_capacity(self.n_steps);
        let mut forces = Vec::with_capacity(self.n_steps * nc);
        // Every output buffer sized for the whole run, so that the loop does not reallocate.
        let nt_shear = if self.brush.is_some() { self.tangent_dirs() } else { 0 };
        let mut shear = Vec::with_capacity(self.n_steps * nt_shear * nc);
        let mut probes = Vec::with_capacity(self.n_steps * self.probe_rows.len());
        let n_state = match (&self.hub, self.record_state) {
            (Some(h), true) => h.foh.n_x,
            _ => 0,
        };
        let mut states = Vec::with_capacity(self.n_steps * n_state);
        let stride = if sc.output.frame_rate_hz > 0.0 { (sc.sample_rate_hz / sc.output.frame_rate_hz).round().max(1.0) as usize } else { 0 };
        let n_frames = if stride > 0 { self.n_steps / stride + 1 } else { 0 };
        let mut frames = (stride > 0).then(|| Frames { t_s: Vec::with_capacity(n_frames), eta: Vec::with_capacity(n_frames * self.base.n_modes()) });
        let mut cut = None;
        let mut failure: Option<Error> = None;
        let report_every = (self.n_steps / 100).max(1);
        for n in 1..=self.n_steps {
            let t = n as f64 * self.dt_s;
            if n % 256 == 0 && interrupt.is_some_and(|a| a.load(Ordering::Relaxed)) {
                cut = Some(t - self.dt_s);
                break;
            }
            let frame = stride > 0 && n % stride == 0;
            match stepper.step(n, frame) {
                Ok(record) => records.push(record),
                Err(e) => {
                    failure = Some(e.into());
                    cut = Some(t - self.dt_s);
                    break;
                }
            }
            forces.extend_from_slice(stepper.forces());
            shear.extend_from_slice(stepper.shear());
            probes.extend_from_slice(stepper.probes());
            states.extend_from_slice(stepper.state());
            if let (Some(fr), true) = (frames.as_mut(), frame) {
                fr.t_s.push(t);
                match &self.fe_reference {
                    Some(r) => fr.eta.extend(stepper.eta().iter().zip(&r.eta_m).map(|(e, e0)| e - e0)),
                    None => fr.eta.extend_from_slice(stepper.eta()),
                }
            }
            if n % report_every == 0 {
                progress(t);
            }
        }
        let stopped_by = failure.as_ref().map(|e| e.to_string());
        let out = RunOutput {
            records,
            forces,
            shear,
            frames,
            probes,
            cut_short_at_s: cut,
            stopped_by,
            newton_total: stepper.newton_total,
            newton_max: stepper.newton_max,
            newton_worst_residual_n: stepper.newton_worst_residual_n,
            wall_s: start.elapsed().as_secs_f64(),
            states,
            reach: stepper.reach_stats(),
        };
        (out, failure)
    }
}
