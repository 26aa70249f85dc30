//! The Green's-function path on a moving hub (`solver = "green"` with `[hub]` prescribed or a
//! quarter car).
//!
//! A free vehicle has no Green's functions of its own: its rigid-body mode never decays, and the
//! body and wheel-hop modes (≈ 1 and 12 Hz) would need seconds of lags. So the path splits the
//! contact points' displacement into the rim's motion and the tyre relative to its rim:
//!
//! ```text
//! u_n = N_c a_n + Σ_{j≥0} h_j [F − F_s; ä]_{n−j} + (H_s − h₀) F_s
//! ```
//!
//! with `h_j` the rim-fixed tyre's discrete Green's functions (inverse FFT of its receptance,
//! [`crate::frequency::GreenFunctions::from_ifft_rows`]) over the contact inputs and two more
//! channels, the inertial loads `−Γ_x ẍ`, `−Γ_y ÿ` of the rim's acceleration (the same
//! first-order hold, so ä is taken linear between samples), `N_c` the contact inputs'
//! directions on the rim, and `a`, `ä` the rim's displacement and acceleration. Those come from
//! the coupled state that the step advances for its outputs anyway ([`super::hub::HubRun`]):
//! their prediction without the step's forces plus their instantaneous part `J F_n`. The step's
//! compliance is then `h₀_cc + h₀_ca J_ä + N_c J_a`, and the contact solve is the same.
//!
//! The tyre's elastic response, the part with hundreds of modes, is the Green's functions'; the
//! rim's few coordinates are the coupled state's. Against the modal path with the hub free the
//! only difference is ä's linear interpolation between samples (tests/hub_green.rs).

use super::hub::{row_direction, HubRun};
use crate::frequency::GreenFunctions;
use faer::Mat;

/// The buffers of a moving hub's Green path.
pub struct HubGreen {
    /// Contact inputs (D·Nc) before the two acceleration channels.
    n_contact: usize,
    /// Points per block.
    nc: usize,
    /// The history's response over all channels (D·Nc + 2).
    ext: Vec<f64>,
    /// Inputs with the contact forces zeroed (the known inputs kept).
    u_known: Vec<f64>,
    /// The rim's motion [x, y, ẍ, ÿ] of this step.
    motion: [f64; 4],
}

impl HubGreen {
    pub fn new(run: &HubRun, g: &GreenFunctions, nc: usize) -> HubGreen {
        assert_eq!(g.n_points, run.n_contact + 2, "a moving hub's Green's functions have the contact inputs and two acceleration channels");
        HubGreen { n_contact: run.n_contact, nc, ext: vec![0.0; g.n_points], u_known: vec![0.0; run.foh.n_in], motion: [0.0; 4] }
    }

    /// The step's compliance to its own contact forces: `h₀_cc + h₀_ca J_ä + N_c J_a`.
    pub fn compliance(run: &HubRun, g: &GreenFunctions, nc: usize) -> Mat<f64> {
        let nk = run.n_contact;
        let j = &run.rim_motion_jacobian;
        Mat::from_fn(nk, nk, |a, b| {
            let d = row_direction(a, nc);
            g.h(0, a, b) + g.h(0, a, nk) * j[(2, b)] + g.h(0, a, nk + 1) * j[(3, b)] + d[0] * j[(0, b)] + d[1] * j[(1, b)]
        })
    }

    /// The contact response without the step's own forces into `r` (D·Nc), from the history's
    /// response over all channels `ext` (written by the caller) and the static remainder.
    /// Returns the rim's predicted height (the response holds it).
    pub fn response(&mut self, run: &HubRun, st: &super::coupled_foh::CoupledState, u: &[f64], g: &GreenFunctions, rest: &[f64], r: &mut [f64]) -> f64 {
        let nk = self.n_contact;
        self.u_known.copy_from_slice(u);
        self.u_known[..nk].iter_mut().for_each(|v| *v = 0.0);
        run.rim_motion.eval(st, &self.u_known, &mut self.motion);
        let [ax, ay, accx, accy] = self.motion;
        for a in 0..nk {
            let d = row_direction(a, self.nc);
            r[a] = self.ext[a] + rest[a] + g.h(0, a, nk) * accx + g.h(0, a, nk + 1) * accy + d[0] * ax + d[1] * ay;
        }
        ay
    }

    /// The buffer that the history's response goes into (all channels).
    pub fn ext_mut(&mut self) -> &mut [f64] {
        &mut self.ext
    }

    /// The history's next input: `F − F_s` (already in `df[..D·Nc]`), then the rim's
    /// acceleration at this step with the solved forces in `u`.
    pub fn push_acceleration(&mut self, run: &HubRun, st: &super::coupled_foh::CoupledState, u: &[f64], df: &mut [f64]) {
        run.rim_motion.eval(st, u, &mut self.motion);
        df[self.n_contact] = self.motion[2];
        df[self.n_contact + 1] = self.motion[3];
    }
}
