//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh temporary directory for one test, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("rolltyre-test-{}-{}", name, std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
    pub fn join(&self, s: &str) -> PathBuf {
        self.0.join(s)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The scheduler variables `rolltyre sweep` reads for its shard (array jobs).
pub const SCHEDULER_VARS: &[&str] = &[
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
];

/// The `rolltyre` binary built for these tests, without the scheduler variables (so that
/// tests run inside an array job do not shard their sweeps).
pub fn rolltyre() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rolltyre"));
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    c
}

/// Run the binary; returns (exit code, stdout, stderr).
pub fn run(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = rolltyre().args(args).current_dir(dir).output().expect("run rolltyre");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `../shared` beside the checkout (the project's third-party reference data).
pub fn shared_dir() -> PathBuf {
    // $ROLLTYRE_SHARED for a checkout that does not sit beside shared/ (a git worktree).
    if let Some(p) = std::env::var_os("ROLLTYRE_SHARED") {
        return PathBuf::from(p);
    }
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let beside = manifest.join("..").join("shared");
    if beside.is_dir() {
        return beside;
    }
    // A clone made elsewhere (a temporary CI checkout, `git clone . /tmp/x/ci`): shared/ beside
    // the local repository it was cloned from.
    if let Ok(out) = Command::new("git").arg("-C").arg(manifest).args(["config", "--get", "remote.origin.url"]).output() {
        let url = String::from_utf8_lossy(&out.stdout).trim().to_string();
        let origin = Path::new(&url);
        if origin.is_absolute() && origin.join("..").join("shared").is_dir() {
            return origin.join("..").join("shared");
        }
    }
    beside
}

/// True under CI, where no test may skip for a missing tool or file.
pub fn under_ci() -> bool {
    std::env::var("CI").map(|v| v == "true" || v == "1").unwrap_or(false)
}

/// A Python interpreter that can import `module`: `$ROLLTYRE_PYTHON`, then the project's
/// `.venv` (created by the README's test command), then `python3`.
pub fn python_with(module: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Ok(p) = std::env::var("ROLLTYRE_PYTHON") {
        candidates.push(PathBuf::from(p));
    }
    candidates.push(root.join(".venv/bin/python"));
    candidates.push(PathBuf::from("python3"));
    candidates.into_iter().find(|py| {
        Command::new(py)
            .args(["-c", &format!("import {module}")])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    })
}

/// Run `rolltyre ARGS` in `dir` with the test hook `ROLLTYRE_TEST_SIGINT_AT_STEP=step`: the
/// program raises SIGINT on itself once its time loop has passed that step, through the real
/// handler, so the signal always arrives while the loop runs, however fast or loaded the machine
/// is. Returns its output (stdout and stderr captured).
pub fn interrupt_at_step(args: &[&str], dir: &Path, step: usize) -> std::process::Output {
    rolltyre().args(args).current_dir(dir).env("ROLLTYRE_TEST_SIGINT_AT_STEP", step.to_string()).output().expect("run rolltyre")
}

/// The outcome of a bounded run: exit code (None if killed at the bound), stdout, stderr.
pub struct Bounded {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Run `cmd` (already given its arguments, directory and environment) and wait at most
/// `bound`: a guard against a hang, not a timing assertion (the bound is generous). A run
/// still going at the bound is killed and reported with `code: None`.
pub fn run_bounded(mut cmd: Command, bound: std::time::Duration) -> Bounded {
    use std::io::Read;
    let mut child = cmd
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn rolltyre");
    // Drain stderr (and stdout when piped) on threads so a chatty child cannot block.
    let mut err = child.stderr.take().unwrap();
    let err_t = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let out_t = child.stdout.take().map(|mut o| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = o.read_to_string(&mut s);
            s
        })
    });
    let t0 = std::time::Instant::now();
    let code = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s.code().unwrap_or(-1));
        }
        if t0.elapsed() > bound {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    Bounded { code, stdout: out_t.map(|t| t.join().unwrap()).unwrap_or_default(), stderr: err_t.join().unwrap() }
}

/// Every path under `dir`, relative, sorted (to show that a refused run left nothing behind).
pub fn listing(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<PathBuf>) {
        if let Ok(rd) = std::fs::read_dir(d) {
            for e in rd.flatten() {
                let p = e.path();
                out.push(p.strip_prefix(root).unwrap().to_path_buf());
                if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                    walk(root, &p, out);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// The default scenario with `key=value` overrides, prepared (panics on a bad override: tests).
pub fn default_sim(sets: &[&str]) -> rolltyre::contact::simulate::Simulation {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    rolltyre::contact::simulate::Simulation::prepare(rolltyre::scenario::Scenario::default_with(&sets).unwrap()).unwrap()
}

/// The hub records of a prepared run (panics on a failed run: tests).
pub fn records(s: &rolltyre::contact::simulate::Simulation) -> Vec<rolltyre::contact::simulate::HubRecord> {
    s.run(None, |_| {}).unwrap().records
}
