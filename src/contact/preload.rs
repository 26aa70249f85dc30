//! Static preload: the contact problem `u = H(0, Ω) F` with `H(0, Ω) = C K(Ω)⁻¹ Cᵀ`
//! (centrifugal softening and the Ω D P₁ term included), for a target vertical load (the hub
//! height found by a bracketed secant on the monotone total force) or a given hub height.
//! With residual flexibility the truncated modes' static compliance `G_res` is added:
//! `u = (C K(Ω)⁻¹ Cᵀ + G_res) F`.

use super::newton::Newton;
use super::{ContactError, PenaltyLaw};
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::Mat;

/// What the static state is asked to satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Total vertical contact force, N.
    Load(f64),
    /// Hub height above the road datum, m.
    HubHeight(f64),
}

/// The static equilibrium the time loop starts from.
#[derive(Debug, Clone)]
pub struct StaticState {
    pub hub_height_m: f64,
    pub forces_n: Vec<f64>,
    pub total_n: f64,
    /// Modal coordinates η = K⁻¹ Cᵀ F (the kept modes' part of the deformation).
    pub eta: Vec<f64>,
    /// Static compliance of the patch H(0, Ω) (+ G_res with residual flexibility), m/N.
    pub compliance: Mat<f64>,
    /// Evaluations of the contact problem used.
    pub evaluations: usize,
}

/// Solve the static contact problem. `ground[i] = y_road(s_i, z_i) − Y_i` (the gap to a hub
/// at height 0), `k` the modal stiffness K(Ω) (m × m), `c` the patch rows (Nc × m),
/// `residual` the residual flexibility `G_res` of the patch (Nc × Nc), if used.
pub fn solve_static(
    k: &Mat<f64>,
    c: &Mat<f64>,
    residual: Option<&Mat<f64>>,
    ground: &[f64],
    law: &PenaltyLaw,
    laws: Option<&[PenaltyLaw]>,
    target: Target,
    newton: &mut Newton,
) -> Result<StaticState, ContactError> {
    let nc = c.nrows();
    let kinv = k.partial_piv_lu().inverse();
    let kinv_ct = &kinv * c.transpose();
    let mut hs = c * &kinv_ct;
    if let Some(g) = residual {
        hs += g;
    }
    let finite = (0..nc).all(|i| (0..nc).all(|j| hs[(i, j)].is_finite()));
    let diag_ok = (0..nc).all(|i| hs[(i, i)] > 0.0);
    if !finite || !diag_ok {
        return Err(ContactError::invalid(
            "the tyre has no static support (rigid-body modes, K(Ω) singular): use a model on a foundation (e.g. ring-fe-foundation)"
                .into(),
        ));
    }
    let mut evaluations = 0;
    let mut forces = vec![0.0; nc];
    let mut solve_at = |h: f64, forces: &mut Vec<f64>| -> Result<f64, ContactError> {
        evaluations += 1;
        let g: Vec<f64> = ground.iter().map(|y| y - h).collect();
        let st = match laws {
            Some(l) => newton.solve_each(l, &g, &hs, forces),
            None => newton.solve(law, &g, &hs, forces),
        };
        if !st.converged {
            return Err(ContactError::Numerical(format!(
                "static contact at hub height {h} m did not converge (residual {:.3e} N after {} iterations)",
                st.residual_n, st.iterations
            )));
        }
        Ok(forces.iter().sum())
    };
    let hub = match target {
        Target::HubHeight(h) => {
            solve_at(h, &mut forces)?;
            h
        }
        Target::Load(load) => {
            // No contact above h_hi; lower the hub until the load is exceeded.
            let h_hi = ground.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let mut hi = h_hi;
            let mut f_hi = 0.0;
            let kdiag = (0..nc).map(|i| hs[(i, i)]).fold(0.0, f64::max);
            let mut step = (load * kdiag).max(1e-6);
            let mut lo = hi - step;
            let mut f_lo = solve_at(lo, &mut forces)?;
            let mut guard = 0;
            while f_lo < load {
                hi = lo;
                f_hi = f_lo;
                step *= 2.0;
                lo -= step;
                f_lo = solve_at(lo, &mut forces)?;
                guard += 1;
                if guard > 60 {
                    return Err(ContactError::Numerical(format!("could not bracket the static load {load} N")));
                }
            }
            // Illinois (regula falsi) on total(h) − load, monotone decreasing in h.
            let (mut a, mut fa, mut b, mut fb) = (lo, f_lo - load, hi, f_hi - load);
            let mut side = 0;
            let mut h = a;
            for _ in 0..200 {
                h = if (fa - fb).abs() > 0.0 { (a * fb - b * fa) / (fb - fa) } else { 0.5 * (a + b) };
                if !(h > a.min(b) && h < a.max(b)) {
                    h = 0.5 * (a + b);
                }
                let fh = solve_at(h, &mut forces)? - load;
                if fh.abs() <= 1e-10 * load || (a - b).abs() < 1e-15 {
                    break;
                }
                if (fh > 0.0) == (fa > 0.0) {
                    a = h;
                    fa = fh;
                    if side == -1 {
                        fb *= 0.5;
                    }
                    side = -1;
                } else {
                    b = h;
                    fb = fh;
                    if side == 1 {
                        fa *= 0.5;
                    }
                    side = 1;
                }
            }
            solve_at(h, &mut forces)?;
            h
        }
    };
    let total = forces.iter().sum();
    let mut rhs = Mat::from_fn(c.ncols(), 1, |j, _| (0..nc).map(|i| c[(i, j)] * forces[i]).sum());
    k.partial_piv_lu().solve_in_place(rhs.as_mut());
    let eta = (0..c.ncols()).map(|j| rhs[(j, 0)]).collect();
    Ok(StaticState { hub_height_m: hub, forces_n: forces, total_n: total, eta, compliance: hs, evaluations })
}
