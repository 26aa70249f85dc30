//! Exchange formats: the hub wrench as RPC III, UFF 58 and TYDEX files, each read
//! back by a reader that is not ours; the Foxglove layout checked against foxglove-sdk's
//! schema; the NVH spectra of the summary and their plots.

use crate::util::{self, TempDir};
use std::path::{Path, PathBuf};
use std::process::Command;

fn python(modules: &str) -> Option<PathBuf> {
    let py = util::python_with(modules);
    if py.is_none() {
        assert!(!util::under_ci(), "CI: no Python with {modules} (tests/run.sh creates .venv)");
        eprintln!("skipping: no Python with {modules} (run tests/run.sh)");
    }
    py
}

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join(name)
}

/// A short run on the default tyre over a cleat, with every exchange file.
fn run_with_exchange(d: &TempDir, extra: &str) -> (i32, String, String) {
    let sc = format!(
        "tyre = 'ring-fe-foundation'\nspeed_kmh = 40.0\nload_n = 3000.0\nduration_s = 0.25\nsample_rate_hz = 10000.0\n\
         road = {{ spacing_m = 0.002, lead_in_m = 1.0, section = [{{ kind = \"cleat\", height_m = 0.01, length_m = 0.02 }}, {{ kind = \"flat\", length_m = 4.0 }}] }}\n\
         solver = 'modal'\n[output]\n{extra}\n"
    );
    std::fs::write(d.join("s.toml"), sc).unwrap();
    util::run(&["simulate", "s.toml", "-o", "out"], d.path())
}

#[test]
fn exchange_files_are_read_back_by_independent_readers() {
    let Some(py) = python("numpy, rpc3, pyuff") else { return };
    let d = TempDir::new("exchange");
    let (code, so, se) = run_with_exchange(&d, "exchange = [\"rsp\", \"uff\", \"tydex\"]\nplots = false");
    assert_eq!(code, 0, "{so}\n{se}");
    for f in ["hub.rsp", "hub.uff", "hub.tdx"] {
        assert!(d.join("out").join(f).is_file(), "{f} not written");
    }
    let out = Command::new(&py).arg(script("exchange_check.py")).arg(d.join("out")).output().unwrap();
    let (o, e) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "exchange_check.py failed:\n{o}\n{e}");
    for what in ["rsp: rpc3-file read 6 channels", "uff: pyuff read 6 datasets 58", "tdx: 7 channels"] {
        assert!(o.contains(what), "missing '{what}' in:\n{o}");
    }
    eprintln!("{o}");
}

#[test]
fn unknown_exchange_format_is_refused_naming_the_field() {
    let d = TempDir::new("exchange-bad");
    let (code, _, se) = run_with_exchange(&d, "exchange = [\"rsp\", \"hdf5\"]");
    assert_eq!(code, 2, "{se}");
    assert!(se.contains("output.exchange") && se.contains("hdf5"), "{se}");
    assert_eq!(se.trim().lines().count(), 1, "{se}");
}

/// The shipped layout against `foxglove.layouts` (foxglove-sdk): every key of every panel
/// config is a field of its class, every Literal value allowed, every panel titled with
/// `foxglovePanelTitle` and placed. The checker rejects the issue's broken layout (a test
/// below feeds it one), so it can fail.
#[test]
fn foxglove_layout_keys_match_the_foxglove_sdk_schema() {
    let Some(py) = python("foxglove.layouts") else { return };
    let layout = Path::new(env!("CARGO_MANIFEST_DIR")).join("foxglove/rolltyre-layout.json");
    let out = Command::new(&py).arg(script("foxglove_layout_check.py")).arg(&layout).output().unwrap();
    let o = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "layout check failed:\n{o}{}", String::from_utf8_lossy(&out.stderr));
    assert!(o.contains("0 problems"), "{o}");
    // The same checker on a panel with the keys the issue found wrong.
    let d = TempDir::new("layout-bad");
    let bad = r#"{"configById": {"Plot!a": {"title": "Fz", "paths": [{"value": "/hub/wrench.data[2]", "timestampMethod": "wallclock"}]},
                  "3D!b": {"foxglovePanelTitle": "t", "topics": {"/tyre/surface": {"colorMode": "rgba-field"}}}},
                 "layout": {"direction": "row", "first": "Plot!a", "second": "3D!b"}}"#;
    std::fs::write(d.join("bad.json"), bad).unwrap();
    let out = Command::new(&py).arg(script("foxglove_layout_check.py")).arg(d.join("bad.json")).output().unwrap();
    let o = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "a broken layout passed:\n{o}");
    for want in ["Plot!a: no foxglovePanelTitle", "Plot!a.title: not a field", "timestampMethod = 'wallclock'", "colorMode = 'rgba-field'"] {
        assert!(o.contains(want), "missing '{want}' in:\n{o}");
    }
}

/// The summary's ⅓-octave levels of Fz equal an independent computation from hub.csv (own
/// Welch estimate with a direct DFT, own band edges 1000·10^{(n∓½)/10} Hz, own integration),
/// and the NVH plots are written.
#[test]
fn summary_third_octave_levels_match_an_independent_welch_of_hub_csv() {
    let d = TempDir::new("nvh");
    let (code, so, se) = run_with_exchange(&d, "plots = true");
    assert_eq!(code, 0, "{so}\n{se}");
    for f in ["hub_force.png", "hub_spectrum.png", "hub_third_octave.png", "hub_orders.png"] {
        let m = std::fs::metadata(d.join("out").join(f)).unwrap_or_else(|_| panic!("{f} not written"));
        assert!(m.len() > 10_000, "{f}: {} bytes", m.len());
    }
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap()).unwrap();
    let sp = &summary["spectra"];
    let l = sp["psd_segment_len"].as_u64().unwrap() as usize;
    let bands = sp["fz_third_octave_db"].as_array().unwrap();
    assert!(bands.len() >= 10, "{} bands", bands.len());
    let csv = std::fs::read_to_string(d.join("out/hub.csv")).unwrap();
    let fz: Vec<f64> = csv.lines().skip(1).map(|r| r.split(',').nth(3).unwrap().parse().unwrap()).collect();
    let fs = 10000.0;
    // Own Welch: Hann (periodic), mean removed per segment, 50 % overlap, direct DFT.
    let w: Vec<f64> = (0..l).map(|j| (std::f64::consts::PI * j as f64 / l as f64).sin().powi(2)).collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let mut p = vec![0.0; l / 2 + 1];
    let mut segs = 0;
    let mut a = 0;
    while a + l <= fz.len() {
        let m = fz[a..a + l].iter().sum::<f64>() / l as f64;
        for (k, pk) in p.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..l {
                let ang = -std::f64::consts::TAU * ((j * k) % l) as f64 / l as f64;
                let v = (fz[a + j] - m) * w[j];
                re += v * ang.cos();
                im += v * ang.sin();
            }
            *pk += (re * re + im * im) * if k == 0 || k == l / 2 { 1.0 } else { 2.0 };
        }
        segs += 1;
        a += l / 2;
    }
    assert_eq!(segs as u64, sp["psd_segments"].as_u64().unwrap());
    let df = fs / l as f64;
    for b in bands {
        let n = b["index"].as_i64().unwrap() as f64;
        let (lo, hi) = (1000.0 * 10f64.powf((n - 0.5) / 10.0), 1000.0 * 10f64.powf((n + 0.5) / 10.0));
        let power: f64 = p
            .iter()
            .enumerate()
            .map(|(k, pk)| {
                let f = k as f64 * df;
                pk / (fs * u * segs as f64) * ((f + df / 2.0).min(hi) - (f - df / 2.0).max(lo)).max(0.0)
            })
            .sum();
        let want = 10.0 * power.log10();
        let got = b["level_db"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-6, "band {} Hz: got {got} dB, expected {want} dB", b["nominal_hz"]);
        assert!((b["centre_hz"].as_f64().unwrap() - 1000.0 * 10f64.powf(n / 10.0)).abs() < 1e-9 * hi);
    }
}
