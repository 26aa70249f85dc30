//! Unit conversions and sign conventions, in one place, for every stage (Ω = −v / r,
//! e1 → ISO 8855, Hz ↔ rad/s, dB).
//!
//! Everything inside the crate is SI. These functions are the only places where Hz, km/h or
//! axis permutations are converted.

use std::f64::consts::PI;

/// 2π.
pub const TWO_PI: f64 = 2.0 * PI;

/// Frequency in Hz → angular frequency in rad/s.
#[inline]
pub fn hz_to_rad_per_s(frequency_hz: f64) -> f64 {
    frequency_hz * TWO_PI
}

/// Angular frequency in rad/s → frequency in Hz.
#[inline]
pub fn rad_per_s_to_hz(omega_rad_per_s: f64) -> f64 {
    omega_rad_per_s / TWO_PI
}

/// km/h → m/s.
#[inline]
pub fn kmh_to_m_per_s(speed_kmh: f64) -> f64 {
    speed_kmh / 3.6
}

/// m/s → km/h.
#[inline]
pub fn m_per_s_to_kmh(speed_m_per_s: f64) -> f64 {
    speed_m_per_s * 3.6
}

/// The signed spin Ω about +z of a tyre rolling forward at `speed_m_per_s` (> 0 forward) with
/// rolling radius `rolling_radius_m`: Ω = −v / r (material at the bottom moves backwards).
#[inline]
pub fn spin_rad_per_s(speed_m_per_s: f64, rolling_radius_m: f64) -> f64 {
    -speed_m_per_s / rolling_radius_m
}

/// Forward speed of a tyre with spin Ω and rolling radius r: v = −Ω r.
#[inline]
pub fn speed_m_per_s_from_spin(omega_rad_per_s: f64, rolling_radius_m: f64) -> f64 {
    -omega_rad_per_s * rolling_radius_m
}

/// Sign of the material-angle increment from the contact point towards the *downstream*
/// side (where material goes): material moves along θ at dθ/dt = Ω, so it is sign(Ω).
/// For forward travel (Ω < 0) that is decreasing θ from the bottom: the trailing side.
#[inline]
pub fn downstream_dtheta_sign(omega_rad_per_s: f64) -> f64 {
    omega_rad_per_s.signum()
}

/// Vector components in the model frame e1 (x forward, y up, z right) → ISO 8855 vehicle
/// axes (X forward, Y left, Z up). A proper rotation, so it maps forces and moments alike.
#[inline]
/// A power-like quantity (PSD, band power) in dB: `10 log10 x`, with `x` floored at `floor`
/// (so that a zero draws at a level, not −∞).
pub fn power_db(x: f64, floor: f64) -> f64 {
    10.0 * x.max(floor).log10()
}

/// An amplitude (a receptance, a spectrum line) in dB: `20 log10 x`, with `x` floored at
/// `floor`.
pub fn amplitude_db(x: f64, floor: f64) -> f64 {
    20.0 * x.max(floor).log10()
}

pub fn e1_to_iso8855(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[2], v[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_travel_spins_negative_about_z() {
        let omega = spin_rad_per_s(kmh_to_m_per_s(60.0), 0.3);
        assert!(omega < 0.0, "Ω = {omega}");
        assert!((speed_m_per_s_from_spin(omega, 0.3) - 60.0 / 3.6).abs() < 1e-12);
        // The material velocity at the bottom point (0, -r) is Ω ẑ × r = (Ω r, 0): backwards.
        let r = 0.3;
        let (x, y) = (0.0, -r);
        let vx_bottom = omega * -y; // (Ω ẑ × r)_x = −Ω y
        let _ = x;
        assert!(vx_bottom < 0.0, "vx at the bottom = {vx_bottom}, expected < 0");
    }

    #[test]
    fn downstream_is_the_trailing_side_for_forward_travel() {
        let r = 0.3;
        let omega = spin_rad_per_s(kmh_to_m_per_s(60.0), r);
        let theta_c = -std::f64::consts::FRAC_PI_2; // contact point at the bottom
        let theta_down = theta_c + 0.1 * downstream_dtheta_sign(omega);
        let x_down = r * theta_down.cos();
        assert!(x_down < 0.0, "downstream point at x = {x_down}, expected behind the hub (x < 0)");
        // A material point now at the contact point is later found at the downstream side.
        let later = theta_c + omega * 1e-3;
        assert!(r * later.cos() < 0.0, "material moved to x = {}", r * later.cos());
    }

    #[test]
    fn iso8855_is_a_proper_rotation() {
        // Images of e_x, e_y, e_z must form a right-handed orthonormal triad.
        let ex = e1_to_iso8855([1.0, 0.0, 0.0]);
        let ey = e1_to_iso8855([0.0, 1.0, 0.0]);
        let ez = e1_to_iso8855([0.0, 0.0, 1.0]);
        let cross = [
            ex[1] * ey[2] - ex[2] * ey[1],
            ex[2] * ey[0] - ex[0] * ey[2],
            ex[0] * ey[1] - ex[1] * ey[0],
        ];
        assert_eq!(cross, ez, "e_x × e_y must map to e_z");
        // Up in e1 is Z up in ISO; the axle (+z, right) is −Y (Y points left).
        assert_eq!(ey, [0.0, 0.0, 1.0]);
        assert_eq!(ez, [0.0, -1.0, 0.0]);
    }

    #[test]
    fn hz_and_rad_per_s_round_trip() {
        let f = 123.456;
        assert!((rad_per_s_to_hz(hz_to_rad_per_s(f)) - f).abs() < 1e-12 * f);
    }
}
