//! Outputs written atomically, and the no-overwrite rule: file-system helpers every stage uses.
//!
//! The command line never replaces an existing output unless `--force` is given
//! ([`set_no_clobber`]): each command checks the files it will write before it starts
//! ([`refuse_existing`]), and [`atomic_write`] checks again at the rename. The library
//! default is to overwrite (a caller of the API chose its paths). An output that exists and is
//! not a regular file (a device such as `/dev/full`, a named pipe, a directory) is never
//! replaced, `--force` or not ([`not_regular_error`]).
//!
//! A SIGINT during [`atomic_write_with`] abandons that write: the temporary file is removed, the
//! target is left as it was, and the error is [`crate::interrupt::Interrupted`] (exit code 130).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

static NO_CLOBBER: AtomicBool = AtomicBool::new(false);

/// Refuse (true) or allow (false) writes over existing files, process-wide.
pub fn set_no_clobber(on: bool) {
    NO_CLOBBER.store(on, Ordering::SeqCst);
}

/// True when existing files must not be overwritten.
pub fn no_clobber() -> bool {
    NO_CLOBBER.load(Ordering::SeqCst)
}

/// The error for an output that exists (kind `AlreadyExists`; exit code 2).
pub fn exists_error(path: &Path) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::AlreadyExists,
        format!("{} exists: pass --force to overwrite it, or choose another output", path.display()),
    )
}

/// The error for an output that exists and is not a regular file (kind `AlreadyExists`,
/// exit code 2, with or without `--force`).
pub fn not_regular_error(path: &Path) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::AlreadyExists,
        format!("{} exists and is not a regular file (a device, pipe or directory): refusing to replace it; choose another output", path.display()),
    )
}

/// May `path` be written? Refused: an existing non-regular file (always), an existing file
/// under the no-overwrite rule.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => Err(not_regular_error(path)),
        Ok(_) if no_clobber() => Err(exists_error(path)),
        _ => Ok(()),
    }
}

/// The first of `paths` that may not be written ([`check_writable`]), as an error.
pub fn refuse_existing<P: AsRef<Path>>(paths: impl IntoIterator<Item = P>) -> std::io::Result<()> {
    for p in paths {
        check_writable(p.as_ref())?;
    }
    Ok(())
}

/// Two planned outputs of one run that are the same file, as an error naming both (kind
/// `InvalidInput`, exit code 2). Paths are compared after making them absolute and removing
/// `.` and `..` lexically, with an existing parent directory resolved (symbolic links).
pub fn refuse_collisions<P: AsRef<Path>>(paths: impl IntoIterator<Item = P>) -> std::io::Result<()> {
    let mut seen: Vec<(PathBuf, PathBuf)> = Vec::new();
    for p in paths {
        let p = p.as_ref();
        let key = normalise(p);
        if let Some((first, _)) = seen.iter().find(|(_, k)| *k == key) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("two outputs of this run are the same file: {} and {}; choose distinct outputs", first.display(), p.display()),
            ));
        }
        seen.push((p.to_path_buf(), key));
    }
    Ok(())
}

/// `path` absolute, without `.` or `..`, its existing parent canonicalised.
fn normalise(path: &Path) -> PathBuf {
    use std::path::Component;
    let abs = if path.is_absolute() { path.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(path) };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    match (out.parent().and_then(|d| std::fs::canonicalize(d).ok()), out.file_name()) {
        (Some(dir), Some(name)) => dir.join(name),
        _ => out,
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, flushed and
/// synced, then renamed over the target. A reader never sees a half-written file.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    atomic_write_with(path, |f| f.write_all(bytes))
}

/// Like [`atomic_write`], with the content streamed by `fill`.
pub fn atomic_write_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    check_writable(path)?;
    let tmp = temp_path_for(path);
    // A SIGINT from here on abandons this file (and only this file) instead of killing the
    // process with the temporary file on disk.
    let mode = crate::interrupt::set_mode(crate::interrupt::Mode::Poll);
    let signals = crate::interrupt::signals();
    WRITE_STARTED_AT.with(|c| c.set(signals));
    let interrupted = || crate::interrupt::signals() != signals;
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        if interrupted() {
            return Err(crate::interrupt::Interrupted::io(format!("interrupted (Ctrl-C) while writing {}: not written", path.display())));
        }
        std::fs::rename(&tmp, path)
    })();
    let result = match result {
        Err(_) if interrupted() => Err(crate::interrupt::Interrupted::io(format!("interrupted (Ctrl-C) while writing {}: not written", path.display()))),
        r => r,
    };
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    crate::interrupt::set_mode(mode);
    if interrupted() && mode == crate::interrupt::Mode::Exit && result.is_ok() {
        // The signal came as the file was renamed: it is complete; stop now, as Exit mode would have.
        return Err(crate::interrupt::Interrupted::io(format!("interrupted (Ctrl-C) after writing {}", path.display())));
    }
    result
}

thread_local! {
    /// The SIGINT count when this thread's current atomic write began.
    static WRITE_STARTED_AT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Inside an [`atomic_write_with`] `fill`: an error once a SIGINT arrived during the write
/// (long writers call it every few thousand rows, so a Ctrl-C stops them within a second).
pub fn poll_interrupt() -> std::io::Result<()> {
    if crate::interrupt::signals() != WRITE_STARTED_AT.with(|c| c.get()) {
        Err(crate::interrupt::Interrupted::io("interrupted (Ctrl-C) while writing".into()))
    } else {
        Ok(())
    }
}

/// The temporary sibling used by [`atomic_write`]: `.NAME.tmp-PID` beside `path`.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp_name = format!(".{name}.tmp-{}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}
