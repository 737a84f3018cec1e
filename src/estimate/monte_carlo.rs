//! Plain Monte Carlo: `P̂ = k/n` for `k` failures among `n` independent uniform points, with
//! the 95 % Wilson score interval ([`wilson_interval`]).
//!
//! Its relative standard error is `√((1 − P)/(nP))`: about `100/P` samples for 10 %.

use super::error::EstimateError;
use super::result::{Estimate, Estimator, Interval, IntervalKind};
use super::{check_dimension, evaluate};
use crate::campaign::summary::wilson_interval;
use crate::rng::Rng;

/// Points evaluated per parallel batch (bounds the memory of large runs).
const BATCH: usize = 8192;

/// The settings of plain Monte Carlo.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarloConfig {
    /// Number of points (evaluations of `g`); at least 1.
    pub samples: u64,
}

/// Plain Monte Carlo over `[0, 1]^dimension`: point `i` has the components `rng.unit()` in
/// order from the generator of `seed` (so the first `n` points of a larger run are the points of
/// the run with `n`).
pub fn monte_carlo<G>(
    g: &G,
    dimension: usize,
    config: &MonteCarloConfig,
    seed: u64,
) -> Result<Estimate, EstimateError>
where
    G: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    check_dimension(dimension)?;
    if config.samples == 0 {
        return Err(EstimateError::config("samples", "must be at least 1"));
    }
    let mut rng = Rng::from_seed(seed);
    let mut failures = 0u64;
    let mut done = 0u64;
    while done < config.samples {
        let batch = (config.samples - done).min(BATCH as u64) as usize;
        let points: Vec<Vec<f64>> = (0..batch)
            .map(|_| (0..dimension).map(|_| rng.unit()).collect())
            .collect();
        failures += evaluate(g, &points)?.iter().filter(|&&v| v <= 0.0).count() as u64;
        done += batch as u64;
    }
    Ok(wilson_estimate(
        Estimator::MonteCarlo,
        failures,
        config.samples,
    ))
}

/// The estimate of `failures` among `n` independent uniform points: `P̂ = k/n`, the 95 % Wilson
/// interval and the c.o.v. `√((1 − P̂)/(n P̂))`, with `n` evaluations and no levels or stages.
/// Plain Monte Carlo returns it; subset simulation's Monte Carlo continuation starts from it.
pub(super) fn wilson_estimate(estimator: Estimator, failures: u64, n: u64) -> Estimate {
    let p = failures as f64 / n as f64;
    let (low, high) = wilson_interval(failures, n);
    let cov = (failures > 0).then(|| ((1.0 - p) / (n as f64 * p)).sqrt());
    Estimate {
        estimator,
        probability: Some(p),
        interval: Some(Interval {
            low,
            high,
            confidence: 0.95,
            kind: IntervalKind::Wilson,
        }),
        coefficient_of_variation: cov,
        coefficient_of_variation_upper: None,
        evaluations: n,
        failures_seen: failures,
        reached_failure: true,
        levels: Vec::new(),
        stages: Vec::new(),
        effective_sample_size: None,
        degenerate: None,
        final_stage: None,
    }
}
