//! Adams/TeimOrbit road data files (`.rdf`): the 2D road types and the 3D shell mesh.
//!
//! Syntax (TeimOrbit property files): `[BLOCK]` headers, `KEY = value` lines (numbers or quoted
//! strings, keys case-insensitive), `(SUB_BLOCK)` data tables whose rows are numbers (a `{…}`
//! column-header line is skipped), and comments from `$` or `!` to the end of the line.
//!
//! * `[UNITS] LENGTH` (required: `'mm'`, `'meter'`, `'cm'`, `'km'`, `'inch'`, `'foot'` …) and
//!   `ANGLE` (`'degrees'` default, or `'radians'`) convert to SI.
//! * `[MODEL] METHOD = '2D'`, `ROAD_TYPE` one of the types below, parameters in
//!   `[PARAMETERS]` (optional `OFFSET`, a vertical shift); travel distance `x` is our `s`.
//!   The profile starts at `min(0, START)` and runs on flat for [`RUN_OUT_M`] beyond the
//!   obstacle, since an Adams road is level outside it.
//!   - `flat`: level, 0 … [`RUN_OUT_M`].
//!   - `poly_line`: `(XZ_DATA)` rows `x z_left z_right`, linear between rows; a single tyre
//!     rolls on the left track (a note says so when the right one differs).
//!   - `plank` / `cleat`: `HEIGHT`, `START`, `LENGTH`, `BEVEL_EDGE_LENGTH` (45° chamfers of
//!     that horizontal length at both top corners; 0 by default), `EDGE_ROUNDED = 1` for
//!     quarter-circle corners of that radius (16 chords each); `DIRECTION` must be 0 (oblique
//!     planks need a 3D surface).
//!   - `pot_hole`: `DEPTH`, `START`, `LENGTH`: the height inside is `DEPTH` as the
//!     documentation says ("a positive depth acts as a bump"), so a hole has `DEPTH < 0`.
//!   - `ramp`: `HEIGHT`, `START`, `SLOPE` (rise per run, 1 = 45°): rises from `START` until
//!     `HEIGHT`, then level.
//!   - `roof`: `HEIGHT`, `START`, `LENGTH`: a triangle with its apex at `START + LENGTH/2`.
//!   - `sine`: `AMPLITUDE`, `WAVE_LENGTH`, `START`, `LENGTH` (required here: the road must be
//!     finite): `A sin(2π (x − START)/λ)`, sampled at λ/64 (chord error ≤ 1.2e-3 A).
//!   - `drum`: `DIAMETER`, `NUMBER_CLEATS`, `CLEAT_HEIGHT`, `CLEAT_LENGTH`,
//!     `CLEAT_BEVEL_EDGE_LENGTH`, `CLEAT_STARTING_ANGLE`: the drum surface *unrolled* into a
//!     flat profile of [`DRUM_REVOLUTIONS`] circumferences π·D with the cleats evenly spaced;
//!     the drum's curvature is left out (a note says so).
//!   Vertical faces (a plank without bevel, a pothole's walls) become ramps [`VERTICAL_EDGE_M`]
//!   wide centred on the nominal edge, so that the obstacle's area is exact (below a chamfered
//!   or rounded corner the ramp ends at the corner instead).
//! * `[MODEL] METHOD = '3D'`: a shell of triangles, `[NODES]` (`NUMBER_OF_NODES = n`, rows
//!   `id x y z`) and `[ELEMENTS]` (`NUMBER_OF_ELEMENTS = n`, rows `node node node mu`, ids as
//!   in `[NODES]`); axes Z up, x along the road, y to the left, as for OBJ
//!   (`road/obj.rs`). `[OFFSET]` / `[REFSYS]` placement blocks are refused (give the nodes in
//!   the road frame).

use super::{Axis, Geometry, Profile, Road, RoadError};
use std::path::Path;

/// Flat road after (and for `flat`, the whole of) a 2D obstacle, m.
pub const RUN_OUT_M: f64 = 1000.0;
/// Width of the ramp that stands for a vertical face in a 2D profile, m.
pub const VERTICAL_EDGE_M: f64 = 1e-5;
/// Circumferences of an unrolled drum.
pub const DRUM_REVOLUTIONS: usize = 100;

#[derive(Debug, Default)]
struct Block {
    name: String,
    line: usize,
    /// (lower-case key, raw value, line)
    entries: Vec<(String, String, usize)>,
    /// Numeric rows outside any sub-block, with their lines.
    rows: Vec<(usize, Vec<f64>)>,
    /// (lower-case name, rows)
    subs: Vec<(String, usize, Vec<(usize, Vec<f64>)>)>,
}

impl Block {
    fn get(&self, key: &str) -> Option<&(String, String, usize)> {
        self.entries.iter().find(|e| e.0 == key)
    }
}

fn strip_comment(line: &str) -> &str {
    let mut in_quote = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' | '"' => in_quote = !in_quote,
            '$' | '!' if !in_quote => return &line[..i],
            _ => {}
        }
    }
    line
}

fn parse_blocks(path: &Path, text: &str) -> Result<Vec<Block>, RoadError> {
    let mut blocks: Vec<Block> = Vec::new();
    let mut in_sub = false;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let t = strip_comment(raw).trim();
        if t.is_empty() || t.starts_with('{') {
            continue;
        }
        if t.starts_with('[') {
            let name = t.trim_start_matches('[').trim_end_matches(']').trim().to_ascii_uppercase();
            blocks.push(Block { name, line, ..Block::default() });
            in_sub = false;
            continue;
        }
        let Some(b) = blocks.last_mut() else {
            return Err(RoadError::line(path, line, format!("'{t}' before the first [BLOCK] (not a TeimOrbit road file?)")));
        };
        if t.starts_with('(') {
            let name = t.trim_start_matches('(').trim_end_matches(')').trim().to_ascii_lowercase();
            b.subs.push((name, line, Vec::new()));
            in_sub = true;
            continue;
        }
        if let Some((key, value)) = t.split_once('=') {
            b.entries.push((key.trim().to_ascii_lowercase(), value.trim().to_string(), line));
            in_sub = false;
            continue;
        }
        let mut row = Vec::new();
        for (j, f) in t.split_whitespace().enumerate() {
            row.push(super::parse_num(path, line, &format!("column {}", j + 1), f)?);
        }
        match (in_sub, b.subs.last_mut()) {
            (true, Some(s)) => s.2.push((line, row)),
            _ => b.rows.push((line, row)),
        }
    }
    Ok(blocks)
}

fn unquote(v: &str) -> String {
    v.trim().trim_matches(|c| c == '\'' || c == '"').trim().to_string()
}

struct Ctx<'a> {
    path: &'a Path,
    blocks: Vec<Block>,
    length_m: f64,
    angle_rad: f64,
}

impl Ctx<'_> {
    fn block(&self, name: &str) -> Option<&Block> {
        self.blocks.iter().find(|b| b.name == name)
    }

    fn need_block(&self, name: &str) -> Result<&Block, RoadError> {
        self.block(name).ok_or_else(|| RoadError::file(self.path, format!("no [{name}] block")))
    }

    fn string(&self, block: &str, key: &str) -> Result<(String, usize), RoadError> {
        let b = self.need_block(block)?;
        let e = b
            .get(key)
            .ok_or_else(|| RoadError::line(self.path, b.line, format!("[{block}] has no {}", key.to_ascii_uppercase())))?;
        Ok((unquote(&e.1), e.2))
    }

    fn number(&self, key: &str) -> Result<Option<f64>, RoadError> {
        let b = self.need_block("PARAMETERS")?;
        match b.get(key) {
            None => Ok(None),
            Some((_, v, line)) => Ok(Some(super::parse_num(self.path, *line, &key.to_ascii_uppercase(), &unquote(v))?)),
        }
    }

    /// A length parameter in m (`None` if absent).
    fn length(&self, key: &str) -> Result<Option<f64>, RoadError> {
        Ok(self.number(key)?.map(|v| v * self.length_m))
    }

    fn need_length(&self, key: &str) -> Result<f64, RoadError> {
        let b = self.need_block("PARAMETERS")?;
        self.length(key)?
            .ok_or_else(|| RoadError::line(self.path, b.line, format!("[PARAMETERS] has no {} (needed by this ROAD_TYPE)", key.to_ascii_uppercase())))
    }

    fn positive(&self, key: &str) -> Result<f64, RoadError> {
        let v = self.need_length(key)?;
        if !(v > 0.0) {
            let line = self.need_block("PARAMETERS")?.get(key).map(|e| e.2).unwrap_or(0);
            return Err(RoadError::line(self.path, line, format!("{} = {v} m: must be > 0", key.to_ascii_uppercase())));
        }
        Ok(v)
    }
}

fn length_unit(u: &str) -> Option<f64> {
    Some(match u.to_ascii_lowercase().as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" => 1.0,
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => 1e-3,
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => 1e-2,
        "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => 1e3,
        "in" | "inch" | "inches" => 0.0254,
        "ft" | "foot" | "feet" => 0.3048,
        _ => return None,
    })
}

/// Parse a `.rdf` file's text into a road (see the module docs).
pub fn read_rdf(path: &Path, text: &str) -> Result<Road, RoadError> {
    let blocks = parse_blocks(path, text)?;
    let mut ctx = Ctx { path, blocks, length_m: 1.0, angle_rad: std::f64::consts::PI / 180.0 };
    let (unit, line) = ctx.string("UNITS", "length").map_err(|_| {
        RoadError::file(path, "no [UNITS] LENGTH: say the length unit of the file (e.g. LENGTH = 'mm' or 'meter')")
    })?;
    ctx.length_m = length_unit(&unit).ok_or_else(|| RoadError::line(path, line, format!("LENGTH = '{unit}': unknown unit (mm, cm, meter, km, inch, foot)")))?;
    if let Ok((a, line)) = ctx.string("UNITS", "angle") {
        ctx.angle_rad = match a.to_ascii_lowercase().as_str() {
            "deg" | "degree" | "degrees" => std::f64::consts::PI / 180.0,
            "rad" | "radian" | "radians" => 1.0,
            _ => return Err(RoadError::line(path, line, format!("ANGLE = '{a}': expected 'degrees' or 'radians'"))),
        };
    }
    let (method, line) = ctx.string("MODEL", "method")?;
    match method.to_ascii_uppercase().as_str() {
        "2D" => read_2d(&ctx),
        "3D" => read_3d(&ctx),
        _ => Err(RoadError::line(path, line, format!("METHOD = '{method}': this reader knows '2D' and '3D' (shell of [NODES]/[ELEMENTS])"))),
    }
}

/// Breakpoints (x, h) of a 2D obstacle, before the run-out and offset.
type Points = Vec<(f64, f64)>;

/// Up by `h` at `x` (a vertical face as a ramp `VERTICAL_EDGE_M` wide centred on `x`).
fn vertical(pts: &mut Points, x: f64, from: f64, to: f64) {
    pts.push((x - 0.5 * VERTICAL_EDGE_M, from));
    pts.push((x + 0.5 * VERTICAL_EDGE_M, to));
}

fn plank(start: f64, len: f64, h: f64, bevel: f64, rounded: bool) -> Points {
    let mut p = vec![(start.min(0.0) - 1.0, 0.0)];
    let (sg, hm) = (h.signum(), h.abs());
    let b = bevel.min(hm).min(0.5 * len);
    if b <= 0.0 {
        vertical(&mut p, start, 0.0, h);
        vertical(&mut p, start + len, h, 0.0);
        return p;
    }
    // Rising half: a vertical face up to |h| − b, then the corner from (start, |h| − b) to
    // (start + b, |h|): a 45° chamfer, or a quarter circle of radius b about (start + b, |h| − b).
    let mut rise: Points = Vec::new();
    if hm > b {
        // (the ramp ends at the corner's start, so that it cannot overlap a small corner)
        rise.push((start - VERTICAL_EDGE_M, 0.0));
        rise.push((start, hm - b));
    } else {
        rise.push((start, 0.0));
    }
    let n = if rounded { 16 } else { 1 };
    for k in 1..=n {
        let a = k as f64 / n as f64 * std::f64::consts::FRAC_PI_2;
        let (dx, dh) = if rounded { (b * (1.0 - a.cos()), b * a.sin()) } else { (b, b) };
        rise.push((start + dx, hm - b + dh));
    }
    let mirror = 2.0 * start + len;
    let fall: Points = rise.iter().rev().map(|&(x, y)| (mirror - x, y)).collect();
    p.extend(rise.into_iter().chain(fall).map(|(x, y)| (x, sg * y)));
    p
}

fn read_2d(ctx: &Ctx) -> Result<Road, RoadError> {
    let path = ctx.path;
    let (kind, kline) = ctx.string("MODEL", "road_type")?;
    let kind_l = kind.to_ascii_lowercase();
    let mut notes = Vec::new();
    let offset = ctx.length("offset").ok().flatten().unwrap_or(0.0);
    if let Ok(Some(r)) = ctx.number("rotation_angle_xy_plane") {
        if r != 0.0 {
            notes.push(format!("ROTATION_ANGLE_XY_PLANE = {r} ignored: x is read as the travel distance"));
        }
    }
    let start = || ctx.length("start").map(|v| v.unwrap_or(0.0));
    let pts: Points = match kind_l.as_str() {
        "flat" => vec![(0.0, 0.0)],
        "poly_line" => {
            let b = ctx.need_block("PARAMETERS")?;
            let (_, line, rows) = b
                .subs
                .iter()
                .find(|s| s.0 == "xz_data")
                .ok_or_else(|| RoadError::line(path, b.line, "poly_line needs an (XZ_DATA) table of x z_left z_right rows"))?;
            if rows.len() < 2 {
                return Err(RoadError::line(path, *line, format!("(XZ_DATA) has {} rows; need at least 2", rows.len())));
            }
            let mut p = Vec::with_capacity(rows.len());
            let mut differs = false;
            for (l, r) in rows {
                if r.len() < 2 {
                    return Err(RoadError::line(path, *l, format!("(XZ_DATA) row has {} values; expected x z_left [z_right]", r.len())));
                }
                if r.len() > 2 && r[2] != r[1] {
                    differs = true;
                }
                if let Some(&(x_prev, _)) = p.last() {
                    if !(r[0] * ctx.length_m > x_prev) {
                        return Err(RoadError::line(path, *l, format!("x must increase strictly: {} follows {}", r[0], x_prev / ctx.length_m)));
                    }
                }
                p.push((r[0] * ctx.length_m, r[1] * ctx.length_m));
            }
            if differs {
                notes.push("poly_line: the right track differs from the left; the tyre rolls on the left track".into());
            }
            p
        }
        "plank" | "cleat" => {
            if let Some(d) = ctx.number("direction")? {
                if d != 0.0 {
                    let line = ctx.need_block("PARAMETERS")?.get("direction").map(|e| e.2).unwrap_or(kline);
                    return Err(RoadError::line(path, line, format!("DIRECTION = {d}: an oblique plank needs a 3D road; only 0 (across the road) is read")));
                }
            }
            let rounded = ctx.number("edge_rounded")?.unwrap_or(0.0) != 0.0;
            plank(start()?, ctx.positive("length")?, ctx.need_length("height")?, ctx.length("bevel_edge_length")?.unwrap_or(0.0).max(0.0), rounded)
        }
        "pot_hole" => {
            let (s0, len, d) = (start()?, ctx.positive("length")?, ctx.need_length("depth")?);
            let mut p = vec![(s0.min(0.0) - 1.0, 0.0)];
            vertical(&mut p, s0, 0.0, d);
            vertical(&mut p, s0 + len, d, 0.0);
            p
        }
        "ramp" => {
            let (s0, h) = (start()?, ctx.need_length("height")?);
            let slope = ctx.number("slope")?.unwrap_or(0.0).abs();
            if !(slope > 0.0) {
                return Err(RoadError::line(path, kline, "ramp: SLOPE must be given and non-zero (rise per run, 1 = 45°)"));
            }
            vec![(s0.min(0.0) - 1.0, 0.0), (s0, 0.0), (s0 + h.abs() / slope, h)]
        }
        "roof" => {
            let (s0, len, h) = (start()?, ctx.positive("length")?, ctx.need_length("height")?);
            vec![(s0.min(0.0) - 1.0, 0.0), (s0, 0.0), (s0 + 0.5 * len, h), (s0 + len, 0.0)]
        }
        "sine" => {
            let (s0, a, wl, len) = (start()?, ctx.need_length("amplitude")?, ctx.positive("wave_length")?, ctx.positive("length")?);
            let dx = wl / 64.0;
            let n = (len / dx).ceil() as usize;
            if n > super::MAX_VALUES as usize {
                return Err(RoadError::file(path, format!("sine: {n} samples (LENGTH / (WAVE_LENGTH/64)) exceed the limit {}", super::MAX_VALUES)));
            }
            let mut p = vec![(s0.min(0.0) - 1.0, 0.0)];
            for k in 0..=n {
                let x = (k as f64 * dx).min(len);
                p.push((s0 + x, a * (std::f64::consts::TAU * x / wl).sin()));
            }
            p
        }
        "drum" => {
            let d = ctx.need_length("diameter")?.abs();
            if !(d > 0.0) {
                return Err(RoadError::line(path, kline, "drum: DIAMETER must be non-zero"));
            }
            let circ = std::f64::consts::PI * d;
            let n = ctx.number("number_cleats")?.unwrap_or(0.0);
            if n < 0.0 || n.fract() != 0.0 || n > 1e4 {
                return Err(RoadError::line(path, kline, format!("drum: NUMBER_CLEATS = {n}: expected a whole number ≥ 0")));
            }
            let n = n as usize;
            notes.push(format!("drum of diameter {d} m unrolled into a flat profile of {DRUM_REVOLUTIONS} revolutions: its curvature is left out"));
            let mut p = vec![(-1.0, 0.0)];
            if n > 0 {
                let (h, len) = (ctx.need_length("cleat_height")?, ctx.need_length("cleat_length")?);
                let bevel = ctx.length("cleat_bevel_edge_length")?.unwrap_or(0.0).max(0.0);
                let a0 = ctx.number("cleat_starting_angle")?.unwrap_or(0.0) * ctx.angle_rad;
                let x0 = (a0.rem_euclid(std::f64::consts::TAU)) / std::f64::consts::TAU * circ;
                if !(len > 0.0) || len * n as f64 >= circ {
                    return Err(RoadError::line(path, kline, format!("drum: {n} cleats of CLEAT_LENGTH {len} m do not fit on the circumference {circ} m")));
                }
                for r in 0..DRUM_REVOLUTIONS {
                    for c in 0..n {
                        let s = x0 + r as f64 * circ + c as f64 * circ / n as f64;
                        p.extend(plank(s, len, h, bevel, false).into_iter().skip(1));
                    }
                }
            }
            p.push((DRUM_REVOLUTIONS as f64 * circ, 0.0));
            p
        }
        other => {
            return Err(RoadError::line(
                path,
                kline,
                format!("ROAD_TYPE = '{other}': this reader knows flat, poly_line, plank (cleat), pot_hole, ramp, roof, sine and drum"),
            ))
        }
    };
    // Level run-out after the last breakpoint; shift so that s = 0 is the first point.
    let mut pts = pts;
    let (x_last, h_last) = *pts.last().unwrap();
    let h_end = if kind_l == "poly_line" || kind_l == "ramp" || kind_l == "sine" { h_last } else { 0.0 };
    pts.push((x_last + RUN_OUT_M, h_end));
    if kind_l == "flat" {
        pts = vec![(0.0, 0.0), (RUN_OUT_M, 0.0)];
    }
    let x0 = pts[0].0;
    let mut s = Vec::with_capacity(pts.len());
    let mut h = Vec::with_capacity(pts.len());
    for (x, y) in pts {
        if !(x.is_finite() && y.is_finite() && (x - x0).abs() < 1e9 && y.abs() < 1e6) {
            return Err(RoadError::file(path, format!("{kind}: breakpoint ({x} m, {y} m) out of range (|x| < 1e9 m, |h| < 1e6 m)")));
        }
        if let Some(&last) = s.last() {
            if x - x0 == last && h.last() == Some(&(y + offset)) {
                continue; // the two halves of a plank meet at its centre
            }
            if !(x - x0 > last) {
                return Err(RoadError::file(path, format!("{kind}: the obstacle's breakpoints overlap at x = {x} m (lengths too small for the bevels?)")));
            }
        }
        s.push(x - x0);
        h.push(y + offset);
    }
    let mut road = Road::new(Geometry::Profile(Profile::new(Axis::from_positions(s), h)));
    road.station_offset_m = x0;
    road.notes = notes;
    Ok(road)
}

fn read_3d(ctx: &Ctx) -> Result<Road, RoadError> {
    let path = ctx.path;
    for b in ["OFFSET", "REFSYS"] {
        if let Some(bl) = ctx.block(b) {
            return Err(RoadError::line(path, bl.line, format!("[{b}] is not read: give the nodes in the road frame (x along the road, y left, z up)")));
        }
    }
    let nodes = ctx.need_block("NODES")?;
    let elems = ctx.need_block("ELEMENTS")?;
    let count = |b: &Block, key: &str| -> Result<Option<usize>, RoadError> {
        match b.get(key) {
            None => Ok(None),
            Some((_, v, line)) => {
                let n = super::parse_num(path, *line, &key.to_ascii_uppercase(), v)?;
                if n < 0.0 || n.fract() != 0.0 {
                    return Err(RoadError::line(path, *line, format!("{} = {n}: expected a whole number", key.to_ascii_uppercase())));
                }
                Ok(Some(n as usize))
            }
        }
    };
    let mut ids = std::collections::HashMap::new();
    let mut xyz = Vec::with_capacity(nodes.rows.len());
    for (line, r) in &nodes.rows {
        if r.len() != 4 {
            return Err(RoadError::line(path, *line, format!("[NODES] row has {} values; expected id x y z", r.len())));
        }
        if r[0].fract() != 0.0 || ids.insert(r[0] as i64, xyz.len() as u32).is_some() {
            return Err(RoadError::line(path, *line, format!("[NODES]: node id {} is not a whole number or appears twice", r[0])));
        }
        xyz.push([r[1], r[2], r[3]]);
    }
    if let Some(n) = count(nodes, "number_of_nodes")? {
        if n != xyz.len() {
            return Err(RoadError::line(path, nodes.line, format!("NUMBER_OF_NODES = {n} but {} node rows follow", xyz.len())));
        }
    }
    let mut tris = Vec::with_capacity(elems.rows.len());
    for (line, r) in &elems.rows {
        if r.len() < 3 || r.len() > 4 {
            return Err(RoadError::line(path, *line, format!("[ELEMENTS] row has {} values; expected node node node [mu]", r.len())));
        }
        let mut t = [0u32; 3];
        for j in 0..3 {
            t[j] = *ids
                .get(&(r[j] as i64))
                .filter(|_| r[j].fract() == 0.0)
                .ok_or_else(|| RoadError::line(path, *line, format!("[ELEMENTS]: node {} is not in [NODES]", r[j])))?;
        }
        tris.push(t);
    }
    if let Some(n) = count(elems, "number_of_elements")? {
        if n != tris.len() {
            return Err(RoadError::line(path, elems.line, format!("NUMBER_OF_ELEMENTS = {n} but {} element rows follow", tris.len())));
        }
    }
    if tris.is_empty() {
        return Err(RoadError::line(path, elems.line, "[ELEMENTS] has no triangles"));
    }
    super::obj::mesh_road_z_up(path, &xyz, tris, ctx.length_m)
}
