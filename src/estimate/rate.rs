//! The collision rate of a campaign spec estimated in its search space
//! (`cavf campaign SPEC --estimator mc|subset|ce-is --budget N`).
//!
//! A point `z ∈ [0, 1]^d` of the spec's space ([`SearchSpace`]) is one world or none. The
//! quantity estimated is the rate of the spec's worlds, `P(collision | feasible)` for `z`
//! uniform, written as
//!
//! `P(collision | feasible) = P(collision ∧ feasible) / P(feasible)`.
//!
//! The performance function is the search's robustness signal
//! ([`crate::search::robustness::judge`], objective `clearance`): a certified contact is
//! negative, a world certified clear has its certified minimum clearance (positive). Two
//! outcomes are neither:
//!
//! - **undecided** (the certificate proved neither clearance nor contact) and an **error**
//!   (a numerical failure, or a run that could not be done) get `g = 0`, so they count as collisions: the estimate is of
//!   "not certified clear", an upper estimate of the collision rate. Both are counted and
//!   reported separately (`undecided`, `errors`), so a reader can see how much they weigh.
//! - **infeasible** points (no world) get the search's infeasibility robustness
//!   `cap + distance > 0`, above every feasible value: never a failure, no simulation.
//!
//! So the estimators estimate the joint `P(g ≤ 0) = P(collision ∧ feasible)`.
//!
//! - Plain Monte Carlo divides by its own feasible points: the rate is `k/n_f` (`k` failures
//!   among the `n_f` feasible points), with the Wilson interval of `k` out of `n_f` (binomial
//!   given `n_f`).
//! - Subset simulation and CE-IS divide their joint estimate by `P(feasible)`, estimated from
//!   [`FEASIBILITY_SAMPLES`] further uniform points whose worlds are built but not simulated
//!   (cheap). The interval is `[low_joint / high_feasible, high_joint / low_feasible]`, the
//!   Wilson interval of `P(feasible)` combined with the estimator's: if both hold, it holds with
//!   probability at least 90 % (Bonferroni); `P(feasible)` is so precise that the estimator's
//!   interval dominates.
//!
//! The distribution is that of uniform `z` conditioned on feasibility. A point redraws an
//! element that does not fit from its candidates ([`crate::search::spec_space`]), as the seeded
//! generator redraws it, but its candidates are shifts of one another and it never restarts a
//! world, so seeded campaigns draw from a slightly different distribution; their rates need
//! not agree exactly with these.

use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;

use super::cross_entropy::{CrossEntropyConfig, cross_entropy_is};
use super::error::EstimateError;
use super::monte_carlo::{MonteCarloConfig, monte_carlo};
use super::result::{Estimate, Estimator};
use super::subset::{SubsetConfig, subset_simulation};
use crate::campaign::summary::wilson_interval;
use crate::output::Report;
use crate::search::robustness::{Objective, Outcome, infeasible, judge};
use crate::search::{Point, SearchSpace};
use crate::world::WorldFile;

/// Uniform points whose feasibility estimates `P(feasible)` for subset simulation and CE-IS.
pub const FEASIBILITY_SAMPLES: u64 = 100_000;

/// The seed of the feasibility points: the estimator's seed plus this constant (another stream
/// of the same generator family).
pub const FEASIBILITY_SEED_OFFSET: u64 = 0x5EED_FEA5_1B1E;

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct RateOptions {
    /// The estimator.
    pub estimator: Estimator,
    /// Points of the space to evaluate (each feasible one a simulation).
    pub budget: u64,
    /// The estimator's seed.
    pub seed: u64,
    /// Subset simulation: samples per level; CE-IS: points per adaptive stage (defaults:
    /// [`SubsetConfig::for_budget`], [`CrossEntropyConfig::for_budget`]).
    pub level_samples: Option<usize>,
}

/// A rate with its interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RateInterval {
    /// The estimate; null when the estimator has none (subset simulation that did not reach
    /// the failure level: then only `high` is meaningful).
    pub estimate: Option<f64>,
    /// Lower end.
    pub low: f64,
    /// Upper end; null when the estimator gives no interval.
    pub high: Option<f64>,
    /// How the interval was obtained.
    pub interval_kind: String,
}

/// The outcomes of the evaluated points.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct OutcomeCounts {
    /// Points evaluated.
    pub evaluations: u64,
    /// Points with a world (each one simulation).
    pub simulations: u64,
    /// Certified contacts.
    pub contacts: u64,
    /// Undecided (counted as collisions).
    pub undecided: u64,
    /// Runs with a numerical failure, or that failed (counted as collisions).
    pub errors: u64,
    /// Certified clear.
    pub clear: u64,
    /// No world.
    pub infeasible: u64,
}

/// `estimate.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RateReport {
    /// The spec (file name or label).
    pub spec: String,
    /// The controller.
    pub controller: String,
    /// The estimator: `mc`, `subset` or `ce-is`.
    pub estimator: Estimator,
    /// The estimator's seed.
    pub seed: u64,
    /// The budget of points.
    pub budget: u64,
    /// The dimension of the space.
    pub dimension: usize,
    /// `P(collision | feasible)`, undecided and numerical failures counted as collisions.
    pub rate: RateInterval,
    /// What the rate counts, in words.
    pub counts_as_collision: String,
    /// Simulations run by the estimator.
    pub simulations: u64,
    /// The outcomes of the estimator's points.
    pub outcomes: OutcomeCounts,
    /// `P(feasible)`: points, feasible points, estimate and Wilson interval.
    pub feasible: FeasibleFraction,
    /// The estimator's output for `P(collision ∧ feasible)`: estimate, interval and its kind,
    /// evaluations, per-level (subset) or per-stage (CE-IS) data.
    pub joint: Estimate,
}

/// The feasible fraction of the space.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeasibleFraction {
    /// Points drawn.
    pub samples: u64,
    /// Feasible points.
    pub feasible: u64,
    /// `feasible / samples`.
    pub estimate: f64,
    /// Wilson 95 % lower end.
    pub low: f64,
    /// Wilson 95 % upper end.
    pub high: f64,
}

#[derive(Default)]
struct Counters {
    evaluations: AtomicU64,
    simulations: AtomicU64,
    contacts: AtomicU64,
    undecided: AtomicU64,
    errors: AtomicU64,
    clear: AtomicU64,
    infeasible: AtomicU64,
}

impl Counters {
    fn snapshot(&self) -> OutcomeCounts {
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        OutcomeCounts {
            evaluations: get(&self.evaluations),
            simulations: get(&self.simulations),
            contacts: get(&self.contacts),
            undecided: get(&self.undecided),
            errors: get(&self.errors),
            clear: get(&self.clear),
            infeasible: get(&self.infeasible),
        }
    }
}

/// Estimates the collision rate of `space` (a spec's) with `options`, running `simulate` on
/// every feasible point's world (in parallel; the counts are sums, so the result does not depend
/// on the order of evaluation).
pub fn estimate_rate<S>(
    space: &SearchSpace,
    spec: &str,
    controller: &str,
    simulate: &S,
    options: &RateOptions,
) -> Result<RateReport, EstimateError>
where
    S: Fn(&WorldFile) -> Result<Report, String> + Sync,
{
    if options.budget == 0 {
        return Err(EstimateError::config("--budget", "must be at least 1"));
    }
    let cap = space.clearance_cap();
    let counters = Counters::default();
    let g = |z: &[f64]| -> Result<f64, String> {
        counters.evaluations.fetch_add(1, Ordering::Relaxed);
        let world = match space.world(z).map_err(|e| e.to_string())? {
            Point::Feasible(world) => world,
            Point::Infeasible(why) => {
                counters.infeasible.fetch_add(1, Ordering::Relaxed);
                return Ok(infeasible(why.distance, cap));
            }
        };
        counters.simulations.fetch_add(1, Ordering::Relaxed);
        // A run that fails is an error outcome (robustness 0), as in the falsifier.
        let Ok(report) = simulate(&world) else {
            counters.errors.fetch_add(1, Ordering::Relaxed);
            return Ok(0.0);
        };
        let (rho, outcome) = judge(&world, &report, Objective::Clearance, cap);
        let counter = match outcome {
            Outcome::Contact | Outcome::Timeout => &counters.contacts,
            Outcome::Undecided => &counters.undecided,
            Outcome::Error => &counters.errors,
            Outcome::Clear => &counters.clear,
            Outcome::Infeasible => &counters.infeasible,
        };
        counter.fetch_add(1, Ordering::Relaxed);
        Ok(rho)
    };
    let d = space.dimension();
    let joint = match options.estimator {
        Estimator::MonteCarlo => monte_carlo(
            &g,
            d,
            &MonteCarloConfig {
                samples: options.budget,
            },
            options.seed,
        )?,
        Estimator::Subset => subset_simulation(
            &g,
            d,
            &SubsetConfig::for_budget(options.budget, options.level_samples)?,
            options.seed,
        )?,
        Estimator::CrossEntropy => cross_entropy_is(
            &g,
            d,
            &CrossEntropyConfig::for_budget(options.budget, options.level_samples)?,
            options.seed,
        )?,
    };
    let outcomes = counters.snapshot();

    let (feasible, rate) = rate_of(space, options, &joint, &outcomes)?;
    Ok(RateReport {
        spec: spec.to_string(),
        controller: controller.to_string(),
        estimator: options.estimator,
        seed: options.seed,
        budget: options.budget,
        dimension: d,
        rate,
        counts_as_collision: "certified contact, undecided, numerical failure".to_string(),
        simulations: outcomes.simulations,
        outcomes,
        feasible,
        joint,
    })
}

/// The rate `P(collision | feasible)` from the estimator's joint estimate: Monte Carlo divides
/// by its own feasible points, the multilevel estimators by [`feasible_fraction`].
fn rate_of(
    space: &SearchSpace,
    options: &RateOptions,
    joint: &Estimate,
    outcomes: &OutcomeCounts,
) -> Result<(FeasibleFraction, RateInterval), EstimateError> {
    Ok(match options.estimator {
        Estimator::MonteCarlo => {
            let n = outcomes.simulations;
            let k = joint.failures_seen;
            let (low, high) = wilson_interval(k, n);
            let (fl, fh) = wilson_interval(n, outcomes.evaluations);
            (
                FeasibleFraction {
                    samples: outcomes.evaluations,
                    feasible: n,
                    estimate: n as f64 / outcomes.evaluations as f64,
                    low: fl,
                    high: fh,
                },
                RateInterval {
                    estimate: (n > 0).then(|| k as f64 / n as f64),
                    low,
                    high: Some(high),
                    interval_kind:
                        "wilson: the 95 % Wilson interval of the failures among the feasible points"
                            .to_string(),
                },
            )
        }
        _ => {
            let feasible = feasible_fraction(space, options.seed)?;
            let interval = joint.interval.as_ref();
            let divide = |x: f64, by: f64| if by > 0.0 { (x / by).min(1.0) } else { 1.0 };
            let rate = RateInterval {
                estimate: joint.probability.map(|p| divide(p, feasible.estimate)),
                low: interval.map_or(0.0, |i| divide(i.low, feasible.high)),
                high: interval.map(|i| divide(i.high, feasible.low)),
                interval_kind: format!(
                    "{}, divided by the Wilson interval of P(feasible) (both 95 %: at least 90 % together)",
                    interval.map_or("none".to_string(), |i| {
                        serde_json::to_value(i.kind)
                            .ok()
                            .and_then(|v| v.as_str().map(str::to_string))
                            .unwrap_or_default()
                    })
                ),
            };
            (feasible, rate)
        }
    })
}

/// `P(feasible)` from [`FEASIBILITY_SAMPLES`] uniform points (worlds built, not simulated).
fn feasible_fraction(space: &SearchSpace, seed: u64) -> Result<FeasibleFraction, EstimateError> {
    let g = |z: &[f64]| -> Result<f64, String> {
        match space.world(z).map_err(|e| e.to_string())? {
            Point::Feasible(_) => Ok(-1.0),
            Point::Infeasible(_) => Ok(1.0),
        }
    };
    let e = monte_carlo(
        &g,
        space.dimension(),
        &MonteCarloConfig {
            samples: FEASIBILITY_SAMPLES,
        },
        seed.wrapping_add(FEASIBILITY_SEED_OFFSET),
    )?;
    let (low, high) = wilson_interval(e.failures_seen, FEASIBILITY_SAMPLES);
    Ok(FeasibleFraction {
        samples: FEASIBILITY_SAMPLES,
        feasible: e.failures_seen,
        estimate: e.failures_seen as f64 / FEASIBILITY_SAMPLES as f64,
        low,
        high,
    })
}
