//! The tyre's modes coupled to the rim's rigid-body motion: one linear system, so that the
//! exact first-order-hold step and the implicit contact step cover the hub too.
//!
//! Generalised coordinates `q = [η; h]`: the m modal coordinates of the tyre relative to its
//! rim (the modes of the rim-fixed base), and the hub coordinates h (the rim's translations
//! `x_u`, `y_u` and, on a quarter car, the sprung mass `y_s`). A material point's displacement
//! is `u = Φη + T a` with `T` the rigid translations of the rim; the kinetic energy then has
//! the cross term `η̇ᵀ Γ ȧ` with the modal participation factors `Γ = ΦᵀMT` (with the default
//! Eulerian derivative `G T = 0`, so the gyroscopic terms do not couple to the translations),
//! and the tyre's total mass `m_t = TᵀMT` moves with the rim. Lagrange's equations:
//!
//! ```text
//! [ I    Γ  ] [η̈]   [C(Ω)  0 ] [η̇]   [K(Ω)  0 ] [η]   [Φ_cᵀ] F + gravity
//! [ Γᵀ  M_h ] [ḧ] + [ 0   C_h] [ḣ] + [ 0   K_h] [h] = [N_cᵀ]
//! ```
//!
//! `M_h = diag(m_u, m_u, m_s)` (`m_u` the whole unsprung mass, the tyre's `m_t` included),
//! `K_h`, `C_h` the bushing (x) and the suspension spring and damper (y_u–y_s), `N_c` the
//! contact inputs' directions on the hub (+y for the vertical contact; per Cartesian block
//! `e_y`, `e_x` or none with road normals or friction), and gravity the
//! constant `−(m_s + m_u) g` on `y_u` that the static contact force `(m_s + m_u) g` balances.
//! A contact point's displacement along its load direction is `Φ_c η + N_c h`.
//!
//! First-order form `x = [q; q̇]`: `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`, `B = [0; M⁻¹ B_q]`.
//!
//! **Rigid-body mode.** On a quarter car the whole vehicle is free vertically: `q_rb` (all of
//! `y_u`, `y_s` moved together) has `K q_rb = C q_rb = 0`, a double zero eigenvalue of `A`
//! with a Jordan chain (`A v₁ = 0`, `A v₂ = v₁`, `v₁ = [q_rb; 0]`, `v₂ = [0; q_rb]`), which no
//! eigen-decomposition diagonalises. Its left vectors are `w₂ᵀ = [0, q_rbᵀM]/μ`,
//! `w₁ᵀ = [q_rbᵀM, 0]/μ`, `μ = q_rbᵀ M q_rb` (the centre of mass's height and velocity), so
//! `ζ̇₁ = ζ₂`, `ζ̇₂ = w₂ᵀ B u` (Newton's law for the whole vehicle) are stepped in closed form
//! and the rest of the spectrum is diagonalised ([`RigidPair`]).
//!
//! **Prescribed motion** has no hub coordinates: the rim's acceleration is a known input,
//! `η̈ + C η̇ + K η = Φ_cᵀ F − Γ ä(t)`, and the contact points move with the rim by `a(t)`.

use super::suspension::QuarterCar;
use crate::modal_base::{DofKind, ModalBase};
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};

/// A hub coordinate of the coupled system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HubCoord {
    /// Fore–aft displacement of the rim, m.
    HubX,
    /// Vertical displacement of the rim from its static height, m.
    HubY,
    /// Vertical displacement of the sprung mass, m.
    SprungY,
}

/// An input of the coupled system besides the contact forces, known in advance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KnownInput {
    /// Constant 1 (gravity and the suspension's static preload).
    Gravity,
    /// Prescribed rim acceleration along x, m/s².
    HubAccX,
    /// Prescribed rim acceleration along y, m/s².
    HubAccY,
}

/// The tyre's rigid-translation participation: `Γ_x, Γ_y = Φᵀ M T_{x,y}` and `m_t = T_yᵀ M T_y`.
#[derive(Debug, Clone)]
pub struct Participation {
    pub gamma: [Vec<f64>; 2],
    pub tyre_mass_kg: f64,
}

impl Participation {
    /// From the base's mass matrix and modes; the base needs Cartesian u_x, u_y DOFs.
    pub fn of(base: &ModalBase) -> Result<Participation, String> {
        let m = base.n_modes();
        let mut gamma = [vec![0.0; m], vec![0.0; m]];
        let mut mass = [0.0; 2];
        for (ax, kind) in [DofKind::Ux, DofKind::Uy].into_iter().enumerate() {
            let t: Vec<f64> = base.dofs.iter().map(|d| if d.kind == kind { 1.0 } else { 0.0 }).collect();
            let mt = base.mass.mul_vec(&t);
            mass[ax] = t.iter().zip(&mt).map(|(a, b)| a * b).sum();
            for k in 0..m {
                gamma[ax][k] = (0..base.n_dofs()).map(|i| base.phi[(i, k)] * mt[i]).sum();
            }
        }
        if !(mass[1] > 0.0) || !(mass[0] > 0.0) {
            return Err(format!(
                "model '{}' has no Cartesian u_x/u_y degrees of freedom with mass: its rim cannot translate (use an FE ring or a 3D base)",
                base.name
            ));
        }
        Ok(Participation { gamma, tyre_mass_kg: mass[1] })
    }
}

/// The coupled second-order system `M q̈ + C q̇ + K q = B_q [F; known]`.
#[derive(Debug, Clone)]
pub struct Coupled {
    /// Number of tyre modes m (the first m coordinates).
    pub m: usize,
    /// The hub coordinates after the modes.
    pub coords: Vec<HubCoord>,
    pub mass: Mat<f64>,
    pub damping: Mat<f64>,
    pub stiffness: Mat<f64>,
    /// n_q × (Nc + known): the contact forces' columns, then the known inputs'.
    pub input: Mat<f64>,
    /// Nc × n_q: each contact point's displacement along its load direction.
    pub response: Mat<f64>,
    pub n_contact: usize,
    pub known: Vec<KnownInput>,
    /// Rigid-body modes `q_rb` (K q_rb = C q_rb = 0).
    pub rigid: Vec<Vec<f64>>,
}

/// A rigid-body Jordan pair of the first-order system (see the module doc).
#[derive(Debug, Clone)]
pub struct RigidPair {
    pub v1: Vec<f64>,
    pub v2: Vec<f64>,
    pub w1: Vec<f64>,
    pub w2: Vec<f64>,
}

/// The first-order system `ẋ = A x + B u`, outputs `Cx` (the contact points' displacements,
/// then the rim's height when it is a coordinate), and the per-coordinate
/// balancing scale (≈ the coordinate's natural frequency, rad/s).
#[derive(Debug, Clone)]
pub struct StateSpace {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub balance: Vec<f64>,
    pub rigid: Vec<RigidPair>,
}

impl Coupled {
    fn tyre_block(k_m: &Mat<f64>, c_m: &Mat<f64>, n_q: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let m = k_m.nrows();
        let mut mass = Mat::zeros(n_q, n_q);
        let mut damping = Mat::zeros(n_q, n_q);
        let mut stiffness = Mat::zeros(n_q, n_q);
        for i in 0..m {
            mass[(i, i)] = 1.0;
            for j in 0..m {
                damping[(i, j)] = c_m[(i, j)];
                stiffness[(i, j)] = k_m[(i, j)];
            }
        }
        (mass, damping, stiffness)
    }

    /// The tyre on a quarter car. `k_m`, `c_m`: the modal K(Ω), C(Ω); `rows`: the contact
    /// points' modal rows (Nc × m) along their load directions `dirs` (e1 x, y components).
    pub fn quarter_car(
        k_m: &Mat<f64>,
        c_m: &Mat<f64>,
        rows: &Mat<f64>,
        dirs: &[[f64; 2]],
        part: &Participation,
        qc: &QuarterCar,
        sprung_kg: f64,
    ) -> Coupled {
        let m = k_m.nrows();
        let nc = rows.nrows();
        let coords = vec![HubCoord::HubX, HubCoord::HubY, HubCoord::SprungY];
        let n_q = m + coords.len();
        let (ix, iy, is) = (m, m + 1, m + 2);
        let (mut mass, mut damping, mut stiffness) = Self::tyre_block(k_m, c_m, n_q);
        for k in 0..m {
            for (ax, i) in [(0, ix), (1, iy)] {
                mass[(k, i)] = part.gamma[ax][k];
                mass[(i, k)] = part.gamma[ax][k];
            }
        }
        mass[(ix, ix)] = qc.unsprung_mass_kg;
        mass[(iy, iy)] = qc.unsprung_mass_kg;
        mass[(is, is)] = sprung_kg;
        stiffness[(ix, ix)] = qc.bushing_x_n_per_m;
        damping[(ix, ix)] = qc.bushing_x_n_s_per_m;
        for (mat, v) in [(&mut stiffness, qc.spring_n_per_m), (&mut damping, qc.damper_n_s_per_m)] {
            mat[(iy, iy)] += v;
            mat[(is, is)] += v;
            mat[(iy, is)] -= v;
            mat[(is, iy)] -= v;
        }
        let known = vec![KnownInput::Gravity];
        let mut input = Mat::zeros(n_q, nc + known.len());
        let mut response = Mat::zeros(nc, n_q);
        for i in 0..nc {
            for k in 0..m {
                input[(k, i)] = rows[(i, k)];
                response[(i, k)] = rows[(i, k)];
            }
            input[(ix, i)] = dirs[i][0];
            input[(iy, i)] = dirs[i][1];
            response[(i, ix)] = dirs[i][0];
            response[(i, iy)] = dirs[i][1];
        }
        input[(iy, nc)] = -(qc.unsprung_mass_kg + sprung_kg) * qc.gravity_m_per_s2;
        let mut rb = vec![0.0; n_q];
        rb[iy] = 1.0;
        rb[is] = 1.0;
        Coupled { m, coords, mass, damping, stiffness, input, response, n_contact: nc, known, rigid: vec![rb] }
    }

    /// The tyre on a rim whose motion is prescribed: the rim's accelerations are inputs.
    pub fn prescribed(k_m: &Mat<f64>, c_m: &Mat<f64>, rows: &Mat<f64>, part: &Participation) -> Coupled {
        let m = k_m.nrows();
        let nc = rows.nrows();
        let (mass, damping, stiffness) = Self::tyre_block(k_m, c_m, m);
        let known = vec![KnownInput::HubAccX, KnownInput::HubAccY];
        let mut input = Mat::zeros(m, nc + 2);
        let response = Mat::from_fn(nc, m, |i, k| rows[(i, k)]);
        for k in 0..m {
            for i in 0..nc {
                input[(k, i)] = rows[(i, k)];
            }
            input[(k, nc)] = -part.gamma[0][k];
            input[(k, nc + 1)] = -part.gamma[1][k];
        }
        Coupled { m, coords: Vec::new(), mass, damping, stiffness, input, response, n_contact: nc, known, rigid: Vec::new() }
    }

    /// Number of generalised coordinates.
    pub fn n_q(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of inputs (contact forces, then the known inputs).
    pub fn n_in(&self) -> usize {
        self.input.ncols()
    }

    /// Index of a hub coordinate in q.
    pub fn index(&self, c: HubCoord) -> Option<usize> {
        self.coords.iter().position(|&x| x == c).map(|p| self.m + p)
    }

    /// Index of a known input in u.
    pub fn known_index(&self, k: KnownInput) -> Option<usize> {
        self.known.iter().position(|&x| x == k).map(|p| self.n_contact + p)
    }

    /// The first-order system with stiffness `K + extra` (e.g. a linearised contact).
    pub fn state_space_with(&self, extra: Option<&Mat<f64>>) -> StateSpace {
        let n = self.n_q();
        let minv = self.mass.partial_piv_lu().inverse();
        let mut k = self.stiffness.clone();
        if let Some(e) = extra {
            k += e;
        }
        let mk = &minv * &k;
        let mc = &minv * &self.damping;
        let mb = &minv * &self.input;
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => {
                if j - n == i {
                    1.0
                } else {
                    0.0
                }
            }
            (false, true) => -mk[(i - n, j)],
            (false, false) => -mc[(i - n, j - n)],
        });
        let b = Mat::from_fn(2 * n, self.n_in(), |i, j| if i < n { 0.0 } else { mb[(i - n, j)] });
        // Outputs: the contact points' displacements, then (when the rim is in the state) the
        // rim's height, so that the time loop can tell the tyre's deformation from the rim's
        // rigid motion.
        let iy = self.index(HubCoord::HubY);
        let n_out = self.n_contact + usize::from(iy.is_some());
        let c = Mat::from_fn(n_out, 2 * n, |i, j| {
            if i < self.n_contact {
                if j < n {
                    self.response[(i, j)]
                } else {
                    0.0
                }
            } else if Some(j) == iy {
                1.0
            } else {
                0.0
            }
        });
        let diag: Vec<f64> = (0..n).map(|i| (k[(i, i)].abs() / self.mass[(i, i)]).sqrt()).collect();
        let wmax = diag.iter().cloned().fold(1.0, f64::max);
        let balance = diag.iter().map(|&w| w.max(1e-3 * wmax)).collect();
        let rigid = if extra.is_some() { Vec::new() } else { self.rigid_pairs() };
        StateSpace { a, b, c, balance, rigid }
    }

    /// The first-order system of the coupled model.
    pub fn state_space(&self) -> StateSpace {
        self.state_space_with(None)
    }

    /// The rigid-body Jordan pairs in the first-order state (see the module doc).
    pub fn rigid_pairs(&self) -> Vec<RigidPair> {
        let n = self.n_q();
        self.rigid
            .iter()
            .map(|q| {
                let mq: Vec<f64> = (0..n).map(|j| (0..n).map(|i| q[i] * self.mass[(i, j)]).sum()).collect();
                let mu: f64 = mq.iter().zip(q).map(|(a, b)| a * b).sum();
                let mut v1 = vec![0.0; 2 * n];
                let mut v2 = vec![0.0; 2 * n];
                let mut w1 = vec![0.0; 2 * n];
                let mut w2 = vec![0.0; 2 * n];
                for i in 0..n {
                    v1[i] = q[i];
                    v2[n + i] = q[i];
                    w1[i] = mq[i] / mu;
                    w2[n + i] = mq[i] / mu;
                }
                RigidPair { v1, v2, w1, w2 }
            })
            .collect()
    }

    /// The linearised contact stiffness `Σ_i k_i d_i d_iᵀ` (d_i the response row of point i,
    /// k_i its penalty tangent), n_q × n_q.
    pub fn contact_stiffness(&self, tangent_n_per_m: &[f64]) -> Mat<f64> {
        let n = self.n_q();
        Mat::from_fn(n, n, |a, b| (0..self.n_contact).map(|i| tangent_n_per_m[i] * self.response[(i, a)] * self.response[(i, b)]).sum())
    }

    /// Eigenvalues of the first-order system with the contact linearised at `tangent_n_per_m`
    /// (balanced before the eigen-solve), 1/s.
    pub fn eigenvalues_with_contact(&self, tangent_n_per_m: &[f64]) -> Result<Vec<c64>, String> {
        let kc = self.contact_stiffness(tangent_n_per_m);
        let ss = self.state_space_with(Some(&kc));
        let ab = balanced(&ss.a, &ss.balance);
        ab.eigenvalues().map_err(|_| "eigenvalues of the coupled system did not converge".to_string())
    }
}

/// `T⁻¹ A T` with `T = diag(W⁻¹, I)`: the positions scaled by their natural frequencies, so
/// that the entries of size ω² and 1 in A become entries of size ω.
pub fn balanced(a: &Mat<f64>, w: &[f64]) -> Mat<f64> {
    let n = w.len();
    let s = |i: usize| if i < n { w[i] } else { 1.0 };
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * s(i) / s(j))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tyre of one mode (ω₀, participation γ) and the quarter car: the rigid pair is a Jordan
    /// chain of A, and its left vectors are orthogonal to the other eigenvectors.
    #[test]
    fn rigid_pair_is_a_jordan_chain_with_matching_left_vectors() {
        let k = Mat::from_fn(1, 1, |_, _| 400.0f64.powi(2));
        let c = Mat::from_fn(1, 1, |_, _| 20.0);
        let rows = Mat::from_fn(2, 1, |i, _| if i == 0 { 0.3 } else { -0.2 });
        let part = Participation { gamma: [vec![0.1], vec![0.5]], tyre_mass_kg: 1.0 };
        let qc = QuarterCar::default();
        let cp = Coupled::quarter_car(&k, &c, &rows, &[[0.0, 1.0], [0.0, 1.0]], &part, &qc, 300.0);
        let ss = cp.state_space();
        let n = ss.a.nrows();
        let p = &ss.rigid[0];
        let av = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| (0..n).map(|j| ss.a[(i, j)] * v[j]).sum()).collect() };
        let wa = |w: &[f64]| -> Vec<f64> { (0..n).map(|j| (0..n).map(|i| w[i] * ss.a[(i, j)]).sum()).collect() };
        let norm = |v: &[f64]| v.iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!(norm(&av(&p.v1)) < 1e-9, "A v1 = {:?}", av(&p.v1));
        let d: Vec<f64> = av(&p.v2).iter().zip(&p.v1).map(|(a, b)| a - b).collect();
        assert!(norm(&d) < 1e-9, "A v2 − v1 = {d:?}");
        assert!(norm(&wa(&p.w2)) < 1e-9, "w2ᵀA = {:?}", wa(&p.w2));
        let d: Vec<f64> = wa(&p.w1).iter().zip(&p.w2).map(|(a, b)| a - b).collect();
        assert!(norm(&d) < 1e-9, "w1ᵀA − w2ᵀ = {d:?}");
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        assert!((dot(&p.w1, &p.v1) - 1.0).abs() < 1e-14 && (dot(&p.w2, &p.v2) - 1.0).abs() < 1e-14);
        assert!(dot(&p.w1, &p.v2).abs() < 1e-14 && dot(&p.w2, &p.v1).abs() < 1e-14);
        // Newton's law for the whole vehicle: w2ᵀB = the contact forces' and gravity's share / μ.
        let mu = 1.0 * 0.0 + qc.unsprung_mass_kg + 300.0;
        for i in 0..2 {
            let s: f64 = (0..n).map(|r| p.w2[r] * ss.b[(r, i)]).sum();
            assert!((s - 1.0 / mu).abs() < 1e-12 / mu, "point {i}: w2ᵀB = {s}, expected 1/μ = {}", 1.0 / mu);
        }
    }

    /// Without the tyre's modes coupled (Γ = 0, a stiff single mode), the coupled system with a
    /// linear tyre spring reproduces the quarter car's quartic.
    #[test]
    fn coupled_eigenvalues_reduce_to_the_two_dof_closed_form() {
        let k = Mat::from_fn(1, 1, |_, _| 1e8);
        let c = Mat::from_fn(1, 1, |_, _| 0.0);
        // The contact point's displacement is the hub's alone (rows = 0).
        let rows = Mat::zeros(1, 1);
        let part = Participation { gamma: [vec![0.0], vec![0.0]], tyre_mass_kg: 1.0 };
        let qc = QuarterCar::default();
        let ms = 300.0;
        let kt = 2.0e5;
        let cp = Coupled::quarter_car(&k, &c, &rows, &[[0.0, 1.0]], &part, &qc, ms);
        let ev = cp.eigenvalues_with_contact(&[kt]).unwrap();
        for md in qc.closed_form(ms, kt, 0.0) {
            let s = c64::new(md.root.0, md.root.1);
            let best = ev.iter().map(|z| (z - s).norm()).fold(f64::INFINITY, f64::min);
            assert!(best < 1e-8 * s.norm(), "root {s:?} ({} Hz) not among the coupled eigenvalues (closest {best:e})", md.frequency_hz);
        }
    }
}
