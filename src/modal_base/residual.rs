//! Residual (static) flexibility of chosen DOFs: the part of the static compliance that the
//! kept modes miss (DESIGN.md §3).
//!
//! For DOF rows `E` (each a weighted unit selection `w e_d`), the full static compliance is
//! `E K⁻¹ Eᵀ`; the kept modes give `Φ_E V⁻¹ Φ_Eᵀ` (`V = diag(ω_k²)`, mass-normalised Φ). The
//! residual
//!
//! `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ`
//!
//! is symmetric and positive semi-definite (it is `E K⁻¹ Eᵀ` restricted to the K-orthogonal
//! complement of the kept modes), and vanishes when every mode is kept. `K⁻¹ Eᵀ` comes from a
//! sparse Cholesky factorisation `K = L Lᵀ` of the stored stiffness (faer's supernodal
//! solver with an AMD ordering: [`StiffnessFactor`]); conjugate gradients with a Jacobi
//! preconditioner ([`cg_solve`]) is kept as the independent oracle.

use super::{CsrMatrix, ModalBase, ModalBaseError};
use faer::Mat;

/// Solve `K x = b` with Jacobi-preconditioned CG; returns (x, iterations) or the final relative
/// residual on failure.
pub fn cg_solve(k: &CsrMatrix, b: &[f64], tol: f64, max_iter: usize) -> Result<(Vec<f64>, usize), f64> {
    let n = b.len();
    let mut diag = vec![1.0; n];
    for i in 0..n {
        for p in k.indptr[i]..k.indptr[i + 1] {
            if k.indices[p] == i && k.data[p] > 0.0 {
                diag[i] = k.data[p];
            }
        }
    }
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    if bnorm == 0.0 {
        return Ok((vec![0.0; n], 0));
    }
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    for it in 1..=max_iter {
        let q = k.mul_vec(&p);
        let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
        if !(pq > 0.0) {
            return Err(f64::NAN); // K not positive definite on this Krylov space
        }
        let alpha = rz / pq;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        let rn = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rn <= tol * bnorm {
            return Ok((x, it));
        }
        for i in 0..n {
            z[i] = r[i] / diag[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    let rn = r.iter().map(|v| v * v).sum::<f64>().sqrt();
    Err(rn / bnorm)
}

/// How `K⁻¹ Eᵀ` is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// Sparse Cholesky of K (fast; the default).
    Cholesky,
    /// Jacobi-preconditioned CG per column, to a relative residual `tol` (the oracle).
    Cg { tol: f64, max_iter: usize },
}

/// A sparse Cholesky factorisation `K = L Lᵀ` of a symmetric positive definite stiffness
/// matrix (the lower triangle of the stored full matrix is read).
pub struct StiffnessFactor {
    n: usize,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl StiffnessFactor {
    /// Factorise `k`; the error says why (not square, not positive definite, out of memory).
    pub fn new(k: &CsrMatrix) -> Result<StiffnessFactor, String> {
        use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
        use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
        use faer::Side;
        let n = k.nrows;
        if k.ncols != n {
            return Err(format!("stiffness is {}×{}, not square", k.nrows, k.ncols));
        }
        // Full storage and symmetric: row i of the CSR is column i. Keep entries on and below
        // the diagonal, sorted, duplicates summed.
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(k.data.len() / 2 + n);
        let mut val = Vec::with_capacity(k.data.len() / 2 + n);
        col_ptr.push(0usize);
        let mut col: Vec<(usize, f64)> = Vec::new();
        for j in 0..n {
            col.clear();
            col.extend((k.indptr[j]..k.indptr[j + 1]).filter(|&p| k.indices[p] >= j).map(|p| (k.indices[p], k.data[p])));
            col.sort_by_key(|e| e.0);
            for &(i, v) in col.iter() {
                if row_idx.len() > col_ptr[j] && *row_idx.last().unwrap() == i {
                    *val.last_mut().unwrap() += v;
                } else {
                    row_idx.push(i);
                    val.push(v);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = SymbolicLlt::try_new(sym, Side::Lower).map_err(|e| format!("symbolic Cholesky: {e:?}"))?;
        let llt = Llt::try_new_with_symbolic(symbolic, SparseColMatRef::new(sym, &val), Side::Lower)
            .map_err(|e| format!("K is not positive definite (Cholesky failed: {e}); a model with rigid-body modes has no static compliance"))?;
        Ok(StiffnessFactor { n, llt })
    }

    /// Solve `K X = B` in place (B is n × c).
    pub fn solve_in_place(&self, b: faer::MatMut<'_, f64>) {
        use faer::linalg::solvers::SolveCore;
        assert_eq!(b.nrows(), self.n, "right-hand side has the wrong number of rows");
        self.llt.solve_in_place_with_conj(faer::Conj::No, b);
    }
}

/// The residual flexibility of a set of rows, with what it is made of.
#[derive(Debug, Clone)]
pub struct Residual {
    /// `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ`, rows × rows, m/N (symmetrised).
    pub residual: Mat<f64>,
    /// The full static compliance `E K⁻¹ Eᵀ`, m/N (symmetrised).
    pub full: Mat<f64>,
    /// The kept modes' part `Φ_E V⁻¹ Φ_Eᵀ`, m/N.
    pub modal: Mat<f64>,
    /// Wall time of the factorisation (0 for CG) and of the columns, s.
    pub factor_s: f64,
    pub columns_s: f64,
}

/// The full static compliance `E K⁻¹ Eᵀ` of the rows (each row a list of (DOF, weight)),
/// with the wall times of the factorisation and of the columns. Needs the stiffness matrix.
pub fn static_compliance(base: &ModalBase, rows: &[Vec<(usize, f64)>], solver: Solver) -> Result<(Mat<f64>, f64, f64), ModalBaseError> {
    let bad = |message: String| ModalBaseError::Invalid { name: base.name.clone(), message };
    let k = base.stiffness.as_ref().ok_or_else(|| bad("no stiffness matrix: residual flexibility needs K".into()))?;
    let n = base.n_dofs();
    if k.nrows != n || k.ncols != n {
        return Err(bad(format!("stiffness is {}×{}, expected {n}×{n}", k.nrows, k.ncols)));
    }
    let nr = rows.len();
    for (a, row) in rows.iter().enumerate() {
        if row.is_empty() || row.iter().any(|&(d, w)| d >= n || !w.is_finite()) {
            return Err(bad(format!("row {a}: empty, DOF out of range or non-finite weight")));
        }
    }
    let mut b = Mat::<f64>::zeros(n, nr);
    for (a, row) in rows.iter().enumerate() {
        for &(d, w) in row {
            b[(d, a)] += w;
        }
    }
    let t0 = std::time::Instant::now();
    let mut factor_s = 0.0;
    let x = match solver {
        Solver::Cholesky => {
            let f = StiffnessFactor::new(k).map_err(|m| bad(format!("stiffness: {m}")))?;
            factor_s = t0.elapsed().as_secs_f64();
            f.solve_in_place(b.as_mut());
            b
        }
        Solver::Cg { tol, max_iter } => {
            let mut x = Mat::<f64>::zeros(n, nr);
            for a in 0..nr {
                let col: Vec<f64> = (0..n).map(|i| b[(i, a)]).collect();
                let (sol, _) = cg_solve(k, &col, tol, max_iter).map_err(|res| {
                    bad(format!("CG on K x = Eᵀ e_{a} did not converge in {max_iter} iterations (relative residual {res:.1e})"))
                })?;
                for i in 0..n {
                    x[(i, a)] = sol[i];
                }
            }
            x
        }
    };
    let columns_s = t0.elapsed().as_secs_f64() - factor_s;
    let mut full = Mat::<f64>::zeros(nr, nr);
    for a in 0..nr {
        for (c, row) in rows.iter().enumerate() {
            full[(c, a)] = row.iter().map(|&(d, w)| w * x[(d, a)]).sum();
        }
    }
    // Symmetric up to round-off (Cholesky) or the solver tolerance (CG).
    let full = Mat::from_fn(nr, nr, |i, j| 0.5 * (full[(i, j)] + full[(j, i)]));
    if (0..nr).any(|i| !(full[(i, i)] > 0.0) || (0..nr).any(|j| !full[(i, j)].is_finite())) {
        return Err(bad("the static compliance E K⁻¹ Eᵀ is not positive (K singular or indefinite?)".into()));
    }
    Ok((full, factor_s, columns_s))
}

/// The residual flexibility `G_res` of the rows (each a list of (DOF, weight)) of `base`,
/// and the full static compliance beside it. Needs the stiffness matrix; rigid modes
/// (ω = 0) are left out of the modal part (K has no inverse on them anyway).
pub fn residual_flexibility(base: &ModalBase, rows: &[Vec<(usize, f64)>], solver: Solver) -> Result<Residual, ModalBaseError> {
    let (full, factor_s, columns_s) = static_compliance(base, rows, solver)?;
    let nr = rows.len();
    let m = base.n_modes();
    let phi_e = Mat::from_fn(nr, m, |i, q| rows[i].iter().map(|&(d, w)| w * base.phi[(d, q)]).sum::<f64>());
    let modal = Mat::from_fn(nr, nr, |i, j| {
        (0..m)
            .map(|q| {
                let w2 = base.omega_rad_per_s[q].powi(2);
                if w2 > 0.0 {
                    phi_e[(i, q)] * phi_e[(j, q)] / w2
                } else {
                    0.0
                }
            })
            .sum::<f64>()
    });
    Ok(Residual { residual: &full - &modal, full, modal, factor_s, columns_s })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal_base::ring_fe::{build, RingFeParams};
    use crate::modal_base::Damping;
    use faer::linalg::solvers::DenseSolveCore;

    #[test]
    fn residual_flexibility_matches_a_dense_solve_and_is_positive_semidefinite() {
        let base = build("ring", &RingFeParams::on_foundation(), Damping::None).unwrap();
        let kd = base.stiffness.as_ref().unwrap().to_dense();
        let kinv = kd.partial_piv_lu().inverse();
        // Radial-ish rows: u_y of three nodes near the bottom.
        let rows: Vec<usize> = [150usize, 151, 149].iter().map(|&node| 3 * node + 1).collect();
        let erows: Vec<Vec<(usize, f64)>> = rows.iter().map(|&r| vec![(r, 1.0)]).collect();
        let cg = residual_flexibility(&base, &erows, Solver::Cg { tol: 1e-12, max_iter: 20_000 }).unwrap();
        let ch = residual_flexibility(&base, &erows, Solver::Cholesky).unwrap();
        let (res, full) = (&cg.residual, &cg.full);
        for (i, &ri) in rows.iter().enumerate() {
            for (j, &rj) in rows.iter().enumerate() {
                let e = kinv[(ri, rj)];
                assert!((full[(i, j)] - e).abs() < 1e-8 * e.abs().max(1e-12), "K⁻¹[{ri},{rj}]: CG {:e}, LU {e:e}", full[(i, j)]);
            }
            assert!(res[(i, i)] > 0.0 && res[(i, i)] < full[(i, i)], "residual {:e} of full {:e}", res[(i, i)], full[(i, i)]);
            for j in 0..rows.len() {
                let (a, b) = (ch.full[(i, j)], full[(i, j)]);
                assert!((a - b).abs() < 1e-8 * full[(i, i)], "[{i},{j}]: Cholesky {a:e}, CG {b:e}");
                let (a, b) = (ch.residual[(i, j)], res[(i, j)]);
                assert!((a - b).abs() < 1e-8 * full[(i, i)], "G_res[{i},{j}]: Cholesky {a:e}, CG {b:e}");
            }
        }
        // With every mode kept the residual vanishes: build the complete modal sum from the
        // dense generalised eigenproblem.
        let md = base.mass.to_dense();
        let (vals, vecs) = crate::linalg::generalized_symmetric_eigen(kd.as_ref(), md.as_ref()).unwrap();
        for (i, &ri) in rows.iter().enumerate() {
            let modal: f64 = (0..vals.len()).map(|q| vecs[(ri, q)] * vecs[(ri, q)] / vals[q]).sum();
            assert!((modal - full[(i, i)]).abs() < 1e-8 * full[(i, i)], "complete modal sum {modal:e} vs K⁻¹ {:e}", full[(i, i)]);
        }
    }
}
