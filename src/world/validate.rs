//! Validation of a [`WorldFile`] and its conversion to a typed [`World`].
//!
//! A world is rejected, with the JSON path of the offending value, when it is malformed or
//! meaningless (`docs/world-format.md`, "Validation"). The checks, in order:
//!
//! - `version` is 1; `name` is not empty;
//! - the dimension is the length of `agent.position` and is 2 or 3; every other vector has that
//!   length; angles are a number in 2D and an array of 3 numbers in 3D;
//! - every number is finite;
//! - `time.dt > 0`, `time.duration > 0`, `dt ≤ duration`, `duration / dt ≤ 10⁷` steps;
//! - `agent.radius ≥ 0`, `agent.mass > 0`, `agent.max_input > 0` (if given),
//!   `goal_tolerance > 0`;
//! - `field.d_i > 0`, `field.a_i > 0`, `field.b_i ≥ 0`, `0 ≤ field.p < 1` (the paper's
//!   `p ∈ ]0, 1[`, with 0 allowed to compare with the authors' code); the same ranges for the
//!   per-obstacle `d_i` / `a_i`;
//! - `control.kp > 0`, `control.kv ≥ 0`, `control.gradient_step > 0` (if given);
//! - `bounds.min < bounds.max` componentwise; the agent's ball and the goal lie strictly inside
//!   the bounds (the box shrunk by the agent's radius);
//! - obstacle names are non-empty and unique; every semi-axis `s0 + ṡ t` is positive over
//!   `[0, duration]` ([`Obstacle::new`]); an obstacle's `motion` section is checked by
//!   [`super::motion`] (keyframes in time order, semi-axes positive over the whole duration);
//! - an `expect` of verdict `"fail"` gives a reason;
//! - neither the agent nor the goal is inside an obstacle at t = 0: a position counts as inside
//!   when [`ObstacleState::contains`](crate::geometry::ObstacleState::contains) says so or its
//!   clearance `project(P).signed_distance − radius` is ≤ 0 (or not a number).

use nalgebra::{SMatrix, SVector, Vector3};

use crate::control::GradientMode;
use crate::controllers::ControllerParams;
use crate::geometry::Obstacle;
use crate::geometry::orientation::{rotation_2d, rotation_3d, skew_2d, skew_3d};

use super::angle::AngleSpec;
use super::error::{Problem, WorldError};
use super::file::{GradientSpec, ObstacleSpec, WORLD_FILE_VERSION, WorldFile};
use super::typed::{
    Agent, AnyWorld, Bounds, ControlParams, Expectation, ExpectedVerdict, FieldParams, TimeSpan,
    World, WorldObstacle,
};

/// The largest accepted number of steps `duration / dt`.
pub const MAX_STEPS: f64 = 1.0e7;

impl WorldFile {
    /// Validates the world and converts it to a typed world; `file` names the source in error
    /// messages.
    pub fn validate(&self, file: &str) -> Result<AnyWorld, WorldError> {
        let c = Checker { file };
        if self.version != WORLD_FILE_VERSION {
            return Err(c.err("version", Problem::Version(self.version)));
        }
        if self.name.trim().is_empty() {
            return Err(c.err("name", Problem::EmptyName));
        }
        match self.dimension() {
            2 => build::<2, Planar>(self, &c).map(AnyWorld::Two),
            3 => build::<3, Spatial>(self, &c).map(AnyWorld::Three),
            n => Err(c.err("agent.position", Problem::Dimension(n))),
        }
    }

    /// Validates and converts to a typed world. Error messages name the source as
    /// `world "NAME"`; use [`WorldFile::validate`] to name a file instead.
    pub fn into_typed(self) -> Result<AnyWorld, WorldError> {
        self.validate(&format!("world \"{}\"", self.name))
    }
}

/// Builds errors that name the file.
struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, path: impl Into<String>, problem: Problem) -> WorldError {
        WorldError::new(self.file, path, problem)
    }

    /// A finite number within a range described by `expected`.
    fn number(
        &self,
        path: &str,
        value: f64,
        ok: impl Fn(f64) -> bool,
        expected: &'static str,
    ) -> Result<f64, WorldError> {
        if !value.is_finite() {
            return Err(self.err(
                path,
                Problem::NonFinite {
                    what: "the value".into(),
                    value,
                },
            ));
        }
        if !ok(value) {
            return Err(self.err(path, Problem::OutOfRange { value, expected }));
        }
        Ok(value)
    }

    /// An optional number: `None` passes, `Some` must be finite and in range.
    fn optional(
        &self,
        path: &str,
        value: Option<f64>,
        ok: impl Fn(f64) -> bool,
        expected: &'static str,
    ) -> Result<Option<f64>, WorldError> {
        value
            .map(|v| self.number(path, v, ok, expected))
            .transpose()
    }

    /// A vector of the world's dimension with finite components.
    fn vector<const D: usize>(&self, path: &str, v: &[f64]) -> Result<SVector<f64, D>, WorldError> {
        if v.len() != D {
            return Err(self.err(
                path,
                Problem::MixedDimension {
                    found: v.len(),
                    expected: D,
                },
            ));
        }
        for (k, &value) in v.iter().enumerate() {
            if !value.is_finite() {
                let what = format!("component {k}");
                return Err(self.err(path, Problem::NonFinite { what, value }));
            }
        }
        Ok(SVector::from_column_slice(v))
    }

    /// An optional vector, zeros when absent.
    fn vector_or_zero<const D: usize>(
        &self,
        path: &str,
        v: &Option<Vec<f64>>,
    ) -> Result<SVector<f64, D>, WorldError> {
        match v {
            Some(v) => self.vector(path, v),
            None => Ok(SVector::zeros()),
        }
    }

    /// Finite angle values.
    fn angle_values<'v>(&self, path: &str, a: &'v AngleSpec) -> Result<&'v [f64], WorldError> {
        for (k, &value) in a.values().iter().enumerate() {
            if !value.is_finite() {
                let what = format!("component {k}");
                return Err(self.err(path, Problem::NonFinite { what, value }));
            }
        }
        Ok(a.values())
    }
}

/// How angles of a dimension become matrices: orientation `Q0` and skew angular velocity `Ω`.
trait Frame<const D: usize> {
    /// `Q0` from the file's orientation, or a description of the expected form.
    fn orientation(a: &AngleSpec) -> Result<SMatrix<f64, D, D>, &'static str>;
    /// `Ω` from the file's angular velocity, or a description of the expected form.
    fn angular_velocity(a: &AngleSpec) -> Result<SMatrix<f64, D, D>, &'static str>;
}

/// 2D: scalar angle θ and scalar ω.
struct Planar;
/// 3D: `[roll, pitch, yaw]` and a world-frame vector ω.
struct Spatial;

impl Frame<2> for Planar {
    fn orientation(a: &AngleSpec) -> Result<SMatrix<f64, 2, 2>, &'static str> {
        match a {
            AngleSpec::Scalar(theta) => Ok(rotation_2d(*theta)),
            AngleSpec::Vector(_) => {
                Err("in a 2D world the orientation is a number (θ, rad), not an array")
            }
        }
    }
    fn angular_velocity(a: &AngleSpec) -> Result<SMatrix<f64, 2, 2>, &'static str> {
        match a {
            AngleSpec::Scalar(omega) => Ok(skew_2d(*omega)),
            AngleSpec::Vector(_) => {
                Err("in a 2D world the angular velocity is a number (ω, rad/s), not an array")
            }
        }
    }
}

impl Frame<3> for Spatial {
    fn orientation(a: &AngleSpec) -> Result<SMatrix<f64, 3, 3>, &'static str> {
        match a {
            AngleSpec::Vector(v) if v.len() == 3 => Ok(rotation_3d([v[0], v[1], v[2]])),
            _ => Err("in a 3D world the orientation is an array [roll, pitch, yaw] (rad)"),
        }
    }
    fn angular_velocity(a: &AngleSpec) -> Result<SMatrix<f64, 3, 3>, &'static str> {
        match a {
            AngleSpec::Vector(v) if v.len() == 3 => Ok(skew_3d(Vector3::new(v[0], v[1], v[2]))),
            _ => Err("in a 3D world the angular velocity is an array [wx, wy, wz] (rad/s)"),
        }
    }
}

/// The smallest semi-axis the oracle is verified for, m.
pub const MIN_LENGTH: f64 = 1e-6;
/// The largest semi-axis or coordinate the oracle is verified for, m.
pub const MAX_LENGTH: f64 = 1e6;
/// The supported range of semi-axes, in words.
const SCALE_RANGE: &str =
    "a semi-axis in [1e-6, 1e6] m over the whole duration (the supported scale)";

fn positive(x: f64) -> bool {
    x > 0.0
}
fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// Checks every field and builds the typed world of dimension `D`, one section after another
/// in the order of the module's list (the first problem found is the one reported).
fn build<const D: usize, F: Frame<D>>(f: &WorldFile, c: &Checker) -> Result<World<D>, WorldError> {
    let time = time_span(f, c)?;
    let (agent, goal, goal_tolerance) = agent_and_goal::<D>(f, c)?;
    let field = field_params(f, c)?;
    let control = control_params(f, c)?;
    let bounds = bounds::<D>(f, c)?;
    let obstacles = obstacles::<D, F>(f, c, time.duration)?;
    if let Some(b) = &bounds {
        check_inside_bounds(c, b, &agent, &goal)?;
    }
    check_outside_obstacles(c, &obstacles, &agent, &goal)?;
    let expect = expectation(f, c)?;
    let crowd = f
        .crowd
        .as_ref()
        .map(|s| super::crowd::build::<D>(s, c.file, bounds.as_ref(), &agent, &goal))
        .transpose()?;

    Ok(World {
        crowd,
        name: f.name.clone(),
        description: f.description.clone(),
        time,
        agent,
        goal,
        goal_tolerance,
        field,
        control,
        bounds,
        obstacles,
        expect,
        controller: controller(f, c)?,
        perception: match &f.perception {
            None => None,
            Some(p) => Some(p.to_params(c.file, time.dt)?),
        },
    })
}

/// `time`: `dt > 0`, `duration > 0`, `dt ≤ duration`, at most [`MAX_STEPS`] steps.
fn time_span(f: &WorldFile, c: &Checker) -> Result<TimeSpan, WorldError> {
    let dt = c.number("time.dt", f.time.dt, positive, "a number > 0")?;
    let duration = c.number("time.duration", f.time.duration, positive, "a number > 0")?;
    if dt > duration {
        return Err(c.err(
            "time.dt",
            Problem::OutOfRange {
                value: dt,
                expected: "a number ≤ time.duration",
            },
        ));
    }
    let steps = duration / dt;
    if steps > MAX_STEPS {
        return Err(c.err(
            "time.duration",
            Problem::TooManySteps {
                steps,
                limit: MAX_STEPS,
            },
        ));
    }
    Ok(TimeSpan { dt, duration })
}

/// `agent`, `goal` and `goal_tolerance`.
fn agent_and_goal<const D: usize>(
    f: &WorldFile,
    c: &Checker,
) -> Result<(Agent<D>, SVector<f64, D>, f64), WorldError> {
    let agent = Agent {
        position: c.vector::<D>("agent.position", &f.agent.position)?,
        velocity: c.vector_or_zero::<D>("agent.velocity", &f.agent.velocity)?,
        radius: c.number("agent.radius", f.agent.radius, non_negative, "a number ≥ 0")?,
        mass: c.number("agent.mass", f.agent.mass, positive, "a number > 0")?,
        max_input: c.optional(
            "agent.max_input",
            f.agent.max_input,
            positive,
            "a number > 0 or null",
        )?,
    };
    let goal = c.vector::<D>("goal", &f.goal)?;
    for (path, x) in [("agent.position", agent.position), ("goal", goal)] {
        if let Some(k) = (0..D).find(|&k| x[k].abs() > MAX_LENGTH) {
            let problem = Problem::OutOfRange {
                value: x[k],
                expected: "a coordinate within ±1e6 m (the supported scale)",
            };
            return Err(c.err(path, problem));
        }
    }
    let goal_tolerance = c.number("goal_tolerance", f.goal_tolerance, positive, "a number > 0")?;
    Ok((agent, goal, goal_tolerance))
}

/// `field`: the gains' ranges and the authors' variant switches.
fn field_params(f: &WorldFile, c: &Checker) -> Result<FieldParams, WorldError> {
    Ok(FieldParams {
        d_i: c.number("field.d_i", f.field.d_i, positive, "a number > 0")?,
        a_i: c.number("field.a_i", f.field.a_i, positive, "a number > 0")?,
        b_i: c.number("field.b_i", f.field.b_i, non_negative, "a number ≥ 0")?,
        p: c.number(
            "field.p",
            f.field.p,
            |p| (0.0..1.0).contains(&p),
            "a number in [0, 1)",
        )?,
        variant: crate::field::FieldVariant {
            influence_only_weights: f.field.influence_only_weights,
            unscaled_destination: f.field.unscaled_destination,
            tangential_inflation: f.field.tangential_inflation,
            expansion_times_t: f.field.expansion_times_t,
            gamma_rotation_3d: f.field.gamma_rotation_3d,
            nan_inside: f.control.nan_inside,
            escape_tangent: f.field.escape_tangent,
            goal_tangent_fade: f.field.goal_tangent_fade,
        },
    })
}

/// `control`: the gains, the gradient step and the one choice of the gradient.
fn control_params(f: &WorldFile, c: &Checker) -> Result<ControlParams, WorldError> {
    Ok(ControlParams {
        kp: c.number("control.kp", f.control.kp, positive, "a number > 0")?,
        kv: c.number("control.kv", f.control.kv, non_negative, "a number ≥ 0")?,
        gradient_step: c.optional(
            "control.gradient_step",
            f.control.gradient_step,
            positive,
            "a number > 0 or null",
        )?,
        time_derivative: f.control.time_derivative,
        gradient: match f
            .control
            .gradient
            .resolve(f.control.axis_gradient, f.control.jump_limited_gradient)
        {
            Ok(GradientSpec::Directional) => GradientMode::Directional,
            Ok(GradientSpec::Axis) => GradientMode::Jacobian,
            Ok(GradientSpec::JumpLimited) => GradientMode::JumpLimited,
            Err(key) => {
                return Err(c.err(
                    format!("control.{key}"),
                    Problem::Conflict(
                        "contradicts another choice of the gradient: give `control.gradient` \
                         (\"directional\", \"axis\" or \"jump_limited\") alone",
                    ),
                ));
            }
        },
    })
}

/// `bounds`: `min < max` on every axis.
fn bounds<const D: usize>(f: &WorldFile, c: &Checker) -> Result<Option<Bounds<D>>, WorldError> {
    let Some(b) = &f.bounds else {
        return Ok(None);
    };
    let min = c.vector::<D>("bounds.min", &b.min)?;
    let max = c.vector::<D>("bounds.max", &b.max)?;
    if let Some(axis) = (0..D).find(|&k| !(min[k] < max[k])) {
        let problem = Problem::EmptyBounds {
            axis,
            min: min[axis],
            max: max[axis],
        };
        return Err(c.err("bounds", problem));
    }
    Ok(Some(Bounds { min, max }))
}

/// `obstacles`: unique non-empty names, then each obstacle.
fn obstacles<const D: usize, F: Frame<D>>(
    f: &WorldFile,
    c: &Checker,
    duration: f64,
) -> Result<Vec<WorldObstacle<D>>, WorldError> {
    let mut obstacles = Vec::with_capacity(f.obstacles.len());
    // The first index of each name (a map, so that many obstacles validate in linear time).
    let mut names: std::collections::HashMap<&str, usize> =
        std::collections::HashMap::with_capacity(f.obstacles.len());
    for (i, o) in f.obstacles.iter().enumerate() {
        let at = |field: &str| format!("obstacles[{i}].{field}");
        if o.name.trim().is_empty() {
            return Err(c.err(at("name"), Problem::EmptyName));
        }
        if let Some(&first) = names.get(o.name.as_str()) {
            let problem = Problem::DuplicateName {
                name: o.name.clone(),
                first,
            };
            return Err(c.err(at("name"), problem));
        }
        names.insert(&o.name, i);
        obstacles.push(obstacle::<D, F>(c, i, o, duration)?);
    }
    Ok(obstacles)
}

/// Obstacle `i`: its gains, then its pose from a keyframed `motion`, or from its own fields
/// (to which an oscillating `motion` adds its sinusoids).
fn obstacle<const D: usize, F: Frame<D>>(
    c: &Checker,
    i: usize,
    o: &ObstacleSpec,
    duration: f64,
) -> Result<WorldObstacle<D>, WorldError> {
    let at = |field: &str| format!("obstacles[{i}].{field}");
    let d_i = c.optional(&at("d_i"), o.d_i, positive, "a number > 0 or null")?;
    let a_i = c.optional(&at("a_i"), o.a_i, positive, "a number > 0 or null")?;
    let obstacle = if let Some(m) = o.motion.as_ref().filter(|m| m.is_keyframed()) {
        super::motion::obstacle::<D>(c.file, i, o, m, duration, || {
            Err(c.err(at("motion"), Problem::Motion("no constant part".into())))
        })?
    } else {
        let obstacle = constant_obstacle::<D, F>(c, i, o, duration)?;
        // An oscillation adds its sinusoids to this constant model (src/world/motion.rs).
        match (&o.motion, obstacle.constant()) {
            (Some(m), Some(base)) => {
                let base = base.clone();
                super::motion::obstacle::<D>(c.file, i, o, m, duration, || Ok(base))?
            }
            _ => obstacle,
        }
    };
    Ok(WorldObstacle {
        name: o.name.clone(),
        obstacle,
        d_i,
        a_i,
    })
}

/// The constant-rate obstacle of obstacle `i`'s own fields (`center`, `velocity`, `semi_axes`,
/// `semi_axes_rate`, `orientation`, `angular_velocity`), within the supported scales.
fn constant_obstacle<const D: usize, F: Frame<D>>(
    c: &Checker,
    i: usize,
    o: &ObstacleSpec,
    duration: f64,
) -> Result<Obstacle<D>, WorldError> {
    let at = |field: &str| format!("obstacles[{i}].{field}");
    for (field, v) in [("center", &o.center), ("semi_axes", &o.semi_axes)] {
        if v.is_empty() {
            let message = format!(
                "missing field `{field}` (required unless a waypoints or track `motion` gives the pose)"
            );
            return Err(c.err(at(field), Problem::Motion(message)));
        }
    }
    let center = c.vector::<D>(&at("center"), &o.center)?;
    let velocity = c.vector_or_zero::<D>(&at("velocity"), &o.velocity)?;
    let semi_axes = c.vector::<D>(&at("semi_axes"), &o.semi_axes)?;
    let semi_axes_rate = c.vector_or_zero::<D>(&at("semi_axes_rate"), &o.semi_axes_rate)?;
    let orientation = match &o.orientation {
        None => SMatrix::identity(),
        Some(a) => {
            c.angle_values(&at("orientation"), a)?;
            F::orientation(a).map_err(|m| c.err(at("orientation"), Problem::AngleForm(m)))?
        }
    };
    let angular_velocity = match &o.angular_velocity {
        None => SMatrix::zeros(),
        Some(a) => {
            c.angle_values(&at("angular_velocity"), a)?;
            F::angular_velocity(a)
                .map_err(|m| c.err(at("angular_velocity"), Problem::AngleForm(m)))?
        }
    };
    // Semi-axes at the end of the run must stay finite (no overflow of s0 + ṡ·duration).
    let end = semi_axes + semi_axes_rate * duration;
    if let Some(k) = (0..D).find(|&k| !end[k].is_finite()) {
        let problem = Problem::NonFinite {
            what: format!("semi-axis {k} at t = {duration}"),
            value: end[k],
        };
        return Err(c.err(at("semi_axes_rate"), problem));
    }
    let obstacle = Obstacle::new(
        center,
        velocity,
        orientation,
        angular_velocity,
        semi_axes,
        semi_axes_rate,
        duration,
    )
    .map_err(|e| c.err(at("semi_axes"), Problem::Geometry(e)))?;
    // The oracle's answers are verified for lengths in [1e-6, 1e6] m (docs/certificate.md,
    // "Supported scales"); semi-axes are linear in t, so their extremes are at the ends.
    for k in 0..D {
        for value in [semi_axes[k], end[k]] {
            if !(MIN_LENGTH..=MAX_LENGTH).contains(&value) {
                let problem = Problem::OutOfRange {
                    value,
                    expected: SCALE_RANGE,
                };
                return Err(c.err(at("semi_axes"), problem));
            }
        }
    }
    for (what, x) in [
        ("center", center),
        ("velocity", center + velocity * duration),
    ] {
        if let Some(k) = (0..D).find(|&k| x[k].abs() > MAX_LENGTH) {
            let problem = Problem::OutOfRange {
                value: x[k],
                expected: "a coordinate within ±1e6 m over the whole duration (the supported scale)",
            };
            return Err(c.err(at(what), problem));
        }
    }
    Ok(obstacle)
}

/// The agent's ball and the goal lie strictly inside the bounds.
fn check_inside_bounds<const D: usize>(
    c: &Checker,
    b: &Bounds<D>,
    agent: &Agent<D>,
    goal: &SVector<f64, D>,
) -> Result<(), WorldError> {
    for (what, path, p) in [
        ("agent", "agent.position", &agent.position),
        ("goal", "goal", goal),
    ] {
        for axis in 0..D {
            let (low, high) = (b.min[axis] + agent.radius, b.max[axis] - agent.radius);
            let value = p[axis];
            if !(low < value && value < high) {
                let problem = Problem::OutsideBounds {
                    what,
                    axis,
                    value,
                    low,
                    high,
                };
                return Err(c.err(path, problem));
            }
        }
    }
    Ok(())
}

/// The start and the goal lie outside every obstacle at t = 0.
fn check_outside_obstacles<const D: usize>(
    c: &Checker,
    obstacles: &[WorldObstacle<D>],
    agent: &Agent<D>,
    goal: &SVector<f64, D>,
) -> Result<(), WorldError> {
    for (what, path, p) in [
        ("agent", "agent.position", &agent.position),
        ("goal", "goal", goal),
    ] {
        for (index, o) in obstacles.iter().enumerate() {
            if !o.obstacle.present(0.0) {
                continue;
            }
            let state = o.obstacle.at(0.0);
            let clearance = state.project(p).signed_distance - agent.radius;
            if state.contains(p) || !(clearance > 0.0) {
                let problem = Problem::InsideObstacle {
                    what,
                    index,
                    obstacle: o.name.clone(),
                    clearance,
                };
                return Err(c.err(path, problem));
            }
        }
    }
    Ok(())
}

/// `expect`: a verdict of `"fail"` gives a reason.
fn expectation(f: &WorldFile, c: &Checker) -> Result<Expectation, WorldError> {
    let Some(e) = &f.expect else {
        return Ok(Expectation::default());
    };
    if e.verdict == ExpectedVerdict::Fail && e.reason.trim().is_empty() {
        return Err(c.err("expect.reason", Problem::MissingReason));
    }
    Ok(Expectation {
        verdict: e.verdict,
        reason: e.reason.clone(),
    })
}

/// `controller`: the chosen controller's parameters, in range.
fn controller(f: &WorldFile, c: &Checker) -> Result<ControllerParams, WorldError> {
    let params = f.controller;
    params.validate().map_err(|e| {
        let problem = Problem::OutOfRange {
            value: e.value,
            expected: e.expected,
        };
        c.err(format!("controller.{}", e.field), problem)
    })?;
    Ok(params)
}
