//! Plots a person would rather look at than read (PNG or SVG, chosen by the extension).
//!
//! Text needs a TrueType font: the first of a few standard system paths that exists is
//! loaded once (Debian/Ubuntu: package `fonts-dejavu-core`).

use super::OutputError;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const FONT_PATHS: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

/// Register a system font with plotters once; an error names the package to install.
pub fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let env = std::env::var("ROLLTYRE_FONT").ok();
        let candidates = env.iter().map(|s| s.as_str()).chain(FONT_PATHS.iter().copied());
        for p in candidates {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Ok(());
                }
            }
        }
        Err("plots need a TrueType font: install fonts-dejavu-core (apt-get install fonts-dejavu-core) or set ROLLTYRE_FONT to a .ttf file".into())
    })
    .clone()
}

/// Output kind from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    Png,
    Svg,
}

/// Decide PNG or SVG from `path`, or say what is allowed.
pub fn plot_kind(path: &Path) -> Result<PlotKind, OutputError> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()) {
        Some(e) if e == "png" => Ok(PlotKind::Png),
        Some(e) if e == "svg" => Ok(PlotKind::Svg),
        _ => Err(OutputError::Plot { path: path.to_path_buf(), message: "plot file must end in .png or .svg".into() }),
    }
}

/// Temporary sibling that keeps the extension (the PNG encoder picks the format by it).
fn temp_keep_ext(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = format!(".tmp-{}-{name}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Render with `draw` to PNG or SVG at `path` (atomically), size in pixels.
/// `draw` is called with a drawing area of either backend through the two closures.
pub fn render(
    path: &Path,
    size: (u32, u32),
    draw_png: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
    draw_svg: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let err = |message: String| OutputError::Plot { path: path.to_path_buf(), message };
    ensure_font().map_err(err)?;
    let tmp = temp_keep_ext(path);
    let result = match plot_kind(path)? {
        PlotKind::Png => {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            draw_png(root)
        }
        PlotKind::Svg => {
            let root = SVGBackend::new(&tmp, size).into_drawing_area();
            draw_svg(root)
        }
    };
    match result {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|source| OutputError::Io { path: path.to_path_buf(), source }),
        Err(m) => {
            let _ = std::fs::remove_file(&tmp);
            Err(err(m))
        }
    }
}

/// A series of points or a line for [`xy_chart`].
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    /// Draw as a line (true) or as dots (false).
    pub line: bool,
}

/// A labelled x–y chart with several series and text annotations, for any backend.
#[allow(clippy::too_many_arguments)]
pub fn xy_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series],
    annotations: &[(f64, f64, String)],
) -> Result<(), String> {
    let e = |x: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (x, y, t) in annotations {
        if *x >= x_range.0 && *x <= x_range.1 && *y >= y_range.0 && *y <= y_range.1 {
            chart.draw_series(std::iter::once(Text::new(t.clone(), (*x, *y), ("sans-serif", 12)))).map_err(e)?;
        }
    }
    let mut any_label = false;
    for s in series {
        let color = s.color;
        if s.line {
            let a = chart.draw_series(LineSeries::new(s.points.iter().cloned(), color.stroke_width(2))).map_err(e)?;
            if !s.label.is_empty() {
                any_label = true;
                a.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
        } else {
            let a = chart
                .draw_series(s.points.iter().map(|&(x, y)| Circle::new((x, y), 2, color.filled())))
                .map_err(e)?;
            if !s.label.is_empty() {
                any_label = true;
                a.label(s.label.clone()).legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
            }
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Convenience: an [`xy_chart`] straight to a PNG/SVG file.
#[allow(clippy::too_many_arguments)]
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series],
    annotations: &[(f64, f64, String)],
) -> Result<(), OutputError> {
    render(
        path,
        (1000, 700),
        |root| xy_chart(root, title, x_label, y_label, x_range, y_range, series, annotations),
        |root| xy_chart(root, title, x_label, y_label, x_range, y_range, series, annotations),
    )
}
