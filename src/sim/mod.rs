//! The controller interface and what every backend shares.
//!
//! - [`controller`]: the [`Controller`] trait that every backend calls once per step.
//! - [`ode`]: one fixed RK4 step of the closed loop, [`rk4_step`], and the [`AgentState`].
//! - [`clearance`](mod@clearance): the agent's clearance to a set of obstacles.
//! - [`contact_class`]: passive and active contacts ([`contact_class::classify_contact`]).
//! - [`online`]: [`Driver`]s (crowds, perception) advanced once per step beside the agent.
//! - [`social`]: social-navigation metrics (humans, discomfort, path irregularity, jerk).

pub mod clearance;
pub mod contact_class;
pub mod controller;
pub mod ode;
pub mod online;
pub mod social;

pub use clearance::clearance;
pub use controller::{ControlError, ControlOutput, Controller, Diagnostics, MAX_DIAGNOSTICS};
pub use ode::{AgentState, rk4_step};
pub use online::{Driver, Drivers};
