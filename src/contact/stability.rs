//! The contact step's stability bound, checked before the run (DESIGN.md §7a).
//!
//! The step holds the force linear over Δt and solves it implicitly at the step's end:
//! `u_{n+1} = r_{n+1} + H₀ F_{n+1}`. A penalty contact chatters in the period-2 mode, the
//! force alternating in sign every step. Linearised about the static state (`δF = −K' δu`,
//! `K' = diag(k'_i)` the law's tangent stiffness at each point), that mode exists when
//! `F̂ = −K' H₋₁ F̂`, with `H₋₁` the patch's compliance to forces alternating every step
//! ([`crate::contact::foh::FohModal::nyquist_compliance`]; `Σ_j (−1)ʲ h_j` from the Green's
//! functions). The step is stable while
//!
//! ```text
//! ρ = 2 · max Re λ(−K' H₋₁) < 2     (linear, every point in contact)
//! ```
//!
//! For a free mass m, `H₋₁ = −Δt²/(12 m) = −H₀/2` and this is the linear-acceleration
//! scheme's bound `ω_c Δt < √12` (ρ = λ(K' H₀) there). On a flexible tyre `H₋₁` is not `−H₀/2`:
//! the stiffness-dominated high modes add a positive (static-like) part and the inertia a
//! negative one; a static compliance in series with the penalty (the residual flexibility)
//! adds to `H₋₁` and raises the bound. Friction is checked the same way with the tread
//! stiffness on the tangential blocks. The unilateral contact is not linear: a point that
//! leaves contact and comes back every other step is a period-2 orbit of its own, and over a
//! bump the step chatters from ρ ≈ 1 (see [`RHO_LIMIT`] for the measurements), so the check
//! refuses ρ ≥ [`RHO_LIMIT`]. Beyond the bound the contact spring chatters (forces of
//! tens of kN over a 1 mm bump, limited only by contact loss). Below it the spring still has
//! a contact resonance near `f_c ≈ √(6ρ)/(2πΔt)` (exact for the mass), non-physical where it
//! lies among the kept modes. `H₋₁` scales about as Δt², so a rate `f_s √(ρ / ρ_safe)` brings
//! ρ to about ρ_safe.

use faer::Mat;

/// The bound the check enforces on ρ: the linear bound 2 holds for a patch that stays in
/// contact; points entering and leaving contact (a bump, a cleat) chatter from about half of
/// it (measured on the default ring over a 1 mm bump at 60 km/h: ρ = 1.11 runs and 1.26
/// chatters at 20 kHz, 0.83 runs and 0.98 chatters at 40 kHz), so the check keeps a margin
/// below that.
pub const RHO_LIMIT: f64 = 0.8;
/// The margin a suggested sample rate aims for.
pub const RHO_SAFE: f64 = 0.4;

/// ρ = 2 · max Re λ(−diag(k) · h₋₁) for the Nyquist compliance `h₋₁`, computed on the similar
/// `−diag(√k) h₋₁ diag(√k)`; 0 when no eigenvalue has a positive real part (a patch that is
/// stiffness-dominated at the Nyquist frequency cannot chatter).
pub fn rho(k: &[f64], h_nyquist: &Mat<f64>) -> f64 {
    let n = k.len();
    if n == 0 {
        return 0.0;
    }
    let s: Vec<f64> = k.iter().map(|v| v.max(0.0).sqrt()).collect();
    let a = Mat::from_fn(n, n, |i, j| -s[i] * h_nyquist[(i, j)] * s[j]);
    let lmax = match a.eigenvalues() {
        Ok(v) => v.iter().map(|z| z.re).fold(0.0, f64::max),
        // Fall back on a bound: the largest row sum.
        Err(_) => (0..n).map(|i| (0..n).map(|j| a[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max),
    };
    2.0 * lmax
}

/// The highest frequency a road sampled every `spacing_m` can put into a tyre rolling at
/// `speed_m_per_s`: its Nyquist wavenumber 1/(2Δs) times the speed, Hz (unbounded at rest).
pub fn road_excitation_limit_hz(speed_m_per_s: f64, spacing_m: f64) -> f64 {
    if spacing_m > 0.0 {
        speed_m_per_s / (2.0 * spacing_m)
    } else {
        f64::INFINITY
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
    fn on_a_free_mass_the_bound_is_the_linear_acceleration_schemes() {
        // A mass m: H₋₁ = −Δt²/(12 m); ρ = k Δt²/(6 m), the bound ρ < 2 is ω Δt < √12.
        let (m, dt, k) = (2.0, 1e-4, 3e7);
        let h = Mat::from_fn(1, 1, |_, _| -dt * dt / (12.0 * m));
        let got = rho(&[k], &h);
        let expected = k * dt * dt / (6.0 * m);
        assert!((got - expected).abs() < 1e-12 * expected, "got {got}, expected {expected}");
        // A static spring in series (compliance c ≥ Δt²/(12 m)) removes the chatter mode.
        let c = dt * dt / (12.0 * m);
        let hs = Mat::from_fn(1, 1, |_, _| -dt * dt / (12.0 * m) + 1.5 * c);
        assert_eq!(rho(&[k], &hs), 0.0);
        // Two uncoupled points: the larger ratio.
        let h2 = Mat::from_fn(2, 2, |i, j| if i == j { [-1e-9, -4e-9][i] } else { 0.0 });
        let got = rho(&[1e8, 1e8], &h2);
        assert!((got - 0.8).abs() < 1e-12, "got {got}, expected 0.8");
    }
}
