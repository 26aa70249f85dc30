//! The flat ground of a loaded deck (`[ground]`, step 2): its checks, its geometry and its
//! fixed properties. [`super::deck`] writes what this module builds.
//!
//! The ground is a block of 8-node bricks (C3D8) under the tyre, fixed except for its rise:
//! its top face starts at y = −R − gap (R the tread's outer radius) and the static step lifts it
//! by gap + deflection against the tread, through a node-to-surface contact pair with the
//! linear pressure–overclosure law p = k · overclosure (k = `contact_stiffness_pa_per_m`).
//! The block is stiff (steel) and nearly massless, so it is rigid beside the tyre and adds no
//! modes in the band.

use super::mesh::SectionGrid;
use super::params::GroundParams;

/// Bricks along x (the direction of travel) and along z (the axle).
pub const ELEMENTS_X: usize = 8;
pub const ELEMENTS_Z: usize = 4;
/// Half-length of the block along x, per outer radius R.
pub const HALF_LENGTH_PER_RADIUS: f64 = 0.6;
/// Half-width along z, per section width (and at least 0.6 mm).
pub const HALF_WIDTH_PER_SECTION_WIDTH: f64 = 0.6;
/// Thickness of the block (along y), per outer radius R.
pub const THICKNESS_PER_RADIUS: f64 = 0.02;
/// The block's material: Young's modulus (Pa), Poisson's ratio and density (kg/m³).
pub const YOUNGS_MODULUS_PA: f64 = 2e11;
pub const POISSON: f64 = 0.3;
pub const DENSITY_KG_PER_M3: f64 = 1e-6;
/// σ∞ of CalculiX's linear pressure–overclosure law: the tension (Pa) at large clearance.
pub const TENSION_AT_LARGE_CLEARANCE_PA: f64 = 1e-3;

/// The ground block's nodes and elements, numbered after the tyre's.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundBlock {
    /// CalculiX node numbers and positions (e1, m): the bottom layer, then the top, each by z
    /// then x.
    pub nodes: Vec<(usize, [f64; 3])>,
    /// Element numbers and their 8 nodes in C3D8 order (bottom face, then top).
    pub elements: Vec<(usize, [usize; 8])>,
}

/// Check `g` against the section and build the ground block, its nodes numbered from
/// `n_tyre_nodes + 1` and its elements from `n_tyre_elements + 1`. `Err` says which parameter
/// is at fault.
pub fn ground_block(sec: &SectionGrid, g: &GroundParams, n_tyre_nodes: usize, n_tyre_elements: usize) -> Result<GroundBlock, String> {
    for (name, v) in [("deflection_m", g.deflection_m), ("gap_m", g.gap_m), ("contact_stiffness_pa_per_m", g.contact_stiffness_pa_per_m)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("ground.{name} = {v} must be a finite number > 0"));
        }
    }
    // The tread can be pressed in by less than the section's height (tread to rim): a larger
    // deflection puts the ground through the rim (and far beyond the linear range).
    let outer_radius = sec.points.iter().map(|p| p[0]).fold(0.0, f64::max);
    let inner_radius = sec.points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let section_height = outer_radius - inner_radius;
    if g.deflection_m >= section_height {
        return Err(format!(
            "ground deflection {} mm must be smaller than the section height {:.1} mm (tread to rim): the ground would pass through the rim",
            g.deflection_m * 1e3,
            section_height * 1e3
        ));
    }
    let half_x = HALF_LENGTH_PER_RADIUS * outer_radius;
    let (zmin, zmax) = sec.points.iter().map(|p| p[1]).fold((f64::MAX, f64::MIN), |(a, b), z| (a.min(z), b.max(z)));
    let half_z = HALF_WIDTH_PER_SECTION_WIDTH * (zmax - zmin).max(1e-3);
    let zc = 0.5 * (zmax + zmin);
    let (nx, nz) = (ELEMENTS_X, ELEMENTS_Z);
    let ytop = -outer_radius - g.gap_m;
    let thick = THICKNESS_PER_RADIUS * outer_radius;
    let gid = |ix: usize, iz: usize, iy: usize| n_tyre_nodes + 1 + iy * (nx + 1) * (nz + 1) + iz * (nx + 1) + ix;
    let mut nodes = Vec::with_capacity(2 * (nx + 1) * (nz + 1));
    for iy in 0..2 {
        for iz in 0..=nz {
            for ix in 0..=nx {
                let x = -half_x + 2.0 * half_x * ix as f64 / nx as f64;
                let z = zc - half_z + 2.0 * half_z * iz as f64 / nz as f64;
                let y = ytop - thick * (1 - iy) as f64;
                nodes.push((gid(ix, iz, iy), [x, y, z]));
            }
        }
    }
    // Local nodes 1-4 on the bottom face (y low), 5-8 on the top; ξ along z, η along x, ζ
    // along y (z × x = y): a positive Jacobian.
    let mut elements = Vec::with_capacity(nx * nz);
    for iz in 0..nz {
        for ix in 0..nx {
            let c = |dx: usize, dz: usize, iy: usize| gid(ix + dx, iz + dz, iy);
            let ids = [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0), c(0, 0, 1), c(0, 1, 1), c(1, 1, 1), c(1, 0, 1)];
            elements.push((n_tyre_elements + 1 + elements.len(), ids));
        }
    }
    Ok(GroundBlock { nodes, elements })
}
