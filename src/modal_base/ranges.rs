//! Physical ranges of the fields of a model (rings and the CalculiX torus), checked before
//! anything is built. Wider than any tyre, narrow enough that the eigen-problem stays within
//! the range of numbers: a density of 1e-300 kg/m³ passed "> 0" and made the mass matrix
//! underflow, the scaled stiffness overflow, and the eigen-solver iterate on NaN.
//!
//! | quantity | range |
//! |---|---|
//! | radius (ring centre line, torus outer radius), m | 0.01 ..= 10 |
//! | section radius, wall thickness, m | 1e-5 ..= the radius |
//! | Young's modulus, Pa | 1e3 ..= 1e12 |
//! | density, kg/m³ | 1 ..= 1e5 |
//! | foundation stiffness per unit circumference, N/m² | 0 ..= 1e12 |
//! | Poisson's ratio | (−1, 0.5) |

/// Radius of a ring's centre line or a torus's outer radius, m.
pub const RADIUS_M: (f64, f64) = (0.01, 10.0);
/// Smallest section radius or wall thickness, m (the largest is the radius).
pub const MIN_SECTION_M: f64 = 1e-5;
/// Young's modulus, Pa (soft foam to beyond steel).
pub const YOUNGS_MODULUS_PA: (f64, f64) = (1e3, 1e12);
/// Density, kg/m³ (foam to beyond tungsten).
pub const DENSITY_KG_PER_M3: (f64, f64) = (1.0, 1e5);
/// Foundation stiffness per unit circumference, N/m².
pub const FOUNDATION_N_PER_M2: (f64, f64) = (0.0, 1e12);

/// `v` within `[lo, hi]` (and finite), else `(field, message)` naming the range and unit.
pub fn check(field: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), (String, String)> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((field.to_string(), format!("{v} {unit} is outside the physical range [{lo:e}, {hi:e}] {unit}")))
    }
}
