//! Cross-entropy importance sampling (R. Y. Rubinstein & D. P. Kroese, *The Cross-Entropy
//! Method*, Springer 2004, §3.4–3.5, the multilevel algorithm for rare events; with a Gaussian
//! family in standard normal space, as in N. Kurtz & J. Song, "Cross-entropy-based adaptive
//! importance sampling using Gaussian mixture", Structural Safety 42, 2013, with one
//! component and a diagonal covariance).
//!
//! In standard normal space (`z = Φ(u)`, nominal density `φ_d`), the proposal is the defensive
//! mixture `q_t = α φ_d + (1 − α) N(μ, diag σ²)` (below), starting from `μ = 0, σ = 1`. An
//! adaptive stage `t`:
//!
//! 1. draws `n` points from `q_t` and evaluates `g`;
//! 2. sets the level `γ_t = max(g_(⌈ρn⌉), 0)` (the `ρ`-quantile, `ρ = 0.1`), the elite being
//!    the points with `g ≤ γ_t`;
//! 3. fits the next proposal to the elite weighted by the likelihood ratio
//!    `W = φ_d(u)/q_t(u)` (the cross-entropy minimiser within the Gaussian family):
//!    `μ = Σ W u / Σ W`, and, when the standard deviations are adapted,
//!    `σ_k² = Σ W (u_k − μ_k)² / Σ W`, then `σ_k ← max(σ_k, σ_min)`; only on the coordinates
//!    whose shift is significant (below).
//!
//! Stages stop after the one whose level reached 0 (its elite are failures), or after
//! `max_stages`. The **final stage** then draws the remaining budget, `n_f` points, independently
//! from the last fitted proposal `q`, and estimates
//! `P̂ = (1/n_f) Σ W_i 1[g_i ≤ 0]`, `W_i = φ_d(u_i)/q(u_i)` — unbiased for any proposal (a
//! Gaussian covers the whole space), whether or not the adaptation reached `γ = 0`. Its 95 %
//! interval is the central-limit one, `P̂ ± 1.96 s/√n_f` with `s²` the sample variance of
//! `W 1[g ≤ 0]`, lower end clamped at 0, unless the estimate is degenerate (below).
//!
//! **High dimensions.** The plain mean-shift proposal fails in many dimensions: the `ρ n`
//! elite points move the mean of *every* coordinate by noise of size about `1/√(ρ n)`, so
//! `‖μ‖²` grows like `d/(ρ n)` and the weights `exp(−μ·u + ‖μ‖²/2)` spread over many orders of
//! magnitude (on a 63-dimensional spec with 20 elites, estimates of 10⁻¹⁷ for a rate of 3 %).
//! Two remedies from the literature are combined:
//!
//! - **Only significant shifts.** A coordinate the failure does not depend on has, among the
//!   elite reweighted by `W`, the nominal law `N(0, 1)`. The fitted `μ_k` is kept only where it
//!   differs from 0 by more than `t` standard errors, `|μ_k| > t √(Σ w̃_i² u_ik²)` (`w̃` the
//!   normalised elite weights; the score test of `μ_k = 0`), with `t = Φ⁻¹(1 − a/2)`,
//!   `a = 0.05`: an irrelevant coordinate is shifted with probability about `a`, by a small
//!   amount (`≈ t/√(ρ n)`), so `‖μ‖²` gains about `a d t²/(ρ n)` instead of `d/(ρ n)`. (A
//!   Bonferroni threshold `Φ⁻¹(1 − a/(2d))` was measured too: it drops the many small but real
//!   shifts of a failure that depends on all coordinates, and at `10⁻⁶` in 10 dimensions half
//!   of the runs never reached the failure region.) Elsewhere `μ_k = 0, σ_k = 1`. This is a coordinate version of the
//!   dimension reduction of F. Uribe, I. Papaioannou, Y. M. Marzouk & D. Straub,
//!   "Cross-entropy-based importance sampling with failure-informed dimension reduction for
//!   rare event simulation", SIAM/ASA J. Uncertainty Quantification 9 (2021): adapt the
//!   proposal on the subspace the failure depends on, keep the nominal law on the rest.
//! - **A defensive mixture.** Every stage samples from `q_α = α φ_d + (1 − α) q`
//!   (`α = 0.1`) and weighs by `W = φ_d/q_α = 1/(α + (1 − α) q/φ_d) ≤ 1/α`: T. Hesterberg,
//!   "Weighted average importance sampling and defensive mixture distributions",
//!   Technometrics 37 (1995), and A. Owen & Y. Zhou, "Safe and effective importance
//!   sampling", J. American Statistical Association 95 (2000). Bounded weights give a
//!   variance at most `P/α − P²`, never far worse than plain Monte Carlo's whatever the
//!   proposal, and make a non-asymptotic interval possible.
//!
//! With `σ = 1` the second moment of `φ_d/q` is `exp(‖μ‖²)`; with `σ_k < 1` each coordinate
//! multiplies it by `1/(σ_k √(2 − 1/σ_k²))` (infinite for `σ_k² ≤ 1/2`): hence the floor
//! `σ_min > 1/√2` when [`CrossEntropyConfig::min_std`] adapts the standard deviations (by
//! default only the mean is adapted).
//!
//! **The interval, and when there is none worth the name.** The effective sample size of the
//! final stage's failing samples, `ESS = (Σ W 1[g ≤ 0])² / Σ (W 1[g ≤ 0])²` (A. Kong, 1992;
//! A. B. Owen, *Monte Carlo theory, methods and examples*, 2013, §9.3), is reported. When it is
//! at least [`CrossEntropyConfig::min_ess`] (30) the interval is the central-limit one. Below
//! it the estimate is flagged **degenerate** and the interval is instead the non-asymptotic
//! one of Hoeffding (W. Hoeffding, "Probability inequalities for sums of bounded random
//! variables", JASA 58, 1963, Theorem 1, relative-entropy form) for the mean of independent
//! terms in `[0, 1/α]`: wide, but it holds whatever the weights do. With no failure at all
//! there is no interval.

use super::error::EstimateError;
use super::normal::{open_unit, quantile, standard_normal};
use super::result::{CrossEntropyStage, Estimate, Estimator, FinalStage, Interval, IntervalKind};
use super::{check_dimension, evaluate, to_cube};
use crate::campaign::summary::Z_95;
use crate::rng::Rng;

/// The settings of cross-entropy importance sampling.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossEntropyConfig {
    /// Points per adaptive stage `n`; `⌈ρ n⌉ ≥ 1`.
    pub samples_per_stage: usize,
    /// The elite fraction `ρ ∈ (0, 1/2]` (0.1).
    pub rho: f64,
    /// The largest number of adaptive stages (at least 1).
    pub max_stages: usize,
    /// All evaluations; the final stage gets what the adaptive stages leave (at least
    /// `budget − max_stages·n`, which must be at least 2).
    pub budget: u64,
    /// `None` (the default): the proposal's standard deviations stay 1, only its mean is
    /// adapted. `Some(σ_min)`, `σ_min > 1/√2`: they are adapted too, floored at `σ_min`.
    pub min_std: Option<f64>,
    /// The weight `α ∈ (0, 1)` of the nominal density in the defensive mixture
    /// `α φ_d + (1 − α) q` every stage samples from (0.1); the weights are at most `1/α`.
    pub defensive: f64,
    /// The level `a` of the per-coordinate test that keeps a coordinate's shift (0.05): `None`
    /// shifts every coordinate (the plain cross-entropy update).
    pub shift_level: Option<f64>,
    /// Below this effective sample size of the final stage's failing samples (30) the estimate
    /// is flagged degenerate and gets Hoeffding's non-asymptotic interval.
    pub min_ess: f64,
}

impl CrossEntropyConfig {
    /// `budget` evaluations: stages of `budget/10` points (or `samples_per_stage`), at most 5 of
    /// them, so that the final stage gets at least half the budget; `ρ = 0.1`, the mean
    /// adapted (`σ = 1`) on the coordinates where its shift is significant at `a = 0.05`, a
    /// defensive mixture with `α = 0.1`, degenerate below an effective sample size of 30.
    pub fn for_budget(
        budget: u64,
        samples_per_stage: Option<usize>,
    ) -> Result<Self, EstimateError> {
        let config = Self {
            samples_per_stage: samples_per_stage.unwrap_or((budget / 10) as usize),
            rho: 0.1,
            max_stages: 5,
            budget,
            min_std: None,
            defensive: 0.1,
            shift_level: Some(0.05),
            min_ess: 30.0,
        };
        config.check()?;
        Ok(config)
    }

    fn elite(&self) -> usize {
        (self.samples_per_stage as f64 * self.rho).ceil() as usize
    }

    fn check(&self) -> Result<(), EstimateError> {
        if !(self.rho > 0.0 && self.rho <= 0.5) {
            return Err(EstimateError::config("rho", "must be in (0, 0.5]"));
        }
        if self.samples_per_stage < 1 || self.elite() < 1 {
            return Err(EstimateError::config(
                "samples_per_stage",
                format!(
                    "{} points per stage leave no elite (need ρ n ≥ 1)",
                    self.samples_per_stage
                ),
            ));
        }
        if self.max_stages < 1 {
            return Err(EstimateError::config("max_stages", "must be at least 1"));
        }
        let adaptive = self.samples_per_stage as u64 * self.max_stages as u64;
        if self.budget < adaptive + 2 {
            return Err(EstimateError::config(
                "budget",
                format!(
                    "{} leaves fewer than 2 points for the final stage after {} stages of {}",
                    self.budget, self.max_stages, self.samples_per_stage
                ),
            ));
        }
        if let Some(m) = self.min_std
            && !(m > std::f64::consts::FRAC_1_SQRT_2 && m.is_finite())
        {
            return Err(EstimateError::config(
                "min_std",
                "must exceed 1/√2 (otherwise the weights may have infinite variance)",
            ));
        }
        if !(self.defensive > 0.0 && self.defensive < 1.0) {
            return Err(EstimateError::config("defensive", "must be in (0, 1)"));
        }
        if let Some(a) = self.shift_level
            && !(a > 0.0 && a < 1.0)
        {
            return Err(EstimateError::config("shift_level", "must be in (0, 1)"));
        }
        if !(self.min_ess >= 1.0 && self.min_ess.is_finite()) {
            return Err(EstimateError::config("min_ess", "must be at least 1"));
        }
        Ok(())
    }
}

/// The defensive mixture `α φ_d + (1 − α) N(μ, diag σ²)` in standard normal space.
#[derive(Clone, Debug)]
struct Proposal {
    mean: Vec<f64>,
    std: Vec<f64>,
    alpha: f64,
}

impl Proposal {
    /// One point: a uniform draw picks the component, then `d` normal draws.
    fn draw(&self, rng: &mut Rng) -> Vec<f64> {
        let nominal = open_unit(rng) < self.alpha;
        self.mean
            .iter()
            .zip(&self.std)
            .map(|(m, s)| {
                let e = standard_normal(rng);
                if nominal { e } else { m + s * e }
            })
            .collect()
    }

    /// `ln(φ_d(u)/q(u)) = Σ_k [−u_k²/2 + ((u_k − μ_k)/σ_k)²/2 + ln σ_k]` of the Gaussian
    /// component.
    fn log_ratio(&self, u: &[f64]) -> f64 {
        u.iter()
            .zip(self.mean.iter().zip(&self.std))
            .map(|(&x, (&m, &s))| {
                let e = (x - m) / s;
                -0.5 * x * x + 0.5 * e * e + libm::log(s)
            })
            .sum()
    }

    /// The likelihood ratio `φ_d/(α φ_d + (1 − α) q) = 1/(α + (1 − α) q/φ_d) ≤ 1/α`.
    fn weight(&self, u: &[f64]) -> f64 {
        1.0 / (self.alpha + (1.0 - self.alpha) * libm::exp(-self.log_ratio(u)))
    }

    fn shifted(&self) -> u64 {
        self.mean
            .iter()
            .zip(&self.std)
            .filter(|&(&m, &s)| m != 0.0 || s != 1.0)
            .count() as u64
    }
}

/// Cross-entropy importance sampling of `P(g(Z) ≤ 0)` over `[0, 1]^dimension` (see the module
/// documentation).
pub fn cross_entropy_is<G>(
    g: &G,
    dimension: usize,
    config: &CrossEntropyConfig,
    seed: u64,
) -> Result<Estimate, EstimateError>
where
    G: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    check_dimension(dimension)?;
    config.check()?;
    let n = config.samples_per_stage;
    let elite_count = config.elite();
    let mut rng = Rng::from_seed(seed);
    let mut q = Proposal {
        mean: vec![0.0; dimension],
        std: vec![1.0; dimension],
        alpha: config.defensive,
    };
    let threshold_t = config.shift_level.map(|a| -quantile(a / 2.0));
    let mut evaluations = 0u64;
    let mut failures_seen = 0u64;
    let mut stages = Vec::new();
    let mut reached_failure = false;

    for _ in 0..config.max_stages {
        let u: Vec<Vec<f64>> = (0..n).map(|_| q.draw(&mut rng)).collect();
        let cube: Vec<Vec<f64>> = u.iter().map(|x| to_cube(x)).collect();
        let values = evaluate(g, &cube)?;
        evaluations += n as u64;
        failures_seen += values.iter().filter(|&&v| v <= 0.0).count() as u64;
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let level = sorted[elite_count - 1].max(0.0);
        let elite: Vec<usize> = (0..n).filter(|&i| values[i] <= level).collect();
        stages.push(CrossEntropyStage {
            threshold: level,
            samples: n as u64,
            elite: elite.len() as u64,
            mean_norm: q.mean.iter().map(|m| m * m).sum::<f64>().sqrt(),
            min_std: q.std.iter().copied().fold(f64::INFINITY, f64::min),
            shifted: q.shifted(),
        });
        q = fit(&q, &u, &elite, config.min_std, threshold_t);
        if level <= 0.0 {
            reached_failure = true;
            break;
        }
    }

    // The final stage: independent points from the fixed proposal.
    let nf = (config.budget - evaluations) as usize;
    let u: Vec<Vec<f64>> = (0..nf).map(|_| q.draw(&mut rng)).collect();
    let cube: Vec<Vec<f64>> = u.iter().map(|x| to_cube(x)).collect();
    let values = evaluate(g, &cube)?;
    evaluations += nf as u64;
    let terms: Vec<f64> = u
        .iter()
        .zip(&values)
        .map(|(x, &v)| if v <= 0.0 { q.weight(x) } else { 0.0 })
        .collect();
    let failures = values.iter().filter(|&&v| v <= 0.0).count() as u64;
    failures_seen += failures;
    let final_stage = FinalStage {
        samples: nf as u64,
        failures,
        mean: q.mean.clone(),
        std: q.std.clone(),
        defensive: q.alpha,
        shifted: q.shifted(),
    };
    let summary = final_interval(&terms, 1.0 / q.alpha, config.min_ess);
    Ok(Estimate {
        estimator: Estimator::CrossEntropy,
        probability: Some(summary.p),
        interval: summary.interval,
        coefficient_of_variation: summary.cov,
        coefficient_of_variation_upper: None,
        evaluations,
        failures_seen,
        reached_failure,
        levels: Vec::new(),
        stages,
        effective_sample_size: (failures > 0).then_some(summary.ess),
        degenerate: Some(summary.ess < config.min_ess),
        final_stage: Some(final_stage),
    })
}

/// The final stage's estimate: mean, interval, coefficient of variation, effective sample size.
struct Summary {
    p: f64,
    interval: Option<Interval>,
    cov: Option<f64>,
    ess: f64,
}

/// The mean of the terms `W 1[g ≤ 0] ∈ [0, bound]` with the central-limit interval when the
/// effective sample size of the non-zero terms is at least `min_ess`, else Hoeffding's.
fn final_interval(terms: &[f64], bound: f64, min_ess: f64) -> Summary {
    let nf = terms.len() as f64;
    let sum_w: f64 = terms.iter().sum();
    let sum_w2: f64 = terms.iter().map(|t| t * t).sum();
    let p = sum_w / nf;
    let ess = if sum_w2 > 0.0 {
        sum_w * sum_w / sum_w2
    } else {
        0.0
    };
    if sum_w <= 0.0 {
        return Summary {
            p,
            interval: None,
            cov: None,
            ess,
        };
    }
    let var = terms.iter().map(|t| (t - p) * (t - p)).sum::<f64>() / (nf - 1.0);
    let se = (var / nf).sqrt();
    let interval = if ess >= min_ess {
        Interval {
            low: (p - Z_95 * se).max(0.0),
            high: (p + Z_95 * se).min(1.0),
            confidence: 0.95,
            kind: IntervalKind::ImportanceSamplingClt,
        }
    } else {
        let (low, high) = hoeffding_interval(p / bound, terms.len(), 0.025);
        Interval {
            low: low * bound,
            high: (high * bound).min(1.0),
            confidence: 0.95,
            kind: IntervalKind::ImportanceSamplingDegenerate,
        }
    };
    Summary {
        p,
        interval: Some(interval),
        cov: Some(se / p),
        ess,
    }
}

/// The Bernoulli relative entropy `kl(x, y) = x ln(x/y) + (1 − x) ln((1 − x)/(1 − y))`.
fn kl(x: f64, y: f64) -> f64 {
    let term = |a: f64, b: f64| if a <= 0.0 { 0.0 } else { a * libm::log(a / b) };
    term(x, y) + term(1.0 - x, 1.0 - y)
}

/// Hoeffding's (1963, Theorem 1) interval for the mean of `n` independent terms in `[0, 1]`
/// whose sample mean is `x`: `{y : n kl(x, y) ≤ ln(1/tail)}` on each side (each side fails
/// with probability at most `tail`). Found by bisection (60 halvings: to `2⁻⁶⁰`).
pub(crate) fn hoeffding_interval(x: f64, n: usize, tail: f64) -> (f64, f64) {
    let x = x.clamp(0.0, 1.0);
    let limit = libm::log(1.0 / tail) / n as f64;
    let solve = |mut inside: f64, mut outside: f64| {
        for _ in 0..60 {
            let mid = 0.5 * (inside + outside);
            if kl(x, mid) <= limit {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    let low = if x <= 0.0 { 0.0 } else { solve(x, 0.0) };
    let high = if x >= 1.0 { 1.0 } else { solve(x, 1.0) };
    (low, high)
}

/// The cross-entropy update: the Gaussian that maximises `Σ_elite W ln q` (weighted mean and
/// variance; the standard deviations stay as they are without `min_std`, and are floored at it
/// with it). With a test threshold `t`, a coordinate whose weighted mean is within `t` null
/// standard errors of 0 keeps the nominal `μ_k = 0, σ_k = 1`. Weights are normalised by their
/// sum (they are bounded by `1/α`, so nothing overflows).
fn fit(
    q: &Proposal,
    u: &[Vec<f64>],
    elite: &[usize],
    min_std: Option<f64>,
    t: Option<f64>,
) -> Proposal {
    let w: Vec<f64> = elite.iter().map(|&i| q.weight(&u[i])).collect();
    let total: f64 = w.iter().sum();
    let d = q.mean.len();
    let mut mean = vec![0.0; d];
    let mut null_var = vec![0.0; d];
    for (&i, wi) in elite.iter().zip(&w) {
        let wn = wi / total;
        for k in 0..d {
            mean[k] += wn * u[i][k];
            null_var[k] += wn * wn * u[i][k] * u[i][k];
        }
    }
    let significant: Vec<bool> = (0..d)
        .map(|k| t.is_none_or(|t| mean[k].abs() > t * null_var[k].sqrt()))
        .collect();
    let mut std = q.std.clone();
    if let Some(min_std) = min_std {
        let mut var = vec![0.0; d];
        for (&i, wi) in elite.iter().zip(&w) {
            for k in 0..d {
                let e = u[i][k] - mean[k];
                var[k] += wi / total * e * e;
            }
        }
        std = var.iter().map(|v| libm::sqrt(*v).max(min_std)).collect();
    }
    for k in 0..d {
        if !significant[k] {
            mean[k] = 0.0;
            std[k] = 1.0;
        }
    }
    Proposal {
        mean,
        std,
        alpha: q.alpha,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hoeffding_interval_contains_the_mean_and_shrinks_with_n() {
        let (lo, hi) = hoeffding_interval(0.1, 100, 0.025);
        assert!(lo < 0.1 && 0.1 < hi, "{lo} {hi}");
        let (lo2, hi2) = hoeffding_interval(0.1, 10_000, 0.025);
        assert!(lo < lo2 && hi2 < hi);
        // No failure: the upper end solves −n ln(1 − y) = ln 40.
        let (lo, hi) = hoeffding_interval(0.0, 1000, 0.025);
        assert_eq!(lo, 0.0);
        let exact = 1.0 - (-(40f64).ln() / 1000.0).exp();
        assert!((hi - exact).abs() < 1e-12, "{hi} {exact}");
    }

    #[test]
    fn defensive_weights_are_bounded() {
        let q = Proposal {
            mean: vec![3.0, -2.0],
            std: vec![1.0, 1.0],
            alpha: 0.1,
        };
        for u in [[3.0, -2.0], [0.0, 0.0], [-5.0, 5.0], [30.0, -30.0]] {
            let w = q.weight(&u);
            assert!(w > 0.0 && w <= 10.0, "{u:?}: {w}");
        }
    }
}
