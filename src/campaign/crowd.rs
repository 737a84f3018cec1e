//! The crowd family of campaigns: the spec's optional `crowd` knobs, and the `crowd` section
//! they put in every generated world (docs/crowds.md, "Campaigns").
//!
//! Per world, a density is drawn from `density` (pedestrians per m² of the crowd region's horizontal
//! extent), the count is `round(density × area)`, and a seed for the crowd is drawn; the world
//! gets a `crowd` section whose `generate` block places that many pedestrians in the region
//! (clear of each other, of the walls and of the agent's start and goal) with desired speeds
//! from `speed` and goals by the rule `goals`. A world whose crowd cannot be placed is started
//! over like any element that cannot be placed.

use serde::{Deserialize, Serialize};

use crate::world::crowd::{CrowdSpec, GenerateSpec, GoalRule, OnArrivalSpec, SocialForceSpec};

use super::spec::{CampaignSpec, Range};
use super::uniforms::Uniforms;

fn density() -> Range {
    [0.1, 0.3]
}
fn speed() -> Range {
    [1.08, 1.6]
}
fn margin() -> f64 {
    0.1
}
fn agent_strength() -> f64 {
    2.1
}

/// `crowd` in a campaign spec: how the crowd of every world is drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrowdKnobs {
    /// Where the pedestrians start and walk (default null: the spec's `region`).
    #[serde(default)]
    pub region: Option<crate::world::BoundsSpec>,
    /// Pedestrians per m² of that region (its x–y extent), `[min, max]` (default [0.1, 0.3]).
    #[serde(default = "density")]
    pub density: Range,
    /// Desired speeds, m/s (default [1.08, 1.6]).
    #[serde(default = "speed")]
    pub speed: Range,
    /// The goals' rule (default `opposite_x`: a two-way corridor along x).
    #[serde(default)]
    pub goals: GoalRule,
    /// At the last goal (default `loop`: the pedestrians keep walking back and forth).
    #[serde(default = "loop_")]
    pub on_arrival: OnArrivalSpec,
    /// Whether the pedestrians are repelled by the agent (default false).
    #[serde(default)]
    pub react_to_agent: bool,
    /// The agent's repulsion strength, m²/s² (default 2.1).
    #[serde(default = "agent_strength")]
    pub agent_strength: f64,
    /// Semi-axes of every pedestrian (default: the world format's).
    #[serde(default)]
    pub semi_axes: Option<Vec<f64>>,
    /// Gap between pedestrians, and from the walls, start and goal, at t = 0, m (default 0.1).
    #[serde(default = "margin")]
    pub margin: f64,
    /// The social force model's parameters (default: the paper's).
    #[serde(default)]
    pub model: SocialForceSpec,
}

fn loop_() -> OnArrivalSpec {
    OnArrivalSpec::Loop
}

impl CrowdKnobs {
    /// The pedestrians' region: `region`, or the spec's.
    fn region<'a>(&'a self, spec: &'a CampaignSpec) -> &'a crate::world::BoundsSpec {
        self.region.as_ref().unwrap_or(&spec.region)
    }

    /// The area of the region's horizontal extent, m².
    fn area(&self, spec: &CampaignSpec) -> f64 {
        let r = self.region(spec);
        (r.max[0] - r.min[0]) * (r.max[1] - r.min[1])
    }

    /// Checks the knobs (ranges `[min, max]`, density ≥ 0, speeds > 0, margin ≥ 0, at most
    /// 1000 pedestrians); `Err((path, message))` with the path below `crowd`.
    pub fn check(&self, spec: &CampaignSpec) -> Result<(), (String, String)> {
        let range = |path: &str, x: Range, ok: fn(f64) -> bool, what: &str| {
            if !(x[0].is_finite() && x[1].is_finite() && x[0] <= x[1] && ok(x[0]) && ok(x[1])) {
                Err((
                    format!("crowd.{path}"),
                    format!(
                        "[{}, {}]: expected a range [min, max] of {what}",
                        x[0], x[1]
                    ),
                ))
            } else {
                Ok(())
            }
        };
        range("density", self.density, |x| x >= 0.0, "numbers ≥ 0")?;
        range("speed", self.speed, |x| x > 0.0, "numbers > 0")?;
        if !(self.margin >= 0.0 && self.margin.is_finite()) {
            return Err((
                "crowd.margin".into(),
                format!("{}: expected a number ≥ 0", self.margin),
            ));
        }
        if !(self.agent_strength >= 0.0 && self.agent_strength.is_finite()) {
            return Err((
                "crowd.agent_strength".into(),
                format!("{}: expected a number ≥ 0", self.agent_strength),
            ));
        }
        if let Some(r) = &self.region {
            let d = spec.dimension;
            let ok = r.min.len() == d
                && r.max.len() == d
                && (0..d)
                    .all(|k| r.min[k].is_finite() && r.max[k].is_finite() && r.min[k] <= r.max[k]);
            if !ok {
                return Err((
                    "crowd.region".into(),
                    format!("{r:?}: expected {{min, max}} of the spec's dimension with min ≤ max"),
                ));
            }
        }
        let most = self.density[1] * self.area(spec);
        if !(most <= 1000.0) {
            return Err((
                "crowd.density".into(),
                format!("up to {most} pedestrians in the region: at most 1000"),
            ));
        }
        Ok(())
    }

    /// The `crowd` section of one world, drawn from `rng`.
    pub fn draw(&self, spec: &CampaignSpec, rng: &mut impl Uniforms) -> CrowdSpec {
        let density = rng.in_range("crowd.density", self.density);
        let count = (density * self.area(spec)).round() as usize;
        CrowdSpec {
            model: self.model.clone(),
            react_to_agent: self.react_to_agent,
            agent_strength: self.agent_strength,
            on_arrival: self.on_arrival,
            walls: true,
            pedestrians: Vec::new(),
            generate: Some(GenerateSpec {
                count,
                seed: rng.seed("crowd.seed"),
                region: self.region(spec).clone(),
                speed: self.speed,
                goals: self.goals,
                semi_axes: self.semi_axes.clone(),
                margin: self.margin,
            }),
            decision_period: None,
        }
    }

    /// A few words for world descriptions.
    pub fn summary(&self) -> String {
        format!(
            "crowd of density {}-{} /m², speeds {}-{} m/s, goals {:?}, on arrival {:?}{}",
            self.density[0],
            self.density[1],
            self.speed[0],
            self.speed[1],
            self.goals,
            self.on_arrival,
            if self.react_to_agent {
                ", reacting to the agent"
            } else {
                ""
            }
        )
    }
}
