//! Contact along the road normal (DESIGN.md §7a).
//!
//! **Geometric approximation.** Point i (fixed in e1 at `P_i = (X_i, Y_i, Z_i)`, displaced by
//! `u_i`) meets the road at the road coordinate of its undeformed position,
//! `s_i = s₀ + v t + X_i`. There the road is replaced by its tangent plane: height `h_i` (the
//! footprint average or envelope, as for the vertical contact) and normal
//!
//! ```text
//! n_i = (−a, 1, −b) / √(1 + a² + b²),   a = ∂h/∂s, b = ∂h/∂z,
//! ```
//!
//! the slopes of the *footprint-smoothed* surface (central differences over the point's
//! footprint, half-length ℓ and half-width w: `a = (h(s+ℓ) − h(s−ℓ))/2ℓ`), so that a cleat edge
//! narrower than the footprint turns the normal gradually instead of flipping it. The overlap
//! along the normal is the distance from the point to that plane,
//!
//! ```text
//! δ_i = (h_i − h_hub − Y_i) n_y − n_i · u_i ,
//! ```
//!
//! and the force `F_n n_i` acts on the tyre. Limits: the plane is taken where the *undeformed*
//! point is (a tangential displacement u_x moves the touch point by u_x, an error of order
//! `u_x · ∂²h/∂s²`); one plane per point (a point straddling a sharp edge sees the smoothed
//! edge, not two faces); and the normal is that of the road, not of the tread (the tread's
//! own normal does not enter). On a level road `n = e_y` and this is exactly the vertical
//! contact. A model without lateral DOFs (a ring) drops the normal's lateral component.
//!
//! **Tangents.** `t₁` = e_x projected on the tangent plane (longitudinal), `t₂ = t₁ × n`
//! (lateral, ≈ +z). The friction law ([`super::friction`]) acts along them.
//!
//! **Compliance blocks.** With the forces in Cartesian blocks `[F_y; F_x; F_z]` (Nc each), the
//! instantaneous compliance H₀ has 3 × 3 blocks per pair of points; the normal problem uses
//! `N_ij = n_iᵀ H₀[i, j] n_j`, the friction `T_(c,i),(e,j) = t_icᵀ H₀[i, j] t_je`, and the
//! two couple through `n_iᵀ H₀[i, j] t_je` and `t_icᵀ H₀[i, j] n_j` (built in
//! `contact/projection.rs`).

use crate::road::{FootprintMode, Road};

/// Direction block of each e1 component (x, y, z) in the force vector `[F_y; F_x; F_z]`.
pub const BLOCK: [usize; 3] = [1, 0, 2];

/// The road's normal and tangents at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub n: [f64; 3],
    pub t: [[f64; 3]; 2],
}

impl Frame {
    /// The level road's frame: n = e_y, t₁ = e_x, t₂ = e_z.
    pub const LEVEL: Frame = Frame { n: [0.0, 1.0, 0.0], t: [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]] };

    /// The frame of a road with slopes `a = ∂h/∂s`, `b = ∂h/∂z` (b ignored without lateral DOFs).
    pub fn from_slopes(a: f64, b: f64, lateral: bool) -> Frame {
        let b = if lateral { b } else { 0.0 };
        if a == 0.0 && b == 0.0 {
            return Frame::LEVEL;
        }
        let len = (1.0 + a * a + b * b).sqrt();
        let n = [-a / len, 1.0 / len, -b / len];
        // t₁ = e_x − (e_x·n) n, normalised.
        let mut t1 = [1.0 - n[0] * n[0], -n[0] * n[1], -n[0] * n[2]];
        let l1 = (t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]).sqrt();
        for v in &mut t1 {
            *v /= l1;
        }
        // t₂ = t₁ × n.
        let t2 = [t1[1] * n[2] - t1[2] * n[1], t1[2] * n[0] - t1[0] * n[2], t1[0] * n[1] - t1[1] * n[0]];
        Frame { n, t: [t1, t2] }
    }
}

/// The slopes `(∂h/∂s, ∂h/∂z)` of the footprint-smoothed road at `(s, z)`: central differences
/// over half-length `hl` and half-width `hw` (the lateral slope only on a 3D road).
#[allow(clippy::too_many_arguments)]
pub fn smoothed_slopes(road: &Road, s: f64, z: f64, hl: f64, hw: f64, fhl: f64, fhw: f64, mode: FootprintMode) -> (f64, f64) {
    let h = |s: f64, z: f64| road.footprint_height_m(s, z, fhl, fhw, mode);
    let a = (h(s + hl, z) - h(s - hl, z)) / (2.0 * hl);
    let b = if road.is_3d() && hw > 0.0 { (h(s, z + hw) - h(s, z - hw)) / (2.0 * hw) } else { 0.0 };
    (a, b)
}
