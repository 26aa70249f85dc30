//! The modal path: exact first-order-hold discretisation of the diagonalised state space.
//!
//! `ẋ = A x + B F(t)`, `x = [η; η̇]`, `B = [0; Cᵀ]` with `C` (Nc × m) the patch's vertical
//! displacement rows, and `u = [C, 0] x`. With `A = V Λ V⁻¹` and `z = V⁻¹ x`, each complex
//! mode obeys `ż_k = λ_k z_k + (V⁻¹B)_k F`. For F linear between samples the step is exact:
//!
//! ```text
//! z_{n+1} = E z_n + β₀ (V⁻¹B) F_n + β₁ (V⁻¹B) F_{n+1},   E = e^{λΔt},
//! β₁ = (E − 1 − λΔt) / (λ² Δt),   β₀ = (E − 1)/λ − β₁
//! ```
//!
//! (series in λΔt when |λΔt| < 1e-3, so λ = 0 works). The response is `u_{n+1} = r + H₀ F_{n+1}`
//! with `r = Re(C V (E z_n + β₀ V⁻¹B F_n))` and the instantaneous compliance
//! `H₀ = Re(C V β₁ V⁻¹B)`, which is what makes the contact step implicit.

use super::ContactError;
use crate::rotation::RotatingModel;
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};

/// β₀, β₁ of the first-order hold for one pole.
pub fn hold_weights(lambda: c64, dt: f64) -> (c64, c64, c64) {
    let x = lambda * dt;
    let e = x.exp();
    if x.norm() < 1e-3 {
        let one = c64::new(1.0, 0.0);
        let b1 = (one * 0.5 + x / 6.0 + x * x / 24.0 + x * x * x / 120.0) * dt;
        let b0 = (one * 0.5 + x / 3.0 + x * x / 8.0 + x * x * x / 30.0) * dt;
        (e, b0, b1)
    } else {
        let b1 = (e - 1.0 - x) / (lambda * lambda * dt);
        let b0 = (e - 1.0) / lambda - b1;
        (e, b0, b1)
    }
}

/// The discretised modal model of one run (one speed, one time step, one patch).
#[derive(Debug, Clone)]
pub struct FohModal {
    pub dt_s: f64,
    /// Number of modes m (states 2m).
    pub m: usize,
    pub nc: usize,
    pub lambda: Vec<c64>,
    e: Vec<c64>,
    /// (2m × Nc) row-major: β₀ (V⁻¹B).
    w0: Vec<c64>,
    /// (2m × Nc) row-major: β₁ (V⁻¹B).
    w1: Vec<c64>,
    /// (Nc × 2m) row-major: C V.
    cv: Vec<c64>,
    /// Instantaneous compliance H₀ (Nc × Nc), m/N.
    pub h0: Mat<f64>,
    /// (2m × Nc) row-major: V⁻¹B.
    vb: Vec<c64>,
    v: Mat<c64>,
    vinv: Mat<c64>,
}

impl FohModal {
    /// Discretise `model` at spin `omega` with step `dt` for the patch rows `c` (Nc × m).
    pub fn new(model: &RotatingModel, omega: f64, c: &Mat<f64>, dt: f64) -> Result<FohModal, ContactError> {
        let m = model.m();
        let nc = c.nrows();
        let eig = model.eigen(omega).map_err(|e| ContactError::Numerical(e.to_string()))?;
        let v = eig.vectors;
        let vinv = v.partial_piv_lu().inverse();
        // Check the inverse: ‖V V⁻¹ − I‖ (defective models, e.g. free rings, fail here).
        let prod = &v * &vinv;
        let mut worst = 0.0f64;
        for i in 0..2 * m {
            for j in 0..2 * m {
                let e = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((prod[(i, j)] - c64::new(e, 0.0)).norm());
            }
        }
        if !(worst < 1e-6) {
            return Err(ContactError::Numerical(format!(
                "the state matrix is not diagonalisable to working accuracy (‖VV⁻¹ − I‖ = {worst:.1e}); a free tyre with rigid-body modes cannot roll on the modal path"
            )));
        }
        let n2 = 2 * m;
        let mut e = vec![c64::new(0.0, 0.0); n2];
        let mut w0 = vec![c64::new(0.0, 0.0); n2 * nc];
        let mut w1 = vec![c64::new(0.0, 0.0); n2 * nc];
        let mut vb = vec![c64::new(0.0, 0.0); n2 * nc];
        for k in 0..n2 {
            let (ek, b0, b1) = hold_weights(eig.values[k], dt);
            e[k] = ek;
            for i in 0..nc {
                // (V⁻¹B)_{k,i} = Σ_j V⁻¹[k, m + j] C[i, j].
                let mut s = c64::new(0.0, 0.0);
                for j in 0..m {
                    s += vinv[(k, m + j)] * c[(i, j)];
                }
                vb[k * nc + i] = s;
                w0[k * nc + i] = b0 * s;
                w1[k * nc + i] = b1 * s;
            }
        }
        let mut cv = vec![c64::new(0.0, 0.0); nc * n2];
        for i in 0..nc {
            for k in 0..n2 {
                let mut s = c64::new(0.0, 0.0);
                for j in 0..m {
                    s += v[(j, k)] * c[(i, j)];
                }
                cv[i * n2 + k] = s;
            }
        }
        let h0 = Mat::from_fn(nc, nc, |i, j| {
            let mut s = 0.0;
            for k in 0..n2 {
                s += (cv[i * n2 + k] * w1[k * nc + j]).re;
            }
            s
        });
        Ok(FohModal { dt_s: dt, m, nc, lambda: eig.values, e, w0, w1, cv, h0, vb, v, vinv })
    }

    /// Number of complex states 2m.
    pub fn n_states(&self) -> usize {
        2 * self.m
    }

    /// The equilibrium under constant forces `f`: `z_k = −(V⁻¹B f)_k / λ_k`, the fixed point
    /// of the step (so a static start does not move at all). Needs λ_k ≠ 0.
    pub fn fixed_point(&self, f: &[f64]) -> Vec<c64> {
        let nc = self.nc;
        (0..self.n_states())
            .map(|k| {
                let s = (0..nc).fold(c64::new(0.0, 0.0), |a, i| a + self.vb[k * nc + i] * f[i]);
                -s / self.lambda[k]
            })
            .collect()
    }

    /// Static patch displacement under constant forces, from the fixed point: Re(C V z).
    pub fn static_response(&self, f: &[f64], out: &mut [f64]) {
        let z = self.fixed_point(f);
        let n2 = self.n_states();
        for i in 0..self.nc {
            out[i] = (0..n2).map(|k| (self.cv[i * n2 + k] * z[k]).re).sum();
        }
    }

    /// z = V⁻¹ x for a real state x = [η; η̇].
    pub fn to_modal(&self, x: &[f64]) -> Vec<c64> {
        let n2 = self.n_states();
        (0..n2).map(|k| (0..n2).fold(c64::new(0.0, 0.0), |a, j| a + self.vinv[(k, j)] * x[j])).collect()
    }

    /// x = Re(V z).
    pub fn to_state(&self, z: &[c64]) -> Vec<f64> {
        let n2 = self.n_states();
        (0..n2).map(|i| (0..n2).fold(0.0, |a, k| a + (self.v[(i, k)] * z[k]).re)).collect()
    }

    /// The eigenvector matrix V (2m × 2m).
    pub fn vectors(&self) -> &Mat<c64> {
        &self.v
    }

    /// Free part of the step: `zp = E z + β₀ V⁻¹B F_n` and `r = Re(C V zp)`, the patch
    /// displacement at t_{n+1} without the contribution of F_{n+1}.
    pub fn predict(&self, z: &[c64], f_n: &[f64], zp: &mut [c64], r: &mut [f64]) {
        let (n2, nc) = (self.n_states(), self.nc);
        for k in 0..n2 {
            let row = &self.w0[k * nc..(k + 1) * nc];
            let mut s = self.e[k] * z[k];
            for i in 0..nc {
                if f_n[i] != 0.0 {
                    s += row[i] * f_n[i];
                }
            }
            zp[k] = s;
        }
        for i in 0..nc {
            let row = &self.cv[i * n2..(i + 1) * n2];
            let mut s = 0.0;
            for k in 0..n2 {
                s += row[k].re * zp[k].re - row[k].im * zp[k].im;
            }
            r[i] = s;
        }
    }

    /// Complete the step: `z = zp + β₁ V⁻¹B F_{n+1}`.
    pub fn complete(&self, zp: &[c64], f_next: &[f64], z: &mut [c64]) {
        let nc = self.nc;
        for k in 0..self.n_states() {
            let row = &self.w1[k * nc..(k + 1) * nc];
            let mut s = zp[k];
            for i in 0..nc {
                if f_next[i] != 0.0 {
                    s += row[i] * f_next[i];
                }
            }
            z[k] = s;
        }
    }

    /// Row vector `a` (1 × 2m) such that `Re(a · z) = q · x` for a real row `q` over x.
    pub fn state_row(&self, q: &[f64]) -> Vec<c64> {
        let n2 = self.n_states();
        (0..n2).map(|k| (0..n2).fold(c64::new(0.0, 0.0), |a, i| a + self.v[(i, k)] * q[i])).collect()
    }
}

/// `Re(a · z)`.
#[inline]
pub fn re_dot(a: &[c64], z: &[c64]) -> f64 {
    a.iter().zip(z).map(|(a, z)| a.re * z.re - a.im * z.im).sum()
}
