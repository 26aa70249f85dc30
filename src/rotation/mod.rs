//! The rotating modal model (paper Eqs. 22–25, Appendix A; DESIGN.md §4), the second stage of
//! the pipeline (modal_base ► **rotation** ► frequency ► contact ► output): the modal base
//! moved to the fixed (Eulerian) frame, where the spin Ω enters as gyroscopic and rotational
//! stiffness matrices.
//!
//! A material point passing the spatial angle β has the fixed-frame displacement u₁(β, t);
//! its acceleration is (∂/∂t + Ω ∂/∂β)² u₁. With `u₁ = Φ η` and `G = ∂/∂θ` along each node's
//! circumferential line (of each Cartesian component), projecting on Φᵀ M gives
//!
//! ```text
//! η̈ + (2ΩP₁ + D) η̇ + (Ω²S₂ + Ω D P₁ + V) η = Φᵀ f,
//! P₁ = ΦᵀMGΦ (skew: gyroscopic/Coriolis), S₂ = −(GΦ)ᵀM(GΦ) (symmetric ≤ 0: centrifugal),
//! ```
//!
//! with `D = D_mod` the diagonal modal damping and `V = diag(ω_k²)`. The term `Ω D P₁`
//! (damping of the material strain rate) makes the stiffness non-symmetric: it is the
//! rolling-resistance mechanism.
//!
//! **Departure from the paper.** The paper's Eqs. 23–24 use `G_paper = Ĵ + ∂/∂θ`,
//! `Ĵ u = (u_y, −u_x, 0)` per node, which is ∂/∂θ of *co-rotating polar* components: it drops
//! the Coriolis and centrifugal accelerations of the fixed-frame description. The default
//! here is `G` ([`Formulation::Inertial`]); `Paper` reproduces the paper's figures. On a free
//! ring, `G` leaves a uniform sideways shift in equilibrium and splits bending pair n to
//! `ω_n ± nΩ(n² − 1)/(n² + 1)` (Bryan's precession); `G_paper` gives `ω_n ± nΩ`.
//!
//! State space: `x = [η; η̇]`, `A = [[0, I], [−K(Ω), −C(Ω)]]` with `C = 2ΩP₁ + D`,
//! `K = V + Ω²S₂ + ΩDP₁`; its eigenvalues are the rolling tyre's natural frequencies.

mod campbell;
pub mod derivative;
mod operators;
mod state_space;

pub use campbell::{campbell, CampbellDiagram, CampbellPoint, Direction};
pub use derivative::DerivativeMethod;
pub use operators::{Formulation, OperatorDiagnostics, RotationOperators};
pub use state_space::{ModalMatrices, RotatingModel, StateEigen};

/// Errors of the rotation stage.
#[derive(Debug, thiserror::Error)]
pub enum RotationError {
    #[error("modal base '{name}', line {line}: {message}")]
    Line { name: String, line: usize, message: String },
    #[error("the eigen-solve of the state matrix failed at Ω = {omega_rad_per_s} rad/s")]
    Eigen { omega_rad_per_s: f64 },
    #[error("{0}")]
    Invalid(String),
}

impl RotationError {
    /// True for numerical failures (exit code 1).
    pub fn is_numerical(&self) -> bool {
        matches!(self, RotationError::Eigen { .. })
    }
}
