//! A road's centre line as a road engineer reads it: RMS about the mean and about the best-fit
//! line, the displacement PSD by Welch's method with its fitted ISO 8608 class
//! (`G_d(n) = G_d(n₀)(n/n₀)^−2`, [`super::iso8608`]), and the IRI (ASTM E1926 Golden Car,
//! [`super::iri`]). `rolltyre road info` prints and plots it.

use super::iso8608;
use super::{iri, Road};

/// Analysis of a road's centre line.
pub struct Analysis {
    pub length_m: f64,
    pub spacing_m: f64,
    pub rms_m: f64,
    pub rms_detrended_m: f64,
    pub fit: Option<iso8608::ClassFit>,
    pub iri_m_per_km: Option<f64>,
    pub psd: (Vec<f64>, Vec<f64>),
}

/// Resample the centre line to a uniform spacing (the mean spacing) if needed.
pub fn uniform_centre_line(r: &Road) -> (Vec<f64>, Vec<f64>, f64) {
    let dx = r.spacing_m();
    let (s, h) = r.centre_line();
    if matches!(r.geometry.s_axis(), Some(super::Axis::Uniform { .. })) {
        return (s, h, dx);
    }
    let (s0, s1) = r.s_range_m();
    // The mean spacing of a non-uniform axis cannot ask for more samples than a road may hold.
    let n = (((s1 - s0) / dx).round().min(super::MAX_VALUES as f64) as usize).saturating_add(1);
    let s: Vec<f64> = (0..n).map(|i| s0 + i as f64 * dx).collect();
    let h = s.iter().map(|&x| r.height_m(x, 0.0)).collect();
    (s, h, dx)
}

/// Length, spacing, RMS (about the mean and about the least-squares line), the fitted ISO 8608
/// class of the Welch PSD, and the IRI of a road's centre line (resampled uniformly first).
pub fn analyse(r: &Road) -> Analysis {
    let (s, h, dx) = uniform_centre_line(r);
    let n = h.len() as f64;
    let mean = h.iter().sum::<f64>() / n;
    let rms = (h.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    // detrend (least-squares line) for the measured-elevation case
    let sm = s.iter().sum::<f64>() / n;
    let sxx: f64 = s.iter().map(|x| (x - sm).powi(2)).sum();
    // (a spacing so small that the spread of s underflows has no trend to remove)
    let b = if sxx > 0.0 { s.iter().zip(&h).map(|(x, y)| (x - sm) * (y - mean)).sum::<f64>() / sxx } else { 0.0 };
    let b = if b.is_finite() { b } else { 0.0 };
    let rms_d = (s.iter().zip(&h).map(|(x, y)| (y - mean - b * (x - sm)).powi(2)).sum::<f64>() / n).sqrt();
    let seg = iso8608::default_segment(h.len());
    let psd = if h.len() >= 16 { iso8608::welch_psd(&h, dx, seg) } else { (vec![], vec![]) };
    let fit = iso8608::fit_class(&psd.0, &psd.1, None);
    let iri = iri::iri_m_per_km(&h, dx);
    let (s0, s1) = r.s_range_m();
    Analysis { length_m: s1 - s0, spacing_m: dx, rms_m: rms, rms_detrended_m: rms_d, fit, iri_m_per_km: iri, psd }
}

