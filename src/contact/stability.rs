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
