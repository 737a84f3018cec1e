//! `summary.json`: rates with 95 % Wilson score intervals and quantiles over a campaign.
//!
//! A summary is a function of the *set* of results: [`Summary::from_results`] sorts them by
//! seed (and drops exact duplicates) before anything is computed, so the summary of merged
//! shards is byte for byte the summary of the unsharded run.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::CampaignError;
use super::results::{FailureKind, WorldResult};
use crate::sim::social::SocialMetrics;

/// The mean of the finite `values`; `None` without one.
fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0u64);
    for x in values.filter(|x| x.is_finite()) {
        sum += x;
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// The summary's file name in a campaign directory.
pub const SUMMARY_FILE: &str = "summary.json";

/// `z` of a two-sided 95 % normal interval: `Φ⁻¹(0.975)`.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval of a proportion with `successes` out of `trials`:
/// `(p̂ + z²/2n ± z·sqrt(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)`, clamped to `[0, 1]`;
/// `[0, 1]` when `trials = 0`. (Wilson, 1927; its bounds are 0 and 1 exactly at 0 and n.)
pub fn wilson_interval(successes: u64, trials: u64) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    let n = trials as f64;
    let k = successes.min(trials) as f64;
    let p = k / n;
    let z2 = Z_95 * Z_95;
    let denom = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denom;
    let half = Z_95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let low = if successes == 0 {
        0.0
    } else {
        (center - half).clamp(0.0, 1.0)
    };
    let high = if successes >= trials {
        1.0
    } else {
        (center + half).clamp(0.0, 1.0)
    };
    (low, high)
}

/// A proportion with its 95 % Wilson interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Worlds counted.
    pub count: u64,
    /// `count / worlds`; null when there are no worlds.
    pub rate: Option<f64>,
    /// Lower bound of the 95 % Wilson interval.
    pub low: f64,
    /// Upper bound of the 95 % Wilson interval.
    pub high: f64,
}

impl Rate {
    /// `count` out of `total`.
    pub fn new(count: u64, total: u64) -> Self {
        let (low, high) = wilson_interval(count, total);
        Self {
            count,
            rate: (total > 0).then(|| count as f64 / total as f64),
            low,
            high,
        }
    }
}

/// The quantile `p ∈ [0, 1]` of sorted values, by linear interpolation between closest ranks
/// (`h = (n − 1) p`, the default of R and NumPy); `None` for no values.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let frac = h - lo as f64;
    Some(if frac == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] + frac * (sorted[hi] - sorted[lo])
    })
}

/// Quantiles p0, p5, p25, p50, p75, p95, p100 of a quantity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// Number of values.
    pub count: usize,
    /// Smallest value.
    pub p0: f64,
    /// 5th percentile.
    pub p5: f64,
    /// First quartile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// Third quartile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub p100: f64,
}

impl Quantiles {
    /// The quantiles of `values` (any order; non-finite values are left out); `None` when
    /// there is no finite value.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let q = |p| quantile(&v, p);
        Some(Self {
            count: v.len(),
            p0: q(0.0)?,
            p5: q(0.05)?,
            p25: q(0.25)?,
            p50: q(0.5)?,
            p75: q(0.75)?,
            p95: q(0.95)?,
            p100: q(1.0)?,
        })
    }
}

/// The summary of a campaign (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of worlds (distinct seeds).
    pub worlds: u64,
    /// Smallest seed; null without worlds.
    pub first_seed: Option<u64>,
    /// Largest seed; null without worlds.
    pub last_seed: Option<u64>,
    /// Worlds that passed.
    pub passed: u64,
    /// Worlds that failed.
    pub failed: u64,
    /// Pass rate.
    pub success: Rate,
    /// Rate of worlds with a collision (penetration).
    pub collision: Rate,
    /// Rate of worlds that did not reach the goal in time.
    pub timeout: Rate,
    /// Rate of worlds in which the agent left the bounds.
    pub out_of_bounds: Rate,
    /// Rate of worlds with an undecided step interval.
    pub undecided: Rate,
    /// Rate of worlds with a numerical failure.
    pub numerical: Rate,
    /// Rate of worlds whose closest-point cross-check failed.
    pub crosscheck: Rate,
    /// Rate of worlds whose run did not complete.
    pub error: Rate,
    /// Quantiles of the minimum clearance at the samples (worlds that have one), m.
    pub min_clearance: Option<Quantiles>,
    /// Quantiles of the certified lower bound of the clearance over each run in continuous
    /// time (worlds that have one), m.
    pub certified_min_clearance: Option<Quantiles>,
    /// Quantiles of the time to goal (worlds that reached it), s.
    pub time_to_goal: Option<Quantiles>,
    /// Quantiles of path length / straight-line distance.
    pub path_ratio: Option<Quantiles>,
    /// Quantiles of the control effort `∫‖u‖² dt`.
    pub control_effort: Option<Quantiles>,
    /// Rate of worlds whose first certified contact was passive (the agent at rest or moving
    /// away, docs/contacts.md).
    #[serde(default = "no_rate")]
    pub passive_contact: Rate,
    /// Rate of worlds whose first certified contact was active.
    #[serde(default = "no_rate")]
    pub active_contact: Rate,
    /// The passive contacts among the classified ones (`count` passive of `passive + active`).
    #[serde(default = "no_rate")]
    pub passive_share: Rate,
    /// Quantiles of the smallest clearance to a human (worlds with humans), m.
    #[serde(default)]
    pub min_human_clearance: Option<Quantiles>,
    /// Quantiles of the discomfort frequency (the fraction of time within 0.2 m of a human).
    #[serde(default)]
    pub discomfort: Option<Quantiles>,
    /// The mean discomfort frequency over the worlds with humans.
    #[serde(default)]
    pub mean_discomfort: Option<f64>,
    /// Quantiles of the path length, m.
    #[serde(default)]
    pub path_length: Option<Quantiles>,
    /// Quantiles of the path irregularity (heading change per metre), rad/m.
    #[serde(default)]
    pub path_irregularity: Option<Quantiles>,
    /// Quantiles of the mean squared jerk, m²/s⁶.
    #[serde(default)]
    pub jerk: Option<Quantiles>,
}

/// The rate of a summary written before the field existed: 0 of 0.
fn no_rate() -> Rate {
    Rate::new(0, 0)
}

/// Sorts results by seed and removes exact duplicates; two different results for one seed are
/// an error. `origin(i)` names where `results[i]` came from (for the error).
pub fn canonical_results(
    results: Vec<WorldResult>,
    origin: impl Fn(usize) -> String,
) -> Result<Vec<WorldResult>, CampaignError> {
    let mut by_seed: BTreeMap<u64, (usize, WorldResult)> = BTreeMap::new();
    for (i, r) in results.into_iter().enumerate() {
        match by_seed.get(&r.seed) {
            Some((j, existing)) => {
                if *existing != r {
                    return Err(CampaignError::Conflict {
                        seed: r.seed,
                        first: origin(*j),
                        second: origin(i),
                    });
                }
            }
            None => {
                by_seed.insert(r.seed, (i, r));
            }
        }
    }
    Ok(by_seed.into_values().map(|(_, r)| r).collect())
}

impl Summary {
    /// The summary of `results` (any order; exact duplicates count once; conflicting
    /// duplicates are an error).
    pub fn from_results(results: &[WorldResult]) -> Result<Self, CampaignError> {
        let sorted = canonical_results(results.to_vec(), |i| format!("result #{}", i + 1))?;
        let n = sorted.len() as u64;
        let count = |kind: FailureKind| {
            Rate::new(
                sorted.iter().filter(|r| r.failures.contains(&kind)).count() as u64,
                n,
            )
        };
        let passed = sorted.iter().filter(|r| r.passed()).count() as u64;
        let class = |name: &str| {
            sorted
                .iter()
                .filter(|r| r.contact_class.as_deref() == Some(name))
                .count() as u64
        };
        let social = |f: fn(&SocialMetrics) -> Option<f64>| {
            sorted
                .iter()
                .filter_map(move |r| r.social.as_ref().and_then(f))
        };
        Ok(Self {
            worlds: n,
            first_seed: sorted.first().map(|r| r.seed),
            last_seed: sorted.last().map(|r| r.seed),
            passed,
            failed: n - passed,
            success: Rate::new(passed, n),
            collision: count(FailureKind::Collision),
            timeout: count(FailureKind::Timeout),
            out_of_bounds: count(FailureKind::OutOfBounds),
            undecided: count(FailureKind::Undecided),
            numerical: count(FailureKind::Numerical),
            crosscheck: count(FailureKind::Crosscheck),
            error: count(FailureKind::Error),
            min_clearance: Quantiles::of(sorted.iter().filter_map(|r| r.min_clearance)),
            certified_min_clearance: Quantiles::of(
                sorted.iter().filter_map(|r| r.certified_min_clearance),
            ),
            time_to_goal: Quantiles::of(sorted.iter().filter_map(|r| r.time_to_goal)),
            path_ratio: Quantiles::of(sorted.iter().filter_map(|r| r.path_ratio)),
            control_effort: Quantiles::of(sorted.iter().filter_map(|r| r.control_effort)),
            passive_contact: Rate::new(class("passive"), n),
            active_contact: Rate::new(class("active"), n),
            passive_share: Rate::new(class("passive"), class("passive") + class("active")),
            min_human_clearance: Quantiles::of(social(|m| m.min_human_clearance)),
            discomfort: Quantiles::of(social(|m| m.discomfort)),
            mean_discomfort: mean(social(|m| m.discomfort)),
            path_length: Quantiles::of(sorted.iter().filter_map(|r| r.path_length)),
            path_irregularity: Quantiles::of(social(|m| m.path_irregularity)),
            jerk: Quantiles::of(social(|m| m.jerk)),
        })
    }

    /// The summary as pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> String {
        // Plain structs with finite numbers: serialising cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Writes the summary to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), CampaignError> {
        crate::output::write_bytes_atomically(path, self.to_json().as_bytes())?;
        Ok(())
    }
}
