//! The Green's-function path on a moving hub against the modal path (issue 17): the rim-fixed
//! tyre's Green's functions (inverse FFT of its receptance, with two more channels for the
//! rim's acceleration) beside the hub's coordinates, against the coupled tyre-and-hub system's
//! exact first-order hold. The two share the model, not the method: the tyre's response is an
//! inverse FFT of H(ω, Ω) on one path and the coupled eigen-decomposition on the other.

use rolltyre::contact::simulate::{HubRecord, Simulation};

const BUMP: &str = "road={ spacing_m = 0.001, lead_in_m = 2.5, section = [{ kind = \"cosine_bump\", height_m = 0.002, length_m = 0.1 }, { kind = \"flat\", length_m = 10.0 }] }";

/// The bound on RMS(modal − green) / RMS(fluctuation). What separates the paths is the rim
/// acceleration's linear interpolation between samples in the Green path: measured 5e-8 …
/// 6e-7 (2026-12-17). Leaving the acceleration channels out (the tyre then feels no inertial
/// load from its rim) gives 4e-3 … 1.2e-2, which the fixed hub's 1 % bound would not catch.
const REL: f64 = 1e-5;

fn runs(sets: &[&str]) -> (Simulation, Vec<HubRecord>, Vec<HubRecord>) {
    let mut m = sets.to_vec();
    m.push("solver=\"modal\"");
    let modal = crate::util::default_sim(&m);
    let mut g = sets.to_vec();
    g.push("solver=\"green\"");
    let green_sim = crate::util::default_sim(&g);
    let green = crate::util::records(&green_sim);
    (green_sim, crate::util::records(&modal), green)
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for x in v {
        s += x * x;
        n += 1.0;
    }
    (s / n).sqrt()
}

/// RMS of path difference against RMS of the modal path's fluctuation, for one quantity:
/// asserts the difference below `rel` of the fluctuation and the fluctuation above `floor`.
fn agree(name: &str, modal: &[HubRecord], green: &[HubRecord], f: impl Fn(&HubRecord) -> f64, rel: f64, floor: f64) -> f64 {
    assert_eq!(modal.len(), green.len());
    let f0 = f(&modal[0]);
    let fluct = rms(modal.iter().map(|r| f(r) - f0));
    let diff = rms(modal.iter().zip(green).map(|(a, b)| f(a) - f(b)));
    eprintln!("{name}: RMS(modal − green) {diff:.3e} of RMS fluctuation {fluct:.4e} ({:.2e})", diff / fluct);
    assert!(fluct > floor, "{name}: the run hardly moves it (RMS fluctuation {fluct:e}): the test needs a response");
    assert!(diff < rel * fluct, "{name}: RMS(modal − green) = {diff:e} vs RMS fluctuation {fluct:e} (bound {rel})");
    diff / fluct
}

#[test]
fn on_a_quarter_car_the_green_path_equals_the_modal_path_over_a_bump() {
    // The wheel hop (≈ 12 Hz) and the body (≈ 1.3 Hz) are the hub's; the tyre's modes ride on
    // them. The static loads agree (one equilibrium), then Fz, the hub's travel and the
    // body's acceleration over a 2 mm bump at 60 km/h.
    let (gs, modal, green) = runs(&["speed_kmh=60", BUMP, "duration_s=0.3", "hub.kind=\"quarter_car\""]);
    assert!(gs.green.as_ref().is_some_and(|(g, _)| g.n_points == gs.points.len() + 2), "the Green path did not take the rim's acceleration channels");
    assert!((modal[0].wrench[2] - green[0].wrench[2]).abs() < 1e-6 * modal[0].wrench[2].abs(), "static Fz {} vs {}", modal[0].wrench[2], green[0].wrench[2]);
    agree("Fz", &modal, &green, |r| r.wrench[2], REL, 10.0);
    agree("hub y", &modal, &green, |r| r.hub.unwrap().y_m, REL, 1e-5);
    agree("sprung acceleration", &modal, &green, |r| r.hub.unwrap().sprung_acc_m_per_s2, REL, 1e-3);
}

#[test]
fn on_a_quarter_car_with_friction_road_normals_and_a_free_wheel_the_green_path_equals_the_modal_path() {
    // The Cartesian blocks: the fore–aft bushing takes Fx's swing over the bump, the tread
    // slides at its crest, and the free wheel's spin follows the tyre's moment.
    let (_, modal, green) = runs(&["speed_kmh=30", BUMP, "road_start_m=2.3", "duration_s=0.12", "contact.friction.mu=1.0", "contact.normal=\"road\"", "wheel.spin=\"free\"", "hub.kind=\"quarter_car\""]);
    agree("Fx", &modal, &green, |r| r.wrench[0], REL, 5.0);
    agree("Fz", &modal, &green, |r| r.wrench[2], REL, 10.0);
    agree("hub x", &modal, &green, |r| r.hub.unwrap().x_m, REL, 1e-6);
    agree("wheel speed", &modal, &green, |r| r.wheel.unwrap().speed_rad_per_s, REL, 1e-3);
}

#[test]
fn on_a_prescribed_rim_the_green_path_equals_the_modal_path() {
    // The rim lowered by 1 mm and raised again over 40 ms on a flat road: the rim's
    // acceleration loads the tyre through −Γ ÿ, its travel presses the patch.
    let flat = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 10.0 }] }";
    let t: Vec<f64> = (0..=20).map(|i| 0.005 * i as f64).collect();
    let dip = |t: f64| if (0.01..=0.05).contains(&t) { -0.0005 * (1.0 - (2.0 * std::f64::consts::PI * (t - 0.01) / 0.04).cos()) } else { 0.0 };
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let y: Vec<f64> = t.iter().map(|&t| dip(t)).collect();
    let hub = format!("hub={{ kind = \"prescribed\", t_s = [{}], y_m = [{}] }}", list(&t), list(&y));
    let (_, modal, green) = runs(&["speed_kmh=30", flat, "duration_s=0.08", &hub]);
    agree("Fz", &modal, &green, |r| r.wrench[2], REL, 10.0);
}
