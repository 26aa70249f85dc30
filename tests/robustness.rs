//! Robustness (issue 8): the saved fuzz corpus replayed on every reader, one test per class of
//! bad input, resource limits, no-overwrite, and SIGINT on a CSV-only run.

use crate::util::{self, TempDir};
use rolltyre::fuzz;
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
    for &t in fuzz::TARGETS {
        let files = corpus_files(t);
        assert!(!files.is_empty(), "no saved inputs for fuzz target {t} (fuzz/corpus/{t})");
        for f in files {
            let data = std::fs::read(&f).unwrap();
            total += 1;
            match std::panic::catch_unwind(|| fuzz::run(t, &data)) {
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
    eprintln!("replayed {total} corpus inputs over {} targets", fuzz::TARGETS.len());
}

/// The first saved input of a target that the reader accepts (the seed the cases mutate).
fn accepted_seed(target: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target).join(name);
    let data = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    if let Err(e) = fuzz::run(target, &data) {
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
        match std::panic::catch_unwind(|| fuzz::run(t, data)) {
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
    use rolltyre::modal_base::npz::{from_npz_bytes, to_npz_bytes, Member, NpyArray};
    let npz = accepted_seed("modal_base", "ring-analytic.npz");
    let mut members: Vec<(String, Member)> = from_npz_bytes(&npz).unwrap().into_iter().collect();
    let (_, dof) = members.iter_mut().find(|(n, _)| n == "dof_node").expect("dof_node member");
    let Member::Array(a) = dof else { panic!("dof_node is not an array") };
    let n = a.shape[0];
    *a = NpyArray::i64(vec![n - 1], (0..n as i64 - 1).map(|i| i / 3).collect());
    let bytes = to_npz_bytes(&members);
    let msg = fuzz::run("modal_base", &bytes).expect_err("a base with one DOF too few was accepted");
    assert_one_line_naming(&msg, "fuzz.npz", "mismatched DOF count");
    assert!(msg.contains("dof_"), "the message does not name the DOF arrays: {msg}");
}

/// A file far larger than its reader accepts is refused from its size, before it is read.
#[test]
fn oversized_scenario_is_refused_before_reading() {
    let d = TempDir::new("robust-big");
    let p = d.join("big.toml");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(rolltyre::input::MAX_TOML_BYTES + 1).unwrap();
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
