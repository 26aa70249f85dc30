//! Sweeps over speeds × roads, split over processes and machines: many runs of the whole
//! pipeline (scenario ► … ► contact ► output), one per case, and the tables over them.
//!
//! A sweep is a fixed, ordered list of runs (roads outer, speeds inner); run k belongs to
//! shard `k mod N` ([`Shard`]: `--shard I/N` or a scheduler's array index). Each run leaves its
//! files and a record ([`RunRecord`], `run.json`, written last) in its own folder, so that
//! shards can share one output directory, a retry can skip what is complete, and
//! [`merge`] builds the sweep's tables from any set of folders: byte for byte the tables one
//! process writes for the whole sweep.

mod cases;
mod merge;
mod record;
mod schedule;
mod shard;

pub use cases::{cases, road_label, Case};
pub use merge::{collect, merge, Merged};
pub use record::{plan_id, plan_sweep_outputs, plot_sweep, write_tables, RunRecord, Status, HEADER, RECORD_FILE};
pub use schedule::{cost_key, costliest_first, run_in_order};
pub use shard::{Shard, SCHEDULER_VARIABLES};
