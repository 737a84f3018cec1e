//! The `track` model: timed keyframes from a CSV file (docs/world-format.md, "Track files"),
//! read when the world is loaded ([`super::resolve_tracks`]) and joined as `waypoints` are.

use std::sync::Arc;

use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

use super::waypoints::{InterpolationSpec, interpolation};
use super::{At, MotionConfig};
use crate::geometry::motion::{Constant, Keyframe, Motion, Present, Waypoints};
use crate::world::error::WorldError;
use crate::world::track::Track;

/// `{"model": "track", "file": ...}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Interpolation of keyframes (default cubic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<InterpolationSpec>,
    /// The track's CSV file, relative to the world file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// When the obstacle exists: `"always"` (the default: before its first keyframe it holds
    /// the first, after its last the last) or `"keyframes"` (from its first keyframe's time to
    /// its last's, absent outside: a recorded pedestrian entering and leaving the scene).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub presence: Option<TrackPresence>,
    /// The track's rows, read when the world is loaded ([`super::resolve_tracks`]).
    #[serde(skip)]
    pub track: Option<Arc<Track>>,
}

/// A track obstacle's presence (`TrackSpec::presence`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackPresence {
    /// At every time, holding the first and last keyframes beyond them.
    Always,
    /// Over `[first keyframe's t, last keyframe's t]` only.
    Keyframes,
}

impl MotionConfig for TrackSpec {
    const KEYFRAMED: bool = true;
    const FIELD: &'static str = "file";
    const SHAPE_FIELD: &'static str = "file";

    fn build<const D: usize>(
        &self,
        at: &At,
        _constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
    ) -> Result<Arc<dyn Motion<D>>, WorldError> {
        let keys: Vec<Keyframe<D>> = {
            let Some(track) = &self.track else {
                return Err(at.err(
                    "file",
                    "the track's CSV file was not read: load the world from its file",
                ));
            };
            if track.dimension != D {
                return Err(at.err(
                    "file",
                    format!(
                        "{}: a {}D track in a {D}D world",
                        track.file, track.dimension
                    ),
                ));
            }
            track
                .rows
                .iter()
                .map(|r| {
                    let mut rot = Vector3::zeros();
                    for (k, x) in r.rotation.iter().enumerate() {
                        rot[k] = *x;
                    }
                    Keyframe::new(
                        r.t,
                        SVector::from_column_slice(&r.center),
                        rot,
                        SVector::from_column_slice(&r.semi_axes),
                    )
                })
                .collect()
        };
        let span = keys.first().zip(keys.last()).map_or((0.0, 0.0), |(a, b)| (a.t, b.t));
        let motion = Waypoints::new(keys, interpolation(self.interpolation))
            .map_err(|e| at.err(Self::FIELD, e.to_string()))?;
        if self.presence == Some(TrackPresence::Keyframes) {
            let present = Present::new(Arc::new(motion), span.0, span.1)
                .ok_or_else(|| at.err("presence", "the keyframes' times are not ordered"))?;
            return Ok(Arc::new(present));
        }
        Ok(Arc::new(motion))
    }
}
