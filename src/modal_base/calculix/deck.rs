//! CalculiX input decks for revolved tyre sections (`rolltyre fe torus`, `rolltyre fe revolve`).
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
//!
//! Steps: (1) inflation, `*STATIC` with NLGEOM and pressure on face S1 of the innermost layer
//! (CalculiX applies distributed pressure as a follower load in a geometrically nonlinear step);
//! (2, optional) a flat ground block pressed up against the tread through a node-to-surface
//! contact pair with a linear pressure–overclosure law; (3) `*FREQUENCY` as a perturbation
//! about the final state, `STORAGE=YES` so that the `.eig` file keeps the eigenvalues and
//! mass-normalised eigenvectors in double precision. The companion deck (`*_mat.inp`) differs
//! only in `SOLVER=MATRIXSTORAGE` in the last step: CalculiX then writes the mass and stiffness
//! matrices (`.mas`, `.sti`, `.dof`) and stops.

use super::CalculixError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub youngs_modulus_pa: f64,
    pub poisson: f64,
    pub density_kg_per_m3: f64,
}

/// The paper's simplified 3D tyre (Table 2, DESIGN.md §10) and the mesh sizes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TorusParams {
    /// Outer radius of the tyre (tread surface), m. Default 0.3.
    pub outer_radius_m: f64,
    /// Outer radius of the circular cross-section, m. Default 0.1.
    pub section_radius_m: f64,
    /// Wall thickness (tread and sidewall), m. Default 0.01.
    pub wall_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson: f64,
    pub density_kg_per_m3: f64,
    /// Elements around the wheel. Default 48.
    pub n_circ: usize,
    /// Elements around the cross-section. Default 24.
    pub n_section: usize,
    /// Elements through the wall. Default 2.
    pub n_wall: usize,
    /// Half-angle of the clamped rim band on the inner side of the section, degrees. Default 22.5.
    pub rim_half_angle_deg: f64,
    /// Half-angle of the tread (contact candidates) about the outermost point of the section,
    /// degrees. Default 60.
    pub tread_half_angle_deg: f64,
    /// Circumferential grading: `refine_n` elements of equal size within ±`refine_deg` of the
    /// contact point (θ = −90°, the bottom); outside, element sizes grow by `refine_growth`
    /// per element up to a uniform coarse size (0: uniform mesh). Default 0.
    pub refine_deg: f64,
    pub refine_n: usize,
    /// Size ratio of neighbouring elements outside the refined zone. Default 1.25.
    pub refine_growth: f64,
    /// Lateral grading: `section_refine_n` equal elements within ±`section_refine_deg` of the
    /// tread centre (ψ = 0), the other `n_section − section_refine_n` equal over the rest of
    /// the section (0: uniform). Default 0.
    pub section_refine_deg: f64,
    pub section_refine_n: usize,
}

impl Default for TorusParams {
    fn default() -> Self {
        TorusParams {
            outer_radius_m: 0.3,
            section_radius_m: 0.1,
            wall_m: 0.01,
            youngs_modulus_pa: 4.8e8,
            poisson: 0.45,
            density_kg_per_m3: 1200.0,
            n_circ: 48,
            n_section: 24,
            n_wall: 2,
            rim_half_angle_deg: 22.5,
            tread_half_angle_deg: 60.0,
            refine_deg: 0.0,
            refine_n: 0,
            refine_growth: 1.25,
            section_refine_deg: 0.0,
            section_refine_n: 0,
        }
    }
}

/// Analysis steps of a deck.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepParams {
    /// Inflation pressure on the inner surface, Pa (0: no static step). Default 1e6 (Table 2).
    pub pressure_pa: f64,
    /// Number of modes of the frequency step. Default 100.
    pub modes: usize,
    /// Optional rigid-ground step.
    pub ground: Option<GroundParams>,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams { pressure_pa: 1e6, modes: 100, ground: None }
    }
}

/// A flat ground below the tyre pressed against the tread (step 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GroundParams {
    /// Deflection measured from the *undeformed* tread radius, m: the ground starts `gap_m`
    /// below the undeformed tread and rises by `gap_m + deflection_m`. Default 0.01.
    pub deflection_m: f64,
    /// Initial gap below the undeformed tread, m (room for the inflation growth). Default 0.01.
    pub gap_m: f64,
    /// Slope of the linear pressure–overclosure law, Pa/m. Default 1e11.
    pub contact_stiffness_pa_per_m: f64,
}

impl Default for GroundParams {
    fn default() -> Self {
        GroundParams { deflection_m: 0.01, gap_m: 0.01, contact_stiffness_pa_per_m: 1e11 }
    }
}

/// A general layered cross-section: the inner surface as a polyline in the (r, z) half-plane,
/// and layers stacked to the right of the direction of travel along it (outward for a
/// counter-clockwise loop). Each polyline segment is one element along the section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionParams {
    /// Vertices `[r, z]` of the inner surface, m (r > 0).
    pub points: Vec<[f64; 2]>,
    /// True when the last vertex connects back to the first.
    #[serde(default)]
    pub closed: bool,
    /// Layers from the inner surface outwards.
    pub layers: Vec<Layer>,
    /// Materials by name.
    pub materials: std::collections::BTreeMap<String, Material>,
    /// Clamped vertex ranges `[first, last]` (inclusive; all layers). Default: both ends of an
    /// open section.
    #[serde(default)]
    pub rim: Vec<[usize; 2]>,
    /// Elements around the wheel. Default 48.
    #[serde(default = "default_n_circ")]
    pub n_circ: usize,
    /// Outer-surface nodes whose outward normal has a radial component ≥ this are contact
    /// candidates (tread). Default 0.5.
    #[serde(default = "default_tread_cos")]
    pub tread_min_radial_normal: f64,
}

fn default_n_circ() -> usize {
    48
}
fn default_tread_cos() -> f64 {
    0.5
}

/// One layer of a [`SectionParams`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    pub thickness_m: f64,
    pub material: String,
    /// Elements through this layer. Default 1.
    #[serde(default = "one")]
    pub elements: usize,
}

fn one() -> usize {
    1
}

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

fn positive(name: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((name.into(), format!("must be a finite number > 0, got {v}")))
    }
}

fn count(name: &str, v: usize, min: usize, max: usize) -> Result<(), (String, String)> {
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err((name.into(), format!("must be a whole number in {min}..={max}, got {v}")))
    }
}

fn check_material(prefix: &str, m: &Material) -> Result<(), (String, String)> {
    use crate::modal_base::ranges::{check, DENSITY_KG_PER_M3, YOUNGS_MODULUS_PA};
    positive(&format!("{prefix}youngs_modulus_pa"), m.youngs_modulus_pa)?;
    positive(&format!("{prefix}density_kg_per_m3"), m.density_kg_per_m3)?;
    check(&format!("{prefix}youngs_modulus_pa"), m.youngs_modulus_pa, YOUNGS_MODULUS_PA, "Pa")?;
    check(&format!("{prefix}density_kg_per_m3"), m.density_kg_per_m3, DENSITY_KG_PER_M3, "kg/m³")?;
    if !(m.poisson.is_finite() && m.poisson > -1.0 && m.poisson < 0.5) {
        return Err((format!("{prefix}poisson"), format!("must lie in (−1, 0.5), got {}", m.poisson)));
    }
    Ok(())
}

impl TorusParams {
    /// Check every field; `Err((field, message))`.
    pub fn check(&self) -> Result<(), (String, String)> {
        positive("outer_radius_m", self.outer_radius_m)?;
        positive("section_radius_m", self.section_radius_m)?;
        positive("wall_m", self.wall_m)?;
        {
            use crate::modal_base::ranges::{check, MIN_SECTION_M, RADIUS_M};
            check("outer_radius_m", self.outer_radius_m, RADIUS_M, "m")?;
            check("section_radius_m", self.section_radius_m, (MIN_SECTION_M, self.outer_radius_m), "m")?;
            check("wall_m", self.wall_m, (MIN_SECTION_M, self.outer_radius_m), "m")?;
        }
        if self.wall_m >= self.section_radius_m {
            return Err(("wall_m".into(), "must be smaller than section_radius_m".into()));
        }
        if 2.0 * self.section_radius_m >= self.outer_radius_m {
            return Err(("section_radius_m".into(), "the section must not reach the axle (2 r < outer radius)".into()));
        }
        check_material("", &self.material())?;
        count("n_circ", self.n_circ, 6, 2000)?;
        count("n_section", self.n_section, 4, 2000)?;
        count("n_wall", self.n_wall, 1, 20)?;
        if !(self.rim_half_angle_deg.is_finite() && self.rim_half_angle_deg >= 0.0 && self.rim_half_angle_deg < 90.0) {
            return Err(("rim_half_angle_deg".into(), "must lie in [0, 90)".into()));
        }
        // Beyond 90° the candidates would face the axle (their normals point inwards).
        if !(self.tread_half_angle_deg.is_finite() && self.tread_half_angle_deg > 0.0 && self.tread_half_angle_deg <= 90.0) {
            return Err(("tread_half_angle_deg".into(), "must lie in (0, 90] (the tread faces away from the axle)".into()));
        }
        if self.refine_deg != 0.0 || self.refine_n != 0 {
            graded_circle(self.n_circ, -90f64.to_radians(), self.refine_deg.to_radians(), self.refine_n, self.refine_growth)
                .map_err(|m| ("refine_deg".to_string(), m))?;
        }
        if self.section_refine_deg != 0.0 || self.section_refine_n != 0 {
            if !(self.section_refine_deg.is_finite() && self.section_refine_deg > 0.0 && self.section_refine_deg < 90.0) {
                return Err(("section_refine_deg".into(), format!("must lie in (0, 90), got {}", self.section_refine_deg)));
            }
            if !(1..self.n_section).contains(&self.section_refine_n) {
                return Err(("section_refine_n".into(), format!("must lie in 1..n_section = {}, got {}", self.n_section, self.section_refine_n)));
            }
        }
        Ok(())
    }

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

    pub fn material(&self) -> Material {
        Material {
            youngs_modulus_pa: self.youngs_modulus_pa,
            poisson: self.poisson,
            density_kg_per_m3: self.density_kg_per_m3,
        }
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

/// What the importer needs to know about a generated mesh (written beside the deck as
/// `JOB.revolve.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RevolveInfo {
    pub format: String,
    pub description: String,
    /// Points around the wheel on a full circumferential line (2 n_circ).
    pub n_theta: usize,
    /// Angles of the circumferential grid points (n_theta, grid order, in [0, 2π)) of a graded
    /// mesh; absent when uniform (θ_i = 2π i / n_theta). A line's nodes are numbered in grid
    /// order, which need not be increasing θ: the importer sorts each line by angle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_rad: Option<Vec<f64>>,
    /// Section grid points that carry nodes (every one; lines at odd grid indices have
    /// `n_theta / 2` nodes).
    pub section: Vec<SectionNode>,
    /// Number of tyre nodes (CalculiX numbers 1..=n_tyre_nodes); ground nodes follow.
    pub n_tyre_nodes: usize,
    /// Ground nodes (CalculiX numbers), if the deck has a ground step.
    pub ground_nodes: Vec<usize>,
    /// Radius of the tread surface at the outermost point, m.
    pub outer_radius_m: f64,
    /// Step numbers: static steps and the frequency step.
    pub static_steps: usize,
    pub modes: usize,
}

/// One section grid point of a [`RevolveInfo`]: its line of CalculiX node numbers.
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

/// A complete deck: the main job, its matrix-storage companion and the revolve description.
pub struct Deck {
    pub main: String,
    pub matrices: String,
    pub info: RevolveInfo,
    pub n_nodes: usize,
    pub n_elements: usize,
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

fn write_list(out: &mut String, ids: &[usize]) {
    for chunk in ids.chunks(16) {
        let s: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        let _ = writeln!(out, "{},", s.join(", "));
    }
}

/// Build the deck for a section revolved `n_circ` times, uniformly.
pub fn build_deck(sec: &SectionGrid, n_circ: usize, steps: &StepParams, description: &str) -> Result<Deck, CalculixError> {
    build_deck_graded(sec, n_circ, None, steps, description)
}

/// Build the deck for a section revolved `n_circ` times; `theta_grid` (2 n_circ angles, from
/// [`graded_circle`]) places the circumferential grid points of a graded mesh.
pub fn build_deck_graded(
    sec: &SectionGrid,
    n_circ: usize,
    theta_grid: Option<&[f64]>,
    steps: &StepParams,
    description: &str,
) -> Result<Deck, CalculixError> {
    let bad = |m: String| CalculixError::Deck(m);
    if let Some(t) = theta_grid {
        if t.len() != 2 * n_circ {
            return Err(bad(format!("{} circumferential grid angles for {n_circ} elements (need {})", t.len(), 2 * n_circ)));
        }
    }
    if steps.modes == 0 || steps.modes > 5000 {
        return Err(bad(format!("modes {} must lie in 1..=5000", steps.modes)));
    }
    if !(steps.pressure_pa.is_finite() && steps.pressure_pa >= 0.0) {
        return Err(bad(format!("pressure {} Pa must be finite and ≥ 0", steps.pressure_pa)));
    }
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
    let mut node_text = String::new();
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
                let _ = writeln!(node_text, "{}, {:.12e}, {:.12e}, {:.12e}", next, r * cs, r * sn, z);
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
    let n_tyre = next - 1;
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
    // Elements, grouped by material.
    let mut by_mat: Vec<Vec<String>> = vec![Vec::new(); sec.materials.len()];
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
                let ids: Vec<usize> = LOCAL
                    .iter()
                    .map(|l| {
                        let xi = if mirror { 2 - l[0] } else { l[0] };
                        node_id(i0 + xi, j0 + l[1], k0 + l[2])
                    })
                    .collect();
                let mut line = format!("{eid}");
                for (q, id) in ids.iter().enumerate() {
                    if q == 15 {
                        line.push_str(",\n");
                        let _ = write!(line, "{id}");
                    } else {
                        let _ = write!(line, ", {id}");
                    }
                }
                by_mat[sec.element_material[ea * sec.n_thick + ek]].push(line);
                if ek == 0 {
                    inner.push(eid);
                }
                eid += 1;
            }
        }
    }
    let n_el = eid - 1;
    let outer_radius = sec.points.iter().map(|p| p[0]).fold(0.0, f64::max);
    let mut model = String::new();
    let _ = writeln!(model, "** Generated by rolltyre {}: {description}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(model, "** Frame e1: x forward, y up, z the axle. {n_tyre} tyre nodes, {n_el} C3D20R elements.");
    let _ = writeln!(model, "*HEADING\nrolltyre: {description}");
    let _ = writeln!(model, "*NODE, NSET=NTYRE");
    model.push_str(&node_text);
    for (mi, (name, _)) in sec.materials.iter().enumerate() {
        if by_mat[mi].is_empty() {
            continue;
        }
        let _ = writeln!(model, "*ELEMENT, TYPE=C3D20R, ELSET=E_{name}");
        for l in &by_mat[mi] {
            let _ = writeln!(model, "{l}");
        }
    }
    let _ = writeln!(model, "*NSET, NSET=RIM");
    write_list(&mut model, &rim_nodes);
    let _ = writeln!(model, "*NSET, NSET=TREADN");
    write_list(&mut model, &tread_nodes);
    let _ = writeln!(model, "*ELSET, ELSET=INNER");
    write_list(&mut model, &inner);
    for (name, m) in &sec.materials {
        let _ = writeln!(model, "*MATERIAL, NAME=M_{name}\n*ELASTIC\n{:e}, {}\n*DENSITY\n{:e}", m.youngs_modulus_pa, m.poisson, m.density_kg_per_m3);
    }
    for (mi, (name, _)) in sec.materials.iter().enumerate() {
        if !by_mat[mi].is_empty() {
            let _ = writeln!(model, "*SOLID SECTION, ELSET=E_{name}, MATERIAL=M_{name}");
        }
    }
    let _ = writeln!(model, "*BOUNDARY\nRIM, 1, 3");
    let mut ground_nodes = Vec::new();
    if let Some(g) = &steps.ground {
        for (name, v) in [("deflection_m", g.deflection_m), ("gap_m", g.gap_m), ("contact_stiffness_pa_per_m", g.contact_stiffness_pa_per_m)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!("ground.{name} = {v} must be a finite number > 0")));
            }
        }
        // The tread can be pressed in by less than the section's height (tread to rim): a
        // larger deflection puts the ground through the rim (and far beyond the linear range).
        let inner_radius = sec.points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let section_height = outer_radius - inner_radius;
        if g.deflection_m >= section_height {
            return Err(bad(format!(
                "ground deflection {} mm must be smaller than the section height {:.1} mm (tread to rim): the ground would pass through the rim",
                g.deflection_m * 1e3,
                section_height * 1e3
            )));
        }
        // A block of 8-node bricks under the tyre, fixed, its top face at y = −R − gap.
        let half_x = 0.6 * outer_radius;
        let zs: Vec<f64> = sec.points.iter().map(|p| p[1]).collect();
        let (zmin, zmax) = zs.iter().fold((f64::MAX, f64::MIN), |(a, b), &z| (a.min(z), b.max(z)));
        let half_z = 0.6 * (zmax - zmin).max(1e-3);
        let zc = 0.5 * (zmax + zmin);
        let (nx, nz) = (8usize, 4usize);
        let ytop = -outer_radius - g.gap_m;
        let thick = 0.02 * outer_radius;
        let gid = |ix: usize, iz: usize, iy: usize| n_tyre + 1 + iy * (nx + 1) * (nz + 1) + iz * (nx + 1) + ix;
        let _ = writeln!(model, "*NODE, NSET=NGROUND");
        for iy in 0..2 {
            for iz in 0..=nz {
                for ix in 0..=nx {
                    let x = -half_x + 2.0 * half_x * ix as f64 / nx as f64;
                    let z = zc - half_z + 2.0 * half_z * iz as f64 / nz as f64;
                    let y = ytop - thick * (1 - iy) as f64;
                    let _ = writeln!(model, "{}, {:.12e}, {:.12e}, {:.12e}", gid(ix, iz, iy), x, y, z);
                    ground_nodes.push(gid(ix, iz, iy));
                }
            }
        }
        // Local: 1-4 bottom (y low), 5-8 top; x, z order chosen for a positive Jacobian
        // (x × z = −y, so the bottom face runs x then −z … use z then x).
        let _ = writeln!(model, "*ELEMENT, TYPE=C3D8, ELSET=GROUND");
        let mut ge = n_el + 1;
        for iz in 0..nz {
            for ix in 0..nx {
                let c = |dx: usize, dz: usize, iy: usize| gid(ix + dx, iz + dz, iy);
                // ξ along z, η along x, ζ along y: z × x = y, positive.
                let ids = [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0), c(0, 0, 1), c(0, 1, 1), c(1, 1, 1), c(1, 0, 1)];
                let s: Vec<String> = ids.iter().map(|i| i.to_string()).collect();
                let _ = writeln!(model, "{ge}, {}", s.join(", "));
                ge += 1;
            }
        }
        let _ = writeln!(
            model,
            "*MATERIAL, NAME=M_GROUND\n*ELASTIC\n{:e}, 0.3\n*DENSITY\n1e-6\n*SOLID SECTION, ELSET=GROUND, MATERIAL=M_GROUND",
            2e11
        );
        let _ = writeln!(model, "*SURFACE, NAME=GTOP, TYPE=ELEMENT\nGROUND, S2");
        let _ = writeln!(model, "*SURFACE, NAME=STREAD, TYPE=NODE\nTREADN");
        let _ = writeln!(model, "*CONTACT PAIR, INTERACTION=GI, TYPE=NODE TO SURFACE\nSTREAD, GTOP");
        let _ = writeln!(
            model,
            "*SURFACE INTERACTION, NAME=GI\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n{:e}, 1e-3",
            g.contact_stiffness_pa_per_m
        );
        let _ = writeln!(model, "*BOUNDARY\nNGROUND, 1, 3");
    }
    let mut steps_text = String::new();
    let mut static_steps = 0;
    if steps.pressure_pa > 0.0 {
        static_steps += 1;
        let _ = writeln!(
            steps_text,
            "** Step 1: inflation, follower pressure on the inner surface\n*STEP, NLGEOM, INC=200\n*STATIC\n0.25, 1.0, 1e-5, 0.5\n*DLOAD\nINNER, P1, {:e}\n*NODE FILE\nU\n*NODE PRINT, NSET=RIM, TOTALS=ONLY\nRF\n*END STEP",
            steps.pressure_pa
        );
    }
    if let Some(g) = &steps.ground {
        static_steps += 1;
        let nl = "NLGEOM, ";
        let _ = writeln!(
            steps_text,
            "** Step {static_steps}: the ground rises by gap + deflection\n*STEP, {nl}INC=400\n*STATIC\n0.1, 1.0, 1e-6, 0.2\n*BOUNDARY\nNGROUND, 2, 2, {:e}\n*NODE FILE\nU, RF\n*NODE PRINT, NSET=RIM, TOTALS=ONLY\nRF\n*NODE PRINT, NSET=NGROUND, TOTALS=ONLY\nRF\n*END STEP",
            g.gap_m + g.deflection_m
        );
    }
    let perturb = if static_steps > 0 { "*STEP, PERTURBATION" } else { "*STEP" };
    let freq = |opt: &str| {
        format!(
            "** Frequency step about the final static state\n{perturb}\n*FREQUENCY, {opt}\n{}\n*NODE FILE\nU, RF\n*NODE PRINT, NSET=RIM, TOTALS=ONLY\nRF\n*END STEP\n",
            steps.modes
        )
    };
    let main = format!("{model}{steps_text}{}", freq("STORAGE=YES"));
    let matrices = format!("{model}{steps_text}{}", freq("SOLVER=MATRIXSTORAGE"));
    let info = RevolveInfo {
        format: "rolltyre-revolve".into(),
        description: description.to_string(),
        n_theta: ni,
        theta_rad: theta_grid.map(|t| t.to_vec()),
        section,
        n_tyre_nodes: n_tyre,
        ground_nodes,
        outer_radius_m: outer_radius,
        static_steps,
        modes: steps.modes,
    };
    Ok(Deck { main, matrices, info, n_nodes: n_tyre, n_elements: n_el })
}

/// A job's stem: `DIR/JOB.inp` or `DIR/JOB` → `DIR/JOB`.
pub fn job_stem(path: &Path) -> std::path::PathBuf {
    if path.extension().and_then(|e| e.to_str()) == Some("inp") {
        path.with_extension("")
    } else {
        path.to_path_buf()
    }
}

/// `stem` + `suffix` (`job` + `_mat.inp`), without touching dots inside the stem.
pub fn with_suffix(stem: &Path, suffix: &str) -> std::path::PathBuf {
    let mut s = stem.as_os_str().to_os_string();
    s.push(suffix);
    s.into()
}

/// Write `JOB.inp`, `JOB_mat.inp` and `JOB.revolve.json` atomically.
pub fn write_deck(deck: &Deck, path: &Path) -> Result<(), CalculixError> {
    let stem = job_stem(path);
    let io = |p: &Path, e: std::io::Error| CalculixError::Io { path: p.to_path_buf(), source: e };
    let main = with_suffix(&stem, ".inp");
    crate::fsutil::atomic_write(&main, deck.main.as_bytes()).map_err(|e| io(&main, e))?;
    let m = with_suffix(&stem, "_mat.inp");
    crate::fsutil::atomic_write(&m, deck.matrices.as_bytes()).map_err(|e| io(&m, e))?;
    let j = with_suffix(&stem, ".revolve.json");
    let text = serde_json::to_vec_pretty(&deck.info).expect("revolve info serialises");
    crate::fsutil::atomic_write(&j, &text).map_err(|e| io(&j, e))?;
    Ok(())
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
}
