//! `rolltyre sweep [SCENARIO.toml] --speed-kmh 20:120:6 [--road a,b]`: independent runs of one
//! scenario over speeds × roads, in parallel (rayon), each in its own folder, and one summary
//! table and plot over all of them.
//!
//! Every combination is validated before any run starts (a bad road or field is exit code 2,
//! naming the run); a run that fails numerically does not stop the others: its row says why,
//! and the sweep exits 1. SIGINT stops every run at its next poll; finished outputs stay and
//! the table marks the cut runs (exit 130).

use super::common::parse_range;
use super::progress::SimProgress;
use super::simulate::{install_sigint, io, sigint_test_hook, write_outputs, INTERRUPTED};
use crate::contact::scenario::Scenario;
use crate::contact::simulate::Simulation;
use crate::output::hub::{summarise, Summary};
use crate::output::mcap::{write_mcap, McapOptions};
use crate::output::plot::{xy_plot, Series};
use crate::output::{write_csv, CsvTable};
use crate::Error;
use clap::Args;
use plotters::style::RGBColor;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scenario file (TOML); without it the embedded default.
    pub scenario: Option<PathBuf>,
    /// Speeds, km/h: START:STOP:COUNT or one value.
    #[arg(long = "speed-kmh", value_name = "START:STOP:COUNT")]
    pub speed_kmh: String,
    /// Roads (comma-separated road files); default: the scenario's own road.
    #[arg(long, value_delimiter = ',')]
    pub road: Vec<PathBuf>,
    /// Override a scenario field in every run: key=value, dotted for tables.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output directory: `sweep.csv`, `sweep.json`, `sweep.png` and one folder per run.
    #[arg(short = 'o', long, default_value = "sweep")]
    pub output: PathBuf,
    /// Runs at once (default: rayon's, i.e. the number of cores or RAYON_NUM_THREADS).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// One run of the sweep.
struct Case {
    name: String,
    speed_kmh: f64,
    road: String,
    scenario: Scenario,
}

/// What became of a run.
enum Outcome {
    Done(Box<Summary>),
    Failed(String),
}

fn road_label(p: &Path) -> String {
    let name = p.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string());
    name.trim_end_matches(".toml").trim_end_matches(".road").trim_end_matches(".csv").trim_end_matches(".crg").to_string()
}

pub fn run(a: SweepArgs) -> Result<(), Error> {
    let speeds = parse_range("--speed-kmh", &a.speed_kmh)?;
    let cwd = std::env::current_dir().map_err(|e| Error::Usage(format!("cannot read the working directory: {e}")))?;
    // Roads given on the command line are relative to where the user stands.
    let roads: Vec<Option<PathBuf>> =
        if a.road.is_empty() { vec![None] } else { a.road.iter().map(|p| Some(if p.is_absolute() { p.clone() } else { cwd.join(p) })).collect() };
    let mut cases = Vec::new();
    for road in &roads {
        for &v in &speeds {
            let mut sets = a.set.clone();
            sets.push(format!("speed_kmh={v}"));
            let road_name = match road {
                Some(p) => {
                    sets.push(format!("road={}", toml::Value::String(p.to_string_lossy().into_owned())));
                    road_label(p)
                }
                None => "scenario".to_string(),
            };
            let mut name = format!("{v:06.2}kmh");
            if road.is_some() {
                name.push('_');
                name.push_str(&road_name);
            }
            let mut scenario = match &a.scenario {
                Some(p) => Scenario::load(p, &sets),
                None => Scenario::default_with(&sets),
            }
            .map_err(|e| Error::Usage(format!("sweep run {name}: {e}")))?;
            // An MCAP log per run needs surface frames, as in `simulate`.
            if scenario.output.mcap.path_in(Path::new(".")).is_some() && scenario.output.frame_rate_hz <= 0.0 {
                scenario.output.frame_rate_hz = crate::output::mcap::DEFAULT_FRAME_RATE_HZ.min(scenario.sample_rate_hz);
            }
            cases.push(Case { name, speed_kmh: v, road: road_name, scenario });
        }
    }
    // Prepare (validate against model and road) before any run starts.
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(j) = a.jobs {
            if j == 0 {
                return Err(Error::Usage("--jobs must be ≥ 1".into()));
            }
            b = b.num_threads(j);
        }
        b.build().map_err(|e| Error::Usage(format!("--jobs: {e}")))?
    };
    let prepared: Vec<Result<Simulation, (String, Error)>> =
        pool.install(|| cases.par_iter().map(|c| Simulation::prepare(c.scenario.clone()).map_err(|e| (c.name.clone(), e))).collect());
    let mut sims = Vec::with_capacity(prepared.len());
    for p in prepared {
        match p {
            Ok(s) => sims.push(s),
            Err((name, e)) if e.exit_code() == 2 => return Err(Error::Usage(format!("sweep run {name}: {e}"))),
            Err((name, e)) => return Err(Error::Contact(crate::contact::ContactError::Numerical(format!("sweep run {name}: {e}")))),
        }
    }
    for (c, s) in cases.iter().zip(&sims) {
        for w in &s.warnings {
            eprintln!("rolltyre: warning: {}: {w}", c.name);
        }
    }
    // Nothing is overwritten without --force: the tables and every run's files.
    let mut planned: Vec<PathBuf> = ["sweep.csv", "sweep.json", "sweep.png"].iter().map(|n| a.output.join(n)).collect();
    for (c, sim) in cases.iter().zip(&sims) {
        let dir = a.output.join(&c.name);
        let npz = c.scenario.output.frame_rate_hz > 0.0 && c.scenario.output.mcap.path_in(&dir).is_none();
        planned.extend(super::simulate::planned_outputs(sim, &dir, npz));
        planned.extend(c.scenario.output.mcap.path_in(&dir));
    }
    crate::fsutil::refuse_existing(&planned).map_err(|e| Error::Usage(e.to_string()))?;
    std::fs::create_dir_all(&a.output).map_err(io(&a.output))?;
    install_sigint();
    let total: f64 = sims.iter().map(|s| s.n_steps as f64 * s.dt_s).sum();
    let bar = SimProgress::new(total, &format!("sweep 0/{}", sims.len()));
    let finished = AtomicUsize::new(0);
    let outcomes: Vec<Outcome> = pool.install(|| {
        cases
            .par_iter()
            .zip(sims.par_iter())
            .map(|(c, sim)| {
                let mut last = 0.0;
                let hook = sigint_test_hook(sim.scenario.sample_rate_hz);
                let (out, failure) = sim.run_partial(Some(&INTERRUPTED), |t| {
                    bar.advance(t - last);
                    last = t;
                    hook(t);
                });
                // A failed run still writes the steps it finished (its summary says where it stopped).
                let outcome = {
                    {
                        let summary = summarise(sim, &out);
                        let dir = a.output.join(&c.name);
                        let npz = c.scenario.output.frame_rate_hz > 0.0 && c.scenario.output.mcap.path_in(&dir).is_none();
                        let written = std::fs::create_dir_all(&dir).map_err(io(&dir)).and_then(|_| write_outputs(sim, &out, &summary, &dir, npz)).and_then(|_| {
                            match sim.scenario.output.mcap.path_in(&dir) {
                                Some(path) => {
                                    let opts = McapOptions { displacement_scale: sim.scenario.output.mcap_displacement_scale, scenario_file: None };
                                    write_mcap(&path, sim, &out, &opts).map(|_| ()).map_err(Error::Output)
                                }
                                None => Ok(()),
                            }
                        });
                        match (written, failure) {
                            (Ok(()), None) => Outcome::Done(Box::new(summary)),
                            (_, Some(e)) | (Err(e), None) => Outcome::Failed(e.to_string()),
                        }
                    }
                };
                let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
                bar.note(format!("sweep {k}/{}", cases.len()));
                outcome
            })
            .collect()
    });
    bar.finish();
    write_table(&a.output, &cases, &outcomes)?;
    plot_sweep(&a.output, &cases, &outcomes)?;
    print_table(&cases, &outcomes, &a.output);
    if INTERRUPTED.load(Ordering::SeqCst) {
        eprintln!("rolltyre: sweep interrupted; finished runs are complete, cut ones are marked in sweep.csv");
        std::process::exit(130);
    }
    let failed: Vec<&str> = cases.iter().zip(&outcomes).filter(|(_, o)| matches!(o, Outcome::Failed(_))).map(|(c, _)| c.name.as_str()).collect();
    if !failed.is_empty() {
        return Err(Error::Contact(crate::contact::ContactError::Numerical(format!("{} of {} sweep runs failed: {}", failed.len(), cases.len(), failed.join(", ")))));
    }
    Ok(())
}

const HEADER: &[&str] = &[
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

fn write_table(dir: &Path, cases: &[Case], outcomes: &[Outcome]) -> Result<(), Error> {
    let mut t = CsvTable::new(HEADER);
    let mut json = Vec::new();
    for (c, o) in cases.iter().zip(outcomes) {
        let mut row = vec![c.name.clone(), format!("{}", c.speed_kmh), c.road.clone()];
        match o {
            Outcome::Done(s) => {
                let status = match s.cut_short_at_s {
                    Some(t) => format!("interrupted at {t:.6} s"),
                    None => "ok".into(),
                };
                row.push(status);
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
                json.push(serde_json::json!({"run": c.name, "speed_kmh": c.speed_kmh, "road": c.road, "summary": s}));
            }
            Outcome::Failed(msg) => {
                // One CSV field: no commas or newlines inside.
                row.push(format!("failed: {}", msg.replace([',', '\n'], ";")));
                row.extend(std::iter::repeat_n(String::new(), HEADER.len() - 4));
                json.push(serde_json::json!({"run": c.name, "speed_kmh": c.speed_kmh, "road": c.road, "error": msg}));
            }
        }
        t.push(row);
    }
    write_csv(&dir.join("sweep.csv"), &t)?;
    let path = dir.join("sweep.json");
    crate::fsutil::atomic_write(&path, &serde_json::to_vec_pretty(&json).unwrap()).map_err(io(&path))?;
    Ok(())
}

fn plot_sweep(dir: &Path, cases: &[Case], outcomes: &[Outcome]) -> Result<(), Error> {
    let plots = cases.first().is_some_and(|c| c.scenario.output.plots);
    if !plots {
        return Ok(());
    }
    let palette = [RGBColor(200, 30, 30), RGBColor(30, 70, 200), RGBColor(40, 150, 60), RGBColor(160, 90, 20), RGBColor(120, 40, 160), RGBColor(20, 140, 150)];
    let mut roads: Vec<&str> = Vec::new();
    for c in cases {
        if !roads.contains(&c.road.as_str()) {
            roads.push(&c.road);
        }
    }
    let mut series = Vec::new();
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (k, r) in roads.iter().enumerate() {
        let pts: Vec<(f64, f64)> = cases
            .iter()
            .zip(outcomes)
            .filter(|(c, _)| c.road == *r)
            .filter_map(|(c, o)| match o {
                Outcome::Done(s) => Some((c.speed_kmh, s.fz_n.rms_fluctuation)),
                Outcome::Failed(_) => None,
            })
            .collect();
        for &(x, y) in &pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        series.push(Series { label: r.to_string(), color: palette[k % palette.len()], points: pts.clone(), line: true });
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
    )?;
    Ok(())
}

fn print_table(cases: &[Case], outcomes: &[Outcome], dir: &Path) {
    println!("{:<28} {:>9} {:>12} {:>12} {:>12} {:>9} {:>8}", "run", "km/h", "Fz mean N", "Fz RMS N", "peak F N", "RR coeff", "RTF");
    for (c, o) in cases.iter().zip(outcomes) {
        match o {
            Outcome::Done(s) => println!(
                "{:<28} {:>9.2} {:>12.2} {:>12.3} {:>12.2} {:>9.5} {:>8.2}{}",
                c.name,
                c.speed_kmh,
                s.fz_n.mean,
                s.fz_n.rms_fluctuation,
                s.peak_contact_force_n,
                s.rolling_resistance_coefficient,
                s.real_time_factor,
                if s.cut_short_at_s.is_some() { "  (interrupted)" } else { "" }
            ),
            Outcome::Failed(m) => println!("{:<28} {:>9.2}  failed: {m}", c.name, c.speed_kmh),
        }
    }
    println!("table in {}, runs in its subfolders", dir.join("sweep.csv").display());
}
