//! `cavf campaign SPEC --estimator mc|subset|ce-is --budget N`: the collision rate of a spec
//! estimated in its search space ([`crate::estimate::rate`]), written to `OUT/estimate.json`.

use super::args::CampaignArgs;
use super::{CliError, emit};
use crate::campaign::{CampaignSpec, load_spec};
use crate::estimate::EstimateError;
use crate::estimate::rate::{RateOptions, RateReport, estimate_rate};
use crate::run::{FileRun, run_world_file};
use crate::search::SearchSpace;

/// The output file.
pub const ESTIMATE_FILE: &str = "estimate.json";

/// Runs the estimator of `args` (exit 0), or exit 2 on bad input with nothing written: a world
/// file instead of a spec, a budget of 0, settings the estimator cannot use. A simulation that
/// fails is exit 1.
pub fn estimate(args: &CampaignArgs) -> Result<i32, CliError> {
    let estimator = args.estimator.expect("called with --estimator").into();
    let budget = args.budget.unwrap_or(0);
    if budget == 0 {
        return Err(CliError::input("--budget 0: must be at least 1"));
    }
    let file = args
        .spec
        .as_ref()
        .map_or_else(|| "campaign spec".to_string(), |p| p.display().to_string());
    if let Some(path) = &args.spec
        && is_world_file(path)
    {
        return Err(CliError::input(format!(
            "{file}: top level: an estimator needs a campaign spec, and this is a world file (it has a `goal`)"
        )));
    }
    let mut spec = match &args.spec {
        Some(path) => load_spec(path).map_err(|e| CliError::input(e.to_string()))?,
        None => match args.dimension {
            2 | 3 => CampaignSpec::default_for(args.dimension),
            d => return Err(CliError::input(format!("--dimension {d}: must be 2 or 3"))),
        },
    };
    super::variant::apply_sections(&mut spec.field, &mut spec.control, args.variant);
    let space = SearchSpace::of_spec(spec, &file).map_err(CliError::input)?;
    let options = RateOptions {
        estimator,
        budget,
        seed: args.seed,
        level_samples: args.level_samples,
    };
    let controller = args.controller.unwrap_or_default();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs)
        .build()
        .map_err(|e| CliError::input(format!("--jobs {}: {e}", args.jobs)))?;
    let simulate = |w: &crate::world::WorldFile| {
        let how = FileRun {
            controller: args
                .controller
                .map(crate::controllers::ControllerKind::defaults),
            limits: args.load.options().limits,
            max_wall_time: args.max_wall_time,
            ..FileRun::default()
        };
        run_world_file(w, &how).map(|(report, _)| report)
    };
    let report = pool
        .install(|| estimate_rate(&space, &file, controller.name(), &simulate, &options))
        .map_err(|e| match e {
            EstimateError::Config { field, message } => {
                CliError::input(format!("{}: {message}", flag_of(&field)))
            }
            EstimateError::Performance { .. } => CliError {
                code: 1,
                message: e.to_string(),
            },
        })?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::input(format!("{}: {e}", args.out.display())))?;
    let json = serde_json::to_string_pretty(&report).expect("an estimate serialises") + "\n";
    crate::output::write_bytes_atomically(&args.out.join(ESTIMATE_FILE), json.as_bytes())
        .map_err(|e| CliError::input(e.to_string()))?;
    emit(&describe(&report))?;
    emit(&format!(
        "outputs                {}\n",
        args.out.join(ESTIMATE_FILE).display()
    ))?;
    Ok(0)
}

/// Whether `path` holds a world file (a JSON object with a `goal`) rather than a spec.
fn is_world_file(path: &std::path::Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("goal").is_some())
}

/// The command-line flag of an estimator setting.
fn flag_of(field: &str) -> &str {
    match field {
        "samples_per_level" | "samples_per_stage" => "--level-samples",
        "budget" | "--budget" => "--budget",
        other => other,
    }
}

/// A short table of the estimate.
fn describe(r: &RateReport) -> String {
    let num = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v:.4e}"));
    format!(
        "estimator              {}\ncollision rate         {} (95 %: {} .. {}; {})\nsimulations            {} ({} points, {} infeasible)\noutcomes               {} contact, {} undecided, {} numerical (counted as collisions), {} clear\nfeasible fraction      {:.4}\n",
        serde_json::to_value(r.estimator)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        num(r.rate.estimate),
        num(Some(r.rate.low)),
        num(r.rate.high),
        r.rate.interval_kind,
        r.simulations,
        r.outcomes.evaluations,
        r.outcomes.infeasible,
        r.outcomes.contacts,
        r.outcomes.undecided,
        r.outcomes.errors,
        r.outcomes.clear,
        r.feasible.estimate,
    ) + &importance_line(&r.joint)
}

/// CE-IS: the effective sample size of the final stage's failures, and whether the estimate
/// is degenerate (then its interval is the wide non-asymptotic one).
fn importance_line(e: &crate::estimate::Estimate) -> String {
    match e.degenerate {
        None => String::new(),
        Some(degenerate) => format!(
            "effective samples      {:.1}{}\n",
            e.effective_sample_size.unwrap_or(0.0),
            if degenerate {
                " (degenerate: too few to trust a central-limit interval; the interval is Hoeffding's bound for weights ≤ 1/α)"
            } else {
                ""
            }
        ),
    }
}
