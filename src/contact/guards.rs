//! Guards of the step: fixed points where a diverging or non-finite state is caught and
//! reported with the time and step, instead of being propagated (rapier's quarantine).
//!
//! 1. After the state update, the contact points' dynamic response must be finite and smaller
//!    than the tyre itself (a point's depth below the hub).
//! 2. The contact solve must converge (else: the time, the iterations and the residual).
//! 3. The hub wrench must be finite.

use super::newton::NewtonStats;
use super::{ContactError, ContactPoints};

/// Guard 1: `r` (the patch response without the step's own force) against the points' depth.
pub fn check_response(r: &[f64], points: &ContactPoints, t_s: f64, step: usize) -> Result<(), ContactError> {
    match r.iter().enumerate().find(|(i, v)| !(v.abs() < points.y_m[*i % points.len()].abs())) {
        None => Ok(()),
        Some((i, v)) => {
            let point = i % points.len();
            Err(if v.is_finite() {
                ContactError::Diverged { t_s, step, quantity: "contact-point displacement", point, value: *v, limit: points.y_m[point].abs() }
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
