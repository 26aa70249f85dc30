//! `rolltyre sweep [SCENARIO.toml] --speed-kmh 20:120:6 [--road a,b]`: independent runs of one
//! scenario over speeds × roads, in parallel (rayon), each in its own folder, and one summary
//! table and plot over all of them; `--shard I/N` (or a scheduler's array index) does every
//! N-th run, `--skip-existing` skips the complete ones, `--plan` lists the runs, and
//! `rolltyre sweep merge DIR...` builds the tables from the runs' folders (`crate::sweep`).
//!
//! Every run of this process is validated before any starts (a bad road or field is exit
//! code 2, naming the run); a run that fails numerically does not stop the others: its row
//! says why, and the sweep exits 1. SIGINT stops every run at its next poll; finished outputs
//! stay and the table marks the cut runs (exit 130).

use super::common::parse_range;
use super::progress::SimProgress;
use super::simulate::{install_sigint, io, sigint_test_hook, write_outputs, INTERRUPTED};
use crate::contact::simulate::Simulation;
use crate::output::hub::summarise;
use crate::output::mcap::{write_mcap, McapOptions};
use crate::sweep::{plan_id, RunRecord, Shard, Status, RECORD_FILE};
use crate::Error;
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// Scenario file (TOML); without it the embedded default.
    pub scenario: Option<PathBuf>,
    /// Speeds, km/h: START:STOP:COUNT or one value.
    #[arg(long = "speed-kmh", value_name = "START:STOP:COUNT", required = true)]
    pub speed_kmh: Option<String>,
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
    /// Do only shard I of N: the runs k with k mod N = I (0-based). Without it, a scheduler's
    /// array index is used when set (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX,
    /// AWS_BATCH_JOB_ARRAY_INDEX). A shard writes its runs' folders, not the tables: build them
    /// with `rolltyre sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The number of shards when the index comes from the environment (needed for
    /// Kubernetes' JOB_COMPLETION_INDEX; overrides SLURM_ARRAY_TASK_COUNT / AWS_BATCH_JOB_ARRAY_SIZE).
    #[arg(long, value_name = "N", conflicts_with = "shard")]
    pub shard_count: Option<usize>,
    /// Skip the runs already complete in the output directory (their `run.json` says ok) and
    /// redo the others in place: retries are idempotent.
    #[arg(long)]
    pub skip_existing: bool,
    /// Print the runs (of this shard) as JSON lines and exit, without running anything.
    #[arg(long)]
    pub plan: bool,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Build `sweep.csv`, `sweep.json` and `sweep.png` from the run folders under DIR...
    /// (the output directories of a sweep's shards; every run must be there).
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Output directories of the shards (each holds one folder per run).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the tables; default: the first DIR.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// At most this many runs in one sweep (each is prepared, and held, before any starts).
pub const MAX_RUNS: usize = 1000;
/// At most this many runs at once (`--jobs`).
pub const MAX_JOBS: usize = 256;

pub fn run(a: SweepArgs) -> Result<(), Error> {
    if let Some(SweepCommand::Merge(m)) = a.command {
        return run_merge(m);
    }
    let speed_arg = a.speed_kmh.clone().unwrap_or_default();
    let speeds = parse_range("--speed-kmh", &speed_arg)?;
    let n_roads = a.road.len().max(1);
    if speeds.len().saturating_mul(n_roads) > MAX_RUNS {
        return Err(Error::Usage(format!(
            "--speed-kmh '{}' × {n_roads} road(s) = {} runs: a sweep holds at most {MAX_RUNS}",
            speed_arg,
            speeds.len() * n_roads
        )));
    }
    if let Some(j) = a.jobs {
        if !(1..=MAX_JOBS).contains(&j) {
            return Err(Error::Usage(format!("--jobs {j}: must lie in 1..={MAX_JOBS}")));
        }
    }
    let cwd = std::env::current_dir().map_err(|e| Error::Usage(format!("cannot read the working directory: {e}")))?;
    // Roads given on the command line are relative to where the user stands.
    let roads: Vec<Option<PathBuf>> =
        if a.road.is_empty() { vec![None] } else { a.road.iter().map(|p| Some(if p.is_absolute() { p.clone() } else { cwd.join(p) })).collect() };
    let cases = crate::sweep::cases(&roads, &speeds, &a.set, a.scenario.as_deref()).map_err(Error::Usage)?;
    let plan = plan_id(cases.iter().map(|c| (c.name.as_str(), c.scenario.text.as_str())));
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s).map_err(Error::Usage)?),
        None => Shard::from_env(|k| std::env::var(k).ok(), a.shard_count).map_err(Error::Usage)?,
    };
    if let Some(s) = shard.as_ref().filter(|s| s.source != "--shard") {
        eprintln!("rolltyre: sweep shard {}/{} (from {})", s.index, s.count, s.source);
    }
    let owned: Vec<usize> = (0..cases.len()).filter(|&k| shard.as_ref().is_none_or(|s| s.owns(k))).collect();
    let whole = shard.as_ref().is_none_or(|s| s.count == 1);
    if a.plan {
        for &k in &owned {
            let c = &cases[k];
            let dir = a.output.join(&c.name);
            let done = RunRecord::read(&dir).ok().flatten().is_some_and(|r| r.plan == plan && r.status == Status::Ok);
            let line = serde_json::json!({
                "index": k,
                "runs": cases.len(),
                "shard": format!("{k}/{}", cases.len()),
                "run": c.name,
                "speed_kmh": c.speed_kmh,
                "road": c.road,
                "dir": dir.display().to_string(),
                "plan": plan,
                "done": done,
            });
            outln!("{line}");
        }
        return Ok(());
    }
    // Complete runs are kept with --skip-existing; a record of another sweep is refused.
    let mut kept: Vec<RunRecord> = Vec::new();
    let mut todo: Vec<usize> = Vec::new();
    for &k in &owned {
        let dir = a.output.join(&cases[k].name);
        match RunRecord::read(&dir).map_err(Error::Usage)? {
            Some(r) if a.skip_existing && r.plan != plan => {
                return Err(Error::Usage(format!(
                    "{}: the run of another sweep (another scenario, speeds or roads): remove it or choose another output",
                    dir.join(RECORD_FILE).display()
                )))
            }
            Some(r) if a.skip_existing && r.status == Status::Ok => kept.push(r),
            _ => todo.push(k),
        }
    }
    // Prepare (validate against model and road) before any run starts.
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(j) = a.jobs {
            b = b.num_threads(j);
        }
        b.build().map_err(|e| Error::Usage(format!("--jobs: {e}")))?
    };
    // The runs are the parallelism: faer's own threads inside each run's dense products
    // would only contend with the other runs for the cores (they spin while they wait).
    faer::set_global_parallelism(faer::Par::Seq);
    // What the runs share (the tyre, its rotating model, each road) is built once.
    let scenarios: Vec<crate::scenario::Scenario> = todo.iter().map(|&k| cases[k].scenario.clone()).collect();
    let prepared: Vec<Result<Simulation, (String, Error)>> =
        pool.install(|| crate::scenario::prepare_all(&scenarios)).into_iter().zip(&todo).map(|(r, &k)| r.map_err(|e| (cases[k].name.clone(), e))).collect();
    let mut sims = Vec::with_capacity(prepared.len());
    for p in prepared {
        match p {
            Ok(s) => sims.push(s),
            Err((name, e)) if e.exit_code() == 2 => return Err(Error::Usage(format!("sweep run {name}: {e}"))),
            Err((name, e)) => return Err(Error::Contact(crate::contact::ContactError::Numerical(format!("sweep run {name}: {e}")))),
        }
    }
    for (&k, s) in todo.iter().zip(&sims) {
        for w in &s.warnings {
            eprintln!("rolltyre: warning: {}: {w}", cases[k].name);
        }
    }
    if a.skip_existing {
        // A retry redoes the incomplete runs in place (and rewrites the tables).
        crate::files::atomic::set_no_clobber(false);
    } else {
        // Nothing is overwritten without --force: the tables and every run's files.
        let mut planned: Vec<PathBuf> = if whole { crate::sweep::plan_sweep_outputs(&a.output) } else { Vec::new() };
        for &k in &todo {
            let c = &cases[k];
            let dir = a.output.join(&c.name);
            let npz = c.scenario.output.frame_rate_hz > 0.0 && c.scenario.output.mcap.path_in(&dir).is_none();
            planned.extend(super::simulate::planned_outputs(&c.scenario, &dir, npz));
            planned.extend(c.scenario.output.mcap.path_in(&dir));
            planned.push(dir.join(RECORD_FILE));
        }
        crate::files::atomic::refuse_collisions(&planned).map_err(|e| Error::Usage(e.to_string()))?;
        crate::files::atomic::refuse_existing(&planned).map_err(|e| Error::Usage(e.to_string()))?;
    }
    std::fs::create_dir_all(&a.output).map_err(io(&a.output))?;
    install_sigint();
    let total: f64 = sims.iter().map(|s| s.n_steps as f64 * s.dt_s).sum();
    let bar = SimProgress::new(total, &format!("sweep 0/{}", sims.len()));
    let finished = AtomicUsize::new(0);
    let runs = cases.len();
    // The costliest runs start first, each free thread taking the next (crate::sweep::schedule).
    let keys: Vec<(f64, f64)> = sims.iter().map(crate::sweep::cost_key).collect();
    let order = crate::sweep::costliest_first(&keys);
    let done: Vec<Result<RunRecord, Error>> = crate::sweep::run_in_order(&pool, &order, |p| {
        let (k, sim) = (todo[p], &sims[p]);
        let c = &cases[k];
        let mut last = 0.0;
        let hook = sigint_test_hook(sim.scenario.sample_rate_hz);
        let (out, failure) = sim.run_partial(Some(&INTERRUPTED), |t| {
            bar.advance(t - last);
            last = t;
            hook(t);
        });
        // A failed run still writes the steps it finished (its summary says where it stopped).
        let run = sim.result(&out);
        let summary = summarise(&run);
        let dir = a.output.join(&c.name);
        let npz = c.scenario.output.frame_rate_hz > 0.0 && c.scenario.output.mcap.path_in(&dir).is_none();
        let written = std::fs::create_dir_all(&dir).map_err(io(&dir)).and_then(|_| write_outputs(&run, &summary, &dir, npz)).and_then(|_| {
            match sim.scenario.output.mcap.path_in(&dir) {
                Some(path) => {
                    let opts = McapOptions { displacement_scale: sim.scenario.output.mcap_displacement_scale, scenario_file: None };
                    write_mcap(&path, &run, &opts).map(|_| ()).map_err(Error::Output)
                }
                None => Ok(()),
            }
        });
        let message = match (written, failure) {
            (Ok(()), None) => None,
            (_, Some(e)) | (Err(e), None) => Some(e.to_string()),
        };
        let outcome = match &message {
            None => Ok(&summary),
            Some(m) => Err(m.as_str()),
        };
        let rec = RunRecord::new(&plan, k, runs, &c.name, c.speed_kmh, &c.road, c.scenario.output.plots, outcome);
        // The record is written last: its presence marks the run complete. The table is
        // built from the record as read back, as `sweep merge` reads it.
        let path = dir.join(RECORD_FILE);
        let text = rec.to_json();
        let r = crate::files::atomic::atomic_write(&path, text.as_bytes()).map_err(io(&path)).map(|_| RunRecord::from_json(&path, &text).expect("a record reads back"));
        let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
        bar.note(format!("sweep {n}/{}", todo.len()));
        r
    });
    bar.finish();
    let mut records = kept;
    for r in done {
        records.push(r?);
    }
    records.sort_by_key(|r| r.index);
    if whole {
        crate::sweep::write_tables(&a.output, &records)?;
        crate::sweep::plot_sweep(&a.output, &records)?;
    }
    print_table(&records, &a.output, whole);
    if let Some(s) = &shard {
        let skipped = records.len() - todo.len();
        eprintln!(
            "rolltyre: shard {}/{}: {} of {} runs here ({} done now, {} complete before){}",
            s.index,
            s.count,
            records.len(),
            runs,
            todo.len(),
            skipped,
            if whole { String::new() } else { format!("; when every shard is done: rolltyre sweep merge {}", a.output.display()) }
        );
    }
    if INTERRUPTED.load(Ordering::SeqCst) {
        return Err(crate::interrupt::Interrupted("sweep interrupted (Ctrl-C); finished runs are complete, cut ones are marked in sweep.csv".into()).into());
    }
    let failed: Vec<&str> = records.iter().filter(|r| r.status == Status::Failed).map(|r| r.run.as_str()).collect();
    if !failed.is_empty() {
        return Err(Error::Contact(crate::contact::ContactError::Numerical(format!("{} of {} sweep runs failed: {}", failed.len(), records.len(), failed.join(", ")))));
    }
    Ok(())
}

fn run_merge(m: MergeArgs) -> Result<(), Error> {
    let out = m.output.clone().unwrap_or_else(|| m.dirs[0].clone());
    let merged = crate::sweep::merge(&m.dirs, &out)?;
    print_table(&merged.records, &out, true);
    if !merged.unfinished.is_empty() {
        eprintln!("rolltyre: warning: {} runs did not finish: {}", merged.unfinished.len(), merged.unfinished.join(", "));
    }
    Ok(())
}

fn print_table(records: &[RunRecord], dir: &Path, whole: bool) {
    outln!("{:<28} {:>9} {:>12} {:>12} {:>12} {:>9} {:>8}", "run", "km/h", "Fz mean N", "Fz RMS N", "peak F N", "RR coeff", "RTF");
    let num = |r: &RunRecord, i: usize| r.row[i].parse::<f64>().unwrap_or(f64::NAN);
    for r in records {
        match r.status {
            Status::Failed => outln!("{:<28} {:>9.2}  {}", r.run, r.speed_kmh, r.row[3]),
            _ => outln!(
                "{:<28} {:>9.2} {:>12.2} {:>12.3} {:>12.2} {:>9.5} {:>8.2}{}",
                r.run,
                r.speed_kmh,
                num(r, 6),
                num(r, 7),
                num(r, 11),
                num(r, 13),
                num(r, 17),
                if r.status == Status::Interrupted { "  (interrupted)" } else { "" }
            ),
        }
    }
    if whole {
        outln!("table in {}, runs in its subfolders", dir.join("sweep.csv").display());
    } else {
        outln!("runs in the subfolders of {}", dir.display());
    }
}
