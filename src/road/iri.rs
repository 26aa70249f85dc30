//! International Roughness Index: the Golden Car quarter-car of ASTM E1926 (Sayers 1995).
//!
//! Sprung (s) and unsprung (u) masses over the profile `y(x)`, at V = 80 km/h, with the
//! constants normalised by the sprung mass (K1 = k_t/m_s = 653 s⁻², K2 = k_s/m_s = 63.3 s⁻²,
//! C = c_s/m_s = 6 s⁻¹, μ = m_u/m_s = 0.15):
//! $$ \ddot z_s = -K_2 (z_s - z_u) - C(\dot z_s - \dot z_u), \qquad
//!    \mu \ddot z_u = K_2 (z_s - z_u) + C(\dot z_s - \dot z_u) - K_1 (z_u - y). $$
//! IRI = (1/L) ∫ |ż_s − ż_u| dt, reported in m/km.
//!
//! Fast path (Sayers' algorithm, as in E1926): the profile is smoothed by a 250 mm moving
//! average; the model runs in slope form (state = x-derivatives), driven by the smoothed
//! profile's slope `(y_{i+k} − y_i)/(k·Δ)`, held constant over each step (so the displacement
//! input is piecewise linear), with the exact state-transition matrix `e^{AΔt}` and input
//! vector `∫₀^{Δt} e^{As} ds · B` (Δt = Δ/V), computed once from the augmented matrix
//! exponential. Initial state: both masses moving along the slope of the first 11 m,
//! `Z₁ = Z₃ = (y(11 m) − y(0))/11`, `Z₂ = Z₄ = 0`. IRI = mean of |Z₁ − Z₃| over the steps.

/// Golden Car constants and test speed.
pub const K1: f64 = 653.0;
pub const K2: f64 = 63.3;
pub const C: f64 = 6.0;
pub const MU: f64 = 0.15;
pub const SPEED_M_PER_S: f64 = 80.0 / 3.6;
/// Moving-average base length (m).
pub const BASE_M: f64 = 0.25;
/// Initialisation length (m).
pub const INIT_M: f64 = 11.0;

/// The Golden Car state matrix A (state z_s, ż_s, z_u, ż_u) and input vector B.
pub fn golden_car() -> ([[f64; 4]; 4], [f64; 4]) {
    let a = [
        [0.0, 1.0, 0.0, 0.0],
        [-K2, -C, K2, C],
        [0.0, 0.0, 0.0, 1.0],
        [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU],
    ];
    (a, [0.0, 0.0, 0.0, K1 / MU])
}

/// Matrix exponential of a small square matrix by scaling and squaring with a Taylor series.
fn expm<const N: usize>(m: [[f64; N]; N]) -> [[f64; N]; N] {
    let norm = m.iter().map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut sq = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 {
        scale *= 0.5;
        sq += 1;
    }
    let mut a = m;
    for r in a.iter_mut() {
        for x in r.iter_mut() {
            *x *= scale;
        }
    }
    let mut result = [[0.0; N]; N];
    let mut term = [[0.0; N]; N];
    for i in 0..N {
        result[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..30 {
        term = mul(&term, &a);
        for r in term.iter_mut() {
            for x in r.iter_mut() {
                *x /= k as f64;
            }
        }
        for i in 0..N {
            for j in 0..N {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..sq {
        result = mul(&result, &result);
    }
    result
}

fn mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            for j in 0..N {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

/// Exact discretisation over `dt` with the input held: (e^{A dt}, ∫₀^{dt} e^{As} ds B).
pub fn discretise(dt: f64) -> ([[f64; 4]; 4], [f64; 4]) {
    let (a, b) = golden_car();
    let mut m = [[0.0; 5]; 5];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = a[i][j] * dt;
        }
        m[i][4] = b[i] * dt;
    }
    let e = expm(m);
    let mut st = [[0.0; 4]; 4];
    let mut pr = [0.0; 4];
    for i in 0..4 {
        for j in 0..4 {
            st[i][j] = e[i][j];
        }
        pr[i] = e[i][4];
    }
    (st, pr)
}

/// Number of samples in the moving-average base for spacing `dx`: `k = max(1, round(0.25/dx))`.
pub fn base_samples(dx: f64) -> usize {
    // (saturates at usize::MAX for a spacing far below the base length)
    ((BASE_M / dx).round() as usize).max(1)
}

/// IRI (m/km) of a uniformly sampled profile `y` (m) at spacing `dx` (m). `None` if the
/// profile is shorter than the 11 m initialisation plus one base length.
pub fn iri_m_per_km(y: &[f64], dx: f64) -> Option<f64> {
    let k = base_samples(dx);
    let i11 = (INIT_M / dx).round() as usize;
    // `as usize` saturates for a tiny spacing (11 m / 1e-300 m): the sum must not wrap.
    if y.len() < i11.max(k).saturating_add(2) {
        return None;
    }
    let (st, pr) = discretise(dx / SPEED_M_PER_S);
    let s0 = (y[i11] - y[0]) / (i11 as f64 * dx);
    let mut z = [s0, 0.0, s0, 0.0];
    let bl = k as f64 * dx;
    let mut rs = 0.0;
    let steps = y.len() - k;
    for i in 0..steps {
        let yp = (y[i + k] - y[i]) / bl;
        let mut zn = [0.0; 4];
        for r in 0..4 {
            zn[r] = st[r][0] * z[0] + st[r][1] * z[1] + st[r][2] * z[2] + st[r][3] * z[3] + pr[r] * yp;
        }
        z = zn;
        rs += (z[0] - z[2]).abs();
    }
    Some(rs / steps as f64 * 1000.0)
}
