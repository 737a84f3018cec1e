//! Measures the estimators of `cavf::estimate` on limit states with a closed-form failure
//! probability: over many estimator seeds, the coverage of their 95 % intervals, the relative
//! error of the estimates, and the evaluations against those plain Monte Carlo would need for
//! the same relative error. Prints a Markdown table (docs/estimators.md).
//!
//! `cargo run --release --example estimator_coverage -- [SEEDS]` (default 200).
use cavf::estimate::normal::{quantile, upper_tail};
use cavf::estimate::{
    CrossEntropyConfig, Estimate, SubsetConfig, cross_entropy_is, subset_simulation,
};

/// A performance function.
type G = Box<dyn Fn(&[f64]) -> Result<f64, String> + Sync>;

/// A limit state: its name, dimension, the exact probability and `g`.
struct Case {
    name: String,
    dimension: usize,
    exact: f64,
    g: G,
}

fn one_parameter(p: f64) -> Case {
    let b = -quantile(p);
    Case {
        name: format!("g = b − Φ⁻¹(z₁), d = 1, P = {p:.0e}"),
        dimension: 1,
        exact: upper_tail(b),
        g: Box::new(move |z| Ok(b - quantile(z[0]))),
    }
}

fn linear(d: usize, p: f64) -> Case {
    let beta = -quantile(p);
    let s = (d as f64).sqrt();
    Case {
        name: format!("g = β − Σ Φ⁻¹(z_k)/√d, d = {d}, P = {p:.0e}"),
        dimension: d,
        exact: upper_tail(beta),
        g: Box::new(move |z| Ok(beta - z.iter().map(|&x| quantile(x)).sum::<f64>() / s)),
    }
}

/// One coordinate of `d` matters: the others are what a spec's unused or irrelevant slots are.
fn one_of_many(d: usize, p: f64) -> Case {
    let b = -quantile(p);
    Case {
        name: format!("g = b − Φ⁻¹(z₁), d = {d}, P = {p:.0e}"),
        dimension: d,
        exact: upper_tail(b),
        g: Box::new(move |z| Ok(b - quantile(z[0]))),
    }
}

fn two_sided(p: f64) -> Case {
    // P(|U| ≥ b) = 2Φ(−b): two disjoint failure regions.
    let b = -quantile(p / 2.0);
    Case {
        name: format!("g = b − abs(Φ⁻¹(z₁)), d = 2, P = {p:.0e} (two regions)"),
        dimension: 2,
        exact: 2.0 * upper_tail(b),
        g: Box::new(move |z| Ok(b - quantile(z[0]).abs())),
    }
}

fn unequal_regions(p1: f64, p2: f64) -> Case {
    // P(U ≥ b₁) + P(U ≤ −b₂): two disjoint regions of unequal probability.
    let b1 = -quantile(p1);
    let b2 = -quantile(p2);
    Case {
        name: format!("g = min(b₁ − u₁, u₁ + b₂), d = 2, P = {p1:.0e} + {p2:.0e} (two regions)"),
        dimension: 2,
        exact: upper_tail(b1) + upper_tail(b2),
        g: Box::new(move |z| {
            let u = quantile(z[0]);
            Ok((b1 - u).min(u + b2))
        }),
    }
}

fn row(case: &Case, method: &str, seeds: u64, run: &dyn Fn(u64) -> Estimate) {
    let mut covered = 0;
    let mut errors = Vec::new();
    let mut evaluations = 0u64;
    let mut no_interval = 0;
    for seed in 0..seeds {
        let e = run(seed);
        evaluations += e.evaluations;
        // A subset simulation that stopped early has only an upper bound; CE-IS has an
        // (unbiased) estimate whether or not its adaptation reached the failure level.
        let estimate = e
            .probability
            .filter(|_| e.reached_failure || method.starts_with("CE"));
        if let Some(p) = estimate {
            errors.push((p - case.exact) / case.exact);
        }
        match (&e.interval, estimate) {
            (Some(i), Some(_)) => {
                if i.low <= case.exact && case.exact <= i.high {
                    covered += 1;
                }
            }
            _ => no_interval += 1,
        }
    }
    let n = errors.len().max(1) as f64;
    let bias = errors.iter().sum::<f64>() / n;
    let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let mean_evals = evaluations as f64 / seeds as f64;
    // Plain MC's relative standard error is √((1 − P)/(nP)).
    let mc = (1.0 - case.exact) / (case.exact * rmse * rmse);
    println!(
        "| {} | {method} | {:.0} | {}/{seeds}{} | {:+.3} | {:.3} | {:.2e} | {:.0}× |",
        case.name,
        mean_evals,
        covered,
        if no_interval > 0 {
            format!(" ({no_interval} without an interval)")
        } else {
            String::new()
        },
        bias,
        rmse,
        mc,
        mc / mean_evals
    );
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("SEEDS: a whole number"))
        .unwrap_or(200);
    println!(
        "| limit state | estimator | evaluations (mean) | 95 % interval covers P | mean relative error | RMS relative error | MC evaluations for that RMS error | ratio |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let cases = vec![
        one_parameter(3e-2),
        one_parameter(1e-3),
        one_parameter(1e-6),
        linear(10, 1e-3),
        linear(10, 1e-6),
        one_of_many(63, 3e-2),
        one_of_many(63, 1e-4),
        two_sided(1e-3),
        unequal_regions(1e-3, 3e-4),
    ];
    for case in &cases {
        let g = &case.g;
        let subset = SubsetConfig::new(1000);
        row(case, "subset N=1000", seeds, &|seed| {
            subset_simulation(g, case.dimension, &subset, seed).unwrap()
        });
        let ce = CrossEntropyConfig::for_budget(4000, None).unwrap();
        row(case, "CE-IS budget 4000", seeds, &|seed| {
            cross_entropy_is(g, case.dimension, &ce, seed).unwrap()
        });
        let ce_std = CrossEntropyConfig {
            min_std: Some(0.75),
            ..ce.clone()
        };
        row(case, "CE-IS budget 4000, σ adapted", seeds, &|seed| {
            cross_entropy_is(g, case.dimension, &ce_std, seed).unwrap()
        });
    }
}
