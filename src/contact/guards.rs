//! Guards of the step: fixed points where a diverging or non-finite state is caught and
//! reported with the time and step, instead of being propagated (rapier's quarantine).
//!
//! 1. After the state update, the contact points' dynamic response must be finite and smaller
//!    than the tyre itself (a point's depth below the hub).
//! 2. The contact solve must converge (else: the time, the iterations and the residual).
//! 3. The hub wrench, and a moving hub's motion, must be finite.

use super::newton::NewtonStats;
use super::{ContactError, ContactPoints};

/// Guard 1: `r` (the patch response without the step's own force) against the points' depth.
/// `rim_y`: the rim's own height change where the hub moves (0 on a fixed hub), taken from
/// the vertical block, so that the check is on the tyre's deformation, not on the rim's rigid
/// motion (which may be large on a real road).
pub fn check_response(r: &[f64], rim_y: f64, points: &ContactPoints, t_s: f64, step: usize) -> Result<(), ContactError> {
    check_response_at(r, 0..r.len(), rim_y, points, t_s, step)
}

/// [`check_response`] on the entries `rows` of `r` alone (a reach's near points, whose
/// responses are this step's; the others are those of its last refresh, checked then).
pub fn check_response_at(r: &[f64], rows: impl IntoIterator<Item = usize>, rim_y: f64, points: &ContactPoints, t_s: f64, step: usize) -> Result<(), ContactError> {
    let nc = points.len();
    let deformation = |i: usize, v: f64| if i < nc { v - rim_y } else { v };
    match rows.into_iter().map(|i| (i, &r[i])).find(|(i, v)| !(deformation(*i, **v).abs() < points.y_m[*i % nc].abs())) {
        None => Ok(()),
        Some((i, v)) => {
            let point = i % nc;
            let value = deformation(i, *v);
            Err(if value.is_finite() {
                ContactError::Diverged { t_s, step, quantity: "contact-point displacement", point, value, limit: points.y_m[point].abs() }
            } else {
                ContactError::NonFinite { t_s, step, quantity: "contact-point displacement (modal state)" }
            })
        }
    }
}

/// Guard 2: a contact solve that did not converge, as the error to report.
pub fn check_solve(st: &NewtonStats, t_s: f64, step: usize) -> Result<(), ContactError> {
    if st.converged {
        Ok(())
    } else if !st.residual_n.is_finite() {
        Err(ContactError::NonFinite { t_s, step, quantity: "contact force" })
    } else {
        Err(ContactError::NoConvergence { t_s, step, iterations: st.iterations, residual_n: st.residual_n })
    }
}

/// Guard 3: the hub wrench.
pub fn check_wrench(w: &[f64; 6], t_s: f64, step: usize) -> Result<(), ContactError> {
    if w.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ContactError::NonFinite { t_s, step, quantity: "hub wrench (modal state)" })
    }
}

/// Guard 3 for a moving hub: its motion.
pub fn check_hub(h: &super::hub::HubSample, t_s: f64, step: usize) -> Result<(), ContactError> {
    if h.y_m.is_finite() && h.x_m.is_finite() && h.sprung_acc_m_per_s2.is_finite() {
        Ok(())
    } else {
        Err(ContactError::NonFinite { t_s, step, quantity: "hub motion (coupled tyre-and-hub state)" })
    }
}
