//! The ride plot of a quarter-car run: the sprung mass's vertical acceleration as a Welch PSD
//! over ISO 2631-1's band (0.5–80 Hz), as recorded and frequency-weighted by Wk
//! (`|W_k(f)|² S(f)`, [`super::comfort::wk_gain`]), in dB re 1 (m/s²)²/Hz.
//!
//! The body mode (about 1 Hz) needs segments of seconds: the segment is the longest power of
//! two within half the record, at most 8 s and at least one second (Δf ≤ 1 Hz), so a run
//! shorter than two such segments (3.3 s at 20 kHz) gets no plot; the summary still reports
//! the RMS values.

use super::nvh_plots::psd_plot_in;
use super::plot::Series;
use super::spectrum::{welch_psd, Psd};
use super::OutputError;
use crate::contact::simulate::HubRecord;
use plotters::style::RGBColor;
use std::path::Path;

/// The file [`plot_ride`] writes.
pub const RIDE_PLOT: &str = "ride_acceleration.png";

/// ISO 2631-1's frequency range for the Wk weighting, Hz.
const BAND_HZ: (f64, f64) = (0.5, 80.0);

/// The shortest segment, samples: the power of two that lasts at least a second (Δf above
/// 1 Hz would smear the body mode).
fn shortest_segment(fs: f64) -> usize {
    (fs.ceil().max(1.0) as usize).next_power_of_two()
}

/// The Welch segment for `n` samples at `fs`: a power of two within n/2 and at most 8 s, or
/// `None` when that is shorter than a second.
pub fn ride_segment_len(n: usize, fs: f64) -> Option<usize> {
    if n < 4 {
        return None;
    }
    let cap = ((8.0 * fs) as usize).max(1);
    let mut l = 1usize;
    while 2 * l <= n / 2 && 2 * l <= cap {
        l *= 2;
    }
    (l >= shortest_segment(fs)).then_some(l)
}

/// The shortest run, s, at sample rate `fs` that [`plot_ride`] draws: two shortest segments.
pub fn ride_min_duration_s(fs: f64) -> f64 {
    (2 * shortest_segment(fs)) as f64 / fs
}

/// The Welch PSD of the sprung mass's acceleration, (m/s²)²/Hz, with [`ride_segment_len`];
/// `None` without a sprung mass or for a run too short.
pub fn ride_psd(records: &[HubRecord], fs: f64) -> Option<Psd> {
    let acc: Vec<f64> = records.iter().filter_map(|r| r.hub.map(|h| h.sprung_acc_m_per_s2)).collect();
    if acc.len() != records.len() || acc.iter().all(|a| *a == 0.0) {
        return None;
    }
    welch_psd(&acc, fs, ride_segment_len(acc.len(), fs)?)
}

/// Draw [`RIDE_PLOT`] for a run with a sprung mass that [`ride_psd`] can take.
pub fn plot_ride(dir: &Path, records: &[HubRecord], fs: f64, title: &str) -> Result<(), OutputError> {
    let Some(p) = ride_psd(records, fs) else {
        return Ok(());
    };
    let lo = BAND_HZ.0.max(p.resolution_hz);
    let hi = BAND_HZ.1.min(0.5 * fs);
    let line = |w: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        p.frequency_hz
            .iter()
            .zip(&p.density)
            .filter(|(f, _)| **f >= lo && **f <= hi)
            .map(|(f, d)| (*f, crate::units::power_db(d * w(*f), 1e-30)))
            .collect()
    };
    let raw = line(&|_| 1.0);
    let weighted = line(&|f| super::comfort::wk_gain(f).powi(2));
    psd_plot_in(
        &dir.join(RIDE_PLOT),
        &format!("Body acceleration PSD (Welch, Δf = {:.2} Hz): {title}", p.resolution_hz),
        "PSD (dB re 1 (m/s²)²/Hz)",
        (lo, hi),
        &[
            Series { label: "vertical acceleration".into(), color: RGBColor(30, 70, 200), points: raw, line: true },
            Series { label: "ISO 2631-1 Wk weighted".into(), color: RGBColor(200, 30, 30), points: weighted, line: true },
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_segment_is_a_power_of_two_of_at_least_a_second_within_half_the_record() {
        let fs = 20_000.0;
        // 2 s: 40 000 samples, half is 20 000: 16 384 samples (0.82 s) is under a second.
        assert_eq!(ride_segment_len(40_000, fs), None);
        // 4 s: 80 000 samples: 32 768 (1.64 s, Δf 0.61 Hz).
        assert_eq!(ride_segment_len(80_000, fs), Some(32_768));
        // 60 s: capped at 8 s (160 000): 131 072.
        assert_eq!(ride_segment_len(1_200_000, fs), Some(131_072));
        assert_eq!(ride_segment_len(3, fs), None);
        // The shortest run that gets a plot: 2 × 32 768 samples.
        assert_eq!(ride_min_duration_s(fs), 65_536.0 / fs);
        assert!(ride_segment_len(65_536, fs).is_some() && ride_segment_len(65_535, fs).is_none());
    }
}
