//! Running a world: the simulation loop, its backends, and the per-step oracle that judges it
//! (`docs/architecture.md`).
//!
//! - [`session`]: the loop ([`Session`]), one step at a time, driven by a controller or by
//!   external inputs (the Python binding's Gymnasium environment).
//! - [`simulate`]: a run to its end ([`run`], [`run_with`]), from the world to a
//!   [`RunOutcome`] (report, samples).
//! - [`file`](mod@file): a world file run end to end ([`run_world_file`]: validate, set the controller,
//!   run, report), for campaigns, comparisons and Python.
//! - [`outputs`]: the files of a run (CSV, report, figures, replay).
//! - [`backend`]: the registry of backends ([`BackendKind`] by name), each building a
//!   [`Stepper`]: [`rapier`] ([`Rapier2d`] / [`Rapier3d`]: a dynamic ball driven by the force
//!   `m·u`, kinematic obstacles posed and reshaped every step), [`ode`] ([`OdeStepper`], RK4 on
//!   the closed loop) and [`euler`] (the explicit Euler of the authors' code).
//! - [`setup`]: a typed [`World`](crate::world::World) becomes its controller (with the walls
//!   of its bounds) and the list of obstacles the oracle watches.
//! - [`monitor`]: the per-step checks with parry only (clearance, penetration, swept motion,
//!   bounds, the analytic closest point against GJK, Rapier's intersection events).
//! - [`deadline`]: the wall-time limit, checked once per step by the loop.

pub mod backend;
pub mod batch;
pub mod deadline;
pub mod error;
pub mod euler;
pub mod evaluate;
pub mod file;
pub mod monitor;
pub mod ode;
pub mod outputs;
pub mod perceive;
pub mod rapier;
pub mod session;
pub mod setup;
pub mod simulate;
pub mod stepper;

pub use backend::{BackendFor, BackendKind};
pub use deadline::{Deadline, WALL_TIME_LIMIT};
pub use error::RunError;
pub use file::{FileRun, catch_panic, run_world_file};
pub use ode::OdeStepper;
pub use rapier::{Rapier2d, Rapier3d};
pub use session::{End, Session, StepFindings};
pub use simulate::{
    AnyOutcome, RunOptions, RunOutcome, run, run_typed, run_with, run_with_deadline, run_within,
};
pub use stepper::Stepper;
