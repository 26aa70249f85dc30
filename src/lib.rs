//! # rolltyre — rolling tyres on rough roads, the modal way
//!
//! `rolltyre` takes the natural frequencies, mode shapes and mass matrix of a deformed,
//! non-rotating tyre, transforms them to the fixed (Eulerian) frame where rotation enters as
//! gyroscopic and rotational-stiffness matrices, and rolls the tyre over a road in the time
//! domain. The data flow, one way only:
//!
//! ```text
//! modal_base ──► rotation ──► frequency ──► contact ──► output
//!  (FE modes)    (P(Ω),S(Ω),   (H(ω,Ω),      (road,       (hub wrench,
//!                 A(Ω))         g_ij(t))      penalty)     CSV, plots)
//!                                ▲
//!                      road ─────┘ (heights under the contact points)
//! ```
//!
//! [`scenario`] sits on top: it loads the model and the road a scenario names and hands the
//! contact stage immutable inputs; [`wheel`] holds the rim's spin (`[wheel]`).
//!
//! ## Conventions (stated once, pinned by tests)
//!
//! * **Units.** SI inside (m, s, N, kg, rad, rad/s). Public names at the edges carry a unit
//!   suffix (`speed_m_per_s`, `frequency_hz`); conversions live in [`units`] and nowhere else.
//! * **Model frame e1** (the hub frame): translates with the hub, does not rotate.
//!   `x` forward (direction of travel), `y` up, `z = x × y` along the axle to the tyre's right.
//!   Material angles θ are measured about `+z` from `+x` (so the contact point of a ring is at
//!   θ = −π/2).
//! * **Spin.** Ω is the signed angular velocity about `+z`. Rolling forward at `v > 0` with
//!   rolling radius `r` gives `Ω = −v / r` ([`units::spin_rad_per_s`]). Material at the bottom
//!   moves backwards, so the *downstream* side of the contact patch (where material goes) is
//!   the trailing side, `x < 0`.
//! * **Eulerian derivative.** `G = ∂/∂θ` of each *Cartesian* component along a node's
//!   circumferential line (DESIGN.md §4, the default). The paper's `G_paper = Ĵ + ∂/∂θ`
//!   with `Ĵ u = (u_y, −u_x, 0)` is available as [`rotation::Formulation::Paper`]; it drops
//!   Coriolis and centrifugal accelerations and is kept only to reproduce the paper's figures.
//! * **Modal equation** (paper Eq. 25, with the default G):
//!   `η̈ + (2ΩP₁ + D) η̇ + (Ω²S₂ + ΩDP₁ + V) η = Φᵀ f`,
//!   `P₁ = ΦᵀMGΦ` (skew), `S₂ = −(GΦ)ᵀM(GΦ)` (symmetric, ≤ 0), `V = diag(ω_k²)`.
//! * **Fourier transforms.** Time → frequency `X(ω) = ∫ x(t) e^{−iωt} dt`; a harmonic
//!   response is `u(t) = Re(H(ω) F e^{iωt})`. Discrete transforms are unnormalised forward
//!   and `1/N` inverse, as in RustFFT.
//! * **Contact.** Penetration (overlap) `δ > 0` means the road is inside the tyre; the
//!   penalty force pushes the tyre up (+y) and is ≥ 0.
//! * **Output wrench.** ISO 8855 vehicle axes (X forward, Y left, Z up), the force and moment
//!   that the tyre exerts on the hub: `X = x`, `Y = −z`, `Z = y` ([`units::e1_to_iso8855`]).
#![allow(non_snake_case)]
#![allow(clippy::needless_range_loop)]

pub mod api;
pub mod cli;
pub mod contact;
pub mod cpu;
pub mod error;
pub mod files;
pub mod frequency;
pub mod interrupt;
pub mod linalg;
pub mod modal_base;
pub mod output;
pub mod road;
pub mod rotation;
pub mod scenario;
pub mod sweep;
pub mod units;
pub mod wheel;

pub use error::Error;
