//! Radial-only analytic ring modes (paper Sec. 4.1): the radial displacement w(θ) as one
//! scalar field, modes `cos nθ`, `sin nθ` for n = 0..N on a uniform circle of nodes.
//!
//! Frequencies: n = 0 the extensional breathing mode `sqrt(E/ρ)/a`, n = 1 the rigid
//! translation (0), n ≥ 2 the inextensional bending formula
//! `ω_n = sqrt(EI/(ρA a⁴)) n(n² − 1)/sqrt(n² + 1)`; a radial foundation `k_r` adds
//! `k_r/(ρA)` to every ω². Mass: lumped `ρ A a Δθ` per node, so the modes
//! `1/sqrt(2π ρAa)`, `cos nθ / sqrt(π ρAa)`, `sin nθ / sqrt(π ρAa)` are exactly
//! mass-normalised on the uniform grid for n < N/2.

use super::{CircLine, ContactCandidate, CsrMatrix, Damping, Dof, DofKind, ModalBase, ModalBaseError};
use crate::units::TWO_PI;
use faer::Mat;

/// Parameters of the analytic ring. Defaults: the paper's Table 1 ring, 200 nodes, n ≤ 40.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RingAnalyticParams {
    /// Ring radius a, m. Default 0.3.
    pub radius_m: f64,
    /// Young's modulus E, Pa. Default 2e9.
    pub youngs_modulus_pa: f64,
    /// Density ρ, kg/m³. Default 7800.
    pub density_kg_per_m3: f64,
    /// Radius of the circular cross-section, m. Default 0.005.
    pub section_radius_m: f64,
    /// Nodes on the circle. Default 200.
    pub nodes: usize,
    /// Highest circumferential wave number N (modes n = 0..N; 2N + 1 of them). Default 40.
    pub max_wavenumber: usize,
    /// Radial foundation stiffness per unit circumference k_r, N/m². Default 0.
    pub foundation_radial_n_per_m2: f64,
}

impl Default for RingAnalyticParams {
    fn default() -> Self {
        RingAnalyticParams {
            radius_m: 0.3,
            youngs_modulus_pa: 2e9,
            density_kg_per_m3: 7800.0,
            section_radius_m: 0.005,
            nodes: 200,
            max_wavenumber: 40,
            foundation_radial_n_per_m2: 0.0,
        }
    }
}

impl RingAnalyticParams {
    fn area(&self) -> f64 {
        std::f64::consts::PI * self.section_radius_m.powi(2)
    }

    /// ω of wave number n, rad/s.
    pub fn omega(&self, n: usize) -> f64 {
        let (e, rho, a) = (self.youngs_modulus_pa, self.density_kg_per_m3, self.radius_m);
        let area = self.area();
        let inertia = std::f64::consts::PI * self.section_radius_m.powi(4) / 4.0;
        let w0 = match n {
            0 => (e / rho).sqrt() / a,
            1 => 0.0,
            _ => {
                let nf = n as f64;
                (e * inertia / (rho * area * a.powi(4))).sqrt() * nf * (nf * nf - 1.0) / (nf * nf + 1.0).sqrt()
            }
        };
        (w0 * w0 + self.foundation_radial_n_per_m2 / (rho * area)).sqrt()
    }

    /// Check each field; `field` names are the TOML keys.
    pub fn check(&self) -> Result<(), (String, String)> {
        for (name, v) in [
            ("radius_m", self.radius_m),
            ("youngs_modulus_pa", self.youngs_modulus_pa),
            ("density_kg_per_m3", self.density_kg_per_m3),
            ("section_radius_m", self.section_radius_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((name.into(), format!("must be a finite number > 0, got {v}")));
            }
        }
        if !(self.foundation_radial_n_per_m2.is_finite() && self.foundation_radial_n_per_m2 >= 0.0) {
            return Err(("foundation_radial_n_per_m2".into(), "must be a finite number ≥ 0".into()));
        }
        {
            use super::ranges::{check, DENSITY_KG_PER_M3, FOUNDATION_N_PER_M2, MIN_SECTION_M, RADIUS_M, YOUNGS_MODULUS_PA};
            check("radius_m", self.radius_m, RADIUS_M, "m")?;
            check("youngs_modulus_pa", self.youngs_modulus_pa, YOUNGS_MODULUS_PA, "Pa")?;
            check("density_kg_per_m3", self.density_kg_per_m3, DENSITY_KG_PER_M3, "kg/m³")?;
            check("section_radius_m", self.section_radius_m, (MIN_SECTION_M, self.radius_m), "m")?;
            check("foundation_radial_n_per_m2", self.foundation_radial_n_per_m2, FOUNDATION_N_PER_M2, "N/m²")?;
        }
        if !(8..=20000).contains(&self.nodes) {
            return Err(("nodes".into(), format!("must lie in 8..=20000, got {}", self.nodes)));
        }
        if 2 * self.max_wavenumber >= self.nodes {
            return Err((
                "max_wavenumber".into(),
                format!("must be below nodes/2 = {} (spectral resolution), got {}", self.nodes / 2, self.max_wavenumber),
            ));
        }
        Ok(())
    }
}

/// Build the analytic radial-ring modal base. Modes are sorted by frequency (stable in n).
pub fn build(name: &str, p: &RingAnalyticParams, damping: Damping) -> Result<ModalBase, ModalBaseError> {
    p.check().map_err(|(field, message)| ModalBaseError::Invalid {
        name: name.to_string(),
        message: format!("field '{field}': {message}"),
    })?;
    let nn = p.nodes;
    let a = p.radius_m;
    let dtheta = TWO_PI / nn as f64;
    let theta: Vec<f64> = (0..nn).map(|i| dtheta * i as f64).collect();
    let mline = p.density_kg_per_m3 * p.area() * a; // ρ A a, kg/rad
    // (n, is_sin) for every mode, then sort by ω.
    let mut list: Vec<(usize, bool)> = vec![(0, false)];
    for n in 1..=p.max_wavenumber {
        list.push((n, false));
        list.push((n, true));
    }
    list.sort_by(|x, y| p.omega(x.0).partial_cmp(&p.omega(y.0)).unwrap().then(x.cmp(y)));
    let m = list.len();
    let phi = Mat::from_fn(nn, m, |i, k| {
        let (n, is_sin) = list[k];
        if n == 0 {
            1.0 / (TWO_PI * mline).sqrt()
        } else {
            let arg = n as f64 * theta[i];
            (if is_sin { arg.sin() } else { arg.cos() }) / (std::f64::consts::PI * mline).sqrt()
        }
    });
    let omega: Vec<f64> = list.iter().map(|&(n, _)| p.omega(n)).collect();
    let nodes: Vec<[f64; 3]> = theta.iter().map(|t| [a * t.cos(), a * t.sin(), 0.0]).collect();
    let mass = CsrMatrix::from_triplets(nn, nn, (0..nn).map(|i| (i, i, mline * dtheta)).collect());
    let kr_node = p.foundation_radial_n_per_m2 * a * dtheta;
    let rim_reaction = (p.foundation_radial_n_per_m2 > 0.0).then(|| {
        Mat::from_fn(6, m, |row, k| match row {
            0 => (0..nn).map(|i| kr_node * phi[(i, k)] * theta[i].cos()).sum(),
            1 => (0..nn).map(|i| kr_node * phi[(i, k)] * theta[i].sin()).sum(),
            _ => 0.0,
        })
    });
    Ok(ModalBase {
        name: name.to_string(),
        description: format!(
            "analytic radial ring: a = {a} m, {nn} nodes, wave numbers 0..={}, {} modes to {:.0} Hz{}",
            p.max_wavenumber,
            m,
            crate::units::rad_per_s_to_hz(*omega.last().unwrap()),
            if p.foundation_radial_n_per_m2 > 0.0 {
                format!(", radial foundation k_r = {:e} N/m2", p.foundation_radial_n_per_m2)
            } else {
                String::new()
            }
        ),
        nodes_undeformed: nodes.clone(),
        nodes,
        dofs: (0..nn).map(|i| Dof { node: i, kind: DofKind::Radial }).collect(),
        lines: vec![CircLine { nodes: (0..nn).collect(), theta_rad: theta.clone() }],
        omega_rad_per_s: omega,
        phi,
        mass,
        stiffness: None,
        contact: theta.iter().enumerate().map(|(i, t)| ContactCandidate { node: i, normal: [t.cos(), t.sin(), 0.0] }).collect(),
        rim_reaction,
        rolling_radius_m: a,
        damping,
        prestress: None,
        fe_ground: None,
        prestress_spin_rad_per_s: 0.0,
    })
}
