//! Frequency domain, the third stage of the pipeline (modal_base ► rotation ► **frequency** ►
//! contact ► output): receptance `H(ω, Ω) = Φ_r Z(ω)⁻¹ Φ_cᵀ`, dispersion maps and the Green's
//! functions of the contact patch (paper Eqs. 27–28, Sec. 3.3, Figs. 4–7; DESIGN.md §5–§6).
//!
//! Stages, each in its own file:
//!
//! 1. [`probe`]: response and excitation *probes* — a DOF, or a unit direction at a node
//!    (radial, tangential, lateral, x, y, z) as a combination of the node's DOFs — and the rows
//!    `Φ_r`, `Φ_c` of the mode shapes they see.
//! 2. [`receptance`]: `H(ω, Ω) = Φ_r Z(ω)⁻¹ Φ_cᵀ`, `Z(ω) = −ω²I + iωC(Ω) + K(Ω)` (Eq. 27),
//!    two ways: a complex LU solve per frequency ([`DirectReceptance`], the slow oracle) and the
//!    pole–residue sum from one eigen-decomposition of the state matrix ([`Poles`] →
//!    [`PoleResidue`]), `H(ω) = Σ_k (C v_k)(w_kᵀ B) / (iω − λ_k)`. Both are planned once per
//!    speed and sweep frequencies in parallel (rayon), each frequency computed independently
//!    and sequentially inside, so results do not depend on the number of threads.
//! 3. [`dispersion`]: spatial FFT of the radial FRFs along a circumferential line, upstream and
//!    downstream halves separately (Fig. 4), with the Kim–Bolton shift `f ± nΩ/2π` (Eq. 1).
//! 4. [`green`]: discrete first-order-hold Green's functions `h_j` of the contact patch
//!    (DESIGN.md §6), from an inverse real FFT and exactly from the poles.
//!
//! Conventions are the crate's (see the crate docs): `u(t) = Re(H F e^{iωt})`, forward travel
//! has `Ω < 0`, and *downstream* is the side material moves to (decreasing θ from the contact
//! point when `Ω < 0`, the trailing side `x < 0`).

pub mod dispersion;
pub mod green;
pub mod probe;
pub mod receptance;

pub use dispersion::{dispersion_map, DispersionMap, Side};
pub use green::{GreenFunctions, GreenInfo, IfftOptions, Patch};
pub use probe::{contact_node, parse_probe_spec, probe_rows, Direction, Probe};
pub use receptance::{point_admittance, DirectReceptance, Foh, Method, PoleResidue, Poles};

/// Errors of the frequency-domain stage.
#[derive(Debug, thiserror::Error)]
pub enum FrequencyError {
    /// A probe that the modal base cannot provide (bad input).
    #[error("node {node}: {message}")]
    Probe { node: usize, message: String },
    /// Other bad input (empty patch, non-uniform line, bad tolerance, …).
    #[error("{0}")]
    Invalid(String),
    /// Z(ω) singular (an undamped resonance hit exactly, or a rigid mode at ω = 0).
    #[error("the dynamic stiffness Z(ω) is singular or gave non-finite values at {frequency_hz} Hz (Ω = {omega_rad_per_s} rad/s): an undamped resonance or a rigid mode at 0 Hz")]
    Singular { frequency_hz: f64, omega_rad_per_s: f64 },
    /// The state matrix is not diagonalisable to working accuracy.
    #[error("the state matrix at Ω = {omega_rad_per_s} rad/s is not diagonalisable to working accuracy (eigen residual {residual:.2e}, ‖V V⁻¹ − I‖ = {inverse_residual:.2e}): rigid modes without damping give Jordan blocks; use the direct method")]
    Defective { omega_rad_per_s: f64, residual: f64, inverse_residual: f64 },
    /// The slowest pole does not decay: no finite Green's-function length.
    #[error("the slowest pole at Ω = {omega_rad_per_s} rad/s decays at {decay_per_s:.3e} 1/s: Green's functions need every mode damped (set --damping)")]
    NotDecaying { omega_rad_per_s: f64, decay_per_s: f64 },
    /// An eigen-solve failed.
    #[error(transparent)]
    Rotation(#[from] crate::rotation::RotationError),
    /// The IFFT Green's functions fail their own check against the exact pole–residue ones.
    #[error("the Green's functions are off their exact pole–residue values by {error_rel:.3e} of the peak, above the limit {tol:.0e}: the step Δt = {dt_s:e} s is too coarse for the model's modes (raise --sample-rate-hz or --oversample); nothing written")]
    Inaccurate { error_rel: f64, tol: f64, dt_s: f64 },
}

/// Largest max |h_IFFT − h_exact| / peak |h| that `rolltyre green` accepts (its defaults give
/// about 1e-7; a plain IFFT at the loop's rate, 3e-3).
pub const GREEN_CHECK_TOL: f64 = 1e-2;

impl FrequencyError {
    /// True for numerical failures (exit code 1), false for bad input (exit code 2).
    pub fn is_numerical(&self) -> bool {
        match self {
            FrequencyError::Singular { .. } | FrequencyError::Defective { .. } | FrequencyError::Inaccurate { .. } => true,
            FrequencyError::Rotation(e) => e.is_numerical(),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests;
