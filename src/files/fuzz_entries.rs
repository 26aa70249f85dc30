//! The readers' byte entry points for fuzzing: one per input reader, taking raw bytes. The fuzz
//! targets in `fuzz/` (cargo-fuzz, libFuzzer) and the corpus runner of `cargo test`
//! (`tests/robustness.rs`) call these, so the saved corpus checks exactly what the fuzzer ran.
//!
//! Each entry runs the reader as the program does on a file (the same size, line and UTF-8
//! rules of [`super::limits`]), and returns the one-line error message on bad input. A panic,
//! a hang or an abort is the bug a fuzzer looks for; an `Err` is the expected answer to garbage.
//!
//! | target | readers |
//! |---|---|
//! | `road_csv` | road CSV (profile and 3D surface); the same bytes as two-column text |
//! | `road_erd` | ERD |
//! | `road_crg` | OpenCRG, text and binary (`KD_Definition` formats) |
//! | `road_toml` | `.road.toml` composition (parsed and composed) |
//! | `road_rdf` | Adams/TeimOrbit `.rdf` (2D road types, 3D shell) |
//! | `road_obj` | Wavefront OBJ mesh road (parsed, the parry3d `TriMesh` built) |
//! | `scenario_toml` | scenario TOML (with an inline road, composed) |
//! | `model_toml` | model TOML (parsed, checked; small rings also built) |
//! | `modal_base` | the `.npz` modal-base file |
//! | `calculix` | the first byte picks `.frd`, `.dat`, `.dof`, `.mas`/`.sti` or `.eig` (`'0'`–`'4'`); the rest is the file |

use std::path::Path;

/// The fuzz targets, by name (the file names in `fuzz/fuzz_targets/` and the corpus folders).
pub const TARGETS: &[&str] =
    &["road_csv", "road_erd", "road_crg", "road_toml", "road_rdf", "road_obj", "scenario_toml", "model_toml", "modal_base", "calculix"];

/// Run target `name` on `data`: `Ok` when the input was accepted, `Err(message)` when refused.
/// Panics only on an unknown target name (a programming error) — or on a bug it found.
pub fn run(name: &str, data: &[u8]) -> Result<(), String> {
    match name {
        "road_csv" => {
            // The same bytes through both line-oriented readers; the CSV reader's answer is the
            // result, the two-column reader's refusal must still be one line naming the file.
            let csv = crate::road::parse_road(Path::new("fuzz.csv"), data).map(drop).map_err(|e| e.to_string());
            if let Err(e) = crate::road::parse_road(Path::new("fuzz.txt"), data) {
                let m = e.to_string();
                assert!(m.lines().count() == 1 && m.contains("fuzz.txt"), "two-column reader: malformed message {m:?}");
            }
            csv
        }
        "road_erd" => crate::road::parse_road(Path::new("fuzz.erd"), data).map(drop).map_err(|e| e.to_string()),
        "road_crg" => crate::road::parse_road(Path::new("fuzz.crg"), data).map(drop).map_err(|e| e.to_string()),
        "road_toml" => crate::road::parse_road(Path::new("fuzz.road.toml"), data).map(drop).map_err(|e| e.to_string()),
        "road_rdf" => crate::road::parse_road(Path::new("fuzz.rdf"), data).map(drop).map_err(|e| e.to_string()),
        "road_obj" => crate::road::parse_road(Path::new("fuzz.obj"), data).map(drop).map_err(|e| e.to_string()),
        "scenario_toml" => scenario(data),
        "model_toml" => model(data),
        "modal_base" => crate::modal_base::format::from_bytes(data, Path::new("fuzz.npz")).map(drop).map_err(|e| e.to_string()),
        "calculix" => calculix(data),
        other => panic!("unknown fuzz target '{other}' (known: {})", TARGETS.join(", ")),
    }
}

fn text<'a>(data: &'a [u8], path: &str) -> Result<&'a str, String> {
    crate::files::limits::text_from_bytes(data).map_err(|e| format!("{path}: {e}"))
}

fn scenario(data: &[u8]) -> Result<(), String> {
    let path = Path::new("fuzz.scenario.toml");
    let sc = crate::scenario::params::Scenario::from_toml(text(data, "fuzz.scenario.toml")?, path, Path::new("."), &[])
        .map_err(|e| e.to_string())?;
    if let Some(spec) = sc.inline_road() {
        let spec = spec.map_err(|e| e.to_string())?;
        crate::road::compose_road(&spec).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn model(data: &[u8]) -> Result<(), String> {
    use crate::modal_base::{parse_model_file, RingSpec};
    let path = Path::new("fuzz.model.toml");
    let spec = parse_model_file(path, text(data, "fuzz.model.toml")?).map_err(|e| e.to_string())?;
    // Build the rings that are cheap to build, so fuzzed parameters reach the eigen-solvers.
    let small = match &spec.ring {
        RingSpec::Fe(p) => p.elements <= 24,
        RingSpec::Analytic(p) => p.nodes <= 64 && p.max_wavenumber <= 16,
    };
    if small {
        spec.build().map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn calculix(data: &[u8]) -> Result<(), String> {
    use crate::modal_base::calculix::{frd, matrices};
    // The first byte picks the reader ('0' + k, any byte works modulo 5), the rest is the file.
    let Some((&sel, body)) = data.split_first() else { return Err("fuzz.ccx: empty input".into()) };
    let e = |e: crate::modal_base::calculix::CalculixError| e.to_string();
    match sel.wrapping_sub(b'0') % 5 {
        0 => frd::parse_frd(text(body, "fuzz.frd")?, Path::new("fuzz.frd"), &["DISP", "FORC"]).map(drop).map_err(e),
        1 => frd::parse_dat(text(body, "fuzz.dat")?, Path::new("fuzz.dat")).map(drop).map_err(e),
        2 => matrices::parse_dof(text(body, "fuzz.dof")?, Path::new("fuzz.dof")).map(drop).map_err(e),
        3 => {
            // The equation count comes from the job's `.dof`; here it is the largest index in the
            // file (at most 64), so a complete triangle is accepted and a cut one is not.
            let t = text(body, "fuzz.mas")?;
            let n = t
                .lines()
                .flat_map(|l| l.split_whitespace().take(2).filter_map(|x| x.parse::<usize>().ok()).collect::<Vec<_>>())
                .max()
                .unwrap_or(1)
                .clamp(1, 64);
            matrices::parse_upper_triangle(t, Path::new("fuzz.mas"), n).map(drop).map_err(e)
        }
        _ => {
            // `.eig`: the node and equation counts come from the job's other files; here from
            // the next two bytes.
            let [n_nodes, neq, rest @ ..] = body else { return Err("fuzz.eig: shorter than its two size bytes".into()) };
            matrices::parse_eig(rest, Path::new("fuzz.eig"), *n_nodes as usize, *neq as usize).map(drop).map_err(e)
        }
    }
}
