//! The oracle's queries, written once and compiled per dimension (by [`super`]): parry's
//! GJK, EPA and GJK ray cast on support functions, nothing else.
//!
//! Every `*_with` function takes the obstacle as a [`SupportMap`] only, so it cannot reach a
//! point projection (in particular not the analytic routine behind the shapes' `PointQuery`).
//! The nalgebra-facing functions build the exact support-map shape and pose of an
//! [`ObstacleState`] and call them.

use nalgebra::SVector;
use parry::math::{Pose, Real, Vector};
use parry::query::epa::EPA;
use parry::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry::shape::{Ball, Capsule, SupportMap};

use super::{DIM, LOCAL_AXES, ObstacleShape, parry, to_glam, to_na};
use crate::geometry::ObstacleState;
use crate::oracle::error::OracleError;
use crate::oracle::results::{Clearance, Penetration, Separation, Sweep};

/// Relative rounding allowance of the certified bounds: `ROUNDING · scale`, with `scale` the
/// magnitude of the coordinates entering the dot products (16 ulps; a dot product of `DIM`
/// terms of exact support points is off by at most a few ulps of `scale`).
pub const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// Relative tolerance of the EPA trust test (see [`crate::oracle`], "What the oracle trusts"):
/// EPA's depth must agree with the support value along its own normal, and must not exceed the
/// best probe, to within `EPA_TOLERANCE · scale`.
pub const EPA_TOLERANCE: f64 = 1e-9;

fn check_radius(radius: Real) -> Result<(), OracleError> {
    if radius >= 0.0 && radius.is_finite() {
        Ok(())
    } else {
        Err(OracleError::BadRadius(radius))
    }
}

fn check_finite(v: Vector, what: &'static str) -> Result<(), OracleError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(OracleError::NonFinite { what })
    }
}

/// The obstacle's pose relative to the frame of the agent's ball (translated to `p`, not
/// rotated): `x ↦ (c − p) + Q x`.
fn relative_pose(pose: &Pose, p: Vector) -> Pose {
    Pose::from_parts(pose.translation - p, pose.rotation)
}

/// `sep(n) = n·σ_E(−n) − r` in the ball's frame (ball at the origin), and the magnitude of the
/// coordinates involved, for the rounding allowance: the obstacle's center `‖c − p‖` (whose
/// subtraction and whose sum with the rotated local support point round at that scale), the
/// local support point `‖σ − (c − p)‖`, and `r`.
fn separation_along<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    radius: Real,
    n: Vector,
) -> (Real, Real) {
    let s = shape.support_point_toward(pos12, -n);
    let t = pos12.translation.length();
    (
        n.dot(s) - radius,
        t + (s - pos12.translation).length() + radius,
    )
}

/// GJK between the ball (radius `radius`, at the origin) and the obstacle at `pos12`, with
/// parry's own initial direction (as `distance_support_map_support_map`).
fn run_gjk<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    ball: &Ball,
    exact_dist: bool,
    simplex: &mut VoronoiSimplex,
) -> GJKResult {
    let init = (-pos12.translation).try_normalize().unwrap_or(Vector::X);
    run_gjk_from(shape, pos12, ball, exact_dist, simplex, init)
}

/// As [`run_gjk`], with the initial direction `init` (unit, from the agent toward the obstacle).
fn run_gjk_from<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    ball: &Ball,
    exact_dist: bool,
    simplex: &mut VoronoiSimplex,
    init: Vector,
) -> GJKResult {
    simplex.reset(CsoPoint::from_shapes(pos12, ball, shape, init));
    let max_dist = if exact_dist { Real::MAX } else { 0.0 };
    gjk::closest_points(pos12, ball, shape, max_dist, exact_dist, simplex)
}

/// Turns GJK's witnesses `p1` (ball) and `p2` (obstacle), both in the ball's frame, and its
/// direction `dir` into a [`Separation`] with certified bounds.
fn separation<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    radius: Real,
    p: Vector,
    (p1, p2, dir): (Vector, Vector, Vector),
) -> Separation<DIM> {
    let gap = p2 - p1;
    let distance = gap.length();
    let normal = gap.try_normalize().unwrap_or(dir);
    let (sep_normal, scale_normal) = separation_along(shape, pos12, radius, normal);
    let (sep_dir, scale_dir) = separation_along(shape, pos12, radius, dir);
    let slack = ROUNDING * (scale_normal.max(scale_dir) + p1.length() + p2.length());
    Separation {
        distance,
        lower_bound: sep_normal.max(sep_dir) - slack,
        upper_bound: distance + slack,
        agent_point: to_na(p1 + p),
        obstacle_point: to_na(p2 + p),
        normal: to_na(normal),
    }
}

/// What the exact-distance GJK concluded.
enum GjkDistance {
    /// Closest points, with certified bounds.
    Separated(Separation<DIM>),
    /// The origin is inside the Minkowski difference; GJK's final simplex (for EPA).
    Intersecting(Box<VoronoiSimplex>),
}

/// GJK's relative stopping tolerance `√(10 ε)` (parry's `gjk::eps_tol().sqrt()`): when GJK
/// stops on it, `distance − lower_bound ≤ GJK_TOLERANCE · distance`.
pub const GJK_TOLERANCE: f64 = 4.712160915387242e-8;

/// How many times GJK is restarted from its own final direction when it stopped (stagnation)
/// with a certified bracket wider than [`GJK_TOLERANCE`].
pub const GJK_RESTARTS: usize = 2;

/// The exact-distance GJK between the ball and the obstacle, restarted (fresh simplex, initial
/// direction = the previous normal) up to [`GJK_RESTARTS`] times while its certified bracket is
/// wider than GJK's own tolerance. The bounds of all runs are combined (each is certified), the
/// witnesses are those of the smallest upper bound.
fn gjk_distance<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    radius: Real,
    p: Vector,
) -> Option<GjkDistance> {
    let ball = Ball::new(radius);
    let mut simplex = VoronoiSimplex::new();
    let mut best = match run_gjk(shape, pos12, &ball, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, dir) => separation(shape, pos12, radius, p, (p1, p2, dir)),
        GJKResult::Intersection => return Some(GjkDistance::Intersecting(Box::new(simplex))),
        GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => return None,
    };
    for _ in 0..GJK_RESTARTS {
        let slack = best.upper_bound - best.distance;
        if best.upper_bound - best.lower_bound <= GJK_TOLERANCE * best.distance + 2.0 * slack {
            break;
        }
        let init = to_glam(&best.normal);
        if let GJKResult::ClosestPoints(p1, p2, dir) =
            run_gjk_from(shape, pos12, &ball, true, &mut simplex, init)
        {
            let s = separation(shape, pos12, radius, p, (p1, p2, dir));
            let lower_bound = best.lower_bound.max(s.lower_bound);
            if s.upper_bound < best.upper_bound {
                best = s;
            }
            best.lower_bound = lower_bound;
        }
    }
    Some(GjkDistance::Separated(best))
}

/// EPA on GJK's final simplex, checked against the probe directions.
fn penetration<G: ?Sized + SupportMap>(
    shape: &G,
    pos12: &Pose,
    ball: &Ball,
    simplex: &VoronoiSimplex,
) -> Penetration<DIM> {
    let radius = ball.radius;
    // depth(n) = −sep(n) ≥ true depth for every unit n.
    let depth_along = |n: Vector| {
        let (sep, scale) = separation_along(shape, pos12, radius, n);
        (-sep, scale)
    };
    let mut best = Real::MAX;
    let mut scale: Real = radius;
    let mut probes: Vec<Vector> = Vec::with_capacity(2 * DIM + 3);
    for axis in LOCAL_AXES {
        let n = pos12.rotation * axis;
        probes.push(n);
        probes.push(-n);
    }
    probes.extend(pos12.translation.try_normalize());
    let epa = EPA::new().closest_points(pos12, ball, shape, simplex);
    let epa = epa.and_then(|(q1, q2, n)| {
        let n = n.try_normalize()?;
        (q1.is_finite() && q2.is_finite()).then_some(((q1 - q2).dot(n), n))
    });
    // EPA's normal, and its opposite (EPA's known failure is the far side of a flat shape).
    probes.extend(epa.map(|(_, n)| n));
    probes.extend(epa.map(|(_, n)| -n));
    for n in probes {
        let (d, s) = depth_along(n);
        best = best.min(d);
        scale = scale.max(s);
    }
    let trusted = epa.filter(|&(depth_epa, n)| {
        let (depth_n, _) = depth_along(n);
        let tol = EPA_TOLERANCE * scale;
        let consistent = (depth_epa - depth_n).abs() <= tol;
        let not_refuted = depth_epa <= best + tol;
        consistent && not_refuted && depth_epa >= -tol
    });
    Penetration {
        epa_depth: epa.map(|(d, _)| d),
        depth: trusted.map(|(d, _)| d.max(0.0)),
        depth_upper_bound: best + ROUNDING * scale,
        normal: trusted.map(|(_, n)| to_na(n)),
    }
}

/// The clearance of the ball `B(p, radius)` to the obstacle `shape` placed at `pose`
/// (world frame): GJK's closest points with certified bounds when GJK separates them
/// ([`Clearance::Separated`] if the lower bound is positive, [`Clearance::Touching`]
/// otherwise), EPA's depth checked by probes when GJK finds an overlap.
pub fn clearance_with<G: ?Sized + SupportMap>(
    shape: &G,
    pose: &Pose,
    p: Vector,
    radius: Real,
) -> Result<Clearance<DIM>, OracleError> {
    check_radius(radius)?;
    check_finite(p, "agent position")?;
    let pos12 = relative_pose(pose, p);
    match gjk_distance(shape, &pos12, radius, p) {
        Some(GjkDistance::Separated(s)) => Ok(if s.lower_bound > 0.0 {
            Clearance::Separated(s)
        } else {
            Clearance::Touching(s)
        }),
        Some(GjkDistance::Intersecting(simplex)) => Ok(Clearance::Penetrating(penetration(
            shape,
            &pos12,
            &Ball::new(radius),
            &simplex,
        ))),
        None => Err(OracleError::NoConvergence { query: "clearance" }),
    }
}

/// GJK's closest points between the ball `B(p, radius)` and the obstacle, with certified
/// bounds; `None` when GJK finds an overlap (no EPA is run).
pub fn closest_points_with<G: ?Sized + SupportMap>(
    shape: &G,
    pose: &Pose,
    p: Vector,
    radius: Real,
) -> Result<Option<Separation<DIM>>, OracleError> {
    check_radius(radius)?;
    check_finite(p, "agent position")?;
    let pos12 = relative_pose(pose, p);
    match gjk_distance(shape, &pos12, radius, p) {
        Some(GjkDistance::Separated(s)) => Ok(Some(s)),
        Some(GjkDistance::Intersecting(_)) => Ok(None),
        None => Err(OracleError::NoConvergence {
            query: "closest points",
        }),
    }
}

/// Whether the ball `B(p, radius)` overlaps the obstacle, by GJK's boolean test (which stops at
/// the first separating direction). A "disjoint" answer is accepted only when the separating
/// direction is verified (`sep(n) > 0`); otherwise the exact-distance GJK of
/// [`clearance_with`] decides (`true` iff it finds an overlap).
pub fn intersects_with<G: ?Sized + SupportMap>(
    shape: &G,
    pose: &Pose,
    p: Vector,
    radius: Real,
) -> Result<bool, OracleError> {
    check_radius(radius)?;
    check_finite(p, "agent position")?;
    let ball = Ball::new(radius);
    let pos12 = relative_pose(pose, p);
    let mut simplex = VoronoiSimplex::new();
    match run_gjk(shape, &pos12, &ball, false, &mut simplex) {
        GJKResult::Intersection => Ok(true),
        GJKResult::NoIntersection(dir) | GJKResult::Proximity(dir)
            if dir.try_normalize().is_some_and(|n| {
                let (sep, scale) = separation_along(shape, &pos12, radius, n);
                sep > ROUNDING * scale
            }) =>
        {
            Ok(false)
        }
        _ => {
            let mut simplex = VoronoiSimplex::new();
            match run_gjk(shape, &pos12, &ball, true, &mut simplex) {
                GJKResult::Intersection => Ok(true),
                GJKResult::ClosestPoints(..) => Ok(false),
                _ => Err(OracleError::NoConvergence {
                    query: "intersection",
                }),
            }
        }
    }
}

/// The swept test of one step: the ball of radius `radius` moves linearly from `p0` to `p1`
/// while the obstacle translates by `obstacle_displacement` (its rotation and semi-axes frozen
/// at `pose` / `shape`, the start of the step).
///
/// In the obstacle's frame the ball moves by `d = (p1 − p0) − obstacle_displacement`, so it
/// meets the obstacle during the step iff the capsule `{p0 + t d : t ∈ [0, 1]} ⊕ B(radius)`
/// meets the obstacle at its start pose. That is decided by GJK between the capsule and the
/// obstacle (a "clear" answer requires a certified positive lower bound, so a thin wall
/// crossed within one step, with both end points outside, is caught); the time of impact is
/// then parry's GJK ray cast on the Minkowski difference (`gjk::directional_distance`, the
/// core of `cast_shapes`).
pub fn sweep_with<G: ?Sized + SupportMap>(
    shape: &G,
    pose: &Pose,
    obstacle_displacement: Vector,
    p0: Vector,
    p1: Vector,
    radius: Real,
) -> Result<Sweep<DIM>, OracleError> {
    check_radius(radius)?;
    check_finite(p0, "start position")?;
    check_finite(p1, "end position")?;
    check_finite(obstacle_displacement, "obstacle displacement")?;
    if intersects_with(shape, pose, p0, radius)? {
        return Ok(Sweep::StartsIntersecting);
    }
    let d = (p1 - p0) - obstacle_displacement;
    let pos12 = relative_pose(pose, p0);
    let capsule = Capsule::new(Vector::ZERO, d, radius);
    let init = (-pos12.translation).try_normalize().unwrap_or(Vector::X);
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(&pos12, &capsule, shape, init));
    let touching = match gjk::closest_points(&pos12, &capsule, shape, Real::MAX, true, &mut simplex)
    {
        GJKResult::ClosestPoints(w1, w2, dir) => {
            let (sep, scale) = separation_along(shape, &pos12, 0.0, dir);
            // sep(dir) of the capsule: subtract its support value along dir.
            let reach = capsule.local_support_point_toward(dir).dot(dir);
            let slack = ROUNDING * (scale + reach.abs() + w1.length() + w2.length());
            if sep - reach > slack {
                return Ok(Sweep::Clear);
            }
            Some((w1, w2))
        }
        GJKResult::Intersection => None,
        GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => {
            return Err(OracleError::NoConvergence { query: "sweep" });
        }
    };
    let ball = Ball::new(radius);
    let mut simplex = VoronoiSimplex::new();
    let cast = gjk::directional_distance(&pos12, &ball, shape, -d, &mut simplex)
        .filter(|(toi, ..)| *toi <= 1.0);
    let (toi, normal, contact) = match (cast, touching) {
        (Some((toi, n, _, w2)), _) if toi > 0.0 => (toi, n, w2 + obstacle_displacement * toi),
        (Some((_, n, _, _)), _) => {
            // Touching at the start and moving in: parry gives no witnesses at toi = 0.
            match closest_points_with(shape, pose, p0, radius)? {
                Some(s) => (0.0, n, to_glam(&s.obstacle_point) - p0),
                None => return Ok(Sweep::StartsIntersecting),
            }
        }
        (None, Some((w1, w2))) => {
            // Grazing within GJK's tolerance (the capsule touches, the ray cast misses): the
            // time of the capsule's witness along the segment.
            let len2 = d.length_squared();
            let t = if len2 > 0.0 {
                (w1.dot(d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let n = (w2 - w1).try_normalize().unwrap_or(Vector::X);
            (t, n, w2 + obstacle_displacement * t)
        }
        (None, None) => {
            return Err(OracleError::NoConvergence {
                query: "sweep time of impact",
            });
        }
    };
    Ok(Sweep::Hit {
        toi,
        agent_center: to_na(p0 + (p1 - p0) * toi),
        contact_point: to_na(p0 + contact),
        normal: to_na(normal),
    })
}

/// [`clearance_with`] for an obstacle snapshot and an agent at `p` (world frame).
pub fn clearance(
    state: &ObstacleState<DIM>,
    p: &SVector<f64, DIM>,
    radius: f64,
) -> Result<Clearance<DIM>, OracleError> {
    let (shape, pose) = ObstacleShape::from_state(state)?;
    clearance_with(&shape, &pose, to_glam(p), radius)
}

/// [`closest_points_with`] for an obstacle snapshot and an agent at `p` (world frame).
pub fn closest_points(
    state: &ObstacleState<DIM>,
    p: &SVector<f64, DIM>,
    radius: f64,
) -> Result<Option<Separation<DIM>>, OracleError> {
    let (shape, pose) = ObstacleShape::from_state(state)?;
    closest_points_with(&shape, &pose, to_glam(p), radius)
}

/// [`intersects_with`] for an obstacle snapshot and an agent at `p` (world frame).
pub fn intersects(
    state: &ObstacleState<DIM>,
    p: &SVector<f64, DIM>,
    radius: f64,
) -> Result<bool, OracleError> {
    let (shape, pose) = ObstacleShape::from_state(state)?;
    intersects_with(&shape, &pose, to_glam(p), radius)
}

/// [`sweep_with`] over one step of length `dt` starting at the snapshot `state` (time t0):
/// the obstacle translates by `v·dt` (`state.velocity`), its rotation and semi-axes stay those
/// of `state`; the agent moves from `p0` to `p1`.
pub fn sweep(
    state: &ObstacleState<DIM>,
    p0: &SVector<f64, DIM>,
    p1: &SVector<f64, DIM>,
    radius: f64,
    dt: f64,
) -> Result<Sweep<DIM>, OracleError> {
    if !(dt.is_finite() && dt >= 0.0) {
        return Err(OracleError::NonFinite { what: "time step" });
    }
    let (shape, pose) = ObstacleShape::from_state(state)?;
    let displacement = to_glam(&state.velocity) * dt;
    sweep_with(
        &shape,
        &pose,
        displacement,
        to_glam(p0),
        to_glam(p1),
        radius,
    )
}
