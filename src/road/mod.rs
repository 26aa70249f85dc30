//! Roads: the profiles and surfaces the tyre rolls over, the contact stage's other input
//! (beside the rotating tyre): the height `h(s, z)` under each contact point at each step.
//!
//! A [`Road`] answers the height `h(s, z)` (m, +y up) at road coordinate `s` (m from the first
//! sample, along the direction of travel) and lateral offset `z` (m from the centre line, +z to
//! the tyre's right, DESIGN.md §2). It is either a 2D longitudinal profile (same height across
//! the width, linear in `s` between samples) or a 3D surface on an (s, z) grid (bilinear). The
//! contact stage calls, per contact point and time step:
//!
//! * [`Road::height_m`], [`Road::slope`] (∂h/∂s, ∂h/∂z), [`Road::normal`];
//! * [`Road::footprint_height_m`] with [`FootprintMode`] `Point` / `Average` / `Envelope`, so
//!   that texture finer than the contact-point spacing is not aliased;
//! * [`Road::s_range_m`], [`Road::z_range_m`], [`Road::spacing_m`] to validate a scenario
//!   before rolling (queries beyond the range hold the end value).
//!
//! Queries never allocate. Files are read by [`load_road`], which dispatches on the extension:
//!
//! | extension | format |
//! |---|---|
//! | `.csv` | header `s_m,height_m` (2D) or `s_m,height_m@z=Z,…` (3D, Z in m, + right) |
//! | `.txt` `.dat` `.prn` | two whitespace-separated columns `s_m height_m`, no header |
//! | `.erd` | UMTRI/ProVAL ERD text file (first channel) |
//! | `.crg` | ASAM OpenCRG, text LRFI/LDFI or binary KRBI/KDBI (see [`crg`] for conventions) |
//! | `.road.toml` | composed sections: flat, cleat, cosine bump, step, ISO 8608 random |
//! | `.rdf` | Adams/TeimOrbit road: 2D road types, or a 3D shell of triangles (see [`rdf`]) |
//! | `.obj` | Wavefront OBJ triangle mesh, Z up (see [`mesh`]) |
//!
//! **Lateral sign.** OpenCRG's `v` is positive to the *left* of the reference line; our `z` is
//! positive to the *right*, so `z = −v` and `s = u − u_start`.
//!
//! Analysis: [`iso8608`] (classes, seeded generator, Welch PSD, class fit), [`iri`]
//! (International Roughness Index, Golden Car, ASTM E1926), and [`analysis`], which applies
//! both to a road's centre line.

pub mod analysis;
mod axis;
mod ceiling;
mod compose;
pub mod crg;
mod csv;
mod erd;
pub mod iri;
pub mod iso8608;
pub mod mesh;
mod obj;
pub mod plot;
pub mod rdf;
mod surface;
mod text;

use std::path::{Path, PathBuf};

pub use axis::Axis;
pub use compose::{compose_road, parse_road_toml, RoadSpec, Section};
pub use csv::{round_trip, write_csv, write_csv_string};
pub use surface::{Border, FootprintMode, Geometry, Profile, Road, Surface};

/// Largest number of height values a reader accepts (checked from headers before allocating).
pub const MAX_VALUES: u64 = 100_000_000;

/// Errors of the road stage. Each names the file and where in it.
#[derive(Debug, thiserror::Error)]
pub enum RoadError {
    /// The file could not be read.
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// An output could not be written (a full disk, a missing directory): exit code 1.
    #[error("{}: {source}", .path.display())]
    Write { path: PathBuf, source: std::io::Error },
    /// Bad content at a line of a text file (1-based).
    #[error("{}:{line}: {message}", .path.display())]
    Line { path: PathBuf, line: usize, message: String },
    /// Bad content at a byte offset (binary data, encoding).
    #[error("{}: byte {offset}: {message}", .path.display())]
    Byte { path: PathBuf, offset: u64, message: String },
    /// A problem with the file as a whole (inconsistent header, too few samples, …).
    #[error("{}: {message}", .path.display())]
    File { path: PathBuf, message: String },
    /// Invalid arguments to a generator or analysis.
    #[error("{0}")]
    Invalid(String),
}

impl RoadError {
    pub(crate) fn line(path: &Path, line: usize, message: impl Into<String>) -> RoadError {
        RoadError::Line { path: path.to_path_buf(), line, message: message.into() }
    }
    pub(crate) fn file(path: &Path, message: impl Into<String>) -> RoadError {
        RoadError::File { path: path.to_path_buf(), message: message.into() }
    }
    pub(crate) fn byte(path: &Path, offset: u64, message: impl Into<String>) -> RoadError {
        RoadError::Byte { path: path.to_path_buf(), offset, message: message.into() }
    }
}

/// Read a road file, choosing the reader by extension (see the module docs).
pub fn load_road(path: &Path) -> Result<Road, RoadError> {
    match road_format(path)? {
        Format::Crg => crg::read_crg(path, &read_bytes(path)?),
        Format::RoadToml => parse_road(path, read_text_max(path, crate::files::limits::MAX_TOML_BYTES)?.as_bytes()),
        _ => parse_road(path, read_text(path)?.as_bytes()),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    RoadToml,
    Csv,
    TwoColumn,
    Erd,
    Crg,
    Rdf,
    Obj,
}

fn road_format(path: &Path) -> Result<Format, RoadError> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if name.ends_with(".road.toml") {
        return Ok(Format::RoadToml);
    }
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    Ok(match ext.as_str() {
        "csv" => Format::Csv,
        "txt" | "dat" | "prn" => Format::TwoColumn,
        "erd" => Format::Erd,
        "crg" => Format::Crg,
        "rdf" => Format::Rdf,
        "obj" => Format::Obj,
        _ => {
            return Err(RoadError::file(
                path,
                format!("unknown road file extension '.{ext}' (expected .csv, .txt, .dat, .prn, .erd, .crg, .rdf, .obj or .road.toml)"),
            ))
        }
    })
}

/// Parse a road file's bytes, the reader chosen by `path`'s extension as in [`load_road`]
/// (text formats get the same UTF-8 and line-length checks). `path` only names the file in
/// errors and resolves relative paths of a `.road.toml`.
pub fn parse_road(path: &Path, bytes: &[u8]) -> Result<Road, RoadError> {
    let text = || crate::files::limits::text_from_bytes(bytes).map_err(|e| limit_error(path, e));
    match road_format(path)? {
        Format::RoadToml => {
            let spec = parse_road_toml(path, text()?)?;
            compose_road(&spec).map_err(|e| match e {
                RoadError::Invalid(m) => RoadError::file(path, m),
                other => other,
            })
        }
        Format::Csv => csv::read_csv(path, text()?),
        Format::TwoColumn => text::read_two_column(path, text()?),
        Format::Erd => erd::read_erd(path, text()?),
        Format::Rdf => rdf::read_rdf(path, text()?),
        Format::Obj => obj::read_obj(path, text()?),
        Format::Crg => {
            if bytes.is_empty() {
                return Err(RoadError::file(path, "empty file"));
            }
            crg::read_crg(path, bytes)
        }
    }
}

fn limit_error(path: &Path, e: crate::files::limits::LimitError) -> RoadError {
    use crate::files::limits::LimitError as L;
    match e {
        L::Io(source) => RoadError::Io { path: path.to_path_buf(), source },
        L::NotUtf8 { offset, line } => RoadError::byte(path, offset, format!("(line {line}) not valid UTF-8 text")),
        L::LongLine { line, max } => RoadError::line(path, line, format!("line longer than {max} bytes (not a road file?)")),
        other => RoadError::file(path, other.to_string()),
    }
}

pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, RoadError> {
    crate::files::limits::read_bytes(path, crate::files::limits::MAX_DATA_FILE_BYTES).map_err(|e| limit_error(path, e))
}

/// The file as UTF-8 text; invalid UTF-8 is reported with its byte offset and line, a line
/// longer than [`crate::files::limits::MAX_LINE_BYTES`] with its line, before the rest is read.
pub(crate) fn read_text(path: &Path) -> Result<String, RoadError> {
    read_text_max(path, crate::files::limits::MAX_DATA_FILE_BYTES)
}

fn read_text_max(path: &Path, max: u64) -> Result<String, RoadError> {
    crate::files::limits::read_text(path, max).map_err(|e| limit_error(path, e))
}

/// Build a 2D profile from (s, h) rows read from `path`; `lines[k]` is the file line of row
/// `k`. Checks: ≥ 2 rows, finite values, strictly increasing s. Shifts s to start at 0.
pub(crate) fn profile_from_rows(path: &Path, s: Vec<f64>, h: Vec<f64>, lines: &[usize]) -> Result<Road, RoadError> {
    surface_from_rows(path, s, vec![h], None, lines)
}

/// Build a profile (one column) or a surface (columns at `z`, any order) from rows.
pub(crate) fn surface_from_rows(
    path: &Path,
    s: Vec<f64>,
    cols: Vec<Vec<f64>>,
    z: Option<Vec<f64>>,
    lines: &[usize],
) -> Result<Road, RoadError> {
    if s.len() < 2 {
        return Err(RoadError::file(path, format!("expected at least 2 samples, found {}", s.len())));
    }
    for k in 1..s.len() {
        if !(s[k] > s[k - 1]) {
            return Err(RoadError::line(
                path,
                lines[k],
                format!("s must increase strictly: {} m follows {} m", s[k], s[k - 1]),
            ));
        }
    }
    let s0 = s[0];
    let s_axis = Axis::from_positions(s.iter().map(|v| v - s0).collect());
    let mut road = match z {
        None => Road::new(Geometry::Profile(Profile::new(s_axis, cols.into_iter().next().unwrap()))),
        Some(z) => {
            let mut order: Vec<usize> = (0..z.len()).collect();
            order.sort_by(|&a, &b| z[a].partial_cmp(&z[b]).unwrap());
            let zs: Vec<f64> = order.iter().map(|&k| z[k]).collect();
            if zs.len() < 2 {
                return Err(RoadError::file(path, "a 3D surface needs at least 2 lateral tracks"));
            }
            for k in 1..zs.len() {
                if !(zs[k] > zs[k - 1]) {
                    return Err(RoadError::file(path, format!("lateral track z = {} m appears twice", zs[k])));
                }
            }
            let nz = zs.len();
            let n = s.len();
            let mut h = vec![0.0; n * nz];
            for (j, &k) in order.iter().enumerate() {
                for i in 0..n {
                    h[i * nz + j] = cols[k][i];
                }
            }
            Road::new(Geometry::Surface(Surface {
                s: s_axis,
                z: Axis::from_positions(zs),
                height_m: h,
                border_s: Border::default(),
                border_z: Border::default(),
            }))
        }
    };
    road.station_offset_m = s0;
    Ok(road)
}

/// Parse a number field, with an error naming the field.
pub(crate) fn parse_num(path: &Path, line: usize, field: &str, text: &str) -> Result<f64, RoadError> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(RoadError::line(path, line, format!("{field}: '{t}' is not finite (expected a finite number in m)"))),
        Err(_) => Err(RoadError::line(
            path,
            line,
            if t.is_empty() {
                format!("{field}: missing value (expected a number)")
            } else {
                format!("{field}: '{t}' is not a number")
            },
        )),
    }
}
