//! The paper's FE ring (Table 1): two-node planar Euler–Bernoulli frame elements, 3 DOF per
//! node (`u_x`, `u_y`, `θ_z`), consistent mass, free or on an elastic foundation.
//!
//! Element matrices in local axes (axial `t`, transverse `n = ẑ × t`), chord length `L`:
//!
//! ```text
//! K_axial = EA/L [1 −1; −1 1]
//! K_bend  = EI/L³ [12 6L −12 6L; 6L 4L² −6L 2L²; −12 −6L 12 −6L; 6L 2L² −6L 4L²]
//! M_axial = ρAL/6 [2 1; 1 2]
//! M_bend  = ρAL/420 [156 22L 54 −13L; 22L 4L² 13L −3L²; 54 13L 156 −22L; −13L −3L² −22L 4L²]
//! ```
//!
//! The foundation (the classic ring-on-elastic-foundation tyre model) ties every node to the
//! rigid hub with a radial and a tangential spring of `k_r ℓ_i` and `k_t ℓ_i`, `ℓ_i` the node's
//! tributary arc length; `k_r`, `k_t` are stiffness per unit circumference (N/m²).
//! The modes come from the generalised symmetric eigenproblem `K φ = ω² M φ`: for a uniform
//! ring by its cyclic symmetry (`modal_base/ring_cyclic.rs`), for a graded one by the dense solve.
//!
//! **Centrifugal prestress** ([`geometric_stiffness_per_rad2`]). Spinning at Ω, the ring grows
//! radially by `w = Ω² w₁`, `w₁ = ρAa / (EA/a² + k_r)` (radial equilibrium
//! `N/a + k_r w = ρAΩ²a` with the hoop tension `N = EA w/a`), so the hoop carries the share
//! `c = (EA/a²)/(EA/a² + k_r)` of the centrifugal load, `N = c ρA Ω² a²`, and the radial
//! springs the rest, tension `k_r w` per unit length. Their geometric stiffness `Ω² K_G1`:
//! the consistent beam-column matrix `N/(30L) [36 3L −36 3L; 3L 4L² −3L −L²; −36 −3L 36 −3L;
//! 3L −L² −3L 4L²]` on each element's transverse DOFs, and the pre-tensioned radial springs,
//! anchored at the hub centre, `(k_r w ℓ_i / a) e_t e_tᵀ` per node. With both, a rigid rotation
//! of the spinning ring stays neutral (`(S₂ + K_G1)` vanishes on it: its centrifugal force is
//! balanced by the rotated tensions), and a free ring (c = 1) gets the string-like stiffening
//! that removes its critical speed.

use super::{CircLine, ContactCandidate, CsrMatrix, Damping, Dof, DofKind, ModalBase, ModalBaseError};
use crate::units::TWO_PI;
use faer::Mat;

/// Parameters of the FE ring. Defaults: the paper's Table 1, 200 elements, 100 modes, free.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RingFeParams {
    /// Ring (centre-line) radius a, m. Default 0.3.
    pub radius_m: f64,
    /// Young's modulus E, Pa. Default 2e9.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν (Table 1 lists 0.3; a planar Euler–Bernoulli ring does not use it).
    pub poisson_ratio: f64,
    /// Density ρ, kg/m³. Default 7800.
    pub density_kg_per_m3: f64,
    /// Radius of the circular cross-section, m. Default 0.005.
    pub section_radius_m: f64,
    /// Number of elements (= nodes). Default 200.
    pub elements: usize,
    /// Number of modes kept, lowest first. Default 100.
    pub modes: usize,
    /// Radial foundation stiffness per unit circumference k_r, N/m². 0 = free ring.
    pub foundation_radial_n_per_m2: f64,
    /// Tangential foundation stiffness per unit circumference k_t, N/m². 0 = free ring.
    pub foundation_tangential_n_per_m2: f64,
    /// Mesh grading c ∈ [0, 0.9]: node angles θ(s) = s − c sin(s − s₀) + c sin(−s₀) over a
    /// uniform s, s₀ = 3π/2, so elements are (1 − c)× the uniform size at the contact point
    /// (θ = −π/2) and (1 + c)× opposite. 0 = uniform (default).
    pub mesh_grading: f64,
}

impl Default for RingFeParams {
    fn default() -> Self {
        RingFeParams {
            radius_m: 0.3,
            youngs_modulus_pa: 2e9,
            poisson_ratio: 0.3,
            density_kg_per_m3: 7800.0,
            section_radius_m: 0.005,
            elements: 200,
            modes: 100,
            foundation_radial_n_per_m2: 0.0,
            foundation_tangential_n_per_m2: 0.0,
            mesh_grading: 0.0,
        }
    }
}

impl RingFeParams {
    /// The default ring on its foundation: k_r = 1e6 N/m², k_t = 5e5 N/m².
    pub fn on_foundation() -> Self {
        RingFeParams {
            foundation_radial_n_per_m2: 1e6,
            foundation_tangential_n_per_m2: 5e5,
            ..Default::default()
        }
    }

    /// Cross-section area A, m².
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.section_radius_m.powi(2)
    }

    /// Second moment of area I, m⁴.
    pub fn second_moment_m4(&self) -> f64 {
        std::f64::consts::PI * self.section_radius_m.powi(4) / 4.0
    }

    /// Inextensional bending frequency of the free ring, rad/s:
    /// ω_n = sqrt(EI / (ρ A a⁴)) · n (n² − 1) / sqrt(n² + 1).
    pub fn inextensional_omega(&self, n: u32) -> f64 {
        let n = n as f64;
        let base = (self.youngs_modulus_pa * self.second_moment_m4()
            / (self.density_kg_per_m3 * self.area_m2() * self.radius_m.powi(4)))
        .sqrt();
        base * n * (n * n - 1.0) / (n * n + 1.0).sqrt()
    }

    /// EA/a², N/m²: the hoop's radial stiffness per unit circumference.
    fn hoop_radial_stiffness(&self) -> f64 {
        self.youngs_modulus_pa * self.area_m2() / self.radius_m.powi(2)
    }

    /// Share c of the centrifugal load carried by the hoop: `(EA/a²)/(EA/a² + k_r)`.
    pub fn hoop_share(&self) -> f64 {
        let h = self.hoop_radial_stiffness();
        h / (h + self.foundation_radial_n_per_m2)
    }

    /// Radius growth per Ω², m·s²: `w₁ = ρAa/(EA/a² + k_r)`.
    pub fn radius_growth_per_rad2(&self) -> f64 {
        self.density_kg_per_m3 * self.area_m2() * self.radius_m / (self.hoop_radial_stiffness() + self.foundation_radial_n_per_m2)
    }

    /// Hoop tension per Ω², N·s²: `N₁ = EA w₁/a = c ρA a²`.
    pub fn hoop_tension_per_rad2(&self) -> f64 {
        self.youngs_modulus_pa * self.area_m2() * self.radius_growth_per_rad2() / self.radius_m
    }

    /// Check each field; `field` names are the TOML keys.
    pub fn check(&self) -> Result<(), (String, String)> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((name.to_string(), format!("must be a finite number > 0, got {v}")))
            }
        };
        let nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err((name.to_string(), format!("must be a finite number ≥ 0, got {v}")))
            }
        };
        use super::ranges::{check, DENSITY_KG_PER_M3, FOUNDATION_N_PER_M2, MIN_SECTION_M, RADIUS_M, YOUNGS_MODULUS_PA};
        pos("radius_m", self.radius_m)?;
        pos("youngs_modulus_pa", self.youngs_modulus_pa)?;
        pos("density_kg_per_m3", self.density_kg_per_m3)?;
        pos("section_radius_m", self.section_radius_m)?;
        nonneg("foundation_radial_n_per_m2", self.foundation_radial_n_per_m2)?;
        nonneg("foundation_tangential_n_per_m2", self.foundation_tangential_n_per_m2)?;
        check("radius_m", self.radius_m, RADIUS_M, "m")?;
        check("youngs_modulus_pa", self.youngs_modulus_pa, YOUNGS_MODULUS_PA, "Pa")?;
        check("density_kg_per_m3", self.density_kg_per_m3, DENSITY_KG_PER_M3, "kg/m³")?;
        check("section_radius_m", self.section_radius_m, (MIN_SECTION_M, f64::INFINITY), "m")?;
        check("foundation_radial_n_per_m2", self.foundation_radial_n_per_m2, FOUNDATION_N_PER_M2, "N/m²")?;
        check("foundation_tangential_n_per_m2", self.foundation_tangential_n_per_m2, FOUNDATION_N_PER_M2, "N/m²")?;
        if !(self.poisson_ratio.is_finite() && self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(("poisson_ratio".into(), format!("must lie in (−1, 0.5), got {}", self.poisson_ratio)));
        }
        if self.section_radius_m >= self.radius_m {
            return Err(("section_radius_m".into(), "must be smaller than radius_m".into()));
        }
        if !(8..=4000).contains(&self.elements) {
            return Err(("elements".into(), format!("must lie in 8..=4000, got {}", self.elements)));
        }
        if self.modes == 0 || self.modes > 3 * self.elements {
            return Err((
                "modes".into(),
                format!("must lie in 1..={} (3 × elements), got {}", 3 * self.elements, self.modes),
            ));
        }
        if !(self.mesh_grading.is_finite() && (0.0..=0.9).contains(&self.mesh_grading)) {
            return Err(("mesh_grading".into(), format!("must lie in [0, 0.9], got {}", self.mesh_grading)));
        }
        Ok(())
    }

    /// Node angles θ_i ∈ [0, 2π), strictly increasing.
    pub fn node_angles(&self) -> Vec<f64> {
        let n = self.elements;
        let c = self.mesh_grading;
        let s0 = 1.5 * std::f64::consts::PI;
        (0..n)
            .map(|i| {
                let s = TWO_PI * i as f64 / n as f64;
                s - c * (s - s0).sin() + c * (-s0).sin()
            })
            .collect()
    }
}

/// Assembled dense stiffness and mass matrices (3 DOF per node: u_x, u_y, θ_z).
pub struct RingMatrices {
    pub k: Mat<f64>,
    pub m: Mat<f64>,
    pub theta: Vec<f64>,
    /// Per node, the 2×2 foundation stiffness (N/m) on (u_x, u_y).
    pub foundation: Vec<[[f64; 2]; 2]>,
}

/// Add `Tᵀ A_l T` of one element (local DOFs `[a1, t1, r1, a2, t2, r2]`, chord direction
/// (c, s): `a = c u_x + s u_y`, `t = −s u_x + c u_y`, `r = θ_z`) into the global rows `g`.
fn scatter(global: &mut Mat<f64>, al: &[[f64; 6]; 6], c: f64, s: f64, g: [usize; 6]) {
    let mut t = [[0.0f64; 6]; 6];
    for b in 0..2 {
        let o = 3 * b;
        t[o][o] = c;
        t[o][o + 1] = s;
        t[o + 1][o] = -s;
        t[o + 1][o + 1] = c;
        t[o + 2][o + 2] = 1.0;
    }
    for r in 0..6 {
        for q in 0..6 {
            let mut acc = 0.0;
            for x in 0..6 {
                if t[x][r] == 0.0 {
                    continue;
                }
                for y in 0..6 {
                    acc += t[x][r] * al[x][y] * t[y][q];
                }
            }
            global[(g[r], g[q])] += acc;
        }
    }
}

/// Tributary arc length of each node, m.
fn tributary_lengths(p: &RingFeParams, theta: &[f64]) -> Vec<f64> {
    let n = theta.len();
    (0..n)
        .map(|i| {
            let dprev = (theta[i] - theta[(i + n - 1) % n]).rem_euclid(TWO_PI);
            let dnext = (theta[(i + 1) % n] - theta[i]).rem_euclid(TWO_PI);
            p.radius_m * 0.5 * (dprev + dnext)
        })
        .collect()
}

/// The geometric stiffness of the steady spinning state per Ω² (dense 3n × 3n, N/m per
/// (rad/s)²), and its foundation part alone (the pre-tensioned radial springs, whose forces
/// reach the hub).
pub fn geometric_stiffness_per_rad2(p: &RingFeParams) -> (Mat<f64>, Mat<f64>) {
    let n = p.elements;
    let theta = p.node_angles();
    let a = p.radius_m;
    let pos: Vec<[f64; 2]> = theta.iter().map(|t| [a * t.cos(), a * t.sin()]).collect();
    let tension = p.hoop_tension_per_rad2();
    let mut kg = Mat::<f64>::zeros(3 * n, 3 * n);
    for el in 0..n {
        let (i, j) = (el, (el + 1) % n);
        let dx = pos[j][0] - pos[i][0];
        let dy = pos[j][1] - pos[i][1];
        let l = (dx * dx + dy * dy).sqrt();
        let kb = [
            [36.0, 3.0 * l, -36.0, 3.0 * l],
            [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
            [-36.0, -3.0 * l, 36.0, -3.0 * l],
            [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
        ];
        let mut kl = [[0.0f64; 6]; 6];
        let bidx = [1, 2, 4, 5];
        for r in 0..4 {
            for q in 0..4 {
                kl[bidx[r]][bidx[q]] = tension / (30.0 * l) * kb[r][q];
            }
        }
        scatter(&mut kg, &kl, dx / l, dy / l, [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2]);
    }
    let mut kf = Mat::<f64>::zeros(3 * n, 3 * n);
    let spring_tension = p.foundation_radial_n_per_m2 * p.radius_growth_per_rad2();
    for (i, ell) in tributary_lengths(p, &theta).into_iter().enumerate() {
        // (T ℓ / a) e_t e_tᵀ, e_t = (−s, c).
        let kt = spring_tension * ell / a;
        let (c, s) = (theta[i].cos(), theta[i].sin());
        let b = [[s * s, -c * s], [-c * s, c * c]];
        for r in 0..2 {
            for q in 0..2 {
                kf[(3 * i + r, 3 * i + q)] += kt * b[r][q];
            }
        }
    }
    (&kg + &kf, kf)
}

/// Assemble K and M (dense, 3n × 3n).
pub fn assemble(p: &RingFeParams) -> RingMatrices {
    let n = p.elements;
    let theta = p.node_angles();
    let a = p.radius_m;
    let (e, rho, area, inertia) = (p.youngs_modulus_pa, p.density_kg_per_m3, p.area_m2(), p.second_moment_m4());
    let pos: Vec<[f64; 2]> = theta.iter().map(|t| [a * t.cos(), a * t.sin()]).collect();
    let ndof = 3 * n;
    let mut k = Mat::<f64>::zeros(ndof, ndof);
    let mut m = Mat::<f64>::zeros(ndof, ndof);
    for el in 0..n {
        let (i, j) = (el, (el + 1) % n);
        let dx = pos[j][0] - pos[i][0];
        let dy = pos[j][1] - pos[i][1];
        let l = (dx * dx + dy * dy).sqrt();
        let (c, s) = (dx / l, dy / l);
        // Local DOF order: [a1, t1, r1, a2, t2, r2].
        let mut kl = [[0.0f64; 6]; 6];
        let mut ml = [[0.0f64; 6]; 6];
        let ea = e * area / l;
        kl[0][0] = ea;
        kl[0][3] = -ea;
        kl[3][0] = -ea;
        kl[3][3] = ea;
        let ei = e * inertia / (l * l * l);
        let kb = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let ma = rho * area * l / 6.0;
        ml[0][0] = 2.0 * ma;
        ml[0][3] = ma;
        ml[3][0] = ma;
        ml[3][3] = 2.0 * ma;
        let mb0 = rho * area * l / 420.0;
        let mb = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        let bidx = [1, 2, 4, 5];
        for r in 0..4 {
            for q in 0..4 {
                kl[bidx[r]][bidx[q]] += ei * kb[r][q];
                ml[bidx[r]][bidx[q]] += mb0 * mb[r][q];
            }
        }
        let g = [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2];
        scatter(&mut k, &kl, c, s, g);
        scatter(&mut m, &ml, c, s, g);
    }
    // Foundation springs, lumped at the nodes.
    let mut foundation = vec![[[0.0; 2]; 2]; n];
    if p.foundation_radial_n_per_m2 > 0.0 || p.foundation_tangential_n_per_m2 > 0.0 {
        for (i, ell) in tributary_lengths(p, &theta).into_iter().enumerate() {
            let (c, s) = (theta[i].cos(), theta[i].sin());
            let kr = p.foundation_radial_n_per_m2 * ell;
            let kt = p.foundation_tangential_n_per_m2 * ell;
            // kr e_r e_rᵀ + kt e_t e_tᵀ, e_r = (c, s), e_t = (−s, c).
            let kk = [[kr * c * c + kt * s * s, (kr - kt) * c * s], [(kr - kt) * c * s, kr * s * s + kt * c * c]];
            foundation[i] = kk;
            for r in 0..2 {
                for q in 0..2 {
                    k[(3 * i + r, 3 * i + q)] += kk[r][q];
                }
            }
        }
    }
    RingMatrices { k, m, theta, foundation }
}

/// Build the modal base of the FE ring.
pub fn build(name: &str, p: &RingFeParams, damping: Damping) -> Result<ModalBase, ModalBaseError> {
    p.check().map_err(|(field, message)| ModalBaseError::Invalid {
        name: name.to_string(),
        message: format!("field '{field}': {message}"),
    })?;
    let mats = assemble(p);
    crate::interrupt::checkpoint("model");
    let (k_csr, m_csr) = (CsrMatrix::from_dense(mats.k.as_ref()), CsrMatrix::from_dense(mats.m.as_ref()));
    let nm = p.modes;
    let n = p.elements;
    let ndof = 3 * n;
    let eigen_error = |source| ModalBaseError::Eigen { what: format!("FE ring '{name}'"), source };
    // A uniform ring by its cyclic symmetry; a graded one has none and takes the dense solve.
    let (vals, phi) = if p.mesh_grading == 0.0 {
        super::ring_cyclic::lowest_modes(&k_csr, &m_csr, &mats.theta, nm).map_err(eigen_error)?
    } else {
        let (vals, vecs) = crate::linalg::generalized_symmetric_eigen(mats.k.as_ref(), mats.m.as_ref()).map_err(eigen_error)?;
        (vals, Mat::from_fn(ndof, nm, |i, j| vecs[(i, j)]))
    };
    let omega: Vec<f64> = vals[..nm].iter().map(|&l| l.max(0.0).sqrt()).collect();
    let a = p.radius_m;
    let nodes: Vec<[f64; 3]> = mats.theta.iter().map(|t| [a * t.cos(), a * t.sin(), 0.0]).collect();
    let dofs: Vec<Dof> = (0..n)
        .flat_map(|i| [DofKind::Ux, DofKind::Uy, DofKind::Rz].map(|kind| Dof { node: i, kind }))
        .collect();
    let contact = mats
        .theta
        .iter()
        .enumerate()
        .map(|(i, t)| ContactCandidate { node: i, normal: [t.cos(), t.sin(), 0.0] })
        .collect();
    let has_foundation = p.foundation_radial_n_per_m2 > 0.0 || p.foundation_tangential_n_per_m2 > 0.0;
    let rim_reaction = has_foundation.then(|| {
        // Force on the hub from node i's springs: K_i u_i; moment about the hub centre r_i × f.
        Mat::from_fn(6, nm, |row, k| {
            let mut acc = 0.0;
            for i in 0..n {
                let u = [phi[(3 * i, k)], phi[(3 * i + 1, k)]];
                let kk = mats.foundation[i];
                let f = [kk[0][0] * u[0] + kk[0][1] * u[1], kk[1][0] * u[0] + kk[1][1] * u[1]];
                acc += match row {
                    0 => f[0],
                    1 => f[1],
                    5 => nodes[i][0] * f[1] - nodes[i][1] * f[0],
                    _ => 0.0,
                };
            }
            acc
        })
    });
    let prestress = {
        let (kg, kf) = geometric_stiffness_per_rad2(p);
        // Both are banded (neighbouring nodes): sparse products.
        let kg1 = phi.transpose() * CsrMatrix::from_dense(kg.as_ref()).mul_mat(phi.as_ref());
        let kf_phi = CsrMatrix::from_dense(kf.as_ref()).mul_mat(phi.as_ref());
        let w1 = p.radius_growth_per_rad2();
        let rim_kg1 = Mat::from_fn(6, nm, |row, k| {
            (0..n)
                .map(|i| {
                    let f = [kf_phi[(3 * i, k)], kf_phi[(3 * i + 1, k)]];
                    match row {
                        0 => f[0],
                        1 => f[1],
                        5 => nodes[i][0] * f[1] - nodes[i][1] * f[0],
                        _ => 0.0,
                    }
                })
                .sum()
        });
        let growth = (0..ndof)
            .map(|r| match r % 3 {
                0 => w1 * mats.theta[r / 3].cos(),
                1 => w1 * mats.theta[r / 3].sin(),
                _ => 0.0,
            })
            .collect();
        Some(super::SpinPrestress { kg1, rim_kg1, growth, hoop_tension_per_rad2: p.hoop_tension_per_rad2(), hoop_share: p.hoop_share() })
    };
    let description = format!(
        "FE ring: a = {} m, E = {:e} Pa, rho = {} kg/m3, section radius {} m, {} Euler-Bernoulli elements{}, {}, {} modes to {:.0} Hz",
        p.radius_m,
        p.youngs_modulus_pa,
        p.density_kg_per_m3,
        p.section_radius_m,
        n,
        if p.mesh_grading > 0.0 { format!(" (graded, c = {})", p.mesh_grading) } else { String::new() },
        if has_foundation {
            format!(
                "on an elastic foundation k_r = {:e} N/m2, k_t = {:e} N/m2",
                p.foundation_radial_n_per_m2, p.foundation_tangential_n_per_m2
            )
        } else {
            "free".to_string()
        },
        nm,
        crate::units::rad_per_s_to_hz(*omega.last().unwrap()),
    );
    Ok(ModalBase {
        name: name.to_string(),
        description,
        nodes_undeformed: nodes.clone(),
        nodes,
        dofs,
        lines: vec![CircLine { nodes: (0..n).collect(), theta_rad: mats.theta.clone() }],
        omega_rad_per_s: omega,
        phi,
        mass: m_csr,
        stiffness: Some(k_csr),
        contact,
        rim_reaction,
        rolling_radius_m: p.radius_m,
        damping,
        prestress,
        fe_ground: None,
        prestress_spin_rad_per_s: 0.0,
    })
}
