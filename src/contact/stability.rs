//! The contact step's stability bound, checked before the run (DESIGN.md §7a).
//!
//! The step holds the force linear over Δt and solves it implicitly at the step's end:
//! `u_{n+1} = r_{n+1} + H₀ F_{n+1}`. For a penalty of tangent stiffness k' this is a
//! linear-acceleration scheme (Newmark β = 1/6, γ = 1/2) on the contact spring: for a free
//! mass m, `H₀ = Δt²/(6m)`, and the scheme is stable while `ω_c Δt < √12`, i.e. while
//!
//! ```text
//! ρ = λ_max(K' H₀) < 2,        K' = diag(k'_i)
//! ```
//!
//! (k'_i the law's largest tangent stiffness at point i: the penalty for γ = 1, and for
//! friction the tread stiffness, checked on the tangential block of H₀). Beyond it the contact
//! spring chatters and the forces grow without bound (the run's guards stop it). Below it the
//! spring still has a contact resonance near `f_c ≈ √(6ρ)/(2πΔt)`, non-physical where it lies
//! among the kept modes. `H₀` scales as Δt², so a rate `f_s √(ρ / ρ_safe)` brings ρ to ρ_safe.

use faer::Mat;

/// The scheme's bound on ρ = λ_max(K' H₀).
pub const RHO_LIMIT: f64 = 2.0;
/// The margin a suggested sample rate aims for.
pub const RHO_SAFE: f64 = 1.0;

/// λ_max of `diag(k) · h` (the largest modulus of its eigenvalues), computed as the spectrum
/// of the similar `diag(√k) h diag(√k)`.
pub fn rho(k: &[f64], h: &Mat<f64>) -> f64 {
    let n = k.len();
    if n == 0 {
        return 0.0;
    }
    let s: Vec<f64> = k.iter().map(|v| v.max(0.0).sqrt()).collect();
    let a = Mat::from_fn(n, n, |i, j| s[i] * h[(i, j)] * s[j]);
    match a.eigenvalues() {
        Ok(v) => v.iter().map(|z| z.norm()).fold(0.0, f64::max),
        // Fall back on a bound: the largest row sum.
        Err(_) => (0..n).map(|i| (0..n).map(|j| a[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max),
    }
}

/// λ_max of `K_eff · h` for the penalty `K = diag(k)` in series with a static compliance `g`
/// (the residual flexibility): `K_eff = (K⁻¹ + g)⁻¹`. The step's Newton solve
/// `F = K (δ − (H₀ + g) F)` is the same as `F = K_eff (δ − H₀ F)`, so the bound holds on
/// `K_eff H₀`. With `S = diag(√k)`, `K_eff H₀` is similar to `(I + S g S)⁻¹ S H₀ S`.
pub fn rho_series(k: &[f64], g: &Mat<f64>, h: &Mat<f64>) -> f64 {
    let n = k.len();
    if n == 0 {
        return 0.0;
    }
    let s: Vec<f64> = k.iter().map(|v| v.max(0.0).sqrt()).collect();
    let a = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } + s[i] * g[(i, j)] * s[j]);
    let b = Mat::from_fn(n, n, |i, j| s[i] * h[(i, j)] * s[j]);
    use faer::linalg::solvers::Solve;
    let c = a.partial_piv_lu().solve(&b);
    match c.eigenvalues() {
        Ok(v) => v.iter().map(|z| z.norm()).fold(0.0, f64::max),
        Err(_) => (0..n).map(|i| (0..n).map(|j| c[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max),
    }
}

/// The contact resonance of a penalty spring with ratio ρ at step Δt, Hz.
pub fn contact_resonance_hz(rho: f64, dt_s: f64) -> f64 {
    (6.0 * rho).sqrt() / (std::f64::consts::TAU * dt_s)
}

/// A sample rate that brings ρ (at rate `rate_hz`) to [`RHO_SAFE`], Hz (rounded up to 1 kHz).
pub fn stable_rate_hz(rho: f64, rate_hz: f64) -> f64 {
    ((rate_hz * (rho / RHO_SAFE).sqrt()) / 1000.0).ceil() * 1000.0
}

/// What the check measured for a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// ρ of the normal penalty, and of the tread's tangential stiffness (0 without friction).
    pub rho_normal: f64,
    pub rho_tangential: f64,
    /// The normal penalty's contact resonance, Hz.
    pub contact_resonance_hz: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_static_compliance_in_series_softens_the_penalty_as_two_springs_in_series() {
        // One point: k = 4e6 N/m in series with g = 1e-6 m/N is k_eff = 1/(1/k + g) = 8e5 N/m;
        // with h = 1e-6 m/N, ρ = 0.8.
        let h = Mat::from_fn(1, 1, |_, _| 1e-6);
        let g = Mat::from_fn(1, 1, |_, _| 1e-6);
        let got = rho_series(&[4e6], &g, &h);
        assert!((got - 0.8).abs() < 1e-12, "got {got}, expected 0.8");
        // Two uncoupled points: the larger of the two springs' ratios.
        let h2 = Mat::from_fn(2, 2, |i, j| if i == j { [1e-6, 2e-6][i] } else { 0.0 });
        let g2 = Mat::from_fn(2, 2, |i, j| if i == j { [1e-6, 0.0][i] } else { 0.0 });
        let got = rho_series(&[4e6, 1e6], &g2, &h2);
        let expected = f64::max(0.8, 2.0);
        assert!((got - expected).abs() < 1e-12, "got {got}, expected {expected}");
        // No compliance: the plain ratio.
        let z = Mat::<f64>::zeros(2, 2);
        assert!((rho_series(&[4e6, 1e6], &z, &h2) - rho(&[4e6, 1e6], &h2)).abs() < 1e-12);
    }
}
