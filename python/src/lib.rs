//! `rolltyre._native`: the extension module under the Python package `rolltyre`
//! (`python/rolltyre/__init__.py` wraps it in classes; the user-facing API is documented there
//! and in `docs/python.md`).
//!
//! It reaches the simulator through a small surface, so that new scenario keys and new
//! physics arrive without edits here: a scenario is the CLI's (`Scenario::load` /
//! `Scenario::default_with` with `--set`-style overrides), the run is
//! [`rolltyre::api::run_scenario`], the summary is the CLI's `summary.json`.
//!
//! Errors map as the CLI's exit codes do: code 2 (bad input) → `ValueError` with the CLI's
//! one-line message, code 1 (numerical failure) → `rolltyre.SolverError` (the steps finished
//! before the failure ride along as `partial`). Runs release the GIL; Ctrl-C is noticed at the
//! run's progress calls (about a hundred per run) and raises `KeyboardInterrupt`.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rolltyre::Error;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

pyo3::create_exception!(_native, SolverError, PyRuntimeError, "A numerical failure of a run (the CLI's exit code 1).");

/// The CLI's mapping of an error to Python: exit code 2 → ValueError, otherwise SolverError.
fn py_err(e: &Error) -> PyErr {
    if e.exit_code() == 2 {
        PyValueError::new_err(e.to_string())
    } else {
        SolverError::new_err(e.to_string())
    }
}

/// A Python value as a TOML value (bool, int, float, str, list/tuple, dict).
fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| PyValueError::new_err(format!("scenario key '{key}': integer {v} does not fit in 64 bits")))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| PyValueError::new_err(format!("scenario key '{key}': table keys must be strings")))?;
            let sub = format!("{key}.{k}");
            t.insert(k, to_toml(&sub, &x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            a.push(to_toml(&format!("{key}[{i}]"), &x?)?);
        }
        return Ok(toml::Value::Array(a));
    }
    Err(PyValueError::new_err(format!(
        "scenario key '{key}': a {} is not a scenario value (bool, int, float, str, list or dict)",
        v.get_type().name()?
    )))
}

/// Render `(dotted key, value)` pairs as the CLI's `--set key=value` strings.
fn sets_from(overrides: &Bound<'_, PyList>) -> PyResult<Vec<String>> {
    let mut sets = Vec::new();
    for item in overrides.iter() {
        let (k, v): (String, Bound<'_, PyAny>) = item.extract()?;
        let value = to_toml(&k, &v)?;
        sets.push(format!("{k}={value}"));
    }
    Ok(sets)
}

/// The default scenario's TOML text (`rolltyre scenario --print-default`).
#[pyfunction]
fn default_scenario() -> &'static str {
    rolltyre::api::default_scenario_text()
}

/// The dotted names of the default scenario's tables (`contact`, `output`, …): a nested dict
/// under one of these sets its fields one by one; any other dict is a value (an inline table).
#[pyfunction]
fn scenario_sections() -> Vec<String> {
    rolltyre::api::scenario_sections()
}

/// Poll Python's signal handlers from inside a run (with the GIL taken back for a moment), and
/// call the user's progress callback. An exception from either stops the run.
struct Poll {
    stop: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl Poll {
    fn check(&self, t_s: f64, callback: Option<&Py<PyAny>>) {
        if self.stop.load(Ordering::Relaxed) {
            return;
        }
        let r = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = callback {
                cb.call1(py, (t_s,))?;
            }
            Ok(())
        });
        if let Err(e) = r {
            *self.error.lock().unwrap() = Some(e);
            self.stop.store(true, Ordering::SeqCst);
        }
    }
}

/// Run a scenario: `path` (a scenario file, or None for the embedded default), `overrides`
/// as `[(dotted_key, value), …]` applied like the CLI's `--set`, `remove` the dotted keys to
/// drop from the file or default first. Returns a dict of arrays and the summary JSON.
#[pyfunction]
#[pyo3(signature = (path, overrides, remove, progress=None))]
fn simulate<'py>(
    py: Python<'py>,
    path: Option<String>,
    overrides: &Bound<'py, PyList>,
    remove: Vec<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let sets = sets_from(overrides)?;
    let scenario = rolltyre::api::load_scenario(path.as_deref().map(Path::new), &remove, &sets).map_err(|e| py_err(&e))?;
    let poll = Poll { stop: AtomicBool::new(false), error: Mutex::new(None) };
    let done = py.detach(|| {
        rolltyre::api::run_scenario(scenario, Some(&poll.stop), |t| poll.check(t, progress.as_ref()))
    });
    if let Some(e) = poll.error.lock().unwrap().take() {
        return Err(e); // KeyboardInterrupt, or the callback's own exception
    }
    let run = done.map_err(|e| py_err(&e))?;
    py.check_signals()?;
    let d = run_dict(py, &run)?;
    if let Some(e) = &run.failure {
        let err = py_err(e);
        err.value(py).setattr("partial", d)?;
        return Err(err);
    }
    Ok(d)
}

fn run_dict<'py>(py: Python<'py>, run: &rolltyre::api::Completed) -> PyResult<Bound<'py, PyDict>> {
    let rec = &run.output.records;
    let n = rec.len();
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&rolltyre::contact::simulate::HubRecord) -> f64| rec.iter().map(f).collect::<Vec<f64>>();
    d.set_item("t_s", col(&|r| r.t_s).into_pyarray(py))?;
    let wrench: Vec<f64> = rec.iter().flat_map(|r| r.wrench).collect();
    d.set_item("wrench", Array2::from_shape_vec((n, 6), wrench).unwrap().into_pyarray(py))?;
    d.set_item("contact_force_n", col(&|r| r.contact_force_n).into_pyarray(py))?;
    d.set_item("contact_length_m", col(&|r| r.contact_length_m).into_pyarray(py))?;
    d.set_item("points_in_contact", rec.iter().map(|r| r.points_in_contact as i64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("newton_iterations", rec.iter().map(|r| r.newton_iterations as i64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("fz_momentum_n", col(&|r| r.fz_momentum_n).into_pyarray(py))?;
    d.set_item("fx_momentum_n", col(&|r| r.fx_momentum_n).into_pyarray(py))?;
    d.set_item("shear_force_n", col(&|r| r.shear_force_n).into_pyarray(py))?;
    d.set_item("friction_power_w", col(&|r| r.friction_power_w).into_pyarray(py))?;
    if n > 0 && !run.output.shear.is_empty() {
        let w = run.output.shear.len() / n;
        d.set_item("point_shear_n", Array2::from_shape_vec((n, w), run.output.shear.clone()).unwrap().into_pyarray(py))?;
    }
    let nc = if n > 0 { run.output.forces.len() / n } else { 0 };
    d.set_item("point_forces_n", Array2::from_shape_vec((n, nc), run.output.forces.clone()).unwrap().into_pyarray(py))?;
    let np = run.probe_labels.len();
    d.set_item("probe_labels", run.probe_labels.clone())?;
    if np > 0 {
        d.set_item("probes_m", Array2::from_shape_vec((n, np), run.output.probes.clone()).unwrap().into_pyarray(py))?;
    }
    if let Some(fr) = &run.output.frames {
        let nf = fr.t_s.len();
        let m = if nf > 0 { fr.eta.len() / nf } else { 0 };
        d.set_item("frame_t_s", fr.t_s.clone().into_pyarray(py))?;
        d.set_item("frame_eta", Array2::from_shape_vec((nf, m), fr.eta.clone()).unwrap().into_pyarray(py))?;
    }
    d.set_item("summary_json", serde_json::to_string(&run.summary).unwrap())?;
    d.set_item("scenario_toml", run.scenario_toml.clone())?;
    d.set_item("warnings", run.warnings.clone())?;
    Ok(d)
}

/// A modal base (built-in name, model `.toml` or `.npz`) as a dict of arrays.
#[pyfunction]
fn modal_base<'py>(py: Python<'py>, spec: String) -> PyResult<Bound<'py, PyDict>> {
    let b = py.detach(|| rolltyre::modal_base::load_model(&spec)).map_err(|e| py_err(&Error::from(e)))?;
    let d = PyDict::new(py);
    let nn = b.nodes.len();
    let flat = |v: &[[f64; 3]]| Array2::from_shape_vec((v.len(), 3), v.iter().flatten().copied().collect()).unwrap();
    d.set_item("name", &b.name)?;
    d.set_item("description", &b.description)?;
    d.set_item("nodes", flat(&b.nodes).into_pyarray(py))?;
    d.set_item("nodes_undeformed", flat(&b.nodes_undeformed).into_pyarray(py))?;
    d.set_item("omega_rad_per_s", b.omega_rad_per_s.clone().into_pyarray(py))?;
    let (nd, m) = (b.phi.nrows(), b.phi.ncols());
    let phi = Array2::from_shape_fn((nd, m), |(i, k)| b.phi[(i, k)]);
    d.set_item("phi", phi.into_pyarray(py))?;
    d.set_item("dof_node", b.dofs.iter().map(|x| x.node as i64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("dof_kind", b.dofs.iter().map(|x| x.kind.code()).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("contact_node", b.contact.iter().map(|c| c.node as i64).collect::<Vec<_>>().into_pyarray(py))?;
    let normals: Vec<[f64; 3]> = b.contact.iter().map(|c| c.normal).collect();
    d.set_item("contact_normal", flat(&normals).into_pyarray(py))?;
    if let Some(r) = &b.rim_reaction {
        d.set_item("rim_reaction", Array2::from_shape_fn((r.nrows(), r.ncols()), |(i, k)| r[(i, k)]).into_pyarray(py))?;
    }
    d.set_item("rolling_radius_m", b.rolling_radius_m)?;
    d.set_item("damping_json", serde_json::to_string(&b.damping).unwrap())?;
    d.set_item("n_nodes", nn)?;
    Ok(d)
}

/// Campbell diagram rows (the CSV's columns) at the given speeds.
#[pyfunction]
#[pyo3(signature = (model, speed_kmh, formulation, damping=None))]
fn campbell<'py>(py: Python<'py>, model: String, speed_kmh: Vec<f64>, formulation: String, damping: Option<String>) -> PyResult<Bound<'py, PyDict>> {
    let d = py
        .detach(|| rolltyre::api::campbell_rows(&model, &speed_kmh, &formulation, damping.as_deref()))
        .map_err(|e| py_err(&e))?;
    let out = PyDict::new(py);
    let p = &d.points;
    out.set_item("speed_kmh", p.iter().map(|x| x.speed_kmh).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("spin_rad_per_s", p.iter().map(|x| x.spin_rad_per_s).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("frequency_hz", p.iter().map(|x| x.frequency_hz).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("decay_rate_per_s", p.iter().map(|x| x.decay_rate_per_s).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("damping_ratio", p.iter().map(|x| x.damping_ratio).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("n", p.iter().map(|x| x.n as i64).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("type", p.iter().map(|x| x.mode_type.as_str()).collect::<Vec<_>>())?;
    out.set_item("direction", p.iter().map(|x| x.direction.as_str()).collect::<Vec<_>>())?;
    out.set_item("dominant_mode", p.iter().map(|x| x.dominant_mode as i64).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(out)
}

/// Receptance rows (the `frf` CSV's columns) and the complex matrix H (frequencies × responses).
#[pyfunction]
#[pyo3(signature = (model, speed_kmh, spin_rad_per_s, excite, respond, freq_hz, method, formulation, damping=None))]
#[allow(clippy::too_many_arguments)]
fn frf<'py>(
    py: Python<'py>,
    model: String,
    speed_kmh: f64,
    spin_rad_per_s: Option<f64>,
    excite: Option<String>,
    respond: String,
    freq_hz: Vec<f64>,
    method: String,
    formulation: String,
    damping: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let req = rolltyre::api::FrfRequest { model, speed_kmh, spin_rad_per_s, excite, respond, freq_hz, method, formulation, damping };
    let r = py.detach(|| rolltyre::api::frf(&req)).map_err(|e| py_err(&e))?;
    let (nf, nr) = (r.frequency_hz.len(), r.nodes.len());
    let out = PyDict::new(py);
    let mut f = Vec::with_capacity(nf * nr);
    let (mut node, mut dir, mut re, mut im) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut h = Array2::<numpy::Complex64>::zeros((nf, nr));
    for (fi, &fh) in r.frequency_hz.iter().enumerate() {
        for ri in 0..nr {
            let z = r.h[fi][(ri, 0)];
            f.push(fh);
            node.push(r.nodes[ri] as i64);
            dir.push(r.directions[ri].clone());
            re.push(z.re);
            im.push(z.im);
            h[(fi, ri)] = numpy::Complex64::new(z.re, z.im);
        }
    }
    let mag: Vec<f64> = re.iter().zip(&im).map(|(a, b): (&f64, &f64)| a.hypot(*b)).collect();
    let phase: Vec<f64> = re.iter().zip(&im).map(|(a, b): (&f64, &f64)| b.atan2(*a).to_degrees()).collect();
    out.set_item("frequency_hz", f.into_pyarray(py))?;
    out.set_item("node", node.into_pyarray(py))?;
    out.set_item("dir", dir)?;
    out.set_item("re_m_per_n", re.into_pyarray(py))?;
    out.set_item("im_m_per_n", im.into_pyarray(py))?;
    out.set_item("mag_m_per_n", mag.into_pyarray(py))?;
    out.set_item("phase_deg", phase.into_pyarray(py))?;
    out.set_item("h", h.into_pyarray(py))?;
    out.set_item("excite_node", r.excite_node)?;
    out.set_item("spin_rad_per_s", r.spin_rad_per_s)?;
    Ok(out)
}

/// Check a profile with the road CSV reader and return its text (`s_m,height_m`), exact
/// (shortest round-trip decimal of every value). `name` names it in errors.
#[pyfunction]
fn road_profile_csv(name: String, s_m: PyReadonlyArray1<'_, f64>, h_m: PyReadonlyArray1<'_, f64>) -> PyResult<String> {
    let (s, h) = (s_m.as_slice()?, h_m.as_slice()?);
    if s.len() != h.len() {
        return Err(PyValueError::new_err(format!("{name}: s_m has {} samples, h_m {}", s.len(), h.len())));
    }
    let mut text = String::from("s_m,height_m\n");
    for (a, b) in s.iter().zip(h) {
        text.push_str(&format!("{a:?},{b:?}\n"));
    }
    rolltyre::road::parse_road(Path::new(&name), text.as_bytes()).map_err(|e| py_err(&Error::from(e)))?;
    Ok(text)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(default_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_sections, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(modal_base, m)?)?;
    m.add_function(wrap_pyfunction!(campbell, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(road_profile_csv, m)?)?;
    Ok(())
}
