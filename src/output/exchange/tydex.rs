//! TYDEX measurement files (`.tdx`, TYDEX-Format release 1.3): the hub wrench as measured
//! channels in the TYDEX **W-axis system**.
//!
//! **Axes.** TYDEX's W-axis system is ISO 8855's wheel axes with the origin at the contact
//! point W (the point of the road under the wheel centre, in the wheel plane): X_W forward
//! along the intersection of wheel plane and road, Z_W normal to the road and up, Y_W to the
//! left. Our model has no camber or steer, so the W axes are the hub's ISO 8855 axes
//! translated down by the hub height h (DESIGN.md §2: X = x, Y = −z, Z = y):
//! $$ F_W = F_C,\qquad M_W = M_C + (\mathbf r_C - \mathbf r_W)\times F
//!    = M_C + (0, 0, h)\times F = (M_{x} - h F_y,\; M_{y} + h F_x,\; M_{z}), $$
//! with (F_C, M_C) the wrench of the tyre on the hub about the hub centre (`hub.csv`) and
//! h = |static hub height| (the loaded radius of the static state). TYDEX channels are the
//! forces the road exerts on the tyre; with the tyre's own inertia left out (quasi-static),
//! that equals the force the tyre exerts on the hub, so F_W = F_C. Where the tyre's inertia
//! matters (impacts) this is the hub force, which is what a hub dynamometer measures.
//!
//! Sections `**HEADER`, `**COMMENTS`, `**CONSTANTS`, `**MEASURCHANNELS`, `**MEASURDATA`,
//! `**END`. Header and constant lines: keyword (10 columns), description (30), unit (10),
//! value. Channel lines: keyword, description, unit, conversion factor to the unit (1), and
//! the measurement and physical offsets (0). Data: one row per sample, one column per
//! channel in the order of `**MEASURCHANNELS`: `RUNTIME` (s), `FXW`, `FYW`, `FZW` (N),
//! `MXW`, `MYW`, `MZW` (N·m). Constants: `LONGVEL` (m/s), `FZW` the mean vertical load (N)
//! and `LOADRAD`, the loaded radius h used above (m).

use super::{fortran_e, Channels};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// What a TYDEX file says about the run besides the channels.
#[derive(Debug, Clone)]
pub struct TydexInfo {
    pub measurement_id: String,
    pub tyre: String,
    pub date: String,
    pub speed_m_per_s: f64,
    /// Hub height above the road in the static state, m (the lever arm to W).
    pub loaded_radius_m: f64,
}

/// The W-axis wrench `[Fx, Fy, Fz, Mx, My, Mz]` of the hub-centre wrench `c` (see the module docs).
pub fn to_w_axis(c: [f64; 6], loaded_radius_m: f64) -> [f64; 6] {
    let h = loaded_radius_m;
    [c[0], c[1], c[2], c[3] - h * c[1], c[4] + h * c[0], c[5]]
}

fn kv(out: &mut String, key: &str, desc: &str, unit: &str, value: &str) {
    let _ = writeln!(out, "{key:<10}{desc:<30}{unit:<10}{value}");
}

/// Channel keyword, description, unit.
pub const TYDEX_CHANNELS: [(&str, &str, &str); 7] = [
    ("RUNTIME", "Running time", "s"),
    ("FXW", "Longitudinal force W-axis", "N"),
    ("FYW", "Lateral force W-axis", "N"),
    ("FZW", "Vertical force W-axis", "N"),
    ("MXW", "Overturning moment W-axis", "Nm"),
    ("MYW", "Rolling resistance moment W", "Nm"),
    ("MZW", "Aligning moment W-axis", "Nm"),
];

/// The file as text.
pub fn to_string(ch: &Channels, info: &TydexInfo) -> String {
    let n = ch.len();
    let mut out = String::with_capacity(n * 7 * 20 + 4096);
    out.push_str("**HEADER\n");
    kv(&mut out, "RELEASE", "Release of TYDEX-Format", "", "1.3");
    kv(&mut out, "MEASID", "Measurement ID", "", &info.measurement_id);
    kv(&mut out, "SUPPLIER", "Data supplier", "", "rolltyre (simulation)");
    kv(&mut out, "TYRE", "Tyre", "", &info.tyre);
    kv(&mut out, "DATE", "Date of measurement", "", &info.date);
    kv(&mut out, "TYPE", "Type of measurement", "", "rolling over a road profile");
    out.push_str("**COMMENTS\n");
    out.push_str("Channels in the TYDEX W-axis system (ISO 8855 wheel axes at the contact point,\n");
    out.push_str("X forward, Y left, Z up); forces of the tyre on the hub, moments moved from the\n");
    out.push_str("hub centre to W by the loaded radius LOADRAD: MXW = Mx - LOADRAD*Fy, MYW = My + LOADRAD*Fx.\n");
    out.push_str("**CONSTANTS\n");
    let mean_fz = if n > 0 { ch.data[2].iter().sum::<f64>() / n as f64 } else { 0.0 };
    kv(&mut out, "LONGVEL", "Longitudinal velocity", "m/s", &fortran_e(info.speed_m_per_s, 0, 9));
    kv(&mut out, "FZW", "Mean vertical force W-axis", "N", &fortran_e(mean_fz, 0, 9));
    kv(&mut out, "LOADRAD", "Loaded radius", "m", &fortran_e(info.loaded_radius_m, 0, 9));
    out.push_str("**MEASURCHANNELS\n");
    for (k, d, u) in TYDEX_CHANNELS {
        let _ = writeln!(out, "{k:<10}{d:<30}{u:<10}{:>10}{:>10}{:>10}", 1, 0, 0);
    }
    out.push_str("**MEASURDATA\n");
    for i in 0..n {
        let c = [ch.data[0][i], ch.data[1][i], ch.data[2][i], ch.data[3][i], ch.data[4][i], ch.data[5][i]];
        let w = to_w_axis(c, info.loaded_radius_m);
        out.push_str(&fortran_e(ch.t0_s + i as f64 * ch.dt_s, 20, 12));
        for v in w {
            out.push_str(&fortran_e(v, 20, 12));
        }
        out.push('\n');
    }
    out.push_str("**END\n");
    out
}

/// Write `ch` as a TYDEX file, atomically.
pub fn write_tydex(path: &Path, ch: &Channels, info: &TydexInfo) -> std::io::Result<()> {
    let text = to_string(ch, info);
    crate::files::atomic::atomic_write_with(path, |w| w.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The moment transfer is the cross product (r_C − r_W) × F, computed here independently
    /// as a determinant, and a wrench at W and at C give the same moment about any third point.
    #[test]
    fn w_axis_moments_are_the_hub_moments_moved_by_the_loaded_radius() {
        let c = [120.0, -35.0, 3000.0, 4.0, -7.0, 2.0];
        let h = 0.29;
        let w = to_w_axis(c, h);
        let r = [0.0, 0.0, h];
        let f = [c[0], c[1], c[2]];
        let cross = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
        for k in 0..3 {
            assert!((w[3 + k] - (c[3 + k] + cross[k])).abs() < 1e-12, "moment {k}: got {}, expected {}", w[3 + k], c[3 + k] + cross[k]);
            assert_eq!(w[k], c[k]);
        }
        // About a point P = (0.1, 0.2, −0.3): M_P = M_C + (C − P) × F = M_W + (W − P) × F.
        let p = [0.1, 0.2, -0.3];
        let about = |m: [f64; 3], o: [f64; 3]| {
            let d = [o[0] - p[0], o[1] - p[1], o[2] - p[2]];
            [m[0] + d[1] * f[2] - d[2] * f[1], m[1] + d[2] * f[0] - d[0] * f[2], m[2] + d[0] * f[1] - d[1] * f[0]]
        };
        let via_c = about([c[3], c[4], c[5]], [0.0, 0.0, h]);
        let via_w = about([w[3], w[4], w[5]], [0.0, 0.0, 0.0]);
        for k in 0..3 {
            assert!((via_c[k] - via_w[k]).abs() < 1e-12, "component {k}: {} vs {}", via_c[k], via_w[k]);
        }
    }
}
