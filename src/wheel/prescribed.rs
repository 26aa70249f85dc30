//! Prescribed hub motion: a time table of the hub's fore–aft displacement `x_m` and height
//! change `y_m` (both relative to the static state: `x` along the direction of travel on top
//! of `s₀ + v t`, `y` up from the static hub height), for a rig's measured motion.
//!
//! Each channel is interpolated by a natural cubic spline (C², so the acceleration that drives
//! the tyre's modes, `−Γ ä`, is continuous and piecewise linear between the table's times).
//! The table must start at t = 0 with the hub at rest there (`x = y = 0`: the static state the
//! run starts from) and cover the run.

use super::FieldError;
use serde::{Deserialize, Serialize};

/// `[hub]` fields of `kind = "prescribed"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedSpec {
    /// Times, s, strictly increasing, from 0.
    pub t_s: Vec<f64>,
    /// Fore–aft hub displacement at those times, m (default: all 0).
    #[serde(default)]
    pub x_m: Vec<f64>,
    /// Hub height change at those times, m (default: all 0).
    #[serde(default)]
    pub y_m: Vec<f64>,
}

/// One channel: a natural cubic spline through (t_i, y_i).
#[derive(Debug, Clone)]
pub struct Spline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl Spline {
    /// The natural cubic spline (zero second derivative at both ends) through the points.
    /// `t` strictly increasing with at least two points.
    pub fn natural(t: &[f64], y: &[f64]) -> Spline {
        let n = t.len();
        assert!(n >= 2 && y.len() == n, "a spline needs matching t and y with at least 2 points");
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm).
            let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
            let k = n - 2;
            let (mut diag, mut rhs) = (vec![0.0; k], vec![0.0; k]);
            let mut upper = vec![0.0; k];
            for i in 0..k {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                upper[i] = h[i + 1];
                rhs[i] = 6.0 * ((y[i + 2] - y[i + 1]) / h[i + 1] - (y[i + 1] - y[i]) / h[i]);
            }
            for i in 1..k {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * upper[i - 1];
                rhs[i] -= w * rhs[i - 1];
            }
            for i in (0..k).rev() {
                let next = if i + 1 < k { upper[i] * m[i + 2] } else { 0.0 };
                m[i + 1] = (rhs[i] - next) / diag[i];
            }
        }
        Spline { t: t.to_vec(), y: y.to_vec(), m }
    }

    /// Position, velocity and acceleration at time `t` (held at the end values outside).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let n = self.t.len();
        if t <= self.t[0] {
            return [self.y[0], 0.0, 0.0];
        }
        if t >= self.t[n - 1] {
            return [self.y[n - 1], 0.0, 0.0];
        }
        let i = self.t.partition_point(|&x| x <= t).saturating_sub(1).min(n - 2);
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = ((self.t[i + 1] - t) / h, (t - self.t[i]) / h);
        let (m0, m1, y0, y1) = (self.m[i], self.m[i + 1], self.y[i], self.y[i + 1]);
        let pos = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let vel = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let acc = a * m0 + b * m1;
        [pos, vel, acc]
    }
}

/// The prescribed hub motion of a run: x and y channels.
#[derive(Debug, Clone)]
pub struct HubMotion {
    pub x: Spline,
    pub y: Spline,
}

impl HubMotion {
    /// Validate the table against the run's duration and build the splines.
    pub fn new(spec: &PrescribedSpec, duration_s: f64) -> Result<HubMotion, FieldError> {
        let t = &spec.t_s;
        FieldError::require(t.len() >= 2, "hub.t_s", format!("needs at least 2 times, got {}", t.len()))?;
        FieldError::require_times("hub.t_s", t)?;
        FieldError::require(t[0] == 0.0, "hub.t_s", format!("must start at 0 (the static state), got {}", t[0]))?;
        FieldError::require(
            *t.last().unwrap() >= duration_s,
            "hub.t_s",
            format!("ends at {} s, before the end of the run (duration_s = {duration_s})", t.last().unwrap()),
        )?;
        let channel = |name: &str, v: &[f64]| -> Result<Spline, FieldError> {
            let v: Vec<f64> = if v.is_empty() { vec![0.0; t.len()] } else { v.to_vec() };
            let f = format!("hub.{name}");
            FieldError::require(v.len() == t.len(), &f, format!("has {} values for {} times", v.len(), t.len()))?;
            FieldError::require(v.iter().all(|x| x.is_finite()), &f, "must be finite numbers".into())?;
            FieldError::require(v[0] == 0.0, &f, format!("must be 0 at t = 0 (the static state), got {}", v[0]))?;
            Ok(Spline::natural(t, &v))
        };
        Ok(HubMotion { x: channel("x_m", &spec.x_m)?, y: channel("y_m", &spec.y_m)? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_a_line_exactly() {
        let t = [0.0, 0.1, 0.25, 0.4, 1.0];
        let y: Vec<f64> = t.iter().map(|t| 0.3 - 2.0 * t).collect();
        let s = Spline::natural(&t, &y);
        for k in 0..50 {
            let tt = 0.02 * k as f64 + 0.001;
            let [p, v, a] = s.eval(tt);
            assert!((p - (0.3 - 2.0 * tt)).abs() < 1e-14 && (v + 2.0).abs() < 1e-12 && a.abs() < 1e-10, "t = {tt}: {p} {v} {a}");
        }
    }

    #[test]
    fn spline_of_a_sampled_sine_converges_to_its_derivatives() {
        // y = sin(2π t) on [0, 1]: the natural end conditions match (y'' = 0 at both ends).
        let w = std::f64::consts::TAU;
        let errs: Vec<f64> = [20usize, 40]
            .iter()
            .map(|&n| {
                let t: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
                let y: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
                let s = Spline::natural(&t, &y);
                (0..997).map(|k| k as f64 / 997.0 + 1e-4).map(|tt| (s.eval(tt)[2] + w * w * (w * tt).sin()).abs()).fold(0.0, f64::max)
            })
            .collect();
        // Second-order accurate acceleration: halving h quarters the error (ratio ≥ 3.5).
        assert!(errs[1] < 0.01 * w * w, "acceleration error {} of {}", errs[1], w * w);
        assert!(errs[0] / errs[1] > 3.5, "errors {errs:?}: not second order");
    }

    #[test]
    fn tables_that_do_not_start_at_rest_or_cover_the_run_are_refused() {
        let ok = PrescribedSpec { t_s: vec![0.0, 1.0], x_m: vec![], y_m: vec![0.0, 0.01] };
        assert!(HubMotion::new(&ok, 1.0).is_ok());
        assert_eq!(HubMotion::new(&ok, 2.0).unwrap_err().field, "hub.t_s");
        let bad = PrescribedSpec { y_m: vec![0.01, 0.0], ..ok.clone() };
        assert_eq!(HubMotion::new(&bad, 1.0).unwrap_err().field, "hub.y_m");
        let short = PrescribedSpec { x_m: vec![0.0], ..ok.clone() };
        assert_eq!(HubMotion::new(&short, 1.0).unwrap_err().field, "hub.x_m");
        let order = PrescribedSpec { t_s: vec![0.0, 0.5, 0.5, 1.0], x_m: vec![], y_m: vec![] };
        assert_eq!(HubMotion::new(&order, 1.0).unwrap_err().field, "hub.t_s");
    }
}
