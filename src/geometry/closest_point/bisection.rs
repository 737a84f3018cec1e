//! The robust closest-point routine: bisection on the secular equation `F(τ)`.

use nalgebra::SVector;

use super::ClosestPointRoutine;
use super::secular::Secular;
use crate::geometry::projection::Projection;

/// Bracketing bisection on `F(τ) = Σ (c_i/(τ + D_i))² − 1` (module docs of
/// [`closest_point`](super)), continued until the midpoint equals an end of the bracket, so the
/// root is found to full f64 precision by construction. The midpoint is geometric while the
/// bracket spans more than a factor 2, arithmetic after, so a root near 0 costs as much as any
/// other (≤ ~1100 evaluations in the worst case, ~60 typically).
#[derive(Clone, Copy, Debug, Default)]
pub struct Bisection;

/// The root of `F` in `[lo, hi]` by bisection to full precision.
pub fn bisect<const D: usize>(s: &Secular<D>, mut lo: f64, mut hi: f64) -> f64 {
    loop {
        let mid = if lo == 0.0 {
            0.5 * hi
        } else if hi > 2.0 * lo {
            lo.sqrt() * hi.sqrt()
        } else {
            lo + 0.5 * (hi - lo)
        };
        if !(mid > lo && mid < hi) {
            break;
        }
        let f = s.f(mid);
        if f > 0.0 {
            lo = mid;
        } else if f < 0.0 {
            hi = mid;
        } else {
            return mid;
        }
    }
    // The two ends are adjacent floats: take the one with the smaller residual.
    if s.f(lo).abs() <= s.f(hi).abs() {
        lo
    } else {
        hi
    }
}

impl ClosestPointRoutine for Bisection {
    fn project<const D: usize>(
        &self,
        semi_axes: &SVector<f64, D>,
        y: &SVector<f64, D>,
    ) -> Projection<D> {
        Secular::new(semi_axes, y).solve(bisect)
    }
}
