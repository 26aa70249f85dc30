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

/// Register a system TTF for PNG text (plotters' ab_glyph backend needs one).
fn register_font() -> Result<(), String> {
    use std::sync::OnceLock;
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let candidates = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
            "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        ];
        for c in candidates {
            if let Ok(bytes) = std::fs::read(c) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                    .map_err(|_| format!("could not load font {c}"));
            }
        }
        Err("plots need a TrueType font for their labels: install the package fonts-dejavu-core".into())
    })
    .clone()
}

/// Draw to `path` (`.svg` or `.png`).
pub fn plot_road(path: &Path, d: &PlotData) -> Result<(), RoadError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let err = |m: String| RoadError::file(path, m);
    match ext.as_str() {
        "svg" => {
            register_font().map_err(err)?;
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (900, 700)).into_drawing_area();
                draw(&root, d).map_err(|e| err(e.to_string()))?;
                root.present().map_err(|e| err(e.to_string()))?;
            }
            crate::fsutil::atomic_write(path, svg.as_bytes()).map_err(|source| RoadError::Io { path: path.to_path_buf(), source })
        }
        "png" => {
            register_font().map_err(err)?;
            let (w, h) = (900u32, 700u32);
            let mut buf = vec![0u8; (w * h * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                draw(&root, d).map_err(|e| err(e.to_string()))?;
                root.present().map_err(|e| err(e.to_string()))?;
            }
            let mut png = Vec::new();
            encode_png(&buf, w, h, &mut png).map_err(err)?;
            crate::fsutil::atomic_write(path, &png).map_err(|source| RoadError::Io { path: path.to_path_buf(), source })
        }
        _ => Err(err(format!("plot file extension '.{ext}': expected .png or .svg"))),
    }
}

/// Minimal PNG encoder (stored deflate blocks, CRC32 from crc32fast): no image crate needed.
fn encode_png(rgb: &[u8], w: u32, h: u32, out: &mut Vec<u8>) -> Result<(), String> {
    fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        let mut c = crc32fast::Hasher::new();
        c.update(kind);
        c.update(data);
        out.extend_from_slice(&c.finalize().to_be_bytes());
    }
    out.extend_from_slice(&[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]);
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    chunk(out, b"IHDR", &ihdr);
    let mut raw = Vec::with_capacity(((w * 3 + 1) * h) as usize);
    for y in 0..h as usize {
        raw.push(0);
        raw.extend_from_slice(&rgb[y * w as usize * 3..(y + 1) * w as usize * 3]);
    }
    // zlib stream of stored blocks
    let mut z = vec![0x78, 0x01];
    for (k, block) in raw.chunks(65535).enumerate() {
        let last = (k + 1) * 65535 >= raw.len();
        z.push(if last { 1 } else { 0 });
        let len = block.len() as u16;
        z.extend_from_slice(&len.to_le_bytes());
        z.extend_from_slice(&(!len).to_le_bytes());
        z.extend_from_slice(block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    z.extend_from_slice(&((b << 16) | a).to_be_bytes());
    chunk(out, b"IDAT", &z);
    chunk(out, b"IEND", &[]);
    Ok(())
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
    let mut p = ChartBuilder::on(&bottom)
        .caption("displacement PSD (Welch) and ISO 8608 class bounds", ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d((n0..n1).log_scale(), (g0 * 0.5..g1 * 2.0).log_scale())?;
    p.configure_mesh().x_desc("n (cycles/m)").y_desc("Gd (m^3)").draw()?;
    for c in ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'] {
        let (lo, _) = class_bounds_m3(c).unwrap();
        if lo > 0.0 {
            let line = [n0, n1].map(|n| (n, lo * (n / N0_CYCLES_PER_M).powi(-2)));
            p.draw_series(LineSeries::new(line, &RGBColor(180, 180, 180)))?;
        }
    }
    p.draw_series(LineSeries::new(pos, &RED))?;
    Ok(())
}
