//! The order a sweep's runs start in, and the queue that hands them to the threads.
//!
//! With the runs split in halves between two threads (rayon's splitting of a list), the
//! thread with the costlier half finishes alone: on the 12-run sweep of the README one
//! thread's class C runs took 60 ms longer than the other's class A runs. A queue that hands
//! each free thread the next run, costliest first (list scheduling, longest processing time
//! first), leaves at the end only the cheap runs, whose differences are small.
//!
//! The cost of a run is not known before it runs; [`cost_key`] ranks the runs by what sets it:
//! the work per step (steps × contact points × modal states, and the friction step's extra),
//! then, between runs of the same work, how fast the road moves the patch (the speed times
//! the RMS slope of the road's centre line over the run's travel): on a rougher road and at a
//! higher speed the contact changes its points more often, and the solve refactorises more.

use crate::contact::simulate::Simulation;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The friction step's instructions against the frictionless step's on the default ring
/// (docs/performance.md: about 236 k against 43 k): the weight of a run with friction or
/// road normals.
const GENERAL_STEP_WEIGHT: f64 = 5.5;

/// At most this many road samples per run for [`cost_key`]: a long run's key costs no more
/// than a short one's.
const MAX_SLOPE_SAMPLES: usize = 100_000;

/// The ranking key of a run: (work per run, road input rate), both larger for costlier runs.
/// The road's slope is taken from heights at its own spacing along the run's travel (a
/// coarser one past 100 000 samples), so the key reads only the part of the road the
/// run covers.
pub fn cost_key(sim: &Simulation) -> (f64, f64) {
    let general = if sim.dirs > 1 { GENERAL_STEP_WEIGHT } else { 1.0 };
    let work = sim.n_steps as f64 * sim.points.len() as f64 * sim.foh.n_states() as f64 * general;
    let travel = sim.speed_m_per_s * sim.n_steps as f64 * sim.dt_s;
    let steps = ((travel / sim.road.spacing_m()).ceil() as usize).clamp(1, MAX_SLOPE_SAMPLES);
    let ds = travel / steps as f64;
    if !(ds > 0.0) {
        return (work, 0.0);
    }
    let height = |k: usize| sim.road.height_m(sim.s0_m + k as f64 * ds, 0.0);
    let mut sum = 0.0;
    let mut last = height(0);
    for k in 1..=steps {
        let h = height(k);
        let slope = (h - last) / ds;
        sum += slope * slope;
        last = h;
    }
    (work, sim.speed_m_per_s * (sum / steps as f64).sqrt())
}

/// The indices of `keys` costliest first (ties keep their order).
pub fn costliest_first(keys: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| keys[b].0.total_cmp(&keys[a].0).then(keys[b].1.total_cmp(&keys[a].1)));
    order
}

/// `work(k)` for every k in `order`, on the pool's threads: each thread takes the next index
/// in `order` when it is free. The results come back by index (`k`, not the position in
/// `order`); `order` must be a permutation of `0..order.len()`.
pub fn run_in_order<R: Send>(pool: &rayon::ThreadPool, order: &[usize], work: impl Fn(usize) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<R>>> = order.iter().map(|_| Mutex::new(None)).collect();
    let threads = pool.current_num_threads().min(order.len()).max(1);
    pool.scope(|s| {
        for _ in 0..threads {
            s.spawn(|_| loop {
                let p = next.fetch_add(1, Ordering::Relaxed);
                let Some(&k) = order.get(p) else { break };
                let r = work(k);
                *slots[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            });
        }
    });
    slots.into_iter().map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()).expect("every run of the order ran")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_costliest_run_starts_first_and_every_result_comes_back_by_index() {
        let keys = [(1.0, 5.0), (2.0, 0.0), (1.0, 7.0), (2.0, 3.0)];
        let order = costliest_first(&keys);
        assert_eq!(order, vec![3, 1, 2, 0], "got {order:?}, expected [3, 1, 2, 0]");
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let started = Mutex::new(Vec::new());
        let out = run_in_order(&pool, &order, |k| {
            started.lock().unwrap().push(k);
            10 * k
        });
        assert_eq!(out, vec![0, 10, 20, 30], "results by index: got {out:?}");
        let started = started.into_inner().unwrap();
        // Each thread takes the next of the order: the first two started are the two costliest.
        let mut first_two = started[..2].to_vec();
        first_two.sort();
        assert_eq!(first_two, vec![1, 3], "started {started:?}: expected runs 3 and 1 first");
    }
}
