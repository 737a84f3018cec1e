//! The field `h_i(P, t)` of one obstacle (paper, eqs. h and hmov; `docs/field.md`, "One
//! obstacle"):
//!
//! `h_i = R_i ‖Pf−P‖^(−p) [γ ‖Pf−P‖ n̂ + (Pf−P)] + γ V_b⁺`, `V_b⁺ = V_b − min(0, V_b·n̂) n̂`,
//!
//! with `n̂` and `V_b` at the closest boundary point `P^c(P)` of the obstacle at time `t`, the
//! effective distance `d = signed_distance − r − R` (agent radius `r`, inflation `R`), `γ`, `β`
//! from [`Sigmoid`] and `R_i` from [`FieldRotation`] (plane of `Pf − Po(t)` and `n̂`).
//! Beyond the influence distance (`d ≥ d_i`) the term is exactly `h_f`.

use nalgebra::SVector;

use super::destination::Destination;
use super::error::FieldError;
use super::inflation::{inflation, tangential_inflation};
use super::params::{FieldParams, check_influence};
use super::rotation::FieldRotation;
use super::routine::ProjectionRoutine;
use super::sigmoid::Sigmoid;
use super::variant::FieldVariant;
use crate::geometry::{Obstacle, ObstacleState};

/// An obstacle with its own influence distance `d_i`, sigmoid constant `a_i` and rotation
/// constant `b_i`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleField<const D: usize> {
    /// The moving, deforming ellipse/ellipsoid.
    pub obstacle: Obstacle<D>,
    /// Influence distance `d_i > 0`.
    pub d_i: f64,
    /// Sigmoid constant `a_i > 0`.
    pub a_i: f64,
    /// Rotation constant `b_i ≥ 0`.
    pub b_i: f64,
}

/// Everything the field computed for one obstacle at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleTerm<const D: usize> {
    /// The obstacle's field `h_i` (equal to `h_f` when `in_influence` is false).
    pub h: SVector<f64, D>,
    /// Effective distance `d = signed_distance − r − R` used by `γ`, `β` and the weights.
    pub distance: f64,
    /// Signed distance from the agent's center to the obstacle (negative inside).
    pub signed_distance: f64,
    /// Inflation `R = V_r²/(2ū)` (0 without an input bound).
    pub inflation: f64,
    /// `γ` and `β`.
    pub sigmoid: Sigmoid,
    /// Rotation angle `α = (β/2)·∠(g, n̂)`.
    pub alpha: f64,
    /// Outward unit normal `n̂` at the closest boundary point.
    pub normal: SVector<f64, D>,
    /// Boundary velocity `V_b` at the closest boundary point.
    pub boundary_velocity: SVector<f64, D>,
    /// Whether `d < d_i` (otherwise `h_i = h_f` exactly).
    pub in_influence: bool,
}

impl<const D: usize> ObstacleField<D> {
    /// The obstacle with the scene's `d_i`, `a_i`, `b_i`.
    pub fn new(obstacle: Obstacle<D>, params: &FieldParams) -> Self {
        Self {
            obstacle,
            d_i: params.d_i,
            a_i: params.a_i,
            b_i: params.b_i,
        }
    }

    /// Overrides `d_i` and `a_i` (per-obstacle `d_i` / `a_i`, `docs/world-format.md`).
    pub fn with_influence(mut self, d_i: f64, a_i: f64) -> Self {
        self.d_i = d_i;
        self.a_i = a_i;
        self
    }

    /// Checks `d_i > 0`, `a_i > 0`, `b_i ≥ 0`, all finite.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_influence(self.d_i, self.a_i, self.b_i)
    }

    /// The term of this obstacle at time `t`, agent position `position` and velocity
    /// `velocity` (used by the inflation only), for the destination `dest` (computed at the same
    /// position), agent radius `agent_radius`, input bound `max_input` and closest-point
    /// routine `routine`: the paper's field.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn term(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
        dest: &Destination<D>,
        agent_radius: f64,
        max_input: Option<f64>,
        routine: ProjectionRoutine,
    ) -> ObstacleTerm<D> {
        self.term_with(
            t,
            position,
            velocity,
            dest,
            agent_radius,
            max_input,
            routine,
            &FieldVariant::PAPER,
        )
    }

    /// As [`ObstacleField::term`], with the authors' departures `variant` (the weights and
    /// `nan_inside` are the scene's; here: the inflation, the expansion velocity and the 3D
    /// rotation; `dest` carries the destination field chosen by the scene).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn term_with(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
        dest: &Destination<D>,
        agent_radius: f64,
        max_input: Option<f64>,
        routine: ProjectionRoutine,
        variant: &FieldVariant,
    ) -> ObstacleTerm<D> {
        let state = self.obstacle.at(t);
        self.term_at(
            &state,
            t,
            position,
            velocity,
            dest,
            agent_radius,
            max_input,
            routine,
            variant,
        )
    }

    /// As [`ObstacleField::term_with`], with the obstacle's state at `t` given (`state` must
    /// be `self.obstacle.at(t)`): several points at one instant share one state.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn term_at(
        &self,
        state: &ObstacleState<D>,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
        dest: &Destination<D>,
        agent_radius: f64,
        max_input: Option<f64>,
        routine: ProjectionRoutine,
        variant: &FieldVariant,
    ) -> ObstacleTerm<D> {
        let proj = routine.project(state, position);
        let n = proj.normal;
        let v_b = if variant.expansion_times_t {
            boundary_velocity_scaled_expansion(state, &proj.point, t)
        } else {
            state.boundary_velocity(&proj.point)
        };
        let inflation = if variant.tangential_inflation {
            tangential_inflation(
                velocity,
                &state.velocity,
                &(position - state.center),
                max_input,
            )
        } else {
            inflation(velocity, &v_b, &n, max_input)
        };
        let distance = proj.signed_distance - agent_radius - inflation;
        let sigmoid = Sigmoid::at(distance, self.d_i, self.a_i, self.b_i);
        // `!(d < d_i)` rather than `d >= d_i`: a NaN distance goes to the full formula and
        // surfaces as a NaN field, reported by the scene.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let beyond = !(distance < self.d_i);
        if beyond {
            return ObstacleTerm {
                h: dest.h_f,
                distance,
                signed_distance: proj.signed_distance,
                inflation,
                sigmoid,
                alpha: 0.0,
                normal: n,
                boundary_velocity: v_b,
                in_influence: false,
            };
        }
        let gamma = sigmoid.gamma;
        // ‖Pf−P‖^(−p) [γ ‖Pf−P‖ n̂ + (Pf−P)] = s^(1−p) (γ n̂ + ê).
        let inner = (n * gamma + dest.unit) * dest.scale;
        let g = dest.goal - state.center;
        let (rotated, alpha) = if D == 3 && variant.gamma_rotation_3d {
            // R = I + γ (R_½ − I), R_½ the rotation of ĝ onto the bisector of ĝ and n̂ (β = 1
            // gives the angle ∠(g, n̂)/2).
            let half = FieldRotation::new(&g, &n, 1.0);
            (inner + (half.apply(&inner) - inner) * gamma, half.alpha)
        } else {
            let rotation = FieldRotation::new(&g, &n, sigmoid.beta);
            (rotation.apply(&inner), rotation.alpha)
        };
        let mut v_plus = moving_boundary_term(&v_b, &n);
        if variant.goal_tangent_fade {
            let normal = n * v_plus.dot(&n);
            let fade = (dest.distance / self.d_i).min(1.0);
            v_plus = normal + (v_plus - normal) * fade;
        }
        let mut h = rotated + v_plus * gamma;
        if variant.escape_tangent {
            h += escape_tangent(&g, &n, &dest.unit) * (gamma * dest.scale);
        }
        ObstacleTerm {
            h,
            distance,
            signed_distance: proj.signed_distance,
            inflation,
            sigmoid,
            alpha,
            normal: n,
            boundary_velocity: v_b,
            in_influence: true,
        }
    }
}

/// The direction of the remedy `escape_tangent` without its factor `γ ‖Pf − P‖^(1−p)`:
/// `max(0, −ê·n̂) t̂`, with `t̂` the unit tangent (`t̂·n̂ = 0`) in the sense in which the paper's
/// rotation turns `ĝ` (obstacle center to goal) toward `n̂` (0 when that sense has no tangential
/// part, i.e. `n̂ = ±ĝ` in 3D with a plane undefined, or `ê·n̂ ≥ 0`).
#[inline]
pub fn escape_tangent<const D: usize>(
    g: &SVector<f64, D>,
    n: &SVector<f64, D>,
    e: &SVector<f64, D>,
) -> SVector<f64, D> {
    let behind = -e.dot(n);
    if !(behind > 0.0) {
        return SVector::zeros();
    }
    let sense = FieldRotation::new(g, n, 1.0);
    let dir = if sense.alpha < 0.0 { -sense.u } else { sense.u };
    let tangent = dir - n * dir.dot(n);
    let len = tangent.norm();
    if len > 0.0 {
        tangent * (behind / len)
    } else {
        SVector::zeros()
    }
}

/// The authors' boundary velocity: `V_b = v + ω × (P_b − c) + t·Q diag(ṡ/s) Qᵀ (P_b − c)`, the
/// expansion term of [`crate::geometry::boundary_velocity`] multiplied by `t` (their code gives
/// the rate of a semi-axis `s0 + ṡ t` as `ṡ t`).
#[inline]
pub fn boundary_velocity_scaled_expansion<const D: usize>(
    state: &ObstacleState<D>,
    pb: &SVector<f64, D>,
    t: f64,
) -> SVector<f64, D> {
    let r = pb - state.center;
    let local = state.rotation.tr_mul(&r);
    let expansion = state.rotation
        * local
            .component_mul(&state.semi_axes_rate)
            .component_div(&state.semi_axes);
    state.velocity + state.angular_velocity * r + expansion * t
}

/// `V_b⁺ = V_b − min(0, V_b·n̂) n̂`: the boundary velocity with its normal part kept only when
/// the boundary moves toward the agent (paper, section "Moving Obstacle").
#[inline]
pub fn moving_boundary_term<const D: usize>(
    v_b: &SVector<f64, D>,
    n: &SVector<f64, D>,
) -> SVector<f64, D> {
    let vn = v_b.dot(n);
    if vn < 0.0 { v_b - n * vn } else { *v_b }
}
