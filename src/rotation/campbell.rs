//! Campbell diagram: the rolling tyre's natural frequencies against speed, each branch
//! labelled by circumferential wave number n, type and travelling direction.
//!
//! For an eigenvalue λ = −σ + iω (ω ≥ 0) with eigenvector η, the physical field `u = Φη`
//! along the circumferential lines is split into signed harmonics `e^{ikθ}`; a component
//! `e^{i(kθ + ωt)}` travels at dθ/dt = −ω/k. Energy travelling with the rotation (sign of Ω)
//! is *forward*, against it *backward*. Forward waves rise in frequency with speed, backward
//! waves fall (Kim–Bolton, Eq. 1); the first speed where a backward branch reaches 0 Hz is
//! the critical (standing-wave) speed.

use super::{RotatingModel, RotationError};
use crate::modal_base::{classify_all, line_spectrum, ModalBase, ModeType};
use crate::units::{kmh_to_m_per_s, rad_per_s_to_hz, spin_rad_per_s};
use faer::c64;
use rayon::prelude::*;
use serde::Serialize;

/// Travelling direction of a rolling-tyre mode, seen from the fixed frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Travels with the rotation.
    Forward,
    /// Travels against the rotation.
    Backward,
    /// Standing wave (Ω = 0, n = 0, or no dominant direction).
    Standing,
}

impl Direction {
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::Standing => "standing",
        }
    }
}

/// One eigenvalue of the rolling tyre at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct CampbellPoint {
    pub speed_kmh: f64,
    pub spin_rad_per_s: f64,
    /// Damped natural frequency Im λ / 2π, Hz (0 for an overdamped or static root).
    pub frequency_hz: f64,
    /// Decay rate −Re λ, 1/s (negative: unstable).
    pub decay_rate_per_s: f64,
    /// −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Circumferential wave number of the dominant non-rotating mode.
    pub n: usize,
    pub mode_type: ModeType,
    pub direction: Direction,
    /// Index of the dominant non-rotating mode.
    pub dominant_mode: usize,
}

/// All points of a Campbell diagram.
#[derive(Debug, Clone, Serialize)]
pub struct CampbellDiagram {
    pub model: String,
    pub formulation: String,
    pub points: Vec<CampbellPoint>,
}

/// Label the eigenvalues of A(Ω) at one speed.
pub fn label_eigen(
    base: &ModalBase,
    model: &RotatingModel,
    classes: &[crate::modal_base::ModeClass],
    speed_kmh: f64,
    omega: f64,
) -> Result<Vec<CampbellPoint>, RotationError> {
    let m = model.m();
    let eig = model.eigen(omega)?;
    let kmax = base.lines.iter().map(|l| l.nodes.len()).min().unwrap_or(2) / 2;
    let mut pts = Vec::new();
    let scale = model.omega_k.iter().cloned().fold(0.0, f64::max).max(1.0);
    for (idx, lam) in eig.values.iter().enumerate() {
        // One of each conjugate pair: keep Im λ > 0, and real roots.
        let real_root = lam.im.abs() <= 1e-9 * scale;
        if lam.im < 0.0 && !real_root {
            continue;
        }
        if real_root && lam.im < 0.0 {
            continue;
        }
        let eta: Vec<c64> = (0..m).map(|k| eig.vectors[(k, idx)]).collect();
        let dominant = (0..m)
            .max_by(|&a, &b| eta[a].norm().partial_cmp(&eta[b].norm()).unwrap())
            .unwrap_or(0);
        let direction = if omega == 0.0 || real_root {
            Direction::Standing
        } else {
            let u: Vec<c64> = (0..base.n_dofs())
                .map(|i| (0..m).fold(c64::new(0.0, 0.0), |acc, k| acc + eta[k] * base.phi[(i, k)]))
                .collect();
            let spec = line_spectrum(base, &u, kmax);
            let (mut fwd, mut bwd) = (0.0, 0.0);
            for kk in 0..(2 * kmax + 1) {
                let k = kk as i64 - kmax as i64;
                if k == 0 {
                    continue;
                }
                let e: f64 = (0..3).map(|p| spec[p][kk]).sum();
                if (k as f64) * omega.signum() < 0.0 {
                    fwd += e;
                } else {
                    bwd += e;
                }
            }
            let r = (fwd - bwd) / (fwd + bwd).max(f64::MIN_POSITIVE);
            if r > 0.2 {
                Direction::Forward
            } else if r < -0.2 {
                Direction::Backward
            } else {
                Direction::Standing
            }
        };
        let norm = lam.norm();
        pts.push(CampbellPoint {
            speed_kmh,
            spin_rad_per_s: omega,
            frequency_hz: if real_root { 0.0 } else { rad_per_s_to_hz(lam.im) },
            decay_rate_per_s: -lam.re,
            damping_ratio: if norm > 0.0 { -lam.re / norm } else { 0.0 },
            n: classes[dominant].n,
            mode_type: classes[dominant].kind,
            direction,
            dominant_mode: dominant,
        });
    }
    pts.sort_by(|a, b| a.frequency_hz.partial_cmp(&b.frequency_hz).unwrap().then(a.dominant_mode.cmp(&b.dominant_mode)));
    Ok(pts)
}

/// Campbell diagram over `speeds_kmh` (forward speeds; Ω = −v/r), in parallel over speeds.
pub fn campbell(base: &ModalBase, model: &RotatingModel, speeds_kmh: &[f64]) -> Result<CampbellDiagram, RotationError> {
    let classes = classify_all(base);
    let per_speed: Vec<Result<Vec<CampbellPoint>, RotationError>> = speeds_kmh
        .par_iter()
        .map(|&v| {
            crate::interrupt::checkpoint("speed");
            let omega = spin_rad_per_s(kmh_to_m_per_s(v), model.rolling_radius_m);
            label_eigen(base, model, &classes, v, omega)
        })
        .collect();
    let mut points = Vec::new();
    for r in per_speed {
        points.extend(r?);
    }
    Ok(CampbellDiagram { model: base.name.clone(), formulation: model.ops.formulation.as_str().into(), points })
}
