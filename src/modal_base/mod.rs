//! Modal bases, the first stage of the pipeline (**modal_base** ► rotation ► frequency ►
//! contact ► output): what every source of modes provides (DESIGN.md §3), the non-rotating
//! tyre's `K φ_k = ω_k² M φ_k` solved or imported.
//!
//! A [`ModalBase`] holds the *deformed, non-rotating* tyre's geometry in the model frame e1,
//! a DOF map, the circumferential lines with each node's material angle θ, `m`
//! mass-normalised modes `Φ` (`ΦᵀMΦ = I`) with their angular frequencies `ω_k`
//! (`V = diag(ω_k²)`), the sparse mass matrix `M`, tread-surface contact candidates with
//! outward normals, and — where the source knows them — the rim reactions per mode `R`
//! (6 × m, DESIGN.md §8).
//!
//! Sources: [`ring_analytic`] (radial-only modes of paper Sec. 4.1), [`ring_fe`] (the paper's
//! 200-element FE ring, free or on an elastic foundation). The on-disk format is [`mod@format`]:
//! an NPZ archive that numpy reads without this project.

pub mod calculix;
mod classify;
pub mod format;
mod model_file;
pub mod ranges;
pub mod residual;
pub mod ring_analytic;
mod ring_cyclic;
pub mod ring_fe;
mod sparse;

pub use classify::{classify_all, classify_mode, line_spectrum, ModeClass, ModeType};
pub use model_file::{
    foundation_ring_damping, load_model, load_model_file, parse_model_file, ModelSpec, RingSpec, BUILTIN_MODELS,
    TORUS_COARSE_COMMANDS,
};
pub use sparse::CsrMatrix;

use faer::Mat;
use std::path::PathBuf;

/// Errors of the modal-base stage.
#[derive(Debug, thiserror::Error)]
pub enum ModalBaseError {
    #[error("unknown model '{name}': expected one of {allowed}, a .toml model file or a saved .npz modal base")]
    UnknownModel { name: String, allowed: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    ModelFile { path: PathBuf, message: String },
    #[error("{path}: field '{field}': {message}")]
    ModelField { path: PathBuf, field: String, message: String },
    #[error("{path}: not a rolltyre modal base: {message}")]
    Format { path: PathBuf, message: String },
    #[error("modal base '{name}': {message}")]
    Invalid { name: String, message: String },
    #[error("modal base '{name}': mode {mode} is not mass-normalised: φᵀMφ = {value:.9} (expected 1 within {tol:e})")]
    NotMassNormalised { name: String, mode: usize, value: f64, tol: f64 },
    #[error(transparent)]
    Calculix(#[from] calculix::CalculixError),
    #[error("eigen-solve of the {what} failed: {source}")]
    Eigen { what: String, source: crate::linalg::LinalgError },
}

impl ModalBaseError {
    /// True for numerical failures (exit code 1), false for bad input (exit code 2).
    pub fn is_numerical(&self) -> bool {
        match self {
            ModalBaseError::Eigen { .. } => true,
            ModalBaseError::Calculix(e) => e.is_numerical(),
            _ => false,
        }
    }
}

/// What a degree of freedom measures, in the model frame e1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DofKind {
    /// Displacement along x (forward).
    Ux,
    /// Displacement along y (up).
    Uy,
    /// Displacement along z (axle, right).
    Uz,
    /// Rotation about x.
    Rx,
    /// Rotation about y.
    Ry,
    /// Rotation about z.
    Rz,
    /// Radial displacement as one scalar field (paper Sec. 4.1 analytic modes): outward along
    /// the node's in-plane radius. Not a Cartesian component, so `Ĵ` does not act on it.
    Radial,
}

impl DofKind {
    /// Integer code used by the on-disk format.
    pub fn code(self) -> i64 {
        match self {
            DofKind::Ux => 0,
            DofKind::Uy => 1,
            DofKind::Uz => 2,
            DofKind::Rx => 3,
            DofKind::Ry => 4,
            DofKind::Rz => 5,
            DofKind::Radial => 6,
        }
    }
    /// Inverse of [`DofKind::code`].
    pub fn from_code(code: i64) -> Option<DofKind> {
        Some(match code {
            0 => DofKind::Ux,
            1 => DofKind::Uy,
            2 => DofKind::Uz,
            3 => DofKind::Rx,
            4 => DofKind::Ry,
            5 => DofKind::Rz,
            6 => DofKind::Radial,
            _ => return None,
        })
    }
    /// All kinds, in code order.
    pub const ALL: [DofKind; 7] =
        [DofKind::Ux, DofKind::Uy, DofKind::Uz, DofKind::Rx, DofKind::Ry, DofKind::Rz, DofKind::Radial];
}

/// One degree of freedom: a node and what it measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dof {
    pub node: usize,
    pub kind: DofKind,
}

/// A circumferential line: nodes in order of increasing material angle θ ∈ [0, 2π), closing
/// on itself. For a mesh made by revolving a cross-section, one line per section node.
#[derive(Debug, Clone, PartialEq)]
pub struct CircLine {
    pub nodes: Vec<usize>,
    /// Material angle of each node in the undeformed revolve, rad, strictly increasing.
    pub theta_rad: Vec<f64>,
}

/// A tread-surface node that may touch the road, with its outward unit normal (e1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactCandidate {
    pub node: usize,
    pub normal: [f64; 3],
}

/// Modal damping of the rolling model (enters `D_mod`, DESIGN.md §4).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Damping {
    /// No damping.
    None,
    /// The same modal damping ratio ζ for every mode: `D_kk = 2 ζ ω_k`.
    Modal { ratio: f64 },
    /// Rayleigh damping `C = α M + β K`: `D_kk = α + β ω_k²` (α in 1/s, β in s).
    Rayleigh { alpha_per_s: f64, beta_s: f64 },
}

impl Damping {
    /// Diagonal of `D_mod` for the given angular frequencies (rad/s), 1/s.
    pub fn diagonal(&self, omega_rad_per_s: &[f64]) -> Vec<f64> {
        omega_rad_per_s
            .iter()
            .map(|&w| match *self {
                Damping::None => 0.0,
                Damping::Modal { ratio } => 2.0 * ratio * w,
                Damping::Rayleigh { alpha_per_s, beta_s } => alpha_per_s + beta_s * w * w,
            })
            .collect()
    }

    /// Every coefficient finite and ≥ 0 (negative damping feeds energy in: a growing,
    /// unphysical response). `Err((field, message))`, the field relative to the damping table.
    /// Model files, scenarios and `--damping` all check through this one rule.
    pub fn check(&self) -> Result<(), (String, String)> {
        let check = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err((name.to_string(), format!("must be a finite number ≥ 0, got {v}")))
            }
        };
        match *self {
            Damping::None => Ok(()),
            Damping::Modal { ratio } => check("ratio", ratio),
            Damping::Rayleigh { alpha_per_s, beta_s } => {
                check("alpha_per_s", alpha_per_s)?;
                check("beta_s", beta_s)
            }
        }
    }

    /// Parse the command-line form: `none`, `modal:ZETA`, `rayleigh:ALPHA[,BETA]`.
    pub fn parse_cli(s: &str) -> Result<Damping, String> {
        let bad = || {
            format!("--damping '{s}': expected none, modal:ZETA or rayleigh:ALPHA_PER_S[,BETA_S]")
        };
        let num = |t: &str| -> Result<f64, String> {
            let v: f64 = t.trim().parse().map_err(|_| bad())?;
            if !v.is_finite() || v < 0.0 {
                return Err(format!("--damping '{s}': '{t}' must be a finite number ≥ 0"));
            }
            Ok(v)
        };
        if s == "none" {
            return Ok(Damping::None);
        }
        let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
        match kind {
            "modal" => Ok(Damping::Modal { ratio: num(rest)? }),
            "rayleigh" => {
                let mut it = rest.split(',');
                let alpha = num(it.next().ok_or_else(bad)?)?;
                let beta = match it.next() {
                    Some(t) => num(t)?,
                    None => 0.0,
                };
                if it.next().is_some() {
                    return Err(bad());
                }
                Ok(Damping::Rayleigh { alpha_per_s: alpha, beta_s: beta })
            }
            _ => Err(bad()),
        }
    }
}

/// Centrifugal prestress of the steadily spinning tyre, per Ω² (DESIGN.md §4): the spinning
/// state is the static state plus `Ω² growth`, carrying the hoop tension `Ω² N₁`; its geometric
/// stiffness `Ω² K_G1` is part of K(Ω). Built-in FE rings compute it; other bases carry none
/// (a CalculiX base holds the prestress of one spin in its modes instead:
/// [`ModalBase::prestress_spin_rad_per_s`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SpinPrestress {
    /// `Φᵀ K_G1 Φ`, m × m, s²·(1/s²) = 1 per (rad/s)²: the modal geometric stiffness per Ω².
    pub kg1: Mat<f64>,
    /// Rim reactions of the geometric stiffness per Ω² (6 × m, as [`ModalBase::rim_reaction`]):
    /// the pre-tensioned foundation springs' share of `K_G1 Φ`.
    pub rim_kg1: Mat<f64>,
    /// Steady displacement of every DOF per Ω², m·s² (the radius growth).
    pub growth: Vec<f64>,
    /// Hoop tension per Ω², N·s².
    pub hoop_tension_per_rad2: f64,
    /// Share c of the centrifugal load carried by the hoop, `(EA/a²)/(EA/a² + k_r)`.
    pub hoop_share: f64,
}

/// The FE ground contact of a loaded base (a CalculiX run with the ground step): the tyre's
/// static state already carries this force, so rolling it from zero contact force at that
/// geometry would load it twice.
#[derive(Debug, Clone, PartialEq)]
pub struct FeGround {
    /// Total force of the ground on the tyre, e1, N (the ground block's support reactions).
    pub force_n: [f64; 3],
    /// Height of the ground's top in e1, m (the lowest deformed contact node: within ccx's
    /// penalty overclosure of it).
    pub ground_y_m: f64,
    /// The ground's force on each tyre node it touches, `(node index, force along +y in N)`,
    /// from ccx's contact springs (twice the spring energy over the overclosure). Its sum
    /// equals `force_n[1]` within ccx's equilibrium tolerance. Empty for bases imported
    /// before the node forces were kept.
    pub node_forces: Vec<(usize, f64)>,
}

/// The modal base of the deformed, non-rotating tyre.
#[derive(Debug, Clone)]
pub struct ModalBase {
    /// Short name (`ring-fe-foundation`, a file stem, …).
    pub name: String,
    /// One line a person can read: source, parameters, mesh.
    pub description: String,
    /// Node coordinates in e1, m: the statically deformed geometry.
    pub nodes: Vec<[f64; 3]>,
    /// Node coordinates of the undeformed revolve, m (equal to `nodes` for an unloaded ring).
    pub nodes_undeformed: Vec<[f64; 3]>,
    /// Degrees of freedom, the rows of `phi`.
    pub dofs: Vec<Dof>,
    /// Circumferential lines (streamlines of steady rolling).
    pub lines: Vec<CircLine>,
    /// Natural angular frequencies ω_k of the non-rotating tyre, rad/s, non-decreasing.
    pub omega_rad_per_s: Vec<f64>,
    /// Mass-normalised mode shapes, ndof × m.
    pub phi: Mat<f64>,
    /// Mass matrix over `dofs`, ndof × ndof.
    pub mass: CsrMatrix,
    /// Stiffness matrix over `dofs`, where the source has it (residual flexibility).
    pub stiffness: Option<CsrMatrix>,
    /// Tread-surface contact candidates.
    pub contact: Vec<ContactCandidate>,
    /// Rim reactions per unit modal coordinate, 6 × m: force (N) and moment about the hub
    /// centre (N·m) that the tyre exerts on the rim, e1 components `[fx, fy, fz, mx, my, mz]`.
    pub rim_reaction: Option<Mat<f64>>,
    /// Rolling radius, m (v = |Ω| r).
    pub rolling_radius_m: f64,
    /// Default damping that comes with the model.
    pub damping: Damping,
    /// Centrifugal prestress per Ω², where the source computes it (built-in FE rings).
    pub prestress: Option<SpinPrestress>,
    /// The FE ground contact, for a base imported from a run with ground contact.
    pub fe_ground: Option<FeGround>,
    /// |Ω| (rad/s) whose centrifugal prestress the modes already hold: a CalculiX base made
    /// with `fe torus --spin-rad-per-s` (its static step spins the tyre, so `omega_rad_per_s`
    /// and Φ carry that speed's stress stiffening and growth, not its spin softening). 0 for
    /// every other base; runs at another speed are warned about ([`ModalBase::spin_mismatch`]).
    pub prestress_spin_rad_per_s: f64,
}

/// A contact candidate's outward normal against the geometry: finite, of unit length (within
/// 1e-6), and facing away from the axle — its component along the in-plane radial direction
/// of the node, `n · (x, y)/|(x, y)|`, is not negative (a tread faces outwards; a normal that
/// points inwards would make the top of the tyre the contact patch). Sidewall nodes at the
/// widest point of the section have a lateral normal (component 0) and pass.
pub fn check_normal(node: &[f64; 3], n: &[f64; 3]) -> Result<(), String> {
    if !n.iter().all(|v| v.is_finite()) {
        return Err("is not finite".into());
    }
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if (len - 1.0).abs() > 1e-6 {
        return Err(format!("has length {len}, expected a unit vector"));
    }
    let r = (node[0] * node[0] + node[1] * node[1]).sqrt();
    if r > 0.0 {
        let outward = (n[0] * node[0] + n[1] * node[1]) / r;
        if outward < -1e-6 {
            return Err(format!("points inwards (toward the axle: radial component {outward:.3}); contact normals must face away from the axle"));
        }
    }
    Ok(())
}

impl ModalBase {
    /// Number of kept modes m.
    pub fn n_modes(&self) -> usize {
        self.phi.ncols()
    }

    /// The one-line warning for runs at the spins `spins_rad_per_s` on a base whose modes hold
    /// the prestress of one spin ([`ModalBase::prestress_spin_rad_per_s`] > 0): `Some` when
    /// any |Ω| differs from that spin by more than 10 %, `None` otherwise (and always for a
    /// base without a spin prestress).
    pub fn spin_mismatch(&self, spins_rad_per_s: &[f64]) -> Option<String> {
        let b = self.prestress_spin_rad_per_s;
        if b <= 0.0 {
            return None;
        }
        let off: Vec<f64> = spins_rad_per_s.iter().map(|w| w.abs()).filter(|w| (w - b).abs() > 0.1 * b).collect();
        if off.is_empty() {
            return None;
        }
        let (lo, hi) = off.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &w| (lo.min(w), hi.max(w)));
        let at = if off.len() == 1 { format!("|Ω| = {lo:.1} rad/s") } else { format!("{} spins with |Ω| in {lo:.1}–{hi:.1} rad/s", off.len()) };
        Some(format!(
            "'{}' holds the centrifugal prestress of {b:.1} rad/s ({:.1} km/h): {at} differs from it by more than 10 % (the modes' hoop tension and growth belong to that speed; rebuild the base with fe torus --spin-rad-per-s)",
            self.name,
            crate::units::m_per_s_to_kmh(b * self.rolling_radius_m)
        ))
    }

    /// Keep the first `m` modes (frequencies, shapes and rim reactions); `m` ≥ the base's
    /// count keeps everything.
    pub fn truncate_modes(&mut self, m: usize) {
        if m >= self.n_modes() {
            return;
        }
        self.omega_rad_per_s.truncate(m);
        self.phi = self.phi.subcols(0, m).to_owned();
        if let Some(r) = &self.rim_reaction {
            self.rim_reaction = Some(r.subcols(0, m).to_owned());
        }
        if let Some(p) = &mut self.prestress {
            p.kg1 = p.kg1.submatrix(0, 0, m, m).to_owned();
            p.rim_kg1 = p.rim_kg1.subcols(0, m).to_owned();
        }
    }

    /// Number of degrees of freedom.
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// The displacement of every DOF, `u = Φη`, for modal coordinates `eta` (m) into `u`
    /// (DOFs), in the DOFs' own components (Cartesian or radial).
    pub fn displacement_into(&self, eta: &[f64], u: &mut [f64]) {
        let m = self.n_modes();
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = (0..m).map(|k| self.phi[(i, k)] * eta[k]).sum();
        }
    }

    /// Row of `phi` for (node, kind), if that DOF exists. Linear scan over the node's DOFs
    /// through a per-call map is avoided by [`ModalBase::dof_map`] for bulk use.
    pub fn dof_index(&self, node: usize, kind: DofKind) -> Option<usize> {
        self.dofs.iter().position(|d| d.node == node && d.kind == kind)
    }

    /// In-plane angle θ = atan2(y, x) of a node of the undeformed revolve, in [0, 2π).
    pub fn node_theta(&self, node: usize) -> f64 {
        let p = self.nodes_undeformed[node];
        p[1].atan2(p[0]).rem_euclid(crate::units::TWO_PI)
    }

    /// Per node, the row of each DOF kind (indexed by [`DofKind::code`]).
    pub fn dof_map(&self) -> Vec<[Option<usize>; 7]> {
        let mut map = vec![[None; 7]; self.nodes.len()];
        for (row, d) in self.dofs.iter().enumerate() {
            map[d.node][d.kind.code() as usize] = Some(row);
        }
        map
    }

    /// Check shapes, finiteness, line ordering and mass normalisation (ΦᵀMΦ = I within `tol`).
    pub fn validate(&self, tol: f64) -> Result<(), ModalBaseError> {
        let bad = |message: String| ModalBaseError::Invalid { name: self.name.clone(), message };
        let (ndof, m) = (self.dofs.len(), self.phi.ncols());
        if self.phi.nrows() != ndof {
            return Err(bad(format!("phi has {} rows but there are {ndof} DOFs", self.phi.nrows())));
        }
        if self.omega_rad_per_s.len() != m {
            return Err(bad(format!("{} frequencies for {m} modes", self.omega_rad_per_s.len())));
        }
        if let Some(g) = &self.fe_ground {
            if let Some(&(n, f)) = g.node_forces.iter().find(|(n, f)| *n >= self.nodes.len() || !f.is_finite()) {
                return Err(bad(format!("fe_ground: node {n} (of {}) with force {f} N", self.nodes.len())));
            }
        }
        if m == 0 {
            return Err(bad("no modes".into()));
        }
        if self.mass.nrows != ndof || self.mass.ncols != ndof {
            return Err(bad(format!(
                "mass matrix is {}×{}, expected {ndof}×{ndof}",
                self.mass.nrows, self.mass.ncols
            )));
        }
        if self.nodes_undeformed.len() != self.nodes.len() {
            return Err(bad("nodes and nodes_undeformed differ in length".into()));
        }
        if !(self.rolling_radius_m.is_finite() && self.rolling_radius_m > 0.0) {
            return Err(bad(format!("rolling radius {} m must be > 0", self.rolling_radius_m)));
        }
        for (k, &w) in self.omega_rad_per_s.iter().enumerate() {
            if !w.is_finite() || w < 0.0 {
                return Err(bad(format!("mode {k}: frequency {w} rad/s is not finite and ≥ 0")));
            }
        }
        for d in &self.dofs {
            if d.node >= self.nodes.len() {
                return Err(bad(format!("DOF on node {} but there are {} nodes", d.node, self.nodes.len())));
            }
        }
        for (li, line) in self.lines.iter().enumerate() {
            if line.nodes.len() != line.theta_rad.len() || line.nodes.len() < 3 {
                return Err(bad(format!("line {li}: needs ≥ 3 nodes, one angle each")));
            }
            if line.nodes.iter().any(|&n| n >= self.nodes.len()) {
                return Err(bad(format!("line {li}: node index out of range")));
            }
            let th = &line.theta_rad;
            let ok = th.iter().all(|t| t.is_finite() && *t >= 0.0 && *t < crate::units::TWO_PI)
                && th.windows(2).all(|w| w[1] > w[0]);
            if !ok {
                return Err(bad(format!("line {li}: angles must increase strictly within [0, 2π)")));
            }
        }
        for (i, c) in self.contact.iter().enumerate() {
            if c.node >= self.nodes.len() {
                return Err(bad(format!("contact candidate on node {} out of range", c.node)));
            }
            check_normal(&self.nodes_undeformed[c.node], &c.normal).map_err(|why| bad(format!("contact candidate {i} (node {}): normal {:?} {why}", c.node, c.normal)))?;
        }
        let spin = self.prestress_spin_rad_per_s;
        if !(spin.is_finite() && spin >= 0.0) {
            return Err(bad(format!("prestress spin {spin} rad/s must be finite and ≥ 0")));
        }
        if spin > 0.0 && self.prestress.is_some() {
            // The modes already hold the spinning state's stress stiffening: a K_G1 on top
            // would count it twice.
            return Err(bad("a base prestressed by its spin (prestress_spin_rad_per_s) cannot also carry a centrifugal prestress per Ω² (prestress_kg1)".into()));
        }
        if let Some(p) = &self.prestress {
            let ok = p.kg1.nrows() == m && p.kg1.ncols() == m && p.rim_kg1.nrows() == 6 && p.rim_kg1.ncols() == m && p.growth.len() == ndof;
            if !ok {
                return Err(bad(format!("prestress arrays do not match {m} modes and {ndof} DOFs")));
            }
            let finite = (0..m).all(|i| (0..m).all(|j| p.kg1[(i, j)].is_finite()))
                && (0..6).all(|i| (0..m).all(|j| p.rim_kg1[(i, j)].is_finite()))
                && p.growth.iter().all(|g| g.is_finite())
                && p.hoop_tension_per_rad2.is_finite()
                && p.hoop_share.is_finite();
            if !finite {
                return Err(bad("prestress arrays hold non-finite values".into()));
            }
        }
        if let Some(r) = &self.rim_reaction {
            if r.nrows() != 6 || r.ncols() != m {
                return Err(bad(format!("rim reaction is {}×{}, expected 6×{m}", r.nrows(), r.ncols())));
            }
        }
        for j in 0..m {
            for i in 0..ndof {
                if !self.phi[(i, j)].is_finite() {
                    return Err(bad(format!("mode {j}: non-finite shape value at DOF {i}")));
                }
            }
        }
        // Mass normalisation, mode by mode, and orthogonality.
        let mphi = self.mass.mul_mat(self.phi.as_ref());
        for j in 0..m {
            let mut d = 0.0;
            for i in 0..ndof {
                d += self.phi[(i, j)] * mphi[(i, j)];
            }
            if !((d - 1.0).abs() <= tol) {
                return Err(ModalBaseError::NotMassNormalised {
                    name: self.name.clone(),
                    mode: j,
                    value: d,
                    tol,
                });
            }
        }
        Ok(())
    }

    /// Sum over all DOFs of ΦᵀMΦ off-diagonal magnitude: the worst |φ_iᵀ M φ_j| for i ≠ j.
    pub fn worst_orthogonality(&self) -> f64 {
        let mphi = self.mass.mul_mat(self.phi.as_ref());
        let g = self.phi.transpose() * &mphi;
        let mut worst = 0.0f64;
        for i in 0..g.nrows() {
            for j in 0..g.ncols() {
                if i != j {
                    worst = worst.max(g[(i, j)].abs());
                }
            }
        }
        worst
    }

    /// The six rigid-body fields of the tyre about the hub centre, as DOF vectors: translations
    /// along x, y, z, and rotations about x, y, z (`e × r` on the displacement DOFs, `e` on the
    /// rotation DOFs, r the deformed node position). Scalar radial DOFs take no part.
    pub fn rigid_body_fields(&self) -> [Vec<f64>; 6] {
        let mut t: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; self.n_dofs()]);
        for (row, d) in self.dofs.iter().enumerate() {
            let r = self.nodes[d.node];
            // e_a × r for a = x, y, z.
            let cross = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
            match d.kind {
                DofKind::Ux | DofKind::Uy | DofKind::Uz => {
                    let c = d.kind.code() as usize;
                    t[c][row] = 1.0;
                    for a in 0..3 {
                        t[3 + a][row] = cross[a][c];
                    }
                }
                DofKind::Rx | DofKind::Ry | DofKind::Rz => t[3 + d.kind.code() as usize - 3][row] = 1.0,
                DofKind::Radial => {}
            }
        }
        t
    }

    /// Modal participation of the rigid-body fields, `Γ = Φᵀ M T` as 6 × m (rows as
    /// [`ModalBase::rigid_body_fields`]).
    pub fn rigid_body_participation(&self) -> Mat<f64> {
        let m = self.n_modes();
        let mut g = Mat::<f64>::zeros(6, m);
        for (a, t) in self.rigid_body_fields().iter().enumerate() {
            let mt = self.mass.mul_vec(t);
            for k in 0..m {
                g[(a, k)] = (0..self.n_dofs()).map(|i| self.phi[(i, k)] * mt[i]).sum();
            }
        }
        g
    }

    /// Total mass from the mass matrix and the rigid translation along `axis` (0 = x, 1 = y):
    /// `Tᵀ M T` with `T` the unit translation (only Cartesian displacement DOFs contribute).
    pub fn translational_mass_kg(&self, axis: usize) -> f64 {
        let kind = [DofKind::Ux, DofKind::Uy, DofKind::Uz][axis];
        let t: Vec<f64> = self.dofs.iter().map(|d| if d.kind == kind { 1.0 } else { 0.0 }).collect();
        let mt = self.mass.mul_vec(&t);
        t.iter().zip(&mt).map(|(a, b)| a * b).sum()
    }
}
