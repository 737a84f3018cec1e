//! The agent's motion inside one step, as the backend makes it.
//!
//! - Rapier (and any backend whose position update is `P₁ = P₀ + h·V₁`): the straight segment
//!   `P(s) = P₀ + s (P₁ − P₀)`, `s = (t − t₀)/h`, travelled at the constant speed `‖P₁ − P₀‖/h`.
//! - The RK4 backend: the cubic Hermite interpolant of the two RK4 states, the Bézier curve with
//!   control points `b₀ = P₀`, `b₁ = P₀ + h V₀/3`, `b₂ = P₁ − h V₁/3`, `b₃ = P₁`. Its velocity
//!   is the quadratic Bézier curve with control points `3(b_{i+1} − b_i)/h`, so by the convex
//!   hull property its speed is at most `max_i 3‖b_{i+1} − b_i‖/h` over the whole step.
//!
//! Both are curves whose control points bound them: the segment's and the cubic's convex hulls
//! contain the whole in-step path, which decides the bounds check.
//!
//! The segment is the motion Rapier and Euler make. The Hermite is not the motion the RK4 step
//! approximates, the exact closed loop from `(P₀, V₀)` over the step: with an acceleration
//! bound `‖P̈‖ ≤ ū` (the world's `max_input`, which every controller saturates to) the two are
//! at most [`AgentPath::gap`] apart (docs/certificate.md, "The RK4 backend's in-step motion"),
//! and the certificate decides the closed loop by widening every bound by it; without one
//! only the Hermite is certified ([`CertifiedPath`]).

use nalgebra::SVector;

use crate::geometry::motion::hermite::hermite_bezier;

/// The unit roundoff of f64.
const EPS: f64 = f64::EPSILON;

/// How the agent moves between two samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InStep {
    /// A straight segment at constant speed (Rapier, explicit Euler).
    Segment,
    /// The cubic Hermite interpolant of the two states (RK4).
    Hermite,
}

/// What the certificate of a step decides: the path it follows, named as `report.json`'s
/// `certified_path`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CertifiedPath {
    /// The straight segment, the backend's own motion (Rapier, Euler): `"segment"`.
    Segment,
    /// The cubic Hermite interpolant of the RK4 states only, not the exact closed loop
    /// between them (no acceleration bound): `"hermite"`.
    Hermite,
    /// The exact closed loop from each sample over its step, the Hermite widened by the gap
    /// bound (an acceleration bound `ū`): `"closed_loop"`.
    ClosedLoop,
}

impl CertifiedPath {
    /// The name in `report.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            CertifiedPath::Segment => "segment",
            CertifiedPath::Hermite => "hermite",
            CertifiedPath::ClosedLoop => "closed_loop",
        }
    }
}

/// The agent's path over one step `[t0, t0 + h]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentPath<const D: usize> {
    /// Start of the step.
    pub t0: f64,
    /// End of the step.
    pub t1: f64,
    /// Length of the step, `t1 − t0`.
    pub h: f64,
    /// Bézier control points (a segment is the cubic with `b₁, b₂` on the chord).
    pub control: [SVector<f64, D>; 4],
    /// The kind of in-step motion.
    pub kind: InStep,
    /// Upper bound of the agent's speed over the step (rounded up).
    pub speed_bound: f64,
    /// Upper bound of the distance between this path and the motion certified over the step
    /// (0: the path is that motion; see [`AgentPath::with_acceleration_bound`]).
    pub gap: f64,
    /// What the certificate of this step decides.
    pub certified: CertifiedPath,
}

impl<const D: usize> AgentPath<D> {
    /// The path of the step `[t0, t1]` from `(p0, v0)` at `t0` to `(p1, v1)` at `t1`.
    pub fn new(
        kind: InStep,
        t0: f64,
        t1: f64,
        (p0, v0): (SVector<f64, D>, SVector<f64, D>),
        (p1, v1): (SVector<f64, D>, SVector<f64, D>),
    ) -> Self {
        let h = t1 - t0;
        let (control, speed) = match kind {
            InStep::Segment => {
                let d = p1 - p0;
                ([p0, p0 + d / 3.0, p1 - d / 3.0, p1], d.norm() / h)
            }
            InStep::Hermite => {
                let [_, b1, b2, _] = hermite_bezier((p0, v0), (p1, v1), h);
                let mid = 3.0 * (b2 - b1).norm() / h;
                ([p0, b1, b2, p1], v0.norm().max(v1.norm()).max(mid))
            }
        };
        Self {
            t0,
            t1,
            h,
            control,
            kind,
            speed_bound: speed * (1.0 + 16.0 * EPS),
            gap: 0.0,
            certified: match kind {
                InStep::Segment => CertifiedPath::Segment,
                InStep::Hermite => CertifiedPath::Hermite,
            },
        }
    }

    /// With the acceleration bound `‖P̈‖ ≤ a` of the exact motion (`None`: unknown), a Hermite
    /// path certifies the exact closed loop from `(P₀, V₀)`: `e = P − H` has `e(t₀) = 0`,
    /// `ė(t₀) = 0` and `‖ë‖ ≤ a + max ‖Ḧ‖`, so `‖e(t)‖ ≤ (a + max ‖Ḧ‖) (t − t₀)²/2 ≤ gap`, where
    /// `Ḧ` is linear in `t` between `6 (b₀ − 2 b₁ + b₂)/h²` and `6 (b₁ − 2 b₂ + b₃)/h²`
    /// (docs/certificate.md). A segment is the backend's own motion and is left as it is.
    pub fn with_acceleration_bound(mut self, a: Option<f64>) -> Self {
        if let (InStep::Hermite, Some(a)) = (self.kind, a) {
            let [b0, b1, b2, b3] = self.control;
            let h2 = self.h * self.h;
            let m = (6.0 * (b0 - b1 * 2.0 + b2).norm() / h2)
                .max(6.0 * (b1 - b2 * 2.0 + b3).norm() / h2);
            // Rounding: `r` bounds a control point's error, so `m` is off by at most `6 r/h²`
            // (adding `3 r` to the gap) and `ė(t₀) = V₀ − 3 (b₁ − b₀)/h` is at most `3 r/h`
            // (adding `3 r` over the step).
            let r = self.position_rounding();
            let gap = ((a + m) * h2 * 0.5 + 6.0 * r) * (1.0 + 32.0 * EPS);
            if gap.is_finite() {
                self.gap = gap;
                self.certified = CertifiedPath::ClosedLoop;
            }
        }
        self
    }

    /// Upper bound of the agent's speed over the piece `[a, b]` of the step (rounded up; at
    /// most [`AgentPath::speed_bound`]). The Hermite's velocity is the quadratic Bézier curve
    /// with control points `qᵢ = 3 (bᵢ₊₁ − bᵢ)/h`; on `[u, w]` (in `s`) it is the quadratic with
    /// control points `B(u, u)`, `B(u, w)`, `B(w, w)` of its blossom `B(x, y) = (1−x)(1−y) q₀
    /// + ((1−x) y + x (1−y)) q₁ + x y q₂`, whose convex hull holds the piece's velocities.
    pub fn speed_bound_on(&self, a: f64, b: f64) -> f64 {
        if self.kind == InStep::Segment || (a <= self.t0 && b >= self.t1) {
            return self.speed_bound;
        }
        let [b0, b1, b2, b3] = self.control;
        let k = 3.0 / self.h;
        let q = [(b1 - b0) * k, (b2 - b1) * k, (b3 - b2) * k];
        // `s` of the piece's ends, widened outward by their rounding: `t − t₀` loses an ulp of
        // `|t|`, the division and the blossom's products a few ulps of `s ∈ [0, 1]`.
        let slack = 4.0 * EPS * (self.t0.abs() + self.t1.abs()) / self.h + 4.0 * EPS;
        let u = ((a - self.t0) / self.h - slack).max(0.0);
        let w = ((b - self.t0) / self.h + slack).min(1.0);
        if !(u <= w) {
            return self.speed_bound;
        }
        let blossom = |x: f64, y: f64| {
            q[0] * ((1.0 - x) * (1.0 - y)) + q[1] * ((1.0 - x) * y + x * (1.0 - y)) + q[2] * (x * y)
        };
        let m = [blossom(u, u), blossom(u, w), blossom(w, w)]
            .iter()
            .map(|r| r.norm())
            .fold(0.0, f64::max);
        let rounding = 8.0 * EPS * (q[0].norm() + q[1].norm() + q[2].norm());
        ((m + rounding) * (1.0 + 16.0 * EPS)).min(self.speed_bound)
    }

    /// The agent's position at time `t ∈ [t0, t0 + h]` (exact at the two ends).
    pub fn position(&self, t: f64) -> SVector<f64, D> {
        let [b0, b1, b2, b3] = self.control;
        if t <= self.t0 {
            return b0;
        }
        if t >= self.t1 {
            return b3;
        }
        let s = ((t - self.t0) / self.h).clamp(0.0, 1.0);
        match self.kind {
            InStep::Segment => b0 + (b3 - b0) * s,
            InStep::Hermite => {
                // de Casteljau.
                let l = |a: &SVector<f64, D>, b: &SVector<f64, D>| a + (b - a) * s;
                let (c0, c1, c2) = (l(&b0, &b1), l(&b1, &b2), l(&b2, &b3));
                let (d0, d1) = (l(&c0, &c1), l(&c1, &c2));
                l(&d0, &d1)
            }
        }
    }

    /// The agent's velocity at time `t ∈ [t0, t0 + h]`: the derivative of the path,
    /// `3 [(1−s)² (b₁ − b₀) + 2 (1−s) s (b₂ − b₁) + s² (b₃ − b₂)] / h` (of a cubic Bézier curve
    /// in `s = (t − t0)/h`), `(b₃ − b₀)/h` on a segment.
    pub fn velocity(&self, t: f64) -> SVector<f64, D> {
        let [b0, b1, b2, b3] = self.control;
        match self.kind {
            InStep::Segment => (b3 - b0) / self.h,
            InStep::Hermite => {
                let s = ((t - self.t0) / self.h).clamp(0.0, 1.0);
                let r = 1.0 - s;
                ((b1 - b0) * (r * r) + (b2 - b1) * (2.0 * r * s) + (b3 - b2) * (s * s))
                    * (3.0 / self.h)
            }
        }
    }

    /// An absolute bound of the rounding of [`AgentPath::position`] (a few ulps of the
    /// control points' magnitude).
    pub fn position_rounding(&self) -> f64 {
        let m = self.control.iter().map(|b| b.norm()).fold(0.0, f64::max);
        16.0 * EPS * m
    }

    /// Whether the whole in-step path keeps the ball of radius `radius` inside the box
    /// `[min, max]`: `Some(true)` if every control point does (the convex hull contains the
    /// path), `Some(false)` if an end of the step does not, `None` if neither can be shown.
    pub fn within_box(
        &self,
        min: &SVector<f64, D>,
        max: &SVector<f64, D>,
        radius: f64,
    ) -> Option<bool> {
        let inside = |p: &SVector<f64, D>| {
            (0..D).all(|j| min[j] + radius <= p[j] && p[j] <= max[j] - radius)
        };
        if !inside(&self.control[0]) || !inside(&self.control[3]) {
            return Some(false);
        }
        match self.kind {
            InStep::Segment => Some(true),
            InStep::Hermite => {
                if self.control.iter().all(inside) {
                    return Some(true);
                }
                within_box_split(self.control, &inside, 12)
            }
        }
    }
}

/// Subdivides the cubic Bézier `b` (de Casteljau at s = 1/2) until each piece's control points
/// are inside (`Some(true)`), a piece's end point is outside (`Some(false)`), or `depth` runs out
/// (`None`).
fn within_box_split<const D: usize>(
    b: [SVector<f64, D>; 4],
    inside: &impl Fn(&SVector<f64, D>) -> bool,
    depth: u32,
) -> Option<bool> {
    if !inside(&b[0]) || !inside(&b[3]) {
        return Some(false);
    }
    if b.iter().all(inside) {
        return Some(true);
    }
    if depth == 0 {
        return None;
    }
    let m = |a: &SVector<f64, D>, c: &SVector<f64, D>| (a + c) * 0.5;
    let (c0, c1, c2) = (m(&b[0], &b[1]), m(&b[1], &b[2]), m(&b[2], &b[3]));
    let (d0, d1) = (m(&c0, &c1), m(&c1, &c2));
    let e = m(&d0, &d1);
    let left = within_box_split([b[0], c0, d0, e], inside, depth - 1);
    if left == Some(false) {
        return left;
    }
    let right = within_box_split([e, d1, c2, b[3]], inside, depth - 1);
    match (left, right) {
        (_, Some(false)) => Some(false),
        (Some(true), Some(true)) => Some(true),
        _ => None,
    }
}
