//! Plain two-column text profiles (`s_m height_m`, whitespace separated, no header), as IRI
//! tools exchange them. Blank lines and lines starting with `#` or `%` are skipped. Values are
//! kept raw (a measured file may carry absolute elevations; analyses detrend).

use super::{parse_num, profile_from_rows, Road, RoadError};
use std::path::Path;

pub(crate) fn read_two_column(path: &Path, text: &str) -> Result<Road, RoadError> {
    let mut s = vec![];
    let mut h = vec![];
    let mut lines = vec![];
    for (i, l) in text.lines().enumerate() {
        let n = i + 1;
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with('%') {
            continue;
        }
        let f: Vec<&str> = t.split_whitespace().collect();
        if f.len() != 2 {
            return Err(RoadError::line(path, n, format!("expected 2 whitespace-separated columns (s_m height_m), found {}", f.len())));
        }
        s.push(parse_num(path, n, "s_m (column 1)", f[0])?);
        h.push(parse_num(path, n, "height_m (column 2)", f[1])?);
        lines.push(n);
    }
    profile_from_rows(path, s, h, &lines)
}
