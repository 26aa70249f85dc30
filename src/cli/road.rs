//! `rolltyre road …`: generate, convert, sample and analyse road files.

use crate::road::iso8608::{self, Iso8608Spec};
use crate::road::{self, load_road, FootprintMode, Road};
use crate::Error;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum RoadCommand {
    /// Generate a seeded ISO 8608 random profile (same seed → same profile on every machine).
    Generate(GenerateArgs),
    /// Read any road file and write its samples as CSV (s from 0).
    Convert(ConvertArgs),
    /// Print the height at road coordinates (s from the start, z from the centre line, + right).
    Sample(SampleArgs),
    /// Length, spacing, RMS, fitted ISO 8608 class (Welch PSD) and IRI (ASTM E1926) of a road.
    Info(InfoArgs),
}

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// ISO 8608 class letter A–H.
    #[arg(long = "iso8608", value_name = "CLASS")]
    pub class: String,
    /// Profile length (m).
    #[arg(long)]
    pub length_m: f64,
    /// Sample spacing (m).
    #[arg(long)]
    pub spacing_m: f64,
    /// Seed of the random phases.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Spatial-frequency band LO:HI in cycles/m (default 0.011 : 1/(4·spacing)).
    #[arg(long, value_name = "LO:HI")]
    pub band_cycles_per_m: Option<String>,
    /// Output file (.csv, or .txt for two columns).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Debug, Args)]
pub struct ConvertArgs {
    pub file: PathBuf,
    /// Output CSV file.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Debug, Args)]
pub struct SampleArgs {
    pub file: PathBuf,
    /// Road coordinates S or S,Z (m); give several (write `--at=-1,0` for a negative S).
    #[arg(long, required = true, num_args = 1.., allow_negative_numbers = true)]
    pub at: Vec<String>,
    /// Footprint half sizes HALF_LENGTH,HALF_WIDTH (m) for --mode average or envelope.
    #[arg(long, value_name = "HL,HW")]
    pub footprint_m: Option<String>,
    /// point, average or envelope.
    #[arg(long, default_value = "point")]
    pub mode: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    pub file: PathBuf,
    /// Also draw the profile and its PSD with the class bounds (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(c: RoadCommand) -> Result<(), Error> {
    match c {
        RoadCommand::Generate(a) => generate(a),
        RoadCommand::Convert(a) => {
            super::common::check_outputs(&[a.output.as_path()])?;
            let r = load_road(&a.file)?;
            write_road(&r, &a.output)
        }
        RoadCommand::Sample(a) => sample(a),
        RoadCommand::Info(a) => info(a),
    }
}

fn parse_pair(flag: &str, s: &str, sep: char) -> Result<(f64, Option<f64>), Error> {
    let bad = |why: &str| Error::Usage(format!("{flag} '{s}': {why}"));
    let mut it = s.split(sep);
    let num = |t: &str| super::common::parse_finite(t, bad);
    let a = num(it.next().unwrap_or(""))?;
    let b = it.next().map(num).transpose()?;
    if it.next().is_some() {
        return Err(bad("too many values"));
    }
    Ok((a, b))
}

fn write_road(r: &Road, out: &std::path::Path) -> Result<(), Error> {
    let ext = out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    match ext.as_str() {
        "csv" => Ok(road::write_csv(r, out)?),
        "txt" | "dat" | "prn" if !r.is_3d() => {
            let (s, h) = r.centre_line();
            crate::files::atomic::atomic_write_with(out, |w| {
                use std::io::Write;
                for (a, b) in s.iter().zip(&h) {
                    writeln!(w, "{} {}", road::round_trip(*a, 6), road::round_trip(*b, 9))?;
                }
                Ok(())
            })
            .map_err(|source| road::RoadError::Write { path: out.to_path_buf(), source }.into())
        }
        _ => Err(Error::Usage(format!("output '{}': expected a .csv file (or .txt for a 2D profile)", out.display()))),
    }
}

fn generate(a: GenerateArgs) -> Result<(), Error> {
    let mut chars = a.class.chars();
    let class = match (chars.next(), chars.next()) {
        (Some(c), None) if iso8608::class_gd_n0_m3(c).is_some() => c.to_ascii_uppercase(),
        _ => return Err(Error::Usage(format!("--iso8608 '{}': expected a class letter A to H", a.class))),
    };
    let band = match &a.band_cycles_per_m {
        None => None,
        Some(b) => match parse_pair("--band-cycles-per-m", b, ':')? {
            (lo, Some(hi)) => Some((lo, hi)),
            _ => return Err(Error::Usage(format!("--band-cycles-per-m '{b}': expected LO:HI"))),
        },
    };
    super::common::check_outputs(&[a.output.as_path()])?;
    let spec = Iso8608Spec { class, length_m: a.length_m, spacing_m: a.spacing_m, seed: a.seed, band_cycles_per_m: band, gd_n0_m3: None };
    let r = iso8608::generate(&spec).map_err(|e| Error::Usage(e.to_string()))?;
    write_road(&r, &a.output)
}

fn sample(a: SampleArgs) -> Result<(), Error> {
    let r = load_road(&a.file)?;
    let mode = match a.mode.as_str() {
        "point" => FootprintMode::Point,
        "average" => FootprintMode::Average,
        "envelope" => FootprintMode::Envelope,
        m => return Err(Error::Usage(format!("--mode '{m}': expected point, average or envelope"))),
    };
    let (hl, hw) = match &a.footprint_m {
        None => (0.0, 0.0),
        Some(f) => {
            let (x, y) = parse_pair("--footprint-m", f, ',')?;
            (x, y.unwrap_or(0.0))
        }
    };
    if mode != FootprintMode::Point && a.footprint_m.is_none() {
        return Err(Error::Usage(format!("--mode {}: needs --footprint-m HL,HW", a.mode)));
    }
    let mut pts = vec![];
    for at in a.at.iter().flat_map(|s| s.split_whitespace()) {
        let (s, z) = parse_pair("--at", at, ',')?;
        pts.push((s, z.unwrap_or(0.0)));
    }
    let (s0, s1) = r.s_range_m();
    let mut out = String::new();
    let mut rows = vec![];
    if !a.json {
        out.push_str("s_m z_m height_m\n");
    }
    for (s, z) in pts {
        let h = r.footprint_height_m(s, z, hl, hw, mode);
        let outside = s < s0 || s > s1 || r.z_range_m().map(|(a, b)| z < a || z > b).unwrap_or(false);
        if a.json {
            rows.push(serde_json::json!({"s_m": s, "z_m": z, "height_m": h, "outside_range": outside}));
        } else {
            out.push_str(&format!("{s} {z} {h:.9}{}\n", if outside { "  (outside the sampled range: end value held)" } else { "" }));
        }
    }
    if a.json {
        out = serde_json::to_string_pretty(&rows).expect("json") + "\n";
    }
    out!("{out}");
    Ok(())
}

fn info(a: InfoArgs) -> Result<(), Error> {
    if let Some(p) = &a.plot {
        super::common::check_outputs(&[p.as_path()])?;
    }
    let r = load_road(&a.file)?;
    let an = road::analysis::analyse(&r);
    if let Some(p) = &a.plot {
        let (s, h, _) = road::analysis::uniform_centre_line(&r);
        let title = format!("{}", a.file.display());
        road::plot::plot_road(p, &road::plot::PlotData { title: &title, s_m: &s, h_m: &h, psd_n: &an.psd.0, psd_g: &an.psd.1 })?;
    }
    if a.json {
        let v = serde_json::json!({
            "file": a.file.display().to_string(),
            "description": r.describe(),
            "length_m": an.length_m,
            "spacing_m": an.spacing_m,
            "station_offset_m": r.station_offset_m,
            "z_range_m": r.z_range_m().map(|(a, b)| [a, b]),
            "rms_m": an.rms_m,
            "rms_detrended_m": an.rms_detrended_m,
            "iso8608_gd_n0_m3": an.fit.as_ref().map(|f| f.gd_n0_m3),
            "iso8608_class": an.fit.as_ref().map(|f| f.class.to_string()),
            "iso8608_band_cycles_per_m": an.fit.as_ref().map(|f| [f.band_cycles_per_m.0, f.band_cycles_per_m.1]),
            "iri_m_per_km": an.iri_m_per_km,
            "notes": r.notes,
        });
        outln!("{}", serde_json::to_string_pretty(&v).expect("json"));
        return Ok(());
    }
    outln!("file: {}", a.file.display());
    outln!("road: {}", r.describe());
    outln!("length: {:.4} m", an.length_m);
    outln!("spacing: {:.6} m", an.spacing_m);
    outln!("rms: {:.6} mm (about the mean; {:.6} mm about the best-fit line)", an.rms_m * 1e3, an.rms_detrended_m * 1e3);
    match &an.fit {
        Some(f) => outln!(
            "iso8608: class {} (Gd(n0) = {:.1} x 1e-6 m^3, fitted over {:.3}..{:.3} cycles/m)",
            f.class,
            f.gd_n0_m3 * 1e6,
            f.band_cycles_per_m.0,
            f.band_cycles_per_m.1
        ),
        None => outln!("iso8608: not fitted (profile too short for the 0.011..2.83 cycles/m band)"),
    }
    match an.iri_m_per_km {
        Some(v) => outln!("iri: {v:.3} m/km (Golden Car, 80 km/h, 250 mm moving average, 11 m initialisation)"),
        None => outln!("iri: not computed (profile shorter than the 11 m initialisation)"),
    }
    if r.is_3d() {
        outln!("note: PSD, class and IRI are of the long section nearest z = 0");
    }
    for n in &r.notes {
        outln!("note: {n}");
    }
    Ok(())
}
