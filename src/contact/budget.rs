//! The memory a run's records will take, estimated before the first step and refused beyond
//! [`MAX_RECORD_BYTES`], so that a run too long to hold (`--set duration_s=4999` on a long
//! road) is refused with a clear error instead of aborting with "memory allocation of
//! 32793440000 bytes failed".
//!
//! A run keeps, per step, one [`HubRecord`], the contact force of every point and every probe;
//! per frame (`output.frame_rate_hz`) the modal coordinates, and for `response.npz` the full
//! response `u = Φη` of every DOF. All of it is held until the outputs are written.

use super::simulate::{HubRecord, Simulation};
use super::ContactError;

/// At most this many bytes of records per run (4 GiB). The estimate is exact for the records
/// the time loop reserves; the outputs then stream from them.
pub const MAX_RECORD_BYTES: u64 = 4 << 30;

/// Bytes of the records of a run of `steps` steps with `points` contact points and `probes`
/// probes, `frames` frames of `modes` modal coordinates (and, with `npz`, `dofs` response
/// values each).
pub fn record_bytes(steps: u64, points: u64, probes: u64, frames: u64, modes: u64, dofs: u64, npz: bool) -> u64 {
    let per_step = std::mem::size_of::<HubRecord>() as u64 + 8 * (points + probes);
    let per_frame = 8 * (1 + modes + if npz { dofs } else { 0 });
    steps.saturating_mul(per_step).saturating_add(frames.saturating_mul(per_frame))
}

/// Refuse a prepared run whose records exceed [`MAX_RECORD_BYTES`], naming `duration_s` and
/// `sample_rate_hz` (and `output.frame_rate_hz` when the frames are the bulk).
pub fn check(sim: &Simulation, npz: bool) -> Result<(), ContactError> {
    let sc = &sim.scenario;
    let steps = sim.n_steps as u64;
    let frames = if sc.output.frame_rate_hz > 0.0 { (sc.duration_s * sc.output.frame_rate_hz).ceil() as u64 + 1 } else { 0 };
    // The normal force of every point, and with friction or road normals its tangential
    // blocks too (the shear record).
    let (points, probes) = ((sim.points.len() * sim.dirs) as u64, sc.output.probes.len() as u64);
    let bytes = record_bytes(steps, points, probes, frames, sim.base.n_modes() as u64, sim.base.n_dofs() as u64, npz);
    if bytes <= MAX_RECORD_BYTES {
        return Ok(());
    }
    let frames_part = record_bytes(0, 0, 0, frames, sim.base.n_modes() as u64, sim.base.n_dofs() as u64, npz);
    let advice = if frames_part > bytes / 2 { "lower output.frame_rate_hz, shorten duration_s" } else { "shorten duration_s or lower sample_rate_hz" };
    Err(ContactError::field(
        &sc.source,
        "duration_s",
        format!(
            "{} s at sample_rate_hz = {} Hz: the run's records would take {:.1} GB ({steps} steps × {points} contact points and {probes} probes, {frames} frames), more than the limit of {:.1} GB: {advice}",
            sc.duration_s,
            sc.sample_rate_hz,
            bytes as f64 / 1e9,
            MAX_RECORD_BYTES as f64 / 1e9
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate of the issue's run: 4999 s at 20 kHz with the 41 points of the default
    /// window is 99 980 000 steps × (the record + 41 forces) — the allocation that failed
    /// (32 793 440 000 bytes for the forces alone) plus the records.
    #[test]
    fn record_bytes_of_the_issue_run_exceed_the_limit() {
        let steps = 4999 * 20000;
        let b = record_bytes(steps, 41, 0, 0, 100, 600, false);
        let forces = 32_793_440_000u64;
        assert_eq!(b, forces + steps * std::mem::size_of::<HubRecord>() as u64, "got {b}");
        assert!(b > MAX_RECORD_BYTES);
        // the default scenario: 1 s at 20 kHz, a few tens of MB
        let d = record_bytes(20000, 41, 0, 0, 100, 600, false);
        assert!(d < 50_000_000, "default run: {d} bytes (a record is {} bytes)", std::mem::size_of::<HubRecord>());
    }
}
