//! The orchestrator of one rolling run: [`Simulation::prepare`] validates the scenario against
//! the model and the road and builds everything (contact points, static preload, the
//! discretised modal model) before any time step; [`Simulation::run`] steps it.

use super::foh::{FohModal, OutputRows};
use super::history::{DirectHistory, History, PartitionedHistory};
use super::newton::Newton;
use super::preload::{solve_static, StaticState, Target};
use super::scenario::{Footprint, HubForce, RoadRef, Scenario, SolverPath};
use super::{ContactError, ContactPoints, PenaltyLaw};
use crate::modal_base::{load_model, Damping, DofKind, ModalBase};
use crate::road::{compose_road, load_road, FootprintMode, Road};
use crate::rotation::{DerivativeMethod, RotatingModel};
use crate::units::{e1_to_iso8855, kmh_to_m_per_s, rad_per_s_to_hz, spin_rad_per_s};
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
    footprint: FootprintMode,
    half_length_m: f64,
    /// Rim reactions (6 rows, empty when the base has none), momentum balance (x, y) and
    /// probes, each `Re(a · z)` on the modal state.
    rim_rows: OutputRows,
    mom_rows: OutputRows,
    /// The contact forces' direct part of the momentum balance, per axis and point.
    mom_force: [Vec<f64>; 3],
    /// The hub force comes from the momentum balance (`hub_force`), not the rim reactions.
    use_momentum: bool,
    probe_rows: OutputRows,
}

/// The truncated modes' quasi-static part at the contact points (DESIGN.md §3): compliance
/// `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ` added to the instantaneous compliance, and the static rim
/// reaction of that residual deformation added to the rim-reaction wrench.
#[derive(Debug, Clone)]
pub struct ResidualFlexibility {
    /// `G_res`, Nc × Nc, m/N.
    pub g: faer::Mat<f64>,
    /// Per point, the e1 wrench on the hub `[fx, fy, fz, mx, my, mz]` per newton of its contact
    /// force carried by the residual: `t_i − R V⁻¹ c_i` (`t_i` the rigid-body load of a unit
    /// +y force at the point, `R V⁻¹ c_i` what the kept modes' static rim reactions carry of it).
    /// Empty when the model has no rim reactions.
    pub rim_per_n: Vec<[f64; 6]>,
    /// Largest fraction of a point's static compliance the kept modes miss, `G_res,ii / (E K⁻¹ Eᵀ)_ii`.
    pub worst_missing_fraction: f64,
    /// Wall times: factorisation of K and the Nc columns of K⁻¹ Eᵀ, s.
    pub factor_s: f64,
    pub columns_s: f64,
}

fn field(sc: &Scenario, name: &str, message: String) -> Error {
    Error::Contact(ContactError::Field { path: sc.source.clone(), field: name.into(), message })
}

/// Parse NODE:DIR into a row over the DOFs.
fn probe_row(base: &ModalBase, spec: &str) -> Result<Vec<(usize, f64)>, String> {
    let (node, dir) = spec.split_once(':').ok_or_else(|| format!("probe '{spec}': expected NODE:DIR"))?;
    let node: usize = node.trim().parse().map_err(|_| format!("probe '{spec}': NODE must be a node index"))?;
    if node >= base.nodes.len() {
        return Err(format!("probe '{spec}': node {node} out of range (0..{})", base.nodes.len()));
    }
    let map = base.dof_map();
    let get = |k: DofKind| map[node][k.code() as usize];
    let p = base.nodes_undeformed[node];
    let th = p[1].atan2(p[0]);
    let (c, s) = (th.cos(), th.sin());
    let mut row = Vec::new();
    let mut add = |k: DofKind, w: f64| {
        if let Some(r) = get(k) {
            row.push((r, w));
        }
    };
    match dir.trim() {
        "x" => add(DofKind::Ux, 1.0),
        "y" => add(DofKind::Uy, 1.0),
        "z" | "lateral" => add(DofKind::Uz, 1.0),
        "radial" => {
            add(DofKind::Ux, c);
            add(DofKind::Uy, s);
            add(DofKind::Radial, 1.0);
        }
        "tangential" => {
            add(DofKind::Ux, -s);
            add(DofKind::Uy, c);
        }
        d => return Err(format!("probe '{spec}': unknown direction '{d}' (x, y, z, radial, tangential)")),
    }
    if row.is_empty() {
        return Err(format!("probe '{spec}': node {node} has no DOF in that direction"));
    }
    Ok(row)
}

impl Simulation {
    /// Validate and build everything before the first step.
    pub fn prepare(scenario: Scenario) -> Result<Simulation, Error> {
        let sc = scenario;
        let tyre = if sc.tyre.ends_with(".toml") || sc.tyre.ends_with(".npz") {
            sc.resolve(&sc.tyre).to_string_lossy().into_owned()
        } else {
            sc.tyre.clone()
        };
        let base = load_model(&tyre)?;
        let wmax = base.omega_rad_per_s.iter().cloned().fold(0.0, f64::max);
        if let Some(k) = base.omega_rad_per_s.iter().position(|&w| w < 1e-4 * wmax) {
            return Err(field(
                &sc,
                "tyre",
                format!("'{}' has a rigid-body mode (mode {k}, {:.3e} Hz): the tyre has no static support; use a model on a foundation (e.g. ring-fe-foundation)", base.name, rad_per_s_to_hz(base.omega_rad_per_s[k])),
            ));
        }
        if let Some(g) = &base.fe_ground {
            // Issue 16 item 1: rolling a loaded base from its FE contact state (FE force plus
            // the penalty increment about the FE ground) is not built yet; starting it from zero
            // contact force at the flattened geometry would load it twice.
            let asked = match (sc.load_n, sc.hub_height_m) {
                (Some(l), _) => format!("load_n = {l} N"),
                (None, Some(h)) => format!("hub_height_m = {h} m"),
                _ => String::new(),
            };
            return Err(field(
                &sc,
                "tyre",
                format!(
                    "'{}' is a loaded base: its static state already carries the FE ground force {:.1} N (ground at y = {:.4} m), and {asked} would load it a second time; starting from the FE contact state is not supported yet: import the base without the ground step (fe torus without --deflection-mm) and give load_n",
                    base.name, g.force_n[1], g.ground_y_m
                ),
            ));
        }
        let damping = sc.damping.clone().unwrap_or_else(|| base.damping.clone());
        let model = RotatingModel::new(&base, sc.formulation, &damping, DerivativeMethod::Auto)?.with_prestress(sc.centrifugal_prestress);
        let road = match &sc.road {
            RoadRef::Path(p) => load_road(&sc.resolve(p))?,
            RoadRef::Inline(_) => compose_road(&sc.inline_road().unwrap()?)?,
        };
        let mut points = match sc.contact.patch {
            Some([nc, nl]) => ContactPoints::patch(&base, nc, nl)?,
            None => ContactPoints::window(&base, sc.contact.window_deg.to_radians())?,
        };
        let law = PenaltyLaw { stiffness: sc.contact.stiffness_n_per_m, exponent: sc.contact.exponent };
        let v = kmh_to_m_per_s(sc.speed_kmh);
        let omega = spin_rad_per_s(v, base.rolling_radius_m);
        // The spinning state has grown by Ω² growth (centrifugal prestress): the contact points
        // sit that much lower (the rolling radius used for Ω stays the base's).
        let prestress = base.prestress.as_ref().filter(|_| sc.centrifugal_prestress);
        if let Some(p) = prestress {
            for (y, &(row, w)) in points.y_m.iter_mut().zip(&points.dofs) {
                *y += omega * omega * p.growth[row] * w;
            }
        }
        let dt = 1.0 / sc.sample_rate_hz;
        let n_steps = (sc.duration_s * sc.sample_rate_hz).round() as usize;
        let mut warnings = Vec::new();

        // Critical speed.
        let critical = model.critical_spin_rad_per_s().map(|w| crate::units::m_per_s_to_kmh(w * base.rolling_radius_m));
        if let Some(vc) = critical {
            if sc.speed_kmh >= vc && !sc.allow_supercritical {
                return Err(field(
                    &sc,
                    "speed_kmh",
                    format!("{} km/h is at or above the first critical (standing-wave) speed {vc:.1} km/h of this tyre; set allow_supercritical = true to run anyway", sc.speed_kmh),
                ));
            }
            if sc.speed_kmh >= 0.9 * vc {
                warnings.push(format!(
                    "{} km/h is {:.0} % of the first critical (standing-wave) speed {vc:.1} km/h",
                    sc.speed_kmh,
                    100.0 * sc.speed_kmh / vc
                ));
            }
        }
        // Time step against the highest kept mode.
        let ev = model.eigenvalues(omega)?;
        let fmax = ev.iter().map(|z| rad_per_s_to_hz(z.im.abs())).fold(0.0, f64::max);
        if sc.sample_rate_hz < 2.0 * fmax {
            return Err(field(
                &sc,
                "sample_rate_hz",
                format!("{} Hz is too coarse for the highest kept mode at this speed ({fmax:.1} Hz): use > {:.0} Hz or fewer modes", sc.sample_rate_hz, 2.0 * fmax),
            ));
        }
        if ev.iter().any(|z| z.re > 1e-9 * z.norm().max(1.0)) {
            warnings.push("the rolling model has growing (unstable) modes at this speed".into());
        }
        // Road coverage.
        let half_length = 0.5 * points.spacing_m;
        let (xmin, xmax) = (points.x_m[0], points.x_m[points.len() - 1]);
        let (r0, r1) = road.s_range_m();
        let s0 = sc.road_start_m.unwrap_or(r0 - xmin + half_length);
        let need_lo = s0 + xmin - half_length;
        let need_hi = s0 + v * sc.duration_s + xmax + half_length;
        if need_lo < r0 - 1e-9 || need_hi > r1 + 1e-9 {
            return Err(field(
                &sc,
                "road",
                format!("the road covers s = {r0:.3}..{r1:.3} m but the run needs {need_lo:.3}..{need_hi:.3} m (speed × duration plus the patch)"),
            ));
        }
        if let Some((z0, z1)) = road.z_range_m() {
            let zl = sc.road_offset_m + points.z_m.iter().cloned().fold(f64::INFINITY, f64::min) - sc.contact.footprint_half_width_m;
            let zh = sc.road_offset_m + points.z_m.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + sc.contact.footprint_half_width_m;
            if zl < z0 - 1e-9 || zh > z1 + 1e-9 {
                return Err(field(&sc, "road_offset_m", format!("the tyre spans z = {zl:.3}..{zh:.3} m but the road only {z0:.3}..{z1:.3} m")));
            }
        }
        let footprint = match sc.contact.footprint {
            Footprint::Point => FootprintMode::Point,
            Footprint::Average => FootprintMode::Average,
            Footprint::Envelope => FootprintMode::Envelope,
        };
        let mut newton = Newton::new(points.len(), sc.contact.newton_tol_n, sc.contact.newton_max_iter);
        let ground: Vec<f64> = (0..points.len())
            .map(|i| {
                road.footprint_height_m(s0 + points.x_m[i], sc.road_offset_m + points.z_m[i], half_length, sc.contact.footprint_half_width_m, footprint)
                    - points.y_m[i]
            })
            .collect();
        let k = model.matrices(omega).K;
        let target = match (sc.load_n, sc.hub_height_m) {
            (Some(l), _) => Target::Load(l),
            (None, Some(h)) => Target::HubHeight(h),
            _ => unreachable!("checked by Scenario::check"),
        };
        let residual = if sc.contact.residual_flexibility {
            Some(residual_for(&sc, &base, &points)?)
        } else {
            None
        };
        let g_res = residual.as_ref().map(|r| &r.g);
        let mut statics = solve_static(&k, &points.rows, g_res, &ground, &law, target, &mut newton)?;
        let foh = FohModal::new(&model, omega, &points.rows, dt)?;
        // Refine the forces at that hub height with the discretised model's own static
        // compliance (equal to C K⁻¹ Cᵀ up to round-off, which a stiff penalty amplifies), so
        // that the first step starts exactly at its fixed point.
        let nc = points.len();
        let mut hf = faer::Mat::<f64>::zeros(nc, nc);
        let mut col = vec![0.0; nc];
        for j in 0..nc {
            let mut e = vec![0.0; nc];
            e[j] = 1.0;
            foh.static_response(&e, &mut col);
            for i in 0..nc {
                hf[(i, j)] = col[i];
            }
        }
        let g: Vec<f64> = ground.iter().map(|y| y - statics.hub_height_m).collect();
        let hf_total = match g_res {
            Some(gr) => &hf + gr,
            None => hf.clone(),
        };
        let st = newton.solve(&law, &g, &hf_total, &mut statics.forces_n);
        if !st.converged {
            return Err(ContactError::Numerical(format!("static refinement did not converge ({st:?})")).into());
        }
        statics.total_n = statics.forces_n.iter().sum();
        let x0 = foh.to_state(&foh.fixed_point(&statics.forces_n));
        statics.eta = x0[..base.n_modes()].to_vec();
        let green = if sc.solver == SolverPath::Green {
            let patch = crate::frequency::Patch { nodes: points.nodes.clone(), normals: vec![[0.0, 1.0, 0.0]; nc] };
            let gf = crate::frequency::GreenFunctions::from_ifft(&model, &base, &patch, omega, dt, 1e-7)
                .map_err(|e| ContactError::Numerical(format!("Green's functions: {e}")))?;
            // Static remainder: u_static = H_s F_s = h₀ F_s + rest, with H_s the same static
            // compliance as the modal path's, so both paths start from one equilibrium (G_res F
            // is instantaneous and enters through the step's compliance h₀ + G_res).
            let rest: Vec<f64> = (0..nc)
                .map(|a| (0..nc).map(|b| (hf[(a, b)] - gf.h(0, a, b)) * statics.forces_n[b]).sum())
                .collect();
            Some((gf, rest))
        } else {
            None
        };

        // Output rows over the state x = [η; η̇].
        let m = base.n_modes();
        let (alpha, beta) = match damping {
            Damping::Rayleigh { alpha_per_s, beta_s } => (alpha_per_s, beta_s),
            _ => (0.0, 0.0),
        };
        if matches!(damping, Damping::Modal { .. }) {
            warnings.push("modal damping: the rim reactions leave out the damping forces".into());
        }
        // Γ = ΦᵀMT for the six rigid-body fields (momentum balance, and the mass-proportional
        // dashpots' share of the rim reactions).
        let gamma6 = base.rigid_body_participation();
        let three_d = base.dofs.iter().any(|d| d.kind == DofKind::Uz);
        let use_momentum = match sc.hub_force {
            HubForce::Momentum => true,
            HubForce::Rim => false,
            HubForce::Auto => three_d,
        };
        let pd = &model.ops.P_d;
        let rim_rows: Vec<Vec<c64>> = match &base.rim_reaction {
            Some(r) => (0..6)
                .map(|row| {
                    // Damping: C = αM + βK on the body-frame rate Φ(η̇ + Ω P_d η); its rim share
                    // is (β R + α Γ) (η̇ + Ω P_d η). Prestress: Ω² R_G1 η.
                    let rd: Vec<f64> = (0..m).map(|l| beta * r[(row, l)] + alpha * gamma6[(row, l)]).collect();
                    let q: Vec<f64> = (0..2 * m)
                        .map(|j| {
                            if j < m {
                                let geo = prestress.map_or(0.0, |p| omega * omega * p.rim_kg1[(row, j)]);
                                r[(row, j)] + geo + omega * (0..m).map(|l| rd[l] * pd[(l, j)]).sum::<f64>()
                            } else {
                                rd[j - m]
                            }
                        })
                        .collect();
                    foh.state_row(&q)
                })
                .collect(),
            None => {
                warnings.push(format!("model '{}' has no rim reactions: the hub wrench comes from the momentum balance", base.name));
                Vec::new()
            }
        };
        if use_momentum && !rim_rows.is_empty() {
            warnings.push("hub force from the momentum balance (hub_force); the moments are the rim reactions'".into());
        }
        let mats = model.matrices(omega);
        let mut mom_rows: [Vec<c64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut mom_force: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for ax in 0..3 {
            // Force of the tyre on the hub: Σ F − Γᵀη̈, η̈ = Φ_cᵀF − C η̇ − K η (all damping is
            // internal: material, or dashpots to the rim).
            let gamma: Vec<f64> = (0..m).map(|k| gamma6[(ax, k)]).collect();
            let q: Vec<f64> = (0..2 * m)
                .map(|j| {
                    if j < m {
                        (0..m).map(|i| gamma[i] * mats.K[(i, j)]).sum()
                    } else {
                        (0..m).map(|i| gamma[i] * mats.C[(i, j - m)]).sum::<f64>()
                    }
                })
                .collect();
            mom_rows[ax] = foh.state_row(&q);
            mom_force[ax] = (0..points.len())
                .map(|i| {
                    let gc: f64 = (0..m).map(|k| gamma[k] * points.rows[(i, k)]).sum();
                    (if ax == 1 { 1.0 } else { 0.0 }) - gc
                })
                .collect();
        }
        let mut probe_rows = Vec::new();
        for p in &sc.output.probes {
            let row = probe_row(&base, p).map_err(|m| field(&sc, "output.probes", m))?;
            let q: Vec<f64> =
                (0..2 * m).map(|j| if j < m { row.iter().map(|&(r, w)| w * base.phi[(r, j)]).sum() } else { 0.0 }).collect();
            probe_rows.push(foh.state_row(&q));
        }
        Ok(Simulation {
            probe_labels: sc.output.probes.clone(),
            scenario: sc,
            base,
            model,
            points,
            law,
            damping,
            speed_m_per_s: v,
            omega_rad_per_s: omega,
            dt_s: dt,
            n_steps,
            road,
            s0_m: s0,
            statics,
            green,
            residual,
            critical_speed_kmh: critical,
            highest_frequency_hz: fmax,
            warnings,
            footprint,
            half_length_m: half_length,
            rim_rows: foh.output_rows(&rim_rows),
            mom_rows: foh.output_rows(&mom_rows),
            mom_force,
            use_momentum,
            probe_rows: foh.output_rows(&probe_rows),
            foh,
        })
    }

    /// The initial modal state: the step's own fixed point under the static forces (the
    /// static equilibrium η = K⁻¹CᵀF, η̇ = 0, as the discretised model represents it).
    pub fn initial_state(&self) -> Vec<c64> {
        self.foh.fixed_point(&self.statics.forces_n)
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
        let m = self.base.n_modes();
        // The fused step carries the predicted state y_n (see `foh`).
        let mut y = self.foh.start(&self.initial_state(), &self.statics.forces_n);
        let mut r = vec![0.0; nc];
        let mut g = vec![0.0; nc];
        let mut f_prev = self.statics.forces_n.clone();
        let mut f = f_prev.clone();
        let mut newton = Newton::new(nc, sc.contact.newton_tol_n, sc.contact.newton_max_iter);
        let mut records = Vec::with_capacity(self.n_steps);
        let mut forces = Vec::with_capacity(self.n_steps * nc);
        let mut probes = Vec::with_capacity(self.n_steps * self.probe_rows.len());
        let mut probe_buf = vec![0.0; self.probe_rows.len()];
        let (mut rim, mut mom) = ([0.0; 6], [0.0; 3]);
        let stride = if sc.output.frame_rate_hz > 0.0 { (sc.sample_rate_hz / sc.output.frame_rate_hz).round().max(1.0) as usize } else { 0 };
        let mut frames = (stride > 0).then(|| Frames { t_s: Vec::new(), eta: Vec::new() });
        let (mut ntot, mut nmax, mut worst) = (0usize, 0usize, 0.0f64);
        let mut cut = None;
        let mut failure: Option<Error> = None;
        let report_every = (self.n_steps / 100).max(1);
        let hub = self.statics.hub_height_m;
        // Green path: the history of ΔF = F − F_s, convolved with the patch's Green's functions.
        let mut history = self.green.as_ref().map(|(g, _)| history_for(g));
        let mut df = vec![0.0; nc];
        let mut h0 = match &self.green {
            Some((g, _)) => g.h0(),
            None => self.foh.h0.clone(),
        };
        // Residual flexibility: the truncated modes respond instantly, u = (h₀ + G_res) F + r.
        if let Some(res) = &self.residual {
            h0 += &res.g;
        }
        let rim_res = self.residual.as_ref().map(|r| r.rim_per_n.as_slice()).filter(|r| !r.is_empty());
        for n in 1..=self.n_steps {
            let t = n as f64 * self.dt_s;
            if n % 256 == 0 && interrupt.is_some_and(|a| a.load(Ordering::Relaxed)) {
                cut = Some(t - self.dt_s);
                break;
            }
            if let (Some(h), Some((_, rest))) = (history.as_mut(), &self.green) {
                // r_n = Σ_{j=1}^{L−1} h_j (F_{n−j} − F_s) + (H_s − h₀) F_s.
                h.response(&mut r);
                for (ri, si) in r.iter_mut().zip(rest) {
                    *ri += si;
                }
            } else {
                self.foh.response(&y, &mut r);
            }
            // Guard after the state update: the contact points' dynamic response must stay
            // finite and smaller than the tyre itself.
            if let Some((i, v)) = r.iter().enumerate().find(|(i, v)| !(v.abs() < self.points.y_m[*i].abs())) {
                failure = Some(if v.is_finite() {
                    ContactError::Diverged { t_s: t, step: n, quantity: "contact-point displacement", point: i, value: *v, limit: self.points.y_m[i].abs() }
                } else {
                    ContactError::NonFinite { t_s: t, step: n, quantity: "contact-point displacement (modal state)" }
                }.into());
                cut = Some(t - self.dt_s);
                break;
            }
            let s_hub = self.s0_m + self.speed_m_per_s * t;
            for i in 0..nc {
                let yr = self.road.footprint_height_m(
                    s_hub + self.points.x_m[i],
                    sc.road_offset_m + self.points.z_m[i],
                    self.half_length_m,
                    sc.contact.footprint_half_width_m,
                    self.footprint,
                );
                g[i] = yr - hub - self.points.y_m[i] - r[i];
            }
            f.copy_from_slice(&f_prev);
            let st = newton.solve(&self.law, &g, &h0, &mut f);
            if !st.converged {
                failure = Some(if !st.residual_n.is_finite() {
                    ContactError::NonFinite { t_s: t, step: n, quantity: "contact force" }.into()
                } else {
                    ContactError::NoConvergence { t_s: t, step: n, iterations: st.iterations, residual_n: st.residual_n }.into()
                });
                cut = Some(t - self.dt_s);
                break;
            }
            ntot += st.iterations;
            nmax = nmax.max(st.iterations);
            worst = worst.max(st.residual_n);
            if let Some(h) = history.as_mut() {
                for i in 0..nc {
                    df[i] = f[i] - self.statics.forces_n[i];
                }
                h.push(&df);
            }
            // Outputs at t_n, on the state z_n = y_n + β₁V⁻¹B F_n.
            let mut w = [0.0; 6];
            let total: f64 = f.iter().sum();
            self.mom_rows.eval(&y, &f, &mut mom);
            for ax in 0..3 {
                mom[ax] += f.iter().zip(&self.mom_force[ax]).map(|(a, b)| a * b).sum::<f64>();
            }
            if self.rim_rows.is_empty() {
                w[..3].copy_from_slice(&mom);
            } else {
                self.rim_rows.eval(&y, &f, &mut rim);
                if let Some(per_n) = rim_res {
                    for (fi, t) in f.iter().zip(per_n) {
                        for c in 0..6 {
                            rim[c] += t[c] * fi;
                        }
                    }
                }
                w = rim;
                if self.use_momentum {
                    w[..3].copy_from_slice(&mom);
                }
            }
            let fi = e1_to_iso8855([w[0], w[1], w[2]]);
            let mi = e1_to_iso8855([w[3], w[4], w[5]]);
            let wrench = [fi[0], fi[1], fi[2], mi[0], mi[1], mi[2]];
            if wrench.iter().any(|x| !x.is_finite()) {
                failure = Some(ContactError::NonFinite { t_s: t, step: n, quantity: "hub wrench (modal state)" }.into());
                cut = Some(t - self.dt_s);
                break;
            }
            let (mut first, mut last, mut active) = (usize::MAX, 0, 0);
            for (i, fi) in f.iter().enumerate() {
                if *fi > 0.0 {
                    first = first.min(i);
                    last = i;
                    active += 1;
                }
            }
            let length = if active > 0 { self.points.x_m[last] - self.points.x_m[first] + self.points.spacing_m } else { 0.0 };
            let mom_iso = e1_to_iso8855([mom[0], mom[1], mom[2]]);
            records.push(HubRecord {
                t_s: t,
                wrench,
                contact_force_n: total,
                contact_length_m: length,
                points_in_contact: active,
                newton_iterations: st.iterations,
                fz_momentum_n: mom_iso[2],
                fx_momentum_n: mom_iso[0],
            });
            forces.extend_from_slice(&f);
            if !self.probe_rows.is_empty() {
                self.probe_rows.eval(&y, &f, &mut probe_buf);
                probes.extend_from_slice(&probe_buf);
            }
            if let Some(fr) = frames.as_mut() {
                if n % stride == 0 {
                    let x = self.foh.to_state(&self.foh.state_of(&y, &f));
                    fr.t_s.push(t);
                    fr.eta.extend_from_slice(&x[..m]);
                }
            }
            self.foh.advance(&mut y, &f);
            std::mem::swap(&mut f_prev, &mut f);
            if n % report_every == 0 {
                progress(t);
            }
        }
        let stopped_by = failure.as_ref().map(|e| e.to_string());
        let out = RunOutput {
            records,
            forces,
            frames,
            probes,
            cut_short_at_s: cut,
            stopped_by,
            newton_total: ntot,
            newton_max: nmax,
            newton_worst_residual_n: worst,
            wall_s: start.elapsed().as_secs_f64(),
        };
        (out, failure)
    }
}

/// Residual flexibility of the patch from the model's stiffness matrix (sparse Cholesky).
fn residual_for(sc: &Scenario, base: &ModalBase, points: &ContactPoints) -> Result<ResidualFlexibility, Error> {
    let name = "contact.residual_flexibility";
    if base.stiffness.is_none() {
        return Err(field(
            sc,
            name,
            format!("model '{}' has no stiffness matrix (a CalculiX import or an FE ring has one): residual flexibility needs K", base.name),
        ));
    }
    let rows: Vec<Vec<(usize, f64)>> = points.dofs.iter().map(|&d| vec![d]).collect();
    let r = crate::modal_base::residual::residual_flexibility(base, &rows, crate::modal_base::residual::Solver::Cholesky)
        .map_err(|e| field(sc, name, e.to_string()))?;
    let nc = points.len();
    let worst = (0..nc).map(|i| r.residual[(i, i)] / r.full[(i, i)]).fold(0.0, f64::max);
    // Static rim reaction of the residual: the whole static load of a unit force F e_y at
    // r_i is carried to the hub (force e_y, moment r_i × e_y = (−z_i, 0, x_i)); the kept
    // modes carry Σ_k R_k c_ik / ω_k² of it; the residual deformation carries the rest.
    let rim_per_n = match &base.rim_reaction {
        Some(rr) => (0..nc)
            .map(|i| {
                let t = [0.0, 1.0, 0.0, -points.z_m[i], 0.0, points.x_m[i]];
                let mut w = [0.0; 6];
                for (c, wc) in w.iter_mut().enumerate() {
                    let modal: f64 = (0..base.n_modes())
                        .map(|k| {
                            let w2 = base.omega_rad_per_s[k].powi(2);
                            if w2 > 0.0 {
                                rr[(c, k)] * points.rows[(i, k)] / w2
                            } else {
                                0.0
                            }
                        })
                        .sum();
                    *wc = t[c] - modal;
                }
                w
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(ResidualFlexibility { g: r.residual, rim_per_n, worst_missing_fraction: worst, factor_s: r.factor_s, columns_s: r.columns_s })
}

/// The force-history convolver for these Green's functions: partitioned overlap-save with a
/// block of about √(4L) (a power of two), or the direct sum when L is too short to gain.
pub fn history_for(g: &crate::frequency::GreenFunctions) -> Box<dyn History + Send> {
    let (nc, len) = (g.n_points, g.len);
    let b = ((4.0 * len as f64).sqrt().ceil() as usize).next_power_of_two().clamp(8, 256);
    if len <= 2 * b {
        Box::new(DirectHistory::new(nc, len, &g.data))
    } else {
        Box::new(PartitionedHistory::new(nc, len, &g.data, b))
    }
}
