//! Mode classification: circumferential wave number n and type (radial, tangential, lateral,
//! rigid), from the shape's polar components along the circumferential lines.
//!
//! Along each line, the displacement at material angle θ_j is split into radial
//! `e_r = (cos θ, sin θ, 0)`, tangential `e_t = (−sin θ, cos θ, 0)` and lateral `e_z` parts.
//! Each part's complex Fourier coefficients `c_k = Σ_j u_j e^{−ikθ_j} w_j` (trapezoid weights
//! `w_j`, so a non-uniform line works too) give the energy per signed wave number k.

use super::{DofKind, ModalBase};
use faer::c64;
use serde::Serialize;

/// Dominant character of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeType {
    /// Mostly radial displacement.
    Radial,
    /// Mostly tangential (circumferential) displacement.
    Tangential,
    /// Mostly lateral (axial, along z) displacement.
    Lateral,
    /// A rigid-body mode (ω ≈ 0).
    Rigid,
}

impl ModeType {
    pub fn as_str(self) -> &'static str {
        match self {
            ModeType::Radial => "radial",
            ModeType::Tangential => "tangential",
            ModeType::Lateral => "lateral",
            ModeType::Rigid => "rigid",
        }
    }
}

/// Classification of one mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeClass {
    /// Circumferential wave number n ≥ 0.
    pub n: usize,
    pub kind: ModeType,
    /// Fractions of the line energy in radial, tangential and lateral motion.
    pub radial_fraction: f64,
    pub tangential_fraction: f64,
    pub lateral_fraction: f64,
}

/// Energy of a (complex) field per signed wave number k ∈ [−kmax, kmax], summed over lines,
/// separately for radial, tangential and lateral parts: `out[part][k + kmax]`.
/// `u` is indexed by DOF row.
pub fn line_spectrum(base: &ModalBase, u: &[c64], kmax: usize) -> [Vec<f64>; 3] {
    let map = base.dof_map();
    let nk = 2 * kmax + 1;
    let mut out = [vec![0.0; nk], vec![0.0; nk], vec![0.0; nk]];
    let zero = c64::new(0.0, 0.0);
    let mut acc = [vec![zero; nk], vec![zero; nk], vec![zero; nk]];
    let get = |node: usize, kind: DofKind| -> c64 {
        map[node][kind.code() as usize].map(|r| u[r]).unwrap_or(c64::new(0.0, 0.0))
    };
    for line in &base.lines {
        let nl = line.nodes.len();
        let th = &line.theta_rad;
        let mut parts: [Vec<c64>; 3] = [Vec::with_capacity(nl), Vec::with_capacity(nl), Vec::with_capacity(nl)];
        let mut w = Vec::with_capacity(nl);
        for j in 0..nl {
            let node = line.nodes[j];
            let (c, s) = (th[j].cos(), th[j].sin());
            let ux = get(node, DofKind::Ux);
            let uy = get(node, DofKind::Uy);
            let ur = ux * c + uy * s + get(node, DofKind::Radial);
            let ut = -ux * s + uy * c;
            parts[0].push(ur);
            parts[1].push(ut);
            parts[2].push(get(node, DofKind::Uz));
            let prev = th[(j + nl - 1) % nl];
            let next = th[(j + 1) % nl];
            let d = (next - prev).rem_euclid(crate::units::TWO_PI);
            w.push(0.5 * d);
        }
        // e^{−ikθ_j} for k = −kmax..kmax by repeated multiplication with e^{−iθ_j}.
        for j in 0..nl {
            let step = c64::new(th[j].cos(), -th[j].sin());
            let start = c64::new((kmax as f64 * th[j]).cos(), (kmax as f64 * th[j]).sin());
            let vals = [parts[0][j] * w[j], parts[1][j] * w[j], parts[2][j] * w[j]];
            let mut e = start;
            for kk in 0..nk {
                for pi in 0..3 {
                    acc[pi][kk] += vals[pi] * e;
                }
                e *= step;
            }
        }
        for pi in 0..3 {
            for kk in 0..nk {
                out[pi][kk] += acc[pi][kk].norm_sqr();
                acc[pi][kk] = c64::new(0.0, 0.0);
            }
        }
    }
    out
}

/// Classify mode `k` of `base`. `rigid_below_rad_per_s`: frequencies below it are rigid.
pub fn classify_mode(base: &ModalBase, k: usize, rigid_below_rad_per_s: f64) -> ModeClass {
    let u: Vec<c64> = (0..base.n_dofs()).map(|i| c64::new(base.phi[(i, k)], 0.0)).collect();
    let kmax = base.lines.iter().map(|l| l.nodes.len()).min().unwrap_or(2) / 2;
    let spec = line_spectrum(base, &u, kmax);
    let totals: Vec<f64> = spec.iter().map(|s| s.iter().sum()).collect();
    let all: f64 = totals.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let mut best = (0usize, -1.0f64);
    for n in 0..=kmax {
        let e: f64 = (0..3).map(|p| spec[p][kmax + n] + if n > 0 { spec[p][kmax - n] } else { 0.0 }).sum();
        if e > best.1 * (1.0 + 1e-9) {
            best = (n, e);
        }
    }
    let fr = [totals[0] / all, totals[1] / all, totals[2] / all];
    let kind = if base.omega_rad_per_s[k] < rigid_below_rad_per_s {
        ModeType::Rigid
    } else if fr[0] >= fr[1] && fr[0] >= fr[2] {
        ModeType::Radial
    } else if fr[1] >= fr[2] {
        ModeType::Tangential
    } else {
        ModeType::Lateral
    };
    ModeClass { n: best.0, kind, radial_fraction: fr[0], tangential_fraction: fr[1], lateral_fraction: fr[2] }
}

/// Classify every mode, with the rigid threshold at 1e-4 × the highest kept frequency.
pub fn classify_all(base: &ModalBase) -> Vec<ModeClass> {
    let wmax = base.omega_rad_per_s.iter().cloned().fold(0.0, f64::max);
    (0..base.n_modes()).map(|k| classify_mode(base, k, 1e-4 * wmax)).collect()
}
