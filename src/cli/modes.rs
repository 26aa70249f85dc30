//! `rolltyre modes MODEL`: the non-rotating modes and the rotation operators' diagnostics.

use super::common::{resolve_model, FormulationArg};
use crate::modal_base::{classify_all, format};
use crate::rotation::{DerivativeMethod, RotationOperators};
use crate::units::rad_per_s_to_hz;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Built-in model (ring-analytic, ring-fe, ring-fe-foundation, torus-coarse), a .toml model file, or a
    /// saved .npz modal base.
    pub model: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Eulerian derivative for the diagnostics: inertial (default; see the README) or paper.
    #[arg(long, value_enum, default_value_t = FormulationArg::Inertial)]
    pub formulation: FormulationArg,
    /// Also save the modal base as an NPZ archive (numpy-readable; see the README).
    #[arg(long, value_name = "FILE.npz")]
    pub save: Option<PathBuf>,
}

pub fn run(a: ModesArgs) -> Result<(), crate::Error> {
    let base = resolve_model(&a.model)?;
    let classes = classify_all(&base);
    let ops = RotationOperators::new(&base, a.formulation.into(), DerivativeMethod::Auto)?;
    let d = ops.diagnostics;
    let ortho = base.worst_orthogonality();
    let mass_x = base.translational_mass_kg(0);
    if let Some(p) = &a.save {
        format::save(&base, p)?;
    }
    if a.json {
        let modes: Vec<serde_json::Value> = classes
            .iter()
            .enumerate()
            .map(|(k, c)| {
                serde_json::json!({
                    "index": k,
                    "frequency_hz": rad_per_s_to_hz(base.omega_rad_per_s[k]),
                    "n": c.n,
                    "type": c.kind.as_str(),
                    "radial_fraction": c.radial_fraction,
                    "tangential_fraction": c.tangential_fraction,
                    "lateral_fraction": c.lateral_fraction,
                })
            })
            .collect();
        let out = serde_json::json!({
            "model": base.name,
            "description": base.description,
            "dofs": base.n_dofs(),
            "modes": modes,
            "translational_mass_kg": mass_x,
            "worst_mass_orthogonality": ortho,
            "formulation": ops.formulation.as_str(),
            "diagnostics": d,
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap());
        return Ok(());
    }
    outln!("{}: {}", base.name, base.description);
    outln!("{} DOFs, {} modes, translational mass {:.4} kg", base.n_dofs(), base.n_modes(), mass_x);
    outln!("{:>5} {:>12} {:>4} {:>11} {:>8} {:>8}", "mode", "freq_hz", "n", "type", "radial", "tangent");
    for (k, c) in classes.iter().enumerate() {
        outln!(
            "{:>5} {:>12.4} {:>4} {:>11} {:>7.1}% {:>7.1}%",
            k,
            rad_per_s_to_hz(base.omega_rad_per_s[k]),
            c.n,
            c.kind.as_str(),
            100.0 * c.radial_fraction,
            100.0 * c.tangential_fraction
        );
    }
    outln!("diagnostics ({} formulation):", ops.formulation.as_str());
    outln!("  worst |phi_i^T M phi_j| (i != j): {ortho:.3e}");
    outln!("  P1 = Phi^T M G Phi, relative symmetric part before skew-symmetrising: {:.3e}", d.p1_skew_defect);
    outln!("  S2: Phi^T M G^2 Phi vs -(G Phi)^T M (G Phi), relative gap: {:.3e}", d.s2_forms_gap);
    outln!("  S2 largest eigenvalue / spectral scale (must be <= 0): {:.3e}", d.s2_max_eigenvalue_rel);
    if let Some(p) = &a.save {
        outln!("saved modal base to {}", p.display());
    }
    Ok(())
}
