//! Harness-free bench: real-time factor (simulated seconds per wall-clock second) of the
//! contact loop, ring on foundation, 41 contact points, 20 kHz, 1 s over ISO 8608 class C,
//! with 100 and 300 modes, both solver paths (`ROLLTYRE_BENCH_PATHS=modal` for one,
//! `ROLLTYRE_BENCH_MODES=100` for one size). Prints one
//! line per case, with the real-time factor by wall clock and by the thread's CPU time (the
//! second is the honest figure on a shared machine).
//!
//! 3D base: `ROLLTYRE_BENCH_BASE=tyre.npz` (a CalculiX import, e.g. the graded torus
//! of the README) runs instead the modal path on that base with an exact contact patch
//! (`ROLLTYRE_BENCH_PATCH`, default `40x10`), truncated to each of `ROLLTYRE_BENCH_MODES`
//! (default 100,300; sizes above the base's count are skipped), 2 % modal damping, 60 km/h,
//! 3 kN over the default ISO 8608 class C road from 3 m (past its level lead-in),
//! `ROLLTYRE_BENCH_DURATION` s (default 0.2 s),
//! the sample rate 2.5 × the highest kept frequency (at least 20 kHz). Without the variable,
//! or when the file is absent, these cases are skipped with a note.
use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::Simulation;

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` runs this too: keep that quick.
    let quick = !std::env::args().any(|a| a == "--bench");
    if let Ok(path) = std::env::var("ROLLTYRE_BENCH_BASE") {
        bench_3d(&path, quick);
        return;
    }
    let duration = if quick { "0.01" } else { "1.0" };
    let paths: Vec<String> = std::env::var("ROLLTYRE_BENCH_PATHS").unwrap_or_else(|_| "modal,green".into()).split(',').map(String::from).collect();
    let sizes = std::env::var("ROLLTYRE_BENCH_MODES").unwrap_or_else(|_| "100,300".into());
    let cases = paths.iter().flat_map(|p| [(p.as_str(), "100 modes", "ring-fe-foundation"), (p.as_str(), "300 modes", "MODEL300")]);
    for (path, label, tyre) in cases.filter(|c| sizes.split(',').any(|s| c.1.starts_with(s))) {
        let dir = std::env::temp_dir().join(format!("rolltyre-bench-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tyre_arg = if tyre == "MODEL300" {
            let p = dir.join("ring300.toml");
            std::fs::write(
                &p,
                "source = \"ring-fe\"\n[ring]\nmodes = 300\nfoundation_radial_n_per_m2 = 1e6\nfoundation_tangential_n_per_m2 = 5e5\n[damping]\nkind = \"rayleigh\"\nalpha_per_s = 750.0\nbeta_s = 0.0\n",
            )
            .unwrap();
            p.to_string_lossy().into_owned()
        } else {
            tyre.to_string()
        };
        let mut sets = vec![format!("solver={path}"), format!("tyre={tyre_arg}"), format!("duration_s={duration}"), "contact.window_deg=36".into()];
        if tyre == "MODEL300" {
            // 300 modes reach ~22 kHz at speed: the time step must resolve them.
            sets.push("sample_rate_hz=50000".into());
        }
        let t = timed_run(&sets);
        println!(
            "contact/{path} {label}: {} points, {:.0} Hz, {} s simulated in {:.3} s wall, {:.3} s CPU (prepare {:.2} s): real-time factor {:.1} (wall), {:.1} (CPU)",
            t.points, t.rate_hz, t.simulated_s, t.wall_s, t.cpu_s, t.prepare_s,
            t.simulated_s / t.wall_s,
            t.simulated_s / t.cpu_s
        );
        if let Some(c) = &t.cost {
            println!("  {}", c.line(t.cpu_s / t.steps as f64 * 1e9));
        }
        if path == "modal" && !every_point_only() {
            // The same case with the reach's oracle: every point at every step.
            let e = timed_run_with(&sets, true);
            println!(
                "  reach skipped {:.0} % of the point-steps, refreshed at {:.1} % of the steps, Newton on {:.1} rows per step ({} solves again over the span); every point at every step: {:.3} s CPU, real-time factor {:.1} (CPU), {:.0} ns/step",
                100.0 * t.skipped,
                100.0 * t.refreshed,
                t.newton_rows,
                t.newton_retries,
                e.cpu_s,
                e.simulated_s / e.cpu_s,
                e.cpu_s / e.steps as f64 * 1e9
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    // The default scenario with friction and road normals, and with a free wheel, against
    // without, on a fixed hub and on the quarter car (modal path, 100 modes, one thread):
    // `ROLLTYRE_BENCH_FRICTION=0` skips it.
    if std::env::var("ROLLTYRE_BENCH_FRICTION").map(|v| v != "0").unwrap_or(true) {
        for (label, extra) in [
            ("frictionless, vertical", vec![]),
            ("friction mu = 0.8, road normals", vec!["contact.friction.mu=0.8".to_string(), "contact.normal=\"road\"".to_string()]),
            (
                "friction mu = 0.8, road normals, free wheel",
                vec!["contact.friction.mu=0.8".to_string(), "contact.normal=\"road\"".to_string(), "wheel.spin=\"free\"".to_string()],
            ),
            ("quarter car, frictionless, vertical", vec!["hub.kind=\"quarter_car\"".to_string()]),
            (
                "quarter car, friction mu = 0.8, road normals, free wheel",
                vec!["hub.kind=\"quarter_car\"".to_string(), "contact.friction.mu=0.8".to_string(), "contact.normal=\"road\"".to_string(), "wheel.spin=\"free\"".to_string()],
            ),
        ] {
            let mut sets = vec![format!("duration_s={duration}")];
            sets.extend(extra);
            let t = timed_run(&sets);
            println!(
                "contact/default {label}: {} points, {:.0} Hz, {} s simulated in {:.3} s wall, {:.3} s CPU: real-time factor {:.2} (wall), {:.2} (CPU)",
                t.points, t.rate_hz, t.simulated_s, t.wall_s, t.cpu_s,
                t.simulated_s / t.wall_s,
                t.simulated_s / t.cpu_s
            );
            if let Some(c) = &t.cost {
                println!("  {}", c.line(t.cpu_s / t.steps as f64 * 1e9));
            }
        }
    }
}

/// The modal path on a 3D base with an exact contact patch, 100 and 300 modes.
fn bench_3d(path: &str, quick: bool) {
    let p = std::path::Path::new(path);
    if !p.is_file() {
        println!("contact/3d: skipped: ROLLTYRE_BENCH_BASE = {path} does not exist");
        return;
    }
    let t0 = std::time::Instant::now();
    let full = rolltyre::modal_base::format::load(p).unwrap();
    let load_s = t0.elapsed().as_secs_f64();
    let patch = std::env::var("ROLLTYRE_BENCH_PATCH").unwrap_or_else(|_| "40x10".into());
    let (nc, nl) = patch.split_once('x').map(|(a, b)| (a.parse::<usize>().unwrap(), b.parse::<usize>().unwrap())).expect("ROLLTYRE_BENCH_PATCH: NCxNL");
    let duration = std::env::var("ROLLTYRE_BENCH_DURATION").unwrap_or_else(|_| if quick { "0.005".into() } else { "0.2".into() });
    let sizes = std::env::var("ROLLTYRE_BENCH_MODES").unwrap_or_else(|_| "100,300".into());
    println!(
        "contact/3d: {} ({} nodes, {} DOFs, {} modes, loaded in {load_s:.2} s)",
        path,
        full.nodes.len(),
        full.n_dofs(),
        full.n_modes()
    );
    for m in sizes.split(',').map(|s| s.trim().parse::<usize>().unwrap()) {
        if m > full.n_modes() {
            println!("contact/3d {m} modes: skipped: the base has {} modes", full.n_modes());
            continue;
        }
        let mut base = full.clone();
        base.truncate_modes(m);
        let dir = std::env::temp_dir().join(format!("rolltyre-bench3d-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let npz = dir.join(format!("base{m}.npz"));
        rolltyre::modal_base::format::save(&base, &npz).unwrap();
        let fmax = base.omega_rad_per_s.iter().cloned().fold(0.0, f64::max) / std::f64::consts::TAU;
        let rate = (2.5 * fmax / 1000.0).ceil().max(20.0) * 1000.0;
        let sets = vec![
            "solver=modal".to_string(),
            format!("tyre={}", npz.display()),
            format!("duration_s={duration}"),
            format!("sample_rate_hz={rate}"),
            format!("contact.patch=[{nc}, {nl}]"),
            "contact.stiffness_n_per_m=4e5".into(),
            "contact.footprint_half_width_m=0.004".into(),
            "load_n=3000.0".into(),
            "damping={ kind = \"modal\", ratio = 0.02 }".into(),
            // On the class C road from the start, past the 2 m level lead-in (a run of 0.2 s
            // from the default start would roll mostly on the level road).
            "road_start_m=3.0".into(),
        ];
        let t = timed_run(&sets);
        println!(
            "contact/3d/modal {m} modes (to {fmax:.0} Hz): {} points ({nc} × {nl}), {:.0} Hz, {:.3} s simulated in {:.3} s wall, {:.3} s CPU (prepare {:.2} s): real-time factor {:.2} (wall), {:.2} (CPU); {:.1} µs CPU per step",
            t.points, t.rate_hz, t.simulated_s, t.wall_s, t.cpu_s, t.prepare_s,
            t.simulated_s / t.wall_s,
            t.simulated_s / t.cpu_s,
            1e6 * t.cpu_s / t.steps as f64
        );
        if !every_point_only() {
            let e = timed_run_with(&sets, true);
            println!(
                "  reach skipped {:.0} % of the point-steps, refreshed at {:.1} % of the steps, Newton on {:.1} rows per step ({} solves again over the span); every point at every step: real-time factor {:.2} (CPU), {:.1} µs CPU per step",
                100.0 * t.skipped,
                100.0 * t.refreshed,
                t.newton_rows,
                t.newton_retries,
                e.simulated_s / e.cpu_s,
                1e6 * e.cpu_s / e.steps as f64
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// What one timed case measured.
struct Timing {
    cost: Option<CostModel>,
    /// The share of point-steps whose response and road query the reach skipped.
    skipped: f64,
    /// The share of steps that refreshed the reach (computed every point).
    refreshed: f64,
    /// Newton's rows per step with the reach, and the solves done again over the span.
    newton_rows: f64,
    newton_retries: usize,
    points: usize,
    rate_hz: f64,
    steps: usize,
    simulated_s: f64,
    prepare_s: f64,
    wall_s: f64,
    cpu_s: f64,
}

/// Prepare and run the default scenario with `sets`, timing the run by wall clock and by the
/// thread's CPU time.
/// Multiply-adds per step of the modal path's stages (the cost model of docs/performance.md):
/// `n` complex states (one per conjugate pair), `d` force directions, `nc` points of which
/// `na` are loaded on average, `k` Newton iterations per step, `rows` output rows, `cells`
/// road cells per footprint.
///
/// - patch response `r = Re(C V y)`: 2 d nc n (re·re − im·im);
/// - state update `y ← E y + W F`: 4 n (the complex diagonal) + 2 n d na (the loaded columns);
/// - outputs (rim reactions, momentum balance): rows (2 n + na);
/// - Newton: k (nc na + 2 na²) for the residuals and the triangular solves, plus na³/3 for a
///   fresh factorisation (counted at every step: an upper bound);
/// - road: nc cells (footprint sums).
struct CostModel {
    response: f64,
    update: f64,
    outputs: f64,
    newton: f64,
    road: f64,
}

impl CostModel {
    fn of(sim: &Simulation, out: &rolltyre::contact::simulate::RunOutput) -> CostModel {
        let n = sim.foh.n_states() as f64;
        let d = sim.dirs as f64;
        let nc = sim.points.len() as f64;
        let steps = out.records.len().max(1) as f64;
        let na = out.records.iter().map(|r| r.points_in_contact as f64).sum::<f64>() / steps;
        let k = out.newton_total as f64 / steps;
        let rows = 9.0 + sim.probe_labels.len() as f64;
        let cells = (sim.points.spacing_m / sim.road.spacing_m()).ceil() + 1.0;
        // The points whose response and road the step computes (all but those the reach skips).
        let near = nc - out.reach.map_or(0.0, |r| r.skipped as f64 / steps);
        CostModel {
            response: 2.0 * d * near * n,
            update: 4.0 * n + 2.0 * n * d * na,
            outputs: rows * (2.0 * n + na),
            newton: k * (nc * na + 2.0 * na * na) + na * na * na / 3.0,
            road: near * cells,
        }
    }

    fn total(&self) -> f64 {
        self.response + self.update + self.outputs + self.newton + self.road
    }

    /// One line: the model's multiply-adds, the measured time per step, and how far it is
    /// from the arithmetic bound at `MAC_PER_NS` (two 4-wide AVX2 FMAs per cycle at 2.5 GHz).
    fn line(&self, ns_per_step: f64) -> String {
        const MAC_PER_NS: f64 = 20.0;
        let t = self.total();
        format!(
            "cost model {:.0} MAC/step (response {:.0}, update {:.0}, outputs {:.0}, Newton {:.0}, road {:.0}); measured {:.0} ns/step = {:.2} MAC/ns, {:.1} × the bound at {MAC_PER_NS} MAC/ns",
            t, self.response, self.update, self.outputs, self.newton, self.road, ns_per_step, t / ns_per_step, ns_per_step / (t / MAC_PER_NS)
        )
    }
}

fn timed_run(sets: &[String]) -> Timing {
    timed_run_with(sets, every_point_only())
}

/// `ROLLTYRE_BENCH_EVERY_POINT=1`: every case runs the reach's oracle only (every point at
/// every step), and the comparison lines are left out (e.g. to count instructions of each
/// under `valgrind --tool=callgrind`, one process per variant).
fn every_point_only() -> bool {
    std::env::var("ROLLTYRE_BENCH_EVERY_POINT").is_ok_and(|v| v == "1")
}

/// [`timed_run`], with `every_point` the step's oracle that computes the response and the road
/// at every patch point (no reach, contact/reach.rs).
fn timed_run_with(sets: &[String], every_point: bool) -> Timing {
    let sc = Scenario::default_with(sets).unwrap();
    let t0 = std::time::Instant::now();
    let mut sim = Simulation::prepare(sc).unwrap();
    sim.every_point = every_point;
    let prepare_s = t0.elapsed().as_secs_f64();
    let c0 = thread_cpu_s();
    let out = sim.run(None, |_| {}).unwrap();
    let cpu_s = thread_cpu_s() - c0;
    let steps = out.records.len();
    let cost = (sim.green.is_none() && sim.brush.is_none()).then(|| CostModel::of(&sim, &out));
    let skipped = out.reach.map_or(0.0, |r| r.skipped as f64 / r.point_steps.max(1) as f64);
    let refreshed = out.reach.map_or(0.0, |r| r.refreshes as f64 / steps.max(1) as f64);
    let newton_rows = out.reach.map_or(0.0, |r| r.newton_rows as f64 / steps.max(1) as f64);
    let newton_retries = out.reach.map_or(0, |r| r.newton_retries);
    Timing {
        skipped,
        refreshed,
        newton_rows,
        newton_retries,
        cost,
        points: sim.points.len(),
        rate_hz: 1.0 / sim.dt_s,
        steps,
        simulated_s: steps as f64 * sim.dt_s,
        prepare_s,
        wall_s: out.wall_s,
        cpu_s,
    }
}

/// CPU time of the calling thread, s.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid timespec out-pointer and a clock id libc knows.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
