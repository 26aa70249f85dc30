//! Contact points: tread candidates within an angular window around the bottom of the tyre.
//!
//! On a ring the candidates form one row along x. On a 3D base (a revolved section) they form
//! a 2D patch: circumferential positions × lateral positions on the tread; points are sorted
//! by x (trailing side first), then z, and the footprint length is the circumferential spacing
//! of the distinct x positions (not the spacing of the sorted list).
//!
//! [`ContactPoints::patch`] picks an exact `n_circ × n_lat` patch instead of a window (the
//! scenario's `contact.patch = [40, 10]`), for graded meshes (`fe torus --refine-…`).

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

/// Every node's unit outward normal from the contact candidates (zero where a node is none).
fn unit_normals(base: &ModalBase) -> Vec<[f64; 3]> {
    let mut normal = vec![[0.0; 3]; base.nodes.len()];
    for c in &base.contact {
        let len = (c.normal[0] * c.normal[0] + c.normal[1] * c.normal[1] + c.normal[2] * c.normal[2]).sqrt();
        if len > 0.0 {
            normal[c.node] = [c.normal[0] / len, c.normal[1] / len, c.normal[2] / len];
        }
    }
    normal
}

/// The y component of the unit outward normal `n` (the weight of a radial DOF in the vertical
/// displacement); `None` for a zero normal.
fn normal_y(n: &[f64; 3]) -> Option<f64> {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    (len != 0.0).then(|| n[1] / len)
}

impl ContactPoints {
    /// Candidates whose outward normal lies within `half_width_rad` of straight down (−y).
    pub fn window(base: &ModalBase, half_width_rad: f64) -> Result<ContactPoints, ContactError> {
        let cos_lim = half_width_rad.cos();
        let mut sel: Vec<(f64, usize, f64)> = Vec::new(); // (x, node, y-weight of a radial DOF)
        for c in &base.contact {
            let Some(ny) = normal_y(&c.normal) else { continue };
            if -ny < cos_lim - 1e-12 {
                continue;
            }
            sel.push((base.nodes[c.node][0], c.node, ny));
        }
        if sel.is_empty() {
            return Err(ContactError::invalid(format!(
                "no contact candidates of '{}' within ±{:.1}° of the bottom",
                base.name,
                half_width_rad.to_degrees()
            )));
        }
        Self::from_selection(base, sel)
    }

    /// An `n_circ × n_lat` patch of a 3D base: the `n_lat` full tread lines (those with the
    /// most nodes: on a C3D20R revolve the lines through element corners, which carry a node at
    /// every circumferential grid point) nearest the tread centre (the lateral position of the
    /// lowest candidate), and on each the `n_circ` nodes nearest the bottom (θ = −90° in the
    /// undeformed mesh; a tie goes to the leading side, x > 0). Refused when the base has fewer such lines or nodes, or when a line's
    /// chosen nodes do not sit at the same angles as the others' (no rectangular patch).
    pub fn patch(base: &ModalBase, n_circ: usize, n_lat: usize) -> Result<ContactPoints, ContactError> {
        use std::f64::consts::PI;
        let bad = |m: String| ContactError::invalid(format!("contact patch {n_circ} × {n_lat} of '{}': {m}", base.name));
        if n_circ == 0 || n_lat == 0 {
            return Err(bad("both counts must be ≥ 1".into()));
        }
        let mut normal = vec![None; base.nodes.len()];
        for c in &base.contact {
            normal[c.node] = Some(c.normal);
        }
        // Tread lines: lines whose nodes are all contact candidates.
        let tread: Vec<&crate::modal_base::CircLine> =
            base.lines.iter().filter(|l| l.nodes.iter().all(|&n| normal[n].is_some())).collect();
        let full = tread.iter().map(|l| l.nodes.len()).max().ok_or_else(|| bad("the base has no tread lines".into()))?;
        let mut rows: Vec<&crate::modal_base::CircLine> = tread.into_iter().filter(|l| l.nodes.len() == full).collect();
        if rows.len() < n_lat {
            return Err(bad(format!("only {} full tread lines", rows.len())));
        }
        if full < n_circ {
            return Err(bad(format!("the tread lines have only {full} nodes")));
        }
        let zc = base
            .contact
            .iter()
            .min_by(|a, b| base.nodes_undeformed[a.node][1].partial_cmp(&base.nodes_undeformed[b.node][1]).unwrap())
            .map(|c| base.nodes_undeformed[c.node][2])
            .unwrap();
        let zl = |l: &crate::modal_base::CircLine| base.nodes_undeformed[l.nodes[0]][2];
        rows.sort_by(|a, b| (zl(a) - zc).abs().partial_cmp(&(zl(b) - zc).abs()).unwrap().then(zl(a).partial_cmp(&zl(b)).unwrap()));
        // Angle from the bottom, in (−π, π].
        let rel = |t: f64| (t + 1.5 * PI).rem_euclid(2.0 * PI) - PI;
        let dist = |t: f64| rel(t).abs();
        let mut sel = Vec::with_capacity(n_circ * n_lat);
        let mut angles: Option<Vec<f64>> = None;
        for l in rows.iter().take(n_lat) {
            let mut idx: Vec<usize> = (0..l.nodes.len()).collect();
            // Nearest first; a tie (an even count about a node at the bottom) goes to the
            // leading side (θ > −90°, x > 0).
            idx.sort_by(|&a, &b| {
                let (da, db) = (dist(l.theta_rad[a]), dist(l.theta_rad[b]));
                if (da - db).abs() <= 1e-9 {
                    rel(l.theta_rad[b]).partial_cmp(&rel(l.theta_rad[a])).unwrap()
                } else {
                    da.partial_cmp(&db).unwrap()
                }
            });
            let mut chosen: Vec<usize> = idx[..n_circ].to_vec();
            chosen.sort_by(|&a, &b| rel(l.theta_rad[a]).partial_cmp(&rel(l.theta_rad[b])).unwrap());
            let th: Vec<f64> = chosen.iter().map(|&q| l.theta_rad[q]).collect();
            match &angles {
                None => angles = Some(th),
                Some(a) => {
                    if a.iter().zip(&th).any(|(x, y)| (x - y).abs() > 1e-9) {
                        return Err(bad("the tread lines' nodes are not at the same angles".into()));
                    }
                }
            }
            for q in chosen {
                let node = l.nodes[q];
                sel.push((base.nodes[node][0], node, normal[node].as_ref().and_then(normal_y).unwrap_or(0.0)));
            }
        }
        Self::from_selection(base, sel)
    }

    /// Sort the selected candidates `(x, node, n_y)` and build their modal rows.
    fn from_selection(base: &ModalBase, mut sel: Vec<(f64, usize, f64)>) -> Result<ContactPoints, ContactError> {
        let map = base.dof_map();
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
                return Err(ContactError::invalid(format!(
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

    /// Displacement rows along e1's x, y, z (each Nc × m) of the points: the Cartesian DOFs,
    /// or for a scalar radial DOF `w` along the candidate's outward normal `e_r`, `u = w e_r`.
    /// The y rows equal [`ContactPoints::rows`].
    pub fn cartesian_rows(&self, base: &ModalBase) -> [Mat<f64>; 3] {
        let map = base.dof_map();
        let m = base.n_modes();
        let nc = self.len();
        let normal = unit_normals(base);
        let mut out = [Mat::<f64>::zeros(nc, m), self.rows.clone(), Mat::<f64>::zeros(nc, m)];
        for (i, &node) in self.nodes.iter().enumerate() {
            for (d, kind) in [(0usize, DofKind::Ux), (2, DofKind::Uz)] {
                let row = map[node][kind.code() as usize];
                let (r, w) = match row {
                    Some(r) => (Some(r), 1.0),
                    None => (map[node][DofKind::Radial.code() as usize], normal[node][d]),
                };
                if let Some(r) = r {
                    for k in 0..m {
                        out[d][(i, k)] = w * base.phi[(r, k)];
                    }
                }
            }
        }
        out
    }

    /// The points' Cartesian ∂u/∂θ per unit modal coordinate (x, y, z; Nc × m each): the
    /// circumferential derivative at fixed Cartesian components, the material rate of a
    /// steady Eulerian field, from the model's own derivative `G Φ` (`g_phi`, ndof × m;
    /// `paper`: that G carries Ĵ, taken off again). A radial scalar DOF `w n` contributes
    /// `(∂w/∂θ) n + w ẑ × n` (its normal turns with the material).
    pub fn cartesian_derivative_rows(&self, base: &ModalBase, g_phi: &Mat<f64>, paper: bool) -> [Mat<f64>; 3] {
        let map = base.dof_map();
        let m = base.n_modes();
        let nc = self.len();
        let normal = unit_normals(base);
        let mut out = [Mat::<f64>::zeros(nc, m), Mat::<f64>::zeros(nc, m), Mat::<f64>::zeros(nc, m)];
        for (i, &node) in self.nodes.iter().enumerate() {
            let row = |k: DofKind| map[node][k.code() as usize];
            let cart = [row(DofKind::Ux), row(DofKind::Uy), row(DofKind::Uz)];
            let n = normal[node];
            let turn = [-n[1], n[0], 0.0];
            for a in 0..3 {
                if let Some(r) = cart[a] {
                    for k in 0..m {
                        out[a][(i, k)] = g_phi[(r, k)];
                    }
                } else if let Some(r) = row(DofKind::Radial) {
                    for k in 0..m {
                        out[a][(i, k)] = n[a] * g_phi[(r, k)] + turn[a] * base.phi[(r, k)];
                    }
                }
            }
            if paper {
                // G u = ∂u/∂θ + Ĵ u with Ĵ u = (u_y, −u_x, 0) on Cartesian pairs.
                if let (Some(rx), Some(ry)) = (cart[0], cart[1]) {
                    for k in 0..m {
                        out[0][(i, k)] -= base.phi[(ry, k)];
                        out[1][(i, k)] += base.phi[(rx, k)];
                    }
                }
            }
        }
        out
    }

    /// Whether any point has a lateral (z) displacement.
    pub fn has_lateral_dofs(&self, base: &ModalBase) -> bool {
        let map = base.dof_map();
        self.nodes.iter().any(|&n| map[n][DofKind::Uz.code() as usize].is_some())
    }

    /// Each point's material angle θ (undeformed revolve, about +z from +x) and its tread line
    /// (points of one lateral position share a line), for transport through the patch.
    pub fn angles_and_lines(&self, base: &ModalBase) -> (Vec<f64>, Vec<usize>) {
        let theta: Vec<f64> = self.nodes.iter().map(|&n| base.node_theta(n)).collect();
        let tol = 1e-6 * base.rolling_radius_m.max(1e-3);
        let mut zs: Vec<f64> = self.nodes.iter().map(|&n| base.nodes_undeformed[n][2]).collect();
        zs.sort_by(|a, b| a.total_cmp(b));
        zs.dedup_by(|a, b| (*a - *b).abs() <= tol);
        let line = self.nodes.iter().map(|&n| zs.iter().position(|z| (z - base.nodes_undeformed[n][2]).abs() <= tol).unwrap_or(0)).collect();
        (theta, line)
    }

    /// Tributary area of each point, m²: along its tread line half the arc (material angle ×
    /// radius of the undeformed revolve) to each neighbour (one full spacing at the ends),
    /// across the lines half the distance to each neighbouring line; a single line (a ring)
    /// has the width `single_line_width_m`.
    pub fn tributary_areas(&self, base: &ModalBase, single_line_width_m: f64) -> Vec<f64> {
        let (theta, line) = self.angles_and_lines(base);
        let rho: Vec<f64> = self.nodes.iter().map(|&n| base.nodes_undeformed[n][0].hypot(base.nodes_undeformed[n][1])).collect();
        let nl = line.iter().copied().max().map(|v| v + 1).unwrap_or(0);
        // Lateral widths of the lines from their mean z.
        let mut zl = vec![(0.0, 0usize); nl];
        for (i, &l) in line.iter().enumerate() {
            zl[l].0 += self.z_m[i];
            zl[l].1 += 1;
        }
        let zc: Vec<f64> = zl.iter().map(|(s, n)| s / (*n).max(1) as f64).collect();
        let mut order: Vec<usize> = (0..nl).collect();
        order.sort_by(|&a, &b| zc[a].total_cmp(&zc[b]));
        let mut width = vec![single_line_width_m; nl];
        if nl > 1 {
            for (p, &l) in order.iter().enumerate() {
                let lo = if p > 0 { zc[l] - zc[order[p - 1]] } else { zc[order[1]] - zc[order[0]] };
                let hi = if p + 1 < nl { zc[order[p + 1]] - zc[l] } else { zc[l] - zc[order[p - 1]] };
                width[l] = 0.5 * (lo + hi);
            }
        }
        let mut area = vec![0.0; self.len()];
        for l in 0..nl {
            let mut pts: Vec<usize> = (0..self.len()).filter(|&i| line[i] == l).collect();
            pts.sort_by(|&a, &b| theta[a].total_cmp(&theta[b]));
            let np = pts.len();
            for (p, &i) in pts.iter().enumerate() {
                let len = if np == 1 {
                    self.spacing_m
                } else {
                    let arc = |a: usize, b: usize| (theta[b] - theta[a]) * 0.5 * (rho[a] + rho[b]);
                    let lo = if p > 0 { arc(pts[p - 1], i) } else { arc(pts[0], pts[1]) };
                    let hi = if p + 1 < np { arc(i, pts[p + 1]) } else { arc(pts[p - 1], i) };
                    0.5 * (lo + hi)
                };
                area[i] = len * width[l];
            }
        }
        area
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}
