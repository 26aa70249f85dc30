//! ASAM OpenCRG (curved regular grid) reader.
//!
//! A `.crg` file is an ASCII header of blocks (`$CT` comment, `$ROAD_CRG` reference line and
//! grid, `$KD_DEFINITION` data format and channels, `$ROAD_CRG_OPTS` evaluation options,
//! `$ROAD_CRG_MODS` modifiers), a `$$$$` separator line, then the data: one row per reference
//! line position `u_i = u_start + i·du`, one value per channel, as
//! `LRFI`/`LDFI` (text, 10/20-character fields, each row starting on a new 80-character record),
//! `KRFI`/`KDFI` (text, fields run on across records), or `KRBI`/`KDBI`/`LRBI`/`LDBI` (IEEE
//! big-endian f32/f64; kernel rows packed, long rows padded to 80 bytes). In text, a field
//! starting with `*` is NaN, except `**unused**` which is 0 (as the ASAM C library reads them).
//!
//! What we keep, and how heights are evaluated (following `crgEvaluv2z` of the ASAM C API):
//! * the tyre rolls along the reference line, so heights are evaluated in (u, v); the curved
//!   x/y reference line (`phi` channel) is not needed and is ignored;
//! * `s = u − u_start`, `z = −v` (CRG v is positive to the left, our z to the right);
//! * `h(u, v) = z_grid(u, v) + z_ref(u) + bank(u)·v`, bilinear in the grid, where
//!   `z_ref(u_0) = REFERENCE_LINE_START_Z` and `z_ref(u_{i+1}) = z_ref(u_i) + slope_{i+1}·du`
//!   (slope channel, or the constant `REFERENCE_LINE_START_S`), and bank is the banking channel
//!   (or `REFERENCE_LINE_START_B`). Both are linear in u and the grid is bilinear, so they are
//!   baked into the grid values exactly;
//! * NaN holes in the grid (`$ROAD_CRG_MODS` `GRID_NAN_MODE`, default 2 = keep last): each
//!   NaN takes the value of its neighbour to the right (smaller v), and NaNs at the right border
//!   that of the first valid value to their left; mode 1 sets them to `GRID_NAN_OFFSET`;
//!   mode 0 (keep NaN) is refused if any NaN is present;
//! * `BORDER_MODE_U/V` (0 NaN, 1 zero, 2 keep last = default, 3 repeat) and `BORDER_OFFSET_U/V`
//!   map to [`Border`]; mode 0 is read as keep (the contact stage checks the range instead).
//!
//! Not supported (refused with a message): `$ROAD_CRG_FILE` includes, explicit u or x/y data
//! channels, reflect border mode.

use super::{Axis, Border, Geometry, Road, RoadError, Surface, MAX_VALUES};
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Chan {
    Z,
    Phi,
    Slope,
    Bank,
    Ignored,
}

#[derive(Debug, Default)]
struct Header {
    start_u: Option<f64>,
    end_u: Option<f64>,
    inc_u: Option<f64>,
    v_right: Option<f64>,
    v_left: Option<f64>,
    v_inc: Option<f64>,
    start_z: f64,
    start_slope: f64,
    start_bank: f64,
    end_z_given: bool,
    format: Option<(String, usize)>,
    u_virtual: Option<(f64, f64)>,
    channels: Vec<(Chan, String, usize)>,
    // v definition: by index (number) or by position
    v_index: Vec<f64>,
    v_pos: Vec<f64>,
    border_u: i64,
    border_v: i64,
    offset_u: f64,
    offset_v: f64,
    nan_mode: i64,
    nan_offset: f64,
    notes: Vec<String>,
}

fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| b as char).collect()
}

fn strip_comment(l: &str) -> &str {
    match l.find('!') {
        Some(k) => &l[..k],
        None => l,
    }
}

fn num(path: &Path, line: usize, key: &str, v: &str) -> Result<f64, RoadError> {
    let t = v.trim().replace(['d', 'D'], "e");
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(RoadError::line(path, line, format!("{key} = '{}': expected a finite number", v.trim()))),
    }
}

/// Read an OpenCRG file (see the module docs for the conventions).
pub fn read_crg(path: &Path, bytes: &[u8]) -> Result<Road, RoadError> {
    let mut h = Header { border_u: 2, border_v: 2, nan_mode: 2, ..Default::default() };
    #[derive(PartialEq)]
    enum Sec {
        None,
        Comment,
        Road,
        Def,
        Opts,
        Mods,
    }
    let mut sec = Sec::None;
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut data_start = None;
    while pos < bytes.len() {
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map(|k| pos + k).unwrap_or(bytes.len());
        let raw = latin1(&bytes[pos..end]);
        let l = raw.trim_end_matches('\r');
        line_no += 1;
        let next = (end + 1).min(bytes.len());
        let t = l.trim_start();
        if t.starts_with("$$$$") {
            data_start = Some((next, line_no));
            break;
        }
        if t.starts_with('$') {
            let tag = t.split(|c: char| c.is_whitespace() || c == '!').next().unwrap_or("").to_ascii_uppercase();
            sec = match tag.as_str() {
                "$CT" => Sec::Comment,
                "$ROAD_CRG" => Sec::Road,
                "$KD_DEFINITION" => Sec::Def,
                "$ROAD_CRG_OPTS" => Sec::Opts,
                "$ROAD_CRG_MODS" => Sec::Mods,
                "$ROAD_CRG_FILE" => {
                    return Err(RoadError::line(path, line_no, "$ROAD_CRG_FILE (data in include files) is not supported"))
                }
                _ if tag.starts_with("$ROAD_CRG_") => {
                    h.notes.push(format!("block {tag} ignored"));
                    Sec::Comment
                }
                _ => Sec::None,
            };
            pos = next;
            continue;
        }
        pos = next;
        if sec == Sec::Comment || t.starts_with('*') {
            continue;
        }
        let body = strip_comment(l).trim();
        if body.is_empty() {
            continue;
        }
        match sec {
            Sec::Road | Sec::Opts | Sec::Mods => {
                let Some((k, v)) = body.split_once('=') else {
                    return Err(RoadError::line(path, line_no, format!("expected 'KEY = value', found '{body}'")));
                };
                let key = k.trim().to_ascii_uppercase();
                let val = num(path, line_no, &key, v)?;
                let int = |x: f64| -> Result<i64, RoadError> {
                    if x.fract() == 0.0 {
                        Ok(x as i64)
                    } else {
                        Err(RoadError::line(path, line_no, format!("{key} = {x}: expected an integer")))
                    }
                };
                match (&sec, key.as_str()) {
                    (Sec::Road, "REFERENCE_LINE_START_U") => h.start_u = Some(val),
                    (Sec::Road, "REFERENCE_LINE_END_U") => h.end_u = Some(val),
                    (Sec::Road, "REFERENCE_LINE_INCREMENT") => h.inc_u = Some(val),
                    (Sec::Road, "LONG_SECTION_V_RIGHT") => h.v_right = Some(val),
                    (Sec::Road, "LONG_SECTION_V_LEFT") => h.v_left = Some(val),
                    (Sec::Road, "LONG_SECTION_V_INCREMENT") => h.v_inc = Some(val),
                    (Sec::Road, "REFERENCE_LINE_START_Z") => h.start_z = val,
                    (Sec::Road, "REFERENCE_LINE_END_Z") => h.end_z_given = true,
                    (Sec::Road, "REFERENCE_LINE_START_S") => h.start_slope = val,
                    (Sec::Road, "REFERENCE_LINE_START_B") => h.start_bank = val,
                    (Sec::Road, _) => {}
                    (Sec::Opts, "BORDER_MODE_U") => h.border_u = int(val)?,
                    (Sec::Opts, "BORDER_MODE_V") => h.border_v = int(val)?,
                    (Sec::Opts, "BORDER_OFFSET_U") => h.offset_u = val,
                    (Sec::Opts, "BORDER_OFFSET_V") => h.offset_v = val,
                    (Sec::Opts, _) => {}
                    (Sec::Mods, "GRID_NAN_MODE") => h.nan_mode = int(val)?,
                    (Sec::Mods, "GRID_NAN_OFFSET") => h.nan_offset = val,
                    (Sec::Mods, _) => h.notes.push(format!("modifier {key} ignored")),
                    _ => {}
                }
            }
            Sec::Def => parse_def_line(path, line_no, body, &mut h)?,
            _ => {}
        }
    }
    let Some((data_at, sep_line)) = data_start else {
        return Err(RoadError::file(path, "no '$$$$' line: the header never ends, so there is no data section"));
    };
    build(path, bytes, data_at, sep_line, h)
}

fn parse_def_line(path: &Path, line: usize, body: &str, h: &mut Header) -> Result<(), RoadError> {
    if let Some(f) = body.strip_prefix("#:") {
        let f = f.trim().to_ascii_uppercase();
        let width = match f.as_str() {
            "LRFI" | "KRFI" => 10,
            "LDFI" | "KDFI" => 20,
            "KRBI" | "LRBI" => 4,
            "KDBI" | "LDBI" => 8,
            _ => return Err(RoadError::line(path, line, format!("data format '#:{f}': expected LRFI, LDFI, KRFI, KDFI, KRBI, KDBI, LRBI or LDBI"))),
        };
        h.format = Some((f, width));
        return Ok(());
    }
    if let Some(u) = body.strip_prefix("U:") {
        let parts: Vec<&str> = u.split(',').map(|p| p.trim()).collect();
        if parts.len() >= 4 {
            let first = num(path, line, "U: first", parts[2])?;
            let inc = num(path, line, "U: increment", parts[3])?;
            h.u_virtual = Some((first, inc));
        }
        return Ok(());
    }
    if let Some(d) = body.strip_prefix("D:") {
        let name = d.split(',').next().unwrap_or("").trim().to_ascii_lowercase();
        let idx = h.channels.len();
        let kind = if let Some(rest) = name.strip_prefix("long section at v") {
            let v = rest.trim().trim_start_matches('=').trim();
            h.v_pos.push(num(path, line, "long section at v", v)?);
            Chan::Z
        } else if let Some(rest) = name.strip_prefix("long section") {
            h.v_index.push(num(path, line, "long section number", rest)?);
            Chan::Z
        } else if name == "reference line phi" {
            Chan::Phi
        } else if name == "reference line slope" {
            Chan::Slope
        } else if name == "reference line banking" {
            Chan::Bank
        } else if name == "reference line u" || name == "reference line x" || name == "reference line y" {
            return Err(RoadError::line(path, line, format!("explicit data channel '{name}' is not supported (only virtual U: with a constant increment)")));
        } else {
            h.notes.push(format!("channel '{name}' ignored"));
            Chan::Ignored
        };
        h.channels.push((kind, name, idx));
        return Ok(());
    }
    if body.starts_with("#") {
        return Ok(());
    }
    Err(RoadError::line(path, line, format!("in $KD_DEFINITION expected '#:FORMAT', 'U:…' or 'D:…', found '{body}'")))
}

fn build(path: &Path, bytes: &[u8], data_at: usize, sep_line: usize, mut h: Header) -> Result<Road, RoadError> {
    let Some((fmt, width)) = h.format.clone() else {
        return Err(RoadError::file(path, "$KD_DEFINITION has no data format line '#:LRFI' (or LDFI, KRBI, KDBI)"));
    };
    let nch = h.channels.len();
    let nz = h.channels.iter().filter(|c| c.0 == Chan::Z).count();
    if nz < 2 {
        return Err(RoadError::file(path, format!("expected at least 2 'D:long section' channels, found {nz}")));
    }
    if !h.v_index.is_empty() && !h.v_pos.is_empty() {
        return Err(RoadError::file(path, "inconsistent header: long sections defined both by number and by 'at v = …'"));
    }
    // u axis
    let inc = match (h.inc_u, h.u_virtual) {
        (Some(a), Some((_, b))) if (a - b).abs() > 1e-6 * a.abs() => {
            return Err(RoadError::file(path, format!("inconsistent header: REFERENCE_LINE_INCREMENT = {a} but U: increment = {b}")))
        }
        (Some(a), _) => a,
        (None, Some((_, b))) => b,
        (None, None) => return Err(RoadError::file(path, "no REFERENCE_LINE_INCREMENT (and no U: channel giving it)")),
    };
    if !(inc > 0.0) {
        return Err(RoadError::file(path, format!("REFERENCE_LINE_INCREMENT = {inc}: expected > 0")));
    }
    let start_u = h.start_u.or(h.u_virtual.map(|u| u.0)).unwrap_or(0.0);
    let expected_rows = match h.end_u {
        Some(e) => {
            let n = (e - start_u) / inc;
            if !(n >= 1.0) || !n.is_finite() {
                return Err(RoadError::file(path, format!("inconsistent header: u from {start_u} to {e} m at {inc} m gives no grid")));
            }
            Some(n.round() as u64 + 1)
        }
        None => None,
    };
    if let Some(n) = expected_rows {
        if n.saturating_mul(nch as u64) > MAX_VALUES {
            return Err(RoadError::file(
                path,
                format!("header claims {n} rows × {nch} channels = {} values, more than the limit of {MAX_VALUES}; refusing to allocate", n.saturating_mul(nch as u64)),
            ));
        }
    }
    // read rows
    let binary = fmt.ends_with("BI");
    let long = fmt.starts_with('L');
    let rows: Vec<Vec<f64>> = if binary {
        read_binary(path, bytes, data_at, nch, width, long, expected_rows)?
    } else {
        read_text_rows(path, bytes, data_at, sep_line, nch, width, long)?
    };
    let nu = rows.len();
    if let Some(n) = expected_rows {
        if n as usize != nu {
            return Err(RoadError::file(
                path,
                format!("inconsistent header: u from {start_u} to {} m at {inc} m means {n} rows, the data has {nu}", h.end_u.unwrap()),
            ));
        }
    }
    if nu < 2 {
        return Err(RoadError::file(path, format!("expected at least 2 data rows, found {nu}")));
    }
    // v positions (CRG order: right to left, v increasing)
    let v: Vec<f64> = if !h.v_pos.is_empty() {
        let v = h.v_pos.clone();
        for k in 1..v.len() {
            if !(v[k] - v[k - 1] > 1e-6) {
                return Err(RoadError::file(path, format!("long sections must increase in v from right to left: v = {} follows {}", v[k], v[k - 1])));
            }
        }
        for (name, given, actual) in [("LONG_SECTION_V_RIGHT", h.v_right, v[0]), ("LONG_SECTION_V_LEFT", h.v_left, v[v.len() - 1])] {
            if let Some(g) = given {
                if (g - actual).abs() > 1e-6 {
                    return Err(RoadError::file(path, format!("inconsistent header: {name} = {g} but the long sections give {actual}")));
                }
            }
        }
        v
    } else {
        for (k, &num) in h.v_index.iter().enumerate() {
            if num != (k + 1) as f64 {
                return Err(RoadError::file(path, format!("long section numbers must run 1, 2, …: section {} is numbered {num}", k + 1)));
            }
        }
        let n = nz;
        let (right, dv) = match (h.v_right, h.v_left, h.v_inc) {
            (Some(r), Some(l), Some(d)) => {
                if ((l - r) / d + 1.0 - n as f64).abs() > 1e-6 {
                    return Err(RoadError::file(
                        path,
                        format!("inconsistent header: v from {r} to {l} at {d} m means {} long sections, {n} are defined", ((l - r) / d).round() + 1.0),
                    ));
                }
                (r, d)
            }
            (Some(r), Some(l), None) => (r, (l - r) / (n - 1) as f64),
            (None, None, Some(d)) => (-0.5 * (n - 1) as f64 * d, d),
            (Some(r), None, Some(d)) => (r, d),
            (None, Some(l), Some(d)) => (l - (n - 1) as f64 * d, d),
            _ => return Err(RoadError::file(path, "no LONG_SECTION_V_INCREMENT (or V_RIGHT and V_LEFT) to place the long sections")),
        };
        if !(dv > 0.0) {
            return Err(RoadError::file(path, format!("long section v increment {dv}: expected > 0")));
        }
        (0..n).map(|k| right + k as f64 * dv).collect()
    };
    // channels
    let zidx: Vec<usize> = h.channels.iter().filter(|c| c.0 == Chan::Z).map(|c| c.2).collect();
    let find = |k: Chan| h.channels.iter().find(|c| c.0 == k).map(|c| c.2);
    let (slope_c, bank_c, phi_c) = (find(Chan::Slope), find(Chan::Bank), find(Chan::Phi));
    let row_at = |i: usize| format!("row {} (u = {} m)", i + 1, start_u + i as f64 * inc);
    let mut refz = vec![h.start_z; nu];
    if let Some(c) = slope_c {
        for i in 1..nu {
            let sl = rows[i][c];
            if !sl.is_finite() {
                return Err(RoadError::file(path, format!("{}: slope channel is NaN (NaN is allowed only in long sections)", row_at(i))));
            }
            refz[i] = refz[i - 1] + sl * inc;
        }
        if h.end_z_given {
            h.notes.push("REFERENCE_LINE_END_Z not used: slope integrated forward from START_Z".into());
        }
    } else if h.start_slope != 0.0 {
        for i in 1..nu {
            refz[i] = refz[i - 1] + h.start_slope * inc;
        }
    }
    let mut bank = vec![h.start_bank; nu];
    if let Some(c) = bank_c {
        for i in 0..nu {
            let b = rows[i][c];
            if !b.is_finite() {
                return Err(RoadError::file(path, format!("{}: banking channel is NaN (NaN is allowed only in long sections)", row_at(i))));
            }
            bank[i] = b;
        }
    }
    if let Some(c) = phi_c {
        let (a, b) = (rows.get(1).map(|r| r[c]).unwrap_or(f64::NAN), rows[nu - 1][c]);
        h.notes.push(format!("curved reference line (phi {a:.4} -> {b:.4} rad) ignored: heights are evaluated in (u, v)"));
    }
    // grid in CRG order, then NaN handling
    let mut nan_count = 0usize;
    let mut grid = vec![0.0f64; nu * nz]; // [i][k], k in CRG order (v increasing)
    for i in 0..nu {
        let row = &mut grid[i * nz..(i + 1) * nz];
        for (k, &c) in zidx.iter().enumerate() {
            row[k] = rows[i][c];
        }
        let nans = row.iter().filter(|x| x.is_nan()).count();
        if nans == 0 {
            continue;
        }
        nan_count += nans;
        match h.nan_mode {
            0 => return Err(RoadError::file(path, format!("{}: NaN in a long section and GRID_NAN_MODE = 0 (keep NaN) leaves a hole", row_at(i)))),
            1 => row.iter_mut().filter(|x| x.is_nan()).for_each(|x| *x = h.nan_offset),
            2 => {
                if nans == nz {
                    return Err(RoadError::file(path, format!("{}: every long section is NaN, nothing to fill the holes from", row_at(i))));
                }
                for k in 1..nz {
                    if row[k].is_nan() && !row[k - 1].is_nan() {
                        row[k] = row[k - 1] + h.nan_offset;
                    }
                }
                for k in (1..nz).rev() {
                    if row[k - 1].is_nan() && !row[k].is_nan() {
                        row[k - 1] = row[k] + h.nan_offset;
                    }
                }
            }
            m => return Err(RoadError::file(path, format!("GRID_NAN_MODE = {m}: expected 0 (keep), 1 (set to offset) or 2 (keep last)"))),
        }
    }
    if nan_count > 0 {
        h.notes.push(format!("{nan_count} NaN grid values filled (GRID_NAN_MODE {})", h.nan_mode));
    }
    // our grid: z ascending = v descending
    let mut hz = vec![0.0; nu * nz];
    for i in 0..nu {
        for j in 0..nz {
            let k = nz - 1 - j;
            hz[i * nz + j] = grid[i * nz + k] + refz[i] + bank[i] * v[k];
        }
    }
    let z: Vec<f64> = (0..nz).map(|j| -v[nz - 1 - j]).collect();
    let border = |mode: i64, off: f64, which: &str, notes: &mut Vec<String>| -> Result<Border, RoadError> {
        match mode {
            0 => {
                notes.push(format!("BORDER_MODE_{which} = 0 (NaN) read as keep last"));
                Ok(Border::Keep { offset_m: off })
            }
            1 => Ok(Border::Zero { offset_m: off }),
            2 => Ok(Border::Keep { offset_m: off }),
            3 => Ok(Border::Repeat),
            m => Err(RoadError::file(path, format!("BORDER_MODE_{which} = {m}: expected 0, 1, 2 or 3 (reflect is not supported)"))),
        }
    };
    let border_s = border(h.border_u, h.offset_u, "U", &mut h.notes)?;
    let border_z = border(h.border_v, h.offset_v, "V", &mut h.notes)?;
    let surface = Surface {
        s: Axis::Uniform { first: 0.0, step: inc, n: nu },
        z: Axis::from_positions(z),
        height_m: hz,
        border_s,
        border_z,
    };
    Ok(Road { geometry: Geometry::Surface(surface), station_offset_m: start_u, notes: h.notes })
}

fn read_binary(
    path: &Path,
    bytes: &[u8],
    data_at: usize,
    nch: usize,
    width: usize,
    long: bool,
    expected_rows: Option<u64>,
) -> Result<Vec<Vec<f64>>, RoadError> {
    let mut row_bytes = nch * width;
    if long && row_bytes % 80 != 0 {
        row_bytes = (row_bytes / 80 + 1) * 80;
    }
    let avail = bytes.len() - data_at;
    let n = match expected_rows {
        Some(n) => {
            let need = n.saturating_mul(row_bytes as u64);
            if need > avail as u64 {
                return Err(RoadError::byte(
                    path,
                    bytes.len() as u64,
                    format!("truncated: {n} rows × {row_bytes} bytes = {need} bytes of data expected from byte {data_at}, only {avail} present"),
                ));
            }
            n as usize
        }
        None => {
            let mut n = avail / row_bytes;
            // kernel padding at the end is NaN: drop trailing all-NaN rows
            while n > 0 {
                let r = decode_row(&bytes[data_at + (n - 1) * row_bytes..], nch, width);
                if r.iter().all(|x| x.is_nan()) {
                    n -= 1;
                } else {
                    break;
                }
            }
            n
        }
    };
    Ok((0..n).map(|i| decode_row(&bytes[data_at + i * row_bytes..], nch, width)).collect())
}

fn decode_row(b: &[u8], nch: usize, width: usize) -> Vec<f64> {
    (0..nch)
        .map(|c| {
            let o = c * width;
            if width == 4 {
                f32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as f64
            } else {
                let mut a = [0u8; 8];
                a.copy_from_slice(&b[o..o + 8]);
                f64::from_be_bytes(a)
            }
        })
        .collect()
}

fn parse_field(path: &Path, line: usize, f: &str) -> Result<f64, RoadError> {
    let t = f.trim();
    if t.is_empty() {
        return Err(RoadError::line(path, line, format!("empty field '{f}' (expected a number or a '*' NaN placeholder)")));
    }
    if !t.chars().all(|c| "0123456789+-.eEdD".contains(c)) {
        if t == "**unused**" {
            return Ok(0.0);
        }
        if t.starts_with('*') {
            return Ok(f64::NAN);
        }
        return Err(RoadError::line(path, line, format!("field '{t}' is not a number (NaN placeholders start with '*')")));
    }
    t.replace(['d', 'D'], "e")
        .parse::<f64>()
        .map_err(|_| RoadError::line(path, line, format!("field '{t}' is not a number")))
}

fn read_text_rows(
    path: &Path,
    bytes: &[u8],
    data_at: usize,
    sep_line: usize,
    nch: usize,
    width: usize,
    long: bool,
) -> Result<Vec<Vec<f64>>, RoadError> {
    let text = latin1(&bytes[data_at..]);
    let per_line = 80 / width;
    let mut rows = vec![];
    let mut cur: Vec<f64> = Vec::with_capacity(nch);
    let mut last_line = sep_line;
    for (k, l) in text.split('\n').enumerate() {
        let line = sep_line + 1 + k;
        let l = l.trim_end_matches('\r').trim_end();
        if l.is_empty() {
            continue;
        }
        if l.starts_with('*') && !l.starts_with("**unused**") && l.len() > width && l.chars().nth(1) == Some(' ') {
            continue; // a comment line inside the data
        }
        last_line = line;
        let chars: Vec<char> = l.chars().collect();
        let nf = chars.len().div_ceil(width);
        if nf > per_line {
            return Err(RoadError::line(path, line, format!("record longer than 80 characters ({} fields of {width})", nf)));
        }
        if long {
            let want = (nch - cur.len()).min(per_line);
            if nf != want {
                return Err(RoadError::line(
                    path,
                    line,
                    format!("expected {want} fields of {width} characters on this record (row {} of {nch} channels), found {nf}", rows.len() + 1),
                ));
            }
        }
        for c in chars.chunks(width) {
            let f: String = c.iter().collect();
            cur.push(parse_field(path, line, &f)?);
            if cur.len() == nch {
                rows.push(std::mem::replace(&mut cur, Vec::with_capacity(nch)));
                if (rows.len() as u64).saturating_mul(nch as u64) > MAX_VALUES {
                    return Err(RoadError::line(path, line, format!("more than {MAX_VALUES} values")));
                }
            }
        }
    }
    if !cur.is_empty() {
        if long || cur.iter().any(|x| !x.is_nan()) {
            return Err(RoadError::line(path, last_line, format!("truncated: the last row has {} of {nch} values", cur.len())));
        }
    }
    Ok(rows)
}
