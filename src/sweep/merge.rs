//! `rolltyre sweep merge DIR...`: the tables of a sweep whose runs were done by several
//! processes (shards, array tasks, retries), from the `run.json` each run left in its folder.

use super::record::{plan_sweep_outputs, RunRecord, Status, RECORD_FILE};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The merged runs, in the sweep's order, and what the merge noticed.
pub struct Merged {
    pub records: Vec<RunRecord>,
    /// Runs that did not finish (`interrupted`, `failed`).
    pub unfinished: Vec<String>,
}

/// Collect the run records under `dirs` (each `DIR/RUN/run.json`). Every run of the plan
/// must be there exactly once (a run found twice must have the same row), all of one plan.
pub fn collect(dirs: &[PathBuf]) -> Result<Merged, String> {
    let mut found: BTreeMap<usize, (PathBuf, RunRecord)> = BTreeMap::new();
    let mut plan: Option<(PathBuf, String, usize)> = None;
    for dir in dirs {
        let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut subdirs: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.join(RECORD_FILE).is_file()).collect();
        subdirs.sort();
        for sub in subdirs {
            let rec = RunRecord::read(&sub)?.expect("the record exists");
            let path = sub.join(RECORD_FILE);
            match &plan {
                None => plan = Some((path.clone(), rec.plan.clone(), rec.runs)),
                Some((first, id, runs)) => {
                    if *id != rec.plan || *runs != rec.runs {
                        return Err(format!(
                            "{} belongs to another sweep than {} (plan {} of {} runs vs {} of {}): merge the folders of one sweep command",
                            path.display(),
                            first.display(),
                            rec.plan,
                            rec.runs,
                            id,
                            runs
                        ));
                    }
                }
            }
            if let Some((other, prev)) = found.get(&rec.index) {
                if prev.row != rec.row || prev.run != rec.run {
                    return Err(format!("run {} is in both {} and {} with different results", rec.run, other.display(), path.display()));
                }
                continue;
            }
            found.insert(rec.index, (path, rec));
        }
    }
    let Some((_, _, runs)) = plan else {
        return Err(format!("no sweep runs ({RECORD_FILE}) under {}", dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", ")));
    };
    let missing: Vec<String> = (0..runs).filter(|k| !found.contains_key(k)).map(|k| k.to_string()).collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(20).map(String::as_str).collect();
        return Err(format!(
            "{} of {runs} runs missing (index {}{}): their shards have not finished, or ran elsewhere",
            missing.len(),
            shown.join(", "),
            if missing.len() > shown.len() { ", …" } else { "" }
        ));
    }
    let records: Vec<RunRecord> = found.into_values().map(|(_, r)| r).collect();
    let unfinished = records.iter().filter(|r| r.status != Status::Ok).map(|r| r.run.clone()).collect();
    Ok(Merged { records, unfinished })
}

/// Merge `dirs` into `out` (`sweep.csv`, `sweep.json`, `sweep.png`).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, crate::Error> {
    let merged = collect(dirs).map_err(crate::Error::Usage)?;
    crate::files::atomic::refuse_existing(plan_sweep_outputs(out)).map_err(|e| crate::Error::Usage(e.to_string()))?;
    std::fs::create_dir_all(out).map_err(crate::output::OutputError::io(out))?;
    super::record::write_tables(out, &merged.records)?;
    super::record::plot_sweep(out, &merged.records)?;
    Ok(merged)
}
