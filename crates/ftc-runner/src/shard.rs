//! Slices of a campaign for a batch scheduler: slice `K` of `N` holds the runs whose index
//! `i` has `i mod N = K` (0-based, as Kubernetes' `JOB_COMPLETION_INDEX` and a Slurm array
//! `--array=0-(N-1)`).

use serde::{Deserialize, Serialize};

use crate::error::{Result, RunnerError};

/// One slice of a campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This slice (0-based, < count).
    pub index: u64,
    /// Number of slices (≥ 1).
    pub count: u64,
}

impl Shard {
    /// The whole campaign.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (0 ≤ K < N).
    ///
    /// # Errors
    /// [`RunnerError::Mismatch`] for anything else.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || {
            RunnerError::Mismatch(format!(
                "--shard `{}` is not K/N with 0 ≤ K < N",
                ftc_scenario::keypath::quoted(text)
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (k.trim().parse::<u64>().map_err(|_| bad())?, n.trim().parse::<u64>().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// `true` if run `i` belongs to this slice.
    pub fn contains(&self, i: u64) -> bool {
        i % self.count == self.index
    }

    /// The slice's runs among `runs`, in order, without holding them.
    pub fn indices(&self, runs: u64) -> impl Iterator<Item = u64> + use<> {
        (self.index..runs).step_by(usize::try_from(self.count).unwrap_or(usize::MAX))
    }

    /// How many of `runs` the slice holds.
    pub fn len(&self, runs: u64) -> u64 {
        if runs > self.index { (runs - self.index).div_ceil(self.count) } else { 0 }
    }

    /// `true` if the slice holds none of `runs`.
    pub fn is_empty(&self, runs: u64) -> bool {
        self.len(runs) == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["4/4", "1", "a/b", "0/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        for i in 0..40u64 {
            let owners = (0..4).filter(|&k| Shard { index: k, count: 4 }.contains(i)).count();
            assert_eq!(owners, 1);
        }
        for runs in [0u64, 1, 7, 40, 41] {
            for k in 0..4 {
                let s = Shard { index: k, count: 4 };
                let held: Vec<u64> = s.indices(runs).collect();
                assert_eq!(held, (0..runs).filter(|&i| s.contains(i)).collect::<Vec<_>>());
                assert_eq!(held.len() as u64, s.len(runs));
            }
        }
    }
}
