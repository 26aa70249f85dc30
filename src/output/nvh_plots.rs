//! NVH plots of the hub forces, in the forms the field reads them: the Welch PSD in dB re
//! 1 N²/Hz over a logarithmic frequency axis, ⅓-octave band levels as steps over the bands,
//! and the order spectrum against wheel order.

use super::plot::{render, Series};
use super::spectrum::BandLevel;
use super::OutputError;
use plotters::prelude::*;
use std::path::Path;

/// Lines (`series`, x in Hz > 0) and, as steps, band levels (`bands`: label, colour, levels)
/// over a log-frequency axis.
#[allow(clippy::too_many_arguments)]
fn log_freq_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series],
    bands: &[(String, RGBColor, Vec<BandLevel>)],
) -> Result<(), String> {
    let e = |x: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d((x_range.0..x_range.1).log_scale(), y_range.0..y_range.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("frequency (Hz)")
        .y_desc(y_label)
        .x_label_formatter(&|v| if *v >= 1000.0 { format!("{:.0}k", v / 1000.0) } else { format!("{v}") })
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for s in series {
        let c = s.color;
        chart
            .draw_series(LineSeries::new(s.points.iter().cloned().filter(|p| p.0 > 0.0), c.stroke_width(2)))
            .map_err(e)?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    for (label, c, levels) in bands {
        let c = *c;
        let mut pts = Vec::new();
        for b in levels {
            let y = b.level_db.clamp(y_range.0, y_range.1);
            pts.push((b.band.lower_hz, y));
            pts.push((b.band.upper_hz, y));
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(3)))
            .map_err(e)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
        for b in levels {
            let y = b.level_db.clamp(y_range.0, y_range.1);
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(b.band.lower_hz, y_range.0), (b.band.lower_hz, y)], c.mix(0.35).stroke_width(1))))
                .map_err(e)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

fn y_range_db(values: impl Iterator<Item = f64>, span_db: f64) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-100.0, 0.0);
    }
    let top = (hi / 10.0).ceil() * 10.0 + 5.0;
    (lo.max(top - span_db).floor() - 5.0, top)
}

/// PSD lines (`series`: x in Hz, y in dB re 1 N²/Hz) on a log-frequency axis.
pub fn psd_plot(path: &Path, title: &str, x_range: (f64, f64), series: &[Series]) -> Result<(), OutputError> {
    psd_plot_in(path, title, "PSD (dB re 1 N²/Hz)", x_range, series)
}

/// [`psd_plot`] with the y axis's label (its unit) given.
pub fn psd_plot_in(path: &Path, title: &str, y_label: &str, x_range: (f64, f64), series: &[Series]) -> Result<(), OutputError> {
    let y = y_range_db(series.iter().flat_map(|s| s.points.iter().filter(|p| p.0 >= x_range.0 && p.0 <= x_range.1).map(|p| p.1)), 100.0);
    render(
        path,
        (1000, 700),
        |r| log_freq_chart(r, title, y_label, x_range, y, series, &[]),
        |r| log_freq_chart(r, title, y_label, x_range, y, series, &[]),
    )
}

/// ⅓-octave band levels (dB re 1 N) as steps over their bands.
pub fn third_octave_plot(path: &Path, title: &str, bands: &[(String, RGBColor, Vec<BandLevel>)]) -> Result<(), OutputError> {
    let all = || bands.iter().flat_map(|b| b.2.iter());
    let lo = all().map(|b| b.band.lower_hz).fold(f64::INFINITY, f64::min);
    let hi = all().map(|b| b.band.upper_hz).fold(0.0, f64::max);
    if !(lo.is_finite() && hi > lo) {
        return Ok(());
    }
    let y = y_range_db(all().map(|b| b.level_db), 80.0);
    render(
        path,
        (1000, 700),
        |r| log_freq_chart(r, title, "band level (dB re 1 N)", (lo, hi), y, &[], bands),
        |r| log_freq_chart(r, title, "band level (dB re 1 N)", (lo, hi), y, &[], bands),
    )
}
