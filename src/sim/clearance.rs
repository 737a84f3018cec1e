//! The clearance of the agent: the smallest signed distance from its center to any obstacle,
//! minus its radius (negative means penetration).

use nalgebra::SVector;

use crate::geometry::Obstacle;

/// `min_i (signed_distance_i(P, t) − r)` and the index of that obstacle (`+∞`, `None` without
/// obstacles).
pub fn clearance<const D: usize>(
    obstacles: &[Obstacle<D>],
    t: f64,
    position: &SVector<f64, D>,
    agent_radius: f64,
) -> (f64, Option<usize>) {
    let mut best = (f64::INFINITY, None);
    for (i, o) in obstacles.iter().enumerate() {
        if !o.present(t) {
            continue;
        }
        let d = o.at(t).project(position).signed_distance - agent_radius;
        if d < best.0 {
            best = (d, Some(i));
        }
    }
    best
}
