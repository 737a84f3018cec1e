//! The `cavf` command line (clap): argument types and one file per subcommand. `main.rs`
//! only parses the arguments and calls [`main_with`].
//!
//! Exit codes: 0 success (for `run`, the verdict "pass"; for `validate`, every verdict the one
//! its world expects); 1 `run`: the verdict "fail", `validate`: a verdict that is not the
//! expected one; 2 bad input (unreadable or invalid world file, bad arguments, a campaign
//! directory that holds another campaign), with a message naming the file and the JSON path,
//! and no output file written. A closed standard output
//! (`cavf worlds | head -1`) ends the command quietly with exit code 141 (128 + SIGPIPE, what
//! a shell reports for a writer killed by SIGPIPE).

pub mod args;
pub mod campaign_cmd;
pub mod campaign_table;
pub mod compare;
pub mod estimate_cmd;
pub mod falsify_cmd;
pub mod field_cmd;
pub mod paper;
pub mod resolve;
pub mod run_cmd;
pub mod shrink_cmd;
pub mod space_cmd;
pub mod summary;
pub mod track_cmd;
pub mod tune_cmd;
pub mod validate_cmd;
pub mod variant;
pub mod worlds_cmd;

use std::fmt;
use std::io::Write as _;

pub use args::{Cli, Command};

/// A failure of a subcommand, with its exit code.
#[derive(Debug)]
pub struct CliError {
    /// The process exit code (2: bad input; 1: a run failed).
    pub code: i32,
    /// What to print on standard error.
    pub message: String,
}

/// The exit code when standard output is closed by its reader: 128 + SIGPIPE (13).
pub const BROKEN_PIPE_CODE: i32 = 141;

impl CliError {
    /// Bad input (exit code 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: 2,
            message: message.into(),
        }
    }

    /// Standard output was closed by its reader: exit [`BROKEN_PIPE_CODE`], printing nothing.
    pub fn broken_pipe() -> Self {
        Self {
            code: BROKEN_PIPE_CODE,
            message: String::new(),
        }
    }
}

/// Writes `text` to standard output and flushes it. A closed pipe is
/// [`CliError::broken_pipe`] (not a panic, as `print!` would make it); any other write error
/// is exit code 2 with its message.
pub fn emit(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => CliError::broken_pipe(),
            _ => CliError::input(format!("cannot write to standard output: {e}")),
        })
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Runs a parsed command line; `Ok(code)` is the exit code of a command that ran to its end
/// (1 when a verdict is "fail").
pub fn main_with(cli: Cli) -> Result<i32, CliError> {
    match cli.command {
        Command::Run(a) => run_cmd::run(&a),
        Command::Validate(a) => validate_cmd::validate(&a),
        Command::Field(a) => field_cmd::field(&a),
        Command::Campaign(a) => campaign_cmd::campaign(&a),
        Command::CampaignMerge(a) => campaign_cmd::merge(&a),
        Command::Compare(a) => compare::compare(&a),
        Command::CompareMerge(a) => compare::merge(&a),
        Command::Paper(a) => paper::paper(&a),
        Command::Falsify(a) => falsify_cmd::falsify_cmd(&a),
        Command::Shrink(a) => shrink_cmd::shrink_cmd(&a),
        Command::Worlds => worlds_cmd::list(),
        Command::Show { name } => worlds_cmd::show(&name),
        Command::Track(a) => track_cmd::track(&a),
        Command::Tune(a) => tune_cmd::tune_cmd(&a),
    }
}
