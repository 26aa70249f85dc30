//! The runs of a sweep: roads outer, speeds inner, each a whole scenario (the file, then
//! `--set`, then the run's speed and road, which win), named after its speed and road so that
//! every run writes into a folder of its own.

use crate::scenario::params::{Override, Scenario};
use std::path::{Path, PathBuf};

/// One run of the sweep.
#[derive(Debug, Clone)]
pub struct Case {
    /// The run's folder name, e.g. `030.00kmh` or `030.00kmh_belgian_block`.
    pub name: String,
    pub speed_kmh: f64,
    /// The road's label (its file name without the road extensions), or `scenario`.
    pub road: String,
    pub scenario: Scenario,
}

/// A road file's label in run names: the file name without `.toml`, `.road`, `.csv`, `.crg`.
pub fn road_label(p: &Path) -> String {
    let name = p.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string());
    name.trim_end_matches(".toml").trim_end_matches(".road").trim_end_matches(".csv").trim_end_matches(".crg").to_string()
}

/// The sweep's runs over `roads` (None: the scenario's own road) × `speeds` (km/h), with the
/// overrides `sets` (`key=value`) on the scenario file `scenario_file` (None: the embedded default).
/// Refused, naming the run, when a run's scenario is not valid, and when two runs would share
/// a folder (a repeated speed, a road given twice, two roads with the same file stem).
pub fn cases(roads: &[Option<PathBuf>], speeds: &[f64], sets: &[String], scenario_file: Option<&Path>) -> Result<Vec<Case>, String> {
    let mut cases: Vec<Case> = Vec::new();
    for road in roads {
        for &v in speeds {
            let road_name = match road {
                Some(p) => road_label(p),
                None => "scenario".to_string(),
            };
            let mut name = format!("{v:06.2}kmh");
            if road.is_some() {
                name.push('_');
                name.push_str(&road_name);
            }
            // --set, then the run's speed and road (typed: they win over the file and --set).
            let scenario = Override::parse_all(sets).and_then(|mut overrides| {
                // A whole number stays an integer, as `--set speed_kmh=30` gives it: the run's
                // scenario text, and with it the sweep's plan id, match those of earlier versions.
                let speed = if v.fract() == 0.0 && v.abs() < 1e15 { toml::Value::Integer(v as i64) } else { toml::Value::Float(v) };
                overrides.push(Override::typed("speed_kmh", speed));
                if let Some(p) = road {
                    overrides.push(Override::typed("road", toml::Value::String(p.to_string_lossy().into_owned())));
                }
                Scenario::load_or_default(scenario_file, overrides)
            });
            let mut scenario = scenario.map_err(|e| format!("sweep run {name}: {e}"))?;
            // An MCAP log per run needs surface frames, as in `simulate`.
            if scenario.output.mcap.path_in(Path::new(".")).is_some() {
                scenario.frames_for_mcap();
            }
            cases.push(Case { name, speed_kmh: v, road: road_name, scenario });
        }
    }
    // Each run writes into its own folder, named after its speed and road: two runs with one
    // name (a repeated speed, a road given twice, two roads with the same file stem) would
    // write over each other.
    for (i, c) in cases.iter().enumerate() {
        if let Some(j) = cases[..i].iter().position(|d| d.name == c.name) {
            return Err(format!(
                "sweep runs {} and {} would share the folder '{}' (a repeated speed, or roads with the same name): give distinct speeds and roads",
                j + 1,
                i + 1,
                c.name
            ));
        }
    }
    Ok(cases)
}
