//! The time loop of a run whose hub moves: the same implicit contact step as the rim-fixed
//! loop, on the coupled tyre-and-hub state ([`super::hub::HubRun`]).
//!
//! Per step: the predicted contact response `r` (tyre modes, the rim's motion and the known
//! inputs' instantaneous part), the gap `g = y_road − h_hub − Y − r` (− the prescribed height),
//! Newton on `F = p(g − H₀ F)`, the outputs on the completed state, then the fused advance.

use super::hub::{contact_h0, HubRun, ROW_MOMENTUM, ROW_WRENCH};
use super::newton::Newton;
use super::simulate::{Frames, HubRecord, RunOutput, Simulation};
use super::ContactError;
use crate::units::e1_to_iso8855;
use crate::Error;
use std::sync::atomic::{AtomicBool, Ordering};

impl Simulation {
    /// Step a coupled run (see the module doc); same contract as [`Simulation::run_partial`].
    pub(super) fn run_coupled(&self, hub: &HubRun, interrupt: Option<&AtomicBool>, mut progress: impl FnMut(f64)) -> (RunOutput, Option<Error>) {
        let start = std::time::Instant::now();
        let sc = &self.scenario;
        let nc = self.points.len();
        let m = self.base.n_modes();
        let foh = &hub.foh;
        let n_in = foh.n_in;
        let mut u_prev = hub.u0.clone();
        let mut u = u_prev.clone();
        let mut st = foh.start(&hub.x0, &u_prev);
        // The contact points' responses, then the rim's height (quarter car) when it is an output.
        let mut r = vec![0.0; foh.n_out];
        let mut g = vec![0.0; nc];
        let mut f = vec![0.0; nc];
        let mut rows = vec![0.0; hub.rows.len()];
        let mut newton = Newton::new(nc, sc.contact.newton_tol_n, sc.contact.newton_max_iter);
        let mut h0 = contact_h0(foh, nc);
        if let Some(res) = &self.residual {
            h0 += &res.g;
        }
        let rim_res = self.residual.as_ref().map(|r| r.rim_per_n.as_slice()).filter(|r| !r.is_empty());
        let has_rim = self.base.rim_reaction.is_some();
        let mut records = Vec::with_capacity(self.n_steps);
        let mut forces = Vec::with_capacity(self.n_steps * nc);
        let mut probes = Vec::with_capacity(self.n_steps * self.probe_q.len());
        let mut states = Vec::new();
        let stride = if sc.output.frame_rate_hz > 0.0 { (sc.sample_rate_hz / sc.output.frame_rate_hz).round().max(1.0) as usize } else { 0 };
        let mut frames = (stride > 0).then(|| Frames { t_s: Vec::new(), eta: Vec::new() });
        let (mut ntot, mut nmax, mut worst) = (0usize, 0usize, 0.0f64);
        let mut cut = None;
        let mut failure: Option<Error> = None;
        let report_every = (self.n_steps / 100).max(1);
        let hub_height = self.statics.hub_height_m;
        for n in 1..=self.n_steps {
            let t = n as f64 * self.dt_s;
            if n % 256 == 0 && interrupt.is_some_and(|a| a.load(Ordering::Relaxed)) {
                cut = Some(t - self.dt_s);
                break;
            }
            hub.known_at(t, &mut u[nc..]);
            foh.response(&st, &mut r);
            for i in 0..foh.n_out {
                for j in nc..n_in {
                    r[i] += foh.h0[(i, j)] * u[j];
                }
            }
            let (px, py) = hub.prescribed_at(t);
            // Guard after the state update: the tyre's deformation at the contact points (their
            // response less the rim's rigid motion, which may be large on a real road) must
            // stay finite and smaller than the tyre itself.
            let rim = if foh.n_out > nc { r[nc] } else { 0.0 };
            if let Some((i, v)) = r[..nc].iter().enumerate().find(|(i, v)| !((**v - rim).abs() < self.points.y_m[*i].abs())) {
                failure = Some(if v.is_finite() {
                    ContactError::Diverged { t_s: t, step: n, quantity: "contact-point deformation", point: i, value: *v - rim, limit: self.points.y_m[i].abs() }
                } else {
                    ContactError::NonFinite { t_s: t, step: n, quantity: "contact-point displacement (coupled tyre-and-hub state)" }
                }
                .into());
                cut = Some(t - self.dt_s);
                break;
            }
            let s_hub = self.s0_m + self.speed_m_per_s * t + px;
            for i in 0..nc {
                g[i] = self.road_under_point(i, s_hub) - hub_height - py - self.points.y_m[i] - r[i];
            }
            f.copy_from_slice(&u_prev[..nc]);
            let sol = newton.solve(&self.law, &g, &h0, &mut f);
            if !sol.converged {
                failure = Some(if !sol.residual_n.is_finite() {
                    ContactError::NonFinite { t_s: t, step: n, quantity: "contact force" }.into()
                } else {
                    ContactError::NoConvergence { t_s: t, step: n, iterations: sol.iterations, residual_n: sol.residual_n }.into()
                });
                cut = Some(t - self.dt_s);
                break;
            }
            ntot += sol.iterations;
            nmax = nmax.max(sol.iterations);
            worst = worst.max(sol.residual_n);
            u[..nc].copy_from_slice(&f);
            hub.rows.eval(&st, &u, &mut rows);
            let mom = [rows[ROW_MOMENTUM], rows[ROW_MOMENTUM + 1]];
            let mut w = [0.0; 6];
            if has_rim {
                w.copy_from_slice(&rows[ROW_WRENCH..ROW_WRENCH + 6]);
                if let Some(per_n) = rim_res {
                    for (fi, tr) in f.iter().zip(per_n) {
                        for c in 0..6 {
                            w[c] += tr[c] * fi;
                        }
                    }
                }
            } else {
                w[0] = mom[0];
                w[1] = mom[1];
            }
            let fi = e1_to_iso8855([w[0], w[1], w[2]]);
            let mi = e1_to_iso8855([w[3], w[4], w[5]]);
            let wrench = [fi[0], fi[1], fi[2], mi[0], mi[1], mi[2]];
            let sample = hub.sample(t, &rows);
            if wrench.iter().any(|x| !x.is_finite()) || !(sample.y_m.is_finite() && sample.sprung_acc_m_per_s2.is_finite()) {
                failure = Some(ContactError::NonFinite { t_s: t, step: n, quantity: "hub wrench or hub motion (coupled state)" }.into());
                cut = Some(t - self.dt_s);
                break;
            }
            let (mut first, mut last, mut active) = (usize::MAX, 0, 0);
            for (i, fi) in f.iter().enumerate() {
                if *fi > 0.0 {
                    first = first.min(i);
                    last = i;
                    active += 1;
                }
            }
            let length = if active > 0 { self.points.x_m[last] - self.points.x_m[first] + self.points.spacing_m } else { 0.0 };
            let mom_iso = e1_to_iso8855([mom[0], mom[1], 0.0]);
            records.push(HubRecord {
                t_s: t,
                wrench,
                contact_force_n: f.iter().sum(),
                contact_length_m: length,
                points_in_contact: active,
                newton_iterations: sol.iterations,
                fz_momentum_n: mom_iso[2],
                fx_momentum_n: mom_iso[0],
                hub: Some(sample),
                shear_force_n: 0.0,
                friction_power_w: 0.0,
                wheel: None,
            });
            forces.extend_from_slice(&f);
            let want_frame = frames.is_some() && n % stride.max(1) == 0;
            if self.record_state || want_frame || !self.probe_q.is_empty() {
                let x = foh.state_of(&st, &u);
                for q in &self.probe_q {
                    probes.push(q.iter().zip(&x[..m]).map(|(a, b)| a * b).sum());
                }
                if let (Some(fr), true) = (frames.as_mut(), want_frame) {
                    fr.t_s.push(t);
                    fr.eta.extend_from_slice(&x[..m]);
                }
                if self.record_state {
                    states.extend_from_slice(&x);
                }
            }
            foh.advance(&mut st, &u);
            std::mem::swap(&mut u_prev, &mut u);
            if n % report_every == 0 {
                progress(t);
            }
        }
        let stopped_by = failure.as_ref().map(|e| e.to_string());
        let out = RunOutput {
            records,
            forces,
            shear: Vec::new(),
            frames,
            probes,
            cut_short_at_s: cut,
            stopped_by,
            newton_total: ntot,
            newton_max: nmax,
            newton_worst_residual_n: worst,
            wall_s: start.elapsed().as_secs_f64(),
            states,
        };
        (out, failure)
    }
}
