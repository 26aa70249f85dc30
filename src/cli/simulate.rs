//! `rolltyre simulate [SCENARIO.toml]` and `rolltyre scenario --print-default`.

use crate::scenario::params::{Override, Scenario, DEFAULT_SCENARIO};
use crate::contact::result::RunResult;
use crate::contact::simulate::Simulation;
use crate::output::hub::{plot_hub, summarise, write_hub_csv, Summary};
use crate::output::mcap::{write_mcap, McapOptions};
use crate::Error;
use clap::Args;
use super::progress::SimProgress;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by SIGINT; the time loop polls it and stops cleanly.
pub use crate::interrupt::INTERRUPTED;

/// From here on a SIGINT is polled (the time loop keeps the finished steps) instead of ending
/// the process at once ([`crate::interrupt`]; the handler itself is installed in `main`).
pub(super) fn install_sigint() {
    crate::interrupt::set_mode(crate::interrupt::Mode::Poll);
}

/// Test hook: with `ROLLTYRE_TEST_SIGINT_AT_STEP=N` in the environment, the process raises
/// SIGINT on itself once a run's progress report has passed time step `N` (reports come every
/// 1 % of a run), so interrupt tests stop the time loop mid-way whatever the machine's speed,
/// through the real handler. Without the variable this does nothing.
pub(super) fn sigint_test_hook(sample_rate_hz: f64) -> impl Fn(f64) + Sync {
    static RAISED: AtomicBool = AtomicBool::new(false);
    let at_step: Option<f64> = std::env::var("ROLLTYRE_TEST_SIGINT_AT_STEP").ok().and_then(|v| v.trim().parse().ok());
    move |t_s: f64| {
        if let Some(n) = at_step {
            if t_s * sample_rate_hz + 0.5 >= n && !RAISED.swap(true, Ordering::SeqCst) {
                #[cfg(unix)]
                // SAFETY: raise(3) sends a signal to this process; the handler is installed.
                unsafe {
                    libc::raise(libc::SIGINT);
                }
            }
        }
    }
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); without it the embedded default runs (`rolltyre scenario
    /// --print-default` shows it).
    pub scenario: Option<PathBuf>,
    /// Override a scenario field: key=value, dotted for tables (contact.window_deg=30).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Record a point at the full sample rate: NODE:DIR (DIR: x, y, z, radial, tangential).
    #[arg(long = "probe", value_name = "NODE:DIR")]
    pub probe: Vec<String>,
    /// Output directory.
    #[arg(short = 'o', long, default_value = "out")]
    pub output: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write an MCAP log (Foxglove, Rerun) to PATH (relative to the current directory); the
    /// scenario's `output.mcap` names one in the output directory instead.
    #[arg(long, value_name = "PATH")]
    pub mcap: Option<PathBuf>,
    /// Add the truncated modes' static compliance at the contact points (as
    /// `--set contact.residual_flexibility=true`; needs a model with a stiffness matrix).
    #[arg(long)]
    pub residual_flexibility: bool,
}

#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Print the embedded default scenario, a documented template.
    #[arg(long)]
    pub print_default: bool,
}

pub fn run_scenario(a: ScenarioArgs) -> Result<(), Error> {
    if !a.print_default {
        return Err(Error::Usage("scenario: nothing to do (try --print-default)".into()));
    }
    out!("{DEFAULT_SCENARIO}");
    Ok(())
}

pub(super) fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Output(crate::output::OutputError::io(path)(source))
}

pub fn run(a: SimulateArgs) -> Result<(), Error> {
    // --set, then the typed flags (they win over both the file and --set).
    let mut overrides = Override::parse_all(&a.set)?;
    if !a.probe.is_empty() {
        overrides.push(Override::typed("output.probes", toml::Value::Array(a.probe.iter().map(|p| toml::Value::String(p.clone())).collect())));
    }
    if a.residual_flexibility {
        overrides.push(Override::typed("contact.residual_flexibility", toml::Value::Boolean(true)));
    }
    let mut scenario = Scenario::load_or_default(a.scenario.as_deref(), overrides)?;
    let mcap_path = a.mcap.clone().or_else(|| scenario.output.mcap.path_in(&a.output));
    // response.npz only when the scenario asks for frames; the MCAP log needs them anyway.
    let npz = scenario.output.frame_rate_hz > 0.0;
    if mcap_path.is_some() {
        scenario.frames_for_mcap();
    }
    // Every file this run writes, checked before any work: none may exist (without --force),
    // none may be a device or pipe, no two may be the same file.
    let mut planned = planned_outputs(&scenario, &a.output, npz);
    planned.extend(mcap_path.clone());
    crate::files::atomic::refuse_collisions(&planned).map_err(|e| Error::Usage(e.to_string()))?;
    crate::files::atomic::refuse_existing(&planned).map_err(|e| Error::Usage(e.to_string()))?;
    let sim = Simulation::prepare(scenario)?;
    for w in &sim.warnings {
        eprintln!("rolltyre: warning: {w}");
    }
    if let Some(r) = &sim.residual {
        eprintln!(
            "rolltyre: residual flexibility at {} points: the kept modes miss up to {:.1} % of a point's static compliance (Cholesky {:.2} s, columns {:.2} s)",
            r.g.nrows(),
            100.0 * r.worst_missing_fraction,
            r.factor_s,
            r.columns_s
        );
    }
    crate::files::atomic::refuse_existing(&planned).map_err(|e| Error::Usage(e.to_string()))?;
    std::fs::create_dir_all(&a.output).map_err(io(&a.output))?;
    install_sigint();
    let bar = SimProgress::new(sim.scenario.duration_s, "simulate");
    let hook = sigint_test_hook(sim.scenario.sample_rate_hz);
    let (out, failure) = sim.run_partial(Some(&INTERRUPTED), |t| {
        bar.set(t);
        hook(t);
    });
    bar.finish();
    if let Some((step, c, t)) = crate::contact::patch_edge::first_step_at_edge(&sim.points, &out.forces) {
        eprintln!(
            "rolltyre: warning: at t = {:.6} s (step {step}) the contact patch reached the edge of the contact points ({c} of {t} in contact): from there the points cut the patch; widen contact.window_deg (or contact.patch)",
            step as f64 * sim.dt_s
        );
    }
    let run = sim.result(&out);
    let summary = summarise(&run);
    write_outputs(&run, &summary, &a.output, npz)?;
    if let Some(path) = &mcap_path {
        let scenario_file = match &a.scenario {
            Some(p) => {
                let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario.toml".into());
                Some((name, std::fs::read(p).map_err(io(p))?))
            }
            None => None,
        };
        let opts = McapOptions { displacement_scale: sim.scenario.output.mcap_displacement_scale, scenario_file };
        let st = write_mcap(path, &run, &opts)?;
        if !a.json {
            outln!("MCAP log {} ({} messages, {:.2} MB)", path.display(), st.messages, st.bytes as f64 / 1e6);
        }
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&summary).unwrap());
    } else {
        let fs = sim.scenario.sample_rate_hz;
        let ride_note = match (sim.scenario.output.plots, crate::output::ride::ride_segment_len(out.records.len(), fs)) {
            (false, _) => String::new(),
            (true, Some(_)) => format!("; PSD in {}", crate::output::ride::RIDE_PLOT),
            (true, None) => format!("; a PSD plot needs a run of {:.2} s or more", crate::output::ride::ride_min_duration_s(fs)),
        };
        print_summary(&summary, &a.output, &ride_note);
    }
    if let Some(e) = failure {
        // Everything before the failing step is written and says so (summary, MCAP metadata).
        eprintln!("rolltyre: the run stopped early; outputs in {} hold the steps up to t = {:.6} s", a.output.display(), out.cut_short_at_s.unwrap_or(0.0));
        return Err(e);
    }
    if let Some(t) = out.cut_short_at_s {
        return Err(crate::interrupt::Interrupted(format!("interrupted at t = {t:.6} s (Ctrl-C); outputs hold what was finished")).into());
    }
    Ok(())
}

/// Every file [`write_outputs`] writes into `dir` for this run.
pub(super) fn planned_outputs(sc: &Scenario, dir: &Path, npz: bool) -> Vec<PathBuf> {
    let mut names = vec!["scenario.toml", "summary.json"];
    if sc.output.csv {
        names.push("hub.csv");
    }
    if !sc.output.probes.is_empty() {
        names.push("probes.csv");
    }
    if npz {
        names.push("response.npz");
    }
    if sc.output.plots {
        names.extend(crate::output::hub::PLOT_FILES);
        if matches!(sc.hub, crate::wheel::HubSpec::QuarterCar(_)) {
            names.push(crate::output::ride::RIDE_PLOT);
        }
    }
    names.extend(sc.exchange_formats().into_iter().map(|f| f.file_name()));
    names.into_iter().map(|n| dir.join(n)).collect()
}

pub(super) fn write_outputs(run: &RunResult, s: &Summary, dir: &Path, npz: bool) -> Result<(), Error> {
    // The tables and the plots are independent: side by side when the pool has a thread free
    // (a single `simulate`, or the last run of a sweep while the other cores are idle).
    let (files, plots) = rayon::join(|| write_tables(run, s, dir, npz), || write_plots(run, dir));
    files.and(plots)
}

/// The scenario, the hub table, the summary, probes, the response frames and exchange files.
fn write_tables(run: &RunResult, s: &Summary, dir: &Path, npz: bool) -> Result<(), Error> {
    let (sc, out) = (run.scenario, run.output);
    crate::files::atomic::atomic_write(&dir.join("scenario.toml"), sc.text.as_bytes()).map_err(io(dir))?;
    if sc.output.csv {
        write_hub_csv(&dir.join("hub.csv"), &out.records)?;
    }
    let json = serde_json::to_vec_pretty(s).unwrap();
    crate::files::atomic::atomic_write(&dir.join("summary.json"), &json).map_err(io(dir))?;
    if !run.probe_labels.is_empty() {
        crate::output::response::write_probes_csv(&dir.join("probes.csv"), run.probe_labels, &out.records, &out.probes)?;
    }
    if let Some(fr) = out.frames.as_ref().filter(|_| npz) {
        crate::output::response::write_response_npz(&dir.join("response.npz"), run.base, fr)?;
    }
    if !out.records.is_empty() {
        crate::output::exchange::write_all(dir, run, &sc.exchange_formats())?;
    }
    Ok(())
}

/// The hub-force plots, and the ride plot of a quarter car.
fn write_plots(run: &RunResult, dir: &Path) -> Result<(), Error> {
    let (sc, out) = (run.scenario, run.output);
    if sc.output.plots {
        let angle = crate::output::hub::nominal_wheel_angle_rad(&out.records, run.omega_rad_per_s);
        let title = format!("{} at {} km/h", run.base.name, sc.speed_kmh);
        plot_hub(dir, &out.records, sc.sample_rate_hz, &angle, &title)?;
        crate::output::ride::plot_ride(dir, &out.records, sc.sample_rate_hz, &title)?;
    }
    Ok(())
}

/// `ride_note`: what became of the ride plot (a quarter car's), appended to its line.
fn print_summary(s: &Summary, dir: &Path, ride_note: &str) {
    outln!("{} at {} km/h (Ω = {:.3} rad/s), {} solver, {} formulation", s.tyre, s.speed_kmh, s.spin_rad_per_s, s.solver, s.formulation);
    outln!(
        "static: load {:.2} N, hub height {:.6} m, {} of {} points in contact",
        s.static_load_n, s.static_hub_height_m, s.static_points_in_contact, s.contact_points
    );
    outln!("{} steps of {:.3e} s ({} s simulated)", s.steps, 1.0 / s.sample_rate_hz, s.duration_s);
    outln!("hub wrench (ISO 8855, tyre on hub):        mean       RMS fluct.");
    for (name, st) in [("Fx N", s.fx_n), ("Fy N", s.fy_n), ("Fz N", s.fz_n), ("Mx N·m", s.mx_nm), ("My N·m", s.my_nm), ("Mz N·m", s.mz_nm)] {
        outln!("  {name:<8} {:>16.6} {:>16.6}", st.mean, st.rms_fluctuation);
    }
    outln!("peak contact force {:.2} N, mean contact length {:.4} m", s.peak_contact_force_n, s.mean_contact_length_m);
    outln!(
        "rolling resistance: moment {:.4} N·m, force {:.4} N, coefficient {:.5} ({})",
        s.rolling_resistance_moment_nm, s.rolling_resistance_force_n, s.rolling_resistance_coefficient, s.rolling_resistance_origin
    );
    outln!(
        "Newton: {:.2} iterations per step (max {}), worst residual {:.2e} N; momentum check {:.2e}",
        s.newton_iterations_mean, s.newton_iterations_max, s.newton_worst_residual_n, s.momentum_check_rel
    );
    if let Some(w) = &s.wheel {
        let re = w.effective_rolling_radius_m.map(|r| format!("{r:.5} m")).unwrap_or_else(|| "none (locked)".into());
        outln!(
            "wheel ({} spin), second half: Ω {:.4} rad/s, slip {:.5}, effective rolling radius {re} (model {:.5} m), mean Fx {:.2} N, drive torque {:.2} N·m, friction power {:.3} W",
            w.spin, w.mean_speed_rad_per_s, w.mean_slip_ratio, w.model_rolling_radius_m, w.mean_fx_n, w.mean_drive_torque_nm, w.mean_friction_power_w
        );
    }
    if let Some(h) = s.hub.as_ref().filter(|h| h.kind == "quarter_car") {
        outln!(
            "quarter car: sprung-mass acceleration RMS {:.4} m/s² (ISO 2631-1 Wk {:.4} m/s²{ride_note}), hub travel {:.2} … {:.2} mm, suspension force {:.1} N mean, mean Fz / static load {:.4}",
            h.sprung_acc_rms_m_per_s2,
            h.sprung_acc_rms_wk_m_per_s2,
            1e3 * h.hub_y_m.min,
            1e3 * h.hub_y_m.max,
            h.suspension_force_n.mean,
            h.mean_fz_over_static
        );
    }
    if let Some(v) = s.critical_speed_kmh {
        outln!("first critical speed {v:.1} km/h");
    }
    outln!("wall time {:.2} s, real-time factor {:.2}", s.wall_time_s, s.real_time_factor);
    outln!("outputs in {}", dir.display());
}
