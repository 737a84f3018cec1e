//! The command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use super::variant::VariantArg;
use crate::controllers::ControllerKind;
use crate::run::BackendKind;
use crate::world::{Limits, LoadOptions};

/// Collision-avoidance vector fields (Braquet & Bakolas) among moving, deforming ellipses and
/// ellipsoids, run in Rapier worlds and checked every step by an independent parry oracle.
#[derive(Debug, Parser)]
#[command(name = "cavf", version, about, long_about = None, after_help = "Examples:\n  cavf validate                      # every built-in world, Rapier + oracle\n  cavf run moving_ellipse --out out/ # one world, with trajectory, report and figures\n  cavf show walls > my_world.json    # a built-in world to start from\n  cavf run my_world.json --backend ode\n\nExit codes: 0 success; 1 a verdict is fail (run) or not the expected one (validate); 2 bad\ninput; 141 standard output closed by its reader (e.g. `| head`).")]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one world (a file, or the name of a built-in world) and print a summary.
    #[command(
        after_help = "Examples:\n  cavf run moving_ellipse\n  cavf run worlds/walls.json --backend ode --out out/walls\n\nExit codes: 0 the verdict is pass; 1 it is fail; 2 bad input (the message names the file and\nthe JSON path, and nothing is written)."
    )]
    Run(RunArgs),
    /// Run worlds (default: every built-in) through the backend and the oracle; print a table
    /// of the expected and the actual verdicts. A world file's optional
    /// `"expect": {"verdict": "fail", "reason": "..."}` states the verdict it is expected to
    /// get (default: pass).
    #[command(
        after_help = "Examples:\n  cavf validate\n  cavf validate walls my_world.json --json\n\nExit codes: 0 every verdict is the expected one; 1 some verdict is not (each such world is\nlisted under the table); 2 bad input (the message names the file and the JSON path)."
    )]
    Validate(ValidateArgs),
    /// Draw the field of a 2D world as arrows at a time t (SVG), or write a controller's
    /// numbers on a grid (CSV).
    #[command(
        after_help = "Examples:\n  cavf field moving_ellipse --time 1.5 --out field.svg\n  \
                      cavf field moving_ellipse --controller modulation --time 1.5 --csv field.csv"
    )]
    Field(FieldArgs),
    /// Run many seeded random worlds (a campaign spec, or the built-in default of a dimension)
    /// in parallel through Rapier and the oracle; write results.jsonl, summary.json, a
    /// histogram of the minimum clearance, and every failing world as failures/SEED.json; print
    /// a short table of the rates and quantiles. Re-running with the same spec and seeds
    /// resumes (a larger --count extends the campaign); an output directory that holds another
    /// spec, seed range or shard is refused (exit 2).
    #[command(
        after_help = "Examples:\n  cavf campaign --count 200\n  cavf campaign --dimension 3 --count 1000 --jobs 2 --out c3\n  cavf campaign --print-spec --dimension 3 > my_spec.json\n  cavf campaign my_spec.json --count 10000 --seed 0 --shard auto/16 --out shard\n  cavf run c3/failures/17.json   # replay a failure\n\nExit codes: 0 the campaign ran (whatever its failure rate); 2 bad input (spec, arguments, or an\noutput directory holding another campaign)."
    )]
    Campaign(CampaignArgs),
    /// Merge the output directories of the shards of one campaign into one summary.
    #[command(
        name = "campaign-merge",
        after_help = "Example:\n  cavf campaign-merge shard-0 shard-1 shard-2 --out merged"
    )]
    CampaignMerge(MergeArgs),
    /// Run several controllers on the same worlds (built-in or files, or a campaign spec with a
    /// seed range) under the same oracle; write compare.json, compare.md, rates.svg and
    /// clearance.svg, and each controller's results in `DIR/<controller>/`.
    #[command(
        after_help = "Examples:\n  cavf compare --controllers cavf,modulation,cbf,apf,nominal --out cmp\n  cavf compare --controllers cavf,cbf walls my_world.json --out cmp\n  cavf compare --spec 2d --count 1000 --seed 0 --shard 0/4 --out shard-0"
    )]
    Compare(super::compare::CompareArgs),
    /// Merge the shard directories of one comparison.
    #[command(
        name = "compare-merge",
        after_help = "Example:\n  cavf compare-merge shard-0 shard-1 --out cmp"
    )]
    CompareMerge(super::compare::CompareMergeArgs),
    /// Run every scenario of the paper's figures under the paper's law and the authors' code;
    /// write the figures and a Markdown page setting each beside its caption's claim.
    #[command(after_help = "Example:\n  cavf paper --out paper/")]
    Paper(super::paper::PaperArgs),
    /// Search a campaign spec's worlds (or a world file's free parameters) for a certified
    /// contact with CMA-ES, the cross-entropy method or random search, minimising the
    /// certified minimum clearance; write falsify.json, falsify.svg and the best worlds
    /// (docs/search.md).
    #[command(
        after_help = "Examples:\n  cavf falsify --controller cavf --budget 500 --out f\n  cavf falsify specs/waypoints_2d.json --method all --budget 300 --out f\n  cavf falsify scene.json --until budget --budget 200 --out f   # a world with \"parameters\"\n  cavf run f/best-cmaes.json   # replay the best world\n\nExit codes: 0 the search ran (whatever it found); 2 bad input (nothing written)."
    )]
    Falsify(super::falsify_cmd::FalsifyArgs),
    /// Shrink a world whose run has a certified contact by delta debugging: remove obstacles,
    /// move the start along the path, cut the duration, round the numbers, keeping the
    /// contact; write shrunk.json, shrink.json and the replay (docs/search.md).
    #[command(
        after_help = "Example:\n  cavf shrink f/best-cmaes.json --out s && cavf run s/shrunk.json\n\nExit codes: 0 shrunk; 2 bad input, or a world without a certified contact (nothing written)."
    )]
    Shrink(super::shrink_cmd::ShrinkArgs),
    /// Tune a baseline's documented parameters with CMA-ES on a seed range of a campaign spec
    /// (success first, then effort); write controller.json and tune.json
    /// (docs/comparison.md, "Tuned baselines").
    #[command(
        after_help = "Examples:\n  cavf tune 2d --controller cbf --trials 100 --count 50 --out t-cbf\n  cavf compare --spec 2d --count 2000 --controllers cavf,cbf --tuned t-cbf --out cmp\n\nExit codes: 0 tuned; 2 bad input (nothing written)."
    )]
    Tune(super::tune_cmd::TuneArgs),
    /// List the built-in worlds.
    #[command(after_help = "Example:\n  cavf worlds")]
    Worlds,
    /// Recorded trajectories for `track` motions: `cavf track convert` (one pedestrian) and
    /// `cavf track import` (all) read pedestrian recordings (eth-obsmat, frame-id-x-y, trajnet).
    Track(super::track_cmd::TrackArgs),
    /// Print a built-in world's JSON (a starting point for your own).
    #[command(after_help = "Example:\n  cavf show multi_ellipsoid > mine.json")]
    Show {
        /// The built-in world's name (see `cavf worlds`).
        name: String,
    },
}

/// The physics backend on the command line: any registered backend (`run::backend`), with its
/// help line.
impl ValueEnum for BackendKind {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: std::sync::OnceLock<Vec<BackendKind>> = std::sync::OnceLock::new();
        ALL.get_or_init(|| BackendKind::all().collect())
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.help()))
    }
}

/// The `--controller` parser: one of the registered names (which `--help` lists, from the
/// registry), as its [`ControllerKind`].
pub fn controller_parser() -> impl clap::builder::TypedValueParser<Value = ControllerKind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ControllerKind::ALL.map(|k| k.name()))
        .map(|name: String| ControllerKind::parse(&name).unwrap_or_default())
}

/// A controller kind by name (`cavf compare --controllers`).
pub fn parse_controller(name: &str) -> Result<ControllerKind, String> {
    ControllerKind::parse(name).ok_or_else(|| {
        let kinds: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown controller {name:?} (one of {})", kinds.join(", "))
    })
}

/// Arguments of `cavf run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A world file (JSON, the format of `docs/world-format.md`) or a built-in world's name.
    pub world: String,
    /// The physics backend.
    #[arg(long, value_enum, default_value_t = BackendKind::default())]
    pub backend: BackendKind,
    /// Write trajectory.csv, report.json and the figures (SVG) into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run this controller (with its defaults) instead of the world's `controller` section.
    #[arg(long, value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// The law: `paper` (the world file as written) or `authors` (every option of the authors'
    /// code on, docs/authors.md).
    #[arg(long, value_enum, default_value_t = VariantArg::Paper)]
    pub variant: VariantArg,
    /// Let Rapier resolve agent–obstacle contacts (off by default: physics then cannot hide a
    /// controller failure; the oracle judges the run either way).
    #[arg(long)]
    pub contacts: bool,
    /// Stop a run after S seconds of wall time: it ends with a whole report and a
    /// `wall_time_limit` failure (default: no limit).
    #[arg(long, value_name = "S", value_parser = parse_wall_time)]
    pub max_wall_time: Option<f64>,
    /// Data directories and resource limits.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Arguments of `cavf validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// World files or built-in names (default: every built-in world).
    pub worlds: Vec<String>,
    /// The physics backend.
    #[arg(long, value_enum, default_value_t = BackendKind::default())]
    pub backend: BackendKind,
    /// Print the reports as a JSON array instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Run this controller (with its defaults) instead of the world's `controller` section.
    #[arg(long, value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// The law: `paper` (the world file as written) or `authors` (every option of the authors'
    /// code on, docs/authors.md).
    #[arg(long, value_enum, default_value_t = VariantArg::Paper)]
    pub variant: VariantArg,
    /// Let Rapier resolve agent–obstacle contacts (see `cavf run --help`).
    #[arg(long)]
    pub contacts: bool,
    /// Stop each run after S seconds of wall time: it ends with a whole report and a
    /// `wall_time_limit` failure (default: no limit).
    #[arg(long, value_name = "S", value_parser = parse_wall_time)]
    pub max_wall_time: Option<f64>,
    /// Data directories and resource limits.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Arguments of `cavf field`.
#[derive(Debug, Args)]
pub struct FieldArgs {
    /// A 2D world file or built-in name.
    pub world: String,
    /// The time at which the obstacles and the field are drawn.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// The SVG file to write.
    #[arg(long, required_unless_present = "csv")]
    pub out: Option<PathBuf>,
    /// Arrows (CSV: points) per side of the grid.
    #[arg(long, default_value_t = 25)]
    pub grid: usize,
    /// The controller evaluated (default: the CAVF): a kind (cavf, nominal, modulation, cbf,
    /// apf) with its defaults, or a `controller` section as JSON, e.g.
    /// '{"kind": "modulation", "variant": "huber"}'.
    #[arg(long)]
    pub controller: Option<String>,
    /// Write the controller's numbers at each grid point to this CSV file (columns in
    /// docs/usage.md): the input u, saturation, the velocity field, the diagnostics.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The agent's velocity at every grid point of the CSV, `vx,vy` (default 0,0).
    #[arg(long, value_name = "VX,VY", allow_hyphen_values = true)]
    pub velocity: Option<String>,
    /// The area of the CSV's grid, `xmin,ymin,xmax,ymax` (default: the bounds, or the box
    /// around the obstacles, start and goal).
    #[arg(long, value_name = "XMIN,YMIN,XMAX,YMAX", allow_hyphen_values = true)]
    pub area: Option<String>,
    /// Data directories and resource limits.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Arguments of `cavf campaign`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// A campaign spec (JSON); default: the built-in spec of `--dimension`.
    pub spec: Option<PathBuf>,
    /// The dimension of the built-in default spec (when no SPEC is given).
    #[arg(long, default_value_t = 2)]
    pub dimension: usize,
    /// Number of worlds (seeds `seed .. seed + count`).
    #[arg(long, default_value_t = 200)]
    pub count: u64,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// The output directory.
    #[arg(long, default_value = "campaign")]
    pub out: PathBuf,
    /// Run the K-th of N disjoint slices of the seeds (`K/N`, K from 0), or `auto/N` to take K
    /// from `SLURM_ARRAY_TASK_ID` or `JOB_COMPLETION_INDEX`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Print the spec (SPEC with every default filled in, or the built-in spec of
    /// `--dimension`) as JSON and exit, running nothing: a starting point for your own.
    #[arg(long)]
    pub print_spec: bool,
    /// Print the layout of the spec's search space (every coordinate of z ∈ [0, 1]^d and what
    /// it sets; docs/search.md) and exit.
    #[arg(long)]
    pub print_space: bool,
    /// Print the world of the point z of the spec's search space (`z1,z2,...` or a JSON array)
    /// and exit: exit 0 with the world file, 1 with the point's infeasibility (JSON), 2 when z
    /// has the wrong length or a coordinate outside [0, 1].
    #[arg(long, value_name = "Z", allow_hyphen_values = true)]
    pub print_world: Option<String>,
    /// Run this controller (with its defaults) instead of the world's `controller` section.
    #[arg(long, value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// The law: `paper` (the world file as written) or `authors` (every option of the authors'
    /// code on, docs/authors.md).
    #[arg(long, value_enum, default_value_t = VariantArg::Paper)]
    pub variant: VariantArg,
    /// Stop each world's run after S seconds of wall time: it ends with a whole report and a
    /// `wall_time_limit` failure in results.jsonl (default: no limit).
    #[arg(long, value_name = "S", value_parser = parse_wall_time)]
    pub max_wall_time: Option<f64>,
    /// Resource limits, applied to every generated world.
    #[command(flatten)]
    pub load: LoadArgs,
    /// Estimate the collision rate in the spec's search space instead of running seeded
    /// worlds: mc, subset (subset simulation) or ce-is (cross-entropy importance sampling);
    /// writes OUT/estimate.json (docs/estimators.md). Needs --budget; --seed is the
    /// estimator's seed.
    #[arg(
        long,
        value_enum,
        requires = "budget",
        conflicts_with_all = ["count", "shard", "print_spec", "print_space", "print_world"]
    )]
    pub estimator: Option<EstimatorArg>,
    /// The estimator's budget: points of the search space evaluated (each feasible point is
    /// one simulation).
    #[arg(long, requires = "estimator")]
    pub budget: Option<u64>,
    /// Subset simulation: samples per level (default: budget/6, a multiple of 10); CE-IS:
    /// points per adaptive stage (default: budget/10).
    #[arg(long, requires = "estimator")]
    pub level_samples: Option<usize>,
}

/// `--estimator`: the rare-event estimators of [`crate::estimate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    /// Plain Monte Carlo over the search space, with the Wilson interval.
    Mc,
    /// Subset simulation (Au & Beck 2001).
    Subset,
    /// Cross-entropy importance sampling with a Gaussian proposal.
    CeIs,
}

impl From<EstimatorArg> for crate::estimate::Estimator {
    fn from(e: EstimatorArg) -> Self {
        match e {
            EstimatorArg::Mc => Self::MonteCarlo,
            EstimatorArg::Subset => Self::Subset,
            EstimatorArg::CeIs => Self::CrossEntropy,
        }
    }
}

/// Arguments of `cavf campaign-merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard output directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged results.jsonl, summary.json and histogram.
    #[arg(long)]
    pub out: PathBuf,
}

/// Where the files a world names may come from, and the resource limits of a world file
/// (docs/world-format.md, "Limits" and "Files a world names"); shared by every command that
/// loads worlds.
#[derive(Clone, Debug, Args)]
pub struct LoadArgs {
    /// Also allow the files a world names (track CSV files) inside DIR (repeatable); by default
    /// only the world file's own directory is allowed.
    #[arg(long = "data-dir", value_name = "DIR")]
    pub data_dirs: Vec<PathBuf>,
    /// The most obstacles a world may have.
    #[arg(long, value_name = "N", default_value_t = Limits::default().obstacles)]
    pub max_obstacles: usize,
    /// The most pedestrians a crowd may have (listed and generated).
    #[arg(long, value_name = "N", default_value_t = Limits::default().pedestrians)]
    pub max_pedestrians: usize,
    /// The most waypoints keyframes in a world (summed over its obstacles).
    #[arg(long, value_name = "N", default_value_t = Limits::default().keyframes)]
    pub max_keyframes: usize,
    /// The most rows of one track file.
    #[arg(long, value_name = "N", default_value_t = Limits::default().track_rows)]
    pub max_track_rows: usize,
    /// The largest world file, and file it names, in bytes.
    #[arg(long, value_name = "BYTES", default_value_t = Limits::default().file_bytes)]
    pub max_file_bytes: u64,
    /// The largest (duration / dt) × bodies (obstacles, walls, pedestrians): the obstacle
    /// states a run checks and records.
    #[arg(long, value_name = "N", default_value_t = Limits::default().steps_bodies)]
    pub max_steps_bodies: f64,
}

impl LoadArgs {
    /// The load options these flags give.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            data_dirs: self.data_dirs.clone(),
            limits: Limits {
                obstacles: self.max_obstacles,
                pedestrians: self.max_pedestrians,
                keyframes: self.max_keyframes,
                track_rows: self.max_track_rows,
                file_bytes: self.max_file_bytes,
                steps_bodies: self.max_steps_bodies,
            },
        }
    }
}

impl Default for LoadArgs {
    fn default() -> Self {
        let l = Limits::default();
        Self {
            data_dirs: Vec::new(),
            max_obstacles: l.obstacles,
            max_pedestrians: l.pedestrians,
            max_keyframes: l.keyframes,
            max_track_rows: l.track_rows,
            max_file_bytes: l.file_bytes,
            max_steps_bodies: l.steps_bodies,
        }
    }
}

/// `--max-wall-time S`: a positive number of seconds.
pub fn parse_wall_time(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{s:?} is not a positive number of seconds")),
    }
}
