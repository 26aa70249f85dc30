//! Resolving a MODEL argument: a built-in name, a TOML model file, or a saved NPZ base.
//!
//! A model file:
//!
//! ```toml
//! source = "ring-fe"          # "ring-fe" or "ring-analytic"
//! name = "my-ring"            # optional; default: the file stem
//! [ring]                      # the source's parameters (RingFeParams / RingAnalyticParams)
//! foundation_radial_n_per_m2 = 1e6
//! foundation_tangential_n_per_m2 = 5e5
//! [damping]                   # optional; default none
//! kind = "rayleigh"           # "none", "modal" (ratio) or "rayleigh" (alpha_per_s, beta_s)
//! alpha_per_s = 750.0
//! beta_s = 0.0
//! ```

use super::ring_analytic::{self, RingAnalyticParams};
use super::ring_fe::{self, RingFeParams};
use super::{format, Damping, ModalBase, ModalBaseError};
use std::path::Path;

/// Built-in model names, with what they are.
pub const BUILTIN_MODELS: [(&str, &str); 4] = [
    ("ring-analytic", "radial-only analytic ring modes (paper Sec. 4.1), free, undamped"),
    ("ring-fe", "the paper's FE ring (Table 1): 200 Euler-Bernoulli elements, 100 modes, free, undamped"),
    (
        "ring-fe-foundation",
        "FE ring on an elastic foundation (k_r = 1e6 N/m2, k_t = 5e5 N/m2), Rayleigh alpha_R = 750 1/s (Table 1)",
    ),
    (
        "torus-coarse",
        "the paper's 3D torus (Table 2), inflated, CalculiX 16 x 8 x 1 C3D20R, 20 modes, clamped rim, 2 % modal damping (models/torus-coarse.npz)",
    ),
];

/// The shipped CalculiX base of the coarse inflated torus (README: "Shipped 3D base"; the test
/// `shipped_torus_base_equals_a_fresh_ccx_run` regenerates it).
pub const TORUS_COARSE_NPZ: &[u8] = include_bytes!("../../models/torus-coarse.npz");

/// The commands that regenerate `models/torus-coarse.npz` (in an empty directory).
pub const TORUS_COARSE_COMMANDS: [&[&str]; 3] = [
    &["fe", "torus", "--n-circ", "16", "--n-section", "8", "--n-wall", "1", "--modes", "20", "-o", "torus-coarse.inp"],
    &["fe", "run", "torus-coarse.inp", "--threads", "1"],
    &["fe", "import", "torus-coarse", "--no-stiffness", "-o", "torus-coarse.npz"],
];

/// The default damping of the ring on its foundation: the paper's Rayleigh α_R = 750 s⁻¹.
pub fn foundation_ring_damping() -> Damping {
    Damping::Rayleigh { alpha_per_s: 750.0, beta_s: 0.0 }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    source: String,
    name: Option<String>,
    ring: Option<toml::Table>,
    damping: Option<Damping>,
}

/// Load a model: a built-in name, a `.toml` model file or a saved `.npz` modal base.
pub fn load_model(spec: &str) -> Result<ModalBase, ModalBaseError> {
    match spec {
        "ring-analytic" => ring_analytic::build(spec, &RingAnalyticParams::default(), Damping::None),
        "ring-fe" => ring_fe::build(spec, &RingFeParams::default(), Damping::None),
        "ring-fe-foundation" => ring_fe::build(spec, &RingFeParams::on_foundation(), foundation_ring_damping()),
        "torus-coarse" => {
            let mut b = format::from_bytes(TORUS_COARSE_NPZ, Path::new("models/torus-coarse.npz"))?;
            b.name = spec.to_string();
            b.damping = Damping::Modal { ratio: 0.02 };
            Ok(b)
        }
        _ => {
            let path = Path::new(spec);
            match path.extension().and_then(|e| e.to_str()) {
                Some("toml") => load_model_file(path),
                Some("npz") => format::load(path),
                _ => Err(ModalBaseError::UnknownModel {
                    name: spec.to_string(),
                    allowed: BUILTIN_MODELS.iter().map(|b| b.0).collect::<Vec<_>>().join(", "),
                }),
            }
        }
    }
}

/// Line number (1-based) of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Load a TOML model file.
pub fn load_model_file(path: &Path) -> Result<ModalBase, ModalBaseError> {
    let text = crate::files::limits::read_text(path, crate::files::limits::MAX_TOML_BYTES).map_err(|e| match e {
        crate::files::limits::LimitError::Io(source) => ModalBaseError::Io { path: path.to_path_buf(), source },
        other => ModalBaseError::ModelFile { path: path.to_path_buf(), message: other.to_string() },
    })?;
    parse_model_file(path, &text)?.build()
}

/// A checked model file, not yet built (building a ring means an eigen-solve).
#[derive(Debug, Clone)]
pub struct ModelSpec {
    pub name: String,
    pub damping: Damping,
    pub ring: RingSpec,
}

/// The ring a model file asks for.
#[derive(Debug, Clone)]
pub enum RingSpec {
    Fe(RingFeParams),
    Analytic(RingAnalyticParams),
}

impl ModelSpec {
    /// Build the modal base.
    pub fn build(&self) -> Result<ModalBase, ModalBaseError> {
        match &self.ring {
            RingSpec::Fe(p) => ring_fe::build(&self.name, p, self.damping.clone()),
            RingSpec::Analytic(p) => ring_analytic::build(&self.name, p, self.damping.clone()),
        }
    }
}

/// Parse and check the text of a TOML model file; errors name `path` and the line or field.
pub fn parse_model_file(path: &Path, text: &str) -> Result<ModelSpec, ModalBaseError> {
    let file: ModelFile = toml::from_str(text).map_err(|e| ModalBaseError::ModelFile {
        path: path.to_path_buf(),
        message: match e.span() {
            Some(s) => format!("line {}: {}", line_of(text, s.start), e.message().trim()),
            None => e.message().trim().to_string(),
        },
    })?;
    let name = file.name.clone().unwrap_or_else(|| {
        path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into())
    });
    let damping = file.damping.clone().unwrap_or(Damping::None);
    damping.check().map_err(|(field, message)| ModalBaseError::ModelField {
        path: path.to_path_buf(),
        field: format!("damping.{field}"),
        message,
    })?;
    let table = file.ring.clone().unwrap_or_default();
    let field_err = |e: toml::de::Error| ModalBaseError::ModelField {
        path: path.to_path_buf(),
        field: "ring".into(),
        message: e.message().trim().to_string(),
    };
    let check_err = |(field, message): (String, String)| ModalBaseError::ModelField {
        path: path.to_path_buf(),
        field: format!("ring.{field}"),
        message,
    };
    let ring = match file.source.as_str() {
        "ring-fe" => {
            let p: RingFeParams = toml::Value::Table(table).try_into().map_err(field_err)?;
            p.check().map_err(check_err)?;
            RingSpec::Fe(p)
        }
        "ring-analytic" => {
            let p: RingAnalyticParams = toml::Value::Table(table).try_into().map_err(field_err)?;
            p.check().map_err(check_err)?;
            RingSpec::Analytic(p)
        }
        other => {
            return Err(ModalBaseError::ModelField {
                path: path.to_path_buf(),
                field: "source".into(),
                message: format!("unknown source '{other}': expected ring-fe or ring-analytic"),
            })
        }
    };
    Ok(ModelSpec { name, damping, ring })
}
