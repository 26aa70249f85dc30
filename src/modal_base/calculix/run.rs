//! Running `ccx`: find the binary, run a job in its directory with a thread count, stream its
//! progress, keep the full log in `JOB.log`, and report failures with the relevant log lines.

use super::CalculixError;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The `ccx` binary: `$ROLLTYRE_CCX`, else `ccx` or `ccx_2.20` on `PATH`.
pub fn find_ccx() -> Result<PathBuf, CalculixError> {
    if let Ok(p) = std::env::var("ROLLTYRE_CCX") {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(CalculixError::NotFound) };
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in ["ccx", "ccx_2.20"] {
            let c = dir.join(name);
            if c.is_file() {
                return Ok(c);
            }
        }
    }
    Err(CalculixError::NotFound)
}

/// What one ccx run cost.
#[derive(Debug, Clone, Copy)]
pub struct RunStats {
    pub wall_s: f64,
    /// Peak resident memory of the ccx process, MB (from `getrusage`; 0 where unknown).
    pub peak_rss_mb: f64,
}

/// Lines of the ccx output worth showing as progress.
fn is_progress(line: &str) -> bool {
    let l = line.trim_start();
    l.starts_with("STEP")
        || l.starts_with("increment")
        || l.starts_with("Job finished")
        || l.contains("*ERROR")
        || l.contains("*WARNING")
        || l.starts_with("Decascading")
        || l.starts_with("Calculating the")
        || l.starts_with("Total CalculiX Time")
}

fn peak_child_rss_mb() -> f64 {
    #[cfg(unix)]
    {
        // SAFETY: getrusage writes into the zeroed struct we own.
        unsafe {
            let mut ru: libc::rusage = std::mem::zeroed();
            if libc::getrusage(libc::RUSAGE_CHILDREN, &mut ru) == 0 {
                return ru.ru_maxrss as f64 / 1024.0;
            }
        }
    }
    0.0
}

/// Run `ccx -i JOB` for `JOB.inp` (`job` may name the .inp or the stem), with `threads`
/// OpenMP/solver threads. `progress` receives the progress lines. The full output goes to
/// `JOB.log`. Fails when ccx exits non-zero, prints `*ERROR`, or leaves no `.frd` (or `.mas`
/// for a matrix-storage job).
pub fn run_ccx(job: &Path, threads: usize, mut progress: impl FnMut(&str)) -> Result<RunStats, CalculixError> {
    let stem = super::deck::job_stem(job);
    let inp = super::deck::with_suffix(&stem, ".inp");
    if !inp.is_file() {
        return Err(CalculixError::File { path: inp, message: "no such input deck".into() });
    }
    let ccx = find_ccx()?;
    let dir = stem.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    let name = stem.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let deck = std::fs::read_to_string(&inp).map_err(|source| CalculixError::Io { path: inp.clone(), source })?;
    let matrix_job = deck.contains("SOLVER=MATRIXSTORAGE");
    let log_path = super::deck::with_suffix(&stem, ".log");
    let mut log = std::fs::File::create(&log_path).map_err(|source| CalculixError::Io { path: log_path.clone(), source })?;
    let t0 = Instant::now();
    let threads = threads.max(1).to_string();
    let mut child = Command::new(&ccx)
        .arg("-i")
        .arg(&name)
        .current_dir(&dir)
        .env("OMP_NUM_THREADS", &threads)
        .env("CCX_NPROC_STIFFNESS", &threads)
        .env("CCX_NPROC_EQUATION_SOLVER", &threads)
        .env("CCX_NPROC_RESULTS", &threads)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|source| CalculixError::Io { path: ccx.clone(), source })?;
    let stderr = child.stderr.take().expect("piped stderr");
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        for l in BufReader::new(stderr).lines().map_while(Result::ok) {
            s.push_str(&l);
            s.push('\n');
        }
        s
    });
    let mut errors: Vec<String> = Vec::new();
    let mut tail: std::collections::VecDeque<String> = std::collections::VecDeque::new();
    let mut after_error = 0usize;
    let stdout = child.stdout.take().expect("piped stdout");
    for line in BufReader::new(stdout).lines().map_while(Result::ok) {
        let _ = writeln!(log, "{line}");
        if line.contains("*ERROR") {
            errors.push(line.trim().to_string());
            after_error = 3;
        } else if after_error > 0 && !line.trim().is_empty() {
            errors.push(line.trim().to_string());
            after_error -= 1;
        }
        if is_progress(&line) {
            progress(line.trim());
        }
        tail.push_back(line);
        if tail.len() > 8 {
            tail.pop_front();
        }
    }
    let status = child.wait().map_err(|source| CalculixError::Io { path: ccx.clone(), source })?;
    let err_text = err_thread.join().unwrap_or_default();
    let _ = log.write_all(err_text.as_bytes());
    let stats = RunStats { wall_s: t0.elapsed().as_secs_f64(), peak_rss_mb: peak_child_rss_mb() };
    let out_ok = if matrix_job {
        super::deck::with_suffix(&stem, ".mas").is_file()
    } else {
        super::deck::with_suffix(&stem, ".frd").is_file()
    };
    // ccx exits with 201 after a matrix-storage step (it stops on purpose).
    let status_ok = status.success() || (matrix_job && status.code() == Some(201));
    if !errors.is_empty() || !status_ok || !out_ok {
        let mut msg = String::new();
        if !errors.is_empty() {
            msg.push_str(&errors.iter().take(8).cloned().collect::<Vec<_>>().join(" | "));
        } else {
            let t: Vec<String> = tail.iter().map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
            msg.push_str(&format!("exit status {status}; last lines: {}", t.join(" | ")));
            if !err_text.trim().is_empty() {
                msg.push_str(&format!("; stderr: {}", err_text.trim().lines().take(3).collect::<Vec<_>>().join(" | ")));
            }
        }
        msg.push_str(&format!(" (full log: {})", log_path.display()));
        return Err(CalculixError::Failed { job: inp.display().to_string(), message: msg });
    }
    Ok(stats)
}
