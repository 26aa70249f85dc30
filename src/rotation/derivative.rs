//! Discrete ∂/∂θ along a closed circumferential line.
//!
//! * Uniform lines: spectral (trigonometric-interpolant) differentiation, exact for wave
//!   numbers |k| < N/2. For N even, `D_jl = ½ (−1)^{j−l} cot((j − l) h / 2)`; for N odd,
//!   `D_jl = ½ (−1)^{j−l} csc((j − l) h / 2)`, `h = 2π/N`, zero diagonal.
//! * Non-uniform lines (a mesh refined in the contact patch): periodic finite differences
//!   on a centred stencil of 2p + 1 nodes with Fornberg's weights (order 2p on smooth
//!   fields), the angles unwrapped across θ = 0.

use crate::units::TWO_PI;
use faer::Mat;

/// How ∂/∂θ is discretised along lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeMethod {
    /// Spectral on uniform lines, finite differences (half-width 4) on non-uniform ones.
    Auto,
    /// Spectral; refused on a non-uniform line.
    Spectral,
    /// Periodic finite differences on 2·half_width + 1 nodes.
    FiniteDifference { half_width: usize },
}

/// True when the angles are uniformly spaced to 1e-9 of the spacing.
pub fn is_uniform(theta: &[f64]) -> bool {
    let n = theta.len();
    let h = TWO_PI / n as f64;
    (0..n).all(|j| (theta[j] - theta[0] - h * j as f64).abs() < 1e-9 * h)
}

/// Spectral differentiation matrix on N uniform points.
pub fn spectral_matrix(n: usize) -> Mat<f64> {
    let h = TWO_PI / n as f64;
    Mat::from_fn(n, n, |j, l| {
        if j == l {
            return 0.0;
        }
        let d = j as i64 - l as i64;
        let sign = if d.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
        let x = d as f64 * h / 2.0;
        if n % 2 == 0 {
            0.5 * sign / x.tan()
        } else {
            0.5 * sign / x.sin()
        }
    })
}

/// Fornberg's weights for the first derivative at `x0` from nodes `x`.
pub fn fornberg_first_derivative(x0: f64, x: &[f64]) -> Vec<f64> {
    // Fornberg (1988), specialised to derivative orders 0 and 1.
    let n = x.len();
    let mut c = vec![[0.0f64; 2]; n];
    let mut c1 = 1.0;
    let mut c4 = x[0] - x0;
    c[0][0] = 1.0;
    for i in 1..n {
        let mn = i.min(1);
        let mut c2 = 1.0;
        let c5 = c4;
        c4 = x[i] - x0;
        for j in 0..i {
            let c3 = x[i] - x[j];
            c2 *= c3;
            if j == i - 1 {
                for k in (1..=mn).rev() {
                    c[i][k] = c1 * (k as f64 * c[i - 1][k - 1] - c5 * c[i - 1][k]) / c2;
                }
                c[i][0] = -c1 * c5 * c[i - 1][0] / c2;
            }
            for k in (1..=mn).rev() {
                c[j][k] = (c4 * c[j][k] - k as f64 * c[j][k - 1]) / c3;
            }
            c[j][0] = c4 * c[j][0] / c3;
        }
        c1 = c2;
    }
    c.iter().map(|w| w[1]).collect()
}

/// Periodic finite-difference matrix on the (possibly non-uniform) angles.
pub fn finite_difference_matrix(theta: &[f64], half_width: usize) -> Mat<f64> {
    let n = theta.len();
    let p = half_width.min((n - 1) / 2).max(1);
    let mut d = Mat::zeros(n, n);
    for j in 0..n {
        let mut xs = Vec::with_capacity(2 * p + 1);
        let mut idx = Vec::with_capacity(2 * p + 1);
        for o in -(p as i64)..=(p as i64) {
            let l = (j as i64 + o).rem_euclid(n as i64) as usize;
            // Unwrap: the neighbour's angle relative to θ_j, in the right direction.
            let mut dt = theta[l] - theta[j];
            if o > 0 && dt <= 0.0 {
                dt += TWO_PI;
            }
            if o < 0 && dt >= 0.0 {
                dt -= TWO_PI;
            }
            xs.push(dt);
            idx.push(l);
        }
        let w = fornberg_first_derivative(0.0, &xs);
        for (l, wl) in idx.iter().zip(w) {
            d[(j, *l)] += wl;
        }
    }
    d
}

/// The differentiation matrix for a line with these angles.
pub fn derivative_matrix(theta: &[f64], method: DerivativeMethod) -> Result<Mat<f64>, String> {
    let uniform = is_uniform(theta);
    match method {
        DerivativeMethod::Auto if uniform => Ok(spectral_matrix(theta.len())),
        DerivativeMethod::Auto => Ok(finite_difference_matrix(theta, 4)),
        DerivativeMethod::Spectral if uniform => Ok(spectral_matrix(theta.len())),
        DerivativeMethod::Spectral => Err("spectral differentiation needs a uniform line".into()),
        DerivativeMethod::FiniteDifference { half_width } => Ok(finite_difference_matrix(theta, half_width)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(d: &Mat<f64>, f: &[f64]) -> Vec<f64> {
        (0..f.len()).map(|j| (0..f.len()).map(|l| d[(j, l)] * f[l]).sum()).collect()
    }

    #[test]
    fn spectral_derivative_is_exact_below_nyquist_for_even_and_odd_n() {
        for n in [16usize, 17] {
            let th: Vec<f64> = (0..n).map(|j| TWO_PI * j as f64 / n as f64).collect();
            let d = spectral_matrix(n);
            for k in 0..(n / 2 - 1) {
                let f: Vec<f64> = th.iter().map(|t| (k as f64 * t + 0.3).sin()).collect();
                let got = apply(&d, &f);
                for j in 0..n {
                    let expected = k as f64 * (k as f64 * th[j] + 0.3).cos();
                    assert!((got[j] - expected).abs() < 1e-12 * n as f64, "n={n} k={k} j={j}: got {} expected {expected}", got[j]);
                }
            }
            // Skew-symmetric.
            for j in 0..n {
                for l in 0..n {
                    assert!((d[(j, l)] + d[(l, j)]).abs() < 1e-13);
                }
            }
        }
    }

    #[test]
    fn finite_differences_converge_at_high_order_on_a_graded_line() {
        // θ(s) = s − c sin(s − s0) + c sin(−s0), the ring's graded mesh.
        let err = |n: usize| {
            let c = 0.5;
            let s0 = 1.5 * std::f64::consts::PI;
            let th: Vec<f64> = (0..n)
                .map(|i| {
                    let s = TWO_PI * i as f64 / n as f64;
                    s - c * (s - s0).sin() + c * (-s0).sin()
                })
                .collect();
            assert!(!is_uniform(&th));
            let d = finite_difference_matrix(&th, 4);
            let f: Vec<f64> = th.iter().map(|t| (5.0 * t).cos()).collect();
            let got = apply(&d, &f);
            th.iter().zip(&got).map(|(t, g)| (g + 5.0 * (5.0 * t).sin()).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(100), err(200));
        // 8th-order stencil: halving h divides the error by ~2⁸; demand at least 2⁶.
        assert!(e2 < e1 / 64.0, "error {e1:e} at N=100, {e2:e} at N=200");
        assert!(e2 < 1e-6, "error {e2:e} at N=200");
    }
}
