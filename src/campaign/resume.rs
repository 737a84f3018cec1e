//! Resuming a campaign: which seeds of a list have no result yet.

use std::collections::BTreeSet;
use std::path::Path;

use super::error::CampaignError;
use super::jsonl::{RESULTS_FILE, read_results};

/// The seeds of `seeds` (in their order, without repeats) that have no complete line in
/// `out_dir/results.jsonl` (a missing file or directory: all of them).
pub fn pending_seeds(out_dir: &Path, seeds: &[u64]) -> Result<Vec<u64>, CampaignError> {
    let content = read_results(&out_dir.join(RESULTS_FILE))?;
    let done: BTreeSet<u64> = content.results.iter().map(|r| r.seed).collect();
    Ok(not_in(seeds, &done))
}

/// `seeds` without those in `done` and without repeats, in order.
pub(crate) fn not_in(seeds: &[u64], done: &BTreeSet<u64>) -> Vec<u64> {
    let mut seen = BTreeSet::new();
    seeds
        .iter()
        .copied()
        .filter(|s| !done.contains(s) && seen.insert(*s))
        .collect()
}
