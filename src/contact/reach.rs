//! Which contact points can reach the road in a step, so that the step computes the patch
//! response and the road height only at those (the vertical contact on a fixed hub, modal
//! path: the default run, and the 3D bases with their hundreds of patch points).
//!
//! A patch is laid out wider than the contact, so that the contact can move and grow in it;
//! on the default ring 13 of its 41 points carry load on average, and the outer ones are
//! centimetres clear of the road. For those the step needs only to know that they stay clear.
//!
//! **The bound.** At a *refresh* (step m) every point's response `r_i^m = Re(c_i · y^m)` and
//! gap are computed as in the full step. Between refreshes, point i's response moves by at
//! most `|r_i^n − r_i^m| ≤ ‖c_i‖₂ ‖y^n − y^m‖₂` (Cauchy–Schwarz on the split re/im rows),
//! and while the hub has moved less than [`LOOKAHEAD_STEPS`] steps of travel the road under
//! the point is at most `R_i`, the highest road node over the footprints it passes in that
//! travel ([`crate::road::Geometry::height_ceiling_m`]). So its gap is at most
//!
//! ```text
//! ḡ_i^n = R_i − h_hub − Y_i − r_i^m + ‖c_i‖₂ δ_n,   δ_n = ‖y^n − y^m‖₂ (2n flops per step).
//! ```
//!
//! A point unloaded at the refresh whose `ḡ_i ≤ −(margin_i + room_i)` then is *far* while its
//! `ḡ_i ≤ −margin_i` (a refresh when not): the step skips its response and its road query
//! and gives the solve the gap −∞ (out of contact). After the solve, the
//! forces' own displacement there, `|(H₀F)_i| ≤ max_j |H₀_ij| ΣF`, is checked to keep it clear
//! ([`Reach::confirms`]); where any bound fails, the step is done again with every point (a
//! refresh). The solve then meets the same system as the full step (a far point is out of
//! contact in both and its force stays zero), so the forces are those of the full step; the
//! tests check it to the bit. [`Simulation::every_point`] is the oracle: every point at every step.
//!
//! **The room.** `room_i` is how far point i's response may move before its bound fails: too
//! little, and the bounds fail and refresh often; too much, and points that cannot touch are
//! computed at every step. It is taken from the run's own motion: `ROOM_SAFETY · ρ_i · δ̂`,
//! with `δ̂` the largest δ of the last interval between refreshes (twice it when a bound
//! ended that interval early), at most [`ROOM_M`] (the first interval's, before any motion is
//! known). The margin is [`MARGIN_FORCE`] times the forces' own displacement bound
//! `max_j |H₀_ij| ΣF` at the refresh's forces, between [`MARGIN_MIN_M`] and [`MARGIN_M`]. Whatever
//! the room and the margin, the bounds are checked at every step and after every solve, so
//! they move the cost, never the forces.

use super::foh::{FohModal, StepState};
use super::simulate::Simulation;
use faer::Mat;

/// How far below the road's reach a far point's gap bound must stay, m, at most: more than the
/// forces' own displacement at a point out of contact (`max_j |H₀_ij| ΣF`, 0.1 mm at 3.5 kN on
/// the default ring), so that the check after the solve rarely fails. Each refresh takes
/// [`MARGIN_FORCE`] times that displacement at the last step's forces, between
/// [`MARGIN_MIN_M`] and this.
pub const MARGIN_M: f64 = 1e-3;

/// A far point's margin over the forces' own displacement at the refresh: the check after the
/// solve holds while the total force stays below this many times the refresh's.
pub const MARGIN_FORCE: f64 = 3.0;

/// The least margin, m (a tyre off the road at the refresh carries no force).
pub const MARGIN_MIN_M: f64 = 1e-4;

/// How much further below a point's bound must be at a refresh to count as far, at most: the
/// room its response has to move (`ρ_i δ`) before the bound fails and forces a refresh (see
/// the module doc for the room each refresh takes).
pub const ROOM_M: f64 = 3e-3;

/// The room's factor over the motion of the last interval, `ρ_i δ̂`.
pub const ROOM_SAFETY: f64 = 1.5;

/// The travel over which a refresh's road bounds hold, in steps: longer bounds fewer
/// refreshes but a rougher road ceiling. 16 by instructions per step on class C
/// (docs/performance.md): on the 3D patch 284 k at 64, 273 k at 32, 259 k at 16, 251 k at 8,
/// 261 k at 4; on the ring 41.3 k at 64, 41.1 k at 32, 41.3 k at 16, 42.1 k at 8.
pub const LOOKAHEAD_STEPS: f64 = 16.0;

/// Counts over a run, for the bench and the tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReachStats {
    /// Steps that computed every point (the first, the hub's travel, a bound that failed).
    pub refreshes: usize,
    /// Steps whose solve was done again with every point (the check after the solve failed).
    pub redone: usize,
    /// Point-steps skipped, and point-steps in all.
    pub skipped: usize,
    pub point_steps: usize,
    /// Rows of the Newton solves summed over the steps ([`Reach::newton_rows`]), and the
    /// solves done again over the whole span because an iterate's forces exceeded the cap.
    pub newton_rows: usize,
    pub newton_retries: usize,
}

/// The cap on the forces of a step's Newton iterates, over the last step's total: the rows
/// left out of the solve are those that no forces up to it can bring into contact.
pub const NEWTON_CAP: f64 = 1.5;

/// The reach of a run's patch: the far points and their bounds since the last refresh.
pub struct Reach {
    /// `‖c_i‖₂` (with a relative slack for rounding) and `max_j |H₀_ij|` per point.
    rho: Vec<f64>,
    h0_row_max: Vec<f64>,
    /// The state and hub position at the last refresh.
    y_re: Vec<f64>,
    y_im: Vec<f64>,
    s_ref: f64,
    lookahead_m: f64,
    /// `ḡ_i` without the `ρ_i δ` term, for the far points, and how far below the road each
    /// must stay (its margin, set at the refresh).
    bound: Vec<f64>,
    margin: Vec<f64>,
    /// The total force up to which a step that kept its far points (each `ḡ_i ≤ −margin_i`)
    /// needs no check after the solve: `min_i margin_i / max_j |H₀_ij|` over the far points,
    /// less 1e-9 of it for the rounding (then `max_j |H₀_ij| ΣF ≤ margin_i` for each).
    total_ok: f64,
    far: Vec<usize>,
    near: Vec<usize>,
    /// δ of this step (0 at a refresh), its largest value since the last refresh, and the
    /// δ̂ the room is taken from (∞ before the first interval: the room is then `ROOM_M`).
    delta: f64,
    peak: f64,
    expected: f64,
    /// No refresh yet.
    stale: bool,
    /// This step refreshed: every gap is the full step's, none is −∞.
    refreshed: bool,
    pub stats: ReachStats,
}

impl Reach {
    /// The reach of `sim` with the step's compliance `h0`, or `None` where the step must
    /// compute every point (a moving hub, the Green path, beyond the vertical, a loaded
    /// base's shifted laws, a road without a cheap ceiling) or the run asks for that
    /// ([`Simulation::every_point`]).
    pub fn new(sim: &Simulation, h0: &Mat<f64>) -> Option<Reach> {
        if sim.every_point || sim.hub.is_some() || sim.green.is_some() || sim.dirs != 1 || sim.laws.is_some() {
            return None;
        }
        sim.road.geometry.height_ceiling_m(0.0, 0.0, 0.0, 0.0)?;
        let nc = sim.points.len();
        let n = sim.foh.n_states();
        let rho = sim.foh.response_row_norms().into_iter().map(|v| v * (1.0 + 1e-9)).collect();
        let h0_row_max = (0..nc).map(|i| (0..nc).map(|j| h0[(i, j)].abs()).fold(0.0, f64::max)).collect();
        Some(Reach {
            rho,
            h0_row_max,
            y_re: vec![0.0; n],
            y_im: vec![0.0; n],
            s_ref: 0.0,
            lookahead_m: LOOKAHEAD_STEPS * sim.speed_m_per_s * sim.dt_s,
            bound: vec![0.0; nc],
            margin: vec![MARGIN_M; nc],
            total_ok: 0.0,
            far: Vec::with_capacity(nc),
            near: Vec::with_capacity(nc),
            delta: 0.0,
            peak: 0.0,
            expected: f64::INFINITY,
            stale: true,
            refreshed: false,
            stats: ReachStats::default(),
        })
    }

    /// The range of the points that can reach the road this step (the far ones inside it
    /// have the gap −∞), for [`super::newton::Newton::solve_on`]; every loaded point of the
    /// last step lies in it.
    pub fn span(&self) -> std::ops::Range<usize> {
        match (self.near.first(), self.near.last()) {
            (Some(&a), Some(&b)) => a..b + 1,
            _ => 0..0,
        }
    }

    /// The rows of this step's Newton solve and the cap on its iterates' `Σ|F|`
    /// ([`super::newton::Newton::solve_capped`]): within the span, from the first to the last
    /// point that is loaded (`f_prev`) or whose gap `g_i` the forces' own displacement,
    /// at most `max_j |H₀_ij| · cap` with `cap` = [`NEWTON_CAP`] times the last step's total,
    /// could close. The others near the road are unloaded and stay so through the solve.
    pub fn newton_rows(&mut self, g: &[f64], f_prev: &[f64]) -> (std::ops::Range<usize>, f64) {
        let span = self.span();
        // The loaded points lie in the span.
        let cap = NEWTON_CAP * f_prev[span.clone()].iter().map(|v| v.abs()).sum::<f64>();
        // A relative slack for the rounding of the residual's sum; NaN keeps a row in.
        let reach = cap * (1.0 + 1e-9);
        let h = &self.h0_row_max;
        let can = |i: &usize| f_prev[*i] != 0.0 || !(g[*i] + h[*i] * reach <= 0.0);
        let rows = match span.clone().find(can) {
            Some(a) => a..span.clone().rev().find(can).map_or(a, |b| b) + 1,
            None => span.start..span.start,
        };
        self.stats.newton_rows += rows.len();
        (rows, cap)
    }

    /// This step's response `r` and gaps `g` (−∞ at the far points) with the hub at road
    /// coordinate `s_hub` and height `hub`; `f_prev` the last step's forces.
    pub fn gaps(&mut self, sim: &Simulation, y: &StepState, s_hub: f64, hub: f64, f_prev: &[f64], r: &mut [f64], g: &mut [f64]) {
        let nc = r.len();
        self.stats.point_steps += nc;
        let moved = s_hub - self.s_ref;
        let travelled = !(moved >= 0.0 && moved <= self.lookahead_m);
        if travelled && !self.stale {
            // The interval ran its travel: its motion sizes the next room.
            self.end_interval(false);
        }
        let mut fresh = self.stale || travelled;
        if !fresh {
            let mut d2 = 0.0;
            for ((a, b), (c, e)) in y.re.iter().zip(&y.im).zip(self.y_re.iter().zip(&self.y_im)) {
                d2 += (a - c) * (a - c) + (b - e) * (b - e);
            }
            self.delta = d2.sqrt() * (1.0 + 1e-9);
            self.peak = self.peak.max(self.delta);
            // NaN fails the test too, and refreshes: the full step's guards then see it.
            fresh = !self.far.iter().all(|&i| self.bound[i] + self.rho[i] * self.delta <= -self.margin[i]);
            if fresh {
                self.end_interval(true);
            }
        }
        if fresh {
            self.refresh(sim, y, s_hub, hub, f_prev, r, g);
            return;
        }
        self.refreshed = false;
        let foh: &FohModal = &sim.foh;
        foh.response_rows(y, &self.near, r);
        for &i in &self.near {
            g[i] = sim.road_under_point(i, s_hub) - hub - sim.points.y_m[i] - r[i];
        }
        for &i in &self.far {
            g[i] = f64::NEG_INFINITY;
        }
        self.stats.skipped += self.far.len();
    }

    /// Every point's response and gap, as the full step; the far points and their bounds
    /// for the steps to come.
    #[allow(clippy::too_many_arguments)]
    fn refresh(&mut self, sim: &Simulation, y: &StepState, s_hub: f64, hub: f64, f_prev: &[f64], r: &mut [f64], g: &mut [f64]) {
        let sc = &sim.scenario;
        let pts = &sim.points;
        sim.foh.response(y, r);
        self.far.clear();
        self.near.clear();
        let (hl, hw) = (sim.half_length_m.abs(), sc.contact.footprint_half_width_m.abs());
        let total: f64 = f_prev.iter().map(|v| v.abs()).sum();
        let mut total_ok = f64::INFINITY;
        for i in 0..r.len() {
            // The gap, in the full step's order of operations (its bits), and its bound with the
            // ceiling in place of the road.
            g[i] = sim.road_under_point(i, s_hub) - hub - pts.y_m[i] - r[i];
            let (s, z) = (s_hub + pts.x_m[i], sc.road_offset_m + pts.z_m[i]);
            let ceiling = sim.road.geometry.height_ceiling_m(s - hl, s + hl + self.lookahead_m, z - hw, z + hw);
            let room = self.room(i);
            let margin = MARGIN_M.min((MARGIN_FORCE * self.h0_row_max[i] * total).max(MARGIN_MIN_M));
            match ceiling.map(|c| c - hub - pts.y_m[i] - r[i]) {
                Some(bound) if f_prev[i] == 0.0 && bound <= -margin - room => {
                    self.bound[i] = bound;
                    self.margin[i] = margin;
                    self.far.push(i);
                    total_ok = total_ok.min(margin / self.h0_row_max[i]);
                }
                _ => self.near.push(i),
            }
        }
        self.total_ok = total_ok * (1.0 - 1e-9);
        self.y_re.copy_from_slice(&y.re);
        self.y_im.copy_from_slice(&y.im);
        self.s_ref = s_hub;
        self.delta = 0.0;
        self.peak = 0.0;
        self.stale = false;
        self.refreshed = true;
        self.stats.refreshes += 1;
    }

    /// The motion of the interval that ends sizes the next one's room: its largest δ, or twice
    /// that when a bound failed (`by_bound`: the motion outgrew the room).
    fn end_interval(&mut self, by_bound: bool) {
        self.expected = if by_bound { 2.0 * self.peak } else { self.peak };
    }

    /// Point i's room at a refresh, m: `ROOM_SAFETY ρ_i δ̂`, at most `ROOM_M` (and `ROOM_M`
    /// before any interval has ended; a NaN δ̂ gives `ROOM_M` too).
    fn room(&self, i: usize) -> f64 {
        ROOM_M.min(ROOM_SAFETY * self.rho[i] * self.expected)
    }

    /// After the solve: whether the forces `f` keep every far point out of contact with its
    /// true gap (`ḡ_i + max_j |H₀_ij| ΣF ≤ 0`). When not, the caller redoes the step through
    /// [`Reach::redo`].
    pub fn confirms(&self, f: &[f64]) -> bool {
        if self.refreshed || self.far.is_empty() {
            return true;
        }
        let total: f64 = f.iter().sum();
        // Within `total_ok` the gaps' test at the start of the step implies this one
        // (`ḡ_i + ρ_i δ ≤ −margin_i` and `max_j |H₀_ij| ΣF ≤ margin_i`).
        if total <= self.total_ok {
            return true;
        }
        self.far.iter().all(|&i| self.bound[i] + self.rho[i] * self.delta + self.h0_row_max[i] * total <= 0.0)
    }

    /// The points whose response this step computed: every point after a refresh, else the
    /// near ones (the far points keep the responses of the refresh).
    pub fn computed(&self) -> Option<&[usize]> {
        (!self.refreshed).then_some(&self.near[..])
    }

    /// The step again with every point (the check after the solve failed).
    pub fn redo(&mut self, sim: &Simulation, y: &StepState, s_hub: f64, hub: f64, f_prev: &[f64], r: &mut [f64], g: &mut [f64]) {
        self.stats.redone += 1;
        self.stats.skipped -= self.far.len();
        self.refresh(sim, y, s_hub, hub, f_prev, r, g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_far_point(bound: f64, rho: f64, h0_row_max: f64, delta: f64) -> Reach {
        Reach {
            rho: vec![rho, 1.0],
            h0_row_max: vec![h0_row_max, 1.0],
            y_re: vec![],
            y_im: vec![],
            s_ref: 0.0,
            lookahead_m: 0.0,
            bound: vec![bound, 0.0],
            margin: vec![MARGIN_M; 2],
            total_ok: MARGIN_M / h0_row_max * (1.0 - 1e-9),
            far: vec![0],
            near: vec![1],
            delta,
            peak: delta,
            expected: f64::INFINITY,
            stale: false,
            refreshed: false,
            stats: ReachStats::default(),
        }
    }

    #[test]
    fn the_room_follows_the_last_intervals_motion_and_doubles_when_a_bound_ended_it() {
        // ρ = 2 (point 0) and 1 (point 1).
        let mut r = one_far_point(-1.5e-3, 2.0, 1e-7, 0.0);
        assert_eq!(r.room(0), ROOM_M, "before any interval: got {}, expected ROOM_M", r.room(0));
        // An interval that ran its travel with δ at most 1e-4: 1.5 · 2 · 1e-4 = 3e-4 m.
        r.peak = 1e-4;
        r.end_interval(false);
        let (got, expected) = (r.room(0), ROOM_SAFETY * 2.0 * 1e-4);
        assert!((got - expected).abs() <= 1e-18, "by travel: got {got}, expected {expected}");
        assert!((r.room(1) - ROOM_SAFETY * 1e-4).abs() <= 1e-18, "point 1: got {}", r.room(1));
        // A bound ended it at δ = 2e-4: twice that, 1.5 · 2 · 4e-4 = 1.2e-3 m.
        r.peak = 2e-4;
        r.end_interval(true);
        let (got, expected) = (r.room(0), ROOM_SAFETY * 2.0 * 4e-4);
        assert!((got - expected).abs() <= 1e-18, "by a bound: got {got}, expected {expected}");
        // Large motion is capped at ROOM_M, and a NaN δ gives ROOM_M.
        r.peak = 1.0;
        r.end_interval(false);
        assert_eq!(r.room(0), ROOM_M, "capped: got {}", r.room(0));
        r.peak = f64::NAN;
        r.end_interval(true);
        assert_eq!(r.room(0), ROOM_M, "NaN: got {}", r.room(0));
    }

    #[test]
    fn the_check_after_the_solve_takes_the_forces_own_displacement_at_a_far_point() {
        // ḡ = −1.5 mm + ρδ (0.2 mm) + max|H₀_ij| ΣF: clear at 5 kN (+0.5 mm → −0.8 mm), not at
        // 15 kN (+1.5 mm → +0.2 mm). Point 1 is near: its own bound does not count.
        let r = one_far_point(-1.5e-3, 2.0, 1e-7, 1e-4);
        assert!(r.confirms(&[0.0, 5000.0]), "5 kN: ḡ = -0.8 mm should confirm");
        assert!(!r.confirms(&[0.0, 15000.0]), "15 kN: ḡ = +0.2 mm should not confirm");
        // Above `total_ok` (10 kN here) by the full check: 12 kN gives −0.1 mm.
        assert!(r.total_ok < 12000.0, "total_ok {} should be below 12 kN", r.total_ok);
        assert!(r.confirms(&[0.0, 12000.0]), "12 kN: ḡ = -0.1 mm should confirm");
        // Up to `total_ok` the full check holds wherever the gaps' test did, its worst case
        // being ḡ + ρδ = −margin exactly.
        let w = one_far_point(-MARGIN_M - 2.0 * 1e-4, 2.0, 1e-7, 1e-4);
        assert!(w.bound[0] + w.rho[0] * w.delta <= -w.margin[0], "the case must pass the gaps' test");
        for k in 0..=1000 {
            let t = w.total_ok * k as f64 / 1000.0;
            let full = w.bound[0] + w.rho[0] * w.delta + w.h0_row_max[0] * t;
            assert!(full <= 0.0, "total {t} N within total_ok {}: the full check gives {full:e} > 0", w.total_ok);
        }
        // A refreshed step computed every point: nothing to confirm.
        let mut r = r;
        r.refreshed = true;
        assert!(r.confirms(&[0.0, 15000.0]), "a refresh has no far point to check");
    }
}
