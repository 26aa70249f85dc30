//! Rolling over a road in the time domain (DESIGN.md §7–§8), the fourth stage of the pipeline
//! (modal_base ► rotation ► frequency ► **contact** ► output): penalty contact at the tread's
//! contact points, `F_i = k_p max(0, δ_i)^γ` with the overlap δ_i of road and tyre, implicit
//! in the current force through `u = r + H₀ F`, driving the rotating modal model. A run hands
//! the output stage its [`result::RunResult`].
//!
//! Files: `prepare` (checks and building, before any step: [`simulate::Simulation::new`]
//! takes the scenario and the loaded [`ContactInputs`]), `stepper` (the state and scratch of
//! a running simulation, one `step`), `guards` (non-finite and diverging states caught with
//! the time), `residual` (the truncated modes' static compliance), `simulate` (the run loop
//! and its outputs). File I/O belongs to the `scenario` stage above.
//!
//! Stages of one run ([`simulate::Simulation`] holds what they need, [`stepper::Stepper`] the
//! state and scratch buffers):
//!
//! 1. **Contact points** ([`ContactPoints`]): the candidates within an angular window around
//!    the bottom of the tyre, fixed in the Eulerian frame e1. Each measures and is loaded along
//!    +y (the road normal of a level road; small-slope approximation).
//! 2. **Static preload** ([`preload`]): the hub height for the target load from the static
//!    problem `u = H(0, Ω) F` (centrifugal softening included), or the forces at a given height.
//! 3. **Step** n → n+1: road coordinate of point i `s_i = s₀ + v t + X_i` (the road moves
//!    backwards under the tyre), height `y_road(s_i, z_i)` averaged or enveloped over the
//!    point's footprint, overlap `δ_i = y_road − h_hub − (Y_i + u_i)`, penalty
//!    `F_i = k_p max(0, δ_i)^γ`. With `u = r + H₀ F` (`r` all the history, `H₀` the
//!    instantaneous compliance of the first-order hold), `F = p(g − H₀ F)` is solved by Newton
//!    on the active set ([`newton`]).
//! 4. **Modal path** ([`foh`]): the state space diagonalised once, each complex mode advanced
//!    exactly for piecewise-linear forces: `z ← e^{λΔt} z + β₀ V⁻¹B F_n + β₁ V⁻¹B F_{n+1}`.
//!    **Green path**: `r_n = Σ_{j≥1} h_j (F_{n−j} − F_s) + (H_s − h₀) F_s` from the patch's
//!    discrete Green's functions ([`crate::frequency::GreenFunctions`]), the history convolved
//!    by partitioned overlap-save ([`history`]); the forces then drive the same modal state
//!    for the full response.
//! 5. **Hub wrench**: the rim (foundation) reactions `R η + Ω² R_G1 η + (β_R R + α_R Γ)(η̇ + Ω P_d η)`
//!    (stiffness, centrifugal prestress, and the rim's share of the material damping on the
//!    body-frame rate: `β_R K` in the foundation, `α_R M` as dashpots to the rim), and the
//!    momentum balance `Σ F − Γᵀη̈` (force of the tyre on the hub; all damping is internal),
//!    DESIGN.md §8. `hub_force = "auto"` takes the rim reactions on the rings and the momentum
//!    balance on 3D bases, where it is exact at rest for any truncation and needs no K (the
//!    rim reactions of a truncated base miss the truncated modes' static part).

pub mod budget;
pub mod coupled_foh;
pub mod foh;
pub mod friction;
pub mod general;
pub mod guards;
pub mod history;
pub mod hub;
pub mod hub_green;
pub mod law;
pub mod loaded;
pub mod newton;
pub mod normal;
pub mod patch_edge;
mod points;
pub mod preload;
mod projection;
mod prepare;
pub mod reach;
pub mod residual;
pub mod result;
pub mod simulate;
pub mod stability;
pub mod stepper;

pub use law::PenaltyLaw;
pub use prepare::SharedModel;
pub use points::ContactPoints;

/// What the contact stage is handed, loaded (by `crate::scenario::load_inputs`): the modal
/// base and the road.
#[derive(Debug, Clone)]
pub struct ContactInputs {
    pub base: crate::modal_base::ModalBase,
    pub road: crate::road::Road,
}

/// Errors of the contact stage.
#[derive(Debug, thiserror::Error)]
pub enum ContactError {
    /// A scenario's own errors (its file, a field, an invalid combination), met while the
    /// contact stage reads it, keep their wording.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::params::ScenarioError),
    #[error("t = {t_s:.6} s (step {step}): the contact Newton solve did not converge in {iterations} iterations (worst residual {residual_n:.3e} N)")]
    NoConvergence { t_s: f64, step: usize, iterations: usize, residual_n: f64 },
    #[error("t = {t_s:.6} s (step {step}): non-finite {quantity}; the run stopped there")]
    NonFinite { t_s: f64, step: usize, quantity: &'static str },
    #[error("t = {t_s:.6} s (step {step}): {quantity} {value:.3e} m at contact point {point} exceeds {limit:.3} m (the point's depth below the hub): the state is unphysical (diverging, or an obstacle taller than the tyre can take); the run stopped there")]
    Diverged { t_s: f64, step: usize, quantity: &'static str, point: usize, value: f64, limit: f64 },
    #[error("{0}")]
    Numerical(String),
}

impl ContactError {
    /// A scenario field's error: `path: field 'field': message`.
    pub fn field(path: &std::path::Path, field: &str, message: String) -> ContactError {
        crate::scenario::params::ScenarioError::Field { path: path.to_path_buf(), field: field.into(), message }.into()
    }

    /// An invalid input that no single field names.
    pub fn invalid(message: String) -> ContactError {
        crate::scenario::params::ScenarioError::Invalid(message).into()
    }
}

impl ContactError {
    /// True for numerical failures (exit code 1).
    pub fn is_numerical(&self) -> bool {
        matches!(
            self,
            ContactError::NoConvergence { .. } | ContactError::NonFinite { .. } | ContactError::Diverged { .. } | ContactError::Numerical(_)
        )
    }
}
