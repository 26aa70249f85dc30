//! Speed-dependent matrices of Eq. 25 and the state-space form.

use super::{DerivativeMethod, Formulation, RotationError, RotationOperators};
use crate::modal_base::{Damping, ModalBase};
use faer::{c64, Mat};

/// The rotating modal model: everything needed to form A(Ω) at any speed by scaling.
#[derive(Debug, Clone)]
pub struct RotatingModel {
    /// ω_k of the non-rotating modes, rad/s.
    pub omega_k: Vec<f64>,
    /// Diagonal of D_mod, 1/s.
    pub damping_diag: Vec<f64>,
    pub ops: RotationOperators,
    pub rolling_radius_m: f64,
    /// Modal geometric stiffness of the centrifugal prestress per Ω², `Φᵀ K_G1 Φ` (m × m),
    /// when the base has it and it is on (the default; [`RotatingModel::with_prestress`]).
    pub prestress_kg1: Option<Mat<f64>>,
}

/// Damping and stiffness of Eq. 25 at one speed: `η̈ + C η̇ + K η = Φᵀ f`.
#[derive(Debug, Clone)]
pub struct ModalMatrices {
    /// C = 2ΩP₁ + D.
    pub C: Mat<f64>,
    /// K = V + Ω²(S₂ + K_G1) + Ω D P_d (P_d: the co-rotating rate's operator).
    pub K: Mat<f64>,
}

/// Eigen-decomposition of A(Ω): `A v_k = λ_k v_k`, vectors as columns (2m × 2m).
#[derive(Debug, Clone)]
pub struct StateEigen {
    pub values: Vec<c64>,
    pub vectors: Mat<c64>,
}

impl RotatingModel {
    /// Build the model from a modal base.
    pub fn new(
        base: &ModalBase,
        formulation: Formulation,
        damping: &Damping,
        method: DerivativeMethod,
    ) -> Result<RotatingModel, RotationError> {
        let ops = RotationOperators::new(base, formulation, method)?;
        Ok(RotatingModel {
            omega_k: base.omega_rad_per_s.clone(),
            damping_diag: damping.diagonal(&base.omega_rad_per_s),
            ops,
            rolling_radius_m: base.rolling_radius_m,
            prestress_kg1: base.prestress.as_ref().map(|p| p.kg1.clone()),
        })
    }

    /// Switch the centrifugal prestress off (`false`) or keep it (`true`, the default when the
    /// base has one).
    pub fn with_prestress(mut self, on: bool) -> RotatingModel {
        if !on {
            self.prestress_kg1 = None;
        }
        self
    }

    /// Ω² (S₂ + K_G1): the speed-dependent symmetric stiffness, entry (i, j) per Ω².
    fn spin_stiffness(&self, i: usize, j: usize) -> f64 {
        self.ops.S2[(i, j)] + self.prestress_kg1.as_ref().map_or(0.0, |k| k[(i, j)])
    }

    /// Number of modes m.
    pub fn m(&self) -> usize {
        self.omega_k.len()
    }

    /// C(Ω) and K(Ω).
    pub fn matrices(&self, omega: f64) -> ModalMatrices {
        let m = self.m();
        let (p1, pd, d) = (&self.ops.P1, &self.ops.P_d, &self.damping_diag);
        let c = Mat::from_fn(m, m, |i, j| 2.0 * omega * p1[(i, j)] + if i == j { d[i] } else { 0.0 });
        let k = Mat::from_fn(m, m, |i, j| {
            let v = if i == j { self.omega_k[i] * self.omega_k[i] } else { 0.0 };
            v + omega * omega * self.spin_stiffness(i, j) + omega * d[i] * pd[(i, j)]
        });
        ModalMatrices { C: c, K: k }
    }

    /// A(Ω) = [[0, I], [−K, −C]] (2m × 2m).
    pub fn state_matrix(&self, omega: f64) -> Mat<f64> {
        let m = self.m();
        let mm = self.matrices(omega);
        Mat::from_fn(2 * m, 2 * m, |i, j| match (i < m, j < m) {
            (true, true) => 0.0,
            (true, false) => {
                if j - m == i {
                    1.0
                } else {
                    0.0
                }
            }
            (false, true) => -mm.K[(i - m, j)],
            (false, false) => -mm.C[(i - m, j - m)],
        })
    }

    /// Per-mode scale `w_k` of the balanced state `y = [W η; η̇]`: ω_k, floored at
    /// 1e-3 of the largest (rigid modes).
    pub fn balance(&self) -> Vec<f64> {
        let wmax = self.omega_k.iter().cloned().fold(1.0, f64::max);
        self.omega_k.iter().map(|&w| w.max(1e-3 * wmax)).collect()
    }

    /// The balanced state matrix `A_b = T⁻¹ A T`, `T = diag(W⁻¹, I)`: `[[0, W], [−K W⁻¹, −C]]`.
    /// A(Ω) itself mixes entries of size 1 and ω_max² (1e8 and more), so an eigen-solver's
    /// backward error ε‖A‖ would put spurious real parts of ~1e-7 on undamped roots; balanced,
    /// ‖A_b‖ ≈ ω_max and the roots are accurate to ε ω_max.
    pub fn balanced_state_matrix(&self, omega: f64) -> Mat<f64> {
        let m = self.m();
        let mm = self.matrices(omega);
        let w = self.balance();
        Mat::from_fn(2 * m, 2 * m, |i, j| match (i < m, j < m) {
            (true, true) => 0.0,
            (true, false) => {
                if j - m == i {
                    w[i]
                } else {
                    0.0
                }
            }
            (false, true) => -mm.K[(i - m, j)] / w[j],
            (false, false) => -mm.C[(i - m, j - m)],
        })
    }

    /// Eigenvalues and eigenvectors of A(Ω) (computed on the balanced matrix; the vectors are
    /// returned for the state x = [η; η̇]).
    ///
    /// Where the modes do not couple (C(Ω) and K(Ω) diagonal: at rest, Ω = 0), each mode's
    /// 2 × 2 block is solved in closed form instead. The general solver is accurate there only
    /// to ~1e-6: a uniform ring's cos and sin modes are equal pairs at rest, and a
    /// non-symmetric solver's eigenvectors of a (nearly) repeated root are ill-determined.
    pub fn eigen(&self, omega: f64) -> Result<StateEigen, RotationError> {
        if let Some(e) = self.uncoupled_eigen(omega) {
            return Ok(e);
        }
        let a = self.balanced_state_matrix(omega);
        if !crate::linalg::all_finite(a.as_ref()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        let e = a.eigen().map_err(|_| RotationError::Eigen { omega_rad_per_s: omega })?;
        let n = a.nrows();
        let m = self.m();
        let values: Vec<c64> = (0..n).map(|i| e.S()[i]).collect();
        if values.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        let w = self.balance();
        let u = e.U();
        let vectors = Mat::from_fn(n, n, |i, j| if i < m { u[(i, j)] / w[i] } else { u[(i, j)] });
        Ok(StateEigen { values, vectors })
    }

    /// The eigen-decomposition mode by mode when C(Ω) and K(Ω) are exactly diagonal: the
    /// roots of `λ² + c_k λ + k_k = 0`, each with the state vector `[e_k; λ e_k]` scaled to
    /// unit norm in the balanced state (as the general solver's). `None` where modes couple,
    /// or a block is not finite.
    fn uncoupled_eigen(&self, omega: f64) -> Option<StateEigen> {
        let m = self.m();
        let mm = self.matrices(omega);
        let off_diagonal_zero = |a: &Mat<f64>| (0..m).all(|j| (0..m).all(|i| i == j || a[(i, j)] == 0.0));
        if !(off_diagonal_zero(&mm.C) && off_diagonal_zero(&mm.K)) {
            return None;
        }
        let w = self.balance();
        let mut values = Vec::with_capacity(2 * m);
        let mut vectors = Mat::<c64>::zeros(2 * m, 2 * m);
        for k in 0..m {
            let (c, kk) = (mm.C[(k, k)], mm.K[(k, k)]);
            if !(c.is_finite() && kk.is_finite()) {
                return None;
            }
            let disc = 0.25 * c * c - kk;
            let roots = if disc < 0.0 {
                let im = (-disc).sqrt();
                [c64::new(-0.5 * c, im), c64::new(-0.5 * c, -im)]
            } else {
                // Real roots, the larger in magnitude without cancellation, the other from
                // their product k_k.
                let big = -0.5 * c - (0.5 * c).signum() * disc.sqrt();
                let small = if big != 0.0 { kk / big } else { 0.0 };
                [c64::new(big, 0.0), c64::new(small, 0.0)]
            };
            for (r, lam) in roots.into_iter().enumerate() {
                let col = 2 * k + r;
                let norm = (w[k] * w[k] + lam.norm_sqr()).sqrt();
                vectors[(k, col)] = c64::new(1.0 / norm, 0.0);
                vectors[(m + k, col)] = lam / norm;
                values.push(lam);
            }
        }
        Some(StateEigen { values, vectors })
    }

    /// Eigenvalues of A(Ω) only (balanced, as [`RotatingModel::eigen`]).
    pub fn eigenvalues(&self, omega: f64) -> Result<Vec<c64>, RotationError> {
        let a = self.balanced_state_matrix(omega);
        if !crate::linalg::all_finite(a.as_ref()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        let v = a.eigenvalues().map_err(|_| RotationError::Eigen { omega_rad_per_s: omega })?;
        if v.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        Ok(v)
    }

    /// The first critical (standing-wave) spin |Ω_c|, rad/s: the smallest |Ω| at which the
    /// undamped stiffness `V + Ω²(S₂ + K_G1)` becomes singular, i.e. a backward-travelling
    /// branch reaches 0 Hz in the fixed frame (for radial ring modes, min ω_n/n). From the
    /// pencil `V x = μ (−S₂ − K_G1) x`: `Ω_c² = 1/ν_max` with ν the eigenvalues of
    /// `V^{-1/2}(−S₂ − K_G1)V^{-1/2}` over the elastic modes. Rigid modes (ω_k ≤ 1e-6 ω_max)
    /// are left out: on a free ring they are the translations, which S₂ and K_G1 leave alone,
    /// and the rotation, which the prestress keeps neutral. `None` when no elastic branch
    /// reaches 0 Hz (ν_max ≤ 1e-9 of the largest |ν|: round-off of a string-like cancellation).
    pub fn critical_spin_rad_per_s(&self) -> Option<f64> {
        let wmax = self.omega_k.iter().cloned().fold(0.0, f64::max);
        let elastic: Vec<usize> = (0..self.m()).filter(|&k| self.omega_k[k] > 1e-6 * wmax).collect();
        let me = elastic.len();
        if me == 0 {
            return None;
        }
        let q = Mat::from_fn(me, me, |a, b| {
            let (i, j) = (elastic[a], elastic[b]);
            -self.spin_stiffness(i, j) / (self.omega_k[i] * self.omega_k[j])
        });
        let (nu, _) = crate::linalg::symmetric_eigen(q.as_ref()).ok()?;
        let nu_max = nu.iter().cloned().fold(0.0, f64::max);
        let scale = nu.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        (nu_max > 1e-9 * scale).then(|| 1.0 / nu_max.sqrt())
    }

}
