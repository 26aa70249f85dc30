//! P₁ = ΦᵀMGΦ and S₂ = −(GΦ)ᵀM(GΦ), once per modal base (DESIGN.md §4), and the damping
//! operator P_d = ΦᵀM(Ĵ + G)Φ of the co-rotating (body-frame) rate.
//!
//! Inertia sees the fixed-frame rate (∂/∂t + ΩG)u; constitutive damping sees the material's
//! rate of deformation, which in fixed Cartesian components is the co-rotating derivative
//! (∂/∂t + Ω(Ĵ + G))u (Ĵ u = (u_y, −u_x, 0) per node): a belt shifted uniformly by d relative
//! to the rim has (∂/∂t + ΩG)u = 0 but (∂/∂t + Ω(Ĵ + G))u = ΩĴu ≠ 0, and every foundation
//! spring is strained cyclically. So the damping product of Eq. 25 is Ω D_mod P_d, not
//! Ω D_mod P₁. With the paper's formulation P₁ already is P_d.

use super::derivative::{derivative_matrix, DerivativeMethod};
use super::RotationError;
use crate::linalg::frobenius;
use crate::modal_base::{DofKind, ModalBase};
use faer::Mat;

/// Which Eulerian derivative the rotating model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// `G = ∂/∂θ` of fixed-frame Cartesian components: inertially consistent (the ALE
    /// rolling-tyre formulations agree). Default.
    #[default]
    Inertial,
    /// The paper's `G_paper = Ĵ + ∂/∂θ` (Eqs. 23–24): drops Coriolis and centrifugal terms.
    Paper,
}

impl Formulation {
    pub fn as_str(self) -> &'static str {
        match self {
            Formulation::Inertial => "inertial",
            Formulation::Paper => "paper",
        }
    }
}

/// How far the discrete operators are from their exact symmetries.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OperatorDiagnostics {
    /// ‖sym(ΦᵀMGΦ)‖_F / ‖ΦᵀMGΦ‖_F before skew-symmetrisation (0 for an exact discretisation).
    pub p1_skew_defect: f64,
    /// ‖ΦᵀMG²Φ − (−(GΦ)ᵀM(GΦ))‖_F / ‖S₂‖_F: how far the two forms of S₂ are apart.
    pub s2_forms_gap: f64,
    /// ‖S₂ − S₂ᵀ‖_F / ‖S₂‖_F of the form used (round-off).
    pub s2_asymmetry: f64,
    /// Largest eigenvalue of S₂ relative to its spectral scale (≤ 0 up to round-off).
    pub s2_max_eigenvalue_rel: f64,
}

/// The speed-independent rotation operators of a modal base.
#[derive(Debug, Clone)]
pub struct RotationOperators {
    pub formulation: Formulation,
    /// Gyroscopic operator P₁ (m × m, skew), so that P(Ω) = Ω P₁.
    pub P1: Mat<f64>,
    /// Rotational stiffness operator S₂ (m × m, symmetric, ≤ 0), so that S(Ω) = Ω² S₂.
    pub S2: Mat<f64>,
    /// Damping operator P_d = skew(ΦᵀM(Ĵ + G)Φ) (m × m): the co-rotating rate's projection,
    /// so that the material rate of `u = Φη` is `Φ(η̇ + Ω P_d η)`. Equal to `P1` for `Paper`.
    pub P_d: Mat<f64>,
    /// G Φ (ndof × m): the shapes' circumferential derivatives (plus Ĵ for `Paper`).
    pub G_phi: Mat<f64>,
    pub diagnostics: OperatorDiagnostics,
}

/// Apply G (per line, per DOF kind) to the columns of `x` (ndof × m).
pub fn apply_g(
    base: &ModalBase,
    x: &Mat<f64>,
    formulation: Formulation,
    derivs: &[Mat<f64>],
) -> Mat<f64> {
    let map = base.dof_map();
    let (nd, m) = (x.nrows(), x.ncols());
    let mut out = Mat::<f64>::zeros(nd, m);
    for (li, line) in base.lines.iter().enumerate() {
        let d = &derivs[li];
        let nl = line.nodes.len();
        for kind in DofKind::ALL {
            let rows: Vec<Option<usize>> = line.nodes.iter().map(|&n| map[n][kind.code() as usize]).collect();
            if rows.iter().all(|r| r.is_none()) {
                continue;
            }
            // Gather this kind's values along the line (0 where a node lacks the DOF), one
            // product with the derivative matrix for all columns, scatter back.
            let gathered = Mat::<f64>::from_fn(nl, m, |l, col| rows[l].map(|r| x[(r, col)]).unwrap_or(0.0));
            let mut derived = Mat::<f64>::zeros(nl, m);
            faer::linalg::matmul::matmul(derived.as_mut(), faer::Accum::Replace, d.as_ref(), gathered.as_ref(), 1.0, faer::Par::Seq);
            for (j, r) in rows.iter().enumerate() {
                if let Some(r) = *r {
                    for col in 0..m {
                        out[(r, col)] = derived[(j, col)];
                    }
                }
            }
        }
    }
    if formulation == Formulation::Paper {
        add_j(base, x, &mut out);
    }
    out
}

/// `out += Ĵ x`: Ĵ u = (u_y, −u_x, 0) on each node's displacement and rotation vectors
/// (radial scalar DOFs are not Cartesian components: Ĵ does not act on them).
pub fn add_j(base: &ModalBase, x: &Mat<f64>, out: &mut Mat<f64>) {
    let m = x.ncols();
    for node in base.dof_map().iter() {
        for (a, b) in [(DofKind::Ux, DofKind::Uy), (DofKind::Rx, DofKind::Ry)] {
            if let (Some(ra), Some(rb)) = (node[a.code() as usize], node[b.code() as usize]) {
                for col in 0..m {
                    out[(ra, col)] += x[(rb, col)];
                    out[(rb, col)] -= x[(ra, col)];
                }
            }
        }
    }
}

impl RotationOperators {
    /// Build P₁ and S₂ for `base`.
    pub fn new(base: &ModalBase, formulation: Formulation, method: DerivativeMethod) -> Result<Self, RotationError> {
        if base.lines.is_empty() {
            return Err(RotationError::Invalid(format!(
                "modal base '{}' has no circumferential lines: rotation needs them",
                base.name
            )));
        }
        let derivs: Vec<Mat<f64>> = base
            .lines
            .iter()
            .enumerate()
            .map(|(li, l)| {
                derivative_matrix(&l.theta_rad, method).map_err(|message| RotationError::Line {
                    name: base.name.clone(),
                    line: li,
                    message,
                })
            })
            .collect::<Result<_, _>>()?;
        let phi = &base.phi;
        let g_phi = apply_g(base, phi, formulation, &derivs);
        let m_g_phi = base.mass.mul_mat(g_phi.as_ref());
        let p_raw = phi.transpose() * &m_g_phi;
        let m = phi.ncols();
        let p1 = Mat::from_fn(m, m, |i, j| 0.5 * (p_raw[(i, j)] - p_raw[(j, i)]));
        let p_sym = Mat::from_fn(m, m, |i, j| 0.5 * (p_raw[(i, j)] + p_raw[(j, i)]));
        let s2_raw = -(g_phi.transpose() * &m_g_phi);
        let s2_asym = Mat::from_fn(m, m, |i, j| s2_raw[(i, j)] - s2_raw[(j, i)]);
        let s2 = Mat::from_fn(m, m, |i, j| 0.5 * (s2_raw[(i, j)] + s2_raw[(j, i)]));
        // The other form: ΦᵀM G² Φ.
        let g2_phi = apply_g(base, &g_phi, formulation, &derivs);
        let s2_alt = phi.transpose() * base.mass.mul_mat(g2_phi.as_ref());
        let s2_norm = frobenius(s2.as_ref()).max(f64::MIN_POSITIVE);
        let gap = frobenius((&s2_alt - &s2).as_ref()) / s2_norm;
        let s2_max = crate::linalg::symmetric_eigen(s2.as_ref())
            .map(|(v, _)| {
                let scale = v.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(f64::MIN_POSITIVE);
                v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) / scale
            })
            .unwrap_or(f64::NAN);
        let diagnostics = OperatorDiagnostics {
            p1_skew_defect: frobenius(p_sym.as_ref()) / frobenius(p_raw.as_ref()).max(f64::MIN_POSITIVE),
            s2_forms_gap: gap,
            s2_asymmetry: frobenius(s2_asym.as_ref()) / s2_norm,
            s2_max_eigenvalue_rel: s2_max,
        };
        let p_d = match formulation {
            Formulation::Paper => p1.clone(),
            Formulation::Inertial => {
                let mut j_phi = Mat::<f64>::zeros(phi.nrows(), m);
                add_j(base, phi, &mut j_phi);
                let pj = phi.transpose() * base.mass.mul_mat(j_phi.as_ref());
                Mat::from_fn(m, m, |i, j| p1[(i, j)] + 0.5 * (pj[(i, j)] - pj[(j, i)]))
            }
        };
        Ok(RotationOperators { formulation, P1: p1, S2: s2, P_d: p_d, G_phi: g_phi, diagnostics })
    }
}
