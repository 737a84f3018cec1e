//! Obstacles that overlap: the paper assumes disjoint obstacles, so `cavf` warns (it does not
//! reject) when two obstacles of a world intersect.
//!
//! The test is exact for two ellipses / ellipsoids frozen at one time: with shape matrices
//! `Σ = Q diag(s²) Qᵀ` (so that the obstacle is `{x : (x − c)ᵀ Σ⁻¹ (x − c) ≤ 1}`) and
//! `r = c_b − c_a`, the Perram–Wertheim contact function
//!
//! `F(λ) = λ (1 − λ) rᵀ [(1 − λ) Σ_a + λ Σ_b]⁻¹ r`,  `λ ∈ [0, 1]`,
//!
//! is concave, and `max F < 1` exactly when the two interiors intersect (`max F = 1`: they
//! touch; `> 1`: they are apart). (J. W. Perram and M. S. Wertheim, *Statistical mechanics
//! of hard ellipsoids. I. Overlap algorithm and the contact function*, J. Comput. Phys. 58,
//! 1985.) The maximum is found by golden-section search, which converges on a concave function.
//!
//! Over the duration, a pair whose bounding balls (radius: the largest semi-axis, growing at
//! the largest rate) stay apart over `[0, duration]` cannot meet; two static obstacles are
//! tested at t = 0 only; the exact test is applied at sampled times (at most [`MAX_SAMPLES`]
//! intervals, evenly spaced, t = 0 and the end included) to the other pairs. Between samples an overlap can be missed: this is a warning, not a proof.
//!
//! A sort-and-sweep broad phase on boxes that hold each obstacle over the whole duration
//! selects the pairs that get the exact test, so that many obstacles are checked in
//! near-linear time ([`overlaps`]); [`overlaps_all_pairs`] tests every pair.

use std::fmt;

use nalgebra::{SMatrix, SVector};

use crate::geometry::{Constant, Obstacle, ObstacleState};

use super::typed::World;

/// The most times at which a pair of obstacles is tested over the duration.
pub const MAX_SAMPLES: usize = 1000;

/// Iterations of the golden-section search (the bracket shrinks by 0.618 each time:
/// 0.618⁸⁰ ≈ 2·10⁻¹⁷).
const ITERATIONS: usize = 80;

/// Two obstacles of a world that overlap at a time.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlap {
    /// Index of the first obstacle in `obstacles`.
    pub first: usize,
    /// Its name.
    pub first_name: String,
    /// Index of the second obstacle (> `first`).
    pub second: usize,
    /// Its name.
    pub second_name: String,
    /// The first tested time at which they overlap, s.
    pub time: f64,
}

impl fmt::Display for Overlap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "obstacles[{}] (\"{}\") and obstacles[{}] (\"{}\") overlap at t = {} (the paper assumes disjoint obstacles)",
            self.first, self.first_name, self.second, self.second_name, self.time
        )
    }
}

/// The shape matrix `Σ = Q diag(s²) Qᵀ` of an obstacle state.
fn shape<const D: usize>(o: &ObstacleState<D>) -> SMatrix<f64, D, D> {
    let s2 = SMatrix::<f64, D, D>::from_diagonal(&o.semi_axes.component_mul(&o.semi_axes));
    o.rotation * s2 * o.rotation.transpose()
}

/// `rᵀ C⁻¹ r` for a symmetric positive definite `C` (Cholesky, written out for any `D`);
/// `None` when `C` is not positive definite to working precision.
fn quadratic_form_of_inverse<const D: usize>(
    c: &SMatrix<f64, D, D>,
    r: &SVector<f64, D>,
) -> Option<f64> {
    // C = L Lᵀ; rᵀ C⁻¹ r = ‖L⁻¹ r‖².
    let mut l = SMatrix::<f64, D, D>::zeros();
    for i in 0..D {
        for j in 0..=i {
            let mut sum = c[(i, j)];
            for k in 0..j {
                sum -= l[(i, k)] * l[(j, k)];
            }
            if i == j {
                if !(sum > 0.0) {
                    return None;
                }
                l[(i, i)] = sum.sqrt();
            } else {
                l[(i, j)] = sum / l[(j, j)];
            }
        }
    }
    let mut y = SVector::<f64, D>::zeros();
    for i in 0..D {
        let mut sum = r[i];
        for k in 0..i {
            sum -= l[(i, k)] * y[k];
        }
        y[i] = sum / l[(i, i)];
    }
    Some(y.norm_squared())
}

/// `max_{λ ∈ [0, 1]} F(λ)` of the Perram–Wertheim contact function of two obstacle states:
/// below 1 when they overlap, 1 when they touch, above 1 when they are apart.
pub fn contact_function_max<const D: usize>(a: &ObstacleState<D>, b: &ObstacleState<D>) -> f64 {
    contact_search(a, b, f64::INFINITY)
}

/// The golden-section search of [`contact_function_max`], stopped as soon as a value reaches
/// `stop`. The larger of the two interior values never decreases from one iteration to the
/// next (the better point is always kept), so the returned value is `≥ stop` exactly when the
/// full search's is.
fn contact_search<const D: usize>(a: &ObstacleState<D>, b: &ObstacleState<D>, stop: f64) -> f64 {
    let (sa, sb) = (shape(a), shape(b));
    let r = b.center - a.center;
    let f = |lambda: f64| {
        let c = sa * (1.0 - lambda) + sb * lambda;
        quadratic_form_of_inverse(&c, &r).map_or(0.0, |q| lambda * (1.0 - lambda) * q)
    };
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..ITERATIONS {
        if f1.max(f2) >= stop {
            break;
        }
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + ratio * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - ratio * (hi - lo);
            f1 = f(x1);
        }
    }
    f1.max(f2)
}

/// Whether two obstacle states overlap (their interiors intersect).
///
/// The search stops at the first value ≥ 1 (then they do not overlap); the answer is that of
/// `contact_function_max(a, b) < 1`.
pub fn states_overlap<const D: usize>(a: &ObstacleState<D>, b: &ObstacleState<D>) -> bool {
    contact_search(a, b, 1.0) < 1.0
}

/// Whether the bounding balls of two obstacles (center `c0 + v t`, radius `max s0 + max ṡ · t`)
/// stay apart over `[0, t_end]`: then the obstacles cannot meet. The squared gap
/// `‖Δc + Δv t‖² − (S + σ t)²` is a quadratic in t; its minimum over the interval is at an end
/// or at its vertex.
/// Other motion models are never declared apart this way (their pairs are sampled).
fn balls_apart<const D: usize>(a: &Obstacle<D>, b: &Obstacle<D>, t_end: f64) -> bool {
    let (Some(a), Some(b)) = (a.constant(), b.constant()) else {
        return false;
    };
    let radius = |o: &Constant<D>| o.semi_axes.max();
    let rate = |o: &Constant<D>| o.semi_axes_rate.max();
    let (dc, dv) = (b.center - a.center, b.velocity - a.velocity);
    let (s, sigma) = (radius(a) + radius(b), rate(a) + rate(b));
    let qa = dv.norm_squared() - sigma * sigma;
    let qb = 2.0 * (dc.dot(&dv) - s * sigma);
    let qc = dc.norm_squared() - s * s;
    let g = |t: f64| (qa * t + qb) * t + qc;
    let mut low = g(0.0).min(g(t_end));
    if qa > 0.0 {
        let vertex = -qb / (2.0 * qa);
        if 0.0 < vertex && vertex < t_end {
            low = low.min(g(vertex));
        }
    }
    low > 0.0
}

/// Whether an obstacle neither moves, turns nor deforms.
fn is_static<const D: usize>(o: &Obstacle<D>) -> bool {
    o.is_static()
}

/// The first tested time at which obstacles `a` and `b` overlap, if any: none when their
/// bounding balls stay apart, t = 0 only when both are static, else the sampled times
/// `duration · k / samples`, `k = 0..=samples`.
fn pair_overlap<const D: usize>(
    a: &Obstacle<D>,
    b: &Obstacle<D>,
    duration: f64,
    samples: usize,
) -> Option<f64> {
    if balls_apart(a, b, duration) {
        return None;
    }
    let always = a.motion.presence().is_none() && b.motion.presence().is_none();
    if is_static(a) && is_static(b) && always {
        return states_overlap(&a.at(0.0), &b.at(0.0)).then_some(0.0);
    }
    (0..=samples)
        .map(|k| duration * k as f64 / samples as f64)
        .find(|&t| a.present(t) && b.present(t) && states_overlap(&a.at(t), &b.at(t)))
}

/// An axis-aligned box that contains the obstacle at every time of `[0, t_end]`.
///
/// Constant model: the box of the segment `c0 → c0 + v t_end` grown by the largest bounding
/// radius `max(S, S + σ t_end)`, `S = max s0`, `σ = max ṡ` (the ellipse lies in the ball of
/// radius `max_j s_j(t) ≤ S + σ t` about its centre, whatever its rotation). Other models: the
/// support function `h_E(t)(n)` moves at most at the speed bound `L` of
/// [`Obstacle::speed_bound`], so the obstacle stays in the ball of radius `max s(0) + L t_end`
/// about `c(0)`. The box is padded by a relative 10⁻⁹ so that rounding cannot drop a pair that
/// touches; a bound that is not finite gives the whole space.
fn sweep_box<const D: usize>(o: &Obstacle<D>, t_end: f64) -> ([f64; D], [f64; D]) {
    let (a, b, r) = match o.constant() {
        Some(c) => {
            let s = c.semi_axes.max();
            let r = s.max(s + c.semi_axes_rate.max() * t_end);
            (c.center, c.center + c.velocity * t_end, r)
        }
        None => {
            let st = o.at(0.0);
            let r = st.semi_axes.max() + o.speed_bound(0.0, t_end) * t_end;
            (st.center, st.center, r)
        }
    };
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; D], [f64::INFINITY; D]);
    let scale = 1.0 + r + a.amax().max(b.amax());
    if !scale.is_finite() {
        return (lo, hi);
    }
    let pad = r + 1e-9 * scale;
    for k in 0..D {
        lo[k] = a[k].min(b[k]) - pad;
        hi[k] = a[k].max(b[k]) + pad;
    }
    (lo, hi)
}

/// The pairs `(i, j)`, `i < j`, whose boxes intersect (closed boxes), by sort-and-sweep along
/// the axis on which the boxes' lower corners spread most: sort by the lower corner on that
/// axis, and pair each box with the following ones that start before it ends. The time is
/// `O(n log n + k)`, `k` the pairs that overlap on the sweep axis; the pairs in index order.
pub fn candidate_pairs<const D: usize>(boxes: &[([f64; D], [f64; D])]) -> Vec<(usize, usize)> {
    let spread = |k: usize| {
        let finite = boxes.iter().map(|b| b.0[k]).filter(|x| x.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
        hi - lo
    };
    let axis = (0..D)
        .max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
        .unwrap_or(0);
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| {
        boxes[a].0[axis]
            .total_cmp(&boxes[b].0[axis])
            .then(a.cmp(&b))
    });
    let meets = |a: usize, b: usize| {
        (0..D).all(|k| boxes[a].0[k] <= boxes[b].1[k] && boxes[b].0[k] <= boxes[a].1[k])
    };
    let mut pairs = Vec::new();
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            if !(boxes[j].0[axis] <= boxes[i].1[axis]) {
                break;
            }
            if meets(i, j) {
                pairs.push((i.min(j), i.max(j)));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// Every pair of obstacles of `world` that overlaps at t = 0 or at a sampled time of
/// `[0, duration]`, with the first such time; pairs in index order.
///
/// A broad phase ([`candidate_pairs`] on boxes that hold each obstacle over the whole duration)
/// keeps the pairs that can meet; the exact test runs on those only. Pairs it drops cannot
/// overlap at any time, so the result is that of [`overlaps_all_pairs`].
pub fn overlaps<const D: usize>(world: &World<D>) -> Vec<Overlap> {
    let duration = world.time.duration;
    let samples = (world.time.steps() as usize).clamp(1, MAX_SAMPLES);
    let obstacles = &world.obstacles;
    let boxes: Vec<_> = obstacles
        .iter()
        .map(|o| sweep_box(&o.obstacle, duration))
        .collect();
    candidate_pairs(&boxes)
        .into_iter()
        .filter_map(|(i, j)| {
            let (a, b) = (&obstacles[i].obstacle, &obstacles[j].obstacle);
            pair_overlap(a, b, duration, samples).map(|time| Overlap {
                first: i,
                first_name: obstacles[i].name.clone(),
                second: j,
                second_name: obstacles[j].name.clone(),
                time,
            })
        })
        .collect()
}

/// The same answer as [`overlaps`] by testing every pair (quadratic: the reference the broad
/// phase is tested against).
pub fn overlaps_all_pairs<const D: usize>(world: &World<D>) -> Vec<Overlap> {
    let duration = world.time.duration;
    let samples = (world.time.steps() as usize).clamp(1, MAX_SAMPLES);
    let obstacles = &world.obstacles;
    let mut found = Vec::new();
    for i in 0..obstacles.len() {
        for j in i + 1..obstacles.len() {
            let (a, b) = (&obstacles[i].obstacle, &obstacles[j].obstacle);
            if let Some(time) = pair_overlap(a, b, duration, samples) {
                found.push(Overlap {
                    first: i,
                    first_name: obstacles[i].name.clone(),
                    second: j,
                    second_name: obstacles[j].name.clone(),
                    time,
                });
            }
        }
    }
    found
}
