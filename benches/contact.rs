//! Harness-free bench: real-time factor (simulated seconds per wall-clock second) of the
//! modal path, ring on foundation, 41 contact points, 20 kHz, 1 s over ISO 8608 class C,
//! with 100 and 300 modes. Prints one line per case.
use rolltyre::contact::scenario::Scenario;
use rolltyre::contact::simulate::Simulation;

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` runs this too: keep that quick.
    let quick = !std::env::args().any(|a| a == "--bench");
    let duration = if quick { "0.01" } else { "1.0" };
    for (label, tyre) in [("100 modes", "ring-fe-foundation"), ("300 modes", "MODEL300")] {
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
        let mut sets = vec![format!("tyre={tyre_arg}"), format!("duration_s={duration}"), "contact.window_deg=36".into()];
        if tyre == "MODEL300" {
            // 300 modes reach ~22 kHz at speed: the time step must resolve them.
            sets.push("sample_rate_hz=50000".into());
        }
        let sc = Scenario::default_with(&sets).unwrap();
        let t0 = std::time::Instant::now();
        let sim = Simulation::prepare(sc).unwrap();
        let prep = t0.elapsed().as_secs_f64();
        let out = sim.run(None, |_| {}).unwrap();
        let simulated = out.records.len() as f64 * sim.dt_s;
        println!(
            "contact/modal {label}: {} points, {:.0} Hz, {simulated} s simulated in {:.3} s (prepare {prep:.2} s): real-time factor {:.2}",
            sim.points.len(),
            1.0 / sim.dt_s,
            out.wall_s,
            simulated / out.wall_s
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
