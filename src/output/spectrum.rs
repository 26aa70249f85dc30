//! Spectra of the hub forces for NVH: Welch power spectral density, ⅓-octave band levels
//! (IEC 61260-1, base 10), and order spectra against wheel rotation.
//!
//! **Welch PSD** (one-sided, density): the signal is cut into segments of `L` samples with
//! 50 % overlap; each segment has its mean removed and is weighted by the periodic Hann window
//! `w_j = ½ − ½ cos(2πj/L)`; with `X_k = Σ_j w_j x_j e^{−2πi jk/L}` (unnormalised, as RustFFT)
//! $$ P_k = \frac{c_k\,\overline{|X_k|^2}}{f_s \sum_j w_j^2},\qquad c_0 = c_{L/2} = 1,\ c_k = 2, $$
//! averaged over segments, in unit²/Hz at `f_k = k f_s / L`. So `Σ_k P_k Δf` is the mean
//! square of the windowed segments (Parseval), and a sinusoid of amplitude A puts A²/2 into
//! the bins of its peak. The segment length is the largest power of two ≤ n/4 (at least 16;
//! the whole record when shorter than 64 samples): about 7 averages with 50 % overlap.
//!
//! **⅓-octave bands** (IEC 61260-1:2014, base-10 system): exact mid-band frequencies
//! `f_m = 1000 · 10^{n/10}` Hz, band edges `f_m · 10^{∓1/20}`, and the nominal labels of the
//! standard (…, 31.5, 40, 50, 63, 80, 100, 125, …). The band power is the PSD integrated over
//! the band, each bin standing for `[f_k − Δf/2, f_k + Δf/2]` and counted by its overlap with
//! the band; the level is `10 log₁₀(power / 1 N²)` dB re 1 N (re 1 N·m for moments). A band is
//! reported when its lower edge is at least two bins above 0 and its upper edge below f_s/2.
//!
//! **Orders.** The signal is resampled at uniform wheel angle φ (linear interpolation), over
//! the whole revolutions it covers, then analysed like [`super::hub::amplitude_spectrum`] with
//! revolutions in place of seconds: order q = cycles per wheel revolution, amplitude in the
//! signal's unit. With constant spin the order is f / (|Ω| / 2π); with a changing speed the
//! angle domain keeps each order in one line (computed order tracking).
//!
//! [`welch_psd_dft`] is the slow, obviously correct oracle (a direct DFT per segment).

use std::f64::consts::TAU;

/// A one-sided power spectral density.
#[derive(Debug, Clone)]
pub struct Psd {
    pub frequency_hz: Vec<f64>,
    /// unit²/Hz
    pub density: Vec<f64>,
    pub segment_len: usize,
    pub segments: usize,
    pub resolution_hz: f64,
}

/// The segment length used by [`welch_psd`] for `n` samples.
pub fn default_segment_len(n: usize) -> usize {
    if n < 64 {
        return n;
    }
    let mut l = 16usize;
    while l * 2 <= n / 4 {
        l *= 2;
    }
    l
}

fn hann(l: usize) -> Vec<f64> {
    (0..l).map(|j| 0.5 - 0.5 * (TAU * j as f64 / l as f64).cos()).collect()
}

/// Segment starts for 50 % overlap.
fn starts(n: usize, l: usize) -> Vec<usize> {
    let step = (l / 2).max(1);
    let mut s = Vec::new();
    let mut a = 0;
    while a + l <= n {
        s.push(a);
        a += step;
    }
    s
}

fn finish(mut acc: Vec<f64>, l: usize, segs: usize, fs: f64, w: &[f64]) -> Psd {
    let u: f64 = w.iter().map(|v| v * v).sum();
    let nb = acc.len();
    for (k, a) in acc.iter_mut().enumerate() {
        let c = if k == 0 || (l % 2 == 0 && k == nb - 1) { 1.0 } else { 2.0 };
        *a *= c / (fs * u * segs as f64);
    }
    Psd {
        frequency_hz: (0..nb).map(|k| k as f64 * fs / l as f64).collect(),
        density: acc,
        segment_len: l,
        segments: segs,
        resolution_hz: fs / l as f64,
    }
}

/// Welch PSD of `x` sampled at `fs` Hz with segments of `l` samples (see the module docs).
/// `None` when there are fewer than 4 samples.
pub fn welch_psd(x: &[f64], fs: f64, l: usize) -> Option<Psd> {
    if x.len() < 4 || l < 4 || l > x.len() {
        return None;
    }
    let w = hann(l);
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(l);
    let mut buf = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let mut acc = vec![0.0; spec.len()];
    let st = starts(x.len(), l);
    for &a in &st {
        let seg = &x[a..a + l];
        let mean = seg.iter().sum::<f64>() / l as f64;
        for j in 0..l {
            buf[j] = (seg[j] - mean) * w[j];
        }
        fft.process(&mut buf, &mut spec).expect("FFT sizes match");
        for (s, c) in acc.iter_mut().zip(&spec) {
            *s += c.norm_sqr();
        }
    }
    Some(finish(acc, l, st.len(), fs, &w))
}

/// The oracle: the same estimate with a direct O(L²) DFT per segment.
pub fn welch_psd_dft(x: &[f64], fs: f64, l: usize) -> Option<Psd> {
    if x.len() < 4 || l < 4 || l > x.len() {
        return None;
    }
    let w = hann(l);
    let nb = l / 2 + 1;
    let mut acc = vec![0.0; nb];
    let st = starts(x.len(), l);
    for &a in &st {
        let seg = &x[a..a + l];
        let mean = seg.iter().sum::<f64>() / l as f64;
        for (k, s) in acc.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..l {
                let v = (seg[j] - mean) * w[j];
                let ph = -TAU * (j * k % l) as f64 / l as f64;
                re += v * ph.cos();
                im += v * ph.sin();
            }
            *s += re * re + im * im;
        }
    }
    Some(finish(acc, l, st.len(), fs, &w))
}

/// One ⅓-octave band (base 10).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Band {
    /// Band number n: f_m = 1000 · 10^{n/10} Hz (n = 0 is the 1 kHz band).
    pub index: i32,
    /// The standard's nominal label, Hz (31.5, 40, 50, …).
    pub nominal_hz: f64,
    /// Exact mid-band frequency, Hz.
    pub centre_hz: f64,
    pub lower_hz: f64,
    pub upper_hz: f64,
}

const NOMINAL: [f64; 10] = [100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0];

/// Band `n` (IEC 61260-1 base-10 mid-band frequency and edges, nominal label).
pub fn band(n: i32) -> Band {
    let centre = 1000.0 * 10f64.powf(n as f64 / 10.0);
    let decade = n.div_euclid(10);
    let nominal = NOMINAL[n.rem_euclid(10) as usize] * 10f64.powi(decade + 1);
    Band { index: n, nominal_hz: nominal, centre_hz: centre, lower_hz: centre * 10f64.powf(-0.05), upper_hz: centre * 10f64.powf(0.05) }
}

/// The bands that a PSD with resolution `df` up to `f_max` resolves (see the module docs).
pub fn bands_for(df: f64, f_max: f64) -> Vec<Band> {
    let mut out = Vec::new();
    for n in -30..=30 {
        let b = band(n);
        if b.lower_hz >= 2.0 * df && b.upper_hz <= f_max {
            out.push(b);
        }
    }
    out
}

/// ∫ PSD df over `[lo, hi]`, each bin standing for `[f_k − Δf/2, f_k + Δf/2]`.
pub fn band_power(psd: &Psd, lo: f64, hi: f64) -> f64 {
    let df = psd.resolution_hz;
    psd.frequency_hz
        .iter()
        .zip(&psd.density)
        .map(|(&f, &p)| {
            let overlap = ((f + 0.5 * df).min(hi) - (f - 0.5 * df).max(lo)).max(0.0);
            p * overlap
        })
        .sum()
}

/// A band and its level.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct BandLevel {
    #[serde(flatten)]
    pub band: Band,
    /// 10 log₁₀(band power / 1 unit²), dB.
    pub level_db: f64,
}

/// ⅓-octave band levels of a PSD (dB re 1 unit), over the bands it resolves.
pub fn third_octave_levels(psd: &Psd) -> Vec<BandLevel> {
    let f_max = psd.frequency_hz.last().copied().unwrap_or(0.0);
    bands_for(psd.resolution_hz, f_max)
        .into_iter()
        .map(|b| BandLevel { band: b, level_db: crate::units::power_db(band_power(psd, b.lower_hz, b.upper_hz), 1e-30) })
        .collect()
}

/// An order spectrum: (order, amplitude) with the number of revolutions it spans.
#[derive(Debug, Clone)]
pub struct OrderSpectrum {
    pub order: Vec<f64>,
    pub amplitude: Vec<f64>,
    pub revolutions: usize,
    pub samples_per_rev: usize,
}

/// Order spectrum of `x` given the wheel angle `angle_rad` (same length, monotonic; either
/// sign of rotation), resampled at `samples_per_rev` points per revolution over the whole
/// revolutions covered. `None` if less than one revolution is covered or φ is not monotonic.
pub fn order_spectrum(x: &[f64], angle_rad: &[f64], samples_per_rev: usize) -> Option<OrderSpectrum> {
    let n = x.len().min(angle_rad.len());
    if n < 4 || samples_per_rev < 4 {
        return None;
    }
    let sign = if angle_rad[n - 1] >= angle_rad[0] { 1.0 } else { -1.0 };
    let phi: Vec<f64> = angle_rad[..n].iter().map(|a| sign * (a - angle_rad[0])).collect();
    if phi.windows(2).any(|w| !(w[1] >= w[0])) {
        return None;
    }
    let revs = (phi[n - 1] / TAU).floor() as usize;
    if revs < 1 {
        return None;
    }
    let m = revs * samples_per_rev;
    let mut xr = Vec::with_capacity(m);
    let mut j = 0;
    for k in 0..m {
        let p = k as f64 * TAU / samples_per_rev as f64;
        while j + 2 < n && phi[j + 1] < p {
            j += 1;
        }
        let (p0, p1) = (phi[j], phi[j + 1]);
        let f = if p1 > p0 { ((p - p0) / (p1 - p0)).clamp(0.0, 1.0) } else { 0.0 };
        xr.push(x[j] + f * (x[j + 1] - x[j]));
    }
    let spec = super::hub::amplitude_spectrum(&xr, samples_per_rev as f64);
    Some(OrderSpectrum {
        order: spec.iter().map(|p| p.0).collect(),
        amplitude: spec.iter().map(|p| p.1).collect(),
        revolutions: revs,
        samples_per_rev,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn welch_fft_matches_the_direct_dft_oracle_on_seeded_noise() {
        let mut s = 7u64;
        let x: Vec<f64> = (0..3000).map(|_| lcg(&mut s) * 10.0 + 3.0).collect();
        let l = default_segment_len(x.len());
        let a = welch_psd(&x, 5000.0, l).unwrap();
        let b = welch_psd_dft(&x, 5000.0, l).unwrap();
        let peak = b.density.iter().cloned().fold(0.0, f64::max);
        for k in 0..a.density.len() {
            assert!((a.density[k] - b.density[k]).abs() <= 1e-10 * peak, "bin {k}: fft {} vs dft {}", a.density[k], b.density[k]);
        }
        assert_eq!(a.segments, (3000 - l) / (l / 2) + 1);
    }

    #[test]
    fn welch_psd_of_a_sinusoid_integrates_to_half_its_squared_amplitude() {
        // Bin-centred sinusoid: the Hann window leaks only into the two neighbours, so the
        // peak's three bins hold A²/2 exactly (Parseval with the density normalisation).
        let (fs, l, a) = (1024.0, 256usize, 3.0);
        let f0 = 40.0 * fs / l as f64;
        let x: Vec<f64> = (0..4096).map(|j| a * (TAU * f0 * j as f64 / fs + 0.3).sin()).collect();
        let p = welch_psd(&x, fs, l).unwrap();
        let k0 = 40;
        let peak: f64 = (k0 - 1..=k0 + 1).map(|k| p.density[k] * p.resolution_hz).sum();
        assert!((peak - a * a / 2.0).abs() < 1e-9 * a * a, "got {peak}, expected {}", a * a / 2.0);
        // Parseval: the whole PSD integrates to the signal's mean square.
        let total: f64 = p.density.iter().sum::<f64>() * p.resolution_hz;
        assert!((total - a * a / 2.0).abs() < 1e-9 * a * a, "total {total}");
    }

    #[test]
    fn third_octave_centres_and_edges_follow_iec_61260_base_10() {
        // Closed form: f_m = 1000·10^{n/10}, edges f_m·10^{∓1/20}, adjacent bands share edges.
        assert!((band(0).centre_hz - 1000.0).abs() < 1e-12);
        assert!((band(1).centre_hz - 1258.925_411_794_167_2).abs() < 1e-9, "{}", band(1).centre_hz);
        assert!((band(-10).centre_hz - 100.0).abs() < 1e-12);
        for n in -20..20 {
            assert!((band(n).upper_hz - band(n + 1).lower_hz).abs() < 1e-9 * band(n).upper_hz);
            let ratio = band(n).upper_hz / band(n).lower_hz;
            assert!((ratio - 10f64.powf(0.1)).abs() < 1e-12);
        }
        let labels: Vec<f64> = (-15..=-5).map(|n| band(n).nominal_hz).collect();
        assert_eq!(labels, vec![31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0]);
    }

    #[test]
    fn third_octave_level_of_white_noise_density_is_the_closed_form() {
        // A flat PSD S₀ has band power S₀ (f₂ − f₁) = S₀ f_m (10^{1/20} − 10^{−1/20}).
        let df = 0.5;
        let s0 = 4.0;
        let psd = Psd {
            frequency_hz: (0..=8000).map(|k| k as f64 * df).collect(),
            density: vec![s0; 8001],
            segment_len: 16000,
            segments: 1,
            resolution_hz: df,
        };
        for bl in third_octave_levels(&psd) {
            let want = 10.0 * (s0 * bl.band.centre_hz * (10f64.powf(0.05) - 10f64.powf(-0.05))).log10();
            assert!((bl.level_db - want).abs() < 1e-9, "band {}: got {} dB, expected {want} dB", bl.band.nominal_hz, bl.level_db);
        }
    }

    #[test]
    fn order_spectrum_keeps_an_order_in_one_line_while_the_wheel_speeds_up() {
        // φ(t) = ω₀t + ½αt² and x = A cos(qφ): in time a chirp, in angle one line at order q.
        let (fs, w0, alpha, q, a) = (20000.0, 40.0, 60.0, 6.0, 2.5);
        let n = 40000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
        let phi: Vec<f64> = t.iter().map(|&t| w0 * t + 0.5 * alpha * t * t).collect();
        let x: Vec<f64> = phi.iter().map(|&p| a * (q * p).cos()).collect();
        let o = order_spectrum(&x, &phi, 256).unwrap();
        let (kmax, amax) = o.amplitude.iter().enumerate().fold((0, 0.0), |m, (k, &v)| if v > m.1 { (k, v) } else { m });
        assert!((o.order[kmax] - q).abs() < 1e-12, "peak at order {} (expected {q})", o.order[kmax]);
        assert!((amax - a).abs() < 2e-3 * a, "peak amplitude {amax}, expected {a}");
        // A time-domain spectrum smears the same signal over the speed range.
        let spec = super::super::hub::amplitude_spectrum(&x, fs);
        let tmax = spec.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(tmax < 0.5 * a, "time spectrum peak {tmax} should be smeared below {}", 0.5 * a);
    }
}
