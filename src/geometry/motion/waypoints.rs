//! Timed keyframes: center, orientation and semi-axes interpolated between given times.
//!
//! Keyframe k gives, at time `t_k`, the center `c_k`, the orientation parameter `r_k` (2D: the
//! heading θ; 3D: a rotation vector, axis·angle, with `Q = exp([r])`) and the semi-axes `s_k`.
//! Each of the three is interpolated component by component, by cubic Hermite pieces (C¹;
//! slopes given per keyframe, or [`monotone_slopes`] from finite differences) or by straight
//! segments. Before the first keyframe the obstacle holds the first, after the last the last,
//! with zero rates. The world-frame angular velocity is `ω = θ̇` in 2D and `ω = J_l(r) ṙ` in 3D
//! ([`left_jacobian`](crate::geometry::orientation::left_jacobian)), so `|ω| ≤ ‖ṙ‖` in both.
//!
//! The speed bound over `[t0, t1]` takes, on each piece the interval meets, the Bernstein bounds
//! of `‖ċ‖`, `‖ṙ‖`, `max_j s_j` and `max_j |ṡ_j|` of that part ([`Cubic::bernstein`]), and
//! the largest `‖ċ‖ + ‖ṙ‖·max s + max |ṡ|` over the pieces (docs/obstacles.md, "Waypoints").

use std::any::Any;

use nalgebra::{SVector, Vector3};

use super::hermite::{Cubic, max_norm, monotone_slopes, rounding_allowance, secant};
use super::{Motion, RoundingScale, SemiAxisLow, round_up};
use crate::geometry::obstacle::ObstacleState;
use crate::geometry::orientation::{angular_velocity_of_rate, rotation_of_vector};

/// How keyframes are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Cubic Hermite pieces, C¹.
    Cubic,
    /// Straight segments (rates jump at the keyframes; at a keyframe the rate is the next
    /// segment's).
    Linear,
}

impl Interpolation {
    /// `"cubic"` or `"linear"`, as in world files.
    pub fn as_str(self) -> &'static str {
        match self {
            Interpolation::Cubic => "cubic",
            Interpolation::Linear => "linear",
        }
    }
}

/// One keyframe: the pose at time `t`, with optional slopes for cubic interpolation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe<const D: usize> {
    /// The time, s.
    pub t: f64,
    /// The center.
    pub center: SVector<f64, D>,
    /// The orientation parameter: heading θ in component 0 (2D, the others 0) or the rotation
    /// vector (3D).
    pub rotation: Vector3<f64>,
    /// The semi-axes.
    pub semi_axes: SVector<f64, D>,
    /// The center's velocity at the keyframe (cubic only; `None`: from finite differences).
    pub velocity: Option<SVector<f64, D>>,
    /// The rate of the orientation parameter, `θ̇` or `ṙ` (cubic only; `None`: from finite
    /// differences).
    pub rotation_rate: Option<Vector3<f64>>,
    /// The rate of the semi-axes (cubic only; `None`: from finite differences).
    pub semi_axes_rate: Option<SVector<f64, D>>,
}

impl<const D: usize> Keyframe<D> {
    /// A keyframe without given slopes.
    pub fn new(
        t: f64,
        center: SVector<f64, D>,
        rotation: Vector3<f64>,
        semi_axes: SVector<f64, D>,
    ) -> Self {
        Self {
            t,
            center,
            rotation,
            semi_axes,
            velocity: None,
            rotation_rate: None,
            semi_axes_rate: None,
        }
    }
}

/// Why keyframes cannot be interpolated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KeyframeError {
    /// No keyframe at all.
    #[error("at least one keyframe is needed")]
    Empty,
    /// Keyframe `index` is not later than the one before.
    #[error("keyframes must be in increasing time order: t = {t} does not follow t = {previous}")]
    Order {
        /// The offending keyframe.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous keyframe's time.
        previous: f64,
    },
    /// A number of keyframe `index` is NaN or infinite.
    #[error("a value of keyframe {index} is not finite")]
    NonFinite {
        /// The offending keyframe.
        index: usize,
    },
    /// The time from the first keyframe to keyframe `index` overflows f64 (keyframes near
    /// ±1.8e308 s): the pieces' lengths, slopes and interpolation would not be finite.
    #[error(
        "the keyframes' time span overflows: from t = {first} to t = {t} (keyframe {index}) is not a finite number of seconds"
    )]
    Span {
        /// The offending keyframe.
        index: usize,
        /// Its time.
        t: f64,
        /// The first keyframe's time.
        first: f64,
    },
}

/// The three interpolated quantities of one piece.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece<const D: usize> {
    center: Cubic<D>,
    rotation: Cubic<3>,
    semi_axes: Cubic<D>,
}

/// Keyframe motion (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints<const D: usize> {
    keyframes: Vec<Keyframe<D>>,
    interpolation: Interpolation,
    /// Piece k joins keyframes k and k + 1.
    pieces: Vec<Piece<D>>,
}

/// The slopes of one quantity: given where given, finite differences elsewhere.
fn slopes<const N: usize>(
    times: &[f64],
    values: &[SVector<f64, N>],
    given: &[Option<SVector<f64, N>>],
) -> Vec<SVector<f64, N>> {
    let mut m = monotone_slopes(times, values);
    for (k, g) in given.iter().enumerate() {
        if let Some(g) = g {
            m[k] = *g;
        }
    }
    m
}

impl<const D: usize> Waypoints<D> {
    /// Interpolates `keyframes` (at least one, times strictly increasing, values finite).
    /// Given slopes are used by cubic interpolation and ignored by linear.
    pub fn new(
        keyframes: Vec<Keyframe<D>>,
        interpolation: Interpolation,
    ) -> Result<Self, KeyframeError> {
        if keyframes.is_empty() {
            return Err(KeyframeError::Empty);
        }
        for (index, k) in keyframes.iter().enumerate() {
            let finite = k.t.is_finite()
                && k.center.iter().all(|x| x.is_finite())
                && k.rotation.iter().all(|x| x.is_finite())
                && k.semi_axes.iter().all(|x| x.is_finite())
                && k.velocity.is_none_or(|v| v.iter().all(|x| x.is_finite()))
                && k.rotation_rate
                    .is_none_or(|v| v.iter().all(|x| x.is_finite()))
                && k.semi_axes_rate
                    .is_none_or(|v| v.iter().all(|x| x.is_finite()));
            if !finite {
                return Err(KeyframeError::NonFinite { index });
            }
            if index > 0 && !(k.t > keyframes[index - 1].t) {
                return Err(KeyframeError::Order {
                    index,
                    t: k.t,
                    previous: keyframes[index - 1].t,
                });
            }
            if !(k.t - keyframes[0].t).is_finite() {
                return Err(KeyframeError::Span {
                    index,
                    t: k.t,
                    first: keyframes[0].t,
                });
            }
        }
        let mut rotations: Vec<Vector3<f64>> = keyframes.iter().map(|k| k.rotation).collect();
        if D == 2 {
            for r in &mut rotations {
                r[1] = 0.0;
                r[2] = 0.0;
            }
        }
        let times: Vec<f64> = keyframes.iter().map(|k| k.t).collect();
        let centers: Vec<_> = keyframes.iter().map(|k| k.center).collect();
        let axes: Vec<_> = keyframes.iter().map(|k| k.semi_axes).collect();
        let (mc, mr, ms) = match interpolation {
            Interpolation::Cubic => {
                let gc: Vec<_> = keyframes.iter().map(|k| k.velocity).collect();
                let gr: Vec<_> = keyframes
                    .iter()
                    .map(|k| {
                        k.rotation_rate.map(|mut r| {
                            if D == 2 {
                                r[1] = 0.0;
                                r[2] = 0.0;
                            }
                            r
                        })
                    })
                    .collect();
                let gs: Vec<_> = keyframes.iter().map(|k| k.semi_axes_rate).collect();
                (
                    slopes(&times, &centers, &gc),
                    slopes(&times, &rotations, &gr),
                    slopes(&times, &axes, &gs),
                )
            }
            Interpolation::Linear => (Vec::new(), Vec::new(), Vec::new()),
        };
        let cubic = |k: usize, v: &[SVector<f64, D>], m: &[SVector<f64, D>]| {
            let (t0, t1) = (times[k], times[k + 1]);
            let (m0, m1) = if m.is_empty() {
                let s = secant(t0, t1, &v[k], &v[k + 1]);
                (s, s)
            } else {
                (m[k], m[k + 1])
            };
            Cubic {
                t0,
                t1,
                p0: v[k],
                p1: v[k + 1],
                m0,
                m1,
            }
        };
        let pieces = (0..times.len() - 1)
            .map(|k| {
                let (t0, t1) = (times[k], times[k + 1]);
                let (r0, r1) = if mr.is_empty() {
                    let s = secant(t0, t1, &rotations[k], &rotations[k + 1]);
                    (s, s)
                } else {
                    (mr[k], mr[k + 1])
                };
                Piece {
                    center: cubic(k, &centers, &mc),
                    rotation: Cubic {
                        t0,
                        t1,
                        p0: rotations[k],
                        p1: rotations[k + 1],
                        m0: r0,
                        m1: r1,
                    },
                    semi_axes: cubic(k, &axes, &ms),
                }
            })
            .collect();
        let mut keyframes = keyframes;
        for (k, r) in keyframes.iter_mut().zip(rotations) {
            k.rotation = r;
        }
        Ok(Self {
            keyframes,
            interpolation,
            pieces,
        })
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &[Keyframe<D>] {
        &self.keyframes
    }

    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The index of the piece that holds `t`, or `None` before the first or from the last
    /// keyframe on (the holds). At a keyframe the later piece is used.
    fn piece_at(&self, t: f64) -> Option<usize> {
        let first = self.keyframes[0].t;
        let last = self.keyframes[self.keyframes.len() - 1].t;
        if !(t >= first) || t >= last {
            return None;
        }
        // The last piece whose start is ≤ t.
        Some(self.pieces.partition_point(|p| p.center.t0 <= t) - 1)
    }

    /// The keyframe held at `t` outside the pieces.
    fn held(&self, t: f64) -> &Keyframe<D> {
        if t < self.keyframes[0].t {
            &self.keyframes[0]
        } else {
            &self.keyframes[self.keyframes.len() - 1]
        }
    }

    /// Bounds over `[a, b]` inside piece `k`: `(sup‖ċ‖, sup‖ṙ‖, sup max_j s_j, sup max_j |ṡ_j|)`,
    /// each with its rounding allowance.
    fn piece_bounds(&self, k: usize, a: f64, b: f64) -> [f64; 4] {
        let p = &self.pieces[k];
        let c = p.center.bernstein(a, b);
        let r = p.rotation.bernstein(a, b);
        let s = p.semi_axes.bernstein(a, b);
        let s_max = s
            .value
            .iter()
            .map(|v| v.max())
            .fold(f64::NEG_INFINITY, f64::max);
        let s_rate = s.rate.iter().map(|v| v.abs().max()).fold(0.0, f64::max);
        [
            max_norm(&c.rate) + rounding_allowance(p.center.rate_magnitude()),
            max_norm(&r.rate) + rounding_allowance(p.rotation.rate_magnitude()),
            s_max + rounding_allowance(p.semi_axes.magnitude()),
            s_rate + rounding_allowance(p.semi_axes.rate_magnitude()),
        ]
    }
}

impl<const D: usize> Motion<D> for Waypoints<D> {
    fn kind(&self) -> &'static str {
        "waypoints"
    }

    /// The interpolated pose and its rates; the holds have zero rates. Semi-axes that would not
    /// be positive (only outside a validated span) are clamped to a tiny positive value.
    fn state(&self, t: f64) -> ObstacleState<D> {
        let (center, rotation, semi_axes, velocity, rotation_rate, semi_axes_rate) =
            match self.piece_at(t) {
                None => {
                    let k = self.held(t);
                    (
                        k.center,
                        k.rotation,
                        k.semi_axes,
                        SVector::zeros(),
                        Vector3::zeros(),
                        SVector::zeros(),
                    )
                }
                Some(i) => {
                    let p = &self.pieces[i];
                    let (c, r, s) = (
                        p.center.value_rate(t),
                        p.rotation.value_rate(t),
                        p.semi_axes.value_rate(t),
                    );
                    (c.0, r.0, s.0, c.1, r.1, s.1)
                }
            };
        let mut semi_axes = semi_axes;
        for s in semi_axes.iter_mut() {
            *s = s.max(f64::MIN_POSITIVE.sqrt());
        }
        ObstacleState {
            center,
            rotation: rotation_of_vector::<D>(&rotation),
            semi_axes,
            velocity,
            angular_velocity: angular_velocity_of_rate::<D>(&rotation, &rotation_rate),
            semi_axes_rate,
        }
    }

    /// The largest, over the pieces that `[t0, t1]` meets (widened by the rounding of the
    /// times), of `sup‖ċ‖ + sup‖ṙ‖·sup max s + sup max|ṡ|` from the Bernstein bounds; the
    /// holds move at speed 0.
    fn speed_bound(&self, t0: f64, t1: f64) -> f64 {
        let widen = 4.0 * f64::EPSILON * (t0.abs() + t1.abs()) + f64::MIN_POSITIVE;
        let (lo, hi) = (t0.min(t1) - widen, t0.max(t1) + widen);
        let mut bound = 0.0f64;
        // The pieces that end at or after lo, up to the first that starts after hi.
        let first = self.pieces.partition_point(|p| p.center.t1 < lo);
        for (k, p) in self.pieces.iter().enumerate().skip(first) {
            if p.center.t0 > hi {
                break;
            }
            let (a, b) = (lo.max(p.center.t0), hi.min(p.center.t1));
            if a > b {
                continue;
            }
            let [c, r, s, ds] = self.piece_bounds(k, a, b);
            bound = bound.max(c + r * s.max(0.0) + ds);
        }
        round_up(bound)
    }

    /// Exact (up to rounding): on each piece, the ends and the roots of the derivative; in the
    /// holds, the held keyframe.
    fn lowest_semi_axis(&self, t_end: f64) -> SemiAxisLow {
        let mut low = SemiAxisLow {
            axis: 0,
            time: 0.0,
            value: f64::INFINITY,
        };
        let mut consider = |axis: usize, time: f64, value: f64| {
            if !(value >= low.value) {
                low = SemiAxisLow { axis, time, value };
            }
        };
        let first = &self.keyframes[0];
        let last = &self.keyframes[self.keyframes.len() - 1];
        for axis in 0..D {
            // The hold before the first keyframe (or the whole span if it is shorter).
            if first.t > 0.0 || t_end < first.t {
                consider(axis, 0.0, first.semi_axes[axis]);
            }
            if last.t < t_end {
                consider(axis, last.t.max(0.0), last.semi_axes[axis]);
            }
            for p in &self.pieces {
                let (a, b) = (p.semi_axes.t0.max(0.0), p.semi_axes.t1.min(t_end));
                if a > b {
                    continue;
                }
                let (time, value) = p.semi_axes.min_component(axis, a, b);
                consider(axis, time, value);
            }
        }
        low
    }

    fn rounding_scale(&self, t: f64) -> RoundingScale {
        match self.piece_at(t) {
            None => {
                let k = self.held(t);
                RoundingScale {
                    magnitude: k.center.norm() + k.semi_axes.abs().max(),
                    angle: k.rotation.norm(),
                }
            }
            Some(i) => {
                let p = &self.pieces[i];
                let lever = t.abs() + p.center.t0.abs();
                RoundingScale {
                    magnitude: p.center.magnitude()
                        + p.semi_axes.magnitude()
                        + lever * (p.center.rate_magnitude() + p.semi_axes.rate_magnitude()),
                    angle: p.rotation.magnitude() + lever * p.rotation.rate_magnitude(),
                }
            }
        }
    }

    fn is_static(&self) -> bool {
        let k0 = &self.keyframes[0];
        self.keyframes.iter().all(|k| {
            k.center == k0.center && k.rotation == k0.rotation && k.semi_axes == k0.semi_axes
        }) && self.pieces.iter().all(|p| {
            let zero = |v: &[f64]| v.iter().all(|x| *x == 0.0);
            zero(p.center.m0.as_slice())
                && zero(p.center.m1.as_slice())
                && zero(p.rotation.m0.as_slice())
                && zero(p.rotation.m1.as_slice())
                && zero(p.semi_axes.m0.as_slice())
                && zero(p.semi_axes.m1.as_slice())
        })
    }

    fn is_deforming(&self) -> bool {
        self.pieces.iter().any(|p| {
            p.semi_axes.p0 != p.semi_axes.p1
                || p.semi_axes.m0.iter().any(|x| *x != 0.0)
                || p.semi_axes.m1.iter().any(|x| *x != 0.0)
        })
    }

    fn as_any(&self) -> &dyn Any {
        self as &dyn Any
    }

    fn same_as(&self, other: &dyn Motion<D>) -> bool {
        super::same_model(self, other)
    }
}
