//! Optimal reciprocal collision avoidance, ORCA (van den Berg, Guy, Lin & Manocha 2011,
//! "Reciprocal n-body collision avoidance", Robotics Research, STAR 70), through the `dodgy_2d`
//! crate (a port of the authors' RVO2 library), tracked by the double integrator. 2D only.
//!
//! At each evaluation `(t, P, V)`:
//!
//! - the preferred velocity is the nominal law's, turned by a small fixed angle `δ`:
//!   `v_pref = −k_f R(δ) (P − Pf)`, capped at `max_speed` when it is set (with `k_f = kp/kv`
//!   of the nominal law and `δ = 0`, ORCA with no obstacle in range is the nominal law). The
//!   angle breaks exact symmetries, as RVO2's examples perturb the preferred velocity: heading
//!   straight at a disc's centre, or at an obstacle coming head-on, ORCA's half-plane is normal
//!   to the preferred velocity and the agent would only slow down or back away, never step
//!   aside. `δ` is fixed instead of random so that runs repeat bit for bit; `δ = 0.01 rad`
//!   costs `1 − cos δ = 5·10⁻⁵` of the speed toward the goal;
//! - each obstacle enters as a disc that bounds its ellipse at time t: centred at the ellipse's
//!   centre `c(t)`, of radius its largest semi-axis `max_i s_i(t)`, moving at the centre's
//!   velocity `ċ(t)` (the agent's radius `r` is ORCA's own agent radius, so the disc is inflated
//!   by it). The obstacles do not react: each is a non-reciprocating agent (responsibility 0),
//!   so the agent takes the whole avoidance (responsibility 1, the paper's "ORCA with
//!   responsibility 1", i.e. plain velocity obstacles truncated at the time horizon `τ`). A
//!   disc ignores the ellipse's rotation (a disc has none to see) and its growth over `τ`;
//! - the world's box domain is one closed polygon whose inside is free (vertices clockwise),
//!   with the obstacle margin `r`: its four edges give rigid half-planes over the horizon
//!   `τ_walls` (RVO2's static obstacles);
//! - ORCA's linear program picks the velocity `v_orca` nearest `v_pref` with
//!   `‖v_orca‖ ≤ v_max` outside every velocity obstacle (`v_max` = `max_speed`, else
//!   `‖v_pref‖`); when infeasible, RVO2's fallback minimises the largest penetration of the
//!   discs' half-planes, keeping the walls' ones;
//! - the double integrator tracks it: `u = k_v (v_orca − V)`, saturated to `‖u‖ ≤ ū` when the
//!   world bounds the input.
//!
//! The bounding disc is conservative: it contains the ellipse, so a velocity outside the
//! disc's velocity obstacle is outside the ellipse's. It costs clearance on elongated ellipses
//! (the disc of semi-axes `a ≥ b` has `a/b` times the ellipse's area), and when the start or the
//! goal lies inside a disc but outside its ellipse ORCA pushes the agent out of the disc (the
//! diagnostic `inside_discs` counts those discs). The time step `time_step` is RVO2's
//! simulation step: only used when the agent is already inside a disc, to leave it within one
//! step.
//!
//! Precision: `dodgy_2d` computes in `f32` (its only float type, glam's `Vec2`). The positions
//! are given relative to the agent (computed in `f64`, then rounded), so the rounding is
//! relative to the distances at play, not to the world's coordinates; `v_orca` is then exact to
//! about `6·10⁻⁸ ‖v_orca‖`. Every operation is deterministic (no randomness reaches the result:
//! RVO2's random direction, drawn when the agent is inside a disc with a relative velocity
//! exactly at the cut-off centre, is replaced by a fixed shift of that disc's velocity).
//!
//! Defaults: `k_f = 1 s⁻¹`, `k_v = 4 s⁻¹` (the nominal law `kp = 4 s⁻²`, `kv = 4 s⁻¹` written
//! as `kv (v_pref − V)`), `τ = τ_walls = 2 s`, no speed cap, `δ = 0.01 rad`,
//! `time_step = 0.01 s` (the world file's default `dt`).

use std::borrow::Cow;

use dodgy_2d::{Agent, AvoidanceOptions, Obstacle as Polygon, Vec2};
use nalgebra::{SVector, Vector2};

use super::params::{ParameterError, require};
use super::{Domain, Environment, finite};
use crate::control::saturate;
use crate::geometry::Obstacle;
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};

/// Parameters of ORCA and its tracker (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrcaParams {
    /// Gain `k_f > 0` of the preferred velocity `v_pref = −k_f (P − Pf)`, s⁻¹.
    pub k_f: f64,
    /// Tracking gain `k_v > 0` of `u = k_v (v_orca − V)`, s⁻¹.
    pub k_v: f64,
    /// Time horizon `τ > 0` of the obstacles' velocity obstacles, s.
    pub time_horizon: f64,
    /// Time horizon `τ_walls > 0` of the walls' velocity obstacles, s.
    pub wall_time_horizon: f64,
    /// The largest speed `v_max > 0` of `v_pref` and `v_orca`, m/s; `None`: `‖v_pref‖`.
    pub max_speed: Option<f64>,
    /// The angle `δ` (|δ| < π/2) the preferred velocity is turned by, rad (breaks symmetries).
    pub perturbation: f64,
    /// RVO2's time step `> 0` (leaving a disc the agent is inside of), s.
    pub time_step: f64,
}

impl Default for OrcaParams {
    fn default() -> Self {
        Self {
            k_f: 1.0,
            k_v: 4.0,
            time_horizon: 2.0,
            wall_time_horizon: 2.0,
            max_speed: None,
            perturbation: 0.01,
            time_step: 0.01,
        }
    }
}

impl OrcaParams {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        require("k_f", self.k_f, self.k_f > 0.0, "a number > 0")?;
        require("k_v", self.k_v, self.k_v > 0.0, "a number > 0")?;
        require(
            "time_horizon",
            self.time_horizon,
            self.time_horizon > 0.0,
            "a number > 0",
        )?;
        require(
            "wall_time_horizon",
            self.wall_time_horizon,
            self.wall_time_horizon > 0.0,
            "a number > 0",
        )?;
        if let Some(v) = self.max_speed {
            require("max_speed", v, v > 0.0, "a number > 0 or null")?;
        }
        require(
            "perturbation",
            self.perturbation,
            self.perturbation.abs() < std::f64::consts::FRAC_PI_2,
            "an angle of magnitude < π/2",
        )?;
        require(
            "time_step",
            self.time_step,
            self.time_step > 0.0,
            "a number > 0",
        )
    }
}

/// A numerical failure of ORCA (a non-finite state or velocity).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the ORCA velocity is not finite at t = {t}")]
pub struct OrcaError {
    /// Time of the evaluation.
    pub t: f64,
}

/// The disc that bounds obstacle `o`'s ellipse at time t (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// Centre `c(t)`.
    pub center: Vector2<f64>,
    /// Radius `max_i s_i(t)`.
    pub radius: f64,
    /// Velocity `ċ(t)`.
    pub velocity: Vector2<f64>,
}

/// The bounding disc of a 2D obstacle at `t`.
pub fn bounding_disc<const D: usize>(o: &Obstacle<D>, t: f64) -> Disc {
    let s = o.at(t);
    Disc {
        center: planar(&s.center),
        radius: s.semi_axes.max(),
        velocity: planar(&s.velocity),
    }
}

/// The first two components (the controller is only built for `D = 2`).
fn planar<const D: usize>(v: &SVector<f64, D>) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

/// `dodgy_2d`'s `f32` vector of a nalgebra vector (rounded to nearest).
fn to_dodgy(v: &Vector2<f64>) -> Vec2 {
    Vec2::new(v.x as f32, v.y as f32)
}

/// The nalgebra vector of `dodgy_2d`'s `f32` vector (exact).
fn from_dodgy(v: Vec2) -> Vector2<f64> {
    Vector2::new(f64::from(v.x), f64::from(v.y))
}

/// ORCA tracked by the double integrator (module docs).
#[derive(Clone, Debug)]
pub struct Orca<const D: usize> {
    params: OrcaParams,
    goal: Vector2<f64>,
    obstacles: Vec<Obstacle<D>>,
    domain: Option<Domain<D>>,
    radius: f64,
    max_input: Option<f64>,
    /// `(sin δ, cos δ)`, by `libm` so that they are the same on every platform.
    turn: (f64, f64),
}

impl<const D: usize> Orca<D> {
    /// The controller for `env`; a [`ParameterError`] on `dimension` unless `D = 2`.
    pub fn new(params: OrcaParams, env: Environment<D>) -> Result<Self, ParameterError> {
        params.validate()?;
        require(
            "dimension",
            D as f64,
            D == 2,
            "a 2D world (ORCA, through dodgy_2d, is 2D only)",
        )?;
        Ok(Self {
            params,
            goal: planar(&env.goal),
            obstacles: env.obstacles,
            domain: env.domain.map(|(d, _)| d),
            radius: env.agent_radius,
            max_input: env.max_input,
            turn: (
                libm::sin(params.perturbation),
                libm::cos(params.perturbation),
            ),
        })
    }

    /// The preferred velocity `v_pref` at `P` (turned by `δ`, capped at `max_speed`).
    pub fn preferred_velocity(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let (sin, cos) = self.turn;
        let d = (self.goal - p) * self.params.k_f;
        let v = Vector2::new(cos * d.x - sin * d.y, sin * d.x + cos * d.y);
        match self.params.max_speed {
            Some(m) if v.norm() > m => v * (m / v.norm()),
            _ => v,
        }
    }

    /// ORCA's velocity at `(t, P, V)` and the number of bounding discs that contain `P`.
    pub fn orca_velocity(
        &self,
        t: f64,
        p: &Vector2<f64>,
        v: &Vector2<f64>,
    ) -> (Vector2<f64>, usize) {
        let v_pref = self.preferred_velocity(p);
        let max_speed = self.params.max_speed.unwrap_or_else(|| v_pref.norm());
        let agent = Agent {
            position: Vec2::ZERO,
            velocity: to_dodgy(v),
            radius: self.radius as f32,
            avoidance_responsibility: 1.0,
        };
        let time_step = self.params.time_step as f32;
        let mut inside = 0;
        let neighbours: Vec<Cow<'_, Agent>> = self
            .obstacles
            .iter()
            .filter(|o| o.present(t))
            .map(|o| {
                let d = bounding_disc(o, t);
                let relative = d.center - p;
                if relative.norm() <= d.radius + self.radius {
                    inside += 1;
                }
                Cow::Owned(self.disc_agent(&agent, &d, relative, time_step))
            })
            .collect();
        let walls: Vec<Cow<'_, Polygon>> = self
            .domain
            .iter()
            .map(|d| Cow::Owned(box_polygon(d, p)))
            .collect();
        let options = AvoidanceOptions {
            obstacle_margin: self.radius as f32,
            time_horizon: self.params.time_horizon as f32,
            obstacle_time_horizon: self.params.wall_time_horizon as f32,
        };
        let chosen = agent.compute_avoiding_velocity(
            &neighbours,
            &walls,
            to_dodgy(&v_pref),
            max_speed as f32,
            time_step,
            &options,
        );
        (from_dodgy(chosen), inside)
    }

    /// The non-reciprocating agent of disc `d` at `relative = c − P`. When the agent is inside
    /// the disc with a relative velocity exactly at RVO2's cut-off centre `relative/time_step`
    /// (where RVO2 would draw a random direction), the disc's velocity is shifted by a fixed
    /// amount along x, so that the result stays deterministic.
    fn disc_agent(&self, agent: &Agent, d: &Disc, relative: Vector2<f64>, time_step: f32) -> Agent {
        let position = to_dodgy(&relative);
        let mut velocity = to_dodgy(&d.velocity);
        let sum = agent.radius + d.radius as f32;
        if position.length_squared() <= sum * sum {
            let cutoff = position / time_step;
            let w = agent.velocity - velocity - cutoff;
            let recip = w.length_recip();
            if !(recip.is_finite() && recip > 0.0) {
                velocity.x += f32::EPSILON * (1.0 + cutoff.length());
            }
        }
        Agent {
            position,
            velocity,
            radius: d.radius as f32,
            avoidance_responsibility: 0.0,
        }
    }
}

/// The box `d` as a closed polygon with its inside free (clockwise), relative to `P`.
fn box_polygon<const D: usize>(d: &Domain<D>, p: &Vector2<f64>) -> Polygon {
    let (lo, hi) = (planar(&d.min) - p, planar(&d.max) - p);
    Polygon::Closed {
        vertices: vec![
            to_dodgy(&lo),
            to_dodgy(&Vector2::new(lo.x, hi.y)),
            to_dodgy(&hi),
            to_dodgy(&Vector2::new(hi.x, lo.y)),
        ],
    }
}

/// `v` as a `D`-vector (its first two components; `D = 2` for every built controller).
fn spatial<const D: usize>(v: &Vector2<f64>) -> SVector<f64, D> {
    SVector::from_fn(|i, _| if i < 2 { v[i] } else { 0.0 })
}

impl<const D: usize> Controller<D> for Orca<D> {
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        if !finite(position) || !finite(velocity) {
            return Err(OrcaError { t }.into());
        }
        let (p, v) = (planar(position), planar(velocity));
        let (v_orca, inside) = self.orca_velocity(t, &p, &v);
        let u = (v_orca - v) * self.params.k_v;
        if !finite(&u) {
            return Err(OrcaError { t }.into());
        }
        let (u, saturated) = saturate(spatial::<D>(&u), self.max_input);
        let mut diagnostics = Diagnostics::new();
        diagnostics.push("orca_speed", v_orca.norm());
        diagnostics.push("inside_discs", inside as f64);
        Ok(ControlOutput {
            u,
            saturated,
            diagnostics,
        })
    }

    /// ORCA's velocity with the agent at rest.
    fn velocity_field(&self, t: f64, position: &SVector<f64, D>) -> Option<SVector<f64, D>> {
        let (v, _) = self.orca_velocity(t, &planar(position), &Vector2::zeros());
        finite(&v).then(|| spatial::<D>(&v))
    }
}

impl super::ControllerConfig for OrcaParams {
    fn validate(&self) -> Result<(), ParameterError> {
        OrcaParams::validate(self)
    }

    fn build<const D: usize>(
        &self,
        env: Environment<D>,
    ) -> Option<Result<super::BoxedController<D>, ParameterError>> {
        Some(Orca::new(*self, env).map(|c| Box::new(c) as super::BoxedController<D>))
    }
}
