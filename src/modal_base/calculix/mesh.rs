//! The tyre's mesh. A cross-section is a quadratic grid in the (r, z) half-plane
//! ([`SectionGrid`]: grid points, materials, the clamped rim band, the tread's contact
//! candidates), built from the torus or from a general layered section; [`graded_circle`]
//! spaces the grid points around the wheel; [`revolve`] turns the grid about the axle into the
//! tyre's nodes and elements, which [`super::deck`] writes.
//!
//! The mesh is a structured revolve of a quadratic cross-section grid about the axle (+z):
//! a section grid point `(r, z)` at circumferential grid index `i` sits at
//! `(r cos θ_i, r sin θ_i, z)`, `θ_i = 2π i / (2 N_c)`, in the model frame e1 (x forward, y up,
//! z the axle), so CalculiX works in e1 directly and θ is the material angle of `src/lib.rs`.
//!
//! Elements are 20-node bricks (C3D20R). Grid index triples `(i, j, k)` — circumferential,
//! along the section, through the thickness — run over `0..2N` per direction; a grid point is a
//! node when at most one of its indices is odd (corners and edge midpoints; no face or body
//! centres). Element local axes are (ξ, η, ζ) = (i, j, k), mirrored in ξ where that is needed
//! for a positive Jacobian, so the inner surface `k = 0` is always face S1 (nodes 1-2-3-4).

use super::params::{check_material, count, positive, Material, SectionParams, TorusParams};
use serde::{Deserialize, Serialize};

/// The quadratic grid of a cross-section in the (r, z) half-plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionGrid {
    pub closed: bool,
    /// Elements along the section and through the thickness.
    pub n_along: usize,
    pub n_thick: usize,
    /// Grid points `[r, z]`, index `j * (2 n_thick + 1) + k`, `j` over the along-grid
    /// (`2 n_along` points when closed, `2 n_along + 1` when open), `k = 0..=2 n_thick`.
    pub points: Vec<[f64; 2]>,
    /// Material (index into `materials`) of element (along `ea`, thick `ek`): `ea * n_thick + ek`.
    pub element_material: Vec<usize>,
    pub materials: Vec<(String, Material)>,
    /// Clamped grid points (rim band).
    pub rim: Vec<bool>,
    /// Outward normal `[n_r, n_z]` of outer-surface grid points that are contact candidates.
    pub tread_normal: Vec<Option<[f64; 2]>>,
}

impl SectionGrid {
    pub fn n_j(&self) -> usize {
        if self.closed {
            2 * self.n_along
        } else {
            2 * self.n_along + 1
        }
    }
    pub fn n_k(&self) -> usize {
        2 * self.n_thick + 1
    }
    pub fn index(&self, j: usize, k: usize) -> usize {
        j * self.n_k() + k
    }
}

impl TorusParams {
    /// Grid angles around the wheel (2 n_circ, corners and midpoints), None when uniform.
    pub fn circumferential_grid(&self) -> Option<Vec<f64>> {
        if self.refine_deg == 0.0 && self.refine_n == 0 {
            return None;
        }
        graded_circle(self.n_circ, -90f64.to_radians(), self.refine_deg.to_radians(), self.refine_n, self.refine_growth).ok()
    }

    /// Section angles ψ of the grid points along the section (2 n_section, from ψ = 0 at the
    /// tread counter-clockwise, or from −section_refine_deg when graded), radians.
    fn section_psi(&self) -> Vec<f64> {
        let na = self.n_section;
        let corners: Vec<f64> = if self.section_refine_n == 0 {
            (0..=na).map(|e| std::f64::consts::TAU * e as f64 / na as f64).collect()
        } else {
            let (p, m) = (self.section_refine_deg.to_radians(), self.section_refine_n);
            let rest = na - m;
            (0..=na)
                .map(|e| {
                    if e <= m {
                        -p + 2.0 * p * e as f64 / m as f64
                    } else {
                        p + (std::f64::consts::TAU - 2.0 * p) * (e - m) as f64 / rest as f64
                    }
                })
                .collect()
        };
        let mut psi = Vec::with_capacity(2 * na);
        for e in 0..na {
            psi.push(corners[e]);
            psi.push(0.5 * (corners[e] + corners[e + 1]));
        }
        psi
    }

    /// The section grid: a circle of centre radius `R − r`, the wall from `r − d` to `r`.
    pub fn section(&self) -> SectionGrid {
        let (na, nt) = (self.n_section, self.n_wall);
        let rc = self.outer_radius_m - self.section_radius_m;
        let rho_in = self.section_radius_m - self.wall_m;
        let nj = 2 * na;
        let nk = 2 * nt + 1;
        let mut points = Vec::with_capacity(nj * nk);
        let mut rim = Vec::with_capacity(nj * nk);
        let mut tread = Vec::with_capacity(nj * nk);
        let eps = 1e-9;
        let psis = self.section_psi();
        for &psi in psis.iter().take(nj) {
            // ψ = 0 at the tread (outermost point), counter-clockwise in (r, z).
            let (s, c) = psi.sin_cos();
            let psi = psi.rem_euclid(std::f64::consts::TAU);
            let dpi = (psi - std::f64::consts::PI).abs().to_degrees();
            let dtread = psi.to_degrees().min(360.0 - psi.to_degrees());
            for k in 0..nk {
                let rho = rho_in + self.wall_m * k as f64 / (nk - 1) as f64;
                points.push([rc + rho * c, rho * s]);
                rim.push(dpi <= self.rim_half_angle_deg + eps);
                tread.push((k == nk - 1 && dtread <= self.tread_half_angle_deg + eps).then_some([c, s]));
            }
        }
        SectionGrid {
            closed: true,
            n_along: na,
            n_thick: nt,
            points,
            element_material: vec![0; na * nt],
            materials: vec![("TREAD".into(), self.material())],
            rim,
            tread_normal: tread,
        }
    }
}

impl SectionParams {
    /// Check the section and build its grid; `Err((field, message))`.
    pub fn grid(&self) -> Result<SectionGrid, (String, String)> {
        let np = self.points.len();
        let nseg = if self.closed { np } else { np.saturating_sub(1) };
        if np < 2 || (self.closed && np < 3) {
            return Err(("points".into(), "needs ≥ 2 vertices (≥ 3 when closed)".into()));
        }
        for (i, p) in self.points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite() && p[0] > 0.0) {
                return Err((format!("points[{i}]"), format!("[r, z] must be finite with r > 0, got {p:?}")));
            }
        }
        count("n_circ", self.n_circ, 6, 2000)?;
        if self.layers.is_empty() {
            return Err(("layers".into(), "needs at least one layer".into()));
        }
        let mut materials: Vec<(String, Material)> = Vec::new();
        for (name, m) in &self.materials {
            check_material(&format!("materials.{name}."), m)?;
            materials.push((name.to_uppercase(), m.clone()));
        }
        let mut layer_mat = Vec::new();
        let mut thick = Vec::new(); // thickness of each element through the wall
        for (li, l) in self.layers.iter().enumerate() {
            positive(&format!("layers[{li}].thickness_m"), l.thickness_m)?;
            count(&format!("layers[{li}].elements"), l.elements, 1, 20)?;
            let mi = self.materials.keys().position(|k| *k == l.material).ok_or_else(|| {
                (format!("layers[{li}].material"), format!("unknown material '{}'", l.material))
            })?;
            for _ in 0..l.elements {
                layer_mat.push(mi);
                thick.push(l.thickness_m / l.elements as f64);
            }
        }
        let nt = thick.len();
        let nk = 2 * nt + 1;
        // Offsets of the grid levels through the thickness.
        let mut level = vec![0.0; nk];
        for e in 0..nt {
            level[2 * e + 1] = level[2 * e] + 0.5 * thick[e];
            level[2 * e + 2] = level[2 * e] + thick[e];
        }
        let seg = |s: usize| {
            let a = self.points[s];
            let b = self.points[(s + 1) % np];
            let (dr, dz) = (b[0] - a[0], b[1] - a[1]);
            let len = (dr * dr + dz * dz).sqrt();
            (len, [dz / len, -dr / len]) // right-hand normal of the direction of travel
        };
        for s in 0..nseg {
            if !(seg(s).0 > 0.0) {
                return Err((format!("points[{s}]"), "repeats the next vertex".into()));
            }
        }
        // Mitred vertex normals.
        let vnormal = |v: usize| -> [f64; 2] {
            let prev = if v > 0 { Some(v - 1) } else if self.closed { Some(nseg - 1) } else { None };
            let next = if v < nseg { Some(v) } else { None };
            match (prev, next) {
                (Some(a), Some(b)) => {
                    let (na, nb) = (seg(a).1, seg(b).1);
                    let m = [na[0] + nb[0], na[1] + nb[1]];
                    let dot = 0.5 * (m[0] * na[0] + m[1] * na[1]);
                    [0.5 * m[0] / dot.max(0.2), 0.5 * m[1] / dot.max(0.2)]
                }
                (Some(a), None) => seg(a).1,
                (None, Some(b)) => seg(b).1,
                (None, None) => [1.0, 0.0],
            }
        };
        let nj = if self.closed { 2 * nseg } else { 2 * nseg + 1 };
        let mut points = Vec::with_capacity(nj * nk);
        let mut normals = Vec::with_capacity(nj);
        for j in 0..nj {
            let (base, n) = if j % 2 == 0 {
                (self.points[j / 2], vnormal(j / 2))
            } else {
                let s = j / 2;
                let a = self.points[s];
                let b = self.points[(s + 1) % np];
                // Midpoint of the offset edge at each level: average of the two vertices' offsets.
                let (na, nb) = (vnormal(s), vnormal((s + 1) % np));
                ([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])], [0.5 * (na[0] + nb[0]), 0.5 * (na[1] + nb[1])])
            };
            normals.push(seg(if j / 2 < nseg { j / 2 } else { nseg - 1 }).1);
            for k in 0..nk {
                let p = [base[0] + level[k] * n[0], base[1] + level[k] * n[1]];
                if !(p[0] > 0.0) {
                    return Err(("layers".into(), format!("the section crosses the axle near vertex {}", j / 2)));
                }
                points.push(p);
            }
        }
        let mut rim_ranges = self.rim.clone();
        if rim_ranges.is_empty() && !self.closed {
            rim_ranges = vec![[0, 0], [np - 1, np - 1]];
        }
        let mut rim = vec![false; nj * nk];
        for (ri, r) in rim_ranges.iter().enumerate() {
            if r[0] > r[1] || r[1] >= np {
                return Err((format!("rim[{ri}]"), format!("vertex range {r:?} outside 0..{np} or reversed")));
            }
            for j in 2 * r[0]..=2 * r[1] {
                if j < nj {
                    for k in 0..nk {
                        rim[j * nk + k] = true;
                    }
                }
            }
        }
        if !rim.iter().any(|&b| b) {
            return Err(("rim".into(), "a closed section needs a clamped vertex range".into()));
        }
        let mut tread = vec![None; nj * nk];
        for j in 0..nj {
            let n = if j % 2 == 0 {
                let v = vnormal(j / 2);
                let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
                [v[0] / l, v[1] / l]
            } else {
                normals[j]
            };
            if n[0] >= self.tread_min_radial_normal {
                tread[j * nk + nk - 1] = Some(n);
            }
        }
        let element_material = (0..nseg).flat_map(|_| layer_mat.iter().cloned()).collect();
        Ok(SectionGrid {
            closed: self.closed,
            n_along: nseg,
            n_thick: nt,
            points,
            element_material,
            materials,
            rim,
            tread_normal: tread,
        })
    }
}

/// Grid angles (2 n corners and midpoints, in [0, 2π), in grid order) of a circle of `n`
/// elements refined about `centre`: `n_fine` equal elements within ±`half`, and on each side
/// `(n − n_fine)/2` elements whose sizes grow geometrically by `growth` from the fine size up
/// to a cap, chosen (bisection) so that the circle closes. The midpoint of an element is the
/// mean of its corner angles. The layout is symmetric about `centre`.
pub fn graded_circle(n: usize, centre: f64, half: f64, n_fine: usize, growth: f64) -> Result<Vec<f64>, String> {
    use std::f64::consts::{PI, TAU};
    if !(half.is_finite() && half > 0.0 && half < PI) {
        return Err(format!("refined half-angle must lie in (0, 180) degrees, got {}", half.to_degrees()));
    }
    if n_fine == 0 || n_fine >= n || (n - n_fine) % 2 != 0 {
        return Err(format!("refine_n = {n_fine} must lie in 1..n_circ = {n} and leave an even number of elements outside the refined zone"));
    }
    if !(growth.is_finite() && growth > 1.0 && growth <= 3.0) {
        return Err(format!("refine_growth must lie in (1, 3], got {growth}"));
    }
    let hf = 2.0 * half / n_fine as f64;
    let side = (n - n_fine) / 2;
    let arc = PI - half;
    let sizes = |cap: f64| -> Vec<f64> { (1..=side).map(|k| hf * growth.powi(k as i32).min(cap)).collect() };
    let total = |cap: f64| sizes(cap).iter().sum::<f64>();
    let cap_max = growth.powi(side as i32);
    if total(cap_max) < arc {
        return Err(format!(
            "{side} elements per side growing by {growth} from {:.3}° cannot close the circle: raise n_circ or refine_growth",
            hf.to_degrees()
        ));
    }
    let (mut lo, mut hi) = (0.0, cap_max);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if total(mid) < arc {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let cap = 0.5 * (lo + hi);
    if cap < 1.0 {
        return Err(format!(
            "the refined zone ({n_fine} elements of {:.3}°) is coarser than the rest of the circle: lower refine_n or refine_deg",
            hf.to_degrees()
        ));
    }
    let s = sizes(cap);
    // From the refined zone's leading edge counter-clockwise: one side outwards, the other
    // side inwards, then the refined zone.
    let mut el: Vec<f64> = s.clone();
    el.extend(s.iter().rev());
    el.extend(std::iter::repeat(hf).take(n_fine));
    let scale = TAU / el.iter().sum::<f64>(); // round-off of the bisection
    let mut grid = Vec::with_capacity(2 * n);
    let mut b = centre + half;
    for h in el {
        let h = h * scale;
        grid.push(b.rem_euclid(TAU));
        grid.push((b + 0.5 * h).rem_euclid(TAU));
        b += h;
    }
    Ok(grid)
}

/// One section grid point of a [`super::deck::RevolveInfo`]: its line of CalculiX node numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionNode {
    pub r_m: f64,
    pub z_m: f64,
    /// Circumferential grid step between the line's nodes (1 or 2).
    pub stride: usize,
    /// CalculiX node number of the line's first node (θ = 0); the line's nodes are numbered
    /// consecutively with θ.
    pub first_node: usize,
    pub rim: bool,
    /// Outward normal `[n_r, n_z]` when the line is on the tread.
    pub tread_normal: Option<[f64; 2]>,
}

/// A section grid revolved about the axle: the tyre's nodes and its C3D20R elements, numbered
/// as CalculiX will know them.
#[derive(Debug, Clone, PartialEq)]
pub struct Revolved {
    /// Node coordinates in e1; CalculiX node `n` is `nodes[n − 1]`. Line by line (section
    /// grid point), consecutive in θ.
    pub nodes: Vec<[f64; 3]>,
    /// The section grid points that carry a line of nodes, in numbering order.
    pub section: Vec<SectionNode>,
    /// Nodes of the clamped rim band.
    pub rim_nodes: Vec<usize>,
    /// Nodes on the tread (contact candidates).
    pub tread_nodes: Vec<usize>,
    /// Element `e` is `elements[e − 1]`: its 20 nodes in C3D20R order and its material (index
    /// into the grid's `materials`).
    pub elements: Vec<([usize; 20], usize)>,
    /// Elements of the innermost layer (face S1 is the inner surface).
    pub inner: Vec<usize>,
}

/// C3D20R local node positions (ξ, η, ζ) ∈ {0, ½, 1}³ in CalculiX order, doubled.
const LOCAL: [[usize; 3]; 20] = [
    [0, 0, 0],
    [2, 0, 0],
    [2, 2, 0],
    [0, 2, 0],
    [0, 0, 2],
    [2, 0, 2],
    [2, 2, 2],
    [0, 2, 2],
    [1, 0, 0],
    [2, 1, 0],
    [1, 2, 0],
    [0, 1, 0],
    [1, 0, 2],
    [2, 1, 2],
    [1, 2, 2],
    [0, 1, 2],
    [0, 0, 1],
    [2, 0, 1],
    [2, 2, 1],
    [0, 2, 1],
];

/// Revolve `sec` about the axle in `n_circ` elements; `theta_grid` (2 n_circ angles, from
/// [`graded_circle`]) places the circumferential grid points of a graded mesh, uniform when
/// `None`. The caller checks that `theta_grid` has 2 n_circ angles.
pub fn revolve(sec: &SectionGrid, n_circ: usize, theta_grid: Option<&[f64]>) -> Revolved {
    let ni = 2 * n_circ;
    let (nj, nk) = (sec.n_j(), sec.n_k());
    let theta = |i: usize| match theta_grid {
        Some(t) => t[i % ni],
        None => std::f64::consts::TAU * (i % ni) as f64 / ni as f64,
    };
    // Node numbering: line by line (section grid point), consecutive in θ.
    let mut first = vec![0usize; nj * nk];
    let mut stride = vec![0usize; nj * nk];
    let mut next = 1usize;
    let mut nodes = Vec::new();
    let mut section = Vec::with_capacity(nj * nk);
    let mut rim_nodes = Vec::new();
    let mut tread_nodes = Vec::new();
    for j in 0..nj {
        for k in 0..nk {
            let s = sec.index(j, k);
            let odd = (j % 2) + (k % 2);
            if odd > 1 {
                continue; // face centre of the section grid: no line
            }
            let st = if odd == 1 { 2 } else { 1 };
            first[s] = next;
            stride[s] = st;
            let [r, z] = sec.points[s];
            for i in (0..ni).step_by(st) {
                let (sn, cs) = theta(i).sin_cos();
                nodes.push([r * cs, r * sn, z]);
                if sec.rim[s] {
                    rim_nodes.push(next);
                }
                if sec.tread_normal[s].is_some() {
                    tread_nodes.push(next);
                }
                next += 1;
            }
            section.push(SectionNode {
                r_m: r,
                z_m: z,
                stride: st,
                first_node: first[s],
                rim: sec.rim[s],
                tread_normal: sec.tread_normal[s],
            });
        }
    }
    let node_id = |i: usize, j: usize, k: usize| -> usize {
        let s = sec.index(j % nj, k);
        let i = i % ni;
        debug_assert!(i % stride[s] == 0);
        first[s] + i / stride[s]
    };
    let pos = |i: usize, j: usize, k: usize| -> [f64; 3] {
        let [r, z] = sec.points[sec.index(j % nj, k)];
        let (sn, cs) = theta(i).sin_cos();
        [r * cs, r * sn, z]
    };
    // Elements, along the section and through the thickness at each circumferential position.
    let mut elements = Vec::with_capacity(n_circ * sec.n_along * sec.n_thick);
    let mut inner = Vec::new();
    let mut eid = 1usize;
    for ec in 0..n_circ {
        for ea in 0..sec.n_along {
            for ek in 0..sec.n_thick {
                let (i0, j0, k0) = (2 * ec, 2 * ea, 2 * ek);
                // Orientation: sign of (dξ × dη) · dζ from the corner edges.
                let p0 = pos(i0, j0, k0);
                let d = |p: [f64; 3]| [p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]];
                let a = d(pos(i0 + 2, j0, k0));
                let b = d(pos(i0, j0 + 2, k0));
                let c = d(pos(i0, j0, k0 + 2));
                let cr = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                let mirror = cr[0] * c[0] + cr[1] * c[1] + cr[2] * c[2] < 0.0;
                let ids: [usize; 20] = std::array::from_fn(|q| {
                    let l = LOCAL[q];
                    let xi = if mirror { 2 - l[0] } else { l[0] };
                    node_id(i0 + xi, j0 + l[1], k0 + l[2])
                });
                elements.push((ids, sec.element_material[ea * sec.n_thick + ek]));
                if ek == 0 {
                    inner.push(eid);
                }
                eid += 1;
            }
        }
    }
    Revolved { nodes, section, rim_nodes, tread_nodes, elements, inner }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn graded_circle_closes_refines_the_zone_and_grows_geometrically() {
        let centre = -90f64.to_radians();
        let g = graded_circle(64, centre, 12f64.to_radians(), 24, 1.25).unwrap();
        assert_eq!(g.len(), 128);
        let mut corners: Vec<f64> = g.iter().step_by(2).cloned().collect();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let h: Vec<f64> = (0..64).map(|e| if e + 1 < 64 { corners[e + 1] - corners[e] } else { corners[0] + TAU - corners[e] }).collect();
        let total: f64 = h.iter().sum();
        assert!((total - TAU).abs() < 1e-12, "closes: {total}");
        // Exactly 24 elements of 1° inside ±12° of the bottom.
        let inside: Vec<f64> = (0..64)
            .filter(|&e| {
                let mid = corners[e] + 0.5 * h[e] - centre;
                (mid + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI < 12f64.to_radians()
                    && (mid + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI > -12f64.to_radians()
            })
            .map(|e| h[e])
            .collect();
        assert_eq!(inside.len(), 24);
        assert!(inside.iter().all(|x| (x.to_degrees() - 1.0).abs() < 1e-9));
        // Neighbouring elements differ by at most the growth factor.
        for e in 0..64 {
            let r = h[(e + 1) % 64] / h[e];
            assert!(r <= 1.25 + 1e-9 && r >= 1.0 / 1.25 - 1e-9, "size ratio {r} at element {e}");
        }
        // Symmetric about the bottom: the corner angles mirror about θ = −90°.
        for c in &corners {
            let m = (2.0 * centre - c).rem_euclid(TAU);
            assert!(corners.iter().any(|d| (d - m).abs() < 1e-9 || (d - m).abs() > TAU - 1e-9), "corner {c} has no mirror");
        }
        // Midpoints halve their elements.
        for e in 0..64 {
            let (a, m, b) = (g[2 * e], g[2 * e + 1], g[(2 * e + 2) % 128]);
            let (dm, db) = ((m - a).rem_euclid(TAU), (b - a).rem_euclid(TAU));
            assert!((dm - 0.5 * db).abs() < 1e-12);
        }
        assert!(graded_circle(24, centre, 12f64.to_radians(), 8, 1.1).unwrap_err().contains("cannot close"));
        assert!(graded_circle(64, centre, 12f64.to_radians(), 25, 1.25).unwrap_err().contains("even"));
    }

    #[test]
    fn graded_section_keeps_the_rim_band_and_puts_the_fine_rows_on_the_tread() {
        let t = TorusParams { n_section: 23, section_refine_deg: 22.5, section_refine_n: 9, ..Default::default() };
        t.check().unwrap();
        let s = t.section();
        let nk = s.n_k();
        // Rim band ±22.5° about the innermost point: the same grid points as the uniform 16-mesh
        // (corners at 157.5°, 180°, 202.5° and their midpoints): 5 along × all levels.
        let rim_along = (0..s.n_j()).filter(|&j| s.rim[s.index(j, 0)]).count();
        assert_eq!(rim_along, 5);
        // Tread rows: 10 fine corners within ±22.5° of the tread centre, 5° apart.
        let z: Vec<f64> = (0..s.n_j())
            .step_by(2)
            .map(|j| s.points[s.index(j, nk - 1)])
            .filter(|p| p[0] > 0.2 && p[1].abs() < 0.1 * 0.39)
            .map(|p| p[1])
            .collect();
        assert_eq!(z.len(), 10, "{z:?}");
    }

    #[test]
    fn revolve_gives_each_brick_twenty_distinct_nodes_of_the_mesh() {
        let t = TorusParams::default();
        let s = t.section();
        let m = revolve(&s, t.n_circ, None);
        // The default torus: 12 672 nodes, 2 304 C3D20R elements (as `rolltyre fe torus` says).
        assert_eq!((m.nodes.len(), m.elements.len()), (12672, 2304));
        assert_eq!(m.inner.len(), t.n_circ * t.n_section);
        for (ids, mat) in &m.elements {
            let mut v = ids.to_vec();
            v.sort_unstable();
            v.dedup();
            assert_eq!(v.len(), 20);
            assert!(v[0] >= 1 && v[19] <= m.nodes.len());
            assert_eq!(*mat, 0);
        }
        // Each line's first node lies at θ = 0 on its section grid point.
        for sn in &m.section {
            let p = m.nodes[sn.first_node - 1];
            assert_eq!(p, [sn.r_m, 0.0, sn.z_m]);
        }
    }
}
