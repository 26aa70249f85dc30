//! Receptance of the rolling tyre (paper Eq. 27; DESIGN.md §5), two independent ways.
//!
//! With `η̈ + C η̇ + K η = Φᵀ f` (Eq. 25), `C = 2ΩP₁ + D`, `K = V + Ω²S₂ + ΩDP₁`, a harmonic
//! force `Re(F e^{iωt})` on the excitation probes gives the response `Re(H F e^{iωt})` on the
//! response probes with
//!
//! ```text
//! H(ω, Ω) = Φ_r Z(ω)⁻¹ Φ_cᵀ,        Z(ω) = −ω² I + iω C + K.
//! ```
//!
//! * [`DirectReceptance`] — a complex LU solve of the m × m system per frequency (the slow
//!   oracle, `O(m³)` per frequency).
//! * [`Poles`] → [`PoleResidue`] — one eigen-decomposition of the state matrix
//!   `A = [[0, I], [−K, −C]]`, `A V = V Λ`, left eigenvectors `W = V⁻¹` (rows `w_kᵀ`):
//!   `H(ω) = C_s (iωI − A)⁻¹ B = Σ_k (C_s v_k)(w_kᵀ B) / (iω − λ_k)`, `B = [0; Φ_cᵀ]`,
//!   `C_s = [Φ_r, 0]`; `O(2m · n_r · n_c)` per frequency. Needs A diagonalisable (every
//!   rigid mode damped or spun off zero); checked by residuals at construction.
//!
//! Both plan once per speed and sweep frequencies with rayon; every frequency is computed on
//! its own, sequentially inside (faer `Par::Seq`), so the result is bit-identical for any
//! number of threads.

use super::FrequencyError;
use crate::rotation::RotatingModel;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Which way to compute H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Complex solve per frequency.
    Direct,
    /// Pole–residue sum from one eigen-decomposition.
    #[default]
    Modal,
}

/// Real matrix → complex.
pub(crate) fn to_c64(a: MatRef<'_, f64>) -> Mat<c64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| c64::new(a[(i, j)], 0.0))
}

/// `H = Φ_r Z(ω)⁻¹ Φ_cᵀ` by a complex LU solve per frequency.
#[derive(Debug, Clone)]
pub struct DirectReceptance {
    pub omega_rad_per_s: f64,
    C: Mat<f64>,
    K: Mat<f64>,
    /// Φ_r (n_r × m), complex.
    out: Mat<c64>,
    /// Φ_cᵀ (m × n_c), complex.
    inp: Mat<c64>,
}

impl DirectReceptance {
    /// Plan for spin `omega` (rad/s) between response rows `phi_r` (n_r × m) and excitation
    /// rows `phi_c` (n_c × m).
    #[track_caller]
    pub fn new(model: &RotatingModel, omega: f64, phi_r: MatRef<'_, f64>, phi_c: MatRef<'_, f64>) -> DirectReceptance {
        let m = model.m();
        assert!(phi_r.ncols() == m && phi_c.ncols() == m, "probe rows must have one column per mode");
        let mm = model.matrices(omega);
        DirectReceptance { omega_rad_per_s: omega, C: mm.C, K: mm.K, out: to_c64(phi_r), inp: to_c64(phi_c.transpose()) }
    }

    pub fn n_out(&self) -> usize {
        self.out.nrows()
    }
    pub fn n_in(&self) -> usize {
        self.inp.ncols()
    }

    /// Modal response `X = Z(ω)⁻¹ Φ_cᵀ` (m × n_c) at angular frequency `w` (rad/s).
    pub fn modal_response(&self, w: f64) -> Result<Mat<c64>, FrequencyError> {
        let m = self.K.nrows();
        let mut z = Mat::from_fn(m, m, |i, j| {
            let diag = if i == j { -w * w } else { 0.0 };
            c64::new(self.K[(i, j)] + diag, w * self.C[(i, j)])
        });
        let mut fwd = vec![0usize; m];
        let mut bwd = vec![0usize; m];
        let mut mem = MemBuffer::new(
            factor::lu_in_place_scratch::<usize, c64>(m, m, Par::Seq, Default::default())
                .or(solve::solve_in_place_scratch::<usize, c64>(m, self.inp.ncols(), Par::Seq)),
        );
        let (_, perm) =
            factor::lu_in_place(z.as_mut(), &mut fwd, &mut bwd, Par::Seq, MemStack::new(&mut mem), Default::default());
        let mut x = self.inp.clone();
        solve::solve_in_place(z.as_ref(), z.as_ref(), perm, x.as_mut(), Par::Seq, MemStack::new(&mut mem));
        let singular = || FrequencyError::Singular {
            frequency_hz: crate::units::rad_per_s_to_hz(w),
            omega_rad_per_s: self.omega_rad_per_s,
        };
        for i in 0..m {
            if z[(i, i)] == c64::new(0.0, 0.0) {
                return Err(singular());
            }
        }
        for j in 0..x.ncols() {
            for i in 0..m {
                if !(x[(i, j)].re.is_finite() && x[(i, j)].im.is_finite()) {
                    return Err(singular());
                }
            }
        }
        Ok(x)
    }

    /// H at angular frequency `w` (rad/s): n_r × n_c.
    pub fn eval(&self, w: f64) -> Result<Mat<c64>, FrequencyError> {
        let x = self.modal_response(w)?;
        let mut h = Mat::<c64>::zeros(self.out.nrows(), x.ncols());
        matmul(h.as_mut(), Accum::Replace, self.out.as_ref(), x.as_ref(), c64::new(1.0, 0.0), Par::Seq);
        Ok(h)
    }

    /// H at every angular frequency of `w` (rad/s), in parallel.
    pub fn sweep(&self, w: &[f64]) -> Result<Vec<Mat<c64>>, FrequencyError> {
        w.par_iter()
            .map(|&w| {
                crate::interrupt::checkpoint("frequency");
                self.eval(w)
            })
            .collect()
    }
}

/// Eigen-decomposition of the state matrix at one speed: `A V = V Λ`, `W = V⁻¹`.
///
/// Everything the contact stage needs to discretise the modal state space exactly: in the
/// coordinates `z = W x` the modes decouple, `ż_k = λ_k z_k + (W B)_k f`, and `x = V z`.
#[derive(Debug, Clone)]
pub struct Poles {
    pub omega_rad_per_s: f64,
    /// Number of modes m (the state has 2m entries).
    pub m: usize,
    /// Eigenvalues λ_k of A, 1/s (conjugate pairs for an underdamped tyre).
    pub lambda: Vec<c64>,
    /// Right eigenvectors V (2m × 2m, columns).
    pub right: Mat<c64>,
    /// Left eigenvectors W = V⁻¹ (2m × 2m, rows).
    pub left: Mat<c64>,
    /// ‖A' V' − V' Λ‖_F / (‖A'‖_F ‖V'‖_F) of the balanced A' = T A T⁻¹.
    pub eigen_residual: f64,
    /// ‖W' V' − I‖_F / √(2m) of the balanced decomposition.
    pub inverse_residual: f64,
}

impl Poles {
    /// Decompose A(Ω). Fails with [`FrequencyError::Defective`] if A is not diagonalisable to
    /// working accuracy (residuals above `1e-8`).
    pub fn new(model: &RotatingModel, omega: f64) -> Result<Poles, FrequencyError> {
        // Balance first: A spans ω_k from ~10³ to ~10⁴ rad/s, so ‖A‖ ~ ω_max² and the low modes'
        // eigenvectors would carry errors of order ε ω_max²/ω_k². With T = diag(s, 1),
        // s_k = ω_k (floored for rigid modes), A' = T A T⁻¹ = [[0, S], [−K S⁻¹, −C]] has all
        // blocks of order ω. Then V = T⁻¹ V', W = V'⁻¹ T.
        let m = model.m();
        let sc = model.balance();
        let n = 2 * m;
        let a = model.balanced_state_matrix(omega);
        let err = || FrequencyError::Rotation(crate::rotation::RotationError::Eigen { omega_rad_per_s: omega });
        if !crate::linalg::all_finite(a.as_ref()) {
            return Err(err());
        }
        let e = a.eigen().map_err(|_| err())?;
        let values: Vec<c64> = (0..n).map(|i| e.S()[i]).collect();
        if values.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(err());
        }
        let ac = to_c64(a.as_ref());
        let (values, vb) = refine_clusters(&ac, values, e.U().to_owned());
        let av = &ac * &vb;
        let (mut num, mut an, mut vn) = (0.0, 0.0, 0.0);
        for j in 0..n {
            for i in 0..n {
                num += (av[(i, j)] - vb[(i, j)] * values[j]).norm_sqr();
                an += ac[(i, j)].norm_sqr();
                vn += vb[(i, j)].norm_sqr();
            }
        }
        let eigen_residual = num.sqrt() / (an.sqrt() * vn.sqrt()).max(f64::MIN_POSITIVE);
        let wb = faer::linalg::solvers::DenseSolveCore::inverse(&vb.partial_piv_lu());
        let wv = &wb * &vb;
        let mut inv = 0.0;
        for j in 0..n {
            for i in 0..n {
                let d = if i == j { c64::new(1.0, 0.0) } else { c64::new(0.0, 0.0) };
                let x = wv[(i, j)] - d;
                inv += if x.re.is_finite() && x.im.is_finite() { x.norm_sqr() } else { f64::INFINITY };
            }
        }
        let inverse_residual = inv.sqrt() / (n as f64).sqrt();
        if !(eigen_residual <= 1e-8 && inverse_residual <= 1e-8) {
            return Err(FrequencyError::Defective { omega_rad_per_s: omega, residual: eigen_residual, inverse_residual });
        }
        let t = |i: usize| if i < m { sc[i] } else { 1.0 };
        let right = Mat::from_fn(n, n, |i, j| vb[(i, j)] / t(i));
        let left = Mat::from_fn(n, n, |i, j| wb[(i, j)] * t(j));
        Ok(Poles { omega_rad_per_s: omega, m, lambda: values, right, left, eigen_residual, inverse_residual })
    }

    /// Slowest decay rate min_k(−Re λ_k), 1/s.
    pub fn slowest_decay_per_s(&self) -> f64 {
        self.lambda.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min)
    }

    /// Project on response rows `phi_r` (n_r × m) and excitation rows `phi_c` (n_c × m):
    /// output weights `Φ_r V_top` (n_r × 2m) and input weights `W_right Φ_cᵀ` (2m × n_c).
    #[track_caller]
    pub fn project(&self, phi_r: MatRef<'_, f64>, phi_c: MatRef<'_, f64>) -> PoleResidue {
        let m = self.m;
        assert!(phi_r.ncols() == m && phi_c.ncols() == m, "probe rows must have one column per mode");
        let out = &to_c64(phi_r) * self.right.as_ref().subrows(0, m);
        let inp = self.left.as_ref().subcols(m, m) * &to_c64(phi_c.transpose());
        PoleResidue { omega_rad_per_s: self.omega_rad_per_s, lambda: self.lambda.clone(), out, inp }
    }
}

/// `H(ω) = Σ_k out_k inp_kᵀ / (iω − λ_k)` between fixed probes: the plan for many frequencies.
#[derive(Debug, Clone)]
pub struct PoleResidue {
    pub omega_rad_per_s: f64,
    pub lambda: Vec<c64>,
    /// C_s v_k as columns (n_r × 2m).
    pub out: Mat<c64>,
    /// w_kᵀ B as rows (2m × n_c).
    pub inp: Mat<c64>,
}

impl PoleResidue {
    pub fn n_out(&self) -> usize {
        self.out.nrows()
    }
    pub fn n_in(&self) -> usize {
        self.inp.ncols()
    }

    /// Residue matrix of pole k: `out_k inp_kᵀ` (n_r × n_c).
    pub fn residue(&self, k: usize) -> Mat<c64> {
        Mat::from_fn(self.n_out(), self.n_in(), |a, b| self.out[(a, k)] * self.inp[(k, b)])
    }

    /// H at angular frequency `w` (rad/s), into `h` (n_r × n_c), with caller-owned scratch
    /// `scratch` (2m × n_c).
    pub fn eval_into(&self, w: f64, h: &mut Mat<c64>, scratch: &mut Mat<c64>) {
        let iw = c64::new(0.0, w);
        for k in 0..self.lambda.len() {
            let d = c64::new(1.0, 0.0) / (iw - self.lambda[k]);
            for b in 0..self.inp.ncols() {
                scratch[(k, b)] = self.inp[(k, b)] * d;
            }
        }
        matmul(h.as_mut(), Accum::Replace, self.out.as_ref(), scratch.as_ref(), c64::new(1.0, 0.0), Par::Seq);
    }

    /// H at angular frequency `w` (rad/s).
    pub fn eval(&self, w: f64) -> Mat<c64> {
        let mut h = Mat::zeros(self.n_out(), self.n_in());
        let mut s = Mat::zeros(self.lambda.len(), self.n_in());
        self.eval_into(w, &mut h, &mut s);
        h
    }

    /// H at every angular frequency of `w` (rad/s), in parallel (one scratch per task).
    pub fn sweep(&self, w: &[f64]) -> Vec<Mat<c64>> {
        w.par_iter()
            .map_init(
                || Mat::zeros(self.lambda.len(), self.n_in()),
                |s, &w| {
                    crate::interrupt::checkpoint("frequency");
                    let mut h = Mat::zeros(self.n_out(), self.n_in());
                    self.eval_into(w, &mut h, s);
                    h
                },
            )
            .collect()
    }

    /// First-order-hold discretisation with step `dt` (s): see [`Foh`].
    pub fn foh(&self, dt: f64) -> Foh {
        let mut e = Vec::with_capacity(self.lambda.len());
        let mut w0 = Vec::with_capacity(self.lambda.len());
        let mut w1 = Vec::with_capacity(self.lambda.len());
        for &l in &self.lambda {
            let (ek, a, b) = foh_weights(l, dt);
            e.push(ek);
            w0.push(a);
            w1.push(b);
        }
        Foh { dt_s: dt, e, w0, w1 }
    }
}

/// Exact first-order-hold step of the decoupled modes: for a force linear between samples,
/// `z_k(t_{n+1}) = e_k z_k(t_n) + w0_k (inp_kᵀ F_n) + w1_k (inp_kᵀ F_{n+1})`, and the response
/// `u_n = Re Σ_k out_k z_k(t_n)` (exact: no discretisation error).
#[derive(Debug, Clone)]
pub struct Foh {
    pub dt_s: f64,
    /// e^{λ_k Δt}.
    pub e: Vec<c64>,
    /// ∫₀^Δt e^{λ(Δt−s)} (1 − s/Δt) ds.
    pub w0: Vec<c64>,
    /// ∫₀^Δt e^{λ(Δt−s)} s/Δt ds = (e^{x} − 1 − x)/(λ² Δt), x = λΔt.
    pub w1: Vec<c64>,
}

/// `(e^x − 1)/x` and `(e^x − 1 − x)/x²`, accurate also for small |x|.
pub(crate) fn phi12(x: c64) -> (c64, c64) {
    if x.norm() < 0.1 {
        // Taylor series: Σ x^k/(k+1)! and Σ x^k/(k+2)!.
        let (mut p1, mut p2) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
        let mut term = c64::new(1.0, 0.0); // x^k / k!
        for k in 0..20 {
            p1 += term / (k as f64 + 1.0);
            p2 += term / ((k as f64 + 1.0) * (k as f64 + 2.0));
            term = term * x / (k as f64 + 1.0);
        }
        (p1, p2)
    } else {
        let e = x.exp();
        let one = c64::new(1.0, 0.0);
        ((e - one) / x, (e - one - x) / (x * x))
    }
}

/// `(e^{λΔt}, w0, w1)` of [`Foh`].
pub(crate) fn foh_weights(l: c64, dt: f64) -> (c64, c64, c64) {
    let x = l * dt;
    let (p1, p2) = phi12(x);
    let w1 = p2 * dt;
    let w0 = p1 * dt - w1;
    (x.exp(), w0, w1)
}

/// Column-wise relative eigen residuals `‖A v_j − λ_j v_j‖ / (max(|λ_j|, 1e-8‖A‖) ‖v_j‖)`.
fn column_residuals(a: &Mat<c64>, lambda: &[c64], v: &Mat<c64>) -> Vec<f64> {
    let n = a.nrows();
    let mut anorm = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            anorm += a[(i, j)].norm_sqr();
        }
    }
    let anorm = anorm.sqrt();
    let av = a * v;
    (0..n)
        .map(|j| {
            let (mut r, mut vn) = (0.0, 0.0);
            for i in 0..n {
                r += (av[(i, j)] - v[(i, j)] * lambda[j]).norm_sqr();
                vn += v[(i, j)].norm_sqr();
            }
            r.sqrt() / (lambda[j].norm().max(1e-8 * anorm) * vn.sqrt()).max(f64::MIN_POSITIVE)
        })
        .collect()
}

/// Refine inaccurate eigenvectors. faer's general eigen-solver returns accurate eigenvalues but
/// eigenvectors with errors ~1e-4 for the near-degenerate pairs of a symmetric ring at rest
/// (clusters of equal ω_k). For every cluster that holds a column with residual > 1e-11: two
/// steps of block inverse iteration with a shift next to the cluster, orthonormalisation, and
/// Rayleigh–Ritz on the cluster's subspace.
fn refine_clusters(a: &Mat<c64>, mut lambda: Vec<c64>, mut v: Mat<c64>) -> (Vec<c64>, Mat<c64>) {
    let n = a.nrows();
    let res = column_residuals(a, &lambda, &v);
    let mut done = vec![false; n];
    for j in 0..n {
        if done[j] || res[j] <= 1e-11 {
            continue;
        }
        let scale = lambda[j].norm().max(1.0);
        let cluster: Vec<usize> = (0..n).filter(|&i| (lambda[i] - lambda[j]).norm() <= 1e-6 * scale).collect();
        for &i in &cluster {
            done[i] = true;
        }
        let p = cluster.len();
        let mean = cluster.iter().fold(c64::new(0.0, 0.0), |s, &i| s + lambda[i]) / p as f64;
        let mu = mean + c64::new(1e-8 * scale * std::f64::consts::FRAC_1_SQRT_2, 1e-8 * scale * std::f64::consts::FRAC_1_SQRT_2);
        let shifted = Mat::from_fn(n, n, |r, c| a[(r, c)] - if r == c { mu } else { c64::new(0.0, 0.0) });
        let lu = shifted.partial_piv_lu();
        let mut y = Mat::from_fn(n, p, |r, c| v[(r, cluster[c])]);
        for _ in 0..2 {
            y = faer::linalg::solvers::Solve::solve(&lu, &y);
            orthonormalise(&mut y);
        }
        // Rayleigh–Ritz: G = Yᴴ A Y.
        let g = y.adjoint() * (a * &y);
        let gmean = (0..p).fold(c64::new(0.0, 0.0), |s, i| s + g[(i, i)]) / p as f64;
        let mut dev = 0.0f64;
        for c in 0..p {
            for r in 0..p {
                let d = if r == c { gmean } else { c64::new(0.0, 0.0) };
                dev = dev.max((g[(r, c)] - d).norm());
            }
        }
        let (vals, vecs) = if p == 1 || dev <= 1e-12 * gmean.norm().max(1.0) {
            // Numerically a multiple of the identity on the subspace: any orthonormal basis.
            ((0..p).map(|i| g[(i, i)]).collect::<Vec<_>>(), y.clone())
        } else {
            match g.eigen() {
                Ok(e) => ((0..p).map(|i| e.S()[i]).collect(), &y * e.U()),
                Err(_) => ((0..p).map(|i| g[(i, i)]).collect(), y.clone()),
            }
        };
        for (c, &col) in cluster.iter().enumerate() {
            lambda[col] = vals[c];
            for r in 0..n {
                v[(r, col)] = vecs[(r, c)];
            }
        }
    }
    (lambda, v)
}

/// Modified Gram–Schmidt on the columns (complex inner product).
fn orthonormalise(y: &mut Mat<c64>) {
    let (n, p) = (y.nrows(), y.ncols());
    for c in 0..p {
        for _ in 0..2 {
            for k in 0..c {
                let mut dot = c64::new(0.0, 0.0);
                for r in 0..n {
                    dot += y[(r, k)].conj() * y[(r, c)];
                }
                for r in 0..n {
                    let t = y[(r, k)] * dot;
                    y[(r, c)] -= t;
                }
            }
        }
        let nrm = (0..n).map(|r| y[(r, c)].norm_sqr()).sum::<f64>().sqrt();
        for r in 0..n {
            y[(r, c)] /= nrm;
        }
    }
}

/// The point admittance `Y(ω) = iω H(ω, Ω)` of one probe row (drive and response at the same
/// DOF, e.g. the tread centre line's radial DOF at the contact point), for each spin in `spins`
/// at the angular frequencies `w` (rad/s): one curve per spin, by the modal path
/// ([`Poles`] projected on the row).
pub fn point_admittance(model: &RotatingModel, row: MatRef<'_, f64>, spins: &[f64], w: &[f64]) -> Result<Vec<Vec<c64>>, FrequencyError> {
    spins
        .iter()
        .map(|&om| {
            let h = Poles::new(model, om)?.project(row, row).sweep(w);
            Ok(h.iter().zip(w).map(|(h, &wi)| c64::new(0.0, wi) * h[(0, 0)]).collect())
        })
        .collect()
}
