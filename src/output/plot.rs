//! Plots a person would rather look at than read (PNG or SVG, chosen by the extension).
//!
//! Text needs a TrueType font: the first of a few standard system paths that exists is
//! loaded once (Debian/Ubuntu: package `fonts-dejavu-core`).

use super::OutputError;
use plotters::prelude::*;
use std::path::Path;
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

/// Render with `draw` to PNG or SVG at `path`, size in pixels. The picture is drawn and
/// encoded in memory, then written atomically ([`crate::files::atomic::atomic_write`]), so a failing
/// disk is an I/O error naming the file (exit code 1) and never leaves a partial plot.
/// `draw` is called with a drawing area of either backend through the two closures.
pub fn render(
    path: &Path,
    size: (u32, u32),
    draw_png: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
    draw_svg: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let err = |message: String| OutputError::Plot { path: path.to_path_buf(), message };
    ensure_font().map_err(err)?;
    let bytes = match plot_kind(path)? {
        PlotKind::Png => {
            let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
            draw_png(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area()).map_err(err)?;
            png_bytes(&rgb, size).map_err(err)?
        }
        PlotKind::Svg => {
            let mut svg = String::new();
            draw_svg(SVGBackend::with_string(&mut svg, size).into_drawing_area()).map_err(err)?;
            svg.into_bytes()
        }
    };
    crate::files::atomic::atomic_write(path, &bytes).map_err(OutputError::io(path))
}

/// PNG encoding of an RGB8 buffer of `size` pixels (in memory).
pub fn png_bytes(rgb: &[u8], size: (u32, u32)) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, size.0, size.1, image::ColorType::Rgb8)
        .map_err(|e| format!("PNG encoding: {e}"))?;
    Ok(out)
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
