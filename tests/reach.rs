//! The reach (contact/reach.rs): the step that computes the response and the road only at the
//! points that can reach the road gives the forces of the step that computes every point, to
//! the bit, and does skip points; where the road rises ahead (a cleat) the bound fails and the
//! step refreshes in time.

use crate::util;
use rolltyre::contact::reach::{ReachStats, LOOKAHEAD_STEPS};
use rolltyre::contact::simulate::RunOutput;

/// The run of `sets` with the reach and with every point at every step (its oracle).
fn both(sets: &[&str]) -> (RunOutput, RunOutput) {
    let mut sim = util::default_sim(sets);
    let fast = sim.run(None, |_| {}).unwrap();
    sim.every_point = true;
    let full = sim.run(None, |_| {}).unwrap();
    (fast, full)
}

/// The two runs' hub records and per-point forces are bit-identical; returns the reach's counts.
fn assert_same(case: &str, fast: &RunOutput, full: &RunOutput) -> ReachStats {
    assert!(full.reach.is_none(), "{case}: the oracle run skipped points");
    let stats = fast.reach.unwrap_or_else(|| panic!("{case}: the run has no reach"));
    assert_eq!(fast.records.len(), full.records.len(), "{case}: step counts differ");
    for (a, b) in fast.records.iter().zip(&full.records) {
        for c in 0..6 {
            assert_eq!(a.wrench[c].to_bits(), b.wrench[c].to_bits(), "{case}: t = {}: wrench[{c}] got {:e}, expected {:e}", a.t_s, a.wrench[c], b.wrench[c]);
        }
        assert_eq!(a.points_in_contact, b.points_in_contact, "{case}: t = {}: points in contact", a.t_s);
        assert_eq!(a.newton_iterations, b.newton_iterations, "{case}: t = {}: Newton iterations", a.t_s);
    }
    let nc = fast.forces.len() / fast.records.len();
    for (k, (a, b)) in fast.forces.iter().zip(&full.forces).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "{case}: step {}, point {}: force got {a:e} N, expected {b:e} N", k / nc + 1, k % nc);
    }
    stats
}

#[test]
fn skipping_the_points_clear_of_the_road_gives_the_full_steps_forces_to_the_bit() {
    // The default ring on class C at 60 km/h: 13 of the 41 points loaded on average.
    let (fast, full) = both(&["duration_s=0.3"]);
    let s = assert_same("class C", &fast, &full);
    let share = s.skipped as f64 / s.point_steps as f64;
    let steps = fast.records.len();
    assert!(share > 0.3, "class C: the reach skipped only {:.1} % of the point-steps ({s:?})", 100.0 * share);
    assert!(s.refreshes < steps / 10, "class C: {} refreshes in {steps} steps ({s:?})", s.refreshes);
    // With residual flexibility (H₀ + G_res) and the footprint envelope.
    let (fast, full) = both(&["duration_s=0.1", "contact.residual_flexibility=true", "contact.footprint=\"envelope\""]);
    let s = assert_same("residual flexibility, envelope", &fast, &full);
    assert!(s.skipped > 0, "residual flexibility: nothing skipped ({s:?})");
}

#[test]
fn a_cleat_ahead_of_the_patch_fails_the_bound_and_the_step_refreshes_in_time() {
    // A 10 mm cleat at 30 km/h: the front points, clear of the level road, meet it before the
    // loaded ones do; their bound (the road's highest node over the next LOOKAHEAD_STEPS' travel)
    // must take them back in before they touch.
    let road = "road={ spacing_m = 0.001, lead_in_m = 1.0, section = [{ kind = \"cleat\", height_m = 0.01, length_m = 0.02 }, { kind = \"flat\", length_m = 5.0 }] }";
    let (fast, full) = both(&["speed_kmh=30", road, "duration_s=0.25", "road_start_m=0.85"]);
    let s = assert_same("cleat", &fast, &full);
    let peak = full.records.iter().map(|r| r.contact_force_n).fold(0.0, f64::max);
    let before = full.records[0].contact_force_n;
    assert!(peak > 1.3 * before, "the cleat was not met: peak contact force {peak:.0} N against {before:.0} N at the start");
    assert!(s.skipped > s.point_steps / 4, "cleat: the reach skipped only {} of {} point-steps", s.skipped, s.point_steps);
    // More refreshes than the travel alone asks for (one per LOOKAHEAD_STEPS steps): the cleat
    // failed bounds.
    let travel = fast.records.len() / LOOKAHEAD_STEPS as usize + 1;
    assert!(s.refreshes > travel, "cleat: {} refreshes, the travel alone makes {travel} ({s:?})", s.refreshes);
}

#[test]
fn a_3d_base_on_a_3d_road_skips_by_the_surface_ceiling() {
    // The shipped torus with a wide window over the 3D half-width cleat (a grid: the surface's
    // ceiling over each footprint's cells).
    let sets = [
        "tyre=torus-coarse",
        "road=roads/cleat-right-half-3d.road.toml",
        "speed_kmh=20",
        "duration_s=0.2",
        "load_n=2000",
        "contact.window_deg=60",
        "contact.stiffness_n_per_m=1e5",
        "contact.footprint_half_width_m=0.02",
        "road_start_m=0.5",
    ];
    let (fast, full) = both(&sets);
    let s = assert_same("3D", &fast, &full);
    assert!(s.skipped > 0, "3D: nothing skipped ({s:?})");
    let mx = full.records.iter().map(|r| r.wrench[3].abs()).fold(0.0, f64::max);
    assert!(mx > 1.0, "3D: the half-width cleat did not roll the tyre (|Mx| ≤ {mx:.3} N·m)");
}

