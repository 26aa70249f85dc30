//! Command-line interface, the outermost layer over the pipeline (scenario ► modal_base ►
//! rotation ► frequency ► contact ► output): one subcommand per job, a thin
//! `main() -> ExitCode` over `run() -> Result`.
//!
//! Raw arguments are validated into typed values before any work; the error chain is printed
//! once, on one line, and mapped to the documented exit codes (see [`crate::Error::exit_code`]).
//!
//! Command output goes through `outln!` / `out!`: a write to standard output that fails (a
//! full disk behind `> file`, `/dev/full`) is kept and reported once at the end, exit code 1,
//! instead of the panic of `println!`. A closed pipe still ends the process quietly (SIGPIPE).

/// `println!` for command output (see the module docs).
macro_rules! outln {
    () => { $crate::cli::stdout_write(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::cli::stdout_write(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` for command output (see the module docs).
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::stdout_write(format_args!($($arg)*)) };
}

mod campbell;
mod common;
mod dispersion;
mod fe;
mod frf;
mod green;
mod modes;
mod progress;
mod road;
mod simulate;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std::sync::Mutex;

/// The first failed write to standard output, if any.
static STDOUT_ERROR: Mutex<Option<std::io::Error>> = Mutex::new(None);

/// Write command output; a failure is remembered (the first one) instead of panicking.
#[doc(hidden)]
pub fn stdout_write(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        let mut slot = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    }
}

/// Flush standard output; the first write error of the run, if any.
fn stdout_result() -> Result<(), std::io::Error> {
    use std::io::Write;
    let flushed = std::io::stdout().lock().flush();
    let mut slot = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    match slot.take() {
        Some(e) => Err(e),
        None => flushed,
    }
}

pub use common::{parse_range, resolve_model};

/// Rolling tyres on rough roads: FE modes → rotating modal model → contact in time.
#[derive(Debug, Parser)]
#[command(
    name = "rolltyre",
    version,
    about,
    long_about = None,
    propagate_version = true,
    after_help = "Examples:\n  rolltyre modes ring-fe-foundation\n  rolltyre campbell ring-fe-foundation --speed-kmh 0:200:21 --plot campbell.png\n  rolltyre campbell ring-fe --damping none --formulation paper\n\nExit codes: 0 ok, 1 computation failed, 2 bad input (or an existing output without --force), 130 interrupted."
)]
pub struct Cli {
    /// Overwrite existing output files (without it, a command that would replace an
    /// existing output refuses before it starts, exit code 2).
    #[arg(long, global = true)]
    pub force: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the modes of a model: frequency, circumferential wave number n, type, and the
    /// rotation operators' diagnostics.
    Modes(modes::ModesArgs),
    /// Natural frequencies of the rolling tyre against speed (Campbell diagram), each branch
    /// labelled by n and forward/backward travelling.
    Campbell(campbell::CampbellArgs),
    /// Roll a tyre over a road in the time domain: hub forces and moments, contact, response.
    Simulate(simulate::SimulateArgs),
    /// Run one scenario over speeds × roads in parallel: a folder per run and one summary
    /// table (`sweep.csv`) and plot.
    Sweep(sweep::SweepArgs),
    /// Scenario files: print the documented default.
    Scenario(simulate::ScenarioArgs),
    /// Receptance H(ω, Ω) of the rolling tyre: sweeps, or level against circumferential
    /// position at chosen frequencies (paper Figs. 5–6).
    Frf(frf::FrfArgs),
    /// Dispersion map: level over (wave number, frequency) upstream and downstream of the
    /// contact point, with the Kim–Bolton shift (paper Fig. 4).
    Dispersion(dispersion::DispersionArgs),
    /// Discrete Green's functions of the contact patch (first-order hold), as NPZ.
    Green(green::GreenArgs),
    /// 3D tyres from CalculiX: generate decks, run ccx, import the modal base, admittance.
    #[command(subcommand)]
    Fe(fe::FeCommand),
    /// Road profiles and surfaces: generate, sample, analyse.
    #[command(subcommand)]
    Road(road::RoadCommand),
}

/// Run the program with the process's arguments; prints errors and returns the exit code.
pub fn main() -> ExitCode {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is always valid.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    crate::files::atomic::set_no_clobber(!cli.force);
    crate::interrupt::install();
    let result = run(cli).and_then(|()| stdout_result().map_err(crate::Error::Stdout));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = stdout_result();
            eprintln!("rolltyre: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Dispatch a parsed command.
pub fn run(cli: Cli) -> Result<(), crate::Error> {
    match cli.command {
        Command::Modes(a) => modes::run(a),
        Command::Campbell(a) => campbell::run(a),
        Command::Frf(a) => frf::run(a),
        Command::Dispersion(a) => dispersion::run(a),
        Command::Green(a) => green::run(a),
        Command::Road(c) => road::run(c),
        Command::Fe(c) => fe::run(c),
        Command::Simulate(a) => simulate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Scenario(a) => simulate::run_scenario(a),
    }
}
