//! `cavf shrink FAILING_WORLD.json [--controller KIND] --out DIR`: [`crate::search::shrink`]
//! wired to the simulator; writes `shrunk.json`, `shrink.json` (what was removed) and the
//! shrunk world's run outputs in `DIR/replay/`.

use std::path::PathBuf;

use clap::Args;

use super::args::controller_parser;
use super::{CliError, emit};
use crate::controllers::ControllerKind;
use crate::run::{AnyOutcome, BackendKind, RunOptions, run};
use crate::search::shrink::{Trial, shrink};
use crate::world::WorldFile;
use crate::world::file::{ExpectSpec, ExpectedVerdict};

/// Arguments of `cavf shrink`.
#[derive(Debug, Args)]
pub struct ShrinkArgs {
    /// A world file whose run has a certified contact.
    pub world: PathBuf,
    /// Run this controller (with its defaults) instead of the world's `controller` section;
    /// the shrunk world records it.
    #[arg(long, value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// The output directory.
    #[arg(long)]
    pub out: PathBuf,
}

fn options() -> RunOptions {
    RunOptions {
        backend: BackendKind::Rapier,
        contacts: false,
    }
}

fn trial(world: &WorldFile) -> Result<Trial, String> {
    let typed = world.validate(&world.name).map_err(|e| e.to_string())?;
    let outcome = run(&typed, &options()).map_err(|e| e.to_string())?;
    Ok(match outcome {
        AnyOutcome::Two(o) => Trial {
            path: o
                .samples
                .iter()
                .map(|s| (s.t, s.position.iter().copied().collect()))
                .collect(),
            report: o.report,
        },
        AnyOutcome::Three(o) => Trial {
            path: o
                .samples
                .iter()
                .map(|s| (s.t, s.position.iter().copied().collect()))
                .collect(),
            report: o.report,
        },
    })
}

/// `cavf shrink`: exit 0 when the world was shrunk, 2 on bad input (including a world without
/// a certified contact; nothing written).
pub fn shrink_cmd(args: &ShrinkArgs) -> Result<i32, CliError> {
    let mut world =
        crate::world::load_world(&args.world).map_err(|e| CliError::input(e.to_string()))?;
    if let Some(kind) = args.controller {
        world.controller = kind.defaults();
    }
    let (mut shrunk, summary) = shrink(&world, &trial)
        .map_err(|e| CliError::input(format!("{}: {e}", args.world.display())))?;
    shrunk.description = format!(
        "{} Shrunk by cavf shrink from {} ({} of {} obstacles kept).",
        shrunk.description,
        args.world.display(),
        summary.obstacles_after,
        summary.obstacles_before
    );
    shrunk.expect = Some(ExpectSpec {
        verdict: ExpectedVerdict::Fail,
        reason: "a certified contact, kept by cavf shrink".into(),
    });
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::input(format!("{}: {e}", args.out.display())))?;
    let write = |name: &str, text: &str| {
        crate::output::write_bytes_atomically(&args.out.join(name), text.as_bytes())
            .map_err(|e| CliError::input(e.to_string()))
    };
    write("shrunk.json", &shrunk.to_json())?;
    let mut json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    json.push('\n');
    write("shrink.json", &json)?;
    let typed = shrunk
        .validate(&shrunk.name)
        .map_err(|e| CliError::input(e.to_string()))?;
    let outcome = run(&typed, &options()).map_err(|e| CliError::input(e.to_string()))?;
    crate::run::outputs::write_outputs(&args.out.join("replay"), &typed, &outcome)
        .map_err(|e| CliError::input(e.to_string()))?;
    emit(&format!(
        "obstacles  {} -> {} (removed: {})\nduration   {} s -> {} s\nstart      {:?} -> {:?} (the input's state at t = {} s)\ndigits     {}\ncontact    first at t = {} s (input: {} s)\nruns       {}\noutputs    {} (shrunk.json, shrink.json, replay/)\n",
        summary.obstacles_before,
        summary.obstacles_after,
        if summary.removed.is_empty() {
            "none".to_string()
        } else {
            summary.removed.join(", ")
        },
        summary.duration[0],
        summary.duration[1],
        summary.start[0],
        summary.start[1],
        summary.start_time,
        summary
            .digits
            .map_or("not rounded".to_string(), |d| d.to_string()),
        summary.first_contact_time[1],
        summary.first_contact_time[0],
        summary.simulations,
        args.out.display()
    ))?;
    Ok(0)
}
