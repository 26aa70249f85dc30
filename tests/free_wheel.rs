//! A free-spinning wheel (`[wheel] spin = "free"`): the spin as a degree of freedom under a
//! drive or brake torque, against the prescribed-spin runs (a second path: no spin dynamics),
//! the wheel's torque balance, the Green's-function path and the power balance.

use crate::util::{self, TempDir};
use rolltyre::contact::simulate::{HubRecord, Simulation};

const FLAT: &str = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";
const BUMP: &str = "road={ spacing_m = 0.001, lead_in_m = 2.2, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";

fn sim(sets: &[&str]) -> Simulation {
    util::default_sim(sets)
}

/// The default ring's rolling radius, m (one preparation for all the tests that need it).
fn default_radius() -> f64 {
    static R: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *R.get_or_init(|| sim(&["duration_s=0.001"]).base.rolling_radius_m)
}

/// Means over the last `frac` of a run.
fn last_mean(r: &[HubRecord], frac: f64, f: impl Fn(&HubRecord) -> f64) -> f64 {
    let t = &r[((1.0 - frac) * r.len() as f64) as usize..];
    t.iter().map(f).sum::<f64>() / t.len() as f64
}

/// The hub's My (ISO 8855, tyre on hub): the tyre's moment on the rim that turns a free wheel.
fn moment(r: &HubRecord) -> f64 {
    r.wrench[4]
}

fn slip(r: &HubRecord) -> f64 {
    r.wheel.unwrap().slip_ratio
}

const V: f64 = 30.0 / 3.6;
/// The steady runs: long enough for the belt's creep against the rim (the torsional foundation
/// spring against the patch's slip, time constant about 75 ms here) to settle; means over the
/// last quarter.
const COMMON: [&str; 4] = ["speed_kmh=30", FLAT, "duration_s=1.2", "contact.friction.mu=1.0"];
const STEADY: f64 = 0.25;

#[test]
fn a_free_wheel_settles_at_the_spin_where_the_prescribed_spin_balances_its_torque() {
    // Steady state of J dΩ/dt = T + M: the tyre's moment on the rim (hub My) equals −T. The free
    // wheel must settle at the spin where a prescribed-spin run (no spin dynamics at all)
    // meets that moment, interpolated between two prescribed runs near it.
    //
    // The rotating model is linearised about the spin a run starts at, and its steady moment
    // depends on that point (a few N·m per 1 % of spin here), so every run of the comparison
    // starts at (nearly) the same spin: a first free run from −v/r finds it (Ω₁); the
    // prescribed runs are at Ω₁ and Ω₁ − 0.005 rad/s, and the free wheel is run again from Ω₁.
    // The wheel's spin against the tyre's tangential stiffness is a lightly damped mode
    // (about 28 Hz, decaying in about 60 ms), and the belt creeps against the rim with a time
    // constant of about 75 ms (see COMMON).
    let r = default_radius();
    for torque in [0.0f64, 150.0] {
        let t = format!("wheel.torque_nm={torque:e}");
        let run = |free: bool, omega0: Option<f64>| {
            let start = omega0.map(|w| format!("wheel.spin_rad_per_s={w:e}")).unwrap_or_else(|| "contact.friction.mu=1.0".into());
            let mut sets = COMMON.to_vec();
            sets.push(&start);
            if free {
                sets.extend(["wheel.spin=\"free\"", "wheel.inertia_kg_m2=1.0", &t]);
            }
            util::records(&sim(&sets))
        };
        let speed = |x: &HubRecord| x.wheel.unwrap().speed_rad_per_s;
        let omega1 = last_mean(&run(true, None), STEADY, speed);
        let rec = run(true, Some(omega1));
        let omega_free = last_mean(&rec, STEADY, speed);
        let m_free = last_mean(&rec, STEADY, moment);
        // The torque balance itself, steady: My = −T (ISO y moment of the tyre on the hub).
        assert!((m_free + torque).abs() < 1e-3 * (torque.abs() + 10.0), "T = {torque} N·m: steady road moment {m_free:.5} N·m, expected {}", -torque);
        let (wa, wb) = (omega1, omega1 - 0.005);
        let (ma, mb) = (last_mean(&run(false, Some(wa)), STEADY, moment), last_mean(&run(false, Some(wb)), STEADY, moment));
        let omega_star = wa + (-torque - ma) * (wb - wa) / (mb - ma);
        let fx = last_mean(&rec, STEADY, |x| x.wrench[0]);
        let slip_free = last_mean(&rec, STEADY, slip);
        eprintln!(
            "free wheel, T = {torque} N·m: Ω {omega_free:.6} rad/s (prescribed runs: {omega_star:.6}; M({wa:.5}) = {ma:.4}, M({wb:.5}) = {mb:.4} N·m), slip {slip_free:.6}, mean Fx {fx:.2} N, effective rolling radius {:.5} m (model {r:.5} m)",
            V / omega_free.abs()
        );
        assert!((omega_free - omega_star).abs() < 1e-4, "free-wheel spin {omega_free:.7} vs prescribed-spin balance {omega_star:.7} rad/s for T = {torque}");
    }
}

#[test]
fn a_free_wheel_needs_friction_and_a_stable_spin_step() {
    let dir = TempDir::new("free-wheel-refusals");
    let out = dir.join("out");
    let run = |sets: &[&str]| {
        let mut args = vec!["simulate", "-o", out.to_str().unwrap(), "--set", "duration_s=0.001"];
        for s in sets {
            args.extend(["--set", s]);
        }
        util::run(&args, dir.path())
    };
    let (code, _, err) = run(&["wheel.spin=\"free\""]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("wheel.spin") && err.contains("friction"), "{err}");
    // A tiny inertia on the stuck tread: the explicit spin step is refused with a rate that works.
    let (code, _, err) = run(&["wheel.spin=\"free\"", "wheel.inertia_kg_m2=1e-5", "contact.friction.mu=1.0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("wheel.inertia_kg_m2") && err.contains("sample_rate_hz ≥"), "{err}");
    // A prescribed spin takes no torque.
    let (code, _, err) = run(&["wheel.torque_nm=10.0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("wheel.torque_nm"), "{err}");
}

#[test]
fn a_brake_torque_table_decelerates_the_wheel_and_hub_csv_carries_the_wheel() {
    // A brake torque ramped in: the wheel slows (slip < 0), the hub is pulled back (Fx < 0),
    // and hub.csv, the summary and the MCAP carry the wheel speed, angle and slip.
    let dir = TempDir::new("free-wheel-csv");
    let out = dir.join("out");
    let sets = [
        "speed_kmh=30",
        "duration_s=0.06",
        "contact.friction.mu=1.0",
        "wheel.spin=\"free\"",
        "wheel.inertia_kg_m2=1.0",
        "wheel.torque_nm={ t_s = [0.0, 0.02], torque_nm = [0.0, -300.0] }",
        "output.mcap=true",
        "output.plots=false",
    ];
    let mut args = vec!["simulate", "-o", out.to_str().unwrap()];
    for s in &sets {
        args.extend(["--set", s]);
    }
    let (code, stdout, err) = util::run(&args, dir.path());
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wheel (free spin)"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("hub.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    let (c_slip, c_w, c_phi, c_t, c_fx) = (col("slip_ratio"), col("wheel_speed_rad_per_s"), col("wheel_angle_rad"), col("drive_torque_nm"), col("fx_n"));
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let last = rows.last().unwrap();
    assert!((last[c_t] + 300.0).abs() < 1e-9, "drive torque at the end {}", last[c_t]);
    assert!(last[c_slip] < -1e-3 && last[c_fx] < 0.0, "braking: slip {} and Fx {} should be negative", last[c_slip], last[c_fx]);
    // The angle is the integral of the speed (trapezoid of the CSV columns, to the scheme's
    // one-step offset).
    let dt = rows[1][0] - rows[0][0];
    let integral: f64 = rows.windows(2).map(|p| 0.5 * (p[0][c_w] + p[1][c_w]) * dt).sum();
    let span = last[c_phi] - rows[0][c_phi];
    assert!((span - integral).abs() < 1e-3 * integral.abs(), "wheel angle {span} rad vs ∫Ω dt {integral} rad");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["wheel"]["spin"], "free");
    assert!(summary["wheel"]["effective_rolling_radius_m"].as_f64().unwrap() > 0.2);
    let mcap = std::fs::read(out.join("run.mcap")).unwrap();
    assert!(mcap.windows(b"/wheel/spin".len()).any(|w| w == b"/wheel/spin"), "no /wheel/spin channel in the MCAP");
}

#[test]
fn green_and_modal_paths_agree_with_friction_and_a_free_wheel() {
    let common = ["speed_kmh=60", BUMP, "duration_s=0.12", "contact.friction.mu=0.8", "contact.normal=\"road\"", "wheel.spin=\"free\""];
    let run = |solver: &str| {
        let mut sets = common.to_vec();
        sets.push(solver);
        util::records(&sim(&sets))
    };
    let modal = run("solver=\"modal\"");
    let green = run("solver=\"green\"");
    let rms = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let channels: [(&str, fn(&HubRecord) -> f64); 3] = [("Fx", |r| r.wrench[0]), ("Fz", |r| r.wrench[2]), ("wheel speed", |r| r.wheel.unwrap().speed_rad_per_s)];
    for (name, f) in channels {
        let x: Vec<f64> = modal.iter().map(f).collect();
        let fluct = rms(&x);
        let diff = (modal.iter().zip(&green).map(|(a, b)| (f(a) - f(b)).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        eprintln!("green vs modal, free wheel, {name}: RMS difference {diff:.3e} of {fluct:.4e} fluctuation");
        assert!(fluct > 0.0, "{name}: no fluctuation");
        // Measured 1.2e-7, 4e-7 and 1.2e-7 of the fluctuation (Fx, Fz, wheel speed).
        assert!(diff < 1e-5 * fluct, "{name}: RMS(modal − green) = {diff:.4e} vs RMS fluctuation {fluct:.4e}");
    }
}

/// Steady free rolling (level road, no torque): a first run finds the spin the wheel settles
/// at, a second starts there (with surface frames at 100 Hz for the energy checks).
fn steady_free_rolling() -> (Simulation, rolltyre::contact::simulate::RunOutput) {
    steady_free_rolling_with(&COMMON)
}

/// Free rolling with the settings `base`: a first run finds the steady spin, a second starts
/// from it (frames at 100 Hz).
fn steady_free_rolling_with(base: &[&str]) -> (Simulation, rolltyre::contact::simulate::RunOutput) {
    let mut sets = base.to_vec();
    sets.extend(["wheel.spin=\"free\"", "wheel.inertia_kg_m2=1.0"]);
    let first = util::records(&sim(&sets));
    let omega1 = last_mean(&first, STEADY, |x| x.wheel.unwrap().speed_rad_per_s);
    let start = format!("wheel.spin_rad_per_s={omega1:e}");
    sets.extend([start.as_str(), "output.frame_rate_hz=100"]);
    let s = sim(&sets);
    let out = s.run(None, |_| {}).unwrap();
    (s, out)
}

/// The brush's material rate uses the model's own ∂u/∂θ at the contact points (rows of GΦ):
/// against the spectral derivative of the Cartesian mode shapes along the ring's line, for
/// both formulations (the paper's G carries Ĵ, which the rows take off again).
#[test]
fn the_brush_derivative_rows_are_the_spectral_derivative_of_the_mode_shapes() {
    for formulation in ["inertial", "paper"] {
        let set = format!("formulation=\"{formulation}\"");
        let s = sim(&[set.as_str(), "contact.friction.mu=1.0", "duration_s=0.001"]);
        let b = &s.base;
        let paper = formulation == "paper";
        let rows = s.points.cartesian_derivative_rows(b, &s.model.ops.G_phi, paper);
        let line = &b.lines[0];
        let d = rolltyre::rotation::derivative::spectral_matrix(line.nodes.len());
        let map = b.dof_map();
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (i, &node) in s.points.nodes.iter().enumerate() {
            let j = line.nodes.iter().position(|&n| n == node).unwrap();
            for comp in [0usize, 1] {
                for k in 0..b.n_modes() {
                    let expected: f64 = line.nodes.iter().enumerate().map(|(l, &n)| d[(j, l)] * b.phi[(map[n][comp].unwrap(), k)]).sum();
                    worst = worst.max((rows[comp][(i, k)] - expected).abs());
                    scale = scale.max(expected.abs());
                }
            }
        }
        eprintln!("{formulation}: derivative rows against the spectral derivative: worst {worst:.3e} of {scale:.3e}");
        assert!(worst < 1e-9 * scale, "{formulation}: worst difference {worst:e} of {scale:e}");
    }
}

/// The free-rolling wheel's steady state, checked against what the linear model itself must
/// conserve (each side computed its own way):
/// - the whole wheel's moment: the road's moment about the axle on the deformed tread
///   (`contact_moment_nm`, from the contact forces and displacements) vanishes where the spin
///   settles, which the spin equation reaches through the rim reactions' moment plus the
///   second-order moment Σ u × F (the rim reactions alone miss 3.9 N·m of it here);
/// - the power the contact forces put into the tyre's deformation, Ω Σ F·∂u/∂θ (Cartesian
///   ∂/∂θ of the modal response, by the spectral derivative on the ring's nodes), equals the
///   material damping (from η alone: `ring_dissipation`) plus Ω Σ (u × F)_z, the rate at which
///   the forces on the displaced tread turn it (the co-rotating derivative differs from the
///   Cartesian one by ẑ ×).
#[test]
fn free_rolling_contact_moment_vanishes_and_the_contact_power_feeds_the_damping() {
    let (s, out) = steady_free_rolling();
    let (b, nc, m) = (&s.base, s.points.len(), s.base.n_modes());
    let fr = out.frames.as_ref().unwrap();
    let eta = &fr.eta[(fr.t_s.len() - 1) * m..];
    let step = (fr.t_s.last().unwrap() / s.dt_s).round() as usize - 1;
    let (fy, fx) = (&out.forces[step * nc..(step + 1) * nc], &out.shear[step * nc..(step + 1) * nc]);
    let nd = b.n_dofs();
    let u: Vec<f64> = (0..nd).map(|i| (0..m).map(|k| b.phi[(i, k)] * eta[k]).sum()).collect();
    let line = &b.lines[0];
    let d = rolltyre::rotation::derivative::spectral_matrix(line.nodes.len());
    let map = b.dof_map();
    let mut du = vec![0.0; nd];
    for comp in [0usize, 1] {
        let rows: Vec<usize> = line.nodes.iter().map(|&n| map[n][comp].unwrap()).collect();
        for (j, &rj) in rows.iter().enumerate() {
            du[rj] = rows.iter().enumerate().map(|(l, &rl)| d[(j, l)] * u[rl]).sum();
        }
    }
    let (mut convective, mut turning, mut lever) = (0.0, 0.0, 0.0);
    for i in 0..nc {
        let n = s.points.nodes[i];
        let (rx, ry) = (map[n][0].unwrap(), map[n][1].unwrap());
        convective += fx[i] * du[rx] + fy[i] * du[ry];
        turning += u[rx] * fy[i] - u[ry] * fx[i];
        lever += s.points.x_m[i] * fy[i] - s.points.y_m[i] * fx[i];
    }
    let w = s.omega_rad_per_s;
    let (p_conv, p_turn) = (w * convective, w * turning);
    let p_damp = crate::hub_force::ring_dissipation(&s, eta);
    let rec = &out.records[step];
    let m_def = rec.wheel.unwrap().contact_moment_nm;
    eprintln!(
        "free rolling steady: Ω ΣF·∂u/∂θ = {p_conv:.4} W vs damping {p_damp:.4} W + Ω Σ(u×F) {p_turn:.4} W = {:.4} W; road moment on the deformed tread {m_def:.5} N·m (on the reference geometry {lever:.4}, on the displacements {turning:.4}); hub My {:.2e} N·m",
        p_damp + p_turn,
        rec.wrench[4]
    );
    assert!(turning.abs() > 1.0, "the second-order moment should matter here: {turning} N·m");
    // The rim rows carry the centrifugal radius growth (3.4e-4 of r), the points' lever does
    // not: the moments agree to that share of the moment on the displacements.
    assert!(m_def.abs() < 1e-3 * turning.abs(), "road moment on the deformed tread {m_def} N·m, expected 0 (moment on the displacements {turning} N·m)");
    assert!(rec.wrench[4].abs() < 1e-6, "free wheel: hub My {} N·m, expected 0", rec.wrench[4]);
    assert!((p_conv - p_damp - p_turn).abs() < 1e-4 * p_damp, "Ω ΣF·∂u/∂θ {p_conv} W vs damping {p_damp} W + Ω Σ(u×F) {p_turn} W");
}

/// A ring of `elements` elements (100 modes, the default ring's foundation and damping) and the
/// settings that keep the tyre when it is refined: the penalty and tread stiffness per unit
/// area on a 10 mm footprint, at the default per-point stiffness on 200 elements (on 200
/// elements a run is the default ring's). Returns the `tyre=` setting and the two stiffnesses.
fn refined_ring(d: &TempDir, elements: usize) -> [String; 4] {
    let r0 = default_radius();
    let k3 = 1e6 / (2.0 * std::f64::consts::PI * r0 / 200.0 * 0.01);
    let model = d.path().join(format!("ring{elements}.toml"));
    std::fs::write(
        &model,
        format!("source = \"ring-fe\"\nname = \"ring{elements}\"\n[ring]\nelements = {elements}\nmodes = 100\nfoundation_radial_n_per_m2 = 1e6\nfoundation_tangential_n_per_m2 = 5e5\n[damping]\nkind = \"rayleigh\"\nalpha_per_s = 750.0\nbeta_s = 0.0\n"),
    )
    .unwrap();
    [
        format!("tyre=\"{}\"", model.display()),
        "contact.footprint_half_width_m=0.005".into(),
        format!("contact.stiffness_n_per_m3={k3:e}"),
        format!("contact.friction.tread_stiffness_n_per_m3={k3:e}"),
    ]
}

/// Free rolling at zero torque on a level road, steady, on the ring of `elements` elements:
/// (power in −vΣF_x, damping, friction, mean hub F_x, mean My), W, W, W, N, N·m.
fn free_rolling_balance(d: &TempDir, elements: usize) -> (f64, f64, f64, f64, f64) {
    let ring = refined_ring(d, elements);
    let mut sets = COMMON.to_vec();
    sets.extend(ring.iter().map(String::as_str));
    let (s, out) = steady_free_rolling_with(&sets);
    let rec = &out.records;
    let fr = out.frames.as_ref().unwrap();
    let m = s.base.n_modes();
    let eta = &fr.eta[(fr.t_s.len() - 1) * m..];
    let p_damp = crate::hub_force::ring_dissipation(&s, eta);
    let p_fric = last_mean(rec, STEADY, |x| x.friction_power_w);
    let p_in = -s.speed_m_per_s * last_mean(rec, STEADY, |x| x.shear_force_n);
    (p_in, p_damp, p_fric, last_mean(rec, STEADY, |x| x.fx_momentum_n), last_mean(rec, STEADY, moment))
}

/// Free rolling on a level road, no torque, steady: the road (a drum) drives the tyre, and the
/// power it puts in, −v ΣF_x (the road's forces on the tyre, e1 x), is dissipated by the
/// material damping (computed independently from the response: the modal damping on the
/// body-frame rate of u = Φη, crate::hub_force::ring_dissipation) and by the sliding tread
/// elements. The mean hub Fx is then minus the rolling-resistance force P / v.
///
/// The brush's midpoint scheme (contact::friction) gives the elements exactly the work they
/// store and slide away, so what is left of the balance is the patch's spatial discretisation:
/// the normal forces' work on the material passing the points (a Riemann sum of
/// ∫ p ∂g/∂θ = 0) and the tread transport's interpolation (docs/wheel.md, "Power balance").
/// Both fall about as h²: the gap falls at least 3× each time the ring is refined, and on 800
/// elements (2.4 mm) it closes to 1e-3. Measured 2026-12-21, 20 kHz: −2.05 %, −0.30 %,
/// +0.063 % on 200, 400, 800 elements (the end-of-step scheme: −1.00 %, +0.65 %, +1.02 %, its
/// first-order step terms left).
#[test]
fn free_rolling_at_zero_torque_puts_in_what_damping_and_friction_dissipate() {
    let d = TempDir::new("free-rolling-balance");
    let mut last_gap = f64::INFINITY;
    for elements in [200, 400, 800] {
        let (p_in, p_damp, p_fric, fx, my) = free_rolling_balance(&d, elements);
        let gap = (p_in - p_damp - p_fric) / p_in;
        eprintln!(
            "free rolling, {elements} elements: power in {p_in:.4} W = −v·ΣF_x; damping {p_damp:.4} W + friction {p_fric:.4} W = {:.4} W (gap {gap:.3e}); hub Fx {fx:.4} N against −P/v {:.4} N, My {my:.2e} N·m",
            p_damp + p_fric,
            -(p_damp + p_fric) / V
        );
        assert!(gap.abs() < last_gap.abs() / 3.0, "{elements} elements: the balance's gap {gap:e} did not fall 3× from {last_gap:e}");
        last_gap = gap;
        if elements == 800 {
            assert!(gap.abs() < 1e-3, "power in {p_in} W vs damping {p_damp} W + friction {p_fric} W (gap {gap:e})");
            assert!((fx + (p_damp + p_fric) / V).abs() < 1e-3 * fx.abs(), "hub Fx {fx} N vs −(P_damp + P_fric)/v = {} N", -(p_damp + p_fric) / V);
        }
    }
}

/// The tread elements' discrete energy in steady rolling at the free-rolling slip
/// ([`rolltyre::contact::friction::BrushBudget`], summed over the last quarter of 0.8 s): on
/// the default patch (200 elements, 9.4 mm), on one twice as fine (400 elements, the penalty
/// and tread stiffness per unit area, the same 100 modes), and at twice the sample rate.
/// - The budget closes: the work the tyre does on the elements is what they store, slide away
///   and lose to the end-of-step force (an identity of the update, to round-off), and their
///   energy is steady (transport + stored − released → 0).
/// - Its discretisation terms converge: the transport's loss falls at least 3× when the
///   spacing halves (second order where the deflection is smooth; measured 2026-12-17: 5×), and
///   the increments' loss halves with the step (first order).
#[test]
fn the_tread_elements_energy_closes_and_its_discretisation_terms_converge() {
    use rolltyre::contact::friction::BrushBudget;
    use rolltyre::contact::stepper::Stepper;
    let d = TempDir::new("brush-budget");
    let r0 = default_radius();
    let spin = format!("wheel.spin_rad_per_s={:e}", -(1.0 - 0.01117) * V / r0);
    let [_, half_width, pen, tread] = refined_ring(&d, 200);
    let [tyre, ..] = refined_ring(&d, 400);
    let run = |extra: &[&str]| -> BrushBudget {
        let mut sets = vec!["speed_kmh=30", FLAT, "duration_s=0.8", "contact.friction.mu=1.0", spin.as_str(), half_width.as_str(), pen.as_str(), tread.as_str()];
        sets.extend_from_slice(extra);
        let s = sim(&sets);
        let mut st = Stepper::new(&s);
        let keep_from = s.n_steps * 3 / 4;
        for n in 1..=s.n_steps {
            if n == keep_from {
                st.brush_mut().expect("friction").keep_budget();
            }
            st.step(n, false).unwrap();
        }
        let b = st.brush_mut().unwrap().budget.unwrap();
        let m = |x: f64| x / b.steps as f64;
        BrushBudget { work_w: m(b.work_w), stored_w: m(b.stored_w), sliding_w: m(b.sliding_w), increments_w: m(b.increments_w), transport_w: m(b.transport_w), released_w: m(b.released_w), steps: b.steps }
    };
    let end = "contact.friction.scheme=\"end\"";
    let coarse = run(&[end]);
    let fine = run(&[end, tyre.as_str()]);
    let fast = run(&[end, "sample_rate_hz=40000"]);
    let mid = run(&[]);
    let mid_fast = run(&["sample_rate_hz=40000"]);
    for (name, b) in [("end, 200 elements, 20 kHz", &coarse), ("end, 400 elements, 20 kHz", &fine), ("end, 200 elements, 40 kHz", &fast), ("midpoint, 200 elements, 20 kHz", &mid), ("midpoint, 200 elements, 40 kHz", &mid_fast)] {
        eprintln!(
            "{name}: work {:.4} W = stored {:.4} + sliding {:.4} + increments {:.4} W; transport {:.4} W, released {:.4} W; steady: transport + stored − released = {:.2e} W",
            b.work_w,
            b.stored_w,
            b.sliding_w,
            b.increments_w,
            b.transport_w,
            b.released_w,
            b.transport_w + b.stored_w - b.released_w
        );
        let identity = b.work_w - (b.stored_w + b.sliding_w + b.increments_w);
        assert!(identity.abs() < 1e-9 * b.work_w.abs(), "{name}: work {} W against stored + sliding + increments (off by {identity:e} W)", b.work_w);
        let pool = b.transport_w + b.stored_w - b.released_w;
        assert!(pool.abs() < 1e-2 * b.transport_w.abs(), "{name}: the elements' energy changes by {pool:e} W in steady rolling (transport {} W)", b.transport_w);
        assert!(b.transport_w < 0.0, "{name}: transport {} W should be a loss", b.transport_w);
    }
    for b in [&coarse, &fine, &fast] {
        assert!(b.increments_w > 0.0, "end scheme: increments {} W should be a loss", b.increments_w);
    }
    let (left, order) = (mid.increments_w / coarse.increments_w, mid_fast.increments_w / mid.increments_w);
    eprintln!("midpoint: increments {:.4} W at 20 kHz, {:.4} W at 40 kHz (× {order:.3}); the end scheme's {:.4} W × {left:.3}", mid.increments_w, mid_fast.increments_w, coarse.increments_w);
    assert!(left.abs() < 0.15, "the midpoint scheme keeps {left} of the end scheme's increments ({} W against {} W)", mid.increments_w, coarse.increments_w);
    let (tr, inc) = (fine.transport_w / coarse.transport_w, fast.increments_w / coarse.increments_w);
    eprintln!("halving the spacing: transport × {tr:.3}; halving the step: increments × {inc:.3}");
    assert!(tr < 1.0 / 3.0, "the transport's loss fell only × {tr} when the spacing halved");
    assert!((0.4..0.6).contains(&inc), "the increments' loss changed × {inc} when the step halved (first order: × 0.5)");
}


/// Keeping the tread elements' energy budget changes no force, to the bit: with it on, the
/// brush predicts every point's trial (the budget needs `q_up` everywhere); off, only the
/// points that can touch, rebuilding a point's upstream stencil for the free wheel's current
/// spin when it next can. On the rough part of the default class C road with road normals,
/// points enter and leave the candidates while the spin changes at every step, so a stale
/// stencil would show in the forces.
#[test]
fn keeping_the_brush_budget_changes_no_force() {
    use rolltyre::contact::stepper::Stepper;
    let s = sim(&["duration_s=0.05", "road_start_m=3.0", "contact.friction.mu=0.8", "contact.normal=\"road\"", "wheel.spin=\"free\""]);
    let run = |budget: bool| -> Vec<Vec<u64>> {
        let mut st = Stepper::new(&s);
        if budget {
            st.brush_mut().expect("friction").keep_budget();
        }
        (1..=s.n_steps)
            .map(|n| {
                let rec = st.step(n, false).unwrap();
                // Every loaded point was predicted with the stencil of this step's spin.
                let loaded: Vec<usize> = (0..s.points.len()).filter(|&i| st.forces()[i] != 0.0).collect();
                let br = st.brush_mut().expect("friction");
                for &i in &loaded {
                    assert!(br.stencil_is_current(i), "step {n}: loaded point {i} has the upstream stencil of another spin");
                }
                rec.wrench.iter().chain(st.forces()).map(|v| v.to_bits()).collect()
            })
            .collect()
    };
    let (with, without) = (run(true), run(false));
    for (n, (a, b)) in with.iter().zip(&without).enumerate() {
        assert_eq!(a, b, "step {}: the forces differ with the budget kept (hub wrench and contact forces as bits)", n + 1);
    }
    let loaded = with.last().map_or(0, |v| v[6..].iter().filter(|&&b| f64::from_bits(b) != 0.0).count());
    eprintln!("brush budget on/off: {} steps, the same bits; {loaded} nonzero contact forces at the end", with.len());
    assert!(loaded > 0, "the run ends out of contact: the comparison would be empty");
}

/// The two brush schemes (contact.friction.scheme: the element's force halfway along its
/// step's convective travel, or at its end) are two paths to the same limit as Δt → 0:
/// steady rolling at a prescribed spin near free rolling (slip 1.1 %), where F_x is a small
/// difference of large terms and shows the step's error most. Each is first order here (its
/// change halves, × 0.3 to 0.7, when the rate doubles), from opposite sides, and their
/// Richardson limits from 40 and 80 kHz agree to 1 % of F_x. Measured 2026-12-21: end 14.29,
/// 16.79, 17.82 N; midpoint 25.81, 22.46, 20.63 N at 20, 40, 80 kHz; limits 18.84 and 18.80 N.
#[test]
fn the_midpoint_and_end_of_step_brushes_converge_to_the_same_force() {
    let r0 = default_radius();
    let spin = format!("wheel.spin_rad_per_s={:e}", -(1.0 - 0.01117) * V / r0);
    let mut limits = Vec::new();
    for scheme in ["end", "midpoint"] {
        let sc = format!("contact.friction.scheme=\"{scheme}\"");
        let fx: Vec<f64> = [20000, 40000, 80000]
            .iter()
            .map(|rate| {
                let sr = format!("sample_rate_hz={rate}");
                let s = sim(&["speed_kmh=30", FLAT, "duration_s=0.8", "contact.friction.mu=1.0", spin.as_str(), sc.as_str(), sr.as_str()]);
                last_mean(&util::records(&s), STEADY, |x| x.fx_momentum_n)
            })
            .collect();
        let ratio = (fx[2] - fx[1]) / (fx[1] - fx[0]);
        let limit = 2.0 * fx[2] - fx[1];
        eprintln!("{scheme}: Fx {:.4}, {:.4}, {:.4} N at 20, 40, 80 kHz; change × {ratio:.3}; Richardson limit {limit:.4} N", fx[0], fx[1], fx[2]);
        assert!((0.3..0.7).contains(&ratio), "{scheme}: Fx changed × {ratio} when the rate doubled (first order: × 0.5)");
        limits.push(limit);
    }
    let (a, b) = (limits[0], limits[1]);
    assert!((a - b).abs() < 1e-2 * a.abs(), "the schemes' limits differ: end {a} N, midpoint {b} N");
}
