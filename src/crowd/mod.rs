//! Crowds: pedestrians moved by the social force model, each an elliptical obstacle.
//!
//! - [`social_force`]: the model of Helbing & Molnár (1995) and its semi-implicit Euler step;
//! - [`generate`]: pedestrians drawn at random with the crate's portable generator;
//! - [`neighbours`]: the cell list that finds the pairs the social force's cutoff keeps;
//! - [`pedestrian_motion`]: the [`Motion`](crate::geometry::motion::Motion) of one pedestrian,
//!   the piecewise-linear path through its states, with its exact rates and speed bound;
//! - [`CrowdDriver`]: the [`Driver`] that advances the model once per step, knowing the agent's
//!   state, and appends each pedestrian's next state to its track.
//!
//! A [`Crowd`] is the typed, validated description (initial states, goals, parameters); each
//! run calls [`Crowd::build`], which makes fresh tracks, so a world run twice runs the same.
//! The math, the in-step motion and what the certificate covers are in docs/crowds.md.

pub mod generate;
pub mod neighbours;
pub mod pedestrian_motion;
pub mod social_force;

use std::sync::{Arc, RwLock};

use nalgebra::{SVector, Vector2};

pub use pedestrian_motion::{PedestrianMotion, PedestrianTrack};
pub use social_force::{
    AgentSeen, OnArrival, PedestrianGoals, PedestrianState, SocialForce, SocialForceParams,
};

use crate::geometry::{GeometryError, Obstacle};
use crate::sim::Driver;
use crate::sim::ode::AgentState;

/// One pedestrian at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Pedestrian<const D: usize> {
    /// Horizontal position, m.
    pub position: Vector2<f64>,
    /// Height of the center (3D; 0 in 2D), m.
    pub height: f64,
    /// Horizontal velocity, m/s.
    pub velocity: Vector2<f64>,
    /// Goals, in order (at least one).
    pub goals: Vec<Vector2<f64>>,
    /// Desired speed `v⁰`, m/s.
    pub desired_speed: f64,
    /// Semi-axes: along the heading, across it (3D: then vertical), m.
    pub semi_axes: SVector<f64, D>,
}

impl<const D: usize> Pedestrian<D> {
    /// The initial heading: along the velocity, or towards the first goal when at rest.
    pub fn initial_heading(&self) -> f64 {
        let d = if self.velocity.norm() > 1e-9 {
            self.velocity
        } else {
            self.goals[0] - self.position
        };
        if d.norm() > 0.0 { d.y.atan2(d.x) } else { 0.0 }
    }
}

/// A crowd: its pedestrians and the model that moves them.
#[derive(Clone, Debug, PartialEq)]
pub struct Crowd<const D: usize> {
    /// The model's parameters.
    pub params: SocialForceParams,
    /// What happens at the last goal.
    pub on_arrival: OnArrival,
    /// The agent's repulsion strength, or `None` when the crowd ignores the agent.
    pub agent_strength: Option<f64>,
    /// The horizontal box whose edges repel the pedestrians (eq. (5)), if any.
    pub walls: Option<(Vector2<f64>, Vector2<f64>)>,
    /// The pedestrians.
    pub pedestrians: Vec<Pedestrian<D>>,
    /// The time between the pedestrians' decisions, s (rounded to a whole number of steps, at
    /// least one): the model steps once per period with that time step and the pedestrians
    /// walk straight between its states (CrowdNav's humans decide every 0.25 s). `None`: every
    /// step.
    pub decision_period: Option<f64>,
}

impl<const D: usize> Crowd<D> {
    /// The obstacle name of pedestrian `i`: `crowd[i]`.
    pub fn name(i: usize) -> String {
        format!("crowd[{i}]")
    }

    /// Fresh tracks holding the initial states, the pedestrians' obstacles (named
    /// [`Crowd::name`], valid over `[0, t_end]`) and the driver that extends the tracks by one
    /// step of `dt` per call.
    pub fn build(
        &self,
        dt: f64,
        t_end: f64,
    ) -> Result<(Vec<(String, Obstacle<D>)>, CrowdDriver<D>), GeometryError> {
        let mut obstacles = Vec::with_capacity(self.pedestrians.len());
        let mut tracks = Vec::with_capacity(self.pedestrians.len());
        let mut states = Vec::with_capacity(self.pedestrians.len());
        for (i, p) in self.pedestrians.iter().enumerate() {
            let heading = p.initial_heading();
            let track = Arc::new(RwLock::new(PedestrianTrack::new(dt, p.position, heading)));
            let motion = PedestrianMotion {
                track: track.clone(),
                semi_axes: p.semi_axes,
                height: p.height,
            };
            obstacles.push((
                Self::name(i),
                Obstacle::with_motion(Arc::new(motion), t_end)?,
            ));
            tracks.push(track);
            states.push(PedestrianState {
                position: p.position,
                velocity: p.velocity,
                heading,
                goal: 0,
                stopped: false,
            });
        }
        let model = SocialForce {
            params: self.params,
            pedestrians: self
                .pedestrians
                .iter()
                .map(|p| PedestrianGoals {
                    goals: p.goals.clone(),
                    desired_speed: p.desired_speed,
                })
                .collect(),
            on_arrival: self.on_arrival,
            agent_strength: self.agent_strength,
            walls: self.walls,
        };
        let decision_steps = self
            .decision_period
            .map_or(1, |p| ((p / dt).round() as usize).max(1));
        Ok((
            obstacles,
            CrowdDriver {
                from: states.iter().map(|s| s.position).collect(),
                model,
                states,
                tracks,
                dt,
                decision_steps,
                scratch: Default::default(),
            },
        ))
    }
}

/// The [`Driver`] of a crowd: one semi-implicit Euler step of the social force model per run
/// step, from the states at `t` and the agent's state at `t`; the new states are appended to
/// the pedestrians' tracks, which defines their motions over `[t, t + dt]`.
#[derive(Debug)]
pub struct CrowdDriver<const D: usize> {
    model: SocialForce,
    states: Vec<PedestrianState>,
    tracks: Vec<Arc<RwLock<PedestrianTrack>>>,
    dt: f64,
    /// Steps per decision (1: the model steps every step).
    decision_steps: usize,
    /// The positions at the last decision (the states are those of the next one).
    from: Vec<Vector2<f64>>,
    scratch: social_force::StepScratch,
}

impl<const D: usize> CrowdDriver<D> {
    /// The pedestrians' states at the last knot of their tracks (with a decision period, at
    /// the end of the current period).
    pub fn states(&self) -> &[PedestrianState] {
        &self.states
    }

    /// The number of steps computed so far.
    pub fn steps(&self) -> usize {
        self.tracks.first().map_or(0, |t| {
            t.read().unwrap_or_else(|e| e.into_inner()).points().len() - 1
        })
    }
}

impl<const D: usize> Driver<D> for CrowdDriver<D> {
    fn kind(&self) -> &'static str {
        "crowd"
    }

    /// Steps the model once, unless `[t, t + dt]` is already defined (a second call for the
    /// same step changes nothing). The world's dt is the track's: `dt` is not used. With a
    /// decision period of `m` steps, the model steps by `m·dt` at the steps `k ≡ 0 (mod m)` and
    /// each step appends the point `j/m` of the way (`j = 1 … m`) from the positions at the
    /// decision to the model's next positions, with the next heading.
    fn advance(&mut self, t: f64, _dt: f64, agent: &AgentState<D>) {
        let k = (t / self.dt).round() as usize;
        if self.steps() > k {
            return;
        }
        let m = self.decision_steps;
        if k.is_multiple_of(m) {
            let seen = AgentSeen {
                position: Vector2::new(agent.position[0], agent.position[1]),
                velocity: Vector2::new(agent.velocity[0], agent.velocity[1]),
            };
            self.from.clear();
            self.from.extend(self.states.iter().map(|s| s.position));
            self.model.step_with(
                &mut self.states,
                self.dt * m as f64,
                Some(&seen),
                &mut self.scratch,
            );
        }
        let j = k % m + 1;
        for ((track, st), from) in self.tracks.iter().zip(&self.states).zip(&self.from) {
            let position = if j == m {
                st.position
            } else {
                from + (st.position - from) * (j as f64 / m as f64)
            };
            track
                .write()
                .unwrap_or_else(|e| e.into_inner())
                .push(position, st.heading);
        }
    }
}
