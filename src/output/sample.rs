//! One row of a trajectory: the agent's state, input and clearance at one time.

use nalgebra::SVector;

/// The state of the run at time `t` (one row of `trajectory.csv`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const D: usize> {
    /// Time, s.
    pub t: f64,
    /// Agent position `P(t)`.
    pub position: SVector<f64, D>,
    /// Agent velocity `V(t)`.
    pub velocity: SVector<f64, D>,
    /// Control input `u(t)` applied from `t` (after saturation).
    pub control: SVector<f64, D>,
    /// The oracle's smallest signed distance from the agent to any obstacle or wall (negative:
    /// penetration); `+∞` when there is nothing to collide with.
    pub clearance: f64,
}

impl<const D: usize> Sample<D> {
    /// The first non-finite value of the sample, as `(column name, value)`; the clearance may
    /// be `+∞` (nothing to collide with) but not NaN or `−∞`.
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        const AXES: [&str; 3] = ["x", "y", "z"];
        let axis = |k: usize| AXES.get(k).map_or_else(|| k.to_string(), |a| a.to_string());
        if !self.t.is_finite() {
            return Some(("t".into(), self.t));
        }
        for (prefix, v) in [
            ("p", &self.position),
            ("v", &self.velocity),
            ("u", &self.control),
        ] {
            if let Some(k) = (0..D).find(|&k| !v[k].is_finite()) {
                return Some((format!("{prefix}{}", axis(k)), v[k]));
            }
        }
        if self.clearance.is_nan() || self.clearance == f64::NEG_INFINITY {
            return Some(("clearance".into(), self.clearance));
        }
        None
    }
}
