//! The `crowd` section of a world file: pedestrians moved by the social force model
//! (docs/crowds.md, docs/world-format.md "Crowds"), its validation and its typed form
//! [`Crowd`].
//!
//! Pedestrians are listed (`pedestrians`) and/or generated (`generate`: a count, a seed, a
//! region, a speed range and a rule for the goals). This module checks the section; generated
//! pedestrians are drawn by [`crate::crowd::generate`], uniformly in the region inset from the
//! walls, and kept when their bounding circle is clear, by `margin`, of every other pedestrian,
//! of the walls, and of the agent's ball at the start and at the goal; so the same file gives
//! the same crowd everywhere.

use nalgebra::{SVector, Vector2};
use serde::{Deserialize, Serialize};

use crate::crowd::generate::{Draw, Goals};
use crate::crowd::{Crowd, OnArrival, Pedestrian, SocialForceParams};

use super::error::{Problem, WorldError};
use super::file::BoundsSpec;
use super::typed::{Agent, Bounds};

fn tau() -> f64 {
    0.5
}
fn strength() -> f64 {
    2.1
}
fn sigma() -> f64 {
    0.3
}
fn wall_strength() -> f64 {
    10.0
}
fn wall_range() -> f64 {
    0.2
}
fn step_time() -> f64 {
    2.0
}
fn view_angle() -> f64 {
    200.0
}
fn outside_weight() -> f64 {
    0.5
}
fn max_speed_factor() -> f64 {
    1.3
}
fn arrival_radius() -> f64 {
    0.3
}
fn cutoff() -> Option<f64> {
    Some(4.5)
}
fn desired_speed() -> f64 {
    1.34
}
fn speed_range() -> [f64; 2] {
    [1.08, 1.6]
}
fn margin() -> f64 {
    0.1
}
fn yes() -> bool {
    true
}
fn is_false(b: &bool) -> bool {
    !*b
}

/// `crowd`: the pedestrians and the model's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrowdSpec {
    /// The social force model's parameters (default: the paper's).
    #[serde(default)]
    pub model: SocialForceSpec,
    /// Whether the pedestrians are repelled by the agent (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub react_to_agent: bool,
    /// The agent's repulsion strength, m²/s² (default: the pedestrians' 2.1).
    #[serde(default = "strength")]
    pub agent_strength: f64,
    /// At the last goal: `"stop"` (default) or `"loop"` (back to the first goal).
    #[serde(default)]
    pub on_arrival: OnArrivalSpec,
    /// Whether the world's `bounds` repel the pedestrians as walls (default true; no effect
    /// without bounds).
    #[serde(default = "yes")]
    pub walls: bool,
    /// Pedestrians given one by one.
    #[serde(default)]
    pub pedestrians: Vec<PedestrianSpec>,
    /// Pedestrians drawn at random (after the listed ones).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generate: Option<GenerateSpec>,
    /// The time between the pedestrians' decisions, s (rounded to a whole number of steps;
    /// default null: every step; docs/crowds.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decision_period: Option<f64>,
}

/// `crowd.on_arrival`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnArrivalSpec {
    /// Stop at the last goal.
    #[default]
    Stop,
    /// Walk to the first goal again.
    Loop,
}

/// `crowd.model`: the parameters of Helbing & Molnár (1995), with their values as defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SocialForceSpec {
    /// Relaxation time `τ`, s (0.5).
    #[serde(default = "tau")]
    pub tau: f64,
    /// `V⁰`, m²/s² (2.1).
    #[serde(default = "strength")]
    pub strength: f64,
    /// `σ`, m (0.3).
    #[serde(default = "sigma")]
    pub sigma: f64,
    /// `U⁰`, m²/s² (10).
    #[serde(default = "wall_strength")]
    pub wall_strength: f64,
    /// `R`, m (0.2).
    #[serde(default = "wall_range")]
    pub wall_range: f64,
    /// `Δt` of the elliptical specification, s (2).
    #[serde(default = "step_time")]
    pub step_time: f64,
    /// The field of view `2φ`, degrees (200).
    #[serde(default = "view_angle")]
    pub view_angle: f64,
    /// The weight `c` outside the field of view (0.5).
    #[serde(default = "outside_weight")]
    pub outside_weight: f64,
    /// `v_max / v⁰` (1.3).
    #[serde(default = "max_speed_factor")]
    pub max_speed_factor: f64,
    /// Distance at which a goal counts as reached, m (0.3).
    #[serde(default = "arrival_radius")]
    pub arrival_radius: f64,
    /// Pairs whose `b` certainly exceeds this are skipped, m (4.5 = 15σ); null: none.
    #[serde(default = "cutoff")]
    pub cutoff: Option<f64>,
}

impl Default for SocialForceSpec {
    fn default() -> Self {
        Self {
            tau: tau(),
            strength: strength(),
            sigma: sigma(),
            wall_strength: wall_strength(),
            wall_range: wall_range(),
            step_time: step_time(),
            view_angle: view_angle(),
            outside_weight: outside_weight(),
            max_speed_factor: max_speed_factor(),
            arrival_radius: arrival_radius(),
            cutoff: cutoff(),
        }
    }
}

/// One element of `crowd.pedestrians`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PedestrianSpec {
    /// Position at t = 0 (the world's dimension; in 3D the z is the constant height).
    pub position: Vec<f64>,
    /// Velocity at t = 0 (default zeros; in 3D its z must be 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<f64>>,
    /// Goals walked to in order (at least one; in 3D the z is not used).
    pub goals: Vec<Vec<f64>>,
    /// Desired speed `v⁰`, m/s (default 1.34).
    #[serde(default = "desired_speed")]
    pub desired_speed: f64,
    /// Semi-axes along and across the heading (3D: then vertical), m (default 0.15, 0.25; 3D
    /// 0.15, 0.25, 0.9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_axes: Option<Vec<f64>>,
}

/// How generated pedestrians get their goals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalRule {
    /// Half walk towards +x, half towards −x: to the far x edge of the region (inset by
    /// `margin` plus the pedestrian's size) at their own y, then back to where they started.
    #[default]
    OppositeX,
    /// The same along y.
    OppositeY,
    /// Two goals uniform in the region.
    Uniform,
}

/// `crowd.generate`: pedestrians drawn at random.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    /// How many (with the listed ones, at most the pedestrian limit of
    /// [`Limits`](super::limits::Limits), checked when the world is loaded).
    pub count: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// Where the pedestrians start (the world's dimension; in 3D z ranges over heights).
    pub region: BoundsSpec,
    /// Desired speeds `[min, max]`, m/s (default [1.08, 1.6], the paper's 1.34 ± 0.26).
    #[serde(default = "speed_range")]
    pub speed: [f64; 2],
    /// The goals.
    #[serde(default)]
    pub goals: GoalRule,
    /// Semi-axes of every generated pedestrian (default as for a listed one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_axes: Option<Vec<f64>>,
    /// Gap kept between bounding circles, and from walls and the agent's start and goal, m.
    #[serde(default = "margin")]
    pub margin: f64,
}

fn default_semi_axes<const D: usize>() -> SVector<f64, D> {
    let mut s = SVector::<f64, D>::zeros();
    s[0] = 0.15;
    s[1] = 0.25;
    if D == 3 {
        s[2] = 0.9;
    }
    s
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, path: impl Into<String>, problem: Problem) -> WorldError {
        WorldError::new(self.file, path, problem)
    }
    fn say(&self, path: impl Into<String>, what: impl Into<String>) -> WorldError {
        self.err(path, Problem::Crowd(what.into()))
    }
    fn number(
        &self,
        path: &str,
        v: f64,
        ok: bool,
        expected: &'static str,
    ) -> Result<f64, WorldError> {
        if !v.is_finite() {
            let what = "the value".into();
            return Err(self.err(path, Problem::NonFinite { what, value: v }));
        }
        if !ok {
            return Err(self.err(path, Problem::OutOfRange { value: v, expected }));
        }
        Ok(v)
    }
    fn vector<const D: usize>(&self, path: &str, v: &[f64]) -> Result<SVector<f64, D>, WorldError> {
        if v.len() != D {
            let problem = Problem::MixedDimension {
                found: v.len(),
                expected: D,
            };
            return Err(self.err(path, problem));
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            let what = format!("component {k}");
            return Err(self.err(path, Problem::NonFinite { what, value: v[k] }));
        }
        if let Some(k) = v.iter().position(|x| x.abs() > super::validate::MAX_LENGTH) {
            let expected = "a coordinate within ±1e6 m (the supported scale)";
            return Err(self.err(
                path,
                Problem::OutOfRange {
                    value: v[k],
                    expected,
                },
            ));
        }
        Ok(SVector::from_column_slice(v))
    }
    fn semi_axes<const D: usize>(
        &self,
        path: &str,
        v: &Option<Vec<f64>>,
    ) -> Result<SVector<f64, D>, WorldError> {
        let Some(v) = v else {
            return Ok(default_semi_axes());
        };
        let s = self.vector::<D>(path, v)?;
        if let Some(k) = (0..D).find(|&k| !(1e-6..=1e6).contains(&s[k])) {
            let expected = "a semi-axis in [1e-6, 1e6] m (the supported scale)";
            return Err(self.err(
                path,
                Problem::OutOfRange {
                    value: s[k],
                    expected,
                },
            ));
        }
        Ok(s)
    }
}

fn planar<const D: usize>(v: &SVector<f64, D>) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

/// Validates `spec` (the section at JSON path `crowd` of `file`) for a world of dimension `D`
/// with `bounds`, the `agent` and its `goal`, and builds the typed crowd (generated pedestrians
/// drawn, after the listed ones).
pub(crate) fn build<const D: usize>(
    spec: &CrowdSpec,
    file: &str,
    bounds: Option<&Bounds<D>>,
    agent: &Agent<D>,
    goal: &SVector<f64, D>,
) -> Result<Crowd<D>, WorldError> {
    let c = Ctx { file };
    let params = social_force_params(&c, &spec.model)?;
    let agent_strength = c.number(
        "crowd.agent_strength",
        spec.agent_strength,
        spec.agent_strength >= 0.0,
        "a number ≥ 0",
    )?;
    let walls = match (spec.walls, bounds) {
        (true, Some(b)) => Some((planar(&b.min), planar(&b.max))),
        _ => None,
    };
    let mut pedestrians = listed::<D>(&c, &spec.pedestrians, bounds)?;
    if let Some(g) = &spec.generate {
        generate(&c, g, bounds, agent, goal, &mut pedestrians)?;
    }
    let crowd = Crowd {
        params,
        on_arrival: match spec.on_arrival {
            OnArrivalSpec::Stop => OnArrival::Stop,
            OnArrivalSpec::Loop => OnArrival::Loop,
        },
        agent_strength: spec.react_to_agent.then_some(agent_strength),
        walls,
        pedestrians,
        decision_period: spec
            .decision_period
            .map(|p| {
                c.number(
                    "crowd.decision_period",
                    p,
                    p > 0.0 && p <= 1e6,
                    "a time in (0, 1e6] s or null",
                )
            })
            .transpose()?,
    };
    check_clear(&c, &crowd, agent, goal)?;
    Ok(crowd)
}

/// `crowd.model`: the social force model's parameters, in range.
fn social_force_params(c: &Ctx, m: &SocialForceSpec) -> Result<SocialForceParams, WorldError> {
    let at = |k: &str| format!("crowd.model.{k}");
    let pos = |x: f64| x > 0.0;
    Ok(SocialForceParams {
        tau: c.number(&at("tau"), m.tau, pos(m.tau), "a number > 0")?,
        strength: c.number(
            &at("strength"),
            m.strength,
            m.strength >= 0.0,
            "a number ≥ 0",
        )?,
        sigma: c.number(&at("sigma"), m.sigma, pos(m.sigma), "a number > 0")?,
        wall_strength: c.number(
            &at("wall_strength"),
            m.wall_strength,
            m.wall_strength >= 0.0,
            "a number ≥ 0",
        )?,
        wall_range: c.number(
            &at("wall_range"),
            m.wall_range,
            pos(m.wall_range),
            "a number > 0",
        )?,
        step_time: c.number(
            &at("step_time"),
            m.step_time,
            m.step_time >= 0.0,
            "a number ≥ 0",
        )?,
        cos_phi: {
            let a = c.number(
                &at("view_angle"),
                m.view_angle,
                (0.0..=360.0).contains(&m.view_angle),
                "an angle in [0, 360] degrees",
            )?;
            (a / 2.0).to_radians().cos()
        },
        outside_weight: c.number(
            &at("outside_weight"),
            m.outside_weight,
            (0.0..=1.0).contains(&m.outside_weight),
            "a number in [0, 1]",
        )?,
        max_speed_factor: c.number(
            &at("max_speed_factor"),
            m.max_speed_factor,
            m.max_speed_factor >= 1.0,
            "a number ≥ 1",
        )?,
        arrival_radius: c.number(
            &at("arrival_radius"),
            m.arrival_radius,
            pos(m.arrival_radius),
            "a number > 0",
        )?,
        cutoff: match m.cutoff {
            None => f64::INFINITY,
            Some(x) => c.number(&at("cutoff"), x, pos(x), "a number > 0 or null")?,
        },
    })
}

/// `crowd.pedestrians`: the listed pedestrians, inside the bounds.
fn listed<const D: usize>(
    c: &Ctx,
    specs: &[PedestrianSpec],
    bounds: Option<&Bounds<D>>,
) -> Result<Vec<Pedestrian<D>>, WorldError> {
    let pos = |x: f64| x > 0.0;
    let mut pedestrians = Vec::new();
    for (i, p) in specs.iter().enumerate() {
        let at = |k: &str| format!("crowd.pedestrians[{i}].{k}");
        let position = c.vector::<D>(&at("position"), &p.position)?;
        let velocity = match &p.velocity {
            None => SVector::<f64, D>::zeros(),
            Some(v) => c.vector::<D>(&at("velocity"), v)?,
        };
        if D == 3 && velocity[2] != 0.0 {
            return Err(c.say(
                at("velocity"),
                "pedestrians walk in the horizontal plane: the z component must be 0",
            ));
        }
        if p.goals.is_empty() {
            return Err(c.say(at("goals"), "a pedestrian needs at least one goal"));
        }
        let mut goals = Vec::with_capacity(p.goals.len());
        for (k, g) in p.goals.iter().enumerate() {
            goals.push(planar(
                &c.vector::<D>(&format!("crowd.pedestrians[{i}].goals[{k}]"), g)?,
            ));
        }
        let desired_speed = c.number(
            &at("desired_speed"),
            p.desired_speed,
            pos(p.desired_speed),
            "a number > 0",
        )?;
        let semi_axes = c.semi_axes::<D>(&at("semi_axes"), &p.semi_axes)?;
        if let Some(b) = bounds
            && !b.contains(&position)
        {
            return Err(c.say(
                at("position"),
                "the pedestrian starts outside the world's bounds",
            ));
        }
        pedestrians.push(Pedestrian {
            position: planar(&position),
            height: if D == 3 { position[2] } else { 0.0 },
            velocity: planar(&velocity),
            goals,
            desired_speed,
            semi_axes,
        });
    }
    Ok(pedestrians)
}

/// Neither the agent nor its goal inside a pedestrian at t = 0.
fn check_clear<const D: usize>(
    c: &Ctx,
    crowd: &Crowd<D>,
    agent: &Agent<D>,
    goal: &SVector<f64, D>,
) -> Result<(), WorldError> {
    let (obstacles, _) = crowd
        .build(1.0, 0.0)
        .map_err(|e| c.err("crowd", Problem::Geometry(e)))?;
    for (what, path, p) in [
        ("agent", "agent.position", &agent.position),
        ("goal", "goal", goal),
    ] {
        for (index, (name, o)) in obstacles.iter().enumerate() {
            let state = o.at(0.0);
            let clearance = state.project(p).signed_distance - agent.radius;
            if state.contains(p) || !(clearance > 0.0) {
                let problem = Problem::InsideObstacle {
                    what,
                    index,
                    obstacle: name.clone(),
                    clearance,
                };
                return Err(c.err(path, problem));
            }
        }
    }
    Ok(())
}

/// Draws `g.count` pedestrians (see the module documentation) and appends them.
fn generate<const D: usize>(
    c: &Ctx,
    g: &GenerateSpec,
    bounds: Option<&Bounds<D>>,
    agent: &Agent<D>,
    goal: &SVector<f64, D>,
    out: &mut Vec<Pedestrian<D>>,
) -> Result<(), WorldError> {
    let min = c.vector::<D>("crowd.generate.region.min", &g.region.min)?;
    let max = c.vector::<D>("crowd.generate.region.max", &g.region.max)?;
    if let Some(k) = (0..D).find(|&k| !(min[k] <= max[k])) {
        return Err(c.err(
            "crowd.generate.region",
            Problem::EmptyBounds {
                axis: k,
                min: min[k],
                max: max[k],
            },
        ));
    }
    let [lo, hi] = g.speed;
    c.number(
        "crowd.generate.speed",
        lo,
        lo > 0.0 && lo <= hi && hi.is_finite(),
        "a range [min, max] of speeds > 0",
    )?;
    let margin = c.number(
        "crowd.generate.margin",
        g.margin,
        g.margin >= 0.0,
        "a number ≥ 0",
    )?;
    let semi_axes = c.semi_axes::<D>("crowd.generate.semi_axes", &g.semi_axes)?;
    let radius = semi_axes[0].max(semi_axes[1]);
    // The box that keeps a bounding circle `margin` inside the walls.
    let (mut a, mut b) = (planar(&min), planar(&max));
    if let Some(w) = bounds {
        for k in 0..2 {
            a[k] = a[k].max(w.min[k] + radius + margin);
            b[k] = b[k].min(w.max[k] - radius - margin);
        }
    }
    if !(a.x <= b.x && a.y <= b.y) {
        return Err(c.say(
            "crowd.generate.region",
            "no room for a pedestrian inside the region and the walls",
        ));
    }
    let draw = Draw {
        count: g.count,
        seed: g.seed,
        region: (a, b),
        heights: (min[D - 1], max[D - 1]),
        speed: (lo, hi),
        goals: match g.goals {
            GoalRule::OppositeX => Goals::OppositeX,
            GoalRule::OppositeY => Goals::OppositeY,
            GoalRule::Uniform => Goals::Uniform,
        },
        semi_axes,
        margin,
        keep_clear: vec![
            (planar(&agent.position), agent.radius + radius + margin),
            (planar(goal), agent.radius + radius + margin),
        ],
    };
    let first = out.len();
    draw.draw(out).map_err(|n| {
        c.say(
            "crowd.generate.count",
            format!("could place only {n} of {} pedestrians ({} listed before) clear of each other, the walls and the agent's start and goal", g.count, first),
        )
    })
}
