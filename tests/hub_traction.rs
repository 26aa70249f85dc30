//! A moving hub with the contact beyond the vertical (road normals, friction): the coupled
//! tyre-and-hub state through the same contact step as a fixed hub. Each against a second
//! path: a rim prescribed at rest against the fixed hub, a hub pushed forward against a fixed
//! hub at the same slip (only relative motion counts), and a quarter car's fore–aft bushing
//! against the force it must hold (the unsprung mass's momentum).

use crate::util;
use rolltyre::contact::simulate::{HubRecord, Simulation};

const FLAT: &str = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";
const BUMP: &str = "road={ spacing_m = 0.001, lead_in_m = 0.6, section = [{ kind = \"cosine_bump\", height_m = 0.004, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";
const V: f64 = 30.0 / 3.6;
/// Near the free-rolling spin of the default ring at 30 km/h with μ = 1 (the end-of-step
/// brush's; the midpoint brush's is −27.4596 rad/s, docs/wheel.md): Fx is tens of newtons, far
/// from saturation.
const FREE_ROLLING: &str = "wheel.spin_rad_per_s=-27.4617";

fn sim(sets: &[&str]) -> Simulation {
    util::default_sim(sets)
}

fn mean(r: &[HubRecord], from: f64, f: impl Fn(&HubRecord) -> f64) -> f64 {
    let t: Vec<&HubRecord> = r.iter().filter(|x| x.t_s >= from).collect();
    t.iter().map(|x| f(x)).sum::<f64>() / t.len() as f64
}

/// The fixed hub's and the rim-held-still run's wrench components `comps` (index, name) agree
/// to 1e-6 of each component's range over the run, and each moves by more than `min_range`.
fn same_wrench(fixed: &[HubRecord], rest: &[HubRecord], comps: &[(usize, &str)], min_range: f64) {
    assert_eq!(fixed.len(), rest.len());
    for &(c, name) in comps {
        let (lo, hi) = fixed.iter().map(|x| x.wrench[c]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let worst = fixed.iter().zip(rest).map(|(a, b)| (a.wrench[c] - b.wrench[c]).abs()).fold(0.0, f64::max);
        eprintln!("{name}: fixed hub {lo:.3}..{hi:.3}, rim prescribed at rest differs by at most {worst:.3e}");
        assert!(hi - lo > min_range, "{name} hardly moves ({lo}..{hi}): the test needs a response");
        assert!(worst < 1e-6 * (hi - lo).max(hi.abs()), "{name}: prescribed-at-rest vs fixed hub differ by {worst:e} (range {lo}..{hi})");
    }
}

#[test]
fn a_rim_prescribed_at_rest_rolls_as_the_fixed_hub_with_road_normals_and_friction() {
    // The coupled system (tyre modes relative to the rim, the rim's acceleration an input) is a
    // second discretisation of the same model: real first-order form, its own eigenvectors. With
    // the rim held still it must give the fixed hub's forces over a 4 mm bump, where the road
    // normals tilt and the tread slides.
    let common = ["speed_kmh=30", BUMP, "duration_s=0.12", "contact.friction.mu=1.0", "contact.normal=\"road\"", FREE_ROLLING];
    let fixed = util::records(&sim(&common));
    let mut sets = common.to_vec();
    sets.push("hub={ kind = \"prescribed\", t_s = [0.0, 0.2], y_m = [0.0, 0.0], x_m = [0.0, 0.0] }");
    let rest = util::records(&sim(&sets));
    same_wrench(&fixed, &rest, &[(0, "Fx"), (2, "Fz"), (4, "My")], 10.0);
    let slide = |r: &[HubRecord]| r.iter().map(|x| x.friction_power_w).fold(0.0, f64::max);
    assert!(slide(&fixed) > 0.0, "the tread never slid: the comparison does not reach the slip branch");
    assert!((slide(&fixed) - slide(&rest)).abs() < 1e-6 * slide(&fixed), "peak friction power {} vs {}", slide(&fixed), slide(&rest));
}

#[test]
fn a_hub_pushed_forward_brakes_the_tread_as_a_fixed_hub_at_the_same_slip() {
    // Only the motion relative to the road counts: a rim driven forward at δv on top of the
    // run's speed v, spinning at Ω, slips as a fixed hub whose wheel spins at Ω/(1 + δ). The
    // prescribed path takes the rim's motion into the road lookup and the tread's slip; the
    // fixed path has it in the spin alone.
    let delta = 0.002;
    let omega = -27.4617f64;
    let t_end = 0.5;
    let push = format!("hub={{ kind = \"prescribed\", t_s = [0.0, {t_end}], x_m = [0.0, {:e}], y_m = [0.0, 0.0] }}", delta * V * t_end);
    let spin = format!("wheel.spin_rad_per_s={omega:e}");
    let common = ["speed_kmh=30", FLAT, "duration_s=0.45", "contact.friction.mu=1.0"];
    let mut a = common.to_vec();
    a.extend([spin.as_str(), push.as_str()]);
    let pushed = util::records(&sim(&a));
    let spin_b = format!("wheel.spin_rad_per_s={:e}", omega / (1.0 + delta));
    let mut b = common.to_vec();
    b.push(&spin_b);
    let slower = util::records(&sim(&b));
    let mut c = common.to_vec();
    c.push(&spin);
    let reference = util::records(&sim(&c));
    let from = 0.3;
    let (fa, fb, f0) = (mean(&pushed, from, |x| x.wrench[0]), mean(&slower, from, |x| x.wrench[0]), mean(&reference, from, |x| x.wrench[0]));
    let hub_x = pushed.last().unwrap().hub.unwrap().x_m;
    eprintln!("mean Fx over t ≥ {from} s: rim pushed at {delta} v {fa:.3} N; fixed hub at Ω/(1+δ) {fb:.3} N; fixed hub at Ω {f0:.3} N (hub x at the end {hub_x:.5} m)");
    // The push brakes the wheel: the force must move by the slip's share, and both paths agree
    // on that change to 1 %.
    assert!(fb - f0 < -100.0, "the slower spin hardly brakes ({f0} → {fb} N): the test needs a slip response");
    assert!(((fa - f0) - (fb - f0)).abs() < 0.01 * (fb - f0).abs(), "Fx change from the push {:.3} N vs from the slower spin {:.3} N", fa - f0, fb - f0);
    assert!((hub_x - delta * V * 0.45).abs() < 1e-9, "hub x {hub_x} vs the prescribed {}", delta * V * 0.45);
}

#[test]
fn a_free_wheel_on_a_quarter_car_holds_its_rolling_resistance_in_the_fore_aft_bushing() {
    // Steady free rolling on a quarter car: the wheel carrier's mean acceleration vanishes, so
    // the bushing holds the tyre's mean Fx, x̄ = F̄x / k_x (the unsprung mass's momentum); the
    // free wheel's torque balance about the moving axle gives My = 0; and the rolling
    // resistance is the fixed hub's at the same load. A fixed hub at the static height rolls
    // at about 3529 N, the quarter car at its static load: the fixed hub is run again at the
    // height that brings its rolling load to the quarter car's (a prescribed spin would not do
    // as the comparison: the hub's 0.1 mm of rise changes the rolling radius by enough to move
    // Fx by tens of N through the slip stiffness, 2.7e5 N).
    let k_x = 3e5;
    let common = ["speed_kmh=30", FLAT, "duration_s=1.2", "contact.friction.mu=1.0", FREE_ROLLING, "wheel.spin=\"free\""];
    let from = 0.9;
    let first = util::records(&sim(&common));
    let load = sim(&["duration_s=0.001"]).statics.total_n;
    let rolling = mean(&first, from, |x| x.wrench[2]);
    let matched = format!("load_n={:e}", load * load / rolling);
    let mut f = common.to_vec();
    f.push(&matched);
    let fixed = util::records(&sim(&f));
    let mut q = common.to_vec();
    let kx = format!("hub={{ kind = \"quarter_car\", bushing_x_n_per_m = {k_x:e} }}");
    q.push(&kx);
    let car = util::records(&sim(&q));
    let fx = |x: &HubRecord| x.wrench[0];
    let fz = |x: &HubRecord| x.wrench[2];
    let (f_car, f_fixed) = (mean(&car, from, fx), mean(&fixed, from, fx));
    let (z_car, z_fixed) = (mean(&car, from, fz), mean(&fixed, from, fz));
    let x_bar = mean(&car, from, |x| x.hub.unwrap().x_m);
    let my = mean(&car, from, |x| x.wrench[4]);
    eprintln!(
        "free rolling: quarter car Fx {f_car:.3} N at Fz {z_car:.1} N (RR coefficient {:.5}), fixed hub Fx {f_fixed:.3} N at Fz {z_fixed:.1} N ({:.5}); bushing x̄ {x_bar:.4e} m → k_x x̄ = {:.3} N; quarter car My {my:.4} N·m",
        -f_car / z_car,
        -f_fixed / z_fixed,
        k_x * x_bar
    );
    assert!(f_fixed < -10.0, "no rolling resistance to hold ({f_fixed} N)");
    assert!((k_x * x_bar - f_car).abs() < 0.01 * f_car.abs(), "bushing force {:.3} N vs the tyre's mean Fx {f_car:.3} N", k_x * x_bar);
    assert!(my.abs() < 1e-2, "a free wheel on the quarter car: steady My {my:.5} N·m, expected 0");
    assert!((z_car - z_fixed).abs() < 2e-3 * z_car, "the loads were not matched: {z_car} vs {z_fixed} N");
    assert!((f_car - f_fixed).abs() < 0.01 * f_fixed.abs(), "rolling resistance at the same load: quarter car {f_car:.3} N vs fixed hub {f_fixed:.3} N");
    assert!(car.iter().all(|x| x.wheel.is_some()), "a moving hub with friction writes the wheel columns");
}

#[test]
fn a_3d_tyre_on_a_rim_prescribed_at_rest_gives_the_fixed_hubs_wrench_over_a_half_width_cleat() {
    // The shipped 3D base over the cleat under its right half (road normals, friction): the
    // lateral block's forces reach the hub through the coupled state's lateral momentum row
    // (the rim is held laterally), and the 3D base's hub force comes from the momentum balance
    // on either hub. Fy and Mx appear, and both hubs give the same wrench.
    let road = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("roads/cleat-right-half-3d.road.toml");
    let road = format!("road={}", toml::Value::String(road.to_string_lossy().into_owned()));
    let common = [
        "tyre=\"torus-coarse\"",
        road.as_str(),
        "speed_kmh=20",
        "duration_s=0.3",
        "load_n=2000",
        "contact.window_deg=30",
        "contact.stiffness_n_per_m=1e5",
        "contact.footprint_half_width_m=0.02",
        "contact.normal=\"road\"",
        "contact.friction.mu=1.0",
    ];
    let fixed = util::records(&sim(&common));
    let mut sets = common.to_vec();
    sets.push("hub={ kind = \"prescribed\", t_s = [0.0, 0.4], y_m = [0.0, 0.0] }");
    let rest = util::records(&sim(&sets));
    same_wrench(&fixed, &rest, &[(0, "Fx"), (1, "Fy"), (2, "Fz"), (3, "Mx")], 1.0);
}

#[test]
fn over_a_cleat_the_tyres_work_on_the_wheel_carrier_is_its_energy_and_the_bushings_dissipation() {
    // The fore–aft equation of the wheel carrier (the unsprung mass less the tyre model's own,
    // which moves in the tyre's momentum): (m_u − m_t) ẍ = F_x − c_x ẋ − k_x x, with F_x the hub
    // force that hub.csv exports (the rim reactions). Over the cleat with friction, the work of
    // F_x on the carrier, ∫ F_x ẋ dt (trapezoidal over the samples), must be the change of its
    // kinetic and bushing energy plus the bushing damper's dissipation ∫ c_x ẋ² dt.
    let cleat = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("roads/cleat-10mm-x-20mm.road.toml");
    let road = format!("road={}", toml::Value::String(cleat.to_string_lossy().into_owned()));
    let s = sim(&["speed_kmh=30", &road, "road_start_m=0.3", "duration_s=0.3", "contact.normal=\"road\"", "contact.friction.mu=1.0", FREE_ROLLING, "hub.kind=\"quarter_car\""]);
    let hub = s.hub.as_ref().unwrap();
    let rolltyre::wheel::HubSpec::QuarterCar(qc) = &s.scenario.hub else { panic!("a quarter car") };
    let (k, c) = (qc.bushing_x_n_per_m, qc.bushing_x_n_s_per_m);
    let m = qc.unsprung_mass_kg - hub.participation.tyre_mass_kg;
    let r = util::records(&s);
    let (mut work, mut dissipated, mut scale) = (0.0, 0.0, 0.0);
    for w in r.windows(2) {
        let (a, b) = (w[0].hub.unwrap(), w[1].hub.unwrap());
        let dt = w[1].t_s - w[0].t_s;
        let p = 0.5 * (w[0].wrench[0] * a.vx_m_per_s + w[1].wrench[0] * b.vx_m_per_s) * dt;
        work += p;
        scale += p.abs();
        dissipated += 0.5 * c * (a.vx_m_per_s.powi(2) + b.vx_m_per_s.powi(2)) * dt;
    }
    let energy = |h: rolltyre::contact::hub::HubSample| 0.5 * m * h.vx_m_per_s.powi(2) + 0.5 * k * h.x_m.powi(2);
    let stored = energy(r.last().unwrap().hub.unwrap()) - energy(r[0].hub.unwrap());
    let residual = work - stored - dissipated;
    let x_max = r.iter().map(|x| x.hub.unwrap().x_m.abs()).fold(0.0, f64::max);
    eprintln!("wheel carrier over the cleat: work of Fx {work:.6e} J (∫|Fx ẋ| {scale:.4e} J), stored {stored:.6e} J, bushing damper {dissipated:.6e} J, residual {residual:.3e} J; hub x up to {x_max:.3e} m");
    assert!(x_max > 1e-4, "the hub hardly moves fore and aft ({x_max} m): nothing to balance");
    assert!(residual.abs() < 1e-5 * scale, "energy of the wheel carrier: residual {residual:e} J of {scale:e} J moved");
}
