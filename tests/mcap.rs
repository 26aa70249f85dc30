//! MCAP logs, checked by their users' own readers: the official `mcap` Python reader (with the
//! ROS 2 and protobuf decoders, which decode with the schemas stored in the file) and Rerun's
//! MCAP importer.

use crate::util::{self, TempDir};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Default sample rate over the MCAP surface rate (20 kHz / 250 frames/s).
const FRAME_STRIDE: usize = 80;
const PY_MODULES: &str = "mcap.reader, mcap_ros2.decoder, mcap_protobuf.decoder, numpy";

fn python() -> Option<PathBuf> {
    let py = util::python_with(PY_MODULES);
    if py.is_none() {
        assert!(!util::under_ci(), "CI: no Python with {PY_MODULES} (tests/run.sh creates .venv)");
        eprintln!("skipping: no Python with {PY_MODULES} (run tests/run.sh)");
    }
    py
}

/// The `rerun` CLI of the same environment as the Python that has `rerun` (rerun-sdk).
fn rerun() -> Option<PathBuf> {
    let found = util::python_with("rerun").and_then(|py| {
        let beside = py.parent().map(|d| d.join("rerun")).filter(|p| p.is_file());
        beside.or_else(|| Some(PathBuf::from("rerun"))).filter(|r| Command::new(r).arg("--version").output().is_ok_and(|o| o.status.success()))
    });
    if found.is_none() {
        assert!(!util::under_ci(), "CI: no rerun CLI (rerun-sdk in .venv, created by tests/run.sh)");
        eprintln!("skipping: no rerun CLI (run tests/run.sh)");
    }
    found
}

fn check_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("mcap_check.py")
}

fn csv_rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

/// Run the Python check on a log; panics with its message.
fn py_check(py: &Path, mcap: &Path, csv: &Path, steps: usize, frames: usize, cut_short: bool) {
    py_check_with(py, mcap, csv, steps, frames, cut_short, &[]);
}

/// The same with extra checker options (`--surface-points`, `--radius-range`).
fn py_check_with(py: &Path, mcap: &Path, csv: &Path, steps: usize, frames: usize, cut_short: bool, extra: &[String]) {
    let mut cmd = Command::new(py);
    cmd.arg(check_script()).arg(mcap).arg(csv).args(["--steps", &steps.to_string(), "--frames", &frames.to_string()]);
    if cut_short {
        cmd.arg("--cut-short");
    }
    cmd.args(extra);
    let out = cmd.output().unwrap();
    let (so, se) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "mcap_check.py failed:\n{so}\n{se}");
    assert!(so.contains("mcap_check: ok"), "{so}");
}

/// `rerun mcap check`, then `rerun mcap convert` and `rerun rrd print -v`: the entities that
/// must come out as Rerun archetypes (convert exits 0 even on a broken file, so look for them).
fn rerun_check(rr: &Path, mcap: &Path, dir: &Path) {
    let env = |c: &mut Command| {
        c.env("RERUN_ANALYTICS", "false");
    };
    let mut c = Command::new(rr);
    c.args(["mcap", "check"]).arg(mcap);
    env(&mut c);
    let out = c.output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "rerun mcap check failed:\n{text}");
    for topic in ["/hub/wrench", "/contact/summary", "/contact/pressure", "/tf", "/tyre/surface", "/tyre/scene"] {
        let line = text.lines().find(|l| l.trim_end().ends_with("—") && l.contains(topic));
        assert!(line.is_some_and(|l| l.trim_start().starts_with("ok")), "rerun mcap check: {topic} not ok:\n{text}");
    }
    let rrd = dir.join("run.rrd");
    let mut c = Command::new(rr);
    c.args(["mcap", "convert"]).arg(mcap).arg("-o").arg(&rrd);
    env(&mut c);
    let out = c.output().unwrap();
    assert!(out.status.success(), "rerun mcap convert failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut c = Command::new(rr);
    c.args(["rrd", "print", "-v"]).arg(&rrd);
    env(&mut c);
    let out = c.output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "rerun rrd print failed: {}", String::from_utf8_lossy(&out.stderr));
    for want in [
        "/hub/wrench@Scalars:scalars",
        "/contact/summary@Scalars:scalars",
        "/tyre/surface@Points3D:positions",
        "/tyre/surface@Points3D:colors",
        "/tf@Transform3D:translation",
        "/tf@Transform3D:quaternion",
    ] {
        assert!(text.contains(want), "rerun rrd print -v lacks {want}:\n{text}");
    }
}

#[test]
fn mcap_log_is_read_by_the_official_reader_and_matches_the_csv() {
    let Some(py) = python() else { return };
    let d = TempDir::new("mcap-reader");
    let (code, so, se) = util::run(&["simulate", "--set", "duration_s=0.05", "--set", "output.plots=false", "-o", "out", "--mcap", "run.mcap"], d.path());
    assert_eq!(code, 0, "{so}\n{se}");
    assert!(so.contains("MCAP log run.mcap"), "{so}");
    // 0.05 s at 20 kHz: 1000 steps; surface at 250 frames/s: 12 frames; no response.npz asked.
    assert!(!d.join("out/response.npz").exists(), "response.npz written though frame_rate_hz = 0");
    py_check(&py, &d.join("run.mcap"), &d.join("out/hub.csv"), 1000, 1000 / FRAME_STRIDE, false);
}

#[test]
fn rerun_imports_surface_transform_and_wrench_scalars() {
    let Some(rr) = rerun() else { return };
    let d = TempDir::new("mcap-rerun");
    let (code, so, se) = util::run(&["simulate", "--set", "duration_s=0.02", "--set", "output.plots=false", "--set", "output.mcap=true", "-o", "out"], d.path());
    assert_eq!(code, 0, "{so}\n{se}");
    rerun_check(&rr, &d.join("out/run.mcap"), d.path());
}

#[test]
fn mcap_output_field_rejects_an_empty_name() {
    let d = TempDir::new("mcap-field");
    let (code, _, se) = util::run(&["simulate", "--set", "output.mcap=\"\"", "--set", "duration_s=0.01", "-o", "out"], d.path());
    assert_eq!(code, 2, "{se}");
    assert!(se.contains("output.mcap") && se.lines().count() == 1, "{se}");
}

#[cfg(unix)]
#[test]
fn sigint_half_way_leaves_a_log_both_readers_accept_with_cut_short_metadata() {
    let (Some(py), Some(rr)) = (python(), rerun()) else { return };
    let d = TempDir::new("mcap-sigint");
    let duration_s = 2.0;
    let dur = format!("duration_s={duration_s}");
    let args = ["simulate", "--set", &dur, "--set", "output.plots=false", "-o", "out", "--mcap", "run.mcap"];
    let out = util::interrupt_at_step(&args, d.path(), 10_000);
    let se = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "exit status {:?}: {se}", out.status);
    assert!(se.contains("interrupted at t ="), "{se}");
    let csv = d.join("out/hub.csv");
    let steps = csv_rows(&csv);
    assert!(steps > 0 && steps < (duration_s * 20000.0) as usize, "{steps} steps: the run was not cut half-way");
    py_check(&py, &d.join("run.mcap"), &csv, steps, steps / FRAME_STRIDE, true);
    rerun_check(&rr, &d.join("run.mcap"), d.path());
}

/// The shipped Foxglove layout plots what the log has: every Plot path names a logged array
/// topic and an element inside its label list (or the whole line-load array), and the 3D
/// panel colours the surface by the per-point colours the writer logs (`rgba-fields`).
#[test]
fn foxglove_layout_plots_logged_channels() {
    use rolltyre::output::mcap::{SUMMARY_LABEL, TOPIC_PRESSURE, TOPIC_SUMMARY, TOPIC_SURFACE, TOPIC_WHEEL, TOPIC_WRENCH, WHEEL_LABEL, WRENCH_LABEL};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("foxglove/rolltyre-layout.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let panels = v["configById"].as_object().unwrap();
    let mut plotted = Vec::new();
    for (id, cfg) in panels {
        if !id.starts_with("Plot!") {
            continue;
        }
        assert!(cfg["foxglovePanelTitle"].as_str().is_some_and(|t| !t.is_empty()), "{id}: no foxglovePanelTitle");
        for p in cfg["paths"].as_array().unwrap() {
            let s = p["value"].as_str().unwrap();
            let (topic, rest) = s.split_once(".data[").unwrap_or_else(|| panic!("{id}: path {s} is not TOPIC.data[i]"));
            if rest == ":]" {
                assert_eq!(topic, TOPIC_PRESSURE, "{id}: only the line load is plotted as a whole array");
                assert_eq!(cfg["xAxisVal"], "index", "{id}: the line load is plotted against the point index");
                plotted.push("line_load".to_string());
                continue;
            }
            let i: usize = rest.trim_end_matches(']').parse().unwrap();
            let label = match topic {
                t if t == TOPIC_WRENCH => WRENCH_LABEL,
                t if t == TOPIC_SUMMARY => SUMMARY_LABEL,
                t if t == TOPIC_WHEEL => WHEEL_LABEL,
                t => panic!("{id}: {t} is not a logged array topic"),
            };
            let name = label.split(',').nth(i).unwrap_or_else(|| panic!("{id}: {s}: index past {label}"));
            plotted.push(name.to_string());
        }
    }
    plotted.sort();
    assert_eq!(plotted, ["contact_force_n", "fx_n", "fz_n", "line_load", "my_nm", "slip_ratio"], "plotted elements");
    let three_d = panels.iter().find(|(id, _)| id.starts_with("3D!")).expect("a 3D panel").1;
    assert_eq!(three_d["topics"][TOPIC_SURFACE]["colorMode"], "rgba-fields");
    assert_eq!(three_d["followTf"], "hub");
}

/// A short 3D rolling run on the coarse CalculiX torus: the surface is the base's nodes (the
/// revolved section, every node), the wrench's six components equal hub.csv, every message
/// decodes with the file's own schemas, and Rerun imports it.
#[test]
fn mcap_log_of_a_3d_calculix_tyre_is_read_by_the_official_readers() {
    if !crate::fe::have_ccx() {
        return;
    }
    let Some(py) = python() else { return };
    let (stem, base, _) = crate::fe::inflated();
    let d = TempDir::new("mcap-3d");
    let scenario = format!(
        "tyre = '{}'\nspeed_kmh = 20.0\nload_n = 2000.0\nduration_s = 0.02\nsample_rate_hz = 10000.0\nroad_start_m = 1.0\n\
         road = {{ spacing_m = 0.005, width_m = 0.4, lateral_spacing_m = 0.01, section = [{{ kind = \"flat\", length_m = 1.1 }}, {{ kind = \"cleat\", height_m = 0.005, length_m = 0.05, z_range_m = [-0.2, 0.0] }}, {{ kind = \"flat\", length_m = 1.0 }}] }}\n\
         [contact]\nwindow_deg = 30.0\nstiffness_n_per_m = 5.0e6\nfootprint_half_width_m = 0.01\n[output]\nplots = false\nframe_rate_hz = 1000.0\n",
        stem.with_extension("npz").display()
    );
    std::fs::write(d.join("s.toml"), scenario).unwrap();
    let (code, so, se) = util::run(&["simulate", "s.toml", "-o", "out", "--mcap", "run.mcap"], d.path());
    assert_eq!(code, 0, "{so}\n{se}");
    // The drawn surface: every node, at its deformed position plus u (small): between the
    // inner and outer radius of the section about the axle.
    let radii: Vec<f64> = base.nodes.iter().map(|p| p[0].hypot(p[1])).collect();
    let (lo, hi) = radii.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let extra = vec![
        "--surface-points".to_string(),
        base.nodes.len().to_string(),
        "--radius-range".to_string(),
        format!("{}", lo - 1e-3),
        format!("{}", hi + 1e-3),
    ];
    // 0.02 s at 10 kHz: 200 steps; 1000 frames/s: 20 frames.
    py_check_with(&py, &d.join("run.mcap"), &d.join("out/hub.csv"), 200, 20, false, &extra);
    if let Some(rr) = rerun() {
        rerun_check(&rr, &d.join("run.mcap"), d.path());
    }
}
