//! ERD files (UMTRI's Engineering Research Division format, used by RoadRuf and ProVAL for
//! road profiles), text variant:
//!
//! ```text
//! ERDFILEV2.00
//!   NCHAN, NSAMP, …, …, …, DX, …,        (comma separated; DX = sample interval)
//! TITLE   …                              (keyword lines: 8-character keyword + value)
//! UNITSNAMmm      mm                     (units per channel, 8-character fields)
//! XUNITS  m
//! SCALFACT1.0     1.0                    (optional scale per channel)
//! END
//! v11 v12                                 (NSAMP rows of NCHAN values)
//! ```
//!
//! DX is taken as the 6th number of line 2, as in LTPP/ProVAL exports (e.g.
//! `3, 6295, -1, 1, 5, 0.0250, -1,`); the other fields are not interpreted.
//! The first channel is read as the profile (s = i·DX). Units m, cm, mm, ft and in are
//! converted to metres. Data in a separate binary `.BIN` file is not supported.

use super::{parse_num, profile_from_rows, Road, RoadError, MAX_VALUES};
use std::path::Path;

fn unit_to_m(u: &str) -> Option<f64> {
    match u.trim().to_ascii_lowercase().as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" => Some(1.0),
        "cm" => Some(0.01),
        "mm" => Some(0.001),
        "ft" | "feet" => Some(0.3048),
        "in" | "inch" | "inches" => Some(0.0254),
        _ => None,
    }
}

pub(crate) fn read_erd(path: &Path, text: &str) -> Result<Road, RoadError> {
    let lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
    if !lines.first().map(|l| l.trim().to_ascii_uppercase().starts_with("ERDFILEV2")).unwrap_or(false) {
        return Err(RoadError::line(path, 1, "expected 'ERDFILEV2.00' on the first line"));
    }
    let l2 = lines.get(1).ok_or_else(|| RoadError::line(path, 2, "truncated: missing the NCHAN, NSAMP, …, DX line"))?;
    let nums: Vec<&str> = l2.split(',').map(|t| t.trim()).filter(|t| !t.is_empty()).collect();
    if nums.len() < 6 {
        return Err(RoadError::line(path, 2, format!("expected at least 6 comma-separated numbers (NCHAN, NSAMP, …, DX), found {}", nums.len())));
    }
    let int = |k: usize, what: &str| -> Result<i64, RoadError> {
        nums[k].parse::<i64>().map_err(|_| RoadError::line(path, 2, format!("{what}: '{}' is not an integer", nums[k])))
    };
    let nchan = int(0, "NCHAN")?;
    let nsamp = int(1, "NSAMP")?;
    if nchan < 1 || nsamp < 2 {
        return Err(RoadError::line(path, 2, format!("NCHAN = {nchan}, NSAMP = {nsamp}: expected NCHAN ≥ 1 and NSAMP ≥ 2")));
    }
    if (nchan as u64).saturating_mul(nsamp as u64) > MAX_VALUES {
        return Err(RoadError::line(path, 2, format!("NCHAN × NSAMP = {nchan} × {nsamp} exceeds the limit of {MAX_VALUES} values")));
    }
    let dx = parse_num(path, 2, "DX (6th number)", nums[5])?;
    if !(dx > 0.0) {
        return Err(RoadError::line(path, 2, format!("DX = {dx}: expected a positive sample interval")));
    }
    let (nchan, nsamp) = (nchan as usize, nsamp as usize);
    let mut xscale = None;
    let mut yscale = 1.0;
    let mut scal = 1.0;
    let mut k = 2;
    loop {
        let l = lines.get(k).ok_or_else(|| RoadError::line(path, k + 1, "truncated: no 'END' line after the header"))?;
        let t = l.trim_end();
        if t.trim().eq_ignore_ascii_case("END") {
            k += 1;
            break;
        }
        let key = t.get(..8.min(t.len())).unwrap_or("").trim().to_ascii_uppercase();
        let val = t.get(8..).unwrap_or("");
        match key.as_str() {
            "XUNITS" => {
                xscale = Some(unit_to_m(val).ok_or_else(|| RoadError::line(path, k + 1, format!("XUNITS '{}': expected m, cm, mm, ft or in", val.trim())))?)
            }
            "UNITSNAM" => {
                let first = val.get(..8.min(val.len())).unwrap_or("").trim();
                yscale = unit_to_m(first).ok_or_else(|| RoadError::line(path, k + 1, format!("UNITSNAM '{first}': expected m, cm, mm, ft or in")))?
            }
            "SCALFACT" => {
                let first = val.get(..8.min(val.len())).unwrap_or(val).trim();
                let first = first.split_whitespace().next().unwrap_or("1");
                scal = parse_num(path, k + 1, "SCALFACT", first)?;
            }
            _ => {}
        }
        k += 1;
    }
    let xscale = xscale.unwrap_or(1.0);
    let mut vals: Vec<f64> = Vec::with_capacity(nsamp * nchan);
    let mut row_line = Vec::with_capacity(nsamp);
    let mut last_line = k;
    for (i, l) in lines.iter().enumerate().skip(k) {
        for t in l.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty()) {
            if vals.len() == nsamp * nchan {
                return Err(RoadError::line(path, i + 1, format!("more data than NSAMP × NCHAN = {} values", nsamp * nchan)));
            }
            if vals.len() % nchan == 0 {
                row_line.push(i + 1);
            }
            vals.push(parse_num(path, i + 1, &format!("sample {} channel {}", vals.len() / nchan + 1, vals.len() % nchan + 1), t)?);
        }
        last_line = i + 1;
    }
    if vals.len() != nsamp * nchan {
        return Err(RoadError::line(path, last_line, format!("truncated: expected NSAMP × NCHAN = {} values, found {}", nsamp * nchan, vals.len())));
    }
    let s: Vec<f64> = (0..nsamp).map(|i| i as f64 * dx * xscale).collect();
    let h: Vec<f64> = (0..nsamp).map(|i| vals[i * nchan] * scal * yscale).collect();
    let mut road = profile_from_rows(path, s, h, &row_line)?;
    if nchan > 1 {
        road.notes.push(format!("ERD has {nchan} channels; the first is used"));
    }
    Ok(road)
}
