//! The wheel: the rim's spin about the axle.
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
//! turns into a tangential force. Ω = −v/r (the default) is today's free-rolling case.

use serde::{Deserialize, Serialize};

/// How the rim's spin is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpinMode {
    /// The spin is given (`spin_rad_per_s`, default the free-rolling −v/r).
    #[default]
    Prescribed,
}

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
}

impl WheelSpec {
    /// The spin of the run, rad/s: the prescribed one, or the free-rolling `free_rad_per_s`.
    pub fn spin_rad_per_s(&self, free_rad_per_s: f64) -> f64 {
        match self.spin {
            SpinMode::Prescribed => self.spin_rad_per_s.unwrap_or(free_rad_per_s),
        }
    }

    /// Field checks that need no model: `Err((field, message))`.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if let Some(w) = self.spin_rad_per_s {
            if !w.is_finite() {
                return Err(("wheel.spin_rad_per_s", format!("must be a finite number, got {w}")));
            }
        }
        Ok(())
    }
}
