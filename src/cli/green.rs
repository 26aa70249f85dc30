//! `rolltyre green MODEL`: discrete first-order-hold Green's functions of the contact patch
//! (DESIGN.md §6), written as NPZ, with a summary.

use super::frf::{fmt_speed, SpeedArgs};
use crate::frequency::{GreenFunctions, IfftOptions, Patch};
use crate::files::npz::{to_npz_bytes, Member, NpyArray};
use crate::Error;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct GreenArgs {
    #[command(flatten)]
    pub speed: SpeedArgs,
    /// Sample rate of the contact loop, Hz (Δt = 1/rate).
    #[arg(long, default_value_t = 20000.0)]
    pub sample_rate_hz: f64,
    /// Total angular width of the patch, degrees, centred on the contact point (θ = −90°).
    #[arg(long, default_value_t = 10.0)]
    pub patch_deg: f64,
    /// Decay tolerance relative to the peak (sets the FFT length and the truncation).
    #[arg(long, default_value_t = 1e-6)]
    pub tol: f64,
    /// Oversampling factor of the inverse FFT (1 = at the loop's own rate).
    #[arg(long, default_value_t = 4)]
    pub oversample: usize,
    /// Do not add the aliased mass-line tail analytically.
    #[arg(long)]
    pub no_alias_correction: bool,
    /// NPZ output: h (L × Nc × Nc, m/N), dt_s, patch_nodes, patch_normals, h_exact_error.
    #[arg(short = 'o', long, default_value = "green.npz")]
    pub output: PathBuf,
}

pub fn run(a: GreenArgs) -> Result<(), Error> {
    if !(a.sample_rate_hz.is_finite() && a.sample_rate_hz > 0.0) {
        return Err(Error::Usage(format!("--sample-rate-hz {}: must be a finite number > 0", a.sample_rate_hz)));
    }
    if !(a.patch_deg.is_finite() && a.patch_deg >= 0.0 && a.patch_deg < 360.0) {
        return Err(Error::Usage(format!("--patch-deg {}: must lie in [0, 360)", a.patch_deg)));
    }
    if !(a.tol.is_finite() && a.tol > 0.0 && a.tol < 1.0) {
        return Err(Error::Usage(format!("--tol {}: must lie in (0, 1)", a.tol)));
    }
    if !(1..=64).contains(&a.oversample) {
        return Err(Error::Usage(format!("--oversample {}: must lie in 1..=64", a.oversample)));
    }
    if a.output.extension().and_then(|e| e.to_str()) != Some("npz") {
        return Err(Error::Usage(format!("-o {}: the output must end in .npz", a.output.display())));
    }
    super::common::check_outputs(&[a.output.as_path()])?;
    let s = a.speed.setup()?;
    let dt = 1.0 / a.sample_rate_hz;
    let patch = Patch::angular_window(&s.base, -std::f64::consts::FRAC_PI_2, 0.5 * a.patch_deg.to_radians())
        .map_err(|e| Error::Usage(format!("--patch-deg {}: {e}", a.patch_deg)))?;
    let opts = IfftOptions { oversample: a.oversample, asymptotic_correction: !a.no_alias_correction, ..Default::default() };
    let g = GreenFunctions::from_ifft_with(&s.model, &s.base, &patch, s.omega, dt, a.tol, &opts)?;
    let ex = GreenFunctions::exact(&s.model, &s.base, &patch, s.omega, dt, g.len)?;
    let nc = g.n_points;
    let err = g.data.iter().zip(&ex.data).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / ex.info.peak.max(f64::MIN_POSITIVE);
    if !(err <= crate::frequency::GREEN_CHECK_TOL) {
        return Err(crate::frequency::FrequencyError::Inaccurate { error_rel: err, tol: crate::frequency::GREEN_CHECK_TOL, dt_s: dt }.into());
    }
    let h0_err = (0..nc).map(|a| ((g.h(0, a, a) - ex.h(0, a, a)) / ex.h(0, a, a)).abs()).fold(0.0, f64::max);
    let members = vec![
        ("h".to_string(), Member::Array(NpyArray::f64(vec![g.len, nc, nc], g.data.clone()))),
        ("dt_s".to_string(), Member::Array(NpyArray::f64(vec![1], vec![dt]))),
        ("spin_rad_per_s".to_string(), Member::Array(NpyArray::f64(vec![1], vec![s.omega]))),
        ("patch_nodes".to_string(), Member::Array(NpyArray::i64(vec![nc], patch.nodes.iter().map(|&n| n as i64).collect()))),
        (
            "patch_normals".to_string(),
            Member::Array(NpyArray::f64(vec![nc, 3], patch.normals.iter().flat_map(|n| n.iter().copied()).collect())),
        ),
        ("h_exact".to_string(), Member::Array(NpyArray::f64(vec![ex.len, nc, nc], ex.data.clone()))),
    ];
    crate::files::atomic::atomic_write(&a.output, &to_npz_bytes(&members))
        .map_err(crate::output::OutputError::io(&a.output))?;
    let i = &g.info;
    outln!(
        "Green's functions of {} at {} km/h (Ω = {:.4} rad/s): {} patch points (nodes {}..{}), Δt = {:e} s",
        s.base.name,
        fmt_speed(s.speed_kmh),
        s.omega,
        nc,
        patch.nodes.first().unwrap(),
        patch.nodes.last().unwrap(),
        dt
    );
    outln!(
        "length L = {} samples ({:.4} s); slowest decay {:.3} 1/s; FFT length {} (oversampling {}, alias correction {})",
        g.len,
        g.len as f64 * dt,
        i.decay_per_s,
        i.fft_len,
        i.oversample,
        if i.asymptotic_correction { "on" } else { "off" }
    );
    outln!("peak |h| = {:.6e} m/N; tail beyond L (incl. wrap-around) = {:.2e} of peak; wrap-around bound e^(-σNΔt) = {:.2e}", i.peak, i.tail_rel, i.wrap_bound_rel);
    let diag: Vec<String> = (0..nc).map(|a| format!("{:.6e}", g.h(0, a, a))).collect();
    outln!("h_0 diagonal (m/N): {}", diag.join(" "));
    outln!("IFFT vs exact pole–residue: max |Δh| = {err:.2e} of peak; h_0 diagonal worst relative error {h0_err:.2e}");
    outln!("wrote {}", a.output.display());
    Ok(())
}
