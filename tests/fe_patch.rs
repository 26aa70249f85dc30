//! Graded tori (the 40 × 10 contact patch): a mesh refined about the contact point
//! and the tread centre must give the uniform mesh's modes, classes and Campbell splits, and
//! `contact.patch` must pick an exact circumferential × lateral patch on it.

use crate::fe::{have_ccx, inflated, job, pair_split, Fixture};
use crate::util::run;
use rolltyre::contact::ContactPoints;
use rolltyre::modal_base::{classify_all, ModalBase};
use rolltyre::rotation::{DerivativeMethod, Formulation, RotationOperators};
use std::sync::OnceLock;

/// The inflated torus graded both ways: 36 elements around, 8 of them (3°) within ±12° of the
/// bottom, growing by 1.3 per element to about 14.8° at the top; 17 along the section, 3 of
/// them (15°) within ±22.5° of the tread centre, the other 14 of 22.5° (so the rim band's
/// ±22.5° edges are grid points, as on the uniform 24 × 16 mesh). 16 modes.
fn graded() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        job(
            "graded",
            &[
                "--n-circ", "36", "--refine-deg", "12", "--refine-n", "8", "--refine-growth", "1.3",
                "--n-section", "17", "--section-refine-deg", "22.5", "--section-refine-n", "3", "--modes", "16",
            ],
        )
    })
}

/// Start of each pair (k, k+1) of equal class whose frequencies agree to `rel`.
fn pairs(base: &ModalBase, rel: f64) -> Vec<usize> {
    let c = classify_all(base);
    let w = &base.omega_rad_per_s;
    let mut out = Vec::new();
    let mut k = 0;
    while k + 1 < base.n_modes() {
        if c[k].n > 0 && c[k].n == c[k + 1].n && c[k].kind == c[k + 1].kind && (w[k + 1] - w[k]) / w[k] < rel {
            out.push(k);
            k += 2;
        } else {
            k += 1;
        }
    }
    out
}

#[test]
fn graded_torus_has_the_uniform_modes_classes_and_campbell_splits() {
    if !have_ccx() {
        return;
    }
    let (u, g) = (&inflated().1, &graded().1);
    // The graded lines are not uniform: the rotation operators use finite differences.
    assert!(g.lines.iter().any(|l| !rolltyre::rotation::derivative::is_uniform(&l.theta_rad)));
    let ops = RotationOperators::new(g, Formulation::Inertial, DerivativeMethod::Auto).unwrap();
    assert!(ops.diagnostics.p1_skew_defect < 1e-2, "graded P1 skew defect {:e}", ops.diagnostics.p1_skew_defect);
    // Same modes in the same order, same (n, type), frequencies within 0.2 % (the two meshes
    // are about equally fine on average; the uniform one's pairs are exact, the graded one's
    // split by the mesh by < 1e-4).
    let (cu, cg) = (classify_all(u), classify_all(g));
    assert_eq!(u.n_modes(), g.n_modes());
    for k in 0..u.n_modes() {
        let (fu, fg) = (u.omega_rad_per_s[k] / std::f64::consts::TAU, g.omega_rad_per_s[k] / std::f64::consts::TAU);
        eprintln!("mode {k}: uniform {fu:.3} Hz n = {} {:?}; graded {fg:.3} Hz n = {} {:?}", cu[k].n, cu[k].kind, cg[k].n, cg[k].kind);
        assert!((fg - fu).abs() < 2e-3 * fu, "mode {k}: graded {fg:.3} Hz, uniform {fu:.3} Hz");
        assert_eq!((cg[k].n, cg[k].kind), (cu[k].n, cu[k].kind), "mode {k} ({fu:.1} Hz): class differs");
    }
    // Campbell splits of the n = 1 and n = 2 pairs at Ω = 20π rad/s, both formulations: equal
    // to 2 % of the kinematic split nΩ/2π (0.2 Hz for n = 1, 0.4 Hz for n = 2).
    let omega = 20.0 * std::f64::consts::PI;
    let (pu, pg) = (pairs(u, 1e-6), pairs(g, 1e-3));
    assert_eq!(pu, pg, "pairs of the uniform and the graded mesh");
    let mut checked = 0;
    for &k in &pu {
        let n = cu[k].n;
        if n > 2 {
            continue;
        }
        let scale = n as f64 * omega / std::f64::consts::TAU;
        for f in [Formulation::Paper, Formulation::Inertial] {
            let (su, _) = pair_split(u, f, k, omega);
            let (sg, _) = pair_split(g, f, k, omega);
            eprintln!("pair {k} (n = {n}, {:?}), {f:?}: uniform ±{su:.3} Hz, graded ±{sg:.3} Hz", cu[k].kind);
            assert!((sg - su).abs() < 0.02 * scale, "pair {k} (n = {n}), {f:?}: graded ±{sg:.3} Hz, uniform ±{su:.3} Hz");
        }
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} n ≤ 2 pairs compared");
}

#[test]
fn contact_patch_picks_an_exact_grid_nearest_the_bottom() {
    if !have_ccx() {
        return;
    }
    let (stem, g, _) = graded();
    // Full tread lines: the section corners at ±7.5°, ±22.5° (fine) and ±45° (coarse, within the
    // 60° tread): six. The 4 nearest the centre are the fine ones.
    let p = ContactPoints::patch(g, 12, 4).unwrap();
    assert_eq!(p.len(), 48);
    assert_eq!(p.lateral_rows, 4);
    let zu: Vec<f64> = p.nodes.iter().map(|&n| g.nodes_undeformed[n][2]).collect();
    let zmax = zu.iter().fold(0.0f64, |a, z| a.max(z.abs()));
    let expected_z = 0.1 * 22.5f64.to_radians().sin(); // outer section radius × sin 22.5°
    assert!((zmax - expected_z).abs() < 1e-9, "outermost row at |z| = {zmax}, expected {expected_z}");
    // Circumferentially: the 12 nodes nearest θ = −90° of each row, 1.5° apart (half an
    // element of 3°), one of them at the bottom: −7.5° … +9° about it (the tie at ±9° goes to
    // the leading side, x > 0).
    let mut rel: Vec<f64> = p.nodes.iter().map(|&n| {
        let x = g.nodes_undeformed[n];
        x[1].atan2(x[0]).to_degrees() + 90.0
    }).collect();
    rel.sort_by(|a, b| a.partial_cmp(b).unwrap());
    rel.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let expected: Vec<f64> = (0..12).map(|j| -7.5 + 1.5 * j as f64).collect();
    assert_eq!(rel.len(), 12, "{rel:?}");
    for (r, e) in rel.iter().zip(&expected) {
        assert!((r - e).abs() < 1e-6, "patch angles {rel:?}, expected {expected:?}");
    }
    let xs: Vec<f64> = p.nodes.iter().map(|&n| g.nodes_undeformed[n][0]).collect();
    // Sorted by x (trailing side first), then z.
    for w in xs.windows(2) {
        assert!(w[1] >= w[0] - 1e-12);
    }
    assert!(ContactPoints::patch(g, 12, 6).is_ok());
    let e = ContactPoints::patch(g, 12, 7).unwrap_err().to_string();
    assert!(e.contains("only 6 full tread lines"), "{e}");
    // The scenario option: a short rolling run on the patch.
    let dir = crate::util::TempDir::new("fe-patch");
    let npz = stem.with_extension("npz");
    let (code, out, err) = run(
        &[
            "simulate", "--set", &format!("tyre='{}'", npz.display()), "--set", "contact.patch=[12, 4]",
            "--set", "duration_s=0.005", "--set", "load_n=1500", "--set", "contact.stiffness_n_per_m=2e6",
            "--set", "damping={ kind = \"modal\", ratio = 0.02 }", "--set", "output.plots=false", "--json", "-o", "out",
        ],
        dir.path(),
    );
    assert_eq!(code, 0, "{out}\n{err}");
    let s: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(s["contact_points"].as_u64(), Some(48), "{out}");
    let (code, _, err) = run(&["simulate", "--set", &format!("tyre='{}'", npz.display()), "--set", "contact.patch=[12, 0]", "-o", "out2"], dir.path());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("contact.patch"), "{err}");
}

/// Modes grouped into clusters of equal frequency (to 1e-6): degenerate pairs come out of the
/// eigen-solver in an arbitrary rotation, so only the cluster's subspace is comparable.
fn clusters(w: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut s = 0;
    for k in 1..=w.len() {
        if k == w.len() || (w[k] - w[k - 1]).abs() > 1e-6 * w[k - 1] {
            out.push(s..k);
            s = k;
        }
    }
    out
}

#[test]
fn shipped_torus_base_equals_a_fresh_ccx_run() {
    use rolltyre::modal_base::{format, load_model, TORUS_COARSE_COMMANDS};
    let shipped_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/torus-coarse.npz");
    let shipped = format::load(&shipped_path).unwrap();
    let size = std::fs::metadata(&shipped_path).unwrap().len();
    assert!(size < 2_100_000, "models/torus-coarse.npz is {size} bytes (budget ~2 MB)");
    // The built-in name is the same base with 2 % modal damping.
    let builtin = load_model("torus-coarse").unwrap();
    assert_eq!(builtin.omega_rad_per_s, shipped.omega_rad_per_s);
    assert_eq!(builtin.damping, rolltyre::modal_base::Damping::Modal { ratio: 0.02 });
    if !have_ccx() {
        return;
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fe-fixtures/torus-coarse");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for args in TORUS_COARSE_COMMANDS {
        let (code, _, err) = run(args, &dir);
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    let fresh = format::load(&dir.join("torus-coarse.npz")).unwrap();
    // Same layout: nodes, DOFs, lines, contact candidates, rim reactions present, no K.
    assert_eq!(fresh.dofs, shipped.dofs, "DOF layout differs: regenerate models/torus-coarse.npz (README)");
    assert_eq!(fresh.nodes.len(), shipped.nodes.len());
    for (a, b) in fresh.nodes.iter().zip(&shipped.nodes) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-9, "deformed node {a:?} vs shipped {b:?}");
        }
    }
    assert_eq!(fresh.lines.len(), shipped.lines.len());
    for (a, b) in fresh.lines.iter().zip(&shipped.lines) {
        assert_eq!(a.nodes, b.nodes);
    }
    assert_eq!(fresh.contact.len(), shipped.contact.len());
    assert!(shipped.stiffness.is_none() && shipped.rim_reaction.is_some());
    // Frequencies to 1e-6 relative.
    assert_eq!(fresh.n_modes(), shipped.n_modes());
    for (k, (a, b)) in fresh.omega_rad_per_s.iter().zip(&shipped.omega_rad_per_s).enumerate() {
        assert!((a - b).abs() < 1e-6 * b, "mode {k}: fresh {a} rad/s, shipped {b} rad/s");
    }
    // Mass matrices equal; mode shapes span the same subspaces (per cluster of equal
    // frequency, the block Φ_shippedᵀ M Φ_fresh is orthogonal).
    let d = fresh.mass.to_dense();
    let e = shipped.mass.to_dense();
    let scale = (0..d.nrows()).map(|i| d[(i, i)].abs()).fold(0.0, f64::max);
    for i in 0..d.nrows() {
        for j in 0..d.ncols() {
            assert!((d[(i, j)] - e[(i, j)]).abs() < 1e-9 * scale, "M[{i},{j}]: fresh {:e}, shipped {:e}", d[(i, j)], e[(i, j)]);
        }
    }
    let cross = shipped.phi.transpose() * fresh.mass.mul_mat(fresh.phi.as_ref());
    for c in clusters(&shipped.omega_rad_per_s) {
        let n = c.len();
        let q = faer::Mat::from_fn(n, n, |i, j| cross[(c.start + i, c.start + j)]);
        let qtq = q.transpose() * &q;
        for i in 0..n {
            for j in 0..n {
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((qtq[(i, j)] - expected).abs() < 1e-5, "modes {c:?}: (ΦₛᵀMΦ_f)ᵀ(ΦₛᵀMΦ_f)[{i},{j}] = {:e}", qtq[(i, j)]);
            }
        }
    }
}
