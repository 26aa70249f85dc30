//! The wheel on a moving hub (`[hub]`): the quarter car's modes against the 2-DOF
//! closed form, a long road wave, the energy balance, prescribed motion against the static
//! stiffness, the fixed hub unchanged, and the measured roads.

use crate::util::{self, TempDir};
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use rolltyre::contact::newton::Newton;
use rolltyre::contact::preload::{solve_static, Target};
use rolltyre::contact::simulate::{HubRecord, RunOutput, Simulation};
use rolltyre::road::FootprintMode;
use rolltyre::wheel::{HubCoord, HubSpec};

fn sim(sets: &[&str]) -> Simulation {
    util::default_sim(sets)
}

fn run(s: &Simulation) -> RunOutput {
    s.run(None, |_| {}).unwrap()
}

const FLAT: &str = "road={ spacing_m = 0.005, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";

/// The tyre's static vertical stiffness from this model: with the active set of the static
/// state fixed, the patch compliance H(0, Ω) (the static solve's) in series with the penalty
/// springs, `k_t = 1ᵀ (H_AA + I/k)⁻¹ 1`.
fn static_vertical_stiffness(s: &Simulation) -> f64 {
    let act: Vec<usize> = (0..s.points.len()).filter(|&i| s.statics.forces_n[i] > 0.0).collect();
    let k = s.law.stiffness;
    let a = Mat::from_fn(act.len(), act.len(), |p, q| s.statics.compliance[(act[p], act[q])] + if p == q { 1.0 / k } else { 0.0 });
    let inv = a.partial_piv_lu().inverse();
    let mut kt = 0.0;
    for p in 0..act.len() {
        for q in 0..act.len() {
            kt += inv[(p, q)];
        }
    }
    kt
}

#[test]
fn quarter_car_modes_match_the_two_dof_closed_form_with_the_tyres_static_stiffness() {
    // No tyre damping, so that the damping ratios come from the suspension damper alone.
    let s = sim(&["speed_kmh=30", FLAT, "duration_s=0.001", "hub.kind=\"quarter_car\"", "damping={ kind = \"none\" }"]);
    let hub = s.hub.as_ref().unwrap();
    let HubSpec::QuarterCar(qc) = &s.scenario.hub else { panic!() };
    let kt = static_vertical_stiffness(&s);
    let tangent: Vec<f64> = s.statics.forces_n.iter().map(|&f| if f > 0.0 { s.law.stiffness } else { 0.0 }).collect();
    let ev = hub.coupled.eigenvalues_with_contact(&tangent).unwrap();
    let expected = qc.closed_form(hub.sprung_mass_kg, kt, 0.0);
    println!("k_t = {kt:.1} N/m, m_s = {:.2} kg, m_t = {:.3} kg", hub.sprung_mass_kg, hub.participation.tyre_mass_kg);
    // Body mode: the tyre is quasi-static there (its lowest mode is far above); wheel hop: the
    // tyre model's own mass (m_t of m_u) sits partly in the patch rather than on the rim, which
    // shifts the frequency by up to m_t/(2 m_u) (about 1.4 % here) — the bound used.
    let bounds = [(0.002, 0.01), (0.5 * hub.participation.tyre_mass_kg / qc.unsprung_mass_kg, 0.05)];
    for (md, (ftol, ztol)) in expected.iter().zip(bounds) {
        let s_ref = c64::new(md.root.0, md.root.1);
        let got = ev.iter().filter(|z| z.im >= 0.0).min_by(|a, b| (*a - s_ref).norm().total_cmp(&(*b - s_ref).norm())).unwrap();
        let (f, z) = (got.norm() / std::f64::consts::TAU, -got.re / got.norm());
        println!("mode: coupled model {f:.4} Hz ζ {z:.4}; 2-DOF closed form {:.4} Hz ζ {:.4}", md.frequency_hz, md.damping_ratio);
        assert!((f - md.frequency_hz).abs() < ftol * md.frequency_hz, "frequency {f} Hz vs closed form {} Hz (tolerance {ftol})", md.frequency_hz);
        assert!((z - md.damping_ratio).abs() < ztol * md.damping_ratio, "damping ratio {z} vs closed form {} (tolerance {ztol})", md.damping_ratio);
    }
}

fn wave_road(height_m: f64, length_m: f64) -> String {
    format!(
        "road={{ spacing_m = 0.01, lead_in_m = 1.0, section = [{{ kind = \"cosine_bump\", height_m = {height_m}, length_m = {length_m} }}, {{ kind = \"flat\", length_m = 3.0 }}] }}"
    )
}

#[test]
fn long_slow_road_wave_is_followed_by_the_hub_at_the_static_load() {
    // 30 mm over 40 m at 30 km/h: 0.21 Hz, far below the body mode (about 1.3 Hz).
    let road = wave_road(0.03, 40.0);
    let s = sim(&["speed_kmh=30", &road, "duration_s=5.0", "sample_rate_hz=10000", "hub.kind=\"quarter_car\""]);
    let r = run(&s).records;
    let load = s.statics.total_n;
    let mut worst_f = 0.0f64;
    let mut worst_y = 0.0f64;
    let mut top = 0.0f64;
    for x in &r {
        worst_f = worst_f.max((x.contact_force_n - load).abs());
        // The road under the hub (the patch's centre) against the hub's rise.
        let s_hub = s.s0_m + s.speed_m_per_s * x.t_s;
        let rise = s.road.height_m(s_hub, 0.0) - s.road.height_m(s.s0_m, 0.0);
        let y = x.hub.unwrap().y_m;
        worst_y = worst_y.max((y - rise).abs());
        top = top.max(y);
    }
    println!("worst |F − F_s| = {worst_f:.2} N of {load:.1} N; worst |y_hub − y_road| = {:.3} mm; top {:.2} mm", 1e3 * worst_y, 1e3 * top);
    assert!(top > 0.9 * 0.03, "the hub rose only {top} m over a 30 mm wave");
    assert!(worst_f < 0.01 * load, "contact force strayed {worst_f} N from the static {load} N (1 %)");
    assert!(worst_y < 0.01 * 0.03, "hub vs road height: worst {worst_y} m (1 % of the wave)");
}

#[test]
fn prescribed_slow_hub_lowering_adds_the_static_stiffness_times_the_travel() {
    // Lower the hub by 0.5 mm over 0.15 s (a smooth table), hold; the extra contact force
    // settles to k_t × 0.5 mm.
    let t: Vec<f64> = (0..=30).map(|i| 0.01 * i as f64).collect();
    let y: Vec<f64> = t.iter().map(|&t| -0.0005 * (0.5 - 0.5 * (std::f64::consts::PI * (t / 0.15).min(1.0)).cos())).collect();
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let spec = format!("hub={{ kind = \"prescribed\", t_s = [{}], y_m = [{}] }}", list(&t), list(&y));
    let s = sim(&["speed_kmh=30", FLAT, "duration_s=0.3", "sample_rate_hz=10000", &spec]);
    let r = run(&s).records;
    let tail: Vec<&HubRecord> = r.iter().filter(|x| x.t_s > 0.25).collect();
    let mean = tail.iter().map(|x| x.contact_force_n).sum::<f64>() / tail.len() as f64;
    // A second path: the static contact solve at the lowered hub height.
    let k = s.model.matrices(s.omega_rad_per_s).K;
    let ground: Vec<f64> = (0..s.points.len()).map(|i| -s.points.y_m[i]).collect();
    let mut newton = Newton::new(s.points.len(), 1e-9, 50);
    let st = solve_static(&k, &s.points.rows, None, &ground, &s.law, s.laws.as_deref(), Target::HubHeight(s.statics.hub_height_m - 0.0005), &mut newton).unwrap();
    let kt = static_vertical_stiffness(&s);
    println!("settled contact force {mean:.3} N; static solve at the lowered hub {:.3} N (static {:.3} N, tangent k_t·Δy = {:.2} N)", st.total_n, s.statics.total_n, kt * 0.0005);
    let df = st.total_n - s.statics.total_n;
    assert!((mean - st.total_n).abs() < 1e-3 * df, "settled {mean} N vs static solve {} N (ΔF {df} N)", st.total_n);
    // The hub follows the table.
    let last = r.last().unwrap().hub.unwrap();
    assert!((last.y_m + 0.0005).abs() < 1e-12, "hub y at the end {}", last.y_m);
}

#[test]
fn quarter_car_hub_force_from_the_rim_equals_the_momentum_balance_over_a_bump() {
    let road = "road={ spacing_m = 0.001, lead_in_m = 2.5, section = [{ kind = \"cosine_bump\", height_m = 0.002, length_m = 0.1 }, { kind = \"flat\", length_m = 10.0 }] }";
    let s = sim(&["speed_kmh=60", road, "duration_s=0.3", "hub.kind=\"quarter_car\""]);
    let r = run(&s).records;
    let fmax = r.iter().map(|x| x.wrench[2].abs()).fold(0.0, f64::max);
    let worst = r.iter().map(|x| (x.wrench[2] - x.fz_momentum_n).abs()).fold(0.0, f64::max);
    let worst_x = r.iter().map(|x| (x.wrench[0] - x.fx_momentum_n).abs()).fold(0.0, f64::max);
    let dev = r.iter().map(|x| (x.wrench[2] - r[0].wrench[2]).abs()).fold(0.0, f64::max);
    println!("rim vs momentum: Fz {worst:e} N, Fx {worst_x:e} N of {fmax} N; bump ΔFz {dev} N");
    assert!(worst < 1e-6 * fmax && worst_x < 1e-6 * fmax, "rim vs momentum: {worst:e} / {worst_x:e} N of {fmax} N");
    assert!(dev > 10.0, "the bump changed Fz by only {dev} N");
}

/// Physical energies of the tyre-on-quarter-car from the FE mass matrix and the modal
/// stiffness, assembled here independently of the coupled system's matrices.
#[test]
fn energy_balance_suspension_and_tyre_dissipation_equal_the_road_work() {
    let road = "road={ spacing_m = 0.005, lead_in_m = 1.0, section = [{ kind = \"iso8608\", class = \"C\", length_m = 12.0, seed = 3, band_cycles_per_m = [0.5, 5.0] }] }";
    let mut s = sim(&["speed_kmh=30", road, "duration_s=1.0", "sample_rate_hz=20000", "hub.kind=\"quarter_car\"", "contact.footprint=\"point\""]);
    s.record_state = true;
    let out = run(&s);
    let hub = s.hub.as_ref().unwrap();
    let HubSpec::QuarterCar(qc) = s.scenario.hub.clone() else { panic!() };
    let (m, nq) = (hub.coupled.m, hub.coupled.n_q());
    let nx = 2 * nq;
    let (ix, iy, is) = (hub.coupled.index(HubCoord::HubX).unwrap(), hub.coupled.index(HubCoord::HubY).unwrap(), hub.coupled.index(HubCoord::SprungY).unwrap());
    let omega = s.omega_rad_per_s;
    let mats = s.model.matrices(omega);
    let ops = &s.model.ops;
    let d = &s.model.damping_diag;
    // u_abs = Φ η̇ + T ȧ over the FE DOFs; KE = ½ u̇ᵀ M u̇ + ½ (m_u − m_t)|ȧ|² + ½ m_s ẏ_s².
    let base = &s.base;
    let ndof = base.n_dofs();
    let kinds: Vec<rolltyre::modal_base::DofKind> = base.dofs.iter().map(|d| d.kind).collect();
    let m_t = hub.participation.tyre_mass_kg;
    let ms = hub.sprung_mass_kg;
    let w = (qc.unsprung_mass_kg + ms) * qc.gravity_m_per_s2;
    let energy = |x: &[f64], forces: &[f64]| -> f64 {
        let (q, v) = (&x[..nq], &x[nq..]);
        let mut ud = vec![0.0; ndof];
        for i in 0..ndof {
            ud[i] = (0..m).map(|k| base.phi[(i, k)] * v[k]).sum::<f64>()
                + match kinds[i] {
                    rolltyre::modal_base::DofKind::Ux => v[ix],
                    rolltyre::modal_base::DofKind::Uy => v[iy],
                    _ => 0.0,
                };
        }
        let mu = base.mass.mul_vec(&ud);
        let ke = 0.5 * ud.iter().zip(&mu).map(|(a, b)| a * b).sum::<f64>()
            + 0.5 * (qc.unsprung_mass_kg - m_t) * (v[ix] * v[ix] + v[iy] * v[iy])
            + 0.5 * ms * v[is] * v[is];
        // Strain: ½ ηᵀ (V + Ω² S₂) η, the suspension and the bushing springs.
        let mut se = 0.0;
        for a in 0..m {
            for b in 0..m {
                let kab = if a == b { s.model.omega_k[a].powi(2) } else { 0.0 } + omega * omega * ops.S2[(a, b)];
                se += 0.5 * q[a] * kab * q[b];
            }
        }
        se += 0.5 * qc.spring_n_per_m * (q[iy] - q[is]).powi(2) + 0.5 * qc.bushing_x_n_per_m * q[ix] * q[ix];
        // Gravity (with the spring's preload) and the penalty springs (linear: F²/2k).
        let pe = w * q[iy] + forces.iter().map(|f| f * f / (2.0 * s.law.stiffness)).sum::<f64>();
        ke + se + pe
    };
    let dissipation = |x: &[f64]| -> (f64, f64) {
        let (q, v) = (&x[..nq], &x[nq..]);
        // Tyre: D on the modal rates, and the circulatory Ω D P₁ stiffness (K − V − Ω²S₂).
        let mut dt = 0.0;
        for a in 0..m {
            dt += d[a] * v[a] * v[a];
            for b in 0..m {
                let kc = mats.K[(a, b)] - if a == b { s.model.omega_k[a].powi(2) } else { 0.0 } - omega * omega * ops.S2[(a, b)];
                dt += v[a] * kc * q[b];
            }
        }
        let ds = qc.damper_n_s_per_m * (v[iy] - v[is]).powi(2) + qc.bushing_x_n_s_per_m * v[ix] * v[ix];
        (dt, ds)
    };
    let nc = s.points.len();
    let half = 0.5 * s.points.spacing_m;
    let y_road = |t: f64, i: usize| s.road.footprint_height_m(s.s0_m + s.speed_m_per_s * t + s.points.x_m[i], s.points.z_m[i], half, 0.0, FootprintMode::Point);
    let dt = s.dt_s;
    let steps = out.records.len();
    // A steady stretch: from 0.2 s to the end.
    let n0 = (0.2 / dt) as usize;
    let (mut work, mut diss_t, mut diss_s) = (0.0, 0.0, 0.0);
    for n in n0..steps - 1 {
        let (xa, xb) = (&out.states[n * nx..(n + 1) * nx], &out.states[(n + 1) * nx..(n + 2) * nx]);
        let (fa, fb) = (&out.forces[n * nc..(n + 1) * nc], &out.forces[(n + 1) * nc..(n + 2) * nc]);
        let (ta, tb) = (out.records[n].t_s, out.records[n + 1].t_s);
        for i in 0..nc {
            work += 0.5 * (fa[i] + fb[i]) * (y_road(tb, i) - y_road(ta, i));
        }
        let (da, sa) = dissipation(xa);
        let (db, sb) = dissipation(xb);
        diss_t += 0.5 * dt * (da + db);
        diss_s += 0.5 * dt * (sa + sb);
    }
    let e0 = energy(&out.states[n0 * nx..(n0 + 1) * nx], &out.forces[n0 * nc..(n0 + 1) * nc]);
    let e1 = energy(&out.states[(steps - 1) * nx..steps * nx], &out.forces[(steps - 1) * nc..steps * nc]);
    let resid = work - diss_t - diss_s - (e1 - e0);
    println!("road work {work:.4} J = tyre {diss_t:.4} J + suspension {diss_s:.4} J + ΔE {:.4} J; residual {resid:.3e} J", e1 - e0);
    assert!(diss_s > 0.1 && diss_t > 0.0, "nothing dissipated: tyre {diss_t} J, suspension {diss_s} J");
    // Trapezoidal quadrature of the powers: O((ω Δt)²/12), below 1e-4 for this 0.5–5 cycles/m
    // road (4–42 Hz at 30 km/h) sampled at 20 kHz; bound 2e-3 of the dissipated energy.
    assert!(resid.abs() < 2e-3 * (diss_t + diss_s), "energy residual {resid:e} J of {} J dissipated", diss_t + diss_s);
}

#[test]
fn fixed_hub_table_gives_the_same_hub_csv_bytes_as_no_hub_table() {
    let dir = TempDir::new("wheel-fixed");
    let base = ["simulate", "--set", "duration_s=0.05"];
    let (c1, _, e1) = util::run(&[&base[..], &["-o", "a"]].concat(), dir.path());
    let (c2, _, e2) = util::run(&[&base[..], &["--set", "hub.kind=\"fixed\"", "-o", "b"]].concat(), dir.path());
    assert_eq!((c1, c2), (0, 0), "{e1}\n{e2}");
    let a = std::fs::read(dir.join("a/hub.csv")).unwrap();
    let b = std::fs::read(dir.join("b/hub.csv")).unwrap();
    assert!(a == b, "hub.csv differs with hub.kind = \"fixed\"");
    let text = String::from_utf8(a).unwrap();
    assert!(text.starts_with(rolltyre::output::hub::HUB_CSV_HEADER) && !text.contains("hub_y_m"), "the fixed hub's CSV gained columns");
}

#[test]
fn quarter_car_run_writes_hub_motion_columns_and_the_comfort_summary() {
    let dir = TempDir::new("wheel-qc-cli");
    let road = "road={ spacing_m = 0.005, lead_in_m = 1.0, section = [{ kind = \"iso8608\", class = \"C\", length_m = 10.0, seed = 1 }] }";
    let (c, out, err) = util::run(&["simulate", "--set", "duration_s=0.2", "--set", road, "--set", "hub.kind=\"quarter_car\"", "--json", "-o", "o"], dir.path());
    assert_eq!(c, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let h = &v["hub"];
    assert_eq!(h["kind"], "quarter_car");
    assert!(h["sprung_acc_rms_m_per_s2"].as_f64().unwrap() > 0.0 && h["sprung_acc_rms_wk_m_per_s2"].as_f64().unwrap() > 0.0, "{h}");
    let csv = std::fs::read_to_string(dir.join("o/hub.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(rolltyre::output::hub::HUB_MOTION_HEADER), "{header}");
    let cols = header.split(',').count();
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == cols));
}

#[test]
fn hub_errors_name_the_field_and_exit_2() {
    let dir = TempDir::new("wheel-errors");
    for (set, field) in [
        ("hub.kind=\"bogie\"", "unknown variant"),
        ("hub={ kind = \"quarter_car\", unsprung_mass_kg = 400.0 }", "hub.unsprung_mass_kg"),
        ("hub={ kind = \"quarter_car\", spring_n_per_m = -1.0 }", "hub.spring_n_per_m"),
        ("hub={ kind = \"prescribed\", t_s = [0.0, 0.5], y_m = [0.0, 0.001] }", "hub.t_s"),
    ] {
        let (c, _, err) = util::run(&["simulate", "--set", set, "-o", "o"], dir.path());
        assert_eq!(c, 2, "{set}: exit {c}: {err}");
        assert!(err.contains(field) && err.lines().count() == 1, "{set}: {err}");
    }
}

/// The measured roads at their full length (belgian_block.crg, 10 m) and the measured
/// two-column profile (a few seconds of its 544 m), at 30 and 60 km/h on the quarter car.
#[test]
fn measured_roads_on_the_quarter_car_keep_the_mean_load() {
    // The shared folder beside the checkout, or $ROLLTYRE_SHARED (a worktree elsewhere).
    let roads = std::env::var("ROLLTYRE_SHARED").map(std::path::PathBuf::from).unwrap_or_else(|_| util::shared_dir()).join("roads");
    if !roads.exists() {
        assert!(!util::under_ci(), "shared road files missing under CI: {}", roads.display());
        eprintln!("skipped: no shared road files at {}", roads.display());
        return;
    }
    for (file, kmh, max_s) in [("crg/belgian_block.crg", 30.0, f64::INFINITY), ("crg/belgian_block.crg", 60.0, f64::INFINITY), ("measured/sorel_iri_profile_1.txt", 30.0, 2.0), ("measured/sorel_iri_profile_1.txt", 60.0, 2.0)] {
        let path = roads.join(file);
        let road = rolltyre::road::load_road(&path).unwrap();
        let (r0, r1) = road.s_range_m();
        // The whole road less the patch (about ±0.1 m) and a margin.
        let v = kmh / 3.6;
        let dur = ((r1 - r0 - 0.4) / v).min(max_s);
        let sets = [
            format!("road=\"{}\"", path.display()),
            format!("speed_kmh={kmh}"),
            format!("duration_s={dur:.3}"),
            "sample_rate_hz=10000".to_string(),
            "hub.kind=\"quarter_car\"".to_string(),
        ];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        let s = sim(&sets);
        let out = run(&s);
        let sum = rolltyre::output::hub::summarise(&s.result(&out));
        let h = sum.hub.as_ref().unwrap();
        println!(
            "{file} at {kmh} km/h, {dur:.2} s: mean Fz/static {:.4}, peak contact {:.0} N, sprung RMS {:.3} m/s² (Wk {:.3}), hub y RMS {:.2} mm",
            h.mean_fz_over_static, sum.peak_contact_force_n, h.sprung_acc_rms_m_per_s2, h.sprung_acc_rms_wk_m_per_s2, 1e3 * h.hub_y_m.rms_fluctuation
        );
        // Over a run shorter than the body mode's period (0.8 s) the mean force also carries the
        // vehicle's change of vertical momentum, Δp / T (belgian_block.crg at 60 km/h is 0.58 s:
        // measured 0.977, reported, not asserted).
        if dur >= 1.0 {
            assert!((h.mean_fz_over_static - 1.0).abs() < 0.02, "{file} at {kmh} km/h: mean Fz / static = {}", h.mean_fz_over_static);
        }
        assert!(h.sprung_acc_rms_m_per_s2 > 0.0 && h.sprung_acc_rms_m_per_s2.is_finite());
    }
}

/// A quarter car over seconds of class C road draws the ride PSD, and the Wk-weighted PSD's
/// area is the summary's Wk-weighted RMS (Welch's segments against the whole record's FFT).
#[test]
fn a_long_quarter_car_run_plots_the_sprung_acceleration_psd_whose_weighted_area_is_the_wk_rms() {
    let dir = TempDir::new("wheel-ride");
    let fs = 10_000.0;
    let dur = rolltyre::output::ride::ride_min_duration_s(fs);
    let road = "road={ spacing_m = 0.005, lead_in_m = 1.0, section = [{ kind = \"iso8608\", class = \"C\", length_m = 40.0, seed = 3 }] }";
    let (d, r) = (format!("duration_s={dur}"), format!("sample_rate_hz={fs}"));
    let (c, out, err) = util::run(&["simulate", "--set", &d, "--set", &r, "--set", "speed_kmh=30", "--set", road, "--set", "hub.kind=\"quarter_car\"", "-o", "o"], dir.path());
    assert_eq!(c, 0, "{err}");
    assert!(dir.join("o").join(rolltyre::output::ride::RIDE_PLOT).exists(), "no ride plot:\n{out}");
    assert!(out.contains("quarter car: sprung-mass acceleration RMS") && out.contains(rolltyre::output::ride::RIDE_PLOT), "{out}");
    // The same run through the library: the PSD behind the plot.
    let sets = [d.as_str(), r.as_str(), "speed_kmh=30", road, "hub.kind=\"quarter_car\""];
    let s = sim(&sets);
    let out = run(&s);
    let p = rolltyre::output::ride::ride_psd(&out.records, fs).expect("a ride PSD");
    let area: f64 = p.frequency_hz.iter().zip(&p.density).map(|(f, d)| d * rolltyre::output::comfort::wk_gain(*f).powi(2)).sum::<f64>() * p.resolution_hz;
    let acc: Vec<f64> = out.records.iter().map(|x| x.hub.unwrap().sprung_acc_m_per_s2).collect();
    let direct = rolltyre::output::comfort::wk_weighted_rms(&acc, fs);
    eprintln!("Wk-weighted RMS: from the Welch PSD {:.5} m/s², from the whole record {direct:.5} m/s² ({} × {} samples)", area.sqrt(), p.segments, p.segment_len);
    // Welch's three Hann-weighted segments see the record's middle more than its ends, the whole
    // record's FFT all of it alike: measured 0.7 % apart here.
    assert!((area.sqrt() - direct).abs() < 0.05 * direct, "Welch {} vs direct {direct}", area.sqrt());
}
