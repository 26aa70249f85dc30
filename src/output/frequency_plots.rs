//! Plots of the frequency-domain stage: FRF levels, receptance against circumferential
//! position (paper Figs. 5–6) and the dispersion heat map (Fig. 4).

use super::plot::{render, xy_plot, Series};
use super::OutputError;
use crate::frequency::{DispersionMap, Side};
use plotters::prelude::*;
use std::path::Path;

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn y_range(curves: &[(String, Vec<(f64, f64)>)]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, pts) in curves {
        for &(_, y) in pts {
            if y.is_finite() && y > -600.0 {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if !lo.is_finite() {
        return (-200.0, -100.0);
    }
    let lo = lo.max(hi - 100.0);
    (lo - 3.0, hi + 3.0)
}

/// Receptance level (dB re 1 m/N) against frequency, one line per curve.
pub fn frf_levels(path: &Path, title: &str, curves: &[(String, Vec<(f64, f64)>)]) -> Result<(), OutputError> {
    let (x0, x1) = curves
        .iter()
        .flat_map(|c| c.1.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(i, (l, p))| Series { label: l.clone(), color: PALETTE[i % 8], points: p.clone(), line: true })
        .collect();
    xy_plot(path, title, "frequency (Hz)", "receptance level (dB re 1 m/N)", (x0, x1), y_range(curves), &series, &[])
}

/// Receptance level against the angle from the contact point (positive downstream), one
/// line per frequency, upstream and downstream marked.
pub fn receptance_vs_angle(path: &Path, title: &str, curves: &[(String, Vec<(f64, f64)>)]) -> Result<(), OutputError> {
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(i, (l, p))| Series { label: l.clone(), color: PALETTE[i % 8], points: p.clone(), line: true })
        .collect();
    let (y0, y1) = y_range(curves);
    let ytext = y1 - 0.04 * (y1 - y0);
    let notes = vec![
        (-170.0, ytext, "← upstream (material arrives)".to_string()),
        (20.0, ytext, "downstream (material leaves) →".to_string()),
        (1.0, y0 + 0.03 * (y1 - y0), "contact".to_string()),
    ];
    xy_plot(
        path,
        title,
        "angle from the contact point (deg, + downstream)",
        "receptance level (dB re 1 m/N)",
        (-180.0, 180.0),
        (y0, y1),
        &series,
        &notes,
    )
}

/// A perceptual-ish colour map (dark blue → yellow) for t ∈ [0, 1].
fn colour(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [(0.0, (20.0, 20.0, 80.0)), (0.35, (40.0, 90.0, 170.0)), (0.65, (60.0, 180.0, 120.0)), (1.0, (250.0, 230.0, 40.0))];
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let u = (t - t0) / (t1 - t0);
            let l = |a: f64, b: f64| (a + u * (b - a)) as u8;
            return RGBColor(l(c0.0, c1.0), l(c0.1, c1.1), l(c0.2, c1.2));
        }
    }
    RGBColor(250, 230, 40)
}

fn heatmap<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    map: &DispersionMap,
    n_plot: usize,
    f_max: f64,
) -> Result<(), String> {
    let e = |x: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let kmax = map.wavenumber_per_m(n_plot) + 0.5 / map.radius_m;
    let f0 = map.frequency_hz.first().copied().unwrap_or(0.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(-kmax..kmax, f0..f_max)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("wave number (1/m): ← upstream | downstream →")
        .y_desc("frequency (Hz)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    // Levels: 60 dB below the 99.5th percentile of the plotted cells (an undamped resonance,
    // e.g. a free ring's rigid pair, would otherwise wash the map out); above it saturates.
    let mut all: Vec<f64> = map
        .downstream_db
        .iter()
        .chain(&map.upstream_db)
        .flat_map(|r| r.iter().take(n_plot + 1).copied())
        .filter(|v| v.is_finite())
        .collect();
    all.sort_by(|a, b| a.total_cmp(b));
    let vmax = if all.is_empty() { 0.0 } else { all[((all.len() - 1) as f64 * 0.995) as usize] };
    let vmin = vmax - 60.0;
    // At most ~400 frequency rows drawn.
    let nf = map.frequency_hz.len();
    let stride = nf.div_ceil(400).max(1);
    let dk = 1.0 / map.radius_m;
    let df = if nf > 1 { (map.frequency_hz[nf - 1] - map.frequency_hz[0]) / (nf - 1) as f64 } else { 1.0 };
    for side in [Side::Upstream, Side::Downstream] {
        let sgn = if side == Side::Downstream { 1.0 } else { -1.0 };
        let lv = map.side(side);
        let mut rects = Vec::new();
        for fi in (0..nf).step_by(stride) {
            let f = map.frequency_hz[fi];
            if f > f_max {
                break;
            }
            for n in 0..=n_plot {
                let k = sgn * map.wavenumber_per_m(n);
                let v = (0..stride).filter_map(|d| lv.get(fi + d).map(|r| r[n])).fold(f64::NEG_INFINITY, f64::max);
                let c = colour((v - vmin) / (vmax - vmin));
                rects.push(Rectangle::new(
                    [(k - 0.5 * dk, f - 0.5 * df), (k + 0.5 * dk, f + (stride as f64 - 0.5) * df)],
                    c.filled(),
                ));
            }
        }
        chart.draw_series(rects).map_err(e)?;
    }
    // Ω = 0 modes (white) and the Kim–Bolton shift (red).
    let mut zero = Vec::new();
    let mut kb = Vec::new();
    for side in [Side::Upstream, Side::Downstream] {
        let sgn = if side == Side::Downstream { 1.0 } else { -1.0 };
        for &(f, n) in &map.modes {
            if n <= n_plot && f <= f_max {
                zero.push((sgn * map.wavenumber_per_m(n), f));
            }
        }
        for (n, f) in map.kim_bolton(side) {
            if n <= n_plot && f <= f_max && f >= f0 {
                kb.push((sgn * map.wavenumber_per_m(n), f));
            }
        }
    }
    chart
        .draw_series(zero.iter().map(|&p| Circle::new(p, 3, WHITE.stroke_width(1))))
        .map_err(e)?
        .label("Ω = 0 modes")
        .legend(|(x, y)| Circle::new((x + 9, y), 3, BLACK.stroke_width(1)));
    chart
        .draw_series(kb.iter().map(|&p| Cross::new(p, 4, RED.stroke_width(2))))
        .map_err(e)?
        .label("Kim–Bolton f ± nΩ/2π")
        .legend(|(x, y)| Cross::new((x + 9, y), 4, RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(std::iter::once(Text::new(
            format!("colour: {:.1} … {:.1} dB re 1 m/N (99.5th percentile − 60 dB)", vmax - 60.0, vmax),
            (-kmax * 0.95, f0 + 0.02 * (f_max - f0)),
            ("sans-serif", 13).into_font().color(&WHITE),
        )))
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The dispersion heat map: level over (signed wave number, frequency), upstream at k < 0,
/// downstream at k > 0, wave numbers up to `n_plot`, frequencies up to `f_max`.
pub fn dispersion_heatmap(path: &Path, title: &str, map: &DispersionMap, n_plot: usize, f_max: f64) -> Result<(), OutputError> {
    render(path, (1000, 760), |r| heatmap(r, title, map, n_plot, f_max), |r| heatmap(r, title, map, n_plot, f_max))
}
