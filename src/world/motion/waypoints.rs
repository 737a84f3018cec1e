//! The `waypoints` model: timed keyframes in the world file, joined by cubic Hermite pieces
//! (default) or straight segments ([`crate::geometry::motion::waypoints`]).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{At, MotionConfig};
use crate::geometry::motion::{Constant, Interpolation, Keyframe, Motion, Waypoints};
use crate::world::angle::AngleSpec;
use crate::world::error::WorldError;
use crate::world::validate::{MAX_LENGTH, MIN_LENGTH};

/// How keyframes are joined (`"cubic"`, the default, or `"linear"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InterpolationSpec {
    /// C¹ cubic Hermite pieces.
    #[default]
    Cubic,
    /// Straight segments.
    Linear,
}

/// `{"model": "waypoints", ...}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// Interpolation of keyframes (default cubic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<InterpolationSpec>,
    /// The keyframes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keyframes: Option<Vec<KeyframeSpec>>,
}

/// One keyframe of `waypoints`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    /// Time, s.
    pub t: f64,
    /// Center.
    pub center: Vec<f64>,
    /// Heading θ (2D, a number) or rotation vector (3D, an array); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<AngleSpec>,
    /// Semi-axes.
    pub semi_axes: Vec<f64>,
    /// The center's velocity here (cubic only; default: finite differences).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<f64>>,
    /// The rate of `rotation` here (cubic only; default: finite differences).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_rate: Option<AngleSpec>,
    /// The semi-axes' rate here (cubic only; default: finite differences).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_axes_rate: Option<Vec<f64>>,
}

pub(super) fn interpolation(spec: Option<InterpolationSpec>) -> Interpolation {
    match spec.unwrap_or_default() {
        InterpolationSpec::Cubic => Interpolation::Cubic,
        InterpolationSpec::Linear => Interpolation::Linear,
    }
}

impl MotionConfig for WaypointsSpec {
    const KEYFRAMED: bool = true;
    const FIELD: &'static str = "keyframes";
    const SHAPE_FIELD: &'static str = "keyframes";

    fn build<const D: usize>(
        &self,
        at: &At,
        _constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
    ) -> Result<Arc<dyn Motion<D>>, WorldError> {
        let interp = interpolation(self.interpolation);

        let Some(list) = &self.keyframes else {
            return Err(at.err(
                "keyframes",
                "the waypoints model needs `keyframes` (at least one)",
            ));
        };
        if list.is_empty() {
            return Err(at.err("keyframes", "at least one keyframe is needed"));
        }
        let mut keys = Vec::with_capacity(list.len());
        for (k, s) in list.iter().enumerate() {
            let p = |f: &str| format!("keyframes[{k}].{f}");
            if !s.t.is_finite() {
                return Err(at.err(&p("t"), format!("{} is not finite", s.t)));
            }
            if let Some(prev) = list[..k].last()
                && !(s.t > prev.t)
            {
                return Err(at.err(&p("t"), "keyframes must be in increasing time order"));
            }
            let semi_axes = at.vector::<D>(&p("semi_axes"), &s.semi_axes)?;
            if let Some(j) =
                (0..D).find(|&j| !(MIN_LENGTH..=MAX_LENGTH).contains(&semi_axes[j]))
            {
                return Err(at.err(
                    &p("semi_axes"),
                    format!(
                        "semi-axis {j} = {} is outside [1e-6, 1e6] m (the supported scale)",
                        semi_axes[j]
                    ),
                ));
            }
            let center = at.vector::<D>(&p("center"), &s.center)?;
            if let Some(j) = (0..D).find(|&j| center[j].abs() > MAX_LENGTH) {
                return Err(at.err(
                    &p("center"),
                    format!(
                        "component {j} = {} is not within ±1e6 m (the supported scale)",
                        center[j]
                    ),
                ));
            }
            let mut key = Keyframe::new(
                s.t,
                center,
                at.rotation::<D>(&p("rotation"), &s.rotation)?,
                semi_axes,
            );
            let rates = [
                ("velocity", s.velocity.is_some()),
                ("rotation_rate", s.rotation_rate.is_some()),
                ("semi_axes_rate", s.semi_axes_rate.is_some()),
            ];
            if interp == Interpolation::Linear
                && let Some((name, _)) = rates.iter().find(|(_, given)| *given)
            {
                return Err(at.err(&p(name), "rates are given only with cubic interpolation"));
            }
            if let Some(v) = &s.velocity {
                key.velocity = Some(at.vector::<D>(&p("velocity"), v)?);
            }
            if s.rotation_rate.is_some() {
                key.rotation_rate =
                    Some(at.rotation::<D>(&p("rotation_rate"), &s.rotation_rate)?);
            }
            if let Some(v) = &s.semi_axes_rate {
                key.semi_axes_rate = Some(at.vector::<D>(&p("semi_axes_rate"), v)?);
            }
            keys.push(key);
        }
        let motion = Waypoints::new(keys, interp).map_err(|e| at.err(Self::FIELD, e.to_string()))?;
        Ok(Arc::new(motion))
    }
}
