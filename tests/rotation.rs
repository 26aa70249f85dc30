//! The rotating modal model: Kim–Bolton shifts of the analytic ring, Bryan's precession of
//! the FE ring, the rigid-translation equilibrium that tells the two formulations apart,
//! operator symmetries, graded meshes, and the CLI.

use crate::util::{self, TempDir};
use faer::c64;
use rolltyre::modal_base::ring_analytic::{self, RingAnalyticParams};
use rolltyre::modal_base::ring_fe::{self, RingFeParams};
use rolltyre::modal_base::{classify_all, load_model, Damping, DofKind, ModeType};
use rolltyre::rotation::{campbell, DerivativeMethod, Direction, Formulation, RotatingModel};

fn positive_imag(v: &[c64]) -> Vec<f64> {
    let mut w: Vec<f64> = v.iter().filter(|z| z.im > 0.0).map(|z| z.im).collect();
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    w
}

#[test]
fn analytic_ring_eigenvalues_are_omega_plus_minus_n_spin_in_both_formulations() {
    // With a radial foundation every ω_n > 0, so no root is defective.
    let p = RingAnalyticParams { foundation_radial_n_per_m2: 1e6, max_wavenumber: 20, ..Default::default() };
    let base = ring_analytic::build("ring", &p, Damping::None).unwrap();
    let classes = classify_all(&base);
    let omega = -40.0;
    for f in [Formulation::Inertial, Formulation::Paper] {
        let model = RotatingModel::new(&base, f, &Damping::None, DerivativeMethod::Auto).unwrap();
        let got = positive_imag(&model.eigenvalues(omega).unwrap());
        // Expected: ω_n ± nΩ for n ≥ 1 (both signs, positive frequencies), ω_0 once.
        let mut expected = vec![p.omega(0)];
        for n in 1..=p.max_wavenumber {
            let (w, s) = (p.omega(n), n as f64 * omega.abs());
            expected.push(w + s);
            expected.push((w - s).abs());
        }
        expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(got.len(), expected.len(), "{f:?}: number of positive frequencies");
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).abs() <= 1e-9 * e, "{f:?}: got {g:.12}, expected {e:.12} rad/s");
        }
        // Real parts vanish (undamped, gyroscopic).
        for z in model.eigenvalues(omega).unwrap() {
            assert!(z.re.abs() < 1e-9 * z.norm().max(1.0), "{f:?}: Re λ = {:e}", z.re);
        }
        let _ = &classes;
    }
}

/// The two eigenfrequencies (rad/s) of A(Ω) nearest the non-rotating pair n.
fn rolling_pair(model: &RotatingModel, omega: f64, w_n: f64) -> (f64, f64) {
    let mut w = positive_imag(&model.eigenvalues(omega).unwrap());
    w.sort_by(|a, b| (a - w_n).abs().partial_cmp(&(b - w_n).abs()).unwrap());
    (w[0].min(w[1]), w[0].max(w[1]))
}

#[test]
fn fe_free_ring_pairs_split_by_bryans_factor_inertially_and_by_n_spin_in_the_paper() {
    let p = RingFeParams::default();
    let base = ring_fe::build("ring-fe", &p, Damping::None).unwrap();
    let classes = classify_all(&base);
    let omega = -1.0; // |Ω| ≪ ω_2 = 37.7 rad/s
    let inertial = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let paper = RotatingModel::new(&base, Formulation::Paper, &Damping::None, DerivativeMethod::Auto).unwrap();
    for n in 2..=10usize {
        let k = (3..base.n_modes()).find(|&k| classes[k].n == n).unwrap();
        let w_n = base.omega_rad_per_s[k];
        let nf = n as f64;
        let (lo, hi) = rolling_pair(&inertial, omega, w_n);
        let expected = nf * omega.abs() * (nf * nf - 1.0) / (nf * nf + 1.0);
        let got = 0.5 * (hi - lo);
        assert!((got - expected).abs() < 0.02 * expected, "inertial n = {n}: half-split {got:.6}, expected {expected:.6} rad/s");
        let (lo, hi) = rolling_pair(&paper, omega, w_n);
        let got = 0.5 * (hi - lo);
        let expected = nf * omega.abs();
        assert!((got - expected).abs() < 0.02 * expected, "paper n = {n}: half-split {got:.6}, expected {expected:.6} rad/s");
    }
}

#[test]
fn a_uniform_sideways_shift_is_an_equilibrium_only_with_the_inertial_derivative() {
    let base = load_model("ring-fe").unwrap();
    let omega = -10.0;
    // η of a unit x-translation, and check that it lies in the span of the modes.
    let t: Vec<f64> = base.dofs.iter().map(|d| if d.kind == DofKind::Ux { 1.0 } else { 0.0 }).collect();
    let mt = base.mass.mul_vec(&t);
    let m = base.n_modes();
    let eta: Vec<f64> = (0..m).map(|k| (0..base.n_dofs()).map(|i| base.phi[(i, k)] * mt[i]).sum()).collect();
    let back: Vec<f64> = (0..base.n_dofs()).map(|i| (0..m).map(|k| base.phi[(i, k)] * eta[k]).sum()).collect();
    let span_err = back.iter().zip(&t).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(span_err < 1e-8, "translation not in the modal span: {span_err:e}");
    let eta_norm = eta.iter().map(|x| x * x).sum::<f64>().sqrt();
    let force = |f: Formulation| {
        let model = RotatingModel::new(&base, f, &Damping::None, DerivativeMethod::Auto).unwrap();
        let k = model.matrices(omega).K;
        let r: Vec<f64> = (0..m).map(|i| (0..m).map(|j| k[(i, j)] * eta[j]).sum()).collect();
        r.iter().map(|x| x * x).sum::<f64>().sqrt() / (omega * omega * eta_norm)
    };
    let inertial = force(Formulation::Inertial);
    let paper = force(Formulation::Paper);
    // Relative to the centrifugal scale Ω² |η|: the paper's Ĵ terms give a spurious force of
    // the full centrifugal size.
    assert!(inertial < 1e-6, "inertial: residual force {inertial:e} × Ω²|η|, expected ≈ 0");
    assert!(paper > 0.5, "paper: residual force {paper:e} × Ω²|η|, expected O(1)");

    // The rigid translation pair stays at 0 Hz with G; the paper's splits it by ±Ω.
    let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let zeros = model.eigenvalues(omega).unwrap().iter().filter(|z| z.norm() < 1e-3 * omega.abs()).count();
    assert!(zeros >= 4, "inertial: {zeros} eigenvalues at 0, expected ≥ 4 (two translations)");
    let model = RotatingModel::new(&base, Formulation::Paper, &Damping::None, DerivativeMethod::Auto).unwrap();
    let ev = model.eigenvalues(omega).unwrap();
    // A defective (Jordan) double root at ±iΩ: the eigen-solver resolves it only to ~√ε.
    let near_spin = ev
        .iter()
        .filter(|z| (z.im.abs() - omega.abs()).abs() < 1e-4 * omega.abs() && z.re.abs() < 1e-4 * omega.abs())
        .count();
    let small: Vec<&c64> = ev.iter().filter(|z| z.norm() < 3.0 * omega.abs()).collect();
    assert!(near_spin >= 2, "paper: {near_spin} eigenvalues at ±iΩ, expected the translation pair there: {small:?}");
}

#[test]
fn rotation_operators_have_their_symmetries() {
    // The consistent mass matrix is not circulant in Cartesian components (axial and
    // transverse element masses differ), so the raw ΦᵀMGΦ is skew only to ~1e-4.
    for (name, raw_tol) in [("ring-fe-foundation", 1e-3), ("ring-fe", 1e-3)] {
        let base = load_model(name).unwrap();
        let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
        let (p1, s2) = (&model.ops.P1, &model.ops.S2);
        let m = p1.nrows();
        let scale_p = rolltyre::linalg::frobenius(p1.as_ref());
        let scale_s = rolltyre::linalg::frobenius(s2.as_ref());
        for i in 0..m {
            for j in 0..m {
                assert!((p1[(i, j)] + p1[(j, i)]).abs() <= 1e-14 * scale_p, "{name}: P1 not skew at ({i},{j})");
                assert!((s2[(i, j)] - s2[(j, i)]).abs() <= 1e-14 * scale_s, "{name}: S2 not symmetric at ({i},{j})");
            }
        }
        let d = model.ops.diagnostics;
        // The discretisation itself: raw ΦᵀMGΦ nearly skew, the two S2 forms close, S2 ≤ 0.
        assert!(d.p1_skew_defect < raw_tol, "{name}: raw P1 symmetric part {:e} ≥ {raw_tol:e}", d.p1_skew_defect);
        assert!(d.s2_forms_gap < raw_tol, "{name}: S2 forms differ by {:e} ≥ {raw_tol:e}", d.s2_forms_gap);
        assert!(d.s2_max_eigenvalue_rel < 1e-12, "{name}: S2 has a positive eigenvalue {:e}", d.s2_max_eigenvalue_rel);
    }
}

#[test]
fn a_graded_mesh_gives_the_uniform_campbell_diagram() {
    let uni = ring_fe::build("uniform", &RingFeParams::on_foundation(), Damping::None).unwrap();
    let graded =
        ring_fe::build("graded", &RingFeParams { mesh_grading: 0.5, ..RingFeParams::on_foundation() }, Damping::None).unwrap();
    let mu = RotatingModel::new(&uni, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let mg = RotatingModel::new(&graded, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    for omega in [0.0, -50.0, -90.0] {
        let a = positive_imag(&mu.eigenvalues(omega).unwrap());
        let b = positive_imag(&mg.eigenvalues(omega).unwrap());
        // Lowest 40 roots (n up to ~20, below 400 Hz): within 0.2 %.
        for k in 0..40 {
            let rel = (a[k] - b[k]).abs() / a[k];
            assert!(rel < 2e-3, "Ω = {omega}: root {k}: uniform {:.4}, graded {:.4} rad/s (rel {rel:.2e})", a[k], b[k]);
        }
    }
}

#[test]
fn campbell_labels_forward_waves_rising_and_backward_waves_falling() {
    let base = load_model("ring-analytic").unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    // 10 km/h: below the speed where the n = 2 backward branch of this soft free ring
    // crosses 0 Hz (beyond it the backward wave shows as a forward one).
    let d = campbell(&base, &model, &[0.0, 10.0]).unwrap();
    let p = RingAnalyticParams::default();
    for pt in d.points.iter().filter(|pt| pt.speed_kmh == 10.0 && pt.n >= 2 && pt.n <= 10) {
        let w = p.omega(pt.n);
        let f = pt.frequency_hz * std::f64::consts::TAU;
        match pt.direction {
            Direction::Forward => assert!(f > w, "n = {}: forward at {f} below ω_n = {w}", pt.n),
            Direction::Backward => assert!(f < w, "n = {}: backward at {f} above ω_n = {w}", pt.n),
            Direction::Standing => panic!("n = {} at speed labelled standing", pt.n),
        }
        assert_ne!(pt.mode_type, ModeType::Rigid);
    }
    assert!(d.points.iter().filter(|pt| pt.speed_kmh == 0.0).all(|pt| pt.direction == Direction::Standing));
}

#[test]
fn campbell_command_writes_csv_and_png() {
    let dir = TempDir::new("campbell-cli");
    let (code, out, err) = util::run(&["campbell", "ring-fe-foundation", "--speed-kmh", "0:100:3"], dir.path());
    assert_eq!(code, 0, "stdout {out}\nstderr {err}");
    let csv = std::fs::read_to_string(dir.join("campbell.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "speed_kmh,spin_rad_per_s,frequency_hz,decay_rate_per_s,damping_ratio,n,type,direction,dominant_mode"
    );
    assert_eq!(lines.count(), 3 * 100, "one row per (speed, eigenvalue pair) for 100 modes");
    let png = std::fs::read(dir.join("campbell.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    // Ω = −v/r: 100 km/h on a 0.3 m ring.
    let row = csv.lines().find(|l| l.starts_with("100,")).unwrap();
    let spin: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
    let expected = -(100.0 / 3.6) / 0.3;
    assert!((spin - expected).abs() < 1e-6 * expected.abs(), "spin {spin}, expected {expected}");
}

#[test]
fn bad_input_gives_one_clear_line_and_exit_code_2() {
    let dir = TempDir::new("cli-errors");
    std::fs::write(dir.join("bad.toml"), "source = \"ring-fe\"\n[ring]\nradius_m = 0.3\nelemnts = 100\n").unwrap();
    std::fs::write(dir.join("neg.toml"), "source = \"ring-fe\"\n[ring]\nradius_m = -0.3\n").unwrap();
    std::fs::write(dir.join("syntax.toml"), "source = \"ring-fe\"\n[ring\nradius_m = 0.3\n").unwrap();
    std::fs::write(dir.join("src.toml"), "source = \"banana\"\n").unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["modes", "no-such-model"], vec!["no-such-model", "ring-fe-foundation"]),
        (vec!["modes", "missing.toml"], vec!["missing.toml"]),
        (vec!["modes", "bad.toml"], vec!["bad.toml", "elemnts"]),
        (vec!["modes", "neg.toml"], vec!["neg.toml", "ring.radius_m"]),
        (vec!["modes", "syntax.toml"], vec!["syntax.toml", "line 2"]),
        (vec!["modes", "src.toml"], vec!["src.toml", "source", "banana"]),
        (vec!["campbell", "ring-analytic", "--speed-kmh", "0:100"], vec!["--speed-kmh", "START:STOP:COUNT"]),
        (vec!["campbell", "ring-analytic", "--speed-kmh", "a:b:3"], vec!["--speed-kmh", "'a'"]),
        (vec!["campbell", "ring-analytic", "--damping", "rayleigh:x"], vec!["--damping"]),
        (vec!["campbell", "ring-analytic", "--plot", "c.jpg"], vec!["c.jpg", ".png or .svg"]),
        (vec!["campbell", "ring-analytic", "--formulation", "nope"], vec!["nope", "inertial", "paper"]),
    ];
    for (args, needles) in cases {
        let (code, out, err) = util::run(&args, dir.path());
        assert_eq!(code, 2, "{args:?}: exit {code}, stderr {err}, stdout {out}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: error does not mention '{n}': {err}");
        }
        if args[1] != "ring-analytic" || !args.contains(&"--formulation") {
            assert_eq!(err.trim().lines().count(), 1, "{args:?}: error is not one line: {err}");
        }
    }
}

/// At rest the modes do not couple, and `RotatingModel::eigen` solves each mode's 2 × 2
/// block in closed form: its roots are the general solver's (`eigenvalues`, a Schur
/// iteration), and its vectors satisfy `A v = λ v` of the unbalanced state matrix.
#[test]
fn at_rest_the_closed_form_roots_match_the_general_solver_and_their_vectors_are_exact() {
    let base = load_model("ring-fe-foundation").unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap();
    let e = model.eigen(0.0).unwrap();
    let general = model.eigenvalues(0.0).unwrap();
    let key = |v: &c64| (v.im, v.re);
    let mut ours = e.values.clone();
    let mut theirs = general.clone();
    ours.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    theirs.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    let scale = theirs.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for (a, b) in ours.iter().zip(&theirs) {
        assert!((a - b).norm() <= 1e-10 * scale, "root {a} (closed form) vs {b} (general solver)");
    }
    let a = model.state_matrix(0.0);
    let n = a.nrows();
    for (k, lam) in e.values.iter().enumerate() {
        let (mut r, mut v2) = (0.0, 0.0);
        for i in 0..n {
            let av: c64 = (0..n).map(|j| e.vectors[(j, k)] * a[(i, j)]).sum();
            r += (av - lam * e.vectors[(i, k)]).norm_sqr();
            v2 += e.vectors[(i, k)].norm_sqr();
        }
        assert!(r.sqrt() <= 1e-12 * lam.norm() * v2.sqrt(), "root {k} ({lam}): ‖Av − λv‖ = {:e} of ‖v‖ {:e}", r.sqrt(), v2.sqrt());
    }
    // Spinning, the modes couple and the general solver takes over.
    let spinning = model.eigen(-10.0).unwrap();
    assert!(spinning.values.iter().zip(&e.values).any(|(a, b)| a != b));
}
