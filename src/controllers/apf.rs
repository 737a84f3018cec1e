//! Artificial potential fields (Khatib 1986, "Real-time obstacle avoidance for manipulators and
//! mobile robots", IJRR 5(1)) with the velocity-dependent repulsion of Ge & Cui (2002,
//! "Dynamic motion planning for mobile robots using potential field method", Auton. Robots 13).
//!
//! The input is the force (per unit mass) `u = F_att + Σ_k F_rep,k`, bounded by `F_max` (below):
//!
//! - attraction, Ge & Cui's `U_att = α_p ‖Pf − P‖² + α_v ‖V_f − V‖²` with `V_f = 0` (a static
//!   goal), i.e. the PD law `F_att = −kp (P − Pf) − kv V` (`kp = 2α_p`, `kv = 2α_v`; Khatib's
//!   attractive potential with damping);
//! - repulsion of obstacle k, with `ρ_s` its distance to the agent (the analytic closest point,
//!   minus the agent's radius), `n` the unit vector from the agent to that point, `V_b` the
//!   point's velocity (translation, rotation and growth), `v_RO = (V − V_b)·n` the approach
//!   speed, `v⊥ = (V − V_b) − v_RO n`, and the braking distance `ρ_m = v_RO² / (2 a_max)`
//!   (Ge & Cui, eq. 12–15):
//!   - `U_rep = η (1/(ρ_s − ρ_m) − 1/ρ0)` when `v_RO > 0` and `ρ_s − ρ_m < ρ0`, else 0;
//!   - `F_rep = −η/(ρ_s − ρ_m)² (1 + v_RO/a_max) n + η v_RO/(ρ_s a_max (ρ_s − ρ_m)²) v⊥`
//!     (the gradient in position and in velocity; `F_rep2` treats the closest point as Ge &
//!     Cui's point obstacle);
//!   - where `ρ_s − ρ_m < 10⁻³ ρ0` (`ρ_s ≤ ρ_m`: the potential is undefined, a collision cannot
//!     be avoided by braking at `a_max`) the gap is floored at `10⁻³ ρ0`, only the normal term
//!     acts (a braking push along `−n`; the tangential term, which has no potential there,
//!     would accelerate `v⊥` without bound), and the step is counted in the diagnostic
//!     `undefined`.
//!
//! Walls: each face of the world's box is a half-space obstacle, with `ρ_s = n·(P − p₀) − r`
//! (its distance to the agent's ball), the unit vector to the closest point `−n` (`n` the
//! inward normal) and a velocity of 0; `ρ0` = the world's `d_i` (Khatib 1986 treats every
//! obstacle through its distance and its gradient).
//!
//! The force is bounded, `‖u‖ ≤ F_max` (saturated in its direction): Ge & Cui's robot
//! decelerates at most at `a_max` and Khatib's force is applied by bounded actuators. Without
//! a bound the law diverges: near `ρ_s = ρ_m` the repulsion grows as `(ρ_s − ρ_m)⁻²`, and its
//! tangential term `∝ v_RO v⊥` feeds the speed back into itself, so one step of a sampled loop
//! can throw the agent at 10⁹ m/s and the next ones further (crowd_corridor ended at 10¹⁶⁰ m).
//! `F_max` is the world's `ū` when it bounds the input, else `max_force`, else
//! [`FORCE_RATIO`] `= 10` times the largest `a_max`.
//!
//! Defaults: `kp = 4 s⁻²`, `kv = 4 s⁻¹` (the nominal law); `ρ0` = the obstacle's influence
//! distance `d_i` (the CAVF's, from the world); `η = η_scale · kp · ρ0³` with `η_scale = 1`
//! (the repulsion at `ρ_s = ρ0` equals the attraction at distance `ρ0` from the goal: the
//! papers give no value that carries across scales); `a_max = ū` when the world bounds the
//! input, else `kp · ρ0`.

use nalgebra::SVector;

use super::nominal::NominalParams;
use super::params::{ParameterError, require};
use super::{Environment, Face, finite};
use crate::control::saturate;
use crate::geometry::Obstacle;
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};

/// Parameters of the potential field (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ApfParams {
    /// Attractive (proportional) gain `kp = 2α_p > 0`, s⁻².
    pub kp: f64,
    /// Velocity gain `kv = 2α_v ≥ 0`, s⁻¹.
    pub kv: f64,
    /// `η = η_scale · kp · ρ0³`; `η_scale > 0`.
    pub eta_scale: f64,
    /// Influence distance `ρ0 > 0`, m; `None`: each obstacle's `d_i`.
    pub rho0: Option<f64>,
    /// Maximum deceleration `a_max > 0`, m/s²; `None`: `ū`, else `kp · ρ0`.
    pub a_max: Option<f64>,
    /// The bound `F_max > 0` of the force, m/s², when the world does not bound the input;
    /// `None`: [`FORCE_RATIO`] times the largest `a_max`.
    pub max_force: Option<f64>,
}

/// Without a bound from the world or `max_force`, the force is bounded by this multiple of the
/// largest `a_max` (module docs).
pub const FORCE_RATIO: f64 = 10.0;

impl Default for ApfParams {
    fn default() -> Self {
        let n = NominalParams::default();
        Self {
            kp: n.kp,
            kv: n.kv,
            eta_scale: 1.0,
            rho0: None,
            a_max: None,
            max_force: None,
        }
    }
}

impl ApfParams {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        NominalParams {
            kp: self.kp,
            kv: self.kv,
        }
        .validate()?;
        require(
            "eta_scale",
            self.eta_scale,
            self.eta_scale > 0.0,
            "a number > 0",
        )?;
        if let Some(r) = self.rho0 {
            require("rho0", r, r > 0.0, "a number > 0 or null")?;
        }
        if let Some(a) = self.a_max {
            require("a_max", a, a > 0.0, "a number > 0 or null")?;
        }
        if let Some(f) = self.max_force {
            require("max_force", f, f > 0.0, "a number > 0 or null")?;
        }
        Ok(())
    }
}

/// A numerical failure of the potential field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the potential-field force is not finite at t = {t}")]
pub struct ApfError {
    /// Time of the evaluation.
    pub t: f64,
}

/// The constants `ρ0`, `η`, `a_max` of one obstacle or wall.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Constants {
    rho0: f64,
    eta: f64,
    a_max: f64,
}

impl Constants {
    fn new(params: &ApfParams, rho0: f64, max_input: Option<f64>) -> Result<Self, ParameterError> {
        require("rho0", rho0, rho0 > 0.0, "a number > 0")?;
        Ok(Self {
            rho0,
            eta: params.eta_scale * params.kp * rho0.powi(3),
            a_max: params.a_max.or(max_input).unwrap_or(params.kp * rho0),
        })
    }

    /// The repulsion (Ge & Cui 2002, eq. 12–15; module docs) at distance `rho_s`, with `n`
    /// the unit vector to the closest point and `relative` the velocity relative to it; adds
    /// to `f`, and returns whether the potential is undefined there.
    fn repel<const D: usize>(
        &self,
        rho_s: f64,
        n: &SVector<f64, D>,
        relative: &SVector<f64, D>,
        f: &mut SVector<f64, D>,
    ) -> bool {
        let v_ro = relative.dot(n);
        if v_ro <= 0.0 {
            return false;
        }
        let rho_m = v_ro * v_ro / (2.0 * self.a_max);
        let mut gap = rho_s - rho_m;
        if gap >= self.rho0 {
            return false;
        }
        let floor = 1e-3 * self.rho0;
        let undefined = gap < floor;
        if undefined {
            gap = floor;
        }
        let g2 = gap * gap;
        *f -= n * (self.eta / g2 * (1.0 + v_ro / self.a_max));
        if !undefined {
            let perpendicular = relative - n * v_ro;
            *f += perpendicular * (self.eta * v_ro / (rho_s * self.a_max * g2));
        }
        undefined
    }
}

/// One obstacle with its constants.
#[derive(Clone, Debug, PartialEq)]
struct Source<const D: usize> {
    obstacle: Obstacle<D>,
    constants: Constants,
}

/// The potential-field controller (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Apf<const D: usize> {
    params: ApfParams,
    goal: SVector<f64, D>,
    sources: Vec<Source<D>>,
    walls: Vec<(Face<D>, Constants)>,
    radius: f64,
    max_input: Option<f64>,
}

impl<const D: usize> Apf<D> {
    /// The field for `env`.
    pub fn new(params: ApfParams, env: Environment<D>) -> Result<Self, ParameterError> {
        params.validate()?;
        let sources = env
            .obstacles
            .into_iter()
            .enumerate()
            .map(|(k, obstacle)| {
                let rho0 = params
                    .rho0
                    .unwrap_or_else(|| env.influence.get(k).copied().unwrap_or(1.0));
                Ok(Source {
                    obstacle,
                    constants: Constants::new(&params, rho0, env.max_input)?,
                })
            })
            .collect::<Result<Vec<_>, ParameterError>>()?;
        let walls = match env.domain {
            Some((d, d_i)) => {
                let c = Constants::new(&params, params.rho0.unwrap_or(d_i), env.max_input)?;
                d.faces().map(|f| (f, c)).collect()
            }
            None => Vec::new(),
        };
        let largest_a_max = sources
            .iter()
            .map(|s| s.constants.a_max)
            .chain(walls.iter().map(|(_, c)| c.a_max))
            .fold(params.a_max.unwrap_or(params.kp), f64::max);
        let max_input = env
            .max_input
            .or(params.max_force)
            .or(Some(FORCE_RATIO * largest_a_max));
        Ok(Self {
            params,
            goal: env.goal,
            sources,
            walls,
            radius: env.agent_radius,
            max_input,
        })
    }

    /// The total force at `(t, P, V)` (before the bound) and the number of obstacles and walls
    /// whose potential is undefined.
    pub fn force(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> (SVector<f64, D>, usize) {
        let mut f = -(position - self.goal) * self.params.kp - velocity * self.params.kv;
        let mut undefined = 0;
        for s in self.sources.iter().filter(|s| s.obstacle.present(t)) {
            let st = s.obstacle.at(t);
            let proj = st.project(position);
            let rho_s = proj.signed_distance - self.radius;
            let relative = velocity - st.boundary_velocity(&proj.point);
            if s.constants.repel(rho_s, &-proj.normal, &relative, &mut f) {
                undefined += 1;
            }
        }
        for (face, c) in &self.walls {
            let rho_s = face.distance(position) - self.radius;
            if c.repel(rho_s, &-face.normal, velocity, &mut f) {
                undefined += 1;
            }
        }
        (f, undefined)
    }
}

impl<const D: usize> Controller<D> for Apf<D> {
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        let (f, undefined) = self.force(t, position, velocity);
        if !finite(&f) {
            return Err(ApfError { t }.into());
        }
        let (u, saturated) = saturate(f, self.max_input);
        let mut diagnostics = Diagnostics::new();
        diagnostics.push("undefined", undefined as f64);
        Ok(ControlOutput {
            u,
            saturated,
            diagnostics,
        })
    }
}

impl super::ControllerConfig for ApfParams {
    fn validate(&self) -> Result<(), ParameterError> {
        ApfParams::validate(self)
    }

    fn build<const D: usize>(
        &self,
        env: Environment<D>,
    ) -> Option<Result<super::BoxedController<D>, ParameterError>> {
        Some(Apf::new(*self, env).map(|c| Box::new(c) as super::BoxedController<D>))
    }
}
