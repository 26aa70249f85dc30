//! `rolltyre dispersion MODEL`: level over (wave number, frequency), upstream and downstream
//! of the contact point (paper Fig. 4), with the Kim–Bolton shift overlaid.

use super::common::parse_range;
use super::frf::{fmt_speed, MethodArg, SpeedArgs};
use crate::frequency::{dispersion_map, Side};
use crate::output::frequency_plots::dispersion_heatmap;
use crate::output::{write_csv, CsvTable};
use crate::Error;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct DispersionArgs {
    #[command(flatten)]
    pub speed: SpeedArgs,
    /// Frequencies, Hz, START:STOP:COUNT.
    #[arg(long, default_value = "0:1000:1001", value_name = "START:STOP:COUNT")]
    pub freq_hz: String,
    /// Highest wave number n in the table and plot (≤ nodes/2 of the line).
    #[arg(long, default_value_t = 40)]
    pub max_n: usize,
    /// How H is computed.
    #[arg(long, value_enum, default_value_t = MethodArg::Direct)]
    pub method: MethodArg,
    /// CSV output (side, frequency, n, wave number, level).
    #[arg(short = 'o', long, default_value = "dispersion.csv")]
    pub output: PathBuf,
    /// Plot (.png or .svg); "none" to skip.
    #[arg(long, default_value = "dispersion.png")]
    pub plot: String,
}

pub fn run(a: DispersionArgs) -> Result<(), Error> {
    let freqs = parse_range("--freq-hz", &a.freq_hz)?;
    if freqs.iter().any(|f| *f < 0.0) {
        return Err(Error::Usage(format!("--freq-hz '{}': frequencies must be ≥ 0", a.freq_hz)));
    }
    let plot = super::common::plot_arg(&a.plot)?;
    super::common::check_outputs(&[Some(a.output.as_path()), plot.as_deref()].into_iter().flatten().collect::<Vec<_>>())?;
    let s = a.speed.setup()?;
    if let Some(line) = s.base.lines.first() {
        if a.max_n > line.nodes.len() / 2 {
            return Err(Error::Usage(format!("--max-n {}: must be ≤ {} (half the nodes of the line)", a.max_n, line.nodes.len() / 2)));
        }
    }
    if let Some(line) = s.base.lines.first() {
        super::common::check_grid("--freq-hz frequencies × nodes of the line", freqs.len(), line.nodes.len())?;
    }
    let map = dispersion_map(&s.model, &s.base, s.omega, &freqs, a.method.into(), a.max_n)?;
    let mut t = CsvTable::new(&["side", "frequency_hz", "n", "wavenumber_per_m", "level_db_re_1m_per_n"]);
    for side in [Side::Upstream, Side::Downstream] {
        for (fi, &f) in map.frequency_hz.iter().enumerate() {
            for &n in &map.n {
                t.push(vec![
                    side.as_str().into(),
                    format!("{f}"),
                    n.to_string(),
                    format!("{:.6}", map.wavenumber_per_m(n)),
                    format!("{:.4}", map.side(side)[fi][n]),
                ]);
            }
        }
    }
    write_csv(&a.output, &t)?;
    let fmax = freqs.iter().cloned().fold(0.0, f64::max).max(1e-9);
    if let Some(p) = &plot {
        let title = format!("Dispersion: {} at {} km/h (Ω = {:.2} rad/s)", s.base.name, fmt_speed(s.speed_kmh), s.omega);
        dispersion_heatmap(p, &title, &map, a.max_n, fmax)?;
    }
    outln!(
        "dispersion map of {} at {} km/h (Ω = {:.4} rad/s): {} frequencies × n = 0..{}, each half half-Hann tapered and zero-padded to the circumference",
        s.base.name,
        fmt_speed(s.speed_kmh),
        s.omega,
        freqs.len(),
        a.max_n
    );
    outln!("Kim–Bolton ridges f_n ± n|Ω|/2π (downstream +, upstream −), first modes:");
    outln!("{:>4} {:>12} {:>16} {:>16}", "n", "f_n_hz", "downstream_hz", "upstream_hz");
    let (dn, up) = (map.kim_bolton(Side::Downstream), map.kim_bolton(Side::Upstream));
    for (i, &(f, n)) in map.modes.iter().enumerate().filter(|(_, m)| m.0 <= fmax).take(12) {
        outln!("{n:>4} {f:>12.3} {:>16.3} {:>16.3}", dn[i].1, up[i].1);
    }
    outln!("wrote {}", a.output.display());
    if let Some(p) = &plot {
        outln!("wrote {}", p.display());
    }
    Ok(())
}
