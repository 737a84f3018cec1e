//! Subset simulation (S.-K. Au & J. L. Beck, "Estimation of small failure probabilities in
//! high dimensions by subset simulation", Probabilistic Engineering Mechanics 16, 2001).
//!
//! The failure event `F = {g ≤ 0}` is written as the end of a decreasing sequence
//! `F_j = {g ≤ b_j}`, `b_0 > b_1 > … > b_m = 0`, so that `P(F) = Π_j P(F_j | F_{j−1})` with
//! every factor large. In standard normal space (`z = Φ(u)`):
//!
//! 1. Level 0: `N` independent standard normal points.
//! 2. At level `j`: sort its `N` values; `b_j` is the `N p0`-th smallest (`p0 = 0.1`). If
//!    `b_j ≤ 0` the level is the last: `p_m` is the fraction of its samples with `g ≤ 0`.
//!    Otherwise `p_j` is the fraction with `g ≤ b_j` (exactly `p0` without ties) and those
//!    samples, distributed as the standard normal conditioned on `F_j`, seed the next level.
//! 3. Level `j + 1`: one Markov chain per seed, the seed being the chain's first state, the `N`
//!    samples shared as evenly as possible among the chains (`1/p0` each without ties). Each step
//!    is the *modified Metropolis* move of Au & Beck §3: for every component `k` a candidate
//!    `ξ_k = u_k + s_k ε` (`ε ~ N(0, 1)`) is kept with probability
//!    `min(1, φ(ξ_k)/φ(u_k))`, else `ξ_k = u_k`; the candidate vector is then accepted if
//!    `g(ξ) ≤ b_j` and the chain repeats its state otherwise. The chain's stationary law is the
//!    standard normal conditioned on `F_j` whatever the spreads `s_k`. A candidate equal to the
//!    state costs no evaluation.
//!
//! The spread is Au & Beck's `s_k = 1` ([`SubsetConfig::proposal_std`]). Scaling it instead
//! to the seeds' standard deviation per component was measured too and was worse on every
//! test case of docs/estimators.md (in 1-D, where `u ≥ c` is thin, far worse).
//!
//! The estimate is `P̂ = Π_j p_j`. Its coefficient of variation is Au & Beck's (their §5):
//! `δ² ≈ Σ_j δ_j²`, `δ_j² = (1 − p_j)/(N p_j)·(1 + γ_j)`, where `γ_j` accounts for the
//! correlation along the chains of level `j` (eq. 27–29 of the paper):
//! `γ_j = 2 Σ_{k≥1} (P_k/N) ρ_j(k)`, `ρ_j(k) = R_j(k)/R_j(0)`, `R_j(0) = p_j(1 − p_j)`,
//! `R_j(k) = (1/P_k) Σ I_l I_{l+k} − p_j²` over the `P_k` pairs of samples `k` steps apart on
//! the same chain (`P_k = N − k N_c` for `N_c` chains of equal length, the paper's factor
//! `1 − k N_c/N`), `I` the indicator of the level's next event. `γ_0 = 0` (independent
//! samples). A negative estimated `γ_j` (noise: the chains are positively correlated) is taken
//! as 0. The sum over levels ignores the correlation *between* levels (the seeds of a level are
//! the previous level's samples), so `δ` is optimistic; Au & Beck's fully correlated bound
//! `Σ_j δ_j` is given as well.
//!
//! The interval is `P̂·exp(±1.96 σ)`, `σ² = ln(1 + δ²)` (a log-normal model of `P̂`, positive
//! like `P̂`). It is approximate: `δ` is estimated from correlated chains, it ignores
//! correlation between levels, and `P̂` is biased by `O(1/N)` because the thresholds are
//! chosen from the samples they are used on.

use super::error::EstimateError;
use super::monte_carlo::wilson_estimate;
use super::normal::{open_unit, standard_normal};
use super::result::{Estimate, Estimator, Interval, IntervalKind, SubsetLevel};
use super::{check_dimension, evaluate, to_cube};
use crate::campaign::summary::Z_95;
use crate::rng::Rng;

/// The settings of subset simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SubsetConfig {
    /// Samples per level `N`; `N p0` must be a whole number of at least 1.
    pub samples_per_level: usize,
    /// The conditional probability of the intermediate levels, `p0 ∈ (0, 1/2]` (0.1).
    pub p0: f64,
    /// The largest number of levels, the first (independent) one included; at least 1.
    pub max_levels: usize,
    /// The spread `s` of the component-wise proposal in standard normal space (1).
    pub proposal_std: f64,
    /// `Some(B)`: after level 0, continue as plain Monte Carlo up to `B` evaluations when that
    /// is predicted to be more accurate (see [`prefer_monte_carlo`]); `None`: never.
    pub monte_carlo_budget: Option<u64>,
}

impl SubsetConfig {
    /// `N` samples per level, `p0 = 0.1`, up to 20 levels (down to about `10⁻²⁰`), `s = 1`.
    pub fn new(samples_per_level: usize) -> Self {
        Self {
            samples_per_level,
            p0: 0.1,
            max_levels: 20,
            proposal_std: 1.0,
            monte_carlo_budget: None,
        }
    }

    /// A configuration that never evaluates `g` more than `budget` times: `N` is `budget/6`
    /// rounded down to a multiple of 10 (or `samples_per_level` when given), and as many levels
    /// as the budget allows, `1 + ⌊(budget − N)/(N − N p0)⌋` (six levels for `N = budget/6`:
    /// failure probabilities down to about `10⁻⁶`); plain Monte Carlo over the rest of the
    /// budget when level 0 shows that it is the more accurate.
    pub fn for_budget(
        budget: u64,
        samples_per_level: Option<usize>,
    ) -> Result<Self, EstimateError> {
        let n = match samples_per_level {
            Some(n) => n,
            None => ((budget / 6) / 10 * 10) as usize,
        };
        let mut config = Self::new(n);
        config.check()?;
        let per_level = (n - config.seeds()) as u64;
        if budget < n as u64 {
            return Err(EstimateError::config(
                "budget",
                format!("{budget} is less than one level of {n} samples"),
            ));
        }
        config.max_levels = 1 + ((budget - n as u64) / per_level) as usize;
        config.monte_carlo_budget = Some(budget);
        Ok(config)
    }

    /// The number of seeds `N p0` of a level without ties.
    fn seeds(&self) -> usize {
        (self.samples_per_level as f64 * self.p0).round() as usize
    }

    /// The most evaluations a run can cost: `N + (L − 1)(N − N p0)` (ties in `g` only lower it).
    pub fn max_evaluations(&self) -> u64 {
        let n = self.samples_per_level as u64;
        let levels = n + (self.max_levels.saturating_sub(1) as u64) * (n - self.seeds() as u64);
        levels.max(self.monte_carlo_budget.unwrap_or(0))
    }

    fn check(&self) -> Result<(), EstimateError> {
        if !(self.p0 > 0.0 && self.p0 <= 0.5) {
            return Err(EstimateError::config("p0", "must be in (0, 0.5]"));
        }
        let n = self.samples_per_level;
        let nc = self.seeds();
        if nc < 1 || ((n as f64 * self.p0) - nc as f64).abs() > 1e-9 {
            return Err(EstimateError::config(
                "samples_per_level",
                format!(
                    "{n} samples per level times p0 = {} must be a whole number of at least 1",
                    self.p0
                ),
            ));
        }
        if self.max_levels < 1 {
            return Err(EstimateError::config("max_levels", "must be at least 1"));
        }
        if !(self.proposal_std > 0.0 && self.proposal_std.is_finite()) {
            return Err(EstimateError::config(
                "proposal_std",
                "must be positive and finite",
            ));
        }
        Ok(())
    }
}

/// The samples of one level, stored chain after chain.
struct Level {
    u: Vec<Vec<f64>>,
    g: Vec<f64>,
    /// Lengths of the chains, in storage order (level 0: `N` chains of length 1).
    chains: Vec<usize>,
}

/// The planning value of Au & Beck's chain-correlation factor `γ` used to predict subset
/// simulation's accuracy before its chains exist (their chains of `1/p0 = 10` states have
/// `γ` between about 1 and 4 in the paper's examples; measured on the specs: 1–3).
const PLANNING_GAMMA: f64 = 2.0;

/// Whether plain Monte Carlo with `fresh` new points is predicted to be more accurate than
/// the rest of a subset simulation, from level 0's `k` failures among `n` points: with
/// `P̂ = k/n`, `m = ⌈ln P̂/ln p0⌉` levels, Monte Carlo's squared coefficient of variation
/// `(1 − P̂)/(fresh P̂)` against subset simulation's
/// `Σ_j (1 − p_j)/(N p_j)(1 + γ)`, `p_j = p0` for the `m − 1` intermediate levels and
/// `P̂/p0^(m−1)` for the last, `γ` = `PLANNING_GAMMA` (2) (level 0's `γ` is 0). With no failure
/// at level 0 subset simulation is kept.
pub fn prefer_monte_carlo(k: usize, n: usize, fresh: u64, p0: f64) -> bool {
    if k == 0 || fresh == 0 {
        return false;
    }
    let p = k as f64 / n as f64;
    let nf = n as f64;
    let mc = (1.0 - p) / (fresh as f64 * p);
    let m = (libm::log(p) / libm::log(p0)).ceil().max(1.0);
    if m <= 1.0 {
        // Level 0 is already the last: subset simulation is Monte Carlo with `n` points.
        return fresh as f64 > nf;
    }
    let last = (p / libm::pow(p0, m - 1.0)).min(1.0);
    let subset = (1.0 - p0) / (nf * p0) * (m - 2.0) * (1.0 + PLANNING_GAMMA)
        + (1.0 - p0) / (nf * p0)
        + (1.0 - last) / (nf * last) * (1.0 + PLANNING_GAMMA);
    mc <= subset
}

/// The running record of a subset simulation: its levels and the sums that give `P̂` and `δ`.
#[derive(Default)]
struct Record {
    levels: Vec<SubsetLevel>,
    log_product: f64,
    sum_d2: f64,
    sum_d: f64,
    evaluations: u64,
    failures_seen: u64,
}

/// Subset simulation of `P(g(Z) ≤ 0)` over `[0, 1]^dimension` (see the module documentation).
pub fn subset_simulation<G>(
    g: &G,
    dimension: usize,
    config: &SubsetConfig,
    seed: u64,
) -> Result<Estimate, EstimateError>
where
    G: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    check_dimension(dimension)?;
    config.check()?;
    let n = config.samples_per_level;
    let nc = config.seeds();
    let mut rng = Rng::from_seed(seed);

    let u: Vec<Vec<f64>> = (0..n).map(|_| normal_point(dimension, &mut rng)).collect();
    let cube: Vec<Vec<f64>> = u.iter().map(|x| to_cube(x)).collect();
    let values = evaluate(g, &cube)?;
    let mut level = Level {
        u,
        g: values,
        chains: vec![1; n],
    };
    let mut record = Record {
        evaluations: n as u64,
        failures_seen: level.g.iter().filter(|&&v| v <= 0.0).count() as u64,
        ..Record::default()
    };
    if let Some(budget) = config.monte_carlo_budget {
        let fresh = budget.saturating_sub(n as u64);
        if prefer_monte_carlo(record.failures_seen as usize, n, fresh, config.p0) {
            return continue_as_monte_carlo(g, dimension, fresh, record, &mut rng);
        }
    }
    let mut level_evaluations = n as u64;
    let mut acceptance = None;
    let mut previous = f64::INFINITY;
    let mut reached_failure = false;
    loop {
        let mut sorted = level.g.clone();
        sorted.sort_by(f64::total_cmp);
        let b = sorted[nc - 1];
        let last = b <= 0.0;
        let threshold = if last { 0.0 } else { b };
        let indicator: Vec<bool> = level.g.iter().map(|&v| v <= threshold).collect();
        let m = indicator.iter().filter(|&&i| i).count();
        let p = m as f64 / n as f64;
        let gamma = chain_gamma(&indicator, &level.chains, p);
        let delta = if m == 0 {
            f64::INFINITY
        } else {
            ((1.0 - p) / (n as f64 * p) * (1.0 + gamma.max(0.0))).sqrt()
        };
        let chains = if record.levels.is_empty() {
            0
        } else {
            level.chains.len() as u64
        };
        record.levels.push(SubsetLevel {
            threshold,
            samples: n as u64,
            evaluations: level_evaluations,
            conditional_probability: p,
            gamma,
            cov: delta,
            acceptance,
            chains,
        });
        record.log_product += libm::log(p);
        record.sum_d2 += delta * delta;
        record.sum_d += delta;
        if last {
            reached_failure = true;
            break;
        }
        // No progress (ties at the threshold, e.g. many `+∞`), or no level left.
        if !(b < previous) || record.levels.len() >= config.max_levels {
            break;
        }
        previous = b;

        let seeds: Vec<usize> = (0..n).filter(|&i| indicator[i]).collect();
        let step = next_level(g, &level, &seeds, b, n, config.proposal_std, &mut rng)?;
        record.evaluations += step.evaluations;
        level_evaluations = step.evaluations;
        record.failures_seen += step.failures;
        let steps = (n - seeds.len()) as f64;
        acceptance = Some(if steps > 0.0 {
            step.moved as f64 / steps
        } else {
            0.0
        });
        level = step.level;
    }
    Ok(finish(record, reached_failure))
}

/// A standard normal point of `dimension` components.
fn normal_point(dimension: usize, rng: &mut Rng) -> Vec<f64> {
    (0..dimension).map(|_| standard_normal(rng)).collect()
}

/// Plain Monte Carlo on `fresh` new points after level 0 (whose points only decided the
/// switch, so that the estimate is independent of the decision): `P̂ = k/fresh` with the
/// Wilson interval. Level 0's points count in `evaluations` and `failures_seen`; the run's one
/// recorded level is the Monte Carlo one.
fn continue_as_monte_carlo<G>(
    g: &G,
    dimension: usize,
    fresh: u64,
    mut record: Record,
    rng: &mut Rng,
) -> Result<Estimate, EstimateError>
where
    G: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    let mut failures = 0u64;
    let mut done = 0u64;
    while done < fresh {
        let batch = (fresh - done).min(8192) as usize;
        let cube: Vec<Vec<f64>> = (0..batch)
            .map(|_| to_cube(&normal_point(dimension, rng)))
            .collect();
        failures += evaluate(g, &cube)?.iter().filter(|&&v| v <= 0.0).count() as u64;
        done += batch as u64;
    }
    record.evaluations += fresh;
    record.failures_seen += failures;
    let estimate = wilson_estimate(Estimator::Subset, failures, fresh);
    record.levels.push(SubsetLevel {
        threshold: 0.0,
        samples: fresh,
        evaluations: fresh,
        conditional_probability: estimate.probability.unwrap_or(0.0),
        gamma: 0.0,
        cov: estimate.coefficient_of_variation.unwrap_or(f64::INFINITY),
        acceptance: None,
        chains: 0,
    });
    Ok(Estimate {
        evaluations: record.evaluations,
        failures_seen: record.failures_seen,
        levels: record.levels,
        ..estimate
    })
}

/// The estimate of a finished run: `P̂ = Π p_j` with the log-normal interval of
/// `δ = √(Σ δ_j²)`, or an upper bound only when the failure level was not reached.
fn finish(record: Record, reached_failure: bool) -> Estimate {
    let product = libm::exp(record.log_product);
    let sigma = libm::sqrt(libm::log1p(record.sum_d2));
    let high = (product * libm::exp(Z_95 * sigma)).min(1.0);
    let (probability, low, kind) = if reached_failure {
        (
            Some(product),
            product * libm::exp(-Z_95 * sigma),
            IntervalKind::SubsetLognormal,
        )
    } else {
        (None, 0.0, IntervalKind::SubsetUpperBound)
    };
    Estimate {
        estimator: Estimator::Subset,
        probability,
        interval: Some(Interval {
            low,
            high,
            confidence: 0.95,
            kind,
        }),
        coefficient_of_variation: Some(record.sum_d2.sqrt()),
        coefficient_of_variation_upper: Some(record.sum_d),
        evaluations: record.evaluations,
        failures_seen: record.failures_seen,
        reached_failure,
        levels: record.levels,
        stages: Vec::new(),
        effective_sample_size: None,
        degenerate: None,
        final_stage: None,
    }
}

/// A level drawn by [`next_level`], with what it cost.
struct Step {
    level: Level,
    /// Evaluations of `g`.
    evaluations: u64,
    /// Evaluations with `g ≤ 0`.
    failures: u64,
    /// Chain steps that moved their chain.
    moved: u64,
}

/// The next level: one modified-Metropolis chain per seed, advanced in lockstep so that each
/// step's candidates are evaluated as one parallel batch.
fn next_level<G>(
    g: &G,
    level: &Level,
    seeds: &[usize],
    threshold: f64,
    n: usize,
    spread: f64,
    rng: &mut Rng,
) -> Result<Step, EstimateError>
where
    G: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    let m = seeds.len();
    let lengths: Vec<usize> = (0..m).map(|c| n / m + usize::from(c < n % m)).collect();
    let longest = lengths.iter().copied().max().unwrap_or(0);
    let mut paths: Vec<Vec<(Vec<f64>, f64)>> = seeds
        .iter()
        .map(|&i| vec![(level.u[i].clone(), level.g[i])])
        .collect();
    let mut evaluations = 0u64;
    let mut failures = 0u64;
    let mut moved = 0u64;
    for step in 1..longest {
        // Candidates of the active chains, drawn in chain order.
        let mut candidates: Vec<(usize, Vec<f64>)> = Vec::new();
        for c in 0..m {
            if lengths[c] <= step {
                continue;
            }
            let current = &paths[c][step - 1].0;
            let mut xi = current.clone();
            let mut changed = false;
            for (k, x) in xi.iter_mut().enumerate() {
                let proposal = current[k] + spread * standard_normal(rng);
                let log_ratio = 0.5 * (current[k] * current[k] - proposal * proposal);
                let accept = open_unit(rng);
                if log_ratio >= 0.0 || accept < libm::exp(log_ratio) {
                    *x = proposal;
                    changed = true;
                }
            }
            if changed {
                candidates.push((c, xi));
            } else {
                let same = paths[c][step - 1].clone();
                paths[c].push(same);
            }
        }
        let cube: Vec<Vec<f64>> = candidates.iter().map(|(_, xi)| to_cube(xi)).collect();
        let values = evaluate(g, &cube)?;
        evaluations += values.len() as u64;
        failures += values.iter().filter(|&&v| v <= 0.0).count() as u64;
        for ((c, xi), v) in candidates.into_iter().zip(values) {
            if v <= threshold {
                paths[c].push((xi, v));
                moved += 1;
            } else {
                let same = paths[c][step - 1].clone();
                paths[c].push(same);
            }
        }
    }
    let mut u = Vec::with_capacity(n);
    let mut values = Vec::with_capacity(n);
    for path in paths {
        for (x, v) in path {
            u.push(x);
            values.push(v);
        }
    }
    Ok(Step {
        level: Level {
            u,
            g: values,
            chains: lengths,
        },
        evaluations,
        failures,
        moved,
    })
}

/// Au & Beck's `γ` of one level: `2 Σ_{k≥1} (P_k/N) ρ(k)` from the indicators of the level's
/// samples (stored chain after chain, with the chain lengths given); 0 when `p ∈ {0, 1}`.
fn chain_gamma(indicator: &[bool], chains: &[usize], p: f64) -> f64 {
    if p <= 0.0 || p >= 1.0 {
        return 0.0;
    }
    let n = indicator.len() as f64;
    let r0 = p * (1.0 - p);
    let longest = chains.iter().copied().max().unwrap_or(0);
    let mut gamma = 0.0;
    for k in 1..longest {
        let mut pairs = 0usize;
        let mut sum = 0usize;
        let mut start = 0;
        for &len in chains {
            if len > k {
                pairs += len - k;
                sum += (start..start + len - k)
                    .filter(|&l| indicator[l] && indicator[l + k])
                    .count();
            }
            start += len;
        }
        if pairs == 0 {
            break;
        }
        let r = sum as f64 / pairs as f64 - p * p;
        gamma += 2.0 * (pairs as f64 / n) * (r / r0);
    }
    gamma
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_of_independent_samples_is_zero() {
        let ind = [true, false, false, true, false];
        assert_eq!(chain_gamma(&ind, &[1; 5], 0.4), 0.0);
    }

    #[test]
    fn gamma_of_constant_chains_is_the_equal_length_formula() {
        // Two chains of length 5, one all in, one all out: I_l I_{l+k} = 1 on the first chain.
        // p = 1/2; R(k) = (5 − k)/(2(5 − k)) − 1/4 = 1/4 = R(0): ρ(k) = 1, and
        // γ = 2 Σ_{k=1}^{4} (1 − 2k/10) = 2 (0.8 + 0.6 + 0.4 + 0.2) = 4.
        let ind = [
            true, true, true, true, true, false, false, false, false, false,
        ];
        let gamma = chain_gamma(&ind, &[5, 5], 0.5);
        assert!((gamma - 4.0).abs() < 1e-12, "{gamma}");
    }

    #[test]
    fn budget_configurations_stay_within_the_budget() {
        for budget in [60u64, 1000, 2000, 9_999, 50_000] {
            let c = SubsetConfig::for_budget(budget, None).unwrap();
            assert!(c.max_evaluations() <= budget, "{budget}: {c:?}");
            assert!(c.max_levels >= 6, "{budget}: {c:?}");
        }
        assert!(SubsetConfig::for_budget(50, None).is_err());
        assert!(SubsetConfig::for_budget(100, Some(1000)).is_err());
        assert!(SubsetConfig::for_budget(1000, Some(15)).is_err());
    }
}
