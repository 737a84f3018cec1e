//! The interface between a controller and an integrator (the plain RK4 of [`super::ode`], or the
//! Rapier backend): one call per step (per stage for RK4) with the agent's time, position and
//! velocity.

use nalgebra::SVector;

use crate::field::FieldError;

/// The output of one control evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<const D: usize> {
    /// The control input (acceleration) `u`, after saturation.
    pub u: SVector<f64, D>,
    /// The field `h` at the agent (the desired velocity).
    pub h: SVector<f64, D>,
    /// Whether `u` was saturated to the input bound `ū`.
    pub saturated: bool,
}

/// A feedback law `u(t, P, V)` for a double integrator `Ṗ = V`, `V̇ = u`.
pub trait Controller<const D: usize> {
    /// The control at time `t`, position `position` and velocity `velocity`; an error (never a
    /// panic, never NaN) on numerical failure.
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, FieldError>;
}
