//! The "keyframed obstacles" family of campaigns: the spec's optional `obstacles.waypoints`
//! replaces every generated obstacle's constant motion by a
//! [`waypoints`](crate::geometry::motion::Waypoints) motion (the model: docs/obstacles.md,
//! "Waypoints"; the world-file form: docs/world-format.md, "Motion models").
//!
//! Per obstacle, drawn right after its constant-model fields, in this order: the number `n` of
//! keyframes from `keyframes`; in 3D the base rotation vector `r0` (a uniform axis times an
//! angle uniform in `[0, π]`; in 2D the base heading is the obstacle's drawn θ); then for each
//! keyframe after the first, its time (the previous one's plus a gap from `interval`), its
//! center (the drawn center plus a distance from `reach` along a uniform direction), its
//! orientation (2D: θ plus or minus an angle from `turn`; 3D: `r0` plus a rotation vector of
//! norm from `turn` along a uniform axis) and its semi-axes (the drawn ones times `1 + δ`, `δ`
//! uniform in `[−b, b]`, `b` from `breathing`). The first keyframe, at t = 0, is the drawn
//! center, orientation and semi-axes; the drawn velocity, angular velocity and growth rates are
//! dropped (the waypoints model takes its pose from the keyframes alone). After the last
//! keyframe the obstacle holds still.
//!
//! Containment. Each component of the center and of the semi-axes is interpolated on its own,
//! linearly or by cubic Hermite pieces with the shape-preserving slopes
//! ([`monotone_slopes`](crate::geometry::motion::hermite::monotone_slopes): zero at a local
//! extremum and at the ends, otherwise of the secant's sign and at most three times the smaller
//! adjacent secant), so every piece is monotone between its keyframes and never leaves their
//! range. The center therefore stays in the box spanned by the keyframes' centers, and the
//! obstacle in the ball around the drawn center `c0` of radius
//! `‖(max_k |c_k,j − c0,j|)_j‖ + max_k max_j s_k,j` — the box's farthest corner, not the
//! farthest keyframe, because the components of one piece need not move in step. The
//! placement tests use that ball, rounded up by a relative `1e-12` and an absolute
//! `1e-12·max_j |c0,j|` for the rounding of the interpolation.
//!
//! Only basic operations and square roots produce the numbers written, so the generator stays
//! portable bit for bit.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::spec::{Range, check_knob_range};
use super::sphere::MovingBall;
use super::uniforms::Uniforms;
use crate::world::AngleSpec;
use crate::world::ObstacleSpec;
use crate::world::motion::{InterpolationSpec, KeyframeSpec, MotionSpec, WaypointsSpec};

/// The most keyframes an obstacle may get.
pub const MAX_KEYFRAMES: usize = 1000;

fn zero() -> Range {
    [0.0, 0.0]
}

/// `obstacles.waypoints`: the ranges of the keyframes given to each obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointKnobs {
    /// Number of keyframes `[min, max]` (integers, 1 to [`MAX_KEYFRAMES`]), the first at t = 0.
    pub keyframes: [usize; 2],
    /// Time from one keyframe to the next, s (> 0).
    pub interval: Range,
    /// Distance of a keyframe's center from the drawn center, m (default 0).
    #[serde(default = "zero")]
    pub reach: Range,
    /// Angle of a keyframe's orientation from the drawn one, rad (2D: the heading's offset with
    /// a random sign; 3D: the norm of a rotation vector added to the base one; default 0).
    #[serde(default = "zero")]
    pub turn: Range,
    /// Bound `b` of a keyframe's scale factor `1 + δ`, `δ` uniform in `[−b, b]`, applied to all
    /// the drawn semi-axes; in `[0, 1)` (default 0).
    #[serde(default = "zero")]
    pub breathing: Range,
    /// How keyframes are joined (`"cubic"`, the default, or `"linear"`).
    #[serde(default)]
    pub interpolation: InterpolationSpec,
}

impl WaypointKnobs {
    /// A one-line summary for world descriptions.
    pub fn summary(&self) -> String {
        let r = |x: Range| {
            if x[0] == x[1] {
                format!("{}", x[0])
            } else {
                format!("{}-{}", x[0], x[1])
            }
        };
        let n = if self.keyframes[0] == self.keyframes[1] {
            format!("{}", self.keyframes[0])
        } else {
            format!("{}-{}", self.keyframes[0], self.keyframes[1])
        };
        let interpolation = match self.interpolation {
            InterpolationSpec::Cubic => "cubic",
            InterpolationSpec::Linear => "linear",
        };
        format!(
            "; waypoints: {n} {interpolation} keyframes {} s apart, reach {} m, turn {} rad, breathing {}",
            r(self.interval),
            r(self.reach),
            r(self.turn),
            r(self.breathing)
        )
    }

    /// Checks the knobs (`keyframes` a range of integers within 1 to [`MAX_KEYFRAMES`];
    /// `interval` finite and > 0; `reach`, `turn` finite and ≥ 0; `breathing` within `[0, 1)`);
    /// `Err((path, message))` with the path below `obstacles.waypoints`.
    pub fn check(&self) -> Result<(), (String, String)> {
        let [lo, hi] = self.keyframes;
        if !(1 <= lo && lo <= hi && hi <= MAX_KEYFRAMES) {
            return Err((
                "obstacles.waypoints.keyframes".to_string(),
                format!(
                    "[{lo}, {hi}]: expected a range [min, max] of integers within 1 to {MAX_KEYFRAMES}"
                ),
            ));
        }
        for (name, x, positive, max) in [
            ("interval", self.interval, true, f64::INFINITY),
            ("reach", self.reach, false, f64::INFINITY),
            ("turn", self.turn, false, f64::INFINITY),
            ("breathing", self.breathing, false, 1.0),
        ] {
            check_knob_range(format!("obstacles.waypoints.{name}"), x, positive, max)?;
        }
        Ok(())
    }

    /// Draws the keyframes of `obstacle` (of dimension `d`, with its constant-model fields as
    /// drawn) and returns the keyframed obstacle with the ball that contains it at every time
    /// (module documentation).
    pub fn draw(
        &self,
        rng: &mut impl Uniforms,
        d: usize,
        obstacle: ObstacleSpec,
    ) -> (ObstacleSpec, MovingBall) {
        let c0 = obstacle.center.clone();
        let s0 = obstacle.semi_axes.clone();
        let n = rng.integer(
            "waypoints.keyframes",
            self.keyframes[0] as u64,
            self.keyframes[1] as u64,
        ) as usize;
        let base: Vec<f64> = if d == 2 {
            match &obstacle.orientation {
                Some(AngleSpec::Scalar(theta)) => vec![*theta],
                _ => vec![0.0],
            }
        } else {
            let angle = rng.uniform("waypoints.base_angle", 0.0, PI);
            rng.unit_vector("waypoints.base_axis", 3)
                .into_iter()
                .map(|u| angle * u)
                .collect()
        };
        let angle_spec = |r: Vec<f64>| {
            if d == 2 {
                AngleSpec::Scalar(r[0])
            } else {
                AngleSpec::Vector(r)
            }
        };
        let mut keyframes = Vec::with_capacity(n);
        keyframes.push(KeyframeSpec {
            t: 0.0,
            center: c0.clone(),
            rotation: Some(angle_spec(base.clone())),
            semi_axes: s0.clone(),
            velocity: None,
            rotation_rate: None,
            semi_axes_rate: None,
        });
        let mut t = 0.0;
        for _ in 1..n {
            t += rng.in_range("keyframe.interval", self.interval);
            let distance = rng.in_range("keyframe.reach", self.reach);
            let center: Vec<f64> = rng
                .unit_vector("keyframe.direction", d)
                .into_iter()
                .zip(&c0)
                .map(|(u, c)| c + distance * u)
                .collect();
            let turn = rng.in_range("keyframe.turn", self.turn);
            let rotation: Vec<f64> = if d == 2 {
                let sign = if rng.coin("keyframe.turn_sign") {
                    -1.0
                } else {
                    1.0
                };
                vec![base[0] + sign * turn]
            } else {
                rng.unit_vector("keyframe.turn_axis", 3)
                    .into_iter()
                    .zip(&base)
                    .map(|(u, r)| r + turn * u)
                    .collect()
            };
            let b = rng.in_range("keyframe.breathing", self.breathing);
            let factor = 1.0 + rng.uniform("keyframe.scale", -b, b);
            let semi_axes: Vec<f64> = s0.iter().map(|s| s * factor).collect();
            keyframes.push(KeyframeSpec {
                t,
                center,
                rotation: Some(angle_spec(rotation)),
                semi_axes,
                velocity: None,
                rotation_rate: None,
                semi_axes_rate: None,
            });
        }
        // The box of the keyframes' centers around c0, and the largest semi-axis of all.
        let displacement = (0..d)
            .map(|j| {
                keyframes
                    .iter()
                    .map(|k| (k.center[j] - c0[j]).abs())
                    .fold(0.0, f64::max)
            })
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        let largest = keyframes
            .iter()
            .flat_map(|k| k.semi_axes.iter().copied())
            .fold(0.0, f64::max);
        let scale = c0.iter().map(|x| x.abs()).fold(0.0, f64::max);
        let radius = (displacement + largest) * (1.0 + 1e-12) + 1e-12 * scale;
        let ball = MovingBall {
            center: c0,
            velocity: vec![0.0; d],
            radius,
            rate: 0.0,
        };
        let motion = MotionSpec::Waypoints(WaypointsSpec {
            interpolation: Some(self.interpolation),
            keyframes: Some(keyframes),
        });
        let obstacle = ObstacleSpec {
            center: Vec::new(),
            velocity: None,
            semi_axes: Vec::new(),
            semi_axes_rate: None,
            orientation: None,
            angular_velocity: None,
            motion: Some(motion),
            ..obstacle
        };
        (obstacle, ball)
    }
}
