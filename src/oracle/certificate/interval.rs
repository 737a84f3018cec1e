//! One obstacle over one time interval: conservative advancement by bisection on a Lipschitz
//! bound of the clearance.
//!
//! If `σ(t)` is `K`-Lipschitz on `[a, b]` with `σ(a) ≥ L_a` and `σ(b) ≥ L_b`, then for every
//! `t ∈ [a, b]`, `σ(t) ≥ max(L_a − K (t − a), L_b − K (b − t))`, whose minimum over the interval
//! is
//!
//! `λ(a, b) = (L_a + L_b − K (b − a)) / 2` if `|L_a − L_b| ≤ K (b − a)`, else `min(L_a, L_b)`.
//!
//! The interval is *certified clear* when `λ > 0`. Otherwise it is halved, the bounds at the
//! midpoint computed, and both halves tried in time order, down to a minimum length
//! ([`Limits`]); a certified contact at an evaluated instant ends the search with a witness; a
//! piece that can be neither certified nor refuted at the limit leaves the interval
//! *undecided*. The lower bound of the whole interval is the smallest `λ` over its pieces.

use super::pointwise::PointBound;

/// The unit roundoff of f64.
const EPS: f64 = f64::EPSILON;

/// How far the bisection goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Deepest halving of a step (a piece is never shorter than `h / 2^max_depth`).
    pub max_depth: u32,
    /// Most instants evaluated for one obstacle over one step.
    pub max_evaluations: u32,
    /// Deepest halving used only to tighten the lower bound of a clear piece (see
    /// [`certify`]'s `refine_below`).
    pub refine_depth: u32,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_depth: 40,
            max_evaluations: 4096,
            refine_depth: 6,
        }
    }
}

/// How one interval ended for one obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntervalState {
    /// Certified clear: the clearance is at least `lower_bound > 0` over the whole interval.
    Clear {
        /// The certified lower bound.
        lower_bound: f64,
    },
    /// A certified contact at `time` (the earliest found), with the depth there.
    Contact {
        /// The instant of the witness.
        time: f64,
        /// The penetration depth at `time` (see [`PointBound::contact`]).
        depth: f64,
        /// A certified lower bound of the clearance over the part of the interval explored
        /// (negative).
        lower_bound: f64,
    },
    /// Neither certified nor refuted at the bisection limit.
    Undecided {
        /// A certified lower bound of the clearance over the interval (≤ 0).
        lower_bound: f64,
        /// The first unresolved piece `[t0, t1]`.
        piece: (f64, f64),
    },
}

impl IntervalState {
    /// The certified lower bound of the clearance over the interval.
    pub fn lower_bound(&self) -> f64 {
        match *self {
            IntervalState::Clear { lower_bound }
            | IntervalState::Contact { lower_bound, .. }
            | IntervalState::Undecided { lower_bound, .. } => lower_bound,
        }
    }
}

/// The lower bound `λ(a, b)` of the clearance over `[a, b]` from the end bounds `la`, `lb` and
/// the Lipschitz constant `k` (rounded down by a few ulps).
pub fn lipschitz_lower_bound(la: f64, lb: f64, k: f64, length: f64) -> f64 {
    let reach = k * length * (1.0 + 4.0 * EPS);
    let lambda = if (la - lb).abs() <= reach {
        (la + lb - reach) * 0.5
    } else {
        la.min(lb)
    };
    lambda - 4.0 * EPS * (la.abs() + lb.abs() + reach)
}

/// Whether a piece with lower bound `lambda` and end bounds `la`, `lb` is settled as clear: a
/// positive `lambda` that cannot lower the run's smallest bound `refine_below`, or is within
/// 1% of the ends' own bounds, or at the refinement depth.
fn settled(lambda: f64, la: f64, lb: f64, refine_below: f64, depth: u32, limits: &Limits) -> bool {
    lambda > 0.0
        && (lambda >= refine_below || depth >= limits.refine_depth || lambda >= 0.99 * la.min(lb))
}

/// Certifies `[a, b]` given the bounds at its ends, `k(a', b')`, a Lipschitz constant of the
/// clearance over any piece `[a', b'] ⊆ [a, b]` (each piece is re-bounded), and `eval(t)`, the
/// bounds at an instant inside.
///
/// A clear piece whose bound is below `refine_below` (the smallest bound of the run so far) is
/// halved a few more times ([`Limits::refine_depth`]) to tighten the run's certified minimum;
/// this never changes the verdict, only how close the bound is to the true minimum.
pub fn certify(
    (a, ba): (f64, PointBound),
    (b, bb): (f64, PointBound),
    k: &impl Fn(f64, f64) -> f64,
    refine_below: f64,
    limits: &Limits,
    eval: &mut impl FnMut(f64) -> PointBound,
) -> (IntervalState, u32) {
    if let Some(depth) = ba.contact {
        return (
            IntervalState::Contact {
                time: a,
                depth,
                lower_bound: ba.lower.min(lipschitz_lower_bound(
                    ba.lower,
                    bb.lower,
                    k(a, b),
                    b - a,
                )),
            },
            0,
        );
    }
    let lambda = lipschitz_lower_bound(ba.lower, bb.lower, k(a, b), b - a);
    if settled(lambda, ba.lower, bb.lower, refine_below, 0, limits) && bb.contact.is_none() {
        return (
            IntervalState::Clear {
                lower_bound: lambda,
            },
            0,
        );
    }
    let mut evaluations = 0u32;
    let mut lower = f64::INFINITY;
    let mut undecided: Option<(f64, f64)> = None;
    // Depth-first, earlier half first, so that the first contact found is the earliest piece.
    let mut stack = vec![(a, ba, b, bb, 0u32)];
    while let Some((a, ba, b, bb, depth)) = stack.pop() {
        let lambda = lipschitz_lower_bound(ba.lower, bb.lower, k(a, b), b - a);
        if settled(lambda, ba.lower, bb.lower, refine_below, depth, limits) {
            lower = lower.min(lambda);
            continue;
        }
        let m = a + (b - a) * 0.5;
        let exhausted = depth >= limits.max_depth || evaluations >= limits.max_evaluations;
        if exhausted || !(m > a && m < b) {
            lower = lower.min(lambda);
            if lambda <= 0.0 {
                undecided.get_or_insert((a, b));
            }
            continue;
        }
        let bm = eval(m);
        evaluations += 1;
        if let Some(depth) = bm.contact {
            // Everything not yet explored is bounded by its own λ.
            for &(a, ba, b, bb, _) in &stack {
                lower = lower.min(lipschitz_lower_bound(ba.lower, bb.lower, k(a, b), b - a));
            }
            lower = lower
                .min(lipschitz_lower_bound(ba.lower, bm.lower, k(a, m), m - a))
                .min(lipschitz_lower_bound(bm.lower, bb.lower, k(m, b), b - m));
            return (
                IntervalState::Contact {
                    time: m,
                    depth,
                    lower_bound: lower.min(bm.lower),
                },
                evaluations,
            );
        }
        stack.push((m, bm, b, bb, depth + 1));
        stack.push((a, ba, m, bm, depth + 1));
    }
    if let Some(depth) = bb.contact {
        return (
            IntervalState::Contact {
                time: b,
                depth,
                lower_bound: lower.min(bb.lower),
            },
            evaluations,
        );
    }
    let state = match undecided {
        Some(piece) => IntervalState::Undecided {
            lower_bound: lower,
            piece,
        },
        None => IntervalState::Clear { lower_bound: lower },
    };
    (state, evaluations)
}
