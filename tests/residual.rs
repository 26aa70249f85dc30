//! Residual flexibility: the truncated modes' static compliance at the contact
//! points, `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ`, in the preload and the contact step.

use crate::contact::active_set_static;
use crate::fe::{have_ccx, inflated, uninflated};
use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::{HubRecord, Simulation};
use rolltyre::contact::ContactPoints;
use rolltyre::modal_base::residual::{residual_flexibility, static_compliance, Solver};
use rolltyre::modal_base::{format, ModalBase};
use std::path::Path;

/// A scenario for the model at `tyre` (absolute path or built-in name), with `body` (TOML
/// after the top-level fields) and overrides.
fn scenario(tyre: &str, top: &str, contact: &str, sets: &[&str]) -> Scenario {
    let text = format!("tyre = '{tyre}'\n{top}\n[contact]\n{contact}\n[output]\nplots = false\n");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_toml(&text, Path::new("<test>"), Path::new("."), &sets).unwrap()
}

fn records(s: &Simulation) -> Vec<HubRecord> {
    s.run(None, |_| {}).unwrap().records
}

/// The lowest `m` modes of `base` (a truncated base, for convergence checks).
fn truncated(base: &ModalBase, m: usize) -> ModalBase {
    let mut b = base.clone();
    b.phi = base.phi.subcols(0, m).to_owned();
    b.omega_rad_per_s.truncate(m);
    b.rim_reaction = base.rim_reaction.as_ref().map(|r| r.subcols(0, m).to_owned());
    b.name = format!("{}-{m}", base.name);
    b
}

#[test]
fn sparse_cholesky_columns_of_k_inverse_equal_cg_on_the_3d_torus() {
    if !have_ccx() {
        return;
    }
    let (_, base, _) = uninflated();
    let pts = ContactPoints::window(base, 20f64.to_radians()).unwrap();
    let rows: Vec<Vec<(usize, f64)>> = pts.dofs.iter().map(|&d| vec![d]).collect();
    let (full, factor_s, columns_s) = static_compliance(base, &rows, Solver::Cholesky).unwrap();
    eprintln!("uninflated coarse torus: {} DOFs, {} points: Cholesky {factor_s:.2} s, columns {columns_s:.3} s", base.n_dofs(), rows.len());
    // CG on one column (the most compliant point) is the oracle (tens of seconds a column):
    // E K⁻¹ Eᵀ e_c from an independent iterative solve, every row of that column.
    let c = (0..rows.len()).max_by(|&a, &b| full[(a, a)].total_cmp(&full[(b, b)])).unwrap();
    let k = base.stiffness.as_ref().unwrap();
    let mut rhs = vec![0.0; base.n_dofs()];
    rhs[rows[c][0].0] = rows[c][0].1;
    let t0 = std::time::Instant::now();
    let (x, it) = rolltyre::modal_base::residual::cg_solve(k, &rhs, 1e-12, 400_000).unwrap();
    let d = full[(c, c)];
    for (i, r) in rows.iter().enumerate() {
        let got = r[0].1 * x[r[0].0];
        assert!((got - full[(i, c)]).abs() < 1e-8 * d, "K⁻¹[{i},{c}]: CG {got:e}, Cholesky {:e}", full[(i, c)]);
    }
    eprintln!("CG column: {it} iterations, {:.1} s; diagonal {d:.6e} m/N", t0.elapsed().as_secs_f64());
}

#[test]
fn static_preload_with_residual_flexibility_equals_the_full_static_compliance() {
    if !have_ccx() {
        return;
    }
    let (stem, base, _) = uninflated();
    let npz = stem.with_extension("npz");
    let top = "speed_kmh = 0.0\nload_n = 4000.0\nduration_s = 0.001\nsample_rate_hz = 10000.0\ndamping = { kind = \"none\" }\n\
               road = { spacing_m = 0.005, width_m = 0.4, lateral_spacing_m = 0.01, lead_in_m = 1.0, section = [{ kind = \"flat\", length_m = 1.0 }] }";
    let contact = "window_deg = 30.0\nstiffness_n_per_m = 2.0e6\nfootprint_half_width_m = 0.01";
    let with = Simulation::prepare(scenario(&npz.to_string_lossy(), top, contact, &["contact.residual_flexibility=true"])).unwrap();
    let without = Simulation::prepare(scenario(&npz.to_string_lossy(), top, contact, &[])).unwrap();
    // The full static compliance straight from the sparse K (no modes).
    let rows: Vec<Vec<(usize, f64)>> = with.points.dofs.iter().map(|&d| vec![d]).collect();
    let (full, _, _) = static_compliance(base, &rows, Solver::Cholesky).unwrap();
    let k_p = 2.0e6;
    let gap = |h: f64| -> Vec<f64> { with.points.y_m.iter().map(|y| -y - h).collect() };
    let h = with.statics.hub_height_m;
    let f_full = active_set_static(&full, &gap(h), k_p);
    let load = 4000.0;
    let total: f64 = f_full.iter().sum();
    eprintln!(
        "hub height: modal + residual {:.6e} m, modal only {:.6e} m; points in contact {} vs {}",
        h,
        without.statics.hub_height_m,
        with.statics.forces_n.iter().filter(|f| **f > 0.0).count(),
        without.statics.forces_n.iter().filter(|f| **f > 0.0).count()
    );
    for i in 0..f_full.len() {
        if f_full[i] > 0.0 || with.statics.forces_n[i] > 0.0 || without.statics.forces_n[i] > 0.0 {
            eprintln!("  point {i:2}: full K⁻¹ {:9.3} N, modal + residual {:9.3} N, modal only {:9.3} N", f_full[i], with.statics.forces_n[i], without.statics.forces_n[i]);
        }
    }
    assert!((total - load).abs() < 1e-9 * load, "full compliance at the preload's hub height carries {total} N, expected {load}");
    for i in 0..f_full.len() {
        assert!((f_full[i] - with.statics.forces_n[i]).abs() < 1e-9 * load, "point {i}: full {} N, modal + residual {} N", f_full[i], with.statics.forces_n[i]);
    }
    assert!(with.statics.forces_n.iter().filter(|f| **f > 0.0).count() > 1, "the test needs more than one point in contact");
    // The modal-only preload is a different (stiffer) state: the full compliance at its hub
    // height carries far less than the load.
    let f_modal_h: f64 = active_set_static(&full, &gap(without.statics.hub_height_m), k_p).iter().sum();
    eprintln!("full compliance at the modal-only hub height carries {f_modal_h:.1} N of {load} N");
    assert!(f_modal_h < 0.9 * load, "the truncation should matter here: {f_modal_h} N vs {load} N");
}

#[test]
fn with_every_mode_kept_the_residual_vanishes_and_the_run_is_unchanged() {
    let dir = crate::util::TempDir::new("residual-ring");
    let model = dir.join("ring30.toml");
    std::fs::write(
        &model,
        "source = \"ring-fe\"\n[ring]\nelements = 30\nmodes = 90\nfoundation_radial_n_per_m2 = 1e6\nfoundation_tangential_n_per_m2 = 5e5\n",
    )
    .unwrap();
    let base = rolltyre::modal_base::load_model(&model.to_string_lossy()).unwrap();
    assert_eq!(base.n_modes(), base.n_dofs(), "every mode kept");
    let pts = ContactPoints::window(&base, 36f64.to_radians()).unwrap();
    let rows: Vec<Vec<(usize, f64)>> = pts.dofs.iter().map(|&d| vec![d]).collect();
    let r = residual_flexibility(&base, &rows, Solver::Cholesky).unwrap();
    let scale = (0..rows.len()).map(|i| r.full[(i, i)]).fold(0.0, f64::max);
    let worst = (0..rows.len()).flat_map(|i| (0..rows.len()).map(move |j| (i, j))).map(|(i, j)| r.residual[(i, j)].abs()).fold(0.0, f64::max);
    eprintln!("all 90 modes: max |G_res| = {worst:.2e} m/N of a point compliance {scale:.3e} m/N");
    assert!(worst < 1e-10 * scale, "G_res should vanish with every mode kept: {worst:e} of {scale:e}");
    // With 20 modes it does not (the check can fail).
    let r20 = residual_flexibility(&truncated(&base, 20), &rows, Solver::Cholesky).unwrap();
    let frac = r20.residual[(0, 0)] / r20.full[(0, 0)];
    eprintln!("20 of 90 modes: the kept modes miss {:.2} % of a point's static compliance", 100.0 * frac);
    assert!(frac > 1e-4, "{frac}");
    // The run over a bump is the same with and without the correction.
    let top = "speed_kmh = 40.0\nload_n = 2000.0\nduration_s = 0.05\nsample_rate_hz = 20000.0\nroad_start_m = 0.3\n\
               road = { spacing_m = 0.001, lead_in_m = 0.5, section = [{ kind = \"cosine_bump\", height_m = 0.001, length_m = 0.05 }, { kind = \"flat\", length_m = 2.0 }] }";
    let contact = "window_deg = 36.0\nstiffness_n_per_m = 1.0e6";
    let a = Simulation::prepare(scenario(&model.to_string_lossy(), top, contact, &[])).unwrap();
    let b = Simulation::prepare(scenario(&model.to_string_lossy(), top, contact, &["contact.residual_flexibility=true"])).unwrap();
    let rim = &b.residual.as_ref().unwrap().rim_per_n;
    let rim_worst = rim.iter().flat_map(|w| w.iter()).map(|v| v.abs()).fold(0.0, f64::max);
    assert!(rim_worst < 1e-9, "static rim reaction of a vanishing residual: {rim_worst:e} per N");
    let (ra, rb) = (records(&a), records(&b));
    let peak = ra.iter().map(|x| x.contact_force_n).fold(0.0, f64::max);
    let dev = ra.iter().map(|x| (x.contact_force_n - 2000.0).abs()).fold(0.0, f64::max);
    let mut worst_f: f64 = 0.0;
    let mut worst_fz: f64 = 0.0;
    for (x, y) in ra.iter().zip(&rb) {
        worst_f = worst_f.max((x.contact_force_n - y.contact_force_n).abs());
        worst_fz = worst_fz.max((x.wrench[2] - y.wrench[2]).abs());
    }
    eprintln!("bump: peak contact force {peak:.2} N (deviation {dev:.2} N); with vs without G_res: {worst_f:.2e} N, Fz {worst_fz:.2e} N");
    assert!(dev > 10.0, "the bump must do something: {dev} N");
    assert!(worst_f < 1e-9 * peak && worst_fz < 1e-9 * peak, "runs differ by {worst_f:e} N (contact), {worst_fz:e} N (Fz)");
}

/// Peak and RMS total contact force of a run.
fn peak_rms(r: &[HubRecord]) -> (f64, f64) {
    let peak = r.iter().map(|x| x.contact_force_n).fold(0.0, f64::max);
    let rms = (r.iter().map(|x| x.contact_force_n.powi(2)).sum::<f64>() / r.len() as f64).sqrt();
    (peak, rms)
}

// The rim-reaction hub force (`hub_force = "rim"`; 3D bases default to the momentum balance),
// which these tests compare with the momentum balance.
const CLEAT: &str = "hub_force = \"rim\"\ndamping = { kind = \"none\" }\nspeed_kmh = 20.0\nload_n = 2000.0\nduration_s = 0.12\nsample_rate_hz = 10000.0\nroad_start_m = 1.0\n\
    road = { spacing_m = 0.005, width_m = 0.4, lateral_spacing_m = 0.01, section = [{ kind = \"flat\", length_m = 1.3 }, { kind = \"cleat\", height_m = 0.005, length_m = 0.05, z_range_m = [-0.2, 0.0] }, { kind = \"flat\", length_m = 2.0 }] }";
const CLEAT_CONTACT: &str = "window_deg = 30.0\nstiffness_n_per_m = 5.0e6\nfootprint_half_width_m = 0.01";

#[test]
fn over_a_cleat_the_residual_correction_converges_the_contact_force_in_the_number_of_modes() {
    if !have_ccx() {
        return;
    }
    let (_, base, _) = inflated();
    let dir = crate::util::TempDir::new("residual-cleat");
    let mut out = Vec::new();
    for m in [8, base.n_modes()] {
        let npz = dir.join(&format!("t{m}.npz"));
        format::save(&truncated(base, m), &npz).unwrap();
        for rf in [false, true] {
            let sets: &[&str] = if rf { &["contact.residual_flexibility=true"] } else { &[] };
            let s = Simulation::prepare(scenario(&npz.to_string_lossy(), CLEAT, CLEAT_CONTACT, sets)).unwrap();
            let r = records(&s);
            let (peak, rms) = peak_rms(&r);
            let fluct = (r.iter().map(|x| (x.contact_force_n - 2000.0).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
            let gap = r.iter().map(|x| (x.wrench[2] - x.fz_momentum_n).abs()).fold(0.0, f64::max);
            eprintln!("{m:3} modes, residual {rf:5}: peak {peak:8.1} N, RMS {rms:7.1} N (of F − load {fluct:7.1} N), max |Fz rim − momentum| {gap:7.1} N");
            out.push((m, rf, peak, rms, gap));
        }
    }
    let get = |m: usize, rf: bool| *out.iter().find(|o| o.0 == m && o.1 == rf).unwrap();
    let full = base.n_modes();
    let (_, _, p8, r8, _) = get(8, false);
    let (_, _, p8r, r8r, _) = get(8, true);
    let (_, _, p16, _, _) = get(full, false);
    let (_, _, p16r, r16r, _) = get(full, true);
    // With the correction, 8 modes are close to 16; without, they are far from both.
    assert!((p8r - p16r).abs() < 0.25 * (p8 - p16r).abs(), "peak: 8 modes {p8:.1} / {p8r:.1} (corrected), {full} modes corrected {p16r:.1}");
    assert!((r8r - r16r).abs() < 0.25 * (r8 - r16r).abs(), "RMS: 8 modes {r8:.1} / {r8r:.1}, {full} corrected {r16r:.1}");
    assert!((p16r - p16).abs() > 0.1 * p16r, "the correction should matter on a coarse 3D base: {p16} vs {p16r}");
}

#[test]
fn the_residual_static_rim_reaction_closes_the_gap_to_the_momentum_balance() {
    if !have_ccx() {
        return;
    }
    // Uninflated: ccx's rim reactions equal ω²Γ there, so the rim-reaction wrench and the
    // momentum balance differ only by the truncation that the correction removes.
    let (stem, _, _) = uninflated();
    let npz = stem.with_extension("npz");
    let mut gaps = Vec::new();
    for rf in [false, true] {
        let sets: &[&str] = if rf { &["contact.residual_flexibility=true"] } else { &[] };
        let s = Simulation::prepare(scenario(&npz.to_string_lossy(), CLEAT, CLEAT_CONTACT, sets)).unwrap();
        let r = records(&s);
        let peak = r.iter().map(|x| x.fz_momentum_n.abs()).fold(0.0, f64::max);
        let gap = r.iter().map(|x| (x.wrench[2] - x.fz_momentum_n).abs()).fold(0.0, f64::max);
        let gap_x = r.iter().map(|x| (x.wrench[0] - x.fx_momentum_n).abs()).fold(0.0, f64::max);
        eprintln!("residual {rf}: peak Fz {peak:.1} N; max |rim − momentum| Fz {gap:.2} N, Fx {gap_x:.2} N; static Fz {:.3} N", r[0].wrench[2]);
        gaps.push((peak, gap, gap_x, r[0].wrench[2]));
    }
    let (peak, gap, gap_x, fz0) = gaps[1];
    assert!(gaps[0].1 > 0.05 * gaps[0].0, "without the correction the truncation gap is large: {} of {}", gaps[0].1, gaps[0].0);
    assert!((fz0 - 2000.0).abs() < 2e-3 * 2000.0, "static rim Fz with the correction {fz0} N, load 2000 N");
    assert!(gap < 0.01 * peak && gap_x < 0.01 * peak, "corrected rim vs momentum: Fz {gap} N, Fx {gap_x} N of {peak} N");
}

/// Setup cost of the residual flexibility on a CalculiX matrix job (timing only, no
/// assertion on time): `ROLLTYRE_MAT_STEM=path/to/JOB_mat cargo test --test tests
/// residual_setup_cost -- --ignored --nocapture` factorises `JOB_mat.sti` and solves for 55 and
/// 400 unit columns (the contact points of a 25° window on the standard mesh, and a 40 × 10
/// patch).
#[test]
#[ignore]
fn residual_setup_cost_on_a_calculix_stiffness_matrix() {
    use rolltyre::modal_base::calculix::matrices::{read_dof, read_upper_triangle};
    use rolltyre::modal_base::residual::StiffnessFactor;
    let Ok(stem) = std::env::var("ROLLTYRE_MAT_STEM") else {
        eprintln!("set ROLLTYRE_MAT_STEM to a CalculiX matrix job (JOB_mat)");
        return;
    };
    let t0 = std::time::Instant::now();
    let dof = read_dof(Path::new(&format!("{stem}.dof"))).unwrap();
    let k = read_upper_triangle(Path::new(&format!("{stem}.sti")), dof.len()).unwrap();
    let read_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let f = StiffnessFactor::new(&k).unwrap();
    let factor_s = t0.elapsed().as_secs_f64();
    let uy: Vec<usize> = (0..dof.len()).filter(|&i| dof[i].1 == 2).collect();
    for nc in [55usize, 400] {
        let mut b = faer::Mat::<f64>::zeros(dof.len(), nc);
        for j in 0..nc {
            b[(uy[j * uy.len() / nc], j)] = 1.0;
        }
        let t0 = std::time::Instant::now();
        f.solve_in_place(b.as_mut());
        let col_s = t0.elapsed().as_secs_f64();
        let x0 = b.col(0).iter().cloned().collect::<Vec<f64>>();
        let kx = k.mul_vec(&x0);
        let res: f64 = kx.iter().enumerate().map(|(i, v)| (v - if i == uy[0] { 1.0 } else { 0.0 }).powi(2)).sum::<f64>().sqrt();
        eprintln!("{stem}: {} DOFs, {} stored entries; read {read_s:.1} s, Cholesky {factor_s:.2} s, {nc} columns {col_s:.2} s; ‖K x − e‖ = {res:.1e}", dof.len(), k.data.len());
    }
}

#[test]
fn with_residual_flexibility_the_green_path_equals_the_modal_path_on_the_3d_torus() {
    if !have_ccx() {
        return;
    }
    let (stem, _, _) = uninflated();
    let npz = stem.with_extension("npz");
    let mut runs = Vec::new();
    for solver in ["modal", "green"] {
        let sets = ["contact.residual_flexibility=true".to_string(), format!("solver=\"{solver}\""), "duration_s=0.06".into(), "damping={ kind = \"modal\", ratio = 0.02 }".into()];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        let s = Simulation::prepare(scenario(&npz.to_string_lossy(), CLEAT.replace("damping = { kind = \"none\" }\n", "").as_str(), CLEAT_CONTACT, &sets)).unwrap();
        runs.push(records(&s));
    }
    let peak = runs[0].iter().map(|x| x.contact_force_n).fold(0.0, f64::max);
    let dev = runs[0].iter().map(|x| (x.contact_force_n - 2000.0).abs()).fold(0.0, f64::max);
    let worst = runs[0].iter().zip(&runs[1]).map(|(a, b)| (a.contact_force_n - b.contact_force_n).abs()).fold(0.0, f64::max);
    eprintln!("3D cleat with G_res: peak {peak:.1} N (deviation {dev:.1} N); Green vs modal {worst:.2e} N");
    assert!(dev > 100.0, "the cleat must reach the patch: {dev} N");
    assert!(worst < 1e-6 * peak, "Green vs modal path with residual flexibility: {worst:e} N of {peak} N");
}

#[test]
fn residual_flexibility_without_a_stiffness_matrix_is_refused_naming_the_field() {
    let dir = crate::util::TempDir::new("residual-nok");
    let mut base = rolltyre::modal_base::load_model("ring-fe-foundation").unwrap();
    base.stiffness = None;
    let npz = dir.join("nok.npz");
    format::save(&base, &npz).unwrap();
    let tyre = format!("tyre='{}'", npz.display());
    let (code, _, err) = crate::util::run(&["simulate", "--set", &tyre, "--set", "duration_s=0.01", "--residual-flexibility", "-o", "out"], dir.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("contact.residual_flexibility") && err.contains("no stiffness matrix") && err.trim().lines().count() == 1, "{err}");
}
