//! Files, across every stage: how inputs are read and outputs written, whichever stage reads
//! or writes them. Nothing here knows about tyres; the stages call it at their edges.
//!
//! * [`limits`]: input readers within limits (file size from the metadata before reading,
//!   line length, UTF-8), so that absurd inputs are refused before anything is allocated.
//! * [`atomic`]: outputs written atomically (temporary sibling, synced, renamed) and the
//!   no-overwrite rule of the command line (`--force`).
//! * [`npz`]: NPZ archives of `.npy` arrays, the format of modal bases (`.npz`) and of
//!   `response.npz`, read and written as numpy does.
//! * [`fuzz_entries`]: one byte entry point per input reader, for the fuzz targets and the
//!   saved corpus they replay in the tests.

pub mod atomic;
pub mod fuzz_entries;
pub mod limits;
pub mod npz;
