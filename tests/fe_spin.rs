//! CalculiX bases prestressed by their spin (`fe torus --spin-rad-per-s`, issue 16): the deck
//! text, and the spinning uninflated torus against results that do not come from ccx's
//! centrifugal code.
//!
//! The physics tests share three ccx jobs of the smallest mesh the tests use (the shipped
//! base's 16 × 8 × 1, uninflated, 12 modes, about a second of ccx each): Ω = 0, Ω = 100 rad/s
//! as `fe torus` writes it (the frequency step drops the centrifugal load, `*DLOAD, OP=NEW`),
//! and Ω = 100 rad/s with that line deleted (ccx's frequency step then inherits the CENTRIF
//! load and adds its spin softening). Without ccx they skip, except under CI, where they fail.

use crate::fe::have_ccx;
use crate::util::run;
use rolltyre::modal_base::{classify_all, format, DofKind, ModalBase, ModeType};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Ω of the spinning jobs, rad/s (108 km/h at the 0.3 m tread): Ω² = 1e4 s⁻², 7 % of the
/// lowest mode's ω², so first-order perturbation in Ω² holds to a few per cent.
const SPIN: f64 = 100.0;
const MESH: [&str; 10] = ["--n-circ", "16", "--n-section", "8", "--n-wall", "1", "--modes", "12", "--pressure-pa", "0"];

fn fixture_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fe-spin-fixtures");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Write the deck (`extra` arguments after the mesh), let `edit` change both deck texts, run
/// ccx and import; the bulky outputs are deleted after the import.
fn job(name: &str, extra: &[&str], edit: fn(&str) -> String) -> ModalBase {
    let dir = fixture_dir();
    let inp = format!("{name}.inp");
    let mut a = vec!["--force", "fe", "torus", "-o", &inp];
    a.extend_from_slice(&MESH);
    a.extend_from_slice(extra);
    let (code, _, err) = run(&a, &dir);
    assert_eq!(code, 0, "fe torus {extra:?}: {err}");
    for f in [format!("{name}.inp"), format!("{name}_mat.inp")] {
        let text = std::fs::read_to_string(dir.join(&f)).unwrap();
        std::fs::write(dir.join(&f), edit(&text)).unwrap();
    }
    let (code, _, err) = run(&["--force", "fe", "run", &inp, "--threads", "1"], &dir);
    assert_eq!(code, 0, "fe run {name}: {err}");
    let npz = format!("{name}.npz");
    let (code, _, err) = run(&["--force", "fe", "import", name, "-o", &npz], &dir);
    assert_eq!(code, 0, "fe import {name}: {err}");
    let base = format::load(&dir.join(&npz)).unwrap();
    for suffix in [".frd", ".eig", "_mat.frd", "_mat.mas", "_mat.sti", "_mat.dof", "_mat.eig", ".dat", "_mat.dat", ".log", "_mat.log"] {
        let _ = std::fs::remove_file(dir.join(format!("{name}{suffix}")));
    }
    base
}

fn same(t: &str) -> String {
    t.to_string()
}

fn rest() -> &'static ModalBase {
    static F: OnceLock<ModalBase> = OnceLock::new();
    F.get_or_init(|| job("rest", &[], same))
}

fn spinning() -> &'static ModalBase {
    static F: OnceLock<ModalBase> = OnceLock::new();
    F.get_or_init(|| job("spinning", &["--spin-rad-per-s", "100"], same))
}

/// The spinning deck with the frequency step's `*DLOAD, OP=NEW` deleted: ccx keeps the
/// centrifugal load there and adds the spin softening −Ω² M⊥ to the perturbation stiffness.
fn softened() -> &'static ModalBase {
    static F: OnceLock<ModalBase> = OnceLock::new();
    F.get_or_init(|| {
        job("softened", &["--spin-rad-per-s", "100"], |t| {
            assert!(t.contains("*DLOAD, OP=NEW\n"), "the spinning deck has no OP=NEW line");
            t.replace("*DLOAD, OP=NEW\n", "")
        })
    })
}

/// `P v`: the in-plane (x, y) components of a DOF vector, z zeroed (M⊥ = Pᵀ M P, the mass
/// seen by the centrifugal field about z; a solid's consistent M has no x–y coupling).
fn in_plane(base: &ModalBase, v: &[f64]) -> Vec<f64> {
    base.dofs.iter().zip(v).map(|(d, x)| if d.kind == DofKind::Uz { 0.0 } else { *x }).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn mode(base: &ModalBase, k: usize) -> Vec<f64> {
    (0..base.n_dofs()).map(|i| base.phi[(i, k)]).collect()
}

/// `φ_kᵀ M⊥ φ_k`.
fn in_plane_mass(base: &ModalBase, k: usize) -> f64 {
    let p = in_plane(base, &mode(base, k));
    dot(&p, &base.mass.mul_vec(&p))
}

#[test]
fn spin_flag_puts_centrif_in_the_static_step_only_and_leaves_spinless_decks_unchanged() {
    let d = crate::util::TempDir::new("fe-spin-deck");
    let torus = |extra: &[&str], out: &str| {
        let mut a = vec!["fe", "torus", "--n-circ", "8", "--n-section", "8", "-o", out];
        a.extend_from_slice(extra);
        let (code, _, err) = run(&a, d.path());
        assert_eq!(code, 0, "fe torus {extra:?}: {err}");
        (std::fs::read(d.join(out)).unwrap(), std::fs::read(d.join(&out.replace(".inp", "_mat.inp"))).unwrap())
    };
    // Ω = 0 and no flag: the same bytes (main and matrix decks, and the revolve description).
    let plain = torus(&[], "plain.inp");
    let zero = torus(&["--spin-rad-per-s", "0"], "zero.inp");
    assert!(plain == zero, "--spin-rad-per-s 0 changed the deck");
    assert_eq!(std::fs::read(d.join("plain.revolve.json")).unwrap(), std::fs::read(d.join("zero.revolve.json")).unwrap());
    let plain_text = String::from_utf8(plain.0).unwrap();
    assert!(!plain_text.contains("CENTRIF") && !plain_text.contains("OP=NEW"), "a spinless deck has a centrifugal load");
    // Ω = 120 rad/s with the default inflation.
    let (main, mat) = torus(&["--spin-rad-per-s", "120"], "spin.inp");
    for (label, text) in [("main", String::from_utf8(main).unwrap()), ("matrices", String::from_utf8(mat).unwrap())] {
        let steps: Vec<&str> = text.split("*STEP").skip(1).collect();
        assert_eq!(steps.len(), 2, "{label}: expected a static and a frequency step");
        // Static step: pressure and CENTRIF with Ω² = 14400 about +z through the origin.
        assert!(steps[0].contains("*STATIC") && steps[0].contains("INNER, P1, 1e6\n"), "{label} step 1:\n{}", steps[0]);
        let centrif = "E_TREAD, CENTRIF, 1.44e4, 0., 0., 0., 0., 0., 1.\n";
        assert!(steps[0].contains(centrif), "{label} step 1 lacks '{centrif}':\n{}", steps[0]);
        // Frequency step: all distributed loads replaced by the pressure alone.
        let f = steps[1];
        assert!(f.starts_with(", PERTURBATION\n*FREQUENCY"), "{label} step 2:\n{f}");
        assert!(!f.contains("CENTRIF"), "{label}: the frequency step carries the centrifugal load:\n{f}");
        assert!(f.contains("*DLOAD, OP=NEW\nINNER, P1, 1e6\n"), "{label}: the frequency step does not restate the pressure alone:\n{f}");
    }
    let info: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("spin.revolve.json")).unwrap()).unwrap();
    assert_eq!(info["spin_rad_per_s"].as_f64(), Some(120.0), "{info}");
    // The same through the parameter file; the flag overrides it.
    std::fs::write(d.join("p.toml"), "[steps]\nspin_rad_per_s = 120.0\n").unwrap();
    let (code, _, err) = run(&["fe", "torus", "--n-circ", "8", "--n-section", "8", "--params", "p.toml", "-o", "file.inp"], d.path());
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(d.join("file.inp")).unwrap(), std::fs::read(d.join("spin.inp")).unwrap(), "[steps] spin_rad_per_s vs the flag");
    // Bad values: one line, exit 2, naming the flag (or the file's field).
    for bad in ["-1", "NaN", "inf"] {
        let (code, _, err) = run(&["fe", "torus", "--spin-rad-per-s", bad, "-o", "bad.inp"], d.path());
        assert_eq!(code, 2, "--spin-rad-per-s {bad}: {err}");
        assert!(err.contains("--spin-rad-per-s") && err.trim().lines().count() == 1, "--spin-rad-per-s {bad}: {err}");
    }
    std::fs::write(d.join("n.toml"), "[steps]\nspin_rad_per_s = -5.0\n").unwrap();
    let (code, _, err) = run(&["fe", "torus", "--params", "n.toml", "-o", "bad.inp"], d.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("steps.spin_rad_per_s"), "{err}");
    assert!(!d.join("bad.inp").exists(), "a refused deck was written");
}

/// The static step's load is the centrifugal body force `ρ Ω² r` about the axle, and the
/// tread grows by it as a second, linear solve says.
///
/// Second path: the consistent nodal load of that body force is `f = Ω² M⊥ X` (X the in-plane
/// position field (x, y, 0) of every node, M the imported consistent mass matrix), and
/// `u' = K⁻¹ f` with K the imported stiffness of the base at rest (linear elasticity; the
/// project's sparse Cholesky). ccx's static step differs from it by: its geometric
/// nonlinearity (of the order of the strain, 2e-3 here); its load quadrature (ccx integrates the
/// body force of a C3D20R at the 8 reduced points, its mass matrix at 27, so the nodal loads
/// differ element by element, with the same resultant); and the rim's columns of M, which the
/// import does not hold (the load on the free nodes next to the clamped band misses `M_fc X_c`).
/// None of these moves the tread's mean radial growth by more than a per cent or so, the
/// tolerance 2 %.
///
/// The growth is printed against the free thin ring's `w = ρ Ω² R³ / E` (hoop stress ρΩ²R², strain
/// σ/E, times R): the torus' tread is held by its sidewalls and the clamped rim, so it must
/// grow, by less than the free ring at its radius.
#[test]
fn spinning_torus_tread_grows_as_a_linear_solve_with_the_centrifugal_load_says() {
    if !have_ccx() {
        return;
    }
    let (rest, spin) = (rest(), spinning());
    assert_eq!(spin.prestress_spin_rad_per_s, SPIN, "the base records its spin");
    assert_eq!(rest.prestress_spin_rad_per_s, 0.0);
    assert_eq!(rest.dofs, spin.dofs, "the two jobs' DOFs");
    let k = rest.stiffness.as_ref().expect("the import keeps K");
    let nd = spin.n_dofs();
    let x: Vec<f64> = spin
        .dofs
        .iter()
        .map(|d| match d.kind {
            DofKind::Ux => spin.nodes_undeformed[d.node][0],
            DofKind::Uy => spin.nodes_undeformed[d.node][1],
            _ => 0.0,
        })
        .collect();
    let f = spin.mass.mul_vec(&x);
    let mut u2 = faer::Mat::from_fn(nd, 1, |i, _| SPIN * SPIN * f[i]);
    rolltyre::modal_base::residual::StiffnessFactor::new(k).unwrap().solve_in_place(u2.as_mut());
    // Radial growth of the outermost tread line, ccx's and the linear solve's.
    let r = |p: [f64; 3]| (p[0] * p[0] + p[1] * p[1]).sqrt();
    let radial = |n: usize, ux: f64, uy: f64| {
        let p = spin.nodes_undeformed[n];
        (p[0] * ux + p[1] * uy) / r(p)
    };
    let rmax = spin.contact.iter().map(|c| r(spin.nodes_undeformed[c.node])).fold(0.0, f64::max);
    let outer: Vec<usize> = spin.contact.iter().map(|c| c.node).filter(|&n| r(spin.nodes_undeformed[n]) > rmax - 1e-9).collect();
    let (mut ccx, mut lin) = (Vec::new(), Vec::new());
    for &n in &outer {
        let (p, q) = (spin.nodes[n], spin.nodes_undeformed[n]);
        ccx.push(radial(n, p[0] - q[0], p[1] - q[1]));
        let dof = |kind| spin.dof_index(n, kind).map_or(0.0, |i| u2[(i, 0)]);
        lin.push(radial(n, dof(DofKind::Ux), dof(DofKind::Uy)));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (g_ccx, g_lin) = (mean(&ccx), mean(&lin));
    let spread = ccx.iter().map(|g| (g - g_ccx).abs()).fold(0.0, f64::max);
    let ring = 1200.0 * SPIN * SPIN * rmax.powi(3) / 4.8e8;
    eprintln!(
        "tread growth at Ω = {SPIN} rad/s ({} nodes at r = {rmax} m): ccx {g_ccx:.5e} m (spread {spread:.1e} m), K⁻¹ Ω² M⊥ X {g_lin:.5e} m (ccx/linear {:.4}); free ring ρΩ²R³/E = {ring:.4e} m (ccx/ring {:.3})",
        outer.len(),
        g_ccx / g_lin,
        g_ccx / ring
    );
    assert!(outer.len() >= 16, "{} outer tread nodes", outer.len());
    assert!(spread < 1e-3 * g_ccx.abs(), "the growth is not axisymmetric: spread {spread:e} m of {g_ccx:e} m");
    assert!((g_ccx - g_lin).abs() < 0.02 * g_lin.abs(), "tread growth: ccx {g_ccx:e} m, linear solve {g_lin:e} m");
    assert!(g_ccx > 0.0 && g_ccx < ring, "tread growth {g_ccx:e} m, free ring {ring:e} m");
}

/// What `*DLOAD, OP=NEW` takes out of the frequency step is exactly ccx's spin softening, the
/// stiffness `−Ω² M⊥` that an active CENTRIF load adds (e_c3d.f, "stiffness contribution of
/// centrifugal forces": `−ρΩ² (I − a aᵀ) N Nᵀ` with a the axis). To first order in Ω² the
/// eigenvalues then differ by `Δ(ω_k²) = −Ω² φ_kᵀ M⊥ φ_k` (Rayleigh quotient with the imported
/// M and the prestressed modes). The second-order term is `Ω⁴ Σ_j (φ_jᵀM⊥φ_k)² / (ω_k² −
/// ω_j²)` over modes of the same wave number n (M⊥ is axisymmetric: different n do not
/// couple); with Ω² = 1e4 s⁻² and gaps above 1e5 s⁻² it stays below 5 % of Ω², the tolerance.
#[test]
fn op_new_removes_exactly_the_spin_softening_from_the_frequency_step() {
    if !have_ccx() {
        return;
    }
    let (spin, soft) = (spinning(), softened());
    let w2 = SPIN * SPIN;
    for k in 0..spin.n_modes() {
        let got = soft.omega_rad_per_s[k].powi(2) - spin.omega_rad_per_s[k].powi(2);
        let expected = -w2 * in_plane_mass(spin, k);
        eprintln!(
            "mode {k}: {:.3} Hz without softening, {:.3} Hz with; Δω²/Ω² = {:.4}, −φᵀM⊥φ = {:.4}",
            spin.omega_rad_per_s[k] / std::f64::consts::TAU,
            soft.omega_rad_per_s[k] / std::f64::consts::TAU,
            got / w2,
            expected / w2
        );
        assert!((got - expected).abs() < 0.05 * w2, "mode {k}: Δ(ω²) = {got:.1} s⁻², first order −Ω² φᵀM⊥φ = {expected:.1} s⁻²");
    }
}

/// The prestress's stress stiffening, sign and size, without ccx's centrifugal code as the
/// reference.
///
/// The stored stiffnesses bracket the lowest mode's shift exactly: with K_Ω the spinning base's
/// (the frequency step's elastic + stress + large-displacement stiffness of the spinning state,
/// no spin softening), K_0 the base at rest, ΔK = K_Ω − K_0 and the same M, Rayleigh's minimum
/// principle gives `φ_Ωᵀ ΔK φ_Ω ≤ ω_Ω² − ω_0² ≤ φ_0ᵀ ΔK φ_0` for the lowest modes φ_0, φ_Ω. So
/// the frequency step's shift is the stiffness ccx stored for it, nothing else.
///
/// Exact for a rigid rotation R about the axle: rotating the spinning equilibrium gives an
/// equilibrium, and the centrifugal load turns with it, so the tangent stiffness of the
/// spinning body vanishes on R: `(K + K_G − Ω² M⊥) R = 0` with `K R = 0`, hence
/// `Rᵀ K_G R = Ω² Rᵀ M⊥ R`. The torus' n = 0 torsional mode (100 % tangential: the tread
/// turning on its sidewalls about the clamped rim) is nearly such a rotation, so its
/// stiffening must equal `Ω² φᵀ M⊥ φ` up to the part of the mode that is not rigid (the
/// sidewalls' shear): within 3 % of Ω².
///
/// Sign: hoop tension stiffens every bending wave, so every n ≥ 1 pair below 300 Hz rises.
/// Size, printed (not asserted: the torus is no free ring): a ring of tension N, radius a
/// and mass ρA per length has the geometric stiffness energy `½ N ∫ |∂u/∂s|⊥² ds`, and a
/// free spinning ring has `N = ρA Ω² a²`, so a wave n with the hoop component dropped stiffens
/// by about `Δ(ω²) ≈ Ω² n² (1 − tangential share)` (in-plane inextensional: the classic
/// `Ω² (n² − 1)² / (n² + 1)`). Measured/estimate on this mesh: 0.77 (n = 1 lateral),
/// 0.91 (n = 1 radial), 0.48 (n = 2 lateral), 1.07 (n = 2 radial): the lateral waves live in
/// the sidewalls, whose hoop tension falls to nothing at the clamped rim; the radial waves
/// live in the tread and also feel the meridional prestress, which the estimate leaves out.
#[test]
fn spin_prestress_stiffens_the_modes_like_a_tensioned_ring() {
    if !have_ccx() {
        return;
    }
    let (rest, spin) = (rest(), spinning());
    let classes = classify_all(spin);
    let w2 = SPIN * SPIN;
    let (k0, kw) = (rest.stiffness.as_ref().unwrap(), spin.stiffness.as_ref().unwrap());
    let mut checked_bending = 0;
    let mut torsion = 0;
    for k in 0..spin.n_modes() {
        let c = &classes[k];
        let f0 = rest.omega_rad_per_s[k] / std::f64::consts::TAU;
        let got = (spin.omega_rad_per_s[k].powi(2) - rest.omega_rad_per_s[k].powi(2)) / w2;
        if k == 0 {
            let dk = |b: &ModalBase| {
                let phi = mode(b, 0);
                (dot(&phi, &kw.mul_vec(&phi)) - dot(&phi, &k0.mul_vec(&phi))) / w2
            };
            let (lower, upper) = (dk(spin), dk(rest));
            eprintln!("lowest mode: φ_Ωᵀ ΔK φ_Ω/Ω² = {lower:.4} ≤ Δω²/Ω² = {got:.4} ≤ φ_0ᵀ ΔK φ_0/Ω² = {upper:.4}");
            let eps = 1e-6 * spin.omega_rad_per_s[0].powi(2) / w2;
            assert!(lower - eps <= got && got <= upper + eps, "lowest mode: {lower:.5} ≤ {got:.5} ≤ {upper:.5} fails");
        }
        let estimate = (c.n * c.n) as f64 * (1.0 - c.tangential_fraction);
        eprintln!(
            "mode {k} ({f0:.2} → {:.2} Hz, n = {}, {:?}, tangential {:.2}): Δω²/Ω² = {got:.4}; ring estimate {estimate:.3} (ratio {:.2}); φᵀM⊥φ = {:.4}",
            spin.omega_rad_per_s[k] / std::f64::consts::TAU,
            c.n,
            c.kind,
            c.tangential_fraction,
            got / estimate,
            in_plane_mass(spin, k)
        );
        if c.n == 0 && c.kind == ModeType::Tangential {
            let expected = in_plane_mass(spin, k);
            assert!((got - expected).abs() < 0.03, "torsional mode {k}: Δω²/Ω² = {got:.4}, rigid rotation φᵀM⊥φ = {expected:.4}");
            torsion += 1;
        }
        if c.n >= 1 && f0 < 300.0 {
            assert!(got > 0.0, "mode {k} ({f0:.1} Hz, n = {}) softens under the hoop tension: Δω²/Ω² = {got:.4}", c.n);
            checked_bending += 1;
        }
    }
    assert_eq!(torsion, 1, "one n = 0 torsional mode");
    assert!(checked_bending >= 6, "{checked_bending} bending modes checked");
}

/// A run at another speed than the base's prestress is warned about, one line on stderr
/// (`campbell`, `simulate`); at its own speed, and on a base without a spin, nothing.
#[test]
fn campbell_and_simulate_on_a_spinning_base_warn_when_the_speed_is_not_its_spin() {
    if !have_ccx() {
        return;
    }
    let spin = spinning();
    let dir = fixture_dir();
    let npz = "spinning.npz";
    // The spin's own speed (within 10 %): no warning.
    let v = SPIN * spin.rolling_radius_m * 3.6;
    let own = format!("{:.3}", v);
    let (code, _, err) = run(&["--force", "campbell", npz, "--speed-kmh", &own, "-o", "c-own.csv", "--plot", "none"], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "at the base's own speed: {err}");
    let slow = format!("{:.3}", 0.5 * v);
    let (code, _, err) = run(&["--force", "campbell", npz, "--speed-kmh", &slow, "-o", "c-slow.csv", "--plot", "none"], &dir);
    assert_eq!(code, 0, "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(warnings[0].contains("100.0 rad/s") && warnings[0].contains("10 %"), "{}", warnings[0]);
    // simulate: the same line among its warnings, at 20 km/h (a few steps suffice).
    let scenario = format!(
        "tyre = '{}'\ndamping = {{ kind = \"none\" }}\nspeed_kmh = 20.0\nload_n = 2000.0\nduration_s = 0.005\nsample_rate_hz = 10000.0\n\
         road = {{ spacing_m = 0.005, width_m = 0.4, lateral_spacing_m = 0.01, section = [{{ kind = \"flat\", length_m = 3.0 }}] }}\n\
         [contact]\nwindow_deg = 30.0\nstiffness_n_per_m = 5.0e6\nfootprint_half_width_m = 0.01\n[output]\nplots = false\n",
        dir.join(npz).display()
    );
    std::fs::write(dir.join("spin-sim.toml"), scenario).unwrap();
    let (code, _, err) = run(&["--force", "simulate", "spin-sim.toml", "-o", "spin-sim"], &dir);
    assert_eq!(code, 0, "{err}");
    let spin_warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning") && l.contains("centrifugal prestress")).collect();
    assert_eq!(spin_warnings.len(), 1, "{err}");
    assert!(spin_warnings[0].contains("|Ω| = 18.5 rad/s"), "{}", spin_warnings[0]);
    // A base without a spin prestress never warns.
    assert!(rest().spin_mismatch(&[1000.0]).is_none());
}
