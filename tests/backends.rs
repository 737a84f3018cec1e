//! Every built-in world through both backends (Rapier and RK4) under the oracle: the verdict
//! the physics gives it, agreement of the two backends, determinism, and the oracle catching
//! a tunnel-through between two steps.

use cavf::output::Verdict;
use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use cavf::sim::Drivers;
use cavf::world::{AnyWorld, builtin, builtin_worlds, parse_world};

fn world(name: &str) -> AnyWorld {
    parse_world(name, builtin(name).unwrap())
        .unwrap()
        .validate(name)
        .unwrap()
}

/// single_ellipse as a typed 2D world, with every obstacle the oracle watches.
fn single_ellipse() -> (
    cavf::world::World<2>,
    Vec<(String, cavf::geometry::Obstacle<2>)>,
) {
    let AnyWorld::Two(w) = world("single_ellipse") else {
        panic!("single_ellipse is 2D")
    };
    let obstacles = cavf::run::setup::setup(&w).unwrap().obstacles;
    (w, obstacles)
}

fn run_with(w: &AnyWorld, backend: BackendKind) -> AnyOutcome {
    run(
        w,
        &RunOptions {
            backend,
            contacts: false,
        },
    )
    .unwrap()
}

/// Largest distance between the two backends' positions at the same times (common prefix).
fn max_gap(a: &AnyOutcome, b: &AnyOutcome) -> f64 {
    max_gap_until(a, b, f64::INFINITY)
}

/// The largest distance between the two paths over the samples before the first one at which
/// either run's `‖u‖` exceeds `spike`.
fn max_gap_until(a: &AnyOutcome, b: &AnyOutcome, spike: f64) -> f64 {
    fn gap<const D: usize>(
        x: &[cavf::output::Sample<D>],
        y: &[cavf::output::Sample<D>],
        spike: f64,
    ) -> f64 {
        x.iter()
            .zip(y)
            .take_while(|(p, q)| p.control.norm() <= spike && q.control.norm() <= spike)
            .map(|(p, q)| (p.position - q.position).norm())
            .fold(0.0, f64::max)
    }
    match (a, b) {
        (AnyOutcome::Two(x), AnyOutcome::Two(y)) => gap(&x.samples, &y.samples, spike),
        (AnyOutcome::Three(x), AnyOutcome::Three(y)) => gap(&x.samples, &y.samples, spike),
        _ => panic!("dimension mismatch"),
    }
}

/// Start-to-goal distance: the length scale of a world.
fn scale(w: &AnyWorld) -> f64 {
    match w {
        AnyWorld::Two(w) => (w.goal - w.agent.position).norm(),
        AnyWorld::Three(w) => (w.goal - w.agent.position).norm(),
    }
}

/// The worlds the paper's law fails, as the physics gives it (not tuned, not hidden). In
/// square_and_ellipse (Rapier) the agent rises to y ≈ 1.18 (t = 3.57 s, still 0.67 m from the
/// square's left wall), turns back down before it reaches the wall, meets the wall and slides
/// along it to the point on the start–goal axis, where it stalls. On the wall γ → 1 and β → 0,
/// so `R → I` and `h → ‖Pf−P‖^(−p)(‖Pf−P‖ n̂ + Pf − P)`: the normal part cancels and the
/// tangential part of `Pf − P` points to the wall point whose normal passes through the goal,
/// a stable equilibrium of the field on a flat wall (`tests/causes.rs` evaluates the field
/// there; `docs/findings.md`). The agent touches (clearance → 0⁺) but never penetrates.
const STALLS: [&str; 2] = ["square_and_ellipse", "constrained_input"];

#[test]
fn every_builtin_world_gets_its_verdict_under_both_backends() {
    for (name, _) in builtin_worlds() {
        if name.starts_with("crowd_") {
            // Its pedestrians ignore the agent and hit it: tests/crowd.rs checks its verdict.
            continue;
        }
        let w = world(name);
        for backend in [BackendKind::Rapier, BackendKind::Ode] {
            let out = run_with(&w, backend);
            let r = out.report();
            assert_eq!(r.backend, backend.name());
            // Never a penetration, a contact or undecided interval, a step outside the bounds, or
            // a cross-check miss.
            assert_eq!(
                r.penetration_steps, 0,
                "{name} {backend:?}: {:?}",
                r.failures
            );
            if *name == "constrained_input" && backend == BackendKind::Ode {
                // With its input bound, `ode` certifies the exact closed loop, within the gap
                // bound of the RK4 states' Hermite (about 7e-5 m at dt = 0.01): the stall
                // touches the wall at about 1e-8 m, closer than that, so those intervals are
                // undecided (never clear), and the certified minimum is below zero.
                assert_eq!(r.certified_path.as_deref(), Some("closed_loop"));
                assert_eq!(r.contact_intervals, 0, "{:?}", r.failures);
                assert!(r.undecided_intervals > 0);
                assert!(r.certified_min_clearance.unwrap() > -1e-4);
                assert_eq!(r.verdict, Verdict::Fail);
                continue;
            }
            assert_eq!(
                (r.contact_intervals, r.undecided_intervals),
                (0, 0),
                "{name} {backend:?}: {:?}",
                r.failures
            );
            assert!(
                r.certified_min_clearance.unwrap() > 0.0
                    && r.certified_min_clearance <= r.min_clearance,
                "{name} {backend:?}: {:?} vs {:?}",
                r.certified_min_clearance,
                r.min_clearance
            );
            assert_eq!(r.left_bounds_steps, 0, "{name} {backend:?}");
            assert!(
                r.min_clearance.unwrap() > 0.0,
                "{name} {backend:?}: {:?}",
                r.min_clearance
            );
            if STALLS.contains(name) {
                assert_eq!(
                    r.verdict,
                    Verdict::Fail,
                    "{name} {backend:?} was expected to stall"
                );
                assert!(!r.reached_goal);
                assert!(
                    r.failures
                        .iter()
                        .all(|f| f.contains("goal") || f.contains("timeout")),
                    "{name}: the only failure is the timeout: {:?}",
                    r.failures
                );
                assert!(
                    r.failures
                        .iter()
                        .any(|f| f.contains("nearest obstacle square_left")),
                    "{:?}",
                    r.failures
                );
                // Stalled against the left wall of the square (x = −5.02 is its outer face),
                // near the axis (the wall is 4 long), nearly at rest, sliding toward the axis.
                assert_eq!(
                    r.min_clearance_obstacle.as_deref(),
                    Some("square_left"),
                    "{name}"
                );
                let AnyOutcome::Two(o) = &out else { panic!() };
                let last = o.samples.last().unwrap();
                let mid = &o.samples[o.samples.len() / 2];
                assert!(
                    last.position.y.abs() < 0.05,
                    "{name}: far from the axis {:?}",
                    last.position
                );
                assert!(
                    last.position.y.abs() < mid.position.y.abs(),
                    "{name}: not sliding to the axis"
                );
                assert!(
                    (last.position.x + 5.02).abs() < 1e-3,
                    "{name}: not at the wall {:?}",
                    last.position
                );
                assert!(
                    last.velocity.norm() < 0.01,
                    "{name}: still moving {:?}",
                    last.velocity
                );
                assert!(
                    last.clearance < 1e-4,
                    "{name}: not touching ({})",
                    last.clearance
                );
            } else {
                assert_eq!(
                    r.verdict,
                    Verdict::Pass,
                    "{name} {backend:?}: {:?}",
                    r.failures
                );
            }
        }
    }
}

/// Rapier (symplectic Euler, force held over the step) and RK4 agree on the verdict, on the
/// time to goal within 0.3 s, and on the path within 5% of the start–goal distance (measured:
/// at most 2%) — except moving_ellipse and growing_ellipse, whose agent is swept by the
/// half-line behind the moving obstacle, where the field jumps (the angle ∠(g, n̂) flips from
/// +π to −π while β > 0, so α flips sign). Where the central difference of `(∇h)V` straddles
/// that line, ‖u‖ spikes: 62.3 (moving_ellipse) and 82.0 (growing_ellipse) under RK4, 80.0
/// (growing_ellipse) under Rapier, while Rapier's moving_ellipse path misses the line and
/// peaks at 3.4 (`cargo run --release --example claims -- peak moving_ellipse
/// growing_ellipse`). The O(dt) difference of the integrators moves that crossing and the
/// paths separate after it, so for these two the paths are compared up to the jump (the first
/// ‖u‖ above 10); both backends still reach the goal without contact.
/// Worlds whose agent crosses the field's jump behind a moving obstacle (see `backends_agree`).
const JUMPS: [&str; 3] = ["moving_ellipse", "growing_ellipse", "noisy_moving_ellipse"];

/// Worlds whose backends pass the obstacle on different sides after the jump, so that their
/// times to goal are not compared: noisy_moving_ellipse (the RK4 run meets the jump at
/// t = 0.74 s with ‖u‖ = 91, and its path then separates from Rapier's by up to 0.52 m; goal at
/// 3.86 s against Rapier's 3.17 s, both certified clear).
const SIDES: [&str; 1] = ["noisy_moving_ellipse"];

#[test]
fn backends_agree() {
    for (name, _) in builtin_worlds() {
        if name.starts_with("crowd_") {
            // Its pedestrians hit the agent, after which the backends' paths part; tests/crowd.rs
            // checks its verdict under both.
            continue;
        }
        let w = world(name);
        let r = run_with(&w, BackendKind::Rapier);
        let o = run_with(&w, BackendKind::Ode);
        assert_eq!(r.report().verdict, o.report().verdict, "{name}");
        if let (Some(a), Some(b), false) = (
            r.report().time_to_goal,
            o.report().time_to_goal,
            SIDES.contains(name),
        ) {
            let tol = if JUMPS.contains(name) { 0.5 } else { 0.3 };
            assert!((a - b).abs() <= tol, "{name}: time to goal {a} vs {b}");
        }
        if JUMPS.contains(name) {
            // Up to the jump (the first spike of ‖u‖ above 10, where the rotation angle flips),
            // the paths agree like the others'; after it they may separate.
            let gap = max_gap_until(&r, &o, 10.0) / scale(&w);
            assert!(
                gap <= 0.05,
                "{name}: paths differ by {gap} of the scale before the jump"
            );
        } else {
            let gap = max_gap(&r, &o) / scale(&w);
            assert!(gap <= 0.05, "{name}: paths differ by {gap} of the scale");
        }
    }
}

#[test]
fn same_input_same_output() {
    for name in ["moving_ellipse", "growing_ellipsoids"] {
        let w = world(name);
        for backend in [BackendKind::Rapier, BackendKind::Ode] {
            let a = run_with(&w, backend);
            let b = run_with(&w, backend);
            let (mut ra, mut rb) = (a.report().clone(), b.report().clone());
            ra.wall_time_s = 0.0;
            rb.wall_time_s = 0.0;
            assert_eq!(ra, rb, "{name} {backend:?}");
            match (&a, &b) {
                (AnyOutcome::Two(x), AnyOutcome::Two(y)) => assert_eq!(x.samples, y.samples),
                (AnyOutcome::Three(x), AnyOutcome::Three(y)) => assert_eq!(x.samples, y.samples),
                _ => panic!(),
            }
        }
    }
}

/// A thin wall (a flat ellipse 0.01 thick) crossed within one step by a fast agent: both
/// samples are outside, the certificate finds the contact inside the step.
#[test]
fn oracle_flags_a_tunnel_through_a_thin_wall() {
    let text = r#"{
        "name": "tunnel", "time": { "dt": 0.01, "duration": 0.05 },
        "agent": { "position": [0.0, 0.0], "velocity": [60.0, 0.0] },
        "goal": [3.0, 0.0],
        "field": { "d_i": 0.05, "a_i": 0.01 },
        "obstacles": [ { "name": "thin", "center": [0.3, 0.0], "semi_axes": [0.005, 1.0] } ]
    }"#;
    let w = parse_world("tunnel.json", text)
        .unwrap()
        .validate("tunnel.json")
        .unwrap();
    for backend in [BackendKind::Rapier, BackendKind::Ode] {
        let r = run_with(&w, backend).report().clone();
        assert!(r.contact_intervals >= 1, "{backend:?}: {r:?}");
        assert_eq!(r.penetration_steps, 0, "{backend:?}: both samples outside");
        assert_eq!(r.verdict, Verdict::Fail);
        let c = r.first_contact.as_ref().unwrap();
        assert_eq!(c.obstacle, "thin");
        assert!(c.depth > 0.0 && c.time > 0.0 && c.time < 0.05, "{c:?}");
        assert!(
            r.failures
                .iter()
                .any(|f| f.contains("certified contact") && f.contains("thin")),
            "{:?}",
            r.failures
        );
    }
    // The same wall, approached slowly from rest, is not flagged.
    let calm = text
        .replace("[60.0, 0.0]", "[0.0, 0.0]")
        .replace("0.05 }", "2.0 }");
    let w = parse_world("calm.json", &calm)
        .unwrap()
        .validate("calm.json")
        .unwrap();
    let r = run_with(&w, BackendKind::Rapier).report().clone();
    assert_eq!(
        (r.contact_intervals, r.undecided_intervals),
        (0, 0),
        "{r:?}"
    );
}

/// A controller that ignores the obstacles (PD to the goal) drives through single_ellipse's
/// obstacle: the loop runs it through the same `Controller` trait, the oracle reports the
/// penetration (which obstacle, when, how deep), and Rapier's intersection events agree.
#[test]
fn another_controller_in_the_same_world_is_judged_by_the_same_oracle() {
    use cavf::run::rapier::Rapier2d;
    use cavf::run::{Stepper, run_with};

    let (w, obstacles) = single_ellipse();
    let start = w.initial_state();
    let steppers: Vec<Box<dyn Stepper<2>>> = vec![
        Box::new(Rapier2d::new(&start, w.agent.radius, w.agent.mass, &obstacles, false).unwrap()),
        Box::new(cavf::run::ode::OdeStepper),
    ];
    for stepper in steppers {
        let name = stepper.name();
        let out = run_with(
            &w,
            &mut GoalSeeker(w.goal),
            obstacles.clone(),
            Drivers::none(),
            stepper,
        )
        .unwrap();
        let r = &out.report;
        assert_eq!(r.verdict, Verdict::Fail, "{name}");
        assert!(r.penetration_steps > 10, "{name}: {r:?}");
        assert!(
            r.max_penetration_depth > 0.05,
            "{name}: {}",
            r.max_penetration_depth
        );
        assert!(
            r.failures
                .iter()
                .any(|f| f.contains("first penetration: e1")),
            "{name}: {:?}",
            r.failures
        );
        if name == "rapier" {
            // Rapier's own intersection events see the same steps, up to the touching band.
            let engine = r.rapier_intersection_steps.unwrap();
            assert!(
                engine.abs_diff(r.penetration_steps) <= 2,
                "rapier {engine} vs oracle {}",
                r.penetration_steps
            );
            assert!(r.rapier_oracle_disagreement_steps.unwrap() <= 2);
        }
    }
}

/// The oracle's clearance column (GJK, with its bounding-ball broad phase) is the distance to
/// the nearest obstacle or wall at every step: it matches the exact minimum over all obstacles
/// (analytic routine) to GJK's accuracy, so the broad phase never skips the nearest one.
#[test]
fn clearance_column_is_the_distance_to_the_nearest_obstacle() {
    fn check<const D: usize>(name: &str, o: &cavf::run::RunOutcome<D>, radius: f64, scale: f64) {
        for s in &o.samples {
            let exact = o
                .obstacles
                .iter()
                .map(|(_, ob)| ob.at(s.t).project(&s.position).signed_distance - radius)
                .fold(f64::INFINITY, f64::min);
            assert!(
                (s.clearance - exact).abs() <= 1e-6 * scale,
                "{name} t = {}: oracle {} vs exact {exact}",
                s.t,
                s.clearance
            );
        }
    }
    for (name, _) in builtin_worlds() {
        let w = world(name);
        let s = scale(&w);
        match (&w, run_with(&w, BackendKind::Rapier)) {
            (AnyWorld::Two(w), AnyOutcome::Two(o)) => check(name, &o, w.agent.radius, s),
            (AnyWorld::Three(w), AnyOutcome::Three(o)) => check(name, &o, w.agent.radius, s),
            _ => panic!(),
        }
    }
}

/// A PD controller to the goal that ignores the obstacles.
struct GoalSeeker(nalgebra::Vector2<f64>);

impl cavf::sim::controller::Controller<2> for GoalSeeker {
    fn control(
        &mut self,
        _t: f64,
        p: &nalgebra::Vector2<f64>,
        v: &nalgebra::Vector2<f64>,
    ) -> Result<cavf::sim::controller::ControlOutput<2>, cavf::sim::controller::ControlError> {
        let u = (self.0 - p) * 4.0 - v * 4.0;
        Ok(cavf::sim::controller::ControlOutput::new(u))
    }
}

/// With `contacts`, Rapier pushes the obstacle-blind agent back out of the obstacle: its
/// contact events fire, and the oracle, which judges the run either way, sees a penetration
/// far shallower than without contact response.
#[test]
fn contact_response_is_an_option_and_the_oracle_still_judges() {
    use cavf::run::rapier::Rapier2d;
    use cavf::run::run_with;
    let (w, obstacles) = single_ellipse();
    let start = w.initial_state();
    let depth = |contacts: bool| {
        let stepper =
            Rapier2d::new(&start, w.agent.radius, w.agent.mass, &obstacles, contacts).unwrap();
        let out = run_with(
            &w,
            &mut GoalSeeker(w.goal),
            obstacles.clone(),
            Drivers::none(),
            Box::new(stepper),
        )
        .unwrap();
        (
            out.report.max_penetration_depth,
            out.report.rapier_intersection_steps.unwrap(),
        )
    };
    let (free, free_events) = depth(false);
    let (pushed, contact_events) = depth(true);
    assert!(free > 0.05, "{free}");
    assert!(free_events > 0 && contact_events > 0);
    assert!(
        pushed < 0.1 * free,
        "contact response left a depth of {pushed} (free: {free})"
    );
    // The CAVF never touches the obstacle, so contact response changes nothing for it.
    let cavf_with = run(
        &world("single_ellipse"),
        &RunOptions {
            backend: BackendKind::Rapier,
            contacts: true,
        },
    )
    .unwrap();
    assert_eq!(cavf_with.report().verdict, Verdict::Pass);
}

/// A controller that returns NaN mid-run: the run stops there and reports the numerical
/// failure (time, step, cause) in its verdict, with finite samples up to the failure; no panic.
#[test]
fn a_numerical_failure_is_reported_not_a_crash() {
    use cavf::run::ode::OdeStepper;
    use cavf::run::run_with;
    use cavf::sim::controller::{ControlOutput, Controller};

    struct Diverges;
    impl Controller<2> for Diverges {
        fn control(
            &mut self,
            t: f64,
            _p: &nalgebra::Vector2<f64>,
            _v: &nalgebra::Vector2<f64>,
        ) -> Result<ControlOutput<2>, cavf::sim::controller::ControlError> {
            let u = if t < 0.5 {
                nalgebra::Vector2::new(0.1, 0.0)
            } else {
                nalgebra::Vector2::new(f64::NAN, 0.0)
            };
            Ok(ControlOutput::new(u))
        }
    }
    let (w, obstacles) = single_ellipse();
    let out = run_with(
        &w,
        &mut Diverges,
        obstacles,
        Drivers::none(),
        Box::new(OdeStepper),
    )
    .unwrap();
    let r = &out.report;
    assert_eq!(r.verdict, Verdict::Fail);
    let why = r.numerical_failure.as_deref().unwrap();
    // RK4 meets the NaN in a stage of the step from t = 0.49 (its stages reach t = 0.5).
    assert!(
        why.contains("not finite") && why.contains("step 49"),
        "{why}"
    );
    assert!(r.failures.iter().any(|f| f.contains("numerical failure")));
    assert!(out.samples.iter().all(|s| {
        s.position
            .iter()
            .chain(s.control.iter())
            .all(|x| x.is_finite())
    }));
    assert!(r.to_json().is_ok() && r.first_non_finite().is_none());
}
