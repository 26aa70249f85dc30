//! The rim's pose and the wrench transforms: small fixed-size geometry in nalgebra's types.
//!
//! * The **rim pose** in the road frame: the hub frame e1 is the road frame translated to the
//!   hub centre `(s₀ + v t + x_u, −road_offset, h_hub + y_u)` (road axes: x along the road,
//!   y to the left, z up, as the MCAP's `road` frame) and turned by the fixed rotation that
//!   takes e1 (x forward, y up, z right) to those axes; the wheel frame turns with the rim
//!   about e1's +z by the wheel angle φ (φ̇ = Ω).
//! * **Wrench transforms**: a force F and moment M about point o, moved to point p, keep F and
//!   become `M_p = M_o + (o − p) × F`; a change of axes rotates both.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// e1 (x forward, y up, z right) to ISO 8855 / the road frame (X forward, Y left, Z up):
/// `X = x, Y = −z, Z = y`, the rotation by +90° about x.
pub fn e1_to_road() -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0))
}

/// The hub frame's pose in the road frame: translation to the hub centre (road axes, m) and
/// the e1 → road rotation.
pub fn hub_pose(centre_road_m: [f64; 3]) -> Isometry3<f64> {
    let r = e1_to_road();
    Isometry3::from_parts(Translation3::new(centre_road_m[0], centre_road_m[1], centre_road_m[2]), UnitQuaternion::from_rotation_matrix(&r))
}

/// The wheel frame relative to the hub frame: the rim turned by φ about e1's +z.
pub fn wheel_in_hub(angle_rad: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_rad)
}

/// A force and a moment about a reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl Wrench {
    pub fn new(f: [f64; 3], m: [f64; 3]) -> Wrench {
        Wrench { force: Vector3::from(f), moment: Vector3::from(m) }
    }

    /// The same wrench about point `p`, given it is about `o`: `M_p = M_o + (o − p) × F`.
    pub fn moved(&self, o: &Vector3<f64>, p: &Vector3<f64>) -> Wrench {
        Wrench { force: self.force, moment: self.moment + (o - p).cross(&self.force) }
    }

    /// Both vectors in rotated axes.
    pub fn rotated(&self, r: &Rotation3<f64>) -> Wrench {
        Wrench { force: r * self.force, moment: r * self.moment }
    }

    /// `[fx, fy, fz, mx, my, mz]`.
    pub fn to_array(&self) -> [f64; 6] {
        [self.force.x, self.force.y, self.force.z, self.moment.x, self.moment.y, self.moment.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn e1_to_road_is_the_iso8855_map_and_a_proper_rotation() {
        let r = e1_to_road();
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-15);
        for v in [[1.0, 2.0, 3.0], [-0.3, 0.7, 5.0]] {
            let a = r * Vector3::from(v);
            let b = crate::units::e1_to_iso8855(v);
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-15, "{v:?}: rotation {a:?} vs units {b:?}");
            }
        }
        // The same rotation as +90° about x.
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        assert!((rx.matrix() - r.matrix()).abs().max() < 1e-15);
    }

    #[test]
    fn hub_pose_maps_the_hub_centre_and_axes_into_the_road_frame() {
        let p = hub_pose([10.0, -0.2, 0.3]);
        let centre = p * nalgebra::Point3::origin();
        assert!((centre.coords - Vector3::new(10.0, -0.2, 0.3)).norm() < 1e-15);
        // e1's y (up) is the road's z; e1's z (axle, right) the road's −y.
        let up = p * nalgebra::Point3::new(0.0, 1.0, 0.0);
        assert!((up.coords - Vector3::new(10.0, -0.2, 1.3)).norm() < 1e-14, "{up:?}");
        let right = p * nalgebra::Point3::new(0.0, 0.0, 1.0);
        assert!((right.coords - Vector3::new(10.0, -1.2, 0.3)).norm() < 1e-14, "{right:?}");
    }

    #[test]
    fn wheel_angle_turns_the_bottom_point_backwards_for_forward_rolling() {
        // Ω < 0 rolling forward: after a small negative angle the bottom (0, −r) moves to −x.
        let q = wheel_in_hub(-0.1);
        let p = q * Vector3::new(0.0, -0.3, 0.0);
        assert!(p.x < 0.0 && (p.norm() - 0.3).abs() < 1e-15, "{p:?}");
    }

    #[test]
    fn moving_a_wrench_keeps_the_moment_of_each_force_about_the_new_point() {
        // A unit upward force at (0.1, −0.3, 0): about the origin M = r × F; about p it is
        // (r − p) × F; moving the origin's wrench to p must give that.
        let r = Vector3::new(0.1, -0.3, 0.0);
        let f = Vector3::new(0.0, 1.0, 0.0);
        let w0 = Wrench { force: f, moment: r.cross(&f) };
        let p = Vector3::new(-0.05, 0.2, 0.02);
        let wp = w0.moved(&Vector3::zeros(), &p);
        assert!((wp.moment - (r - p).cross(&f)).norm() < 1e-15, "{:?}", wp.moment);
        assert_eq!(wp.force, f);
    }
}
