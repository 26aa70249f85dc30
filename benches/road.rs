//! Road benchmarks: 3D height queries per second on one core, and ISO 8608 generation of a
//! 1 km profile at 1 mm spacing. With `--features parry-bench`, the same queries through
//! parry3d's `HeightField` (a downward ray cast), for the choice the issue asks to measure.
//!
//! `cargo bench --bench road` (add `--features parry-bench` for the comparison).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rolltyre::road::iso8608::{self, Iso8608Spec};
use rolltyre::road::{Axis, Border, FootprintMode, Geometry, Road, Surface};

/// A belgian-block-sized grid (1001 × 341 at 1 cm) of deterministic pseudo-random heights.
fn grid() -> Road {
    let (nu, nz) = (1001, 341);
    let mut x = 0x1234_5678_u64;
    let h: Vec<f64> = (0..nu * nz)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 0.02
        })
        .collect();
    Road::new(Geometry::Surface(Surface {
        s: Axis::Uniform { first: 0.0, step: 0.01, n: nu },
        z: Axis::Uniform { first: -1.7, step: 0.01, n: nz },
        height_m: h,
        border_s: Border::default(),
        border_z: Border::default(),
    }))
}

/// Query points: a tyre's contact patch (40 points) advancing 1.1 mm per step, as at 80 km/h
/// and 20 kHz, across the grid.
fn points(n: usize) -> Vec<(f64, f64)> {
    (0..n).map(|k| ((k / 40) as f64 * 0.0011 + (k % 8) as f64 * 0.01, -0.1 + (k % 40 / 8) as f64 * 0.05)).collect()
}

fn bench_queries(c: &mut Criterion) {
    let road = grid();
    let pts = points(8000);
    let mut g = c.benchmark_group("road_3d_height");
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_function("bilinear_grid_1001x341", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(s, z) in &pts {
                acc += road.height_m(black_box(s), black_box(z));
            }
            acc
        })
    });
    g.bench_function("bilinear_grid_slope", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(s, z) in &pts {
                acc += road.slope(black_box(s), black_box(z))[0];
            }
            acc
        })
    });
    g.bench_function("footprint_envelope_10mm_x_50mm", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(s, z) in &pts {
                acc += road.footprint_height_m(black_box(s), black_box(z), 0.005, 0.025, FootprintMode::Envelope);
            }
            acc
        })
    });
    #[cfg(feature = "parry-bench")]
    {
        use parry3d::math::Vector;
        use parry3d::query::{Ray, RayCast};
        use parry3d::shape::HeightField;
        use parry3d::utils::Array2;
        let (nu, nz) = (1001usize, 341usize);
        let gsurf = match &road.geometry {
            Geometry::Surface(s) => s,
            _ => unreachable!(),
        };
        // rows advance along parry's z (our z), columns along parry's x (our s)
        let heights = Array2::from_fn(nz, nu, |i, j| gsurf.height_m[j * nz + i] as f32);
        let (lx, lz) = (10.0f32, 3.4f32);
        let hf = HeightField::new(heights, Vector::new(lx, 1.0, lz));
        g.bench_function("parry3d_heightfield_ray", |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                for &(s, z) in &pts {
                    let (x, zz) = (s as f32 - lx / 2.0, z as f32 + 1.7 - lz / 2.0);
                    let ray = Ray::new(Vector::new(x, 10.0, zz), Vector::new(0.0, -1.0, 0.0));
                    if let Some(t) = hf.cast_local_ray(black_box(&ray), 100.0, true) {
                        acc += 10.0 - t;
                    }
                }
                acc
            })
        });
    }
    g.finish();
}

fn bench_generate(c: &mut Criterion) {
    let mut g = c.benchmark_group("iso8608_generate");
    g.sample_size(10);
    let spec = Iso8608Spec { class: 'C', length_m: 1000.0, spacing_m: 0.001, seed: 1, band_cycles_per_m: None, gd_n0_m3: None };
    g.throughput(Throughput::Elements(1_000_001));
    g.bench_with_input(BenchmarkId::new("class_C", "1km_at_1mm"), &spec, |b, s| b.iter(|| iso8608::generate_heights(s).unwrap()));
    g.finish();
}

criterion_group!(benches, bench_queries, bench_generate);
criterion_main!(benches);
