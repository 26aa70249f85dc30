//! Scenario files (TOML): what to roll, how fast, over what, for how long.
//!
//! `rolltyre scenario --print-default` prints [`DEFAULT_SCENARIO`], the documented template;
//! `--set key=value` (dotted for tables: `contact.window_deg=30`) overrides any field.

use crate::modal_base::Damping;
use crate::road::RoadSpec;
use crate::rotation::Formulation;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};


/// A scenario that cannot be read: the file, a field (with the `--set` that gave it), or an
/// override. Every one is bad input (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    #[error("{path}: field '{field}': {message}")]
    Field { path: PathBuf, field: String, message: String },
    #[error("{0}")]
    Invalid(String),
}

/// The embedded default scenario (`default.toml` beside this file): the main job of
/// `rolltyre simulate` with no file.
pub const DEFAULT_SCENARIO: &str = include_str!("default.toml");

/// Which implicit contact path to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverPath {
    Modal,
    Green,
}

/// A road reference: a file path or an inline composition.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RoadRef {
    Path(String),
    #[serde(skip_serializing)]
    Inline(Box<RoadSpecToml>),
}

/// An inline road kept as TOML (parsed by the road stage, which reports its errors).
#[derive(Debug, Clone, Deserialize)]
#[serde(transparent)]
pub struct RoadSpecToml(pub toml::Table);

/// How the hub force is obtained (DESIGN.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HubForce {
    /// Rim reactions on bases without lateral DOFs (the rings), momentum balance on 3D bases.
    #[default]
    Auto,
    /// The rim reactions `R η` plus the rim's share of the damping forces.
    Rim,
    /// The momentum balance `Σ F − Γᵀη̈` of the whole tyre.
    Momentum,
}

/// Footprint sampling mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Footprint {
    Point,
    Average,
    Envelope,
}

/// `[contact]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    pub window_deg: f64,
    pub stiffness_n_per_m: f64,
    pub exponent: f64,
    pub footprint: Footprint,
    #[serde(default)]
    pub footprint_half_width_m: f64,
    /// An exact `[n_circ, n_lat]` patch of a 3D base instead of the window
    /// (`ContactPoints::patch`: the n_lat full tread lines nearest the centre, n_circ nodes
    /// each nearest the bottom). Default: none (the window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patch: Option<[usize; 2]>,
    pub newton_tol_n: f64,
    pub newton_max_iter: usize,
    /// Add the truncated modes' static compliance `G_res` at the contact points.
    #[serde(default)]
    pub residual_flexibility: bool,
    /// Direction of each point's gap and force: the vertical (+y, today's level-road
    /// approximation) or the road's normal where the point touches.
    #[serde(default)]
    pub normal: NormalMode,
    /// Penalty per unit area, N/m³ (N/m^(2+γ)): each point's stiffness is this times its
    /// tributary area; replaces `stiffness_n_per_m` when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_m3: Option<f64>,
    /// Refuse a penalty beyond the step's stability bound (exit 2); false runs anyway.
    #[serde(default = "yes")]
    pub stability_check: bool,
    /// `[contact.friction]`.
    #[serde(default)]
    pub friction: FrictionParams,
}

fn yes() -> bool {
    true
}

/// `contact.normal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalMode {
    /// Every point measures and is loaded along +y (small-slope approximation).
    #[default]
    Vertical,
    /// Along the normal of the footprint-smoothed road where the point touches.
    Road,
}

/// `[contact.friction]`: the brush law (see `contact::friction`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// Coulomb coefficient μ (0: frictionless, today's contact).
    #[serde(default)]
    pub mu: f64,
    /// Tangential stiffness of one point's tread element, N/m.
    #[serde(default = "default_tread_stiffness")]
    pub tread_stiffness_n_per_m: f64,
    /// Or per unit area, N/m³ (times each point's tributary area); replaces the above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tread_stiffness_n_per_m3: Option<f64>,
    /// At most this many stick/slip and normal–tangential iterations per step.
    #[serde(default = "default_friction_iter")]
    pub max_iter: usize,
    /// Where along its step's convective travel a tread element's force is taken.
    #[serde(default)]
    pub scheme: FrictionScheme,
}

/// `contact.friction.scheme`: where along the material's travel over a step (its convective
/// increment: rigid rotation, road travel, the deformation's `Ω ∂u/∂θ`) the element's force is
/// taken (see `contact::friction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionScheme {
    /// Halfway: second order in the step, and in steady rolling the elements take exactly the
    /// power the tyre gives them.
    #[default]
    Midpoint,
    /// At the step's end (first order; kept as the midpoint scheme's oracle as Δt → 0).
    End,
}

fn default_tread_stiffness() -> f64 {
    1.0e6
}

fn default_friction_iter() -> usize {
    50
}

impl Default for FrictionParams {
    fn default() -> FrictionParams {
        FrictionParams { mu: 0.0, tread_stiffness_n_per_m: default_tread_stiffness(), tread_stiffness_n_per_m3: None, max_iter: default_friction_iter(), scheme: FrictionScheme::Midpoint }
    }
}

/// `[output]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputParams {
    pub csv: bool,
    pub plots: bool,
    pub frame_rate_hz: f64,
    pub probes: Vec<String>,
    /// MCAP log: `false`, `true` (`run.mcap`) or a file name, relative to the output directory.
    #[serde(default)]
    pub mcap: McapOutput,
    /// Scale on u = Φη for the surface drawn in the MCAP (1 = true size).
    #[serde(default = "one")]
    pub mcap_displacement_scale: f64,
    /// Exchange files of the hub wrench: "rsp", "uff", "tydex" (see `output::exchange`).
    #[serde(default)]
    pub exchange: Vec<String>,
}

fn one() -> f64 {
    1.0
}

/// `output.mcap`: off, on (`run.mcap`), or a file name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum McapOutput {
    Enabled(bool),
    Path(String),
}

impl Default for McapOutput {
    fn default() -> McapOutput {
        McapOutput::Enabled(false)
    }
}

impl McapOutput {
    /// The log's path for output directory `dir`, if one is wanted.
    pub fn path_in(&self, dir: &Path) -> Option<PathBuf> {
        match self {
            McapOutput::Enabled(false) => None,
            McapOutput::Enabled(true) => Some(dir.join("run.mcap")),
            McapOutput::Path(p) => Some(dir.join(p)),
        }
    }
}

/// A scenario. Every field is documented in [`DEFAULT_SCENARIO`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub tyre: String,
    #[serde(default)]
    pub formulation: Formulation,
    #[serde(default)]
    pub damping: Option<Damping>,
    pub speed_kmh: f64,
    #[serde(default)]
    pub load_n: Option<f64>,
    #[serde(default)]
    pub hub_height_m: Option<f64>,
    pub road: RoadRef,
    #[serde(default)]
    pub road_offset_m: f64,
    #[serde(default)]
    pub road_start_m: Option<f64>,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    pub solver: SolverPath,
    #[serde(default)]
    pub allow_supercritical: bool,
    /// Centrifugal prestress on (the default) or off.
    #[serde(default = "yes")]
    pub centrifugal_prestress: bool,
    /// Hub force method.
    #[serde(default)]
    pub hub_force: HubForce,
    pub contact: ContactParams,
    pub output: OutputParams,
    /// `[hub]`: the hub's boundary condition (default: fixed, the rigid axle).
    #[serde(default)]
    pub hub: crate::wheel::HubSpec,
    /// `[wheel]`: the rim's spin (default: prescribed at the free-rolling −v/r).
    #[serde(default)]
    pub wheel: crate::wheel::WheelSpec,
    /// Directory that relative paths are resolved against (not a TOML field).
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// Where the scenario came from, for messages (not a TOML field).
    #[serde(skip)]
    pub source: PathBuf,
    /// The final TOML text (after overrides), for logs and reproducibility.
    #[serde(skip)]
    pub text: String,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// One `--set KEY=VALUE` as given, quoted for a one-line message (control characters such as
/// a newline are shown escaped).
fn quote_set(s: &str) -> String {
    if s.chars().any(char::is_control) {
        format!("{s:?}")
    } else {
        format!("'{s}'")
    }
}

/// A parsed `--set`: the dotted key and one TOML value.
#[derive(Debug, Clone)]
pub struct Override {
    /// The argument as given (for messages).
    pub given: String,
    pub key: Vec<String>,
    pub value: toml::Value,
}

impl Override {
    /// Parse `key=value`: the key dotted bare keys (`contact.window_deg`), the value exactly one
    /// TOML value (a number, a string, an inline table, …; text that is none of these is taken
    /// as a string). A value that is not one value — say a line break followed by more
    /// `key = value` text — is refused, so nothing but KEY can be set.
    pub fn parse(s: &str) -> Result<Override, ScenarioError> {
        let bad = |why: String| ScenarioError::Invalid(format!("--set {}: {why}", quote_set(s)));
        let (key, value) = s.split_once('=').ok_or_else(|| bad("expected key=value (dotted keys for tables)".into()))?;
        let parts: Vec<&str> = key.trim().split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(bad("empty key component".into()));
        }
        if let Some(p) = parts.iter().find(|p| !p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')) {
            return Err(bad(format!("key component '{}' is not a bare key (letters, digits, '_', '-')", p.escape_debug())));
        }
        let value = value.trim();
        let parsed = toml::de::ValueDeserializer::parse(value).and_then(|d| <toml::Value as Deserialize>::deserialize(d));
        let value = match parsed {
            Ok(v) => v,
            Err(_) if value.chars().any(char::is_control) => {
                return Err(bad("the value is not one TOML value (it holds a line break or another control character)".into()))
            }
            Err(_) => toml::Value::String(value.to_string()),
        };
        Ok(Override { given: s.to_string(), key: parts.iter().map(|p| p.to_string()).collect(), value })
    }

    /// A typed override, as a command-line flag gives one: the dotted key and its value (no
    /// text to parse; messages quote it as `key=value`).
    pub fn typed(key: &str, value: toml::Value) -> Override {
        Override { given: format!("{key}={value}"), key: key.split('.').map(str::to_string).collect(), value }
    }

    /// Parse every `key=value` of a `--set` list.
    pub fn parse_all(sets: &[String]) -> Result<Vec<Override>, ScenarioError> {
        sets.iter().map(|s| Override::parse(s)).collect()
    }

    /// The dotted key.
    pub fn dotted(&self) -> String {
        self.key.join(".")
    }

    /// Set the key in `table` (creating tables on the way).
    pub fn apply(&self, table: &mut toml::Table) -> Result<(), ScenarioError> {
        let mut t = &mut *table;
        for p in &self.key[..self.key.len() - 1] {
            let entry = t.entry(p.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = entry
                .as_table_mut()
                .ok_or_else(|| ScenarioError::Invalid(format!("--set {}: '{p}' is not a table", quote_set(&self.given))))?;
        }
        t.insert(self.key[self.key.len() - 1].clone(), self.value.clone());
        Ok(())
    }

    /// Does a message about `field` (dotted) concern this override?
    fn concerns(&self, field: &str) -> bool {
        let k = self.dotted();
        field == k || field.starts_with(&format!("{k}.")) || k.starts_with(&format!("{field}."))
    }
}

/// Apply `key=value` overrides (dotted keys into tables; each value one TOML value, else a
/// string; see [`Override::parse`]).
pub fn apply_overrides(table: &mut toml::Table, sets: &[String]) -> Result<(), ScenarioError> {
    for s in sets {
        Override::parse(s)?.apply(table)?;
    }
    Ok(())
}

impl Scenario {
    /// Parse a scenario from TOML text, apply overrides, validate the fields that need no
    /// model (the rest is checked when the run is prepared, before any time step).
    pub fn from_toml(text: &str, source: &Path, base_dir: &Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_with(text, source, base_dir, Override::parse_all(sets)?)
    }

    /// As [`Scenario::from_toml`], with the overrides given as values (`--set` parsed, and the
    /// typed flags of the CLI), applied in order.
    pub fn from_toml_with(text: &str, source: &Path, base_dir: &Path, overrides: Vec<Override>) -> Result<Scenario, ScenarioError> {
        let err = |message: String| ScenarioError::File { path: source.to_path_buf(), message };
        let mut table: toml::Table = toml::from_str(text).map_err(|e| {
            err(match e.span() {
                Some(s) => format!("line {}: {}", line_of(text, s.start), e.message().trim()),
                None => e.message().trim().to_string(),
            })
        })?;
        // Missing [contact]/[output] entries take the defaults, field by field.
        let defaults: toml::Table = toml::from_str(DEFAULT_SCENARIO).expect("default scenario parses");
        for sect in ["contact", "output"] {
            let d = defaults[sect].as_table().unwrap().clone();
            let entry = table.entry(sect.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let Some(t) = entry.as_table_mut() {
                for (k, v) in d {
                    t.entry(k).or_insert(v);
                }
            }
        }
        for key in ["solver", "sample_rate_hz", "duration_s"] {
            if !table.contains_key(key) {
                table.insert(key.to_string(), defaults[key].clone());
            }
        }
        let base_table = table.clone();
        for o in &overrides {
            o.apply(&mut table)?;
        }
        let final_text = toml::to_string(&table).unwrap_or_default();
        let deserialize = |t: toml::Table| -> Result<Scenario, String> {
            toml::Value::Table(t).try_into().map_err(|e: toml::de::Error| e.message().trim().to_string())
        };
        let mut sc: Scenario = match deserialize(table) {
            Ok(sc) => sc,
            Err(msg) => {
                // Which input raised it? The first override after which the merged table gives
                // this complaint (unless the file alone already does).
                let mut t = base_table.clone();
                let mut culprit = None;
                if deserialize(base_table).err().as_deref() != Some(msg.as_str()) {
                    for o in &overrides {
                        o.apply(&mut t)?;
                        if deserialize(t.clone()).err().as_deref() == Some(msg.as_str()) {
                            culprit = Some(o);
                            break;
                        }
                    }
                }
                if let Some(o) = culprit {
                    return Err(err(format!("--set {}: field '{}': {msg}", quote_set(&o.given), o.dotted())));
                }
                // The merged table has no positions; when the user's own text raises the same
                // complaint, its span gives the line.
                let line = toml::from_str::<Scenario>(text)
                    .err()
                    .filter(|d| d.message().trim() == msg)
                    .and_then(|d| d.span())
                    .map(|s| line_of(text, s.start));
                return Err(err(match line {
                    Some(l) => format!("line {l}: {msg}"),
                    None => msg,
                }));
            }
        };
        sc.base_dir = base_dir.to_path_buf();
        sc.source = source.to_path_buf();
        sc.text = final_text;
        sc.check().map_err(|e| match e {
            // A field that an override set: say so, with the override as given.
            ScenarioError::Field { path, field, message } => match overrides.iter().rev().find(|o| o.concerns(&field)) {
                Some(o) => ScenarioError::Field { path, field, message: format!("{message} (from --set {})", quote_set(&o.given)) },
                None => ScenarioError::Field { path, field, message },
            },
            other => other,
        })?;
        Ok(sc)
    }

    /// The embedded default, with overrides.
    pub fn default_with(sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::default_with_overrides(Override::parse_all(sets)?)
    }

    /// The embedded default, with overrides given as values.
    pub fn default_with_overrides(overrides: Vec<Override>) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_with(DEFAULT_SCENARIO, Path::new("<default scenario>"), Path::new("."), overrides)
    }

    /// Read a scenario file.
    pub fn load(path: &Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::load_with_overrides(path, Override::parse_all(sets)?)
    }

    /// Read a scenario file, with overrides given as values.
    pub fn load_with_overrides(path: &Path, overrides: Vec<Override>) -> Result<Scenario, ScenarioError> {
        let text = crate::files::limits::read_text(path, crate::files::limits::MAX_TOML_BYTES)
            .map_err(|e| ScenarioError::File { path: path.to_path_buf(), message: e.to_string() })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scenario::from_toml_with(&text, path, &dir, overrides)
    }

    /// [`Scenario::load_with_overrides`] for a file, else the embedded default.
    pub fn load_or_default(path: Option<&Path>, overrides: Vec<Override>) -> Result<Scenario, ScenarioError> {
        match path {
            Some(p) => Scenario::load_with_overrides(p, overrides),
            None => Scenario::default_with_overrides(overrides),
        }
    }

    /// A run that writes an MCAP log needs surface frames: without a frame rate of its own
    /// the scenario gets the log's default (at most the sample rate).
    pub fn frames_for_mcap(&mut self) {
        if self.output.frame_rate_hz <= 0.0 {
            self.output.frame_rate_hz = crate::output::mcap::DEFAULT_FRAME_RATE_HZ.min(self.sample_rate_hz);
        }
    }

    fn field(&self, field: &str, message: String) -> ScenarioError {
        ScenarioError::Field { path: self.source.clone(), field: field.to_string(), message }
    }

    /// Field checks that need no model.
    pub fn check(&self) -> Result<(), ScenarioError> {
        let finite = |name: &str, v: f64| -> Result<(), ScenarioError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(self.field(name, format!("must be a finite number, got {v}")))
            }
        };
        let positive = |name: &str, v: f64| -> Result<(), ScenarioError> {
            finite(name, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(self.field(name, format!("must be > 0, got {v}")))
            }
        };
        finite("speed_kmh", self.speed_kmh)?;
        if self.speed_kmh < 0.0 {
            return Err(self.field("speed_kmh", format!("must be ≥ 0 (forward travel), got {}", self.speed_kmh)));
        }
        match (self.load_n, self.hub_height_m) {
            (Some(_), Some(_)) => return Err(self.field("load_n", "give load_n or hub_height_m, not both".into())),
            (None, None) => return Err(self.field("load_n", "give load_n (N) or hub_height_m (m)".into())),
            (Some(l), None) => positive("load_n", l)?,
            (None, Some(h)) => finite("hub_height_m", h)?,
        }
        finite("road_offset_m", self.road_offset_m)?;
        if let Some(s) = self.road_start_m {
            finite("road_start_m", s)?;
        }
        positive("duration_s", self.duration_s)?;
        positive("sample_rate_hz", self.sample_rate_hz)?;
        if self.duration_s * self.sample_rate_hz > 1e8 {
            return Err(self.field("duration_s", "duration × sample rate exceeds 1e8 steps".into()));
        }
        let c = &self.contact;
        positive("contact.window_deg", c.window_deg)?;
        if c.window_deg >= 90.0 {
            return Err(self.field("contact.window_deg", format!("must be < 90, got {}", c.window_deg)));
        }
        if let Some([a, b]) = c.patch {
            if a == 0 || b == 0 || a * b > 100_000 {
                return Err(self.field("contact.patch", format!("[{a}, {b}]: both counts ≥ 1, at most 100000 points")));
            }
        }
        positive("contact.stiffness_n_per_m", c.stiffness_n_per_m)?;
        finite("contact.exponent", c.exponent)?;
        if !(1.0..=3.0).contains(&c.exponent) {
            return Err(self.field("contact.exponent", format!("must lie in [1, 3], got {}", c.exponent)));
        }
        finite("contact.footprint_half_width_m", c.footprint_half_width_m)?;
        if c.footprint_half_width_m < 0.0 {
            return Err(self.field("contact.footprint_half_width_m", "must be ≥ 0".into()));
        }
        if let Some(k) = c.stiffness_n_per_m3 {
            positive("contact.stiffness_n_per_m3", k)?;
        }
        let fr = &c.friction;
        finite("contact.friction.mu", fr.mu)?;
        if !(0.0..=10.0).contains(&fr.mu) {
            return Err(self.field("contact.friction.mu", format!("must lie in [0, 10], got {}", fr.mu)));
        }
        positive("contact.friction.tread_stiffness_n_per_m", fr.tread_stiffness_n_per_m)?;
        if let Some(k) = fr.tread_stiffness_n_per_m3 {
            positive("contact.friction.tread_stiffness_n_per_m3", k)?;
        }
        if fr.max_iter == 0 {
            return Err(self.field("contact.friction.max_iter", "must be ≥ 1".into()));
        }
        positive("contact.newton_tol_n", c.newton_tol_n)?;
        if c.newton_max_iter == 0 {
            return Err(self.field("contact.newton_max_iter", "must be ≥ 1".into()));
        }
        finite("output.frame_rate_hz", self.output.frame_rate_hz)?;
        if self.output.frame_rate_hz < 0.0 || self.output.frame_rate_hz > self.sample_rate_hz {
            return Err(self.field("output.frame_rate_hz", format!("must lie in [0, sample_rate_hz], got {}", self.output.frame_rate_hz)));
        }
        finite("output.mcap_displacement_scale", self.output.mcap_displacement_scale)?;
        if let McapOutput::Path(p) = &self.output.mcap {
            if p.trim().is_empty() {
                return Err(self.field("output.mcap", "empty file name (use false to write no MCAP log)".into()));
            }
        }
        self.wheel.check().map_err(|(f, m)| self.field(f, m))?;
        let wheel_field = |e: crate::wheel::FieldError| self.field(&e.field, e.message);
        match &self.hub {
            crate::wheel::HubSpec::QuarterCar(q) => {
                q.check().map_err(wheel_field)?;
                let Some(load) = self.load_n else {
                    return Err(self.field("hub.kind", "a quarter car needs load_n (its sprung mass is the load's share), not hub_height_m".into()));
                };
                q.sprung_mass_kg(load).map_err(wheel_field)?;
            }
            crate::wheel::HubSpec::Prescribed(p) => {
                crate::wheel::HubMotion::new(p, self.duration_s).map_err(wheel_field)?;
            }
            crate::wheel::HubSpec::Fixed => {}
        }
        if let Some(d) = &self.damping {
            d.check().map_err(|(field, message)| self.field(&format!("damping.{field}"), message))?;
        }
        for e in &self.output.exchange {
            if crate::output::exchange::ExchangeFormat::parse(e).is_none() {
                return Err(self.field("output.exchange", format!("'{e}' is not an exchange format (expected \"rsp\", \"uff\" or \"tydex\")")));
            }
        }
        Ok(())
    }

    /// The exchange formats asked for, in order, without repeats.
    pub fn exchange_formats(&self) -> Vec<crate::output::exchange::ExchangeFormat> {
        let mut v = Vec::new();
        for f in self.output.exchange.iter().filter_map(|e| crate::output::exchange::ExchangeFormat::parse(e)) {
            if !v.contains(&f) {
                v.push(f);
            }
        }
        v
    }

    /// Resolve a path given in the scenario against its directory.
    pub fn resolve(&self, p: &str) -> PathBuf {
        let path = Path::new(p);
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.base_dir.join(path)
        }
    }

    /// The road spec, for inline roads.
    pub fn inline_road(&self) -> Option<Result<RoadSpec, ScenarioError>> {
        match &self.road {
            RoadRef::Inline(t) => Some(
                toml::Value::Table(t.0.clone())
                    .try_into::<RoadSpec>()
                    .map_err(|e| self.field("road", e.message().trim().to_string())),
            ),
            RoadRef::Path(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `--set` value is one TOML value; a line break cannot smuggle a
    /// second key in, and the key must be dotted bare keys.
    #[test]
    fn hostile_set_parses_one_key_and_one_value() {
        let o = Override::parse("contact.window_deg = 30.0").unwrap();
        assert_eq!((o.dotted(), o.value.clone()), ("contact.window_deg".to_string(), toml::Value::Float(30.0)));
        assert_eq!(Override::parse("tyre=ring-fe").unwrap().value, toml::Value::String("ring-fe".into()));
        let road = Override::parse("road={spacing_m=0.005, section=[{kind=\"flat\", length_m=3.0}]}").unwrap();
        assert!(road.value.is_table(), "{:?}", road.value);
        for bad in ["speed_kmh=80\nbogus=1", "speed_kmh=80\r\nbogus=1", "speed kmh=1", "a..b=1", "=1", "speed_kmh"] {
            let e = Override::parse(bad).expect_err(bad).to_string();
            assert!(e.starts_with("--set ") && e.lines().count() == 1, "{bad:?}: {e}");
        }
        let sc = Scenario::default_with(&["speed_kmh=80\nbogus=1".into()]);
        assert!(sc.is_err(), "a smuggled key was accepted");
    }

    /// An override that does not fit its field names the `--set` and the key.
    #[test]
    fn hostile_set_errors_name_the_override_and_the_field() {
        for (set, want) in [
            ("speed_kmh=fast", "--set 'speed_kmh=fast': field 'speed_kmh': invalid type: string \"fast\", expected f64"),
            ("contact.footprint=bogus", "--set 'contact.footprint=bogus': field 'contact.footprint'"),
            ("contact.newton_max_iter=-5", "--set 'contact.newton_max_iter=-5': field 'contact.newton_max_iter'"),
            ("output.csv=3", "--set 'output.csv=3': field 'output.csv'"),
            ("speed_kmh=-3", "(from --set 'speed_kmh=-3')"),
        ] {
            let e = Scenario::default_with(&["duration_s=0.01".into(), set.into()]).expect_err(set).to_string();
            assert!(e.contains(want) && e.lines().count() == 1, "{set}: got {e}\nexpected it to contain {want}");
        }
        // an error of the file itself still names its line, not an override
        let e = Scenario::from_toml("tyre = 3\n", Path::new("s.toml"), Path::new("."), &["speed_kmh=10".into()]).unwrap_err().to_string();
        assert!(e.contains("s.toml") && !e.contains("--set"), "{e}");
    }

    /// Negative damping in a scenario is refused as in model files and
    /// `--damping` (one rule, `Damping::check`).
    #[test]
    fn hostile_negative_damping_in_a_scenario_is_refused() {
        for (set, field) in [
            ("damping={kind=\"modal\", ratio=-1}", "damping.ratio"),
            ("damping={kind=\"rayleigh\", alpha_per_s=-750, beta_s=0}", "damping.alpha_per_s"),
            ("damping={kind=\"rayleigh\", alpha_per_s=750, beta_s=-1e-9}", "damping.beta_s"),
        ] {
            let e = Scenario::default_with(&[set.into()]).expect_err(set).to_string();
            assert!(e.contains(&format!("field '{field}'")) && e.contains("≥ 0"), "{set}: {e}");
        }
        assert!(Damping::parse_cli("modal:-1").is_err());
        Scenario::default_with(&["damping={kind=\"modal\", ratio=0.02}".into()]).unwrap();
    }
}
