//! The modal path: exact first-order-hold discretisation of the diagonalised state space.
//!
//! `ẋ = A x + B F(t)`, `x = [η; η̇]`, `B = [0; Cᵀ]` with `C` (Nc × m) the patch's vertical
//! displacement rows, and `u = [C, 0] x`. With `A = V Λ V⁻¹` and `z = V⁻¹ x`, each complex
//! mode obeys `ż_k = λ_k z_k + (V⁻¹B)_k F`. For F linear between samples the step is exact:
//!
//! ```text
//! z_{n+1} = E z_n + β₀ (V⁻¹B) F_n + β₁ (V⁻¹B) F_{n+1},   E = e^{λΔt},
//! β₁ = (E − 1 − λΔt) / (λ² Δt),   β₀ = (E − 1)/λ − β₁
//! ```
//!
//! (series in λΔt when |λΔt| < 1e-3, so λ = 0 works). The response is `u_{n+1} = r + H₀ F_{n+1}`
//! with `r = Re(C V (E z_n + β₀ V⁻¹B F_n))` and the instantaneous compliance
//! `H₀ = Re(C V β₁ V⁻¹B)`, which is what makes the contact step implicit.
//!
//! **Conjugate pairs folded.** A is real, so its complex eigenvalues come in pairs λ, λ̄ whose
//! rank-one projectors `v_k w_kᵀ` are complex conjugates; for a real state and real forces the
//! pair's contributions to any real output are conjugate too. Only the member with Im λ > 0 is
//! kept, with its output rows doubled; real eigenvalues are kept once. The state z therefore
//! has `m` entries for an underdamped model, not `2m`, and every real output is `Re(a · z)`.
//!
//! **Fused step.** The time loop carries the *predicted* state `y_n = E z_{n−1} + β₀ V⁻¹B F_{n−1}`
//! (the free part of the step), from which `r = Re(C V y)`; once F_n is known
//! `y_{n+1} = E y_n + (E β₁ + β₀) V⁻¹B F_n`, one pass over the state per step, and the true state
//! is `z_n = y_n + β₁ V⁻¹B F_n` wherever it is needed (outputs fold that term into their rows:
//! [`OutputRows`]). [`FohModal::predict`] and [`FohModal::complete`] are the plain two-pass
//! form, kept as the oracle of the fused one.

use super::ContactError;
use crate::rotation::RotatingModel;
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};

/// β₀, β₁ of the first-order hold for one pole.
pub fn hold_weights(lambda: c64, dt: f64) -> (c64, c64, c64) {
    let x = lambda * dt;
    let e = x.exp();
    if x.norm() < 1e-3 {
        let one = c64::new(1.0, 0.0);
        let b1 = (one * 0.5 + x / 6.0 + x * x / 24.0 + x * x * x / 120.0) * dt;
        let b0 = (one * 0.5 + x / 3.0 + x * x / 8.0 + x * x * x / 30.0) * dt;
        (e, b0, b1)
    } else {
        let b1 = (e - 1.0 - x) / (lambda * lambda * dt);
        let b0 = (e - 1.0) / lambda - b1;
        (e, b0, b1)
    }
}

/// A complex matrix stored as two real row-major arrays (structure of arrays), so that the
/// hot loops are plain real dot products and axpys that vectorise.
#[derive(Debug, Clone, Default)]
pub struct SplitMat {
    pub rows: usize,
    pub cols: usize,
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

impl SplitMat {
    fn zeros(rows: usize, cols: usize) -> SplitMat {
        SplitMat { rows, cols, re: vec![0.0; rows * cols], im: vec![0.0; rows * cols] }
    }
    fn set(&mut self, i: usize, j: usize, v: c64) {
        self.re[i * self.cols + j] = v.re;
        self.im[i * self.cols + j] = v.im;
    }
    fn get(&self, i: usize, j: usize) -> c64 {
        c64::new(self.re[i * self.cols + j], self.im[i * self.cols + j])
    }
    fn row(&self, i: usize) -> (&[f64], &[f64]) {
        let r = i * self.cols..(i + 1) * self.cols;
        (&self.re[r.clone()], &self.im[r])
    }
}

/// The state of the fused step: the predicted modal state `y` (split into re/im).
#[derive(Debug, Clone)]
pub struct StepState {
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

/// Real outputs `Re(a · z) = Re(a · y) + (Re(a β₁ V⁻¹B)) · F` evaluated on the fused step's
/// predicted state `y` and the current forces `F`.
#[derive(Debug, Clone, Default)]
pub struct OutputRows {
    a: SplitMat,
    /// rows × Nc: `Re(a β₁ V⁻¹B)`.
    af: Vec<f64>,
    nc: usize,
}

impl OutputRows {
    pub fn len(&self) -> usize {
        self.a.rows
    }
    pub fn is_empty(&self) -> bool {
        self.a.rows == 0
    }
    /// `out[r] = Re(a_r · z)` for the state `z = y + β₁ V⁻¹B f`.
    pub fn eval(&self, y: &StepState, f: &[f64], out: &mut [f64]) {
        self.eval_where(y, f, out, |_| true);
    }

    /// As [`OutputRows::eval`], for the rows `r` with `pick(r)` only (the others untouched).
    pub fn eval_where(&self, y: &StepState, f: &[f64], out: &mut [f64], pick: impl Fn(usize) -> bool) {
        // The state's part, the picked rows gathered a chunk at a time on the stack.
        const ROWS: usize = 64;
        let mut picked = [0usize; ROWS];
        let mut k = 0;
        for r in 0..self.a.rows {
            if pick(r) {
                picked[k] = r;
                k += 1;
                if k == ROWS {
                    kernels::rows_re_dot(&self.a, &picked, &y.re, &y.im, out);
                    k = 0;
                }
            }
        }
        kernels::rows_re_dot(&self.a, &picked[..k], &y.re, &y.im, out);
        // The forces' part over the nonzero forces only (the loaded points), gathered a chunk
        // of indices at a time on the stack, each row summed in ascending order as the full
        // sum over all forces with the zeros skipped.
        const CHUNK: usize = 128;
        let mut nz = [0usize; CHUNK];
        for (c0, chunk) in f[..self.nc].chunks(CHUNK).enumerate() {
            let mut k = 0;
            for (j, &fj) in chunk.iter().enumerate() {
                if fj != 0.0 {
                    nz[k] = c0 * CHUNK + j;
                    k += 1;
                }
            }
            if k == 0 {
                continue;
            }
            for r in 0..self.a.rows {
                if pick(r) {
                    let af = &self.af[r * self.nc..(r + 1) * self.nc];
                    let mut s = out[r];
                    for &j in &nz[..k] {
                        s += af[j] * f[j];
                    }
                    out[r] = s;
                }
            }
        }
    }
}

/// The discretised modal model of one run (one speed, one time step, one patch).
#[derive(Debug, Clone)]
pub struct FohModal {
    pub dt_s: f64,
    /// Number of modes m (the full state has 2m entries).
    pub m: usize,
    pub nc: usize,
    /// The kept eigenvalues (Im λ > 0, and the real ones).
    pub lambda: Vec<c64>,
    /// 2 for a kept member of a conjugate pair, 1 for a real eigenvalue.
    weight: Vec<f64>,
    e: Vec<c64>,
    /// (n × Nc): β₀ (V⁻¹B), β₁ (V⁻¹B), V⁻¹B.
    w0: SplitMat,
    w1: SplitMat,
    vb: SplitMat,
    /// (Nc × n): (E β₁ + β₀) V⁻¹B, transposed, for the fused step.
    w2t: SplitMat,
    /// (Nc × n): weight · C V.
    cv: SplitMat,
    e_re: Vec<f64>,
    e_im: Vec<f64>,
    /// Instantaneous compliance H₀ (Nc × Nc), m/N.
    pub h0: Mat<f64>,
    /// 2m × n: the kept columns of V, and n × 2m: the kept rows of V⁻¹.
    v: Mat<c64>,
    vinv: Mat<c64>,
}

impl FohModal {
    /// Discretise `model` at spin `omega` with step `dt` for the patch rows `c` (Nc × m).
    pub fn new(model: &RotatingModel, omega: f64, c: &Mat<f64>, dt: f64) -> Result<FohModal, ContactError> {
        let m = model.m();
        let nc = c.nrows();
        let eig = model.eigen(omega).map_err(|e| ContactError::Numerical(e.to_string()))?;
        let vfull = eig.vectors;
        let vinv_full = vfull.partial_piv_lu().inverse();
        // Check the inverse: ‖V V⁻¹ − I‖ (defective models, e.g. free rings, fail here).
        let prod = &vfull * &vinv_full;
        let mut worst = 0.0f64;
        for i in 0..2 * m {
            for j in 0..2 * m {
                let e = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((prod[(i, j)] - c64::new(e, 0.0)).norm());
            }
        }
        if !(worst < 1e-6) {
            return Err(ContactError::Numerical(format!(
                "the state matrix is not diagonalisable to working accuracy (‖VV⁻¹ − I‖ = {worst:.1e}); a free tyre with rigid-body modes cannot roll on the modal path"
            )));
        }
        let (kept, weight) = keep_upper_half(&eig.values, &[])?;
        let n = kept.len();
        let v = Mat::from_fn(2 * m, n, |i, k| vfull[(i, kept[k])]);
        let vinv = Mat::from_fn(n, 2 * m, |k, j| vinv_full[(kept[k], j)]);
        let lambda: Vec<c64> = kept.iter().map(|&k| eig.values[k]).collect();
        let (mut w0, mut w1, mut vb, mut w2t) = (SplitMat::zeros(n, nc), SplitMat::zeros(n, nc), SplitMat::zeros(n, nc), SplitMat::zeros(nc, n));
        let mut e = vec![c64::new(0.0, 0.0); n];
        for k in 0..n {
            let (ek, b0, b1) = hold_weights(lambda[k], dt);
            e[k] = ek;
            for i in 0..nc {
                // (V⁻¹B)_{k,i} = Σ_j V⁻¹[k, m + j] C[i, j].
                let mut s = c64::new(0.0, 0.0);
                for j in 0..m {
                    s += vinv[(k, m + j)] * c[(i, j)];
                }
                vb.set(k, i, s);
                w0.set(k, i, b0 * s);
                w1.set(k, i, b1 * s);
                w2t.set(i, k, (ek * b1 + b0) * s);
            }
        }
        let mut cv = SplitMat::zeros(nc, n);
        for i in 0..nc {
            for k in 0..n {
                let mut s = c64::new(0.0, 0.0);
                for j in 0..m {
                    s += v[(j, k)] * c[(i, j)];
                }
                cv.set(i, k, s * weight[k]);
            }
        }
        let h0 = Mat::from_fn(nc, nc, |i, j| (0..n).map(|k| (cv.get(i, k) * w1.get(k, j)).re).sum());
        let (e_re, e_im) = (e.iter().map(|z| z.re).collect(), e.iter().map(|z| z.im).collect());
        Ok(FohModal { dt_s: dt, m, nc, lambda, weight, e, w0, w1, vb, w2t, cv, e_re, e_im, h0, v, vinv })
    }

    /// Discretise a general real system `ẋ = A x + B u`, `y = C x` from the eigen-decomposition
    /// of A (`values`, the columns of `vectors`), leaving out the eigenpairs listed in
    /// `exclude` (stepped elsewhere: the coupled hub's rigid-body pair). `B` is N × n_in,
    /// `C` n_out × N; [`FohModal::h0`] is then n_out × n_in. N must be even (`x = [q; q̇]`).
    pub fn from_eigen(values: &[c64], vectors: &Mat<c64>, b: &Mat<f64>, c: &Mat<f64>, dt: f64, exclude: &[usize]) -> Result<FohModal, ContactError> {
        let nfull = vectors.nrows();
        let (n_in, n_out) = (b.ncols(), c.nrows());
        let vinv_full = vectors.partial_piv_lu().inverse();
        let prod = vectors * &vinv_full;
        let mut worst = 0.0f64;
        for i in 0..nfull {
            for j in 0..nfull {
                let e = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((prod[(i, j)] - c64::new(e, 0.0)).norm());
            }
        }
        if !(worst < 1e-6) {
            return Err(ContactError::Numerical(format!(
                "the coupled state matrix is not diagonalisable to working accuracy (‖VV⁻¹ − I‖ = {worst:.1e})"
            )));
        }
        let (kept, weight) = keep_upper_half(values, exclude)?;
        let n = kept.len();
        let v = Mat::from_fn(nfull, n, |i, k| vectors[(i, kept[k])]);
        let vinv = Mat::from_fn(n, nfull, |k, j| vinv_full[(kept[k], j)]);
        let lambda: Vec<c64> = kept.iter().map(|&k| values[k]).collect();
        let (mut w0, mut w1, mut vb, mut w2t) = (SplitMat::zeros(n, n_in), SplitMat::zeros(n, n_in), SplitMat::zeros(n, n_in), SplitMat::zeros(n_in, n));
        let mut e = vec![c64::new(0.0, 0.0); n];
        for k in 0..n {
            let (ek, b0, b1) = hold_weights(lambda[k], dt);
            e[k] = ek;
            for i in 0..n_in {
                let mut s = c64::new(0.0, 0.0);
                for j in 0..nfull {
                    if b[(j, i)] != 0.0 {
                        s += vinv[(k, j)] * b[(j, i)];
                    }
                }
                vb.set(k, i, s);
                w0.set(k, i, b0 * s);
                w1.set(k, i, b1 * s);
                w2t.set(i, k, (ek * b1 + b0) * s);
            }
        }
        let mut cv = SplitMat::zeros(n_out, n);
        for i in 0..n_out {
            for k in 0..n {
                let mut s = c64::new(0.0, 0.0);
                for j in 0..nfull {
                    if c[(i, j)] != 0.0 {
                        s += v[(j, k)] * c[(i, j)];
                    }
                }
                cv.set(i, k, s * weight[k]);
            }
        }
        let h0 = Mat::from_fn(n_out, n_in, |i, j| (0..n).map(|k| (cv.get(i, k) * w1.get(k, j)).re).sum());
        let (e_re, e_im) = (e.iter().map(|z| z.re).collect(), e.iter().map(|z| z.im).collect());
        Ok(FohModal { dt_s: dt, m: nfull / 2, nc: n_in, lambda, weight, e, w0, w1, vb, w2t, cv, e_re, e_im, h0, v, vinv })
    }

    /// The patch's compliance to forces that alternate in sign every step (the Nyquist
    /// frequency, where a contact step chatters): for `F_n = (−1)ⁿ F̂` the steady response is
    /// `u_n = (−1)ⁿ H₋₁ F̂` with, from the hold step,
    /// `H₋₁ = Re(C V diag((β₁ − β₀)/(1 + E)) V⁻¹B)` (Nc × Nc), m/N. For a free mass m,
    /// `H₋₁ = −Δt²/(12 m) = −H₀/2`.
    pub fn nyquist_compliance(&self) -> Mat<f64> {
        let n = self.n_states();
        let d: Vec<c64> = (0..n).map(|k| c64::new(1.0, 0.0) / (c64::new(1.0, 0.0) + self.e[k])).collect();
        Mat::from_fn(self.nc, self.nc, |i, j| {
            (0..n).map(|k| (self.cv.get(i, k) * (self.w1.get(k, j) - self.w0.get(k, j)) * d[k]).re).sum()
        })
    }

    /// Number of kept complex states (m for an underdamped model; see the module doc).
    pub fn n_states(&self) -> usize {
        self.lambda.len()
    }

    /// The equilibrium under constant forces `f`: `z_k = −(V⁻¹B f)_k / λ_k`, the fixed point
    /// of the step (so a static start does not move at all). Needs λ_k ≠ 0.
    pub fn fixed_point(&self, f: &[f64]) -> Vec<c64> {
        (0..self.n_states())
            .map(|k| {
                let s = (0..self.nc).fold(c64::new(0.0, 0.0), |a, i| a + self.vb.get(k, i) * f[i]);
                -s / self.lambda[k]
            })
            .collect()
    }

    /// Static patch displacement under constant forces, from the fixed point: Re(C V z).
    pub fn static_response(&self, f: &[f64], out: &mut [f64]) {
        let z = self.fixed_point(f);
        for i in 0..self.cv.rows {
            out[i] = (0..self.n_states()).map(|k| (self.cv.get(i, k) * z[k]).re).sum();
        }
    }

    /// z = V⁻¹ x for a real state x = [η; η̇] (the kept components).
    pub fn to_modal(&self, x: &[f64]) -> Vec<c64> {
        (0..self.n_states()).map(|k| (0..2 * self.m).fold(c64::new(0.0, 0.0), |a, j| a + self.vinv[(k, j)] * x[j])).collect()
    }

    /// x = Re(V z) over both members of every pair.
    pub fn to_state(&self, z: &[c64]) -> Vec<f64> {
        (0..2 * self.m).map(|i| (0..self.n_states()).fold(0.0, |a, k| a + self.weight[k] * (self.v[(i, k)] * z[k]).re)).collect()
    }

    /// Row vector `a` such that `Re(a · z) = q · x` for a real row `q` over x = [η; η̇].
    pub fn state_row(&self, q: &[f64]) -> Vec<c64> {
        (0..self.n_states())
            .map(|k| (0..2 * self.m).fold(c64::new(0.0, 0.0), |a, i| a + self.v[(i, k)] * q[i]) * self.weight[k])
            .collect()
    }

    /// Free part of the step (two-pass oracle form): `zp = E z + β₀ V⁻¹B F_n` and
    /// `r = Re(C V zp)`, the patch displacement at t_{n+1} without the contribution of F_{n+1}.
    pub fn predict(&self, z: &[c64], f_n: &[f64], zp: &mut [c64], r: &mut [f64]) {
        let (n, nc) = (self.n_states(), self.nc);
        for k in 0..n {
            let mut s = self.e[k] * z[k];
            for i in 0..nc {
                s += self.w0.get(k, i) * f_n[i];
            }
            zp[k] = s;
        }
        for i in 0..self.cv.rows {
            r[i] = (0..n).map(|k| (self.cv.get(i, k) * zp[k]).re).sum();
        }
    }

    /// Complete the step (two-pass oracle form): `z = zp + β₁ V⁻¹B F_{n+1}`.
    pub fn complete(&self, zp: &[c64], f_next: &[f64], z: &mut [c64]) {
        for k in 0..self.n_states() {
            let mut s = zp[k];
            for i in 0..self.nc {
                s += self.w1.get(k, i) * f_next[i];
            }
            z[k] = s;
        }
    }

    /// The fused step's state for step 1 from the state `z₀` at t = 0 under forces `f₀`:
    /// `y₁ = E z₀ + β₀ V⁻¹B f₀`.
    pub fn start(&self, z0: &[c64], f0: &[f64]) -> StepState {
        let mut zp = vec![c64::new(0.0, 0.0); self.n_states()];
        let mut r = vec![0.0; self.cv.rows];
        self.predict(z0, f0, &mut zp, &mut r);
        StepState { re: zp.iter().map(|z| z.re).collect(), im: zp.iter().map(|z| z.im).collect() }
    }

    /// `r = Re(C V y)`: the patch displacement without the step's own force.
    pub fn response(&self, y: &StepState, r: &mut [f64]) {
        kernels::mat_re_dot(&self.cv, &y.re, &y.im, r);
    }

    /// `r_i = Re(c_i · y)` for the patch points `rows` (rows of [`FohModal::response`]; the
    /// other entries of `r` untouched).
    pub fn response_rows(&self, y: &StepState, rows: &[usize], r: &mut [f64]) {
        kernels::rows_re_dot(&self.cv, rows, &y.re, &y.im, r);
    }

    /// `‖c_i‖₂` for every patch point: `|Re(c_i · d)| ≤ ‖c_i‖₂ ‖d‖₂` bounds how far a point's
    /// response moves when the state moves by `d`.
    pub fn response_row_norms(&self) -> Vec<f64> {
        (0..self.cv.rows)
            .map(|i| {
                let (ar, ai) = self.cv.row(i);
                ar.iter().chain(ai).map(|v| v * v).sum::<f64>().sqrt()
            })
            .collect()
    }

    /// `y ← E y + (E β₁ + β₀) V⁻¹B F`, with F the forces just solved for.
    pub fn advance(&self, y: &mut StepState, f: &[f64]) {
        kernels::advance(&self.e_re, &self.e_im, &self.w2t, f, &mut y.re, &mut y.im);
    }

    /// The true state `z = y + β₁ V⁻¹B F` at the step where `y` was predicted and F solved.
    pub fn state_of(&self, y: &StepState, f: &[f64]) -> Vec<c64> {
        (0..self.n_states())
            .map(|k| (0..self.nc).fold(c64::new(y.re[k], y.im[k]), |a, i| a + self.w1.get(k, i) * f[i]))
            .collect()
    }

    /// Bundle rows from [`FohModal::state_row`] for evaluation on the fused step.
    pub fn output_rows(&self, rows: &[Vec<c64>]) -> OutputRows {
        let (n, nc) = (self.n_states(), self.nc);
        let mut a = SplitMat::zeros(rows.len(), n);
        let mut af = vec![0.0; rows.len() * nc];
        for (r, row) in rows.iter().enumerate() {
            for k in 0..n {
                a.set(r, k, row[k]);
            }
            for i in 0..nc {
                af[r * nc + i] = (0..n).map(|k| (row[k] * self.w1.get(k, i)).re).sum();
            }
        }
        OutputRows { a, af, nc }
    }
}

/// Keep one member of each conjugate pair (Im λ > 0) and the real eigenvalues, skipping the
/// indices in `exclude`: the kept indices and their weights (2 for a pair, 1 for a real root).
fn keep_upper_half(values: &[c64], exclude: &[usize]) -> Result<(Vec<usize>, Vec<f64>), ContactError> {
    let is_real = |z: c64| z.im.abs() <= 1e-14 * z.norm();
    let (mut kept, mut weight, mut n_neg) = (Vec::new(), Vec::new(), 0usize);
    for (k, z) in values.iter().enumerate() {
        if exclude.contains(&k) {
            continue;
        }
        if is_real(*z) {
            kept.push(k);
            weight.push(1.0);
        } else if z.im > 0.0 {
            kept.push(k);
            weight.push(2.0);
        } else {
            n_neg += 1;
        }
    }
    if n_neg != weight.iter().filter(|w| **w == 2.0).count() {
        return Err(ContactError::Numerical("the eigenvalues of the real state matrix are not in conjugate pairs".into()));
    }
    Ok((kept, weight))
}

/// `Re(a · z)`.
#[inline]
pub fn re_dot(a: &[c64], z: &[c64]) -> f64 {
    a.iter().zip(z).map(|(a, z)| a.re * z.re - a.im * z.im).sum()
}

/// The hot loops, written so that they vectorise, and compiled twice on x86-64: for the
/// baseline and for AVX2 with fused multiply-adds (chosen at run time). The partial sums are
/// explicit (four lanes, the real and imaginary products in their own sums) and every product
/// is accumulated by a fused multiply-add (`f64::mul_add`, one rounding), so both versions do
/// the same operations in the same order and give bit-identical results on any machine.
mod kernels {
    use super::SplitMat;

    const LANES: usize = 4;

    /// `Re(a · y) = Σ a_r y_r − Σ a_i y_i`, each sum in four lanes of fused multiply-adds, the
    /// lanes' differences summed in order at the end: the sum every kernel reproduces to the
    /// bit (the tests' oracle).
    #[inline(always)]
    pub fn re_dot_body(ar: &[f64], ai: &[f64], yr: &[f64], yi: &[f64]) -> f64 {
        let n = ar.len().min(ai.len()).min(yr.len()).min(yi.len());
        let (ar, ai, yr, yi) = (&ar[..n], &ai[..n], &yr[..n], &yi[..n]);
        let (mut p, mut q) = ([0.0f64; LANES], [0.0f64; LANES]);
        let (mut car, mut cai, mut cyr, mut cyi) = (ar.chunks_exact(LANES), ai.chunks_exact(LANES), yr.chunks_exact(LANES), yi.chunks_exact(LANES));
        for (((a, b), c), d) in (&mut car).zip(&mut cai).zip(&mut cyr).zip(&mut cyi) {
            for l in 0..LANES {
                p[l] = a[l].mul_add(c[l], p[l]);
                q[l] = b[l].mul_add(d[l], q[l]);
            }
        }
        let (mut s, mut t) = (0.0f64, 0.0f64);
        for (((a, b), c), d) in car.remainder().iter().zip(cai.remainder()).zip(cyr.remainder()).zip(cyi.remainder()) {
            s = a.mul_add(*c, s);
            t = b.mul_add(*d, t);
        }
        lanes_total(p, q, s, t)
    }

    /// The lanes' differences in order, then the remainder's: how every kernel ends its sum.
    #[inline(always)]
    fn lanes_total(p: [f64; LANES], q: [f64; LANES], s: f64, t: f64) -> f64 {
        let mut total = 0.0;
        for l in 0..LANES {
            total += p[l] - q[l];
        }
        total + (s - t)
    }

    /// `out[i] = Re(a_i · y)` for the rows `i` in `rows`.
    #[inline(always)]
    fn rows_re_dot_body(a: &SplitMat, rows: &[usize], yr: &[f64], yi: &[f64], out: &mut [f64]) {
        for &i in rows {
            let (ar, ai) = a.row(i);
            out[i] = re_dot_body(ar, ai, yr, yi);
        }
    }

    #[inline(always)]
    fn mat_re_dot_body(a: &SplitMat, yr: &[f64], yi: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(a.rows) {
            let (ar, ai) = a.row(i);
            *o = re_dot_body(ar, ai, yr, yi);
        }
    }

    /// [`re_dot_body`] of four rows of `a` at once with AVX2 and FMA: `y` is loaded once for
    /// the four, and each row's sums run in the same lanes and order as alone (the same bits:
    /// each lane accumulates `a·c` and `b·d` by fused multiply-adds, the lanes combined in order
    /// at the end).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn re_dot4_avx2(a: &SplitMat, idx: [usize; 4], yr: &[f64], yi: &[f64]) -> [f64; 4] {
        use std::arch::x86_64::*;
        let c = a.cols;
        let n = c.min(yr.len()).min(yi.len());
        for &i in &idx {
            assert!(i < a.rows && (i + 1) * c <= a.re.len() && (i + 1) * c <= a.im.len(), "re_dot4: row {i} out of range");
        }
        let full = n / LANES * LANES;
        let pr = idx.map(|i| a.re.as_ptr().add(i * c));
        let pi = idx.map(|i| a.im.as_ptr().add(i * c));
        let (py, pz) = (yr.as_ptr(), yi.as_ptr());
        let mut p = [_mm256_setzero_pd(); 4];
        let mut q = [_mm256_setzero_pd(); 4];
        let mut k = 0;
        while k < full {
            let cy = _mm256_loadu_pd(py.add(k));
            let dz = _mm256_loadu_pd(pz.add(k));
            for r in 0..4 {
                p[r] = _mm256_fmadd_pd(_mm256_loadu_pd(pr[r].add(k)), cy, p[r]);
                q[r] = _mm256_fmadd_pd(_mm256_loadu_pd(pi[r].add(k)), dz, q[r]);
            }
            k += LANES;
        }
        let mut out = [0.0; 4];
        for r in 0..4 {
            let (mut pl, mut ql) = ([0.0f64; LANES], [0.0f64; LANES]);
            _mm256_storeu_pd(pl.as_mut_ptr(), p[r]);
            _mm256_storeu_pd(ql.as_mut_ptr(), q[r]);
            let (mut s, mut t) = (0.0f64, 0.0f64);
            for j in full..n {
                s = (*pr[r].add(j)).mul_add(yr[j], s);
                t = (*pi[r].add(j)).mul_add(yi[j], t);
            }
            out[r] = lanes_total(pl, ql, s, t);
        }
        out
    }

    #[inline(always)]
    fn advance_body(er: &[f64], ei: &[f64], w: &SplitMat, f: &[f64], yr: &mut [f64], yi: &mut [f64]) {
        let n = w.cols;
        let (er, ei, yr, yi) = (&er[..n], &ei[..n], &mut yr[..n], &mut yi[..n]);
        for (((a, b), c), d) in yr.iter_mut().zip(yi.iter_mut()).zip(er).zip(ei) {
            let (x, y) = (*a, *b);
            *a = c.mul_add(x, -(d * y));
            *b = c.mul_add(y, d * x);
        }
        for (i, &fi) in f.iter().enumerate() {
            if fi != 0.0 {
                let (wr, wi) = (&w.re[i * n..(i + 1) * n], &w.im[i * n..(i + 1) * n]);
                for (y, w) in yr.iter_mut().zip(wr) {
                    *y = w.mul_add(fi, *y);
                }
                for (y, w) in yi.iter_mut().zip(wi) {
                    *y = w.mul_add(fi, *y);
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn mat_re_dot_avx2(a: &SplitMat, yr: &[f64], yi: &[f64], out: &mut [f64]) {
        picked_re_dot_avx2(a, a.rows.min(out.len()), |k| k, yr, yi, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn rows_re_dot_avx2(a: &SplitMat, rows: &[usize], yr: &[f64], yi: &[f64], out: &mut [f64]) {
        picked_re_dot_avx2(a, rows.len(), |k| rows[k], yr, yi, out)
    }

    /// `out[i] = Re(a_i · y)` for the rows `i = row(k)`, `k < count`: four at a time by
    /// [`re_dot4_avx2`], a rest of two or three rows padded to four, a single row alone.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn picked_re_dot_avx2(a: &SplitMat, count: usize, row: impl Fn(usize) -> usize, yr: &[f64], yi: &[f64], out: &mut [f64]) {
        let mut k = 0;
        while k + 4 <= count {
            let idx = [row(k), row(k + 1), row(k + 2), row(k + 3)];
            let v = re_dot4_avx2(a, idx, yr, yi);
            for (i, v) in idx.into_iter().zip(v) {
                out[i] = v;
            }
            k += 4;
        }
        match count - k {
            0 => {}
            1 => {
                let i = row(k);
                let (ar, ai) = a.row(i);
                out[i] = re_dot_body(ar, ai, yr, yi);
            }
            rest => {
                // Two or three rows: the four-row kernel with the last row repeated (each row's
                // lanes are its own, so the same bits), cheaper than two or three single rows.
                let last = row(count - 1);
                let idx = [row(k), row(k + 1), if rest == 3 { row(k + 2) } else { last }, last];
                let v = re_dot4_avx2(a, idx, yr, yi);
                for (i, v) in idx.into_iter().zip(v).take(rest) {
                    out[i] = v;
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn advance_avx2(er: &[f64], ei: &[f64], w: &SplitMat, f: &[f64], yr: &mut [f64], yi: &mut [f64]) {
        advance_body(er, ei, w, f, yr, yi)
    }

    #[cfg(target_arch = "x86_64")]
    use crate::cpu::has_avx2_fma;

    /// `out[i] = Re(a_i · y)` for every row of `a`.
    pub fn mat_re_dot(a: &SplitMat, yr: &[f64], yi: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { mat_re_dot_avx2(a, yr, yi, out) };
        }
        mat_re_dot_body(a, yr, yi, out)
    }

    /// `out[i] = Re(a_i · y)` for the rows `i` in `rows` (the other entries untouched).
    pub fn rows_re_dot(a: &SplitMat, rows: &[usize], yr: &[f64], yi: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { rows_re_dot_avx2(a, rows, yr, yi, out) };
        }
        rows_re_dot_body(a, rows, yr, yi, out)
    }

    /// `y ← E ∘ y + Σ_i w_i f_i` (rows of `w` over the force index).
    pub fn advance(er: &[f64], ei: &[f64], w: &SplitMat, f: &[f64], yr: &mut [f64], yi: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { advance_avx2(er, ei, w, f, yr, yi) };
        }
        advance_body(er, ei, w, f, yr, yi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 13 × 21 matrix (21 = 5 full lanes of 4 and a remainder of 1) with entries of mixed
    /// signs and magnitudes, so that a sum in another order would round differently.
    fn sample() -> (SplitMat, Vec<f64>, Vec<f64>) {
        let (rows, cols) = (13, 21);
        let mut a = SplitMat::zeros(rows, cols);
        for i in 0..rows {
            for j in 0..cols {
                let x = ((i * 31 + j * 17) % 23) as f64 - 11.0;
                a.set(i, j, c64::new(x * 1.1e-3 + (j as f64).sin() * 1e5, (i as f64 + 0.3 * j as f64).cos() * 7.7e-2));
            }
        }
        // Large terms of both signs beside small ones: a sum in another order loses other bits.
        let yr: Vec<f64> = (0..cols).map(|j| if j % 2 == 1 { 1.0 + 0.37 * j as f64 } else if j % 4 == 0 { 1e16 } else { -1e16 * (1.0 + 1e-3 * j as f64) }).collect();
        let yi: Vec<f64> = (0..cols).map(|j| (j as f64 * 1.7).sin() * 10f64.powi(3 - j as i32 % 5)).collect();
        (a, yr, yi)
    }

    #[test]
    fn the_blocked_rows_give_each_row_s_own_sum_to_the_bit() {
        let (a, yr, yi) = sample();
        let one = |i: usize| {
            let (ar, ai) = a.row(i);
            kernels::re_dot_body(ar, ai, &yr, &yi)
        };
        // Every row, in blocks of four and a remainder (the matrix kernel).
        let mut all = vec![f64::NAN; a.rows];
        kernels::mat_re_dot(&a, &yr, &yi, &mut all);
        for (i, &got) in all.iter().enumerate() {
            assert_eq!(got.to_bits(), one(i).to_bits(), "mat_re_dot row {i}: got {got:e}, expected {:e}", one(i));
        }
        // Picked rows in any order (a reach's near points), the others untouched: a block of
        // four and a rest of three, two (padded to four) or one, and a rest alone.
        let picks: [&[usize]; 5] = [&[12, 0, 5, 6, 3, 9, 1], &[12, 0, 5, 6, 3, 9], &[12, 0, 5, 6, 3], &[7, 2], &[4, 11, 8]];
        for rows in picks {
            let mut out = vec![-1.0; a.rows];
            kernels::rows_re_dot(&a, rows, &yr, &yi, &mut out);
            for (i, &got) in out.iter().enumerate() {
                if rows.contains(&i) {
                    assert_eq!(got.to_bits(), one(i).to_bits(), "rows_re_dot {rows:?} row {i}: got {got:e}, expected {:e}", one(i));
                } else {
                    assert_eq!(got, -1.0, "rows_re_dot {rows:?} wrote row {i}, which was not picked");
                }
            }
        }
        // And the single-row sum is the plain Σ Re(a_j y_j) up to round-off.
        for i in 0..a.rows {
            let (ar, ai) = a.row(i);
            let plain: f64 = (0..a.cols).map(|j| ar[j] * yr[j] - ai[j] * yi[j]).sum();
            let scale: f64 = (0..a.cols).map(|j| (ar[j] * yr[j]).abs() + (ai[j] * yi[j]).abs()).sum();
            assert!((one(i) - plain).abs() <= 1e-14 * scale, "row {i}: got {:e}, plain sum {plain:e}", one(i));
        }
    }
}
