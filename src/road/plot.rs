//! `road info --plot`: the profile over s and its PSD with the ISO 8608 class bounds.

use super::iso8608::{class_bounds_m3, N0_CYCLES_PER_M};
use super::RoadError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What to draw.
pub struct PlotData<'a> {
    pub title: &'a str,
    pub s_m: &'a [f64],
    pub h_m: &'a [f64],
    pub psd_n: &'a [f64],
    pub psd_g: &'a [f64],
}

/// Draw to `path` (`.svg` or `.png`).
pub fn plot_road(path: &Path, d: &PlotData) -> Result<(), RoadError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let err = |m: String| RoadError::file(path, m);
    match ext.as_str() {
        "svg" => {
            crate::output::plot::ensure_font().map_err(err)?;
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (900, 700)).into_drawing_area();
                draw(&root, d).map_err(|e| err(e.to_string()))?;
                root.present().map_err(|e| err(e.to_string()))?;
            }
            crate::files::atomic::atomic_write(path, svg.as_bytes()).map_err(|source| RoadError::Write { path: path.to_path_buf(), source })
        }
        "png" => {
            crate::output::plot::ensure_font().map_err(err)?;
            // drawn and encoded in memory; the bytes then go through atomic_write
            let size = (900u32, 700u32);
            let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                draw(&root, d).map_err(|e| err(e.to_string()))?;
                root.present().map_err(|e| err(e.to_string()))?;
            }
            let mut bytes = Vec::new();
            {
                use image::ImageEncoder;
                image::codecs::png::PngEncoder::new(&mut bytes)
                    .write_image(&rgb, size.0, size.1, image::ColorType::Rgb8)
                    .map_err(|e| err(format!("PNG encoding: {e}")))?;
            }
            crate::files::atomic::atomic_write(path, &bytes).map_err(|source| RoadError::Write { path: path.to_path_buf(), source })
        }
        _ => Err(err(format!("plot file extension '.{ext}': expected .png or .svg"))),
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &PlotData) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(320);
    let (s0, s1) = (d.s_m.first().copied().unwrap_or(0.0), d.s_m.last().copied().unwrap_or(1.0));
    let (hmin, hmax) = d.h_m.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let pad = ((hmax - hmin) * 0.05).max(1e-6);
    let mut c = ChartBuilder::on(&top)
        .caption(d.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(s0..s1.max(s0 + 1e-9), (hmin - pad) * 1e3..(hmax + pad) * 1e3)?;
    c.configure_mesh().x_desc("s (m)").y_desc("height (mm)").draw()?;
    let stride = (d.s_m.len() / 4000).max(1);
    c.draw_series(LineSeries::new(d.s_m.iter().zip(d.h_m).step_by(stride).map(|(&s, &h)| (s, h * 1e3)), &BLUE))?;

    let pos: Vec<(f64, f64)> = d.psd_n.iter().zip(d.psd_g).filter(|(n, g)| **n > 0.0 && **g > 0.0).map(|(&n, &g)| (n, g)).collect();
    if pos.is_empty() {
        return Ok(());
    }
    let (n0, n1) = (pos[0].0, pos[pos.len() - 1].0);
    let (g0, g1) = pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    // beyond the generated band the PSD is rounding noise: show eight decades at most
    let g0 = g0.max(g1 * 1e-8);
    let mut p = ChartBuilder::on(&bottom)
        .caption("displacement PSD (Welch) and ISO 8608 class bounds", ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d((n0..n1).log_scale(), (g0 * 0.5..g1 * 2.0).log_scale())?;
    p.configure_mesh()
        .x_desc("n (cycles/m)")
        .y_desc("Gd (m^3)")
        .x_label_formatter(&|v| format!("{v}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    for c in ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'] {
        let (lo, _) = class_bounds_m3(c).unwrap();
        if lo > 0.0 {
            let line = [n0, n1].map(|n| (n, lo * (n / N0_CYCLES_PER_M).powi(-2)));
            p.draw_series(LineSeries::new(line, &RGBColor(180, 180, 180)))?;
        }
    }
    p.draw_series(LineSeries::new(pos.into_iter().map(|(n, g)| (n, g.max(g0))), &RED))?;
    Ok(())
}
