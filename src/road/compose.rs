//! `.road.toml`: a road composed of sections laid end to end along s.
//!
//! ```toml
//! spacing_m = 0.001          # sample spacing along s (m)
//! # width_m = 0.4            # optional: make a 3D surface this wide (centred on z = 0)
//! # lateral_spacing_m = 0.01 # its lateral spacing (m)
//!
//! [[section]]
//! kind = "flat"              # level road
//! length_m = 2.0
//!
//! [[section]]
//! kind = "cleat"             # rectangular cleat on the current level
//! height_m = 0.01
//! length_m = 0.02
//! # z_range_m = [-0.1, 0.0]  # optional (3D only): lateral extent of the obstacle
//!
//! [[section]]
//! kind = "cosine_bump"       # h·(1 − cos(2π ξ/ℓ))/2 over its length ℓ
//! height_m = 0.001
//! length_m = 0.05
//!
//! [[section]]
//! kind = "step"              # raises the level by height_m for everything after it
//! height_m = 0.005           # (zero length: an edge one sample wide)
//!
//! [[section]]
//! kind = "iso8608"           # random section, see road::iso8608
//! class = "C"
//! length_m = 100.0
//! seed = 1
//! # band_cycles_per_m = [0.011, 25.0]   # default [0.011, 1/(4·spacing)]
//! ```
//!
//! Heights are relative to the running level, which starts at 0 and changes at steps and by
//! the net rise of an ISO section (which is shifted to start at the level, so the road stays
//! continuous). Section lengths are rounded to whole samples. A cleat starting at `s₀` raises the
//! samples `s₀ + Δ … s₀ + length`: its edges are ramps one sample (Δ) wide, as the road is
//! linear between samples, with the half-height points at `s₀ + Δ/2` and `s₀ + length + Δ/2`,
//! so its area is exactly height × length. A cosine bump starts at `s₀` and ends at
//! `s₀ + length` (both at the level). A flat section of `lead_in_m` can also be given at the top level.

use super::iso8608::{generate_heights, Iso8608Spec};
use super::{Axis, Border, Geometry, Profile, Road, RoadError, Surface, MAX_VALUES};
use serde::Deserialize;
use std::path::Path;

/// A parsed `.road.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    pub spacing_m: f64,
    #[serde(default)]
    pub lead_in_m: f64,
    #[serde(default)]
    pub width_m: Option<f64>,
    #[serde(default)]
    pub lateral_spacing_m: Option<f64>,
    #[serde(default, rename = "section")]
    pub sections: Vec<Section>,
}

/// One section of a composed road.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Section {
    Flat { length_m: f64 },
    Cleat { height_m: f64, length_m: f64, #[serde(default)] z_range_m: Option<[f64; 2]> },
    CosineBump { height_m: f64, length_m: f64, #[serde(default)] z_range_m: Option<[f64; 2]> },
    Step { height_m: f64 },
    Iso8608 { class: String, length_m: f64, seed: u64, #[serde(default)] band_cycles_per_m: Option<[f64; 2]> },
}

/// Parse the TOML text of `path`; errors name the line.
pub fn parse_road_toml(path: &Path, text: &str) -> Result<RoadSpec, RoadError> {
    toml::from_str::<RoadSpec>(text).map_err(|e| {
        let line = e.span().map(|r| text[..r.start.min(text.len())].matches('\n').count() + 1).unwrap_or(1);
        RoadError::line(path, line, e.message().to_string())
    })
}

fn bad(msg: String) -> RoadError {
    RoadError::Invalid(msg)
}

/// Sample the composed road.
pub fn compose_road(spec: &RoadSpec) -> Result<Road, RoadError> {
    let dx = spec.spacing_m;
    if !(dx > 0.0 && dx.is_finite()) {
        return Err(bad(format!("spacing_m = {dx}: expected > 0")));
    }
    let count = |len: f64, what: &str| -> Result<usize, RoadError> {
        if !(len >= 0.0 && len.is_finite()) {
            return Err(bad(format!("{what}: length_m = {len}: expected ≥ 0")));
        }
        let n = (len / dx).round();
        if n > MAX_VALUES as f64 {
            return Err(bad(format!("{what}: {n} samples exceeds the limit of {MAX_VALUES}")));
        }
        Ok(n as usize)
    };
    // base profile (level + ISO) and a list of lateral-limited features
    let mut base: Vec<f64> = vec![0.0];
    let mut level = 0.0;
    let push_flat = |base: &mut Vec<f64>, n: usize, level: f64| base.extend(std::iter::repeat_n(level, n));
    push_flat(&mut base, count(spec.lead_in_m, "lead_in_m")?, level);
    // (start index, profile of the feature over its samples, z range)
    let mut features: Vec<(usize, Vec<f64>, Option<[f64; 2]>)> = vec![];
    for (k, sec) in spec.sections.iter().enumerate() {
        let what = format!("section {}", k + 1);
        if let Section::Step { height_m } | Section::Cleat { height_m, .. } | Section::CosineBump { height_m, .. } = sec {
            if !height_m.is_finite() {
                return Err(bad(format!("{what}: height_m = {height_m}: expected a finite number")));
            }
        }
        match sec {
            Section::Flat { length_m } => push_flat(&mut base, count(*length_m, &what)?, level),
            Section::Step { height_m } => {
                level += height_m;
                // the new level from the next sample on
            }
            Section::Cleat { height_m, length_m, z_range_m } | Section::CosineBump { height_m, length_m, z_range_m } => {
                let n = count(*length_m, &what)?;
                if n == 0 {
                    return Err(bad(format!("{what}: length_m = {length_m} is shorter than one sample ({dx} m)")));
                }
                let start = base.len();
                let shape: Vec<f64> = match sec {
                    Section::Cleat { .. } => vec![*height_m; n],
                    _ => (0..=n).map(|i| height_m * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())).collect(),
                };
                // cleat: samples start..start+n raised; bump: start-1 ..= start+n-1 (ends at 0)
                let (fstart, fshape) = match sec {
                    Section::Cleat { .. } => (start, shape),
                    _ => (start - 1, shape),
                };
                push_flat(&mut base, n, level);
                if z_range_m.is_some() && spec.width_m.is_none() {
                    return Err(bad(format!("{what}: z_range_m needs a 3D road (set width_m and lateral_spacing_m)")));
                }
                features.push((fstart, fshape, *z_range_m));
            }
            Section::Iso8608 { class, length_m, seed, band_cycles_per_m } => {
                let c = class.chars().next().filter(|_| class.len() == 1).ok_or_else(|| bad(format!("{what}: class '{class}': expected one letter A–H")))?;
                let iso = Iso8608Spec {
                    class: c,
                    length_m: *length_m,
                    spacing_m: dx,
                    seed: *seed,
                    band_cycles_per_m: band_cycles_per_m.map(|b| (b[0], b[1])),
                    gd_n0_m3: None,
                };
                let h = generate_heights(&iso).map_err(|e| bad(format!("{what}: {e}")))?;
                let h0 = h[0];
                for v in &h[1..] {
                    base.push(level + v - h0);
                }
                level += h[h.len() - 1] - h0;
            }
        }
        if base.len() as u64 > MAX_VALUES {
            return Err(bad(format!("more than {MAX_VALUES} samples")));
        }
    }
    // a trailing step needs a sample to show
    if (base[base.len() - 1] - level).abs() > 0.0 {
        base.push(level);
    }
    if base.len() < 2 {
        base.push(level);
    }
    let n = base.len();
    let s = Axis::Uniform { first: 0.0, step: dx, n };
    let apply = |h: &mut [f64], stride: usize, col: usize| {
        for (start, shape, _) in &features {
            for (i, v) in shape.iter().enumerate() {
                if start + i < n {
                    h[(start + i) * stride + col] += v;
                }
            }
        }
    };
    // Finite inputs can still add up to an overflow (two steps of 1e308 m): refuse it.
    let finite = |h: &[f64], stride: usize| -> Result<(), RoadError> {
        match h.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(bad(format!(
                "the composed height at s = {} m is {} (the section heights add up beyond the range of numbers)",
                (i / stride) as f64 * dx,
                h[i]
            ))),
            None => Ok(()),
        }
    };
    match (spec.width_m, spec.lateral_spacing_m) {
        (None, None) => {
            let mut h = base;
            apply(&mut h, 1, 0);
            finite(&h, 1)?;
            Ok(Road::new(Geometry::Profile(Profile::new(s, h))))
        }
        (Some(w), Some(dz)) => {
            if !(w > 0.0 && dz > 0.0 && dz <= w) {
                return Err(bad(format!("width_m = {w}, lateral_spacing_m = {dz}: expected 0 < spacing ≤ width")));
            }
            let nz = (w / dz).round() as usize + 1;
            if (n as u64) * (nz as u64) > MAX_VALUES {
                return Err(bad(format!("{n} × {nz} grid exceeds the limit of {MAX_VALUES} values")));
            }
            let zs: Vec<f64> = (0..nz).map(|j| -w / 2.0 + j as f64 * dz).collect();
            let mut h = vec![0.0; n * nz];
            for i in 0..n {
                for j in 0..nz {
                    h[i * nz + j] = base[i];
                }
            }
            for (start, shape, zr) in &features {
                for (j, &z) in zs.iter().enumerate() {
                    if let Some([a, b]) = zr {
                        if z < a.min(*b) - 1e-12 || z > a.max(*b) + 1e-12 {
                            continue;
                        }
                    }
                    for (i, v) in shape.iter().enumerate() {
                        if start + i < n {
                            h[(start + i) * nz + j] += v;
                        }
                    }
                }
            }
            finite(&h, nz)?;
            Ok(Road::new(Geometry::Surface(Surface {
                s,
                z: Axis::Uniform { first: zs[0], step: dz, n: nz },
                height_m: h,
                border_s: Border::default(),
                border_z: Border::default(),
            })))
        }
        _ => Err(bad("width_m and lateral_spacing_m must be given together".into())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two steps of 1e308 m are each finite, their sum is not: refused, naming where; a NaN
    /// height is refused naming its section.
    #[test]
    fn hostile_heights_that_overflow_are_refused() {
        let spec: RoadSpec = toml::from_str(
            "spacing_m = 0.01\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n[[section]]\nkind = \"step\"\nheight_m = 1e308\n[[section]]\nkind = \"step\"\nheight_m = 1e308\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n",
        )
        .unwrap();
        let e = compose_road(&spec).unwrap_err().to_string();
        assert!(e.contains("the composed height at s = ") && e.contains("inf"), "{e}");
        let mut spec = spec;
        spec.sections[1] = Section::Cleat { height_m: f64::NAN, length_m: 0.1, z_range_m: None };
        let e = compose_road(&spec).unwrap_err().to_string();
        assert!(e.contains("section 2: height_m = NaN"), "{e}");
    }
}
