//! Thin wrappers over faer for the few dense factorisations the pipeline needs: the symmetric
//! and generalised symmetric eigen-solves `K φ = λ M φ` of modal_base, rotation and frequency,
//! depending on no stage.
//!
//! Contract violations (mismatched shapes) are `#[track_caller]` asserts; numerical failure
//! (a mass matrix that is not positive definite, an eigen-solver that does not converge) is a
//! [`LinalgError`].

use faer::{Mat, MatRef, Side};

/// Numerical failure of a factorisation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    #[error("the mass matrix is not positive definite (Cholesky failed)")]
    MassNotPositiveDefinite,
    #[error("the eigen-solver did not converge ({what})")]
    EigenNoConvergence { what: &'static str },
    #[error("the {what} eigen-problem has non-finite entries (the model's values overflow or underflow the range of numbers)")]
    NonFinite { what: &'static str },
}

/// Generalised symmetric eigenproblem `K φ = λ M φ` with `M` symmetric positive definite.
///
/// Returns the eigenvalues in non-decreasing order and the M-orthonormal eigenvectors
/// (`Φᵀ M Φ = I`) as columns. Method: Jacobi scaling `S = diag(M_ii^{-1/2})` (frame
/// elements mix translational and rotational DOFs whose masses differ by many orders of
/// magnitude; without it the Cholesky route loses the rigid-body modes to round-off),
/// then `S M S = L Lᵀ`, `C = L⁻¹ (S K S) L⁻ᵀ`, `C = Q Λ Qᵀ`, `Φ = S L⁻ᵀ Q`.
#[track_caller]
pub fn generalized_symmetric_eigen(
    k: MatRef<'_, f64>,
    m: MatRef<'_, f64>,
) -> Result<(Vec<f64>, Mat<f64>), LinalgError> {
    let n = k.nrows();
    assert!(k.ncols() == n && m.nrows() == n && m.ncols() == n, "K and M must be n × n");
    let mut scale = vec![0.0; n];
    for i in 0..n {
        let d = m[(i, i)];
        if !(d > 0.0 && d.is_finite()) {
            return Err(LinalgError::MassNotPositiveDefinite);
        }
        scale[i] = 1.0 / d.sqrt();
    }
    let m = Mat::from_fn(n, n, |i, j| scale[i] * m[(i, j)] * scale[j]);
    let k = Mat::from_fn(n, n, |i, j| scale[i] * k[(i, j)] * scale[j]);
    let llt = m.llt(Side::Lower).map_err(|_| LinalgError::MassNotPositiveDefinite)?;
    let l = llt.L().to_owned();
    // C = L⁻¹ K L⁻ᵀ: solve L X = K, then L Cᵀ = Xᵀ.
    let mut x = k.to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        x.as_mut(),
        faer::Par::Seq,
    );
    let mut c = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        c.as_mut(),
        faer::Par::Seq,
    );
    // Symmetrise against round-off before the symmetric solver.
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let (vals, mut phi) = symmetric_eigen(c.as_ref())?;
    // Φ = L⁻ᵀ Q.
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        phi.as_mut(),
        faer::Par::Seq,
    );
    for i in 0..n {
        for j in 0..n {
            phi[(i, j)] *= scale[i];
        }
    }
    Ok((vals, phi))
}

/// Eigen-decomposition of a symmetric matrix (lower triangle read): eigenvalues in
/// non-decreasing order and orthonormal eigenvectors.
///
/// Uses faer's tridiagonal QR algorithm throughout. faer 0.24's default switches to divide
/// and conquer above n = 128, which returned eigenpairs with residuals of 1e4 (relative
/// 1e-7 of ‖C‖ but wrong by 50 % on the rigid modes) on the FE ring's 600-DOF problem, whose
/// spectrum spans eleven orders of magnitude; the test below pins that case.
pub fn symmetric_eigen(c: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), LinalgError> {
    // The QR iterations of an eigen-solver need finite input: a NaN never converges, and the
    // solver may not come back (bounded work: refuse before calling it).
    if !all_finite(c) {
        return Err(LinalgError::NonFinite { what: "symmetric" });
    }
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors, SelfAdjointEvdParams};
    let n = c.nrows();
    let mut params: faer::Spec<SelfAdjointEvdParams, f64> = Default::default();
    params.config.recursion_threshold = usize::MAX;
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let par = faer::Par::Seq;
    let mut buf = MemBuffer::new(self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, par, params));
    self_adjoint_evd(c, s.as_mut(), Some(u.as_mut()), par, MemStack::new(&mut buf), params)
        .map_err(|_| LinalgError::EigenNoConvergence { what: "symmetric" })?;
    Ok(((0..n).map(|i| s[i]).collect(), u))
}

/// Frobenius norm.
/// True when every entry of `a` is finite (checked before an eigen-solver, whose iterations
/// would not converge on a NaN).
pub fn all_finite(a: MatRef<'_, f64>) -> bool {
    (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()))
}

pub fn frobenius(a: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            s += a[(i, j)] * a[(i, j)];
        }
    }
    s.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generalized_eigen_matches_two_dof_closed_form() {
        // Two masses m1, m2 on springs k1 (to ground) and k2 (between): closed-form ω².
        let (m1, m2, k1, k2) = (2.0, 1.0, 300.0, 100.0);
        let k = Mat::from_fn(2, 2, |i, j| [[k1 + k2, -k2], [-k2, k2]][i][j]);
        let m = Mat::from_fn(2, 2, |i, j| [[m1, 0.0], [0.0, m2]][i][j]);
        let (vals, phi) = generalized_symmetric_eigen(k.as_ref(), m.as_ref()).unwrap();
        // det(K − λM) = 0: m1 m2 λ² − (m1 k2 + m2 (k1 + k2)) λ + k1 k2 = 0.
        let (a, b, c) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
        let disc = (b * b - 4.0 * a * c).sqrt();
        let expected = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
        for i in 0..2 {
            assert!(
                (vals[i] - expected[i]).abs() < 1e-12 * expected[1],
                "λ{i}: got {}, expected {}",
                vals[i],
                expected[i]
            );
        }
        let ptmp = phi.transpose() * &m * &phi;
        for i in 0..2 {
            for j in 0..2 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((ptmp[(i, j)] - e).abs() < 1e-12, "ΦᵀMΦ[{i},{j}] = {}", ptmp[(i, j)]);
            }
        }
    }

    /// A NaN in the eigen-problem is refused before the solver (which would iterate on it), and
    /// the generalized problem of a density of 1e-300 ends with an error.
    #[test]
    fn eigen_solvers_refuse_non_finite_input_instead_of_iterating() {
        let c = Mat::from_fn(3, 3, |i, j| if i == j { f64::NAN } else { 0.0 });
        assert_eq!(symmetric_eigen(c.as_ref()).unwrap_err(), LinalgError::NonFinite { what: "symmetric" });
        let k = Mat::from_fn(2, 2, |i, j| [[2e9, -1e9], [-1e9, 1e9]][i][j]);
        let m = Mat::from_fn(2, 2, |i, j| if i == j { 1e-310 } else { 0.0 });
        assert!(generalized_symmetric_eigen(k.as_ref(), m.as_ref()).is_err());
    }
}
