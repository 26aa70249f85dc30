//! The rim's spin about the axle as a degree of freedom: a free wheel with its polar inertia
//! under a drive or brake torque (`[wheel] spin = "free"`).
//!
//! The wheel obeys
//!
//! ```text
//! J dΩ/dt = T_z + M_z,      T_z = −torque_nm
//! ```
//!
//! with `M_z` the tyre's moment on the rim about the axle: the rim reactions' moment of the
//! modal model (stiffness, prestress and the rim's share of the damping), the same moment the
//! hub wrench reports (ISO My = −M_z). A forward-rolling wheel turns at Ω < 0 (e1: x forward,
//! y up, z along the axle), so a positive `torque_nm` (drive) is a moment about −z. In steady
//! rolling the hub's My is then −T exactly, 0 for free rolling, and the energy of the linear
//! model balances: the road's power plus T·Ω equals the damping and friction dissipation.
//!
//! Approximations: J is the whole wheel's polar inertia (rim and tyre: the tyre's rigid
//! rotation with the rim is not a mode of the rim-fixed base). The rotating modal model stays
//! linearised about the nominal spin Ω₀ (the spin the run starts at, by default −v/r): the
//! spin's change `Ω − Ω₀` enters the tread's slip velocity exactly (the brush's rigid term and
//! its transport), while the gyroscopic and centrifugal matrices keep Ω₀ and the inertial load
//! of the spin's acceleration on the tyre's modes is left out: corrections of relative order
//! |Ω − Ω₀|/|Ω₀|, i.e. the slip ratio (start a run at the spin it settles at to remove them).
//! The linear rim reactions miss the second-order moment of the patch's deformation
//! (`Σ (u × f)·ẑ`, the normal forces on the tangential displacement and the tangential forces
//! on the radial one): `hub.csv`'s `contact_moment_nm` gives the road's moment on the deformed
//! positions for comparison.
//!
//! Time stepping (symplectic Euler): step n's contact uses Ω_n; then
//! `Ω_{n+1} = Ω_n + Δt (T_z(t_n) + M_z,n) / J` and `φ_{n+1} = φ_n + Δt Ω_{n+1}`. With the
//! tread stuck, the contact acts as a torsional spring of stiffness at most
//! `k_φ = Σ_i k_t,i |p_i|²` (all points' tread elements in series with a rigid carcass), and the
//! scheme is stable for `Δt √(k_φ / J) < 2`; the run is refused beyond half of that
//! ([`SPIN_OMEGA_DT_LIMIT`]).

use super::FieldError;
use serde::{Deserialize, Serialize};

/// Refuse a free wheel whose stuck-tread torsional frequency times Δt reaches this (the
/// symplectic Euler bound is 2; stick/slip switching gets half of it as margin).
pub const SPIN_OMEGA_DT_LIMIT: f64 = 1.0;

/// A drive (> 0) or brake (< 0) torque on the wheel, N·m: a constant, or a time table
/// interpolated linearly and held at its end values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueSpec {
    Constant(f64),
    Table { t_s: Vec<f64>, torque_nm: Vec<f64> },
}

impl Default for TorqueSpec {
    fn default() -> Self {
        TorqueSpec::Constant(0.0)
    }
}

impl TorqueSpec {
    /// Field checks (finite values, a table of increasing times with one torque each).
    pub fn check(&self) -> Result<(), FieldError> {
        const F: &str = "wheel.torque_nm";
        match self {
            TorqueSpec::Constant(t) => FieldError::require(t.is_finite(), F, format!("must be a finite number, got {t}")),
            TorqueSpec::Table { t_s, torque_nm } => {
                FieldError::require(!t_s.is_empty() && t_s.len() == torque_nm.len(), F, format!("the table needs t_s and torque_nm of the same length (≥ 1), got {} and {}", t_s.len(), torque_nm.len()))?;
                FieldError::require_times(F, t_s)?;
                match torque_nm.iter().position(|q| !q.is_finite()) {
                    Some(k) => Err(FieldError::new(F, format!("entry {k}: torque_nm = {} must be finite", torque_nm[k]))),
                    None => Ok(()),
                }
            }
        }
    }

    /// The torque at time t, N·m.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            TorqueSpec::Constant(q) => *q,
            TorqueSpec::Table { t_s, torque_nm } => {
                let n = t_s.len();
                if t <= t_s[0] {
                    return torque_nm[0];
                }
                if t >= t_s[n - 1] {
                    return torque_nm[n - 1];
                }
                let k = t_s.partition_point(|&x| x <= t);
                let (t0, t1) = (t_s[k - 1], t_s[k]);
                let w = (t - t0) / (t1 - t0);
                (1.0 - w) * torque_nm[k - 1] + w * torque_nm[k]
            }
        }
    }
}

/// The torsional frequency of the wheel on its stuck tread, rad/s: `√(Σ k_t,i |p_i|² / J)`.
pub fn stuck_tread_frequency(k_tread: &[f64], radius_sq: &[f64], inertia_kg_m2: f64) -> f64 {
    let k: f64 = k_tread.iter().zip(radius_sq).map(|(k, r2)| k * r2).sum();
    (k / inertia_kg_m2).sqrt()
}

/// The spin state of a free wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSpin {
    pub inertia_kg_m2: f64,
    pub torque: TorqueSpec,
    /// Ω, rad/s (about +z of e1) and the rim's angle φ = ∫Ω dt, rad.
    pub omega: f64,
    pub angle: f64,
}

impl FreeSpin {
    pub fn new(inertia_kg_m2: f64, torque: TorqueSpec, omega0: f64) -> FreeSpin {
        FreeSpin { inertia_kg_m2, torque, omega: omega0, angle: 0.0 }
    }

    /// The torque about +z of e1 at time t (a drive torque turns the wheel forward, Ω < 0).
    pub fn torque_z(&self, t: f64) -> f64 {
        -self.torque.at(t)
    }

    /// One step: `m_z` the tyre's moment on the rim (about +z of e1) of step n at time t.
    pub fn advance(&mut self, t: f64, m_z: f64, dt: f64) {
        self.omega += dt * (self.torque_z(t) + m_z) / self.inertia_kg_m2;
        self.angle += dt * self.omega;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_tables_interpolate_and_hold_their_ends() {
        let t = TorqueSpec::Table { t_s: vec![0.0, 1.0, 3.0], torque_nm: vec![0.0, 10.0, -10.0] };
        t.check().unwrap();
        for (x, want) in [(-1.0, 0.0), (0.5, 5.0), (1.0, 10.0), (2.0, 0.0), (5.0, -10.0)] {
            assert!((t.at(x) - want).abs() < 1e-12, "T({x}) = {} vs {want}", t.at(x));
        }
        assert!(TorqueSpec::Table { t_s: vec![0.0, 0.0], torque_nm: vec![1.0, 2.0] }.check().is_err());
        assert!(TorqueSpec::Table { t_s: vec![0.0], torque_nm: vec![] }.check().is_err());
        assert!(TorqueSpec::Constant(f64::NAN).check().is_err());
    }

    #[test]
    fn a_constant_torque_on_a_free_wheel_spins_it_up_as_j_omega_dot_equals_t() {
        // Closed form: Ω(t) = Ω₀ − T t / J, φ(t) = Ω₀ t − T t² / (2J); the scheme's angle lags
        // by exactly T t Δt / (2J) (φ sums Ω at the ends of the steps).
        let mut s = FreeSpin::new(1.2, TorqueSpec::Constant(30.0), -50.0);
        let dt = 1e-4;
        let n = 10_000;
        for k in 0..n {
            s.advance(k as f64 * dt, 0.0, dt);
        }
        let t = n as f64 * dt;
        let omega = -50.0 - 30.0 * t / 1.2;
        let angle = -50.0 * t - 30.0 * t * t / 2.4;
        assert!((s.omega - omega).abs() < 1e-9 * omega.abs(), "Ω {} vs {omega}", s.omega);
        assert!((s.angle - angle).abs() < 2.0 * dt * 25.0, "φ {} vs {angle}", s.angle);
    }
}
