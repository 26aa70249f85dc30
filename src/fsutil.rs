//! File-system helpers shared by every stage: atomic writes, and the no-overwrite rule.
//!
//! The command line never replaces an existing output unless `--force` is given
//! ([`set_no_clobber`]): each command checks the files it will write before it starts
//! ([`refuse_existing`]), and [`atomic_write`] checks again at the rename. The library
//! default is to overwrite (a caller of the API chose its paths).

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

/// Under the no-overwrite rule, the first of `paths` that exists, as an error.
pub fn refuse_existing<P: AsRef<Path>>(paths: impl IntoIterator<Item = P>) -> std::io::Result<()> {
    if !no_clobber() {
        return Ok(());
    }
    for p in paths {
        if p.as_ref().exists() {
            return Err(exists_error(p.as_ref()));
        }
    }
    Ok(())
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
    if no_clobber() && path.exists() {
        return Err(exists_error(path));
    }
    let tmp = temp_path_for(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
