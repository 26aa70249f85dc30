//! Build the FE ring's modal base (uniform: the cyclic-symmetry solve; graded: the dense
//! generalised eigen-solve, the cyclic one's oracle), and its Campbell diagram at 21 speeds.
use criterion::{criterion_group, criterion_main, Criterion};
use rolltyre::modal_base::ring_fe::{self, RingFeParams};
use rolltyre::modal_base::{foundation_ring_damping, Damping};
use rolltyre::rotation::{campbell, DerivativeMethod, Formulation, RotatingModel};

fn bench(c: &mut Criterion) {
    let p = RingFeParams::on_foundation();
    let mut g = c.benchmark_group("modal");
    g.sample_size(10);
    g.bench_function("fe_ring_modal_base_600dof_100modes", |b| {
        b.iter(|| ring_fe::build("ring", &p, Damping::None).unwrap())
    });
    let graded = RingFeParams { mesh_grading: 0.3, ..p.clone() };
    g.bench_function("fe_ring_modal_base_600dof_100modes_graded_dense", |b| {
        b.iter(|| ring_fe::build("ring", &graded, Damping::None).unwrap())
    });
    let base = ring_fe::build("ring", &p, foundation_ring_damping()).unwrap();
    g.bench_function("rotation_operators_100modes", |b| {
        b.iter(|| RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap())
    });
    let model = RotatingModel::new(&base, Formulation::Inertial, &base.damping, DerivativeMethod::Auto).unwrap();
    let speeds: Vec<f64> = (0..21).map(|i| 10.0 * i as f64).collect();
    g.bench_function("campbell_21_speeds_100modes", |b| b.iter(|| campbell(&base, &model, &speeds).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
