//! Exchange formats for the hub wrench, for the tools downstream of a simulation:
//!
//! | file | format | for | module |
//! |---|---|---|---|
//! | `hub.rsp` | RPC III time history (MTS), 16-bit integers with a scale per channel | durability (RPC Pro, nCode, …) | [`rpc3`] |
//! | `hub.uff` | Universal File Format dataset 58, ASCII, one function per channel | NVH (Test.Lab, ME'scope, pyuff, …) | [`uff58`] |
//! | `hub.tdx` | TYDEX 1.3 measurement file, channels in the W-axis system | tyre-model fitting (MF-Tool, …) | [`tydex`] |
//!
//! All carry the six channels of `hub.csv` — Fx, Fy, Fz (N), Mx, My, Mz (N·m), ISO 8855 axes,
//! the force and moment of the tyre on the hub — sampled at the run's rate from `t = Δt`.
//! TYDEX moves the moments to the contact point (see [`tydex`]). Each file is written
//! atomically; each is read back in a test by a reader that is not ours (`rpc3-file`,
//! `pyuff`, a plain TYDEX table reader).

pub mod rpc3;
pub mod tydex;
pub mod uff58;

use crate::contact::simulate::HubRecord;

/// Channel names (ISO 8855, tyre on hub) and units, in `HubRecord::wrench` order.
pub const CHANNELS: [(&str, &str, &str); 6] = [
    ("Fx", "N", "longitudinal force, tyre on hub (ISO 8855 X forward)"),
    ("Fy", "N", "lateral force, tyre on hub (ISO 8855 Y left)"),
    ("Fz", "N", "vertical force, tyre on hub (ISO 8855 Z up)"),
    ("Mx", "N*m", "overturning moment about the hub centre (ISO 8855 X)"),
    ("My", "N*m", "rolling moment about the hub centre (ISO 8855 Y)"),
    ("Mz", "N*m", "aligning moment about the hub centre (ISO 8855 Z)"),
];

/// A uniformly sampled set of channels: sample `k` at `t0_s + k·dt_s`.
#[derive(Debug, Clone)]
pub struct Channels {
    pub t0_s: f64,
    pub dt_s: f64,
    /// One vector per channel of [`CHANNELS`].
    pub data: Vec<Vec<f64>>,
}

impl Channels {
    /// The hub wrench of a run's records (sample rate `fs`).
    pub fn from_records(records: &[HubRecord], sample_rate_hz: f64) -> Channels {
        Channels {
            t0_s: records.first().map(|r| r.t_s).unwrap_or(1.0 / sample_rate_hz),
            dt_s: 1.0 / sample_rate_hz,
            data: (0..6).map(|k| records.iter().map(|r| r.wrench[k]).collect()).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.data.first().map(|d| d.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Which exchange files to write (`output.exchange` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExchangeFormat {
    Rsp,
    Uff,
    Tydex,
}

impl ExchangeFormat {
    /// Parse a scenario entry: `"rsp"` (or `"rpc3"`), `"uff"` (or `"uff58"`), `"tydex"` (or `"tdx"`).
    pub fn parse(s: &str) -> Option<ExchangeFormat> {
        Some(match s.to_ascii_lowercase().as_str() {
            "rsp" | "rpc3" | "rpc" => ExchangeFormat::Rsp,
            "uff" | "uff58" | "unv" => ExchangeFormat::Uff,
            "tydex" | "tdx" => ExchangeFormat::Tydex,
            _ => return None,
        })
    }

    /// The file written in the output directory.
    pub fn file_name(self) -> &'static str {
        match self {
            ExchangeFormat::Rsp => "hub.rsp",
            ExchangeFormat::Uff => "hub.uff",
            ExchangeFormat::Tydex => "hub.tdx",
        }
    }
}

/// Fortran `Ew.d`: `d` digits after the point, a signed two-digit (or three-digit) exponent,
/// right-aligned in `w` characters (`1.00000E-04`, as UFF and TYDEX readers expect).
pub fn fortran_e(x: f64, w: usize, d: usize) -> String {
    let s = format!("{:.*E}", d, x);
    let (m, e) = s.split_once('E').unwrap_or((&s, "0"));
    let e: i32 = e.parse().unwrap_or(0);
    let body = format!("{m}E{}{:02}", if e < 0 { '-' } else { '+' }, e.abs());
    format!("{body:>w$}")
}

#[cfg(test)]
mod tests {
    use super::fortran_e;

    #[test]
    fn fortran_e_pads_and_signs_the_exponent() {
        assert_eq!(fortran_e(1e-4, 13, 5), "  1.00000E-04");
        assert_eq!(fortran_e(-2.5, 13, 5), " -2.50000E+00");
        assert_eq!(fortran_e(0.0, 20, 12), "  0.000000000000E+00");
        assert_eq!(fortran_e(1.5e100, 13, 5), " 1.50000E+100");
    }
}

/// Today's UTC date as `dd-Mon-yyyy` (TYDEX and UFF ID lines).
pub fn utc_date() -> String {
    let days = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() / 86_400).unwrap_or(0) as i64;
    // Civil from days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    const MON: [&str; 12] = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"];
    format!("{d:02}-{}-{y}", MON[(m - 1) as usize])
}

/// Write the exchange files `formats` of a run into `dir`.
pub fn write_all(dir: &std::path::Path, run: &crate::contact::result::RunResult, formats: &[ExchangeFormat]) -> Result<(), super::OutputError> {
    let sc = run.scenario;
    let ch = Channels::from_records(&run.output.records, sc.sample_rate_hz);
    let title = format!("{} at {} km/h on {}", run.base.name, sc.speed_kmh, sc.source.display());
    let date = utc_date();
    for &f in formats {
        let path = dir.join(f.file_name());
        let r = match f {
            ExchangeFormat::Rsp => rpc3::write_rsp(&path, &ch, &title),
            ExchangeFormat::Uff => uff58::write_uff(&path, &ch, &title, &date),
            ExchangeFormat::Tydex => {
                let info = tydex::TydexInfo {
                    measurement_id: title.clone(),
                    tyre: run.base.name.clone(),
                    date: date.clone(),
                    speed_m_per_s: crate::units::kmh_to_m_per_s(sc.speed_kmh),
                    loaded_radius_m: run.statics.hub_height_m.abs(),
                };
                tydex::write_tydex(&path, &ch, &info)
            }
        };
        r.map_err(|source| super::OutputError::Io { path: path.clone(), source })?;
    }
    Ok(())
}
