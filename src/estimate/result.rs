//! What an estimator returns: the estimate of `P(g(Z) ≤ 0)`, its interval and how it was
//! obtained, with the per-level record of the multilevel estimators.

use serde::Serialize;

/// Which estimator produced an [`Estimate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Estimator {
    /// Plain Monte Carlo ([`monte_carlo`](super::monte_carlo::monte_carlo)).
    #[serde(rename = "mc")]
    MonteCarlo,
    /// Subset simulation ([`subset_simulation`](super::subset::subset_simulation)).
    #[serde(rename = "subset")]
    Subset,
    /// Cross-entropy importance sampling
    /// ([`cross_entropy_is`](super::cross_entropy::cross_entropy_is)).
    #[serde(rename = "ce-is")]
    CrossEntropy,
}

/// How an interval was obtained, and so how far it can be trusted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IntervalKind {
    /// The 95 % Wilson score interval of a binomial proportion (plain Monte Carlo): exact
    /// model, its coverage is close to 95 % for every `n` and `p`.
    Wilson,
    /// Subset simulation: `P̂·exp(±1.96 σ)` with `σ² = ln(1 + δ²)` and `δ` Au & Beck's
    /// coefficient of variation. Approximate: `δ` ignores the correlation between levels and
    /// is itself estimated from correlated chains, and `P̂` has an `O(1/N)` bias.
    SubsetLognormal,
    /// Subset simulation that stopped before its threshold reached 0 (levels or budget
    /// exhausted, or no progress): `[0, hi]` where `hi` is the approximate upper end for the
    /// probability of the last level reached, which contains the failure event.
    SubsetUpperBound,
    /// Cross-entropy importance sampling: the central-limit interval `P̂ ± 1.96 s/√n` of the
    /// final stage's independent samples from a fixed proposal (the weights have finite
    /// variance: every proposal standard deviation is 1, or exceeds `1/√2`). Asymptotic: it
    /// can be too narrow when the final stage saw few failures.
    ImportanceSamplingClt,
    /// Cross-entropy importance sampling whose final stage's failing samples have an
    /// effective sample size below the configured minimum (the estimate is *degenerate*):
    /// Hoeffding's non-asymptotic interval for the mean of independent terms bounded by the
    /// defensive mixture's `1/α`. Valid whatever the weights, and wide.
    ImportanceSamplingDegenerate,
}

/// A two-sided interval for the probability.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
    /// Nominal coverage (0.95).
    pub confidence: f64,
    /// How it was obtained.
    pub kind: IntervalKind,
}

/// One level of subset simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SubsetLevel {
    /// The level's threshold `b_j` (0 for the failure level); the level's event is `g ≤ b_j`.
    pub threshold: f64,
    /// Samples of the level (`N`, the first of each chain being its seed).
    pub samples: u64,
    /// Evaluations of `g` the level cost (the seeds and unmoved proposals cost none).
    pub evaluations: u64,
    /// The conditional probability `p_j = P(g ≤ b_j | g ≤ b_{j−1})` estimated by the level.
    pub conditional_probability: f64,
    /// Au & Beck's chain-correlation factor `γ_j` (0 for the first, independent, level).
    pub gamma: f64,
    /// The level's coefficient of variation `δ_j = √((1 − p_j)/(N p_j)·(1 + γ_j))`.
    pub cov: f64,
    /// The fraction of MCMC candidates accepted (null for the first level).
    pub acceptance: Option<f64>,
    /// Number of Markov chains the level's samples were drawn from (0 for the first level).
    pub chains: u64,
}

/// One adaptive stage of cross-entropy importance sampling.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrossEntropyStage {
    /// The stage's level `γ_t = max(ρ-quantile of g, 0)`.
    pub threshold: f64,
    /// Samples (and evaluations) of the stage.
    pub samples: u64,
    /// Elite samples (`g ≤ γ_t`) that fitted the next proposal.
    pub elite: u64,
    /// `‖μ‖` of the proposal the stage sampled from (its distance from the origin of standard
    /// normal space).
    pub mean_norm: f64,
    /// The smallest standard deviation of the proposal the stage sampled from.
    pub min_std: f64,
    /// Coordinates of the proposal the stage sampled from that are shifted from the nominal
    /// `N(0, 1)`.
    pub shifted: u64,
}

/// An estimate of the failure probability `P(g(Z) ≤ 0)` for `Z` uniform on `[0, 1]^d`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimator.
    pub estimator: Estimator,
    /// The estimate; null when a subset simulation stopped before its failure level (then
    /// only [`Estimate::interval`]'s upper end is meaningful).
    pub probability: Option<f64>,
    /// The 95 % interval; null when the estimator has none (CE-IS whose final stage saw no
    /// failure).
    pub interval: Option<Interval>,
    /// The estimated coefficient of variation of the estimate, where the estimator has one.
    pub coefficient_of_variation: Option<f64>,
    /// Subset simulation: Au & Beck's upper bound on the coefficient of variation, `Σ_j δ_j`
    /// (levels fully correlated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coefficient_of_variation_upper: Option<f64>,
    /// Evaluations of `g` (simulations).
    pub evaluations: u64,
    /// Evaluations with `g ≤ 0` (over all levels or stages).
    pub failures_seen: u64,
    /// Whether the multilevel estimator reached the failure level `g ≤ 0` (always true for
    /// Monte Carlo).
    pub reached_failure: bool,
    /// Subset simulation: its levels.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub levels: Vec<SubsetLevel>,
    /// CE-IS: its adaptive stages (the final stage is described by the top-level fields).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<CrossEntropyStage>,
    /// CE-IS: the effective sample size `(Σ w)²/Σ w²` of the final stage's failing samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effective_sample_size: Option<f64>,
    /// CE-IS: whether that effective sample size is below the configured minimum, so that the
    /// central-limit interval would not be trusted (then the interval is Hoeffding's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub degenerate: Option<bool>,
    /// CE-IS: the final stage's samples and failures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_stage: Option<FinalStage>,
}

/// The final, non-adaptive stage of CE-IS.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FinalStage {
    /// Samples (and evaluations).
    pub samples: u64,
    /// Samples with `g ≤ 0`.
    pub failures: u64,
    /// Proposal mean (standard normal space).
    pub mean: Vec<f64>,
    /// Proposal standard deviations.
    pub std: Vec<f64>,
    /// The weight `α` of the nominal density in the defensive mixture.
    pub defensive: f64,
    /// Coordinates shifted from the nominal `N(0, 1)`.
    pub shifted: u64,
}
