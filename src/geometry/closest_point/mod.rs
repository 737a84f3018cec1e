//! Closest boundary point of an ellipse/ellipsoid in its local (body) frame.
//!
//! For semi-axes `e` and a query point `y` (body frame), the closest boundary point is
//! `x_i = e_i² y_i / (t + e_i²)` where `t` is the root of Eberly's secular equation
//! `F(t) = Σ (e_i y_i / (t + e_i²))² − 1 = 0` with `t > −e_min²` ("Distance from a Point to an
//! Ellipse, an Ellipsoid, or a Hyperellipsoid"). The distance is `|t|·‖y_i/(t + e_i²)‖`, positive
//! outside (`t > 0`) and negative inside (`t < 0`).
//!
//! Eberly's published variable `s = t/e_min²` cannot resolve `s + 1` near the smallest axis, so
//! both routines here solve in `τ = t + e_min² > 0` with `D_i = e_i² − e_min² ≥ 0`:
//!
//! `F(τ) = Σ (c_i / (τ + D_i))² − 1`, `c_i = e_i y_i` (module [`secular`]).
//!
//! Two routines implement [`ClosestPointRoutine`]:
//! - [`Bisection`]: bracketing bisection on `F(τ)` until the bracket cannot shrink in f64 —
//!   correct to full precision by construction, the reference;
//! - [`Halley`]: Halley's method on the concave `G(τ) = Q(τ)^(−1/2) − 1`, `Q = Σ (c_i/(τ+D_i))²`,
//!   kept inside the bracket, with an adaptive stop — the fast default.

pub mod bisection;
pub mod halley;
pub mod secular;

use nalgebra::SVector;

use super::projection::Projection;

pub use bisection::Bisection;
pub use halley::Halley;

/// A routine that projects a point onto the boundary of an axis-aligned ellipse/ellipsoid
/// centered at the origin (the obstacle's body frame).
pub trait ClosestPointRoutine {
    /// The closest boundary point to `y` of the ellipse/ellipsoid with semi-axes `semi_axes`
    /// (all positive), the signed distance (negative inside) and the outward unit normal there.
    /// Never NaN for finite input.
    fn project<const D: usize>(
        &self,
        semi_axes: &SVector<f64, D>,
        y: &SVector<f64, D>,
    ) -> Projection<D>;
}

/// The closest boundary point in the body frame with the default (fast) routine, [`Halley`].
#[inline]
pub fn project_local<const D: usize>(
    semi_axes: &SVector<f64, D>,
    y: &SVector<f64, D>,
) -> Projection<D> {
    Halley.project(semi_axes, y)
}
