//! Social-navigation metrics of a run (docs/crowds.md, "Social-navigation metrics").
//!
//! - which obstacles are **humans** ([`is_human`]): the crowd's pedestrians (`crowd[i]`) and
//!   recorded pedestrians (names starting with `ped`, as `cavf track import` and
//!   `cavf track scene` name them);
//! - the **discomfort distance** [`DISCOMFORT_DISTANCE`] = 0.2 m of CrowdNav (Chen, Liu,
//!   Kreiss & Alahi, *Crowd-robot interaction: crowd-aware robot navigation with
//!   attention-based deep reinforcement learning*, ICRA 2019);
//! - **path irregularity** ([`path_irregularity`]): the total heading change per metre of path,
//!   after Guzzi, Giusti, Gambardella, Theraulaz & Di Caro, *Human-friendly robot navigation in
//!   dynamic environments*, ICRA 2013;
//! - **jerk** ([`mean_squared_jerk`]): the mean of `‖d³P/dt³‖²` over the run, from the second
//!   differences of the sampled velocity.
//!
//! The minimum distance to a human and the time within the discomfort distance are measured by
//! the run's oracle at every sample (`run::monitor`); the functions here work on the samples.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use super::contact_class::AT_REST_SPEED;

/// The social-navigation metrics of one run (`report.json`'s `social`); every number finite,
/// null when it does not exist.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SocialMetrics {
    /// Smallest clearance to a human over the samples, m; null without humans.
    pub min_human_clearance: Option<f64>,
    /// The fraction of the samples at which the clearance to the nearest human is below
    /// [`DISCOMFORT_DISTANCE`] (CrowdNav's discomfort frequency); null without humans.
    pub discomfort: Option<f64>,
    /// [`path_irregularity`], rad/m; null for a path of length 0.
    pub path_irregularity: Option<f64>,
    /// [`mean_squared_jerk`], m²/s⁶; null with fewer than three samples.
    pub jerk: Option<f64>,
}

/// Clearances to a human below this (m) count as discomfort: CrowdNav's `discomfort_dist`.
pub const DISCOMFORT_DISTANCE: f64 = 0.2;

/// Whether the obstacle named `name` is a human: a crowd pedestrian (`crowd[i]`) or a recorded
/// pedestrian (a name starting with `ped`).
pub fn is_human(name: &str) -> bool {
    name.starts_with("crowd[") || name.starts_with("ped")
}

/// The angle `a` wrapped to `(−π, π]`.
fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    let mut x = a % (2.0 * PI);
    if x > PI {
        x -= 2.0 * PI;
    } else if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

/// The path irregularity, rad/m: `Σ |θ_{k+1} − θ_k| / L`, the sum over consecutive samples at
/// which the agent moves (`‖V‖ ≥ AT_REST_SPEED`) of the change of its heading `θ` (the
/// direction of the horizontal velocity, the first two components; the difference wrapped to
/// `(−π, π]`), divided by the path length `path_length`. A straight path gives 0; `None` when
/// the path length is 0 or not finite.
pub fn path_irregularity<const D: usize>(
    velocities: &[SVector<f64, D>],
    path_length: f64,
) -> Option<f64> {
    if !(path_length > 0.0 && path_length.is_finite()) || D < 2 {
        return None;
    }
    let mut total = 0.0;
    let mut last: Option<f64> = None;
    for v in velocities {
        if v.norm() < AT_REST_SPEED {
            continue;
        }
        let theta = v[1].atan2(v[0]);
        if let Some(prev) = last {
            total += wrap(theta - prev).abs();
        }
        last = Some(theta);
    }
    Some(total / path_length).filter(|x| x.is_finite())
}

/// The mean squared jerk, m²/s⁶: the mean over `k = 1 … K−1` of `‖(V_{k+1} − 2V_k + V_{k−1})
/// / dt²‖²`, the squared second difference of the sampled velocities `V_0 … V_K` (the agent's
/// actual motion, whatever the backend). `None` with fewer than three samples or `dt ≤ 0`.
pub fn mean_squared_jerk<const D: usize>(velocities: &[SVector<f64, D>], dt: f64) -> Option<f64> {
    if velocities.len() < 3 || !(dt > 0.0) {
        return None;
    }
    let dt2 = dt * dt;
    let sum: f64 = velocities
        .windows(3)
        .map(|w| ((w[2] - 2.0 * w[1] + w[0]) / dt2).norm_squared())
        .sum();
    Some(sum / (velocities.len() - 2) as f64).filter(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn humans_are_crowd_and_recorded_pedestrians() {
        assert!(is_human("crowd[0]"));
        assert!(is_human("ped12"));
        assert!(!is_human("o1"));
        assert!(!is_human("wall"));
    }

    #[test]
    fn a_straight_path_is_regular_and_a_square_turns_by_two_pi() {
        let straight = vec![Vector2::new(1.0, 0.0); 10];
        assert_eq!(path_irregularity(&straight, 5.0), Some(0.0));
        // Four legs of a square of side 1, walked counter-clockwise: three quarter turns
        // between the legs (3π/2) over 4 m; standing still in between changes nothing.
        let mut v = Vec::new();
        for (x, y) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)] {
            v.push(Vector2::new(x, y));
            v.push(Vector2::zeros());
        }
        let pi = std::f64::consts::PI;
        let got = path_irregularity(&v, 4.0).unwrap();
        assert!((got - 1.5 * pi / 4.0).abs() < 1e-15, "{got}");
        // Turning back and forth across ±π counts the small turn, not 2π minus it.
        let w = [Vector2::new(-1.0, 1e-3), Vector2::new(-1.0, -1e-3)];
        let got = path_irregularity(&w, 1.0).unwrap();
        assert!((got - 2e-3).abs() < 1e-9, "{got}");
        assert_eq!(path_irregularity(&w, 0.0), None);
    }

    #[test]
    fn jerk_is_zero_at_constant_acceleration_and_exact_for_a_cubic() {
        let dt = 0.1;
        // V = a t: P quadratic, no jerk.
        let v: Vec<Vector2<f64>> = (0..20)
            .map(|k| Vector2::new(0.5 * k as f64 * dt, 0.0))
            .collect();
        assert!(mean_squared_jerk(&v, dt).unwrap() < 1e-20);
        // V = j t²/2: constant jerk j, and the second difference of t² is exact.
        let j = 3.0;
        let v: Vec<Vector2<f64>> = (0..20)
            .map(|k| Vector2::new(0.0, 0.5 * j * (k as f64 * dt).powi(2)))
            .collect();
        let got = mean_squared_jerk(&v, dt).unwrap();
        assert!((got - j * j).abs() < 1e-9, "{got}");
        assert_eq!(mean_squared_jerk(&v[..2], dt), None);
    }
}
