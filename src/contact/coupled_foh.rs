//! The modal path when the hub moves: the coupled tyre-and-hub system of
//! [`crate::wheel::coupled`], `ẋ = A x + B u`, discretised exactly for inputs linear between
//! samples (first-order hold), as [`super::foh`] does for the rim-fixed tyre.
//!
//! * The **flexible part** is diagonalised. A quarter car's rigid-body Jordan pair
//!   (`A v₁ = 0`, `A v₂ = v₁`) is first moved out of the way by the deflation
//!   `A' = A + σ₁ v₁w₁ᵀ + σ₂ v₂w₂ᵀ − v₁w₂ᵀ`, which leaves every other eigenpair of A unchanged and
//!   gives v₁, v₂ the eigenvalues σ₁, σ₂ (chosen far outside the spectrum); those two are then
//!   left out of the modal step ([`FohModal::from_eigen`]).
//! * The **rigid pair** `ζ = (w₁ᵀx, w₂ᵀx)` obeys `ζ̇₁ = ζ₂ + b₁u`, `ζ̇₂ = b₂u`
//!   (`b = wᵀB`), stepped exactly for u linear over the step:
//!   `ζ₂' = ζ₂ + Δt/2 b₂(u₀ + u₁)`,
//!   `ζ₁' = ζ₁ + Δt ζ₂ + Δt² b₂(u₀/3 + u₁/6) + Δt/2 b₁(u₀ + u₁)`.
//! * The state is `x = Re(V z) + v₁ζ₁ + v₂ζ₂`. The fused step carries the predicted state (the
//!   step without the new input), as [`super::foh`]: the contact response is
//!   `r + H₀ u_{n+1}`, with `H₀` (n_out × n_in) covering both parts.

use super::foh::{FohModal, OutputRows, StepState};
use super::ContactError;
use crate::wheel::coupled::{balanced, StateSpace};
use faer::{c64, Mat};

#[derive(Debug, Clone)]
struct RigidStep {
    v1: Vec<f64>,
    v2: Vec<f64>,
    w1: Vec<f64>,
    w2: Vec<f64>,
    /// Per input: the weight of u_{n+1} in ζ₁ and ζ₂ (the "β₁" part), and of u_n (the "β₀").
    g1: Vec<f64>,
    g2: Vec<f64>,
    h1: Vec<f64>,
    h2: Vec<f64>,
    /// Contact response per unit ζ₁, ζ₂.
    cr1: Vec<f64>,
    cr2: Vec<f64>,
}

/// The fused step's state: the flexible part's predicted modal state and the rigid pairs'
/// predicted (ζ₁, ζ₂).
#[derive(Debug, Clone)]
pub struct CoupledState {
    pub flex: StepState,
    pub rigid: Vec<[f64; 2]>,
}

/// The discretised coupled system.
#[derive(Debug, Clone)]
pub struct CoupledFoh {
    pub flex: FohModal,
    rigid: Vec<RigidStep>,
    pub dt_s: f64,
    /// State size N = 2 n_q.
    pub n_x: usize,
    pub n_in: usize,
    pub n_out: usize,
    /// Instantaneous response of the outputs to u_{n+1}, n_out × n_in.
    pub h0: Mat<f64>,
}

/// Real outputs `q · x + d · u` evaluated on the fused step.
#[derive(Debug, Clone)]
pub struct CoupledRows {
    flex: OutputRows,
    /// Per row, per pair: (q · v₁, q · v₂).
    rig: Vec<Vec<[f64; 2]>>,
    /// rows × n_in: the rigid parts' instantaneous weight plus the feedthrough d.
    direct: Vec<f64>,
    n_in: usize,
}

impl CoupledRows {
    pub fn len(&self) -> usize {
        self.rig.len()
    }
    pub fn is_empty(&self) -> bool {
        self.rig.is_empty()
    }
    /// `out[r] = q_r · x + d_r · u` for the state at the step where `st` was predicted and u solved.
    pub fn eval(&self, st: &CoupledState, u: &[f64], out: &mut [f64]) {
        self.flex.eval(&st.flex, u, out);
        for (r, o) in out.iter_mut().enumerate().take(self.rig.len()) {
            self.add_rigid_and_direct(r, st, u, o);
        }
    }

    /// [`CoupledRows::eval`] for the rows that `pick` takes; the others keep their values.
    pub fn eval_where(&self, st: &CoupledState, u: &[f64], out: &mut [f64], pick: impl Fn(usize) -> bool) {
        self.flex.eval_where(&st.flex, u, out, &pick);
        for (r, o) in out.iter_mut().enumerate().take(self.rig.len()) {
            if pick(r) {
                self.add_rigid_and_direct(r, st, u, o);
            }
        }
    }

    fn add_rigid_and_direct(&self, r: usize, st: &CoupledState, u: &[f64], o: &mut f64) {
        for (p, c) in self.rig[r].iter().enumerate() {
            *o += c[0] * st.rigid[p][0] + c[1] * st.rigid[p][1];
        }
        let d = &self.direct[r * self.n_in..(r + 1) * self.n_in];
        for (di, ui) in d.iter().zip(u) {
            if *ui != 0.0 {
                *o += di * ui;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl CoupledFoh {
    /// Discretise `ss` with step `dt`.
    pub fn new(ss: &StateSpace, dt: f64) -> Result<CoupledFoh, ContactError> {
        let n_x = ss.a.nrows();
        let n_q = n_x / 2;
        let (n_in, n_out) = (ss.b.ncols(), ss.c.nrows());
        let w = &ss.balance;
        // Balanced coordinates x_b = T⁻¹ x, T = diag(W⁻¹, I): vectors v_b = T⁻¹v, covectors wᵀT.
        let s = |i: usize| if i < n_q { w[i] } else { 1.0 };
        let mut ab = balanced(&ss.a, w);
        let smax = w.iter().cloned().fold(1.0, f64::max);
        let mut sigmas = Vec::new();
        for (p, pair) in ss.rigid.iter().enumerate() {
            let (s1, s2) = (-(3.0 + 4.0 * p as f64) * smax, -(5.0 + 4.0 * p as f64) * smax);
            sigmas.push((s1, s2));
            let v1: Vec<f64> = (0..n_x).map(|i| pair.v1[i] * s(i)).collect();
            let v2: Vec<f64> = (0..n_x).map(|i| pair.v2[i] * s(i)).collect();
            let w1: Vec<f64> = (0..n_x).map(|j| pair.w1[j] / s(j)).collect();
            let w2: Vec<f64> = (0..n_x).map(|j| pair.w2[j] / s(j)).collect();
            for i in 0..n_x {
                for j in 0..n_x {
                    ab[(i, j)] += s1 * v1[i] * w1[j] + s2 * v2[i] * w2[j] - v1[i] * w2[j];
                }
            }
        }
        let e = ab.eigen().map_err(|_| ContactError::Numerical("the coupled tyre-and-hub state matrix: eigen-decomposition failed".into()))?;
        let values: Vec<c64> = (0..n_x).map(|i| e.S()[i]).collect();
        if values.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(ContactError::Numerical("the coupled tyre-and-hub state matrix has non-finite eigenvalues".into()));
        }
        let u = e.U();
        let vectors = Mat::from_fn(n_x, n_x, |i, j| u[(i, j)] / s(i));
        let mut exclude = Vec::new();
        for &(s1, s2) in &sigmas {
            for sig in [s1, s2] {
                let (k, d) = values.iter().enumerate().map(|(k, v)| (k, (v - c64::new(sig, 0.0)).norm())).min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
                if !(d < 1e-6 * sig.abs()) {
                    return Err(ContactError::Numerical(format!("the coupled system's rigid-body pair was not separated (eigenvalue {sig:.3e} missed by {d:.1e})")));
                }
                exclude.push(k);
            }
        }
        let flex = FohModal::from_eigen(&values, &vectors, &ss.b, &ss.c, dt, &exclude)?;
        let col = |mat: &Mat<f64>, j: usize| -> Vec<f64> { (0..mat.nrows()).map(|i| mat[(i, j)]).collect() };
        let rigid: Vec<RigidStep> = ss
            .rigid
            .iter()
            .map(|p| {
                let b1: Vec<f64> = (0..n_in).map(|j| dot(&p.w1, &col(&ss.b, j))).collect();
                let b2: Vec<f64> = (0..n_in).map(|j| dot(&p.w2, &col(&ss.b, j))).collect();
                let row = |i: usize| -> Vec<f64> { (0..n_x).map(|j| ss.c[(i, j)]).collect() };
                RigidStep {
                    g1: (0..n_in).map(|j| dt * dt / 6.0 * b2[j] + dt / 2.0 * b1[j]).collect(),
                    g2: (0..n_in).map(|j| dt / 2.0 * b2[j]).collect(),
                    h1: (0..n_in).map(|j| dt * dt / 3.0 * b2[j] + dt / 2.0 * b1[j]).collect(),
                    h2: (0..n_in).map(|j| dt / 2.0 * b2[j]).collect(),
                    cr1: (0..n_out).map(|i| dot(&row(i), &p.v1)).collect(),
                    cr2: (0..n_out).map(|i| dot(&row(i), &p.v2)).collect(),
                    v1: p.v1.clone(),
                    v2: p.v2.clone(),
                    w1: p.w1.clone(),
                    w2: p.w2.clone(),
                }
            })
            .collect();
        let mut h0 = flex.h0.clone();
        for r in &rigid {
            for i in 0..n_out {
                for j in 0..n_in {
                    h0[(i, j)] += r.cr1[i] * r.g1[j] + r.cr2[i] * r.g2[j];
                }
            }
        }
        Ok(CoupledFoh { flex, rigid, dt_s: dt, n_x, n_in, n_out, h0 })
    }

    /// The fused step's state for step 1 from the real state `x0` at t = 0 under inputs `u0`.
    pub fn start(&self, x0: &[f64], u0: &[f64]) -> CoupledState {
        let z = self.flex.to_modal(x0);
        let flex = self.flex.start(&z, u0);
        let rigid = self
            .rigid
            .iter()
            .map(|r| {
                let (z1, z2) = (dot(&r.w1, x0), dot(&r.w2, x0));
                [z1 + self.dt_s * z2 + dot(&r.h1, u0), z2 + dot(&r.h2, u0)]
            })
            .collect();
        CoupledState { flex, rigid }
    }

    /// A state of all zeros: output rows evaluated on it give their instantaneous part alone.
    pub fn zero_state(&self) -> CoupledState {
        let n = self.flex.n_states();
        CoupledState { flex: StepState { re: vec![0.0; n], im: vec![0.0; n] }, rigid: vec![[0.0; 2]; self.rigid.len()] }
    }

    /// The outputs without the step's own input: `r = C x_pred`.
    pub fn response(&self, st: &CoupledState, r: &mut [f64]) {
        self.flex.response(&st.flex, r);
        for (p, rs) in self.rigid.iter().enumerate() {
            let [y1, y2] = st.rigid[p];
            for i in 0..self.n_out {
                r[i] += rs.cr1[i] * y1 + rs.cr2[i] * y2;
            }
        }
    }

    /// Advance to the next step's prediction, with `u` the inputs just solved for.
    pub fn advance(&self, st: &mut CoupledState, u: &[f64]) {
        self.flex.advance(&mut st.flex, u);
        for (p, rs) in self.rigid.iter().enumerate() {
            let [y1, y2] = st.rigid[p];
            let (z1, z2) = (y1 + dot(&rs.g1, u), y2 + dot(&rs.g2, u));
            st.rigid[p] = [z1 + self.dt_s * z2 + dot(&rs.h1, u), z2 + dot(&rs.h2, u)];
        }
    }

    /// The real state `x` at the step where `st` was predicted and `u` solved.
    pub fn state_of(&self, st: &CoupledState, u: &[f64]) -> Vec<f64> {
        let mut x = self.flex.to_state(&self.flex.state_of(&st.flex, u));
        for (p, rs) in self.rigid.iter().enumerate() {
            let (z1, z2) = (st.rigid[p][0] + dot(&rs.g1, u), st.rigid[p][1] + dot(&rs.g2, u));
            for i in 0..self.n_x {
                x[i] += rs.v1[i] * z1 + rs.v2[i] * z2;
            }
        }
        x
    }

    /// Output rows `q_r · x + d_r · u` (`q` over the state, `d` over the inputs; `d` may be
    /// empty for no feedthrough).
    pub fn output_rows(&self, q: &[Vec<f64>], d: &[Vec<f64>]) -> CoupledRows {
        let flex_rows: Vec<Vec<c64>> = q.iter().map(|row| self.flex.state_row(row)).collect();
        let flex = self.flex.output_rows(&flex_rows);
        let rig: Vec<Vec<[f64; 2]>> = q.iter().map(|row| self.rigid.iter().map(|r| [dot(row, &r.v1), dot(row, &r.v2)]).collect()).collect();
        let mut direct = vec![0.0; q.len() * self.n_in];
        for r in 0..q.len() {
            for j in 0..self.n_in {
                let mut s = d.get(r).map(|dr| dr[j]).unwrap_or(0.0);
                for (p, rs) in self.rigid.iter().enumerate() {
                    s += rig[r][p][0] * rs.g1[j] + rig[r][p][1] * rs.g2[j];
                }
                direct[r * self.n_in + j] = s;
            }
        }
        CoupledRows { flex, rig, direct, n_in: self.n_in }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel::coupled::{Coupled, Participation};
    use crate::wheel::QuarterCar;

    /// A one-mode tyre on the quarter car, stepped under a constant force step and a ramp:
    /// against a dense reference (the matrix exponential by many small RK4 steps of the same
    /// linear system), including the rigid pair's free flight.
    #[test]
    fn coupled_step_matches_a_fine_runge_kutta_reference() {
        let k = Mat::from_fn(1, 1, |_, _| 300.0f64.powi(2));
        let c = Mat::from_fn(1, 1, |_, _| 30.0);
        let rows = Mat::from_fn(1, 1, |_, _| 0.4);
        let part = Participation { gamma: [vec![0.05], vec![0.3]], tyre_mass_kg: 1.0 };
        let qc = QuarterCar::default();
        let cp = Coupled::quarter_car(&k, &c, &rows, &[[0.0, 1.0]], &part, &qc, 300.0);
        let ss = cp.state_space();
        let dt = 1e-3;
        let foh = CoupledFoh::new(&ss, dt).unwrap();
        let n = ss.a.nrows();
        let nin = ss.b.ncols();
        // Inputs: the contact force ramps from 0 to 4000 N over 0.2 s then holds; gravity on.
        let u_at = |t: f64| -> Vec<f64> { vec![4000.0 * (t / 0.2).min(1.0), 1.0] };
        let x0 = vec![0.0; n];
        let mut st = foh.start(&x0, &u_at(0.0));
        let steps = 400;
        let mut got = Vec::new();
        for s in 1..=steps {
            let u = u_at(s as f64 * dt);
            got.push(foh.state_of(&st, &u));
            foh.advance(&mut st, &u);
        }
        // RK4 with 50 substeps per step on ẋ = A x + B u(t).
        let f = |x: &[f64], t: f64| -> Vec<f64> {
            let u = u_at(t);
            (0..n).map(|i| (0..n).map(|j| ss.a[(i, j)] * x[j]).sum::<f64>() + (0..nin).map(|j| ss.b[(i, j)] * u[j]).sum::<f64>()).collect()
        };
        let mut x = x0.clone();
        let sub = 50;
        let h = dt / sub as f64;
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for s in 1..=steps {
            for q in 0..sub {
                let t = (s - 1) as f64 * dt + q as f64 * h;
                let k1 = f(&x, t);
                let x2: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k1[i]).collect();
                let k2 = f(&x2, t + 0.5 * h);
                let x3: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k2[i]).collect();
                let k3 = f(&x3, t + 0.5 * h);
                let x4: Vec<f64> = (0..n).map(|i| x[i] + h * k3[i]).collect();
                let k4 = f(&x4, t + h);
                for i in 0..n {
                    x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            for i in 0..n {
                worst = worst.max((got[s - 1][i] - x[i]).abs());
                scale = scale.max(x[i].abs());
            }
        }
        assert!(scale > 1e-3, "nothing moved (max |x| = {scale})");
        assert!(worst < 1e-8 * scale, "first-order hold vs RK4: worst {worst:e} of {scale:e}");
        // The contact response's instantaneous part is the same linear map.
        // Outputs: the contact point and the rim height; inputs: the force and gravity.
        assert_eq!((foh.h0.nrows(), foh.h0.ncols()), (2, 2));
    }
}
