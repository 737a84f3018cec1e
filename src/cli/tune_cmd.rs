//! `cavf tune SPEC --controller KIND --trials N --seed S --out DIR`: a baseline's documented
//! parameters tuned by CMA-ES on a range of generated worlds ([`crate::campaign::tune`]); writes
//! `DIR/controller.json` (the tuned `controller` section) and `DIR/tune.json` (every trial).
//! `cavf compare --tuned DIR` evaluates the section on a disjoint seed range.

use std::path::{Path, PathBuf};

use clap::Args;
use rayon::prelude::*;

use super::args::parse_controller;
use super::{CliError, emit};
use crate::campaign::tune::{
    CONTROLLER_JSON, DEFAULT_FIRST_SEED, TUNE_JSON, TuneSetup, Tuning, check, tune,
};
use crate::campaign::{CampaignSpec, WorldResult, generate, load_spec, seed_range};
use crate::controllers::ControllerKind;
use crate::output::write_bytes_atomically;
use crate::run::{FileRun, run_world_file};
use crate::world::WorldFile;

/// Arguments of `cavf tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// A campaign spec (JSON file), or `2d` / `3d` for the built-in default specs.
    pub spec: String,
    /// The controller kind to tune: nominal, modulation, cbf, apf or orca.
    #[arg(long, value_parser = parse_controller)]
    pub controller: ControllerKind,
    /// Trials, the defaults included (≥ 1).
    #[arg(long, default_value_t = 100)]
    pub trials: usize,
    /// The optimizer's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The first seed of the tuning range.
    #[arg(long, default_value_t = DEFAULT_FIRST_SEED)]
    pub first_seed: u64,
    /// Worlds per trial (seeds `first-seed .. first-seed + count`).
    #[arg(long, default_value_t = 200)]
    pub count: u64,
    /// Worker threads (0: one per core); the results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// The output directory.
    #[arg(long)]
    pub out: PathBuf,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::input(e.to_string())
}

/// The spec of a SPEC argument (`2d`, `3d` or a file).
pub fn spec_of(text: &str) -> Result<CampaignSpec, CliError> {
    match text {
        "2d" => Ok(CampaignSpec::default_for(2)),
        "3d" => Ok(CampaignSpec::default_for(3)),
        path => load_spec(Path::new(path)).map_err(bad),
    }
}

/// Reads `DIR/tune.json` and checks `DIR/controller.json` against its best trial.
pub fn read_tuning(dir: &Path) -> Result<Tuning, CliError> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path)
            .map_err(|e| bad(format!("{}: {e}", path.display())))
            .map(|text| (path, text))
    };
    let (path, text) = read(TUNE_JSON)?;
    let tuning: Tuning =
        serde_json::from_str(&text).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    if tuning.best >= tuning.trials.len() {
        return Err(bad(format!(
            "{}: best = {} but there are {} trials",
            path.display(),
            tuning.best,
            tuning.trials.len()
        )));
    }
    let (path, text) = read(CONTROLLER_JSON)?;
    let section: crate::controllers::ControllerParams =
        serde_json::from_str(&text).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    section
        .validate()
        .map_err(|e| bad(format!("{}: {e}", path.display())))?;
    if section != tuning.best_trial().controller {
        return Err(bad(format!(
            "{}: not the best trial of {TUNE_JSON}",
            path.display()
        )));
    }
    Ok(tuning)
}

/// `cavf tune`: exit 0 when the tuning ran, 2 on bad input (nothing written).
pub fn tune_cmd(args: &TuneArgs) -> Result<i32, CliError> {
    let setup = TuneSetup {
        kind: args.controller,
        spec: spec_of(&args.spec)?,
        first_seed: args.first_seed,
        count: args.count,
        trials: args.trials,
        seed: args.seed,
    };
    check(&setup).map_err(bad)?;
    setup.spec.check("campaign spec").map_err(bad)?;
    if !setup.kind.supports(setup.spec.dimension) {
        return Err(bad(format!(
            "--controller {}: runs in 2D worlds only, and the spec is {}D",
            setup.kind, setup.spec.dimension
        )));
    }
    let seeds = seed_range(args.first_seed, args.count).map_err(bad)?;
    // Every world is generated before any is run.
    let worlds: Vec<(u64, WorldFile)> = seeds
        .iter()
        .map(|&s| generate(&setup.spec, s).map(|w| (s, w)))
        .collect::<Result<_, _>>()
        .map_err(bad)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs)
        .build()
        .map_err(bad)?;
    let mut done = 0usize;
    let evaluate = |params: &crate::controllers::ControllerParams| -> Vec<WorldResult> {
        let how = FileRun {
            controller: Some(*params),
            ..FileRun::default()
        };
        let results: Vec<WorldResult> = pool.install(|| {
            worlds
                .par_iter()
                .map(|(seed, w)| match run_world_file(w, &how) {
                    Ok((report, effort)) => WorldResult::from_report(*seed, w, &report, effort),
                    Err(message) => WorldResult::from_error(*seed, &w.name, message),
                })
                .collect()
        });
        done += 1;
        let passed = results.iter().filter(|r| r.passed()).count();
        eprintln!(
            "trial {done}/{}: {passed}/{} passed",
            args.trials,
            results.len()
        );
        results
    };
    let tuning = tune(&setup, evaluate).map_err(bad)?;
    std::fs::create_dir_all(&args.out).map_err(|e| bad(format!("{}: {e}", args.out.display())))?;
    let best = tuning.best_trial();
    let mut section = serde_json::to_string_pretty(&best.controller).map_err(bad)?;
    section.push('\n');
    let mut record = serde_json::to_string_pretty(&tuning).map_err(bad)?;
    record.push('\n');
    write_bytes_atomically(&args.out.join(TUNE_JSON), record.as_bytes()).map_err(bad)?;
    write_bytes_atomically(&args.out.join(CONTROLLER_JSON), section.as_bytes()).map_err(bad)?;
    let default = &tuning.trials[0];
    let line = |name: &str, t: &crate::campaign::tune::Trial| {
        format!(
            "{name:<8} trial {:>4}  success {:>5}/{:<5} ({:6.2} %)  mean effort {}\n",
            t.trial,
            t.successes,
            t.worlds,
            100.0 * t.success_rate,
            t.mean_effort.map_or("—".into(), |e| format!("{e:.4e}")),
        )
    };
    emit(&format!(
        "{} on seeds {} .. {} ({} trials, CMA-ES seed {})\n",
        tuning.controller,
        args.first_seed,
        args.first_seed + args.count,
        tuning.trials.len(),
        args.seed
    ))?;
    emit(&line("default", default))?;
    emit(&line("tuned", best))?;
    emit(&format!("tuned    {section}"))?;
    emit(&format!(
        "outputs  {} ({CONTROLLER_JSON}, {TUNE_JSON})\n",
        args.out.display()
    ))?;
    Ok(0)
}
