//! Sweeps split over processes: `--shard I/N`, the schedulers' array variables,
//! `--skip-existing`, `--plan` and `sweep merge`.

use crate::util::{self, TempDir};
use std::path::Path;

/// Two roads × two speeds, short runs.
fn sweep_args(out: &str) -> Vec<String> {
    let roads = Path::new(env!("CARGO_MANIFEST_DIR")).join("roads");
    let road_arg = format!("{},{}", roads.join("cosine-bump-1mm-x-50mm.road.toml").display(), roads.join("iso8608-c.road.toml").display());
    ["sweep", "--speed-kmh", "30:60:2", "--road", &road_arg, "--set", "duration_s=0.02", "--set", "output.plots=false", "--jobs", "2", "-o", out]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn run_with(args: &[String], dir: &Path, env: &[(&str, &str)]) -> (i32, String, String) {
    let mut c = util::rolltyre();
    c.args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn with(mut base: Vec<String>, extra: &[&str]) -> Vec<String> {
    base.extend(extra.iter().map(|s| s.to_string()));
    base
}

fn rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).lines().map(str::to_string).collect()
}

/// A row without its last field (real_time_factor: the machine's speed, not the physics).
fn physics(row: &str) -> &str {
    &row[..row.rfind(',').unwrap()]
}

#[test]
fn the_union_of_the_shards_merged_equals_the_unsharded_sweep() {
    let d = TempDir::new("sweep-shards");
    let (code, out, err) = run_with(&sweep_args("whole"), d.path(), &[]);
    assert_eq!(code, 0, "{err}\n{out}");
    // Three shards, each index from another source: the flag, Slurm, Kubernetes, AWS Batch.
    let cases: [(&str, Vec<&str>, Vec<(&str, &str)>); 4] = [
        ("a", vec!["--shard", "0/4"], vec![]),
        ("b", vec![], vec![("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "4")]),
        ("c", vec!["--shard-count", "4"], vec![("JOB_COMPLETION_INDEX", "2")]),
        ("d", vec![], vec![("AWS_BATCH_JOB_ARRAY_INDEX", "3"), ("AWS_BATCH_JOB_ARRAY_SIZE", "4")]),
    ];
    for (dir, flags, env) in &cases {
        let (code, out, err) = run_with(&with(sweep_args(dir), flags), d.path(), env);
        assert_eq!(code, 0, "shard {dir}: {err}\n{out}");
        assert!(!d.join(dir).join("sweep.csv").exists(), "a shard of several writes no table");
        let runs: Vec<_> = std::fs::read_dir(d.join(dir)).unwrap().filter_map(|e| e.ok()).filter(|e| e.path().join("run.json").exists()).collect();
        assert_eq!(runs.len(), 1, "shard {dir} should hold one of the four runs: {err}");
    }
    let (code, out, err) = run_with(&["sweep", "merge", "a", "b", "c", "d", "-o", "merged"].map(String::from), d.path(), &[]);
    assert_eq!(code, 0, "{err}\n{out}");
    let (whole, merged) = (rows(&d.join("whole/sweep.csv")), rows(&d.join("merged/sweep.csv")));
    assert_eq!(whole.len(), 5, "header + 4 runs: {whole:?}");
    assert_eq!(whole[0], merged[0]);
    for (w, m) in whole.iter().zip(&merged).skip(1) {
        assert_eq!(physics(w), physics(m), "row of the merged shards differs from the unsharded sweep's");
    }
    assert_eq!(merged.len(), whole.len());
    // Each run's own files are byte-identical too.
    for w in &whole[1..] {
        let name = w.split(',').next().unwrap();
        let shard_dir = ["a", "b", "c", "d"].into_iter().find(|s| d.join(s).join(name).exists()).unwrap();
        let (x, y) = (std::fs::read(d.join("whole").join(name).join("hub.csv")).unwrap(), std::fs::read(d.join(shard_dir).join(name).join("hub.csv")).unwrap());
        assert!(x == y, "{name}: hub.csv of the shard differs from the unsharded run's");
    }
    // Merging the unsharded sweep's own folders rebuilds its tables byte for byte.
    let (code, _, err) = run_with(&["sweep", "merge", "whole", "-o", "again"].map(String::from), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    for f in ["sweep.csv", "sweep.json"] {
        assert!(std::fs::read(d.join("whole").join(f)).unwrap() == std::fs::read(d.join("again").join(f)).unwrap(), "{f} of the merge differs");
    }
}

#[test]
fn skip_existing_makes_a_retried_shard_idempotent_and_redoes_only_what_is_missing() {
    let d = TempDir::new("sweep-skip");
    let args = with(sweep_args("sh"), &["--shard", "1/2"]);
    let (code, _, err) = run_with(&args, d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let names: Vec<String> = std::fs::read_dir(d.join("sh")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 2, "shard 1/2 of 4 runs: {names:?}");
    let hub = |n: &str| std::fs::read(d.join("sh").join(n).join("hub.csv")).unwrap();
    let before: Vec<Vec<u8>> = names.iter().map(|n| hub(n)).collect();
    // The same command again refuses to overwrite; with --skip-existing it does nothing.
    let (code, _, err) = run_with(&args, d.path(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("exists: pass --force"), "{err}");
    let (code, _, err) = run_with(&with(args.clone(), &["--skip-existing"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("(0 done now, 2 complete before)"), "{err}");
    // A run whose record is gone (a task killed mid-run) is redone, and only it.
    std::fs::remove_file(d.join("sh").join(&names[0]).join("run.json")).unwrap();
    std::fs::write(d.join("sh").join(&names[0]).join("hub.csv"), b"half-written").unwrap();
    let (code, _, err) = run_with(&with(args.clone(), &["--skip-existing"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("(1 done now, 1 complete before)"), "{err}");
    let after: Vec<Vec<u8>> = names.iter().map(|n| hub(n)).collect();
    assert!(before == after, "the redone run differs from its first run");
    // The other shard's runs, then the merge, complete the sweep.
    let (code, _, err) = run_with(&with(sweep_args("sh"), &["--shard", "0/2"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_with(&["sweep", "merge", "sh"].map(String::from), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rows(&d.join("sh/sweep.csv")).len(), 5);
    // A record of another sweep in the way is refused under --skip-existing.
    let other = with(sweep_args("sh"), &["--shard", "1/2", "--skip-existing", "--set", "contact.window_deg=30"]);
    let (code, _, err) = run_with(&other, d.path(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("run.json: the run of another sweep"), "{err}");
}

#[test]
fn plan_prints_one_json_line_per_run_of_the_shard() {
    let d = TempDir::new("sweep-plan");
    let (code, out, err) = run_with(&with(sweep_args("p"), &["--plan"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}"))).collect();
    assert_eq!(lines.len(), 4, "{out}");
    for (k, l) in lines.iter().enumerate() {
        assert_eq!(l["index"].as_u64(), Some(k as u64));
        assert_eq!(l["shard"].as_str(), Some(format!("{k}/4").as_str()));
        assert_eq!(l["done"].as_bool(), Some(false));
    }
    assert_eq!(lines[1]["speed_kmh"].as_f64(), Some(60.0));
    assert_eq!(lines[2]["road"].as_str(), Some("iso8608-c"));
    assert!(!d.join("p").exists(), "--plan runs nothing");
    // One line's shard runs exactly that run, and the plan then says it is done.
    let (code, _, err) = run_with(&with(sweep_args("p"), &["--shard", lines[2]["shard"].as_str().unwrap()]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let (_, out, _) = run_with(&with(sweep_args("p"), &["--plan", "--shard", "0/2"]), d.path(), &[]);
    let done: Vec<(u64, bool)> = out.lines().map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()).map(|v| (v["index"].as_u64().unwrap(), v["done"].as_bool().unwrap())).collect();
    assert_eq!(done, vec![(0, false), (2, true)]);
}

#[test]
fn merge_refuses_missing_runs_and_runs_of_another_sweep() {
    let d = TempDir::new("sweep-merge-bad");
    let (code, _, err) = run_with(&with(sweep_args("s0"), &["--shard", "0/2"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_with(&["sweep", "merge", "s0"].map(String::from), d.path(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("2 of 4 runs missing (index 1, 3)"), "{err}");
    let (code, _, err) = run_with(&with(sweep_args("s1"), &["--shard", "1/2", "--set", "contact.window_deg=30"]), d.path(), &[]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_with(&["sweep", "merge", "s0", "s1"].map(String::from), d.path(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("belongs to another sweep"), "{err}");
    let (code, _, err) = run_with(&["sweep", "merge", "nowhere"].map(String::from), d.path(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.lines().count() == 1 && err.contains("nowhere"), "{err}");
}

#[test]
fn bad_shards_are_refused_naming_the_flag_or_the_variable() {
    let d = TempDir::new("sweep-shard-bad");
    for (flags, env, want) in [
        (vec!["--shard", "4/4"], vec![], "--shard '4/4'"),
        (vec!["--shard", "x"], vec![], "--shard 'x'"),
        (vec![], vec![("JOB_COMPLETION_INDEX", "1")], "--shard-count"),
        (vec![], vec![("SLURM_ARRAY_TASK_ID", "one"), ("SLURM_ARRAY_TASK_COUNT", "4")], "SLURM_ARRAY_TASK_ID='one'"),
        (vec!["--shard-count", "3"], vec![], "no shard index"),
    ] {
        let (code, _, err) = run_with(&with(sweep_args("x"), &flags), d.path(), &env);
        assert_eq!(code, 2, "{flags:?} {env:?}: {err}");
        assert!(err.trim().lines().count() == 1 && err.contains(want), "{flags:?} {env:?}: {err}");
    }
    assert!(!d.join("x").exists());
}

#[test]
fn the_sweep_ranks_rougher_faster_and_frictional_runs_costlier() {
    // The queue starts the costliest runs first (src/sweep/schedule.rs). Its road term is the
    // speed times the centre line's RMS slope: the two ISO 8608 roads share their seed, so
    // class C's heights are class A's times √(256/16) = 4, and so is the term at one speed.
    let key = |road: &str, kmh: &str, extra: &[&str]| {
        let road = format!("road=\"roads/iso8608-{road}.road.toml\"");
        let speed = format!("speed_kmh={kmh}");
        let mut sets = vec![road.as_str(), speed.as_str(), "duration_s=0.05", "road_start_m=3.0"];
        sets.extend_from_slice(extra);
        rolltyre::sweep::cost_key(&util::default_sim(&sets))
    };
    let (a60, c60, c120) = (key("a", "60", &[]), key("c", "60", &[]), key("c", "120", &[]));
    let ratio = c60.1 / a60.1;
    assert!((ratio - 4.0).abs() < 1e-9, "class C against class A at 60 km/h: got {ratio}, expected 4");
    assert!(c120.1 > c60.1, "120 km/h against 60 km/h on class C: got {} <= {}", c120.1, c60.1);
    assert_eq!(a60.0, c60.0, "the same work per run on either road");
    let friction = key("c", "60", &["contact.friction.mu=0.8"]);
    assert!(friction.0 > c60.0, "friction: got {} <= {}", friction.0, c60.0);
    let order = rolltyre::sweep::costliest_first(&[a60, c120, c60, friction]);
    assert_eq!(order, vec![3, 1, 2, 0], "got {order:?}");
}
