//! Probes: what a receptance row or column measures.
//!
//! A probe is a unit direction `d` at a node, written as weights on the node's DOFs, so that
//! the probe's mode-shape row is `φ_p = Σ_i w_i Φ[row_i, :]`. For Cartesian DOFs
//! (`Ux`, `Uy`, `Uz`) the weights are `d`'s components; for a scalar `Radial` DOF (the analytic
//! ring) the weight is `d · e_r`, the projection of the radial motion on `d`. Directions at a
//! node of the undeformed revolve with in-plane angle θ = atan2(y, x):
//! radial `e_r = (cos θ, sin θ, 0)`, tangential `e_t = (−sin θ, cos θ, 0)` (increasing θ),
//! lateral `z`. Excitation and response use the same probe, so `H_pq` is the displacement
//! along probe p per unit force along probe q.

use super::FrequencyError;
use crate::modal_base::{DofKind, ModalBase};
use faer::Mat;

/// A named direction at a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Radial,
    Tangential,
    Lateral,
    X,
    Y,
    Z,
}

impl Direction {
    /// Parse `radial`, `tangential`, `lateral`, `x`, `y`, `z` (also `r`, `t`).
    pub fn parse(s: &str) -> Option<Direction> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "radial" | "r" => Direction::Radial,
            "tangential" | "t" => Direction::Tangential,
            "lateral" => Direction::Lateral,
            "x" => Direction::X,
            "y" => Direction::Y,
            "z" => Direction::Z,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Radial => "radial",
            Direction::Tangential => "tangential",
            Direction::Lateral => "lateral",
            Direction::X => "x",
            Direction::Y => "y",
            Direction::Z => "z",
        }
    }

    /// The unit vector of this direction at `node` (e1 components).
    pub fn unit_vector(self, base: &ModalBase, node: usize) -> [f64; 3] {
        let theta = base.node_theta(node);
        match self {
            Direction::Radial => [theta.cos(), theta.sin(), 0.0],
            Direction::Tangential => [-theta.sin(), theta.cos(), 0.0],
            Direction::Lateral | Direction::Z => [0.0, 0.0, 1.0],
            Direction::X => [1.0, 0.0, 0.0],
            Direction::Y => [0.0, 1.0, 0.0],
        }
    }
}

/// One response or excitation probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub node: usize,
    /// Short label for tables (`radial`, `x`, `dof:Ux`, `normal`, …).
    pub label: String,
    /// (row of Φ, weight).
    pub weights: Vec<(usize, f64)>,
}

impl Probe {
    /// The unit vector `d` (e1) at `node` as a probe.
    pub fn vector(base: &ModalBase, node: usize, d: [f64; 3], label: &str) -> Result<Probe, FrequencyError> {
        if node >= base.nodes.len() {
            return Err(FrequencyError::Probe {
                node,
                message: format!("out of range: the model has {} nodes (0..{})", base.nodes.len(), base.nodes.len()),
            });
        }
        let map = base.dof_map();
        let row = |k: DofKind| map[node][k.code() as usize];
        let mut weights = Vec::new();
        for (k, c) in [(DofKind::Ux, d[0]), (DofKind::Uy, d[1]), (DofKind::Uz, d[2])] {
            if let Some(r) = row(k) {
                if c != 0.0 {
                    weights.push((r, c));
                }
            }
        }
        if let Some(r) = row(DofKind::Radial) {
            let th = base.node_theta(node);
            let w = d[0] * th.cos() + d[1] * th.sin();
            if w.abs() > 1e-12 {
                weights.push((r, w));
            }
        }
        if weights.is_empty() {
            return Err(FrequencyError::Probe {
                node,
                message: format!("no degree of freedom of this node moves along {label} ({:?})", d),
            });
        }
        Ok(Probe { node, label: label.to_string(), weights })
    }

    /// A named direction at `node`.
    pub fn along(base: &ModalBase, node: usize, dir: Direction) -> Result<Probe, FrequencyError> {
        if node >= base.nodes.len() {
            return Probe::vector(base, node, [0.0; 3], dir.as_str());
        }
        Probe::vector(base, node, dir.unit_vector(base, node), dir.as_str())
    }

    /// Every node of the base's first circumferential line, along `dir` (`--respond all`).
    pub fn around_first_line(base: &ModalBase, dir: Direction) -> Result<Vec<(Probe, Direction)>, String> {
        let line = base.lines.first().ok_or_else(|| "the model has no circumferential line".to_string())?;
        line.nodes
            .iter()
            .map(|&n| Probe::along(base, n, dir).map(|p| (p, dir)))
            .collect::<Result<_, _>>()
            .map_err(|e| format!("--respond all: {e}"))
    }

    /// A single DOF (row of Φ).
    pub fn dof(base: &ModalBase, row: usize) -> Result<Probe, FrequencyError> {
        let d = base.dofs.get(row).ok_or_else(|| FrequencyError::Invalid(format!("DOF {row} out of range (0..{})", base.n_dofs())))?;
        Ok(Probe { node: d.node, label: format!("dof:{:?}", d.kind), weights: vec![(row, 1.0)] })
    }
}

/// The probes' mode-shape rows, `np × m`.
pub fn probe_rows(base: &ModalBase, probes: &[Probe]) -> Mat<f64> {
    let m = base.n_modes();
    Mat::from_fn(probes.len(), m, |p, k| probes[p].weights.iter().map(|&(r, w)| w * base.phi[(r, k)]).sum())
}

/// The contact point's node: the contact candidate whose outward normal points most nearly
/// down (−y), i.e. θ = −π/2 on a ring. Falls back to the lowest node.
pub fn contact_node(base: &ModalBase) -> usize {
    if let Some(c) = base.contact.iter().min_by(|a, b| a.normal[1].total_cmp(&b.normal[1])) {
        return c.node;
    }
    (0..base.nodes.len()).min_by(|&a, &b| base.nodes[a][1].total_cmp(&base.nodes[b][1])).unwrap_or(0)
}

/// Angle of a node from the contact point, degrees, positive downstream, in (−180, 180].
pub fn angle_from_contact_deg(base: &ModalBase, node: usize, contact: usize, omega: f64) -> f64 {
    let th = |n: usize| base.node_theta(n);
    let d = (th(node) - th(contact) + std::f64::consts::PI).rem_euclid(crate::units::TWO_PI) - std::f64::consts::PI;
    let d = d * crate::frequency::dispersion::downstream_sign(omega) as f64;
    let deg = d.to_degrees();
    if deg <= -180.0 + 1e-9 {
        180.0
    } else {
        deg
    }
}

/// Parse a `NODE:DIR` probe (DIR: radial, tangential, lateral, x, y, z) on `base`; `flag`
/// names the option in the message (`--excite '1:q': unknown direction 'q' …`).
pub fn parse_probe_spec(base: &ModalBase, flag: &str, s: &str) -> Result<(Probe, Direction), String> {
    let (node, dir) = s.split_once(':').ok_or_else(|| format!("{flag} '{s}': expected NODE:DIR, e.g. 150:radial"))?;
    let node: usize = node.trim().parse().map_err(|_| format!("{flag} '{s}': node '{node}' is not a whole number ≥ 0"))?;
    let dir = Direction::parse(dir).ok_or_else(|| format!("{flag} '{s}': unknown direction '{dir}' (expected radial, tangential, lateral, x, y or z)"))?;
    if node >= base.nodes.len() {
        return Err(format!("{flag} '{s}': node {node} out of range (the model has nodes 0..{})", base.nodes.len()));
    }
    let p = Probe::along(base, node, dir).map_err(|e| format!("{flag} '{s}': {e}"))?;
    Ok((p, dir))
}
