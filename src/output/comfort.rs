//! Ride comfort: the ISO 2631-1 (1997) frequency weighting Wk (vertical, seated/standing/
//! recumbent z-axis) and the weighted RMS of an acceleration signal.
//!
//! Wk is the product of four analogue filters (ISO 2631-1 Annex A), `s = i 2π f`, `ω_j = 2π f_j`:
//!
//! ```text
//! band limiting  H_h = s² / (s² + s ω₁/Q₁ + ω₁²)           f₁ = 0.4 Hz,  Q₁ = 1/√2
//!                H_l = ω₂² / (s² + s ω₂/Q₂ + ω₂²)          f₂ = 100 Hz,  Q₂ = 1/√2
//! a–v transition H_t = (1 + s/ω₃) / (1 + s/(Q₄ω₄) + s²/ω₄²)  f₃ = f₄ = 12.5 Hz, Q₄ = 0.63
//! upward step    H_s = (s² + s ω₅/Q₅ + ω₅²) / (s² + s ω₆/Q₆ + ω₆²)
//!                                                          f₅ = 2.37 Hz, Q₅ = 0.91, f₆ = 3.35 Hz, Q₆ = 0.91
//! ```
//!
//! The weighted RMS is taken in the frequency domain (Parseval): the signal's fluctuation about
//! its mean, transformed, each bin scaled by |Wk(f)|, summed.

use faer::c64;

fn second_order(s: c64, f_hz: f64, q: f64) -> c64 {
    let w = std::f64::consts::TAU * f_hz;
    c64::new(1.0, 0.0) + s / (q * w) + s * s / (w * w)
}

/// |Wk(f)| (dimensionless).
pub fn wk_gain(f_hz: f64) -> f64 {
    if f_hz <= 0.0 {
        return 0.0;
    }
    let s = c64::new(0.0, std::f64::consts::TAU * f_hz);
    let (w1, w3) = (std::f64::consts::TAU * 0.4, std::f64::consts::TAU * 12.5);
    let q1 = std::f64::consts::FRAC_1_SQRT_2;
    let hh = s * s / (w1 * w1) / second_order(s, 0.4, q1);
    let hl = c64::new(1.0, 0.0) / second_order(s, 100.0, q1);
    let ht = (c64::new(1.0, 0.0) + s / w3) / second_order(s, 12.5, 0.63);
    // (s² + s ω₅/Q₅ + ω₅²) / (s² + s ω₆/Q₆ + ω₆²): gain (f₅/f₆)² ≈ 0.5 below the step, 1 above.
    let hs = second_order(s, 2.37, 0.91) / second_order(s, 3.35, 0.91) * (2.37f64 / 3.35).powi(2);
    (hh * hl * ht * hs).norm()
}

/// The Wk-weighted RMS of a uniformly sampled acceleration (its mean removed), same unit.
pub fn wk_weighted_rms(x: &[f64], fs_hz: f64) -> f64 {
    let n = x.len();
    if n < 4 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut input: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut spec = fft.make_output_vec();
    fft.process(&mut input, &mut spec).expect("FFT sizes match");
    // Σ_t y² = (1/N) Σ_k |Y_k|² over all N bins; the real transform holds k = 0..N/2.
    let mut sum = 0.0;
    for (k, c) in spec.iter().enumerate() {
        let f = k as f64 * fs_hz / n as f64;
        let both = if k == 0 || (n % 2 == 0 && k == n / 2) { 1.0 } else { 2.0 };
        sum += both * c.norm_sqr() * wk_gain(f).powi(2);
    }
    (sum / (n as f64 * n as f64)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wk_matches_the_tabulated_weighting_factors() {
        // ISO 2631-1 Table 3 (Wk, factor × 1000) at the one-third-octave mid-band frequencies,
        // evaluated at the exact base-10 band centres 10^(n/10).
        let table = [(0, 482.0), (3, 531.0), (6, 967.0), (7, 1039.0), (8, 1054.0), (9, 1036.0), (10, 988.0), (12, 768.0), (15, 405.0), (18, 186.0)];
        for (n, w) in table {
            let f = 10f64.powf(n as f64 / 10.0);
            let got = 1000.0 * wk_gain(f);
            assert!((got - w).abs() < 0.015 * w, "Wk({f:.3} Hz) = {got:.1}/1000, table {w}");
        }
    }

    #[test]
    fn weighted_rms_of_a_sine_is_its_rms_times_the_gain() {
        let fs = 1000.0;
        let f0 = 5.0;
        let x: Vec<f64> = (0..4000).map(|i| 2.0 * (std::f64::consts::TAU * f0 * i as f64 / fs).sin() + 7.0).collect();
        let got = wk_weighted_rms(&x, fs);
        let expected = 2.0 / 2f64.sqrt() * wk_gain(f0);
        assert!((got - expected).abs() < 1e-9 * expected, "weighted RMS {got} vs {expected}");
    }
}
