//! Harness-free bench of the MCAP log: write throughput (MB/s of file and of message payload,
//! messages/s) and the slowdown of a run with full logging (CSV + MCAP, tyre surface at 500
//! frames/s) against CSV only, on the default scenario (ring on foundation, 100 modes,
//! 41 contact points, 20 kHz, 1 s over ISO 8608 class C). Prints one line per figure.
use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::Simulation;
use rolltyre::output::hub::write_hub_csv;
use rolltyre::output::mcap::{write_mcap, write_mcap_to, McapOptions};

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` runs this too: keep that quick.
    let quick = !std::env::args().any(|a| a == "--bench");
    let duration = if quick { "0.01" } else { "1.0" };
    let dir = std::env::temp_dir().join(format!("rolltyre-bench-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let opts = McapOptions { displacement_scale: 1.0, scenario_file: None };

    // CSV only: no frames.
    let sc = Scenario::default_with(&[format!("duration_s={duration}"), "output.frame_rate_hz=0".into()]).unwrap();
    let sim = Simulation::prepare(sc).unwrap();
    let t0 = std::time::Instant::now();
    let out = sim.run(None, |_| {}).unwrap();
    write_hub_csv(&dir.join("hub.csv"), &out.records).unwrap();
    let csv_only = t0.elapsed().as_secs_f64();

    // Full logging: frames at 500 /s, CSV, MCAP.
    let sc = Scenario::default_with(&[format!("duration_s={duration}"), "output.frame_rate_hz=500".into()]).unwrap();
    let sim = Simulation::prepare(sc).unwrap();
    let t0 = std::time::Instant::now();
    let out = sim.run(None, |_| {}).unwrap();
    let run_s = t0.elapsed().as_secs_f64();
    write_hub_csv(&dir.join("hub.csv"), &out.records).unwrap();
    let t1 = std::time::Instant::now();
    let st = write_mcap(&dir.join("run.mcap"), &sim.result(&out), &opts).unwrap();
    let mcap_file_s = t1.elapsed().as_secs_f64();
    let full = t0.elapsed().as_secs_f64();

    // Write throughput to memory (encoding + zstd + indexes), best of 3.
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let s = write_mcap_to(std::io::Cursor::new(Vec::with_capacity(st.bytes as usize)), &sim.result(&out), &opts).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        assert_eq!(s.messages, st.messages);
    }
    let simulated = out.records.len() as f64 * sim.dt_s;
    println!(
        "mcap/write {simulated} s simulated: {} messages, {:.2} MB file ({:.2} MB payload): {:.3} s to memory = {:.1} MB/s file, {:.1} MB/s payload, {:.0} messages/s; to file (fsync, rename) {:.3} s",
        st.messages,
        st.bytes as f64 / 1e6,
        st.payload_bytes as f64 / 1e6,
        best,
        st.bytes as f64 / 1e6 / best,
        st.payload_bytes as f64 / 1e6 / best,
        st.messages as f64 / best,
        mcap_file_s
    );
    for (t, n) in &st.per_topic {
        println!("mcap/topic {t}: {n} messages");
    }
    println!(
        "mcap/slowdown: CSV only {csv_only:.3} s; full logging {full:.3} s (run with frames {run_s:.3} s, MCAP {mcap_file_s:.3} s): ×{:.2}",
        full / csv_only
    );
    let _ = std::fs::remove_dir_all(&dir);
}
