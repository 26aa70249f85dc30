//! Receptance of a 40 × 40 contact sub-block at 4096 frequencies: direct solve vs pole–residue,
//! 100 and 300 modes, one and two threads.
//!
//! Run: `cargo bench --bench frequency`. Set `ROLLTYRE_BENCH_QUICK=1` to time the direct
//! method at 300 modes on 512 of the 4096 frequencies (reported per 4096 by scaling).

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use rolltyre::frequency::{probe_rows, DirectReceptance, Patch, Poles};
use rolltyre::modal_base::ring_fe::{self, RingFeParams};
use rolltyre::modal_base::{foundation_ring_damping, ModalBase};
use rolltyre::rotation::{DerivativeMethod, Formulation, RotatingModel};
use std::time::Duration;

fn setup(modes: usize) -> (ModalBase, RotatingModel, faer::Mat<f64>) {
    let p = RingFeParams { modes, ..RingFeParams::on_foundation() };
    let base = ring_fe::build("ring-fe-foundation", &p, foundation_ring_damping()).unwrap();
    let model = RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap();
    // 40 patch points round the contact node: the first 40 of ±36° on the 1.8° grid.
    let patch = Patch::angular_window(&base, -std::f64::consts::FRAC_PI_2, 36.1f64.to_radians()).unwrap();
    let probes = patch.probes(&base).unwrap();
    assert!(probes.len() >= 40);
    let rows = probe_rows(&base, &probes[..40]);
    (base, model, rows)
}

fn bench(c: &mut Criterion) {
    let nf = 4096;
    let w: Vec<f64> = (0..nf).map(|k| 2.0 * std::f64::consts::PI * 2000.0 * k as f64 / nf as f64).collect();
    let omega = -100.0;
    let mut g = c.benchmark_group("receptance_40x40_4096f");
    g.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(100)).measurement_time(Duration::from_secs(2));
    for modes in [100usize, 300] {
        let (_b, model, rows) = setup(modes);
        let direct = DirectReceptance::new(&model, omega, rows.as_ref(), rows.as_ref());
        let poles = Poles::new(&model, omega).unwrap();
        let pr = poles.project(rows.as_ref(), rows.as_ref());
        g.bench_function(format!("eigen_and_project_m{modes}"), |b| {
            b.iter(|| Poles::new(&model, omega).unwrap().project(rows.as_ref(), rows.as_ref()))
        });
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            g.bench_function(format!("modal_m{modes}_t{threads}"), |b| b.iter(|| pool.install(|| pr.sweep(&w))));
            let quick = modes == 300 && std::env::var("ROLLTYRE_BENCH_QUICK").is_ok();
            let wd: &[f64] = if quick { &w[..512] } else { &w };
            let name = if quick { format!("direct_m{modes}_t{threads}_512f") } else { format!("direct_m{modes}_t{threads}") };
            g.bench_function(name, |b| b.iter(|| pool.install(|| direct.sweep(wd).unwrap())));
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
