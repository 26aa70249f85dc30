//! Friction: a brush of tread elements (bristles) carried through the patch in the Eulerian
//! frame, with stick and slip.
//!
//! Each contact point i carries the deflection `q_i` of its tread element: the tangential
//! offset of the element's base (the carcass material point) from its tip (stuck to the road).
//! The tip sticks while the element's force stays inside the Coulomb cone; the force on the
//! tyre is
//!
//! ```text
//! stick:  F_t = −k_t q,                 |k_t q| ≤ μ F_n
//! slip:   F_t = −μ F_n q/|q|,           q = −F_t/k_t   (the element saturates)
//! ```
//!
//! an elastic–perfectly-plastic bristle: the limit of the LuGre model (Canudas de Wit et al.;
//! its distributed form by Deur) with σ₁ = σ₂ = 0 and a constant friction coefficient, which is
//! the brush model of tyre mechanics (Pacejka, *Tyre and Vehicle Dynamics*, ch. 3) with a
//! compliant carcass under it. The deflection obeys the transport equation of the Eulerian
//! frame, `∂q/∂t + Ω ∂q/∂θ = v_slip` (stick), with the slip velocity of the base relative to
//! the road `v_slip = Ω ẑ × X⁰ + (∂/∂t + Ω ∂/∂θ) u + v e_x` (rigid rotation, the deformation's
//! material rate, and the road moving at −v under the hub). It is integrated along the
//! material path over one step (semi-Lagrangian, unconditionally stable for the transport):
//!
//! ```text
//! q_trial,i = q^n(θ_i − ΩΔt) + c_i + [u_i^{n+1} − u_i^n]
//! c_i = Ω Δt ẑ × X⁰_i + v Δt e_x + [s_i − s(θ_i − ΩΔt)] + ΩΔt (∂u/∂θ)_i^n
//! stick:  F_t = −k_t (q − ½ c)      (scheme "midpoint", the default)
//! ```
//!
//! `c` is the convective increment: what the element's base travels relative to the road in
//! one step of steady rolling, each part taken at the point's end of the step (a backward
//! difference along the path). Its deflection `q` then leads the continuous one by half an
//! increment (½ v_slip Δt), and the force of `q − ½c` is that of the element halfway along its
//! step: second order in Δt along the path, and energy-exact, because the force of the mean
//! deflection does the work `½k(|q^{n+1}|² − |q_up|²)` on a steady increment. The rigid part
//! is the point's own velocity times Δt, so the power the elements take, `F·c/Δt`, is the
//! power of the road and of the moment `Σ X × F` that turns the wheel. The Eulerian time change
//! `u^{n+1} − u^n` stays at the step's end (force `k_t` per unit of it): the implicit coupling,
//! and with it the step's stability bound, is the end scheme's. (Taking the whole increment's
//! midpoint, the time change's too, delays the force half a step: a negative damping of
//! `k_t Δt / 2` per point.)
//!
//! Scheme "end" (the earlier one, kept as the oracle of the midpoint as Δt → 0) takes the
//! force at the step's end, `F_t = −k_t q`, with the rigid part the exact chord
//! `X⁰_i − R(−ΩΔt) X⁰_i`. Its elements take `½k|Δq|²/Δt` more than they store (first order in
//! Δt: 1.7 W of 68 W of sliding in free rolling on the default ring), and the chord points
//! along the velocity half a step back, not the point's (2 W), so its free-rolling power
//! balance keeps a first-order gap of about 1 % that refining the patch does not remove.
//!
//! with `s = X − X⁰` the static shape of a loaded base against the undeformed revolve and `u`
//! the modal response. The response's material rate uses the model's
//! own derivative `∂u/∂θ = (GΦ)η` at the points (output rows of the step), not an
//! interpolation of u: in steady rolling the brush then puts into the tyre exactly the power
//! `Ω Σ F·∂u/∂θ` that the modal model's energy identity accounts for (interpolating u between
//! points 9 mm apart misstated it by 6 % of the damping on the default ring). The deflection at
//! the upstream angle is interpolated between the points of the same tread line, cubic
//! Lagrange on the four points around it (linear in a line's end intervals); `q = 0` for
//! material that enters the patch or is out of contact; the static shape linearly.
//! Interpolation does not carry the elements' energy exactly: linear interpolation is a
//! numerical viscosity of about ½ v h at the Courant numbers ΩΔt/Δθ of a few hundredths
//! that a contact step has (on the default ring in free rolling: 25 W against 61 W of
//! sliding); the cubic stencil gives back 3.5 W of 68 W, mostly where the deflection's slope
//! jumps between stick and slip (docs/wheel.md). `w^{n+1} = d + r + H₀ F` is
//! implicit: the tangential forces of all points enter through the instantaneous compliance,
//! and the stick/slip sets are found by an active-set iteration ([`Brush::solve`]).

use super::newton::SmallLu;

/// Where point i's material was one step earlier, along its tread line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Upstream {
    /// Between points `j0` and `j1` of the same line, weight `w` on `j1` (linear, for the
    /// static shape), and the four-point stencil `idx`, weights `cw`, for the deflection
    /// (cubic Lagrange inside the line, the linear weights in its end intervals).
    Between { j0: usize, j1: usize, w: f64, idx: [usize; 4], cw: [f64; 4] },
    /// Outside the line's points (material entering the patch): `q = 0`, `w` held at `at`.
    Outside { at: usize },
}

/// Stick or slip of one point (in contact).
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Stick,
    /// Sliding, the force along the unit direction (in the tangent components).
    Slip([f64; 2]),
}

/// The brush state of a run and its scratch.
pub struct Brush {
    pub nc: usize,
    /// Tangential components per point: 1 (longitudinal) or 2 (and lateral).
    pub nt: usize,
    pub mu: f64,
    /// Tread (bristle) stiffness per point, N/m.
    pub k: Vec<f64>,
    pub upstream: Vec<Upstream>,
    /// The rigid part of the step's travel ([`SpinKinematics::rigid`]), e1, m.
    pub rigid: Vec<[f64; 3]>,
    /// `X_i − X⁰_i`: the base's static shape against the undeformed revolve, e1, m.
    pub shape: Vec<[f64; 3]>,
    /// Deflection of each element after the last finished step (e1), m.
    pub q: Vec<[f64; 3]>,
    /// `w = shape + u` after the last finished step (e1), m.
    pub w: Vec<[f64; 3]>,
    /// `∂u/∂θ` at the points after the last finished step (e1, Cartesian), m/rad.
    pub dw: Vec<[f64; 3]>,
    /// The trial part known before the solve: `q_up + rigid + shape + r − w_up` (e1).
    pub base: Vec<[f64; 3]>,
    state: Vec<State>,
    /// Friction dissipation of the last step, W.
    pub dissipation_w: f64,
    /// Points sliding at the last step.
    pub sliding: usize,
    /// What a changing spin needs ([`Brush::set_spin`]).
    kin: SpinKinematics,
    /// The spin each point's `upstream` stencil was built for: a stencil is rebuilt when the
    /// point is next predicted ([`Brush::predict`]), so that a free wheel's points that cannot
    /// touch cost nothing.
    stencil_omega: Vec<f64>,
    /// The deflection at the upstream angle of this step's trial (e1), m.
    q_up: Vec<[f64; 3]>,
    /// Half the step's convective increment (e1), m: the force is that of `q − shift`.
    shift: Vec<[f64; 3]>,
    /// The elements' discrete energy, summed over the steps since it was switched on
    /// ([`Brush::keep_budget`]); `None` (the default) costs nothing.
    pub budget: Option<BrushBudget>,
    /// Scratch of [`Brush::solve`] (allocated once: nt·Nc unknowns at most).
    scratch: BrushScratch,
}

/// The tread elements' discrete energy over a run's steps, each term in W summed per step
/// (divide by `steps` for the mean). Per step, with `Δs` the trial's increment (the base's
/// travel relative to the road) and `q_up` the deflection interpolated to the upstream angle:
/// `work = stored + sliding + increments` exactly over the loaded points, where
/// `work = Σ F·Δs / Δt` is what the tyre does on the elements (F the element's force),
/// `stored = Σ ½k(|q^{n+1}|² − |q_up|²) / Δt`, `sliding = Σ F·(Δs − Δq) / Δt` (the tip's slip
/// against the force) and `increments = Σ [F·Δq − ½k(|q^{n+1}|² − |q_up|²)] / Δt`, with
/// `Δq = q^{n+1} − q_up`: the energy the increment loses to where its force is taken. At the
/// step's end (scheme "end") it is `½k|Δq|²/Δt`, first order in Δt; halfway (the midpoint
/// scheme) it vanishes on a steady sticking increment. Elements that leave contact let go of
/// `released = Σ ½k |q_up|² / Δt`. The transport from the last step's points to the upstream
/// angles changes the elements' energy by `transport = Σ ½k(|q_up|² − |q^n|²) / Δt`
/// (negative: the interpolation loses energy). The elements' total energy changes by
/// `transport + stored − released`, which is 0 in steady rolling.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BrushBudget {
    pub work_w: f64,
    pub stored_w: f64,
    pub sliding_w: f64,
    pub increments_w: f64,
    pub transport_w: f64,
    pub released_w: f64,
    pub steps: usize,
}

/// The stick/slip solve's buffers.
struct BrushScratch {
    b: Vec<f64>,
    active: Vec<usize>,
    idx: Vec<usize>,
    rhs: Vec<f64>,
    lu: SmallLu,
    /// What `lu` holds the factors of: valid while the compliances `T` are the same
    /// ([`Brush::compliances_changed`]), for these unknowns `idx` and these stick rows (a slip
    /// row is an identity row whatever its direction, which only enters the right-hand side).
    factored: bool,
    key_idx: Vec<usize>,
    key_stick: Vec<bool>,
    stick: Vec<bool>,
}

impl BrushScratch {
    fn new(n: usize) -> BrushScratch {
        BrushScratch {
            b: vec![0.0; n],
            active: Vec::with_capacity(n),
            idx: Vec::with_capacity(n),
            rhs: Vec::with_capacity(n),
            lu: SmallLu::with_capacity(n),
            factored: false,
            key_idx: Vec::with_capacity(n),
            key_stick: Vec::with_capacity(n),
            stick: Vec::with_capacity(n),
        }
    }
}

/// The points' undeformed positions, angles and lines, and the step's road travel: what the
/// rigid term and the upstream locations are rebuilt from when the spin changes.
#[derive(Debug, Clone)]
pub struct SpinKinematics {
    /// `X⁰_i`, e1, m.
    pub x0: Vec<[f64; 3]>,
    pub theta: Vec<f64>,
    /// v Δt, m, and Δt, s.
    pub v_dt: f64,
    pub dt: f64,
    /// The spin the upstream locations were built for, rad/s.
    pub omega_upstream: f64,
    /// Each point's tread line, its members sorted by angle (built once).
    pub sorted_line: Vec<Vec<usize>>,
    /// The midpoint scheme (see the module doc): the rigid increment is the point's velocity
    /// times Δt, and the force is taken half the convective increment upstream.
    pub midpoint: bool,
}

impl SpinKinematics {
    /// From the points' undeformed positions `x0`, material angles `theta` and tread lines
    /// `line`, the road speed v and the step Δt, with the upstream locations to be built for
    /// the spin `omega`.
    pub fn new(x0: Vec<[f64; 3]>, theta: Vec<f64>, line: &[usize], v: f64, dt: f64, omega: f64, midpoint: bool) -> SpinKinematics {
        let sorted_line = sorted_lines(&theta, line);
        SpinKinematics { x0, theta, v_dt: v * dt, dt, omega_upstream: omega, sorted_line, midpoint }
    }

    /// Upstream locations of the material at each point one step earlier, for the spin Ω:
    /// the material at θ_i was at `θ_i − ΩΔt` on its tread line.
    pub fn upstream(&self, omega: f64) -> Vec<Upstream> {
        (0..self.theta.len()).map(|i| upstream_on_line(&self.theta, &self.sorted_line[i], i, omega * self.dt)).collect()
    }

    /// The rigid part of the material's travel relative to the road over one step, for every
    /// point: `ΩΔt ẑ × X⁰_i + v Δt e_x` (midpoint scheme), or the exact chord
    /// `X⁰_i − R(−ΩΔt) X⁰_i + v Δt e_x` (end scheme).
    pub fn rigid(&self, omega: f64) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.x0.len()];
        self.rigid_into(omega, &mut out);
        out
    }

    fn rigid_into(&self, omega: f64, out: &mut [[f64; 3]]) {
        if self.midpoint {
            // The point's velocity Ω ẑ × X⁰ + v e_x, times Δt.
            let w = omega * self.dt;
            for (o, x0) in out.iter_mut().zip(&self.x0) {
                *o = [-w * x0[1] + self.v_dt, w * x0[0], 0.0];
            }
            return;
        }
        let rot = -omega * self.dt;
        let (cr, sr) = (rot.cos(), rot.sin());
        for (o, x0) in out.iter_mut().zip(&self.x0) {
            let up = [x0[0] * cr - x0[1] * sr, x0[0] * sr + x0[1] * cr];
            *o = [x0[0] - up[0] + self.v_dt, x0[1] - up[1], 0.0];
        }
    }
}

/// Each point's tread line: the members sorted by angle.
fn sorted_lines(theta: &[f64], line: &[usize]) -> Vec<Vec<usize>> {
    let nc = theta.len();
    (0..nc)
        .map(|i| {
            let mut members: Vec<usize> = (0..nc).filter(|&j| line[j] == line[i]).collect();
            members.sort_by(|&a, &b| theta[a].total_cmp(&theta[b]));
            members
        })
        .collect()
}

/// Where point i's material was one step earlier (`θ_i − ΩΔt`) on its line `members`
/// (sorted by angle).
fn upstream_on_line(theta: &[f64], members: &[usize], i: usize, omega_dt: f64) -> Upstream {
    // The first window [θ_a, θ_b] of the sorted line that holds the target is the first whose
    // upper end is not below it (a binary search: this runs for every point at every step of
    // a free wheel); its lower end is then below the target, or is the line's first member.
    let target = theta[i] - omega_dt;
    let first = members[1..].partition_point(|&b| theta[b] < target);
    upstream_from(theta, members, i, omega_dt, first)
}

/// [`upstream_on_line`] with the search for the window started at window `first` (0: the
/// linear scan of the whole line, the binary search's oracle).
fn upstream_from(theta: &[f64], members: &[usize], i: usize, omega_dt: f64, first: usize) -> Upstream {
    let target = theta[i] - omega_dt;
    let (lo, hi) = (members[0], members[members.len() - 1]);
    if omega_dt == 0.0 {
        return Upstream::Between { j0: i, j1: i, w: 0.0, idx: [i; 4], cw: [1.0, 0.0, 0.0, 0.0] };
    }
    if target > theta[hi] {
        return Upstream::Outside { at: hi };
    }
    if target < theta[lo] {
        return Upstream::Outside { at: lo };
    }
    for (k, p) in members.windows(2).enumerate().skip(first) {
        let (a, b) = (p[0], p[1]);
        if target >= theta[a] && target <= theta[b] {
            let w = if theta[b] > theta[a] { (target - theta[a]) / (theta[b] - theta[a]) } else { 0.0 };
            let (idx, cw) = if k >= 1 && k + 2 < members.len() {
                let idx = [members[k - 1], a, b, members[k + 2]];
                (idx, lagrange4(idx.map(|j| theta[j]), target))
            } else {
                ([a, b, a, a], [1.0 - w, w, 0.0, 0.0])
            };
            return Upstream::Between { j0: a, j1: b, w, idx, cw };
        }
    }
    Upstream::Between { j0: i, j1: i, w: 0.0, idx: [i; 4], cw: [1.0, 0.0, 0.0, 0.0] }
}

/// Weights of the cubic Lagrange interpolant through the (distinct) abscissae `x` at `t`.
fn lagrange4(x: [f64; 4], t: f64) -> [f64; 4] {
    let mut w = [1.0; 4];
    for (m, wm) in w.iter_mut().enumerate() {
        for n in 0..4 {
            if n != m {
                *wm *= (t - x[n]) / (x[m] - x[n]);
            }
        }
    }
    w
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Outcome of one tangential solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrushStats {
    pub iterations: usize,
    pub converged: bool,
}

impl Brush {
    /// A free wheel: this step's rigid term and upstream locations for the spin Ω, both exact
    /// (in place, no allocation: the lines' sorted members are kept).
    /// The tangential compliances `T` handed to [`Brush::solve`] were rebuilt: the stick
    /// system's factors are stale.
    pub fn compliances_changed(&mut self) {
        self.scratch.factored = false;
    }

    pub fn set_spin(&mut self, omega: f64) {
        let kin = &mut self.kin;
        if omega == kin.omega_upstream {
            return;
        }
        kin.rigid_into(omega, &mut self.rigid);
        kin.omega_upstream = omega;
    }

    /// Whether point i's upstream stencil is the one for the present spin (a check for the
    /// tests: a point that can touch must always have it after [`Brush::predict`]).
    pub fn stencil_is_current(&self, i: usize) -> bool {
        let kin = &self.kin;
        self.upstream[i] == upstream_on_line(&kin.theta, &kin.sorted_line[i], i, kin.omega_upstream * kin.dt)
    }

    /// Before the solve: `base_i = q_up + rigid + shape_i − shape_up + r_i − u_i^n + ΩΔt
    /// (∂u/∂θ)_i^n` from the last step's state and this step's history response `r` (e1 per
    /// point), at the points that can touch (`touch[i]`; every point while the energy budget
    /// is kept, which needs `q_up` everywhere). The others meet no force in this step, so
    /// their trial is not read; their stencils are rebuilt for the spin when next needed.
    pub fn predict(&mut self, r: &[[f64; 3]], touch: &[bool]) {
        let omega = self.kin.omega_upstream;
        let omega_dt = omega * self.kin.dt;
        let all = self.budget.is_some();
        for i in 0..self.nc {
            if !(all || touch[i]) {
                continue;
            }
            if self.stencil_omega[i] != omega {
                let kin = &self.kin;
                self.upstream[i] = upstream_on_line(&kin.theta, &kin.sorted_line[i], i, omega_dt);
                self.stencil_omega[i] = omega;
            }
            let (q_up, s_up) = match self.upstream[i] {
                Upstream::Between { j0, j1, w, idx, cw } => {
                    let mut q = [0.0; 3];
                    let mut sh = [0.0; 3];
                    for c in 0..3 {
                        q[c] = (0..4).map(|m| cw[m] * self.q[idx[m]][c]).sum();
                        sh[c] = (1.0 - w) * self.shape[j0][c] + w * self.shape[j1][c];
                    }
                    (q, sh)
                }
                Upstream::Outside { at } => ([0.0; 3], self.shape[at]),
            };
            self.q_up[i] = q_up;
            for c in 0..3 {
                let u_n = self.w[i][c] - self.shape[i][c];
                let conv = self.rigid[i][c] + self.shape[i][c] - s_up[c] + omega_dt * self.dw[i][c];
                self.base[i][c] = q_up[c] + conv + r[i][c] - u_n;
                self.shift[i][c] = if self.kin.midpoint { 0.5 * conv } else { 0.0 };
            }
        }
    }

    /// The points whose `∂u/∂θ` the next step needs (`want[i]`): those loaded now (`fn_[i] >
    /// 0`) and their two neighbours on either side along the tread line, where material
    /// enters or leaves the patch; the trial of any other point has no force to act on. A
    /// point that first touches away from the patch (a cleat's edge) starts with no deflection
    /// and the rate from its last evaluation, an error of ΩΔt ∂u/∂θ in one step's increment.
    pub fn wanted_rates(&self, fn_: &[f64], want: &mut [bool]) {
        want.iter_mut().for_each(|w| *w = false);
        for (i, &f) in fn_.iter().enumerate() {
            if f > 0.0 {
                let line = &self.kin.sorted_line[i];
                let k = line.iter().position(|&j| j == i).unwrap_or(0);
                for &j in &line[k.saturating_sub(2)..(k + 3).min(line.len())] {
                    want[j] = true;
                }
            }
        }
    }

    /// After a step's outputs: `∂u/∂θ` at the points from the step's derivative rows (`d`,
    /// the Cartesian blocks' order `BLOCK[a]·Nc + i`, `dirs` blocks).
    pub fn set_rate(&mut self, d: &[f64], dirs: usize) {
        let nc = self.nc;
        for i in 0..nc {
            for a in 0..3 {
                let b = super::normal::BLOCK[a];
                self.dw[i][a] = if b < dirs { d[b * nc + i] } else { 0.0 };
            }
        }
    }

    /// The tangential forces for given normal forces: `fn_[i]` (N, ≥ 0), tangents `t[i][c]`,
    /// `tt` the tangential compliance between points (`(c, i)` row, `(e, j)` column, index
    /// `c·Nc + i`: `t_{ic}ᵀ H₀[i, j] t_{je}`), `bn[c·Nc + i]` the tangential displacement that the
    /// normal forces cause (`t_{ic}ᵀ Σ_j H₀[i, j] n_j F_{n,j}`). Writes `ft[c·Nc + i]`, N.
    pub fn solve(&mut self, fn_: &[f64], t: &[[[f64; 3]; 2]], tt: &[f64], bn: &[f64], ft: &mut [f64], max_iter: usize) -> BrushStats {
        let (nc, nt) = (self.nc, self.nt);
        let n = nc * nt;
        let BrushScratch { b, active, idx, rhs, lu, factored, key_idx, key_stick, stick } = &mut self.scratch;
        // Trial offsets b = t·base + bn.
        for c in 0..nt {
            for i in 0..nc {
                b[c * nc + i] = dot(&t[i][c], &self.base[i]) + bn[c * nc + i] - dot(&t[i][c], &self.shift[i]);
            }
        }
        active.clear();
        active.extend((0..nc).filter(|&i| fn_[i] > 0.0));
        for i in 0..nc {
            if fn_[i] <= 0.0 {
                self.state[i] = State::Stick;
                for c in 0..nt {
                    ft[c * nc + i] = 0.0;
                }
            }
        }
        idx.clear();
        for c in 0..nt {
            idx.extend(active.iter().map(|&i| c * nc + i));
        }
        let na = idx.len();
        let mut it = 0;
        loop {
            it += 1;
            // The linear system over the active unknowns: its matrix depends on the unknowns and
            // on which of them stick, so the factors of the last one serve while those are the
            // same (the outer iterations of a step, and steps whose compliances did not change).
            rhs.clear();
            rhs.resize(na, 0.0);
            stick.clear();
            for (p, &row) in idx.iter().enumerate() {
                let i = row % nc;
                let c = row / nc;
                match self.state[i] {
                    State::Stick => {
                        rhs[p] = -self.k[i] * b[row];
                        stick.push(true);
                    }
                    State::Slip(d) => {
                        rhs[p] = self.mu * fn_[i] * d[c];
                        stick.push(false);
                    }
                }
            }
            if na > 0 {
                if !(*factored && key_idx == idx && key_stick == stick) {
                    let a = lu.matrix_mut(na);
                    for (p, &row) in idx.iter().enumerate() {
                        if stick[p] {
                            let k = self.k[row % nc];
                            for (q, &col) in idx.iter().enumerate() {
                                a[p * na + q] = k * tt[row * n + col];
                            }
                            a[p * na + p] += 1.0;
                        } else {
                            a[p * na + p] = 1.0;
                        }
                    }
                    lu.factor();
                    key_idx.clone_from(idx);
                    key_stick.clone_from(stick);
                    *factored = true;
                }
                lu.solve_in_place(rhs);
            }
            for (p, &row) in idx.iter().enumerate() {
                ft[row] = rhs[p];
            }
            // Each point's stick trial with the others' forces as they are:
            // F_tr = −(I + k T_ii)⁻¹ k (b_i + Σ_{j≠i} T_ij F_j).
            let mut changed = false;
            for &i in active.iter() {
                let k = self.k[i];
                let mut e = [0.0; 2];
                let mut tii = [[0.0; 2]; 2];
                for c in 0..nt {
                    let row = c * nc + i;
                    let mut s = b[row];
                    for &col in idx.iter() {
                        s += tt[row * n + col] * ft[col];
                    }
                    for d in 0..nt {
                        tii[c][d] = tt[row * n + d * nc + i];
                        s -= tii[c][d] * ft[d * nc + i];
                    }
                    e[c] = k * s;
                }
                let tr = if nt == 1 {
                    [-e[0] / (1.0 + k * tii[0][0]), 0.0]
                } else {
                    let (a11, a12, a21, a22) = (1.0 + k * tii[0][0], k * tii[0][1], k * tii[1][0], 1.0 + k * tii[1][1]);
                    let det = a11 * a22 - a12 * a21;
                    [-(a22 * e[0] - a12 * e[1]) / det, -(a11 * e[1] - a21 * e[0]) / det]
                };
                let mag = (tr[0] * tr[0] + tr[1] * tr[1]).sqrt();
                let limit = self.mu * fn_[i];
                let new = if mag > limit { State::Slip([tr[0] / mag, tr[1] / mag]) } else { State::Stick };
                let same = match (self.state[i], new) {
                    (State::Stick, State::Stick) => true,
                    (State::Slip(a), State::Slip(b)) => (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-12,
                    _ => false,
                };
                if !same {
                    changed = true;
                    self.state[i] = new;
                }
            }
            if !changed {
                return BrushStats { iterations: it, converged: true };
            }
            if it >= max_iter {
                return BrushStats { iterations: it, converged: false };
            }
        }
    }

    /// After a successful step: the elements' new deflections (`q = −F_t/k`, 0 out of
    /// contact), the material's `w = shape + u` (`u` the points' displacement at the step's
    /// end, `r` its part without the step's forces), and the friction dissipation: a sliding
    /// element's tip travels the distance between the stuck-tip offset and its deflection,
    /// against μF_n.
    pub fn commit(&mut self, u: &[[f64; 3]], r: &[[f64; 3]], fn_: &[f64], t: &[[[f64; 3]; 2]], ft: &[f64], dt_s: f64) {
        let (nc, nt) = (self.nc, self.nt);
        self.dissipation_w = 0.0;
        self.sliding = 0;
        if self.budget.is_some() {
            self.add_budget(u, r, fn_, t, ft, dt_s);
        }
        for i in 0..nc {
            let mut qn = [0.0; 3];
            if fn_[i] > 0.0 {
                for c in 0..nt {
                    let qc = self.deflection(i, c, t, ft);
                    for a in 0..3 {
                        qn[a] += qc * t[i][c][a];
                    }
                }
                if let State::Slip(_) = self.state[i] {
                    self.sliding += 1;
                    let mut d2 = 0.0;
                    for c in 0..nt {
                        let stuck = self.stuck(i, c, u, r, t);
                        let qc = self.deflection(i, c, t, ft);
                        d2 += (stuck - qc) * (stuck - qc);
                    }
                    self.dissipation_w += self.mu * fn_[i] * d2.sqrt() / dt_s;
                }
            } else {
                self.state[i] = State::Stick;
            }
            self.q[i] = qn;
            for a in 0..3 {
                self.w[i][a] = self.shape[i][a] + u[i][a];
            }
        }
    }
}

impl Brush {
    /// Point i's element deflection along tangent c at the step's end, from its force:
    /// `−F/k`, plus the midpoint scheme's half convective increment (its force is that of
    /// `q − c/2`).
    fn deflection(&self, i: usize, c: usize, t: &[[[f64; 3]; 2]], ft: &[f64]) -> f64 {
        -ft[c * self.nc + i] / self.k[i] + dot(&t[i][c], &self.shift[i])
    }

    /// Point i's stuck-tip deflection along tangent c at the step's end: the trial
    /// `t_c · (base_i + u_i − r_i)` (`u` the displacement at the step's end, `r` its part
    /// without the step's forces).
    fn stuck(&self, i: usize, c: usize, u: &[[f64; 3]], r: &[[f64; 3]], t: &[[[f64; 3]; 2]]) -> f64 {
        (0..3).map(|a| t[i][c][a] * (self.base[i][a] + u[i][a] - r[i][a])).sum()
    }

    /// Start summing the elements' discrete energy ([`BrushBudget`]) from the next step.
    pub fn keep_budget(&mut self) {
        self.budget = Some(BrushBudget::default());
    }

    /// This step's terms of the budget, before [`Brush::commit`] overwrites `q`.
    fn add_budget(&mut self, u: &[[f64; 3]], r: &[[f64; 3]], fn_: &[f64], t: &[[[f64; 3]; 2]], ft: &[f64], dt_s: f64) {
        let (nc, nt) = (self.nc, self.nt);
        let mut d = BrushBudget { steps: 1, ..Default::default() };
        for i in 0..nc {
            let k = self.k[i];
            d.transport_w += 0.5 * k * (dot(&self.q_up[i], &self.q_up[i]) - dot(&self.q[i], &self.q[i]));
            if fn_[i] <= 0.0 {
                // Out of contact: the element leaves the patch (its deflection becomes 0).
                d.released_w += 0.5 * k * dot(&self.q_up[i], &self.q_up[i]);
                continue;
            }
            for c in 0..nt {
                let trial = self.stuck(i, c, u, r, t);
                let (qn, qu) = (self.deflection(i, c, t, ft), dot(&t[i][c], &self.q_up[i]));
                let f = -ft[c * nc + i];
                d.work_w += f * (trial - qu);
                d.stored_w += 0.5 * k * (qn * qn - qu * qu);
                d.increments_w += f * (qn - qu) - 0.5 * k * (qn * qn - qu * qu);
                if let State::Slip(_) = self.state[i] {
                    d.sliding_w += f * (trial - qn);
                }
            }
        }
        let b = self.budget.as_mut().expect("budget on");
        b.work_w += d.work_w / dt_s;
        b.stored_w += d.stored_w / dt_s;
        b.sliding_w += d.sliding_w / dt_s;
        b.increments_w += d.increments_w / dt_s;
        b.transport_w += d.transport_w / dt_s;
        b.released_w += d.released_w / dt_s;
        b.steps += 1;
    }
}

/// What preparation builds for the brush: everything but the running state.
#[derive(Debug, Clone)]
pub struct BrushSetup {
    pub mu: f64,
    /// Tread stiffness per point, N/m.
    pub k: Vec<f64>,
    pub upstream: Vec<Upstream>,
    pub rigid: Vec<[f64; 3]>,
    pub shape: Vec<[f64; 3]>,
    /// `w` at the static start: shape + the static displacement.
    pub w0: Vec<[f64; 3]>,
    /// `∂u/∂θ` of the static displacement at the points.
    pub dw0: Vec<[f64; 3]>,
    pub kin: SpinKinematics,
}

impl BrushSetup {
    /// The brush at the static start (no deflection), `nt` tangential components per point.
    pub fn start(&self, nt: usize) -> Brush {
        let nc = self.k.len();
        Brush {
            nc,
            nt,
            mu: self.mu,
            k: self.k.clone(),
            upstream: self.upstream.clone(),
            rigid: self.rigid.clone(),
            shape: self.shape.clone(),
            q: vec![[0.0; 3]; nc],
            w: self.w0.clone(),
            dw: self.dw0.clone(),
            base: vec![[0.0; 3]; nc],
            state: vec![State::Stick; nc],
            dissipation_w: 0.0,
            sliding: 0,
            kin: self.kin.clone(),
            stencil_omega: vec![self.kin.omega_upstream; nc],
            q_up: vec![[0.0; 3]; nc],
            shift: vec![[0.0; 3]; nc],
            budget: None,
            scratch: BrushScratch::new(nc * nt),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field given at the line's points, at the upstream location: (cubic stencil, linear).
    fn at(up: Upstream, f: &[f64]) -> Option<(f64, f64)> {
        match up {
            Upstream::Between { j0, j1, w, idx, cw } => Some((idx.iter().zip(&cw).map(|(&j, &c)| c * f[j]).sum(), (1.0 - w) * f[j0] + w * f[j1])),
            Upstream::Outside { .. } => None,
        }
    }

    #[test]
    fn the_upstream_stencils_carry_a_cubic_inside_the_line_and_a_straight_line_everywhere() {
        // A non-uniform line, listed out of order (the sorting is part of what is checked).
        let theta = [0.31, -0.2, 0.0, 0.12, -0.07, 0.2, -0.33];
        let sorted = sorted_lines(&theta, &[0; 7]);
        let cubic = |x: f64| 0.4 - 1.3 * x + 2.1 * x * x - 5.0 * x * x * x;
        let line = |x: f64| 0.4 - 1.3 * x;
        let fc: Vec<f64> = theta.iter().map(|&x| cubic(x)).collect();
        let fl: Vec<f64> = theta.iter().map(|&x| line(x)).collect();
        let mut interior = 0;
        for (i, &th) in theta.iter().enumerate() {
            for omega_dt in [0.013, -0.021, 0.05] {
                let target = th - omega_dt;
                let up = upstream_on_line(&theta, &sorted[i], i, omega_dt);
                if !(-0.33..=0.31).contains(&target) {
                    assert!(at(up, &fc).is_none(), "point {i}, ΩΔt {omega_dt}: {target} lies outside the line");
                    continue;
                }
                let (c, l) = at(up, &fl).unwrap();
                assert!((c - line(target)).abs() < 1e-12 && (l - line(target)).abs() < 1e-12, "point {i}, ΩΔt {omega_dt}: a straight line at {target}: cubic {c}, linear {l}, expected {}", line(target));
                if target > -0.2 && target < 0.2 {
                    interior += 1;
                    let (c, _) = at(up, &fc).unwrap();
                    assert!((c - cubic(target)).abs() < 1e-12, "point {i}, ΩΔt {omega_dt}: the cubic at {target}: got {c}, expected {}", cubic(target));
                }
            }
        }
        assert!(interior >= 10, "only {interior} interior cases");
    }

    #[test]
    fn the_binary_search_finds_the_window_the_linear_scan_finds() {
        // A line with a repeated angle and targets on the nodes themselves, between them and
        // outside: the window (and so the stencil) must be the scan's, to the bit.
        let theta = [0.31, -0.2, 0.0, 0.12, -0.07, 0.2, -0.33, 0.12, 0.05];
        let sorted = sorted_lines(&theta, &[0; 9]);
        let mut cases = 0;
        for (i, &th) in theta.iter().enumerate() {
            let mut shifts: Vec<f64> = theta.iter().map(|&t| th - t).collect();
            shifts.extend([0.013, -0.021, 0.05, 0.7, -0.7, 1e-15]);
            for omega_dt in shifts {
                let got = upstream_on_line(&theta, &sorted[i], i, omega_dt);
                let expected = upstream_from(&theta, &sorted[i], i, omega_dt, 0);
                assert_eq!(format!("{got:?}"), format!("{expected:?}"), "point {i}, ΩΔt {omega_dt}");
                cases += 1;
            }
        }
        assert_eq!(cases, 9 * 15);
    }
}
