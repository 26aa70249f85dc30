//! The wheel as a rigid body: the hub's boundary condition (`[hub]`: a fixed axle, prescribed
//! motion, or a quarter car) coupled to the tyre's modes (DESIGN.md §7b), and the rim's spin
//! (`[wheel]`); the contact stage steps them with the tyre as one system
//! `M q̈ + C q̇ + K q = B u`.
//!
//! * [`suspension`]: the quarter car's parameters (typical passenger-car values) and the closed
//!   form of its 2-DOF system.
//! * [`prescribed`]: a time table of the hub's motion, interpolated by cubic splines.
//! * [`coupled`]: the one mechanism: the rim's rigid-body coordinates added to the modal state
//!   through the participation factors `Γ = ΦᵀMT`, as one linear system `M q̈ + C q̇ + K q = B u`
//!   whose first-order form the contact stage discretises exactly (first-order hold), with the
//!   free vehicle's rigid-body Jordan pair stepped in closed form.
//! * [`pose`]: the rim's pose and the wrench transforms (nalgebra).
//!
//! `kind = "fixed"` (the default) leaves the run exactly as before: the rim is held at its
//! static height and the modal model is the rim-fixed one.
//!
//! The rim's spin (`[wheel]`):
//!
//! Scenario table `[wheel]`:
//!
//! ```toml
//! [wheel]
//! spin = "prescribed"        # the rim turns at a given rate (a drum or flat-track rig)
//! # spin_rad_per_s = -55.6   # Ω about +z, rad/s; default the free-rolling −v/r; 0 locks the wheel
//! ```
//!
//! With a prescribed spin the rotating modal model is built at that Ω, while the road moves
//! under the hub at the scenario's speed v; the tread then slips on the road at
//! `Ω × r + v e_x` (plus its deformation rate), which the friction law of the contact stage
//! turns into a tangential force. Ω = −v/r (the default) is the free-rolling case of a rig.
//!
//! ```toml
//! [wheel]
//! spin = "free"              # the rim's spin is a degree of freedom ([`spin`])
//! inertia_kg_m2 = 1.0        # polar inertia of wheel and tyre about the axle
//! torque_nm = 0.0            # drive (> 0) or brake (< 0) torque, or { t_s = [...], torque_nm = [...] }
//! # spin_rad_per_s = -55.6   # the spin it starts at (default −v/r), about which the model is linearised
//! ```

pub mod coupled;
pub mod pose;
pub mod prescribed;
pub mod spin;
pub mod suspension;

pub use coupled::{Coupled, HubCoord, KnownInput, Participation};
pub use prescribed::{HubMotion, PrescribedSpec};
pub use spin::{FreeSpin, TorqueSpec};
pub use suspension::QuarterCar;

use serde::{Deserialize, Serialize};

/// `[hub]`: the hub's boundary condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum HubSpec {
    /// The rim held at its static height (a rigid axle: drum and cleat rigs).
    #[default]
    Fixed,
    /// A time table of the hub's fore–aft displacement and height change.
    Prescribed(PrescribedSpec),
    /// The wheel on a quarter-car suspension.
    QuarterCar(QuarterCar),
}

impl HubSpec {
    /// True for the rigid axle.
    pub fn is_fixed(&self) -> bool {
        matches!(self, HubSpec::Fixed)
    }

    /// Name as in the scenario.
    pub fn kind(&self) -> &'static str {
        match self {
            HubSpec::Fixed => "fixed",
            HubSpec::Prescribed(_) => "prescribed",
            HubSpec::QuarterCar(_) => "quarter_car",
        }
    }
}

/// A scenario field that is wrong: which, and why (the contact stage adds the file).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    pub field: String,
    pub message: String,
}

impl FieldError {
    pub fn new(field: &str, message: String) -> FieldError {
        FieldError { field: field.to_string(), message }
    }

    /// `Ok` when `ok`, else this field's error.
    pub fn require(ok: bool, field: &str, message: String) -> Result<(), FieldError> {
        if ok {
            Ok(())
        } else {
            Err(FieldError::new(field, message))
        }
    }

    /// The times of a time table (a torque table, a prescribed hub motion): finite and
    /// strictly increasing, else `field`'s error naming the first entry that is not.
    pub fn require_times(field: &str, t_s: &[f64]) -> Result<(), FieldError> {
        if let Some(k) = t_s.iter().position(|t| !t.is_finite()) {
            return Err(FieldError::new(field, format!("entry {k}: t_s = {} must be finite", t_s[k])));
        }
        match (1..t_s.len()).find(|&k| !(t_s[k] > t_s[k - 1])) {
            Some(k) => Err(FieldError::new(field, format!("t_s must increase strictly: entry {k} ({} s) is not after entry {} ({} s)", t_s[k], k - 1, t_s[k - 1]))),
            None => Ok(()),
        }
    }
}

/// How the rim's spin is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpinMode {
    /// The spin is given (`spin_rad_per_s`, default the free-rolling −v/r).
    #[default]
    Prescribed,
    /// The spin is a degree of freedom: `J dΩ/dt = T + M_contact` ([`spin`]).
    Free,
}

/// Default polar inertia of a passenger-car wheel with its tyre, kg·m² (a 16" steel or
/// alloy wheel with a 205/55 R16 tyre: about 0.9–1.2).
pub const DEFAULT_WHEEL_INERTIA_KG_M2: f64 = 1.0;

/// `[wheel]` of a scenario.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    #[serde(default)]
    pub spin: SpinMode,
    /// Prescribed spin Ω about +z, rad/s (ISO: a forward-rolling wheel has Ω < 0). Default:
    /// the free-rolling `−v / r` with r the model's rolling radius. 0 locks the wheel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_rad_per_s: Option<f64>,
    /// Free spin: the polar inertia of wheel and tyre about the axle, kg·m²
    /// (default [`DEFAULT_WHEEL_INERTIA_KG_M2`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kg_m2: Option<f64>,
    /// Free spin: drive (> 0) or brake (< 0) torque, N·m, constant or a time table (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_nm: Option<TorqueSpec>,
}

impl WheelSpec {
    /// The spin of the run, rad/s: the prescribed one, or the free-rolling `free_rad_per_s`.
    pub fn spin_rad_per_s(&self, free_rad_per_s: f64) -> f64 {
        self.spin_rad_per_s.unwrap_or(free_rad_per_s)
    }

    /// True for a free wheel.
    pub fn is_free(&self) -> bool {
        self.spin == SpinMode::Free
    }

    /// The free wheel's state at the start (`omega0` the spin of the run), if the spin is free.
    pub fn free_spin(&self, omega0: f64) -> Option<FreeSpin> {
        self.is_free().then(|| FreeSpin::new(self.inertia_kg_m2.unwrap_or(DEFAULT_WHEEL_INERTIA_KG_M2), self.torque_nm.clone().unwrap_or_default(), omega0))
    }

    /// Field checks that need no model: `Err((field, message))`.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if let Some(w) = self.spin_rad_per_s {
            if !w.is_finite() {
                return Err(("wheel.spin_rad_per_s", format!("must be a finite number, got {w}")));
            }
        }
        if self.spin == SpinMode::Prescribed {
            if self.inertia_kg_m2.is_some() {
                return Err(("wheel.inertia_kg_m2", "is used by a free wheel only: set wheel.spin = \"free\", or remove it".into()));
            }
            if self.torque_nm.is_some() {
                return Err(("wheel.torque_nm", "is used by a free wheel only (a prescribed spin takes whatever torque it needs): set wheel.spin = \"free\", or remove it".into()));
            }
        }
        if let Some(j) = self.inertia_kg_m2 {
            if !(j.is_finite() && j > 0.0) {
                return Err(("wheel.inertia_kg_m2", format!("must be a positive number, got {j}")));
            }
        }
        if let Some(t) = &self.torque_nm {
            t.check().map_err(|e| ("wheel.torque_nm", e.message))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hub_tables_parse_with_defaults_and_refuse_unknown_fields() {
        let h: HubSpec = toml::from_str("kind = \"quarter_car\"\nspring_n_per_m = 25000.0").unwrap();
        match h {
            HubSpec::QuarterCar(q) => {
                assert_eq!(q.spring_n_per_m, 25000.0);
                assert_eq!(q.unsprung_mass_kg, 40.0);
            }
            other => panic!("{other:?}"),
        }
        let f: HubSpec = toml::from_str("kind = \"fixed\"").unwrap();
        assert!(f.is_fixed());
        let p: HubSpec = toml::from_str("kind = \"prescribed\"\nt_s = [0.0, 1.0]\ny_m = [0.0, 0.01]").unwrap();
        assert_eq!(p.kind(), "prescribed");
        assert!(toml::from_str::<HubSpec>("kind = \"quarter_car\"\nspring = 1.0").is_err());
        assert!(toml::from_str::<HubSpec>("kind = \"bogie\"").is_err());
    }
}
