//! Parameters of the CalculiX decks and their validation: the paper's torus
//! ([`TorusParams`]), a general layered section ([`SectionParams`]), the materials and the
//! analysis steps ([`StepParams`], [`GroundParams`]), with their defaults. Each check returns
//! `Err((field, message))` naming the field at fault; [`super::mesh`] turns checked
//! parameters into a section grid and [`super::deck`] revolves it into a deck.

use super::mesh::graded_circle;
use serde::{Deserialize, Serialize};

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
    /// Spin of the prestress, rad/s (≥ 0; 0: none). The static step then also carries the
    /// centrifugal load `ρ Ω² r` about the axle (`*DLOAD … CENTRIF`), so the modes are those
    /// of the tyre prestressed by its spin (hoop tension, radial growth), without ccx's spin
    /// softening, which the rotating model's S₂ counts (docs/calculix.md). Default 0.
    pub spin_rad_per_s: f64,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams { pressure_pa: 1e6, modes: 100, ground: None, spin_rad_per_s: 0.0 }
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

pub(super) fn positive(name: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((name.into(), format!("must be a finite number > 0, got {v}")))
    }
}

pub(super) fn count(name: &str, v: usize, min: usize, max: usize) -> Result<(), (String, String)> {
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err((name.into(), format!("must be a whole number in {min}..={max}, got {v}")))
    }
}

pub(super) fn check_material(prefix: &str, m: &Material) -> Result<(), (String, String)> {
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

    pub fn material(&self) -> Material {
        Material {
            youngs_modulus_pa: self.youngs_modulus_pa,
            poisson: self.poisson,
            density_kg_per_m3: self.density_kg_per_m3,
        }
    }
}
