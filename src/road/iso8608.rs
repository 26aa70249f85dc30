//! ISO 8608 road roughness: classes, a seeded generator, Welch PSD and class fit.
//!
//! Displacement PSD (one-sided, in spatial frequency n, cycles/m):
//! $$ G_d(n) = G_d(n_0)\,(n/n_0)^{-2}, \qquad n_0 = 0.1\ \text{cycles/m}, $$
//! classes A–H with geometric-mean `G_d(n_0)` = 16·4^k × 10⁻⁶ m³ (k = 0…7) and bounds at the
//! geometric midpoints (×2 and ÷2 of the mean; A has no lower, H no upper bound).
//!
//! **Generator.** A sum of cosines on the frequency lines `n_k = k/L_p` of a periodic profile
//! of length `L_p = M·Δ` (`M` ≥ the number of samples, the next even 5-smooth FFT size; the
//! profile is truncated to the samples asked for), evaluated by one inverse real FFT:
//! $$ h(x_j) = \sum_{k:\,n_k\in[n_{lo},n_{hi}]} \sqrt{2\,G_d(n_k)\,\Delta n}\;\cos(2\pi n_k x_j + \varphi_k), $$
//! with deterministic amplitudes (so the periodogram has no scatter) and phases `φ_k` uniform
//! in [0, 2π) from [`SplitMix64`] seeded by the user's seed, drawn in order k = 1, 2, … —
//! the same seed gives the same profile on every machine.
//!
//! **Welch PSD.** Segments of `2^m` samples (the largest with at least ~4 half-overlapping
//! segments, capped at 2^16), linear trend removed per segment, Hann window, 50 % overlap,
//! one-sided, normalised so that `∫ G dn` = variance. **Class fit**: the PSD is averaged in
//! 1/3-octave bands inside [0.011, 2.83] cycles/m (ISO 8608's range) and the band values, each
//! scaled by `(n/n₀)²`, are averaged in log: `G_d(n_0)` is their geometric mean.

use super::{Axis, Geometry, Profile, Road, RoadError};
use realfft::RealFftPlanner;
use rustfft::num_complex::Complex;

/// Reference spatial frequency n₀ (cycles/m).
pub const N0_CYCLES_PER_M: f64 = 0.1;
/// ISO 8608 classification range of spatial frequency (cycles/m).
pub const ISO_BAND_CYCLES_PER_M: (f64, f64) = (0.011, 2.83);
/// Class letters.
pub const CLASSES: [char; 8] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'];

/// Geometric-mean `G_d(n₀)` of a class (m³), `None` for an unknown letter.
pub fn class_gd_n0_m3(class: char) -> Option<f64> {
    let k = CLASSES.iter().position(|&c| c == class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// Lower and upper bounds of `G_d(n₀)` for a class (m³); 0 and ∞ at the ends.
pub fn class_bounds_m3(class: char) -> Option<(f64, f64)> {
    let g = class_gd_n0_m3(class)?;
    let c = class.to_ascii_uppercase();
    let lo = if c == 'A' { 0.0 } else { g / 2.0 };
    let hi = if c == 'H' { f64::INFINITY } else { g * 2.0 };
    Some((lo, hi))
}

/// The class whose bounds contain `gd_n0_m3`.
pub fn class_of(gd_n0_m3: f64) -> char {
    for &c in &CLASSES {
        let (_, hi) = class_bounds_m3(c).unwrap();
        if gd_n0_m3 < hi {
            return c;
        }
    }
    'H'
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed 64-bit generator whose output is
/// fixed by its seed on every platform. Used for the random phases.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// What to generate.
#[derive(Debug, Clone)]
pub struct Iso8608Spec {
    pub class: char,
    pub length_m: f64,
    pub spacing_m: f64,
    pub seed: u64,
    /// Spatial-frequency band (cycles/m); `None` = default `[0.011, 1/(4Δ)]`.
    pub band_cycles_per_m: Option<(f64, f64)>,
    /// Override the class mean `G_d(n₀)` (m³).
    pub gd_n0_m3: Option<f64>,
}

impl Iso8608Spec {
    pub fn band(&self) -> (f64, f64) {
        self.band_cycles_per_m.unwrap_or((ISO_BAND_CYCLES_PER_M.0, 0.25 / self.spacing_m))
    }
}

/// Period of the generated profile in samples: the smallest even number ≥ `n` with no prime
/// factor above 5 (a fast FFT size). The profile is that period, truncated to `n` samples.
pub fn fft_length(n: usize) -> usize {
    let mut m = n + (n % 2);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 2;
    }
}

/// Generate heights at `x_j = j·Δ`, `j = 0..=round(L/Δ)` (m).
pub fn generate_heights(spec: &Iso8608Spec) -> Result<Vec<f64>, RoadError> {
    let gd = match spec.gd_n0_m3 {
        Some(g) => g,
        None => class_gd_n0_m3(spec.class).ok_or_else(|| RoadError::Invalid(format!("ISO 8608 class '{}': expected A to H", spec.class)))?,
    };
    if !(spec.spacing_m > 0.0) || !(spec.length_m > spec.spacing_m) || !spec.length_m.is_finite() {
        return Err(RoadError::Invalid(format!(
            "length {} m at spacing {} m: expected spacing > 0 and length > spacing",
            spec.length_m, spec.spacing_m
        )));
    }
    let n_samples = (spec.length_m / spec.spacing_m).round() as u64 + 1;
    if n_samples > super::MAX_VALUES {
        return Err(RoadError::Invalid(format!("{n_samples} samples exceeds the limit of {}", super::MAX_VALUES)));
    }
    let (lo, hi) = spec.band();
    let nyq = 0.5 / spec.spacing_m;
    if !(lo > 0.0 && hi > lo && hi <= nyq * (1.0 + 1e-12)) {
        return Err(RoadError::Invalid(format!(
            "band {lo}..{hi} cycles/m: expected 0 < low < high ≤ Nyquist {nyq} cycles/m"
        )));
    }
    let n = n_samples as usize;
    let m = fft_length(n);
    let lp = m as f64 * spec.spacing_m;
    let dn = 1.0 / lp;
    let mut rng = SplitMix64(spec.seed);
    let mut planner = RealFftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(m);
    let mut spec_buf = ifft.make_input_vec();
    for (k, c) in spec_buf.iter_mut().enumerate().skip(1) {
        let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
        let nk = k as f64 * dn;
        if nk < lo || nk > hi || k == m / 2 {
            *c = Complex::new(0.0, 0.0);
            continue;
        }
        let a = (2.0 * gd * (nk / N0_CYCLES_PER_M).powi(-2) * dn).sqrt();
        // x_j = Σ_k X_k e^{2πi jk/m} + c.c.  ⇒ X_k = a/2 e^{iφ}
        *c = Complex::from_polar(a / 2.0, phi);
    }
    spec_buf[0] = Complex::new(0.0, 0.0);
    let mut out = ifft.make_output_vec();
    ifft.process(&mut spec_buf, &mut out).map_err(|e| RoadError::Invalid(format!("FFT: {e}")))?;
    out.truncate(n);
    Ok(out)
}

/// A generated ISO 8608 profile as a road (s from 0).
pub fn generate(spec: &Iso8608Spec) -> Result<Road, RoadError> {
    let h = generate_heights(spec)?;
    let n = h.len();
    Ok(Road::new(Geometry::Profile(Profile::new(Axis::Uniform { first: 0.0, step: spec.spacing_m, n }, h))))
}

/// The slow oracle of the generator: the cosine sum evaluated directly at one `x` (m).
pub fn generate_direct_at(spec: &Iso8608Spec, x_m: f64) -> f64 {
    let gd = spec.gd_n0_m3.or(class_gd_n0_m3(spec.class)).unwrap();
    let n = (spec.length_m / spec.spacing_m).round() as usize + 1;
    let m = fft_length(n);
    let dn = 1.0 / (m as f64 * spec.spacing_m);
    let (lo, hi) = spec.band();
    let mut rng = SplitMix64(spec.seed);
    let mut sum = 0.0;
    for k in 1..=m / 2 {
        let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
        let nk = k as f64 * dn;
        if nk < lo || nk > hi || k == m / 2 {
            continue;
        }
        let a = (2.0 * gd * (nk / N0_CYCLES_PER_M).powi(-2) * dn).sqrt();
        sum += a * (2.0 * std::f64::consts::PI * nk * x_m + phi).cos();
    }
    sum
}

/// One-sided Welch PSD of uniformly sampled heights (m³ vs cycles/m), segment length
/// `seg` samples (power of two ≤ len). Returns (n, G) excluding n = 0.
pub fn welch_psd(h: &[f64], spacing_m: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    let seg = seg.min(h.len()).max(8);
    let step = seg / 2;
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let w: Vec<f64> = (0..seg).map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos()).collect();
    let wss: f64 = w.iter().map(|x| x * x).sum();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut buf = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    let mut count = 0;
    let mut start = 0;
    // linear detrend helpers
    let tm = (seg - 1) as f64 / 2.0;
    let tvar: f64 = (0..seg).map(|i| (i as f64 - tm).powi(2)).sum();
    while start + seg <= h.len() {
        let x = &h[start..start + seg];
        let mean = x.iter().sum::<f64>() / seg as f64;
        let slope = x.iter().enumerate().map(|(i, v)| (i as f64 - tm) * (v - mean)).sum::<f64>() / tvar;
        for i in 0..seg {
            buf[i] = (x[i] - mean - slope * (i as f64 - tm)) * w[i];
        }
        fft.process(&mut buf, &mut out).expect("fft length");
        for (a, c) in acc.iter_mut().zip(&out) {
            *a += c.norm_sqr();
        }
        count += 1;
        start += step;
    }
    let fs = 1.0 / spacing_m;
    let scale = 2.0 / (fs * wss * count.max(1) as f64);
    let nfreq: Vec<f64> = (1..=seg / 2).map(|k| k as f64 * fs / seg as f64).collect();
    let g: Vec<f64> = (1..=seg / 2).map(|k| acc[k] * scale * if k == seg / 2 { 0.5 } else { 1.0 }).collect();
    (nfreq, g)
}

/// Default Welch segment length for `n` samples at `spacing_m`: the largest power of two
/// giving at least ~4 segments, at most 2^16, at least 64.
pub fn default_segment(n: usize) -> usize {
    let mut seg = 64usize;
    while seg * 2 <= n / 2 && seg < 1 << 16 {
        seg *= 2;
    }
    seg.min(n.next_power_of_two())
}

/// Result of fitting an ISO 8608 class.
#[derive(Debug, Clone)]
pub struct ClassFit {
    pub gd_n0_m3: f64,
    pub class: char,
    /// Frequency band actually used (cycles/m).
    pub band_cycles_per_m: (f64, f64),
    /// Third-octave band centres and mean PSD in them (for plots and tests).
    pub bands: Vec<(f64, f64)>,
}

/// Fit `G_d(n₀)` with the ISO slope −2 over `band` (default the ISO range, clipped to what
/// the PSD resolves: above the second frequency line and below 1/(4Δ)).
pub fn fit_class(nfreq: &[f64], g: &[f64], band: Option<(f64, f64)>) -> Option<ClassFit> {
    let (mut lo, mut hi) = band.unwrap_or(ISO_BAND_CYCLES_PER_M);
    if nfreq.len() < 4 {
        return None;
    }
    lo = lo.max(2.0 * nfreq[0]);
    hi = hi.min(nfreq[nfreq.len() - 1] / 2.0);
    if !(hi > lo) {
        return None;
    }
    let mut bands = vec![];
    let ratio = 2f64.powf(1.0 / 6.0);
    let mut c = lo * ratio;
    while c / ratio < hi {
        let (a, b) = (c / ratio, (c * ratio).min(hi));
        let vals: Vec<f64> = nfreq.iter().zip(g).filter(|(n, _)| **n >= a && **n < b).map(|(_, v)| *v).collect();
        if !vals.is_empty() {
            bands.push((c, vals.iter().sum::<f64>() / vals.len() as f64));
        }
        c *= ratio * ratio;
    }
    let logs: Vec<f64> = bands.iter().filter(|b| b.1 > 0.0).map(|(n, v)| (v * (n / N0_CYCLES_PER_M).powi(2)).ln()).collect();
    if logs.is_empty() {
        return None;
    }
    let gd = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
    Some(ClassFit { gd_n0_m3: gd, class: class_of(gd), band_cycles_per_m: (lo, hi), bands })
}
