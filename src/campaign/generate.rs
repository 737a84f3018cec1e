//! The seeded generator of random worlds: `(spec, seed) → WorldFile`, the same bit for bit on
//! any machine.
//!
//! Randomness comes from [`Rng`] (xoshiro256** seeded by splitmix64 from the seed alone); every
//! number written in the world is produced from its draws with IEEE basic operations and square
//! roots only. Orientations are drawn as angles and stored as angles (the world file holds θ,
//! or roll/pitch/yaw), so no sine or cosine enters the generated numbers; and the placement
//! tests use bounding spheres ([`super::sphere`]), which do not depend on orientation, so no
//! trigonometry enters the accept/reject decisions either.
//!
//! The paper's assumptions hold by rejection sampling:
//! - no two obstacles come within `obstacles.margin` of each other at any time of
//!   `[0, duration]` (their bounding spheres do not);
//! - start and goal stay `agent radius + start_goal.margin` away from every obstacle at every
//!   time of `[0, duration]`;
//! - with `bounds`, every obstacle's bounding sphere stays inside the region shrunk by
//!   `obstacles.margin` over the duration, and start and goal are inside the region shrunk by
//!   `start_goal.inset` (> the agent's radius);
//! - the world passes [`WorldFile::validate`].
//!
//! Elements are placed one after the other (start and goal, then each obstacle), each with up
//! to `max_attempts` draws; when one cannot be placed the world starts over with the draws
//! that follow, up to [`MAX_RESTARTS`] times, after which the spec is reported infeasible for
//! that seed ([`CampaignError::Infeasible`]).
//!
//! Shapes: the largest semi-axis `a` is drawn from `semi_axis`, the ratio `r` from
//! `axis_ratio`, the smallest semi-axis is `a / r` (3D: the middle one uniform in between);
//! each rate from `growth_rate` (redrawn while a semi-axis would end below a tenth of its
//! start). Orientation: θ uniform in `[−π, π)`; in 3D roll, pitch and yaw each uniform in
//! `[−π, π)` (uniform Euler angles, not the uniform distribution on rotations). Velocity:
//! speed from `speed`, direction uniform. Angular velocity: speed from `angular_speed`, a
//! random sign in 2D, a uniform axis in 3D. Centers at t = 0: uniform in the region (with
//! `bounds`, uniform in the part of the region that keeps the bounding sphere inside over the
//! duration).
//!
//! With `obstacles.oscillation` each obstacle also gets sinusoids ([`super::oscillation`]),
//! drawn right after it, and its bounding sphere grows by their reach. With
//! `obstacles.waypoints` each obstacle's constant motion is replaced by keyframes
//! ([`super::waypoints`]), drawn right after it, and the placement tests use the fixed ball
//! that contains it at every time.
//!
//! Rejection makes the distributions conditional on the assumptions: obstacles that are large,
//! fast or growing are rarer in the worlds than the spec's ranges alone would give, the more
//! so in a bounded domain (a 0.3 m/s obstacle cannot stay 10 s in the unit square). The
//! ranges are therefore bounds, not distributions, of what the worlds contain.

use std::f64::consts::PI;

use crate::world::{AgentSpec, AngleSpec, ObstacleSpec, WorldFile};

use super::error::CampaignError;
use super::rng::Rng;
use super::spec::{CampaignSpec, Placement};
use super::sphere::{MovingBall, inside_box, separated};
use super::uniforms::Uniforms;

/// Restarts of a world before the spec is reported infeasible for a seed.
pub const MAX_RESTARTS: u32 = 20;

/// The name of the generated world of `seed`: `campaign-<dim>d-<seed>`.
pub fn world_name(dimension: usize, seed: u64) -> String {
    format!("campaign-{dimension}d-{seed}")
}

/// Generates the world of `seed` under `spec` (see the module documentation).
///
/// Errors: the spec is refused by [`CampaignSpec::check`] (named `campaign spec`), it is
/// infeasible for this seed, or (a bug) the world fails validation.
pub fn generate(spec: &CampaignSpec, seed: u64) -> Result<WorldFile, CampaignError> {
    spec.check("campaign spec")?;
    let mut rng = Rng::from_seed(seed);
    let mut last = String::new();
    for _ in 0..=MAX_RESTARTS {
        match attempt(spec, seed, &mut rng) {
            Ok(world) if spec.crowd.is_some() || spec.crowdnav.is_some() => {
                match world.validate(&world.name) {
                    Ok(_) => return Ok(world),
                    Err(e) if e.path().starts_with("crowd") => last = e.to_string(),
                    Err(source) => return Err(CampaignError::InvalidWorld { seed, source }),
                }
            }
            Ok(world) => {
                world
                    .validate(&world.name)
                    .map_err(|source| CampaignError::InvalidWorld { seed, source })?;
                return Ok(world);
            }
            Err(what) => last = what,
        }
    }
    Err(CampaignError::Infeasible {
        seed,
        what: last,
        restarts: MAX_RESTARTS,
        attempts: spec.max_attempts,
    })
}

/// One try at a whole world; `Err` names the element that could not be placed.
fn attempt(spec: &CampaignSpec, seed: u64, rng: &mut Rng) -> Result<WorldFile, String> {
    if let Some(k) = &spec.crowdnav {
        return k.attempt(spec, seed, rng);
    }
    let d = spec.dimension;
    let o = &spec.obstacles;
    let duration = spec.time.duration;
    let (count, radius, max_input) = draw_agent(spec, rng);
    let (start, goal) = place_start_goal(spec, rng)
        .ok_or_else(|| "start and goal at the requested distance".to_string())?;
    let agent_balls = [
        MovingBall::point(&start, radius),
        MovingBall::point(&goal, radius),
    ];

    let mut obstacles: Vec<ObstacleSpec> = Vec::with_capacity(count);
    let mut balls: Vec<MovingBall> = Vec::with_capacity(count);
    for i in 0..count {
        let mut placed = false;
        for _ in 0..spec.max_attempts {
            let Some((candidate, _)) = draw_obstacle(spec, rng) else {
                continue;
            };
            let (candidate, ball) = draw_motion(spec, rng, candidate);
            if spec.bounds
                && !inside_box(
                    &ball,
                    &spec.region.min,
                    &spec.region.max,
                    o.margin,
                    duration,
                )
            {
                continue;
            }
            if !agent_balls
                .iter()
                .all(|a| separated(&ball, a, spec.start_goal.margin, duration))
            {
                continue;
            }
            if !balls
                .iter()
                .all(|b| separated(&ball, b, o.margin, duration))
            {
                continue;
            }
            obstacles.push(ObstacleSpec {
                name: format!("o{}", i + 1),
                ..candidate
            });
            balls.push(ball);
            placed = true;
            break;
        }
        if !placed {
            return Err(format!(
                "obstacle {} of {count} (no free place clear of the others, the start and the goal over the duration)",
                i + 1
            ));
        }
    }

    let crowd = spec.crowd.as_ref().map(|k| k.draw(spec, rng));
    Ok(assemble(
        spec,
        Drawn {
            name: world_name(d, seed),
            description: format!(
                "Random world of a cavf campaign (seed {seed}, {d}D, {count} obstacles)"
            ),
            start,
            goal,
            radius,
            max_input,
            obstacles,
            noise_seed: seed,
            crowd,
        },
    ))
}

/// The per-world numbers of a generated world, before [`assemble`] makes it a world file.
pub(crate) struct Drawn {
    /// The world's name.
    pub name: String,
    /// The first sentence of its description (the spec's summary follows).
    pub description: String,
    /// The agent's start.
    pub start: Vec<f64>,
    /// The goal.
    pub goal: Vec<f64>,
    /// The agent's radius.
    pub radius: f64,
    /// The agent's input bound.
    pub max_input: Option<f64>,
    /// The obstacles, named.
    pub obstacles: Vec<ObstacleSpec>,
    /// Added (wrapping) to the perception section's seed.
    pub noise_seed: u64,
    /// The crowd section.
    pub crowd: Option<crate::world::crowd::CrowdSpec>,
}

/// The world file of `drawn` under `spec` (the spec's time, field, control, goal tolerance,
/// bounds and perception copied in).
pub(crate) fn assemble(spec: &CampaignSpec, drawn: Drawn) -> WorldFile {
    let d = spec.dimension;
    WorldFile {
        version: crate::world::file::WORLD_FILE_VERSION,
        description: format!(
            "{}. Spec: {}{}",
            drawn.description,
            spec.summary(),
            spec.crowd
                .as_ref()
                .map_or(String::new(), |k| format!("; {}", k.summary()))
        ),
        name: drawn.name,
        time: spec.time.clone(),
        agent: AgentSpec {
            position: drawn.start,
            velocity: Some(vec![0.0; d]),
            radius: drawn.radius,
            mass: spec.agent.mass,
            max_input: drawn.max_input,
        },
        goal: drawn.goal,
        goal_tolerance: spec.goal_tolerance,
        field: spec.field.clone(),
        control: spec.control.clone(),
        bounds: spec.bounds.then(|| spec.region.clone()),
        obstacles: drawn.obstacles,
        expect: None,
        controller: Default::default(),
        perception: spec.perception.clone().map(|mut p| {
            p.seed = p.seed.wrapping_add(drawn.noise_seed);
            p
        }),
        crowd: drawn.crowd,
    }
}

/// The number of obstacles, the agent's radius and its input bound (when the spec bounds it).
pub(crate) fn draw_agent<S: Uniforms>(
    spec: &CampaignSpec,
    src: &mut S,
) -> (usize, f64, Option<f64>) {
    let o = &spec.obstacles;
    let count = src.integer("count", o.count[0] as u64, o.count[1] as u64) as usize;
    let radius = src.in_range("agent.radius", spec.agent.radius);
    let max_input = spec
        .agent
        .max_input
        .map(|u| src.in_range("agent.max_input", u));
    (count, radius, max_input)
}

/// Start and goal by the spec's placement rule, at least `min_distance` apart; `None` after
/// `max_attempts` draws.
fn place_start_goal(spec: &CampaignSpec, rng: &mut Rng) -> Option<(Vec<f64>, Vec<f64>)> {
    let min = spec.start_goal.min_distance;
    for _ in 0..spec.max_attempts {
        let (start, goal, dist2) = draw_start_goal(spec, rng);
        if dist2 >= min * min {
            return Some((start, goal));
        }
    }
    None
}

/// One draw of start and goal by the spec's placement rule, with their squared distance
/// (not yet compared with `min_distance`).
pub(crate) fn draw_start_goal<S: Uniforms>(
    spec: &CampaignSpec,
    src: &mut S,
) -> (Vec<f64>, Vec<f64>, f64) {
    let d = spec.dimension;
    let e = spec.start_goal.inset;
    let lo: Vec<f64> = spec.region.min.iter().map(|m| m + e).collect();
    let hi: Vec<f64> = spec.region.max.iter().map(|m| m - e).collect();
    let mut start: Vec<f64> = (0..d).map(|k| src.uniform("start", lo[k], hi[k])).collect();
    let mut goal: Vec<f64> = (0..d).map(|k| src.uniform("goal", lo[k], hi[k])).collect();
    let sides = match spec.start_goal.placement {
        Placement::OppositeSides => Some((
            src.integer("start_goal.axis", 0, d as u64 - 1) as usize,
            src.coin("start_goal.flip"),
        )),
        Placement::LeftRight => Some((0, false)),
        Placement::Uniform => None,
    };
    if let Some((axis, flip)) = sides {
        let (a, b) = if flip {
            (hi[axis], lo[axis])
        } else {
            (lo[axis], hi[axis])
        };
        start[axis] = a;
        goal[axis] = b;
    }
    let dist2: f64 = start
        .iter()
        .zip(&goal)
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    (start, goal, dist2)
}

/// One obstacle drawn from the spec's distributions (name not yet set), with the amount by
/// which it violates the generator's assumptions on its own, m: how far a semi-axis would end
/// the duration below a tenth of its start, plus (with `bounds`) how far the interval of
/// admissible centers is empty. A source that [stops at rejection](Uniforms::stops_at_rejection)
/// gets `None` at the first violation (and the violation is then always 0).
pub(crate) fn draw_obstacle<S: Uniforms>(
    spec: &CampaignSpec,
    src: &mut S,
) -> Option<(ObstacleSpec, f64)> {
    let d = spec.dimension;
    let o = &spec.obstacles;
    let duration = spec.time.duration;
    let major = src.in_range("semi_axis", o.semi_axis);
    let ratio = src.in_range("axis_ratio", o.axis_ratio);
    let minor = major / ratio;
    let semi_axes = if d == 2 {
        vec![major, minor]
    } else {
        vec![major, src.uniform("middle_semi_axis", minor, major), minor]
    };
    let rates: Vec<f64> = (0..d)
        .map(|_| src.in_range("growth_rate", o.growth_rate))
        .collect();
    let mut violation = 0.0;
    for (s, r) in semi_axes.iter().zip(&rates) {
        let end = s + r * duration;
        if !(end >= 0.1 * s) {
            if src.stops_at_rejection() {
                return None;
            }
            violation += 0.1 * s - end;
        }
    }
    let speed = src.in_range("speed", o.speed);
    let velocity: Vec<f64> = src
        .unit_vector("direction", d)
        .into_iter()
        .map(|u| speed * u)
        .collect();
    let (orientation, angular_velocity) = if d == 2 {
        let theta = src.uniform("orientation", -PI, PI);
        let w = src.in_range("angular_speed", o.angular_speed);
        let w = if src.coin("angular_sign") { -w } else { w };
        (AngleSpec::Scalar(theta), AngleSpec::Scalar(w))
    } else {
        let rpy = vec![
            src.uniform("roll", -PI, PI),
            src.uniform("pitch", -PI, PI),
            src.uniform("yaw", -PI, PI),
        ];
        let w = src.in_range("angular_speed", o.angular_speed);
        let axis = src.unit_vector("angular_axis", 3);
        (
            AngleSpec::Vector(rpy),
            AngleSpec::Vector(axis.into_iter().map(|a| w * a).collect()),
        )
    };
    let (center, outside) = draw_center(spec, src, &semi_axes, &rates, &velocity)?;
    Some((
        ObstacleSpec {
            name: String::new(),
            center,
            velocity: Some(velocity),
            semi_axes,
            semi_axes_rate: Some(rates),
            orientation: Some(orientation),
            angular_velocity: Some(angular_velocity),
            d_i: None,
            a_i: None,
            motion: None,
        },
        violation + outside,
    ))
}

/// The family motion of a drawn obstacle (the spec's oscillation or waypoints, drawn right
/// after it) and the ball that contains it over the duration.
pub(crate) fn draw_motion<S: Uniforms>(
    spec: &CampaignSpec,
    src: &mut S,
    candidate: ObstacleSpec,
) -> (ObstacleSpec, MovingBall) {
    let d = spec.dimension;
    let o = &spec.obstacles;
    let (candidate, reach) = match &o.oscillation {
        None => (candidate, 0.0),
        Some(k) => {
            let rates = candidate.semi_axes_rate.clone().unwrap_or_default();
            let (motion, reach) = k.draw(src, d, &candidate.semi_axes, &rates, spec.time.duration);
            let motion = Some(motion);
            (
                ObstacleSpec {
                    motion,
                    ..candidate
                },
                reach,
            )
        }
    };
    match &o.waypoints {
        Some(k) => k.draw(src, d, candidate),
        None => {
            let mut ball = MovingBall::of_obstacle(
                &candidate.center,
                candidate.velocity.as_deref().unwrap_or(&[]),
                &candidate.semi_axes,
                candidate.semi_axes_rate.as_deref().unwrap_or(&[]),
            );
            ball.radius += reach;
            (candidate, ball)
        }
    }
}

/// The center at t = 0: uniform in the region; with `bounds`, uniform per axis in the interval
/// that keeps the bounding sphere inside the shrunk region at t = 0 and t = duration. An empty
/// interval is `None` for a source that stops at rejection; otherwise the number is drawn
/// between its ends all the same and the emptiness (`lo − hi`, m) is returned with the
/// center. The caller still checks the result exactly.
fn draw_center<S: Uniforms>(
    spec: &CampaignSpec,
    src: &mut S,
    semi_axes: &[f64],
    rates: &[f64],
    velocity: &[f64],
) -> Option<(Vec<f64>, f64)> {
    let (min, max) = (&spec.region.min, &spec.region.max);
    if !spec.bounds {
        return Some((
            (0..spec.dimension)
                .map(|k| src.uniform("center", min[k], max[k]))
                .collect(),
            0.0,
        ));
    }
    let ball = MovingBall::of_obstacle(&vec![0.0; spec.dimension], velocity, semi_axes, rates);
    let (t, m) = (spec.time.duration, spec.obstacles.margin);
    let r_end = ball.radius + ball.rate * t;
    let mut center = Vec::with_capacity(spec.dimension);
    let mut empty = 0.0;
    for k in 0..spec.dimension {
        let shift = velocity[k] * t;
        let lo = (min[k] + m + ball.radius).max(min[k] + m + r_end - shift);
        let hi = (max[k] - m - ball.radius).min(max[k] - m - r_end - shift);
        if !(lo <= hi) {
            if src.stops_at_rejection() {
                return None;
            }
            empty += lo - hi;
        }
        center.push(src.uniform("center", lo, hi));
    }
    Some((center, empty))
}
