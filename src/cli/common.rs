//! Argument parsing shared by the subcommands.

use crate::modal_base::{load_model, ModalBase};
use crate::rotation::Formulation;
use crate::Error;

/// At most this many computed values in one frequency-domain grid (`frf`: frequencies ×
/// responses; `dispersion`: frequencies × nodes of the line; `campbell`: speeds × eigenvalues):
/// about 200 MB of CSV. The size is known from the arguments and the model, so a larger grid is
/// refused before any work.
pub const MAX_GRID_VALUES: usize = 2_000_000;

/// Refuse a grid of `a × b` values beyond [`MAX_GRID_VALUES`]; `what` names the arguments.
pub fn check_grid(what: &str, a: usize, b: usize) -> Result<(), Error> {
    let n = a.saturating_mul(b);
    if n > MAX_GRID_VALUES {
        return Err(Error::Usage(format!("{what}: {a} × {b} = {n} values exceed the limit of {MAX_GRID_VALUES}: use fewer points")));
    }
    Ok(())
}

/// Check a command's outputs before any work: none may exist (without `--force`), none may
/// be a device or pipe, no two may be the same file (exit code 2).
pub fn check_outputs(paths: &[&std::path::Path]) -> Result<(), Error> {
    crate::files::atomic::refuse_collisions(paths).map_err(|e| Error::Usage(e.to_string()))?;
    crate::files::atomic::refuse_existing(paths).map_err(|e| Error::Usage(e.to_string()))
}

/// `--formulation` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormulationArg {
    /// G = ∂/∂θ of fixed-frame Cartesian components (inertially consistent; default).
    Inertial,
    /// The paper's G = Ĵ + ∂/∂θ (drops Coriolis and centrifugal terms; to reproduce its figures).
    Paper,
}

impl From<FormulationArg> for Formulation {
    fn from(f: FormulationArg) -> Formulation {
        match f {
            FormulationArg::Inertial => Formulation::Inertial,
            FormulationArg::Paper => Formulation::Paper,
        }
    }
}

/// Parse one finite number; `bad(why)` builds the error that names the flag and value.
pub fn parse_finite(t: &str, bad: impl Fn(&str) -> Error) -> Result<f64, Error> {
    let v: f64 = t.trim().parse().map_err(|_| bad(&format!("'{t}' is not a number")))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad("values must be finite"))
    }
}

/// A `--plot` value: a `.png` / `.svg` path (checked before any work), or `none`.
pub fn plot_arg(s: &str) -> Result<Option<std::path::PathBuf>, Error> {
    if s == "none" {
        return Ok(None);
    }
    let p = std::path::PathBuf::from(s);
    crate::output::plot::plot_kind(&p)?;
    Ok(Some(p))
}

/// Parse `start:stop:count` (count ≥ 1; count = 1 gives `start`) or a single number.
pub fn parse_range(flag: &str, s: &str) -> Result<Vec<f64>, Error> {
    let bad = |why: &str| Error::Usage(format!("{flag} '{s}': {why} (expected START:STOP:COUNT or a number)"));
    let parts: Vec<&str> = s.split(':').collect();
    let num = |t: &str| parse_finite(t, bad);
    match parts.len() {
        1 => Ok(vec![num(parts[0])?]),
        3 => {
            let (a, b) = (num(parts[0])?, num(parts[1])?);
            let count: usize = parts[2].trim().parse().map_err(|_| bad("COUNT must be a whole number ≥ 1"))?;
            if count == 0 {
                return Err(bad("COUNT must be ≥ 1"));
            }
            if count > 1_000_000 {
                return Err(bad("COUNT must be ≤ 1000000"));
            }
            if count == 1 {
                return Ok(vec![a]);
            }
            Ok((0..count).map(|i| a + (b - a) * i as f64 / (count - 1) as f64).collect())
        }
        _ => Err(bad("wrong number of ':'")),
    }
}

/// Resolve a MODEL argument (built-in name, TOML model file, saved NPZ base).
pub fn resolve_model(spec: &str) -> Result<ModalBase, Error> {
    Ok(load_model(spec)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_reject_nonsense() {
        assert_eq!(parse_range("--x", "0:200:21").unwrap().len(), 21);
        assert_eq!(parse_range("--x", "0:200:21").unwrap()[20], 200.0);
        assert_eq!(parse_range("--x", "5").unwrap(), vec![5.0]);
        for bad in ["", "a:b:c", "0:1:0", "0:1", "0:1:2:3", "nan", "0:inf:3", "0:1:-2"] {
            let e = parse_range("--x", bad).unwrap_err().to_string();
            assert!(e.contains("--x"), "{bad}: {e}");
        }
    }
}
