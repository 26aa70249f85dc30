//! One-call entry points for programs that embed the simulator (the Python package in
//! `python/`, notebooks, cluster workers), beside the CLI over the whole pipeline: a scenario
//! in, the run's output and summary out.
//!
//! This is deliberately a small surface over the stages: a scenario is parsed exactly as the
//! CLI parses it (a file or the embedded default, with `--set`-style overrides), so new
//! scenario keys reach every caller without edits here; [`run_scenario`] prepares and steps
//! the run and summarises it as `summary.json` does. Errors are the crate's [`Error`], with the
//! CLI's one-line messages and exit-code classes ([`Error::exit_code`]).

use crate::scenario::params::{Scenario, DEFAULT_SCENARIO};
use crate::contact::simulate::{RunOutput, Simulation};
use crate::frequency::{contact_node, parse_probe_spec, probe_rows, Direction, DirectReceptance, Poles, Probe};
use crate::modal_base::{load_model, Damping, ModalBase};
use crate::output::hub::{summarise, Summary};
use crate::rotation::{campbell, CampbellDiagram, DerivativeMethod, Formulation, RotatingModel};
use crate::units::{hz_to_rad_per_s, kmh_to_m_per_s, spin_rad_per_s};
use crate::Error;
use faer::{c64, Mat};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The embedded default scenario (`rolltyre scenario --print-default`).
pub fn default_scenario_text() -> &'static str {
    DEFAULT_SCENARIO
}

/// The dotted names of the tables the default scenario declares with a `[header]`
/// (`contact`, `output`, and whatever sections later stages add): the places where a nested
/// mapping sets fields one by one, rather than being one inline-table value such as `road`.
pub fn scenario_sections() -> Vec<String> {
    DEFAULT_SCENARIO
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            let inner = l.strip_prefix('[')?.strip_suffix(']')?;
            (!inner.starts_with('[') && !inner.is_empty()).then(|| inner.trim().to_string())
        })
        .collect()
}

/// Parse a scenario as `rolltyre simulate [PATH] --set …` does. `remove` drops dotted keys
/// from the file (or the default) before the overrides, so that a caller can swap
/// `load_n` for `hub_height_m`; with `remove` empty this is exactly the CLI's parse.
pub fn load_scenario(path: Option<&Path>, remove: &[String], sets: &[String]) -> Result<Scenario, Error> {
    if remove.is_empty() {
        return Ok(match path {
            Some(p) => Scenario::load(p, sets)?,
            None => Scenario::default_with(sets)?,
        });
    }
    let (text, source, dir) = match path {
        Some(p) => {
            let text = crate::files::limits::read_text(p, crate::files::limits::MAX_TOML_BYTES)
                .map_err(|e| crate::scenario::params::ScenarioError::File { path: p.to_path_buf(), message: e.to_string() })?;
            (text, p.to_path_buf(), p.parent().map(Path::to_path_buf).unwrap_or_default())
        }
        None => (DEFAULT_SCENARIO.to_string(), "<default scenario>".into(), ".".into()),
    };
    let bad = |message: String| Error::from(crate::scenario::params::ScenarioError::File { path: source.clone(), message });
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.message().trim().to_string()))?;
    fn remove_key(t: &mut toml::Table, parts: &[&str]) {
        match parts {
            [] => {}
            [last] => {
                t.remove(*last);
            }
            [first, rest @ ..] => {
                if let Some(sub) = t.get_mut(*first).and_then(toml::Value::as_table_mut) {
                    remove_key(sub, rest);
                }
            }
        }
    }
    for key in remove {
        remove_key(&mut table, &key.split('.').collect::<Vec<_>>());
    }
    let text = toml::to_string(&table).map_err(|e| bad(e.to_string()))?;
    Ok(Scenario::from_toml(&text, &source, &dir, sets)?)
}

/// A finished (or cut short) run.
pub struct Completed {
    pub output: RunOutput,
    /// As `summary.json`.
    pub summary: Summary,
    /// The numerical failure that stopped the run early, if one did (`output` holds the steps
    /// before it, as the CLI's files do).
    pub failure: Option<Error>,
    /// Labels of the probes' columns (`NODE:DIR`).
    pub probe_labels: Vec<String>,
    /// The scenario as run (the CLI's `scenario.toml`).
    pub scenario_toml: String,
    /// The preparation's warnings (the CLI prints them as `rolltyre: warning: …`).
    pub warnings: Vec<String>,
}

/// Prepare and step one scenario, with no files written. `interrupt` is polled during the
/// run (every 256 steps) and `progress(t)` is called about a hundred times, as in
/// [`Simulation::run_partial`]. An error in the preparation is `Err`; a numerical failure
/// during the run is `Ok` with [`Completed::failure`] set.
pub fn run_scenario(scenario: Scenario, interrupt: Option<&AtomicBool>, progress: impl FnMut(f64)) -> Result<Completed, Error> {
    let mut scenario = scenario;
    // As in `rolltyre simulate`: a scenario that asks for an MCAP log records surface frames
    // (at the log's default rate when it names none), so the frames are those the CLI logs.
    if scenario.output.mcap.path_in(Path::new(".")).is_some() && scenario.output.frame_rate_hz <= 0.0 {
        scenario.output.frame_rate_hz = crate::output::mcap::DEFAULT_FRAME_RATE_HZ.min(scenario.sample_rate_hz);
    }
    let sim = Simulation::prepare(scenario)?;
    let (output, failure) = sim.run_partial(interrupt, progress);
    let summary = summarise(&sim.result(&output));
    Ok(Completed {
        summary,
        failure,
        probe_labels: sim.probe_labels.clone(),
        scenario_toml: sim.scenario.text.clone(),
        warnings: sim.warnings.clone(),
        output,
    })
}

/// Parse a formulation name (`inertial` or `paper`).
pub fn parse_formulation(s: &str) -> Result<Formulation, Error> {
    match s {
        "inertial" => Ok(Formulation::Inertial),
        "paper" => Ok(Formulation::Paper),
        _ => Err(Error::Usage(format!("--formulation '{s}': expected inertial or paper"))),
    }
}

/// A model loaded and set up at one speed (`frf`, `dispersion`, `green`).
pub struct RollingSetup {
    pub base: ModalBase,
    pub model: RotatingModel,
    /// Ω, rad/s.
    pub omega: f64,
    pub speed_kmh: f64,
}

/// Load `model` and build its rotating model at `speed_kmh` (≥ 0) or the signed spin
/// `spin_rad_per_s`, with the model's damping unless `damping` (`none`, `modal:ZETA`,
/// `rayleigh:ALPHA[,BETA]`) overrides it. Messages name the CLI's flags.
pub fn rolling_setup(model: &str, speed_kmh: f64, spin: Option<f64>, formulation: Formulation, damping: Option<&str>) -> Result<RollingSetup, Error> {
    if !(speed_kmh.is_finite() && speed_kmh >= 0.0) {
        return Err(Error::Usage(format!("--speed-kmh {speed_kmh}: must be a finite number ≥ 0 (forward travel)")));
    }
    if let Some(s) = spin {
        if !s.is_finite() {
            return Err(Error::Usage(format!("--spin-rad-per-s {s}: must be finite")));
        }
    }
    let damping = damping.map(Damping::parse_cli).transpose().map_err(Error::Usage)?;
    let base = load_model(model)?;
    let damping = damping.unwrap_or_else(|| base.damping.clone());
    let rotating = RotatingModel::new(&base, formulation, &damping, DerivativeMethod::Auto)?;
    let omega = match spin {
        Some(s) => s,
        None => spin_rad_per_s(kmh_to_m_per_s(speed_kmh), base.rolling_radius_m),
    };
    let speed_kmh = -omega * base.rolling_radius_m * 3.6;
    Ok(RollingSetup { base, model: rotating, omega, speed_kmh })
}

/// The Campbell diagram of `model` at `speeds_kmh` (each ≥ 0), as `rolltyre campbell`.
pub fn campbell_rows(model: &str, speeds_kmh: &[f64], formulation: &str, damping: Option<&str>) -> Result<CampbellDiagram, Error> {
    if speeds_kmh.is_empty() {
        return Err(Error::Usage("--speed-kmh: no speeds given".into()));
    }
    if let Some(v) = speeds_kmh.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(Error::Usage(format!("--speed-kmh {v}: speeds must be finite and ≥ 0 (forward travel)")));
    }
    let formulation = parse_formulation(formulation)?;
    let damping = damping.map(Damping::parse_cli).transpose().map_err(Error::Usage)?;
    let base = load_model(model)?;
    let damping = damping.unwrap_or_else(|| base.damping.clone());
    let rotating = RotatingModel::new(&base, formulation, &damping, DerivativeMethod::Auto)?;
    Ok(campbell(&base, &rotating, speeds_kmh)?)
}

/// A receptance sweep, as `rolltyre frf MODEL …` without `--at-freq-hz`.
pub struct FrfRequest {
    pub model: String,
    pub speed_kmh: f64,
    pub spin_rad_per_s: Option<f64>,
    /// `NODE:DIR`; default the contact node, radial.
    pub excite: Option<String>,
    /// `all` (every node of the first circumferential line, in the excitation's direction) or
    /// `NODE:DIR,NODE:DIR,…`.
    pub respond: String,
    pub freq_hz: Vec<f64>,
    /// `modal` (pole–residue) or `direct` (a complex solve per frequency).
    pub method: String,
    pub formulation: String,
    pub damping: Option<String>,
}

/// The receptances of an [`FrfRequest`].
pub struct FrfResult {
    pub frequency_hz: Vec<f64>,
    /// Response nodes and direction names, one per column of `h`.
    pub nodes: Vec<usize>,
    pub directions: Vec<String>,
    /// One `responses × 1` matrix per frequency, m/N.
    pub h: Vec<Mat<c64>>,
    pub excite_node: usize,
    pub spin_rad_per_s: f64,
}

/// Compute the receptances of `r`.
pub fn frf(r: &FrfRequest) -> Result<FrfResult, Error> {
    if let Some(f) = r.freq_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
        return Err(Error::Usage(format!("--freq-hz {f}: frequencies must be finite and ≥ 0")));
    }
    let direct = match r.method.as_str() {
        "modal" => false,
        "direct" => true,
        m => return Err(Error::Usage(format!("--method '{m}': expected modal or direct"))),
    };
    let s = rolling_setup(&r.model, r.speed_kmh, r.spin_rad_per_s, parse_formulation(&r.formulation)?, r.damping.as_deref())?;
    let contact = contact_node(&s.base);
    let (exc, dir) = match &r.excite {
        Some(e) => parse_probe_spec(&s.base, "--excite", e).map_err(Error::Usage)?,
        None => (
            Probe::along(&s.base, contact, Direction::Radial).map_err(|e| Error::Usage(format!("default excitation: {e}")))?,
            Direction::Radial,
        ),
    };
    let resp: Vec<(Probe, Direction)> = if r.respond.trim() == "all" {
        Probe::around_first_line(&s.base, dir).map_err(Error::Usage)?
    } else {
        r.respond.split(',').map(|t| parse_probe_spec(&s.base, "--respond", t.trim()).map_err(Error::Usage)).collect::<Result<_, _>>()?
    };
    let probes: Vec<Probe> = resp.iter().map(|p| p.0.clone()).collect();
    let w: Vec<f64> = r.freq_hz.iter().map(|&f| hz_to_rad_per_s(f)).collect();
    let phi_r = probe_rows(&s.base, &probes);
    let phi_c = probe_rows(&s.base, std::slice::from_ref(&exc));
    let h = if direct {
        DirectReceptance::new(&s.model, s.omega, phi_r.as_ref(), phi_c.as_ref()).sweep(&w)?
    } else {
        Poles::new(&s.model, s.omega)?.project(phi_r.as_ref(), phi_c.as_ref()).sweep(&w)
    };
    Ok(FrfResult {
        frequency_hz: r.freq_hz.clone(),
        nodes: resp.iter().map(|p| p.0.node).collect(),
        directions: resp.iter().map(|p| p.1.as_str().to_string()).collect(),
        h,
        excite_node: exc.node,
        spin_rad_per_s: s.omega,
    })
}
