//! The rare-event estimators on limit states with a closed-form failure probability:
//! their intervals contain it, their coverage over many seeds is close to nominal, they need far
//! fewer evaluations than plain Monte Carlo for the same error, they are deterministic (whatever
//! the thread count), and bad settings or a failing performance function are clear errors.
//! docs/estimators.md has the measured coverage over 200 seeds
//! (`cargo run --release --example estimator_coverage`).

use cavf::campaign::wilson_interval;
use cavf::estimate::normal::{quantile, upper_tail};
use cavf::estimate::{
    CrossEntropyConfig, Estimate, EstimateError, IntervalKind, MonteCarloConfig, SubsetConfig,
    cross_entropy_is, monte_carlo, subset_simulation,
};
use cavf::rng::Rng;

type G = Box<dyn Fn(&[f64]) -> Result<f64, String> + Sync>;
type Run<'a> = Box<dyn Fn(u64) -> Estimate + 'a>;

/// `g(z) = b − Φ⁻¹(z₁)` with `b = −Φ⁻¹(P)`: `P(g ≤ 0) = Φ(−b) = P`.
fn one_parameter(p: f64) -> (G, f64) {
    let b = -quantile(p);
    (Box::new(move |z| Ok(b - quantile(z[0]))), upper_tail(b))
}

/// `g(z) = β − Σ Φ⁻¹(z_k)/√d`: the sum is standard normal, `P(g ≤ 0) = Φ(−β)`.
fn linear(d: usize, p: f64) -> (G, f64) {
    let beta = -quantile(p);
    let s = (d as f64).sqrt();
    (
        Box::new(move |z| Ok(beta - z.iter().map(|&x| quantile(x)).sum::<f64>() / s)),
        upper_tail(beta),
    )
}

fn covers(e: &Estimate, exact: f64) -> bool {
    let i = e.interval.as_ref().expect("an interval");
    e.reached_failure && i.low <= exact && exact <= i.high
}

fn subset(n: usize) -> SubsetConfig {
    SubsetConfig::new(n)
}

fn ce(budget: u64) -> CrossEntropyConfig {
    CrossEntropyConfig::for_budget(budget, None).unwrap()
}

/// Coverage of the 95 % intervals on the fixed seeds 0..50: at least 40 of the 50 intervals of
/// each estimator contain the exact value (for a true 95 % interval, fewer than 40 happens with
/// probability below 10⁻³; 200-seed figures are in docs/estimators.md). Each estimate also lies
/// within its own interval.
#[test]
fn the_intervals_of_fixed_seeds_contain_the_exact_probability() {
    let check = |name: &str, exact: f64, run: &dyn Fn(u64) -> Estimate| {
        let covered = (0..50)
            .filter(|&seed| {
                let e = run(seed);
                let i = e.interval.as_ref().unwrap();
                let p = e.probability.unwrap();
                assert!(i.low <= p && p <= i.high, "{name}, seed {seed}: {e:?}");
                covers(&e, exact)
            })
            .count();
        assert!(
            covered >= 40,
            "{name}: {covered}/50 intervals contain {exact}"
        );
    };
    for p in [3e-2, 1e-3, 1e-6] {
        let (g, exact) = one_parameter(p);
        assert!((exact - p).abs() <= 1e-12 * p);
        check(&format!("CE-IS, d = 1, P = {p}"), exact, &|seed| {
            let e = cross_entropy_is(&g, 1, &ce(4000), seed).unwrap();
            assert_eq!(e.evaluations, 4000);
            assert_eq!(
                e.interval.as_ref().unwrap().kind,
                IntervalKind::ImportanceSamplingClt
            );
            e
        });
        // Subset simulation's approximate interval is too narrow in one dimension at 10⁻⁶
        // (docs/estimators.md: 67 % coverage), so it is checked in 10 dimensions there.
        if p > 1e-6 {
            check(&format!("subset, d = 1, P = {p}"), exact, &|seed| {
                let e = subset_simulation(&g, 1, &subset(1000), seed).unwrap();
                assert_eq!(
                    e.interval.as_ref().unwrap().kind,
                    IntervalKind::SubsetLognormal
                );
                e
            });
        }
    }
    let (g, exact) = linear(10, 1e-3);
    check("subset, d = 10, P = 1e-3", exact, &|seed| {
        subset_simulation(&g, 10, &subset(1000), seed).unwrap()
    });
    let (g, exact) = linear(10, 1e-6);
    check("subset, d = 10, P = 1e-6", exact, &|seed| {
        subset_simulation(&g, 10, &subset(1000), seed).unwrap()
    });
    check("CE-IS, d = 10, P = 1e-6", exact, &|seed| {
        cross_entropy_is(&g, 10, &ce(4000), seed).unwrap()
    });
    let (g, exact) = one_parameter(3e-2);
    check("MC, d = 1, P = 3e-2", exact, &|seed| {
        monte_carlo(&g, 1, &MonteCarloConfig { samples: 20_000 }, seed).unwrap()
    });
}

/// At `P = 10⁻⁶` in 10 dimensions, the empirical relative RMS error `r` of each estimator over
/// 20 seeds would take plain Monte Carlo `(1 − P)/(P r²)` evaluations; both estimators use far
/// fewer (at least 50 times fewer).
#[test]
fn far_fewer_evaluations_than_monte_carlo_for_the_same_error() {
    let (g, exact) = linear(10, 1e-6);
    let runs: [(&str, Run); 2] = [
        (
            "subset",
            Box::new(|s| subset_simulation(&g, 10, &subset(1000), s).unwrap()),
        ),
        (
            "ce-is",
            Box::new(|s| cross_entropy_is(&g, 10, &ce(4000), s).unwrap()),
        ),
    ];
    for (name, run) in runs {
        let estimates: Vec<Estimate> = (0..20).map(&run).collect();
        let evaluations =
            estimates.iter().map(|e| e.evaluations).sum::<u64>() as f64 / estimates.len() as f64;
        let r2 = estimates
            .iter()
            .map(|e| ((e.probability.unwrap() - exact) / exact).powi(2))
            .sum::<f64>()
            / estimates.len() as f64;
        let mc = (1.0 - exact) / (exact * r2);
        assert!(
            evaluations * 50.0 <= mc,
            "{name}: {evaluations} evaluations, RMS error {}, MC would need {mc}",
            r2.sqrt()
        );
    }
}

#[test]
fn monte_carlo_counts_the_failures_of_its_documented_points() {
    let (g, _) = linear(3, 3e-2);
    let n = 5_000;
    let e = monte_carlo(&g, 3, &MonteCarloConfig { samples: n }, 9).unwrap();
    let mut rng = Rng::from_seed(9);
    let failures = (0..n)
        .filter(|_| {
            let z: Vec<f64> = (0..3).map(|_| rng.unit()).collect();
            g(&z).unwrap() <= 0.0
        })
        .count() as u64;
    assert_eq!(e.failures_seen, failures);
    assert_eq!(e.probability, Some(failures as f64 / n as f64));
    let i = e.interval.unwrap();
    assert_eq!((i.low, i.high), wilson_interval(failures, n));
    assert_eq!(i.kind, IntervalKind::Wilson);
}

#[test]
fn estimates_are_the_same_for_a_seed_whatever_the_thread_count() {
    let (g, _) = linear(10, 1e-4);
    let all = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            [
                subset_simulation(&g, 10, &subset(500), 3).unwrap(),
                cross_entropy_is(&g, 10, &ce(2000), 3).unwrap(),
                monte_carlo(&g, 10, &MonteCarloConfig { samples: 10_000 }, 3).unwrap(),
            ]
        })
    };
    let one = all(1);
    let two = all(2);
    let text = |e: &[Estimate; 3]| serde_json::to_string(e).unwrap();
    assert_eq!(text(&one), text(&two));
    assert_eq!(one, two);
    // A different seed gives a different run.
    let other = subset_simulation(&g, 10, &subset(500), 4).unwrap();
    assert_ne!(other.probability, one[0].probability);
}

#[test]
fn a_subset_simulation_out_of_levels_reports_an_upper_bound_only() {
    let (g, exact) = one_parameter(1e-6);
    let config = SubsetConfig {
        max_levels: 2,
        ..subset(1000)
    };
    let e = subset_simulation(&g, 1, &config, 0).unwrap();
    assert!(!e.reached_failure);
    assert_eq!(e.probability, None);
    assert_eq!(e.levels.len(), 2);
    let i = e.interval.unwrap();
    assert_eq!(i.kind, IntervalKind::SubsetUpperBound);
    assert_eq!(i.low, 0.0);
    // The bound is for P(g ≤ b₁) ≈ 10⁻², which contains the failure event.
    assert!(i.high >= exact && i.high > 1e-3, "{i:?}");
    assert!(e.evaluations <= config.max_evaluations());
}

#[test]
fn a_mostly_infinite_performance_function_stalls_instead_of_looping() {
    // 95 % of the cube is ruled out (g = +∞): the first threshold is +∞, no progress is possible.
    let g = |z: &[f64]| Ok(if z[0] < 0.95 { f64::INFINITY } else { 1.0 });
    let e = subset_simulation(&g, 2, &subset(100), 1).unwrap();
    assert!(!e.reached_failure);
    assert_eq!(e.probability, None);
    assert_eq!(e.evaluations, 100);
    // CE-IS handles +∞ as "not failing"; with no failure it has no interval.
    let e = cross_entropy_is(&g, 2, &ce(500), 1).unwrap();
    assert_eq!(e.probability, Some(0.0));
    assert!(e.interval.is_none());
    assert_eq!(e.evaluations, 500);
}

#[test]
fn bad_settings_and_failing_functions_are_clear_errors() {
    let (g, _) = one_parameter(1e-2);
    let config_error = |r: Result<Estimate, EstimateError>, field: &str| match r {
        Err(EstimateError::Config { field: f, .. }) => assert_eq!(f, field),
        other => panic!("expected a {field} error, got {other:?}"),
    };
    config_error(
        monte_carlo(&g, 1, &MonteCarloConfig { samples: 0 }, 0),
        "samples",
    );
    config_error(
        monte_carlo(&g, 0, &MonteCarloConfig { samples: 10 }, 0),
        "dimension",
    );
    config_error(
        subset_simulation(&g, 1, &subset(15), 0),
        "samples_per_level",
    );
    config_error(subset_simulation(&g, 1, &subset(0), 0), "samples_per_level");
    config_error(
        subset_simulation(
            &g,
            1,
            &SubsetConfig {
                p0: 0.7,
                ..subset(100)
            },
            0,
        ),
        "p0",
    );
    assert!(matches!(
        SubsetConfig::for_budget(0, None),
        Err(EstimateError::Config { .. })
    ));
    assert!(matches!(
        CrossEntropyConfig::for_budget(0, None),
        Err(EstimateError::Config { .. })
    ));
    assert!(matches!(
        CrossEntropyConfig::for_budget(100, Some(50)),
        Err(EstimateError::Config { ref field, .. }) if field == "budget"
    ));

    let nan = |z: &[f64]| Ok(if z[0] > 0.5 { f64::NAN } else { 1.0 });
    match monte_carlo(&nan, 1, &MonteCarloConfig { samples: 100 }, 0) {
        Err(EstimateError::Performance { point, message }) => {
            assert!(point[0] > 0.5);
            assert!(message.contains("NaN"));
        }
        other => panic!("{other:?}"),
    }
    let failing = |z: &[f64]| {
        if z[0] > 0.9 {
            Err(format!("no world at {}", z[0]))
        } else {
            Ok(1.0)
        }
    };
    for r in [
        subset_simulation(&failing, 1, &subset(100), 0),
        cross_entropy_is(&failing, 1, &ce(500), 0),
    ] {
        match r {
            Err(EstimateError::Performance { point, message }) => {
                assert!(point[0] > 0.9 && message.starts_with("no world at"));
            }
            other => panic!("{other:?}"),
        }
    }
}

/// The failure depends on one coordinate of 63 (a spec's space has many slots the failure does
/// not depend on). CE-IS shifts only the coordinates whose elite shift is significant, so its
/// weights stay tame: with 2,000 evaluations at `P = 3 %` at least 40 of 50 intervals contain
/// `P`, none is degenerate, and the estimates are within a factor 1.5 of `P`. (Shifting all 63
/// coordinates with 20 elites per stage gave estimates of 10⁻¹⁷ to 10⁻⁴ on such spaces.)
#[test]
fn ce_is_in_many_dimensions_shifts_only_what_matters() {
    let p = 3e-2;
    let b = -quantile(p);
    let g = move |z: &[f64]| Ok(b - quantile(z[0]));
    let exact = upper_tail(b);
    let mut covered = 0;
    for seed in 0..50 {
        let e = cross_entropy_is(&g, 63, &ce(2000), seed).unwrap();
        assert_eq!(e.degenerate, Some(false), "seed {seed}: {e:?}");
        let q = e.probability.unwrap();
        assert!(q > exact / 1.5 && q < exact * 1.5, "seed {seed}: {q}");
        let shifted = e.final_stage.as_ref().unwrap().shifted;
        assert!(
            (1..=10).contains(&shifted),
            "seed {seed}: {shifted} shifted"
        );
        covered += usize::from(covers(&e, exact));
    }
    assert!(covered >= 40, "{covered}/50 intervals contain {exact}");
}

/// Below the minimum effective sample size the estimate is flagged degenerate and its interval
/// is Hoeffding's non-asymptotic one for terms bounded by `1/α`: wider than the central-limit
/// interval of the same run, and it holds (at least 48 of 50 contain `P`).
#[test]
fn a_degenerate_ce_is_estimate_says_so_and_gets_a_wide_interval() {
    let (g, exact) = one_parameter(1e-3);
    let strict = CrossEntropyConfig {
        min_ess: 1e12,
        ..ce(4000)
    };
    let mut covered = 0;
    for seed in 0..50 {
        let e = cross_entropy_is(&g, 1, &strict, seed).unwrap();
        let usual = cross_entropy_is(&g, 1, &ce(4000), seed).unwrap();
        assert_eq!(e.probability, usual.probability);
        assert_eq!(e.degenerate, Some(true));
        let i = e.interval.as_ref().unwrap();
        assert_eq!(i.kind, IntervalKind::ImportanceSamplingDegenerate);
        let j = usual.interval.as_ref().unwrap();
        assert!(i.low <= j.low && j.high <= i.high, "{i:?} vs {j:?}");
        covered += usize::from(covers(&e, exact));
    }
    assert!(
        covered >= 48,
        "{covered}/50 degenerate intervals contain {exact}"
    );
}

/// With a budget, subset simulation continues as plain Monte Carlo when level 0 shows a rate
/// that Monte Carlo measures better (a few percent): the Wilson interval of fresh points, the
/// whole budget used, and the intervals hold. At `10⁻⁶` it stays subset simulation.
#[test]
fn subset_simulation_with_a_budget_is_monte_carlo_where_that_is_better() {
    let (g, exact) = one_parameter(3e-2);
    let config = SubsetConfig::for_budget(2000, None).unwrap();
    let mut covered = 0;
    for seed in 0..50 {
        let e = subset_simulation(&g, 1, &config, seed).unwrap();
        assert_eq!(e.interval.as_ref().unwrap().kind, IntervalKind::Wilson);
        assert_eq!(e.evaluations, 2000);
        covered += usize::from(covers(&e, exact));
    }
    assert!(covered >= 40, "{covered}/50 intervals contain {exact}");
    let (g, _) = linear(10, 1e-6);
    for seed in 0..5 {
        let config = SubsetConfig::for_budget(12_000, None).unwrap();
        let e = subset_simulation(&g, 10, &config, seed).unwrap();
        assert_ne!(e.interval.as_ref().unwrap().kind, IntervalKind::Wilson);
        assert!(e.levels.len() > 1);
    }
}
