//! More road formats: Adams/TeimOrbit `.rdf` roads (2D types and the 3D shell) and
//! triangle-mesh roads (Wavefront OBJ), queried through parry3d's `TriMesh`.
//!
//! Expected values are closed forms of the documented road types, or come from an
//! independent path: the OBJ's vertex table interpolated here, or the same surface read as a
//! height grid.

use crate::util::{self, TempDir};
use rolltyre::road::{load_road, FootprintMode, Road};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rdf").join(name)
}

fn load(name: &str) -> Road {
    let p = fixture(name);
    load_road(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// ∫ h ds of a 2D profile from its centre line (trapezoid on the breakpoints: exact).
fn area(r: &Road, from: f64, to: f64) -> f64 {
    let (s, h) = r.centre_line();
    let mut a = 0.0;
    for k in 1..s.len() {
        let (s0, s1) = (s[k - 1].max(from), s[k].min(to));
        if s1 > s0 {
            let at = |x: f64| h[k - 1] + (h[k] - h[k - 1]) * (x - s[k - 1]) / (s[k] - s[k - 1]);
            a += 0.5 * (at(s0) + at(s1)) * (s1 - s0);
        }
    }
    a
}

/// Height at the file's own travel distance x (m).
fn h_at(r: &Road, x: f64) -> f64 {
    r.height_m(x - r.station_offset_m, 0.0)
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!((got - want).abs() <= tol, "{what}: got {got}, expected {want} (tolerance {tol})");
}

fn shared_mesh() -> Option<PathBuf> {
    let p = util::shared_dir().join("roads/mesh/chrono_halfround_50mm.obj");
    if p.is_file() {
        return Some(p);
    }
    assert!(!util::under_ci(), "{} is missing: the shared road files are required under CI", p.display());
    eprintln!("skipping: {} not present", p.display());
    None
}

struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ---------- triangle meshes ----------

/// Chrono's 50 mm half-round obstacle (a real OBJ): the mesh road gives the heights and
/// slopes of the profile through its vertices (interpolated here from the file's own vertex
/// table), across the whole 6 m width.
#[test]
fn chrono_halfround_mesh_gives_the_heights_and_normals_of_its_profile() {
    let Some(path) = shared_mesh() else { return };
    let road = load_road(&path).unwrap();
    assert!(road.is_3d());
    close(road.station_offset_m, -10.0, 1e-12, "station of s = 0 (the file's x_min)");
    let (s0, s1) = road.s_range_m();
    close(s0, 0.0, 1e-12, "s from");
    close(s1, 60.0, 1e-12, "s to");
    let (z0, z1) = road.z_range_m().unwrap();
    close(z0, -3.0, 1e-12, "z from");
    close(z1, 3.0, 1e-12, "z to");
    // Independent profile: the (x, z) of the file's vertices (Z up), distinct x.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut pts: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().skip(1).map(|t| t.parse().unwrap()).collect();
            (v[0], v[2])
        })
        .collect();
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pts.dedup();
    assert_eq!(pts.len(), 23, "a height field: one height per x");
    let interp = |x: f64| -> (f64, f64) {
        let k = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
        let (a, b) = (pts[k - 1], pts[k]);
        let slope = (b.1 - a.1) / (b.0 - a.0);
        (a.1 + slope * (x - a.0), slope)
    };
    let mut rng = Rng(21);
    let mut n_flank = 0;
    for i in 0..4000 {
        // Half the points on the obstacle (24.95..25.05 m), half anywhere.
        let x = if i % 2 == 0 { 24.95 + 0.1 * rng.f() } else { -10.0 + 60.0 * rng.f() };
        let z = -2.99 + 5.98 * rng.f();
        if pts.iter().any(|p| (p.0 - x).abs() < 1e-9) {
            continue;
        }
        let (h, slope) = interp(x);
        let got = road.height_m(x + 10.0, z);
        close(got, h, 1e-12, &format!("height at x = {x} m, z = {z} m"));
        let n = road.normal(x + 10.0, z);
        let len = (1.0 + slope * slope).sqrt();
        let want = [-slope / len, 1.0 / len, 0.0];
        for k in 0..3 {
            close(n[k], want[k], 1e-12, &format!("normal[{k}] at x = {x} m"));
        }
        if slope > 4.0 {
            n_flank += 1;
        }
    }
    assert!(n_flank > 50, "the near-vertical flank (slope 4.4) was sampled {n_flank} times");
    // The flank rises 22 mm over the first 5 mm: half-way up at 2.5 mm.
    close(road.height_m(34.9525, 0.0), 0.011, 1e-12, "half-way up the flank");
    close(road.height_m(35.0, 1.0), 0.05, 1e-12, "the top of the half-round");
}

/// Write a grid h_ij = f_i + g_j (bilinear cells of such a grid are planes) as CSV and as an
/// OBJ of two triangles per cell: the mesh road and the grid road give the same heights and
/// normals everywhere.
#[test]
fn mesh_of_a_height_grid_gives_the_grid_heights_and_normals() {
    let d = TempDir::new("mesh-grid");
    let mut rng = Rng(5);
    let (ns, nz) = (41usize, 9usize);
    let s: Vec<f64> = (0..ns).map(|i| 0.05 * i as f64).collect();
    let z: Vec<f64> = (0..nz).map(|j| -0.2 + 0.05 * j as f64).collect();
    let f: Vec<f64> = (0..ns).map(|_| 0.01 * (rng.f() - 0.5)).collect();
    let g: Vec<f64> = (0..nz).map(|_| 0.004 * (rng.f() - 0.5)).collect();
    let mut csv = String::from("s_m");
    for zj in &z {
        csv.push_str(&format!(",height_m@z={zj}"));
    }
    csv.push('\n');
    for i in 0..ns {
        csv.push_str(&format!("{}", s[i]));
        for j in 0..nz {
            csv.push_str(&format!(",{:.17e}", f[i] + g[j]));
        }
        csv.push('\n');
    }
    std::fs::write(d.join("grid.csv"), csv).unwrap();
    // OBJ: x = s, y = −z (left), z = h; vertex (i, j) is number i·nz + j + 1.
    let mut obj = String::from("# grid as triangles\no grid\n");
    for i in 0..ns {
        for j in 0..nz {
            obj.push_str(&format!("v {} {} {:.17e}\n", s[i], -z[j], f[i] + g[j]));
        }
    }
    for i in 0..ns - 1 {
        for j in 0..nz - 1 {
            let v = |a: usize, b: usize| a * nz + b + 1;
            obj.push_str(&format!("f {} {} {}\nf {}/1/1 {}/2/2 {}/3/3\n", v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j), v(i + 1, j + 1), v(i, j + 1)));
        }
    }
    std::fs::write(d.join("grid.obj"), obj).unwrap();
    let grid = load_road(&d.join("grid.csv")).unwrap();
    let mesh = load_road(&d.join("grid.obj")).unwrap();
    assert_eq!(mesh.s_range_m(), grid.s_range_m());
    assert_eq!(mesh.z_range_m(), grid.z_range_m());
    for _ in 0..3000 {
        let (sq, zq) = (2.0 * rng.f(), -0.2 + 0.4 * rng.f());
        close(mesh.height_m(sq, zq), grid.height_m(sq, zq), 1e-14, &format!("height at ({sq}, {zq})"));
        let (a, b) = (mesh.normal(sq, zq), grid.normal(sq, zq));
        for k in 0..3 {
            close(a[k], b[k], 1e-12, &format!("normal[{k}] at ({sq}, {zq})"));
        }
        let (pa, pb) = (mesh.footprint_height_m(sq, zq, 0.0, 0.0, FootprintMode::Point), grid.footprint_height_m(sq, zq, 0.0, 0.0, FootprintMode::Point));
        close(pa, pb, 1e-14, "point footprint");
    }
}

/// A curb: a level road, a truly vertical face at s = 1 m, and a 0.1 m kerb top. A height
/// grid cannot hold the face; the mesh's closest-point query finds it with its horizontal
/// normal, and the top-surface height steps at the face.
#[test]
fn mesh_closest_point_finds_the_vertical_face_of_a_curb() {
    let d = TempDir::new("mesh-curb");
    let obj = "v 0 -1 0\nv 1 -1 0\nv 1 1 0\nv 0 1 0\n\
               v 1 -1 0.1\nv 1 1 0.1\nv 3 -1 0.1\nv 3 1 0.1\n\
               f 1 2 3 4\nf 2 3 6 5\nf 5 6 8 7\n";
    std::fs::write(d.join("curb.obj"), obj).unwrap();
    let road = load_road(&d.join("curb.obj")).unwrap();
    let rolltyre::road::Geometry::Mesh(m) = &road.geometry else { panic!("not a mesh: {}", road.describe()) };
    close(road.height_m(0.5, 0.3), 0.0, 1e-15, "before the curb");
    close(road.height_m(2.0, -0.3), 0.1, 1e-15, "on the kerb");
    // A point 2 cm in front of the face at half its height: nearest is the face, normal −x.
    let (p, n, _) = m.closest_point([0.98, 0.05, 0.2]);
    for (k, want) in [1.0, 0.05, 0.2].iter().enumerate() {
        close(p[k], *want, 1e-12, &format!("closest point [{k}]"));
    }
    close(n[0].abs(), 1.0, 1e-12, "the face's normal is horizontal (along s)");
    close(n[1], 0.0, 1e-12, "no vertical component");
}

#[test]
fn obj_errors_name_the_file_and_line() {
    let d = TempDir::new("obj-errors");
    for (name, text, pos) in [
        ("a.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n", ":3:"),
        ("b.obj", "v 0 0 x\n", ":1:"),
        ("c.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\n", "no faces"),
        ("d.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "zero area"),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        let e = load_road(&d.join(name)).err().unwrap_or_else(|| panic!("{name}: expected an error")).to_string();
        assert!(e.contains(name) && e.contains(pos), "{name}: {e}");
    }
}

// ---------- TeimOrbit .rdf, 2D road types ----------

#[test]
fn rdf_poly_line_reads_the_documented_table_in_millimetres() {
    let r = load("poly_line.rdf");
    let rows = [(0.0, 0.0), (900.0, 0.0), (1000.0, 100.0), (1020.0, -100.0), (1030.0, -100.0), (1031.0, 50.0), (1040.0, 100.0), (1140.0, 0.0), (1240.0, 0.0)];
    for (x, z) in rows {
        close(h_at(&r, x * 1e-3), z * 1e-3, 1e-15, &format!("row x = {x} mm"));
    }
    close(h_at(&r, 1.010), 0.0, 1e-15, "between rows (linear)");
    assert!(r.notes.is_empty(), "equal tracks need no note: {:?}", r.notes);
    // Run-out: level beyond the last row.
    close(h_at(&r, 100.0), 0.0, 0.0, "run-out");
}

#[test]
fn rdf_plank_area_is_height_times_length_less_the_chamfers() {
    let (h, l, b) = (0.020, 0.100, 0.005);
    // Below a chamfer the vertical face is a ramp of width ε ending at the corner: it adds
    // ε (h − b) / 2 per side (documented in road::rdf).
    let eps = rolltyre::road::rdf::VERTICAL_EDGE_M;
    let ramps = eps * (h - b);
    let r = load("plank.rdf");
    close(area(&r, 0.0, 10.0), h * l - b * b + ramps, 1e-12, "chamfered plank area");
    close(h_at(&r, 1.05), h, 1e-15, "top of the plank");
    close(h_at(&r, 1.0 + 0.5 * b), h - 0.5 * b, 1e-12, "half-way along the 45° chamfer");
    close(h_at(&r, 0.99), 0.0, 0.0, "before");
    let rr = load("plank_rounded.rdf");
    // Quarter circles of radius b, inscribed 16-chord polygons: each corner loses
    // b²(1 − π/4) plus the chords' shortfall 8 b² (θ − sin θ), θ = π/32.
    let theta = std::f64::consts::PI / 32.0;
    let want = h * l - 2.0 * b * b * (1.0 - std::f64::consts::FRAC_PI_4) - 2.0 * 8.0 * b * b * (theta - theta.sin()) + ramps;
    close(area(&rr, 0.0, 10.0), want, 1e-12, "rounded plank area (16 chords per corner)");
}

#[test]
fn rdf_pot_hole_ramp_roof_and_sine_follow_their_closed_forms() {
    let p = load("pot_hole.rdf");
    close(h_at(&p, 1.1), 0.05, 1e-15, "inside the pot hole (positive depth: a bump, as documented)");
    close(area(&p, -10.0, 10.0), 0.05 * 0.2, 1e-12, "pot hole area = depth × length");
    let r = load("ramp.rdf");
    close(h_at(&r, 2.04), 0.5 * 0.04, 1e-15, "on the ramp");
    close(h_at(&r, 2.06), 0.03, 1e-15, "ramp top reached at 2 m + 30/0.5 mm");
    close(h_at(&r, 50.0), 0.03, 1e-15, "stays up");
    let f = load("roof.rdf");
    close(h_at(&f, 1.2), 0.02, 1e-15, "roof apex");
    close(h_at(&f, 1.1), 0.01, 1e-15, "roof flank");
    close(area(&f, -5.0, 5.0), 0.5 * 0.02 * 0.4, 1e-14, "roof area");
    let s = load("sine.rdf");
    let (a, wl) = (0.005, 0.2);
    close(h_at(&s, 0.5 + 0.25 * wl), a, 1e-15, "crest at a quarter wave");
    close(h_at(&s, 0.5 + 0.75 * wl), -a, 1e-15, "trough at three quarters");
    let mut rng = Rng(3);
    for _ in 0..200 {
        let x = 0.5 + rng.f();
        let want = a * (std::f64::consts::TAU * (x - 0.5) / wl).sin();
        // chord error of λ/64 sampling: A (1 − cos(π/64)) ≤ 1.21e-3 A
        close(h_at(&s, x), want, 1.21e-3 * a, &format!("sine at {x} m"));
    }
}

#[test]
fn rdf_drum_unrolls_into_a_periodic_profile_of_cleats() {
    let r = load("drum.rdf");
    let circ = std::f64::consts::PI * 2.0;
    assert!(r.notes.iter().any(|n| n.contains("curvature")), "{:?}", r.notes);
    // Cleats at a quarter turn (90°) and three quarters: 10 mm high, 20 mm long.
    for rev in [0.0, 7.0, 42.0] {
        for c in [0.25, 0.75] {
            let x = (rev + c) * circ;
            close(h_at(&r, x + 0.01), 0.01, 1e-15, &format!("cleat at {x} m"));
            close(h_at(&r, x - 0.01), 0.0, 1e-15, "before the cleat");
        }
        close(area(&r, rev * circ, (rev + 1.0) * circ), 2.0 * 0.01 * 0.02, 1e-12, "two cleats per revolution");
    }
}

#[test]
fn rdf_3d_shell_is_a_mesh_road_in_the_road_frame() {
    let r = load("shell3d.rdf");
    assert!(r.is_3d());
    close(r.station_offset_m, -1.0, 1e-15, "station");
    // z_file = 0.1·y and y = −z_road: h = −0.1·z_road, n = (0, 1, 0.1)/‖·‖.
    let mut rng = Rng(9);
    for _ in 0..500 {
        let (s, z) = (10.0 * rng.f(), -1.0 + 2.0 * rng.f());
        close(r.height_m(s, z), -0.1 * z, 1e-15, "tilted plane");
        let n = r.normal(s, z);
        let len = (1.0f64 + 0.01).sqrt();
        close(n[2], 0.1 / len, 1e-14, "lateral normal component");
    }
}

#[test]
fn rdf_errors_name_the_file_and_line() {
    let d = TempDir::new("rdf-errors");
    let cases = [
        ("nounits.rdf", "[MODEL]\nMETHOD = '2D'\nROAD_TYPE = 'flat'\n", "[UNITS] LENGTH"),
        ("oblique.rdf", "[UNITS]\nLENGTH = 'mm'\n[MODEL]\nMETHOD = '2D'\nROAD_TYPE = 'plank'\n[PARAMETERS]\nHEIGHT = 10\nSTART = 0\nLENGTH = 50\nDIRECTION = 45\n", ":10:"),
        ("kind.rdf", "[UNITS]\nLENGTH = 'mm'\n[MODEL]\nMETHOD = '2D'\nROAD_TYPE = 'stochastic_uneven'\n", ":5:"),
        ("unit.rdf", "[UNITS]\nLENGTH = 'furlong'\n", ":2:"),
        ("missing.rdf", "[UNITS]\nLENGTH = 'mm'\n[MODEL]\nMETHOD = '2D'\nROAD_TYPE = 'roof'\n[PARAMETERS]\nHEIGHT = 10\nSTART = 0\n", "LENGTH"),
        ("node.rdf", "[UNITS]\nLENGTH = 'm'\n[MODEL]\nMETHOD = '3D'\n[NODES]\n1 0 0 0\n2 1 0 0\n3 1 1 0\n[ELEMENTS]\n1 2 4 1.0\n", ":10:"),
        ("count.rdf", "[UNITS]\nLENGTH = 'm'\n[MODEL]\nMETHOD = '3D'\n[NODES]\nNUMBER_OF_NODES = 4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n[ELEMENTS]\n1 2 3 1.0\n", ":5:"),
        ("number.rdf", "[UNITS]\nLENGTH = 'mm'\n[MODEL]\nMETHOD = '2D'\nROAD_TYPE = 'ramp'\n[PARAMETERS]\nHEIGHT = ten\n", ":7:"),
    ];
    for (name, text, pos) in cases {
        std::fs::write(d.join(name), text).unwrap();
        let e = load_road(&d.join(name)).err().unwrap_or_else(|| panic!("{name}: expected an error")).to_string();
        assert!(e.contains(name) && e.contains(pos), "{name}: expected '{pos}' in: {e}");
    }
    // Through the CLI: one line on stderr, exit code 2.
    let (code, _, se) = util::run(&["road", "info", d.join("kind.rdf").to_str().unwrap()], d.path());
    assert_eq!(code, 2, "{se}");
    assert_eq!(se.trim().lines().count(), 1, "{se}");
}

/// A tyre rolls over the Chrono half-round mesh: the contact stage queries the mesh through
/// `Road` as it does a grid, and the run equals the one on the same obstacle read as a
/// profile CSV (its vertex table), to the Newton tolerance.
#[test]
fn tyre_rolls_over_the_halfround_mesh_as_over_its_profile() {
    let Some(path) = shared_mesh() else { return };
    let d = TempDir::new("mesh-roll");
    let road = load_road(&path).unwrap();
    let (s, h) = road.centre_line();
    let mut csv = String::from("s_m,height_m\n");
    for (s, h) in s.iter().zip(&h) {
        csv.push_str(&format!("{s},{h:.17e}\n"));
    }
    std::fs::write(d.join("profile.csv"), csv).unwrap();
    let run = |road: &str, out: &str| {
        let sc = format!(
            "tyre = 'ring-fe-foundation'\nspeed_kmh = 30.0\nload_n = 3000.0\nduration_s = 0.08\nsample_rate_hz = 10000.0\nroad_start_m = 34.6\nroad = '{road}'\nsolver = 'modal'\n[contact]\nfootprint = 'point'\n[output]\nplots = false\n"
        );
        std::fs::write(d.join(&format!("{out}.toml")), sc).unwrap();
        let (code, so, se) = util::run(&["simulate", &format!("{out}.toml"), "-o", out], d.path());
        assert_eq!(code, 0, "{so}\n{se}");
        std::fs::read_to_string(d.join(out).join("hub.csv")).unwrap()
    };
    let a = run(path.to_str().unwrap(), "mesh");
    let b = run("profile.csv", "grid");
    let col = |t: &str| -> Vec<f64> { t.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse().unwrap()).collect() };
    let (fa, fb) = (col(&a), col(&b));
    assert_eq!(fa.len(), fb.len());
    let peak = fb.iter().cloned().fold(0.0, f64::max);
    let worst = fa.iter().zip(&fb).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    // The heights agree to rounding (1e-15 m); Newton stops within 1e-6 N per point, so two
    // runs may stop at different iterates: at most (points in contact) × 1e-6 N apart.
    assert!(worst <= 1e-3, "Fz over the mesh and over its profile differ by {worst} N (peak {peak} N)");
    // The obstacle was hit: Fz rises well above the static load.
    assert!(peak > 3300.0, "peak Fz {peak} N: the tyre did not reach the half-round");
}
