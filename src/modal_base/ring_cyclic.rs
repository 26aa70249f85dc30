//! The lowest modes of a uniform FE ring by its cyclic symmetry, without the dense
//! 3n × 3n eigen-solve.
//!
//! A ring of `n` equal elements is unchanged by a rotation of 2π/n and by the reflection
//! θ → −θ. In each node's polar frame (`e_r`, `e_t`, `e_θ = ẑ`) its modes are then harmonic
//! in the node angle φ_j = 2πj/n: for each wavenumber `w` (0 ≤ w ≤ n/2) the two subspaces
//!
//! ```text
//! A(w) = span{ e_r cos wφ, e_t sin wφ, e_θ sin wφ },   B(w) = span{ e_r sin wφ, e_t cos wφ, e_θ cos wφ }
//! ```
//!
//! are invariant under K and M (the reflection keeps `u_r` even and `u_t`, `θ_z` odd about a
//! node). The Rayleigh–Ritz problem on each (3 × 3 at most) is therefore exact: its
//! eigenpairs are eigenpairs of the whole ring, with the M-orthonormality of the dense solve
//! (`Φᵀ M Φ = I`, since `Bᵀ M B` is the projected mass). The spaces together have the
//! dimension 3n, so every mode is found; for 0 < w < n/2, A and B give the two members of
//! a degenerate pair (the cos and the sin mode). At w = 0 and w = n/2 the zero sine
//! columns drop out.
//!
//! Cost: n/2 sparse products and small solves, against the dense solve's O((3n)³); for the
//! default 200 elements about 0.2 s become a few ms, and rings of thousands of elements
//! (which the dense solve could not take) come within reach. The dense solve stays the
//! oracle (tests below) and the path for a graded mesh, which has no such symmetry.

use super::CsrMatrix;
use crate::linalg::{generalized_symmetric_eigen, LinalgError};
use crate::units::TWO_PI;
use faer::Mat;

/// The `modes` lowest eigenvalues (non-decreasing) and M-orthonormal modes (columns) of the
/// uniform ring with node angles `theta` (θ_j = θ₀ + 2πj/n: the caller checks) and the
/// stiffness and mass `k`, `m` on the DOFs (u_x, u_y, θ_z) of each node.
pub fn lowest_modes(k: &CsrMatrix, m: &CsrMatrix, theta: &[f64], modes: usize) -> Result<(Vec<f64>, Mat<f64>), LinalgError> {
    let n = theta.len();
    let ndof = 3 * n;
    assert!(k.nrows == ndof && m.nrows == ndof && modes <= ndof, "ring_cyclic: K, M must be 3n × 3n");
    // Every eigenpair of every subspace: (λ, wavenumber, which subspace, its coefficients).
    let mut found: Vec<(f64, usize, bool, Vec<f64>)> = Vec::with_capacity(ndof);
    let trig = Trig::new(theta);
    for w in 0..=n / 2 {
        for sine_radial in [false, true] {
            let basis = subspace(&trig, w, sine_radial);
            if basis.ncols() == 0 {
                continue;
            }
            let kb = k.mul_mat(basis.as_ref());
            let mb = m.mul_mat(basis.as_ref());
            let kp = basis.transpose() * &kb;
            let mp = basis.transpose() * &mb;
            let d = basis.ncols();
            let sym = |a: &Mat<f64>| Mat::from_fn(d, d, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
            let (vals, vecs) = generalized_symmetric_eigen(sym(&kp).as_ref(), sym(&mp).as_ref())?;
            for (c, &lambda) in vals.iter().enumerate() {
                let coef: Vec<f64> = (0..d).map(|r| vecs[(r, c)]).collect();
                found.push((lambda, w, sine_radial, coef));
            }
        }
    }
    debug_assert_eq!(found.len(), ndof);
    // Lowest first; ties (the two members of a pair) keep the order found (A before B).
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let vals: Vec<f64> = found[..modes].iter().map(|f| f.0).collect();
    let mut phi = Mat::<f64>::zeros(ndof, modes);
    for (col, (_, w, sine_radial, coef)) in found[..modes].iter().enumerate() {
        let basis = subspace(&trig, *w, *sine_radial);
        for (r, &c) in coef.iter().enumerate() {
            for i in 0..ndof {
                phi[(i, col)] += basis[(i, r)] * c;
            }
        }
    }
    Ok((vals, phi))
}

/// The basis of A(w) (`sine_radial` false) or B(w) on the Cartesian DOFs, without the
/// columns that vanish at every node (the sines at w = 0 and w = n/2).
fn subspace(trig: &Trig, w: usize, sine_radial: bool) -> Mat<f64> {
    let n = trig.node_cos.len();
    // The harmonic of the phase 2π w j / n at node j, from the table of 2π k / n.
    let harmonic = |sine: bool, j: usize| if sine { trig.phase_sin[w * j % n] } else { trig.phase_cos[w * j % n] };
    // Per polar component (r, t, θ): whether it carries the sine.
    let sines = if sine_radial { [true, false, false] } else { [false, true, true] };
    let kept: Vec<usize> = (0..3).filter(|&c| (0..n).any(|j| harmonic(sines[c], j).abs() > 1e-12)).collect();
    let mut b = Mat::<f64>::zeros(3 * n, kept.len());
    for (col, &c) in kept.iter().enumerate() {
        for j in 0..n {
            let h = harmonic(sines[c], j);
            let (ct, st) = (trig.node_cos[j], trig.node_sin[j]);
            match c {
                0 => {
                    b[(3 * j, col)] = ct * h;
                    b[(3 * j + 1, col)] = st * h;
                }
                1 => {
                    b[(3 * j, col)] = -st * h;
                    b[(3 * j + 1, col)] = ct * h;
                }
                _ => b[(3 * j + 2, col)] = h,
            }
        }
    }
    b
}

/// The cosines and sines the bases are made of: of each node's angle (its polar frame) and
/// of the phases 2πk/n.
struct Trig {
    node_cos: Vec<f64>,
    node_sin: Vec<f64>,
    phase_cos: Vec<f64>,
    phase_sin: Vec<f64>,
}

impl Trig {
    fn new(theta: &[f64]) -> Trig {
        let n = theta.len();
        let phase = |k: usize| TWO_PI * k as f64 / n as f64;
        Trig {
            node_cos: theta.iter().map(|t| t.cos()).collect(),
            node_sin: theta.iter().map(|t| t.sin()).collect(),
            phase_cos: (0..n).map(|k| phase(k).cos()).collect(),
            phase_sin: (0..n).map(|k| phase(k).sin()).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal_base::ring_fe::{assemble, RingFeParams};

    /// Against the dense generalised solve (the oracle): eigenvalues, and each cluster of
    /// equal eigenvalues spanning the same M-orthonormal subspace (`Φ_c Φ_cᵀ M` equal; the
    /// basis inside a degenerate pair is arbitrary), plus the residual `K φ − λ M φ`.
    fn check_against_dense(p: &RingFeParams) {
        let mats = assemble(p);
        let (k, m) = (CsrMatrix::from_dense(mats.k.as_ref()), CsrMatrix::from_dense(mats.m.as_ref()));
        let ndof = 3 * p.elements;
        let modes = p.modes;
        let (vals, phi) = lowest_modes(&k, &m, &mats.theta, modes).unwrap();
        let (dvals, dphi) = generalized_symmetric_eigen(mats.k.as_ref(), mats.m.as_ref()).unwrap();
        let scale = dvals[modes - 1].abs();
        for i in 0..modes {
            assert!((vals[i] - dvals[i]).abs() <= 1e-9 * scale, "λ{i}: cyclic {}, dense {}", vals[i], dvals[i]);
        }
        // M-orthonormality.
        let mphi = m.mul_mat(phi.as_ref());
        let gram = phi.transpose() * &mphi;
        for i in 0..modes {
            for j in 0..modes {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - want).abs() < 1e-9, "ΦᵀMΦ[{i},{j}] = {}, expected {want}", gram[(i, j)]);
            }
        }
        // Residuals `‖K φ − λ M φ‖`, not above the dense solve's own (whose rigid modes of a
        // free ring carry a round-off residual of order ε ‖K‖) or 1e-9 of ‖K φ‖.
        let residuals = |vals: &[f64], ph: &Mat<f64>| -> Vec<(f64, f64)> {
            let (kp, mp) = (k.mul_mat(ph.as_ref()), m.mul_mat(ph.as_ref()));
            (0..modes)
                .map(|c| {
                    let r = (0..ndof).map(|i| (kp[(i, c)] - vals[c] * mp[(i, c)]).powi(2)).sum::<f64>().sqrt();
                    (r, (0..ndof).map(|i| kp[(i, c)].powi(2)).sum::<f64>().sqrt())
                })
                .collect()
        };
        let (ours, theirs) = (residuals(&vals, &phi), residuals(&dvals, &dphi));
        for c in 0..modes {
            let ((r, kn), (rd, _)) = (ours[c], theirs[c]);
            assert!(r <= (1e-9 * kn).max(10.0 * rd), "mode {c}: residual {r:e} (‖Kφ‖ {kn:e}); the dense solve's {rd:e}");
        }
        // Clusters of (relatively) equal eigenvalues that the truncation does not split.
        let mut start = 0;
        while start < modes {
            let mut end = start + 1;
            while end < ndof && (dvals[end] - dvals[start]).abs() <= 1e-8 * scale {
                end += 1;
            }
            if end <= modes {
                // P = Φ_c Φ_cᵀ M on both sides; compare on a few probe vectors.
                let project = |ph: &Mat<f64>, x: &[f64]| -> Vec<f64> {
                    let mx = m.mul_vec(x);
                    let coef: Vec<f64> = (start..end).map(|c| (0..ndof).map(|i| ph[(i, c)] * mx[i]).sum()).collect();
                    (0..ndof).map(|i| (start..end).map(|c| ph[(i, c)] * coef[c - start]).sum()).collect()
                };
                for probe in 0..3 {
                    let x: Vec<f64> = (0..ndof).map(|i| ((i * 7 + probe * 13) as f64 * 0.37).sin()).collect();
                    let (a, b) = (project(&phi, &x), project(&dphi, &x));
                    let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(a.iter().map(|v| v * v).sum::<f64>().sqrt());
                    let diff = a.iter().zip(&b).map(|(u, v)| (u - v).powi(2)).sum::<f64>().sqrt();
                    assert!(diff <= 1e-6 * norm.max(1e-300), "modes {start}..{end} (λ = {}): subspaces differ by {diff} of {norm}", dvals[start]);
                }
            }
            start = end;
        }
    }

    #[test]
    fn matches_the_dense_solve_on_the_foundation_ring() {
        check_against_dense(&RingFeParams { elements: 40, modes: 60, ..RingFeParams::on_foundation() });
    }

    #[test]
    fn matches_the_dense_solve_on_a_free_ring_with_an_odd_count() {
        // Free: three rigid modes (λ ≈ 0) at w = 0 and w = 1; odd n: no w = n/2 term.
        check_against_dense(&RingFeParams { elements: 33, modes: 99, ..Default::default() });
    }

    #[test]
    fn finds_every_mode() {
        // All 3n modes, up to the w = n/2 ones at the top of the spectrum.
        check_against_dense(&RingFeParams { elements: 16, modes: 48, ..RingFeParams::on_foundation() });
    }
}
