//! Residual (static) flexibility of chosen DOFs: the part of the static compliance that the
//! kept modes miss (DESIGN.md §3, issue 7 item 5).
//!
//! For DOF rows `E` (unit selections), the full static compliance is `E K⁻¹ Eᵀ`; the kept
//! modes give `Φ_E V⁻¹ Φ_Eᵀ` (`V = diag(ω_k²)`, mass-normalised Φ). The residual
//!
//! `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ`
//!
//! is symmetric and positive semi-definite (it is `E K⁻¹ Eᵀ` restricted to the K-orthogonal
//! complement of the kept modes), and vanishes when every mode is kept. `K⁻¹ e_i` comes from
//! conjugate gradients with a Jacobi preconditioner on the sparse stiffness matrix (no dense
//! factorisation of a 3D model); each column is checked to converge to a relative residual
//! `tol`, else the error names the row.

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

/// The residual flexibility `G_res` (rows × rows, m/N) of the DOF `rows` of `base`, and the
/// full static compliance `E K⁻¹ Eᵀ` beside it. Needs the stiffness matrix.
pub fn residual_flexibility(base: &ModalBase, rows: &[usize], tol: f64, max_iter: usize) -> Result<(Mat<f64>, Mat<f64>), ModalBaseError> {
    let bad = |message: String| ModalBaseError::Invalid { name: base.name.clone(), message };
    let k = base.stiffness.as_ref().ok_or_else(|| bad("no stiffness matrix: residual flexibility needs K".into()))?;
    let n = base.n_dofs();
    if k.nrows != n || k.ncols != n {
        return Err(bad(format!("stiffness is {}×{}, expected {n}×{n}", k.nrows, k.ncols)));
    }
    let nr = rows.len();
    let mut full = Mat::<f64>::zeros(nr, nr);
    for (a, &ra) in rows.iter().enumerate() {
        if ra >= n {
            return Err(bad(format!("row {ra} out of range")));
        }
        let mut b = vec![0.0; n];
        b[ra] = 1.0;
        let (x, _) = cg_solve(k, &b, tol, max_iter)
            .map_err(|res| bad(format!("CG on K e_{ra} did not converge in {max_iter} iterations (relative residual {res:.1e})")))?;
        for (c, &rc) in rows.iter().enumerate() {
            full[(c, a)] = x[rc];
        }
    }
    // Symmetrise the CG result (it is symmetric up to the solver tolerance).
    let full = Mat::from_fn(nr, nr, |i, j| 0.5 * (full[(i, j)] + full[(j, i)]));
    let modal = Mat::from_fn(nr, nr, |i, j| {
        (0..base.n_modes())
            .map(|q| {
                let w2 = base.omega_rad_per_s[q].powi(2);
                if w2 > 0.0 {
                    base.phi[(rows[i], q)] * base.phi[(rows[j], q)] / w2
                } else {
                    0.0
                }
            })
            .sum::<f64>()
    });
    Ok((&full - &modal, full))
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
        let (res, full) = residual_flexibility(&base, &rows, 1e-12, 20_000).unwrap();
        for (i, &ri) in rows.iter().enumerate() {
            for (j, &rj) in rows.iter().enumerate() {
                let e = kinv[(ri, rj)];
                assert!((full[(i, j)] - e).abs() < 1e-8 * e.abs().max(1e-12), "K⁻¹[{ri},{rj}]: CG {:e}, LU {e:e}", full[(i, j)]);
            }
            assert!(res[(i, i)] > 0.0 && res[(i, i)] < full[(i, i)], "residual {:e} of full {:e}", res[(i, i)], full[(i, i)]);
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
