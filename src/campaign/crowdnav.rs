//! The CrowdNav protocol as a campaign family: the circle-crossing scene of Chen, Liu, Kreiss &
//! Alahi, *Crowd-robot interaction: crowd-aware robot navigation with attention-based deep
//! reinforcement learning* (ICRA 2019), docs/crowds.md, "The CrowdNav protocol".
//!
//! With a `crowdnav` section the spec's world is that scene instead of the obstacle generator:
//! the agent goes from `start` (0, −4) to `goal` (0, 4); `humans` (5) pedestrians of radius
//! `human_radius` (0.3 m) and desired speed `human_speed` (1 m/s) start on the circle of radius
//! `circle_radius` (4 m) around the origin, each at a uniform direction plus a uniform
//! perturbation of each coordinate in `[−v/2, v/2]` (`v` the desired speed), and walk to the
//! point opposite their start through the origin, `−p`. A position closer than the two radii
//! plus `discomfort_distance` (0.2 m) to the agent's start or goal, or to an earlier human's
//! position or goal, is redrawn (CrowdNav's `generate_circle_crossing_human`). The humans are
//! moved by the social force model, decide every `decision_period` (0.25 s), stop at their
//! goals, and do not see the agent; there are no walls. The direction is drawn as a unit
//! vector by rejection in the square (no sine or cosine enters the world), which is uniform as
//! CrowdNav's uniform angle is.
//!
//! The spec names its seed sets: `seeds.test` (500 seeds) and `seeds.validation` (100 seeds),
//! two disjoint inclusive ranges; CrowdNav seeds its validation cases from 0 and its test cases
//! from 1000, and so does `specs/crowdnav_2d.json`.

use serde::{Deserialize, Serialize};

use crate::world::WorldFile;
use crate::world::crowd::{CrowdSpec, OnArrivalSpec, PedestrianSpec, SocialForceSpec};

use super::generate::{Drawn, assemble, world_name};
use super::spec::CampaignSpec;
use super::uniforms::Uniforms;

fn humans() -> usize {
    5
}
fn circle_radius() -> f64 {
    4.0
}
fn human_radius() -> f64 {
    0.3
}
fn human_speed() -> f64 {
    1.0
}
fn discomfort_distance() -> f64 {
    0.2
}
fn decision_period() -> f64 {
    0.25
}
fn start() -> [f64; 2] {
    [0.0, -4.0]
}
fn goal() -> [f64; 2] {
    [0.0, 4.0]
}

/// The named seed sets of the protocol, inclusive ranges `[first, last]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedSets {
    /// The test seeds (the table's).
    pub test: [u64; 2],
    /// The validation seeds (for choosing parameters; never the test seeds).
    pub validation: [u64; 2],
}

impl SeedSets {
    /// The seeds of an inclusive range.
    pub fn seeds(range: [u64; 2]) -> std::ops::RangeInclusive<u64> {
        range[0]..=range[1]
    }
}

fn seed_sets() -> SeedSets {
    SeedSets {
        test: [1000, 1499],
        validation: [0, 99],
    }
}

/// `crowdnav` in a campaign spec (module documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrowdNavKnobs {
    /// Number of humans (5).
    #[serde(default = "humans")]
    pub humans: usize,
    /// Radius of the circle the humans start on, m (4).
    #[serde(default = "circle_radius")]
    pub circle_radius: f64,
    /// Radius of a human, m (0.3).
    #[serde(default = "human_radius")]
    pub human_radius: f64,
    /// A human's desired speed, m/s (1), also the perturbation's width.
    #[serde(default = "human_speed")]
    pub human_speed: f64,
    /// The gap added to the radii when placing, m (0.2).
    #[serde(default = "discomfort_distance")]
    pub discomfort_distance: f64,
    /// The time between the humans' decisions, s (0.25).
    #[serde(default = "decision_period")]
    pub decision_period: f64,
    /// The agent's start (0, −4).
    #[serde(default = "start")]
    pub start: [f64; 2],
    /// The agent's goal (0, 4).
    #[serde(default = "goal")]
    pub goal: [f64; 2],
    /// The named seed sets.
    #[serde(default = "seed_sets")]
    pub seeds: SeedSets,
    /// The social force model's parameters (default: the paper's).
    #[serde(default)]
    pub model: SocialForceSpec,
}

impl CrowdNavKnobs {
    /// Checks the knobs; `Err((path, message))` with the path below `crowdnav`.
    pub fn check(&self, spec: &CampaignSpec) -> Result<(), (String, String)> {
        let bad = |path: &str, message: String| Err((format!("crowdnav.{path}"), message));
        if spec.dimension != 2 {
            return bad(
                "humans",
                "the CrowdNav protocol is planar: dimension 2".into(),
            );
        }
        if !(1..=100).contains(&self.humans) {
            return bad("humans", format!("{}: expected 1 to 100", self.humans));
        }
        for (path, x) in [
            ("circle_radius", self.circle_radius),
            ("human_radius", self.human_radius),
            ("human_speed", self.human_speed),
            ("decision_period", self.decision_period),
        ] {
            if !(x > 0.0 && x <= 1e3) {
                return bad(path, format!("{x}: expected a number in (0, 1000]"));
            }
        }
        if !(self.discomfort_distance >= 0.0 && self.discomfort_distance <= 1e3) {
            return bad(
                "discomfort_distance",
                format!(
                    "{}: expected a number in [0, 1000]",
                    self.discomfort_distance
                ),
            );
        }
        for (path, p) in [("start", self.start), ("goal", self.goal)] {
            if !p.iter().all(|x| x.is_finite() && x.abs() <= 1e3) {
                return bad(path, format!("{p:?}: expected finite coordinates"));
            }
        }
        let [t, v] = [self.seeds.test, self.seeds.validation];
        for (path, r) in [("seeds.test", t), ("seeds.validation", v)] {
            if r[0] > r[1] {
                return bad(
                    path,
                    format!("{r:?}: expected [first, last] with first ≤ last"),
                );
            }
        }
        if t[0] <= v[1] && v[0] <= t[1] {
            return bad(
                "seeds",
                format!("the test seeds {t:?} and the validation seeds {v:?} overlap"),
            );
        }
        Ok(())
    }

    /// The world of `seed`, drawn from `rng`; `Err` names the human that could not be placed
    /// within the spec's `max_attempts` draws.
    pub fn attempt(
        &self,
        spec: &CampaignSpec,
        seed: u64,
        rng: &mut impl Uniforms,
    ) -> Result<WorldFile, String> {
        let radius = rng.in_range("agent.radius", spec.agent.radius);
        let max_input = spec
            .agent
            .max_input
            .map(|u| rng.in_range("agent.max_input", u));
        // (position, goal, radius) of every agent placed so far.
        let mut placed: Vec<([f64; 2], [f64; 2], f64)> = vec![(self.start, self.goal, radius)];
        let mut pedestrians = Vec::with_capacity(self.humans);
        for i in 0..self.humans {
            let p = self
                .place(spec, rng, &placed)
                .ok_or_else(|| format!("human {} of {}", i + 1, self.humans))?;
            let g = [-p[0], -p[1]];
            placed.push((p, g, self.human_radius));
            pedestrians.push(PedestrianSpec {
                position: p.to_vec(),
                velocity: None,
                goals: vec![g.to_vec()],
                desired_speed: self.human_speed,
                semi_axes: Some(vec![self.human_radius; 2]),
            });
        }
        let crowd = CrowdSpec {
            model: self.model.clone(),
            react_to_agent: false,
            agent_strength: 0.0,
            on_arrival: OnArrivalSpec::Stop,
            walls: false,
            pedestrians,
            generate: None,
            decision_period: Some(self.decision_period),
        };
        let mut world = assemble(
            spec,
            Drawn {
                name: world_name(2, seed),
                description: format!(
                    "CrowdNav circle crossing (seed {seed}): {} humans on a {} m circle",
                    self.humans, self.circle_radius
                ),
                start: self.start.to_vec(),
                goal: self.goal.to_vec(),
                radius,
                max_input,
                obstacles: Vec::new(),
                noise_seed: seed,
                crowd: Some(crowd),
            },
        );
        world.bounds = None;
        Ok(world)
    }

    /// One human's start: a direction and a perturbation, redrawn while it comes too close to
    /// an agent placed before; `None` after `max_attempts` draws. A source that does not stop
    /// at rejection (a point of the search space) keeps its first draw.
    fn place(
        &self,
        spec: &CampaignSpec,
        rng: &mut impl Uniforms,
        placed: &[([f64; 2], [f64; 2], f64)],
    ) -> Option<[f64; 2]> {
        let v = self.human_speed;
        for _ in 0..spec.max_attempts {
            let u = rng.unit_vector("crowdnav.direction", 2);
            let nx = rng.uniform("crowdnav.noise", -0.5 * v, 0.5 * v);
            let ny = rng.uniform("crowdnav.noise", -0.5 * v, 0.5 * v);
            let p = [
                self.circle_radius * u[0] + nx,
                self.circle_radius * u[1] + ny,
            ];
            let dist = |q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            let clear = placed.iter().all(|(q, g, r)| {
                let min = self.human_radius + r + self.discomfort_distance;
                dist(*q) >= min && dist(*g) >= min
            });
            if clear || !rng.stops_at_rejection() {
                return Some(p);
            }
        }
        None
    }

    /// A few words for world descriptions.
    pub fn summary(&self) -> String {
        format!(
            "CrowdNav circle crossing: {} humans on a {} m circle, decisions every {} s, invisible agent",
            self.humans, self.circle_radius, self.decision_period
        )
    }
}
