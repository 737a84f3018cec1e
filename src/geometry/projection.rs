//! The answer of a closest-point query.

use nalgebra::SVector;

/// The closest boundary point of an ellipse/ellipsoid to a query point `P`.
///
/// In the paper's notation: `point` is `P^c(P)`, `signed_distance` is `d(P) = ‖P − P^c‖` with
/// a negative sign when `P` is inside, and `normal` is `n̂(P^c)`, the outward unit normal of
/// the boundary at `P^c` (so that `P = P^c + signed_distance · n̂`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<const D: usize> {
    /// The closest boundary point `P^c(P)`.
    pub point: SVector<f64, D>,
    /// `±‖P − P^c‖`: positive outside, zero on the boundary, negative inside.
    pub signed_distance: f64,
    /// The outward unit normal `n̂` of the boundary at `P^c`.
    pub normal: SVector<f64, D>,
}

impl<const D: usize> Projection<D> {
    /// Whether the query point lies strictly inside the obstacle.
    pub fn is_inside(&self) -> bool {
        self.signed_distance < 0.0
    }
}
