//! Preparation of a run: the scenario checked against the model and the road, and everything
//! built before the first step — the contact points, the static preload, the discretised modal
//! model (and the Green's functions on that path), the residual flexibility, the output rows
//! of the rim reactions, the momentum balance and the probes.

use super::foh::FohModal;
use super::friction::{BrushSetup, SpinKinematics};
use crate::scenario::params::{FrictionScheme, NormalMode};
use super::stability::{self, Stability};
use super::newton::Newton;
use super::preload::{solve_static, Target};
use super::residual::residual_for;
use crate::scenario::params::{Footprint, HubForce, Scenario, SolverPath};
use super::simulate::Simulation;
use super::{ContactError, ContactInputs, ContactPoints, PenaltyLaw};
use crate::modal_base::{Damping, DofKind, ModalBase};
use crate::road::FootprintMode;
use crate::rotation::{DerivativeMethod, Formulation, RotatingModel};
use crate::units::{kmh_to_m_per_s, rad_per_s_to_hz, spin_rad_per_s};
use crate::Error;
use faer::c64;

fn field(sc: &Scenario, name: &str, message: String) -> Error {
    Error::Contact(ContactError::field(&sc.source, name, message))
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
    let th = base.node_theta(node);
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


/// A base's rotating model built once for runs that differ only in speed and road (a
/// sweep's): it depends on the base, the formulation, the damping and the centrifugal
/// prestress, not on Ω. [`Simulation::new_with`] takes it where those match the run's, and
/// builds its own otherwise.
#[derive(Debug, Clone)]
pub struct SharedModel {
    formulation: Formulation,
    damping: Damping,
    prestress: bool,
    /// The base it was built from: name and natural frequencies.
    base_name: String,
    base_omega: Vec<f64>,
    model: RotatingModel,
}

/// The damping a scenario's run uses: its own, else the base's.
fn run_damping(sc: &Scenario, base: &ModalBase) -> Damping {
    sc.damping.clone().unwrap_or_else(|| base.damping.clone())
}

fn build_model(sc: &Scenario, base: &ModalBase, damping: &Damping) -> Result<RotatingModel, Error> {
    Ok(RotatingModel::new(base, sc.formulation, damping, DerivativeMethod::Auto)?.with_prestress(sc.centrifugal_prestress))
}

impl SharedModel {
    /// The rotating model of `base` as `sc` would build it.
    pub fn build(sc: &Scenario, base: &ModalBase) -> Result<SharedModel, Error> {
        let damping = run_damping(sc, base);
        let model = build_model(sc, base, &damping)?;
        Ok(SharedModel {
            formulation: sc.formulation,
            damping,
            prestress: sc.centrifugal_prestress,
            base_name: base.name.clone(),
            base_omega: base.omega_rad_per_s.clone(),
            model,
        })
    }

    /// Whether it is the model `sc` would build on `base`.
    pub fn fits(&self, sc: &Scenario, base: &ModalBase) -> bool {
        self.formulation == sc.formulation
            && self.prestress == sc.centrifugal_prestress
            && self.damping == run_damping(sc, base)
            && self.base_name == base.name
            && self.base_omega == base.omega_rad_per_s
    }
}

impl Simulation {
    /// Check the scenario against the model and the road, and build everything (contact
    /// points, static preload, the discretised modal model, output rows) before the first
    /// step. No file I/O: the inputs come loaded (`crate::scenario::load_inputs`).
    pub fn new(scenario: Scenario, inputs: ContactInputs) -> Result<Simulation, Error> {
        Simulation::new_with(scenario, inputs, None)
    }

    /// [`Simulation::new`] with the rotating model built beforehand ([`SharedModel`]), used
    /// where it fits the scenario and the base.
    pub fn new_with(scenario: Scenario, inputs: ContactInputs, shared: Option<&SharedModel>) -> Result<Simulation, Error> {
        let sc = scenario;
        let ContactInputs { base, road } = inputs;
        let wmax = base.omega_rad_per_s.iter().cloned().fold(0.0, f64::max);
        if let Some(k) = base.omega_rad_per_s.iter().position(|&w| w < 1e-4 * wmax) {
            return Err(field(
                &sc,
                "tyre",
                format!("'{}' has a rigid-body mode (mode {k}, {:.3e} Hz): the tyre has no static support; use a model on a foundation (e.g. ring-fe-foundation)", base.name, rad_per_s_to_hz(base.omega_rad_per_s[k])),
            ));
        }
        if let Some(g) = &base.fe_ground {
            // A loaded base starts from its FE contact state (contact/loaded.rs).
            super::loaded::check(&sc, &base, g)?;
        }
        let damping = run_damping(&sc, &base);
        let model = match shared.filter(|m| m.fits(&sc, &base)) {
            Some(m) => m.model.clone(),
            None => build_model(&sc, &base, &damping)?,
        };
        let mut points = match sc.contact.patch {
            Some([nc, nl]) => ContactPoints::patch(&base, nc, nl)?,
            None => ContactPoints::window(&base, sc.contact.window_deg.to_radians())?,
        };
        let law = PenaltyLaw { stiffness: sc.contact.stiffness_n_per_m, exponent: sc.contact.exponent };
        let v = kmh_to_m_per_s(sc.speed_kmh);
        let omega = sc.wheel.spin_rad_per_s(spin_rad_per_s(v, base.rolling_radius_m));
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
        warnings.extend(base.spin_mismatch(&[omega]));

        // Force directions per point: +y only (vertical, frictionless), else Cartesian
        // [y; x] (a model without lateral DOFs) or [y; x; z].
        let fr = &sc.contact.friction;
        let friction = fr.mu > 0.0;
        let dirs = if sc.contact.normal == NormalMode::Vertical && !friction {
            1
        } else if points.has_lateral_dofs(&base) {
            3
        } else {
            2
        };
        if dirs > 1 && sc.contact.residual_flexibility {
            return Err(field(
                &sc,
                "contact.residual_flexibility",
                "the residual flexibility has vertical rows only: not with contact.normal = \"road\" or friction (contact.friction.mu > 0)".into(),
            ));
        }
        // Per unit area: each point's tributary area.
        let per_area = sc.contact.stiffness_n_per_m3.is_some() || fr.tread_stiffness_n_per_m3.is_some();
        let areas = if per_area {
            let width = 2.0 * sc.contact.footprint_half_width_m;
            if points.lateral_rows == 1 && !(width > 0.0) {
                let name = if sc.contact.stiffness_n_per_m3.is_some() { "contact.stiffness_n_per_m3" } else { "contact.friction.tread_stiffness_n_per_m3" };
                return Err(field(&sc, name, "a single tread line (a ring) has no width: set contact.footprint_half_width_m > 0 (half the tread width)".into()));
            }
            Some(points.tributary_areas(&base, width))
        } else {
            None
        };
        let laws: Option<Vec<PenaltyLaw>> = sc.contact.stiffness_n_per_m3.map(|k| {
            areas.as_ref().unwrap().iter().map(|a| PenaltyLaw { stiffness: k * a, exponent: sc.contact.exponent }).collect()
        });
        let cart = points.cartesian_rows(&base);
        let c_all = if dirs == 1 {
            points.rows.clone()
        } else {
            let nc = points.len();
            faer::Mat::from_fn(dirs * nc, base.n_modes(), |r, k| {
                let (b, i) = (r / nc, r % nc);
                // Blocks [y; x; z] (see `normal::BLOCK`).
                let comp = [1usize, 0, 2][b];
                cart[comp][(i, k)]
            })
        };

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
        // A loaded base: the points' reference geometry of the usual model (contact/loaded.rs),
        // before the road's start and coverage take the points' x.
        let fe_reference = match &base.fe_ground {
            Some(g) => Some(super::loaded::shift_points(&sc, &base, g, &mut points, &k, &law, laws.as_deref(), g_res, &cart)?),
            None => None,
        };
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
        let mut statics = solve_static(&k, &points.rows, g_res, &ground, &law, laws.as_deref(), target, &mut newton)?;
        let foh = FohModal::new(&model, omega, &c_all, dt)?;
        // Refine the forces at that hub height with the discretised model's own static
        // compliance (equal to C K⁻¹ Cᵀ up to round-off, which a stiff penalty amplifies), so
        // that the first step starts exactly at its fixed point.
        let nc = points.len();
        let mut hf = faer::Mat::<f64>::zeros(nc, nc);
        // All D·Nc rows of the static response to the vertical forces (the Green path's rest).
        let mut hf_all = faer::Mat::<f64>::zeros(dirs * nc, nc);
        let mut col = vec![0.0; dirs * nc];
        for j in 0..nc {
            let mut e = vec![0.0; dirs * nc];
            e[j] = 1.0;
            foh.static_response(&e, &mut col);
            for i in 0..nc {
                hf[(i, j)] = col[i];
            }
            for i in 0..dirs * nc {
                hf_all[(i, j)] = col[i];
            }
        }
        let g: Vec<f64> = ground.iter().map(|y| y - statics.hub_height_m).collect();
        let hf_total = match g_res {
            Some(gr) => &hf + gr,
            None => hf.clone(),
        };
        let st = match &laws {
            Some(l) => newton.solve_each(l, &g, &hf_total, &mut statics.forces_n),
            None => newton.solve(&law, &g, &hf_total, &mut statics.forces_n),
        };
        if !st.converged {
            return Err(ContactError::Numerical(format!("static refinement did not converge ({st:?})")).into());
        }
        statics.total_n = statics.forces_n.iter().sum();
        let mut forces_static_cart = vec![0.0; dirs * nc];
        forces_static_cart[..nc].copy_from_slice(&statics.forces_n);
        let x0 = foh.to_state(&foh.fixed_point(&forces_static_cart));
        statics.eta = x0[..base.n_modes()].to_vec();
        let green = if sc.solver == SolverPath::Green {
            // One column per point and direction, in the blocks [y; x; z].
            let dir = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
            let patch = crate::frequency::Patch {
                nodes: (0..dirs).flat_map(|_| points.nodes.iter().copied()).collect(),
                normals: (0..dirs).flat_map(|b| std::iter::repeat_n(dir[b], nc)).collect(),
            };
            let gf = if sc.hub.is_fixed() {
                crate::frequency::GreenFunctions::from_ifft(&model, &base, &patch, omega, dt, 1e-7)
            } else {
                // A moving hub: the tyre relative to its rim, with two more channels after the
                // step's blocks, the inertial loads −Γ_x, −Γ_y of the rim's accelerations
                // (contact/hub_green.rs).
                let part = crate::wheel::Participation::of(&base).map_err(|m| field(&sc, "hub.kind", m))?;
                let (nk, m) = (c_all.nrows(), base.n_modes());
                let rows = faer::Mat::from_fn(nk + 2, m, |i, k| if i < nk { c_all[(i, k)] } else { -part.gamma[i - nk][k] });
                crate::frequency::GreenFunctions::from_ifft_rows(&model, rows, omega, dt, 1e-7, &Default::default())
            }
            .map_err(|e| ContactError::Numerical(format!("Green's functions: {e}")))?;
            // Static remainder: u_static = H_s F_s = h₀ F_s + rest, with H_s the same static
            // compliance as the modal path's, so both paths start from one equilibrium (G_res F
            // is instantaneous and enters through the step's compliance h₀ + G_res).
            let rest: Vec<f64> = (0..dirs * nc)
                .map(|a| (0..nc).map(|b| (hf_all[(a, b)] - gf.h(0, a, b)) * statics.forces_n[b]).sum())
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
            // Column c = (block b, point i): the force's own share on axis ax, minus Γ·c.
            mom_force[ax] = (0..c_all.nrows())
                .map(|c| {
                    let b = c / points.len();
                    let gc: f64 = (0..m).map(|k| gamma[k] * c_all[(c, k)]).sum();
                    // Blocks [y; x; z]: block 0 is the e1 y axis, 1 is x, 2 is z.
                    let own = (ax == 1 && b == 0) || (ax == 0 && b == 1) || (ax == 2 && b == 2);
                    (if own { 1.0 } else { 0.0 }) - gc
                })
                .collect();
        }
        let mut probe_rows = Vec::new();
        let mut probe_q = Vec::new();
        for p in &sc.output.probes {
            let row = probe_row(&base, p).map_err(|m| field(&sc, "output.probes", m))?;
            let q: Vec<f64> =
                (0..2 * m).map(|j| if j < m { row.iter().map(|&(r, w)| w * base.phi[(r, j)]).sum() } else { 0.0 }).collect();
            probe_rows.push(foh.state_row(&q));
            probe_q.push(q[..m].to_vec());
        }
        // A loaded base's displacements are reported from its FE state (contact/loaded.rs).
        let probe_offset: Vec<f64> = match &fe_reference {
            Some(r) => probe_q.iter().map(|q| q.iter().zip(&r.eta_m).map(|(a, b)| a * b).sum()).collect(),
            None => Vec::new(),
        };
        // The step's stability bound (DESIGN.md §7a), before any step.
        // The step's stability bound (contact/stability.rs), before any step: the patch's
        // compliance at the Nyquist frequency, where the step chatters, per force block.
        let h_nyq = match &green {
            Some((g, _)) => g.nyquist_compliance(),
            None => foh.nyquist_compliance(),
        };
        let block = |b: usize| faer::Mat::from_fn(nc, nc, |i, j| h_nyq[(b * nc + i, b * nc + j)]);
        let mut h_nn = block(0);
        // The residual flexibility is static: it acts at the Nyquist frequency too.
        if let Some(gr) = g_res {
            h_nn += gr;
        }
        let k_normal: Vec<f64> = (0..nc)
            .map(|i| {
                let l = laws.as_ref().map(|l| l[i]).unwrap_or(law);
                if l.is_linear() {
                    l.stiffness
                } else {
                    // The tangent at twice the largest static overlap (it grows with δ for γ > 1).
                    let d_max = statics.forces_n.iter().zip(laws.iter().flatten().chain(std::iter::repeat(&law)))
                        .map(|(f, l)| (f / l.stiffness).powf(1.0 / l.exponent)).fold(0.0, f64::max);
                    l.slope(2.0 * d_max.max(1e-6))
                }
            })
            .collect();
        let rho_n = stability::rho(&k_normal, &h_nn);
        let k_tread: Vec<f64> = match (fr.tread_stiffness_n_per_m3, &areas) {
            (Some(k), Some(a)) => a.iter().map(|a| k * a).collect(),
            _ => vec![fr.tread_stiffness_n_per_m; nc],
        };
        let rho_t = if friction {
            (1..dirs).map(|b| stability::rho(&k_tread, &block(b))).fold(0.0, f64::max)
        } else {
            0.0
        };
        let resonance = stability::contact_resonance_hz(rho_n, dt);
        if sc.contact.stability_check {
            let (name, which, rho) = if rho_n >= rho_t {
                (if sc.contact.stiffness_n_per_m3.is_some() { "contact.stiffness_n_per_m3" } else { "contact.stiffness_n_per_m" }, "penalty", rho_n)
            } else {
                (if fr.tread_stiffness_n_per_m3.is_some() { "contact.friction.tread_stiffness_n_per_m3" } else { "contact.friction.tread_stiffness_n_per_m" }, "tread", rho_t)
            };
            if rho >= stability::RHO_LIMIT {
                return Err(field(
                    &sc,
                    name,
                    format!(
                        "this {which} stiffness gives ρ = 2·λ_max(−k'·H₋₁) = {rho:.2} at sample_rate_hz = {}, beyond the contact step's stability bound {} (the contact would chatter): use sample_rate_hz ≥ {:.0}, or a stiffness about {:.2} times smaller",
                        sc.sample_rate_hz,
                        stability::RHO_LIMIT,
                        stability::stable_rate_hz(rho, sc.sample_rate_hz),
                        rho / stability::RHO_SAFE
                    ),
                ));
            }
        }
        // The road excites up to its profile's Nyquist wavenumber at this speed: a resonance above
        // that and above the kept modes is not driven (the default run: 2122 Hz against a road that
        // carries up to 1667 Hz), one below both shapes the response.
        let road_hz = stability::road_excitation_limit_hz(v, road.spacing_m());
        if resonance < fmax && resonance < road_hz {
            warnings.push(format!(
                "the contact resonance (the penalty on the tyre's apparent mass, about {resonance:.0} Hz) lies inside the kept modes (up to {fmax:.0} Hz) and below what the road carries at this speed ({road_hz:.0} Hz): the penalty stiffness shapes the response there"
            ));
        }
        let stability = Stability { rho_normal: rho_n, rho_tangential: rho_t, contact_resonance_hz: resonance };
        // With friction, the points' ∂u/∂θ over η in the step's blocks (the rim-fixed state's
        // rows below, and a moving hub's coupled state's); empty without.
        let mut deriv_q: Vec<Vec<f64>> = Vec::new();
        let brush = if friction {
            let (theta, line) = points.angles_and_lines(&base);
            let eta_s = &statics.eta;
            let mut x0s = Vec::with_capacity(nc);
            let mut shape = Vec::with_capacity(nc);
            let mut w0 = Vec::with_capacity(nc);
            for (i, &node) in points.nodes.iter().enumerate() {
                let x0 = base.nodes_undeformed[node];
                x0s.push(x0);
                let mut d = [base.nodes[node][0] - x0[0], base.nodes[node][1] - x0[1], base.nodes[node][2] - x0[2]];
                // A loaded base: the points' u = C η' holds C η_ref beyond the FE shape, so the
                // shape gives it up (contact/loaded.rs); each part keeps its own transport.
                if let Some(r) = &fe_reference {
                    for (a, da) in d.iter_mut().enumerate() {
                        *da -= r.points_m[a][i];
                    }
                }
                shape.push(d);
                let mut w = d;
                for (a, wa) in w.iter_mut().enumerate() {
                    *wa += (0..base.n_modes()).map(|k| cart[a][(i, k)] * eta_s[k]).sum::<f64>();
                }
                w0.push(w);
            }
            // The material's rate of u in the patch: the model's own ∂u/∂θ at the points, at the
            // static start and (as output rows of the step) at every step.
            let dcart = points.cartesian_derivative_rows(&base, &model.ops.G_phi, sc.formulation == Formulation::Paper);
            let dw0: Vec<[f64; 3]> = (0..nc).map(|i| std::array::from_fn(|a| (0..base.n_modes()).map(|k| dcart[a][(i, k)] * eta_s[k]).sum())).collect();
            let m = base.n_modes();
            deriv_q = (0..dirs * nc)
                .map(|r| {
                    // Blocks [y; x; z] (see `normal::BLOCK`).
                    let a = [1usize, 0, 2][r / nc];
                    (0..m).map(|k| dcart[a][(r % nc, k)]).collect()
                })
                .collect();
            let kin = SpinKinematics::new(x0s, theta, &line, v, dt, omega, fr.scheme == FrictionScheme::Midpoint);
            let upstream = kin.upstream(omega);
            let rigid = kin.rigid(omega);
            Some(BrushSetup { mu: fr.mu, k: k_tread, upstream, rigid, shape, w0, dw0, kin })
        } else {
            None
        };
        // A free wheel (crate::wheel::spin): something must drive it, and its step is explicit
        // in the spin: the stuck tread's torsional frequency times Δt is checked here.
        let free_spin = sc.wheel.free_spin(omega);
        if let Some(fs) = &free_spin {
            let Some(b) = &brush else {
                return Err(field(&sc, "wheel.spin", "a free wheel needs friction (contact.friction.mu > 0): without tangential forces nothing turns it".into()));
            };
            let r2: Vec<f64> = (0..nc).map(|i| points.x_m[i].powi(2) + points.y_m[i].powi(2)).collect();
            let w = crate::wheel::spin::stuck_tread_frequency(&b.k, &r2, fs.inertia_kg_m2);
            let spin_omega_dt = w * dt;
            if spin_omega_dt >= crate::wheel::spin::SPIN_OMEGA_DT_LIMIT {
                return Err(field(
                    &sc,
                    "wheel.inertia_kg_m2",
                    format!(
                        "a free wheel of {} kg·m² on its stuck tread turns at up to {:.0} rad/s: with sample_rate_hz = {} the spin's step would be unstable (ω·Δt = {spin_omega_dt:.2} ≥ {}); use sample_rate_hz ≥ {:.0} or a larger inertia",
                        fs.inertia_kg_m2,
                        w,
                        sc.sample_rate_hz,
                        crate::wheel::spin::SPIN_OMEGA_DT_LIMIT,
                        2.0 * w / crate::wheel::spin::SPIN_OMEGA_DT_LIMIT
                    ),
                ));
            }
        }
        let deriv_rows: Vec<Vec<c64>> = deriv_q
            .iter()
            .map(|row| foh.state_row(&(0..2 * base.n_modes()).map(|j| row.get(j).copied().unwrap_or(0.0)).collect::<Vec<f64>>()))
            .collect();
        let hub = if sc.hub.is_fixed() {
            None
        } else {
            let rows = super::hub::HubRows { contact: &c_all, derivative: &deriv_q, probes: &probe_q };
            Some(super::hub::prepare_hub(&sc.source, &sc.hub, sc.duration_s, &base, &model, &damping, omega, &points, rows, &statics.eta, &forces_static_cart, dt)?)
        };
        let sim = Simulation {
            fe_reference,
            probe_offset,
            dirs,
            normal_mode: sc.contact.normal,
            laws,
            brush,
            forces_static_cart,
            stability,
            free_spin,
            probe_labels: sc.output.probes.clone(),
            hub,
            record_state: false,
            every_point: false,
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
            deriv_rows: foh.output_rows(&deriv_rows),
            foh,
        };
        // Before any step: the static patch must lie inside the contact points, and the run's
        // records must fit the memory limit (frames count with every DOF when the scenario
        // asks for them: response.npz and the MCAP log).
        super::patch_edge::check_static(&sim)?;
        super::budget::check(&sim, sim.scenario.output.frame_rate_hz > 0.0)?;
        Ok(sim)
    }
}
