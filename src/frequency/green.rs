//! Discrete Green's functions of the contact patch (paper Sec. 3.3; DESIGN.md §6).
//!
//! For a time loop with step Δt and forces that vary linearly between samples (first-order
//! hold), the response of patch point a (along its normal) at `t_n` is
//!
//! ```text
//! u_a(t_n) = Σ_j Σ_b h_j[a][b] F_b(t_{n−j}),    h_j = (g ∗ Λ)(t_j),
//! ```
//!
//! with `g(t)` the impulse response (inverse Fourier transform of `H_cc(ω, Ω)`) and `Λ` the
//! triangular hat of half-width Δt. Its spectrum is `H(ω) Δt sinc²(ωΔt/2)`. `h_0 =
//! ∫₀^Δt g(s)(1 − s/Δt) ds > 0` on the diagonal although `g(0) = 0`: the instantaneous compliance
//! that makes the contact step implicit.
//!
//! Two constructors:
//!
//! * [`GreenFunctions::exact`] — closed form from the poles. With `g(t) = Re Σ_k R_k e^{λ_k t}`
//!   (`t ≥ 0`, `R_k` the residues of [`PoleResidue`]) and `x = λΔt`:
//!   `h_0 = Re Σ R_k Δt (e^x − 1 − x)/x²`, `h_j = Re Σ R_k Δt ((e^x − 1)/x)² e^{λ(j−1)Δt}` (j ≥ 1).
//! * [`GreenFunctions::from_ifft`] — inverse real FFT of `H(ω_k) Δt sinc²(ω_kΔt/2)` on
//!   `ω_k = 2πk/(NΔt')`. The FFT length follows from the slowest pole's decay rate σ:
//!   the response envelope `e^{−σt}` falls below `tol` after `L₀ = ln(1/tol)/(σΔt)` samples and
//!   `N` is the next power of two ≥ 2L₀ (so what folds back from beyond `NΔt` is ≈ tol²).
//!   A plain inverse FFT at the loop's own rate (`Δt' = Δt`) misses `h_0` by several per cent:
//!   the spectrum beyond Nyquist (the mass line `H ≈ −Φ_cΦ_cᵀ/ω²` times sinc²) aliases back.
//!   Two fixes, both on by default ([`IfftOptions`]): oversampling (`Δt' = Δt/M`, then take
//!   every M-th sample) and adding the aliased mass-line tail analytically,
//!   `Σ_{p≠0} H_h^∞(ω_k + 2πp/Δt')/Δt' = −R M (Δt/2)² sin²x Σ_{p≠0} (x + πMp)⁻⁴`,
//!   `x = ω_kΔt/2`, `R = Φ_cΦ_cᵀ`, with `Σ_{p∈ℤ} (y + πp)⁻⁴ = sin⁻⁴y − (2/3) sin⁻²y`.
//!   After the transform the sequence is truncated to the length L where `max_ab |h_j|` has
//!   fallen below `tol` times its peak; what is left beyond L (the measured tail, including
//!   anything wrapped around) is reported in [`GreenInfo`].

use super::probe::{probe_rows, Probe};
use super::receptance::{phi12, DirectReceptance, Method, PoleResidue, Poles};
use super::FrequencyError;
use crate::modal_base::ModalBase;
use crate::rotation::RotatingModel;
use faer::{c64, Mat};
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// The contact patch: contact-candidate nodes and their outward unit normals (e1).
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub nodes: Vec<usize>,
    pub normals: Vec<[f64; 3]>,
}

impl Patch {
    /// Contact candidates whose in-plane angle θ lies within `half_width_rad` of
    /// `centre_theta_rad` (the contact point of a ring: −π/2), sorted by increasing θ.
    pub fn angular_window(base: &ModalBase, centre_theta_rad: f64, half_width_rad: f64) -> Result<Patch, FrequencyError> {
        if !(half_width_rad.is_finite() && half_width_rad >= 0.0 && centre_theta_rad.is_finite()) {
            return Err(FrequencyError::Invalid(format!(
                "patch half-width {half_width_rad} rad and centre {centre_theta_rad} rad must be finite, half-width ≥ 0"
            )));
        }
        let mut sel: Vec<(f64, usize, [f64; 3])> = base
            .contact
            .iter()
            .filter_map(|c| {
                let th = base.node_theta(c.node);
                let d = (th - centre_theta_rad + PI).rem_euclid(2.0 * PI) - PI;
                (d.abs() <= half_width_rad * (1.0 + 1e-12) + 1e-12).then_some((d, c.node, c.normal))
            })
            .collect();
        if sel.is_empty() {
            return Err(FrequencyError::Invalid(format!(
                "no contact candidate within ±{:.3}° of {:.3}°",
                half_width_rad.to_degrees(),
                centre_theta_rad.to_degrees()
            )));
        }
        sel.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Patch { nodes: sel.iter().map(|s| s.1).collect(), normals: sel.iter().map(|s| s.2).collect() })
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// One probe per patch point, along its normal.
    pub fn probes(&self, base: &ModalBase) -> Result<Vec<Probe>, FrequencyError> {
        self.nodes.iter().zip(&self.normals).map(|(&n, &d)| Probe::vector(base, n, d, "normal")).collect()
    }

    /// Mode-shape rows of the patch normals (Nc × m).
    pub fn rows(&self, base: &ModalBase) -> Result<Mat<f64>, FrequencyError> {
        Ok(probe_rows(base, &self.probes(base)?))
    }
}

/// How [`GreenFunctions::from_ifft_with`] samples and corrects.
#[derive(Debug, Clone, PartialEq)]
pub struct IfftOptions {
    /// Oversampling factor M ≥ 1: transform at Δt/M, keep every M-th sample. Default 4.
    pub oversample: usize,
    /// Add the aliased mass-line tail analytically. Default true.
    pub asymptotic_correction: bool,
    /// How H is evaluated. Default [`Method::Modal`].
    pub method: Method,
    /// Keep at least this many samples (e.g. to compare with a fixed-length exact sequence).
    pub min_len: usize,
}

impl Default for IfftOptions {
    fn default() -> Self {
        IfftOptions { oversample: 4, asymptotic_correction: true, method: Method::Modal, min_len: 1 }
    }
}

/// How a set of Green's functions was made, and how good it is.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GreenInfo {
    /// "ifft" or "exact".
    pub method: &'static str,
    /// Spin Ω, rad/s.
    pub omega_rad_per_s: f64,
    /// Decay tolerance (relative to the peak).
    pub tolerance: f64,
    /// Slowest decay rate min(−Re λ), 1/s.
    pub decay_per_s: f64,
    /// FFT length N at the oversampled rate (0 for exact).
    pub fft_len: usize,
    /// Oversampling factor M (1 for exact).
    pub oversample: usize,
    pub asymptotic_correction: bool,
    /// max |h_j| over all j, a, b.
    pub peak: f64,
    /// max_{j ≥ L} |h_j| / peak over the rest of the FFT window (truncated tail and wrap-around).
    pub tail_rel: f64,
    /// e^{−σ N Δt}: envelope bound on what folds back from beyond the FFT window.
    pub wrap_bound_rel: f64,
}

/// Discrete first-order-hold Green's functions of the patch: `h(j, a, b)`.
#[derive(Debug, Clone)]
pub struct GreenFunctions {
    /// Time step Δt, s.
    pub dt_s: f64,
    /// Number of patch points Nc.
    pub n_points: usize,
    /// Number of lags L kept (j = 0..L).
    pub len: usize,
    /// `h[(j * Nc + a) * Nc + b]`, m/N.
    pub data: Vec<f64>,
    pub info: GreenInfo,
}

impl GreenFunctions {
    /// Response of patch point a (along its normal) at lag j to a unit hat force at patch
    /// point b (along its normal), m/N. Zero beyond the kept length.
    #[inline]
    #[track_caller]
    pub fn h(&self, j: usize, a: usize, b: usize) -> f64 {
        assert!(a < self.n_points && b < self.n_points, "patch index out of range");
        if j >= self.len {
            return 0.0;
        }
        self.data[(j * self.n_points + a) * self.n_points + b]
    }

    /// The instantaneous compliance h_0 (Nc × Nc), m/N.
    pub fn h0(&self) -> Mat<f64> {
        Mat::from_fn(self.n_points, self.n_points, |a, b| self.h(0, a, b))
    }

    /// The compliance to forces alternating in sign every step, `Σ_j (−1)ʲ h_j` (Nc × Nc), m/N:
    /// the same quantity as [`crate::contact::foh::FohModal::nyquist_compliance`] from the
    /// Green's functions (their kept length).
    pub fn nyquist_compliance(&self) -> Mat<f64> {
        Mat::from_fn(self.n_points, self.n_points, |a, b| {
            (0..self.len).map(|j| if j % 2 == 0 { self.h(j, a, b) } else { -self.h(j, a, b) }).sum()
        })
    }

    /// Direct convolution `u_n = Σ_j h_j F_{n−j}` (zero force before n = 0): `forces[n][b]`,
    /// returns `u[n][a]`. O(n² Nc² ) — the slow oracle for the contact stage's fast paths.
    pub fn convolve(&self, forces: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let nc = self.n_points;
        (0..forces.len())
            .map(|n| {
                let mut u = vec![0.0; nc];
                for j in 0..=n.min(self.len.saturating_sub(1)) {
                    let f = &forces[n - j];
                    let blk = &self.data[j * nc * nc..(j + 1) * nc * nc];
                    for a in 0..nc {
                        let row = &blk[a * nc..(a + 1) * nc];
                        u[a] += row.iter().zip(f).map(|(h, f)| h * f).sum::<f64>();
                    }
                }
                u
            })
            .collect()
    }

    /// Exact `h_j`, j = 0..len, from the poles of A(Ω) (closed form, see the module doc).
    pub fn exact(
        model: &RotatingModel,
        base: &ModalBase,
        patch: &Patch,
        omega_spin: f64,
        dt: f64,
        len: usize,
    ) -> Result<GreenFunctions, FrequencyError> {
        check_dt(dt)?;
        let rows = patch.rows(base)?;
        let poles = Poles::new(model, omega_spin)?;
        let pr = poles.project(rows.as_ref(), rows.as_ref());
        let sigma = poles.slowest_decay_per_s();
        Ok(exact_from_poles(&pr, dt, len.max(1), sigma))
    }

    /// Green's functions by inverse FFT with the default [`IfftOptions`] (oversampling 4 and
    /// the aliasing correction), FFT length from the decay tolerance `tol` (e.g. 1e-6).
    pub fn from_ifft(
        model: &RotatingModel,
        base: &ModalBase,
        patch: &Patch,
        omega_spin: f64,
        dt: f64,
        tol: f64,
    ) -> Result<GreenFunctions, FrequencyError> {
        Self::from_ifft_with(model, base, patch, omega_spin, dt, tol, &IfftOptions::default())
    }

    /// [`GreenFunctions::from_ifft`] with explicit options.
    #[allow(clippy::too_many_arguments)]
    pub fn from_ifft_with(
        model: &RotatingModel,
        base: &ModalBase,
        patch: &Patch,
        omega_spin: f64,
        dt: f64,
        tol: f64,
        opts: &IfftOptions,
    ) -> Result<GreenFunctions, FrequencyError> {
        let rows = patch.rows(base)?;
        Self::from_ifft_rows(model, rows, omega_spin, dt, tol, opts)
    }

    /// [`GreenFunctions::from_ifft_with`] for channels given by their modal rows (n × m): channel
    /// b's input is the modal force `rows[b]ᵀ` per unit, channel a's output is `rows[a] · η`.
    /// A patch's rows are its points' mode-shape rows along their normals; other channels
    /// (e.g. the inertial load `−Γ` of a rim acceleration) enter the same way.
    pub fn from_ifft_rows(
        model: &RotatingModel,
        rows: Mat<f64>,
        omega_spin: f64,
        dt: f64,
        tol: f64,
        opts: &IfftOptions,
    ) -> Result<GreenFunctions, FrequencyError> {
        check_dt(dt)?;
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(FrequencyError::Invalid(format!("decay tolerance {tol} must lie in (0, 1)")));
        }
        if !(1..=64).contains(&opts.oversample) {
            return Err(FrequencyError::Invalid(format!("oversampling factor {} must lie in 1..=64", opts.oversample)));
        }
        let nc = rows.nrows();
        let lambda = model.eigenvalues(omega_spin)?;
        let sigma = lambda.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
        if sigma.is_nan() || sigma <= 0.0 {
            return Err(FrequencyError::NotDecaying { omega_rad_per_s: omega_spin, decay_per_s: sigma });
        }
        let l0 = ((1.0 / tol).ln() / (sigma * dt)).ceil() as usize + 1;
        let l0 = l0.max(opts.min_len);
        if l0 > 1 << 24 {
            return Err(FrequencyError::Invalid(format!(
                "the response decays too slowly ({sigma:.3e} 1/s) for step {dt:e} s and tolerance {tol:e}: {l0} samples"
            )));
        }
        let m_os = opts.oversample;
        let n_coarse = (2 * l0).next_power_of_two().max(64);
        let n = n_coarse * m_os;
        let dtf = dt / m_os as f64;
        let omegas: Vec<f64> = (0..=n / 2).map(|k| 2.0 * PI * k as f64 / (n as f64 * dtf)).collect();
        let spectra: Vec<Mat<c64>> = match opts.method {
            Method::Direct => DirectReceptance::new(model, omega_spin, rows.as_ref(), rows.as_ref()).sweep(&omegas)?,
            Method::Modal => {
                let poles = Poles::new(model, omega_spin)?;
                poles.project(rows.as_ref(), rows.as_ref()).sweep(&omegas)
            }
        };
        let r_inf = &rows * rows.transpose();
        let mf = m_os as f64;
        // Per frequency: the weight of H (M sinc²) and of the aliased mass-line tail.
        let weights: Vec<(f64, f64)> = omegas
            .iter()
            .map(|&w| {
                let x = 0.5 * w * dt;
                let sinc2 = if x == 0.0 { 1.0 } else { (x.sin() / x).powi(2) };
                let tail = if opts.asymptotic_correction {
                    -mf * (0.5 * dt).powi(2) * x.sin().powi(2) * alias_sum4(x, mf)
                } else {
                    0.0
                };
                (mf * sinc2, tail)
            })
            .collect();
        let mut planner = RealFftPlanner::<f64>::new();
        let c2r = planner.plan_fft_inverse(n);
        let mut spec = c2r.make_input_vec();
        let mut out = c2r.make_output_vec();
        let mut scratch = c2r.make_scratch_vec();
        let n_keep = n_coarse; // coarse samples in the window
        let mut full = vec![0.0; n_keep * nc * nc];
        for a in 0..nc {
            for b in 0..nc {
                for (k, s) in spec.iter_mut().enumerate() {
                    let h = spectra[k][(a, b)];
                    let (wh, wt) = weights[k];
                    *s = realfft::num_complex::Complex::new(wh * h.re + wt * r_inf[(a, b)], wh * h.im);
                }
                spec[0].im = 0.0;
                spec[n / 2].im = 0.0;
                c2r.process_with_scratch(&mut spec, &mut out, &mut scratch)
                    .map_err(|e| FrequencyError::Invalid(format!("inverse FFT: {e}")))?;
                for j in 0..n_keep {
                    full[(j * nc + a) * nc + b] = out[j * m_os] / n as f64;
                }
            }
        }
        let step_max = |j: usize| full[j * nc * nc..(j + 1) * nc * nc].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let peak = (0..n_keep).map(step_max).fold(0.0, f64::max);
        // Truncate in the causal half of the window.
        let last = (0..n_keep / 2).rev().find(|&j| step_max(j) > tol * peak).unwrap_or(0);
        let len = (last + 1).max(opts.min_len).min(n_keep);
        let tail = (len..n_keep).map(step_max).fold(0.0, f64::max);
        full.truncate(len * nc * nc);
        Ok(GreenFunctions {
            dt_s: dt,
            n_points: nc,
            len,
            data: full,
            info: GreenInfo {
                method: "ifft",
                omega_rad_per_s: omega_spin,
                tolerance: tol,
                decay_per_s: sigma,
                fft_len: n,
                oversample: m_os,
                asymptotic_correction: opts.asymptotic_correction,
                peak,
                tail_rel: if peak > 0.0 { tail / peak } else { 0.0 },
                wrap_bound_rel: (-sigma * n_coarse as f64 * dt).exp(),
            },
        })
    }
}

fn check_dt(dt: f64) -> Result<(), FrequencyError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(FrequencyError::Invalid(format!("time step {dt} s must be a finite number > 0")))
    }
}

/// `Σ_{p≠0} (x + πMp)⁻⁴` for x ∈ [0, π/2]: `M⁻⁴ (sin⁻⁴y − (2/3) sin⁻²y − y⁻⁴)`, y = x/M
/// (series `M⁻⁴ (1/45 + 4y²/189)` for small y).
fn alias_sum4(x: f64, m: f64) -> f64 {
    let y = x / m;
    let m4 = m.powi(4);
    if y < 0.05 {
        (1.0 / 45.0 + 4.0 * y * y / 189.0) / m4
    } else {
        let s2 = y.sin().powi(2);
        (1.0 / (s2 * s2) - 2.0 / (3.0 * s2) - 1.0 / y.powi(4)) / m4
    }
}

/// Closed-form h_j from a pole–residue plan.
pub(crate) fn exact_from_poles(pr: &PoleResidue, dt: f64, len: usize, sigma: f64) -> GreenFunctions {
    let nc = pr.n_out();
    let nin = pr.n_in();
    let np = pr.lambda.len();
    // Per pole: h_0 weight Δt·φ₂(x), and h_j = Δt·φ₁(x)²·e^{λ(j−1)Δt}.
    let mut c = vec![c64::new(0.0, 0.0); np];
    let mut step = vec![c64::new(0.0, 0.0); np];
    let mut data = vec![0.0; len * nc * nin];
    let mut scaled = Mat::<c64>::zeros(np, nin);
    for j in 0..len {
        for k in 0..np {
            let l = pr.lambda[k];
            let x = l * dt;
            if j == 0 {
                let (p1, p2) = phi12(x);
                c[k] = p2 * dt;
                step[k] = p1 * p1 * dt; // j = 1 weight
            } else if j == 1 {
                c[k] = step[k];
            } else {
                c[k] *= x.exp();
            }
            for b in 0..nin {
                scaled[(k, b)] = pr.inp[(k, b)] * c[k];
            }
        }
        let hj = &pr.out * &scaled;
        for a in 0..nc {
            for b in 0..nin {
                data[(j * nc + a) * nin + b] = hj[(a, b)].re;
            }
        }
    }
    let peak = data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    GreenFunctions {
        dt_s: dt,
        n_points: nc,
        len,
        data,
        info: GreenInfo {
            method: "exact",
            omega_rad_per_s: pr.omega_rad_per_s,
            tolerance: 0.0,
            decay_per_s: sigma,
            fft_len: 0,
            oversample: 1,
            asymptotic_correction: false,
            peak,
            tail_rel: 0.0,
            wrap_bound_rel: 0.0,
        },
    }
}
