//! `rolltyre frf MODEL`: receptance H(ω, Ω) of the rolling tyre (paper Eq. 27, Figs. 5–6).

use super::common::{parse_range, FormulationArg};
use crate::frequency::{contact_node, probe_rows, Direction, DirectReceptance, Method, Poles, Probe};
use crate::modal_base::ModalBase;
use crate::output::frequency_plots;
use crate::output::{write_csv, CsvTable};

use crate::units::hz_to_rad_per_s;
use crate::Error;
use clap::Args;
use faer::{c64, Mat};
use std::path::PathBuf;

/// `--method` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Complex LU solve of Z(ω) per frequency (slow, the oracle).
    Direct,
    /// Pole–residue sum from one eigen-decomposition of the state matrix (fast; default).
    Modal,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Direct => Method::Direct,
            MethodArg::Modal => Method::Modal,
        }
    }
}

/// Model, speed and damping options shared by `frf`, `dispersion` and `green`.
#[derive(Debug, Args)]
pub struct SpeedArgs {
    /// Built-in model (ring-analytic, ring-fe, ring-fe-foundation, torus-coarse), a .toml model file, or a
    /// saved .npz modal base.
    pub model: String,
    /// Forward speed, km/h (≥ 0). Ω = −v / r.
    #[arg(long, default_value_t = 0.0)]
    pub speed_kmh: f64,
    /// Signed spin Ω about +z, rad/s, instead of --speed-kmh (forward travel is Ω < 0).
    #[arg(long, conflicts_with = "speed_kmh", allow_negative_numbers = true)]
    pub spin_rad_per_s: Option<f64>,
    /// Eulerian derivative: inertial (default, DESIGN.md §4) or the paper's Ĵ + ∂/∂θ.
    #[arg(long, value_enum, default_value_t = FormulationArg::Inertial)]
    pub formulation: FormulationArg,
    /// Override the model's damping: none, modal:ZETA or rayleigh:ALPHA_PER_S[,BETA_S].
    #[arg(long)]
    pub damping: Option<String>,
}

/// A loaded model at one speed.
pub(super) type Setup = crate::api::RollingSetup;

impl SpeedArgs {
    pub(super) fn setup(&self) -> Result<Setup, Error> {
        crate::api::rolling_setup(&self.model, self.speed_kmh, self.spin_rad_per_s, self.formulation.into(), self.damping.as_deref())
    }
}

#[derive(Debug, Args)]
pub struct FrfArgs {
    #[command(flatten)]
    pub speed: SpeedArgs,
    /// Excitation NODE:DIR (DIR: radial, tangential, lateral, x, y, z); default: the contact
    /// node, radial.
    #[arg(long, value_name = "NODE:DIR")]
    pub excite: Option<String>,
    /// Responses: `all` (every node of the first circumferential line, in the excitation's
    /// direction) or a comma-separated list NODE:DIR,NODE:DIR,…
    #[arg(long, default_value = "all")]
    pub respond: String,
    /// Frequencies, Hz, START:STOP:COUNT.
    #[arg(long, default_value = "0:1000:1001", value_name = "START:STOP:COUNT")]
    pub freq_hz: String,
    /// Instead of a sweep: receptance against circumferential position at these frequencies
    /// (Hz, comma-separated), every node of the first line (paper Figs. 5–6).
    #[arg(long, value_name = "F1,F2,…")]
    pub at_freq_hz: Option<String>,
    /// How H is computed.
    #[arg(long, value_enum, default_value_t = MethodArg::Modal)]
    pub method: MethodArg,
    /// CSV output.
    #[arg(short = 'o', long, default_value = "frf.csv")]
    pub output: PathBuf,
    /// Plot (.png or .svg); "none" to skip.
    #[arg(long, default_value = "none")]
    pub plot: String,
}

/// Parse NODE:DIR.
pub(super) fn parse_probe(base: &ModalBase, flag: &str, s: &str) -> Result<(Probe, Direction), Error> {
    crate::frequency::parse_probe_spec(base, flag, s).map_err(Error::Usage)
}

/// Parse a comma-separated list of positive frequencies.
fn parse_list(flag: &str, s: &str) -> Result<Vec<f64>, Error> {
    s.split(',')
        .map(|t| {
            let v: f64 = t.trim().parse().map_err(|_| Error::Usage(format!("{flag} '{s}': '{t}' is not a number")))?;
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(Error::Usage(format!("{flag} '{s}': frequencies must be finite and ≥ 0")))
            }
        })
        .collect()
}

fn sweep(s: &Setup, method: Method, resp: &[Probe], exc: &Probe, w: &[f64]) -> Result<Vec<Mat<c64>>, Error> {
    let phi_r = probe_rows(&s.base, resp);
    let phi_c = probe_rows(&s.base, std::slice::from_ref(exc));
    Ok(match method {
        Method::Direct => DirectReceptance::new(&s.model, s.omega, phi_r.as_ref(), phi_c.as_ref()).sweep(w)?,
        Method::Modal => Poles::new(&s.model, s.omega)?.project(phi_r.as_ref(), phi_c.as_ref()).sweep(w),
    })
}

pub fn run(a: FrfArgs) -> Result<(), Error> {
    let freqs = match &a.at_freq_hz {
        Some(s) => parse_list("--at-freq-hz", s)?,
        None => parse_range("--freq-hz", &a.freq_hz)?,
    };
    if freqs.iter().any(|f| *f < 0.0) {
        return Err(Error::Usage(format!("--freq-hz '{}': frequencies must be ≥ 0", a.freq_hz)));
    }
    let plot = super::common::plot_arg(&a.plot)?;
    super::common::check_outputs(&[Some(a.output.as_path()), plot.as_deref()].into_iter().flatten().collect::<Vec<_>>())?;
    let s = a.speed.setup()?;
    let contact = contact_node(&s.base);
    let (exc, dir) = match &a.excite {
        Some(e) => parse_probe(&s.base, "--excite", e)?,
        None => (
            Probe::along(&s.base, contact, Direction::Radial).map_err(|e| Error::Usage(format!("default excitation: {e}")))?,
            Direction::Radial,
        ),
    };
    let all = a.respond.trim() == "all" || a.at_freq_hz.is_some();
    let resp: Vec<(Probe, Direction)> = if all {
        Probe::around_first_line(&s.base, dir).map_err(Error::Usage)?
    } else {
        a.respond.split(',').map(|t| parse_probe(&s.base, "--respond", t.trim())).collect::<Result<_, _>>()?
    };
    super::common::check_grid("frequencies × responses", freqs.len(), resp.len())?;
    let probes: Vec<Probe> = resp.iter().map(|r| r.0.clone()).collect();
    let w: Vec<f64> = freqs.iter().map(|&f| hz_to_rad_per_s(f)).collect();
    let h = sweep(&s, a.method.into(), &probes, &exc, &w)?;
    let title = format!(
        "{}: {} km/h (Ω = {:.2} rad/s), force {}:{}",
        s.base.name, fmt_speed(s.speed_kmh), s.omega, exc.node, dir.as_str()
    );
    if a.at_freq_hz.is_some() {
        let mut t = CsvTable::new(&[
            "frequency_hz",
            "node",
            "angle_from_contact_deg",
            "side",
            "level_db_re_1m_per_n",
            "re_m_per_n",
            "im_m_per_n",
        ]);
        let mut curves = Vec::new();
        for (fi, &f) in freqs.iter().enumerate() {
            let mut pts = Vec::new();
            for (ri, (p, _)) in resp.iter().enumerate() {
                let z = h[fi][(ri, 0)];
                let ang = crate::frequency::probe::angle_from_contact_deg(&s.base, p.node, exc.node, s.omega);
                let lvl = crate::units::amplitude_db(z.norm(), 1e-300);
                let side = if ang.abs() < 1e-9 || (ang.abs() - 180.0).abs() < 1e-9 {
                    "contact_or_antipode"
                } else if ang > 0.0 {
                    "downstream"
                } else {
                    "upstream"
                };
                t.push(vec![
                    format!("{f}"),
                    p.node.to_string(),
                    format!("{ang:.6}"),
                    side.into(),
                    format!("{lvl:.6}"),
                    format!("{:.9e}", z.re),
                    format!("{:.9e}", z.im),
                ]);
                pts.push((ang, lvl));
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            curves.push((format!("{f} Hz"), pts));
        }
        write_csv(&a.output, &t)?;
        if let Some(p) = &plot {
            frequency_plots::receptance_vs_angle(p, &title, &curves)?;
        }
        outln!("receptance vs position of {} at {} km/h (Ω = {:.4} rad/s), force at node {} {}", s.base.name, fmt_speed(s.speed_kmh), s.omega, exc.node, dir.as_str());
        outln!("{:>10} {:>18} {:>18}", "freq_hz", "mean_dB_upstream", "mean_dB_downstream");
        for (f, (_, pts)) in freqs.iter().zip(&curves) {
            let mean = |sgn: f64| {
                let v: Vec<f64> = pts.iter().filter(|p| p.0 * sgn > 1e-9 && p.0.abs() < 180.0 - 1e-9).map(|p| p.1).collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            };
            outln!("{f:>10} {:>18.3} {:>18.3}", mean(-1.0), mean(1.0));
        }
    } else {
        let mut t = CsvTable::new(&["frequency_hz", "node", "dir", "re_m_per_n", "im_m_per_n", "mag_m_per_n", "phase_deg"]);
        for (fi, &f) in freqs.iter().enumerate() {
            for (ri, (p, d)) in resp.iter().enumerate() {
                let z = h[fi][(ri, 0)];
                t.push(vec![
                    format!("{f}"),
                    p.node.to_string(),
                    d.as_str().into(),
                    format!("{:.9e}", z.re),
                    format!("{:.9e}", z.im),
                    format!("{:.9e}", z.norm()),
                    format!("{:.6}", z.arg().to_degrees()),
                ]);
            }
        }
        write_csv(&a.output, &t)?;
        if let Some(p) = &plot {
            // The driving point and up to 5 more responses, spread over the list.
            let nr = resp.len();
            let mut pick: Vec<usize> = resp.iter().position(|r| r.0.node == exc.node).into_iter().collect();
            let step = (nr / 5).max(1);
            for i in (0..nr).step_by(step) {
                if pick.len() < 6 && !pick.contains(&i) {
                    pick.push(i);
                }
            }
            let curves: Vec<(String, Vec<(f64, f64)>)> = pick
                .iter()
                .map(|&ri| {
                    let (pr, d) = &resp[ri];
                    let pts = freqs.iter().enumerate().map(|(fi, &f)| (f, crate::units::amplitude_db(h[fi][(ri, 0)].norm(), 1e-300))).collect();
                    (format!("node {} {}", pr.node, d.as_str()), pts)
                })
                .collect();
            frequency_plots::frf_levels(p, &title, &curves)?;
        }
        outln!(
            "receptance of {} at {} km/h (Ω = {:.4} rad/s): {} responses × {} frequencies, force at node {} {}",
            s.base.name,
            fmt_speed(s.speed_kmh),
            s.omega,
            resp.len(),
            freqs.len(),
            exc.node,
            dir.as_str()
        );
    }
    outln!("wrote {}", a.output.display());
    if let Some(p) = &plot {
        outln!("wrote {}", p.display());
    }
    Ok(())
}

pub(super) fn fmt_speed(v: f64) -> String {
    format!("{:.2}", v)
}
