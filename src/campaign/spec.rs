//! The campaign spec: the knobs of the random world generator, as a small JSON file.
//!
//! Every knob has a default; the defaults depend on the dimension
//! ([`CampaignSpec::default_2d`], [`CampaignSpec::default_3d`]). A spec file is read by
//! [`parse_spec`] / [`load_spec`]: the file's `dimension` (default 2) picks the built-in
//! default, and the file's values are laid over it key by key (objects merge recursively;
//! numbers, arrays and `null` replace). So `{"dimension": 3, "obstacles": {"count": [4, 8]}}`
//! is the 3D default with four to eight obstacles. Unknown keys are errors, and every error
//! names the file and the JSON path of the offending value (like world files).
//!
//! Ranges are `[min, max]` (inclusive; `min == max` fixes the value). The world parameters
//! `time`, `field`, `control` and `goal_tolerance` have the same form and meaning as in a world
//! file (`docs/world-format.md`) and are copied into every generated world.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::world::{
    BoundsSpec, ControlSpec, FieldSpec, TOP_LEVEL, TimeSpec, WorldFile, readable_path,
};

use super::error::CampaignError;

/// An inclusive range `[min, max]` of a real knob.
pub type Range = [f64; 2];

/// Checks a knob's range `x` at `path`: finite, `min ≤ max`, `min > 0` when `positive` (else
/// `min ≥ 0`) and `max < limit`; `Err((path, message))` otherwise.
pub(crate) fn check_knob_range(
    path: String,
    x: Range,
    positive: bool,
    limit: f64,
) -> Result<(), (String, String)> {
    let low_ok = if positive { 0.0 < x[0] } else { 0.0 <= x[0] };
    if x[0].is_finite() && x[1].is_finite() && low_ok && x[0] <= x[1] && x[1] < limit {
        return Ok(());
    }
    let expected = if limit == 1.0 {
        "a range [min, max] within [0, 1)"
    } else if positive {
        "a range [min, max] of finite numbers > 0"
    } else {
        "a range [min, max] of finite numbers ≥ 0"
    };
    Err((path, format!("[{}, {}]: expected {expected}", x[0], x[1])))
}

/// The largest accepted number of obstacles per world.
pub const MAX_OBSTACLES: usize = 1000;
/// The largest accepted `max_attempts`.
pub const MAX_ATTEMPTS: u32 = 1_000_000;

/// The knobs of the random world generator ([`generate()`](super::generate())).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// 2 (ellipses) or 3 (ellipsoids).
    pub dimension: usize,
    /// The box in which obstacle centers (at t = 0) and the start and goal are placed; with
    /// `bounds` it is also the world's domain.
    pub region: BoundsSpec,
    /// A bounded domain: the world's `bounds` are the `region`, every obstacle (its bounding
    /// sphere) stays inside it over the whole duration, and start and goal are inside.
    pub bounds: bool,
    /// Time step and duration of every world.
    pub time: TimeSpec,
    /// The agent's radius, mass and input bound.
    pub agent: AgentKnobs,
    /// Where start and goal go.
    pub start_goal: StartGoalKnobs,
    /// The goal tolerance of every world (as in a world file).
    pub goal_tolerance: f64,
    /// Field parameters of every world (as in a world file).
    pub field: FieldSpec,
    /// Control gains of every world (as in a world file).
    #[serde(deserialize_with = "crate::world::file::folded_control")]
    pub control: ControlSpec,
    /// Number, shape and motion of the obstacles.
    pub obstacles: ObstacleKnobs,
    /// Attempts to place one element (start/goal pair, one obstacle) before the world is
    /// started over; after [`super::generate::MAX_RESTARTS`] restarts the spec is reported
    /// infeasible for that seed.
    pub max_attempts: u32,
    /// The perception model of every world (the world file's `perception` section;
    /// docs/perception.md), absent: the controller sees the truth. Each world's noise seed is
    /// this section's `seed` plus the world's seed (wrapping).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<crate::world::PerceptionSpec>,
    /// A crowd in every world (the crowd family, docs/crowds.md); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crowd: Option<super::crowd::CrowdKnobs>,
    /// The CrowdNav circle-crossing scene instead of the obstacle generator
    /// ([`super::crowdnav`], docs/crowds.md); absent: the generator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crowdnav: Option<super::crowdnav::CrowdNavKnobs>,
}

/// `agent`: the agent's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentKnobs {
    /// Radius of the agent's ball, m (`[0, 0]`: a point).
    pub radius: Range,
    /// Mass, kg.
    pub mass: f64,
    /// Bound `ū` on `‖u‖`, m/s², drawn per world from this range; `null`: unbounded input.
    pub max_input: Option<Range>,
}

/// How start and goal are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Start on a face of the region shrunk by `inset`, goal on the opposite face; the axis
    /// and the direction are drawn at random, the other coordinates uniformly.
    OppositeSides,
    /// As `opposite_sides` with the axis fixed to x and the start on the low side (the
    /// paper's left-to-right scenarios).
    LeftRight,
    /// Start and goal uniform in the region shrunk by `inset`.
    Uniform,
}

impl Placement {
    /// The rule's name as written in a spec (`opposite_sides`, `left_right`, `uniform`).
    pub fn name(self) -> &'static str {
        match self {
            Placement::OppositeSides => "opposite_sides",
            Placement::LeftRight => "left_right",
            Placement::Uniform => "uniform",
        }
    }
}

/// `start_goal`: the placement of the start and the goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartGoalKnobs {
    /// The rule.
    pub placement: Placement,
    /// Distance from the region's faces, m (must exceed the agent's radius when `bounds`).
    pub inset: f64,
    /// Clearance kept between the agent's ball at the start / goal and every obstacle's
    /// bounding sphere, at every time of the duration, m.
    pub margin: f64,
    /// Smallest straight-line distance from start to goal, m.
    pub min_distance: f64,
}

/// `obstacles`: the number, shape and motion of the obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleKnobs {
    /// Number of obstacles `[min, max]` (integers).
    pub count: [usize; 2],
    /// Largest semi-axis at t = 0, m.
    pub semi_axis: Range,
    /// Ratio largest / smallest semi-axis at t = 0 (≥ 1); in 3D the middle semi-axis is
    /// uniform between the two.
    pub axis_ratio: Range,
    /// Speed of the center, m/s (direction uniform).
    pub speed: Range,
    /// Rate `ṡ` of each semi-axis, m/s, drawn per axis (negative values shrink; an obstacle
    /// whose semi-axis would end the duration below a tenth of its start is redrawn).
    pub growth_rate: Range,
    /// Angular speed, rad/s (2D: random sign; 3D: uniform axis).
    pub angular_speed: Range,
    /// Gap kept between the bounding spheres of any two obstacles at every time of the
    /// duration (and, with `bounds`, between a bounding sphere and the box's faces), m.
    pub margin: f64,
    /// Sinusoids added to every obstacle's motion (the "accelerating obstacles" family,
    /// [`super::oscillation`]); absent: the constant model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oscillation: Option<super::oscillation::OscillationKnobs>,
    /// Keyframes replacing every obstacle's constant motion (the "keyframed obstacles" family,
    /// [`super::waypoints`]); absent: the constant model. Not with `oscillation`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<super::waypoints::WaypointKnobs>,
}

impl CampaignSpec {
    /// The 2D default: one to five ellipses around the unit square, like the paper's 2D
    /// scenarios (semi-axes 0.03–0.2, axis ratio 1–4, speed 0–0.3 m/s, growth 0–0.02 m/s,
    /// angular speed 0–0.5 rad/s), start and goal on opposite sides, 10 s at dt = 0.01,
    /// `d_i` 0.3, `a_i` 0.01, the paper's `b_i`, `p`, `kp`, `kv`; open domain, unbounded input,
    /// a point agent.
    pub fn default_2d() -> Self {
        Self {
            dimension: 2,
            region: BoundsSpec {
                min: vec![0.0, 0.0],
                max: vec![1.0, 1.0],
            },
            bounds: false,
            time: TimeSpec {
                dt: 0.01,
                duration: 10.0,
            },
            agent: AgentKnobs {
                radius: [0.0, 0.0],
                mass: 1.0,
                max_input: None,
            },
            start_goal: StartGoalKnobs {
                placement: Placement::OppositeSides,
                inset: 0.05,
                margin: 0.05,
                min_distance: 0.5,
            },
            goal_tolerance: 0.01,
            field: FieldSpec {
                d_i: 0.3,
                a_i: 0.01,
                b_i: 0.01,
                p: 0.5,
                ..FieldSpec::default()
            },
            control: ControlSpec::default(),
            obstacles: ObstacleKnobs {
                count: [1, 5],
                semi_axis: [0.03, 0.2],
                axis_ratio: [1.0, 4.0],
                speed: [0.0, 0.3],
                growth_rate: [0.0, 0.02],
                angular_speed: [0.0, 0.5],
                margin: 0.02,
                oscillation: None,
                waypoints: None,
            },
            max_attempts: 1000,
            perception: None,
            crowd: None,
            crowdnav: None,
        }
    }

    /// The 3D default: one to five ellipsoids in the cube `[−10, 10]³` like the paper's 3D
    /// worlds (semi-axes 0.5–3 m, axis ratio 1–4, speed 0–1 m/s, growth 0–0.1 m/s, angular
    /// speed 0–0.5 rad/s), start and goal on opposite faces, 20 s at dt = 0.01, `d_i` 3,
    /// `a_i` 0.3, the paper's `b_i`, `p`, `kp`, `kv`; open domain, unbounded input, a point
    /// agent.
    pub fn default_3d() -> Self {
        Self {
            dimension: 3,
            region: BoundsSpec {
                min: vec![-10.0; 3],
                max: vec![10.0; 3],
            },
            bounds: false,
            time: TimeSpec {
                dt: 0.01,
                duration: 20.0,
            },
            agent: AgentKnobs {
                radius: [0.0, 0.0],
                mass: 1.0,
                max_input: None,
            },
            start_goal: StartGoalKnobs {
                placement: Placement::OppositeSides,
                inset: 0.5,
                margin: 0.5,
                min_distance: 5.0,
            },
            goal_tolerance: 0.01,
            field: FieldSpec {
                d_i: 3.0,
                a_i: 0.3,
                b_i: 0.01,
                p: 0.5,
                ..FieldSpec::default()
            },
            control: ControlSpec::default(),
            obstacles: ObstacleKnobs {
                count: [1, 5],
                semi_axis: [0.5, 3.0],
                axis_ratio: [1.0, 4.0],
                speed: [0.0, 1.0],
                growth_rate: [0.0, 0.1],
                angular_speed: [0.0, 0.5],
                margin: 0.2,
                oscillation: None,
                waypoints: None,
            },
            max_attempts: 1000,
            perception: None,
            crowd: None,
            crowdnav: None,
        }
    }

    /// The built-in default of dimension `dimension` (2 or 3; anything else gives 2D's).
    pub fn default_for(dimension: usize) -> Self {
        if dimension == 3 {
            Self::default_3d()
        } else {
            Self::default_2d()
        }
    }

    /// The spec as pretty-printed JSON with a final newline (every knob written).
    pub fn to_json(&self) -> String {
        // Plain structs with string keys: serialising cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// A one-line summary of the spec for world descriptions.
    pub fn summary(&self) -> String {
        let o = &self.obstacles;
        let r = |x: Range| {
            if x[0] == x[1] {
                format!("{}", x[0])
            } else {
                format!("{}-{}", x[0], x[1])
            }
        };
        let count = if o.count[0] == o.count[1] {
            format!("{}", o.count[0])
        } else {
            format!("{}-{}", o.count[0], o.count[1])
        };
        let domain = if self.bounds {
            "bounded domain (the region)"
        } else {
            "open domain"
        };
        let input = match self.agent.max_input {
            None => "unbounded input".to_string(),
            Some(u) => format!("input bound {}", r(u)),
        };
        let perceived = self.perception.as_ref().map_or(String::new(), |p| {
            format!("; perceived by a {}", p.describe())
        });
        let oscillation = o
            .oscillation
            .as_ref()
            .map_or(String::new(), |k| k.summary());
        let waypoints = o.waypoints.as_ref().map_or(String::new(), |k| k.summary());
        format!(
            "{count} obstacles, semi-axis {}, axis ratio {}, speed {}, growth {}/s, angular speed {} rad/s{oscillation}{waypoints}; region {:?}-{:?}, {domain}, {input}, agent radius {}; start/goal {}{perceived}",
            r(o.semi_axis),
            r(o.axis_ratio),
            r(o.speed),
            r(o.growth_rate),
            r(o.angular_speed),
            self.region.min,
            self.region.max,
            r(self.agent.radius),
            self.start_goal.placement.name(),
        )
    }

    /// Checks every knob; errors name `file` and the JSON path of the offending knob.
    ///
    /// Besides ranges being `[min, max]` with `min ≤ max` and finite numbers: the region has
    /// the spec's dimension and `min < max`; radius, speeds, angular speeds, margins, inset and
    /// `min_distance` are ≥ 0; semi-axes > 0; axis ratios ≥ 1; input bounds > 0; at most
    /// [`MAX_OBSTACLES`] obstacles; `1 ≤ max_attempts ≤` [`MAX_ATTEMPTS`]; the inset leaves room
    /// in the region (and exceeds the agent's radius with `bounds`); `time`, `field`,
    /// `control`, `goal_tolerance` and `agent.mass` satisfy the world file's rules.
    pub fn check(&self, file: &str) -> Result<(), CampaignError> {
        let err = |path: &str, message: String| Err(CampaignError::spec(file, path, message));
        self.check_region(file)?;
        let d = self.dimension;
        let range = |path: &str, x: Range, ok: fn(f64) -> bool, expected: &str| {
            check_range(file, path, x, ok, expected)
        };
        let number = |path: &str, x: f64, ok: fn(f64) -> bool, expected: &str| {
            check_number(file, path, x, ok, expected)
        };
        let non_negative = |x: f64| x >= 0.0;
        let positive = |x: f64| x > 0.0;
        range(
            "agent.radius",
            self.agent.radius,
            non_negative,
            "numbers ≥ 0",
        )?;
        if let Some(u) = self.agent.max_input {
            range("agent.max_input", u, positive, "numbers > 0 (or null)")?;
        }
        number(
            "start_goal.inset",
            self.start_goal.inset,
            non_negative,
            "a number ≥ 0",
        )?;
        number(
            "start_goal.margin",
            self.start_goal.margin,
            non_negative,
            "a number ≥ 0",
        )?;
        number(
            "start_goal.min_distance",
            self.start_goal.min_distance,
            non_negative,
            "a number ≥ 0",
        )?;
        self.check_obstacles(file)?;
        if !(1..=MAX_ATTEMPTS).contains(&self.max_attempts) {
            return err(
                "max_attempts",
                format!(
                    "{} is out of range: expected 1 to {MAX_ATTEMPTS}",
                    self.max_attempts
                ),
            );
        }
        // Room for start and goal.
        let inset = self.start_goal.inset;
        if let Some(k) = (0..d).find(|&k| !(2.0 * inset < self.region.max[k] - self.region.min[k]))
        {
            return err(
                "start_goal.inset",
                format!(
                    "{inset} leaves no room along axis {k} of the region (width {})",
                    self.region.max[k] - self.region.min[k]
                ),
            );
        }
        if self.bounds && !(inset > self.agent.radius[1]) {
            return err(
                "start_goal.inset",
                format!(
                    "{inset} must exceed the largest agent radius {} in a bounded domain",
                    self.agent.radius[1]
                ),
            );
        }
        if let Some(k) = &self.crowd {
            k.check(self)
                .or_else(|(path, message)| err(&path, message))?;
        }
        if let Some(k) = &self.crowdnav {
            k.check(self)
                .or_else(|(path, message)| err(&path, message))?;
        }
        self.check_world_parameters(file)
    }

    /// Checks `dimension` and `region` (of that dimension, finite, `min < max`).
    fn check_region(&self, file: &str) -> Result<(), CampaignError> {
        let err = |path: &str, message: String| Err(CampaignError::spec(file, path, message));
        if !(self.dimension == 2 || self.dimension == 3) {
            return err(
                "dimension",
                format!("{} is not a dimension: expected 2 or 3", self.dimension),
            );
        }
        let d = self.dimension;
        for (path, v) in [
            ("region.min", &self.region.min),
            ("region.max", &self.region.max),
        ] {
            if v.len() != d {
                return err(
                    path,
                    format!(
                        "has {} components, but the spec is {d}-dimensional",
                        v.len()
                    ),
                );
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return err(path, format!("component {k} is not finite: {}", v[k]));
            }
        }
        if let Some(k) = (0..d).find(|&k| !(self.region.min[k] < self.region.max[k])) {
            return err(
                "region",
                format!(
                    "min[{k}] = {} is not below max[{k}] = {}",
                    self.region.min[k], self.region.max[k]
                ),
            );
        }
        Ok(())
    }

    /// Checks the `obstacles` knobs.
    fn check_obstacles(&self, file: &str) -> Result<(), CampaignError> {
        let err = |path: &str, message: String| Err(CampaignError::spec(file, path, message));
        let range = |path: &str, x: Range, ok: fn(f64) -> bool, expected: &str| {
            check_range(file, path, x, ok, expected)
        };
        let number = |path: &str, x: f64, ok: fn(f64) -> bool, expected: &str| {
            check_number(file, path, x, ok, expected)
        };
        let non_negative = |x: f64| x >= 0.0;
        let positive = |x: f64| x > 0.0;
        let o = &self.obstacles;
        if o.count[0] > o.count[1] {
            return err(
                "obstacles.count",
                format!("[{}, {}] is not a range [min, max]", o.count[0], o.count[1]),
            );
        }
        if o.count[1] > MAX_OBSTACLES {
            return err(
                "obstacles.count",
                format!(
                    "{} obstacles: at most {MAX_OBSTACLES} are accepted",
                    o.count[1]
                ),
            );
        }
        range("obstacles.semi_axis", o.semi_axis, positive, "numbers > 0")?;
        range(
            "obstacles.axis_ratio",
            o.axis_ratio,
            |x| x >= 1.0,
            "numbers ≥ 1",
        )?;
        range("obstacles.speed", o.speed, non_negative, "numbers ≥ 0")?;
        range("obstacles.growth_rate", o.growth_rate, |_| true, "numbers")?;
        range(
            "obstacles.angular_speed",
            o.angular_speed,
            non_negative,
            "numbers ≥ 0",
        )?;
        number("obstacles.margin", o.margin, non_negative, "a number ≥ 0")?;
        if let Some(Err((path, message))) = o.oscillation.as_ref().map(|k| k.check()) {
            return err(&path, message);
        }
        if let Some(Err((path, message))) = o.waypoints.as_ref().map(|k| k.check()) {
            return err(&path, message);
        }
        if o.oscillation.is_some() && o.waypoints.is_some() {
            return err(
                "obstacles.waypoints",
                "not with obstacles.oscillation: an obstacle follows one motion model".to_string(),
            );
        }
        Ok(())
    }

    /// Checks `time`, `field`, `control`, `goal_tolerance` and `agent.mass` with the world
    /// loader's own rules, on a probe world without obstacles; the loader's JSON paths are the
    /// spec's.
    fn check_world_parameters(&self, file: &str) -> Result<(), CampaignError> {
        let center: Vec<f64> = (0..self.dimension)
            .map(|k| 0.5 * (self.region.min[k] + self.region.max[k]))
            .collect();
        let probe = WorldFile {
            version: crate::world::file::WORLD_FILE_VERSION,
            name: "campaign-spec-probe".into(),
            description: String::new(),
            time: self.time.clone(),
            agent: crate::world::AgentSpec {
                position: center.clone(),
                velocity: None,
                radius: 0.0,
                mass: self.agent.mass,
                max_input: None,
            },
            goal: center,
            goal_tolerance: self.goal_tolerance,
            field: self.field.clone(),
            control: self.control.clone(),
            bounds: None,
            obstacles: Vec::new(),
            expect: None,
            controller: Default::default(),
            perception: self.perception.clone(),
            crowd: None,
        };
        probe
            .validate(file)
            .map(|_| ())
            .map_err(|e| CampaignError::spec(file, e.path(), e.problem().to_string()))
    }
}

/// Reads and checks the spec file at `path` (see [`parse_spec`]).
pub fn load_spec(path: &Path) -> Result<CampaignSpec, CampaignError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CampaignError::spec(&name, TOP_LEVEL, format!("cannot read the file: {e}")))?;
    parse_spec(&name, &text)
}

/// Parses and checks a spec from JSON `text`, laid over the built-in default of its
/// `dimension` (default 2); `name_for_messages` names the source in errors.
pub fn parse_spec(name_for_messages: &str, text: &str) -> Result<CampaignSpec, CampaignError> {
    let file = name_for_messages;
    let user: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| CampaignError::spec(file, TOP_LEVEL, e.to_string()))?;
    let serde_json::Value::Object(map) = &user else {
        return Err(CampaignError::spec(
            file,
            TOP_LEVEL,
            "a campaign spec is a JSON object",
        ));
    };
    let dimension = match map.get("dimension") {
        None => 2,
        Some(v) => match v.as_u64() {
            Some(d @ (2 | 3)) => d as usize,
            _ => {
                return Err(CampaignError::spec(
                    file,
                    "dimension",
                    format!("{v} is not a dimension: expected 2 or 3"),
                ));
            }
        },
    };
    let mut merged = serde_json::to_value(CampaignSpec::default_for(dimension))
        .map_err(|e| CampaignError::spec(file, TOP_LEVEL, e.to_string()))?;
    overlay(&mut merged, user);
    let spec: CampaignSpec = serde_path_to_error::deserialize(merged).map_err(|e| {
        let located = e.path().clone();
        let message = e.into_inner().to_string();
        CampaignError::spec(file, readable_path(&located, &message), message)
    })?;
    spec.check(file)?;
    Ok(spec)
}

/// Lays `top` over `base`: objects merge key by key (recursively), anything else replaces.
fn overlay(base: &mut serde_json::Value, top: serde_json::Value) {
    match (base, top) {
        (serde_json::Value::Object(b), serde_json::Value::Object(t)) => {
            for (key, value) in t {
                match b.get_mut(&key) {
                    Some(slot) => overlay(slot, value),
                    None => {
                        b.insert(key, value);
                    }
                }
            }
        }
        (slot, value) => *slot = value,
    }
}

/// A range `[min, max]` of finite numbers, each satisfying `ok`.
fn check_range(
    file: &str,
    path: &str,
    x: Range,
    ok: fn(f64) -> bool,
    expected: &str,
) -> Result<(), CampaignError> {
    let err = |path: &str, message: String| Err(CampaignError::spec(file, path, message));
    if let Some(k) = (0..2).find(|&k| !x[k].is_finite()) {
        return err(path, format!("component {k} is not finite: {}", x[k]));
    }
    if !(x[0] <= x[1]) {
        return err(
            path,
            format!("[{}, {}] is not a range [min, max]", x[0], x[1]),
        );
    }
    if !(ok(x[0]) && ok(x[1])) {
        return err(path, format!("[{}, {}]: expected {expected}", x[0], x[1]));
    }
    Ok(())
}

/// A finite number satisfying `ok`.
fn check_number(
    file: &str,
    path: &str,
    x: f64,
    ok: fn(f64) -> bool,
    expected: &str,
) -> Result<(), CampaignError> {
    let err = |path: &str, message: String| Err(CampaignError::spec(file, path, message));
    if !x.is_finite() {
        return err(path, format!("the value is not finite: {x}"));
    }
    if !ok(x) {
        return err(path, format!("{x} is out of range: expected {expected}"));
    }
    Ok(())
}
