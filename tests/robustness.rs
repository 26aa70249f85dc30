//! Robustness: the saved fuzz corpus replayed on every reader, one test per class of
//! bad input, resource limits, no-overwrite, and SIGINT on a CSV-only run.

use crate::util::{self, TempDir};
use rolltyre::files::fuzz_entries;
use std::path::{Path, PathBuf};

fn corpus_files(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut files = Vec::new();
    for sub in ["corpus", "regressions"] {
        if let Ok(rd) = std::fs::read_dir(root.join(sub).join(target)) {
            files.extend(rd.map(|e| e.unwrap().path()).filter(|p| p.is_file()));
        }
    }
    files.sort();
    files
}

/// An error message as the CLI prints it: one line that names the input.
fn assert_one_line_naming(msg: &str, name: &str, what: &str) {
    assert!(!msg.trim().is_empty(), "{what}: empty error message");
    assert_eq!(msg.lines().count(), 1, "{what}: error is not one line:\n{msg}");
    assert!(msg.contains(name), "{what}: error does not name {name}: {msg}");
}

/// Every saved input of every target, through the same entry point the fuzzer ran: no panic,
/// and every refusal is a one-line message naming the (fuzz) file.
#[test]
fn fuzz_corpus_replays_without_panics_and_every_refusal_names_the_file() {
    let mut total = 0;
    let mut failures = Vec::new();
    for &t in fuzz_entries::TARGETS {
        let files = corpus_files(t);
        assert!(!files.is_empty(), "no saved inputs for fuzz target {t} (fuzz/corpus/{t})");
        for f in files {
            let data = std::fs::read(&f).unwrap();
            total += 1;
            match std::panic::catch_unwind(|| fuzz_entries::run(t, &data)) {
                Err(_) => failures.push(format!("{t}: {} panicked", f.display())),
                Ok(Err(msg)) => {
                    if msg.lines().count() != 1 || !msg.contains("fuzz.") {
                        failures.push(format!("{t}: {}: message not one line naming the file: {msg:?}", f.display()));
                    }
                }
                Ok(Ok(())) => {}
            }
        }
    }
    assert!(failures.is_empty(), "{} of {total} corpus inputs failed:\n{}", failures.len(), failures.join("\n"));
    eprintln!("replayed {total} corpus inputs over {} targets", fuzz_entries::TARGETS.len());
}

/// The first saved input of a target that the reader accepts (the seed the cases mutate).
fn accepted_seed(target: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target).join(name);
    let data = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    if let Err(e) = fuzz_entries::run(target, &data) {
        panic!("seed {} is refused: {e}", p.display());
    }
    data
}

fn replace_once(data: &[u8], from: &str, to: &str) -> Vec<u8> {
    let s = String::from_utf8(data.to_vec()).unwrap();
    assert!(s.contains(from), "seed has no '{from}'");
    s.replacen(from, to, 1).into_bytes()
}

/// Each reader: truncated file, wrong magic/header, NaN/Inf, huge dimensions, non-UTF-8
/// bytes, empty file — a clear one-line error that names the file and the line, byte or
/// field, never a panic. `want` is the locator the message must contain.
#[test]
fn every_reader_refuses_each_class_of_bad_input_with_a_located_message() {
    let csv = accepted_seed("road_csv", "profile.csv");
    let erd = accepted_seed("road_erd", "two-channel.erd");
    let crg = accepted_seed("road_crg", "lrfi.crg");
    let krbi = accepted_seed("road_crg", "krbi.crg");
    let crg_at = String::from_utf8_lossy(&crg).find("INCREMENT = 1.0").unwrap() + 12;
    let rtoml = accepted_seed("road_toml", "cleat-10mm-x-20mm.road.toml");
    let sc = accepted_seed("scenario_toml", "short.toml");
    let model = accepted_seed("model_toml", "ring-fe.toml");
    let npz = accepted_seed("modal_base", "ring-analytic.npz");
    let dof = accepted_seed("calculix", "mat.dof");
    let eig = accepted_seed("calculix", "small.eig");
    let mas = accepted_seed("calculix", "mat.mas");
    let frd = accepted_seed("calculix", "head.frd");
    let dat = accepted_seed("calculix", "job.dat");
    // small.eig: selector, 2 size bytes, 3 ints, 4 nodes × 32 bytes, nev, then ω²₁.
    let mut nan_eig = eig.clone();
    let at = 3 + 12 + 4 * 32 + 4;
    nan_eig[at..at + 8].copy_from_slice(&f64::NAN.to_ne_bytes());
    let with_ff = |d: &[u8], at: usize| {
        let mut v = d.to_vec();
        v.insert(at, 0xff);
        v
    };
    let mut npz_bad_magic = npz.clone();
    npz_bad_magic[..4].copy_from_slice(b"NOPE");
    let cases: Vec<(&str, &str, Vec<u8>, &str)> = vec![
        // road CSV
        ("road_csv", "empty", vec![], "fuzz.csv: empty file"),
        ("road_csv", "truncated", csv[..csv.len() / 2 - 3].to_vec(), "fuzz.csv:"),
        ("road_csv", "wrong header", replace_once(&csv, "s_m,height_m", "x,y"), "fuzz.csv:1:"),
        ("road_csv", "NaN", replace_once(&csv, "\n0.020000,", "\nNaN,"), "fuzz.csv:3: s_m: 'NaN' is not finite"),
        ("road_csv", "Inf", replace_once(&csv, "\n0.020000,", "\ninf,"), "fuzz.csv:3:"),
        ("road_csv", "non-UTF-8", with_ff(&csv, 30), "fuzz.csv: byte 30: (line 2)"),
        ("road_csv", "2 MB line", [csv.clone(), vec![b'1'; 2 << 20]].concat(), "fuzz.csv:41: line longer than"),
        // ERD
        ("road_erd", "empty", vec![], "fuzz.erd: empty file"),
        ("road_erd", "wrong magic", replace_once(&erd, "ERDFILEV2.00", "ERDFILEV9?"), "fuzz.erd:1:"),
        ("road_erd", "truncated", erd[..40].to_vec(), "fuzz.erd:"),
        ("road_erd", "NaN", replace_once(&erd, "0.5000,", "nan,"), "fuzz.erd:8:"),
        ("road_erd", "huge sample count", replace_once(&erd, "      6,", " 999999999999,"), "fuzz.erd:"),
        ("road_erd", "non-UTF-8", with_ff(&erd, 5), "fuzz.erd: byte 5: (line 1)"),
        // OpenCRG
        ("road_crg", "empty", vec![], "fuzz.crg: empty file"),
        ("road_crg", "wrong header", replace_once(&crg, "$ROAD_CRG", "$NOT_CRG"), "fuzz.crg:"),
        ("road_crg", "truncated text", crg[..crg.len() - 15].to_vec(), "fuzz.crg:"),
        ("road_crg", "truncated binary", krbi[..krbi.len() - 6].to_vec(), "fuzz.crg: byte "),
        ("road_crg", "10^12 grid points", replace_once(&crg, "REFERENCE_LINE_END_U = 2.0", "REFERENCE_LINE_END_U = 1e12"), "refusing to allocate"),
        ("road_crg", "Inf in a header value", replace_once(&crg, "= 1.0\nREFERENCE_LINE_END_U", "= inf\nREFERENCE_LINE_END_U"), "fuzz.crg:"),
        ("road_crg", "non-UTF-8 header value", with_ff(&crg, crg_at), "fuzz.crg:4:"),
        // composed roads
        ("road_toml", "empty", vec![], "fuzz.road.toml: empty file"),
        ("road_toml", "not TOML", b"spacing_m = = 1\n".to_vec(), "fuzz.road.toml:1:"),
        ("road_toml", "NaN spacing", replace_once(&rtoml, "spacing_m = 0.001", "spacing_m = nan"), "spacing_m"),
        ("road_toml", "1e12 samples", replace_once(&rtoml, "spacing_m = 0.001", "spacing_m = 1e-9"), "fuzz.road.toml"),
        ("road_toml", "non-UTF-8", with_ff(&rtoml, 3), "fuzz.road.toml: byte 3"),
        // scenario
        ("scenario_toml", "empty", vec![], "fuzz.scenario.toml: empty file"),
        ("scenario_toml", "unknown field", [sc.clone(), b"speed_kph = 3\n".to_vec()].concat(), "speed_kph"),
        ("scenario_toml", "NaN speed", replace_once(&sc, "speed_kmh = 40", "speed_kmh = nan"), "speed_kmh"),
        ("scenario_toml", "10^12 steps", replace_once(&sc, "duration_s = 0.1", "duration_s = 1e8"), "duration_s"),
        ("scenario_toml", "truncated", sc[..sc.len() / 3].to_vec(), "fuzz.scenario.toml"),
        ("scenario_toml", "non-UTF-8", with_ff(&sc, 7), "fuzz.scenario.toml: byte 7 (line 1)"),
        // model
        ("model_toml", "empty", vec![], "fuzz.model.toml: empty file"),
        ("model_toml", "wrong source", replace_once(&model, "ring-fe", "ring-xx"), "field 'source'"),
        ("model_toml", "Inf radius", replace_once(&model, "radius_m = 0.3", "radius_m = inf"), "ring.radius_m"),
        ("model_toml", "huge mesh", replace_once(&model, "elements = 12", "elements = 1000000000000"), "ring.elements"),
        ("model_toml", "non-UTF-8", with_ff(&model, 4), "fuzz.model.toml: byte 4 (line 1)"),
        // modal base
        ("modal_base", "empty", vec![], "fuzz.npz"),
        ("modal_base", "wrong magic", npz_bad_magic, "fuzz.npz"),
        ("modal_base", "truncated", npz[..npz.len() / 2].to_vec(), "fuzz.npz"),
        // CalculiX
        ("calculix", "empty .dof", b"2".to_vec(), "fuzz.dof: empty file"),
        ("calculix", "bad .dof line", replace_once(&dof, "\n1.2\n", "\n1.x\n"), "fuzz.dof:2: direction 'x'"),
        ("calculix", "non-UTF-8 .dof", with_ff(&dof, 3), "fuzz.dof: byte 2 (line 1)"),
        ("calculix", "NaN in .mas", replace_once(&mas, "7.1626576761669e-03", "NaN"), "fuzz.mas:1: non-finite"),
        ("calculix", ".mas index past the matrix", replace_once(&mas, "\n1 2 ", "\n65 65 "), "fuzz.mas:2: index (65, 65)"),
        ("calculix", "truncated .eig", eig[..eig.len() - 9].to_vec(), "fuzz.eig: "),
        ("calculix", "wrong .eig header", [&eig[..3], &[7u8, 0, 0, 0][..], &eig[7..]].concat(), "fuzz.eig: cyclic"),
        ("calculix", "NaN eigenvalue", nan_eig, "fuzz.eig: eigenvalue 1 is not finite"),
        ("calculix", "truncated .frd", frd[..frd.len() - 6].to_vec(), "fuzz.frd:"),
        ("calculix", "non-UTF-8 .dat", with_ff(&dat, 10), "fuzz.dat: byte 9 (line 2)"),
    ];
    let mut bad = Vec::new();
    for (t, what, data, want) in &cases {
        match std::panic::catch_unwind(|| fuzz_entries::run(t, data)) {
            Err(_) => bad.push(format!("{t} / {what}: panicked")),
            Ok(Ok(())) => bad.push(format!("{t} / {what}: accepted")),
            Ok(Err(msg)) => {
                if msg.lines().count() != 1 || !msg.contains(want) {
                    bad.push(format!("{t} / {what}: got {msg:?}, expected one line containing {want:?}"));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{} of {} cases:\n{}", bad.len(), cases.len(), bad.join("\n"));
}

/// The modal-base file: arrays whose sizes disagree (a DOF count that does not match the
/// mode shapes) are refused before anything is built, naming the member.
#[test]
fn modal_base_with_mismatched_dof_count_is_refused_naming_the_array() {
    use rolltyre::files::npz::{from_npz_bytes, to_npz_bytes, Member, NpyArray};
    let npz = accepted_seed("modal_base", "ring-analytic.npz");
    let mut members: Vec<(String, Member)> = from_npz_bytes(&npz).unwrap().into_iter().collect();
    let (_, dof) = members.iter_mut().find(|(n, _)| n == "dof_node").expect("dof_node member");
    let Member::Array(a) = dof else { panic!("dof_node is not an array") };
    let n = a.shape[0];
    *a = NpyArray::i64(vec![n - 1], (0..n as i64 - 1).map(|i| i / 3).collect());
    let bytes = to_npz_bytes(&members);
    let msg = fuzz_entries::run("modal_base", &bytes).expect_err("a base with one DOF too few was accepted");
    assert_one_line_naming(&msg, "fuzz.npz", "mismatched DOF count");
    assert!(msg.contains("dof_"), "the message does not name the DOF arrays: {msg}");
}

/// A file far larger than its reader accepts is refused from its size, before it is read.
#[test]
fn oversized_scenario_is_refused_before_reading() {
    let d = TempDir::new("robust-big");
    let p = d.join("big.toml");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(rolltyre::files::limits::MAX_TOML_BYTES + 1).unwrap();
    drop(f);
    let (code, _, se) = util::run(&["simulate", "big.toml", "-o", "out"], d.path());
    assert_eq!(code, 2, "{se}");
    assert_one_line_naming(se.trim(), "big.toml", "oversized scenario");
    assert!(se.contains("more than this reader accepts"), "{se}");
    assert!(!d.join("out").exists(), "output directory created for a refused input");
}

/// No data lost: an existing output is never replaced without `--force` — the run refuses
/// before it starts (exit 2, one line naming the file) and the old file is untouched.
#[test]
fn existing_outputs_are_not_overwritten_without_force() {
    let d = TempDir::new("robust-force");
    let args = ["simulate", "--set", "duration_s=0.005", "--set", "output.plots=false", "-o", "out"];
    let (code, _, se) = util::run(&args, d.path());
    assert_eq!(code, 0, "{se}");
    let hub = d.join("out/hub.csv");
    let first = std::fs::read(&hub).unwrap();
    let (code, _, se) = util::run(&[&args[..], &["--set", "speed_kmh=30"]].concat(), d.path());
    assert_eq!(code, 2, "second run over the same outputs: exit {code}: {se}");
    assert_one_line_naming(se.trim(), "out/", "existing output");
    assert!(se.contains("--force"), "the message does not say how to overwrite: {se}");
    assert_eq!(std::fs::read(&hub).unwrap(), first, "hub.csv changed although the run was refused");
    let (code, _, se) = util::run(&[&args[..], &["--set", "speed_kmh=30", "--force"]].concat(), d.path());
    assert_eq!(code, 0, "{se}");
    assert_ne!(std::fs::read(&hub).unwrap(), first, "--force did not replace hub.csv");
    // the same rule for a single-file output
    let gen = ["road", "generate", "--iso8608", "C", "--length-m", "5", "--spacing-m", "0.01", "--seed", "1", "-o", "c.csv"];
    assert_eq!(util::run(&gen, d.path()).0, 0);
    let (code, _, se) = util::run(&gen, d.path());
    assert_eq!(code, 2, "{se}");
    assert_one_line_naming(se.trim(), "c.csv", "existing road file");
}

/// SIGINT in the middle of a CSV-only run: exit 130, every CSV row complete and on the time
/// grid, the summary says where the run was cut, no temporary files left behind.
#[cfg(unix)]
#[test]
fn sigint_mid_run_leaves_complete_csv_rows_and_a_summary_that_says_where() {
    let d = TempDir::new("robust-sigint");
    let duration_s = 3.0;
    let dur = format!("duration_s={duration_s}");
    let args = ["simulate", "--set", &dur, "--set", "speed_kmh=40", "--set", "output.plots=false", "-o", "out"];
    let out = util::interrupt_at_step(&args, d.path(), 10_000);
    let se = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "exit status {:?}: {se}", out.status);
    let text = std::fs::read_to_string(d.join("out/hub.csv")).unwrap();
    let mut lines = text.lines();
    let ncol = lines.next().unwrap().split(',').count();
    let dt = 1.0 / 20000.0;
    let mut last_t = None;
    let mut rows = 0;
    for (i, l) in lines.enumerate() {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap_or_else(|_| panic!("row {}: '{x}' is not a number: {l}", i + 2))).collect();
        assert_eq!(f.len(), ncol, "row {} has {} fields, the header {ncol}", i + 2, f.len());
        // record n is the state after step n (t = n·dt, n from 1)
        let want = (i + 1) as f64 * dt;
        assert!((f[0] - want).abs() < 1e-9, "row {}: t = {} s, expected {want} s", i + 2, f[0]);
        last_t = Some(f[0]);
        rows += 1;
    }
    assert!(text.ends_with('\n'), "the last row is incomplete");
    assert!(rows > 1 && (rows as f64) < duration_s / dt, "{rows} rows: the run was not cut mid-way");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap()).unwrap();
    let cut = summary["cut_short_at_s"].as_f64().expect("summary.json has no cut_short_at_s");
    assert!((cut - last_t.unwrap()).abs() < 1e-9, "summary says cut at {cut} s, the CSV ends at {} s", last_t.unwrap());
    assert_eq!(summary["steps"].as_u64(), Some(rows as u64), "summary steps vs CSV rows");
    let leftovers: Vec<_> = std::fs::read_dir(d.join("out")).unwrap().map(|e| e.unwrap().file_name()).filter(|n| n.to_string_lossy().starts_with('.')).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// Numerical guard after the state update: a 0.4 m step is more than the tyre can take; the
/// contact points' response passes their depth below the hub, and the run stops with an error
/// naming the time, the step and the quantity (exit 1); the outputs hold every step before
/// it and say where it stopped.
#[test]
fn diverging_state_stops_the_run_naming_time_step_and_quantity_and_keeps_the_steps_before() {
    let d = TempDir::new("robust-diverge");
    let road = r#"road={spacing_m=0.005, lead_in_m=1.0, section=[{kind="step", height_m=0.4}, {kind="flat", length_m=3.0}]}"#;
    let (code, _, se) = util::run(
        &["simulate", "--set", road, "--set", "speed_kmh=20", "--set", "duration_s=0.3", "--set", "output.plots=false", "-o", "out"],
        d.path(),
    );
    assert_eq!(code, 1, "{se}");
    let err = se.lines().find(|l| l.starts_with("rolltyre: error:")).unwrap_or_else(|| panic!("no error line: {se}"));
    for want in ["t = ", "(step ", "contact-point displacement", "exceeds"] {
        assert!(err.contains(want), "error line lacks '{want}': {err}");
    }
    let step: usize = err.split("(step ").nth(1).and_then(|r| r.split(')').next()).and_then(|n| n.parse().ok()).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"].as_u64(), Some(step as u64 - 1), "steps kept vs the failing step {step}");
    assert!(summary["stopped_by"].as_str().is_some_and(|s| s.contains("contact-point displacement")), "{}", summary["stopped_by"]);
    let rows = std::fs::read_to_string(d.join("out/hub.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows, step - 1, "hub.csv rows vs the failing step {step}");
}

// ---------------------------------------------------------------------------------------
// Hostile input on the CLI commands themselves.
// ---------------------------------------------------------------------------------------

/// A bound on a hang, not a timing assertion: every case below ends in seconds on an idle
/// machine; the bound only turns a hang into a failure instead of a stuck test run.
const HANG_BOUND: std::time::Duration = std::time::Duration::from_secs(600);

/// Run `rolltyre ARGS` in `dir` under the hang bound, with `env` set.
fn run_bounded_in(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> util::Bounded {
    let mut cmd = util::rolltyre();
    cmd.args(args).current_dir(dir).stdout(std::process::Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    util::run_bounded(cmd, HANG_BOUND)
}

/// Inputs the CLI cases refer to, written into `dir`.
fn write_hostile_inputs(dir: &Path) {
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, text).unwrap();
    };
    w("tiny-spacing.csv", "s_m,height_m\n0,0\n1e-300,0\n2e-300,0\n");
    w("light.model.toml", "source = \"ring-fe\"\n[ring]\nelements = 12\nmodes = 8\ndensity_kg_per_m3 = 1e-300\n");
    w("overflow.road.toml", "spacing_m = 0.01\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n[[section]]\nkind = \"step\"\nheight_m = 1e308\n[[section]]\nkind = \"step\"\nheight_m = 1e308\n[[section]]\nkind = \"flat\"\nlength_m = 1.0\n");
    let flat = "s_m,height_m\n0,0\n1,0\n2,0\n3,0\n4,0\n5,0\n";
    w("flat.csv", flat);
    w("x/flat.csv", flat);
    w("y/flat.csv", flat);
    std::fs::create_dir_all(dir.join("taken.csv")).unwrap();
    #[cfg(unix)]
    {
        let fifo = std::ffi::CString::new(dir.join("pipe.csv").to_string_lossy().into_owned()).unwrap();
        // SAFETY: mkfifo(3) with a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o644) }, 0, "mkfifo");
    }
}

/// The table-driven bad-input cases on the CLI commands: each gives its documented
/// exit code and one line `rolltyre: error: …` naming what is wrong, no panic, no hang (under
/// a generous bound) and no file left behind. The number in each case name is the item of the bad-input list it covers.
#[test]
fn every_command_refuses_each_class_of_bad_input_with_one_line_exit_code_and_nothing_left_behind() {
    let d = TempDir::new("robust-cli-table");
    write_hostile_inputs(d.path());
    let sim = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["simulate", "--set", "duration_s=0.001", "--set", "output.plots=false", "-o", "out"];
        v.extend_from_slice(extra);
        v
    };
    let sweep = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["sweep", "--set", "duration_s=0.001", "--set", "output.plots=false", "-o", "sw"];
        v.extend_from_slice(extra);
        v
    };
    let gen = |out: &'static str| -> Vec<&'static str> {
        vec!["road", "generate", "--iso8608", "C", "--length-m", "5", "--spacing-m", "0.01", "-o", out]
    };
    // (name, args, exit code, text the one-line message must contain)
    let cases: Vec<(&str, Vec<&str>, i32, &str)> = vec![
        ("3 density 1e-300 in a model file", vec!["modes", "light.model.toml"], 2, "light.model.toml: field 'ring.density_kg_per_m3'"),
        ("4 records of 4999 s at 20 kHz", sim(&["--set", "duration_s=4999", "--set", "road={spacing_m=0.5, section=[{kind=\"flat\", length_m=90000.0}]}"]), 2, "field 'duration_s': 4999 s at sample_rate_hz = 20000 Hz: the run's records would take"),
        ("13 a window that cuts the patch", sim(&["--set", "contact.window_deg=10"]), 2, "field 'contact.window_deg': 10°: the static contact patch reaches the edge of the window (11 of 11 points in contact)"),
        ("13 a load that fills the window", sim(&["--set", "load_n=1e5"]), 2, "field 'contact.window_deg': 36°: the static contact patch reaches the edge of the window (41 of 41 points"),
        ("5 frf grid of 1e6 × 200 values", vec!["frf", "ring-fe", "--freq-hz", "0:1000:1000000", "--respond", "all"], 2, "exceed the limit of 2000000"),
        ("5 campbell of 1e6 speeds", vec!["campbell", "ring-fe", "--speed-kmh", "0:200:1000000", "--plot", "none"], 2, "exceed the limit"),
        ("5 sweep of 1e6 speeds", sweep(&["--speed-kmh", "20:80:1000000"]), 2, "at most 1000"),
        ("5 sweep with 100000 jobs", sweep(&["--speed-kmh", "60", "--jobs", "100000"]), 2, "--jobs 100000"),
        ("7 --force over a named pipe", [vec!["--force"], gen("pipe.csv")].concat(), 2, "pipe.csv exists and is not a regular file"),
        ("7 --force over a directory", [vec!["--force"], gen("taken.csv")].concat(), 2, "taken.csv exists and is not a regular file"),
        ("8 MCAP log onto hub.csv", sim(&["--mcap", "out/hub.csv", "--force"]), 2, "the same file"),
        ("8 MCAP log onto hub.csv, no --force", sim(&["--mcap", "out/./hub.csv"]), 2, "the same file"),
        ("9 sweep with a repeated speed", sweep(&["--speed-kmh", "60:60:3"]), 2, "share the folder '060.00kmh'"),
        ("9 sweep over one road twice", sweep(&["--speed-kmh", "60", "--road", "flat.csv,flat.csv"]), 2, "share the folder"),
        ("9 sweep over two roads with one stem", sweep(&["--speed-kmh", "60", "--road", "x/flat.csv,y/flat.csv"]), 2, "share the folder"),
        ("10 road file into a missing directory", gen("missing/c.csv"), 1, "missing/c.csv"),
        ("10 road plot into a missing directory", vec!["road", "info", "flat.csv", "--plot", "missing/p.png"], 1, "missing/p.png"),
        ("12 heights that overflow, info", vec!["road", "info", "overflow.road.toml"], 2, "overflow.road.toml: the composed height at s = 1.01 m is inf"),
        ("12 heights that overflow, convert", vec!["road", "convert", "overflow.road.toml", "-o", "o.csv"], 2, "the composed height at s = 1.01 m is inf"),
        ("15 Green's functions at 1 Hz", vec!["green", "ring-fe-foundation", "--sample-rate-hz", "1"], 1, "off their exact pole–residue values"),
        ("17 negative modal damping", sim(&["--set", "damping={kind=\"modal\",ratio=-1}"]), 2, "field 'damping.ratio': must be a finite number ≥ 0, got -1 (from --set"),
        ("17 negative Rayleigh alpha", sim(&["--set", "damping={kind=\"rayleigh\",alpha_per_s=-750,beta_s=0}"]), 2, "damping.alpha_per_s"),
        ("18 deflection of 1e9 mm", vec!["fe", "torus", "--deflection-mm", "1e9", "-o", "t.inp"], 2, "section height"),
        ("19 a word for a number", sim(&["--set", "speed_kmh=fast"]), 2, "--set 'speed_kmh=fast': field 'speed_kmh': invalid type: string \"fast\", expected f64"),
        ("19 an unknown footprint", sim(&["--set", "contact.footprint=bogus"]), 2, "--set 'contact.footprint=bogus': field 'contact.footprint'"),
        ("19 a negative count", sim(&["--set", "contact.newton_max_iter=-5"]), 2, "--set 'contact.newton_max_iter=-5': field 'contact.newton_max_iter'"),
        ("19 an unknown key", sim(&["--set", "bogus=1"]), 2, "--set 'bogus=1'"),
        ("19 a negative speed", sim(&["--set", "speed_kmh=-3"]), 2, "field 'speed_kmh': must be ≥ 0 (forward travel), got -3 (from --set 'speed_kmh=-3')"),
        ("20 a line break smuggling a key", sim(&["--set", "speed_kmh=80\nbogus=1"]), 2, "--set \"speed_kmh=80\\nbogus=1\": the value is not one TOML value"),
        ("20 a line break in the key", sim(&["--set", "speed\nkmh=80"]), 2, "not a bare key"),
    ];
    let before = util::listing(d.path());
    let mut bad = Vec::new();
    for (name, args, code, want) in &cases {
        let r = run_bounded_in(args, d.path(), &[]);
        let err = r.stderr.trim_end();
        let problem = if r.code.is_none() {
            Some(format!("still running after {HANG_BOUND:?} (a hang)"))
        } else if r.code != Some(*code) {
            Some(format!("exit {:?}, expected {code}", r.code))
        } else if err.contains("panicked") {
            Some("panicked".into())
        } else if err.lines().count() != 1 || !err.starts_with("rolltyre: error: ") {
            Some("the error is not one line 'rolltyre: error: …'".into())
        } else if !err.contains(want) {
            Some(format!("the message lacks {want:?}"))
        } else {
            None
        };
        let after = util::listing(d.path());
        let left: Vec<_> = after.iter().filter(|p| !before.contains(p)).collect();
        let problem = problem.or_else(|| (!left.is_empty()).then(|| format!("files left behind: {left:?}")));
        if let Some(p) = problem {
            bad.push(format!("{name}: {p}\n    args {args:?}\n    stderr {err:?}"));
        }
        for p in left {
            let p = d.path().join(p);
            let _ = std::fs::remove_dir_all(&p).or_else(|_| std::fs::remove_file(&p));
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(d.join("pipe.csv")).unwrap().file_type().is_fifo(), "the named pipe was replaced");
    }
    assert!(d.join("taken.csv").is_dir(), "the directory was replaced");
    assert!(bad.is_empty(), "{} of {} cases:\n{}", bad.len(), cases.len(), bad.join("\n"));
}

/// Item 1: standard output on a full disk (`/dev/full`) is an I/O failure, exit code 1 and one
/// line, for a command that prints much (the default scenario) and one that prints a table.
#[cfg(target_os = "linux")]
#[test]
fn stdout_on_a_full_disk_is_exit_1_with_one_line() {
    let d = TempDir::new("robust-stdout-full");
    for args in [&["scenario", "--print-default"][..], &["road", "sample", "x.csv", "--at", "0.5", "1.5"][..]] {
        std::fs::write(d.join("x.csv"), "s_m,height_m\n0,0\n1,0.001\n2,0\n").unwrap();
        let mut cmd = util::rolltyre();
        cmd.args(args).current_dir(d.path()).stdout(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap());
        let r = util::run_bounded(cmd, HANG_BOUND);
        let err = r.stderr.trim_end();
        assert_eq!(r.code, Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_one_line_naming(err, "standard output", &format!("{args:?} > /dev/full"));
        assert!(err.contains("No space left on device"), "{err}");
    }
}

/// Items 10 and 1 under a real write failure part-way: the file-size limit (RLIMIT_FSIZE, with
/// SIGXFSZ ignored) makes every write past 64 KiB fail as a full disk would. A plot and a road
/// file give exit 1, one line naming the file, and no partial or temporary file.
#[cfg(target_os = "linux")]
#[test]
fn a_disk_that_fills_while_writing_a_plot_or_a_road_is_exit_1_naming_the_file() {
    use std::os::unix::process::CommandExt;
    let d = TempDir::new("robust-disk-full");
    std::fs::write(d.join("flat.csv"), "s_m,height_m\n0,0\n1,0.001\n2,0\n3,0\n").unwrap();
    let cases: [(&[&str], &str); 3] = [
        (&["road", "info", "flat.csv", "--plot", "p.png"], "p.png"),
        (&["road", "generate", "--iso8608", "C", "--length-m", "100", "--spacing-m", "0.001", "-o", "c.csv"], "c.csv"),
        (&["campbell", "ring-fe-foundation", "--speed-kmh", "0:100:3", "-o", "cb.csv", "--plot", "cb.png"], "cb.png"),
    ];
    for (args, file) in cases {
        let before = util::listing(d.path());
        let mut cmd = util::rolltyre();
        cmd.args(args).current_dir(d.path()).stdout(std::process::Stdio::null());
        // SAFETY: between fork and exec only async-signal-safe calls (signal, setrlimit).
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
                let lim = libc::rlimit { rlim_cur: 64 << 10, rlim_max: 64 << 10 };
                if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let r = util::run_bounded(cmd, HANG_BOUND);
        let err = r.stderr.trim_end();
        assert_eq!(r.code, Some(1), "{args:?}: {err}");
        assert_one_line_naming(err, file, &format!("{args:?} on a full disk"));
        assert!(!err.contains("IOError") && !err.contains("Os {"), "an internal error dump: {err}");
        let new: Vec<_> = util::listing(d.path()).into_iter().filter(|p| !before.contains(p)).collect();
        // campbell writes its CSV (small, complete) before the plot fails.
        let allowed: &[&str] = if file == "cb.png" { &["cb.csv"] } else { &[] };
        assert!(new.iter().all(|p| allowed.iter().any(|a| p == Path::new(a))), "{args:?} left {new:?}");
    }
}

/// Item 2: a spacing of 1e-300 m no longer indexes out of bounds in the IRI: the analysis
/// ends normally and says the IRI is not computed (the profile is far shorter than 11 m).
#[test]
fn road_info_with_a_spacing_of_1e_300_m_does_not_panic() {
    let d = TempDir::new("robust-tiny-spacing");
    std::fs::write(d.join("t.csv"), "s_m,height_m\n0,0\n1e-300,0\n2e-300,0\n").unwrap();
    let r = run_bounded_in(&["road", "info", "t.csv"], d.path(), &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.contains("iri: not computed"), "{}", r.stdout);
    assert_eq!(rolltyre::road::iri::iri_m_per_km(&[0.0; 3], 1e-300), None);
}

/// Item 11: `road convert` writes numbers that read back exactly: spacings below 1 µm (and
/// heights below 1 nm) are no longer rounded to zero, and the converted file is accepted.
#[test]
fn road_convert_round_trips_sub_micrometre_spacings_exactly() {
    let d = TempDir::new("robust-convert-precision");
    let s: Vec<f64> = (0..6).map(|i| i as f64 * 2.5e-7).collect();
    let h = [0.0, 1.25e-12, -3.0e-10, 0.001, 0.0123456789012345, 0.0];
    let mut text = String::from("s_m,height_m\n");
    for (a, b) in s.iter().zip(&h) {
        text.push_str(&format!("{a:e},{b:e}\n"));
    }
    std::fs::write(d.join("fine.csv"), &text).unwrap();
    let r = run_bounded_in(&["road", "convert", "fine.csv", "-o", "back.csv"], d.path(), &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let back = std::fs::read_to_string(d.join("back.csv")).unwrap();
    let rows: Vec<(f64, f64)> = back.lines().skip(1).map(|l| {
        let (a, b) = l.split_once(',').unwrap();
        (a.parse().unwrap(), b.parse().unwrap())
    }).collect();
    assert_eq!(rows.len(), s.len(), "{back}");
    for (i, ((a, b), (sa, hb))) in rows.iter().zip(s.iter().zip(&h)).enumerate() {
        assert!(a == sa && b == hb, "row {i}: read back ({a}, {b}), wrote ({sa}, {hb})\n{back}");
    }
    // the converted file is a road the program accepts (it refused its own output before)
    let r = run_bounded_in(&["road", "info", "back.csv"], d.path(), &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    // today's files stay as they were where fixed decimals are exact
    assert_eq!(rolltyre::road::round_trip(0.005, 6), "0.005000");
    assert_eq!(rolltyre::road::round_trip(2.5e-7, 6), "2.5e-7");
}

/// Item 14: a modal base whose contact normals point inwards is refused when loaded, naming
/// the candidate; so is one whose normals are not unit vectors.
#[test]
fn a_modal_base_with_inward_contact_normals_is_refused() {
    use rolltyre::files::npz::{from_npz_bytes, to_npz_bytes, Member, NpyArray, NpyData};
    let d = TempDir::new("robust-normals");
    let npz = accepted_seed("modal_base", "ring-analytic.npz");
    for (what, f, want) in [("inward", -1.0, "points inwards"), ("not unit", 2.0, "expected a unit vector")] {
        let mut members: Vec<(String, Member)> = from_npz_bytes(&npz).unwrap().into_iter().collect();
        let (_, m) = members.iter_mut().find(|(n, _)| n == "contact_normal").expect("contact_normal member");
        let Member::Array(a) = m else { panic!("contact_normal is not an array") };
        let NpyData::F64(v) = &a.data else { panic!("contact_normal is not float64") };
        *a = NpyArray::f64(a.shape.clone(), v.iter().map(|x| f * x).collect());
        let name = format!("{}.npz", what.replace(' ', "-"));
        std::fs::write(d.join(&name), to_npz_bytes(&members)).unwrap();
        let r = run_bounded_in(&["modes", &name], d.path(), &[]);
        let err = r.stderr.trim_end();
        assert_eq!(r.code, Some(2), "{what}: {err}");
        assert_one_line_naming(err, &name, what);
        assert!(err.contains("contact candidate 0") && err.contains(want), "{what}: {err}");
    }
}

/// Item 16: a CalculiX matrix file cut short (27 % of its lines, mid-column) is refused as
/// incomplete, naming the file; the complete file is accepted.
#[test]
fn a_cut_mass_or_stiffness_file_is_refused_as_incomplete() {
    use rolltyre::modal_base::calculix::matrices::parse_upper_triangle;
    let full = String::from_utf8(accepted_seed("calculix", "mat.mas")[1..].to_vec()).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let n = 20; // the seed: the stored upper triangle of 20 equations of a ccx job (114 lines)
    assert_eq!(lines.len(), 114);
    parse_upper_triangle(&full, Path::new("job.sti"), n).expect("the complete file");
    let cut = lines[..lines.len() * 27 / 100].join("\n");
    let e = parse_upper_triangle(&cut, Path::new("job.sti"), n).expect_err("a file cut to 27 % was accepted").to_string();
    assert_one_line_naming(&e, "job.sti", "cut .sti");
    assert!(e.contains("incomplete matrix: no diagonal entry for equation"), "{e}");
}

/// Item 6: Ctrl-C outside the time loop. The test hook raises SIGINT on the process itself at
/// a fixed point of the work (the N-th frequency, speed, model build or CSV block), through
/// the real handler, so the outcome does not depend on machine speed. Every command then
/// stops (exit code 130, one line saying so) and writes nothing: no output, no temporary file.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_frf_campbell_dispersion_and_model_building_with_130_and_writes_nothing() {
    let d = TempDir::new("robust-sigint-commands");
    let cases: [(&str, &[&str]); 6] = [
        ("frequency:20", &["frf", "ring-fe-foundation", "--freq-hz", "0:500:400", "-o", "f.csv", "--plot", "f.png"]),
        ("speed:3", &["campbell", "ring-fe-foundation", "--speed-kmh", "0:100:8", "-o", "c.csv", "--plot", "c.png"]),
        ("frequency:5", &["dispersion", "ring-fe-foundation", "--freq-hz", "0:500:40", "--max-n", "10", "-o", "d.csv", "--plot", "d.png"]),
        ("model:1", &["simulate", "--set", "duration_s=0.01", "--set", "output.plots=false", "-o", "out"]),
        ("model:1", &["modes", "ring-fe", "--save", "m.npz"]),
        // in the middle of writing the CSV: the write is abandoned, its temporary file removed
        ("csv-rows:2", &["frf", "ring-fe-foundation", "--freq-hz", "0:500:400", "-o", "f.csv"]),
    ];
    for (at, args) in cases {
        let before = util::listing(d.path());
        let r = run_bounded_in(args, d.path(), &[("ROLLTYRE_TEST_SIGINT_AT_POINT", at)]);
        let err = r.stderr.trim_end();
        assert_eq!(r.code, Some(130), "{args:?} with SIGINT at {at}: exit {:?}: {err}", r.code);
        assert!(!err.contains("panicked"), "{err}");
        let last = err.lines().last().unwrap_or("");
        assert!(last.starts_with("rolltyre: ") && last.contains("interrupted (Ctrl-C)"), "{args:?}: {err}");
        let new: Vec<_> = util::listing(d.path()).into_iter().filter(|p| !before.contains(p)).collect();
        assert!(new.is_empty(), "{args:?} with SIGINT at {at} left {new:?}");
    }
    // The same commands without the signal finish (the hook points are on their path).
    let r = run_bounded_in(&["frf", "ring-fe-foundation", "--freq-hz", "0:500:400", "-o", "f.csv"], d.path(), &[("ROLLTYRE_TEST_SIGINT_AT_POINT", "frequency:401")]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(d.join("f.csv").is_file());
}
