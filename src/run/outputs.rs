//! The files of a run: `trajectory.csv`, `obstacles.csv`, `diagnostics.csv`, `report.json`,
//! the figures (SVG) and `replay.html`, each written whole or not at all.

use std::path::{Path, PathBuf};

use nalgebra::Vector2;

use super::error::RunError;
use super::simulate::{AnyOutcome, RunOutcome};
use crate::geometry::Obstacle;
use crate::output::{
    FieldView, OutputError, ReplayInput, Scene, certificate_marks, plot_clearance,
    plot_convergence, plot_field_2d, plot_path_2d, plot_projections_3d, snapshot_times,
    write_diagnostics, write_obstacles, write_replay, write_report, write_trajectory,
};
use crate::world::{AnyWorld, World, WorldFile};

/// The file of the world that ran, in a run's output directory.
pub const WORLD_FILE: &str = "world.json";

/// Writes `world.json`: the world file that ran, every default filled in (`cavf run
/// DIR/world.json`, with the run's backend, runs it again bit for bit), with a copy of each
/// track file it names in `DIR/tracks/` (the file's `file` names the copy, relative to `DIR`).
pub fn write_world(dir: &Path, file: &WorldFile) -> Result<(), OutputsError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputsError::Directory {
        path: dir.to_path_buf(),
        source,
    })?;
    // A track's CSV file is copied beside the world (`tracks/<obstacle index>.csv`), so that
    // the world reads inside its own directory, as world files must.
    let mut file = file.clone();
    for (i, o) in file.obstacles.iter_mut().enumerate() {
        let Some(crate::world::motion::MotionSpec::Track(m)) = o.motion.as_mut() else {
            continue;
        };
        let Some(name) = m.file.as_mut() else {
            continue;
        };
        let copy = format!("tracks/{i}.csv");
        let bytes = std::fs::read(&*name).map_err(|source| OutputsError::Directory {
            path: PathBuf::from(&*name),
            source,
        })?;
        let tracks = dir.join("tracks");
        std::fs::create_dir_all(&tracks).map_err(|source| OutputsError::Directory {
            path: tracks.clone(),
            source,
        })?;
        crate::output::write_bytes_atomically(&dir.join(&copy), &bytes)?;
        *name = copy;
    }
    let text = file.to_json();
    crate::output::write_bytes_atomically(&dir.join(WORLD_FILE), text.as_bytes())?;
    Ok(())
}

/// A run's files that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputsError {
    /// The output directory could not be created.
    #[error("{}: {source}", path.display())]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file could not be written (the error names it).
    #[error(transparent)]
    File(#[from] OutputError),
    /// The world's controller, whose velocity field `field.svg` draws, could not be built.
    #[error(transparent)]
    Controller(#[from] RunError),
    /// The outcome is not of the world's dimension.
    #[error("internal error: a run of another dimension than its world")]
    Dimension,
}

/// The files every run gets (`trajectory.csv`, `obstacles.csv`, `report.json`,
/// `convergence.svg`, `clearance.svg`), and the figure scene (obstacles, walls included) for
/// the dimension-specific figures.
fn write_common<const D: usize>(
    dir: &Path,
    w: &World<D>,
    o: &RunOutcome<D>,
) -> Result<Vec<Obstacle<D>>, OutputsError> {
    write_trajectory(&dir.join("trajectory.csv"), &o.samples)?;
    let times: Vec<f64> = o.samples.iter().map(|s| s.t).collect();
    write_obstacles(&dir.join("obstacles.csv"), &times, &o.obstacles)?;
    write_diagnostics(&dir.join("diagnostics.csv"), &times, &o.diagnostics)?;
    write_report(&dir.join("report.json"), &o.report)?;
    plot_convergence(
        &dir.join("convergence.svg"),
        &w.name,
        &o.samples,
        &w.goal,
        w.agent.max_input,
    )?;
    let marks = certificate_marks(&o.samples, &o.findings.certificate.events);
    plot_clearance(&dir.join("clearance.svg"), &w.name, &o.samples, &marks)?;
    Ok(o.obstacles.iter().map(|(_, ob)| ob.clone()).collect())
}

/// Writes `trajectory.csv`, `obstacles.csv`, `report.json`, the figures and `replay.html` of
/// a run into `dir` (each file whole or not at all): 2D the path with obstacle snapshots and
/// the field at t = 0, 3D the projections on the coordinate planes; both the distance to the
/// goal and ‖u‖ over time, and the clearance over time.
pub fn write_outputs(
    dir: &Path,
    world: &AnyWorld,
    outcome: &AnyOutcome,
) -> Result<(), OutputsError> {
    match world {
        AnyWorld::Two(w) => {
            // The velocity field the world's controller tracks, if it has one.
            let (controller, _, _) = super::setup::controller_for(w)?;
            let field = |t: f64, p: &Vector2<f64>| controller.velocity_field(t, p);
            write_outputs_with(dir, world, outcome, Some(&field))
        }
        AnyWorld::Three(_) => write_outputs_with(dir, world, outcome, None),
    }
}

/// The velocity field `(t, P) ↦ h` of a 2D controller (`None` where it has none).
pub type FieldAt<'a> = &'a dyn Fn(f64, &Vector2<f64>) -> Option<Vector2<f64>>;

/// As [`write_outputs`], for any controller: `field` gives the controller's velocity field for
/// `field.svg` (at t = 0) and the replay's field overlay (2D; both are left out when it is
/// `None` or answers `None` at the agent's start).
pub fn write_outputs_with(
    dir: &Path,
    world: &AnyWorld,
    outcome: &AnyOutcome,
    field: Option<FieldAt<'_>>,
) -> Result<(), OutputsError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputsError::Directory {
        path: dir.to_path_buf(),
        source,
    })?;
    match (world, outcome) {
        (AnyWorld::Two(w), AnyOutcome::Two(o)) => {
            let obstacles = write_common(dir, w, o)?;
            let scene = Scene {
                obstacles: &obstacles,
                goal: w.goal,
                bounds: w.bounds.map(|b| (b.min, b.max)),
            };
            let end = o.samples.last().map_or(0.0, |s| s.t);
            let times = snapshot_times(end, 5);
            let marks = certificate_marks(&o.samples, &o.findings.certificate.events);
            plot_path_2d(
                &dir.join("path.svg"),
                &w.name,
                &scene,
                &o.samples,
                &times,
                &marks,
            )?;
            // The controller's velocity field, if it has one (at the start, at least).
            let field = field.filter(|f| f(0.0, &w.agent.position).is_some());
            let view = FieldView {
                t: 0.0,
                grid: 25,
                area: None,
            };
            let field_at =
                |t: f64, p: &Vector2<f64>| field.and_then(|f| f(t, p)).unwrap_or_default();
            let replay = ReplayInput {
                name: &w.name,
                samples: &o.samples,
                obstacles: &o.obstacles,
                goal: w.goal,
                bounds: scene.bounds,
                agent_radius: w.agent.radius,
                marks: &marks,
                field: field.map(|_| {
                    (
                        &field_at as &dyn Fn(f64, &Vector2<f64>) -> Vector2<f64>,
                        times.clone(),
                    )
                }),
            };
            write_replay(&dir.join("replay.html"), &replay)?;
            if field.is_none() {
                return Ok(());
            }
            let field = |p: Vector2<f64>| field_at(0.0, &p);
            plot_field_2d(
                &dir.join("field.svg"),
                &w.name,
                &scene,
                field,
                &view,
                &o.samples,
            )
            .map_err(OutputsError::from)
        }
        (AnyWorld::Three(w), AnyOutcome::Three(o)) => {
            let obstacles = write_common(dir, w, o)?;
            let scene = Scene {
                obstacles: &obstacles,
                goal: w.goal,
                bounds: w.bounds.map(|b| (b.min, b.max)),
            };
            let end = o.samples.last().map_or(0.0, |s| s.t);
            let times = snapshot_times(end, 4);
            let marks = certificate_marks(&o.samples, &o.findings.certificate.events);
            let replay = ReplayInput {
                name: &w.name,
                samples: &o.samples,
                obstacles: &o.obstacles,
                goal: w.goal,
                bounds: scene.bounds,
                agent_radius: w.agent.radius,
                marks: &marks,
                field: None,
            };
            write_replay(&dir.join("replay.html"), &replay)?;
            plot_projections_3d(
                &dir.join("projections.svg"),
                &w.name,
                &scene,
                &o.samples,
                &times,
                &marks,
            )
            .map_err(OutputsError::from)
        }
        _ => Err(OutputsError::Dimension),
    }
}
