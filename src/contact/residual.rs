//! Residual flexibility of the contact patch (DESIGN.md §3): the truncated modes respond
//! quasi-statically, so their static compliance at the contact points,
//! `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ` (from the model's stiffness matrix, by sparse Cholesky),
//! is added to the step's instantaneous compliance, `u = (h₀ + G_res) F + r`, and the static
//! rim reaction of that residual deformation to the rim-reaction wrench.

use crate::scenario::params::Scenario;
use super::{ContactError, ContactPoints};
use crate::modal_base::ModalBase;
use crate::Error;

/// The truncated modes' quasi-static part at the contact points (DESIGN.md §3): compliance
/// `G_res = E K⁻¹ Eᵀ − Φ_E V⁻¹ Φ_Eᵀ` added to the instantaneous compliance, and the static rim
/// reaction of that residual deformation added to the rim-reaction wrench.
#[derive(Debug, Clone)]
pub struct ResidualFlexibility {
    /// `G_res`, Nc × Nc, m/N.
    pub g: faer::Mat<f64>,
    /// Per point, the e1 wrench on the hub `[fx, fy, fz, mx, my, mz]` per newton of its contact
    /// force carried by the residual: `t_i − R V⁻¹ c_i` (`t_i` the rigid-body load of a unit
    /// +y force at the point, `R V⁻¹ c_i` what the kept modes' static rim reactions carry of it).
    /// Empty when the model has no rim reactions.
    pub rim_per_n: Vec<[f64; 6]>,
    /// Largest fraction of a point's static compliance the kept modes miss, `G_res,ii / (E K⁻¹ Eᵀ)_ii`.
    pub worst_missing_fraction: f64,
    /// Wall times: factorisation of K and the Nc columns of K⁻¹ Eᵀ, s.
    pub factor_s: f64,
    pub columns_s: f64,
}

/// Residual flexibility of the patch from the model's stiffness matrix (sparse Cholesky).
pub(super) fn residual_for(sc: &Scenario, base: &ModalBase, points: &ContactPoints) -> Result<ResidualFlexibility, Error> {
    let name = "contact.residual_flexibility";
    if base.stiffness.is_none() {
        return Err(field(
            sc,
            name,
            format!("model '{}' has no stiffness matrix (a CalculiX import or an FE ring has one): residual flexibility needs K", base.name),
        ));
    }
    let rows: Vec<Vec<(usize, f64)>> = points.dofs.iter().map(|&d| vec![d]).collect();
    let r = crate::modal_base::residual::residual_flexibility(base, &rows, crate::modal_base::residual::Solver::Cholesky)
        .map_err(|e| field(sc, name, e.to_string()))?;
    let nc = points.len();
    let worst = (0..nc).map(|i| r.residual[(i, i)] / r.full[(i, i)]).fold(0.0, f64::max);
    // Static rim reaction of the residual: the whole static load of a unit force F e_y at
    // r_i is carried to the hub (force e_y, moment r_i × e_y = (−z_i, 0, x_i)); the kept
    // modes carry Σ_k R_k c_ik / ω_k² of it; the residual deformation carries the rest.
    let rim_per_n = match &base.rim_reaction {
        Some(rr) => (0..nc)
            .map(|i| {
                let t = [0.0, 1.0, 0.0, -points.z_m[i], 0.0, points.x_m[i]];
                let mut w = [0.0; 6];
                for (c, wc) in w.iter_mut().enumerate() {
                    let modal: f64 = (0..base.n_modes())
                        .map(|k| {
                            let w2 = base.omega_rad_per_s[k].powi(2);
                            if w2 > 0.0 {
                                rr[(c, k)] * points.rows[(i, k)] / w2
                            } else {
                                0.0
                            }
                        })
                        .sum();
                    *wc = t[c] - modal;
                }
                w
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(ResidualFlexibility { g: r.residual, rim_per_n, worst_missing_fraction: worst, factor_s: r.factor_s, columns_s: r.columns_s })
}

fn field(sc: &Scenario, name: &str, message: String) -> Error {
    Error::Contact(ContactError::field(&sc.source, name, message))
}
