//! Dispersion map of the rolling tyre (paper Fig. 4, Eq. 1; DESIGN.md §5).
//!
//! Radial receptance of every node of a circumferential line for a radial force at the contact
//! point, at each frequency. Each half of the line — downstream (where material goes) and
//! upstream — is sampled from the drive point outwards, `s_j = a·2πj/N`, j = 0..N/2, weighted
//! by a half-Hann taper `w_j = ½(1 + cos(πj/(N/2)))` (1 at the drive point, 0 at the
//! antipode, so the cut end does not leak), zero-padded to the full circumference `2πa` and
//! Fourier transformed with `e^{+iks}`: `X(k_n) = Σ_j w_j u_j e^{+i k_n s_j} / Σ_j w_j`,
//! `k_n = n/a`. A wave travelling away from the drive point, `e^{i(ωt − ks)}`, shows at
//! `k > 0`; the level is `20 log10 |X|` in dB re 1 m/N.
//!
//! Kim–Bolton (Eq. 1): a wave of wave number n seen from the fixed frame is Doppler-shifted by
//! the material's motion, `f = f_n ± n|Ω|/2π`: `+` for waves travelling downstream (with the
//! material), `−` upstream. `f_n` are the damped Ω = 0 frequencies `√(ω_n² − D_nn²/4)/2π`.
//! The shift is exact for radial-only modes (the analytic ring); the FE ring's in-plane
//! bending waves shift by `nΩ(n² − 1)/(n² + 1)` instead (DESIGN.md §4).

use super::probe::{contact_node, probe_rows, Direction, Probe};
use super::receptance::{DirectReceptance, Method, Poles};
use super::FrequencyError;
use crate::modal_base::{classify_all, ModalBase};
use crate::rotation::RotatingModel;
use crate::units::{hz_to_rad_per_s, TWO_PI};
use faer::{c64, Mat};

/// A half of the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Where material comes from (leading side for forward travel, x > 0).
    Upstream,
    /// Where material goes (trailing side for forward travel, x < 0).
    Downstream,
}

impl Side {
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Upstream => "upstream",
            Side::Downstream => "downstream",
        }
    }
}

/// Direction of increasing θ that is downstream: −1 for Ω < 0 (and for Ω = 0, taken as
/// forward travel), +1 for Ω > 0.
pub fn downstream_sign(omega: f64) -> i64 {
    if omega > 0.0 {
        1
    } else {
        -1
    }
}

/// The level map.
#[derive(Debug, Clone)]
pub struct DispersionMap {
    pub omega_rad_per_s: f64,
    pub radius_m: f64,
    pub frequency_hz: Vec<f64>,
    /// Wave numbers n = 0..=n_max.
    pub n: Vec<usize>,
    /// Level, dB re 1 m/N, `[frequency][n]`.
    pub downstream_db: Vec<Vec<f64>>,
    pub upstream_db: Vec<Vec<f64>>,
    /// Ω = 0 modes: (damped frequency Hz, wave number n).
    pub modes: Vec<(f64, usize)>,
}

impl DispersionMap {
    /// Level map of one side.
    pub fn side(&self, s: Side) -> &Vec<Vec<f64>> {
        match s {
            Side::Downstream => &self.downstream_db,
            Side::Upstream => &self.upstream_db,
        }
    }

    /// Kim–Bolton ridge of each Ω = 0 mode on a side: (n, f_n ± n|Ω|/2π), Hz.
    pub fn kim_bolton(&self, s: Side) -> Vec<(usize, f64)> {
        let shift = self.omega_rad_per_s.abs() / TWO_PI;
        let sign = if s == Side::Downstream { 1.0 } else { -1.0 };
        self.modes.iter().map(|&(f, n)| (n, f + sign * n as f64 * shift)).collect()
    }

    /// Wave number of n, 1/m.
    pub fn wavenumber_per_m(&self, n: usize) -> f64 {
        n as f64 / self.radius_m
    }
}

/// Compute the dispersion map on the first circumferential line (must be uniform), wave numbers
/// n = 0..=n_max (≤ N/2).
pub fn dispersion_map(
    model: &RotatingModel,
    base: &ModalBase,
    omega: f64,
    frequency_hz: &[f64],
    method: Method,
    n_max: usize,
) -> Result<DispersionMap, FrequencyError> {
    let line = base.lines.first().ok_or_else(|| FrequencyError::Invalid("the model has no circumferential line".into()))?;
    let nl = line.nodes.len();
    let dth = TWO_PI / nl as f64;
    let uniform = line.theta_rad.iter().enumerate().all(|(i, t)| (t - line.theta_rad[0] - i as f64 * dth).abs() < 1e-9);
    if !uniform {
        return Err(FrequencyError::Invalid("the dispersion map needs a uniform circumferential line (spatial FFT)".into()));
    }
    if n_max > nl / 2 {
        return Err(FrequencyError::Invalid(format!("wave numbers up to {n_max} exceed N/2 = {} of the line", nl / 2)));
    }
    let drive = contact_node(base);
    let ic = line.nodes.iter().position(|&n| n == drive).ok_or_else(|| {
        FrequencyError::Invalid(format!("the contact node {drive} is not on the first circumferential line"))
    })?;
    let resp: Vec<Probe> =
        line.nodes.iter().map(|&n| Probe::along(base, n, Direction::Radial)).collect::<Result<_, _>>()?;
    let exc = [Probe::along(base, drive, Direction::Radial)?];
    let (phi_r, phi_c) = (probe_rows(base, &resp), probe_rows(base, &exc));
    let w: Vec<f64> = frequency_hz.iter().map(|&f| hz_to_rad_per_s(f)).collect();
    let h: Vec<Mat<c64>> = match method {
        Method::Direct => DirectReceptance::new(model, omega, phi_r.as_ref(), phi_c.as_ref()).sweep(&w)?,
        Method::Modal => Poles::new(model, omega)?.project(phi_r.as_ref(), phi_c.as_ref()).sweep(&w),
    };
    let half = nl / 2;
    let taper: Vec<f64> = (0..=half).map(|j| 0.5 * (1.0 + (std::f64::consts::PI * j as f64 / half as f64).cos())).collect();
    let wsum: f64 = taper.iter().sum();
    let sgn = downstream_sign(omega);
    let idx = |j: usize, dir: i64| (ic as i64 + dir * j as i64).rem_euclid(nl as i64) as usize;
    // e^{+i 2π n j / N}
    let twiddle: Vec<Vec<c64>> = (0..=n_max)
        .map(|n| (0..=half).map(|j| c64::cis(TWO_PI * (n * j % nl) as f64 / nl as f64)).collect())
        .collect();
    let spectrum = |hf: &Mat<c64>, dir: i64| -> Vec<f64> {
        (0..=n_max)
            .map(|n| {
                let mut acc = c64::new(0.0, 0.0);
                for j in 0..=half {
                    acc += hf[(idx(j, dir), 0)] * twiddle[n][j] * taper[j];
                }
                crate::units::amplitude_db(acc.norm() / wsum, 1e-300)
            })
            .collect()
    };
    let downstream_db = h.iter().map(|hf| spectrum(hf, sgn)).collect();
    let upstream_db = h.iter().map(|hf| spectrum(hf, -sgn)).collect();
    let classes = classify_all(base);
    let mut modes = Vec::new();
    for (k, &wk) in model.omega_k.iter().enumerate() {
        let d = model.damping_diag[k];
        let wd2 = wk * wk - 0.25 * d * d;
        if wd2 > 0.0 && classes[k].n >= 1 {
            modes.push((wd2.sqrt() / TWO_PI, classes[k].n));
        }
    }
    Ok(DispersionMap {
        omega_rad_per_s: omega,
        radius_m: {
            let p = base.nodes_undeformed[line.nodes[0]];
            p[0].hypot(p[1])
        },
        frequency_hz: frequency_hz.to_vec(),
        n: (0..=n_max).collect(),
        downstream_db,
        upstream_db,
        modes,
    })
}
