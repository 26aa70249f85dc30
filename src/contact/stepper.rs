//! The stepper: the state of a running simulation and its scratch buffers, advanced by one
//! [`Stepper::step`] per time step, allocation-free after construction (except the Newton
//! solver's refactorisations when the active set changes).
//!
//! One step n → n+1 (DESIGN.md §7):
//!
//! 1. **History**: `r` = the patch displacement without the step's own force — from the
//!    modal state (`r = Re(C V y)`, the fused first-order hold) or, on the Green path, the
//!    force history convolved with the patch's discrete Green's functions plus the static
//!    remainder.
//! 2. **Guard** ([`super::guards`]): `r` finite and smaller than the tyre.
//! 3. **Gap**: `g_i = y_road(s_i, z_i) − h_hub − Y_i − r_i` with `s_i = s₀ + v t + X_i`, the road
//!    height averaged or enveloped over the point's footprint. On a fixed hub's vertical modal
//!    path, 1 and 3 are done only at the points that can reach the road ([`super::reach`]);
//!    the others get the gap −∞ and a check after the solve.
//! 4. **Contact solve**: `F = p(g − H₀F)` by Newton on the active set (`H₀` the instantaneous
//!    compliance, plus `G_res` with residual flexibility).
//! 5. **Outputs** at t_n on the true state `z_n = y_n + β₁V⁻¹B F_n`: rim reactions (+ the
//!    residual's static rim reaction), the momentum balance, probes, frames.
//! 6. **Advance** the modal state: `y ← E y + (Eβ₁ + β₀) V⁻¹B F_n`.
//!
//! A moving hub (`[hub]` prescribed or quarter car) replaces the modal state by the coupled
//! tyre-and-hub state ([`super::hub::HubRun`]): its response (with the known inputs' part) is
//! `r`, its rows give the outputs, and the contact solve is the same. On the Green path a
//! moving hub's `r` is the rim-fixed tyre's history plus the rim's motion
//! ([`super::hub_green`]).

use super::coupled_foh::CoupledState;
use super::foh::StepState;
use super::general::General;
use super::hub::{contact_h0, HubRun, ROW_MOMENTUM, ROW_WRENCH};
use super::guards;
use super::history::{history_for, History};
use super::hub_green::HubGreen;
use super::newton::Newton;
use super::reach::{Reach, ReachStats};
use super::simulate::{HubRecord, Simulation, WheelSample};
use super::ContactError;
use crate::units::e1_to_iso8855;
use faer::Mat;

/// The step's forces in its Cartesian blocks: the general solve's, or the normal forces
/// themselves where the contact is +y only.
fn block_forces<'b>(general: &'b Option<General>, normal: &'b [f64]) -> &'b [f64] {
    match general {
        Some(g) => &g.fcart,
        None => normal,
    }
}

/// A moving hub's part of the stepper: the coupled tyre-and-hub state and its buffers.
struct HubPlant<'a> {
    run: &'a HubRun,
    /// The fused step's predicted coupled state.
    st: CoupledState,
    /// This step's inputs: the contact forces (the step's blocks), then the known inputs.
    u: Vec<f64>,
    /// The coupled outputs without the step's own forces: the contact responses, then the
    /// rim's height (quarter car).
    out: Vec<f64>,
    /// The output rows (hub wrench, momentum balance, hub motion) of this step.
    rows: Vec<f64>,
    /// The full state x = [q; q̇] of the last step ([`Simulation::record_state`]).
    state: Vec<f64>,
}

/// The running state of one simulation.
pub struct Stepper<'a> {
    sim: &'a Simulation,
    /// The fused step's predicted modal state y_n (see `foh`), on a fixed hub.
    y: StepState,
    /// A moving hub's coupled state (`[hub]` prescribed or quarter car), which replaces `y`.
    hub: Option<HubPlant<'a>>,
    r: Vec<f64>,
    g: Vec<f64>,
    /// Forces of the previous step (the Newton start), and of this one.
    f_prev: Vec<f64>,
    f: Vec<f64>,
    newton: Newton,
    /// Green path: the history of ΔF = F − F_s.
    history: Option<Box<dyn History + Send>>,
    /// Green path on a moving hub: the rim's motion beside the tyre's Green's functions.
    hub_green: Option<HubGreen>,
    df: Vec<f64>,
    /// The step's instantaneous compliance (h₀, + G_res with residual flexibility).
    h0: Mat<f64>,
    rim: [f64; 6],
    mom: [f64; 3],
    probe_buf: Vec<f64>,
    /// The points' ∂u/∂θ of the step (friction), the Cartesian blocks' order, and the points
    /// it is evaluated for.
    deriv_buf: Vec<f64>,
    deriv_want: Vec<bool>,
    eta_buf: Vec<f64>,
    /// Beyond the vertical (road normals, friction): the general solve and its state.
    general: Option<General>,
    /// A free wheel's spin (`[wheel] spin = "free"`).
    spin: Option<crate::wheel::FreeSpin>,
    /// The points that can reach the road (vertical contact on a fixed hub, modal path).
    reach: Option<Reach>,
    /// Newton iterations in total and at most in one step, and the worst converged residual, N.
    pub newton_total: usize,
    pub newton_max: usize,
    pub newton_worst_residual_n: f64,
}

impl<'a> Stepper<'a> {
    /// Start at the static equilibrium (the step's own fixed point under the static forces).
    pub fn new(sim: &'a Simulation) -> Stepper<'a> {
        let nc = sim.points.len();
        let y = sim.foh.start(&sim.initial_state(), &sim.forces_static_cart);
        let hub = sim.hub.as_ref().map(|run| HubPlant {
            run,
            st: run.foh.start(&run.x0, &run.u0),
            u: run.u0.clone(),
            out: vec![0.0; run.foh.n_out],
            rows: vec![0.0; run.rows.len()],
            state: Vec::new(),
        });
        let mut h0 = match (&sim.green, &hub) {
            (Some((g, _)), Some(p)) => HubGreen::compliance(p.run, g, nc),
            (Some((g, _)), None) => g.h0(),
            (None, Some(p)) => contact_h0(&p.run.foh, p.run.n_contact),
            (None, None) => sim.foh.h0.clone(),
        };
        // Residual flexibility: the truncated modes respond instantly, u = (h₀ + G_res) F + r.
        if let Some(res) = &sim.residual {
            h0 += &res.g;
        }
        let sc = &sim.scenario;
        let reach = Reach::new(sim, &h0);
        Stepper {
            sim,
            y,
            hub,
            r: vec![0.0; sim.dirs * nc],
            g: vec![0.0; nc],
            f_prev: sim.statics.forces_n.clone(),
            f: sim.statics.forces_n.clone(),
            newton: Newton::new(nc, sc.contact.newton_tol_n, sc.contact.newton_max_iter),
            history: sim.green.as_ref().map(|(g, _)| history_for(g)),
            hub_green: match (&sim.green, &sim.hub) {
                (Some((g, _)), Some(run)) => Some(HubGreen::new(run, g, nc)),
                _ => None,
            },
            df: vec![0.0; sim.green.as_ref().map_or(sim.dirs * nc, |(g, _)| g.n_points)],
            h0,
            rim: [0.0; 6],
            mom: [0.0; 3],
            probe_buf: vec![0.0; sim.probe_rows.len()],
            deriv_buf: vec![0.0; sim.deriv_rows.len()],
            deriv_want: vec![false; sim.points.len()],
            eta_buf: Vec::new(),
            general: (sim.dirs > 1).then(|| General::new(sim)),
            spin: sim.free_spin.clone(),
            reach,
            newton_total: 0,
            newton_max: 0,
            newton_worst_residual_n: 0.0,
        }
    }

    /// Step n (t = n Δt): solve the contact forces, evaluate the outputs, advance the state.
    /// With `frame`, the modal coordinates η at t_n are kept ([`Stepper::eta`]). An error
    /// ends the run (the steps before it are complete).
    pub fn step(&mut self, n: usize, frame: bool) -> Result<HubRecord, ContactError> {
        let sim = self.sim;
        let nc = sim.points.len();
        let t = n as f64 * sim.dt_s;
        // A moving hub's known inputs at t_n (gravity, a prescribed rim acceleration).
        if let Some(p) = self.hub.as_mut() {
            let nk = p.run.n_contact;
            p.run.known_at(t, &mut p.u[nk..]);
        }
        let mut green_rim_y = None;
        if let (Some(h), Some((g, rest))) = (self.history.as_mut(), &sim.green) {
            match (self.hub.as_mut(), self.hub_green.as_mut()) {
                (Some(p), Some(hg)) => {
                    // The tyre relative to its rim by its Green's functions, the rim's motion
                    // from the coupled state (contact/hub_green.rs).
                    h.response(hg.ext_mut());
                    green_rim_y = Some(hg.response(p.run, &p.st, &p.u, g, rest, &mut self.r));
                }
                _ => {
                    // r_n = Σ_{j=1}^{L−1} h_j (F_{n−j} − F_s) + (H_s − h₀) F_s.
                    h.response(&mut self.r);
                    for (ri, si) in self.r.iter_mut().zip(rest) {
                        *ri += si;
                    }
                }
            }
        } else if let Some(p) = self.hub.as_mut() {
            // The coupled response, with the known inputs' (gravity, a prescribed rim
            // acceleration) instantaneous part.
            let foh = &p.run.foh;
            let nk = p.run.n_contact;
            foh.response(&p.st, &mut p.out);
            for i in 0..foh.n_out {
                for j in nk..foh.n_in {
                    p.out[i] += foh.h0[(i, j)] * p.u[j];
                }
            }
            self.r.copy_from_slice(&p.out[..nk]);
        } else if self.reach.is_none() {
            sim.foh.response(&self.y, &mut self.r);
        }
        // A quarter car's response holds the rim's height (its last output): the guard is on
        // the tyre's deformation. A prescribed rim's motion is not in the response but beside it.
        let (rim_y, prescribed) = match &self.hub {
            Some(p) => {
                let rim = match green_rim_y {
                    Some(y) => y,
                    None if p.out.len() > p.run.n_contact => p.out[p.run.n_contact],
                    None => 0.0,
                };
                let (px, py) = p.run.prescribed_at(t);
                (rim, [px, py])
            }
            None => (0.0, [0.0; 2]),
        };
        if let Some(reach) = self.reach.as_mut() {
            // The response at the points that can reach the road, and their gaps (the road
            // query needs the hub's position, known here on a fixed hub).
            let s_hub = sim.s0_m + sim.speed_m_per_s * t;
            reach.gaps(sim, &self.y, s_hub, sim.statics.hub_height_m, &self.f_prev, &mut self.r, &mut self.g);
        }
        match self.reach.as_ref().and_then(|r| r.computed()) {
            // The far points' responses are the refresh's, checked then.
            Some(near) => guards::check_response_at(&self.r, near.iter().copied(), rim_y, &sim.points, t, n)?,
            None => guards::check_response(&self.r, rim_y, &sim.points, t, n)?,
        }
        let st = if let Some(gen) = self.general.as_mut() {
            if let (Some(sp), Some(br)) = (&self.spin, gen.brush.as_mut()) {
                br.set_spin(sp.omega);
            }
            self.f.copy_from_slice(&self.f_prev);
            gen.prescribed = prescribed;
            gen.solve(sim, &mut self.newton, &self.h0, &self.r, t, n, &mut self.f)?
        } else {
            let hub = sim.statics.hub_height_m;
            let [px, py] = prescribed;
            let s_hub = sim.s0_m + sim.speed_m_per_s * t + px;
            // With a reach, the gaps are in (above).
            if self.reach.is_none() {
                for i in 0..nc {
                    self.g[i] = sim.road_under_point(i, s_hub) - hub - py - sim.points.y_m[i] - self.r[i];
                }
            }
            self.f.copy_from_slice(&self.f_prev);
            // Only the points that can reach the road take part (the others are unloaded and
            // stay so: the same forces to the bit).
            // Of those, Newton's rows leave out the ends that even a larger total force
            // could not bring in (the same forces to the bit; done again over the span if an
            // iterate's forces exceed the cap).
            let mut st = match self.reach.as_mut() {
                Some(reach) => {
                    let (rows, cap) = reach.newton_rows(&self.g, &self.f_prev);
                    match self.newton.solve_capped(&sim.law, sim.laws.as_deref(), &self.g, &self.h0, &mut self.f, rows, cap) {
                        Some(st) => st,
                        None => {
                            reach.stats.newton_retries += 1;
                            self.f.copy_from_slice(&self.f_prev);
                            self.newton.solve_on(&sim.law, sim.laws.as_deref(), &self.g, &self.h0, &mut self.f, reach.span())
                        }
                    }
                }
                None => self.newton.solve_on(&sim.law, sim.laws.as_deref(), &self.g, &self.h0, &mut self.f, 0..nc),
            };
            if let Some(reach) = self.reach.as_mut() {
                if st.converged && !reach.confirms(&self.f) {
                    reach.redo(sim, &self.y, s_hub, hub, &self.f_prev, &mut self.r, &mut self.g);
                    guards::check_response(&self.r, 0.0, &sim.points, t, n)?;
                    self.f.copy_from_slice(&self.f_prev);
                    st = self.newton.solve(&sim.law, &self.g, &self.h0, &mut self.f);
                }
            }
            guards::check_solve(&st, t, n)?;
            st
        };
        self.newton_total += st.iterations;
        self.newton_max = self.newton_max.max(st.iterations);
        self.newton_worst_residual_n = self.newton_worst_residual_n.max(st.residual_n);
        // A moving hub: the coupled output rows on the completed step (the hub's motion is
        // needed before the moment on the displacements, which is about the moving axle).
        let mut hub_sample = None;
        if let Some(p) = self.hub.as_mut() {
            p.u[..p.run.n_contact].copy_from_slice(block_forces(&self.general, &self.f));
            p.run.rows.eval(&p.st, &p.u, &mut p.rows);
            hub_sample = Some(p.run.sample(t, &p.rows));
        }
        // With friction: the brush's new deflections from the final forces, and the moment of
        // the contact forces about the axle on the tread's displacement, which the linear rim
        // reactions leave out (second order; it is what turns a free wheel).
        let mut m_second = 0.0;
        if let Some(gen) = self.general.as_mut() {
            gen.commit(&self.h0, &self.f, sim.dt_s);
            if let Some(br) = gen.brush.as_ref() {
                // A quarter car's rim translation is in the response; a prescribed one is not.
                let rim = match (&self.hub, &hub_sample) {
                    (Some(p), Some(h)) if p.run.motion.is_none() => [h.x_m, h.y_m],
                    _ => [0.0; 2],
                };
                m_second = gen.moment_z_on_displacements(rim);
                br.wanted_rates(&self.f, &mut self.deriv_want);
            }
        }
        let f = block_forces(&self.general, &self.f);
        // Outputs at t_n, on the state z_n = y_n + β₁V⁻¹B F_n.
        let mut w = [0.0; 6];
        let total: f64 = self.f.iter().sum();
        // The momentum balance and the rim reactions: from the coupled rows on a moving hub,
        // else from the modal state's rows.
        let has_rim = match &self.hub {
            Some(p) => {
                self.mom.copy_from_slice(&p.rows[ROW_MOMENTUM..ROW_MOMENTUM + 3]);
                let has = sim.base.rim_reaction.is_some();
                if has {
                    self.rim.copy_from_slice(&p.rows[ROW_WRENCH..ROW_WRENCH + 6]);
                }
                has
            }
            None => {
                sim.mom_rows.eval(&self.y, f, &mut self.mom);
                for ax in 0..3 {
                    self.mom[ax] += f.iter().zip(&sim.mom_force[ax]).map(|(a, b)| a * b).sum::<f64>();
                }
                let has = !sim.rim_rows.is_empty();
                if has {
                    sim.rim_rows.eval(&self.y, f, &mut self.rim);
                }
                has
            }
        };
        if has_rim {
            if let Some(per_n) = sim.residual.as_ref().map(|r| r.rim_per_n.as_slice()).filter(|r| !r.is_empty()) {
                for (fi, t) in f.iter().zip(per_n) {
                    for c in 0..6 {
                        self.rim[c] += t[c] * fi;
                    }
                }
            }
            w = self.rim;
            w[5] += m_second;
            if sim.use_momentum {
                w[..3].copy_from_slice(&self.mom);
            }
        } else {
            w[..3].copy_from_slice(&self.mom);
        }
        let fi = e1_to_iso8855([w[0], w[1], w[2]]);
        let mi = e1_to_iso8855([w[3], w[4], w[5]]);
        let wrench = [fi[0], fi[1], fi[2], mi[0], mi[1], mi[2]];
        guards::check_wrench(&wrench, t, n)?;
        if let Some(h) = &hub_sample {
            guards::check_hub(h, t, n)?;
        }
        // Committed from here on: the step succeeded.
        if let Some(h) = self.history.as_mut() {
            for i in 0..f.len() {
                self.df[i] = f[i] - sim.forces_static_cart[i];
            }
            if let (Some(p), Some(hg)) = (self.hub.as_ref(), self.hub_green.as_mut()) {
                hg.push_acceleration(p.run, &p.st, &p.u, &mut self.df);
            }
            h.push(&self.df);
        }
        let (mut first, mut last, mut active) = (usize::MAX, 0, 0);
        for (i, fi) in self.f.iter().enumerate() {
            if *fi > 0.0 {
                first = first.min(i);
                last = i;
                active += 1;
            }
        }
        let length = if active > 0 { sim.points.x_m[last] - sim.points.x_m[first] + sim.points.spacing_m } else { 0.0 };
        let mom_iso = e1_to_iso8855([self.mom[0], self.mom[1], self.mom[2]]);
        let (mut shear, mut friction_power, mut wheel) = (0.0, 0.0, None);
        if let Some(gen) = self.general.as_mut() {
            shear = gen.shear_total_n(nc);
            if let Some(b) = gen.brush.as_ref() {
                friction_power = b.dissipation_w;
                // The wheel: the spin of this step, the road's moment on the tyre, and (free)
                // its advance to the next step under the tyre's moment on the rim (the rim
                // reactions' Mz with the second-order moment; the road's moment on the
                // deformed tread where a base has no rim rows).
                let m_z = gen.moment_z_reference(&sim.points.x_m, &sim.points.y_m) + m_second;
                let m_rim = if sim.rim_rows.is_empty() { m_z } else { w[5] };
                let r = sim.base.rolling_radius_m;
                let v = sim.speed_m_per_s;
                let sample = match self.spin.as_mut() {
                    Some(sp) => {
                        let s = WheelSample {
                            speed_rad_per_s: sp.omega,
                            angle_rad: sp.angle,
                            slip_ratio: WheelSample::slip(sp.omega, v, r),
                            torque_nm: sp.torque.at(t),
                            contact_moment_nm: -m_z,
                        };
                        sp.advance(t, m_rim, sim.dt_s);
                        s
                    }
                    None => {
                        let w = sim.omega_rad_per_s;
                        WheelSample { speed_rad_per_s: w, angle_rad: w * t, slip_ratio: WheelSample::slip(w, v, r), torque_nm: 0.0, contact_moment_nm: -m_z }
                    }
                };
                wheel = Some(sample);
            }
        }
        let f = block_forces(&self.general, &self.f);
        let record = HubRecord {
            t_s: t,
            wrench,
            contact_force_n: total,
            contact_length_m: length,
            points_in_contact: active,
            newton_iterations: st.iterations,
            fz_momentum_n: mom_iso[2],
            fx_momentum_n: mom_iso[0],
            hub: hub_sample,
            shear_force_n: shear,
            friction_power_w: friction_power,
            wheel,
        };
        if let Some(p) = self.hub.as_mut() {
            let run = p.run;
            if !run.probe_rows.is_empty() {
                run.probe_rows.eval(&p.st, &p.u, &mut self.probe_buf);
            }
            if !run.derivative_rows.is_empty() {
                let want = &self.deriv_want;
                run.derivative_rows.eval_where(&p.st, &p.u, &mut self.deriv_buf, |r| want[r % nc]);
            }
            if frame || sim.record_state {
                p.state = run.foh.state_of(&p.st, &p.u);
                if frame {
                    self.eta_buf.clear();
                    self.eta_buf.extend_from_slice(&p.state[..sim.base.n_modes()]);
                }
            }
            run.foh.advance(&mut p.st, &p.u);
        } else {
            if !sim.probe_rows.is_empty() {
                sim.probe_rows.eval(&self.y, f, &mut self.probe_buf);
            }
            if !sim.deriv_rows.is_empty() {
                let want = &self.deriv_want;
                sim.deriv_rows.eval_where(&self.y, f, &mut self.deriv_buf, |r| want[r % nc]);
            }
            if frame {
                let x = sim.foh.to_state(&sim.foh.state_of(&self.y, f));
                self.eta_buf.clear();
                self.eta_buf.extend_from_slice(&x[..sim.base.n_modes()]);
            }
            sim.foh.advance(&mut self.y, f);
        }
        // A loaded base's probes read from its FE state (empty offsets otherwise).
        for (p, o) in self.probe_buf.iter_mut().zip(&sim.probe_offset) {
            *p -= o;
        }
        if let Some(br) = self.general.as_mut().and_then(|g| g.brush.as_mut()) {
            br.set_rate(&self.deriv_buf, sim.dirs);
        }
        std::mem::swap(&mut self.f_prev, &mut self.f);
        Ok(record)
    }

    /// How often the step skipped the points that cannot reach the road, and refreshed
    /// ([`super::reach`]); `None` where every point is computed at every step.
    pub fn reach_stats(&self) -> Option<ReachStats> {
        self.reach.as_ref().map(|r| r.stats)
    }

    /// The contact forces of the last finished step, N (one per point).
    pub fn forces(&self) -> &[f64] {
        &self.f_prev
    }

    /// The tangential forces of the last finished step (nt·Nc: longitudinal t₁ for every
    /// point, then lateral t₂ on 3D bases), N; empty without friction.
    pub fn shear(&self) -> &[f64] {
        match &self.general {
            Some(g) if g.brush.is_some() => &g.ft,
            _ => &[],
        }
    }

    /// The brush of a run with friction (e.g. to keep its energy budget,
    /// [`super::friction::Brush::keep_budget`]).
    pub fn brush_mut(&mut self) -> Option<&mut super::friction::Brush> {
        self.general.as_mut().and_then(|g| g.brush.as_mut())
    }

    /// The probe displacements of the last finished step, m.
    pub fn probes(&self) -> &[f64] {
        &self.probe_buf
    }

    /// A moving hub's full coupled state x = [q; q̇] of the last step, when the run records
    /// it ([`Simulation::record_state`]); empty otherwise.
    pub fn state(&self) -> &[f64] {
        self.hub.as_ref().map_or(&[], |p| &p.state[..])
    }

    /// The modal coordinates η of the last step that kept a frame.
    pub fn eta(&self) -> &[f64] {
        &self.eta_buf
    }
}
