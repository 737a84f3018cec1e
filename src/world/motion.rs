//! An obstacle's `motion` section (docs/world-format.md, "Motion models"; the math in
//! docs/obstacles.md): the registry of the world file's motion models, internally tagged by
//! `model`, one file per model under `src/world/motion/` (its section's fields and how it
//! builds its [`Motion`]).
//!
//! Without `motion` an obstacle follows the paper's constant model from its `center`,
//! `velocity`, `orientation`, `angular_velocity`, `semi_axes`, `semi_axes_rate`. With a
//! keyframed model (`waypoints`, `track`) the pose comes from the keyframes alone: `center` and
//! `semi_axes` are left out, and `velocity`, `orientation`, `angular_velocity`,
//! `semi_axes_rate` are left out or zero; with `oscillation`, those fields are the constant
//! part and the sinusoids are added to it.

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use nalgebra::{SVector, Vector3};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize};

use super::angle::AngleSpec;
use super::error::{Problem, TOP_LEVEL, WorldError, readable_path};
use super::file::{ObstacleSpec, WorldFile};
use super::files::{FileRoots, LoadOptions};
use super::track::parse_track_limited;
use super::validate::{MAX_LENGTH, MIN_LENGTH};
use crate::geometry::Obstacle;
use crate::geometry::motion::{Constant, Motion};

/// A motion model of the world file: its section's fields (a serde struct with
/// `deny_unknown_fields`, its `model` name aside) and how it builds the obstacle's motion.
pub trait MotionConfig:
    Clone + fmt::Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// Whether the pose comes from keyframes rather than from the obstacle's constant-model
    /// fields (which are then left out, or zero).
    const KEYFRAMED: bool;
    /// The field that carries the model's motion (for errors about the whole motion).
    const FIELD: &'static str;
    /// The field named when the shape fails over the duration.
    const SHAPE_FIELD: &'static str;

    /// The motion of a world of dimension `D`; `constant` builds the constant model from the
    /// obstacle's own fields; errors name their path under `at`.
    fn build<const D: usize>(
        &self,
        at: &At,
        constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
    ) -> Result<Arc<dyn Motion<D>>, WorldError>;
}

/// The registry: one line per motion model, `Variant = "name" => module::Spec`, which declares
/// the module `src/world/motion/module.rs` and generates [`MotionSpec`]'s variant.
macro_rules! motions {
    ($($(#[$doc:meta])* $variant:ident = $name:literal => $module:ident :: $spec:ident,)+) => {
        $(pub mod $module;)+
        $(pub use $module::$spec;)+

        /// `obstacles[i].motion`: one model, internally tagged by `model`.
        #[derive(Clone, Debug, PartialEq, Serialize)]
        #[serde(tag = "model")]
        pub enum MotionSpec {
            $($(#[$doc])* #[serde(rename = $name)] $variant($spec),)+
        }

        impl MotionSpec {
            /// The model names, as written in world files.
            pub const MODELS: &'static [&'static str] = &[$($name),+];

            /// The model's name.
            pub fn model(&self) -> &'static str {
                match self {
                    $(MotionSpec::$variant(_) => $name,)+
                }
            }

            /// Whether the pose comes from keyframes (`waypoints`, `track`) rather than from the
            /// obstacle's constant-model fields.
            pub fn is_keyframed(&self) -> bool {
                match self {
                    $(MotionSpec::$variant(_) => <$spec as MotionConfig>::KEYFRAMED,)+
                }
            }

            fn fields(&self) -> (&'static str, &'static str) {
                match self {
                    $(MotionSpec::$variant(_) => (
                        <$spec as MotionConfig>::FIELD,
                        <$spec as MotionConfig>::SHAPE_FIELD,
                    ),)+
                }
            }

            fn build<const D: usize>(
                &self,
                at: &At,
                constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
            ) -> Result<Arc<dyn Motion<D>>, WorldError> {
                match self {
                    $(MotionSpec::$variant(s) => s.build::<D>(at, constant),)+
                }
            }

            /// The section of the model `name` from its other fields.
            fn from_fields(
                name: &str,
                fields: serde_json::Value,
            ) -> Option<Result<Self, serde_path_to_error::Error<serde_json::Error>>> {
                match name {
                    $($name => Some(serde_path_to_error::deserialize(fields).map(MotionSpec::$variant)),)+
                    _ => None,
                }
            }
        }
    };
}

motions! {
    /// Timed keyframes in the world file.
    Waypoints = "waypoints" => waypoints::WaypointsSpec,
    /// The constant model plus sinusoids.
    Oscillation = "oscillation" => oscillation::OscillationSpec,
    /// Timed keyframes from a CSV file.
    Track = "track" => track::TrackSpec,
}

pub use oscillation::SinusoidSpec;
pub use waypoints::{InterpolationSpec, KeyframeSpec};

/// How an error inside a motion section names its path below the section: the message
/// `motion field `PATH`: MESSAGE`, which the world loader turns into the path
/// `...motion.PATH` ([`split_motion_path`]).
const LOCATED: &str = "motion field `";

fn located(path: &str, message: impl fmt::Display) -> String {
    format!("{LOCATED}{path}`: {message}")
}

/// `(PATH, MESSAGE)` of a message made by a motion section's deserializer for an error at
/// `PATH` below the section; `None` for any other message.
pub fn split_motion_path(message: &str) -> Option<(&str, &str)> {
    let rest = message.strip_prefix(LOCATED)?;
    let end = rest.find("`: ")?;
    Some((&rest[..end], &rest[end + 3..]))
}

/// The section is read whole, its `model` picks the variant, and the variant's fields are read
/// with their own paths, so that an error names the field below the section
/// (`obstacles[0].motion.keyframes[1].t`), as a plain struct's would.
impl<'de> Deserialize<'de> for MotionSpec {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        use serde::de::Error;
        let mut fields = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        let name = match fields.remove("model") {
            None => return Err(De::Error::missing_field("model")),
            Some(serde_json::Value::String(s)) => s,
            Some(other) => {
                return Err(De::Error::custom(located(
                    "model",
                    format!("invalid type: {other}, expected a motion model name"),
                )));
            }
        };
        let unknown = || {
            let names: Vec<String> = MotionSpec::MODELS
                .iter()
                .map(|n| format!("`{n}`"))
                .collect();
            located(
                "model",
                format!(
                    "unknown variant `{name}`, expected one of {}",
                    names.join(", ")
                ),
            )
        };
        match MotionSpec::from_fields(&name, serde_json::Value::Object(fields)) {
            None => Err(De::Error::custom(unknown())),
            Some(Ok(spec)) => Ok(spec),
            Some(Err(e)) => {
                let message = e.inner().to_string();
                let path = readable_path(e.path(), &message);
                Err(De::Error::custom(if path == TOP_LEVEL {
                    message
                } else {
                    located(&path, message)
                }))
            }
        }
    }
}

/// Names the CSV file of every `track` motion by its absolute path (`base`, the world file's
/// directory, joined with the file and made canonical; left as written if it cannot be).
pub fn absolute_track_files(world: &mut WorldFile, base: &Path) {
    for o in &mut world.obstacles {
        let Some(MotionSpec::Track(m)) = o.motion.as_mut() else {
            continue;
        };
        if let Some(name) = &m.file
            && let Ok(full) = base.join(name).canonicalize()
        {
            m.file = Some(full.display().to_string());
        }
    }
}

/// Reads the CSV file of every `track` motion, relative to `base` (the world file's directory)
/// and confined to it and `options.data_dirs` ([`FileRoots`]), and keeps its rows in the spec.
/// `file` names the world file in errors.
pub fn resolve_tracks(
    world: &mut WorldFile,
    file: &str,
    base: &Path,
    options: &LoadOptions,
) -> Result<(), WorldError> {
    let mut roots: Option<FileRoots> = None;
    for (i, o) in world.obstacles.iter_mut().enumerate() {
        let Some(MotionSpec::Track(m)) = o.motion.as_mut() else {
            continue;
        };
        let at = format!("obstacles[{i}].motion.file");
        let Some(name) = &m.file else {
            return Err(err(file, at, "a track needs its CSV `file`"));
        };
        let roots = match &mut roots {
            Some(r) => r,
            None => roots.insert(FileRoots::new(base, options, file, &at)?),
        };
        let named = roots.read(name, file, &at)?;
        let track = parse_track_limited(&named.display, &named.text, &options.limits)
            .map_err(|e| err(file, at.clone(), e.to_string()))?;
        m.track = Some(Arc::new(track));
    }
    Ok(())
}

fn err(file: &str, path: impl Into<String>, message: impl Into<String>) -> WorldError {
    WorldError::new(file, path, Problem::Motion(message.into()))
}

/// Checks builder: names the world file and the obstacle's path.
pub struct At<'a> {
    file: &'a str,
    prefix: String,
}

impl At<'_> {
    /// An error at `PREFIX.path`.
    pub fn err(&self, path: &str, message: impl Into<String>) -> WorldError {
        err(self.file, format!("{}.{path}", self.prefix), message)
    }

    /// A vector of `D` finite numbers.
    pub fn vector<const D: usize>(
        &self,
        path: &str,
        v: &[f64],
    ) -> Result<SVector<f64, D>, WorldError> {
        if v.len() != D {
            return Err(WorldError::new(
                self.file,
                format!("{}.{path}", self.prefix),
                Problem::MixedDimension {
                    found: v.len(),
                    expected: D,
                },
            ));
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.err(path, format!("component {k} is not finite: {}", v[k])));
        }
        Ok(SVector::from_column_slice(v))
    }

    /// The heading (2D, a number) or the rotation vector (3D, an array of 3).
    pub fn rotation<const D: usize>(
        &self,
        path: &str,
        a: &Option<AngleSpec>,
    ) -> Result<Vector3<f64>, WorldError> {
        let values = match (D, a) {
            (_, None) => return Ok(Vector3::zeros()),
            (2, Some(AngleSpec::Scalar(x))) => [*x, 0.0, 0.0],
            (3, Some(AngleSpec::Vector(v))) if v.len() == 3 => [v[0], v[1], v[2]],
            (2, _) => {
                return Err(self.err(
                    path,
                    "in a 2D world this is a number (the heading θ, rad, or its rate)",
                ));
            }
            _ => return Err(self.err(
                path,
                "in a 3D world this is an array [rx, ry, rz] (a rotation vector, rad, or its rate)",
            )),
        };
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(self.err(path, format!("component {k} is not finite")));
        }
        Ok(Vector3::from(values))
    }

    /// `n` numbers from a number (broadcast) or an array of `n`.
    pub fn components(
        &self,
        path: &str,
        a: &AngleSpec,
        n: usize,
        broadcast: bool,
    ) -> Result<Vec<f64>, WorldError> {
        let v = match a {
            AngleSpec::Scalar(x) if broadcast || n == 1 => vec![*x; n],
            AngleSpec::Vector(v) if v.len() == n => v.clone(),
            _ => {
                let form = if broadcast {
                    "a number or an array"
                } else {
                    "an array"
                };
                return Err(self.err(path, format!("expected {form} of {n} components")));
            }
        };
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.err(path, format!("component {k} is not finite")));
        }
        Ok(v)
    }
}

/// The obstacle `o` (index `i`) of a world of dimension `D` and duration `duration` when it has
/// a `motion` section. `constant` builds the constant model from the obstacle's own fields (used
/// by `oscillation`).
pub(super) fn obstacle<const D: usize>(
    file: &str,
    i: usize,
    o: &ObstacleSpec,
    m: &MotionSpec,
    duration: f64,
    constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
) -> Result<Obstacle<D>, WorldError> {
    let at = At {
        file,
        prefix: format!("obstacles[{i}].motion"),
    };
    if m.is_keyframed() {
        keyframed_fields_absent(file, i, o)?;
    }
    let motion = m.build::<D>(&at, constant)?;
    let (field, shape) = m.fields();
    let obstacle =
        Obstacle::with_motion(motion, duration).map_err(|e| at.err(shape, e.to_string()))?;
    let low = obstacle.motion.lowest_semi_axis(duration);
    if low.value < MIN_LENGTH {
        return Err(at.err(
            shape,
            format!("semi-axis {} falls to {} at t = {} (the supported scale is [1e-6, 1e6] m over the whole duration)", low.axis, low.value, low.time),
        ));
    }
    // Largest extent over the duration: sampled bound from the speed bound (a rigorous bound of
    // how far anything moves over [0, duration]).
    let st = obstacle.at(0.0);
    let reach =
        st.center.abs().max() + st.semi_axes.max() + obstacle.speed_bound(0.0, duration) * duration;
    if !(reach <= MAX_LENGTH) {
        return Err(at.err(
            field,
            format!("the obstacle may reach {reach} m from the origin over the duration: expected within ±1e6 m (the supported scale)"),
        ));
    }
    Ok(obstacle)
}

/// With `waypoints` or `track`, the constant model's fields are left out (or zero).
fn keyframed_fields_absent(file: &str, i: usize, o: &ObstacleSpec) -> Result<(), WorldError> {
    let at = |f: &str| format!("obstacles[{i}].{f}");
    let msg = "the pose comes from the motion's keyframes: leave this field out";
    if !o.center.is_empty() {
        return Err(err(file, at("center"), msg));
    }
    if !o.semi_axes.is_empty() {
        return Err(err(file, at("semi_axes"), msg));
    }
    let zero = |v: &Option<Vec<f64>>| v.as_ref().is_none_or(|v| v.iter().all(|x| *x == 0.0));
    let zero_angle = |a: &Option<AngleSpec>| {
        a.as_ref()
            .is_none_or(|a| a.values().iter().all(|x| *x == 0.0))
    };
    let msg = "the motion's keyframes give the motion: leave this field out (or zero)";
    for (name, ok) in [
        ("velocity", zero(&o.velocity)),
        ("semi_axes_rate", zero(&o.semi_axes_rate)),
        ("orientation", zero_angle(&o.orientation)),
        ("angular_velocity", zero_angle(&o.angular_velocity)),
    ] {
        if !ok {
            return Err(err(file, at(name), msg));
        }
    }
    Ok(())
}
