//! The contact solve beyond the vertical: forces along each point's road normal and, with
//! friction, tangential forces from the brush — one implicit step (DESIGN.md §7a).
//!
//! Unknowns: the normal forces `F_n` (Nc) and the tangential forces `F_t` (1 or 2 per point).
//! The displacement of the points at the step's end is `u = r + H₀ f`, with the Cartesian
//! force vector `f = Σ_i (F_{n,i} n_i + Σ_c F_{t,ic} t_ic)`. Block Gauss–Seidel between the two:
//!
//! 1. normal: `F_n = p(γ − N F_n)`, `γ_i = (h_i − h_hub − Y_i) n_{y,i} − n_i · (r_i + (H₀ f_t)_i)`,
//!    `N_ij = n_iᵀ H₀[i, j] n_j` — Newton on the active set, as the vertical contact;
//! 2. tangential: the brush's stick/slip solve with the normal forces' tangential displacement
//!    `t · (H₀ f_n)` ([`super::friction::Brush::solve`]);
//!
//! until the tangential forces change by less than the Newton tolerance (or the next change is
//! predicted below it: see the loop). Without friction
//! one normal solve is the step.

use super::friction::{Brush, BrushStats};
use super::guards;
use super::newton::{Newton, NewtonStats};
use super::normal::{smoothed_slopes, Frame, BLOCK};
use super::projection::Compliances;
use crate::scenario::params::NormalMode;
use super::simulate::Simulation;
use super::ContactError;
use faer::Mat;

/// How far clear of the road, m, an unloaded point must be for its compliances to be left
/// out of the step's rebuild: far more than the displacement that one step's change of the
/// forces can cause through the instantaneous compliance.
const CANDIDATE_MARGIN_M: f64 = 2e-3;

/// Scratch and state of the general contact solve.
pub struct General {
    pub dirs: usize,
    pub nt: usize,
    pub frames: Vec<Frame>,
    frames_set: bool,
    /// `N`, `T` and the cross compliances `NT`, `TN` along the frames.
    comp: Compliances,
    /// `NT F_t` (Nc), scratch.
    un: Vec<f64>,
    /// The range of points that can touch in this step (from the candidates).
    near: std::ops::Range<usize>,
    gv: Vec<f64>,
    gamma: Vec<f64>,
    pub rc: Vec<[f64; 3]>,
    /// The points that can touch in this step (loaded, or within CANDIDATE_MARGIN_M), and
    /// their indices (scratch of the compliances' rebuild).
    candidate: Vec<bool>,
    cand: Vec<usize>,
    /// Cartesian forces (D·Nc) and displacements.
    pub fcart: Vec<f64>,
    ucart: Vec<f64>,
    /// Tangential forces (nt·Nc), the previous iterate, the normal forces' tangential part.
    pub ft: Vec<f64>,
    ft_new: Vec<f64>,
    bn: Vec<f64>,
    pub brush: Option<Brush>,
    /// The frames' tangents (for the brush) and the points' displacement at the step's end:
    /// scratch, kept so that the step allocates nothing.
    frames_t: Vec<[[f64; 3]; 2]>,
    u_end: Vec<[f64; 3]>,
    /// A prescribed rim displacement (e1 x, y) at this step, m: the road is looked up under
    /// the moved rim, and the brush sees the points move with it (0 on a fixed hub or a quarter
    /// car, whose rim motion is in the response `r`).
    pub prescribed: [f64; 2],
    /// The points' motion as the brush sees it (`r` plus the prescribed rim displacement).
    rb: Vec<[f64; 3]>,
}

impl General {
    pub fn new(sim: &Simulation) -> General {
        let nc = sim.points.len();
        let dirs = sim.dirs;
        let nt = sim.tangent_dirs();
        General {
            dirs,
            nt,
            frames: vec![Frame::LEVEL; nc],
            frames_set: false,
            comp: Compliances::new(nc, nt, dirs),
            un: vec![0.0; nc],
            near: 0..nc,
            gv: vec![0.0; nc],
            gamma: vec![0.0; nc],
            rc: vec![[0.0; 3]; nc],
            candidate: vec![true; nc],
            cand: Vec::with_capacity(nc),
            fcart: sim.forces_static_cart.clone(),
            ucart: vec![0.0; dirs * nc],
            ft: vec![0.0; nt * nc],
            ft_new: vec![0.0; nt * nc],
            bn: vec![0.0; nt * nc],
            brush: sim.brush.as_ref().map(|b| b.start(nt)),
            frames_t: vec![Frame::LEVEL.t; nc],
            u_end: vec![[0.0; 3]; nc],
            prescribed: [0.0; 2],
            rb: vec![[0.0; 3]; nc],
        }
    }

    /// Cartesian force vector from normal forces `fnr` and tangential `ft` (none without friction).
    fn assemble(&mut self, nc: usize, fnr: &[f64], ft: Option<&[f64]>) {
        self.fcart.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..nc {
            let fr = &self.frames[i];
            let mut v = [0.0; 3];
            for a in 0..3 {
                v[a] += fnr[i] * fr.n[a];
            }
            if let Some(t) = ft {
                for c in 0..self.nt {
                    for a in 0..3 {
                        v[a] += t[c * nc + i] * fr.t[c][a];
                    }
                }
            }
            for a in 0..3 {
                if BLOCK[a] < self.dirs {
                    self.fcart[BLOCK[a] * nc + i] = v[a];
                }
            }
        }
    }

    fn cart(&self, x: &[f64], nc: usize, i: usize) -> [f64; 3] {
        let mut v = [0.0; 3];
        for a in 0..3 {
            if BLOCK[a] < self.dirs {
                v[a] = x[BLOCK[a] * nc + i];
            }
        }
        v
    }

    /// Solve step n's forces: `r` the patch response without the step's force (D·Nc),
    /// `f` (Nc) the normal forces (start guess in, solution out). Returns the normal solve's
    /// statistics (iterations summed over the outer iterations).
    pub fn solve(&mut self, sim: &Simulation, newton: &mut Newton, h0: &Mat<f64>, r: &[f64], t_s: f64, step: usize, f: &mut [f64]) -> Result<NewtonStats, ContactError> {
        let sc = &sim.scenario;
        let nc = sim.points.len();
        let hub = sim.statics.hub_height_m;
        let [px, py] = self.prescribed;
        let s_hub = sim.s0_m + sim.speed_m_per_s * t_s + px;
        let lateral = self.dirs == 3;
        let hl = sim.half_length_m.max(0.5 * sim.road.spacing_m());
        let hw = if sc.contact.footprint_half_width_m > 0.0 {
            sc.contact.footprint_half_width_m
        } else {
            0.5 * sim.road.lateral_spacing_m().unwrap_or(0.0)
        };
        let mut changed = !self.frames_set;
        for i in 0..nc {
            let (s, z) = (s_hub + sim.points.x_m[i], sc.road_offset_m + sim.points.z_m[i]);
            self.gv[i] = sim.road_under_point(i, s_hub) - hub - py - sim.points.y_m[i];
            self.rc[i] = self.cart(r, nc, i);
            self.rb[i] = [self.rc[i][0] + px, self.rc[i][1] + py, self.rc[i][2]];
            // A point more than CANDIDATE_MARGIN_M clear of the road, and unloaded, cannot touch
            // in this step: its frame and its rows of N and T are left as they were (they meet
            // no force).
            let was = self.candidate[i];
            self.candidate[i] = !self.frames_set || f[i] > 0.0 || self.gv[i] - self.rc[i][1] > -CANDIDATE_MARGIN_M;
            if !self.candidate[i] {
                continue;
            }
            // Its rows were left out while it could not touch: rebuild them.
            changed |= !was;
            let fr = match sim.normal_mode {
                NormalMode::Vertical => Frame::LEVEL,
                NormalMode::Road => {
                    let (a, b) = smoothed_slopes(&sim.road, s, z, hl, hw, sim.half_length_m, sc.contact.footprint_half_width_m, sim.footprint);
                    Frame::from_slopes(a, b, lateral)
                }
            };
            if fr != self.frames[i] {
                changed = true;
                self.frames[i] = fr;
                self.frames_t[i] = fr.t;
            }
        }
        // The points that can touch lie in this range: the displacements the outer iterations
        // need (γ, the brush's offsets) and Newton's overlaps are summed over it alone. Beyond
        // it the forces are 0 and stay 0.
        let near = match (self.candidate.iter().position(|&c| c), self.candidate.iter().rposition(|&c| c)) {
            (Some(a), Some(b)) => a..b + 1,
            _ => 0..0,
        };
        self.near = near.clone();
        if changed {
            self.frames_set = true;
            self.cand.clear();
            self.cand.extend((0..nc).filter(|&i| self.candidate[i]));
            self.comp.rebuild(h0, &self.frames, &self.cand, near.clone());
            newton.clear_cache();
            if let Some(br) = self.brush.as_mut() {
                br.compliances_changed();
            }
        }
        if let Some(br) = self.brush.as_mut() {
            br.predict(&self.rb, &self.candidate);
        }
        let max_outer = sc.contact.friction.max_iter;
        let mut total = NewtonStats { iterations: 0, residual_n: 0.0, converged: true };
        let mut prev_delta = f64::INFINITY;
        for outer in 0..max_outer {
            // Normal: γ with the tangential forces' displacement along the normals, `NT F_t`.
            cross_offsets(&self.comp.nt, &self.ft, nc, 1, near.clone(), &mut self.un);
            for i in 0..nc {
                let fr = &self.frames[i];
                let ru = self.rc[i];
                self.gamma[i] = self.gv[i] * fr.n[1] - (fr.n[0] * ru[0] + fr.n[1] * ru[1] + fr.n[2] * ru[2]) - self.un[i];
            }
            let st = newton.solve_on(&sim.law, sim.laws.as_deref(), &self.gamma, &self.comp.n, f, near.clone());
            guards::check_solve(&st, t_s, step)?;
            total.iterations += st.iterations;
            total.residual_n = total.residual_n.max(st.residual_n);
            if self.brush.is_none() {
                break;
            }
            // Tangential: the normal forces' tangential displacement `TN F_n`, then stick/slip.
            cross_offsets(&self.comp.tn, f, nc, self.nt, near.clone(), &mut self.bn);
            let br = self.brush.as_mut().expect("friction");
            let bs: BrushStats = br.solve(f, &self.frames_t, &self.comp.t, &self.bn, &mut self.ft_new, max_outer);
            if !bs.converged {
                return Err(ContactError::Numerical(format!(
                    "t = {t_s:.6} s (step {step}): the stick/slip sets did not settle in {} iterations (contact.friction.max_iter)",
                    bs.iterations
                )));
            }
            let delta = self.ft.iter().zip(&self.ft_new).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            std::mem::swap(&mut self.ft, &mut self.ft_new);
            // Converged when the tangential forces change by less than the tolerance, or when
            // the next change is predicted below it: the stick/slip sets stayed as they were,
            // and the iteration contracts by at least half, so the changes still to come sum to
            // at most ρ δ / (1 − ρ) ≤ 2 ρ δ ≤ 2 tol (on the class C road the changes fall
            // 10 N → 5e-2 → 2e-4 N, and the fourth iteration only confirmed the third).
            let tol = sc.contact.newton_tol_n;
            let contracting = bs.iterations <= 1 && delta <= 0.5 * prev_delta;
            if outer > 0 && (delta <= tol || (contracting && delta * delta <= tol * prev_delta)) {
                break;
            }
            prev_delta = delta;
            if outer + 1 == max_outer {
                return Err(ContactError::NoConvergence { t_s, step, iterations: outer + 1, residual_n: delta });
            }
        }
        let ft = std::mem::take(&mut self.ft);
        self.assemble(nc, f, if self.brush.is_some() { Some(&ft[..]) } else { None });
        self.ft = ft;
        Ok(total)
    }

    /// After a successful step: the brush's new deflections from the final forces.
    pub fn commit(&mut self, h0: &Mat<f64>, f: &[f64], dt_s: f64) {
        let nc = f.len();
        if self.brush.is_none() {
            return;
        }
        // The displacements at the points that could touch (0 beyond: those points are clear of
        // the road by more than this step's forces can move them, and their `w` only enters a
        // trial that meets no force).
        offsets_on(|q| h0.col_as_slice(q), &self.fcart, nc, self.dirs, self.near.clone(), &mut self.ucart);
        for i in 0..nc {
            let h = self.cart(&self.ucart, nc, i);
            self.u_end[i] = [self.rb[i][0] + h[0], self.rb[i][1] + h[1], self.rb[i][2] + h[2]];
        }
        let br = self.brush.as_mut().unwrap();
        br.commit(&self.u_end, &self.rb, f, &self.frames_t, &self.ft, dt_s);
    }

    /// The first-order part of the road's moment about the hub's axis (+z of e1): the forces
    /// on the points' reference positions `(x_m, y_m)`, `Σ_i (X_i f_y − Y_i f_x)`, N·m. With
    /// [`General::moment_z_on_displacements`] it makes the moment on the deformed tread, the
    /// free wheel's driving moment.
    pub fn moment_z_reference(&self, x_m: &[f64], y_m: &[f64]) -> f64 {
        let nc = x_m.len();
        (0..nc)
            .map(|i| {
                let f = self.cart(&self.fcart, nc, i);
                x_m[i] * f[1] - y_m[i] * f[0]
            })
            .sum()
    }

    /// After [`General::commit`]: the second-order part of the road's moment, the moment
    /// of the road's forces on the points' displacements alone, `Σ_i (u_x f_y − u_y f_x)`,
    /// N·m. A linear model's rim reactions balance the forces on the reference geometry
    /// (`Σ X × f`); the forces act on the deformed tread, and this is what the carcass's
    /// prestress by them carries to the rim on top (in free rolling on the default ring,
    /// 3.9 N·m: the whole of the road's moment that the rim reactions missed). `rim`: the
    /// rim's translation (e1 x, y) that the response `r` holds (a quarter car's hub), taken
    /// off so that the moment is about the moving axle; 0 on a fixed or prescribed hub.
    pub fn moment_z_on_displacements(&self, rim: [f64; 2]) -> f64 {
        let nc = self.rc.len();
        (0..nc)
            .map(|i| {
                let f = self.cart(&self.fcart, nc, i);
                let u = self.cart(&self.ucart, nc, i);
                let (ux, uy) = (self.rc[i][0] + u[0] - rim[0], self.rc[i][1] + u[1] - rim[1]);
                ux * f[1] - uy * f[0]
            })
            .sum()
    }

    /// Total longitudinal (t₁) tangential force, N.
    pub fn shear_total_n(&self, nc: usize) -> f64 {
        self.ft[..nc].iter().sum()
    }
}

/// `out = X f` for a cross compliance `X` stored by columns of `blocks · Nc` rows (one column
/// per force in `f`): the rows `b·Nc + i` of each block for `i` in `points`, over the nonzero
/// forces in ascending order; the other rows are 0 (their points cannot touch).
fn cross_offsets(x: &[f64], f: &[f64], nc: usize, blocks: usize, points: std::ops::Range<usize>, out: &mut [f64]) {
    let rows = blocks * nc;
    offsets_on(|q| &x[q * rows..(q + 1) * rows], f, nc, blocks, points, out)
}

/// [`cross_offsets`] with the matrix's columns given by `col` (e.g. H₀'s); built for AVX2
/// where the CPU has it (the same operations in the same order: the same bits).
fn offsets_on<'m>(col: impl Fn(usize) -> &'m [f64], f: &[f64], nc: usize, blocks: usize, points: std::ops::Range<usize>, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::has_avx2() {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { offsets_on_avx2(col, f, nc, blocks, points, out) };
    }
    offsets_on_body(col, f, nc, blocks, points, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn offsets_on_avx2<'m>(col: impl Fn(usize) -> &'m [f64], f: &[f64], nc: usize, blocks: usize, points: std::ops::Range<usize>, out: &mut [f64]) {
    offsets_on_body(col, f, nc, blocks, points, out)
}

#[inline(always)]
fn offsets_on_body<'m>(col: impl Fn(usize) -> &'m [f64], f: &[f64], nc: usize, blocks: usize, points: std::ops::Range<usize>, out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (q, &fq) in f.iter().enumerate() {
        if fq != 0.0 {
            let col = col(q);
            for b in 0..blocks {
                let r = b * nc + points.start..b * nc + points.end;
                for (o, h) in out[r.clone()].iter_mut().zip(&col[r]) {
                    *o += h * fq;
                }
            }
        }
    }
}
