//! `rolltyre campbell MODEL`: natural frequencies of the rolling tyre against speed.

use super::common::{parse_range, resolve_model, FormulationArg};
use crate::modal_base::Damping;
use crate::output::plot::{xy_plot, Series};
use crate::output::{write_csv, CsvTable};
use crate::rotation::{campbell, CampbellDiagram, DerivativeMethod, RotatingModel};
use crate::Error;
use clap::Args;
use plotters::style::RGBColor;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct CampbellArgs {
    /// Built-in model (ring-analytic, ring-fe, ring-fe-foundation, torus-coarse), a .toml model file, or a
    /// saved .npz modal base.
    pub model: String,
    /// Forward speeds, km/h, as START:STOP:COUNT (or one value). Ω = −v / r.
    #[arg(long, default_value = "0:200:21", value_name = "START:STOP:COUNT")]
    pub speed_kmh: String,
    /// Eulerian derivative: inertial (default; see the README) or the paper's Ĵ + ∂/∂θ.
    #[arg(long, value_enum, default_value_t = FormulationArg::Inertial)]
    pub formulation: FormulationArg,
    /// Override the model's damping: none, modal:ZETA or rayleigh:ALPHA_PER_S[,BETA_S].
    #[arg(long)]
    pub damping: Option<String>,
    /// Leave out the centrifugal prestress (hoop tension and its geometric stiffness; on by
    /// default for the built-in FE rings).
    #[arg(long)]
    pub no_prestress: bool,
    /// CSV output (one row per eigenvalue and speed).
    #[arg(short = 'o', long, default_value = "campbell.csv")]
    pub output: PathBuf,
    /// Plot (.png or .svg); "none" to skip.
    #[arg(long, default_value = "campbell.png")]
    pub plot: String,
    /// Upper frequency of the plot, Hz.
    #[arg(long, default_value_t = 600.0)]
    pub max_freq_hz: f64,
    /// Also print the diagram as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: CampbellArgs) -> Result<(), Error> {
    let speeds = parse_range("--speed-kmh", &a.speed_kmh)?;
    if speeds.iter().any(|v| *v < 0.0) {
        return Err(Error::Usage(format!("--speed-kmh '{}': speeds must be ≥ 0 (forward travel)", a.speed_kmh)));
    }
    if !(a.max_freq_hz.is_finite() && a.max_freq_hz > 0.0) {
        return Err(Error::Usage(format!("--max-freq-hz {}: must be a finite number > 0", a.max_freq_hz)));
    }
    let plot = super::common::plot_arg(&a.plot)?;
    super::common::check_outputs(&[Some(a.output.as_path()), plot.as_deref()].into_iter().flatten().collect::<Vec<_>>())?;
    let damping = a.damping.as_deref().map(Damping::parse_cli).transpose().map_err(Error::Usage)?;
    let base = resolve_model(&a.model)?;
    let damping = damping.unwrap_or_else(|| base.damping.clone());
    let model = RotatingModel::new(&base, a.formulation.into(), &damping, DerivativeMethod::Auto)?.with_prestress(!a.no_prestress);
    super::common::check_grid("--speed-kmh speeds × eigenvalues", speeds.len(), 2 * base.n_modes())?;
    let spins: Vec<f64> = speeds.iter().map(|&v| crate::units::kmh_to_m_per_s(v) / model.rolling_radius_m).collect();
    if let Some(w) = base.spin_mismatch(&spins) {
        eprintln!("rolltyre: warning: {w}");
    }
    let diagram = campbell(&base, &model, &speeds)?;
    write_csv(&a.output, &table(&diagram))?;
    if let Some(p) = &plot {
        draw(&diagram, p, a.max_freq_hz)?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&diagram).unwrap());
    } else {
        summary(&diagram, &speeds, a.max_freq_hz);
        outln!("wrote {}", a.output.display());
        if let Some(p) = &plot {
            outln!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn table(d: &CampbellDiagram) -> CsvTable {
    let mut t = CsvTable::new(&[
        "speed_kmh",
        "spin_rad_per_s",
        "frequency_hz",
        "decay_rate_per_s",
        "damping_ratio",
        "n",
        "type",
        "direction",
        "dominant_mode",
    ]);
    for p in &d.points {
        t.push(vec![
            format!("{}", p.speed_kmh),
            format!("{:.9e}", p.spin_rad_per_s),
            format!("{:.9e}", p.frequency_hz),
            format!("{:.6e}", p.decay_rate_per_s),
            format!("{:.6e}", p.damping_ratio),
            p.n.to_string(),
            p.mode_type.as_str().into(),
            p.direction.as_str().into(),
            p.dominant_mode.to_string(),
        ]);
    }
    t
}

/// Group points into branches: (n, type, direction, rank among equals at that speed).
fn branches(d: &CampbellDiagram) -> BTreeMap<(usize, &'static str, &'static str, usize), Vec<(f64, f64)>> {
    let mut out: BTreeMap<_, Vec<(f64, f64)>> = BTreeMap::new();
    let mut rank: BTreeMap<(u64, usize, &'static str, &'static str), usize> = BTreeMap::new();
    for p in &d.points {
        let key = (p.speed_kmh.to_bits(), p.n, p.mode_type.as_str(), p.direction.as_str());
        let r = rank.entry(key).or_insert(0);
        out.entry((p.n, p.mode_type.as_str(), p.direction.as_str(), *r)).or_default().push((p.speed_kmh, p.frequency_hz));
        *r += 1;
    }
    out
}

fn draw(d: &CampbellDiagram, path: &std::path::Path, fmax: f64) -> Result<(), Error> {
    let colour = |dir: &str| match dir {
        "forward" => RGBColor(200, 30, 30),
        "backward" => RGBColor(30, 70, 200),
        _ => RGBColor(90, 90, 90),
    };
    let mut series = Vec::new();
    let mut notes = Vec::new();
    let mut labelled = std::collections::BTreeSet::new();
    for ((n, _ty, dir, _r), pts) in branches(d) {
        let pts: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.1 <= fmax).collect();
        if pts.is_empty() {
            continue;
        }
        let label = if labelled.insert(dir) {
            match dir {
                "forward" => "forward (with rotation)".to_string(),
                "backward" => "backward (against rotation)".to_string(),
                _ => "standing".to_string(),
            }
        } else {
            String::new()
        };
        if pts.len() > 1 && dir != "standing" {
            series.push(Series { label: String::new(), color: colour(dir), points: pts.clone(), line: true });
            let last = pts[pts.len() - 1];
            notes.push((last.0, last.1, format!("{n}{}", if dir == "forward" { "f" } else { "b" })));
        }
        series.push(Series { label, color: colour(dir), points: pts, line: false });
    }
    let vmax = d.points.iter().map(|p| p.speed_kmh).fold(0.0, f64::max).max(1e-9);
    let title = format!("Campbell diagram: {} ({} formulation)", d.model, d.formulation);
    xy_plot(path, &title, "speed (km/h)", "natural frequency (Hz)", (0.0, vmax * 1.06), (0.0, fmax), &series, &notes)?;
    Ok(())
}

fn summary(d: &CampbellDiagram, speeds: &[f64], fmax: f64) {
    outln!("Campbell diagram of {} ({} formulation), {} speeds", d.model, d.formulation, speeds.len());
    let top = speeds.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    outln!("at {top} km/h, branches below {fmax} Hz:");
    outln!("{:>10} {:>4} {:>11} {:>9} {:>9}", "freq_hz", "n", "type", "direction", "zeta");
    for p in d.points.iter().filter(|p| p.speed_kmh == top && p.frequency_hz <= fmax) {
        outln!(
            "{:>10.3} {:>4} {:>11} {:>9} {:>9.4}",
            p.frequency_hz,
            p.n,
            p.mode_type.as_str(),
            p.direction.as_str(),
            p.damping_ratio
        );
    }
    let unstable: Vec<_> = d.points.iter().filter(|p| p.decay_rate_per_s < -1e-6 * p.frequency_hz.max(1.0)).collect();
    if let Some(p) = unstable.first() {
        outln!(
            "warning: {} eigenvalues with negative damping (growing); first at {} km/h, n = {}, {} ({})",
            unstable.len(),
            p.speed_kmh,
            p.n,
            p.mode_type.as_str(),
            if p.mode_type == crate::modal_base::ModeType::Rigid { "a rigid mode of a free tyre" } else { "check the critical speed" }
        );
    }
}
