//! `--shard K/N`: the K-th of N disjoint slices of a campaign's seeds.
//!
//! Slicing rule (strided): the campaign's seeds are `seed, seed + 1, …, seed + count − 1`;
//! shard `K` of `N` holds the seeds `seed + i` with `i ≡ K (mod N)`. `K` counts from 0
//! (`0 ≤ K < N`). The slices are disjoint and their union is the whole range; a seed's shard
//! does not depend on `count`, so growing a campaign's `--count` keeps every finished seed in
//! its shard (resume stays valid), and every shard gets a mix of the whole range.
//!
//! `--shard auto/N` takes `K` from the scheduler's array index: `SLURM_ARRAY_TASK_ID` (Slurm
//! job arrays; submit with `--array=0-(N-1)`), else `JOB_COMPLETION_INDEX` (Kubernetes indexed
//! Jobs, 0-based).

use super::error::CampaignError;

/// Environment variables read by `auto/N`, in order.
pub const INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

/// One slice of a campaign: shard `index` of `count` (`index < count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// `K`, from 0.
    pub index: u64,
    /// `N` (≥ 1).
    pub count: u64,
}

impl Shard {
    /// The whole campaign (shard 0 of 1).
    pub fn whole() -> Self {
        Self { index: 0, count: 1 }
    }

    /// Parses `K/N` or `auto/N`, reading the process environment for `auto`.
    pub fn parse(arg: &str) -> Result<Self, CampaignError> {
        Self::parse_with_env(arg, |name| std::env::var(name).ok())
    }

    /// Parses `K/N` or `auto/N`, with `env` giving the value of an environment variable.
    pub fn parse_with_env(
        arg: &str,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Self, CampaignError> {
        let fail = |message: String| CampaignError::Shard {
            arg: arg.to_string(),
            message,
        };
        let (k, n) = arg
            .split_once('/')
            .ok_or_else(|| fail("expected K/N or auto/N (e.g. 0/8, auto/8)".into()))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| fail(format!("N = {n:?} is not a positive integer")))?;
        if count == 0 {
            return Err(fail("N must be at least 1".into()));
        }
        let (index, source) =
            if k.trim() == "auto" {
                let (var, value) = INDEX_VARIABLES
                    .iter()
                    .find_map(|v| env(v).map(|value| (*v, value)))
                    .ok_or_else(|| {
                        fail(format!(
                            "auto needs the scheduler's array index, but neither {} nor {} is set",
                            INDEX_VARIABLES[0], INDEX_VARIABLES[1]
                        ))
                    })?;
                let index = value.trim().parse::<u64>().map_err(|_| {
                    fail(format!("{var} = {value:?} is not a non-negative integer"))
                })?;
                (index, format!(" (from {var})"))
            } else {
                let index = k.trim().parse::<u64>().map_err(|_| {
                    fail(format!("K = {k:?} is not a non-negative integer or auto"))
                })?;
                (index, String::new())
            };
        if index >= count {
            return Err(fail(format!(
                "K = {index}{source} is out of range: shards count from 0, so K must be below N = {count} (for Slurm, submit with --array=0-{})",
                count - 1
            )));
        }
        Ok(Self { index, count })
    }

    /// Whether the seed `first + i` belongs to this shard.
    pub fn holds(&self, i: u64) -> bool {
        i % self.count == self.index
    }

    /// This shard's seeds of the campaign `first, first + 1, …, first + count − 1`, in
    /// increasing order. Errors when the range does not fit in `u64`.
    pub fn seeds(&self, first: u64, count: u64) -> Result<Vec<u64>, CampaignError> {
        check_range(first, count)?;
        Ok((self.index..count)
            .step_by(self.count.min(usize::MAX as u64) as usize)
            .map(|i| first + i)
            .collect())
    }
}

/// Checks that `first + count − 1` fits in `u64`.
pub fn check_range(first: u64, count: u64) -> Result<(), CampaignError> {
    if count > 0 && first.checked_add(count - 1).is_none() {
        return Err(CampaignError::Seeds(format!(
            "seeds {first} to {first} + {count} - 1 do not fit in 64 bits"
        )));
    }
    Ok(())
}

/// All the seeds of a campaign: `first, first + 1, …, first + count − 1`.
pub fn seed_range(first: u64, count: u64) -> Result<Vec<u64>, CampaignError> {
    Shard::whole().seeds(first, count)
}
