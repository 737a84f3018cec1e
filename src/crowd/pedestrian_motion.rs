//! The motion of one pedestrian: the piecewise-linear path through its states at the steps.
//!
//! The crowd's driver appends the state `(x_k, θ_k)` of step k (time `t_k = k·dt`) to a
//! [`PedestrianTrack`] shared with every clone of the pedestrian's obstacle. On
//! `[t_k, t_{k+1}]` the center moves on the segment `c(t) = x_k + λ (x_{k+1} − x_k)` and the
//! heading turns linearly, `θ(t) = θ_k + λ Δθ_k`, with `λ = (t − t_k)/(t_{k+1} − t_k)` and
//! `Δθ_k` the wrapped heading difference (`|Δθ_k| ≤ π`). The rates are constant on the segment: `ċ = Δx_k/dt`,
//! `ω = Δθ_k/dt`, `ṡ = 0` (the size is constant). So the speed of every boundary point on the
//! segment is at most `‖Δx_k‖/dt + |Δθ_k|/dt · max_j s_j` (the [`Motion::speed_bound`]).
//!
//! At a knot `t_k` the state is the start of segment k (the rates of the step that begins
//! there). After the last known state the last segment's rates hold (a straight line at
//! constant turn rate); before any segment is known the pedestrian holds its initial pose with
//! zero rates. A run only asks for times the driver has defined (docs/crowds.md).
//!
//! In 3D the pedestrian is an ellipsoid whose center moves in the horizontal plane at a fixed
//! height and which turns about the vertical axis.

use std::any::Any;
use std::sync::{Arc, RwLock};

use nalgebra::{SMatrix, SVector, Vector2};

use crate::geometry::motion::{Motion, RoundingScale, SemiAxisLow, round_up};
use crate::geometry::obstacle::ObstacleState;

/// The states of one pedestrian at the steps `t_k = k·dt`, k = 0, 1, … (positions and unwrapped
/// headings).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PedestrianTrack {
    /// The step `dt`, s.
    pub dt: f64,
    /// `(x_k, θ_k)` for k = 0, 1, …
    points: Vec<(Vector2<f64>, f64)>,
    /// `θ_k.sin_cos()`, kept so that a pose at a knot costs no trigonometry.
    turns: Vec<(f64, f64)>,
}

impl PedestrianTrack {
    /// A track starting at `(x0, θ0)` with knots every `dt`.
    pub fn new(dt: f64, x0: Vector2<f64>, theta0: f64) -> Self {
        let mut t = Self {
            dt,
            points: Vec::new(),
            turns: Vec::new(),
        };
        t.push(x0, theta0);
        t
    }

    /// Appends the state of the next knot.
    pub fn push(&mut self, x: Vector2<f64>, theta: f64) {
        self.points.push((x, theta));
        self.turns.push(theta.sin_cos());
    }

    /// `(x_k, θ_k)` for k = 0, 1, …
    pub fn points(&self) -> &[(Vector2<f64>, f64)] {
        &self.points
    }

    /// The knot `t_k = k·dt`, computed as the run loop computes its times.
    fn knot(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// The segment holding `t` and `λ` on it; segments `0..m` with `m = points.len() − 1 ≥ 1`.
    /// At a knot, the segment that starts there; beyond the ends, the first or last segment.
    fn locate(&self, t: f64) -> (usize, f64) {
        let m = self.points.len() - 1;
        // ⌊t/dt⌋ (a cast truncates, which is the floor of a positive number), then corrected
        // by at most a step or two: the first test is outside the loops, which the compiler
        // would otherwise vectorise at a cost of hundreds of instructions per call.
        let guess = t / self.dt;
        let mut k = if guess > 0.0 {
            (guess as usize).min(m - 1)
        } else {
            0
        };
        if k > 0 && t < self.knot(k) {
            k -= 1;
            while k > 0 && t < self.knot(k) {
                k -= 1;
            }
        } else if k + 1 < m && t >= self.knot(k + 1) {
            k += 1;
            while k + 1 < m && t >= self.knot(k + 1) {
                k += 1;
            }
        }
        let (a, b) = (self.knot(k), self.knot(k + 1));
        (k, (t - a) / (b - a))
    }

    /// The segment holding `t` from the left (a knot belongs to the segment that ends there).
    fn locate_left(&self, t: f64) -> usize {
        let (mut k, _) = self.locate(t);
        if k > 0 && t <= self.knot(k) {
            k -= 1;
            while k > 0 && t <= self.knot(k) {
                k -= 1;
            }
        }
        k
    }

    /// Center, `(sin θ, cos θ)`, center velocity and turn rate of segment `k` at `λ`.
    fn on_segment(&self, k: usize, lambda: f64) -> (Vector2<f64>, (f64, f64), Vector2<f64>, f64) {
        let (x0, th0) = self.points[k];
        let (x1, th1) = self.points[k + 1];
        let h = self.knot(k + 1) - self.knot(k);
        let (x, turn) = if lambda == 1.0 {
            (x1, self.turns[k + 1])
        } else if lambda == 0.0 {
            (x0, self.turns[k])
        } else {
            (
                x0 + (x1 - x0) * lambda,
                (th0 + (th1 - th0) * lambda).sin_cos(),
            )
        };
        (x, turn, (x1 - x0) / h, (th1 - th0) / h)
    }

    /// `‖Δx_k‖/h + |Δθ_k|/h · s_max` of segment `k`.
    fn segment_speed(&self, k: usize, s_max: f64) -> f64 {
        let (x0, th0) = self.points[k];
        let (x1, th1) = self.points[k + 1];
        let h = self.knot(k + 1) - self.knot(k);
        (x1 - x0).norm() / h + (th1 - th0).abs() / h * s_max
    }
}

/// A pedestrian's [`Motion`]: its shared [`PedestrianTrack`], its constant semi-axes (along,
/// across its heading; in 3D, then vertical) and, in 3D, the height of its center.
#[derive(Debug)]
pub struct PedestrianMotion<const D: usize> {
    /// The states the driver has computed so far.
    pub track: Arc<RwLock<PedestrianTrack>>,
    /// The semi-axes (constant).
    pub semi_axes: SVector<f64, D>,
    /// The height (z) of the center in 3D (unused in 2D).
    pub height: f64,
}

impl<const D: usize> PedestrianMotion<D> {
    fn read(&self) -> std::sync::RwLockReadGuard<'_, PedestrianTrack> {
        // A poisoned lock only means a panic elsewhere; the track itself stays consistent.
        self.track.read().unwrap_or_else(|e| e.into_inner())
    }

    fn embed(
        &self,
        x: Vector2<f64>,
        (s, c): (f64, f64),
        v: Vector2<f64>,
        omega: f64,
    ) -> ObstacleState<D> {
        let mut center = SVector::<f64, D>::zeros();
        let mut velocity = SVector::<f64, D>::zeros();
        center[0] = x.x;
        center[1] = x.y;
        velocity[0] = v.x;
        velocity[1] = v.y;
        if D == 3 {
            center[2] = self.height;
        }
        let mut rotation = SMatrix::<f64, D, D>::identity();
        rotation[(0, 0)] = c;
        rotation[(0, 1)] = -s;
        rotation[(1, 0)] = s;
        rotation[(1, 1)] = c;
        let mut angular_velocity = SMatrix::<f64, D, D>::zeros();
        angular_velocity[(0, 1)] = -omega;
        angular_velocity[(1, 0)] = omega;
        ObstacleState {
            center,
            rotation,
            semi_axes: self.semi_axes,
            velocity,
            angular_velocity,
            semi_axes_rate: SVector::zeros(),
        }
    }
}

impl<const D: usize> Motion<D> for PedestrianMotion<D> {
    fn kind(&self) -> &'static str {
        "crowd"
    }

    fn state(&self, t: f64) -> ObstacleState<D> {
        let track = self.read();
        if track.points.len() < 2 {
            let x = track.points.first().map_or(Vector2::zeros(), |p| p.0);
            let turn = track.turns.first().copied().unwrap_or((0.0, 1.0));
            return self.embed(x, turn, Vector2::zeros(), 0.0);
        }
        let (k, lambda) = track.locate(t);
        let (x, th, v, w) = track.on_segment(k, lambda);
        self.embed(x, th, v, w)
    }

    /// The largest [`PedestrianTrack`] segment bound over the segments that `[t0, t1]` meets,
    /// rounded up; infinite for an interval that reaches past the last known state (the driver
    /// has not defined the motion there yet, so no bound holds and the certificate cannot clear
    /// it).
    fn speed_bound(&self, t0: f64, t1: f64) -> f64 {
        let track = self.read();
        let last = track.points.len().saturating_sub(1);
        if t0.max(t1) > track.knot(last) {
            return f64::INFINITY;
        }
        if track.points.len() < 2 {
            return 0.0;
        }
        let s_max = self.semi_axes.max();
        let (k0, _) = track.locate(t0.min(t1));
        let k1 = track.locate_left(t0.max(t1)).max(k0);
        let mut bound = 0.0f64;
        for k in k0..=k1 {
            bound = bound.max(track.segment_speed(k, s_max));
        }
        round_up(round_up(bound))
    }

    fn lowest_semi_axis(&self, _t_end: f64) -> SemiAxisLow {
        let (axis, value) = self.semi_axes.iter().copied().enumerate().fold(
            (0, f64::INFINITY),
            |(a, m), (k, s)| if s < m { (k, s) } else { (a, m) },
        );
        SemiAxisLow {
            axis,
            time: 0.0,
            value,
        }
    }

    /// The magnitudes of the two states of the segment, the semi-axes and the height; the
    /// angle `|θ_k| + (1 + |λ|)|Δθ_k|`.
    fn rounding_scale(&self, t: f64) -> RoundingScale {
        let track = self.read();
        let s_max = self.semi_axes.abs().max() + self.height.abs();
        if track.points.len() < 2 {
            let (x, th) = track
                .points
                .first()
                .copied()
                .unwrap_or((Vector2::zeros(), 0.0));
            return RoundingScale {
                magnitude: x.norm() + s_max,
                angle: th.abs(),
            };
        }
        let (k, lambda) = track.locate(t);
        let (x0, th0) = track.points[k];
        let (x1, th1) = track.points[k + 1];
        let spread = 1.0 + lambda.abs();
        RoundingScale {
            magnitude: x0.norm() + x1.norm() + spread * (x1 - x0).norm() + s_max,
            angle: th0.abs() + spread * (th1 - th0).abs(),
        }
    }

    fn is_deforming(&self) -> bool {
        false
    }

    fn as_any(&self) -> &dyn Any {
        self as &dyn Any
    }

    fn same_as(&self, _other: &dyn Motion<D>) -> bool {
        false
    }
}
