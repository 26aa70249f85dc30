//! Newton on the active set for `F = p(g − H₀ F)` (one contact step).
//!
//! Residual `R(F) = F − p(g − H₀F)`, Jacobian `J = I + diag(p'(δ)) H₀`. For a monotone
//! penalty law and a positive definite H₀ the system has one solution; semi-smooth Newton
//! reaches it in a few iterations, and for γ = 1 exactly once the active set settles. For
//! γ = 1 the factorised Jacobian is reused while the active set does not change.

use super::PenaltyLaw;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;

/// Result of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonStats {
    pub iterations: usize,
    /// max |F − p(δ)| at exit, N.
    pub residual_n: f64,
    pub converged: bool,
}

/// Solver with its scratch (allocation-free after construction, except refactorisations).
pub struct Newton {
    pub tol_n: f64,
    pub max_iter: usize,
    delta: Vec<f64>,
    resid: Vec<f64>,
    slope: Vec<f64>,
    mask: Vec<bool>,
    cached: Option<(Vec<bool>, PartialPivLu<f64>)>,
    rhs: Mat<f64>,
}

impl Newton {
    pub fn new(n: usize, tol_n: f64, max_iter: usize) -> Newton {
        Newton {
            tol_n,
            max_iter,
            delta: vec![0.0; n],
            resid: vec![0.0; n],
            slope: vec![0.0; n],
            mask: vec![false; n],
            cached: None,
            rhs: Mat::zeros(n, 1),
        }
    }

    /// Solve in place: `f` holds the start guess and returns the solution.
    pub fn solve(&mut self, law: &PenaltyLaw, g: &[f64], h0: &Mat<f64>, f: &mut [f64]) -> NewtonStats {
        let n = g.len();
        let mut it = 0;
        loop {
            // δ = g − H₀F, R = F − p(δ).
            let mut worst = 0.0f64;
            for i in 0..n {
                let mut s = g[i];
                for j in 0..n {
                    if f[j] != 0.0 {
                        s -= h0[(i, j)] * f[j];
                    }
                }
                self.delta[i] = s;
                self.resid[i] = f[i] - law.force(s);
                self.slope[i] = law.slope(s);
                self.mask[i] = s > 0.0;
                worst = worst.max(self.resid[i].abs());
            }
            if !worst.is_finite() {
                return NewtonStats { iterations: it, residual_n: worst, converged: false };
            }
            if worst <= self.tol_n {
                return NewtonStats { iterations: it, residual_n: worst, converged: true };
            }
            if it >= self.max_iter {
                return NewtonStats { iterations: it, residual_n: worst, converged: false };
            }
            it += 1;
            let reuse = law.is_linear() && self.cached.as_ref().is_some_and(|(m, _)| *m == self.mask);
            if !reuse {
                let j = Mat::from_fn(n, n, |i, k| (if i == k { 1.0 } else { 0.0 }) + self.slope[i] * h0[(i, k)]);
                self.cached = Some((self.mask.clone(), j.partial_piv_lu()));
            }
            for i in 0..n {
                self.rhs[(i, 0)] = -self.resid[i];
            }
            let lu = &self.cached.as_ref().unwrap().1;
            lu.solve_in_place(self.rhs.as_mut());
            for i in 0..n {
                f[i] += self.rhs[(i, 0)];
            }
        }
    }
}
