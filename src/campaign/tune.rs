//! Tuning a baseline's documented parameters on a range of generated worlds (`cavf tune`).
//!
//! Each controller kind's tunable parameters and their ranges are the table [`tunable`] (one
//! place for every kind). A point `x ∈ [0, 1]^d` of the search maps to the parameters
//! log-uniformly, `θ_i = low_i (high_i/low_i)^{x_i}`, rounded to 4 significant digits (so that
//! the written `controller` section is the one evaluated), over the kind's defaults.
//!
//! A trial evaluates one parameter set on every world of the tuning range. Its objective,
//! minimised, is lexicographic in one number:
//!
//! `J = (worlds − successes) + E/(E + E₀)`,
//!
//! with `E` the mean control effort `∫‖u‖² dt` over the worlds that report one and `E₀` the
//! defaults' (trial 0). The second term lies in `[0, 1)`, so one more success always beats any
//! saving of effort, and among equal success counts the smaller effort wins.
//!
//! Trial 0 is the defaults; the others are proposed by the CMA-ES of falsification
//! ([`crate::search::cmaes::CmaEs`]), told each complete generation. The best trial is the
//! smallest `J` (the earliest among equals), so the tuned parameters are at least as good as
//! the defaults on the tuning range by construction. Everything is a function of the seeds:
//! the same arguments give the same trials, bit for bit, whatever the number of threads.

use serde::{Deserialize, Serialize};

use crate::controllers::{ControllerKind, ControllerParams};
use crate::rng::Rng;
use crate::search::Optimizer;
use crate::search::cmaes::CmaEs;

use super::results::WorldResult;
use super::spec::CampaignSpec;

/// `tune.json`'s file name.
pub const TUNE_JSON: &str = "tune.json";
/// The file of the tuned `controller` section.
pub const CONTROLLER_JSON: &str = "controller.json";
/// The first seed of the default tuning range (far from compare's default test seeds 0..).
pub const DEFAULT_FIRST_SEED: u64 = 1_000_000;

/// One tunable parameter: its key in the `controller` section and its range (log-uniform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tunable {
    /// The key in the world file's `controller` section.
    pub name: &'static str,
    /// The smallest value (> 0).
    pub low: f64,
    /// The largest value.
    pub high: f64,
}

impl Tunable {
    /// The value at `x ∈ [0, 1]`: `low (high/low)^x`, rounded to 4 significant digits.
    pub fn value(&self, x: f64) -> f64 {
        let v = self.low * (self.high / self.low).powf(x.clamp(0.0, 1.0));
        round4(v).clamp(self.low, self.high)
    }
}

fn round4(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = v.abs().log10().floor() as i32 - 3;
    let scale = 10f64.powi(e);
    (v / scale).round() * scale
}

const fn t(name: &'static str, low: f64, high: f64) -> Tunable {
    Tunable { name, low, high }
}

/// The tunable parameters of every kind and their ranges (docs/comparison.md, "Tuned
/// baselines"): the gains of each law, over about two decades around its default. The CAVF's
/// parameters are the world's `field` and `control` sections, not a `controller` section, and
/// are not tuned here; a kind without a row has nothing to tune.
pub fn tunable(kind: ControllerKind) -> &'static [Tunable] {
    const NOMINAL: &[Tunable] = &[t("kp", 0.25, 16.0), t("kv", 0.25, 16.0)];
    const MODULATION: &[Tunable] = &[
        t("rho", 0.25, 4.0),
        t("k_f", 0.25, 8.0),
        t("tracking_gain", 0.5, 16.0),
    ];
    const CBF: &[Tunable] = &[
        t("kp", 0.5, 16.0),
        t("kv", 0.5, 16.0),
        t("alpha", 0.25, 32.0),
        t("horizon", 0.25, 4.0),
    ];
    const APF: &[Tunable] = &[
        t("kp", 0.5, 16.0),
        t("kv", 0.5, 16.0),
        t("eta_scale", 0.05, 20.0),
    ];
    const ORCA: &[Tunable] = &[
        t("k_f", 0.25, 8.0),
        t("k_v", 0.5, 16.0),
        t("time_horizon", 0.25, 8.0),
        t("wall_time_horizon", 0.25, 8.0),
    ];
    match kind.name() {
        "nominal" => NOMINAL,
        "orca" => ORCA,
        "modulation" => MODULATION,
        "cbf" => CBF,
        "apf" => APF,
        _ => &[],
    }
}

/// Why tuning cannot start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TuneError {
    /// `--trials 0`.
    #[error("--trials: give at least 1 trial")]
    NoTrials,
    /// An empty tuning range.
    #[error("--count: give at least 1 world per trial")]
    NoWorlds,
    /// A kind without tunable parameters.
    #[error(
        "--controller {0}: no tunable parameters are documented for it (tunable: nominal, modulation, cbf, apf, orca)"
    )]
    NotTunable(String),
    /// A point that does not make valid parameters (a table out of step with the kind).
    #[error("{kind}: the tuned parameters are not a valid controller section: {message}")]
    BadParameters {
        /// The kind.
        kind: String,
        /// What serde or the validation said.
        message: String,
    },
}

/// The parameters of `kind` at `point` (one coordinate per [`tunable`] row), over the defaults.
pub fn parameters_at(kind: ControllerKind, point: &[f64]) -> Result<ControllerParams, TuneError> {
    let bad = |message: String| TuneError::BadParameters {
        kind: kind.name().to_string(),
        message,
    };
    let mut section = serde_json::to_value(kind.defaults()).map_err(|e| bad(e.to_string()))?;
    for (row, x) in tunable(kind).iter().zip(point) {
        section[row.name] = serde_json::json!(row.value(*x));
    }
    let params: ControllerParams =
        serde_json::from_value(section).map_err(|e| bad(e.to_string()))?;
    params.validate().map_err(|e| bad(e.to_string()))?;
    Ok(params)
}

/// One trial: a parameter set and its score on the tuning range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// Its index (0: the defaults).
    pub trial: usize,
    /// The point of `[0, 1]^d` (null for the defaults).
    pub point: Option<Vec<f64>>,
    /// The `controller` section evaluated.
    pub controller: ControllerParams,
    /// Worlds run.
    pub worlds: u64,
    /// Worlds that passed.
    pub successes: u64,
    /// `successes / worlds`.
    pub success_rate: f64,
    /// Mean `∫‖u‖² dt` over the worlds that report it (null: none does).
    pub mean_effort: Option<f64>,
    /// The objective `J` (module docs), minimised.
    pub objective: f64,
}

/// Successes and mean effort of `results`.
pub fn score(results: &[WorldResult]) -> (u64, u64, Option<f64>) {
    let worlds = results.len() as u64;
    let successes = results.iter().filter(|r| r.passed()).count() as u64;
    let efforts: Vec<f64> = results.iter().filter_map(|r| r.control_effort).collect();
    let mean = (!efforts.is_empty()).then(|| efforts.iter().sum::<f64>() / efforts.len() as f64);
    (worlds, successes, mean)
}

/// `J` of a score against the defaults' mean effort `reference` (module docs).
pub fn objective(worlds: u64, successes: u64, effort: Option<f64>, reference: Option<f64>) -> f64 {
    let e0 = reference
        .filter(|e| e.is_finite() && *e > 0.0)
        .unwrap_or(1.0);
    let term = match effort {
        Some(e) if e.is_finite() && e >= 0.0 => e / (e + e0),
        _ => 1.0 - f64::EPSILON,
    };
    (worlds - successes) as f64 + term
}

/// A tuned parameter's range as `tune.json` records it (log-uniform).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterRange {
    /// The key in the `controller` section.
    pub name: String,
    /// The smallest value.
    pub low: f64,
    /// The largest value.
    pub high: f64,
}

/// The record of a tuning (`tune.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tuning {
    /// The kind tuned.
    pub controller: String,
    /// The campaign spec of the worlds.
    pub spec: CampaignSpec,
    /// The first seed of the tuning range.
    pub first_seed: u64,
    /// Worlds per trial (seeds `first_seed .. first_seed + count`).
    pub count: u64,
    /// The optimizer (`cmaes`).
    pub method: String,
    /// The optimizer's seed.
    pub seed: u64,
    /// The objective, in words.
    pub objective: String,
    /// The parameters tuned and their ranges.
    pub parameters: Vec<ParameterRange>,
    /// Every trial, in order.
    pub trials: Vec<Trial>,
    /// The index of the best trial.
    pub best: usize,
}

impl Tuning {
    /// The best trial.
    pub fn best_trial(&self) -> &Trial {
        &self.trials[self.best]
    }

    /// Whether the tuning range meets `seed .. seed + count` (for the same spec).
    pub fn overlaps(&self, seed: u64, count: u64) -> bool {
        let end = self.first_seed.saturating_add(self.count);
        seed < end && self.first_seed < seed.saturating_add(count)
    }
}

/// What to tune, where.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneSetup {
    /// The kind.
    pub kind: ControllerKind,
    /// The worlds' spec.
    pub spec: CampaignSpec,
    /// The first seed of the tuning range.
    pub first_seed: u64,
    /// Worlds per trial.
    pub count: u64,
    /// Trials (≥ 1, the defaults included).
    pub trials: usize,
    /// The optimizer's seed.
    pub seed: u64,
}

/// Checks `setup` before anything runs.
pub fn check(setup: &TuneSetup) -> Result<(), TuneError> {
    if setup.trials == 0 {
        return Err(TuneError::NoTrials);
    }
    if setup.count == 0 {
        return Err(TuneError::NoWorlds);
    }
    if tunable(setup.kind).is_empty() {
        return Err(TuneError::NotTunable(setup.kind.name().to_string()));
    }
    Ok(())
}

/// Tunes `setup.kind`: trial 0 the defaults, then CMA-ES (module docs). `evaluate` runs one
/// parameter set on every world of the tuning range and returns the results in any order.
pub fn tune<F>(setup: &TuneSetup, mut evaluate: F) -> Result<Tuning, TuneError>
where
    F: FnMut(&ControllerParams) -> Vec<WorldResult>,
{
    check(setup)?;
    let kind = setup.kind;
    let rows = tunable(kind);
    let mut trials: Vec<Trial> = Vec::with_capacity(setup.trials);
    let mut reference = None;
    let mut run = |trial: usize, point: Option<Vec<f64>>, params: ControllerParams| {
        let (worlds, successes, effort) = score(&evaluate(&params));
        if trial == 0 {
            reference = effort;
        }
        Trial {
            trial,
            point,
            controller: params,
            worlds,
            successes,
            success_rate: successes as f64 / worlds.max(1) as f64,
            mean_effort: effort,
            objective: objective(worlds, successes, effort, reference),
        }
    };
    trials.push(run(0, None, kind.defaults()));
    let mut rng = Rng::from_seed(setup.seed);
    let mut es = CmaEs::new(rows.len(), &mut rng);
    while trials.len() < setup.trials {
        let points = es.ask(&mut rng);
        let mut values = Vec::with_capacity(points.len());
        for p in &points {
            if trials.len() >= setup.trials {
                break;
            }
            let params = parameters_at(kind, p)?;
            let trial = run(trials.len(), Some(p.clone()), params);
            values.push(trial.objective);
            trials.push(trial);
        }
        es.tell(&points[..values.len()], &values);
    }
    let best = (0..trials.len())
        .min_by(|&a, &b| {
            trials[a]
                .objective
                .total_cmp(&trials[b].objective)
                .then(a.cmp(&b))
        })
        .unwrap_or(0);
    Ok(Tuning {
        controller: kind.name().to_string(),
        spec: setup.spec.clone(),
        first_seed: setup.first_seed,
        count: setup.count,
        method: "cmaes".to_string(),
        seed: setup.seed,
        objective: "failures + E/(E + E0): E the mean control effort, E0 the defaults' \
                    (success first, then effort)"
            .to_string(),
        parameters: rows
            .iter()
            .map(|r| ParameterRange {
                name: r.name.to_string(),
                low: r.low,
                high: r.high,
            })
            .collect(),
        trials,
        best,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row of the table is a key of its kind's section, and both ends are valid.
    #[test]
    fn every_row_is_a_valid_parameter() {
        for kind in ControllerKind::ALL {
            let d = tunable(kind).len();
            for x in [0.0, 0.5, 1.0] {
                if d > 0 {
                    parameters_at(kind, &vec![x; d]).unwrap();
                }
            }
        }
    }

    #[test]
    fn the_objective_puts_success_first() {
        // One more success beats any effort.
        assert!(objective(10, 9, Some(1e12), Some(1.0)) < objective(10, 8, Some(0.0), Some(1.0)));
        assert!(objective(10, 9, Some(1.0), Some(1.0)) < objective(10, 9, Some(2.0), Some(1.0)));
        assert_eq!(round4(1234.567), 1235.0);
        // 4 significant digits, up to the binary representation of the scaled product.
        assert!((round4(0.012_345_6) - 0.01235).abs() < 1e-15);
    }

    #[test]
    fn overlap_is_of_half_open_ranges() {
        let t = Tuning {
            controller: "cbf".into(),
            spec: CampaignSpec::default_for(2),
            first_seed: 100,
            count: 50,
            method: "cmaes".into(),
            seed: 0,
            objective: String::new(),
            parameters: vec![],
            trials: vec![],
            best: 0,
        };
        assert!(!t.overlaps(0, 100));
        assert!(t.overlaps(0, 101));
        assert!(t.overlaps(149, 10));
        assert!(!t.overlaps(150, 10));
    }
}
