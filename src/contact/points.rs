//! Contact points: tread candidates within an angular window around the bottom of the tyre.
//!
//! On a ring the candidates form one row along x. On a 3D base (a revolved section) they form
//! a 2D patch: circumferential positions × lateral positions on the tread; points are sorted
//! by x (trailing side first), then z, and the footprint length is the circumferential spacing
//! of the distinct x positions (not the spacing of the sorted list).

use super::ContactError;
use crate::modal_base::{DofKind, ModalBase};
use faer::Mat;

/// The contact points of a run, fixed in e1, sorted by x (trailing side first).
#[derive(Debug, Clone)]
pub struct ContactPoints {
    pub nodes: Vec<usize>,
    /// Deformed coordinates X_i, Y_i, Z_i in e1, m.
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    /// Spacing along x between neighbouring circumferential positions, m (footprint length).
    pub spacing_m: f64,
    /// Number of distinct lateral (z) positions: 1 on a ring, the tread rows on a 3D base.
    pub lateral_rows: usize,
    /// `rows[(i, k)]`: vertical (+y) displacement of point i per unit modal coordinate k.
    pub rows: Mat<f64>,
    /// The DOF row of point i's vertical displacement: (row of `phi`, weight), so that
    /// `rows[(i, k)] = weight · phi[(row, k)]` (the selection `E` of the residual flexibility).
    pub dofs: Vec<(usize, f64)>,
}

impl ContactPoints {
    /// Candidates whose outward normal lies within `half_width_rad` of straight down (−y).
    pub fn window(base: &ModalBase, half_width_rad: f64) -> Result<ContactPoints, ContactError> {
        let map = base.dof_map();
        let cos_lim = half_width_rad.cos();
        let mut sel: Vec<(f64, usize, f64)> = Vec::new(); // (x, node, y-weight of a radial DOF)
        for c in &base.contact {
            let n = c.normal;
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len == 0.0 || -n[1] / len < cos_lim - 1e-12 {
                continue;
            }
            sel.push((base.nodes[c.node][0], c.node, n[1] / len));
        }
        if sel.is_empty() {
            return Err(ContactError::Invalid(format!(
                "no contact candidates of '{}' within ±{:.1}° of the bottom",
                base.name,
                half_width_rad.to_degrees()
            )));
        }
        // x, then z (the candidates of one circumferential position share x up to rounding).
        // Grouped by the undeformed x (a loaded tyre's deformation moves a column's points
        // by different amounts).
        let tol = 1e-9 * base.rolling_radius_m.max(1e-3);
        let xu = |node: usize| base.nodes_undeformed[node][0];
        sel.sort_by(|a, b| {
            let (za, zb) = (base.nodes[a.1][2], base.nodes[b.1][2]);
            if (xu(a.1) - xu(b.1)).abs() <= tol {
                za.partial_cmp(&zb).unwrap()
            } else {
                xu(a.1).partial_cmp(&xu(b.1)).unwrap()
            }
        });
        let m = base.n_modes();
        let nc = sel.len();
        let mut rows = Mat::<f64>::zeros(nc, m);
        let mut dofs = Vec::with_capacity(nc);
        for (i, &(_, node, ny)) in sel.iter().enumerate() {
            let (coef_row, coef) = if let Some(r) = map[node][DofKind::Uy.code() as usize] {
                (r, 1.0)
            } else if let Some(r) = map[node][DofKind::Radial.code() as usize] {
                // A scalar radial displacement w along the outward normal e_r has u_y = w n_y.
                (r, ny)
            } else {
                return Err(ContactError::Invalid(format!(
                    "contact node {node} of '{}' has no vertical or radial DOF",
                    base.name
                )));
            };
            for k in 0..m {
                rows[(i, k)] = coef * base.phi[(coef_row, k)];
            }
            dofs.push((coef_row, coef));
        }
        let xs: Vec<f64> = sel.iter().map(|s| s.0).collect();
        let mut distinct_x = 1usize;
        for w in sel.windows(2) {
            if xu(w[1].1) - xu(w[0].1) > tol {
                distinct_x += 1;
            }
        }
        let mut zs: Vec<f64> = sel.iter().map(|s| base.nodes[s.1][2]).collect();
        zs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut lateral_rows = 1usize;
        for w in zs.windows(2) {
            if w[1] - w[0] > 1e-6 * base.rolling_radius_m.max(1e-3) {
                lateral_rows += 1;
            }
        }
        let spacing = if distinct_x > 1 { (xs[nc - 1] - xs[0]) / (distinct_x - 1) as f64 } else { 0.0 };
        Ok(ContactPoints {
            nodes: sel.iter().map(|s| s.1).collect(),
            x_m: xs,
            y_m: sel.iter().map(|s| base.nodes[s.1][1]).collect(),
            z_m: sel.iter().map(|s| base.nodes[s.1][2]).collect(),
            spacing_m: spacing,
            lateral_rows,
            rows,
            dofs,
        })
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}
