//! A run whose hub moves (`[hub] kind = "prescribed" | "quarter_car"`): the coupled tyre-and-hub
//! system of [`crate::wheel::coupled`] prepared for the time loop — its exact discretisation
//! ([`CoupledFoh`]), the initial state, and the output rows (hub wrench, momentum balance, hub
//! and sprung-mass motion, suspension force).
//!
//! The hub wrench is the rim reaction of a fixed hub, `R η + Ω² R_G1 η + (β_R R + α_R Γ)(η̇ +
//! Ω P_d η)` (the material damping on the body-frame rate reacts on the rim; docs/reference-state.md);
//! its check is the momentum balance of the tyre,
//! `Σ F n − Γᵀ η̈ − m_t ä` (ä the rim's acceleration).
//!
//! The contact inputs are the fixed hub's step blocks (+y only, or Cartesian with road normals
//! or friction): [`super::stepper::Stepper`] steps both.
//!
//! Approximations: the road is looked up at the nominal hub position `s₀ + v t` plus a
//! prescribed fore–aft displacement (a quarter car's bushing deflection, a fraction of a
//! millimetre, is in the points' displacement instead, so the road-normal gap takes it to
//! first order); the rotating model is the one at the nominal spin Ω.

use super::coupled_foh::{CoupledFoh, CoupledRows};
use super::{ContactError, ContactPoints};
use crate::modal_base::{Damping, ModalBase};
use crate::rotation::RotatingModel;
use crate::wheel::coupled::StateSpace;
use crate::wheel::{Coupled, HubCoord, HubMotion, HubSpec, KnownInput, Participation};
use faer::Mat;

/// Output rows of a coupled run, in this order.
pub const ROW_WRENCH: usize = 0; // 6 rows: fx fy fz mx my mz (e1, tyre on hub)
pub const ROW_MOMENTUM: usize = 6; // 3 rows: x, y, z (e1)
pub const ROW_HUB: usize = 9; // x, y, vx, vy, sprung y, sprung acceleration, suspension force (dynamic part)
pub const N_ROWS: usize = 16;

/// One sample of the hub's motion (quarter car or prescribed), e1 axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HubSample {
    /// Rim displacement from its static position (x forward, y up), m.
    pub x_m: f64,
    pub y_m: f64,
    /// Rim velocity, m/s.
    pub vx_m_per_s: f64,
    pub vy_m_per_s: f64,
    /// Sprung-mass displacement, m, and acceleration, m/s² (0 without a sprung mass).
    pub sprung_y_m: f64,
    pub sprung_acc_m_per_s2: f64,
    /// Force in the suspension (spring + damper, static preload included), N, pushing the body
    /// up (0 without a suspension).
    pub suspension_force_n: f64,
}

/// The prepared coupled system of a run.
#[derive(Debug, Clone)]
pub struct HubRun {
    pub coupled: Coupled,
    pub foh: CoupledFoh,
    pub motion: Option<HubMotion>,
    pub sprung_mass_kg: f64,
    pub participation: Participation,
    /// Static suspension force m_s g, N.
    pub static_suspension_n: f64,
    /// Initial state x₀ = [η_s; 0] and inputs u₀ = [F_s; known(0)].
    pub x0: Vec<f64>,
    pub u0: Vec<f64>,
    pub rows: CoupledRows,
    /// With friction, the contact points' ∂u/∂θ on the coupled state (the step's blocks);
    /// the probes' displacements.
    pub derivative_rows: CoupledRows,
    pub probe_rows: CoupledRows,
    /// The rim's motion [x, y, ẍ, ÿ] (e1, m and m/s²) as the Green's-function path takes it
    /// ([`super::hub_green`]): the displacement where the contact response holds it (a quarter
    /// car; zero for a prescribed rim, whose motion is in the road lookup), and the acceleration.
    pub rim_motion: CoupledRows,
    /// The instantaneous part of [`HubRun::rim_motion`] per unit contact input (4 × D·Nc).
    pub rim_motion_jacobian: Mat<f64>,
    /// Contact inputs (D·Nc, the step's blocks) before the known inputs in u.
    pub n_contact: usize,
    pub state_space: StateSpace,
}

impl HubRun {
    /// The known inputs at time t (gravity 1, prescribed accelerations).
    pub fn known_at(&self, t: f64, out: &mut [f64]) {
        for (k, kind) in self.coupled.known.iter().enumerate() {
            out[k] = match kind {
                KnownInput::Gravity => 1.0,
                KnownInput::HubAccX => self.motion.as_ref().map(|m| m.x.eval(t)[2]).unwrap_or(0.0),
                KnownInput::HubAccY => self.motion.as_ref().map(|m| m.y.eval(t)[2]).unwrap_or(0.0),
            };
        }
    }

    /// The prescribed rim displacement (x, y) at t, m (0 for a quarter car, whose hub is in
    /// the state).
    pub fn prescribed_at(&self, t: f64) -> (f64, f64) {
        match &self.motion {
            Some(m) => (m.x.eval(t)[0], m.y.eval(t)[0]),
            None => (0.0, 0.0),
        }
    }

    /// The hub sample from the evaluated output rows.
    pub fn sample(&self, t: f64, rows: &[f64]) -> HubSample {
        let h = &rows[ROW_HUB..ROW_HUB + 7];
        match &self.motion {
            Some(m) => {
                let (x, y) = (m.x.eval(t), m.y.eval(t));
                HubSample { x_m: x[0], y_m: y[0], vx_m_per_s: x[1], vy_m_per_s: y[1], ..HubSample::default() }
            }
            None => HubSample {
                x_m: h[0],
                y_m: h[1],
                vx_m_per_s: h[2],
                vy_m_per_s: h[3],
                sprung_y_m: h[4],
                sprung_acc_m_per_s2: h[5],
                suspension_force_n: self.static_suspension_n + h[6],
            },
        }
    }
}

/// The rim-fixed model's rows over η (m columns each) that a coupled run evaluates on its state.
pub struct HubRows<'a> {
    /// The contact points' displacements in the step's blocks (D·Nc rows: +y only, or
    /// Cartesian [y; x] / [y; x; z], [`super::normal::BLOCK`]).
    pub contact: &'a Mat<f64>,
    /// With friction, the same points' ∂u/∂θ (D·Nc rows), the brush's material rate; else empty.
    pub derivative: &'a [Vec<f64>],
    /// The probes' displacements.
    pub probes: &'a [Vec<f64>],
}

/// The direction (e1 x, y) on the rim of a force in row r of the step's blocks: block 0 is
/// +y, block 1 is x, block 2 (lateral) has no hub coordinate (the hub is rigid laterally).
pub(super) fn row_direction(r: usize, nc: usize) -> [f64; 2] {
    match r / nc {
        0 => [0.0, 1.0],
        1 => [1.0, 0.0],
        _ => [0.0, 0.0],
    }
}

/// Build the coupled system for `spec` (not `Fixed`). `static_forces`: the static contact
/// forces in the step's blocks (D·Nc).
#[allow(clippy::too_many_arguments)]
pub fn prepare_hub(
    source: &std::path::Path,
    spec: &HubSpec,
    duration_s: f64,
    base: &ModalBase,
    model: &RotatingModel,
    damping: &Damping,
    omega: f64,
    points: &ContactPoints,
    rows_in: HubRows,
    static_eta: &[f64],
    static_forces: &[f64],
    dt: f64,
) -> Result<HubRun, ContactError> {
    let field = |f: &str, m: String| ContactError::field(source, f, m);
    let part = Participation::of(base).map_err(|m| field("hub.kind", m))?;
    let mats = model.matrices(omega);
    let nc = points.len();
    // Every contact input's direction on the rim, in the step's blocks.
    let n_contact = rows_in.contact.nrows();
    let dirs: Vec<[f64; 2]> = (0..n_contact).map(|r| row_direction(r, nc)).collect();
    let total: f64 = static_forces[..nc].iter().sum();
    let (coupled, motion, sprung) = match spec {
        HubSpec::QuarterCar(q) => {
            if q.unsprung_mass_kg <= part.tyre_mass_kg {
                return Err(field(
                    "hub.unsprung_mass_kg",
                    format!("{} kg is not more than the tyre model's own mass {:.3} kg (the unsprung mass includes the tyre)", q.unsprung_mass_kg, part.tyre_mass_kg),
                ));
            }
            // The sprung mass from the static contact force actually found, so that the
            // vehicle starts in equilibrium to the Newton tolerance.
            let ms = q.sprung_mass_kg(total).map_err(|e| field(&e.field, e.message))?;
            (Coupled::quarter_car(&mats.K, &mats.C, rows_in.contact, &dirs, &part, q, ms), None, ms)
        }
        HubSpec::Prescribed(p) => {
            let motion = HubMotion::new(p, duration_s).map_err(|e| field(&e.field, e.message))?;
            (Coupled::prescribed(&mats.K, &mats.C, rows_in.contact, &part), Some(motion), 0.0)
        }
        HubSpec::Fixed => unreachable!("a fixed hub runs the rim-fixed model"),
    };
    let ss = coupled.state_space();
    let foh = CoupledFoh::new(&ss, dt)?;
    let (n_q, n_x, n_in, m) = (coupled.n_q(), 2 * coupled.n_q(), coupled.n_in(), coupled.m);
    let mut x0 = vec![0.0; n_x];
    x0[..m].copy_from_slice(static_eta);
    let mut u0 = vec![0.0; n_in];
    u0[..n_contact].copy_from_slice(static_forces);
    let alpha = match damping {
        Damping::Rayleigh { alpha_per_s, .. } => *alpha_per_s,
        _ => 0.0,
    };
    let beta = match damping {
        Damping::Rayleigh { beta_s, .. } => *beta_s,
        _ => 0.0,
    };
    let mut q_rows: Vec<Vec<f64>> = vec![vec![0.0; n_x]; N_ROWS];
    let mut d_rows: Vec<Vec<f64>> = vec![vec![0.0; n_in]; N_ROWS];
    // Hub wrench: the rim reactions as on a fixed hub (contact/prepare.rs): R η, the
    // centrifugal prestress Ω² R_G1 η, and the material damping's rim share
    // (β R + α Γ)(η̇ + Ω P_d η) on the body-frame rate.
    let gamma6 = base.rigid_body_participation();
    if let Some(r) = &base.rim_reaction {
        let pd = &model.ops.P_d;
        let rim_kg1 = base.prestress.as_ref().filter(|_| model.prestress_kg1.is_some()).map(|p| &p.rim_kg1);
        for c in 0..6 {
            let rd: Vec<f64> = (0..m).map(|l| beta * r[(c, l)] + alpha * gamma6[(c, l)]).collect();
            for k in 0..m {
                let geo = rim_kg1.map_or(0.0, |g| omega * omega * g[(c, k)]);
                q_rows[ROW_WRENCH + c][k] = r[(c, k)] + geo + omega * (0..m).map(|l| rd[l] * pd[(l, k)]).sum::<f64>();
                q_rows[ROW_WRENCH + c][n_q + k] = rd[k];
            }
        }
    }
    // Momentum balance: Σ F n − Γᵀ η̈ − m_t ä, with [η̈; ḧ] = lower rows of A x + B u; along
    // z (3D bases) the rim is held, so ä_z = 0 and the lateral forces' own share is block 2's.
    let acc_idx = [coupled.index(HubCoord::HubX), coupled.index(HubCoord::HubY), None];
    let known_acc = [coupled.known_index(KnownInput::HubAccX), coupled.known_index(KnownInput::HubAccY), None];
    for ax in 0..3 {
        let row = ROW_MOMENTUM + ax;
        let mut w = vec![0.0; n_q];
        for k in 0..m {
            w[k] = if ax < 2 { part.gamma[ax][k] } else { gamma6[(2, k)] };
        }
        if let Some(i) = acc_idx[ax] {
            w[i] = part.tyre_mass_kg;
        }
        for j in 0..n_x {
            q_rows[row][j] = -(0..n_q).map(|i| w[i] * ss.a[(n_q + i, j)]).sum::<f64>();
        }
        for j in 0..n_in {
            d_rows[row][j] = -(0..n_q).map(|i| w[i] * ss.b[(n_q + i, j)]).sum::<f64>();
        }
        for (i, d) in dirs.iter().enumerate() {
            d_rows[row][i] += if ax < 2 { d[ax] } else if i / nc == 2 { 1.0 } else { 0.0 };
        }
        if let Some(j) = known_acc[ax] {
            d_rows[row][j] -= part.tyre_mass_kg;
        }
    }
    // Hub motion (quarter car): x, y, vx, vy, sprung y and acceleration, suspension force.
    if let (Some(ix), Some(iy), Some(is)) = (coupled.index(HubCoord::HubX), coupled.index(HubCoord::HubY), coupled.index(HubCoord::SprungY)) {
        q_rows[ROW_HUB][ix] = 1.0;
        q_rows[ROW_HUB + 1][iy] = 1.0;
        q_rows[ROW_HUB + 2][n_q + ix] = 1.0;
        q_rows[ROW_HUB + 3][n_q + iy] = 1.0;
        q_rows[ROW_HUB + 4][is] = 1.0;
        for j in 0..n_x {
            q_rows[ROW_HUB + 5][j] = ss.a[(n_q + is, j)];
        }
        for j in 0..n_in {
            d_rows[ROW_HUB + 5][j] = ss.b[(n_q + is, j)];
        }
        let (ks, cs) = (-coupled.stiffness[(iy, is)], -coupled.damping[(iy, is)]);
        q_rows[ROW_HUB + 6][iy] = ks;
        q_rows[ROW_HUB + 6][is] = -ks;
        q_rows[ROW_HUB + 6][n_q + iy] = cs;
        q_rows[ROW_HUB + 6][n_q + is] = -cs;
    }
    let rows = foh.output_rows(&q_rows, &d_rows);
    // The rim's motion as the Green's-function path needs it: its displacement where it is in
    // the contact response (a quarter car's; a prescribed rim's is beside it, in the road
    // lookup), then its acceleration (a quarter car's from the state's lower rows, a prescribed
    // rim's the known input).
    let mut rm_q = vec![vec![0.0; n_x]; 4];
    let mut rm_d = vec![vec![0.0; n_in]; 4];
    for ax in 0..2 {
        if let Some(i) = acc_idx[ax] {
            rm_q[ax][i] = 1.0;
            for j in 0..n_x {
                rm_q[2 + ax][j] = ss.a[(n_q + i, j)];
            }
            for j in 0..n_in {
                rm_d[2 + ax][j] = ss.b[(n_q + i, j)];
            }
        }
        if let Some(j) = known_acc[ax] {
            rm_d[2 + ax][j] = 1.0;
        }
    }
    let rim_motion = foh.output_rows(&rm_q, &rm_d);
    let zero = foh.zero_state();
    let mut unit = vec![0.0; n_in];
    let mut col = [0.0; 4];
    let mut rim_motion_jacobian = Mat::zeros(4, n_contact);
    for j in 0..n_contact {
        unit[j] = 1.0;
        rim_motion.eval(&zero, &unit, &mut col);
        unit[j] = 0.0;
        for (r, v) in col.iter().enumerate() {
            rim_motion_jacobian[(r, j)] = *v;
        }
    }
    // Rows over η only (the modes relative to the rim), as rows over the coupled state.
    let over_state = |r: &[Vec<f64>]| -> CoupledRows {
        let q: Vec<Vec<f64>> = r.iter().map(|row| (0..n_x).map(|j| if j < m { row[j] } else { 0.0 }).collect()).collect();
        foh.output_rows(&q, &[])
    };
    let derivative_rows = over_state(rows_in.derivative);
    let probe_rows = over_state(rows_in.probes);
    let g = match spec {
        HubSpec::QuarterCar(q) => q.gravity_m_per_s2,
        _ => 0.0,
    };
    let mut run = HubRun {
        coupled,
        foh,
        motion,
        sprung_mass_kg: sprung,
        participation: part,
        static_suspension_n: sprung * g,
        x0,
        u0,
        rows,
        derivative_rows,
        probe_rows,
        rim_motion,
        rim_motion_jacobian,
        n_contact,
        state_space: ss,
    };
    let mut known = vec![0.0; n_in - n_contact];
    run.known_at(0.0, &mut known);
    run.u0[n_contact..].copy_from_slice(&known);
    Ok(run)
}

/// The instantaneous compliance of the contact inputs to their own forces (the first `n`
/// outputs and inputs, the step's blocks), n × n.
pub fn contact_h0(foh: &CoupledFoh, n: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| foh.h0[(i, j)])
}
