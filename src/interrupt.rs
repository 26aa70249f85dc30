//! Ctrl-C (SIGINT) for every command: stop within a second, keep what is finished or write
//! nothing, exit code 130.
//!
//! The handler is installed first thing in `main` (it also overrides an inherited "ignore",
//! as a non-interactive shell gives its background jobs). It acts by [`Mode`]:
//!
//! * [`Mode::Exit`] (the default): nothing half-done is worth keeping — the command is
//!   computing (an eigen-solve, a frequency sweep, a Campbell diagram, building a model) and
//!   every output it finished is already renamed into place. The handler prints one line and
//!   ends the process at once (`_exit(130)`, async-signal-safe), even inside a long solver call.
//! * [`Mode::Poll`]: the work keeps partial results worth writing (the simulate / sweep time
//!   loop) or a file is being written ([`crate::files::atomic::atomic_write_with`] switches to it for
//!   its duration). The handler only counts the signal; the work polls [`signals`] or
//!   [`requested`] at fixed points and stops there. An atomic write that sees a signal arrive
//!   during it removes its temporary file and fails with [`Interrupted`], so no file is left
//!   half-written and no temporary file is left behind.
//!
//! Tests must not depend on timing, so [`checkpoint`] marks fixed points of the work: with
//! `ROLLTYRE_TEST_SIGINT_AT_POINT=LABEL:N` in the environment, the N-th time the work reaches
//! checkpoint `LABEL` the process sends SIGINT to itself, through the real handler.

use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};
use std::sync::OnceLock;

/// What the handler does with a SIGINT.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Print one line and exit 130 at once (nothing unfinished is worth keeping).
    Exit,
    /// Count the signal; the work polls and stops at its next fixed point.
    Poll,
}

static MODE: AtomicU8 = AtomicU8::new(0);
static SIGNALS: AtomicUsize = AtomicUsize::new(0);

/// Set by the first SIGINT: the flag the time loop polls (`Simulation::run_partial`).
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The error of work stopped by Ctrl-C (exit code 130).
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

impl Interrupted {
    /// As an `std::io::Error` (for writers), recognised by [`crate::Error::exit_code`].
    pub fn io(what: String) -> std::io::Error {
        std::io::Error::other(Interrupted(what))
    }
}

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    SIGNALS.fetch_add(1, Ordering::SeqCst);
    INTERRUPTED.store(true, Ordering::SeqCst);
    if MODE.load(Ordering::SeqCst) == 0 {
        const MSG: &[u8] = b"rolltyre: interrupted (Ctrl-C); outputs not yet finished were not written\n";
        // SAFETY: write(2) and _exit(2) are async-signal-safe; MSG is a valid buffer.
        unsafe {
            libc::write(2, MSG.as_ptr() as *const libc::c_void, MSG.len());
            libc::_exit(130);
        }
    }
}

/// Install the SIGINT handler (idempotent). Called by the command line before any work.
pub fn install() {
    #[cfg(unix)]
    // SAFETY: the handler only touches atomics and calls async-signal-safe functions.
    unsafe {
        libc::signal(libc::SIGINT, on_sigint as *const () as libc::sighandler_t);
    }
}

/// Set the handler's mode; returns the previous one.
pub fn set_mode(m: Mode) -> Mode {
    let old = MODE.swap(if m == Mode::Poll { 1 } else { 0 }, Ordering::SeqCst);
    if old == 1 {
        Mode::Poll
    } else {
        Mode::Exit
    }
}

/// Number of SIGINTs received so far (in [`Mode::Poll`], the work compares it with the count
/// at its start).
pub fn signals() -> usize {
    SIGNALS.load(Ordering::SeqCst)
}

/// True once any SIGINT has been received.
pub fn requested() -> bool {
    signals() > 0
}

/// The test hook `ROLLTYRE_TEST_SIGINT_AT_POINT=LABEL:N`, parsed once.
fn test_hook() -> Option<&'static (String, usize)> {
    static HOOK: OnceLock<Option<(String, usize)>> = OnceLock::new();
    HOOK.get_or_init(|| {
        let v = std::env::var("ROLLTYRE_TEST_SIGINT_AT_POINT").ok()?;
        let (label, n) = v.rsplit_once(':')?;
        Some((label.to_string(), n.trim().parse().ok()?))
    })
    .as_ref()
}

/// A fixed point of the work named `label`. Under the test hook, the N-th call with that
/// label sends SIGINT to this process (the real handler then acts as for a Ctrl-C).
pub fn checkpoint(label: &str) {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    if let Some((l, n)) = test_hook() {
        if l == label && COUNT.fetch_add(1, Ordering::SeqCst) + 1 == *n {
            #[cfg(unix)]
            // SAFETY: raise(3) on this process with a signal whose handler is installed.
            unsafe {
                libc::raise(libc::SIGINT);
            }
        }
    }
}
