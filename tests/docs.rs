//! The documentation cannot drift: every shell block (```sh) of `README.md` and `docs/*.md` is
//! run by this test, in order, each file in a fresh directory, with the `rolltyre` of this
//! build first on `PATH`. A block fails the test when it exits non-zero.
//!
//! - The docs show a newcomer's `cargo run --release -- ARGS`; here that is `rolltyre ARGS`
//!   (the same program, already built).
//! - Relative paths to the project's own files (`roads/`, `foxglove/`) resolve: the run
//!   directory links them from the checkout; `$SHARED` is the shared folder of third-party
//!   files beside the checkout.
//! - A comment line right before a block adjusts it, and says why:
//!   `<!-- doc-test: replace "A" with "B" (why) -->` runs it with A replaced by B (a smaller
//!   mesh, fewer modes, a shorter run: the same commands on small inputs), and
//!   `<!-- doc-test: skip (why) -->` does not run it (kept for what no test machine can do,
//!   such as a nightly toolchain, and for the test command itself).

use crate::util::{self, TempDir};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A bound on one block, so that a hang fails instead of stalling the suite (not a timing
/// assertion: a block takes seconds).
const BLOCK_LIMIT: Duration = Duration::from_secs(900);

#[derive(Debug)]
struct Block {
    line: usize,
    script: String,
    skip: Option<String>,
}

/// The shell blocks of a Markdown text with their adjustments applied.
fn shell_blocks(path: &Path, text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim_start();
        if let Some(info) = l.strip_prefix("```") {
            let info = info.trim().to_string();
            let start = i;
            let mut body = Vec::new();
            i += 1;
            while i < lines.len() && !lines[i].trim_start().starts_with("```") {
                body.push(lines[i]);
                i += 1;
            }
            if matches!(info.as_str(), "sh" | "bash" | "shell") {
                let mut script = body.join("\n");
                let mut skip = None;
                // The comment lines right above the fence.
                let mut k = start;
                while k > 0 && lines[k - 1].trim_start().starts_with("<!-- doc-test:") {
                    k -= 1;
                }
                for c in &lines[k..start] {
                    let c = c.trim().trim_start_matches("<!-- doc-test:").trim_end_matches("-->").trim();
                    if let Some(why) = c.strip_prefix("skip") {
                        assert!(!why.trim().is_empty(), "{}:{}: a skipped block must say why", path.display(), start + 1);
                        skip = Some(why.trim().to_string());
                    } else if let Some(rest) = c.strip_prefix("replace") {
                        let (a, b) = parse_replace(rest).unwrap_or_else(|| panic!("{}:{}: expected replace \"A\" with \"B\" (why): {c}", path.display(), start + 1));
                        assert!(script.contains(&a), "{}:{}: the block has no '{a}' to replace", path.display(), start + 1);
                        script = script.replace(&a, &b);
                    } else {
                        panic!("{}:{}: unknown doc-test comment: {c}", path.display(), start + 1);
                    }
                }
                script = script.replace("cargo run --release -- ", "rolltyre ");
                blocks.push(Block { line: start + 1, script, skip });
            }
        }
        i += 1;
    }
    blocks
}

/// `"A" with "B" (why)` → (A, B).
fn parse_replace(s: &str) -> Option<(String, String)> {
    let quoted = |s: &str| -> Option<(String, usize)> {
        let s0 = s.find('"')?;
        let e = s[s0 + 1..].find('"')? + s0 + 1;
        Some((s[s0 + 1..e].to_string(), e + 1))
    };
    let (a, n) = quoted(s)?;
    let rest = s[n..].trim_start().strip_prefix("with")?;
    let (b, _) = quoted(rest)?;
    Some((a, b))
}

fn run_block(dir: &Path, bin: &Path, b: &Block) -> Result<(), String> {
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let mut child = Command::new("bash")
        .args(["-e", "-o", "pipefail", "-c", &b.script])
        .current_dir(dir)
        .env("PATH", path)
        .env("SHARED", root_shared())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("bash: {e}"))?;
    // Drain the pipes while waiting, so that a chatty block cannot block on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut so, &mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut se, &mut s);
        s
    });
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if t0.elapsed() > BLOCK_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("still running after {} s: killed", BLOCK_LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let (out, err) = (t_out.join().unwrap(), t_err.join().unwrap());
    if status.success() {
        Ok(())
    } else {
        Err(format!("{status}\n--- stdout (last 40 lines)\n{}\n--- stderr (last 40 lines)\n{}", tail(&out, 40), tail(&err, 40)))
    }
}

/// `../shared` beside the checkout, as `$SHARED` in a block (third-party files the project
/// reads but does not ship).
fn root_shared() -> PathBuf {
    util::shared_dir().canonicalize().unwrap_or_else(|_| util::shared_dir())
}

fn tail(s: &str, n: usize) -> String {
    let l: Vec<&str> = s.lines().collect();
    l[l.len().saturating_sub(n)..].join("\n")
}

/// Runs one Markdown file's blocks in order in a fresh directory; returns the failures.
fn run_file(md: &Path, root: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(md).unwrap();
    let blocks = shell_blocks(md, &text);
    if blocks.is_empty() {
        return Vec::new();
    }
    let name = md.file_stem().unwrap().to_string_lossy().into_owned();
    let d = TempDir::new(&format!("docs-{name}"));
    for link in ["roads", "foxglove"] {
        std::os::unix::fs::symlink(root.join(link), d.join(link)).unwrap();
    }
    let bin = d.join(".bin");
    std::fs::create_dir_all(&bin).unwrap();
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_rolltyre"), bin.join("rolltyre")).unwrap();
    let mut failures = Vec::new();
    for b in &blocks {
        let at = format!("{}:{}", md.strip_prefix(root).unwrap_or(md).display(), b.line);
        if let Some(why) = &b.skip {
            eprintln!("doc-test {at}: skipped ({why})");
            continue;
        }
        let t0 = Instant::now();
        match run_block(d.path(), &bin, b) {
            Ok(()) => eprintln!("doc-test {at}: ok ({:.1} s)", t0.elapsed().as_secs_f64()),
            Err(e) => failures.push(format!("{at}: the block\n{}\nfailed: {e}", b.script)),
        }
    }
    failures
}

fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[cfg(unix)]
#[test]
fn every_shell_block_in_the_readme_and_docs_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf();
    let files = markdown_files(&root);
    // Two files at a time (the machine has two cores); each file's blocks in order.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(md) = files.get(k) else { break };
                let f = run_file(md, &root);
                failures.lock().unwrap().extend(f);
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    assert!(failures.is_empty(), "{} documented block(s) failed:\n\n{}", failures.len(), failures.join("\n\n"));
}

#[test]
fn doc_test_comments_are_parsed() {
    let md = "text\n<!-- doc-test: replace \"--modes 300\" with \"--modes 8\" (small) -->\n```sh\nrolltyre fe torus --modes 300\ncargo run --release -- simulate\n```\n<!-- doc-test: skip (nightly only) -->\n```sh\ncargo +nightly fuzz\n```\n```toml\nx = 1\n```\n";
    let b = shell_blocks(Path::new("t.md"), md);
    assert_eq!(b.len(), 2, "{b:?}");
    assert_eq!(b[0].script, "rolltyre fe torus --modes 8\nrolltyre simulate");
    assert_eq!(b[0].line, 3);
    assert!(b[0].skip.is_none());
    assert_eq!(b[1].skip.as_deref(), Some("(nightly only)"));
}
