//! The certificate of a whole run: every step interval, every obstacle and wall, and the box.

use nalgebra::SVector;

use super::interval::{IntervalState, Limits, certify, lipschitz_lower_bound};
use super::path::{AgentPath, CertifiedPath};
use super::pointwise::{PointBound, best_bound, rounding, sphere_bound};
use crate::geometry::{Obstacle, ObstacleState};
use crate::oracle::Oracle;
use crate::sim::contact_class::{ContactClass, classify_contact};

/// The most events ([`Event`]) kept for figures; the counts are always complete.
pub const MAX_EVENTS: usize = 10_000;

/// A certified contact: a time where the exact clearance is negative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The instant of the witness, s.
    pub time: f64,
    /// The obstacle (index in the run's obstacle list, walls included).
    pub obstacle: usize,
    /// The penetration depth there, m.
    pub depth: f64,
    /// Passive or active (docs/contacts.md); `None` for a contact at the run's first instant
    /// (no path, hence no velocity).
    pub class: Option<ContactClass>,
}

/// What an interval that is not certified clear holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EventKind {
    /// A certified contact at `time` with `depth`.
    Contact {
        /// The witness instant.
        time: f64,
        /// The depth there.
        depth: f64,
    },
    /// Neither certified clear nor in contact at the bisection limit.
    Undecided,
    /// The agent's ball is not certified inside the bounds over the interval.
    Bounds {
        /// Whether it is certainly outside (an end of the step), not merely undecided.
        outside: bool,
    },
}

/// One step interval `[t0, t1]` that is not certified clear, for one obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Start of the step interval, s.
    pub t0: f64,
    /// End of the step interval, s.
    pub t1: f64,
    /// The obstacle (index; `usize::MAX` for the bounds).
    pub obstacle: usize,
    /// What happened.
    pub kind: EventKind,
}

/// The certificate's findings over a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CertificateFindings {
    /// Step intervals certified (each for every obstacle and wall).
    pub intervals: u64,
    /// What the steps' certificates decided (of the last step; a backend's steps all decide
    /// the same kind of path); `None` before the first step.
    pub certified_path: Option<CertifiedPath>,
    /// The smallest certified lower bound of the clearance over the whole run, and its
    /// obstacle; `None` without obstacles.
    pub certified_min_clearance: Option<(f64, usize)>,
    /// (interval, obstacle) pairs with a certified contact.
    pub contact_intervals: u64,
    /// (interval, obstacle) pairs left undecided.
    pub undecided_intervals: u64,
    /// The earliest contact found.
    pub first_contact: Option<Contact>,
    /// The first undecided (interval, obstacle) pair: `(t0, t1, obstacle)` of the piece.
    pub first_undecided: Option<(f64, f64, usize)>,
    /// Intervals on which the ball is certainly outside the bounds.
    pub bounds_violations: u64,
    /// Intervals on which the ball could not be certified inside the bounds.
    pub bounds_undecided: u64,
    /// Instants evaluated by the bisection (beyond the samples).
    pub evaluations: u64,
    /// The intervals that are not certified clear (at most [`MAX_EVENTS`]).
    pub events: Vec<Event>,
}

impl CertificateFindings {
    /// Whether every interval of every pair was certified clear and inside the bounds.
    pub fn all_clear(&self) -> bool {
        self.contact_intervals == 0
            && self.undecided_intervals == 0
            && self.bounds_violations == 0
            && self.bounds_undecided == 0
    }

    fn push(&mut self, event: Event) {
        if self.events.len() < MAX_EVENTS {
            self.events.push(event);
        }
    }

    fn lower(&mut self, bound: f64, obstacle: usize) {
        if self.certified_min_clearance.is_none_or(|(m, _)| bound < m) {
            self.certified_min_clearance = Some((bound, obstacle));
        }
    }
}

/// `lower − gap`, rounded down.
fn widen_lower(lower: f64, gap: f64) -> f64 {
    lower - gap - 4.0 * f64::EPSILON * (lower.abs() + gap)
}

/// `b` lowered by `gap`; its contact kept only `at_start` (where path and motion coincide).
fn widen(b: PointBound, gap: f64, at_start: bool) -> PointBound {
    if gap == 0.0 {
        return b;
    }
    PointBound {
        lower: widen_lower(b.lower, gap),
        contact: b.contact.filter(|_| at_start),
    }
}

/// The contact with obstacle `i` (`obstacle`) at `time` on `path`, with its class from the
/// closest point of the obstacle to the agent's center at that instant and the agent's velocity
/// there. When the closest-point query gives no answer, the direction from the obstacle's
/// center stands in for it (docs/contacts.md).
fn contact_at<const D: usize>(
    obstacle: &Obstacle<D>,
    path: &AgentPath<D>,
    time: f64,
    i: usize,
    depth: f64,
) -> Contact
where
    ObstacleState<D>: Oracle<D>,
{
    let p = path.position(time);
    let snapshot = obstacle.at(time);
    let n = match snapshot.oracle_closest_points(&p, 0.0) {
        Ok(Some(s)) => p - s.obstacle_point,
        _ => p - snapshot.center,
    };
    Contact {
        time,
        obstacle: i,
        depth,
        class: Some(classify_contact(&path.velocity(time), &n)),
    }
}

/// The end bounds of an obstacle at one sample: the sphere bound always, the exact bound when
/// it was needed.
#[derive(Clone, Copy, Debug)]
struct End {
    sphere: f64,
    exact: Option<PointBound>,
}

/// Certifies step after step of one run (docs/certificate.md).
#[derive(Clone, Debug)]
pub struct Certifier<const D: usize> {
    radius: f64,
    bounds: Option<(SVector<f64, D>, SVector<f64, D>)>,
    limits: Limits,
    /// Angular speed `|ω|` of each obstacle.
    prev: Vec<End>,
    next: Vec<End>,
    /// What was found so far.
    pub findings: CertificateFindings,
}

impl<const D: usize> Certifier<D>
where
    ObstacleState<D>: Oracle<D>,
{
    /// A certifier for a ball of radius `radius` among `obstacles` (walls included), inside
    /// `bounds` (min, max) if any.
    pub fn new(
        obstacles: &[(String, Obstacle<D>)],
        radius: f64,
        bounds: Option<(SVector<f64, D>, SVector<f64, D>)>,
    ) -> Self {
        Self {
            radius,
            bounds,
            limits: Limits::default(),
            prev: Vec::with_capacity(obstacles.len()),
            next: Vec::with_capacity(obstacles.len()),
            findings: CertificateFindings::default(),
        }
    }

    /// The bisection limits in use.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    fn end(&self, o: &Obstacle<D>, st: &ObstacleState<D>, p: &SVector<f64, D>, t: f64) -> End {
        let e = rounding(st, p, self.radius, &o.motion.rounding_scale(t), 0.0);
        End {
            sphere: sphere_bound(st, p, self.radius, e),
            exact: None,
        }
    }

    fn exact(
        &self,
        o: &Obstacle<D>,
        st: &ObstacleState<D>,
        p: &SVector<f64, D>,
        t: f64,
    ) -> PointBound {
        best_bound(st, p, self.radius, &o.motion.rounding_scale(t), 0.0)
    }

    /// Starts the run: the agent at `p` at time `t`, the obstacles in the states `states`.
    /// A contact at this instant is recorded as an interval `[t, t]`.
    pub fn start(
        &mut self,
        obstacles: &[(String, Obstacle<D>)],
        states: &[ObstacleState<D>],
        t: f64,
        p: &SVector<f64, D>,
    ) {
        self.prev.clear();
        for ((_, o), st) in obstacles.iter().zip(states) {
            let mut end = self.end(o, st, p, t);
            if end.sphere <= 0.0 {
                end.exact = Some(self.exact(o, st, p, t));
            }
            self.prev.push(end);
        }
    }

    /// Certifies the step interval `[path.t0, path.t1]`: the agent on `path`, obstacle `i` moving
    /// exactly from `prev[i]` (its state at `t0`) to `next[i]` (at `t1`).
    pub fn step(
        &mut self,
        obstacles: &[(String, Obstacle<D>)],
        prev: &[ObstacleState<D>],
        next: &[ObstacleState<D>],
        path: &AgentPath<D>,
    ) {
        let (t0, t1) = (path.t0, path.t1);
        let (p0, p1) = (path.control[0], path.control[3]);
        let p_err = path.position_rounding();
        // The certified motion is within `gap` of `path`: every bound of the clearance along
        // `path` is lowered by it (the clearance is 1-Lipschitz in the agent's position), and a
        // contact of `path` after `t0` (where the two coincide) is no contact of the motion.
        let gap = path.gap;
        let widen = |b: PointBound, at_start: bool| widen(b, gap, at_start);
        self.findings.intervals += 1;
        self.findings.certified_path = Some(path.certified);
        self.next.clear();
        for (i, (_, o)) in obstacles.iter().enumerate() {
            let end = self.end(o, &next[i], &p1, t1);
            self.next.push(end);
        }
        for (i, (_, obstacle)) in obstacles.iter().enumerate() {
            // An obstacle with a presence interval is certified over the part of the step where
            // it exists, whose ends are interval ends (an obstacle appearing on the agent is a
            // contact at its first instant); absent over the whole step, it has nothing to
            // certify.
            let Some((a, b)) = obstacle.present_within(t0, t1) else {
                continue;
            };
            let whole = a == t0 && b == t1;
            let obstacle_k = obstacle.speed_bound(t0, t1);
            let k = path.speed_bound + obstacle_k;
            let (sa, sb) = (self.prev[i].sphere, self.next[i].sphere);
            let cheap = if !whole {
                f64::NEG_INFINITY
            } else if gap == 0.0 {
                lipschitz_lower_bound(sa, sb, k, t1 - t0)
            } else {
                lipschitz_lower_bound(widen_lower(sa, gap), widen_lower(sb, gap), k, t1 - t0)
            };
            let run_min = self
                .findings
                .certified_min_clearance
                .map_or(f64::INFINITY, |(m, _)| m);
            if cheap > 0.0 && cheap >= run_min {
                continue;
            }
            // The exact bounds at the ends, computed once per sample.
            let r = self.radius;
            let exact = |st: &ObstacleState<D>, p: &SVector<f64, D>, t: f64| {
                best_bound(st, p, r, &obstacle.motion.rounding_scale(t), 0.0)
            };
            let radius = self.radius;
            let mut eval = |t: f64| {
                let scale = obstacle.motion.rounding_scale(t);
                widen(
                    best_bound(&obstacle.at(t), &path.position(t), radius, &scale, p_err),
                    false,
                )
            };
            let ba = if a == t0 {
                let ba = *self.prev[i]
                    .exact
                    .get_or_insert_with(|| exact(&prev[i], &p0, t0));
                widen(ba, true)
            } else {
                eval(a)
            };
            let bb = if b == t1 {
                let bb = *self.next[i]
                    .exact
                    .get_or_insert_with(|| exact(&next[i], &p1, t1));
                widen(bb, false)
            } else {
                eval(b)
            };
            // Each piece is re-bounded: the agent's speed over the piece, the obstacle's over
            // the step.
            let piece_k = |a: f64, b: f64| path.speed_bound_on(a, b) + obstacle_k;
            let (state, evaluations) =
                certify((a, ba), (b, bb), &piece_k, run_min, &self.limits, &mut eval);
            self.findings.evaluations += u64::from(evaluations);
            let f = &mut self.findings;
            f.lower(state.lower_bound().max(cheap), i);
            match state {
                IntervalState::Clear { .. } => {}
                IntervalState::Contact { time, depth, .. } => {
                    f.contact_intervals += 1;
                    if f.first_contact.is_none_or(|c| time < c.time) {
                        f.first_contact = Some(contact_at(obstacle, path, time, i, depth));
                    }
                    f.push(Event {
                        t0,
                        t1,
                        obstacle: i,
                        kind: EventKind::Contact { time, depth },
                    });
                }
                IntervalState::Undecided { piece, .. } => {
                    f.undecided_intervals += 1;
                    f.first_undecided.get_or_insert((piece.0, piece.1, i));
                    f.push(Event {
                        t0,
                        t1,
                        obstacle: i,
                        kind: EventKind::Undecided,
                    });
                }
            }
        }
        self.check_bounds(path);
        std::mem::swap(&mut self.prev, &mut self.next);
    }

    /// Whether the ball stays inside the bounds over the step of `path` (an event if not).
    fn check_bounds(&mut self, path: &AgentPath<D>) {
        let (t0, t1) = (path.t0, path.t1);
        if let Some((min, max)) = &self.bounds {
            match path.within_box(min, max, self.radius) {
                Some(true) => {}
                verdict => {
                    let outside = verdict == Some(false);
                    if outside {
                        self.findings.bounds_violations += 1;
                    } else {
                        self.findings.bounds_undecided += 1;
                    }
                    self.findings.push(Event {
                        t0,
                        t1,
                        obstacle: usize::MAX,
                        kind: EventKind::Bounds { outside },
                    });
                }
            }
        }
    }

    /// Records a run without any step (it ended at its first sample): the contacts found by
    /// [`Certifier::start`] at that instant, and the instant's lower bounds.
    pub fn finish_without_steps(&mut self, t: f64) {
        for i in 0..self.prev.len() {
            let end = self.prev[i];
            let (lower, contact) = match end.exact {
                Some(b) => (b.lower.max(end.sphere), b.contact),
                None => (end.sphere, None),
            };
            self.findings.lower(lower, i);
            if let Some(depth) = contact {
                self.findings.contact_intervals += 1;
                self.findings.first_contact.get_or_insert(Contact {
                    time: t,
                    obstacle: i,
                    depth,
                    class: None,
                });
                self.findings.push(Event {
                    t0: t,
                    t1: t,
                    obstacle: i,
                    kind: EventKind::Contact { time: t, depth },
                });
            } else if lower <= 0.0 {
                self.findings.undecided_intervals += 1;
                self.findings.first_undecided.get_or_insert((t, t, i));
                self.findings.push(Event {
                    t0: t,
                    t1: t,
                    obstacle: i,
                    kind: EventKind::Undecided,
                });
            }
        }
    }
}
