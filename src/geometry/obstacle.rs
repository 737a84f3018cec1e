//! The obstacle: an ellipse (2D) or ellipsoid (3D) whose center, orientation and semi-axes
//! follow a [`Motion`] model, valid over the time span `[0, t_end]`.
//!
//! The default model is [`Constant`] (the paper's): `c(t) = c0 + v t`, `Q(t) = exp(Ω t)·Q0`,
//! `s(t) = s0 + ṡ t` (docs/obstacles.md). [`Obstacle::at`] gives the [`ObstacleState`] at a
//! time t, which answers the geometric queries in the world frame.

use std::sync::Arc;

use nalgebra::{SMatrix, SVector};

use super::boundary_velocity::boundary_velocity;
use super::closest_point::{ClosestPointRoutine, Halley};
use super::error::GeometryError;
use super::motion::{Constant, Motion};
use super::projection::Projection;

/// A moving, rotating, deforming ellipse/ellipsoid, valid over the time span `[0, t_end]`.
#[derive(Clone, Debug)]
pub struct Obstacle<const D: usize> {
    /// How the obstacle moves (shared: clones of an obstacle follow the same motion).
    pub motion: Arc<dyn Motion<D>>,
    /// End of the time span over which the semi-axes are checked to be positive.
    pub t_end: f64,
}

impl<const D: usize> PartialEq for Obstacle<D> {
    /// Two obstacles are equal when they share one motion, or when both move by equal models
    /// of the same kind ([`Motion::same_as`]), over the same time span.
    fn eq(&self, other: &Self) -> bool {
        self.t_end == other.t_end
            && (Arc::ptr_eq(&self.motion, &other.motion)
                || self.motion.same_as(other.motion.as_ref()))
    }
}

impl<const D: usize> Obstacle<D> {
    /// Builds an obstacle of the [`Constant`] model and checks that every parameter is finite
    /// and every semi-axis `s0 + ṡ t` is positive over `[0, t_end]`.
    pub fn new(
        center: SVector<f64, D>,
        velocity: SVector<f64, D>,
        orientation: SMatrix<f64, D, D>,
        angular_velocity: SMatrix<f64, D, D>,
        semi_axes: SVector<f64, D>,
        semi_axes_rate: SVector<f64, D>,
        t_end: f64,
    ) -> Result<Self, GeometryError> {
        let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
        for (what, ok) in [
            ("center", finite(center.as_slice())),
            ("velocity", finite(velocity.as_slice())),
            ("orientation", finite(orientation.as_slice())),
            ("angular velocity", finite(angular_velocity.as_slice())),
            ("semi-axes", finite(semi_axes.as_slice())),
            ("semi-axes rate", finite(semi_axes_rate.as_slice())),
        ] {
            if !ok {
                return Err(GeometryError::NonFinite { what });
            }
        }
        Self::with_motion(
            Arc::new(Constant {
                center,
                velocity,
                orientation,
                angular_velocity,
                semi_axes,
                semi_axes_rate,
            }),
            t_end,
        )
    }

    /// An obstacle following `motion`, after checking that every semi-axis stays positive over
    /// `[0, t_end]` ([`Motion::lowest_semi_axis`]).
    pub fn with_motion(motion: Arc<dyn Motion<D>>, t_end: f64) -> Result<Self, GeometryError> {
        if !(t_end.is_finite() && t_end >= 0.0) {
            return Err(GeometryError::BadTimeSpan(t_end));
        }
        let low = motion.lowest_semi_axis(t_end);
        if !(low.value > 0.0) {
            return Err(GeometryError::NonPositiveSemiAxis {
                axis: low.axis,
                t_end,
                time: low.time,
                value: low.value,
            });
        }
        Ok(Self { motion, t_end })
    }

    /// A static obstacle with the given center, orientation and semi-axes.
    pub fn fixed(
        center: SVector<f64, D>,
        orientation: SMatrix<f64, D, D>,
        semi_axes: SVector<f64, D>,
    ) -> Result<Self, GeometryError> {
        Self::new(
            center,
            SVector::zeros(),
            orientation,
            SMatrix::zeros(),
            semi_axes,
            SVector::zeros(),
            0.0,
        )
    }

    /// The parameters of the motion when it is the [`Constant`] model.
    pub fn constant(&self) -> Option<&Constant<D>> {
        self.motion.as_any().downcast_ref::<Constant<D>>()
    }

    /// Whether the obstacle never moves, turns or deforms.
    pub fn is_static(&self) -> bool {
        self.motion.is_static()
    }

    /// A rigorous upper bound of the speed of every boundary point over `[t0, t1]`
    /// ([`Motion::speed_bound`]).
    ///
    /// It bounds `|∂h_E(t)(n)/∂t|` for every unit `n`, where `h_E(n) = n·c + ‖S Qᵀ n‖` is the
    /// support function, hence the rate of change of the signed distance from any fixed point to
    /// the obstacle (docs/certificate.md, "The Lipschitz bound").
    pub fn speed_bound(&self, t0: f64, t1: f64) -> f64 {
        self.motion.speed_bound(t0, t1)
    }

    /// Whether the obstacle exists at time `t` ([`Motion::presence`]): an absent obstacle is
    /// ignored by the controllers, the oracle, the certificate and the backends.
    pub fn present(&self, t: f64) -> bool {
        self.motion
            .presence()
            .is_none_or(|(from, until)| from <= t && t <= until)
    }

    /// The part of `[t0, t1]` over which the obstacle exists (`None`: absent throughout).
    pub fn present_within(&self, t0: f64, t1: f64) -> Option<(f64, f64)> {
        super::motion::presence::present_within(self.motion.presence(), t0, t1)
    }

    /// The state of the obstacle at time `t`: `c(t)`, `Q(t)`, `s(t)` and their rates.
    pub fn at(&self, t: f64) -> ObstacleState<D> {
        self.motion.state(t)
    }
}

/// An obstacle frozen at one time t: pose, semi-axes and their rates of change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleState<const D: usize> {
    /// Center `c(t)`.
    pub center: SVector<f64, D>,
    /// Body-to-world rotation `Q(t)`.
    pub rotation: SMatrix<f64, D, D>,
    /// Semi-axes `s(t)` along the body axes.
    pub semi_axes: SVector<f64, D>,
    /// Velocity of the center `v`.
    pub velocity: SVector<f64, D>,
    /// Skew-symmetric angular velocity `Ω` (world frame).
    pub angular_velocity: SMatrix<f64, D, D>,
    /// Rate of change `ṡ` of the semi-axes.
    pub semi_axes_rate: SVector<f64, D>,
}

impl<const D: usize> ObstacleState<D> {
    /// A static state (no motion, no deformation).
    pub fn fixed(
        center: SVector<f64, D>,
        rotation: SMatrix<f64, D, D>,
        semi_axes: SVector<f64, D>,
    ) -> Self {
        Self {
            center,
            rotation,
            semi_axes,
            velocity: SVector::zeros(),
            angular_velocity: SMatrix::zeros(),
            semi_axes_rate: SVector::zeros(),
        }
    }

    /// World point to body coordinates: `Qᵀ (P − c)`.
    pub fn to_local(&self, p: &SVector<f64, D>) -> SVector<f64, D> {
        self.rotation.tr_mul(&(p - self.center))
    }

    /// Body coordinates to world point: `c + Q y`.
    pub fn to_world(&self, y: &SVector<f64, D>) -> SVector<f64, D> {
        self.center + self.rotation * y
    }

    /// The closest boundary point, signed distance and outward normal in the world frame,
    /// with the default (fast) routine.
    pub fn project(&self, p: &SVector<f64, D>) -> Projection<D> {
        self.project_with(&Halley, p)
    }

    /// As [`ObstacleState::project`], with a chosen closest-point routine.
    pub fn project_with<R: ClosestPointRoutine>(
        &self,
        routine: &R,
        p: &SVector<f64, D>,
    ) -> Projection<D> {
        let local = routine.project(&self.semi_axes, &self.to_local(p));
        Projection {
            point: self.to_world(&local.point),
            signed_distance: local.signed_distance,
            normal: self.rotation * local.normal,
        }
    }

    /// Whether `p` lies inside or on the boundary: `Σ (y_i / s_i)² ≤ 1` in body coordinates.
    pub fn contains(&self, p: &SVector<f64, D>) -> bool {
        let y = self.to_local(p);
        y.component_div(&self.semi_axes).norm_squared() <= 1.0
    }

    /// The velocity `V_b` of the boundary point `pb` (world frame), see
    /// [`boundary_velocity`].
    pub fn boundary_velocity(&self, pb: &SVector<f64, D>) -> SVector<f64, D> {
        boundary_velocity(self, pb)
    }

    /// The boundary point with body-frame direction parameters: `c + Q (s ∘ u)` for a unit
    /// vector `u` of the unit sphere (the paper's `P^b(t; u, v)`).
    pub fn boundary_point(&self, unit: &SVector<f64, D>) -> SVector<f64, D> {
        self.to_world(&self.semi_axes.component_mul(unit))
    }
}
