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
}

/// Damping and stiffness of Eq. 25 at one speed: `η̈ + C η̇ + K η = Φᵀ f`.
#[derive(Debug, Clone)]
pub struct ModalMatrices {
    /// C = 2ΩP₁ + D.
    pub C: Mat<f64>,
    /// K = V + Ω²S₂ + Ω D P₁.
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
        })
    }

    /// Number of modes m.
    pub fn m(&self) -> usize {
        self.omega_k.len()
    }

    /// C(Ω) and K(Ω).
    pub fn matrices(&self, omega: f64) -> ModalMatrices {
        let m = self.m();
        let (p1, s2, d) = (&self.ops.P1, &self.ops.S2, &self.damping_diag);
        let c = Mat::from_fn(m, m, |i, j| 2.0 * omega * p1[(i, j)] + if i == j { d[i] } else { 0.0 });
        let k = Mat::from_fn(m, m, |i, j| {
            let v = if i == j { self.omega_k[i] * self.omega_k[i] } else { 0.0 };
            v + omega * omega * s2[(i, j)] + omega * d[i] * p1[(i, j)]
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

    /// Eigenvalues and eigenvectors of A(Ω).
    pub fn eigen(&self, omega: f64) -> Result<StateEigen, RotationError> {
        let a = self.state_matrix(omega);
        let e = a.eigen().map_err(|_| RotationError::Eigen { omega_rad_per_s: omega })?;
        let n = a.nrows();
        let values: Vec<c64> = (0..n).map(|i| e.S()[i]).collect();
        if values.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        Ok(StateEigen { values, vectors: e.U().to_owned() })
    }

    /// Eigenvalues of A(Ω) only.
    pub fn eigenvalues(&self, omega: f64) -> Result<Vec<c64>, RotationError> {
        let a = self.state_matrix(omega);
        let v = a.eigenvalues().map_err(|_| RotationError::Eigen { omega_rad_per_s: omega })?;
        if v.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(RotationError::Eigen { omega_rad_per_s: omega });
        }
        Ok(v)
    }
}
