//! `cavf falsify SPEC|WORLD --controller KIND --budget N --seed S --out DIR`: the search of
//! [`crate::search::falsify()`] wired to the simulator (Rapier, oracle and certificate on).

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::args::controller_parser;
use super::{CliError, emit};
use crate::campaign::CampaignSpec;
use crate::controllers::ControllerKind;
use crate::run::{FileRun, run_world_file};
use crate::search::falsify_output::{FALSIFY_FILE, FIGURE_FILE, write_outputs};
use crate::search::{FalsifyOptions, Method, Objective, SearchSpace, Until, falsify};

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// CMA-ES.
    Cmaes,
    /// The cross-entropy method.
    Ce,
    /// Uniform random search.
    Random,
    /// All three, each with the whole budget.
    All,
}

/// `--until`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UntilArg {
    /// Stop at the first falsification.
    First,
    /// Spend the whole budget, looking for the lowest robustness.
    Budget,
}

/// `--objective`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveArg {
    /// The certified minimum clearance.
    Clearance,
    /// The clearance and the goal (a missed goal falsifies too).
    Liveness,
}

/// Arguments of `cavf falsify`.
#[derive(Debug, Args)]
pub struct FalsifyArgs {
    /// A campaign spec, or a world file with a `parameters` section (docs/search.md); default:
    /// the built-in spec of `--dimension`.
    pub source: Option<PathBuf>,
    /// The dimension of the built-in default spec (when no SPEC is given).
    #[arg(long, default_value_t = 2)]
    pub dimension: usize,
    /// Run this controller (with its defaults) instead of the world's `controller` section.
    #[arg(long, value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// Evaluations per method (≥ 1).
    #[arg(long, default_value_t = 1000)]
    pub budget: usize,
    /// The seed of the search.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The search method.
    #[arg(long, value_enum, default_value_t = MethodArg::Cmaes)]
    pub method: MethodArg,
    /// When to stop.
    #[arg(long, value_enum, default_value_t = UntilArg::First)]
    pub until: UntilArg,
    /// What is minimised.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Clearance)]
    pub objective: ObjectiveArg,
    /// Worker threads (0: one per core); the results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
}

/// The search space of the arguments.
pub fn space_of(
    source: &Option<PathBuf>,
    dimension: usize,
) -> Result<(SearchSpace, String), CliError> {
    match source {
        Some(path) => SearchSpace::load(path)
            .map(|s| (s, path.display().to_string()))
            .map_err(CliError::input),
        None => match dimension {
            2 | 3 => SearchSpace::of_spec(CampaignSpec::default_for(dimension), "built-in spec")
                .map(|s| (s, format!("built-in {dimension}D spec")))
                .map_err(CliError::input),
            d => Err(CliError::input(format!("--dimension {d}: must be 2 or 3"))),
        },
    }
}

/// `cavf falsify`: exit 0 when the search ran (whatever it found), 2 on bad input (nothing
/// written).
pub fn falsify_cmd(args: &FalsifyArgs) -> Result<i32, CliError> {
    if args.budget == 0 {
        return Err(CliError::input("--budget 0: the budget must be at least 1"));
    }
    let (space, source) = space_of(&args.source, args.dimension)?;
    if space.dimension() == 0 {
        return Err(CliError::input(format!(
            "{source}: the search space is empty"
        )));
    }
    let methods = match args.method {
        MethodArg::Cmaes => vec![Method::Cmaes],
        MethodArg::Ce => vec![Method::Ce],
        MethodArg::Random => vec![Method::Random],
        MethodArg::All => Method::ALL.to_vec(),
    };
    let options = FalsifyOptions {
        methods,
        budget: args.budget,
        seed: args.seed,
        until: match args.until {
            UntilArg::First => Until::First,
            UntilArg::Budget => Until::Budget,
        },
        objective: match args.objective {
            ObjectiveArg::Clearance => Objective::Clearance,
            ObjectiveArg::Liveness => Objective::Liveness,
        },
        jobs: args.jobs,
    };
    let total = (args.budget * options.methods.len()) as u64;
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} evaluations [{elapsed_precise}, eta {eta}]",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let controller = args.controller;
    let how = FileRun {
        controller: controller.map(ControllerKind::defaults),
        ..FileRun::default()
    };
    let simulate = |w: &crate::world::WorldFile| run_world_file(w, &how).map(|(report, _)| report);
    let runs = falsify(&space, &options, &simulate, &|n| bar.inc(n)).map_err(CliError::input)?;
    bar.finish_and_clear();
    write_outputs(&args.out, &source, &space, &options, controller, &runs)
        .map_err(CliError::input)?;
    let mut table = format!(
        "{:<8} {:>11} {:>12} {:>16}  {:<10} {}\n",
        "method", "simulations", "to first", "best robustness", "verdict", "best world"
    );
    for r in &runs {
        let best = r.best_evaluation();
        table.push_str(&format!(
            "{:<8} {:>11} {:>12} {:>16}  {:<10} {}\n",
            r.method.name(),
            r.simulations,
            r.first_falsification
                .as_ref()
                .map_or("—".to_string(), |f| f.simulations.to_string()),
            best.map_or("—".to_string(), |b| format!("{:.6}", b.robustness)),
            best.map_or("—", |b| b.verdict.name()),
            if best.is_some_and(|b| b.verdict != crate::search::Outcome::Infeasible) {
                crate::search::falsify_output::best_file(r.method.name())
            } else {
                "—".to_string()
            }
        ));
    }
    emit(&table)?;
    emit(&format!(
        "outputs  {} ({FALSIFY_FILE}, {FIGURE_FILE}, best-METHOD.json)\n",
        args.out.display()
    ))?;
    Ok(0)
}
