//! The command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::run::BackendKind;

/// Collision-avoidance vector fields (Braquet & Bakolas) among moving, deforming ellipses and
/// ellipsoids, run in Rapier worlds and checked every step by an independent parry oracle.
#[derive(Debug, Parser)]
#[command(name = "cavf", version, about, long_about = None, after_help = "Examples:\n  cavf validate                      # every built-in world, Rapier + oracle\n  cavf run moving_ellipse --out out/ # one world, with trajectory, report and figures\n  cavf show walls > my_world.json    # a built-in world to start from\n  cavf run my_world.json --backend ode")]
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
        after_help = "Examples:\n  cavf run moving_ellipse\n  cavf run worlds/walls.json --backend ode --out out/walls"
    )]
    Run(RunArgs),
    /// Run worlds (default: every built-in) through the backend and the oracle; print a table.
    /// Exit code 1 if any world fails.
    #[command(
        after_help = "Examples:\n  cavf validate\n  cavf validate walls my_world.json --json"
    )]
    Validate(ValidateArgs),
    /// Draw the field of a 2D world as arrows at a time t (SVG).
    #[command(after_help = "Example:\n  cavf field moving_ellipse --time 1.5 --out field.svg")]
    Field(FieldArgs),
    /// List the built-in worlds.
    #[command(after_help = "Example:\n  cavf worlds")]
    Worlds,
    /// Print a built-in world's JSON (a starting point for your own).
    #[command(after_help = "Example:\n  cavf show multi_ellipsoid > mine.json")]
    Show {
        /// The built-in world's name (see `cavf worlds`).
        name: String,
    },
}

/// The physics backend, on the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// Rapier (rapier2d-f64 / rapier3d-f64).
    #[default]
    Rapier,
    /// The plain RK4 integrator of the closed loop.
    Ode,
}

impl From<BackendArg> for BackendKind {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Rapier => BackendKind::Rapier,
            BackendArg::Ode => BackendKind::Ode,
        }
    }
}

/// Arguments of `cavf run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A world file (JSON, design.md's format) or a built-in world's name.
    pub world: String,
    /// The physics backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Rapier)]
    pub backend: BackendArg,
    /// Write trajectory.csv, report.json and the figures (SVG) into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of `cavf validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// World files or built-in names (default: every built-in world).
    pub worlds: Vec<String>,
    /// The physics backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Rapier)]
    pub backend: BackendArg,
    /// Print the reports as a JSON array instead of the table.
    #[arg(long)]
    pub json: bool,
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
    #[arg(long)]
    pub out: PathBuf,
    /// Arrows per side of the grid.
    #[arg(long, default_value_t = 25)]
    pub grid: usize,
}
