//! Tests of the frequency-domain stage against closed forms and the independent path.

use super::*;
use crate::modal_base::{load_model, Damping, ModalBase};
use crate::rotation::{DerivativeMethod, Formulation, RotatingModel};
use crate::units::{hz_to_rad_per_s, TWO_PI};
use faer::{c64, Mat};
use std::sync::OnceLock;

/// The FE ring on its foundation (Rayleigh α_R = 750 1/s), built once for all tests.
fn foundation() -> &'static (ModalBase, RotatingModel) {
    static M: OnceLock<(ModalBase, RotatingModel)> = OnceLock::new();
    M.get_or_init(|| {
        let base = load_model("ring-fe-foundation").unwrap();
        let model = RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap();
        (base, model)
    })
}

/// Radial probes at every node of the first line, in line order.
fn line_probes(base: &ModalBase, dir: Direction) -> Vec<Probe> {
    base.lines[0].nodes.iter().map(|&n| Probe::along(base, n, dir).unwrap()).collect()
}

/// A mixed probe set: radial and tangential at a few nodes round the ring.
fn mixed_probes(base: &ModalBase) -> Vec<Probe> {
    let mut p = Vec::new();
    for n in [150usize, 148, 153, 100, 40, 0] {
        p.push(Probe::along(base, n, Direction::Radial).unwrap());
        p.push(Probe::along(base, n, Direction::Tangential).unwrap());
    }
    p.push(Probe::along(base, 151, Direction::X).unwrap());
    p
}

fn max_abs(h: &Mat<c64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..h.ncols() {
        for i in 0..h.nrows() {
            m = m.max(h[(i, j)].norm());
        }
    }
    m
}

fn max_diff(a: &Mat<c64>, b: &Mat<c64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, j)] - b[(i, j)]).norm());
        }
    }
    m
}

fn test_freqs() -> Vec<f64> {
    // 0 … 1500 Hz, plus points near the lowest resonances.
    let mut f: Vec<f64> = (0..=60).map(|i| 25.0 * i as f64 + 0.37).collect();
    f.extend([203.0, 204.5, 210.0, 220.0]);
    f.into_iter().map(hz_to_rad_per_s).collect()
}

#[test]
fn direct_and_pole_residue_receptance_agree_on_fe_ring() {
    let (base, model) = foundation();
    let p = mixed_probes(base);
    let rows = probe_rows(base, &p);
    let w = test_freqs();
    let tol = 1e-8;
    for omega in [0.0, -100.0, 100.0] {
        let d = DirectReceptance::new(model, omega, rows.as_ref(), rows.as_ref()).sweep(&w).unwrap();
        let poles = Poles::new(model, omega).unwrap();
        let m = poles.project(rows.as_ref(), rows.as_ref()).sweep(&w);
        let mut worst = 0.0f64;
        for (k, (a, b)) in d.iter().zip(&m).enumerate() {
            let rel = max_diff(a, b) / max_abs(a);
            worst = worst.max(rel);
            assert!(rel <= tol, "Ω = {omega}, f = {:.3} Hz: ‖H_direct − H_modal‖/‖H‖ = {rel:.3e} > {tol:e}", w[k] / TWO_PI);
        }
        eprintln!("Ω = {omega}: direct vs pole–residue worst relative difference {worst:.3e} (eigen residual {:.2e}, inverse residual {:.2e})", poles.eigen_residual, poles.inverse_residual);
    }
}

#[test]
fn receptance_is_reciprocal_at_rest_and_gyroscopically_reciprocal_when_rolling() {
    let (base, model) = foundation();
    let p = mixed_probes(base);
    let rows = probe_rows(base, &p);
    let w = test_freqs();
    // Round-off of an m × m complex solve: eps · m · κ-ish; 1e-10 relative is generous.
    let tol = 1e-10;
    let h0 = DirectReceptance::new(model, 0.0, rows.as_ref(), rows.as_ref()).sweep(&w).unwrap();
    for (k, h) in h0.iter().enumerate() {
        let ht = h.transpose().to_owned();
        let rel = max_diff(h, &ht) / max_abs(h);
        assert!(rel <= tol, "Ω = 0, f = {:.2} Hz: ‖H − Hᵀ‖/‖H‖ = {rel:.3e}", w[k] / TWO_PI);
    }
    for omega in [100.0, -175.0] {
        let hp = DirectReceptance::new(model, omega, rows.as_ref(), rows.as_ref()).sweep(&w).unwrap();
        let hm = DirectReceptance::new(model, -omega, rows.as_ref(), rows.as_ref()).sweep(&w).unwrap();
        let mut asym = 0.0f64;
        for (k, (a, b)) in hp.iter().zip(&hm).enumerate() {
            let at = a.transpose().to_owned();
            let rel = max_diff(&at, b) / max_abs(a);
            assert!(rel <= tol, "Ω = {omega}, f = {:.2} Hz: ‖H(Ω)ᵀ − H(−Ω)‖/‖H‖ = {rel:.3e}", w[k] / TWO_PI);
            asym = asym.max(max_diff(a, &at) / max_abs(a));
        }
        // … and H(Ω) itself is not symmetric: rotation breaks plain reciprocity.
        assert!(asym > 1e-3, "Ω = {omega}: H should be non-symmetric, ‖H − Hᵀ‖/‖H‖ = {asym:.3e}");
    }
}

#[test]
fn single_mode_receptance_equals_sdof_closed_form() {
    let (full, _) = foundation();
    let mut base = full.clone();
    let k = 10; // one bending mode
    base.phi = Mat::from_fn(full.n_dofs(), 1, |i, _| full.phi[(i, k)]);
    base.omega_rad_per_s = vec![full.omega_rad_per_s[k]];
    // The mode's own centrifugal prestress (the ring's geometric stiffness per Ω²).
    if let (Some(p), Some(fp)) = (base.prestress.as_mut(), full.prestress.as_ref()) {
        p.kg1 = Mat::from_fn(1, 1, |_, _| fp.kg1[(k, k)]);
        p.rim_kg1 = Mat::from_fn(6, 1, |r, _| fp.rim_kg1[(r, k)]);
    }
    let kg = base.prestress.as_ref().map_or(0.0, |p| p.kg1[(0, 0)]);
    let damping = Damping::Modal { ratio: 0.03 };
    let model = RotatingModel::new(&base, Formulation::Inertial, &damping, DerivativeMethod::Auto).unwrap();
    // The probes where the mode moves most radially and tangentially (the uniform ring's
    // modes are pure cos wθ or sin wθ shapes, with nodes where a fixed probe could see 0).
    let strongest = |dir: Direction| {
        (0..base.lines[0].nodes.len())
            .map(|node| Probe::along(&base, node, dir).unwrap())
            .max_by(|a, b| probe_rows(&base, std::slice::from_ref(a))[(0, 0)].abs().total_cmp(&probe_rows(&base, std::slice::from_ref(b))[(0, 0)].abs()))
            .unwrap()
    };
    let p = [strongest(Direction::Radial), strongest(Direction::Tangential)];
    let rows = probe_rows(&base, &p);
    assert!(rows[(0, 0)].abs() > 1e-3 && rows[(1, 0)].abs() > 1e-3, "the probes see the mode: {:?}", [rows[(0, 0)], rows[(1, 0)]]);
    let wk = base.omega_rad_per_s[0];
    let zeta = 0.03;
    for omega in [0.0, -80.0] {
        let s2 = model.ops.S2[(0, 0)];
        let direct = DirectReceptance::new(&model, omega, rows.as_ref(), rows.as_ref());
        let modal = Poles::new(&model, omega).unwrap().project(rows.as_ref(), rows.as_ref());
        for i in 0..=40 {
            let w = 2.0 * wk * i as f64 / 40.0 + 1.0;
            // 1/(ω_k² + Ω²(S₂ + K_G1) − ω² + 2iζω_kω) φ_a φ_b (P₁ = P_d = 0 for one mode).
            let den = c64::new(wk * wk + omega * omega * (s2 + kg) - w * w, 2.0 * zeta * wk * w);
            let hd = direct.eval(w).unwrap();
            let hm = modal.eval(w);
            for a in 0..2 {
                for b in 0..2 {
                    let expected = (c64::new(1.0, 0.0) / den) * (rows[(a, 0)] * rows[(b, 0)]);
                    let scale = (c64::new(1.0, 0.0) / den).norm() * rows[(a, 0)].abs().max(rows[(b, 0)].abs()).powi(2);
                    for (name, got) in [("direct", hd[(a, b)]), ("modal", hm[(a, b)])] {
                        let err = (got - expected).norm() / scale;
                        assert!(err <= 1e-11, "{name}, Ω = {omega}, ω = {w:.2}: got {got}, expected {expected} (rel {err:.2e})");
                    }
                }
            }
        }
    }
}

/// Mean level (dB re 1 m/N) over the nodes strictly inside each half: (upstream, downstream).
fn half_means(base: &ModalBase, h: &Mat<c64>, omega: f64) -> (f64, f64) {
    let line = &base.lines[0];
    let nl = line.nodes.len();
    let ic = line.nodes.iter().position(|&n| n == contact_node(base)).unwrap();
    let sgn = dispersion::downstream_sign(omega);
    let (mut up, mut dn) = (0.0, 0.0);
    for j in 1..nl / 2 {
        let d = (ic as i64 + sgn * j as i64).rem_euclid(nl as i64) as usize;
        let u = (ic as i64 - sgn * j as i64).rem_euclid(nl as i64) as usize;
        dn += 20.0 * h[(d, 0)].norm().log10();
        up += 20.0 * h[(u, 0)].norm().log10();
    }
    let n = (nl / 2 - 1) as f64;
    (up / n, dn / n)
}

#[test]
fn receptance_is_higher_downstream_than_upstream_when_rolling() {
    let (base, model) = foundation();
    // Downstream is where material goes: for forward travel (Ω < 0) decreasing θ from the
    // contact point (node 150 → 149 → …), the trailing side x < 0.
    let c = contact_node(base);
    assert_eq!(c, 150, "contact node of the 200-node ring");
    let n149 = base.nodes[149];
    assert!(n149[0] < 0.0, "node 149 (θ < −π/2) is on the trailing side x < 0");
    let resp = line_probes(base, Direction::Radial);
    let exc = [Probe::along(base, c, Direction::Radial).unwrap()];
    let (rr, rc) = (probe_rows(base, &resp), probe_rows(base, &exc));
    let w: Vec<f64> = [250.0, 500.0, 1000.0].iter().map(|&f| hz_to_rad_per_s(f)).collect();
    for omega in [-100.0, -175.0, 100.0, 175.0] {
        let h = Poles::new(model, omega).unwrap().project(rr.as_ref(), rc.as_ref()).sweep(&w);
        for (k, hk) in h.iter().enumerate() {
            let (up, dn) = half_means(base, hk, omega);
            eprintln!("Ω = {omega:>6}: {:>5.0} Hz mean level upstream {up:.3} dB, downstream {dn:.3} dB", w[k] / TWO_PI);
            assert!(dn > up + 0.1, "Ω = {omega}, {:.0} Hz: downstream {dn:.4} dB should exceed upstream {up:.4} dB", w[k] / TWO_PI);
        }
    }
    // At rest both halves are mirror images: equal to round-off.
    let h = DirectReceptance::new(model, 0.0, rr.as_ref(), rc.as_ref()).sweep(&w).unwrap();
    for (k, hk) in h.iter().enumerate() {
        let (up, dn) = half_means(base, hk, 0.0);
        assert!((up - dn).abs() <= 1e-8, "Ω = 0, {:.0} Hz: upstream {up} dB vs downstream {dn} dB", w[k] / TWO_PI);
    }
}

#[test]
fn dispersion_ridges_follow_kim_bolton_shift_on_the_analytic_ring() {
    // Radial-only analytic ring: the n-wave pair sits exactly at f_n ± n|Ω|/2π (DESIGN.md §4).
    let base = load_model("ring-analytic").unwrap();
    let damping = Damping::Modal { ratio: 0.002 };
    let model = RotatingModel::new(&base, Formulation::Inertial, &damping, DerivativeMethod::Auto).unwrap();
    // |Ω| small enough that the upstream n = 3 ridge (f_3 − 3|Ω|/2π ≈ 9.8 Hz) stays clear of the
    // free ring's undamped rigid pair at |Ω|/2π.
    let omega = -15.0;
    let df = 0.25;
    let freqs: Vec<f64> = (0..=1600).map(|i| i as f64 * df).collect();
    let map = dispersion_map(&model, &base, omega, &freqs, Method::Direct, 20).unwrap();
    for side in [Side::Downstream, Side::Upstream] {
        let lv = map.side(side);
        let ridges = map.kim_bolton(side);
        for n in 3..=10 {
            let preds: Vec<f64> = ridges.iter().filter(|r| r.0 == n).map(|r| r.1).collect();
            assert!(!preds.is_empty(), "no Ω = 0 mode with n = {n}");
            for f_pred in preds {
                // Strongest level in column n within ±3 Hz of the prediction.
                let (mut best, mut f_peak) = (f64::NEG_INFINITY, f64::NAN);
                for (fi, &f) in freqs.iter().enumerate() {
                    if (f - f_pred).abs() <= 3.0 && lv[fi][n] > best {
                        best = lv[fi][n];
                        f_peak = f;
                    }
                }
                eprintln!("{:>10} n = {n:>2}: ridge at {f_peak:.2} Hz, Kim–Bolton {f_pred:.3} Hz", side.as_str());
                assert!(
                    (f_peak - f_pred).abs() <= df,
                    "{} n = {n}: ridge at {f_peak} Hz, expected f ± nΩ/2π = {f_pred:.3} Hz within one bin ({df} Hz)",
                    side.as_str()
                );
            }
        }
    }
}

fn patch(base: &ModalBase) -> Patch {
    Patch::angular_window(base, -std::f64::consts::FRAC_PI_2, 5f64.to_radians()).unwrap()
}

#[test]
fn patch_window_selects_contact_candidates_sorted_by_angle() {
    let (base, _) = foundation();
    let p = patch(base);
    // ±5° on a 1.8° grid round node 150: nodes 148..=152.
    assert_eq!(p.nodes, vec![148, 149, 150, 151, 152]);
    for (n, nrm) in p.nodes.iter().zip(&p.normals) {
        let th = TWO_PI * *n as f64 / 200.0;
        assert!((nrm[0] - th.cos()).abs() < 1e-12 && (nrm[1] - th.sin()).abs() < 1e-12);
    }
    assert!(Patch::angular_window(base, 0.3, 1e-4).is_err());
}

fn green_error(g: &GreenFunctions, ex: &GreenFunctions) -> (f64, f64) {
    let n = g.n_points;
    let mut worst = 0.0f64;
    for j in 0..g.len.min(ex.len) {
        for a in 0..n {
            for b in 0..n {
                worst = worst.max((g.h(j, a, b) - ex.h(j, a, b)).abs());
            }
        }
    }
    let h0 = (0..n).map(|a| ((g.h(0, a, a) - ex.h(0, a, a)) / ex.h(0, a, a)).abs()).fold(0.0, f64::max);
    (worst / ex.info.peak, h0)
}

#[test]
fn ifft_green_functions_match_the_exact_pole_residue_form() {
    let (base, model) = foundation();
    let p = patch(base);
    let dt = 1.0 / 20000.0;
    for omega in [0.0, -100.0] {
        let g = GreenFunctions::from_ifft(model, base, &p, omega, dt, 1e-6).unwrap();
        let ex = GreenFunctions::exact(model, base, &p, omega, dt, g.len).unwrap();
        let (err, h0err) = green_error(&g, &ex);
        eprintln!(
            "Ω = {omega}: L = {}, N = {}, tail {:.2e}; max|Δh|/peak = {err:.2e}, h_0 worst rel. error {h0err:.2e}",
            g.len, g.info.fft_len, g.info.tail_rel
        );
        assert!(err <= 1e-3, "Ω = {omega}: IFFT vs exact max |Δh| = {err:.3e} of the peak (> 1e-3)");
        assert!(h0err <= 0.01, "Ω = {omega}: h_0 diagonal off by {h0err:.3e} (> 1 %)");
        for a in 0..p.len() {
            assert!(ex.h(0, a, a) > 0.0 && g.h(0, a, a) > 0.0, "h_0[{a}][{a}] = {} must be > 0", g.h(0, a, a));
        }
        assert!(g.info.tail_rel <= 1e-5, "tail beyond L: {:.2e}", g.info.tail_rel);
        // The plain IFFT at the loop's own rate: the aliasing error the fixes remove.
        let plain = IfftOptions { oversample: 1, asymptotic_correction: false, ..Default::default() };
        let gp = GreenFunctions::from_ifft_with(model, base, &p, omega, dt, 1e-6, &plain).unwrap();
        let (perr, ph0) = green_error(&gp, &ex);
        let os = IfftOptions { oversample: 4, asymptotic_correction: false, ..Default::default() };
        let (oerr, oh0) = green_error(&GreenFunctions::from_ifft_with(model, base, &p, omega, dt, 1e-6, &os).unwrap(), &ex);
        let co = IfftOptions { oversample: 1, asymptotic_correction: true, ..Default::default() };
        let (cerr, ch0) = green_error(&GreenFunctions::from_ifft_with(model, base, &p, omega, dt, 1e-6, &co).unwrap(), &ex);
        eprintln!("  plain: {perr:.2e} / h_0 {ph0:.2e}; oversample 4 only: {oerr:.2e} / {oh0:.2e}; correction only: {cerr:.2e} / {ch0:.2e}");
        assert!(ph0 > 0.01, "the plain IFFT was expected to miss h_0 by > 1 % through aliasing, got {ph0:.3e}");
    }
}

/// Fine RK4 of x' = A x + B f(t), f linear between samples, sampled at the steps.
fn rk4_response(model: &RotatingModel, omega: f64, rows: &Mat<f64>, forces: &[Vec<f64>], dt: f64, sub: usize) -> Vec<Vec<f64>> {
    let a = model.state_matrix(omega);
    let m = model.m();
    let nc = rows.nrows();
    let bf = |f: &[f64]| -> Vec<f64> {
        // B f = [0; Φ_cᵀ f]
        let mut v = vec![0.0; 2 * m];
        for k in 0..m {
            v[m + k] = (0..nc).map(|b| rows[(b, k)] * f[b]).sum();
        }
        v
    };
    let deriv = |x: &[f64], bfv: &[f64]| -> Vec<f64> {
        (0..2 * m).map(|i| (0..2 * m).map(|j| a[(i, j)] * x[j]).sum::<f64>() + bfv[i]).collect()
    };
    let h = dt / sub as f64;
    let mut x = vec![0.0; 2 * m];
    let mut out = Vec::with_capacity(forces.len());
    let zero = vec![0.0; nc];
    for n in 0..forces.len() {
        out.push((0..nc).map(|r| (0..m).map(|k| rows[(r, k)] * x[k]).sum()).collect());
        let (f0, f1) = (&forces[n], forces.get(n + 1).unwrap_or(&zero));
        let (b0, b1) = (bf(f0), bf(f1));
        let bt = |s: f64| -> Vec<f64> { b0.iter().zip(&b1).map(|(p, q)| p + s * (q - p)).collect() };
        for i in 0..sub {
            let (s0, s1) = (i as f64 / sub as f64, (i as f64 + 1.0) / sub as f64);
            let sm = 0.5 * (s0 + s1);
            let (ba, bm, bb) = (bt(s0), bt(sm), bt(s1));
            let k1 = deriv(&x, &ba);
            let x2: Vec<f64> = x.iter().zip(&k1).map(|(p, q)| p + 0.5 * h * q).collect();
            let k2 = deriv(&x2, &bm);
            let x3: Vec<f64> = x.iter().zip(&k2).map(|(p, q)| p + 0.5 * h * q).collect();
            let k3 = deriv(&x3, &bm);
            let x4: Vec<f64> = x.iter().zip(&k3).map(|(p, q)| p + h * q).collect();
            let k4 = deriv(&x4, &bb);
            for i in 0..2 * m {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    out
}

#[test]
fn green_convolution_reproduces_the_state_space_response() {
    let (base, model) = foundation();
    let p = patch(base);
    let rows = p.rows(base).unwrap();
    let dt = 1.0 / 20000.0;
    let omega = -100.0;
    let nt = 240;
    // A seeded, smooth-ish piecewise-linear force history on every patch point (N).
    let mut state = 0x2545F4914F6CDD1Du64;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let forces: Vec<Vec<f64>> = (0..nt)
        .map(|n| {
            // Zero at t_0: both paths start from rest with no force before t_0.
            let on = if n == 0 { 0.0 } else { 1.0 };
            (0..p.len()).map(|a| on * (100.0 * (1.0 + (n as f64 * 0.05 + a as f64).sin()) + 20.0 * rnd())).collect()
        })
        .collect();
    let reference = rk4_response(model, omega, &rows, &forces, dt, 16);
    let scale = reference.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let g = GreenFunctions::from_ifft(model, base, &p, omega, dt, 1e-6).unwrap();
    let ex = GreenFunctions::exact(model, base, &p, omega, dt, nt).unwrap();
    for (name, gf, tol) in [("exact", &ex, 1e-8), ("ifft", &g, 1e-3)] {
        let u = gf.convolve(&forces);
        let err = u.iter().flatten().zip(reference.iter().flatten()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
        eprintln!("{name}: convolution vs RK4 max error {err:.2e} of max |u| = {scale:.3e} m");
        assert!(err <= tol, "{name}: Σ h_j F_(n−j) vs RK4: max error {err:.3e} of max |u| (> {tol:e})");
    }
    // The first-order-hold stepper of the poles gives the same response.
    let pr = Poles::new(model, omega).unwrap().project(rows.as_ref(), rows.as_ref());
    let foh = pr.foh(dt);
    let np = pr.lambda.len();
    let mut z = vec![c64::new(0.0, 0.0); np];
    let proj = |f: &[f64], k: usize| -> c64 { (0..f.len()).map(|b| pr.inp[(k, b)] * f[b]).sum() };
    let mut worst = 0.0f64;
    for n in 0..nt {
        // z(t_n) includes the hat of F_n: z_n = E z_{n−1} + w0 F_{n−1} + w1 F_n.
        for k in 0..np {
            let prev = if n > 0 { foh.e[k] * z[k] + foh.w0[k] * proj(&forces[n - 1], k) } else { c64::new(0.0, 0.0) };
            z[k] = prev + foh.w1[k] * proj(&forces[n], k);
        }
        for a in 0..p.len() {
            let u: f64 = (0..np).map(|k| (pr.out[(a, k)] * z[k]).re).sum();
            worst = worst.max((u - reference[n][a]).abs());
        }
    }
    // The RK4 reference holds the force F_n over [t_n, t_{n+1}] ramping to F_{n+1}, and
    // samples before the step: the same piecewise-linear force, so the same response.
    assert!(worst / scale <= 1e-8, "FOH stepper vs RK4: {:.3e} of max |u|", worst / scale);
}

#[test]
fn sweeps_are_identical_for_one_and_two_threads() {
    let (base, model) = foundation();
    let rows = probe_rows(base, &mixed_probes(base));
    let w = test_freqs();
    let d = DirectReceptance::new(model, -100.0, rows.as_ref(), rows.as_ref());
    let m = Poles::new(model, -100.0).unwrap().project(rows.as_ref(), rows.as_ref());
    let run = |t: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
        pool.install(|| (d.sweep(&w).unwrap(), m.sweep(&w)))
    };
    let (a, b) = (run(1), run(2));
    for k in 0..w.len() {
        assert!(max_diff(&a.0[k], &b.0[k]) == 0.0 && max_diff(&a.1[k], &b.1[k]) == 0.0, "frequency {k} differs between 1 and 2 threads");
    }
}

#[test]
fn probes_reject_missing_directions_and_nodes() {
    let (base, _) = foundation();
    assert!(matches!(Probe::along(base, 10_000, Direction::Radial), Err(FrequencyError::Probe { .. })));
    // The planar ring has no lateral DOF.
    assert!(matches!(Probe::along(base, 3, Direction::Lateral), Err(FrequencyError::Probe { .. })));
    let an = load_model("ring-analytic").unwrap();
    assert!(Probe::along(&an, 3, Direction::Tangential).is_err());
    let r = Probe::along(&an, 50, Direction::Radial).unwrap();
    assert_eq!(r.weights.len(), 1);
    assert!((r.weights[0].1 - 1.0).abs() < 1e-12);
}

