//! Does the set of contact points cut the contact patch? When the outermost points (the first
//! or last circumferential position of the window, or of an exact patch) carry force, the patch
//! would have extended beyond them: the penalty forces are then too few and too large, with no
//! sign of it in the outputs (a narrow window, e.g. `contact.window_deg = 10`, can put every
//! one of its points in contact). The static state is checked before a run (refused), and each
//! step after it (a warning with the first time it happened).

use super::ContactPoints;

/// Where the points in contact reach the edge of the set: `(in contact, total)`, or `None`
/// when neither outermost circumferential position carries force.
pub fn reaches_edge(points: &ContactPoints, forces_n: &[f64]) -> Option<(usize, usize)> {
    let n = points.len();
    if n == 0 || forces_n.len() != n {
        return None;
    }
    let (x0, x1) = (points.x_m[0], points.x_m[n - 1]);
    let tol = 1e-9 * (x1 - x0).abs().max(1e-3);
    let edge = (0..n).any(|i| forces_n[i] > 0.0 && ((points.x_m[i] - x0).abs() <= tol || (points.x_m[i] - x1).abs() <= tol));
    edge.then(|| (forces_n.iter().filter(|f| **f > 0.0).count(), n))
}

/// The first step (1-based, as in the records) whose forces reach the edge, over a run's
/// `forces` (steps × points, row-major).
pub fn first_step_at_edge(points: &ContactPoints, forces: &[f64]) -> Option<(usize, usize, usize)> {
    let n = points.len();
    if n == 0 {
        return None;
    }
    forces.chunks_exact(n).enumerate().find_map(|(k, f)| reaches_edge(points, f).map(|(c, t)| (k + 1, c, t)))
}

/// Refuse a prepared run whose static contact patch reaches the edge of its points, naming
/// `contact.window_deg` (or `contact.patch`).
pub fn check_static(sim: &super::simulate::Simulation) -> Result<(), super::ContactError> {
    let Some((c, t)) = reaches_edge(&sim.points, &sim.statics.forces_n) else { return Ok(()) };
    let sc = &sim.scenario;
    let (field, what) = match sc.contact.patch {
        Some([a, b]) => ("contact.patch", format!("[{a}, {b}]: the static contact patch reaches its first or last circumferential position ({c} of {t} points in contact): the patch is cut; choose more circumferential points")),
        None => (
            "contact.window_deg",
            format!("{}°: the static contact patch reaches the edge of the window ({c} of {t} points in contact): the window cuts the patch; widen contact.window_deg", sc.contact.window_deg),
        ),
    };
    Err(super::ContactError::field(&sc.source, field, what))
}
