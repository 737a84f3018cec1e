//! The answers of the oracle's queries, in nalgebra terms, for both dimensions.
//!
//! The agent is the ball `B(P, r)` (a point when `r = 0`); the obstacle is a convex set `E`
//! known only through its support function `h_E(n) = max_{x∈E} n·x`. For a unit direction `n`
//! (from the agent toward the obstacle) the *separation along n* is
//!
//! `sep(n) = min_{x∈E} n·x − max_{y∈B} n·y = −h_E(−n) − n·P − r`,
//!
//! and for convex sets `clearance = max_n sep(n)` when they are disjoint, while the penetration
//! depth (the shortest translation that separates them) is `depth = min_n (−sep(n))` when they
//! overlap. Hence every direction gives a certified *lower bound* of the clearance, and a
//! certified *upper bound* of the depth; the oracle reports these bounds next to parry's
//! GJK/EPA answers so that the accuracy of each answer is known, not assumed.

use nalgebra::SVector;

/// GJK's closest points between the agent and an obstacle, with certified bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Separation<const D: usize> {
    /// GJK's clearance `‖obstacle_point − agent_point‖`: the distance between two points of the
    /// two sets, hence never below the true clearance (up to rounding).
    pub distance: f64,
    /// `max sep(n)` over GJK's final direction and the witness direction, minus a rounding
    /// allowance: a certified lower bound of the true clearance. `distance − lower_bound` is
    /// the accuracy of this answer.
    pub lower_bound: f64,
    /// `distance` plus the same rounding allowance: a certified upper bound.
    pub upper_bound: f64,
    /// GJK's witness point in the agent's ball (world frame).
    pub agent_point: SVector<f64, D>,
    /// GJK's witness point in the obstacle (world frame), near its boundary.
    pub obstacle_point: SVector<f64, D>,
    /// Unit direction from `agent_point` toward `obstacle_point` (GJK's separating direction
    /// if the two points coincide).
    pub normal: SVector<f64, D>,
}

/// The agent overlaps the obstacle (GJK found the origin inside the Minkowski difference).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration<const D: usize> {
    /// EPA's raw depth `(q1 − q2)·n` from its witness points `q1` (agent), `q2` (obstacle) and
    /// normal `n`, before the trust test; `None` if EPA gave no answer. For measurements only:
    /// use `depth`.
    pub epa_depth: Option<f64>,
    /// EPA's penetration depth, only when it passed the trust test (see
    /// [`crate::oracle`], "What the oracle trusts"); `None` when EPA failed or was caught
    /// returning a depth that a probe direction proves too large.
    pub depth: Option<f64>,
    /// `min (−sep(n))` over the probe directions (EPA's normal, `±` the obstacle's local axes,
    /// the center-to-agent direction) plus a rounding allowance: a certified upper bound of the
    /// true depth, available even when EPA is not trusted.
    pub depth_upper_bound: f64,
    /// EPA's unit normal (from the agent toward the obstacle), when `depth` is trusted.
    pub normal: Option<SVector<f64, D>>,
}

/// The signed clearance of the agent to one obstacle, as far as GJK/EPA can tell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clearance<const D: usize> {
    /// Certified disjoint: `lower_bound > 0`.
    Separated(Separation<D>),
    /// GJK returned closest points but could not certify a positive gap (`lower_bound ≤ 0`):
    /// the true signed clearance lies in `[lower_bound, upper_bound]`, both tiny.
    Touching(Separation<D>),
    /// GJK found an overlap.
    Penetrating(Penetration<D>),
}

impl<const D: usize> Clearance<D> {
    /// One signed number (negative means penetration): the GJK distance when separated or
    /// touching; `−depth` when EPA is trusted; otherwise `−depth_upper_bound`, the deepest
    /// penetration consistent with the probes (conservative: never reports less penetration
    /// than there is).
    pub fn signed(&self) -> f64 {
        match self {
            Clearance::Separated(s) | Clearance::Touching(s) => s.distance,
            Clearance::Penetrating(p) => -p.depth.unwrap_or(p.depth_upper_bound),
        }
    }

    /// Whether GJK found an overlap.
    pub fn is_penetrating(&self) -> bool {
        matches!(self, Clearance::Penetrating(_))
    }

    /// A certified interval `[lo, hi]` for the true signed clearance: `[lower_bound,
    /// upper_bound]` when GJK gave closest points, `[−depth_upper_bound, 0]` when overlapping.
    pub fn bounds(&self) -> (f64, f64) {
        match self {
            Clearance::Separated(s) | Clearance::Touching(s) => (s.lower_bound, s.upper_bound),
            Clearance::Penetrating(p) => (-p.depth_upper_bound, 0.0),
        }
    }
}

/// The swept test of one step: does the agent's ball, moving linearly from `P0` to `P1`,
/// meet the obstacle translating by its own displacement over the same step?
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sweep<const D: usize> {
    /// No contact during the step.
    Clear,
    /// The ball already overlaps the obstacle at the start of the step.
    StartsIntersecting,
    /// First contact at the fraction `toi ∈ [0, 1]` of the step.
    Hit {
        /// Time of impact as a fraction of the step (`t0 + toi·dt`).
        toi: f64,
        /// Agent's center at impact: `P0 + toi (P1 − P0)`.
        agent_center: SVector<f64, D>,
        /// The contact point on the obstacle at impact (world frame).
        contact_point: SVector<f64, D>,
        /// Unit normal at the contact, from the agent toward the obstacle.
        normal: SVector<f64, D>,
    },
}

impl<const D: usize> Sweep<D> {
    /// Whether the agent touches the obstacle at some time of the step.
    pub fn collides(&self) -> bool {
        !matches!(self, Sweep::Clear)
    }
}
