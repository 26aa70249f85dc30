//! Universal File Format dataset 58 ("function at nodal DOF"), ASCII, one dataset per channel.
//!
//! Each dataset: the delimiter `    -1`, the type `    58`, five 80-column ID lines, then
//!
//! | record | Fortran format | here |
//! |---|---|---|
//! | 6 | `I5,I10,I5,I10,1X,A10,I10,I4,1X,A10,I10,I4` | function type 1 (time response), function id = channel, version 1, load case 0, response entity `HUB` node 1 direction 1–6 (+X … +Z rotation, ISO 8855), reference `NONE` 0 0 |
//! | 7 | `3I10,3E13.5` | ordinate type 4 (real, double precision), points, spacing 1 (even), abscissa min (t₀), increment (Δt), z value 0 |
//! | 8 | `I10,3I5,2(1X,A20)` | abscissa: type 17 (time), exponents length/force/temperature 0 0 0, `Time`, `s` |
//! | 9 | same | ordinate: type 9 (reaction force), exponents (0 1 0) for N, (1 1 0) for N·m, the channel name, its unit |
//! | 10, 11 | same | ordinate denominator and z axis: type 0, `NONE` |
//! | 12 | `4E20.12` | the values |
//!
//! and the closing `    -1`. Δt is printed to six digits (UFF's E13.5): a reader rebuilding
//! the time axis from it is off by at most 5e-6 relative.

use super::{fortran_e, Channels, CHANNELS};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

fn id_line(s: &str) -> String {
    let s: String = s.chars().filter(|c| c.is_ascii() && !c.is_ascii_control()).take(80).collect();
    if s.is_empty() {
        "NONE".into()
    } else {
        s
    }
}

fn axis_record(out: &mut String, kind: u32, exps: [i32; 3], label: &str, unit: &str) {
    let _ = writeln!(out, "{kind:>10}{:>5}{:>5}{:>5} {label:<20} {unit:<20}", exps[0], exps[1], exps[2]);
}

/// The file as text: one dataset 58 per channel of `ch`.
pub fn to_string(ch: &Channels, title: &str, date: &str) -> String {
    let mut out = String::with_capacity(ch.len() * ch.data.len() * 21 + 4096);
    for (i, d) in ch.data.iter().enumerate() {
        let (name, unit, desc) = CHANNELS[i];
        out.push_str("    -1\n    58\n");
        for l in [&format!("{name}: {desc}"), title, date, "rolltyre simulate: hub wrench", "NONE"] {
            out.push_str(&id_line(l));
            out.push('\n');
        }
        let _ = writeln!(out, "{:>5}{:>10}{:>5}{:>10} {:<10}{:>10}{:>4} {:<10}{:>10}{:>4}", 1, i + 1, 1, 0, "HUB", 1, i + 1, "NONE", 0, 0);
        let _ = writeln!(out, "{:>10}{:>10}{:>10}{}{}{}", 4, d.len(), 1, fortran_e(ch.t0_s, 13, 5), fortran_e(ch.dt_s, 13, 5), fortran_e(0.0, 13, 5));
        axis_record(&mut out, 17, [0, 0, 0], "Time", "s");
        let exps = if i < 3 { [0, 1, 0] } else { [1, 1, 0] };
        axis_record(&mut out, 9, exps, name, unit);
        axis_record(&mut out, 0, [0, 0, 0], "NONE", "NONE");
        axis_record(&mut out, 0, [0, 0, 0], "NONE", "NONE");
        for row in d.chunks(4) {
            for v in row {
                out.push_str(&fortran_e(*v, 20, 12));
            }
            out.push('\n');
        }
        out.push_str("    -1\n");
    }
    out
}

/// Write `ch` as a UFF file (six datasets 58), atomically.
pub fn write_uff(path: &Path, ch: &Channels, title: &str, date: &str) -> std::io::Result<()> {
    let text = to_string(ch, title, date);
    crate::files::atomic::atomic_write_with(path, |w| w.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uff58_records_have_their_fortran_widths() {
        let ch = Channels { t0_s: 1e-4, dt_s: 1e-4, data: vec![vec![1.0, -2.0, 3.5, 4.0, 5.0]; 6] };
        let s = to_string(&ch, "t", "d");
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "    -1");
        assert_eq!(lines[1], "    58");
        assert_eq!(lines[7].len(), 5 + 10 + 5 + 10 + 11 + 10 + 4 + 11 + 10 + 4, "record 6: {:?}", lines[7]);
        assert_eq!(lines[8].len(), 30 + 39, "record 7: {:?}", lines[8]);
        assert_eq!(&lines[8][30..43], "  1.00000E-04");
        assert_eq!(lines[13].len(), 80, "data line");
        assert_eq!(lines[14].len(), 20, "last data line holds one value");
        assert_eq!(lines[15], "    -1");
    }
}
