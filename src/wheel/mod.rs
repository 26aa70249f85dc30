//! The wheel as a rigid body: the hub's boundary condition (`[hub]`: a fixed axle, prescribed
//! motion, or a quarter car) coupled to the tyre's modes (DESIGN.md §7b).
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

pub mod coupled;
pub mod pose;
pub mod prescribed;
pub mod suspension;

pub use coupled::{Coupled, HubCoord, KnownInput, Participation};
pub use prescribed::{HubMotion, PrescribedSpec};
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
