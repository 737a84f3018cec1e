//! The agent's in-step path (`oracle::certificate::path`) against brute force:
//!
//! - the per-piece speed bound of the RK4 backend's cubic Hermite is at least the speed sampled
//!   densely over the piece, and never above the whole step's bound;
//! - with an acceleration bound `‖P̈‖ ≤ ū`, the exact closed loop from the step's first state
//!   (integrated with 4,000 RK4 sub-steps) stays within `AgentPath::gap` of the Hermite of the
//!   two states one RK4 step of the whole length gives, as the `ode` backend makes them.

use cavf::oracle::certificate::{AgentPath, CertifiedPath, InStep};
use cavf::sim::{AgentState, ControlError, ControlOutput, Controller, rk4_step};
use nalgebra::{SVector, Vector2, Vector3};
use proptest::prelude::*;

fn v2() -> impl Strategy<Value = Vector2<f64>> {
    (-5.0..5.0f64, -5.0..5.0f64).prop_map(|(x, y)| Vector2::new(x, y))
}

fn v3() -> impl Strategy<Value = Vector3<f64>> {
    (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// The largest speed of `path` at `n + 1` instants evenly spread over `[a, b]`.
fn sampled_speed<const D: usize>(path: &AgentPath<D>, a: f64, b: f64, n: usize) -> f64 {
    (0..=n)
        .map(|k| path.velocity(a + (b - a) * k as f64 / n as f64).norm())
        .fold(0.0, f64::max)
}

fn check_pieces<const D: usize>(path: &AgentPath<D>, u: f64, w: f64) {
    let (lo, hi) = (u.min(w), u.max(w));
    let a = path.t0 + path.h * lo;
    let b = path.t0 + path.h * hi;
    let bound = path.speed_bound_on(a, b);
    let sampled = sampled_speed(path, a, b, 400);
    assert!(
        bound >= sampled,
        "piece [{a}, {b}]: bound {bound} < sampled {sampled}"
    );
    assert!(bound <= path.speed_bound, "{bound} > {}", path.speed_bound);
    // The halves of a bisection, as the certificate makes them.
    let m = a + (b - a) * 0.5;
    for (x, y) in [(a, m), (m, b)] {
        let bound = path.speed_bound_on(x, y);
        let sampled = sampled_speed(path, x, y, 200);
        assert!(
            bound >= sampled,
            "half [{x}, {y}]: bound {bound} < sampled {sampled}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn the_hermite_piece_speed_bound_holds_2d(
        p0 in v2(), v0 in v2(), p1 in v2(), v1 in v2(),
        t0 in prop_oneof![0.0..1.0f64, 100.0..1000.0f64], h in 1e-3..2.0f64,
        u in 0.0..1.0f64, w in 0.0..1.0f64, slow in 1e-4..1.0f64,
    ) {
        // `slow` makes ‖V₀‖ ≪ ‖V₁‖, where one bound for the whole step is loosest.
        let path = AgentPath::new(InStep::Hermite, t0, t0 + h, (p0, v0 * slow), (p1, v1));
        check_pieces(&path, u, w);
    }

    #[test]
    fn the_hermite_piece_speed_bound_holds_3d(
        p0 in v3(), v0 in v3(), p1 in v3(), v1 in v3(),
        h in 1e-3..2.0f64, u in 0.0..1.0f64, w in 0.0..1.0f64,
    ) {
        let path = AgentPath::new(InStep::Hermite, 3.0, 3.0 + h, (p0, v0), (p1, v1));
        check_pieces(&path, u, w);
    }
}

/// A nonlinear closed loop saturated to `‖u‖ ≤ max`: a spring to `goal`, damping, a
/// time-varying push.
struct Saturated {
    goal: Vector2<f64>,
    k: f64,
    c: f64,
    push: f64,
    max: f64,
}

impl Controller<2> for Saturated {
    fn control(
        &mut self,
        t: f64,
        p: &SVector<f64, 2>,
        v: &SVector<f64, 2>,
    ) -> Result<ControlOutput<2>, ControlError> {
        let raw = (self.goal - p) * self.k - v * self.c
            + Vector2::new((3.0 * t).sin(), (p.x * 2.0).cos()) * self.push;
        let (u, _) = cavf::control::saturate(raw, Some(self.max));
        Ok(ControlOutput::new(u))
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_exact_closed_loop_stays_within_the_gap_of_the_hermite(
        p in v2(), v in v2(), goal in v2(),
        k in 0.1..20.0f64, c in 0.0..5.0f64, push in 0.0..10.0f64,
        max in 0.05..10.0f64, h in 0.01..1.0f64, t0 in 0.0..10.0f64,
    ) {
        let mut ctl = Saturated { goal, k, c, push, max };
        let start = AgentState { position: p, velocity: v };
        let (end, _) = rk4_step(&mut ctl, t0, &start, h).unwrap();
        let path = AgentPath::new(
            InStep::Hermite, t0, t0 + h, (p, v), (end.position, end.velocity),
        )
        .with_acceleration_bound(Some(max));
        prop_assert_eq!(path.certified, CertifiedPath::ClosedLoop);
        // The exact motion, by brute force.
        let n = 4000;
        let dt = h / n as f64;
        let mut s = start;
        let mut worst = 0.0f64;
        for i in 1..=n {
            let t = t0 + dt * (i - 1) as f64;
            s = rk4_step(&mut ctl, t, &s, dt).unwrap().0;
            let ti = t0 + dt * i as f64;
            worst = worst.max((s.position - path.position(ti)).norm());
        }
        prop_assert!(worst <= path.gap, "distance {} > gap {}", worst, path.gap);
    }
}

#[test]
fn without_an_acceleration_bound_only_the_hermite_is_certified() {
    let (p, v) = (Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0));
    let path = AgentPath::new(InStep::Hermite, 0.0, 0.5, (p, v), (p, v));
    assert_eq!(path.certified, CertifiedPath::Hermite);
    let path = path.with_acceleration_bound(None);
    assert_eq!((path.certified, path.gap), (CertifiedPath::Hermite, 0.0));
    let seg = AgentPath::new(InStep::Segment, 0.0, 0.5, (p, v), (p, v));
    let seg = seg.with_acceleration_bound(Some(1.0));
    assert_eq!((seg.certified, seg.gap), (CertifiedPath::Segment, 0.0));
}

/// `world` (a built-in world's JSON) with its fields changed by `edit`, validated.
fn edited(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> cavf::world::AnyWorld {
    let mut w: serde_json::Value =
        serde_json::from_str(cavf::world::builtin(name).unwrap()).unwrap();
    edit(&mut w);
    cavf::world::parse_world(name, &w.to_string())
        .unwrap()
        .validate(name)
        .unwrap()
}

fn report(w: &cavf::world::AnyWorld, backend: &str) -> cavf::output::Report {
    let options = cavf::run::RunOptions {
        backend: cavf::run::BackendKind::named(backend).unwrap(),
        contacts: false,
    };
    cavf::run::run(w, &options).unwrap().report().clone()
}

#[test]
fn each_backend_names_the_path_it_certifies() {
    let plain = edited("single_ellipse", |_| {});
    let bounded = edited("single_ellipse", |w| w["agent"]["max_input"] = 5.0.into());
    for (w, backend, path) in [
        (&plain, "rapier", "segment"),
        (&plain, "euler", "segment"),
        (&plain, "ode", "hermite"),
        (&bounded, "ode", "closed_loop"),
        (&bounded, "rapier", "segment"),
    ] {
        let r = report(w, backend);
        assert_eq!(r.certified_path.as_deref(), Some(path), "{backend}");
        assert!(r.certified_intervals > 0);
    }
}

#[test]
fn a_run_of_no_step_certifies_no_minimum() {
    // The agent starts at its goal: the run ends at its first sample.
    let w = edited("single_ellipse", |w| {
        w["goal"] = w["agent"]["position"].clone()
    });
    for backend in ["rapier", "ode"] {
        let r = report(&w, backend);
        assert_eq!((r.steps, r.certified_intervals), (0, 0));
        assert_eq!(r.certified_min_clearance, None, "{backend}");
        assert_eq!(r.certified_path, None);
        assert!(
            r.min_clearance.is_some(),
            "the sample's clearance is still reported"
        );
    }
}
