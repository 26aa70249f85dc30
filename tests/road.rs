//! Road stage: readers, queries, ISO 8608, IRI, the shared real files, and the CLI.
//!
//! Expected values are computed here, independently of the code under test (own Welch
//! periodogram, own RK4 Golden Car, own big-endian decoding of the CRG data).

use crate::util::{self, TempDir};
use rolltyre::road::iso8608::{self, Iso8608Spec};
use rolltyre::road::{self, iri, load_road, FootprintMode, Road, RoadError};
use std::path::{Path, PathBuf};

// ---------- helpers ----------

/// Tiny deterministic generator for test inputs (SplitMix64, independent copy).
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn write(dir: &TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn load_err(p: &Path) -> String {
    match load_road(p) {
        Ok(r) => panic!("{}: expected an error, got {}", p.display(), r.describe()),
        Err(e) => e.to_string(),
    }
}

/// `message` names the file and a position (":LINE:" or "byte N").
fn assert_located(msg: &str, file: &str, position: &str) {
    assert!(msg.contains(file), "message does not name the file {file}: {msg}");
    assert!(msg.contains(position), "message does not give the position '{position}': {msg}");
}

fn shared_roads() -> Option<PathBuf> {
    let d = util::shared_dir().join("roads");
    if d.join("crg").is_dir() && d.join("measured").is_dir() {
        return Some(d);
    }
    if util::under_ci() {
        panic!("{} is missing: the shared road files are required under CI", d.display());
    }
    eprintln!("skipping: {} not present", d.display());
    None
}

/// Independent Welch estimate: Hann window, mean removed, 50 % overlap, one-sided (m³).
fn welch(h: &[f64], dx: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    use rustfft::num_complex::Complex;
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(seg);
    let w: Vec<f64> = (0..seg).map(|i| (std::f64::consts::PI * i as f64 / seg as f64).sin().powi(2)).collect();
    let u: f64 = w.iter().map(|x| x * x).sum();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut k = 0;
    let mut start = 0;
    while start + seg <= h.len() {
        let x = &h[start..start + seg];
        let m = x.iter().sum::<f64>() / seg as f64;
        let mut buf: Vec<Complex<f64>> = x.iter().zip(&w).map(|(v, wi)| Complex::new((v - m) * wi, 0.0)).collect();
        fft.process(&mut buf);
        for (a, c) in acc.iter_mut().zip(&buf) {
            *a += c.norm_sqr();
        }
        k += 1;
        start += seg / 2;
    }
    let n: Vec<f64> = (1..seg / 2).map(|i| i as f64 / (seg as f64 * dx)).collect();
    let g: Vec<f64> = (1..seg / 2).map(|i| 2.0 * dx * acc[i] / (u * k as f64)).collect();
    (n, g)
}

// ---------- ISO 8608 ----------

#[test]
fn iso8608_profiles_for_classes_a_to_e_lie_in_their_class_bounds_and_fit_back() {
    let (dx, len) = (0.05, 1000.0);
    for (k, class) in ['A', 'B', 'C', 'D', 'E'].into_iter().enumerate() {
        let spec = Iso8608Spec { class, length_m: len, spacing_m: dx, seed: 7 + k as u64, band_cycles_per_m: None, gd_n0_m3: None };
        let road = iso8608::generate(&spec).unwrap();
        let (_, h) = road.centre_line();
        let (n, g) = welch(&h, dx, 4096);
        let (lo, hi) = iso8608::class_bounds_m3(class).unwrap();
        // third-octave bands over 0.05..2.83 cycles/m (above four Welch lines of 0.0049)
        let mut c = 0.05 * 2f64.powf(1.0 / 6.0);
        let mut checked = 0;
        while c < 2.83 {
            let (a, b) = (c / 2f64.powf(1.0 / 6.0), c * 2f64.powf(1.0 / 6.0));
            let v: Vec<f64> = n.iter().zip(&g).filter(|(f, _)| **f >= a && **f < b).map(|(f, p)| p * (f / 0.1).powi(2)).collect();
            let gd = v.iter().sum::<f64>() / v.len() as f64;
            assert!(gd > lo && gd < hi, "class {class}: band {c:.3} cycles/m: Gd(n0) got {gd:.3e}, expected in ({lo:.3e}, {hi:.3e})");
            checked += 1;
            c *= 2f64.powf(1.0 / 3.0);
        }
        assert!(checked >= 15, "{checked} bands checked");
        let (fn_, fg) = iso8608::welch_psd(&h, dx, iso8608::default_segment(h.len()));
        let fit = iso8608::fit_class(&fn_, &fg, None).unwrap();
        let mean = iso8608::class_gd_n0_m3(class).unwrap();
        assert_eq!(fit.class, class, "fitted Gd(n0) {:.3e}, class mean {mean:.3e}", fit.gd_n0_m3);
        // deterministic amplitudes: the fit lands close to the class mean (stated tolerance 25 %)
        assert!((fit.gd_n0_m3 / mean - 1.0).abs() < 0.25, "class {class}: fitted {:.3e}, expected {mean:.3e}", fit.gd_n0_m3);
    }
}

#[test]
fn iso8608_generator_is_seeded_and_matches_the_direct_cosine_sum() {
    let spec = Iso8608Spec { class: 'C', length_m: 40.0, spacing_m: 0.1, seed: 42, band_cycles_per_m: None, gd_n0_m3: None };
    let a = iso8608::generate_heights(&spec).unwrap();
    let b = iso8608::generate_heights(&spec).unwrap();
    assert_eq!(a, b, "same seed must give the same profile");
    let c = iso8608::generate_heights(&Iso8608Spec { seed: 43, ..spec.clone() }).unwrap();
    assert!(a.iter().zip(&c).any(|(x, y)| (x - y).abs() > 1e-6));
    let scale = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for j in [0usize, 1, 17, 200, 400] {
        let direct = iso8608::generate_direct_at(&spec, j as f64 * 0.1);
        assert!((a[j] - direct).abs() < 1e-12 * scale.max(1e-3) * 1e3, "x = {}: fft {} direct {}", j as f64 * 0.1, a[j], direct);
    }
    // pinned first values: a change of the PRNG or the phase order shows up here
    let first = iso8608::SplitMix64(0).next_u64();
    assert_eq!(first, 0xE220_A839_7B1D_CDAF, "SplitMix64(0) first output");
}

// ---------- IRI ----------

/// Golden Car, displacement form, RK4 at `sub` steps per sample, input = the 250 mm
/// moving-average profile, linear between samples. Returns IRI in m/km.
fn iri_rk4(y: &[f64], dx: f64, sub: usize) -> f64 {
    let (k1, k2, c, mu, v) = (653.0, 63.3, 6.0, 0.15, 80.0 / 3.6);
    let k = ((0.25 / dx).round() as usize).max(1);
    let ys: Vec<f64> = (0..=y.len() - 1 - k).map(|i| y[i..i + k].iter().sum::<f64>() / k as f64).collect();
    let i11 = (11.0 / dx).round() as usize;
    let s0 = (y[i11] - y[0]) / (i11 as f64 * dx);
    let f = |x: [f64; 4], r: f64| -> [f64; 4] {
        let a_s = -k2 * (x[0] - x[2]) - c * (x[1] - x[3]);
        let a_u = (k2 * (x[0] - x[2]) + c * (x[1] - x[3]) - k1 * (x[2] - r)) / mu;
        [x[1], a_s, x[3], a_u]
    };
    let mut x = [ys[0], v * s0, ys[0], v * s0];
    let dt = dx / v / sub as f64;
    let mut integral = 0.0;
    let mut prev = (x[1] - x[3]).abs();
    for i in 0..ys.len() - 1 {
        for m in 0..sub {
            let t0 = m as f64 / sub as f64;
            let r = |t: f64| ys[i] + (ys[i + 1] - ys[i]) * t;
            let (ra, rm, rb) = (r(t0), r(t0 + 0.5 / sub as f64), r(t0 + 1.0 / sub as f64));
            let add = |a: [f64; 4], b: [f64; 4], h: f64| [a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2], a[3] + h * b[3]];
            let q1 = f(x, ra);
            let q2 = f(add(x, q1, dt / 2.0), rm);
            let q3 = f(add(x, q2, dt / 2.0), rm);
            let q4 = f(add(x, q3, dt), rb);
            for j in 0..4 {
                x[j] += dt / 6.0 * (q1[j] + 2.0 * q2[j] + 2.0 * q3[j] + q4[j]);
            }
            let now = (x[1] - x[3]).abs();
            integral += 0.5 * (prev + now) * dt;
            prev = now;
        }
    }
    integral / ((ys.len() - 1) as f64 * dx) * 1000.0
}

#[test]
fn iri_of_a_sine_and_a_step_matches_an_rk4_golden_car_to_one_percent_and_flat_is_zero() {
    let dx = 0.025;
    let sine: Vec<f64> = (0..(120.0 / dx) as usize).map(|i| 0.005 * (2.0 * std::f64::consts::PI * i as f64 * dx / 4.0).sin()).collect();
    let step: Vec<f64> = (0..(80.0 / dx) as usize).map(|i| if i as f64 * dx >= 30.0 { 0.01 } else { 0.0 }).collect();
    for (name, y) in [("sine 5 mm x 4 m", &sine), ("step 10 mm", &step)] {
        let fast = iri::iri_m_per_km(y, dx).unwrap();
        let slow = iri_rk4(y, dx, 20);
        let rel = (fast - slow).abs() / slow;
        eprintln!("{name}: IRI fast {fast:.5} m/km, RK4 {slow:.5} m/km, rel diff {rel:.2e}");
        assert!(rel < 0.01, "{name}: fast {fast} m/km, RK4 {slow} m/km, rel {rel:.3e} (tolerance 1 %)");
    }
    let flat = vec![0.3; 2000];
    let v = iri::iri_m_per_km(&flat, 0.05).unwrap();
    assert!(v.abs() < 1e-12, "flat road IRI got {v}, expected 0");
    // a constant grade is not roughness either (the 11 m initialisation follows it)
    let grade: Vec<f64> = (0..2000).map(|i| 0.02 * i as f64 * 0.05).collect();
    let v = iri::iri_m_per_km(&grade, 0.05).unwrap();
    assert!(v.abs() < 1e-9, "constant grade IRI got {v}, expected 0");
}

// ---------- queries ----------

#[test]
fn bilinear_grid_is_exact_on_a_plane_and_a_profile_is_exact_at_nodes() {
    let dir = TempDir::new("road-plane");
    let (a, b, c) = (0.3, 0.02, -0.05);
    let zs = [-0.2, -0.1, 0.0, 0.05, 0.2];
    let mut t = String::from("s_m");
    for z in zs {
        t += &format!(",height_m@z={z}");
    }
    t += "\n";
    for i in 0..50 {
        let s = i as f64 * 0.1;
        t += &format!("{s}");
        for z in zs {
            t += &format!(",{}", a + b * s + c * z);
        }
        t += "\n";
    }
    let r = load_road(&write(&dir, "plane.csv", &t)).unwrap();
    assert!(r.is_3d());
    let mut rng = Rng(3);
    for _ in 0..1000 {
        let (s, z) = (rng.f() * 4.9, -0.2 + 0.4 * rng.f());
        let want = a + b * s + c * z;
        let got = r.height_m(s, z);
        assert!((got - want).abs() < 1e-12, "plane at ({s}, {z}): got {got}, expected {want}");
        let [ds, dz] = r.slope(s, z);
        assert!((ds - b).abs() < 1e-9 && (dz - c).abs() < 1e-9, "slope got [{ds}, {dz}], expected [{b}, {c}]");
        let avg = r.footprint_height_m(s.clamp(0.1, 4.8), z.clamp(-0.15, 0.15), 0.07, 0.04, FootprintMode::Average);
        let want = a + b * s.clamp(0.1, 4.8) + c * z.clamp(-0.15, 0.15);
        assert!((avg - want).abs() < 1e-12, "average over a plane got {avg}, expected the centre value {want}");
    }
    let nrm = r.normal(1.0, 0.0);
    let len = (1.0 + b * b + c * c).sqrt();
    assert!((nrm[0] + b / len).abs() < 1e-9 && (nrm[1] - 1.0 / len).abs() < 1e-9 && (nrm[2] + c / len).abs() < 1e-9, "{nrm:?}");
    // holds the end values outside
    assert!((r.height_m(-1.0, 5.0) - (a + c * 0.2)).abs() < 1e-12);
    // profile: exact at nodes, linear between
    let p = load_road(&write(&dir, "p.csv", "s_m,height_m\n10,0.0\n10.5,0.002\n11.5,-0.001\n")).unwrap();
    assert_eq!(p.s_range_m(), (0.0, 1.5));
    assert_eq!(p.station_offset_m, 10.0);
    for (s, h) in [(0.0, 0.0), (0.5, 0.002), (1.5, -0.001), (1.0, 0.0005)] {
        assert!((p.height_m(s, 3.0) - h).abs() < 1e-15, "profile at {s}: got {}, expected {h}", p.height_m(s, 3.0));
    }
    assert!(p.z_range_m().is_none());
}

#[test]
fn footprint_average_and_envelope_are_exact_on_a_cleat() {
    let dir = TempDir::new("road-footprint");
    let p = write(&dir, "c.road.toml", "spacing_m = 0.001\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n[[section]]\nkind = \"cleat\"\nheight_m = 0.01\nlength_m = 0.02\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n");
    let r = load_road(&p).unwrap();
    // the cleat raises the samples at s = 1.001 … 1.020: ramps 1.000→1.001 and 1.020→1.021
    assert!((r.height_m(1.010, 0.0) - 0.01).abs() < 1e-15);
    assert!(r.height_m(0.9995, 0.0).abs() < 1e-15 && r.height_m(1.0215, 0.0).abs() < 1e-15);
    assert!((r.height_m(1.0005, 0.0) - 0.005).abs() < 1e-12, "half-height at mid-ramp");
    let env = r.footprint_height_m(0.990, 0.0, 0.0115, 0.01, FootprintMode::Envelope);
    assert!((env - 0.01).abs() < 1e-15, "envelope reaching the cleat's edge: {env}");
    let env = r.footprint_height_m(0.980, 0.0, 0.005, 0.01, FootprintMode::Envelope);
    assert!(env.abs() < 1e-15, "envelope before the cleat: {env}");
    // average over [0.99, 1.05]: the trapezoid of area 0.01 · (0.019 + 0.001) = 2e-4 m² over 0.06 m
    let avg = r.footprint_height_m(1.02, 0.0, 0.03, 0.0, FootprintMode::Average);
    let want = 0.01 * 0.020 / 0.06;
    assert!((avg - want).abs() < 1e-12, "average got {avg}, expected {want}");
    assert_eq!(r.footprint_height_m(1.01, 0.0, 0.0, 0.0, FootprintMode::Average), r.height_m(1.01, 0.0));
}

#[test]
fn footprint_mean_by_cells_and_by_cumulative_integral_equals_the_trapezoid_over_breakpoints() {
    // A rough profile on an irregular axis; windows of all sizes, some past either end.
    let mut seed = 0x2545f4914f6cdd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut x = vec![-1.0];
    for _ in 0..2000 {
        let last = *x.last().unwrap();
        x.push(last + 1e-4 + 2e-3 * rnd());
    }
    let h: Vec<f64> = x.iter().map(|s| 0.003 * (7.0 * s).sin() + 0.5 + 1e-3 * rnd()).collect();
    let axis = road::Axis::Nodes(x.clone());
    let p = road::Profile::new(axis.clone(), h);
    let (lo, hi) = (x[0], *x.last().unwrap());
    let mut worst = 0.0f64;
    for _ in 0..5000 {
        let c = lo - 0.01 + (hi - lo + 0.02) * rnd();
        let hl = 0.05 * rnd() * rnd();
        let (mut sum, mut wsum) = (0.0, 0.0);
        axis.for_each_break(c - hl, c + hl, |s, w| {
            sum += w * p.height_m(s);
            wsum += w;
        });
        let want = sum / wsum;
        let got = p.mean_m(c - hl, c + hl);
        assert!((got - want).abs() < 1e-12, "window {c} ± {hl}: got {got}, expected {want}");
        worst = worst.max((got - want).abs());
    }
    eprintln!("footprint mean vs trapezoid: worst difference {worst:.1e} m");
}

// ---------- .road.toml ----------

#[test]
fn composed_road_has_the_bump_cleat_step_and_iso_section_where_the_spec_says() {
    let dir = TempDir::new("road-compose");
    let p = write(
        &dir,
        "r.road.toml",
        r#"spacing_m = 0.001
lead_in_m = 0.5
[[section]]
kind = "cosine_bump"
height_m = 0.001
length_m = 0.05
[[section]]
kind = "flat"
length_m = 0.5
[[section]]
kind = "step"
height_m = 0.005
[[section]]
kind = "flat"
length_m = 0.5
[[section]]
kind = "iso8608"
class = "C"
length_m = 20.0
seed = 1
"#,
    );
    let r = load_road(&p).unwrap();
    // bump from s = 0.5 to 0.55, peak 1 mm at 0.525
    for (s, want) in [(0.5, 0.0), (0.525, 0.001), (0.5125, 0.0005), (0.55, 0.0), (0.3, 0.0)] {
        let got = r.height_m(s, 0.0);
        assert!((got - want).abs() < 1e-12, "bump at s = {s}: got {got}, expected {want}");
    }
    assert!((r.height_m(1.2, 0.0) - 0.005).abs() < 1e-12, "after the step");
    // the ISO section starts at the level (continuity)
    assert!((r.height_m(1.55, 0.0) - 0.005).abs() < 1e-12);
    let (_, s1) = r.s_range_m();
    assert!((s1 - 21.55).abs() < 2e-3, "length {s1}");
    // 3D: a cleat under the right half only
    let p3 = write(
        &dir,
        "r3.road.toml",
        "spacing_m = 0.005\nwidth_m = 0.4\nlateral_spacing_m = 0.05\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n[[section]]\nkind = \"cleat\"\nheight_m = 0.01\nlength_m = 0.02\nz_range_m = [0.0, 0.2]\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n",
    );
    let r3 = load_road(&p3).unwrap();
    assert_eq!(r3.z_range_m(), Some((-0.2, 0.2)));
    assert!((r3.height_m(1.01, 0.1) - 0.01).abs() < 1e-12);
    assert!(r3.height_m(1.01, -0.1).abs() < 1e-12);
    // errors name the file and line
    let bad = write(&dir, "bad.road.toml", "spacing_m = 0.001\n[[section]]\nkind = \"cleet\"\nlength_m = 1\n");
    let e = load_err(&bad);
    assert!(e.contains("bad.road.toml:"), "{e}");
}

// ---------- round trips ----------

#[test]
fn readers_round_trip_csv_text_and_erd() {
    let dir = TempDir::new("road-roundtrip");
    let spec = Iso8608Spec { class: 'D', length_m: 30.0, spacing_m: 0.05, seed: 5, band_cycles_per_m: None, gd_n0_m3: None };
    let r = iso8608::generate(&spec).unwrap();
    let p = dir.join("g.csv");
    road::write_csv(&r, &p).unwrap();
    let back = load_road(&p).unwrap();
    let (s, h) = r.centre_line();
    let (s2, h2) = back.centre_line();
    assert_eq!(s.len(), s2.len());
    for i in 0..s.len() {
        assert!((s[i] - s2[i]).abs() < 1e-6 && (h[i] - h2[i]).abs() <= 5e-10 + 1e-12, "row {i}: {} {} vs {} {}", s[i], h[i], s2[i], h2[i]);
    }
    // two-column text with offset stations, as measured files have
    let mut t = String::new();
    for i in 0..s.len() {
        t += &format!("{:.4} {:.6}\n", 100.0 + s[i], 500.0 + h[i]);
    }
    let tr = load_road(&write(&dir, "g.txt", &t)).unwrap();
    assert_eq!(tr.station_offset_m, 100.0);
    assert!((tr.height_m(1.0, 0.0) - (500.0 + r.height_m(1.0, 0.0))).abs() < 1e-6);
    // ERD, heights in mm, two channels
    let mut e = format!("ERDFILEV2.00\n      2, {:6},     -1,      1,      5,   0.0500,     -1,\nTITLE   round trip\nUNITSNAMmm      mm\nXUNITS  m\nEND\n", s.len());
    for i in 0..s.len() {
        e += &format!(" {:.6} {:.6}\n", h[i] * 1e3, 0.0);
    }
    let er = load_road(&write(&dir, "g.erd", &e)).unwrap();
    assert!((er.spacing_m() - 0.05).abs() < 1e-12);
    for i in (0..s.len()).step_by(37) {
        assert!((er.height_m(s[i], 0.0) - h[i]).abs() < 1e-9, "ERD row {i}");
    }
    // 3D CSV round trip
    let p3 = write(&dir, "s.csv", "s_m,height_m@z=0.1,height_m@z=-0.1\n0,1,2\n1,3,4\n");
    let g = load_road(&p3).unwrap();
    assert_eq!(g.height_m(0.0, -0.1), 2.0);
    let out = dir.join("s2.csv");
    road::write_csv(&g, &out).unwrap();
    let g2 = load_road(&out).unwrap();
    for (s, z) in [(0.0, -0.1), (0.5, 0.0), (1.0, 0.1)] {
        assert!((g.height_m(s, z) - g2.height_m(s, z)).abs() < 1e-12);
    }
}

// ---------- malformed input ----------

#[test]
fn malformed_files_give_located_errors_never_panics() {
    let dir = TempDir::new("road-malformed");
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("nohdr.csv", b"1,2\n3,4\n".to_vec(), ":1:"),
        ("units.csv", b"s,height\n0,0\n1,0\n".to_vec(), ":1:"),
        ("truncated.csv", b"s_m,height_m\n0,0\n1,0.1\n2\n".to_vec(), ":4:"),
        ("nonnum.csv", b"s_m,height_m\n0,0\n1,abc\n".to_vec(), ":3:"),
        ("unsorted.csv", b"s_m,height_m\n0,0\n2,0\n1,0\n".to_vec(), ":4:"),
        ("nan.csv", b"s_m,height_m\n0,0\n1,NaN\n".to_vec(), ":3:"),
        ("mixed.csv", b"s_m,height_m,height_m@z=0.1\n0,0,0\n".to_vec(), ":1:"),
        ("empty.csv", b"".to_vec(), "empty"),
        ("latin1.csv", b"s_m,height_m\n0,0\n# caf\xe9\n".to_vec(), "byte 22"),
        ("three.txt", b"0 0\n1 0 5\n".to_vec(), ":2:"),
        ("one.txt", b"0 0\n".to_vec(), "at least 2"),
        ("short.erd", b"ERDFILEV2.00\n 1, 5, -1, 1, 5, 0.1, -1,\nXUNITS  m\nEND\n1\n2\n3\n".to_vec(), ":7:"),
        ("noend.erd", b"ERDFILEV2.00\n 1, 5, -1, 1, 5, 0.1, -1,\nXUNITS  m\n".to_vec(), ":4:"),
        ("notrd.erd", b"hello\n".to_vec(), ":1:"),
        ("ext.xyz", b"0 0\n".to_vec(), "extension"),
    ];
    for (name, bytes, pos) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = load_err(&p);
        assert_located(&e, name, pos);
    }
}

const CRG_HEAD: &str = "$CT\ntest\n$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 1.0\nREFERENCE_LINE_END_U = @END@\nLONG_SECTION_V_RIGHT = -1.0\nLONG_SECTION_V_LEFT = 1.0\nLONG_SECTION_V_INCREMENT = 1.0\n$\n$KD_DEFINITION\n#:LRFI\nCHANNELS$\n$$$$\n";

/// Rows of right-aligned 10-character LRFI fields from whitespace-separated values.
fn crg_text(end_u: &str, channels: &str, rows: &[&str]) -> String {
    let mut t = CRG_HEAD.replace("@END@", end_u).replace("CHANNELS", channels);
    for r in rows {
        for f in r.split_whitespace() {
            t += &format!("{f:>10}");
        }
        t += "\n";
    }
    t
}

#[test]
fn malformed_crg_files_give_located_errors_and_absurd_sizes_are_refused_before_allocating() {
    let dir = TempDir::new("road-crg-bad");
    let z3 = "D:long section 1,m\nD:long section 2,m\nD:long section 3,m\n";
    let good = [" 0.0000000 0.0000000 0.0000000", " 0.0100000 0.0200000 0.0300000", " 0.0000000 0.0000000 0.0000000"];
    // the good file loads, with z = −v
    let ok = load_road(&write(&dir, "ok.crg", &crg_text("2.0", z3, &good))).unwrap();
    assert!((ok.height_m(1.0, -1.0) - 0.03).abs() < 1e-9, "z = -1 is v = +1 (left): {}", ok.height_m(1.0, -1.0));
    assert!((ok.height_m(1.0, 1.0) - 0.01).abs() < 1e-9);
    let cases: Vec<(&str, String, &str)> = vec![
        ("rows.crg", crg_text("5.0", z3, &good), "inconsistent header"),
        ("absurd.crg", crg_text("1e12", z3, &good), "refusing to allocate"),
        ("nonnum.crg", crg_text("2.0", z3, &[good[0], " 0.0100000 abcdefghi 0.0300000", good[2]]), ":18:"),
        ("short.crg", crg_text("2.0", z3, &[good[0], good[1], " 0.0000000 0.0000000"]), ":19:"),
        ("vinc.crg", crg_text("2.0", &(z3.to_string() + "D:long section 4,m\n"), &["0 0 0 0", "0 0 0 0", "0 0 0 0"]), "inconsistent header"),
        ("nosep.crg", CRG_HEAD.replace("$$$$\n", "").replace("@END@", "2").replace("CHANNELS", z3), "$$$$"),
        (
            "slope_nan.crg",
            crg_text("2.0", &("D:reference line slope,m/m\n".to_string() + z3), &[" 0.0000000 0.0 0.0 0.0", " *missing* 0.0 0.0 0.0", " 0.0000000 0.0 0.0 0.0"]),
            "slope channel is NaN",
        ),
        ("allnan.crg", crg_text("2.0", z3, &[good[0], " *missing* *missing* *missing*", good[2]]), "every long section is NaN"),
        ("badfmt.crg", crg_text("2.0", z3, &good).replace("#:LRFI", "#:XXXX"), ":11:"),
    ];
    for (name, text, pos) in cases {
        let e = load_err(&write(&dir, name, &text));
        assert_located(&e, name, pos);
    }
    // truncated binary: cut a KRBI file (made here) short
    let mut b = CRG_HEAD.replace("@END@", "9.0").replace("#:LRFI", "#:KRBI").replace("CHANNELS", z3).into_bytes();
    for i in 0..5 {
        for k in 0..3 {
            b.extend_from_slice(&((i * 3 + k) as f32 * 0.001).to_be_bytes());
        }
    }
    let p = dir.join("trunc.crg");
    std::fs::write(&p, &b).unwrap();
    let e = load_err(&p);
    assert_located(&e, "trunc.crg", "byte ");
    assert!(e.contains("truncated"), "{e}");
}

// ---------- the shared real files ----------

/// Offset of the binary data: after the `$$$$` line's newline.
fn data_offset(bytes: &[u8]) -> usize {
    let mut pos = 0;
    loop {
        let end = pos + bytes[pos..].iter().position(|&b| b == b'\n').unwrap();
        if bytes[pos..end].starts_with(b"$$$$") {
            return end + 1;
        }
        pos = end + 1;
    }
}

#[test]
fn every_shared_road_file_reads_and_matches_its_documentation() {
    let Some(dir) = shared_roads() else { return };
    // all road files present are read (a new file there must be added to this list)
    let mut found = vec![];
    for sub in ["crg", "measured"] {
        for e in std::fs::read_dir(dir.join(sub)).unwrap() {
            let p = e.unwrap().path();
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            if n.starts_with("LICENSE") || n.ends_with(".md") {
                continue;
            }
            let r = load_road(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(r.spacing_m() > 0.0);
            found.push(n);
        }
    }
    found.sort();
    let expected = [
        "belgian_block.crg",
        "chrono_Horstwalde.crg",
        "chrono_halfround_4in.crg",
        "handmade_curved.crg",
        "handmade_curved_banked_sloped.crg",
        "handmade_sloped_opts.crg",
        "handmade_straight.crg",
        "handmade_straight_double.crg",
        "handmade_straight_minimalist.crg",
        "sorel_iri_profile_1.txt",
    ];
    assert_eq!(found, expected);
}

#[test]
fn belgian_block_matches_its_header_and_the_raw_big_endian_grid() {
    let Some(dir) = shared_roads() else { return };
    let p = dir.join("crg/belgian_block.crg");
    let r = load_road(&p).unwrap();
    assert_eq!(r.station_offset_m, 730.0, "u starts at 730 m");
    let (s0, s1) = r.s_range_m();
    assert!(s0 == 0.0 && (s1 - 10.0).abs() < 1e-9, "u 730..740 → s 0..10, got {s1}");
    assert!((r.spacing_m() - 0.01).abs() < 1e-12);
    assert_eq!(r.z_range_m(), Some((-1.7, 1.7)));
    let rd::Geo { nu, nz } = rd::dims(&r);
    assert_eq!((nu, nz), (1001, 341));
    // raw data, decoded here: 342 f32 per row (phi + 341 sections, v from −1.7 to +1.7)
    let bytes = std::fs::read(&p).unwrap();
    let d0 = data_offset(&bytes);
    let raw = |i: usize, k: usize| -> f32 {
        let o = d0 + i * 342 * 4 + (1 + k) * 4;
        f32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
    };
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let mut nodes = 0;
    for i in (0..1001).step_by(50) {
        for k in (0..341).step_by(20) {
            let v = raw(i, k);
            if v.is_nan() {
                continue;
            }
            lo = lo.min(v);
            hi = hi.max(v);
            // exact grid node: u = 730 + 0.01 i, v = −1.7 + 0.01 k, z = −v
            let got = r.height_m(i as f64 * 0.01, 1.7 - k as f64 * 0.01);
            assert!((got - v as f64).abs() < 1e-9, "node ({i}, {k}): got {got}, raw {v}");
            nodes += 1;
        }
    }
    assert!(nodes > 300, "{nodes} nodes checked");
    assert!(lo > 2.0 && hi < 2.2, "documented z about 2.04..2.18 m, got {lo}..{hi}");
    // NaN at the right border (k = 0 is v = −1.7, the rightmost): keep-last fills it with the
    // first valid value to its left, as crgLoaderHandleNaNs does
    let mut checked = false;
    for i in 0..1001 {
        if raw(i, 0).is_nan() {
            let k = (0..341).find(|&k| !raw(i, k).is_nan());
            if let Some(k) = k {
                let got = r.height_m(i as f64 * 0.01, 1.7);
                assert!((got - raw(i, k) as f64).abs() < 1e-9, "row {i}: NaN border got {got}, expected {} from section {k}", raw(i, k));
                checked = true;
                break;
            }
        }
    }
    assert!(checked, "the file documents NaNs at the borders");
    // bilinear between nodes, checked against the raw corners
    let (i, k) = (500, 170);
    let want = 0.25 * (raw(i, k) as f64 + raw(i + 1, k) as f64 + raw(i, k + 1) as f64 + raw(i + 1, k + 1) as f64);
    let got = r.height_m((i as f64 + 0.5) * 0.01, 1.7 - (k as f64 + 0.5) * 0.01);
    assert!((got - want).abs() < 1e-9, "cell centre got {got}, expected {want}");
}

/// Grid dimensions of a surface.
mod rd {
    pub struct Geo {
        pub nu: usize,
        pub nz: usize,
    }
    pub fn dims(r: &rolltyre::road::Road) -> Geo {
        match &r.geometry {
            rolltyre::road::Geometry::Surface(g) => Geo { nu: g.s.len(), nz: g.z.len() },
            _ => panic!("not a surface"),
        }
    }
}

#[test]
fn chrono_halfround_and_horstwalde_match_their_headers() {
    let Some(dir) = shared_roads() else { return };
    let h = load_road(&dir.join("crg/chrono_halfround_4in.crg")).unwrap();
    assert_eq!(h.s_range_m(), (0.0, 100.0));
    assert!((h.spacing_m() - 0.01).abs() < 1e-12);
    assert_eq!(h.z_range_m(), Some((-3.0, 3.0)));
    let rd::Geo { nu, nz } = rd::dims(&h);
    assert_eq!((nu, nz), (10001, 3));
    let peak = (0..10001).map(|i| h.height_m(i as f64 * 0.01, 0.0)).fold(f64::NEG_INFINITY, f64::max);
    assert!((peak - 0.1016).abs() < 1e-4, "half-round peak got {peak}, documented 4 in = 0.1016 m");
    let w = load_road(&dir.join("crg/chrono_Horstwalde.crg")).unwrap();
    assert!((w.s_range_m().1 - 250.2).abs() < 1e-9);
    assert!((w.spacing_m() - 0.1).abs() < 1e-12);
    let rd::Geo { nu, nz } = rd::dims(&w);
    assert_eq!((nu, nz), (2503, 45));
    let (z0, z1) = w.z_range_m().unwrap();
    assert!((z0 + 2.2).abs() < 1e-9 && (z1 - 2.2).abs() < 1e-9);
    let g = match &w.geometry {
        rolltyre::road::Geometry::Surface(g) => g,
        _ => unreachable!(),
    };
    let (lo, hi) = g.height_m.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo > -0.01 && hi < 1.81 && hi > 1.5, "documented z 0..1.8 m, got {lo}..{hi}");
}

#[test]
fn handmade_crg_samples_agree_with_their_text_and_the_c_library_rules() {
    let Some(dir) = shared_roads() else { return };
    let st = load_road(&dir.join("crg/handmade_straight.crg")).unwrap();
    assert_eq!(st.s_range_m(), (0.0, 22.0));
    assert_eq!(st.z_range_m(), Some((-1.5, 1.5)));
    // row 8 (u = 7): "*missing* 0.0111111 0.0111111 0.0000000 0.0111111 0.0222222 *missing*"
    // v = −1.5 (z = +1.5) takes its left neighbour; v = +1.5 (z = −1.5) its right neighbour
    assert!((st.height_m(7.0, 1.5) - 0.0111111).abs() < 1e-9, "{}", st.height_m(7.0, 1.5));
    assert!((st.height_m(7.0, -1.5) - 0.0222222).abs() < 1e-9, "{}", st.height_m(7.0, -1.5));
    // row 16 (u = 15): "0.0111111 0.0111111 0.0111111 0.0000000-0.0111111-0.0222222-0.0333333"
    assert!((st.height_m(15.0, -1.5) + 0.0333333).abs() < 1e-9);
    assert!((st.height_m(15.0, -0.5) + 0.0111111).abs() < 1e-9, "v = +0.5 is z = −0.5");
    // the minimalist and LDFI files hold the same road
    for other in ["handmade_straight_minimalist.crg", "handmade_straight_double.crg"] {
        let o = load_road(&dir.join("crg").join(other)).unwrap();
        for i in 0..=44 {
            for j in 0..=12 {
                let (s, z) = (i as f64 * 0.5, -1.5 + j as f64 * 0.25);
                assert!((o.height_m(s, z) - st.height_m(s, z)).abs() < 1e-7, "{other} at ({s}, {z})");
            }
        }
    }
    // curved: long sections at v = −1.5, −1.25, −1, 0, 1, 1.25, 1.5 (non-uniform)
    let cv = load_road(&dir.join("crg/handmade_curved.crg")).unwrap();
    // row 8 (u = 7): " 0.0660000 0.0111111 0.0111111 0.0111111 0.0000000 0.0111111 0.0222222 0.0333333"
    // (phi first); v = 1.25 → 0.0222222, v = 0.5 is halfway between 0 (0.0) and 1 (0.0111111)
    assert!((cv.height_m(7.0, -1.25) - 0.0222222).abs() < 1e-9, "{}", cv.height_m(7.0, -1.25));
    assert!((cv.height_m(7.0, -0.5) - 0.00555555).abs() < 1e-8, "{}", cv.height_m(7.0, -0.5));
    // slope: z_ref(u_{i+1}) = z_ref(u_i) + slope_{i+1}·du, from the first column of the file
    let slopes = [0.0, 0.0, 0.011, 0.022, 0.033, 0.044, 0.055, 0.066, 0.077, 0.088, 0.099, 0.11, 0.11, 0.099, 0.088, 0.077, 0.066, 0.055, 0.044, 0.033, 0.022, 0.011, 0.0];
    let so = load_road(&dir.join("crg/handmade_sloped_opts.crg")).unwrap();
    let mut zref = 0.0;
    for i in 0..23 {
        if i > 0 {
            zref += slopes[i];
        }
        // the grid of this file equals the curved file's grid (same numbers after the first column)
        let want = cv.height_m(i as f64, 0.0) + zref;
        let got = so.height_m(i as f64, 0.0);
        assert!((got - want).abs() < 1e-6, "sloped at u = {i}: got {got}, expected {want}");
    }
    // banked and sloped: + bank(u)·v, bank = slope values here (same columns)
    let bs = load_road(&dir.join("crg/handmade_curved_banked_sloped.crg")).unwrap();
    for (u, v) in [(5.0, 1.0), (10.0, -1.5), (12.0, 1.25)] {
        let bank = slopes[u as usize];
        let base = so.height_m(u, -v);
        let got = bs.height_m(u, -v);
        // the banked file has three NaNs that the sloped file does not, away from these points
        assert!((got - (base + bank * v)).abs() < 1e-6, "banked at (u {u}, v {v}): got {got}, expected {}", base + bank * v);
    }
}

#[test]
fn sorel_measured_profile_keeps_raw_elevations_and_its_stations() {
    let Some(dir) = shared_roads() else { return };
    let r = load_road(&dir.join("measured/sorel_iri_profile_1.txt")).unwrap();
    assert_eq!(r.station_offset_m, 478.0);
    assert!((r.s_range_m().1 - 544.0).abs() < 1e-9, "x 478..1022 m");
    assert!((r.spacing_m() - 0.25).abs() < 1e-12);
    let (_, h) = r.centre_line();
    assert_eq!(h.len(), 2177);
    assert_eq!(h[0], 583.1370);
    let (lo, hi) = h.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    // SOURCES.md says "about 583.0–583.2 m"; the file actually dips to 582.0016 m around
    // x ≈ 700 m, so only the upper bound and the raw minimum are checked.
    assert!((hi - 583.1425).abs() < 1e-9 && (lo - 582.0016).abs() < 1e-9, "got {lo}..{hi}");
    let v = iri::iri_m_per_km(&h, 0.25).unwrap();
    assert!(v > 0.5 && v < 20.0, "IRI {v} m/km");
}

// ---------- CLI ----------

#[test]
fn cli_generates_an_iso_profile_reports_its_class_and_samples_it() {
    let dir = TempDir::new("road-cli");
    let (code, _, err) = util::run(&["road", "generate", "--iso8608", "C", "--length-m", "200", "--spacing-m", "0.01", "--seed", "1", "-o", "c.csv"], dir.path());
    assert_eq!(code, 0, "{err}");
    let r = load_road(&dir.join("c.csv")).unwrap();
    assert!((r.s_range_m().1 - 200.0).abs() < 1e-9);
    let (code, out, err) = util::run(&["road", "info", "c.csv", "--json", "--plot", "c.svg"], dir.path());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["iso8608_class"], "C", "{out}");
    assert!(std::fs::metadata(dir.join("c.svg")).unwrap().len() > 1000);
    let (code, out, err) = util::run(&["road", "sample", "c.csv", "--at", "0.005", "100,0.3"], dir.path());
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    let h: f64 = lines[2].split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!((h - r.height_m(100.0, 0.3)).abs() < 1e-9);
    let (code, out, err) = util::run(&["road", "info", "c.csv"], dir.path());
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("class C") && out.contains("iri:"), "{out}");
    if std::path::Path::new("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf").exists() {
        let (code, _, err) = util::run(&["road", "info", "c.csv", "--plot", "c.png"], dir.path());
        assert_eq!(code, 0, "{err}");
        let png = std::fs::read(dir.join("c.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}

#[test]
fn cli_reports_bad_input_on_one_line_with_exit_code_2() {
    let dir = TempDir::new("road-cli-bad");
    std::fs::write(dir.join("bad.csv"), "s_m,height_m\n0,0\n1,x\n").unwrap();
    for args in [
        vec!["road", "info", "bad.csv"],
        vec!["road", "info", "missing.csv"],
        vec!["road", "sample", "bad.csv", "--at", "1"],
        vec!["road", "generate", "--iso8608", "Q", "--length-m", "10", "--spacing-m", "0.1", "-o", "q.csv"],
        vec!["road", "generate", "--iso8608", "C", "--length-m", "10", "--spacing-m=-1", "-o", "q.csv"],
    ] {
        let (code, out, err) = util::run(&args, dir.path());
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line expected: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    std::fs::write(dir.join("ok.csv"), "s_m,height_m\n0,0\n1,1\n").unwrap();
    let (code, _, err) = util::run(&["road", "sample", "ok.csv", "--at", "1,x"], dir.path());
    assert_eq!(code, 2, "{err}");
}

#[test]
fn road_error_is_bad_input_for_the_exit_code() {
    let e: rolltyre::Error = RoadError::Invalid("x".into()).into();
    assert_eq!(e.exit_code(), 2);
    let _: fn(&Road, f64, f64) -> f64 = Road::height_m;
}

// ---------- the roads/ library ----------

#[test]
fn roads_library_files_load_and_are_what_their_readme_says() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("roads");
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let len = std::fs::metadata(&p).unwrap().len();
        assert!(len <= 200_000, "{}: {len} bytes, keep library files small", p.display());
        if p.extension().map(|x| x == "md").unwrap_or(false) {
            continue;
        }
        load_road(&p).unwrap_or_else(|e| panic!("{e}"));
    }
    for (c, file) in [('A', "iso8608-a.road.toml"), ('B', "iso8608-b.road.toml"), ('C', "iso8608-c.road.toml"), ('D', "iso8608-d.road.toml"), ('E', "iso8608-e.road.toml"), ('C', "iso8608-c.csv")] {
        let r = load_road(&dir.join(file)).unwrap();
        let (_, h) = r.centre_line();
        let dx = r.spacing_m();
        let (n, g) = welch(&h, dx, 4096);
        let fit = iso8608::fit_class(&n, &g, None).unwrap();
        assert_eq!(fit.class, c, "{file}: fitted Gd(n0) {:.3e}", fit.gd_n0_m3);
    }
    let cleat = load_road(&dir.join("cleat-10mm-x-20mm.road.toml")).unwrap();
    let peak = (0..5020).map(|i| cleat.height_m(i as f64 * 0.001, 0.0)).fold(0.0, f64::max);
    assert!((peak - 0.010).abs() < 1e-12);
    let area: f64 = (0..5020).map(|i| cleat.height_m(i as f64 * 0.001 + 0.0005, 0.0) * 0.001).sum();
    assert!((area - 0.010 * 0.020).abs() < 1e-9, "cleat area {area}, expected 10 mm x 20 mm");
    let bump = load_road(&dir.join("cosine-bump-1mm-x-50mm.road.toml")).unwrap();
    assert!((bump.height_m(2.025, 0.0) - 0.001).abs() < 1e-12);
    let step = load_road(&dir.join("step-up-5mm.road.toml")).unwrap();
    assert!((step.height_m(4.0, 0.0) - 0.005).abs() < 1e-12 && step.height_m(1.0, 0.0) == 0.0);
    let s3 = load_road(&dir.join("cleat-right-half-3d.csv")).unwrap();
    assert_eq!(s3.z_range_m(), Some((-0.2, 0.2)));
    assert!((s3.height_m(1.01, 0.1) - 0.01).abs() < 1e-9 && s3.height_m(1.01, -0.1).abs() < 1e-9);
}
