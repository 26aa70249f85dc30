//! The hub wrench of a rolling run: CSV, summary, plots.

use super::nvh_plots::{psd_plot, third_octave_plot};
use super::plot::{xy_plot, Series};
use super::spectrum::{default_segment_len, order_spectrum, third_octave_levels, welch_psd, BandLevel, Psd};
use super::OutputError;
use crate::contact::result::RunResult;
use crate::contact::simulate::HubRecord;
use plotters::style::RGBColor;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Header of `hub.csv`.
pub const HUB_CSV_HEADER: &str = "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm,contact_force_n,contact_length_m,points_in_contact,newton_iterations,fz_momentum_n";

/// Columns `hub.csv` gains when the hub moves (`[hub]` prescribed or quarter car): the rim's
/// displacement and velocity (e1: x forward, y up, from the static state), the sprung mass's
/// displacement and acceleration, and the suspension force (static preload included).
pub const HUB_MOTION_HEADER: &str = "hub_x_m,hub_y_m,hub_vx_m_per_s,hub_vy_m_per_s,sprung_y_m,sprung_acc_m_per_s2,suspension_force_n";

/// Columns `hub.csv` gains with friction or a free wheel: the spin Ω (rad/s, about +z of e1,
/// forward rolling < 0), the rim's angle, the slip ratio κ = −Ω r / v − 1, the drive torque
/// (N·m, > 0 drives; 0 for a prescribed spin) and the road's moment on the tyre about the
/// axle (ISO 8855 y), N·m.
pub const WHEEL_HEADER: &str = "wheel_speed_rad_per_s,wheel_angle_rad,slip_ratio,drive_torque_nm,contact_moment_nm";

/// Write the hub wrench CSV atomically (ISO 8855 axes, force of the tyre on the hub).
pub fn write_hub_csv(path: &Path, records: &[HubRecord]) -> Result<(), OutputError> {
    let moving = records.iter().any(|r| r.hub.is_some());
    let wheel = records.iter().any(|r| r.wheel.is_some());
    crate::files::atomic::atomic_write_with(path, |w| {
        write!(w, "{HUB_CSV_HEADER}")?;
        if wheel {
            write!(w, ",{WHEEL_HEADER}")?;
        }
        if moving {
            write!(w, ",{HUB_MOTION_HEADER}")?;
        }
        writeln!(w)?;
        for r in records {
            write!(
                w,
                "{:.9},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.6e},{},{},{:.9e}",
                r.t_s,
                r.wrench[0],
                r.wrench[1],
                r.wrench[2],
                r.wrench[3],
                r.wrench[4],
                r.wrench[5],
                r.contact_force_n,
                r.contact_length_m,
                r.points_in_contact,
                r.newton_iterations,
                r.fz_momentum_n
            )?;
            if wheel {
                for v in r.wheel.unwrap_or_default().fields() {
                    write!(w, ",{v:.9e}")?;
                }
            }
            if moving {
                let h = r.hub.unwrap_or_default();
                writeln!(
                    w,
                    ",{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
                    h.x_m, h.y_m, h.vx_m_per_s, h.vy_m_per_s, h.sprung_y_m, h.sprung_acc_m_per_s2, h.suspension_force_n
                )?;
            } else {
                writeln!(w)?;
            }
        }
        Ok(())
    })
    .map_err(OutputError::io(path))
}

/// Mean and RMS (about the mean) of one channel.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub rms_fluctuation: f64,
    pub min: f64,
    pub max: f64,
}

fn stat(x: impl Iterator<Item = f64> + Clone) -> Stat {
    let n = x.clone().count().max(1) as f64;
    let mean = x.clone().sum::<f64>() / n;
    let var = x.clone().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let min = x.clone().fold(f64::INFINITY, f64::min);
    let max = x.fold(f64::NEG_INFINITY, f64::max);
    Stat { mean, rms_fluctuation: var.sqrt(), min, max }
}

/// The summary's statement of what the rolling-resistance coefficient is.
pub const ROLLING_RESISTANCE_ORIGIN: &str = "viscous damping only (material damping on the body-frame rate): it grows with speed, unlike a real tyre's 0.008-0.012";

/// The same with friction: the sliding tread adds its loss.
pub const ROLLING_RESISTANCE_ORIGIN_FRICTION: &str = "viscous damping (on the body-frame rate) and the sliding tread (friction); the damping part grows with speed";

/// The run summary (summary.json and the human-readable print).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub tyre: String,
    pub solver: String,
    pub formulation: String,
    pub speed_kmh: f64,
    pub spin_rad_per_s: f64,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    pub steps: usize,
    pub contact_points: usize,
    pub static_load_n: f64,
    pub static_hub_height_m: f64,
    pub static_points_in_contact: usize,
    pub fx_n: Stat,
    pub fy_n: Stat,
    pub fz_n: Stat,
    pub mx_nm: Stat,
    pub my_nm: Stat,
    pub mz_nm: Stat,
    pub peak_contact_force_n: f64,
    pub mean_contact_length_m: f64,
    /// The moment resisting rolling, N·m: −mean(My) for a prescribed spin, the force times the
    /// hub height for a free wheel.
    pub rolling_resistance_moment_nm: f64,
    /// −mean(My) / hub height for a prescribed spin; −mean(Fx) for a free wheel (My = −T), N.
    pub rolling_resistance_force_n: f64,
    /// rolling_resistance_force_n / mean(Fz).
    pub rolling_resistance_coefficient: f64,
    /// What the coefficient is: the model's only loss is viscous (Rayleigh or modal) damping
    /// on the body-frame rate, so it grows with speed (real tyres: about 0.008–0.012, nearly
    /// speed-independent).
    pub rolling_resistance_origin: String,
    /// −mean(Fx), N (0 for frictionless contact on a level road: no tangential force).
    pub mean_minus_fx_n: f64,
    /// Contact direction ("vertical" or "road") and the friction coefficient (0: none).
    pub contact_normal: String,
    pub friction_mu: f64,
    /// Mean total tangential (friction) force on the tyre along the road, N, and the mean
    /// friction dissipation, W.
    pub mean_shear_force_n: f64,
    pub mean_friction_power_w: f64,
    /// The contact step's stability ratios λ_max(k'h₀) (normal penalty, tread; bound 2) and
    /// the penalty's contact resonance, Hz.
    pub contact_stability_rho: f64,
    pub friction_stability_rho: f64,
    pub contact_resonance_hz: f64,
    pub newton_iterations_total: usize,
    pub newton_iterations_mean: f64,
    pub newton_iterations_max: usize,
    pub newton_worst_residual_n: f64,
    /// max |Fz(rim) − Fz(momentum)| / max |Fz(rim)|.
    pub momentum_check_rel: f64,
    pub critical_speed_kmh: Option<f64>,
    pub highest_frequency_hz: f64,
    pub wall_time_s: f64,
    pub real_time_factor: f64,
    pub cut_short_at_s: Option<f64>,
    /// The error that stopped the run early, if one did.
    pub stopped_by: Option<String>,
    pub warnings: Vec<String>,
    /// The hub's motion when it moves (`[hub]` prescribed or quarter car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hub: Option<HubSummary>,
    /// Welch PSD settings and ⅓-octave band levels of Fz and Fx (see [`super::spectrum`]).
    pub spectra: SpectraSummary,
    /// The wheel's rotation and traction, with friction or a free wheel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel: Option<WheelSummary>,
}

/// The wheel's rotation and traction over the run (means over its second half, the steady
/// stretch of a run that starts from the static state).
#[derive(Debug, Clone, Serialize)]
pub struct WheelSummary {
    /// "free" or "prescribed".
    pub spin: String,
    /// Mean spin Ω (about +z of e1, forward < 0), rad/s.
    pub mean_speed_rad_per_s: f64,
    /// Mean slip ratio κ = −Ω r / v − 1 against the model's rolling radius r.
    pub mean_slip_ratio: f64,
    /// Effective rolling radius v / |Ω|, m (the distance the road travels per radian; none for
    /// a locked wheel).
    pub effective_rolling_radius_m: Option<f64>,
    /// The model's rolling radius r (the default prescribed spin is −v/r), m.
    pub model_rolling_radius_m: f64,
    /// Mean longitudinal hub force Fx (ISO 8855), N, and mean drive torque, N·m.
    pub mean_fx_n: f64,
    pub mean_drive_torque_nm: f64,
    /// Mean friction dissipation, W.
    pub mean_friction_power_w: f64,
    /// Steps of the second half (the stretch the means are over).
    pub steady_steps: usize,
}

/// The wheel summary of a run's records, when they carry the wheel (friction or free spin).
pub fn wheel_summary(records: &[HubRecord], free: bool, v: f64, r: f64) -> Option<WheelSummary> {
    if records.iter().all(|x| x.wheel.is_none()) {
        return None;
    }
    let tail = &records[records.len() / 2..];
    let n = tail.len().max(1) as f64;
    let mean = |f: &dyn Fn(&HubRecord) -> f64| tail.iter().map(f).sum::<f64>() / n;
    let w = |x: &HubRecord| x.wheel.unwrap_or_default();
    let omega = mean(&|x| w(x).speed_rad_per_s);
    Some(WheelSummary {
        spin: if free { "free" } else { "prescribed" }.into(),
        mean_speed_rad_per_s: omega,
        mean_slip_ratio: mean(&|x| w(x).slip_ratio),
        effective_rolling_radius_m: (omega != 0.0).then(|| v / omega.abs()),
        model_rolling_radius_m: r,
        mean_fx_n: mean(&|x| x.wrench[0]),
        mean_drive_torque_nm: mean(&|x| w(x).torque_nm),
        mean_friction_power_w: mean(&|x| x.friction_power_w),
        steady_steps: tail.len(),
    })
}

/// The summary of a moving hub.
#[derive(Debug, Clone, Serialize)]
pub struct HubSummary {
    pub kind: String,
    /// Sprung mass (quarter car: load_n / g − unsprung mass), kg; 0 for prescribed motion.
    pub sprung_mass_kg: f64,
    /// The tyre model's own mass (part of the unsprung mass), kg.
    pub tyre_mass_kg: f64,
    /// RMS of the sprung-mass acceleration about its mean, m/s² (ride comfort, unweighted).
    pub sprung_acc_rms_m_per_s2: f64,
    /// The same, frequency-weighted by ISO 2631-1 Wk (vertical, seated), m/s².
    pub sprung_acc_rms_wk_m_per_s2: f64,
    pub hub_y_m: Stat,
    pub hub_x_m: Stat,
    pub suspension_force_n: Stat,
    /// Mean vertical hub force over the static load (1 when the mean load is kept).
    pub mean_fz_over_static: f64,
}

/// The NVH part of the summary.
#[derive(Debug, Clone, Serialize)]
pub struct SpectraSummary {
    /// Welch segment length (samples), its frequency resolution and the number of averages.
    pub psd_segment_len: usize,
    pub psd_resolution_hz: f64,
    pub psd_segments: usize,
    /// ⅓-octave band levels of Fz, dB re 1 N (IEC 61260-1 base-10 bands the PSD resolves).
    pub fz_third_octave_db: Vec<BandLevel>,
    /// The same for Fx.
    pub fx_third_octave_db: Vec<BandLevel>,
}

/// Welch PSD (default segments) of channel `k` of the records.
pub fn channel_psd(records: &[HubRecord], k: usize, fs: f64) -> Option<Psd> {
    let x: Vec<f64> = records.iter().map(|r| r.wrench[k]).collect();
    welch_psd(&x, fs, default_segment_len(x.len()))
}

/// The spectra part of the summary.
pub fn spectra_summary(records: &[HubRecord], fs: f64) -> SpectraSummary {
    let fz = channel_psd(records, 2, fs);
    let fx = channel_psd(records, 0, fs);
    SpectraSummary {
        psd_segment_len: fz.as_ref().map(|p| p.segment_len).unwrap_or(0),
        psd_resolution_hz: fz.as_ref().map(|p| p.resolution_hz).unwrap_or(0.0),
        psd_segments: fz.as_ref().map(|p| p.segments).unwrap_or(0),
        fz_third_octave_db: fz.as_ref().map(third_octave_levels).unwrap_or_default(),
        fx_third_octave_db: fx.as_ref().map(third_octave_levels).unwrap_or_default(),
    }
}

/// Summarise a run.
pub fn summarise(run: &RunResult) -> Summary {
    let out = run.output;
    let r = &out.records;
    let ch = |k: usize| stat(r.iter().map(move |x| x.wrench[k]));
    let fz = ch(2);
    let my = ch(4);
    let fzmax = r.iter().map(|x| x.wrench[2].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mom = r.iter().map(|x| (x.wrench[2] - x.fz_momentum_n).abs()).fold(0.0, f64::max) / fzmax;
    let simulated = r.last().map(|x| x.t_s).unwrap_or(0.0);
    let hub = run.statics.hub_height_m.abs().max(1e-9);
    // A prescribed spin takes the rolling resistance as a moment (the rig's drive torque, −My);
    // a free wheel turns with My = −T, and the resistance is the horizontal force, −Fx.
    let rr_force = if run.free_wheel { -ch(0).mean } else { -my.mean / hub };
    let sc = run.scenario;
    Summary {
        scenario: sc.source.display().to_string(),
        tyre: run.base.name.clone(),
        solver: format!("{:?}", sc.solver).to_lowercase(),
        formulation: sc.formulation.as_str().into(),
        speed_kmh: sc.speed_kmh,
        spin_rad_per_s: run.omega_rad_per_s,
        duration_s: sc.duration_s,
        sample_rate_hz: sc.sample_rate_hz,
        steps: r.len(),
        contact_points: run.points.len(),
        static_load_n: run.statics.total_n,
        static_hub_height_m: run.statics.hub_height_m,
        static_points_in_contact: run.statics.forces_n.iter().filter(|f| **f > 0.0).count(),
        fx_n: ch(0),
        fy_n: ch(1),
        fz_n: fz,
        mx_nm: ch(3),
        my_nm: my,
        mz_nm: ch(5),
        peak_contact_force_n: r.iter().map(|x| x.contact_force_n).fold(0.0, f64::max),
        mean_contact_length_m: r.iter().map(|x| x.contact_length_m).sum::<f64>() / r.len().max(1) as f64,
        rolling_resistance_moment_nm: rr_force * hub,
        rolling_resistance_force_n: rr_force,
        rolling_resistance_coefficient: if fz.mean != 0.0 { rr_force / fz.mean } else { 0.0 },
        rolling_resistance_origin: if sc.contact.friction.mu > 0.0 { ROLLING_RESISTANCE_ORIGIN_FRICTION } else { ROLLING_RESISTANCE_ORIGIN }.into(),
        mean_minus_fx_n: -ch(0).mean,
        contact_normal: format!("{:?}", run.normal_mode).to_lowercase(),
        friction_mu: sc.contact.friction.mu,
        mean_shear_force_n: r.iter().map(|x| x.shear_force_n).sum::<f64>() / r.len().max(1) as f64,
        mean_friction_power_w: r.iter().map(|x| x.friction_power_w).sum::<f64>() / r.len().max(1) as f64,
        contact_stability_rho: run.stability.rho_normal,
        friction_stability_rho: run.stability.rho_tangential,
        contact_resonance_hz: run.stability.contact_resonance_hz,
        newton_iterations_total: out.newton_total,
        newton_iterations_mean: out.newton_total as f64 / r.len().max(1) as f64,
        newton_iterations_max: out.newton_max,
        newton_worst_residual_n: out.newton_worst_residual_n,
        momentum_check_rel: mom,
        critical_speed_kmh: run.critical_speed_kmh,
        highest_frequency_hz: run.highest_frequency_hz,
        wall_time_s: out.wall_s,
        real_time_factor: if out.wall_s > 0.0 { simulated / out.wall_s } else { f64::INFINITY },
        cut_short_at_s: out.cut_short_at_s,
        stopped_by: out.stopped_by.clone(),
        warnings: run.warnings.to_vec(),
        hub: run.moving_hub.map(|h| {
            let hs = |k: fn(&crate::contact::hub::HubSample) -> f64| stat(r.iter().map(move |x| x.hub.as_ref().map(k).unwrap_or(0.0)));
            let acc: Vec<f64> = r.iter().map(|x| x.hub.map(|h| h.sprung_acc_m_per_s2).unwrap_or(0.0)).collect();
            HubSummary {
                kind: sc.hub.kind().into(),
                sprung_mass_kg: h.sprung_mass_kg,
                tyre_mass_kg: h.tyre_mass_kg,
                sprung_acc_rms_m_per_s2: hs(|h| h.sprung_acc_m_per_s2).rms_fluctuation,
                sprung_acc_rms_wk_m_per_s2: crate::output::comfort::wk_weighted_rms(&acc, sc.sample_rate_hz),
                hub_y_m: hs(|h| h.y_m),
                hub_x_m: hs(|h| h.x_m),
                suspension_force_n: hs(|h| h.suspension_force_n),
                mean_fz_over_static: fz.mean / run.statics.total_n,
            }
        }),
        spectra: spectra_summary(r, sc.sample_rate_hz),
        wheel: wheel_summary(r, run.free_wheel, run.speed_m_per_s, run.base.rolling_radius_m),
    }
}

/// Amplitude spectrum (Hann window, single-sided, N) of a uniformly sampled signal's
/// fluctuation about its mean: (frequency Hz, amplitude N).
pub fn amplitude_spectrum(x: &[f64], fs: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 4 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n).map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos()).collect();
    let wsum: f64 = w.iter().sum();
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input: Vec<f64> = x.iter().zip(&w).map(|(v, w)| (v - mean) * w).collect();
    let mut spec = fft.make_output_vec();
    fft.process(&mut input, &mut spec).expect("FFT sizes match");
    spec.iter().enumerate().map(|(k, c)| (k as f64 * fs / n as f64, 2.0 * c.norm() / wsum)).collect()
}

/// The plots [`plot_hub`] writes: hub force against time, its Welch PSD, ⅓-octave band
/// levels, and the order spectrum against wheel rotation (when the run covers a revolution).
pub const PLOT_FILES: [&str; 4] = ["hub_force.png", "hub_spectrum.png", "hub_third_octave.png", "hub_orders.png"];

/// The wheel angle of each record: the nominal `|Ω| t` (a prescribed spin).
pub fn nominal_wheel_angle_rad(records: &[HubRecord], spin_rad_per_s: f64) -> Vec<f64> {
    records.iter().map(|r| spin_rad_per_s.abs() * r.t_s).collect()
}

/// Hub-force plots (see [`PLOT_FILES`]); `wheel_angle_rad` per record for the order plot.
pub fn plot_hub(dir: &Path, records: &[HubRecord], fs: f64, wheel_angle_rad: &[f64], title: &str) -> Result<(), OutputError> {
    if records.len() < 2 {
        return Ok(());
    }
    // Three independent drawings (each a PNG encode): on their own threads when the pool has
    // one free, e.g. the last run of a sweep or a single `simulate`.
    let (time, (spectra, orders)) =
        rayon::join(|| plot_hub_time(dir, records, title), || rayon::join(|| plot_hub_spectra(dir, records, fs, title), || plot_hub_orders(dir, records, fs, wheel_angle_rad, title)));
    time.and(spectra).and(orders)
}

/// Fz, Fx and the total contact force against time.
fn plot_hub_time(dir: &Path, records: &[HubRecord], title: &str) -> Result<(), OutputError> {
    let t1 = records.last().unwrap().t_s;
    let pick = |k: usize| -> Vec<(f64, f64)> { records.iter().map(|r| (r.t_s, r.wrench[k])).collect() };
    let fz = pick(2);
    let fx = pick(0);
    let cf: Vec<(f64, f64)> = records.iter().map(|r| (r.t_s, r.contact_force_n)).collect();
    let all: Vec<f64> = fz.iter().chain(&fx).chain(&cf).map(|p| p.1).collect();
    let (lo, hi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let pad = 0.05 * (hi - lo).max(1.0);
    xy_plot(
        &dir.join(PLOT_FILES[0]),
        &format!("Hub force (tyre on hub, ISO 8855): {title}"),
        "time (s)",
        "force (N)",
        (0.0, t1),
        (lo - pad, hi + pad),
        &[
            Series { label: "Fz".into(), color: RGBColor(200, 30, 30), points: fz, line: true },
            Series { label: "Fx".into(), color: RGBColor(30, 70, 200), points: fx, line: true },
            Series { label: "total contact force".into(), color: RGBColor(60, 160, 60), points: cf, line: true },
        ],
        &[],
    )
}

/// The PSD of Fz and Fx and their ⅓-octave bands.
fn plot_hub_spectra(dir: &Path, records: &[HubRecord], fs: f64, title: &str) -> Result<(), OutputError> {
    let red = RGBColor(200, 30, 30);
    let blue = RGBColor(30, 70, 200);
    let (Some(pz), Some(px)) = (channel_psd(records, 2, fs), channel_psd(records, 0, fs)) else {
        return Ok(());
    };
    let fmax = 5000.0f64.min(fs / 2.0);
    let db = |p: &Psd| -> Vec<(f64, f64)> {
        p.frequency_hz.iter().zip(&p.density).filter(|(f, _)| **f > 0.0 && **f <= fmax).map(|(f, d)| (*f, crate::units::power_db(*d, 1e-30))).collect()
    };
    let how = format!("Welch, Hann, {} × {} samples, Δf = {:.2} Hz", pz.segments, pz.segment_len, pz.resolution_hz);
    psd_plot(
        &dir.join(PLOT_FILES[1]),
        &format!("Hub force PSD ({how}): {title}"),
        (pz.resolution_hz, fmax),
        &[
            Series { label: "Fz".into(), color: red, points: db(&pz), line: true },
            Series { label: "Fx".into(), color: blue, points: db(&px), line: true },
        ],
    )?;
    third_octave_plot(
        &dir.join(PLOT_FILES[2]),
        &format!("Hub force, 1/3-octave bands (IEC 61260-1): {title}"),
        &[("Fz".into(), red, third_octave_levels(&pz)), ("Fx".into(), blue, third_octave_levels(&px))],
    )
}

/// Fz's orders of wheel rotation, resampled at about the time sampling's density per revolution.
fn plot_hub_orders(dir: &Path, records: &[HubRecord], fs: f64, wheel_angle_rad: &[f64], title: &str) -> Result<(), OutputError> {
    let red = RGBColor(200, 30, 30);
    let t1 = records.last().unwrap().t_s;
    let revs_per_s = wheel_angle_rad.last().map(|a| (a - wheel_angle_rad[0]).abs() / std::f64::consts::TAU / t1.max(1e-12)).unwrap_or(0.0);
    if revs_per_s > 0.0 {
        let per_rev = ((fs / revs_per_s).round() as usize).clamp(64, 1 << 20);
        let z: Vec<f64> = records.iter().map(|r| r.wrench[2]).collect();
        if let Some(o) = order_spectrum(&z, wheel_angle_rad, per_rev) {
            let qmax = (1000.0 / revs_per_s).min(0.5 * per_rev as f64).max(1.0);
            let pts: Vec<(f64, f64)> = o
                .order
                .iter()
                .zip(&o.amplitude)
                .filter(|(q, _)| **q > 0.0 && **q <= qmax)
                .map(|(q, a)| (*q, crate::units::amplitude_db(*a, 1e-9)))
                .collect();
            let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
            if lo.is_finite() {
                xy_plot(
                    &dir.join(PLOT_FILES[3]),
                    &format!("Fz orders of wheel rotation ({} rev, Hann): {title}", o.revolutions),
                    "order (cycles per wheel revolution)",
                    "amplitude (dB re 1 N)",
                    (0.0, qmax),
                    (lo.max(hi - 100.0) - 3.0, hi + 3.0),
                    &[Series { label: "Fz".into(), color: red, points: pts, line: true }],
                    &[],
                )?;
            }
        }
    }
    Ok(())
}
