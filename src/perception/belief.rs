//! The estimate of one obstacle and the believed motion the controller sees
//! (docs/perception.md, "The filter" and "The believed obstacle").
//!
//! The estimate holds the filter's mean (center `ĉ`, velocity `v̂`, rotation `R̂`, angular
//! velocity `Ω̂`, semi-axes `ŝ`, their rates `ṡ̂`) at the time of its last update, with one
//! shared [`Cov`] per kind of coordinate. Predicted to a time `t` (`τ = t − t_u`):
//!
//! - `c(t) = ĉ + v̂ τ`, `ċ = v̂`;
//! - `Q(t) = exp(Ω̂ τ) R̂`, `Q̇ Qᵀ = Ω̂`;
//! - `s_j(t) = max(ŝ_j + ṡ̂_j τ, s_min) + k σ(τ)`, `ṡ_j = ṡ̂_j + k σ̇(τ)` (`ṡ̂_j` only where the
//!   floor `s_min` does not hold), with `σ = √(D P^c_pp(τ)) + √(P^s_pp(τ))`, the conservative
//!   standard deviations of the center (the square root of the trace of its position block) and
//!   of a semi-axis, and `σ̇` its exact derivative ([`sigma_and_rate`]).
//!
//! So the believed rates are the exact time derivatives of the believed pose, inflation
//! included, and the field's boundary velocity `V_b` (paper, eq. (4)) is that of the ellipse the
//! controller sees.

use std::any::Any;
use std::sync::{Arc, RwLock};

use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3};

use super::kalman::{Cov, sigma_and_rate};
use super::noise::GaussianStream;
use super::{Noise, PerceptionParams, ProcessNoise};
use crate::geometry::ObstacleState;
use crate::geometry::motion::{Motion, RoundingScale, SemiAxisLow, round_up};
use crate::geometry::orientation::exp_skew;

/// The smallest believed semi-axis before inflation, m (a measurement or an estimate may be
/// negative; the believed ellipse never is).
pub const SEMI_AXIS_FLOOR: f64 = 1.0e-9;

/// The number of rotation coordinates: 1 in 2D, 3 in 3D.
pub const fn rotation_dof(d: usize) -> usize {
    if d == 2 { 1 } else { 3 }
}

/// The coordinates `ω` of a skew-symmetric `Ω`: `[Ω₁₀]` in 2D, `(Ω₂₁, Ω₀₂, Ω₁₀)` in 3D.
pub fn vee<const D: usize>(omega: &SMatrix<f64, D, D>) -> [f64; 3] {
    if D == 2 {
        [omega[(1, 0)], 0.0, 0.0]
    } else {
        [omega[(2, 1)], omega[(0, 2)], omega[(1, 0)]]
    }
}

/// The skew-symmetric matrix of the coordinates `ω` ([`vee`]'s inverse).
pub fn hat<const D: usize>(w: &[f64; 3]) -> SMatrix<f64, D, D> {
    let mut m = SMatrix::<f64, D, D>::zeros();
    if D == 2 {
        m[(1, 0)] = w[0];
        m[(0, 1)] = -w[0];
    } else {
        m[(2, 1)] = w[0];
        m[(1, 2)] = -w[0];
        m[(0, 2)] = w[1];
        m[(2, 0)] = -w[1];
        m[(1, 0)] = w[2];
        m[(0, 1)] = -w[2];
    }
    m
}

/// The rotation vector of a rotation matrix: the angle in `(−π, π]` in 2D, `log(M)`'s axis
/// times angle in 3D (so `exp(hat(log(M))) = M`).
pub fn log_rotation<const D: usize>(m: &SMatrix<f64, D, D>) -> [f64; 3] {
    if D == 2 {
        [m[(1, 0)].atan2(m[(0, 0)]), 0.0, 0.0]
    } else {
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_column_slice(m.as_slice()));
        let w: Vector3<f64> = r.scaled_axis();
        [w[0], w[1], w[2]]
    }
}

/// One measurement of an obstacle's pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const D: usize> {
    /// When it was taken, s.
    pub time: f64,
    /// The measured center.
    pub center: SVector<f64, D>,
    /// The measured rotation.
    pub rotation: SMatrix<f64, D, D>,
    /// The measured semi-axes (may be negative for large noise).
    pub semi_axes: SVector<f64, D>,
}

impl<const D: usize> Measurement<D> {
    /// The true pose at `time` with noise from `stream`: each center coordinate and semi-axis
    /// plus `σ·n`, the rotation `exp(hat(σ_h n)) R` (in 2D, the angle plus `σ_h n`).
    pub fn of(truth: &ObstacleState<D>, time: f64, noise: &Noise, g: &mut GaussianStream) -> Self {
        let mut center = truth.center;
        for x in center.iter_mut() {
            *x += g.scaled(noise.center);
        }
        let mut w = [0.0; 3];
        for x in w.iter_mut().take(rotation_dof(D)) {
            *x = g.scaled(noise.heading);
        }
        let rotation = if w == [0.0; 3] {
            truth.rotation
        } else {
            exp_skew(&hat::<D>(&w)) * truth.rotation
        };
        let mut semi_axes = truth.semi_axes;
        for s in semi_axes.iter_mut() {
            *s += g.scaled(noise.semi_axes);
        }
        Self {
            time,
            center,
            rotation,
            semi_axes,
        }
    }
}

/// The filter's estimate of one obstacle at the time of its last update (module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<const D: usize> {
    /// The time of the estimate `t_u`, s.
    pub time: f64,
    /// `ĉ`.
    pub center: SVector<f64, D>,
    /// `v̂`.
    pub velocity: SVector<f64, D>,
    /// The covariance of each center coordinate and its rate.
    pub center_cov: Cov,
    /// `R̂`.
    pub rotation: SMatrix<f64, D, D>,
    /// `Ω̂` (skew-symmetric, world frame).
    pub angular_velocity: SMatrix<f64, D, D>,
    /// The covariance of each rotation coordinate and its rate.
    pub heading_cov: Cov,
    /// `ŝ`.
    pub semi_axes: SVector<f64, D>,
    /// `ṡ̂`.
    pub semi_axes_rate: SVector<f64, D>,
    /// The covariance of each semi-axis and its rate.
    pub semi_axes_cov: Cov,
}

impl<const D: usize> Estimate<D> {
    /// The initial map: the true state at t = 0 (pose and rates) measured once, the pose with
    /// the measurement noise and the rates with the initial-map errors; the covariance is the
    /// diagonal of those variances.
    pub fn initial(truth: &ObstacleState<D>, p: &PerceptionParams, g: &mut GaussianStream) -> Self {
        let z = Measurement::of(truth, 0.0, &p.noise, g);
        let mut velocity = truth.velocity;
        for x in velocity.iter_mut() {
            *x += g.scaled(p.initial.velocity);
        }
        let mut w = vee(&truth.angular_velocity);
        for x in w.iter_mut().take(rotation_dof(D)) {
            *x += g.scaled(p.initial.angular_velocity);
        }
        let mut rate = truth.semi_axes_rate;
        for x in rate.iter_mut() {
            *x += g.scaled(p.initial.semi_axes_rate);
        }
        Self {
            time: 0.0,
            center: z.center,
            velocity,
            center_cov: Cov::diagonal(p.noise.center, p.initial.velocity),
            rotation: z.rotation,
            angular_velocity: hat(&w),
            heading_cov: Cov::diagonal(p.noise.heading, p.initial.angular_velocity),
            semi_axes: z.semi_axes,
            semi_axes_rate: rate,
            semi_axes_cov: Cov::diagonal(p.noise.semi_axes, p.initial.semi_axes_rate),
        }
    }

    /// The mean and covariance predicted to `time` (no inflation, no floor): the filter's
    /// prior for an update there.
    pub fn predict(&self, time: f64, q: &ProcessNoise) -> Self {
        let tau = time - self.time;
        let rotation = if self.angular_velocity == SMatrix::<f64, D, D>::zeros() {
            self.rotation
        } else {
            exp_skew(&(self.angular_velocity * tau)) * self.rotation
        };
        Self {
            time,
            center: self.center + self.velocity * tau,
            center_cov: self.center_cov.predict(tau, q.center),
            rotation,
            heading_cov: self.heading_cov.predict(tau, q.heading),
            semi_axes: self.semi_axes + self.semi_axes_rate * tau,
            semi_axes_cov: self.semi_axes_cov.predict(tau, q.semi_axes),
            ..*self
        }
    }

    /// The filter's update with `z` (module documentation of [`super::kalman`]): predicted to
    /// `z.time`, then each coordinate corrected by its gain times its innovation; the rotation's
    /// innovation is `e = log(R_meas R̂⁻ᵀ)` (the wrapped angle difference in 2D), applied as
    /// `R̂⁺ = exp(hat(K_p e)) R̂⁻`, `Ω̂⁺ = Ω̂⁻ + hat(K_ṗ e)`.
    pub fn update(&self, z: &Measurement<D>, noise: &Noise, q: &ProcessNoise) -> Self {
        let mut e = self.predict(z.time, q);
        let (g, cov) = e.center_cov.update(noise.center * noise.center);
        let y = z.center - e.center;
        e.center += y * g.p;
        e.velocity += y * g.v;
        e.center_cov = cov;

        let (g, cov) = e.heading_cov.update(noise.heading * noise.heading);
        let y = log_rotation::<D>(&(z.rotation * e.rotation.transpose()));
        let (mut dp, mut dv) = ([0.0; 3], [0.0; 3]);
        for k in 0..rotation_dof(D) {
            dp[k] = g.p * y[k];
            dv[k] = g.v * y[k];
        }
        if dp != [0.0; 3] {
            e.rotation = exp_skew(&hat::<D>(&dp)) * e.rotation;
        }
        e.angular_velocity += hat::<D>(&dv);
        e.heading_cov = cov;

        let (g, cov) = e.semi_axes_cov.update(noise.semi_axes * noise.semi_axes);
        let y = z.semi_axes - e.semi_axes;
        e.semi_axes += y * g.p;
        e.semi_axes_rate += y * g.v;
        e.semi_axes_cov = cov;
        e
    }

    /// The inflation `k σ(τ)` and its rate `k σ̇(τ)` at `time` (module documentation).
    pub fn inflation(&self, time: f64, q: &ProcessNoise, k: f64) -> (f64, f64) {
        if k == 0.0 {
            return (0.0, 0.0);
        }
        let tau = time - self.time;
        let (sc, rc) = sigma_and_rate(&self.center_cov, tau, q.center, D);
        let (ss, rs) = sigma_and_rate(&self.semi_axes_cov, tau, q.semi_axes, 1);
        (k * (sc + ss), k * (rc + rs))
    }

    /// The believed state at `time`: the prediction with the floor and the inflation, and the
    /// exact rates of that pose (module documentation).
    pub fn believed_state(&self, time: f64, q: &ProcessNoise, k: f64) -> ObstacleState<D> {
        let tau = time - self.time;
        let (inflation, inflation_rate) = self.inflation(time, q, k);
        let mut semi_axes = self.semi_axes + self.semi_axes_rate * tau;
        let mut semi_axes_rate = self.semi_axes_rate;
        for j in 0..D {
            if !(semi_axes[j] >= SEMI_AXIS_FLOOR) {
                semi_axes[j] = SEMI_AXIS_FLOOR;
                semi_axes_rate[j] = 0.0;
            }
            semi_axes[j] += inflation;
            semi_axes_rate[j] += inflation_rate;
        }
        let rotation = if self.angular_velocity == SMatrix::<f64, D, D>::zeros() {
            self.rotation
        } else {
            exp_skew(&(self.angular_velocity * tau)) * self.rotation
        };
        ObstacleState {
            center: self.center + self.velocity * tau,
            rotation,
            semi_axes,
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
            semi_axes_rate,
        }
    }
}

/// The estimates of one obstacle in the order they reached the controller, and the one in use.
///
/// Every estimate is kept (216 bytes each in 2D, 328 in 3D, one per delivered measurement), so
/// that the belief at any past tick can be read back ([`BeliefTrack::at_step`]); a run of `n` steps
/// with `m` obstacles measured every step holds `n·m` of them.
#[derive(Clone, Debug, PartialEq)]
pub struct BeliefTrack<const D: usize> {
    /// Every estimate with the step index from which the controller uses it (the initial map
    /// at step 0, then one per measurement that arrived).
    pub history: Vec<(u64, Estimate<D>)>,
    /// The index in `history` of the estimate in use (the last one arrived by the current
    /// control tick).
    pub current: usize,
}

impl<const D: usize> BeliefTrack<D> {
    /// The estimate the controller uses at control tick `step`: the last one that arrived by
    /// then.
    pub fn at_step(&self, step: u64) -> &Estimate<D> {
        let n = self.history.partition_point(|(s, _)| *s <= step);
        &self.history[n.saturating_sub(1)].1
    }
}

/// The motion of a believed obstacle: the estimate in use, predicted to any time with the
/// inflation (see [`Estimate::believed_state`]).
///
/// The estimate in use changes only when the [`Perceiver`](super::Perceiver) is advanced to a
/// new step: during the step `[t_k, t_{k+1}]` every time the run asks (the RK4 stages, the
/// central difference of `∂h/∂t` at `t_k ± τ`) gets the prediction of the estimate given the
/// measurements arrived by `t_k`, so the believed pose is smooth in time within a step and its
/// rates are its derivatives.
#[derive(Debug)]
pub struct BelievedMotion<const D: usize> {
    /// The track, shared with the perceiver that extends it.
    pub track: Arc<RwLock<BeliefTrack<D>>>,
    /// The filter's process noise (for the predicted covariance).
    pub process: ProcessNoise,
    /// The `k` of the inflation.
    pub inflation_k: f64,
}

impl<const D: usize> BelievedMotion<D> {
    /// The estimate in use.
    pub fn current(&self) -> Estimate<D> {
        let track = self.track.read().unwrap_or_else(|p| p.into_inner());
        track.history[track.current].1
    }
}

impl<const D: usize> Motion<D> for BelievedMotion<D> {
    fn kind(&self) -> &'static str {
        "believed"
    }

    fn state(&self, t: f64) -> ObstacleState<D> {
        self.current()
            .believed_state(t, &self.process, self.inflation_k)
    }

    /// `|v̂| + |ω̂|·s_max + max_j |ṡ̂_j| + k σ̇_max` for the estimate in use, where
    /// `σ̇_max = √(D (P^c_ṗṗ + q_c |τ|_max)) + √(P^s_ṗṗ + q_s |τ|_max)` bounds `|σ̇|` (a standard
    /// deviation changes no faster than the standard deviation of the rate, by the triangle
    /// inequality) and `s_max` is the largest semi-axis at the ends plus that rate times the
    /// interval.
    fn speed_bound(&self, t0: f64, t1: f64) -> f64 {
        let e = self.current();
        let k = self.inflation_k;
        let q = &self.process;
        let (a, b) = (t0 - e.time, t1 - e.time);
        let amax = a.abs().max(b.abs());
        let rate_c = (D as f64 * (e.center_cov.vv + q.center * amax))
            .max(0.0)
            .sqrt();
        let rate_s = (e.semi_axes_cov.vv + q.semi_axes * amax).max(0.0).sqrt();
        let inflation_rate = k * (rate_c + rate_s);
        let inflation_max =
            e.inflation(t0, q, k).0.max(e.inflation(t1, q, k).0) + inflation_rate * (t1 - t0).abs();
        let s_max = (0..D)
            .map(|j| {
                let sa = e.semi_axes[j] + e.semi_axes_rate[j] * a;
                let sb = e.semi_axes[j] + e.semi_axes_rate[j] * b;
                sa.max(sb).max(SEMI_AXIS_FLOOR)
            })
            .fold(0.0f64, f64::max)
            + inflation_max;
        let w = (e.angular_velocity.norm_squared() / 2.0).sqrt();
        round_up(e.velocity.norm() + w * s_max + e.semi_axes_rate.abs().max() + inflation_rate)
    }

    /// The floor: believed semi-axes are never below [`SEMI_AXIS_FLOOR`].
    fn lowest_semi_axis(&self, _t_end: f64) -> SemiAxisLow {
        SemiAxisLow {
            axis: 0,
            time: 0.0,
            value: SEMI_AXIS_FLOOR,
        }
    }

    fn rounding_scale(&self, t: f64) -> RoundingScale {
        let e = self.current();
        let tau = (t - e.time).abs();
        let (inflation, _) = e.inflation(t, &self.process, self.inflation_k);
        RoundingScale {
            magnitude: e.center.norm()
                + e.velocity.norm() * tau
                + e.semi_axes.abs().max()
                + e.semi_axes_rate.abs().max() * tau
                + inflation,
            angle: (e.angular_velocity.norm_squared() / 2.0).sqrt() * tau,
        }
    }

    fn as_any(&self) -> &dyn Any {
        self as &dyn Any
    }

    fn same_as(&self, _other: &dyn Motion<D>) -> bool {
        false
    }
}
