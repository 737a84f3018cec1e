//! A run's files from Python (`cavf.Result.write`), written by the crate's
//! [`cavf::run::outputs`] exactly as `cavf run --out` writes them.

use std::any::Any;
use std::path::PathBuf;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

use cavf::run::outputs::{write_outputs, write_outputs_with, write_world};
use cavf::run::{AnyOutcome, RunOutcome};
use cavf::world::{AnyWorld, WorldFile};

/// A run kept for its files: the world file and typed world that ran, and the outcome.
#[pyclass(module = "cavf._cavf", name = "RunFiles", unsendable)]
pub struct RunFiles {
    file: WorldFile,
    world: AnyWorld,
    outcome: AnyOutcome,
    /// Whether the world's own controller ran (its velocity field is drawn), or a Python one.
    own_controller: bool,
}

/// The outcome of dimension `D` as an [`AnyOutcome`].
pub fn any_outcome<const D: usize>(o: RunOutcome<D>) -> AnyOutcome {
    let b: Box<dyn Any> = Box::new(o);
    match b.downcast::<RunOutcome<2>>() {
        Ok(o) => AnyOutcome::Two(*o),
        Err(b) => AnyOutcome::Three(*b.downcast::<RunOutcome<3>>().expect("2D or 3D")),
    }
}

impl RunFiles {
    /// The files of a run of `world` (its controller set as it ran); `own_controller` is false
    /// for a Python controller.
    pub fn new(
        file: WorldFile,
        world: AnyWorld,
        outcome: AnyOutcome,
        own_controller: bool,
    ) -> Self {
        Self {
            file,
            world,
            outcome,
            own_controller,
        }
    }
}

#[pymethods]
impl RunFiles {
    /// Writes the run's files into `dir` (created if needed), as `cavf run --out DIR` does:
    /// `world.json`, `trajectory.csv`, `obstacles.csv`, `diagnostics.csv`, `report.json`, the
    /// figures and `replay.html`. A Python controller has no velocity field: `field.svg` and
    /// the replay's field overlay are left out.
    fn write(&self, dir: PathBuf) -> PyResult<()> {
        let os = |e: cavf::run::outputs::OutputsError| PyOSError::new_err(e.to_string());
        write_world(&dir, &self.file).map_err(os)?;
        if self.own_controller {
            write_outputs(&dir, &self.world, &self.outcome).map_err(os)
        } else {
            write_outputs_with(&dir, &self.world, &self.outcome, None).map_err(os)
        }
    }
}

/// The world file of `world` with the controller section `controller`, as `cavf run
/// --controller` writes it.
pub fn file_with_controller(
    file: &WorldFile,
    controller: cavf::controllers::ControllerParams,
) -> WorldFile {
    let mut f = file.clone();
    f.controller = controller;
    f
}

/// Registers the classes of this file in the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RunFiles>()?;
    Ok(())
}
