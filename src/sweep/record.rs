//! What a finished sweep run leaves in its folder (`run.json`), and the tables over runs
//! (`sweep.csv`, `sweep.json`, `sweep.png`) built from those records, whether they come from
//! one process or from shards merged afterwards.
//!
//! `run.json` is written last, atomically: its presence with `status = "ok"` is what makes a
//! run complete (`--skip-existing`). It carries the run's row of `sweep.csv` as the formatted
//! strings, so that a merged table is byte for byte the table one process writes.

use crate::output::hub::Summary;
use crate::output::plot::{xy_plot, Series};
use crate::output::{write_csv, CsvTable, OutputError};
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The columns of `sweep.csv`.
pub const HEADER: &[&str] = &[
    "run",
    "speed_kmh",
    "road",
    "status",
    "static_load_n",
    "static_hub_height_m",
    "fz_mean_n",
    "fz_rms_fluctuation_n",
    "fx_mean_n",
    "fx_rms_fluctuation_n",
    "my_mean_nm",
    "peak_contact_force_n",
    "mean_contact_length_m",
    "rolling_resistance_coefficient",
    "newton_iterations_mean",
    "newton_iterations_max",
    "momentum_check_rel",
    "real_time_factor",
];

/// The file name of a run's record in its folder.
pub const RECORD_FILE: &str = "run.json";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    Interrupted,
    Failed,
}

/// One run of a sweep, as recorded in its folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// The sweep's plan (a checksum of every run's name and scenario): shards of one sweep agree.
    pub plan: String,
    /// Position k in the sweep's order (shard k mod N), and the sweep's number of runs.
    pub index: usize,
    pub runs: usize,
    pub run: String,
    pub speed_kmh: f64,
    pub road: String,
    /// Whether the sweep draws `sweep.png` (the scenario's `output.plots`).
    pub plots: bool,
    pub status: Status,
    /// The run's row of `sweep.csv`, formatted.
    pub row: Vec<String>,
    /// The run's entry of `sweep.json`: its summary, or its error.
    pub entry: serde_json::Value,
}

impl RunRecord {
    /// The record of a run that produced `summary` (a finished or interrupted run), or that
    /// failed with `error`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(plan: &str, index: usize, runs: usize, run: &str, speed_kmh: f64, road: &str, plots: bool, outcome: Result<&Summary, &str>) -> RunRecord {
        let mut row = vec![run.to_string(), format!("{speed_kmh}"), road.to_string()];
        let (status, entry) = match outcome {
            Ok(s) => {
                row.push(match s.cut_short_at_s {
                    Some(t) => format!("interrupted at {t:.6} s"),
                    None => "ok".into(),
                });
                for v in [
                    s.static_load_n,
                    s.static_hub_height_m,
                    s.fz_n.mean,
                    s.fz_n.rms_fluctuation,
                    s.fx_n.mean,
                    s.fx_n.rms_fluctuation,
                    s.my_nm.mean,
                    s.peak_contact_force_n,
                    s.mean_contact_length_m,
                    s.rolling_resistance_coefficient,
                    s.newton_iterations_mean,
                ] {
                    row.push(format!("{v:.9e}"));
                }
                row.push(s.newton_iterations_max.to_string());
                row.push(format!("{:.3e}", s.momentum_check_rel));
                row.push(format!("{:.3}", s.real_time_factor));
                let status = if s.cut_short_at_s.is_some() { Status::Interrupted } else { Status::Ok };
                (status, serde_json::json!({"run": run, "speed_kmh": speed_kmh, "road": road, "summary": s}))
            }
            Err(msg) => {
                // One CSV field: no commas or newlines inside.
                row.push(format!("failed: {}", msg.replace([',', '\n'], ";")));
                row.extend(std::iter::repeat_n(String::new(), HEADER.len() - 4));
                (Status::Failed, serde_json::json!({"run": run, "speed_kmh": speed_kmh, "road": road, "error": msg}))
            }
        };
        RunRecord { plan: plan.to_string(), index, runs, run: run.to_string(), speed_kmh, road: road.to_string(), plots, status, row, entry }
    }

    /// The record as `run.json` text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a run record serialises")
    }

    /// Parse `run.json` text; `path` names it in the message.
    pub fn from_json(path: &Path, text: &str) -> Result<RunRecord, String> {
        let r: RunRecord = serde_json::from_str(text).map_err(|e| format!("{}: not a sweep run record: {e}", path.display()))?;
        if r.row.len() != HEADER.len() || r.index >= r.runs {
            return Err(format!("{}: inconsistent run record (row of {} fields, index {} of {})", path.display(), r.row.len(), r.index, r.runs));
        }
        Ok(r)
    }

    /// Read `DIR/run.json`: `Ok(None)` when it does not exist.
    pub fn read(dir: &Path) -> Result<Option<RunRecord>, String> {
        let path = dir.join(RECORD_FILE);
        match std::fs::read_to_string(&path) {
            Ok(text) => RunRecord::from_json(&path, &text).map(Some),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: {e}", path.display())),
        }
    }

    /// RMS fluctuation of Fz, for the plot (finished runs only).
    fn fz_rms(&self) -> Option<f64> {
        (self.status != Status::Failed).then(|| self.entry["summary"]["fz_n"]["rms_fluctuation"].as_f64()).flatten()
    }
}

/// A checksum of the sweep's plan: every run's name and scenario text, in order.
pub fn plan_id<'a>(runs: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    let mut h = crc32fast::Hasher::new();
    for (name, scenario) in runs {
        h.update(name.as_bytes());
        h.update(b"\n");
        h.update(scenario.as_bytes());
        h.update(b"\n");
    }
    format!("{:08x}", h.finalize())
}

/// The tables a sweep (or a merge) writes into `dir`.
pub fn plan_sweep_outputs(dir: &Path) -> Vec<std::path::PathBuf> {
    ["sweep.csv", "sweep.json", "sweep.png"].iter().map(|n| dir.join(n)).collect()
}

/// Write `sweep.csv` and `sweep.json` (records in index order) into `dir`.
pub fn write_tables(dir: &Path, records: &[RunRecord]) -> Result<(), OutputError> {
    let mut t = CsvTable::new(HEADER);
    for r in records {
        t.push(r.row.clone());
    }
    write_csv(&dir.join("sweep.csv"), &t)?;
    let entries: Vec<&serde_json::Value> = records.iter().map(|r| &r.entry).collect();
    let path = dir.join("sweep.json");
    crate::files::atomic::atomic_write(&path, &serde_json::to_vec_pretty(&entries).unwrap()).map_err(|source| OutputError::Io { path, source })?;
    Ok(())
}

/// `sweep.png`: RMS fluctuation of the vertical hub force against speed, a line per road
/// (when the runs' scenario draws plots and at least one run finished).
pub fn plot_sweep(dir: &Path, records: &[RunRecord]) -> Result<(), OutputError> {
    if !records.first().is_some_and(|r| r.plots) {
        return Ok(());
    }
    let palette = [RGBColor(200, 30, 30), RGBColor(30, 70, 200), RGBColor(40, 150, 60), RGBColor(160, 90, 20), RGBColor(120, 40, 160), RGBColor(20, 140, 150)];
    let mut roads: Vec<&str> = Vec::new();
    for r in records {
        if !roads.contains(&r.road.as_str()) {
            roads.push(&r.road);
        }
    }
    let mut series = Vec::new();
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (k, road) in roads.iter().enumerate() {
        let pts: Vec<(f64, f64)> = records.iter().filter(|r| r.road == *road).filter_map(|r| Some((r.speed_kmh, r.fz_rms()?))).collect();
        for &(x, y) in &pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        series.push(Series { label: road.to_string(), color: palette[k % palette.len()], points: pts.clone(), line: true });
        series.push(Series { label: String::new(), color: palette[k % palette.len()], points: pts, line: false });
    }
    if !x0.is_finite() {
        return Ok(());
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
        x0 -= 1.0;
    }
    let pad = 0.05 * (x1 - x0);
    xy_plot(
        &dir.join("sweep.png"),
        "RMS fluctuation of the vertical hub force against speed",
        "speed (km/h)",
        "RMS of Fz − mean (N)",
        (x0 - pad, x1 + pad),
        (0.0, if y1 > 0.0 { 1.1 * y1 } else { 1.0 }),
        &series,
        &[],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_survives_its_json_and_a_failure_is_one_field() {
        let r = RunRecord::new("0000abcd", 1, 3, "030.00kmh", 30.0, "scenario", false, Err("t = 0.1 s (step 2): no, really,\nno"));
        let back = RunRecord::from_json(Path::new("run.json"), &r.to_json()).unwrap();
        assert_eq!(back.row, r.row);
        assert_eq!(back.status, Status::Failed);
        assert_eq!(back.row[3], "failed: t = 0.1 s (step 2): no; really;;no");
        assert_eq!(back.row.len(), HEADER.len());
        let e = RunRecord::from_json(Path::new("x/run.json"), "{\"plan\": 1}").unwrap_err();
        assert!(e.starts_with("x/run.json: not a sweep run record"), "{e}");
        assert_ne!(plan_id([("a", "x")]), plan_id([("a", "y")]));
    }
}
