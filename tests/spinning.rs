//! The spinning tyre's constitutive and steady-state terms: objective damping (the
//! co-rotating rate Ĵ + ∂/∂θ in the damping product) against the damped-foundation closed
//! form, and the centrifugal prestress (hoop tension, radius growth, geometric stiffness)
//! against the ring's closed forms and the tensioned beam-on-foundation critical speed.

use faer::linalg::solvers::Solve;
use faer::Mat;
use rolltyre::modal_base::ring_fe::{self, RingFeParams};
use rolltyre::modal_base::{Damping, DofKind, ModalBase};
use rolltyre::rotation::{DerivativeMethod, Formulation, RotatingModel};
use std::f64::consts::PI;

/// Modal coordinates `ΦᵀM u` of a field given per node as (u_x, u_y).
fn project(base: &ModalBase, field: impl Fn(usize) -> [f64; 2]) -> (Vec<f64>, Vec<f64>) {
    let u: Vec<f64> = base
        .dofs
        .iter()
        .map(|d| match d.kind {
            DofKind::Ux => field(d.node)[0],
            DofKind::Uy => field(d.node)[1],
            _ => 0.0,
        })
        .collect();
    let mu = base.mass.mul_vec(&u);
    let eta = (0..base.n_modes()).map(|k| (0..base.n_dofs()).map(|i| base.phi[(i, k)] * mu[i]).sum()).collect();
    (eta, u)
}

fn mat_vec(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows()).map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum()).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn damped_foundation_ring_dissipates_the_closed_form_under_a_uniform_offset() {
    // A belt shifted by d relative to the rim, spinning at Ω: (∂/∂t + Ω∂/∂θ)u = 0 in Cartesian
    // components, but the body-frame rate is ΩĴu (a uniform shift by −d along y), so the
    // damping C = αM + βK dissipates Ω²d²(α ρA 2πa + β π a (k_r + k_t)).
    let p = RingFeParams::on_foundation();
    let (alpha, beta) = (750.0, 2e-4);
    let damping = Damping::Rayleigh { alpha_per_s: alpha, beta_s: beta };
    let base = ring_fe::build("ring", &p, damping.clone()).unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &damping, DerivativeMethod::Auto).unwrap();
    let undamped = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let (omega, d) = (-80.0, 1e-3);
    let (eta, u) = project(&base, |_| [d, 0.0]);
    // The n = 1 modes hold the shift: the projection keeps it.
    let back: Vec<f64> = (0..base.n_dofs()).map(|i| (0..base.n_modes()).map(|k| base.phi[(i, k)] * eta[k]).sum()).collect();
    let err: f64 = u.iter().zip(&back).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt() / dot(&u, &u).sqrt();
    assert!(err < 1e-3, "projection of the uniform shift misses {err:e} of it");
    // The model's damping force at rest in the rotating state: (K_damped − K_undamped) η.
    let (kd, k0) = (model.matrices(omega).K, undamped.matrices(omega).K);
    let f_damp: Vec<f64> = mat_vec(&(&kd - &k0), &eta);
    // The body-frame rate, from the kinematics (not from the model): ΩĴu = Ω (0, −d) per node.
    let (rate, _) = project(&base, |_| [0.0, -omega * d]);
    let got = dot(&f_damp, &rate);
    let (ra, rho_a) = (p.radius_m, p.density_kg_per_m3 * p.area_m2());
    let expected = omega * omega * d * d
        * (alpha * rho_a * 2.0 * PI * ra + beta * PI * ra * (p.foundation_radial_n_per_m2 + p.foundation_tangential_n_per_m2));
    assert!((got - expected).abs() < 1e-3 * expected, "dissipation {got:.6e} W, closed form {expected:.6e} W");
    // The inertial G in the damping product (the old operator) dissipates nothing here.
    let old: Vec<f64> = (0..base.n_modes())
        .map(|i| omega * model.damping_diag[i] * (0..base.n_modes()).map(|j| model.ops.P1[(i, j)] * eta[j]).sum::<f64>())
        .collect();
    let old_power = dot(&old, &rate);
    assert!(old_power.abs() < 1e-5 * expected, "the inertial-G damping product dissipates {old_power:e} W of {expected:e}");
}

#[test]
fn the_damping_operator_is_the_papers_gyroscopic_operator() {
    // P_d = ΦᵀM(Ĵ + ∂/∂θ)Φ (skew part): the paper's P₁, built independently by the Paper
    // formulation's G.
    let base = ring_fe::build("ring", &RingFeParams::on_foundation(), Damping::None).unwrap();
    let inertial = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let paper = RotatingModel::new(&base, Formulation::Paper, &Damping::None, DerivativeMethod::Auto).unwrap();
    let diff = rolltyre::linalg::frobenius((&inertial.ops.P_d - &paper.ops.P1).as_ref());
    let norm = rolltyre::linalg::frobenius(paper.ops.P1.as_ref());
    assert!(diff < 1e-12 * norm, "‖P_d − P₁(paper)‖ = {diff:e} of {norm:e}");
    // And it differs from the inertial P₁ (by ΦᵀMĴΦ).
    let gap = rolltyre::linalg::frobenius((&inertial.ops.P_d - &inertial.ops.P1).as_ref());
    assert!(gap > 1e-3 * norm, "P_d equals the inertial P₁ ({gap:e})");
}

#[test]
fn ring_radius_growth_and_hoop_share_match_the_static_centrifugal_solve() {
    // The closed form w₁ = ρAa/(EA/a² + k_r) against the FE ring's own static solve of
    // K u = M x (the centrifugal load per Ω²), on the foundation ring.
    let p = RingFeParams::on_foundation();
    let mats = ring_fe::assemble(&p);
    let n = p.elements;
    let x: Vec<f64> = (0..3 * n)
        .map(|r| match r % 3 {
            0 => p.radius_m * mats.theta[r / 3].cos(),
            1 => p.radius_m * mats.theta[r / 3].sin(),
            _ => 0.0,
        })
        .collect();
    let f = Mat::from_fn(3 * n, 1, |i, _| (0..3 * n).map(|j| mats.m[(i, j)] * x[j]).sum::<f64>());
    let u = mats.k.partial_piv_lu().solve(&f);
    let w1 = p.radius_growth_per_rad2();
    for i in 0..n {
        let (c, s) = (mats.theta[i].cos(), mats.theta[i].sin());
        let radial = c * u[(3 * i, 0)] + s * u[(3 * i + 1, 0)];
        assert!((radial - w1).abs() < 1e-3 * w1, "node {i}: FE growth {radial:e}, closed form {w1:e} m·s²");
    }
    let ea_a2 = p.youngs_modulus_pa * p.area_m2() / p.radius_m.powi(2);
    assert!((p.hoop_share() - 0.636).abs() < 1e-3, "hoop share {} (DESIGN.md §4: ≈ 0.64)", p.hoop_share());
    let n1 = p.hoop_tension_per_rad2();
    let expected = ea_a2 * w1 * p.radius_m;
    assert!((n1 - expected).abs() < 1e-12 * expected, "hoop tension {n1} vs EA w₁/a {expected}");
    // The base carries the same growth.
    let base = ring_fe::build("ring", &p, Damping::None).unwrap();
    let g = &base.prestress.as_ref().unwrap().growth;
    for i in 0..n {
        let radial = mats.theta[i].cos() * g[3 * i] + mats.theta[i].sin() * g[3 * i + 1];
        assert!((radial - w1).abs() < 1e-12 * w1);
    }
}

#[test]
fn prestress_keeps_a_rigid_rotation_of_the_spinning_ring_neutral() {
    // The centrifugal force of a rigidly rotated ring, Ω²(GT)ᵀM(GT) with GT = −x, is balanced
    // by the rotated hoop and spring tensions Ω² TᵀK_G1T (T = (−y, x, 1) per node), on a free
    // ring (all hoop) and on the foundation (64 % hoop, 36 % springs).
    for p in [RingFeParams::default(), RingFeParams::on_foundation()] {
        let mats = ring_fe::assemble(&p);
        let (kg, _) = ring_fe::geometric_stiffness_per_rad2(&p);
        let n = p.elements;
        let a = p.radius_m;
        let t: Vec<f64> = (0..3 * n)
            .map(|r| {
                let th = mats.theta[r / 3];
                [-a * th.sin(), a * th.cos(), 1.0][r % 3]
            })
            .collect();
        let gt: Vec<f64> = (0..3 * n)
            .map(|r| {
                let th = mats.theta[r / 3];
                [-a * th.cos(), -a * th.sin(), 0.0][r % 3]
            })
            .collect();
        let quad = |m: &Mat<f64>, v: &[f64]| dot(v, &mat_vec(m, v));
        let geometric = quad(&kg, &t);
        let centrifugal = quad(&mats.m, &gt);
        let closed = p.density_kg_per_m3 * p.area_m2() * 2.0 * PI * a.powi(3);
        assert!((geometric - centrifugal).abs() < 1e-3 * centrifugal, "k_r = {}: TᵀK_G1T = {geometric:.6e}, (GT)ᵀM(GT) = {centrifugal:.6e}", p.foundation_radial_n_per_m2);
        assert!((centrifugal - closed).abs() < 1e-3 * closed, "(GT)ᵀM(GT) = {centrifugal:.6e}, ρA 2π a³ = {closed:.6e}");
    }
}

#[test]
fn prestress_raises_the_foundation_rings_critical_speed_to_the_tensioned_beam_estimate() {
    // Beam on an elastic foundation under tension N = cρAv²: standing waves when
    // v² = 2√(EI k_r)/(ρA(1 − c)) (DESIGN.md §4); without the tension, c = 0.
    let p = RingFeParams::on_foundation();
    let base = ring_fe::build("ring", &p, Damping::None).unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    let ei = p.youngs_modulus_pa * p.second_moment_m4();
    let rho_a = p.density_kg_per_m3 * p.area_m2();
    let c = p.hoop_share();
    let kmh = |omega: f64| omega * p.radius_m * 3.6;
    let with = kmh(model.critical_spin_rad_per_s().expect("a critical speed with prestress"));
    let expected = (2.0 * (ei * p.foundation_radial_n_per_m2).sqrt() / (rho_a * (1.0 - c))).sqrt() * 3.6;
    println!("critical speed with prestress {with:.1} km/h, tensioned beam {expected:.1} km/h");
    assert!((with - expected).abs() < 0.05 * expected, "critical speed {with:.1} km/h, tensioned beam {expected:.1} km/h");
    let without = kmh(model.clone().with_prestress(false).critical_spin_rad_per_s().unwrap());
    let untensioned = (2.0 * (ei * p.foundation_radial_n_per_m2).sqrt() / rho_a).sqrt() * 3.6;
    println!("critical speed without prestress {without:.1} km/h, untensioned beam {untensioned:.1} km/h");
    assert!((without - untensioned).abs() < 0.05 * untensioned, "without prestress {without:.1} km/h, beam {untensioned:.1} km/h");
    assert!(with > 1.5 * without);
}

#[test]
fn a_free_spinning_ring_has_no_critical_speed_with_its_hoop_tension() {
    // Free ring: c = 1, so the tension cρAΩ²a² balances the centrifugal softening of every
    // wave (a spinning string loop's waves travel at the material speed); only bending is
    // left, and no backward branch reaches 0 Hz. Without the tension one does.
    let base = ring_fe::build("ring-fe", &RingFeParams::default(), Damping::None).unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &Damping::None, DerivativeMethod::Auto).unwrap();
    // What the discretisation leaves (the FE beam-column K_G1 against the spectral S₂ on the
    // highest kept modes) lies far beyond any tyre speed; without the tension the free ring's
    // n = 2 wave stands still at a modest speed.
    let kmh = |w: f64| w * 0.3 * 3.6;
    let with = model.critical_spin_rad_per_s().map(kmh);
    let bare = model.clone().with_prestress(false).critical_spin_rad_per_s().map(kmh);
    println!("free ring: critical speed with prestress {with:?} km/h, without {bare:?} km/h");
    let bare = bare.expect("without prestress the free ring should have a critical speed");
    assert!(with.map_or(true, |v| v > 1000.0 && v > 5.0 * bare), "free ring with prestress: critical {with:?} km/h (without {bare:.1})");
    // The elastic stiffness V + Ω²(S₂ + K_G1) stays positive up to 1000 km/h.
    let omega = 1000.0 / 3.6 / 0.3;
    let k = model.matrices(omega).K;
    let wmax = model.omega_k.iter().cloned().fold(0.0, f64::max);
    let el: Vec<usize> = (0..model.m()).filter(|&i| model.omega_k[i] > 1e-6 * wmax).collect();
    let ke = Mat::from_fn(el.len(), el.len(), |a, b| 0.5 * (k[(el[a], el[b])] + k[(el[b], el[a])]));
    let (vals, _) = rolltyre::linalg::symmetric_eigen(ke.as_ref()).unwrap();
    let lowest = vals.iter().cloned().fold(f64::INFINITY, f64::min);
    let w_el = el.iter().map(|&i| model.omega_k[i].powi(2)).fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.5 * w_el, "lowest elastic stiffness {lowest:e} at 1000 km/h (lowest ω_k² {w_el:e})");
}
