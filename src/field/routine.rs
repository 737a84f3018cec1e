//! Which closest-point routine of the geometry core the field uses.

use nalgebra::SVector;

use crate::geometry::{Bisection, Halley, ObstacleState, Projection};

/// The closest-point routine behind `P^c(P)`, `d` and `n̂`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ProjectionRoutine {
    /// The fast default ([`Halley`]).
    #[default]
    Fast,
    /// The full-precision reference ([`Bisection`]), slower; for tests that need a projection
    /// free of iteration error (e.g. convergence of finite differences).
    Exact,
}

impl ProjectionRoutine {
    /// The projection of `p` on the obstacle state with this routine.
    #[inline]
    pub fn project<const D: usize>(
        self,
        state: &ObstacleState<D>,
        p: &SVector<f64, D>,
    ) -> Projection<D> {
        match self {
            Self::Fast => state.project_with(&Halley, p),
            Self::Exact => state.project_with(&Bisection, p),
        }
    }
}
