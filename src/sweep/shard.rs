//! Which runs of a sweep this process does: `--shard I/N`, or the index a scheduler gives an
//! array task in its environment. Run k (in the sweep's fixed order) belongs to shard
//! `k mod N`, so the shards are disjoint and their union is the whole sweep.

/// One shard of N.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shard {
    /// 0 ≤ index < count.
    pub index: usize,
    pub count: usize,
    /// Where it came from, for messages: `--shard`, `SLURM_ARRAY_TASK_ID`, …
    pub source: String,
}

/// The scheduler variables read when `--shard` is absent, in this order.
pub const SCHEDULER_VARIABLES: &[&str] = &["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"];

impl Shard {
    /// Parse `I/N` (0 ≤ I < N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = |why: &str| format!("--shard '{s}': {why} (expected I/N with 0 ≤ I < N, e.g. 0/8)");
        let (i, n) = s.split_once('/').ok_or_else(|| bad("no '/'"))?;
        let index: usize = i.trim().parse().map_err(|_| bad("I is not a whole number ≥ 0"))?;
        let count: usize = n.trim().parse().map_err(|_| bad("N is not a whole number ≥ 1"))?;
        Shard::new(index, count, "--shard").map_err(|e| bad(&e))
    }

    fn new(index: usize, count: usize, source: &str) -> Result<Shard, String> {
        if count == 0 {
            return Err("the shard count must be ≥ 1".into());
        }
        if index >= count {
            return Err(format!("index {index} is not below the count {count}"));
        }
        Ok(Shard { index, count, source: source.to_string() })
    }

    /// The shard an array task's environment gives (`get` reads a variable), if any:
    /// - Slurm job arrays: `SLURM_ARRAY_TASK_ID` minus `SLURM_ARRAY_TASK_MIN` (divided by
    ///   `SLURM_ARRAY_TASK_STEP` when set), of `SLURM_ARRAY_TASK_COUNT`;
    /// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX`, of `count` (the Job's completions:
    ///   Kubernetes does not put it in the environment);
    /// - AWS Batch array jobs: `AWS_BATCH_JOB_ARRAY_INDEX` of `AWS_BATCH_JOB_ARRAY_SIZE`.
    ///
    /// `count` (`--shard-count`) overrides the count a scheduler gives.
    pub fn from_env(get: impl Fn(&str) -> Option<String>, count: Option<usize>) -> Result<Option<Shard>, String> {
        let num = |name: &str| -> Result<Option<usize>, String> {
            match get(name) {
                None => Ok(None),
                Some(v) => v.trim().parse::<usize>().map(Some).map_err(|_| format!("{name}='{v}' is not a whole number ≥ 0")),
            }
        };
        let need_count = |name: &str, given: Option<usize>| -> Result<usize, String> {
            count.or(given).ok_or_else(|| format!("{name} is set but the number of tasks is not: give it with --shard-count N"))
        };
        let named = |name: &str, r: Result<Shard, String>| r.map(Some).map_err(|e| format!("{name}: {e}"));
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            if id < min || (id - min) % step != 0 {
                return Err(format!("SLURM_ARRAY_TASK_ID={id} is not on the array SLURM_ARRAY_TASK_MIN={min}, step {step}"));
            }
            let n = need_count("SLURM_ARRAY_TASK_ID", num("SLURM_ARRAY_TASK_COUNT")?)?;
            return named("SLURM_ARRAY_TASK_ID", Shard::new((id - min) / step, n, "SLURM_ARRAY_TASK_ID"));
        }
        if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            let n = need_count("JOB_COMPLETION_INDEX", None)?;
            return named("JOB_COMPLETION_INDEX", Shard::new(i, n, "JOB_COMPLETION_INDEX"));
        }
        if let Some(i) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
            let n = need_count("AWS_BATCH_JOB_ARRAY_INDEX", num("AWS_BATCH_JOB_ARRAY_SIZE")?)?;
            return named("AWS_BATCH_JOB_ARRAY_INDEX", Shard::new(i, n, "AWS_BATCH_JOB_ARRAY_INDEX"));
        }
        if count.is_some() {
            return Err(format!("--shard-count is given but no shard index: use --shard I/N, or run as an array task ({})", SCHEDULER_VARIABLES.join(", ")));
        }
        Ok(None)
    }

    /// True when run `k` belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn shards_parse_and_partition_the_runs() {
        let s = Shard::parse("2/5").unwrap();
        assert_eq!((s.index, s.count), (2, 5));
        for bad in ["", "1", "5/5", "a/3", "1/0", "-1/3", "1/b", "1/2/3"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.starts_with("--shard"), "{bad}: {e}");
        }
        // Every run in exactly one shard.
        let n = 4;
        for k in 0..23 {
            let owners: Vec<usize> = (0..n).filter(|&i| Shard::parse(&format!("{i}/{n}")).unwrap().owns(k)).collect();
            assert_eq!(owners, vec![k % n], "run {k}");
        }
    }

    #[test]
    fn scheduler_variables_give_the_shard() {
        let s = Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "7"), ("SLURM_ARRAY_TASK_MIN", "5"), ("SLURM_ARRAY_TASK_COUNT", "4")]), None).unwrap().unwrap();
        assert_eq!((s.index, s.count, s.source.as_str()), (2, 4, "SLURM_ARRAY_TASK_ID"));
        // --array=0-12:4 → ids 0, 4, 8, 12: four tasks.
        let s = Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "8"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_STEP", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")]), None)
            .unwrap()
            .unwrap();
        assert_eq!((s.index, s.count), (2, 4));
        let s = Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "3")]), Some(8)).unwrap().unwrap();
        assert_eq!((s.index, s.count), (3, 8));
        let s = Shard::from_env(env(&[("AWS_BATCH_JOB_ARRAY_INDEX", "0"), ("AWS_BATCH_JOB_ARRAY_SIZE", "2")]), None).unwrap().unwrap();
        assert_eq!((s.index, s.count), (0, 2));
        assert_eq!(Shard::from_env(env(&[]), None).unwrap(), None);
        // Errors name the variable.
        for (pairs, count, word) in [
            (vec![("JOB_COMPLETION_INDEX", "3")], None, "--shard-count"),
            (vec![("JOB_COMPLETION_INDEX", "x")], Some(4), "JOB_COMPLETION_INDEX='x'"),
            (vec![("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_COUNT", "4")], None, "SLURM_ARRAY_TASK_ID"),
            (vec![("AWS_BATCH_JOB_ARRAY_INDEX", "2"), ("AWS_BATCH_JOB_ARRAY_SIZE", "2")], None, "AWS_BATCH_JOB_ARRAY_INDEX"),
            (vec![], Some(3), "--shard-count"),
        ] {
            let e = Shard::from_env(env(&pairs), count).unwrap_err();
            assert!(e.contains(word) && !e.contains('\n'), "{pairs:?}: {e}");
        }
    }
}
