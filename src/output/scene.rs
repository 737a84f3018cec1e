//! What the figures draw besides the trajectory: obstacles, goal and bounds, as plain data.

use nalgebra::SVector;

use crate::geometry::Obstacle;

/// The static description of a run for the figures.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a, const D: usize> {
    /// The obstacles (walls made from bounds may be included or not; the bounds are drawn
    /// anyway).
    pub obstacles: &'a [Obstacle<D>],
    /// The goal `Pf`.
    pub goal: SVector<f64, D>,
    /// The box domain `(min, max)`, if any.
    pub bounds: Option<(SVector<f64, D>, SVector<f64, D>)>,
}
