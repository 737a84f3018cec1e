//! The "accelerating obstacles" family of campaigns: the spec's optional
//! `obstacles.oscillation` adds an [`oscillation`](crate::geometry::motion::Oscillation) motion to
//! every generated obstacle (the model: docs/obstacles.md, "Oscillation"; the results:
//! docs/comparison.md, "Random worlds: accelerating obstacles").
//!
//! Per obstacle: one frequency `f` from `frequency`; the center oscillates along a uniform
//! direction with an amplitude from `amplitude` (m); the orientation with an amplitude from
//! `angular_amplitude` (rad; 2D: the heading, 3D: a rotation vector along a uniform axis); each
//! semi-axis breathes with the amplitude `b·min(s_j(0), s_j(T))`, `b` from `breathing` (< 1, so
//! the semi-axes stay positive); phases uniform in `[−π, π)` (one for the center, one for the
//! orientation, one for the semi-axes). The peak acceleration of the center is
//! `A (2π f)²` on top of the constant model's zero.
//!
//! Only basic operations and square roots produce the numbers written (the phases are written
//! as drawn), and the placement tests enlarge the bounding sphere of the constant model by
//! `‖A_c‖ + max_j A_s,j`, which contains the oscillating obstacle at every time, so the
//! generator stays portable bit for bit.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::spec::{Range, check_knob_range};
use super::uniforms::Uniforms;
use crate::world::AngleSpec;
use crate::world::motion::{MotionSpec, OscillationSpec, SinusoidSpec};

fn zero() -> Range {
    [0.0, 0.0]
}

/// `obstacles.oscillation`: the ranges of the sinusoids added to each obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OscillationKnobs {
    /// Frequency, Hz (one per obstacle, shared by its center, orientation and semi-axes).
    pub frequency: Range,
    /// Amplitude of the center's oscillation, m (default 0).
    #[serde(default = "zero")]
    pub amplitude: Range,
    /// Amplitude of the orientation's oscillation, rad (default 0).
    #[serde(default = "zero")]
    pub angular_amplitude: Range,
    /// Breathing: the semi-axes' amplitude as a fraction of their smallest value over the
    /// duration, in `[0, 1)` (default 0).
    #[serde(default = "zero")]
    pub breathing: Range,
}

impl OscillationKnobs {
    /// A one-line summary for world descriptions.
    pub fn summary(&self) -> String {
        let r = |x: Range| {
            if x[0] == x[1] {
                format!("{}", x[0])
            } else {
                format!("{}-{}", x[0], x[1])
            }
        };
        format!(
            "; oscillation {} Hz, amplitude {} m, angular amplitude {} rad, breathing {}",
            r(self.frequency),
            r(self.amplitude),
            r(self.angular_amplitude),
            r(self.breathing)
        )
    }

    /// Checks the ranges (`[min, max]`, finite, ≥ 0; breathing below 1); `Err((path, message))`
    /// with the path below `obstacles.oscillation`.
    pub fn check(&self) -> Result<(), (String, String)> {
        for (name, x, max) in [
            ("frequency", self.frequency, f64::INFINITY),
            ("amplitude", self.amplitude, f64::INFINITY),
            ("angular_amplitude", self.angular_amplitude, f64::INFINITY),
            ("breathing", self.breathing, 1.0),
        ] {
            check_knob_range(format!("obstacles.oscillation.{name}"), x, false, max)?;
        }
        Ok(())
    }

    /// Draws the motion of an obstacle of dimension `d`, semi-axes `s0` and rates `rates` over
    /// `[0, duration]`; returns it with the enlargement of its bounding sphere.
    pub fn draw(
        &self,
        rng: &mut impl Uniforms,
        d: usize,
        s0: &[f64],
        rates: &[f64],
        duration: f64,
    ) -> (MotionSpec, f64) {
        let f = rng.in_range("oscillation.frequency", self.frequency);
        let amplitude = rng.in_range("oscillation.amplitude", self.amplitude);
        let center: Vec<f64> = rng
            .unit_vector("oscillation.direction", d)
            .into_iter()
            .map(|u| amplitude * u)
            .collect();
        let phase_c = rng.uniform("oscillation.phase_center", -PI, PI);
        let angular = rng.in_range("oscillation.angular_amplitude", self.angular_amplitude);
        let rotation = if d == 2 {
            let sign = if rng.coin("oscillation.angular_sign") {
                -1.0
            } else {
                1.0
            };
            AngleSpec::Scalar(sign * angular)
        } else {
            AngleSpec::Vector(
                rng.unit_vector("oscillation.angular_axis", 3)
                    .into_iter()
                    .map(|u| angular * u)
                    .collect(),
            )
        };
        let phase_r = rng.uniform("oscillation.phase_rotation", -PI, PI);
        let b = rng.in_range("oscillation.breathing", self.breathing);
        let breathing: Vec<f64> = s0
            .iter()
            .zip(rates)
            .map(|(s, r)| b * s.min(s + r * duration))
            .collect();
        let phase_s = rng.uniform("oscillation.phase_semi_axes", -PI, PI);
        let reach = center.iter().map(|x| x * x).sum::<f64>().sqrt()
            + breathing.iter().copied().fold(0.0, f64::max);
        let sinusoid = |amplitude: AngleSpec, phase: f64| SinusoidSpec {
            amplitude,
            frequency: AngleSpec::Scalar(f),
            phase: Some(AngleSpec::Scalar(phase)),
        };
        let motion = MotionSpec::Oscillation(OscillationSpec {
            center: Some(sinusoid(AngleSpec::Vector(center), phase_c)),
            rotation: Some(sinusoid(rotation, phase_r)),
            semi_axes: Some(sinusoid(AngleSpec::Vector(breathing), phase_s)),
        });
        // Round the enlargement up so that the sphere test stays conservative.
        (motion, reach * (1.0 + 1e-12))
    }
}
