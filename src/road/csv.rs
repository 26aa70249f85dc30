//! CSV road files.
//!
//! Header required (first line that is not a `#` comment), units in the column names:
//! * `s_m,height_m` — a 2D profile;
//! * `s_m,height_m@z=-0.1,height_m@z=0,height_m@z=0.1,…` — a 3D surface, one column per lateral
//!   track at `z` metres from the centre line (+ to the right), in any order (at least two).
//!
//! Other columns are ignored (noted). Values must be finite; `s` must increase strictly.
//! The writer prints `s` to 1 µm and heights to 1 nm.

use super::{surface_from_rows, parse_num, Geometry, Road, RoadError};
use std::io::Write;
use std::path::Path;

pub(crate) fn read_csv(path: &Path, text: &str) -> Result<Road, RoadError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let (hline, header) = loop {
        match lines.next() {
            None => return Err(RoadError::file(path, "no header line (expected 's_m,height_m')")),
            Some((_, l)) if l.trim().is_empty() || l.trim_start().starts_with('#') => continue,
            Some((n, l)) => break (n, l),
        }
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let s_col = names.iter().position(|c| c == "s_m").ok_or_else(|| {
        RoadError::line(path, hline, format!("header '{header}' has no 's_m' column (expected 's_m,height_m' with units in the names)"))
    })?;
    let mut h_cols = vec![];
    let mut zs = vec![];
    let mut plain = None;
    let mut ignored = vec![];
    for (k, c) in names.iter().enumerate() {
        if k == s_col {
            continue;
        }
        if c == "height_m" {
            plain = Some(k);
        } else if let Some(zt) = c.strip_prefix("height_m@z=") {
            let z = parse_num(path, hline, &format!("column '{c}'"), zt)?;
            h_cols.push(k);
            zs.push(z);
        } else {
            ignored.push(c.clone());
        }
    }
    let (cols_idx, z) = match (plain, h_cols.is_empty()) {
        (Some(k), true) => (vec![k], None),
        (None, false) => (h_cols, Some(zs)),
        (Some(_), false) => {
            return Err(RoadError::line(path, hline, "header mixes 'height_m' with 'height_m@z=…' columns (use one scheme)"))
        }
        (None, true) => {
            return Err(RoadError::line(path, hline, format!("header '{header}' has no 'height_m' or 'height_m@z=Z' column")))
        }
    };
    let mut s = vec![];
    let mut cols: Vec<Vec<f64>> = vec![vec![]; cols_idx.len()];
    let mut row_lines = vec![];
    for (n, l) in lines {
        if l.trim().is_empty() || l.trim_start().starts_with('#') {
            continue;
        }
        let f: Vec<&str> = l.split(',').collect();
        if f.len() != names.len() {
            return Err(RoadError::line(path, n, format!("expected {} comma-separated fields (as in the header), found {}", names.len(), f.len())));
        }
        s.push(parse_num(path, n, "s_m", f[s_col])?);
        for (c, &k) in cols_idx.iter().enumerate() {
            cols[c].push(parse_num(path, n, &names[k], f[k])?);
        }
        row_lines.push(n);
    }
    let mut road = surface_from_rows(path, s, cols, z, &row_lines)?;
    if !ignored.is_empty() {
        road.notes.push(format!("ignored columns: {}", ignored.join(", ")));
    }
    Ok(road)
}

/// The road's samples as CSV text (profile or surface scheme above); s from 0.
pub fn write_csv_string(road: &Road) -> String {
    let mut out = Vec::new();
    write_csv_to(road, &mut out).expect("writing to memory");
    String::from_utf8(out).expect("ascii")
}

/// `v` with `decimals` fixed decimals when that reads back as exactly `v` (today's files stay
/// as they were), else in the shortest exponent form that does (`1e-300`): a written road
/// always reads back as the same numbers.
pub fn round_trip(v: f64, decimals: usize) -> String {
    let fixed = format!("{v:.decimals$}");
    if fixed.parse::<f64>().ok() == Some(v) {
        fixed
    } else {
        format!("{v:e}")
    }
}

fn write_csv_to(road: &Road, w: &mut impl Write) -> std::io::Result<()> {
    match &road.geometry {
        Geometry::Profile(p) => {
            writeln!(w, "s_m,height_m")?;
            for i in 0..p.s.len() {
                if i % 4096 == 0 {
                    crate::files::atomic::poll_interrupt()?;
                }
                writeln!(w, "{},{}", round_trip(p.s.node(i), 6), round_trip(p.height_m[i], 9))?;
            }
        }
        Geometry::Surface(g) => {
            write!(w, "s_m")?;
            for j in 0..g.z.len() {
                write!(w, ",height_m@z={}", g.z.node(j))?;
            }
            writeln!(w)?;
            let nz = g.z.len();
            for i in 0..g.s.len() {
                if i % 4096 == 0 {
                    crate::files::atomic::poll_interrupt()?;
                }
                write!(w, "{}", round_trip(g.s.node(i), 6))?;
                for j in 0..nz {
                    write!(w, ",{}", round_trip(g.height_m[i * nz + j], 9))?;
                }
                writeln!(w)?;
            }
        }
        Geometry::Mesh(_) => {
            // A mesh is written as its centre line (a 2D profile at its vertices' s).
            let (s, h) = road.centre_line();
            writeln!(w, "s_m,height_m")?;
            for (s, h) in s.iter().zip(&h) {
                writeln!(w, "{s:.6},{h:.9}")?;
            }
        }
    }
    Ok(())
}

/// Write the road as CSV atomically.
pub fn write_csv(road: &Road, path: &Path) -> Result<(), RoadError> {
    crate::files::atomic::atomic_write_with(path, |w| write_csv_to(road, w))
        .map_err(|source| RoadError::Write { path: path.to_path_buf(), source })
}
