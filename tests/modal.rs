//! Modal bases: the FE ring against the inextensional ring formula, the eigen-solver's
//! residuals, the NPZ format (our reader and numpy's).

use crate::util::{self, TempDir};
use rolltyre::modal_base::ring_fe::{self, RingFeParams};
use rolltyre::modal_base::{classify_all, format, load_model, Damping, ModeType};

#[test]
fn fe_free_ring_bending_frequencies_match_the_inextensional_formula() {
    let p = RingFeParams::default();
    let base = ring_fe::build("ring-fe", &p, Damping::None).unwrap();
    let classes = classify_all(&base);
    let w = &base.omega_rad_per_s;
    // Three rigid-body modes at ≈ 0 Hz.
    let w2 = p.inextensional_omega(2);
    let rigid: Vec<usize> = (0..base.n_modes()).filter(|&k| w[k] < 1e-3 * w2).collect();
    assert_eq!(rigid, vec![0, 1, 2], "rigid modes (ω < {:e} rad/s): got {rigid:?}; ω = {:?}", 1e-3 * w2, &w[..4]);
    for k in 0..3 {
        assert_eq!(classes[k].kind, ModeType::Rigid);
    }
    for n in 2..=20u32 {
        let pair: Vec<usize> = (3..base.n_modes()).filter(|&k| classes[k].n == n as usize).take(2).collect();
        assert_eq!(pair.len(), 2, "n = {n}: no pair found");
        let expected = p.inextensional_omega(n);
        for &k in &pair {
            let rel = (w[k] - expected).abs() / expected;
            assert!(rel < 5e-3, "n = {n}: got {:.6} Hz, expected {:.6} Hz (rel {rel:.2e})", w[k] / 6.283185307179586, expected / 6.283185307179586);
        }
        let split = (w[pair[0]] - w[pair[1]]).abs() / expected;
        assert!(split < 1e-8, "n = {n}: pair not degenerate, relative split {split:e}");
    }
}

#[test]
fn fe_ring_eigenpairs_solve_the_generalised_problem() {
    // Regression: faer 0.24's divide-and-conquer symmetric EVD returned residuals of 1e4 here.
    let p = RingFeParams::default();
    let mats = ring_fe::assemble(&p);
    let base = ring_fe::build("ring-fe", &p, Damping::None).unwrap();
    for k in 0..base.n_modes() {
        let phi = base.phi.col(k).to_owned();
        let kp = &mats.k * &phi;
        let mp = &mats.m * &phi;
        let lam = base.omega_rad_per_s[k].powi(2);
        let (mut r, mut s) = (0.0f64, 0.0f64);
        for i in 0..phi.nrows() {
            r += (kp[i] - lam * mp[i]).powi(2);
            s += kp[i].powi(2) + (lam * mp[i]).powi(2);
        }
        // Rigid modes: compare with the scale of the first flexible mode instead of ~0.
        let scale = s.sqrt().max(p.inextensional_omega(2).powi(2) * mp.norm_l2());
        assert!(r.sqrt() < 1e-7 * scale, "mode {k}: residual {:e}, scale {scale:e}", r.sqrt());
    }
    base.validate(1e-10).unwrap();
}

#[test]
fn analytic_ring_is_mass_normalised_with_the_stated_frequencies() {
    let base = load_model("ring-analytic").unwrap();
    base.validate(1e-12).unwrap();
    assert!(base.worst_orthogonality() < 1e-12, "orthogonality {:e}", base.worst_orthogonality());
    let classes = classify_all(&base);
    let p = rolltyre::modal_base::ring_analytic::RingAnalyticParams::default();
    for (k, c) in classes.iter().enumerate() {
        let expected = p.omega(c.n);
        assert!((base.omega_rad_per_s[k] - expected).abs() <= 1e-12 * expected.max(1.0), "mode {k} (n = {})", c.n);
    }
}

#[test]
fn modal_base_round_trips_through_npz() {
    let dir = TempDir::new("npz-roundtrip");
    let base = load_model("ring-fe-foundation").unwrap();
    let path = dir.join("ring.npz");
    format::save(&base, &path).unwrap();
    let back = format::load(&path).unwrap();
    assert_eq!(back.name, base.name);
    assert_eq!(back.description, base.description);
    assert_eq!(back.nodes, base.nodes);
    assert_eq!(back.dofs, base.dofs);
    assert_eq!(back.lines, base.lines);
    assert_eq!(back.omega_rad_per_s, base.omega_rad_per_s);
    assert_eq!(back.phi, base.phi);
    assert_eq!(back.mass, base.mass);
    assert_eq!(back.stiffness, base.stiffness);
    assert_eq!(back.contact, base.contact);
    assert_eq!(back.rim_reaction, base.rim_reaction);
    assert_eq!(back.damping, base.damping);
    // And it is a MODEL argument like any other.
    let again = load_model(path.to_str().unwrap()).unwrap();
    assert_eq!(again.phi, base.phi);
}

#[test]
fn a_modal_base_that_is_not_mass_normalised_is_refused_naming_the_mode() {
    let dir = TempDir::new("npz-badnorm");
    let mut base = load_model("ring-fe-foundation").unwrap();
    for i in 0..base.n_dofs() {
        base.phi[(i, 7)] *= 1.01;
    }
    let path = dir.join("bad.npz");
    format::save(&base, &path).unwrap();
    let e = format::load(&path).unwrap_err().to_string();
    assert!(e.contains("mode 7") && e.contains("mass-normalised"), "{e}");
    // Truncated and foreign files.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 3]).unwrap();
    let e = format::load(&path).unwrap_err().to_string();
    assert!(e.contains("bad.npz"), "{e}");
    std::fs::write(&path, b"not a zip at all").unwrap();
    let e = format::load(&path).unwrap_err().to_string();
    assert!(e.contains("bad.npz") && e.contains("not a rolltyre modal base"), "{e}");
}

#[test]
fn numpy_reads_the_modal_base_without_the_project() {
    let Some(python) = util::python_with("numpy") else {
        assert!(!util::under_ci(), "CI: no Python with numpy (the test command creates .venv)");
        eprintln!("skipping: no Python with numpy (run the README's test command)");
        return;
    };
    let dir = TempDir::new("npz-numpy");
    let base = load_model("ring-fe-foundation").unwrap();
    let path = dir.join("ring.npz");
    format::save(&base, &path).unwrap();
    let script = r#"
import json, sys
import numpy as np
z = np.load(sys.argv[1])
h = json.loads(bytes(z["header.json"]).decode())
assert h["format"] == "rolltyre-modal-base", h
phi = z["phi"]; nd, m = phi.shape
M = np.zeros((nd, nd))
ip, ix, d = z["mass_indptr"], z["mass_indices"], z["mass_data"]
for i in range(nd):
    M[i, ix[ip[i]:ip[i+1]]] = d[ip[i]:ip[i+1]]
err = np.abs(phi.T @ M @ phi - np.eye(m)).max()
print(f"{m} {nd} {err:.3e} {z['omega_rad_per_s'][5]:.12e}")
"#;
    let out = std::process::Command::new(&python).arg("-c").arg(script).arg(&path).output().unwrap();
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let s = String::from_utf8_lossy(&out.stdout);
    let f: Vec<&str> = s.split_whitespace().collect();
    assert_eq!(f[0].parse::<usize>().unwrap(), base.n_modes());
    assert_eq!(f[1].parse::<usize>().unwrap(), base.n_dofs());
    let err: f64 = f[2].parse().unwrap();
    assert!(err < 1e-9, "numpy: max |ΦᵀMΦ − I| = {err:e}");
    let w5: f64 = f[3].parse().unwrap();
    assert!((w5 - base.omega_rad_per_s[5]).abs() < 1e-9 * w5, "numpy ω5 = {w5}, ours {}", base.omega_rad_per_s[5]);
}

#[test]
fn validate_refuses_a_non_finite_contact_normal_naming_the_node() {
    // A NaN normal would put NaN into the contact rows.
    let mut base = ring_fe::build("ring", &RingFeParams::on_foundation(), Damping::None).unwrap();
    base.validate(1e-9).unwrap();
    base.contact[7].normal[1] = f64::NAN;
    let node = base.contact[7].node;
    let e = base.validate(1e-9).unwrap_err().to_string();
    assert!(e.contains(&format!("node {node}")) && e.contains("normal") && e.contains("not finite"), "{e}");
    base.contact[7].normal = [f64::INFINITY, 0.0, 0.0];
    assert!(base.validate(1e-9).is_err());
}

#[test]
fn the_ring_prestress_survives_the_npz_round_trip_and_truncation() {
    let base = ring_fe::build("ring", &RingFeParams::on_foundation(), Damping::None).unwrap();
    let dir = TempDir::new("prestress-npz");
    let path = dir.join("ring.npz");
    format::save(&base, &path).unwrap();
    let back = format::load(&path).unwrap();
    assert_eq!(back.prestress, base.prestress);
    assert!(back.prestress.is_some());
    let mut t = base.clone();
    t.truncate_modes(10);
    let p = t.prestress.as_ref().unwrap();
    assert_eq!((p.kg1.nrows(), p.kg1.ncols(), p.rim_kg1.ncols()), (10, 10, 10));
    t.validate(1e-9).unwrap();
}
