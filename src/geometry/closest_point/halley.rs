//! The fast closest-point routine: safeguarded Halley iteration on a concave form of the
//! secular equation.
//!
//! With `q_i = c_i/(τ + D_i)`, `S1 = Σ q_i²`, `S2 = Σ q_i²/(τ+D_i)`, `S3 = Σ q_i²/(τ+D_i)²`,
//! the function `G(τ) = S1^(−1/2)` satisfies
//! `G' = G³ S2 > 0` and `G'' = 3 G³ (G² S2² − S3) ≤ 0` (Cauchy–Schwarz), so it is increasing and
//! concave, and exactly linear when one term dominates (a circle, or a point near one axis).
//! The root of `G(τ) = 1` is the root of the secular equation. Each Halley step is kept inside
//! the bracket `[lo, hi]` that every evaluation shrinks (Newton's step from below never
//! overshoots a concave increasing function, so it is the fall-back), and the iteration stops
//! when the step falls under `1e-5·τ`, where the cubic convergence leaves an error far below
//! f64 resolution.

use nalgebra::SVector;

use super::ClosestPointRoutine;
use super::secular::Secular;
use crate::geometry::projection::Projection;

/// Relative step under which the iteration stops. Halley's cubic convergence leaves an error
/// of order `(δ/τ)³ ≈ 1e-15` after a step `δ ≤ 1e-5·τ`; measured over 4·10^5 queries with axis
/// ratios up to 10^4, the worst disagreement with bisection is 5.8e-15 (2D) / 6.7e-15 (3D),
/// the same as with a stop at 1e-7, at 1.77 / 2.01 evaluations on average instead of 2.00 / 2.25.
const STOP: f64 = 1e-5;
/// Iterations after which the safeguarded iteration hands over to bisection (never reached in
/// the tests; a guarantee of termination).
const MAX_ITER: usize = 64;

/// Safeguarded Halley on `G(τ) = 1` (module docs), the default routine.
#[derive(Clone, Copy, Debug, Default)]
pub struct Halley;

/// A first estimate of `τ` from the radial projection `x0 = y/ρ`, `ρ = ‖y/e‖`:
/// `t0 = (ρ − 1)·Σ(y²/e²)/Σ(y²/e⁴)`, exact for a circle, clamped to the bracket.
#[inline]
fn initial_guess<const D: usize>(s: &Secular<D>, lo: f64, hi: f64) -> f64 {
    let mut a = 0.0;
    let mut b = 0.0;
    for k in 0..D {
        let inv = 1.0 / s.e[k];
        let z = s.y[k] * inv;
        let w = z * inv;
        a += z * z;
        b += w * w;
    }
    let emin = s.e[D - 1];
    let rho = a.sqrt();
    let tau = (rho - 1.0) * a / b + emin * emin;
    if tau > lo && tau < hi { tau } else { lo }
}

/// The root of the secular equation in `[lo, hi]` by safeguarded Halley iteration.
#[inline]
pub fn halley<const D: usize>(s: &Secular<D>, mut lo: f64, mut hi: f64) -> f64 {
    let mut tau = initial_guess(s, lo, hi);
    for _ in 0..MAX_ITER {
        let mut s1 = 0.0;
        let mut s2 = 0.0;
        let mut s3 = 0.0;
        for k in 0..D {
            let r = 1.0 / (tau + s.dd[k]);
            let q = s.c[k] * r;
            let q2 = q * q;
            s1 += q2;
            s2 += q2 * r;
            s3 += q2 * r * r;
        }
        if s1 == 1.0 {
            return tau;
        }
        let g = 1.0 / s1.sqrt();
        if g < 1.0 {
            lo = tau;
        } else {
            hi = tau;
        }
        let f = g - 1.0;
        let g2 = g * g;
        // Halley: δ = −(f/f')/(1 − f f''/(2 f'²)) with f' = G³ S2, f'' = 3 G³ (G² S2² − S3);
        // multiplied through by S2 it needs one division:
        // δ = −f S2 / (G³ S2² − (3/2) f (G² S2² − S3)).
        let s22 = s2 * s2;
        let mut next = tau - f * s2 / (g2 * g * s22 - 1.5 * f * (g2 * s22 - s3));
        if !(next >= lo && next <= hi) {
            // Newton's step, which never overshoots from below (G is concave).
            next = tau - f / (g2 * g * s2);
        }
        if next >= lo && next <= hi {
            let step = (next - tau).abs();
            tau = next;
            if step <= STOP * tau {
                return tau;
            }
        } else {
            // Both steps left the bracket (rounding far from the root): bisect once.
            tau = lo + 0.5 * (hi - lo);
        }
        if hi - lo <= f64::EPSILON * hi {
            return tau;
        }
    }
    super::bisection::bisect(s, lo, hi)
}

impl ClosestPointRoutine for Halley {
    #[inline]
    fn project<const D: usize>(
        &self,
        semi_axes: &SVector<f64, D>,
        y: &SVector<f64, D>,
    ) -> Projection<D> {
        Secular::new(semi_axes, y).solve(halley)
    }
}
