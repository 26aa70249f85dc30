//! The quarter car: the wheel (unsprung mass, the tyre model below it) on a suspension spring
//! and damper under a sprung mass, with a fore–aft bushing between the hub and the body.
//!
//! Parameters and their typical passenger-car values (one corner of a mid-size car):
//!
//! | field | meaning | default | typical range |
//! |---|---|---|---|
//! | `unsprung_mass_kg` | wheel, tyre, brake, hub carrier, half the links (includes the tyre model's own mass) | 40 | 25–60 |
//! | `spring_n_per_m` | suspension spring rate at the wheel | 20 000 | 15 000–40 000 |
//! | `damper_n_s_per_m` | suspension damping at the wheel (linear) | 1 200 | 1 000–3 000 |
//! | `bushing_x_n_per_m` | fore–aft (longitudinal) stiffness of the hub on the body | 300 000 | 100 000–1 000 000 |
//! | `bushing_x_n_s_per_m` | fore–aft damping | 1 000 | 500–3 000 |
//! | `gravity_m_per_s2` | gravitational acceleration | 9.81 | |
//!
//! The sprung mass is the load's share: `m_s = load_n / g − m_u` (3500 N and 40 kg give
//! 316.8 kg, a body mode near 1.2 Hz and a wheel-hop mode of the tyre's vertical stiffness).
//!
//! Vertical equations about the static state (gravity and the spring's static preload cancel
//! the static contact force `(m_s + m_u) g`):
//!
//! ```text
//! m_s ÿ_s = −k_s (y_s − y_u) − c_s (ẏ_s − ẏ_u)
//! m_u ÿ_u = F_tyre(y_u, …) − (m_s + m_u) g + k_s (y_s − y_u) + c_s (ẏ_s − ẏ_u)
//! ```
//!
//! With the tyre replaced by a spring `k_t` the closed form of the 2-DOF system is
//! [`QuarterCar::closed_form`]: the characteristic quartic
//! `(m_s s² + c s + k_s)(m_u s² + c s + k_s + k_t) − (c s + k_s)² = 0`, whose roots give each
//! mode's natural frequency `|s|/2π` and damping ratio `−Re s/|s|`, and the undamped pair
//! `ω² = [b ∓ √(b² − 4 m_s m_u k_s k_t)] / (2 m_s m_u)`, `b = m_s (k_s + k_t) + m_u k_s`.

use super::FieldError;
use serde::{Deserialize, Serialize};

/// `[hub]` fields of `kind = "quarter_car"` (see the module doc for the values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCar {
    #[serde(default = "d_unsprung")]
    pub unsprung_mass_kg: f64,
    #[serde(default = "d_spring")]
    pub spring_n_per_m: f64,
    #[serde(default = "d_damper")]
    pub damper_n_s_per_m: f64,
    #[serde(default = "d_bushing")]
    pub bushing_x_n_per_m: f64,
    #[serde(default = "d_bushing_damping")]
    pub bushing_x_n_s_per_m: f64,
    #[serde(default = "d_gravity")]
    pub gravity_m_per_s2: f64,
}

fn d_unsprung() -> f64 {
    40.0
}
fn d_spring() -> f64 {
    20_000.0
}
fn d_damper() -> f64 {
    1_200.0
}
fn d_bushing() -> f64 {
    300_000.0
}
fn d_bushing_damping() -> f64 {
    1_000.0
}
fn d_gravity() -> f64 {
    9.81
}

impl Default for QuarterCar {
    fn default() -> QuarterCar {
        QuarterCar {
            unsprung_mass_kg: d_unsprung(),
            spring_n_per_m: d_spring(),
            damper_n_s_per_m: d_damper(),
            bushing_x_n_per_m: d_bushing(),
            bushing_x_n_s_per_m: d_bushing_damping(),
            gravity_m_per_s2: d_gravity(),
        }
    }
}

/// One mode of the 2-DOF quarter car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarMode {
    /// Natural frequency |s| / 2π, Hz.
    pub frequency_hz: f64,
    /// Damping ratio −Re s / |s|.
    pub damping_ratio: f64,
    /// The root s (Im s ≥ 0), 1/s.
    pub root: (f64, f64),
}

impl QuarterCar {
    /// Field checks (all parameters finite, masses and stiffnesses > 0, damping ≥ 0).
    pub fn check(&self) -> Result<(), FieldError> {
        let pos = |f: &str, v: f64| FieldError::require(v.is_finite() && v > 0.0, f, format!("must be a finite number > 0, got {v}"));
        let nonneg = |f: &str, v: f64| FieldError::require(v.is_finite() && v >= 0.0, f, format!("must be a finite number ≥ 0, got {v}"));
        pos("hub.unsprung_mass_kg", self.unsprung_mass_kg)?;
        pos("hub.spring_n_per_m", self.spring_n_per_m)?;
        nonneg("hub.damper_n_s_per_m", self.damper_n_s_per_m)?;
        pos("hub.bushing_x_n_per_m", self.bushing_x_n_per_m)?;
        nonneg("hub.bushing_x_n_s_per_m", self.bushing_x_n_s_per_m)?;
        pos("hub.gravity_m_per_s2", self.gravity_m_per_s2)
    }

    /// The sprung mass for a static tyre load: `load / g − m_u`, kg (must be > 0).
    pub fn sprung_mass_kg(&self, load_n: f64) -> Result<f64, FieldError> {
        let ms = load_n / self.gravity_m_per_s2 - self.unsprung_mass_kg;
        FieldError::require(
            ms > 0.0,
            "hub.unsprung_mass_kg",
            format!(
                "{} kg weighs {:.1} N, at least the whole static load load_n = {load_n} N: no sprung mass is left",
                self.unsprung_mass_kg,
                self.unsprung_mass_kg * self.gravity_m_per_s2
            ),
        )?;
        Ok(ms)
    }

    /// The undamped natural frequencies (body, wheel hop) of the 2-DOF system on a tyre of
    /// vertical stiffness `k_t`, Hz.
    pub fn undamped_hz(&self, sprung_kg: f64, k_t: f64) -> [f64; 2] {
        let (ms, mu, ks) = (sprung_kg, self.unsprung_mass_kg, self.spring_n_per_m);
        let b = ms * (ks + k_t) + mu * ks;
        let disc = (b * b - 4.0 * ms * mu * ks * k_t).sqrt();
        let w1 = ((b - disc) / (2.0 * ms * mu)).sqrt();
        let w2 = ((b + disc) / (2.0 * ms * mu)).sqrt();
        [w1 / std::f64::consts::TAU, w2 / std::f64::consts::TAU]
    }

    /// The damped modes (body, wheel hop) of the 2-DOF system on a tyre of vertical stiffness
    /// `k_t` (and viscous tyre damping `c_t`), from the roots of the characteristic quartic
    /// (Durand–Kerner iteration, polished by Newton), sorted by frequency.
    pub fn closed_form(&self, sprung_kg: f64, k_t: f64, c_t: f64) -> [QuarterCarMode; 2] {
        let (ms, mu, ks, c) = (sprung_kg, self.unsprung_mass_kg, self.spring_n_per_m, self.damper_n_s_per_m);
        // (ms s² + c s + ks)(mu s² + (c + ct) s + ks + kt) − (c s + ks)², highest power first.
        let (a2, a1, a0) = (ms, c, ks);
        let (b2, b1, b0) = (mu, c + c_t, ks + k_t);
        let p = [
            a2 * b2,
            a2 * b1 + a1 * b2,
            a2 * b0 + a1 * b1 + a0 * b2 - c * c,
            a1 * b0 + a0 * b1 - 2.0 * c * ks,
            a0 * b0 - ks * ks,
        ];
        let roots = quartic_roots(&p);
        let mut modes: Vec<QuarterCarMode> = roots
            .iter()
            .filter(|r| r.1 >= 0.0)
            .map(|&(re, im)| {
                let w = (re * re + im * im).sqrt();
                QuarterCarMode { frequency_hz: w / std::f64::consts::TAU, damping_ratio: -re / w, root: (re, im) }
            })
            .collect();
        modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        [modes[0], modes[modes.len() - 1]]
    }
}

type C = (f64, f64);
fn cmul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn cdiv(a: C, b: C) -> C {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}
fn csub(a: C, b: C) -> C {
    (a.0 - b.0, a.1 - b.1)
}
fn horner(p: &[f64], z: C) -> (C, C) {
    let (mut v, mut d) = ((p[0], 0.0), (0.0, 0.0));
    for &c in &p[1..] {
        d = (cmul(d, z).0 + v.0, cmul(d, z).1 + v.1);
        v = (cmul(v, z).0 + c, cmul(v, z).1);
    }
    (v, d)
}

/// The four complex roots of a real quartic `p[0] s⁴ + … + p[4]` (Durand–Kerner, then a few
/// Newton steps on each root). Real roots come back with a zero or round-off imaginary part.
fn quartic_roots(p: &[f64; 5]) -> [C; 4] {
    let q: Vec<f64> = p.iter().map(|c| c / p[0]).collect();
    // Root scale: Cauchy's bound.
    let r = 1.0 + q[1..].iter().map(|c| c.abs()).fold(0.0, f64::max);
    let mut z: [C; 4] = std::array::from_fn(|k| {
        let a = 0.4 + std::f64::consts::TAU * k as f64 / 4.0;
        (0.5 * r * a.cos(), 0.5 * r * a.sin())
    });
    for _ in 0..500 {
        let mut change = 0.0f64;
        for i in 0..4 {
            let (v, _) = horner(&q, z[i]);
            let mut den = (1.0, 0.0);
            for j in 0..4 {
                if j != i {
                    den = cmul(den, csub(z[i], z[j]));
                }
            }
            let dz = cdiv(v, den);
            z[i] = csub(z[i], dz);
            change = change.max((dz.0 * dz.0 + dz.1 * dz.1).sqrt() / r);
        }
        if change < 1e-15 {
            break;
        }
    }
    for zi in z.iter_mut() {
        for _ in 0..3 {
            let (v, d) = horner(&q, *zi);
            if d.0 == 0.0 && d.1 == 0.0 {
                break;
            }
            *zi = csub(*zi, cdiv(v, d));
        }
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartic_roots_of_a_known_product() {
        // (s² + 2·0.1·3 s + 9)(s² + 2·0.3·20 s + 400): roots −ζω ± iω√(1−ζ²).
        let (z1, w1, z2, w2) = (0.1f64, 3.0f64, 0.3f64, 20.0f64);
        let a = [1.0, 2.0 * z1 * w1, w1 * w1];
        let b = [1.0, 2.0 * z2 * w2, w2 * w2];
        let p = [a[0] * b[0], a[0] * b[1] + a[1] * b[0], a[0] * b[2] + a[1] * b[1] + a[2] * b[0], a[1] * b[2] + a[2] * b[1], a[2] * b[2]];
        let r = quartic_roots(&p);
        for (z, w) in [(z1, w1), (z2, w2)] {
            let expect = (-z * w, w * (1.0 - z * z).sqrt());
            let best = r.iter().map(|x| (x.0 - expect.0).hypot(x.1 - expect.1)).fold(f64::INFINITY, f64::min);
            assert!(best < 1e-10 * w, "root {expect:?} not found in {r:?} (closest {best:e})");
        }
    }

    #[test]
    fn undamped_closed_form_matches_the_damped_roots_at_zero_damping() {
        let q = QuarterCar { damper_n_s_per_m: 0.0, ..QuarterCar::default() };
        let ms = q.sprung_mass_kg(3500.0).unwrap();
        let kt = 2.0e5;
        let f = q.undamped_hz(ms, kt);
        let m = q.closed_form(ms, kt, 0.0);
        for i in 0..2 {
            assert!((m[i].frequency_hz - f[i]).abs() < 1e-9 * f[i], "mode {i}: quartic {} Hz vs quadratic {} Hz", m[i].frequency_hz, f[i]);
            assert!(m[i].damping_ratio.abs() < 1e-9, "mode {i}: ζ = {}", m[i].damping_ratio);
        }
        // Limits: a very stiff tyre leaves the body on its spring alone, √(k_s/m_s).
        let stiff = q.undamped_hz(ms, 1e12);
        let body = (q.spring_n_per_m / ms).sqrt() / std::f64::consts::TAU;
        assert!((stiff[0] - body).abs() < 1e-5 * body, "stiff-tyre body mode {} Hz vs {body} Hz", stiff[0]);
    }

    #[test]
    fn typical_values_give_a_body_mode_near_one_hertz_and_wheel_hop_near_ten() {
        let q = QuarterCar::default();
        let ms = q.sprung_mass_kg(3500.0).unwrap();
        assert!((ms - (3500.0 / 9.81 - 40.0)).abs() < 1e-12);
        // A passenger-car tyre of about 200 kN/m.
        let m = q.closed_form(ms, 2.0e5, 0.0);
        assert!((1.0..1.6).contains(&m[0].frequency_hz), "body mode {} Hz", m[0].frequency_hz);
        assert!((10.0..15.0).contains(&m[1].frequency_hz), "wheel hop {} Hz", m[1].frequency_hz);
        assert!((0.15..0.4).contains(&m[0].damping_ratio), "body damping ratio {}", m[0].damping_ratio);
    }

    #[test]
    fn unsprung_mass_heavier_than_the_load_is_refused() {
        let q = QuarterCar { unsprung_mass_kg: 400.0, ..QuarterCar::default() };
        let e = q.sprung_mass_kg(3500.0).unwrap_err();
        assert_eq!(e.field, "hub.unsprung_mass_kg");
        let bad = QuarterCar { spring_n_per_m: f64::NAN, ..QuarterCar::default() };
        assert_eq!(bad.check().unwrap_err().field, "hub.spring_n_per_m");
    }
}
