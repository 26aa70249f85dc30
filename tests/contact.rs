//! The time-domain contact loop: static equilibrium, momentum balance, causality, time-step
//! convergence, energy conservation of the modal path, and scenario errors.

use crate::util::{self, TempDir};
use faer::{c64, Mat};
use rolltyre::contact::foh::FohModal;
use rolltyre::contact::newton::Newton;
use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::{HubRecord, Simulation};
use rolltyre::contact::{ContactPoints, PenaltyLaw};
use rolltyre::modal_base::{load_model, Damping, DofKind};
use rolltyre::rotation::{DerivativeMethod, Formulation, RotatingModel};

fn sim(sets: &[&str]) -> Simulation {
    util::default_sim(sets)
}

fn records(s: &Simulation) -> Vec<HubRecord> {
    util::records(s)
}

const FLAT: &str = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";

#[test]
fn flat_road_at_zero_speed_stays_at_the_static_solution() {
    let s = sim(&["speed_kmh=0", FLAT, "duration_s=1.0", "sample_rate_hz=10000"]);
    let load = 3500.0;
    assert!((s.statics.total_n - load).abs() < 1e-8 * load, "static load {} N, expected {load}", s.statics.total_n);
    let r = records(&s);
    assert_eq!(r.len(), 10000);
    let fz0 = r[0].wrench[2];
    for x in &r {
        // Force of the tyre on the hub = −(force of the tyre on the road): +Z of the same size.
        assert!((x.wrench[2] - x.contact_force_n).abs() < 1e-6 * load, "t = {}: Fz {} vs contact {}", x.t_s, x.wrench[2], x.contact_force_n);
        assert!((x.wrench[2] - fz0).abs() < 1e-9 * load, "t = {}: drift {:e} N", x.t_s, x.wrench[2] - fz0);
        assert!((x.contact_force_n - load).abs() < 1e-6 * load, "t = {}: contact force {}", x.t_s, x.contact_force_n);
        assert_eq!(x.newton_iterations, 0, "t = {}: the static state should need no Newton step", x.t_s);
    }
}

/// An independent static solver: the active-set method on u = H F with a linear penalty,
/// at a fixed hub height (gap g): solve (I + k H_AA) F_A = k g_A, drop tensile points, add
/// penetrating ones, until the set is stable.
pub(crate) fn active_set_static(h: &Mat<f64>, g: &[f64], k: f64) -> Vec<f64> {
    let n = g.len();
    let mut active: Vec<bool> = g.iter().map(|&x| x > 0.0).collect();
    for _ in 0..200 {
        let idx: Vec<usize> = (0..n).filter(|&i| active[i]).collect();
        let a = Mat::from_fn(idx.len(), idx.len(), |p, q| (if p == q { 1.0 } else { 0.0 }) + k * h[(idx[p], idx[q])]);
        let mut rhs = Mat::from_fn(idx.len(), 1, |p, _| k * g[idx[p]]);
        use faer::linalg::solvers::Solve;
        a.partial_piv_lu().solve_in_place(rhs.as_mut());
        let mut f = vec![0.0; n];
        for (p, &i) in idx.iter().enumerate() {
            f[i] = rhs[(p, 0)];
        }
        let mut changed = false;
        for i in 0..n {
            let delta = g[i] - (0..n).map(|j| h[(i, j)] * f[j]).sum::<f64>();
            if active[i] && f[i] < 0.0 {
                active[i] = false;
                changed = true;
            } else if !active[i] && delta > 1e-15 {
                active[i] = true;
                changed = true;
            }
        }
        if !changed {
            return f;
        }
    }
    panic!("active set did not settle");
}

#[test]
fn static_preload_matches_an_active_set_solve_and_the_full_fe_stiffness() {
    let s = sim(&["speed_kmh=0", FLAT, "duration_s=0.001"]);
    let hub = s.statics.hub_height_m;
    let g: Vec<f64> = (0..s.points.len()).map(|i| 0.0 - hub - s.points.y_m[i]).collect();
    let k = s.law.stiffness;
    // Same modal compliance, another algorithm: agreement to round-off.
    let f = active_set_static(&s.statics.compliance, &g, k);
    for i in 0..f.len() {
        assert!((f[i] - s.statics.forces_n[i]).abs() < 1e-7 * 3500.0, "point {i}: active set {} vs Newton {}", f[i], s.statics.forces_n[i]);
    }
    // The full 600-DOF stiffness (no modal truncation): H = C K⁻¹ Cᵀ on the contact nodes' u_y.
    let kfull = s.base.stiffness.as_ref().unwrap().to_dense();
    use faer::linalg::solvers::DenseSolveCore;
    let kinv = kfull.partial_piv_lu().inverse();
    let rows: Vec<usize> = s.points.nodes.iter().map(|&n| s.base.dof_index(n, DofKind::Uy).unwrap()).collect();
    let hfull = Mat::from_fn(rows.len(), rows.len(), |i, j| kinv[(rows[i], rows[j])]);
    let ff = active_set_static(&hfull, &g, k);
    let total: f64 = ff.iter().sum();
    // 100 of 600 modes: the truncated modes' static flexibility is missing (DESIGN.md §7 residual
    // flexibility), so the full model is softer; measured about 1.2 %, bound 3 %.
    let rel = (total - 3500.0).abs() / 3500.0;
    assert!(rel < 0.03, "full-FE static load at the modal hub height: {total:.2} N vs 3500 N (rel {rel:.3})");
}

#[test]
fn rim_reactions_and_momentum_balance_give_the_same_hub_force_over_a_bump() {
    let road = "road={ spacing_m = 0.001, lead_in_m = 2.5, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";
    let s = sim(&["speed_kmh=60", road, "duration_s=0.3"]);
    let r = records(&s);
    let fmax = r.iter().map(|x| x.wrench[2].abs()).fold(0.0, f64::max);
    let worst = r.iter().map(|x| (x.wrench[2] - x.fz_momentum_n).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-6 * fmax, "rim vs momentum: worst difference {worst:e} N of {fmax} N");
    let worst_x = r.iter().map(|x| (x.wrench[0] - x.fx_momentum_n).abs()).fold(0.0, f64::max);
    assert!(worst_x < 1e-6 * fmax, "Fx rim vs momentum: worst difference {worst_x:e} N");
    // The bump does something.
    let dev = r.iter().map(|x| (x.wrench[2] - r[0].wrench[2]).abs()).fold(0.0, f64::max);
    assert!(dev > 10.0, "a 1 mm bump changed Fz by only {dev} N");
}

fn cleat_run(height_m: f64) -> (Simulation, Vec<HubRecord>) {
    let road = format!(
        "road={{ spacing_m = 0.001, lead_in_m = 1.0, section = [{{ kind = \"cleat\", height_m = {height_m}, length_m = 0.02 }}, {{ kind = \"flat\", length_m = 5.0 }}] }}"
    );
    let s = sim(&["speed_kmh=10", &road, "duration_s=0.5", "road_start_m=0.5"]);
    let r = records(&s);
    (s, r)
}

#[test]
fn a_cleat_pushes_harder_the_higher_it_is_and_nothing_arrives_before_it() {
    let mut peaks = Vec::new();
    for h in [0.002, 0.005, 0.01] {
        let (s, r) = cleat_run(h);
        let peak = r.iter().map(|x| x.wrench[2]).fold(f64::NEG_INFINITY, f64::max);
        peaks.push(peak);
        // The cleat's leading edge (a one-sample ramp from s = 1.0 − 0.001 m) meets the
        // front of the patch's footprints at t_b.
        let front = s.points.x_m[s.points.len() - 1] + 0.5 * s.points.spacing_m;
        let t_b = (1.0 - 0.001 - s.s0_m - front) / s.speed_m_per_s;
        // Before the cleat, the hub force is the static one: that of the first step.
        let f0 = r[0].wrench[2];
        let mut checked = 0;
        for x in r.iter().filter(|x| x.t_s < t_b - 1e-9) {
            assert!((x.wrench[2] - f0).abs() < 1e-9 * f0, "h = {h}: t = {} < t_b = {t_b}: Fz moved by {:e} N", x.t_s, x.wrench[2] - f0);
            checked += 1;
        }
        assert!(checked > 100, "only {checked} samples before the cleat");
    }
    assert!(peaks[0] < peaks[1] && peaks[1] < peaks[2], "peak Fz should grow with cleat height: {peaks:?}");
}

#[test]
fn halving_the_time_step_changes_the_peak_contact_force_over_a_bump_by_under_half_a_percent() {
    let road = "road={ spacing_m = 0.0005, lead_in_m = 1.5, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 5.0 }] }";
    let peak = |fs: &str| {
        let s = sim(&["speed_kmh=30", road, "duration_s=0.15", fs]);
        records(&s).iter().map(|x| x.contact_force_n).fold(0.0, f64::max)
    };
    let (a, b) = (peak("sample_rate_hz=20000"), peak("sample_rate_hz=40000"));
    let rel = (a - b).abs() / b;
    assert!(rel < 5e-3, "peak contact force {a:.3} N at 20 kHz, {b:.3} N at 40 kHz (rel {rel:.2e})");
}

#[test]
fn newton_over_rows_trimmed_by_a_force_cap_gives_the_full_solves_forces_to_the_bit_and_refuses_an_iterate_over_the_cap() {
    // A gap closed in the middle of the window and open towards its ends: the rows whose gap no
    // forces up to the cap can close, g_i + max_j |H₀_ij| cap <= 0, are left out.
    let s = sim(&["speed_kmh=60", FLAT, "duration_s=0.001"]);
    let n = s.points.len();
    let h0 = &s.foh.h0;
    let g: Vec<f64> = (0..n).map(|i| 0.003 * (1.0 - (i as f64 - n as f64 / 2.0).powi(2) / 40.0) + 1e-4 * (i as f64 * 1.7).sin()).collect();
    let hmax: Vec<f64> = (0..n).map(|i| (0..n).map(|j| h0[(i, j)].abs()).fold(0.0, f64::max)).collect();
    for law in [s.law, PenaltyLaw { stiffness: 3e7, exponent: 1.5 }] {
        let mut full = vec![0.0; n];
        let st = Newton::new(n, 1e-9, 100).solve(&law, &g, h0, &mut full);
        assert!(st.converged, "γ = {}: the full solve: {st:?}", law.exponent);
        let total: f64 = full.iter().sum();
        let rows_for = |cap: f64| {
            let can: Vec<usize> = (0..n).filter(|&i| g[i] + hmax[i] * cap * (1.0 + 1e-9) > 0.0).collect();
            can[0]..can[can.len() - 1] + 1
        };
        let rows = rows_for(1.5 * total);
        assert!(rows.len() < n - 4, "γ = {}: the cap left out only {} of {n} rows", law.exponent, n - rows.len());
        let mut f = vec![0.0; n];
        let st = Newton::new(n, 1e-9, 100).solve_capped(&law, None, &g, h0, &mut f, rows.clone(), 1.5 * total).expect("an iterate over 1.5 × the solution's total");
        assert!(st.converged, "γ = {}: the trimmed solve: {st:?}", law.exponent);
        for i in 0..n {
            assert_eq!(f[i].to_bits(), full[i].to_bits(), "γ = {}: point {i}: got {:e} N over rows {rows:?}, expected {:e} N", law.exponent, f[i], full[i]);
        }
        // A cap below the solution's total: some iterate exceeds it, and the solve refuses.
        let low = 0.5 * total;
        let mut f = vec![0.0; n];
        let got = Newton::new(n, 1e-9, 100).solve_capped(&law, None, &g, h0, &mut f, rows_for(low), low);
        assert!(got.is_none(), "γ = {}: the cap {low:.0} N under the total {total:.0} N was not refused: {got:?}", law.exponent);
    }
}

#[test]
fn the_newton_solution_does_not_depend_on_the_start_guess() {
    let s = sim(&["speed_kmh=60", FLAT, "duration_s=0.001"]);
    let n = s.points.len();
    let g: Vec<f64> = (0..n).map(|i| 0.004 * (1.0 - (i as f64 - n as f64 / 2.0).powi(2) / 150.0) + 1e-4 * (i as f64 * 1.7).sin()).collect();
    let solve = |start: f64, law: PenaltyLaw| {
        let mut newton = Newton::new(n, 1e-9, 100);
        let mut f = vec![start; n];
        let st = newton.solve(&law, &g, &s.foh.h0, &mut f);
        assert!(st.converged, "start {start}: {st:?}");
        f
    };
    for law in [s.law, PenaltyLaw { stiffness: 3e7, exponent: 1.5 }] {
        let a = solve(0.0, law);
        let b = solve(5000.0, law);
        for i in 0..n {
            assert!((a[i] - b[i]).abs() < 1e-8 * a.iter().cloned().fold(1.0, f64::max), "γ = {}: point {i}: {} vs {}", law.exponent, a[i], b[i]);
        }
    }
}

#[test]
fn the_fused_step_equals_the_two_pass_first_order_hold_and_folding_keeps_one_root_per_pair() {
    let base = load_model("ring-fe-foundation").unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap();
    let omega = -55.6;
    let points = ContactPoints::window(&base, 0.4).unwrap();
    let nc = points.len();
    let foh = FohModal::new(&model, omega, &points.rows, 5e-5).unwrap();
    let m = base.n_modes();
    // Underdamped everywhere: one kept root per conjugate pair, Im λ > 0.
    assert_eq!(foh.n_states(), m, "kept {} roots of {}", foh.n_states(), 2 * m);
    assert!(foh.lambda.iter().all(|l| l.im > 0.0));
    // The folded to_state(to_modal(x)) is the identity on real states.
    let x0: Vec<f64> = (0..2 * m).map(|i| ((i * 37 % 11) as f64 - 5.0) * if i < m { 1e-5 } else { 1e-2 }).collect();
    let back = foh.to_state(&foh.to_modal(&x0));
    let scale = x0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..2 * m {
        assert!((back[i] - x0[i]).abs() < 1e-9 * scale, "x[{i}]: got {} expected {}", back[i], x0[i]);
    }
    // Seeded forces; the two-pass oracle and the fused step give the same responses and states.
    let force = |n: usize, i: usize| if (i + n / 7) % 3 == 0 { 0.0 } else { 100.0 * (1.0 + ((n * 13 + i * 7) % 17) as f64 / 17.0) };
    let mut z = foh.to_modal(&x0);
    let f0: Vec<f64> = (0..nc).map(|i| force(0, i)).collect();
    let mut y = foh.start(&z, &f0);
    let mut zp = vec![c64::new(0.0, 0.0); foh.n_states()];
    let (mut r1, mut r2) = (vec![0.0; nc], vec![0.0; nc]);
    let mut f_prev = f0;
    for n in 1..=2000 {
        let f: Vec<f64> = (0..nc).map(|i| force(n, i)).collect();
        foh.predict(&z, &f_prev, &mut zp, &mut r1);
        foh.response(&y, &mut r2);
        for i in 0..nc {
            assert!((r1[i] - r2[i]).abs() < 1e-10 * r1[i].abs().max(1e-6), "step {n} point {i}: fused {} vs two-pass {}", r2[i], r1[i]);
        }
        foh.complete(&zp, &f, &mut z);
        let zf = foh.state_of(&y, &f);
        for k in 0..foh.n_states() {
            assert!((zf[k] - z[k]).norm() < 1e-10 * z[k].norm().max(1e-9), "step {n} state {k}: fused {} vs two-pass {}", zf[k], z[k]);
        }
        foh.advance(&mut y, &f);
        f_prev = f;
    }
}

#[test]
fn the_small_active_set_lu_solves_like_faer() {
    use faer::linalg::solvers::Solve;
    use rolltyre::contact::newton::SmallLu;
    for n in [1usize, 2, 5, 17, 41] {
        let a = Mat::from_fn(n, n, |i, j| if i == j { 3.0 + i as f64 * 0.1 } else { ((i * 7 + j * 3) % 5) as f64 * 0.2 - 0.4 });
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.5).collect();
        let lu = SmallLu::new(n, (0..n * n).map(|k| a[(k / n, k % n)]).collect());
        let mut x = b.clone();
        lu.solve_in_place(&mut x);
        let want = a.partial_piv_lu().solve(Mat::from_fn(n, 1, |i, _| b[i]));
        for i in 0..n {
            assert!((x[i] - want[(i, 0)]).abs() < 1e-12, "n = {n}, x[{i}]: got {} expected {}", x[i], want[(i, 0)]);
        }
    }
}

#[test]
fn undamped_free_vibration_conserves_the_jacobi_integral_over_1e5_steps() {
    let base = load_model("ring-fe-foundation").unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let omega = -55.6;
    let points = ContactPoints::window(&base, 0.3).unwrap();
    let foh = FohModal::new(&model, omega, &points.rows, 5e-5).unwrap();
    let m = base.n_modes();
    let k = model.matrices(omega).K;
    let energy = |x: &[f64]| {
        let (eta, deta) = x.split_at(m);
        let kin: f64 = deta.iter().map(|v| v * v).sum::<f64>() * 0.5;
        let pot: f64 = (0..m).map(|i| (0..m).map(|j| eta[i] * k[(i, j)] * eta[j]).sum::<f64>()).sum::<f64>() * 0.5;
        kin + pot
    };
    // A seeded initial state spread over all modes.
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let x0: Vec<f64> = (0..2 * m).map(|i| rnd() * if i < m { 1e-3 } else { 1.0 }).collect();
    let e0 = energy(&x0);
    let mut z = foh.to_modal(&x0);
    let zero = vec![0.0; points.len()];
    let mut zp = vec![c64::new(0.0, 0.0); foh.n_states()];
    let mut r = vec![0.0; points.len()];
    let mut worst = 0.0f64;
    for n in 1..=100_000 {
        foh.predict(&z, &zero, &mut zp, &mut r);
        foh.complete(&zp, &zero, &mut z);
        if n % 10_000 == 0 {
            let e = energy(&foh.to_state(&z));
            worst = worst.max((e - e0).abs() / e0);
        }
    }
    assert!(worst < 1e-8, "Jacobi integral drifted by {worst:e} (relative) over 1e5 steps");
}

#[test]
fn bad_scenarios_are_refused_before_any_computing() {
    let dir = TempDir::new("scenario-errors");
    std::fs::write(dir.join("typo.toml"), "tyre = \"ring-fe-foundation\"\nspeed_kmh = 60\nlaod_n = 3500\nroad = \"r.csv\"\n").unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["simulate", "--set", "load_n=-5"], vec!["load_n", "> 0"]),
        (vec!["simulate", "--set", "speed_kmh=nan"], vec!["speed_kmh", "finite"]),
        (vec!["simulate", "--set", "duration_s=100"], vec!["road", "covers"]),
        (vec!["simulate", "--set", "sample_rate_hz=2000"], vec!["sample_rate_hz", "too coarse"]),
        (vec!["simulate", "--set", "contact.stifness_n_per_m=1"], vec!["stifness_n_per_m"]),
        // Above the prestressed ring's first critical speed (342 km/h).
        (vec!["simulate", "--set", "speed_kmh=400"], vec!["speed_kmh", "critical", "allow_supercritical"]),
        (vec!["simulate", "--set", "solver=magic"], vec!["magic"]),
        (vec!["simulate", "typo.toml"], vec!["typo.toml", "laod_n"]),
        (vec!["simulate", "missing.toml"], vec!["missing.toml"]),
        (vec!["simulate", "--set", "tyre=ring-fe", "--set", "duration_s=0.01"], vec!["static support"]),
    ];
    for (args, needles) in cases {
        let (code, out, err) = util::run(&args, dir.path());
        assert_eq!(code, 2, "{args:?}: exit {code}\nstderr {err}\nstdout {out}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: not one line: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: error lacks '{n}': {err}");
        }
        assert!(!dir.join("out/hub.csv").exists(), "{args:?} wrote outputs");
    }
}

#[test]
fn near_the_critical_speed_the_program_warns() {
    let dir = TempDir::new("near-critical");
    let s = sim(&["duration_s=0.001"]);
    let vc = s.critical_speed_kmh.unwrap();
    let v = format!("speed_kmh={}", 0.95 * vc);
    let (code, _out, err) = util::run(&["simulate", "--set", &v, "--set", "duration_s=0.002", "--set", "sample_rate_hz=40000"], dir.path());
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning") && err.contains("critical"), "no warning at 95 % of {vc} km/h: {err}");
}

#[test]
fn simulate_writes_the_hub_csv_summary_and_plots() {
    let dir = TempDir::new("simulate-cli");
    let (code, out, err) = util::run(&["simulate", "--set", "duration_s=0.05", "--probe", "150:radial", "-o", "res"], dir.path());
    assert_eq!(code, 0, "stdout {out}\nstderr {err}");
    let csv = std::fs::read_to_string(dir.join("res/hub.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm,contact_force_n,contact_length_m,points_in_contact,newton_iterations,fz_momentum_n"
    );
    assert_eq!(lines.count(), 1000, "0.05 s at 20 kHz");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("res/summary.json")).unwrap()).unwrap();
    assert!((summary["static_load_n"].as_f64().unwrap() - 3500.0).abs() < 1e-6);
    assert_eq!(summary["contact_points"].as_u64().unwrap(), 41);
    for f in ["res/hub_force.png", "res/hub_spectrum.png", "res/probes.csv", "res/scenario.toml"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    // The written scenario reproduces the run.
    let (code, _, err) = util::run(&["simulate", "res/scenario.toml", "-o", "again"], dir.path());
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(dir.join("res/hub.csv")).unwrap(), std::fs::read(dir.join("again/hub.csv")).unwrap());
    // The printed default is a valid scenario.
    let (code, text, _) = util::run(&["scenario", "--print-default"], dir.path());
    assert_eq!(code, 0);
    Scenario::from_toml(&text, std::path::Path::new("printed"), dir.path(), &[]).unwrap();
}

#[test]
fn green_and_modal_paths_agree_over_a_cosine_bump() {
    // DESIGN.md §7: the same scenario by the Green's-function path (IFFT Green's functions,
    // history convolution, then the force history drives the modal model) and the modal path.
    let road = "road={ spacing_m = 0.001, lead_in_m = 2.2, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";
    let common = ["speed_kmh=60", road, "duration_s=0.12"];
    let run = |solver: &str| {
        let mut sets = common.to_vec();
        sets.push(solver);
        let s = sim(&sets);
        (s.statics.total_n, records(&s))
    };
    let (f0m, modal) = run("solver=\"modal\"");
    let (f0g, green) = run("solver=\"green\"");
    assert!((f0m - f0g).abs() < 1e-9 * f0m, "static loads differ: {f0m} vs {f0g}");
    assert_eq!(modal.len(), green.len());
    let fz0 = modal[0].wrench[2];
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (mut s, mut n) = (0.0, 0.0);
        for x in v {
            s += x * x;
            n += 1.0;
        }
        (s / n).sqrt()
    };
    let fluct = rms(&mut modal.iter().map(|r| r.wrench[2] - fz0));
    let diff = rms(&mut modal.iter().zip(&green).map(|(a, b)| a.wrench[2] - b.wrench[2]));
    assert!(fluct > 1.0, "the bump should excite the hub: RMS fluctuation {fluct} N");
    // Both paths are exact for forces linear between samples; what separates them is the
    // Green's functions' decay tolerance (1e-7): measured 7e-9 of the fluctuation.
    assert!(diff < 1e-5 * fluct, "RMS(Fz modal − Fz green) = {diff:.4e} N vs RMS fluctuation {fluct:.3} N");
    eprintln!("green vs modal: RMS difference {diff:.3e} N of {fluct:.3} N fluctuation");
}

#[test]
fn a_sweep_runs_every_speed_and_road_in_parallel_and_each_run_equals_its_single_simulation() {
    let dir = TempDir::new("sweep");
    let roads = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("roads");
    let (bump, iso) = (roads.join("cosine-bump-1mm-x-50mm.road.toml"), roads.join("iso8608-c.road.toml"));
    let road_arg = format!("{},{}", bump.display(), iso.display());
    // From 1.9 m: both roads leave their 2 m flat lead-in within the run, so a run given the
    // other road's heights would differ.
    let common = ["--set", "duration_s=0.03", "--set", "output.plots=false", "--set", "road_start_m=1.9"];
    let mut args = vec!["sweep", "--speed-kmh", "30:90:3", "--road", &road_arg, "--jobs", "2", "-o", "sw"];
    args.extend_from_slice(&common);
    let (code, out, err) = util::run(&args, dir.path());
    assert_eq!(code, 0, "sweep failed: {err}\n{out}");
    let table = std::fs::read_to_string(dir.join("sw/sweep.csv")).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 6, "expected 3 speeds × 2 roads:\n{table}");
    for r in &rows {
        assert!(r.split(',').nth(3) == Some("ok"), "row not ok: {r}");
    }
    // A run on each road again on its own, on one thread: the same bytes (the sweep reads each
    // road once and shares it, so the second road's run is checked as well as the first's).
    for (speed, road, run, out_dir) in [("60", &bump, "060.00kmh_cosine-bump-1mm-x-50mm", "one"), ("90", &iso, "090.00kmh_iso8608-c", "two")] {
        let speed_set = format!("speed_kmh={speed}");
        let road_set = format!("road={}", toml::Value::String(road.to_string_lossy().into_owned()));
        let mut single = vec!["simulate", "--set", &speed_set, "--set", &road_set, "-o", out_dir];
        single.extend_from_slice(&common);
        let out = util::rolltyre().args(&single).current_dir(dir.path()).env("RAYON_NUM_THREADS", "1").output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let a = std::fs::read(dir.join("sw").join(run).join("hub.csv")).unwrap();
        let b = std::fs::read(dir.join(out_dir).join("hub.csv")).unwrap();
        assert!(a == b, "the sweep's run {run} differs from the single run ({} vs {} bytes)", a.len(), b.len());
    }
    // Every row is its folder's run: same speed and road in the folder's summary.
    for r in &rows {
        let f: Vec<&str> = r.split(',').collect();
        let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("sw").join(f[0]).join("summary.json")).unwrap()).unwrap();
        let v: f64 = f[1].parse().unwrap();
        assert_eq!(summary["speed_kmh"].as_f64(), Some(v), "{r}");
        assert!(f[0].ends_with(f[2]), "{r}");
    }
}

/// A sweep builds the rotating model once ([`SharedModel`]); a run takes it only where it is
/// the model the run would build: another formulation, damping or prestress gets its own.
#[test]
fn a_shared_rotating_model_serves_only_the_runs_it_fits() {
    use rolltyre::contact::SharedModel;
    let sc = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scenario::default_with(&sets).unwrap()
    };
    let base_sc = sc(&[]);
    let inputs = rolltyre::scenario::load_inputs(&base_sc).unwrap();
    let shared = SharedModel::build(&base_sc, &inputs.base).unwrap();
    assert!(shared.fits(&base_sc, &inputs.base));
    let omega = -40.0;
    for sets in [&["formulation=\"paper\""][..], &["centrifugal_prestress=false"], &["damping.kind=\"modal\"", "damping.ratio=0.05"]] {
        let other = sc(sets);
        assert!(!shared.fits(&other, &inputs.base), "{sets:?}: the default's model must not fit");
        let with = Simulation::new_with(other.clone(), inputs.clone(), Some(&shared)).unwrap();
        let own = Simulation::new(other, inputs.clone()).unwrap();
        let (a, b) = (with.model.matrices(omega), own.model.matrices(omega));
        let diff = (&a.K - &b.K).norm_max() + (&a.C - &b.C).norm_max();
        assert!(diff == 0.0, "{sets:?}: the run's model differs from its own by {diff:e}");
        let shared_k = Simulation::new_with(base_sc.clone(), inputs.clone(), Some(&shared)).unwrap().model.matrices(omega).K;
        assert!((&shared_k - &b.K).norm_max() > 0.0, "{sets:?}: the case does not change the model, so it tests nothing");
    }
}

/// SIGINT during a sweep (raised by the test hook at a fixed step of the first run, so it lands
/// inside the time loop on any machine): exit 130, the sweep table is written, every run is
/// marked as interrupted at a time on the step grid before its end, and each run's folder keeps
/// the rows it finished.
#[cfg(unix)]
#[test]
fn sigint_during_a_sweep_marks_the_cut_runs_and_keeps_their_rows() {
    let dir = TempDir::new("sweep-sigint");
    let args = ["sweep", "--speed-kmh", "30:60:2", "--jobs", "1", "--set", "duration_s=1.0", "--set", "output.plots=false", "-o", "sw"];
    let out = util::interrupt_at_step(&args, dir.path(), 5_000);
    let se = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "exit status {:?}: {se}", out.status);
    let table = std::fs::read_to_string(dir.join("sw/sweep.csv")).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{table}");
    for r in &rows {
        let f: Vec<&str> = r.split(',').collect();
        let status = f[3];
        let t: f64 = status.strip_prefix("interrupted at ").and_then(|x| x.strip_suffix(" s")).and_then(|x| x.parse().ok()).unwrap_or_else(|| panic!("run {} not marked as interrupted: {r}", f[0]));
        assert!(t < 1.0, "run {} cut at {t} s, after its end", f[0]);
        let n = t * 20000.0;
        assert!((n - n.round()).abs() < 1e-6, "run {} cut at {t} s, not on the step grid", f[0]);
        let rows_kept = std::fs::read_to_string(dir.join("sw").join(f[0]).join("hub.csv")).unwrap().lines().count() - 1;
        assert_eq!(rows_kept, n.round() as usize, "run {}: hub.csv rows vs the cut time {t} s", f[0]);
    }
}

#[test]
fn a_sweep_with_a_bad_road_is_refused_before_any_run_and_names_the_run() {
    let dir = TempDir::new("sweep-bad");
    let (code, _out, err) = util::run(&["sweep", "--speed-kmh", "30:60:2", "--road", "no-such-road.csv", "-o", "sw"], dir.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no-such-road.csv") && err.contains("030.00kmh"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.join("sw/sweep.csv").exists());
    let (code, _out, err) = util::run(&["sweep", "--speed-kmh", "30:abc:2"], dir.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--speed-kmh"), "{err}");
}

#[test]
fn partitioned_overlap_save_history_equals_the_direct_sum() {
    use rolltyre::contact::history::{DirectHistory, History, PartitionedHistory};
    let mut seed = 0x853c49e6748fea9bu64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for (nc, len, b) in [(1usize, 5usize, 2usize), (3, 37, 8), (5, 200, 16), (4, 64, 64), (2, 300, 32)] {
        // Decaying oscillating Green's functions, random per pair.
        let h: Vec<f64> = (0..len * nc * nc)
            .map(|k| {
                let j = k / (nc * nc);
                rnd() * (-(j as f64) / (len as f64 / 3.0)).exp() * (0.3 * j as f64).cos()
            })
            .collect();
        let mut d = DirectHistory::new(nc, len, &h);
        let mut p = PartitionedHistory::new(nc, len, &h, b);
        let (mut rd, mut rp) = (vec![0.0; nc], vec![0.0; nc]);
        let mut worst = 0.0f64;
        for n in 0..(3 * len + 17) {
            d.response(&mut rd);
            p.response(&mut rp);
            let scale = rd.iter().fold(1e-3f64, |a, v| a.max(v.abs()));
            for a in 0..nc {
                worst = worst.max((rd[a] - rp[a]).abs() / scale);
                assert!((rd[a] - rp[a]).abs() < 1e-12 * scale, "Nc {nc}, L {len}, B {b}, step {n}, point {a}: partitioned {} vs direct {}", rp[a], rd[a]);
            }
            // Forces that switch on and off, like points entering and leaving contact.
            let df: Vec<f64> = (0..nc).map(|_| if rnd() > -0.2 { 100.0 * rnd() } else { 0.0 }).collect();
            d.push(&df);
            p.push(&df);
        }
        eprintln!("history Nc {nc}, L {len}, B {b}: worst relative difference {worst:.1e}");
    }
}

#[test]
fn a_run_that_fails_mid_way_keeps_every_finished_step_and_names_the_time() {
    // Flat lead-in (the static state needs no Newton step), then a cleat that needs one:
    // with no Newton iterations allowed the run must stop where the cleat arrives.
    let cleat = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("roads/cleat-10mm-x-20mm.road.toml");
    let road = format!("road={}", toml::Value::String(cleat.to_string_lossy().into_owned()));
    let mut s = sim(&["speed_kmh=30", &road, "road_start_m=1.5", "duration_s=0.1"]);
    s.scenario.contact.newton_max_iter = 0;
    let (out, err) = s.run_partial(None, |_| {});
    let err = err.expect("the run should have failed at the cleat").to_string();
    let t_cut = out.cut_short_at_s.expect("cut_short_at_s");
    assert!(err.contains("did not converge") && err.contains("t = "), "{err}");
    assert_eq!(out.stopped_by.as_deref(), Some(err.as_str()));
    // The cleat (at s = 2 m) passes under the front contact point at (0.5 m − x_max)/v and
    // under the lowest point at 0.5 m / v: it touches the tread in between.
    let x_max = s.points.x_m.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (t_front, t_bottom) = ((0.5 - x_max) / s.speed_m_per_s, 0.5 / s.speed_m_per_s);
    assert!(t_cut > t_front && t_cut < t_bottom, "stopped at {t_cut} s, expected between {t_front:.4} and {t_bottom:.4} s");
    assert_eq!(out.records.len(), (t_cut / s.dt_s).round() as usize, "records up to the last good step");
    assert!(out.records.iter().all(|r| r.wrench.iter().all(|v| v.is_finite())));
    assert!(s.run(None, |_| {}).is_err(), "run() reports the same failure as an error");
}

#[test]
fn the_same_scenario_gives_bit_identical_csv_and_mcap_on_one_thread_or_many() {
    let dir = TempDir::new("determinism");
    let mut outs = Vec::new();
    for (k, threads) in ["1", "4"].iter().enumerate() {
        let o = format!("o{k}");
        let mcap = format!("{o}/run.mcap");
        let out = util::rolltyre()
            .args(["simulate", "--set", "duration_s=0.05", "--set", "output.plots=false", "--mcap", &mcap, "-o", &o])
            .current_dir(dir.path())
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        outs.push(o);
    }
    for f in ["hub.csv", "run.mcap", "scenario.toml"] {
        let a = std::fs::read(dir.join(&outs[0]).join(f)).unwrap();
        let b = std::fs::read(dir.join(&outs[1]).join(f)).unwrap();
        assert!(a == b, "{f} differs between 1 and 4 threads ({} vs {} bytes)", a.len(), b.len());
    }
    // The summaries differ only in the wall-clock figures.
    let strip = |k: usize| {
        let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join(&outs[k]).join("summary.json")).unwrap()).unwrap();
        let m = v.as_object_mut().unwrap();
        m.remove("wall_time_s");
        m.remove("real_time_factor");
        v
    };
    assert_eq!(strip(0), strip(1));
}
