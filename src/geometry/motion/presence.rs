//! An obstacle present only over a closed time interval `[from, until]` (a recorded pedestrian
//! that enters and leaves the scene): the wrapped model gives its pose while it is present,
//! and outside the interval the obstacle does not exist. The controllers, the oracle, the
//! certificate and the Rapier backend ask [`Motion::presence`] (through
//! [`crate::geometry::Obstacle::present`]) and ignore an absent obstacle; the certificate
//! treats `from` and `until` as ends of its intervals (docs/recordings.md, "Absence").

use std::any::Any;
use std::sync::Arc;

use super::{Motion, RoundingScale, SemiAxisLow};
use crate::geometry::obstacle::ObstacleState;

/// `inner`, present over `[from, until]` only.
#[derive(Clone, Debug)]
pub struct Present<const D: usize> {
    /// The motion while present (its state outside the interval is never used).
    pub inner: Arc<dyn Motion<D>>,
    /// The first instant of presence, s.
    pub from: f64,
    /// The last instant of presence, s (`from ≤ until`).
    pub until: f64,
}

impl<const D: usize> Present<D> {
    /// `inner` present over `[from, until]`; `None` unless `from ≤ until` (both finite, or
    /// `−∞`/`+∞` for an unbounded side).
    pub fn new(inner: Arc<dyn Motion<D>>, from: f64, until: f64) -> Option<Self> {
        (from <= until && !from.is_nan() && !until.is_nan()).then_some(Self { inner, from, until })
    }
}

impl<const D: usize> Motion<D> for Present<D> {
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    fn state(&self, t: f64) -> ObstacleState<D> {
        self.inner.state(t)
    }

    fn speed_bound(&self, t0: f64, t1: f64) -> f64 {
        self.inner.speed_bound(t0, t1)
    }

    fn lowest_semi_axis(&self, t_end: f64) -> SemiAxisLow {
        self.inner.lowest_semi_axis(t_end)
    }

    fn rounding_scale(&self, t: f64) -> RoundingScale {
        self.inner.rounding_scale(t)
    }

    fn is_static(&self) -> bool {
        self.inner.is_static()
    }

    fn is_deforming(&self) -> bool {
        self.inner.is_deforming()
    }

    fn presence(&self) -> Option<(f64, f64)> {
        Some((self.from, self.until))
    }

    fn as_any(&self) -> &dyn Any {
        self as &dyn Any
    }

    fn same_as(&self, other: &dyn Motion<D>) -> bool {
        other.as_any().downcast_ref::<Self>().is_some_and(|o| {
            o.from == self.from && o.until == self.until && self.inner.same_as(o.inner.as_ref())
        })
    }
}

/// The part `[max(t0, from), min(t1, until)]` of `[t0, t1]` over which an obstacle present over
/// `presence` (`None`: always) exists; `None` when it is absent over the whole of `[t0, t1]`.
pub fn present_within(presence: Option<(f64, f64)>, t0: f64, t1: f64) -> Option<(f64, f64)> {
    match presence {
        None => Some((t0, t1)),
        Some((from, until)) => {
            let (a, b) = (t0.max(from), t1.min(until));
            (a <= b).then_some((a, b))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_to_the_presence_interval() {
        let p = Some((1.0, 2.0));
        assert_eq!(present_within(p, 0.0, 0.5), None);
        assert_eq!(present_within(p, 0.5, 1.5), Some((1.0, 1.5)));
        assert_eq!(present_within(p, 1.2, 1.5), Some((1.2, 1.5)));
        assert_eq!(present_within(p, 1.5, 3.0), Some((1.5, 2.0)));
        assert_eq!(present_within(p, 2.0, 3.0), Some((2.0, 2.0)));
        assert_eq!(present_within(p, 2.5, 3.0), None);
        assert_eq!(present_within(None, 2.5, 3.0), Some((2.5, 3.0)));
    }
}
