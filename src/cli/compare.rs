//! `cavf compare` and `cavf compare-merge`: several controllers on the same worlds, judged by
//! the same oracle, summarised side by side (see [`crate::campaign::compare`]).
//!
//! Worlds are named worlds (files or built-in names; default: every built-in world; a world's
//! "seed" is its index in the list) or a campaign spec with a seed range. Each controller's
//! results go to `DIR/<controller>/` as a campaign directory (`results.jsonl`, `summary.json`,
//! `min_clearance.svg`, and for a spec `spec.json` and `failures/`), so that `--shard` and
//! `compare-merge` work as for campaigns; `DIR/compare.json`, `compare.md`, `rates.svg` and
//! `clearance.svg` hold the comparison.

use std::path::{Path, PathBuf};

use clap::Args;
use rayon::prelude::*;

use super::CliError;
use super::args::{LoadArgs, parse_controller, parse_wall_time};
use crate::campaign::compare::{COMPARE_JSON, Comparison};
use crate::campaign::compare_figure::{plot_clearances, plot_rates};
use crate::campaign::tune::TUNE_JSON;
use crate::campaign::{
    CampaignSpec, RESULTS_FILE, Shard, WorldResult, load_spec, merge_dirs, read_results,
    run_campaign, seed_range, write_results, write_summary_files,
};
use crate::controllers::modulation::{ModulationParams, ModulationVariant};
use crate::controllers::{ControllerKind, ControllerParams};
use crate::output::Report;
use crate::run::{BackendKind, FileRun, RunOptions, run_world_file};
use crate::world::{
    Limits, LoadOptions, WorldFile, builtin, builtin_worlds, load_world_with, parse_world_with,
};

/// Arguments of `cavf compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The controllers, comma-separated (each with its defaults); `cavf-dhdt` is the CAVF with
    /// the explicit `∂h/∂t` (`control.time_derivative`), `modulation-huber` the modulation
    /// with the law of Huber's library (`"variant": "huber"`).
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = parse_entry,
        default_value = "cavf,modulation,cbf,apf,nominal"
    )]
    pub controllers: Vec<Entry>,
    /// A `cavf tune` output directory (repeatable): its tuned `controller` section runs as the
    /// row `KIND-tuned`, with --spec only, on seeds disjoint from its tuning range (an
    /// overlapping range is refused).
    #[arg(long, value_name = "DIR")]
    pub tuned: Vec<PathBuf>,
    /// World files or built-in names (default, without --spec: every built-in world).
    pub worlds: Vec<String>,
    /// A campaign spec (JSON file), or `2d` / `3d` for the built-in default specs.
    #[arg(long, conflicts_with = "worlds")]
    pub spec: Option<String>,
    /// Number of generated worlds (with --spec; seeds `seed .. seed + count`).
    #[arg(long, default_value_t = 200)]
    pub count: u64,
    /// The first seed (with --spec).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// The physics backend.
    #[arg(long, value_enum, default_value_t = BackendKind::default())]
    pub backend: BackendKind,
    /// Run the K-th of N disjoint slices of the worlds (`K/N` or `auto/N`, as for campaigns).
    #[arg(long)]
    pub shard: Option<String>,
    /// The horizon of every run as a multiple of its world's duration (`3x`: three times it),
    /// so that a slow approach and a stall are told apart (`compare.md`).
    #[arg(long, value_parser = parse_horizon, default_value = "1x")]
    pub horizon: f64,
    /// The output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Stop each run after S seconds of wall time: it ends with a whole report and a
    /// `wall_time_limit` failure (default: no limit).
    #[arg(long, value_name = "S", value_parser = parse_wall_time)]
    pub max_wall_time: Option<f64>,
    /// Data directories and resource limits.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// A `--horizon` value: `Nx` with N a finite number > 0 (a multiple of the world's duration).
pub fn parse_horizon(text: &str) -> Result<f64, String> {
    let bad = || format!("{text}: expected a multiple of the world's duration such as 3x");
    let n: f64 = text
        .strip_suffix('x')
        .ok_or_else(bad)?
        .parse()
        .map_err(|_| bad())?;
    if n.is_finite() && n > 0.0 {
        Ok(n)
    } else {
        Err(bad())
    }
}

/// Arguments of `cavf compare-merge`.
#[derive(Debug, Args)]
pub struct CompareMergeArgs {
    /// The shard output directories of one comparison.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged comparison.
    #[arg(long)]
    pub out: PathBuf,
}

/// One compared controller: a kind with its parameters (its defaults, or a tuned section),
/// and for the CAVF whether `ḣ` includes `∂h/∂t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The kind.
    pub kind: ControllerKind,
    /// The CAVF with `control.time_derivative` on (`cavf-dhdt`).
    pub time_derivative: bool,
    /// The `controller` section run.
    pub params: ControllerParams,
    /// Whether `params` come from `cavf tune` (the row `KIND-tuned`).
    pub tuned: bool,
}

impl Entry {
    /// The name in tables and of its directory (`cavf`, `cavf-dhdt`, `cbf`, `cbf-tuned`, ...).
    pub fn name(&self) -> String {
        if self.time_derivative {
            "cavf-dhdt".to_string()
        } else if self.params == huber_modulation() {
            "modulation-huber".to_string()
        } else if self.tuned {
            format!("{}-tuned", self.kind.name())
        } else {
            self.kind.name().to_string()
        }
    }
}

impl std::fmt::Display for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// The modulation with the law of Huber's library (`"variant": "huber"`), otherwise its
/// defaults: the `--controllers` item `modulation-huber`.
fn huber_modulation() -> ControllerParams {
    ControllerParams::Modulation(ModulationParams {
        variant: ModulationVariant::Huber,
        ..ModulationParams::default()
    })
}

/// A `--controllers` item: a kind, `cavf-dhdt`, or `modulation-huber`.
pub fn parse_entry(name: &str) -> Result<Entry, String> {
    if name == "modulation-huber" {
        return Ok(Entry {
            kind: ControllerKind::Modulation,
            time_derivative: false,
            params: huber_modulation(),
            tuned: false,
        });
    }
    if name == "cavf-dhdt" {
        return Ok(Entry {
            kind: ControllerKind::Cavf,
            time_derivative: true,
            params: ControllerKind::Cavf.defaults(),
            tuned: false,
        });
    }
    parse_controller(name).map(|kind| Entry {
        kind,
        time_derivative: false,
        params: kind.defaults(),
        tuned: false,
    })
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::input(e.to_string())
}

/// A WORLD argument as a world file (a file if one exists, else a built-in name), validated.
fn load_file(arg: &str, options: &LoadOptions) -> Result<WorldFile, CliError> {
    let path = Path::new(arg);
    let file = if path.exists() {
        load_world_with(path, options)
    } else {
        match builtin(arg) {
            Some(text) => parse_world_with(
                &format!("built-in world {arg}"),
                text,
                Path::new("."),
                options,
            ),
            None => {
                return Err(CliError::input(format!(
                    "{arg}: no such file, and no built-in world of that name (see `cavf worlds`)"
                )));
            }
        }
    };
    file.map_err(bad)
}

/// Runs `file` with `entry` (its defaults) on `backend` over `horizon` times its duration:
/// the report and the control effort. A generated world is held to `limits` first; the run
/// stops after `max_wall_time` s.
fn run_one(
    file: &WorldFile,
    entry: Entry,
    backend: BackendKind,
    limits: &Limits,
    max_wall_time: Option<f64>,
    horizon: f64,
) -> Result<(Report, f64), String> {
    let mut file = file.clone();
    file.time.duration *= horizon;
    let how = FileRun {
        controller: Some(entry.params),
        time_derivative: entry.time_derivative,
        options: RunOptions {
            backend,
            contacts: false,
        },
        limits: *limits,
        max_wall_time,
    };
    run_world_file(&file, &how)
}

/// The compared entries: `--controllers`, then one `KIND-tuned` per `--tuned DIR`, each read
/// and checked (with --spec only; its tuning range disjoint from the test seeds when the
/// specs are the same) before anything runs.
fn entries(args: &CompareArgs) -> Result<Vec<Entry>, CliError> {
    let mut entries = args.controllers.clone();
    if args.tuned.is_empty() {
        return Ok(entries);
    }
    let Some(spec) = &args.spec else {
        return Err(CliError::input(
            "--tuned: give --spec (and --seed/--count): tuned parameters are tested on a seed range",
        ));
    };
    let spec = super::tune_cmd::spec_of(spec)?;
    for dir in &args.tuned {
        let tuning = super::tune_cmd::read_tuning(dir)?;
        let kind = ControllerKind::parse(&tuning.controller).ok_or_else(|| {
            CliError::input(format!(
                "{}: unknown controller {:?}",
                dir.join(TUNE_JSON).display(),
                tuning.controller
            ))
        })?;
        if tuning.spec == spec && tuning.overlaps(args.seed, args.count) {
            return Err(CliError::input(format!(
                "--tuned {}: the test seeds {} .. {} overlap the tuning seeds {} .. {} of the same spec; \
                 choose a disjoint --seed/--count",
                dir.display(),
                args.seed,
                args.seed.saturating_add(args.count),
                tuning.first_seed,
                tuning.first_seed.saturating_add(tuning.count)
            )));
        }
        entries.push(Entry {
            kind,
            time_derivative: false,
            params: tuning.best_trial().controller,
            tuned: true,
        });
    }
    Ok(entries)
}

/// Refuses, before anything runs, a controller that does not run in worlds of `dimension`.
pub fn check_dimension(entries: &[Entry], dimension: usize) -> Result<(), CliError> {
    match entries.iter().find(|e| !e.kind.supports(dimension)) {
        Some(e) => Err(CliError::input(format!(
            "--controllers: {e} runs in 2D worlds only, and the spec is {dimension}D"
        ))),
        None => Ok(()),
    }
}

/// `cavf compare`: exit 0 when the comparison ran (whatever the rates), 2 on bad input.
pub fn compare(args: &CompareArgs) -> Result<i32, CliError> {
    if args.controllers.is_empty() {
        return Err(CliError::input(
            "--controllers: give at least one controller",
        ));
    }
    let entries = entries(args)?;
    let mut seen = Vec::new();
    for k in &entries {
        if seen.contains(&k.name()) {
            return Err(CliError::input(format!(
                "--controllers/--tuned: {k} is listed twice"
            )));
        }
        seen.push(k.name());
    }
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(bad)?,
        None => Shard::whole(),
    };
    let backend = args.backend;
    let load = args.load.options();
    let mut rows = Vec::with_capacity(entries.len());
    let source = if let Some(spec) = &args.spec {
        let spec = match spec.as_str() {
            "2d" => CampaignSpec::default_for(2),
            "3d" => CampaignSpec::default_for(3),
            path => load_spec(Path::new(path)).map_err(bad)?,
        };
        check_dimension(&entries, spec.dimension)?;
        let seeds = match &args.shard {
            Some(_) => shard.seeds(args.seed, args.count).map_err(bad)?,
            None => seed_range(args.seed, args.count).map_err(bad)?,
        };
        for &kind in &entries {
            let dir = args.out.join(kind.name());
            eprintln!("{kind}: {} worlds", seeds.len());
            run_campaign(&spec, &seeds, &dir, args.jobs, true, |file: &WorldFile| {
                run_one(
                    file,
                    kind,
                    backend,
                    &load.limits,
                    args.max_wall_time,
                    args.horizon,
                )
            })
            .map_err(bad)?;
            let content = read_results(&dir.join(RESULTS_FILE)).map_err(bad)?;
            let ours: Vec<WorldResult> = content
                .results
                .into_iter()
                .filter(|r| seeds.binary_search(&r.seed).is_ok())
                .collect();
            rows.push((kind.name(), ours));
        }
        "campaign"
    } else {
        let names: Vec<String> = if args.worlds.is_empty() {
            builtin_worlds()
                .iter()
                .map(|(n, _)| n.to_string())
                .collect()
        } else {
            args.worlds.clone()
        };
        // Every world is loaded and validated before any is run.
        let files: Vec<(u64, WorldFile)> = names
            .iter()
            .enumerate()
            .map(|(i, n)| Ok((i as u64, load_file(n, &load)?)))
            .filter(|x: &Result<(u64, WorldFile), CliError>| {
                x.as_ref().map_or(true, |(i, _)| shard.holds(*i))
            })
            .collect::<Result<_, CliError>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(args.jobs)
            .build()
            .map_err(bad)?;
        for &kind in &entries {
            let results: Vec<WorldResult> = pool.install(|| {
                files
                    .par_iter()
                    .map(|(i, f)| {
                        match run_one(
                            f,
                            kind,
                            backend,
                            &load.limits,
                            args.max_wall_time,
                            args.horizon,
                        ) {
                            Ok((report, effort)) => {
                                WorldResult::from_report(*i, f, &report, effort)
                            }
                            Err(message) => WorldResult::from_error(*i, &f.name, message),
                        }
                    })
                    .collect()
            });
            let dir = args.out.join(kind.name());
            std::fs::create_dir_all(&dir).map_err(|e| bad(format!("{}: {e}", dir.display())))?;
            write_results(&dir.join(RESULTS_FILE), &results).map_err(bad)?;
            write_summary_files(&dir, &results).map_err(bad)?;
            rows.push((kind.name(), results));
        }
        "worlds"
    };
    finish(&args.out, source, rows)
}

/// Writes the comparison files into `dir` and prints the Markdown table.
fn finish(
    dir: &Path,
    source: &str,
    rows: Vec<(String, Vec<WorldResult>)>,
) -> Result<i32, CliError> {
    let comparison = Comparison::new(source, rows).map_err(bad)?;
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("{}: {e}", dir.display())))?;
    comparison.write(dir).map_err(bad)?;
    plot_rates(dir, &comparison).map_err(bad)?;
    plot_clearances(dir, &comparison).map_err(bad)?;
    print!("{}", comparison.to_markdown());
    println!("\noutputs    {}", dir.display());
    Ok(0)
}

/// `cavf compare-merge DIR... --out DIR`: merges each controller's shard directories as
/// `campaign-merge` does, then writes the comparison of the merged results.
pub fn merge(args: &CompareMergeArgs) -> Result<i32, CliError> {
    let first = args.dirs[0].join(COMPARE_JSON);
    let text =
        std::fs::read_to_string(&first).map_err(|e| bad(format!("{}: {e}", first.display())))?;
    let recorded: Comparison =
        serde_json::from_str(&text).map_err(|e| bad(format!("{}: {e}", first.display())))?;
    let mut rows = Vec::new();
    for row in &recorded.controllers {
        let dirs: Vec<PathBuf> = args.dirs.iter().map(|d| d.join(&row.controller)).collect();
        let out = args.out.join(&row.controller);
        merge_dirs(&dirs, &out).map_err(bad)?;
        let content = read_results(&out.join(RESULTS_FILE)).map_err(bad)?;
        rows.push((row.controller.clone(), content.results));
    }
    finish(&args.out, &recorded.source, rows)
}
