//! Baseline controllers, each from its published formula, behind the controller-agnostic
//! [`crate::sim::Controller`] trait, so that they run in the same worlds, through
//! the same backends and under the same oracle as the CAVF (nalgebra only, plus `clarabel` for
//! the CBF's quadratic program and `dodgy_2d` for ORCA).
//!
//! - [`nominal`]: a PD law to the goal, obstacle-blind.
//! - [`modulation`]: dynamical-system modulation (Khansari-Zadeh & Billard 2012; Huber,
//!   Billard & Slotine 2019), tracked by the double integrator.
//! - [`cbf`]: a second-order control-barrier-function safety filter over the nominal law.
//! - [`apf`]: artificial potential fields (Khatib 1986) with the velocity-dependent repulsion
//!   of Ge & Cui (2002).
//! - [`orca`]: optimal reciprocal collision avoidance (van den Berg et al. 2011) through the
//!   `dodgy_2d` crate, tracked by the double integrator (2D only).
//! - [`cavf`]: the CAVF's registry entry (its parameters are the world's `field` and
//!   `control` sections).
//! - [`params`]: the registry: [`ControllerKind`], [`ControllerParams`] (the serde-tagged
//!   `controller` section), the [`ControllerConfig`] trait each kind's parameters implement,
//!   and the parameter errors. Adding a kind: one file here (its controller, its parameters
//!   implementing [`ControllerConfig`]), its `pub mod` line, and its line in the registry
//!   (`docs/architecture.md`).
//!
//! Every baseline sees the obstacles as [`Obstacle`]s and queries their state at time t (center,
//! rotation, semi-axes and their rates), so moving, rotating and growing ellipses and ellipsoids
//! enter each law through its own formula. The world's box domain, when it has one, is a
//! [`Domain`]: each baseline writes its walls as its literature does (the CBF and the APF a
//! half-space per face, the modulation the inside of the box as an inverted obstacle). The equations and the
//! defaults are stated in each file and in `docs/controllers.md`.

pub mod apf;
pub mod cavf;
pub mod cbf;
pub mod domain;
pub mod modulation;
pub mod nominal;
pub mod orca;
pub mod params;

pub use apf::{Apf, ApfParams};
pub use cavf::CavfParams;
pub use cbf::{Cbf, CbfError, CbfParams};
pub use domain::{Domain, Face};
pub use modulation::{Modulation, ModulationParams};
pub use nominal::{Nominal, NominalParams};
pub use params::{ControllerConfig, ControllerKind, ControllerParams, ParameterError, require};

use nalgebra::SVector;

use crate::geometry::Obstacle;
use crate::sim::controller::Controller;

/// What a baseline knows of a world: the goal, every obstacle with its influence distance, the
/// box domain (its walls), the agent's radius and input bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment<const D: usize> {
    /// The goal `Pf`.
    pub goal: SVector<f64, D>,
    /// Every obstacle (the walls are in `domain`).
    pub obstacles: Vec<Obstacle<D>>,
    /// The influence distance of each obstacle (the world's `d_i`), used by the APF's `ρ0`.
    pub influence: Vec<f64>,
    /// The box the agent must stay in, if any, with the influence distance of its walls.
    pub domain: Option<(Domain<D>, f64)>,
    /// The agent's radius (obstacles are inflated by it).
    pub agent_radius: f64,
    /// The input bound `ū`, if any.
    pub max_input: Option<f64>,
}

/// A controller object that can be moved to a worker thread.
pub type BoxedController<const D: usize> = Box<dyn Controller<D> + Send>;

/// Builds the baseline of `params` for `env`; `None` for the CAVF (built from the world's
/// field, see `run::setup`).
pub fn build<const D: usize>(
    params: &ControllerParams,
    env: Environment<D>,
) -> Option<Result<BoxedController<D>, ParameterError>> {
    params.build(env)
}

/// Whether every component is finite.
pub(crate) fn finite<const D: usize>(v: &SVector<f64, D>) -> bool {
    v.iter().all(|x| x.is_finite())
}
