//! Contact beyond the vertical: forces along the road normal, brush friction with stick and
//! slip, the prescribed wheel spin, the step's stability bound and the penalty per unit area.

use crate::util::{self, TempDir};
use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::{HubRecord, Simulation};

fn sim(sets: &[&str]) -> Simulation {
    util::default_sim(sets)
}

fn records(s: &Simulation) -> Vec<HubRecord> {
    util::records(s)
}

const FLAT: &str = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";
const BUMP: &str = "road={ spacing_m = 0.001, lead_in_m = 2.2, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";

fn mean(r: &[HubRecord], k: usize) -> f64 {
    r.iter().map(|x| x.wrench[k]).sum::<f64>() / r.len() as f64
}

fn rms_about_mean(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn friction_off_and_the_prescribed_free_rolling_spin_reproduce_the_frictionless_run_exactly() {
    // The default scenario (ISO 8608 road), short: mu = 0 and spin = "prescribed" at its
    // default are today's run, bit for bit.
    let base = records(&sim(&["duration_s=0.05"]));
    let same = records(&sim(&["duration_s=0.05", "contact.friction.mu=0.0", "wheel.spin=\"prescribed\""]));
    assert_eq!(base, same, "mu = 0 changed the run");
    // An explicit free-rolling spin equals the default one.
    let s = sim(&["duration_s=0.05"]);
    let explicit = format!("wheel.spin_rad_per_s={:e}", s.omega_rad_per_s);
    assert_eq!(base, records(&sim(&["duration_s=0.05", &explicit])));
    // The general solve (Cartesian force blocks, normals from the road) on a level road is the
    // vertical contact: a second code path, agreeing to round-off.
    let a = records(&sim(&["duration_s=0.05", FLAT, "speed_kmh=60"]));
    let b_sim = sim(&["duration_s=0.05", FLAT, "speed_kmh=60", "contact.normal=\"road\""]);
    assert_eq!(b_sim.dirs, 2, "the ring has x and y DOFs: blocks [y; x]");
    let b = records(&b_sim);
    let fz = a[0].wrench[2];
    for (x, y) in a.iter().zip(&b) {
        for k in 0..6 {
            assert!((x.wrench[k] - y.wrench[k]).abs() < 1e-12 * fz, "t = {}: component {k}: vertical {} vs road normal {}", x.t_s, x.wrench[k], y.wrench[k]);
        }
    }
}

/// A road file: a profile `h(s)` on [0, len] at spacing ds.
fn write_profile(dir: &TempDir, name: &str, len: f64, ds: f64, h: impl Fn(f64) -> f64) -> String {
    let mut text = String::from("s_m,height_m\n");
    let n = (len / ds).round() as usize;
    for i in 0..=n {
        let s = i as f64 * ds;
        text.push_str(&format!("{s:.6},{:.9}\n", h(s)));
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    format!("road={}", toml::Value::String(p.to_string_lossy().into_owned()))
}

#[test]
fn on_a_uniform_slope_the_frictionless_hub_force_leans_back_by_the_slope() {
    // Standing on a plane h = a·s, frictionless: the contact force is along the normal
    // (−a, 1)/√(1+a²) at every point, so the hub force has Fx/Fz = −a exactly, whatever
    // the load distribution (closed form). The rim reactions must show it once the start
    // transient (the preload is vertical) has died out.
    let dir = TempDir::new("slope");
    let a = 0.05;
    let road = write_profile(&dir, "ramp.csv", 3.0, 0.002, |s| a * s);
    let s = sim(&["speed_kmh=0", &road, "road_start_m=1.5", "duration_s=0.4", "sample_rate_hz=10000", "contact.normal=\"road\""]);
    let r = records(&s);
    let tail = &r[r.len() * 3 / 4..];
    let (fx, fz) = (mean(tail, 0), mean(tail, 2));
    eprintln!("slope {a}: Fx {fx:.3} N, Fz {fz:.3} N, Fx/Fz {:.6}", fx / fz);
    assert!(((fx / fz) + a).abs() < 1e-3 * a, "Fx/Fz = {} expected {}", fx / fz, -a);
    // The vertical contact has no horizontal force on the same road.
    let v = records(&sim(&["speed_kmh=0", &road, "road_start_m=1.5", "duration_s=0.4", "sample_rate_hz=10000"]));
    let fxv = mean(&v[v.len() * 3 / 4..], 0);
    assert!(fxv.abs() < 1e-6 * fz, "vertical contact: Fx {fxv} N");
}

#[test]
fn a_locked_wheel_on_a_moving_road_slides_at_minus_mu() {
    // Ω = 0 while the road moves at 30 km/h: every element slides, F_t = −μ F_n at each point,
    // and the hub sees Fx = −μ Fz once the elements have saturated (Coulomb, closed form).
    let mu = 0.8;
    let s = sim(&["speed_kmh=30", FLAT, "duration_s=0.1", "wheel.spin_rad_per_s=0", "contact.friction.mu=0.8"]);
    assert_eq!(s.omega_rad_per_s, 0.0);
    let out = s.run(None, |_| {}).unwrap();
    let tail = &out.records[out.records.len() / 2..];
    let ratio = mean(tail, 0) / mean(tail, 2);
    eprintln!("locked wheel: Fx/Fz = {ratio:.5} (expected {})", -mu);
    assert!((ratio + mu).abs() < 0.01 * mu, "steady Fx/Fz = {ratio}, expected {}", -mu);
    // The contact itself: the total shear is −μ times the total normal force, every step.
    for x in tail {
        assert!((x.shear_force_n + mu * x.contact_force_n).abs() < 1e-6 * x.contact_force_n, "t = {}: shear {} vs −μ·{}", x.t_s, x.shear_force_n, x.contact_force_n);
    }
    // The rig puts in F·v: all of it is dissipated by sliding (power balance of the contact).
    let p_fric = tail.iter().map(|x| x.friction_power_w).sum::<f64>() / tail.len() as f64;
    let p_in = -tail.iter().map(|x| x.shear_force_n).sum::<f64>() / tail.len() as f64 * s.speed_m_per_s;
    assert!((p_fric - p_in).abs() < 1e-3 * p_in, "friction dissipation {p_fric} W vs μ F_n v = {p_in} W");
}

#[test]
fn driving_and_braking_give_an_antisymmetric_slip_curve_that_saturates_at_mu_fz() {
    // Prescribed spin Ω = −(1 + κ) v / r (κ > 0 drives, κ < 0 brakes), μ = 1.
    let v = 30.0 / 3.6;
    let s0 = sim(&["duration_s=0.001"]);
    let r = s0.base.rolling_radius_m;
    let fx_at = |kappa: f64| {
        let spin = format!("wheel.spin_rad_per_s={:e}", -(1.0 + kappa) * v / r);
        let s = sim(&["speed_kmh=30", FLAT, "duration_s=0.08", &spin, "contact.friction.mu=1.0"]);
        let rec = records(&s);
        let tail = &rec[rec.len() / 2..];
        (mean(tail, 0), mean(tail, 2))
    };
    let (f0, fz) = fx_at(0.0);
    let (fp, _) = fx_at(0.002);
    let (fm, _) = fx_at(-0.002);
    let (fsat, fzs) = fx_at(0.3);
    eprintln!("slip curve: Fx(0) {f0:.2} N, Fx(+0.2 %) {fp:.2} N, Fx(−0.2 %) {fm:.2} N, Fx(30 %) {fsat:.2} N of μFz {fzs:.1} N");
    // Driving pushes the hub forward, braking backward, symmetric about free rolling.
    assert!(fp > f0 && fm < f0, "Fx(+κ) {fp}, Fx(0) {f0}, Fx(−κ) {fm}");
    let asym = ((fp - f0) + (fm - f0)).abs() / (fp - fm).abs();
    assert!(asym < 0.05, "Fx(κ) − Fx(0) is not antisymmetric: {:.3} and {:.3} N", fp - f0, fm - f0);
    // Saturation at large slip: everything slides, Fx → μ Fz.
    assert!((fsat - fzs).abs() < 0.02 * fzs, "Fx at 30 % slip {fsat} N vs μFz {fzs} N");
    let _ = fz;
}

#[test]
fn green_and_modal_paths_agree_over_a_bump_with_friction_and_road_normals() {
    let common = ["speed_kmh=60", BUMP, "duration_s=0.12", "contact.friction.mu=0.8", "contact.normal=\"road\""];
    let run = |solver: &str| {
        let mut sets = common.to_vec();
        sets.push(solver);
        records(&sim(&sets))
    };
    let modal = run("solver=\"modal\"");
    let green = run("solver=\"green\"");
    for (k, name) in [(0usize, "Fx"), (2, "Fz")] {
        let x: Vec<f64> = modal.iter().map(|r| r.wrench[k]).collect();
        let fluct = rms_about_mean(&x);
        let diff = (modal.iter().zip(&green).map(|(a, b)| (a.wrench[k] - b.wrench[k]).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        eprintln!("green vs modal with friction, {name}: RMS difference {diff:.3e} N of {fluct:.3} N fluctuation");
        assert!(fluct > 0.5, "{name}: the bump should excite the hub: RMS fluctuation {fluct} N");
        // Measured 3e-8 (Fx) and 2.7e-6 (Fz) of the fluctuation: the Green's functions' decay
        // tolerance, passed through the stick/slip iteration's own tolerance.
        assert!(diff < 1e-5 * fluct, "{name}: RMS(modal − green) = {diff:.4e} N vs RMS fluctuation {fluct:.3} N");
    }
}

/// The contact-resonance warning: the default run's resonance (2122 Hz) lies inside the kept
/// modes (3586 Hz) but above what its road carries at 60 km/h (5 mm spacing: 1667 Hz), so it
/// does not warn; the 1 mm bump at 30 km/h carries up to 4167 Hz and does.
#[test]
fn the_contact_resonance_warns_only_where_the_road_can_drive_it() {
    let warned = |s: &rolltyre::contact::simulate::Simulation| s.warnings.iter().any(|w| w.contains("contact resonance"));
    let d = sim(&["duration_s=0.001"]);
    let road_hz = rolltyre::contact::stability::road_excitation_limit_hz(d.speed_m_per_s, d.road.spacing_m());
    eprintln!("default: resonance {:.0} Hz, kept modes to {:.0} Hz, road to {road_hz:.0} Hz", d.stability.contact_resonance_hz, d.highest_frequency_hz);
    assert!(d.stability.contact_resonance_hz < d.highest_frequency_hz && d.stability.contact_resonance_hz > road_hz, "the default case is not the one described");
    assert!(!warned(&d), "the default run warns: {:?}", d.warnings);
    let b = sim(&["duration_s=0.001", "speed_kmh=30", BUMP]);
    let road_hz = rolltyre::contact::stability::road_excitation_limit_hz(b.speed_m_per_s, b.road.spacing_m());
    eprintln!("1 mm bump at 30 km/h: resonance {:.0} Hz, road to {road_hz:.0} Hz", b.stability.contact_resonance_hz);
    assert!(warned(&b), "the bump at 30 km/h should warn (resonance {:.0} Hz, road to {road_hz:.0} Hz): {:?}", b.stability.contact_resonance_hz, b.warnings);
}

#[test]
fn a_penalty_beyond_the_stability_bound_is_refused_and_the_bound_is_where_the_step_chatters() {
    let s = sim(&["duration_s=0.001"]);
    let rho = s.stability.rho_normal;
    let k = s.law.stiffness;
    // ρ is linear in the penalty: the bound is at k·ρ_limit/ρ.
    let limit = rolltyre::contact::stability::RHO_LIMIT;
    let k_bound = k * limit / rho;
    eprintln!("default: ρ = {rho:.4} at k = {k:e} N/m, bound at k = {k_bound:.3e} N/m, contact resonance {:.0} Hz", s.stability.contact_resonance_hz);
    assert!(rho < limit, "the default scenario must be inside the bound (ρ = {rho})");
    // The Green's-function path measures the same Nyquist compliance (Σ (−1)ʲ h_j).
    let g = sim(&["duration_s=0.001", "solver=\"green\""]);
    let rel = (g.stability.rho_normal - rho).abs() / rho;
    assert!(rel < 0.01, "ρ from the Green's functions {} vs the modal hold {rho} ({:.2} %)", g.stability.rho_normal, 100.0 * rel);
    // Refused before any step, naming the field and a sample rate that works.
    let dir = TempDir::new("stability");
    let set = format!("contact.stiffness_n_per_m={:e}", 1.5 * k_bound);
    let (code, _out, err) = util::run(&["simulate", "--set", &set, "--set", "duration_s=0.01"], dir.path());
    assert_eq!(code, 2, "{err}");
    let errors: Vec<&str> = err.lines().filter(|l| !l.starts_with("rolltyre: warning")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    assert!(err.contains("contact.stiffness_n_per_m") && err.contains("sample_rate_hz ≥"), "{err}");
    let rate: f64 = err.split("sample_rate_hz ≥ ").nth(1).unwrap().split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap();
    // Over the bump (crossed at about 0.12 s at 60 km/h) the static load is 3500 N; a
    // chattering step throws tens of kN at it.
    let peak = |sets: &[&str]| {
        let mut all = vec![BUMP, "duration_s=0.2"];
        all.extend_from_slice(sets);
        let s = sim(&all);
        let r = s.run(None, |_| {}).map(|o| o.records).unwrap_or_default();
        r.iter().map(|x| x.contact_force_n).fold(0.0, f64::max)
    };
    // At the suggested rate the same stiffness is accepted and stays bounded.
    let rate_set = format!("sample_rate_hz={rate}");
    let ok = sim(&[&set, &rate_set, "duration_s=0.001"]);
    assert!(ok.stability.rho_normal < limit, "ρ = {} at {rate} Hz", ok.stability.rho_normal);
    let p_rate = peak(&[&set, &rate_set]);
    // The bound is real: with the check off, 2× beyond it the step chatters; 0.8× inside it
    // the bump gives a physical peak (a few hundred N above the load).
    let over = format!("contact.stiffness_n_per_m={:e}", 2.0 * k_bound);
    let under = format!("contact.stiffness_n_per_m={:e}", 0.8 * k_bound);
    let p_over = peak(&[&over, "contact.stability_check=false"]);
    let p_under = peak(&[&under, "contact.stability_check=false"]);
    eprintln!("peak contact force over the bump: {p_under:.0} N at 0.8 × the bound, {p_over:.0} N at 2 ×, {p_rate:.0} N at 1.5 × and {rate} Hz");
    assert!(p_over > 3.0 * 3500.0, "2 × the bound did not chatter: peak {p_over} N");
    assert!(p_under < 2.0 * 3500.0, "0.8 × the bound chattered: peak {p_under} N");
    assert!(p_rate < 2.0 * 3500.0, "1.5 × the bound at the suggested {rate} Hz: peak {p_rate} N");
}

/// A scenario from its text (top-level fields, then `[contact]` lines), for model files.
fn scenario_text(text: &str, sets: &[&str]) -> Simulation {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Simulation::prepare(Scenario::from_toml(text, std::path::Path::new("<test>"), std::path::Path::new("."), &sets).unwrap()).unwrap()
}

#[test]
fn a_penalty_per_unit_area_keeps_the_tyre_when_the_patch_is_refined() {
    // The ring on its foundation meshed with 200 and with 400 elements (the window then holds
    // twice the points), pressed to the same hub height: with a penalty per point the doubled
    // points make a stiffer tread and a larger load; with a penalty per unit area (each point's
    // tributary area) the load stays (up to the meshes' own difference).
    let dir = TempDir::new("per-area");
    let model = |n: usize| {
        let p = dir.join(&format!("ring{n}.toml"));
        std::fs::write(
            &p,
            format!("source = \"ring-fe\"\ndamping = {{ kind = \"rayleigh\", alpha_per_s = 750.0, beta_s = 0.0 }}\n[ring]\nelements = {n}\nmodes = 100\nfoundation_radial_n_per_m2 = 1e6\nfoundation_tangential_n_per_m2 = 5e5\n"),
        )
        .unwrap();
        p.to_string_lossy().into_owned()
    };
    let hub = sim(&["duration_s=0.001", FLAT]).statics.hub_height_m;
    let load_at = |n: usize, contact: &str| {
        let text = format!(
            "tyre = '{}'\nspeed_kmh = 30.0\nhub_height_m = {hub}\n{FLAT}\nduration_s = 0.001\n[contact]\nfootprint_half_width_m = 0.05\n{contact}\n[output]\nplots = false\n",
            model(n)
        );
        let s = scenario_text(&text, &[]);
        (s.statics.total_n, s.points.len())
    };
    // 1e6 N/m on a 200-element ring is 1e6 / (Δx · 0.1 m) per unit area.
    let ka = 1e6 / (std::f64::consts::TAU * 0.3 / 200.0 * 0.1);
    let per_area = format!("stiffness_n_per_m3 = {ka:e}");
    let (p200, n200) = load_at(200, "stiffness_n_per_m = 1e6");
    let (p400, n400) = load_at(400, "stiffness_n_per_m = 1e6");
    let (a200, _) = load_at(200, &per_area);
    let (a400, _) = load_at(400, &per_area);
    eprintln!("per point: {p200:.1} N ({n200} points) → {p400:.1} N ({n400} points); per area: {a200:.1} N → {a400:.1} N");
    assert!(n400 > n200 * 19 / 10, "{n200} vs {n400} points");
    assert!((a200 - p200).abs() < 0.01 * p200, "per area on the 200-element ring is its per-point law: {a200} vs {p200} N");
    let (dp, da) = ((p400 - p200).abs() / p200, (a400 - a200).abs() / a200);
    assert!(da < 0.2 * dp && da < 0.02, "refinement changed the load by {:.2} % per area, {:.2} % per point", 100.0 * da, 100.0 * dp);
    // A ring needs its width for an area.
    let (code, _out, err) = util::run(&["simulate", "--set", "contact.stiffness_n_per_m3=1e9", "--set", "duration_s=0.01"], dir.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("contact.stiffness_n_per_m3") && err.contains("footprint_half_width_m"), "{err}");
}
