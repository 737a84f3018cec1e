//! ORCA (`src/controllers/orca.rs`): it reaches the goal of the paper's single ellipse under the
//! oracle; its velocity lies outside the velocity obstacle of a static disc (brute force over
//! the horizon, random configurations); it passes a head-on moving obstacle; it stays in the
//! walls' box; and a 3D world gets a clear error naming the dimension, never a panic.

use std::process::Command;

use cavf::controllers::orca::{Orca, OrcaParams};
use cavf::controllers::{ControllerKind, Environment};
use cavf::geometry::Obstacle;
use cavf::output::Verdict;
use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use cavf::world::{AnyWorld, builtin, parse_world};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

fn options() -> RunOptions {
    RunOptions {
        backend: BackendKind::Rapier,
        contacts: false,
    }
}

fn with_orca(w: AnyWorld) -> AnyWorld {
    w.with_controller(ControllerKind::parse("orca").unwrap().defaults())
}

fn load(name: &str, text: &str) -> AnyWorld {
    parse_world(name, text).unwrap().validate(name).unwrap()
}

#[test]
fn orca_reaches_the_goal_of_single_ellipse_without_collision() {
    let w = with_orca(load("single_ellipse", builtin("single_ellipse").unwrap()));
    let r = run(&w, &options()).unwrap().report().clone();
    assert_eq!(r.penetration_steps, 0, "{:?}", r.failures);
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.failures);
    assert!(r.reached_goal, "{:?}", r.failures);
    assert!(r.min_clearance.unwrap() > 0.0);
}

#[test]
fn orca_stays_inside_the_walls() {
    let w = with_orca(load("walls", builtin("walls").unwrap()));
    let r = run(&w, &options()).unwrap().report().clone();
    assert_eq!(r.penetration_steps, 0, "{:?}", r.failures);
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.failures);
}

/// A disc of radius `big` (semi-axes `big ≥ small`) moving at `velocity`.
fn disc_obstacle(
    center: Vector2<f64>,
    velocity: Vector2<f64>,
    big: f64,
    small: f64,
) -> Obstacle<2> {
    Obstacle::new(
        center,
        velocity,
        Matrix2::identity(),
        Matrix2::zeros(),
        Vector2::new(big, small),
        Vector2::zeros(),
        100.0,
    )
    .unwrap()
}

/// The smallest distance from the obstacle's centre of the agent moving at `v` from `p` over
/// `[0, τ]`, relative to a centre `c` moving at `w`: by brute force over 4,000 sampled times
/// and the analytic time of closest approach.
fn closest_approach(
    p: Vector2<f64>,
    v: Vector2<f64>,
    c: Vector2<f64>,
    w: Vector2<f64>,
    tau: f64,
) -> f64 {
    let x = p - c;
    let rel = v - w;
    let mut times: Vec<f64> = (0..=4000).map(|k| tau * k as f64 / 4000.0).collect();
    if rel.norm_squared() > 0.0 {
        times.push((-x.dot(&rel) / rel.norm_squared()).clamp(0.0, tau));
    }
    times
        .into_iter()
        .map(|t| (x + rel * t).norm())
        .fold(f64::INFINITY, f64::min)
}

fn orca_at(obstacle: Obstacle<2>, goal: Vector2<f64>, radius: f64, params: OrcaParams) -> Orca<2> {
    Orca::new(
        params,
        Environment {
            goal,
            obstacles: vec![obstacle],
            influence: vec![0.3],
            domain: None,
            agent_radius: radius,
            max_input: None,
        },
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The velocity ORCA picks never enters the static disc within the horizon, and (when the
    /// preferred velocity does) it is a different velocity: the constraint acts.
    #[test]
    fn orca_velocity_is_outside_a_static_discs_velocity_obstacle(
        angle in 0.0..std::f64::consts::TAU,
        distance in 0.3..3.0f64,
        big in 0.05..0.5f64,
        ratio in 0.2..1.0f64,
        radius in 0.0..0.2f64,
        behind in 0.5..3.0f64,
        offset in -0.5..0.5f64,
        vx in -1.0..1.0f64,
        vy in -1.0..1.0f64,
        tau in 0.5..4.0f64,
        capped in proptest::bool::ANY,
    ) {
        let c = Vector2::new(0.0, 0.0);
        let dir = Vector2::new(angle.cos(), angle.sin());
        let p = c - dir * (distance + big + radius);
        let side = Vector2::new(-dir.y, dir.x);
        let goal = c + dir * behind + side * offset;
        let v = Vector2::new(vx, vy);
        let params = OrcaParams {
            time_horizon: tau,
            max_speed: capped.then_some(1.5),
            ..OrcaParams::default()
        };
        let orca = orca_at(disc_obstacle(c, Vector2::zeros(), big, big * ratio), goal, radius, params);
        let (chosen, inside) = orca.orca_velocity(0.0, &p, &v);
        prop_assert_eq!(inside, 0);
        let reach = big + radius;
        let scale = (p - c).norm() + chosen.norm() * tau + reach;
        let d = closest_approach(p, chosen, c, Vector2::zeros(), tau);
        // dodgy_2d computes in f32: a velocity on the cone's boundary may graze it by rounding.
        prop_assert!(d >= reach - 1e-5 * scale, "closest {d} < {reach}: v = {chosen:?}");
        let preferred = orca.preferred_velocity(&p);
        if closest_approach(p, preferred, c, Vector2::zeros(), tau) < reach - 1e-3 * scale {
            prop_assert!((chosen - preferred).norm() > 1e-6);
        }
    }
}

#[test]
fn orca_deviates_from_a_preferred_velocity_that_hits_the_disc() {
    // Straight at the disc: the preferred velocity enters it, ORCA's does not.
    let c = Vector2::new(1.0, 0.0);
    let orca = orca_at(
        disc_obstacle(c, Vector2::zeros(), 0.2, 0.1),
        Vector2::new(2.0, 0.0),
        0.05,
        OrcaParams::default(),
    );
    let p = Vector2::zeros();
    let preferred = orca.preferred_velocity(&p);
    assert!(closest_approach(p, preferred, c, Vector2::zeros(), 2.0) < 0.25);
    let (chosen, _) = orca.orca_velocity(0.0, &p, &Vector2::zeros());
    // ORCA's half-plane at rest is bounded by the tangent to the cut-off circle (centre c/τ,
    // radius 0.25/τ) nearest the origin, v_x ≤ (1 − 0.25)/2; the nearest admissible velocity
    // lies on it, just outside the velocity obstacle.
    assert!((chosen.x - 0.375).abs() < 1e-6, "{chosen:?}");
    let d = closest_approach(p, chosen, c, Vector2::zeros(), 2.0);
    assert!(
        (0.25 - 1e-6..0.26).contains(&d),
        "closest approach {d}, v = {chosen:?}"
    );
    assert!((chosen - preferred).norm() > 1.0, "{chosen:?}");
}

#[test]
fn orca_passes_a_head_on_moving_obstacle() {
    let text = r#"{"name": "head_on", "time": {"dt": 0.01, "duration": 15.0},
        "agent": {"position": [0.0, 0.0], "radius": 0.1}, "goal": [4.0, 0.0],
        "obstacles": [{"name": "o", "center": [3.0, 0.0], "velocity": [-0.5, 0.0],
                       "semi_axes": [0.25, 0.25]}]}"#;
    let w = with_orca(load("head_on", text));
    let o = run(&w, &options()).unwrap();
    let r = o.report();
    assert_eq!(r.penetration_steps, 0, "{:?}", r.failures);
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.failures);
    assert!(r.reached_goal);
    // It stepped aside: the path leaves the line y = 0 by more than the sum of the radii.
    let AnyOutcome::Two(o) = o else {
        panic!("a 2D world")
    };
    let aside = o
        .samples
        .iter()
        .map(|s| s.position.y.abs())
        .fold(0.0, f64::max);
    assert!(aside > 0.35 - 1e-3, "largest |y| = {aside}");
    // And the nominal law, blind, collides.
    let blind =
        load("head_on", text).with_controller(ControllerKind::parse("nominal").unwrap().defaults());
    assert!(run(&blind, &options()).unwrap().report().penetration_steps > 0);
}

#[test]
fn orca_in_3d_is_a_clear_error() {
    let w = with_orca(load("ellipsoid", builtin("ellipsoid").unwrap()));
    let Err(e) = run(&w, &options()) else {
        panic!("ORCA is 2D only")
    };
    let message = e.to_string();
    assert!(
        message.contains("dimension") && message.contains("2D"),
        "{message}"
    );

    let out = Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(["run", "ellipsoid", "--controller", "orca"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("dimension") && stderr.contains("2D"),
        "{stderr}"
    );
    assert!(!stderr.contains("panick"), "{stderr}");
}

#[test]
fn compare_and_tune_refuse_orca_on_a_3d_spec_before_running_anything() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("c");
    for args in [
        vec![
            "compare",
            "--spec",
            "3d",
            "--count",
            "2",
            "--controllers",
            "cavf,orca",
            "--out",
        ],
        vec![
            "tune",
            "3d",
            "--controller",
            "orca",
            "--trials",
            "2",
            "--count",
            "2",
            "--out",
        ],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args(&args)
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            stderr.contains("orca") && stderr.contains("2D") && stderr.contains("3D"),
            "{stderr}"
        );
        assert!(!stderr.contains("panick"), "{stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

#[test]
fn orca_has_tunable_parameters_that_make_valid_sections() {
    use cavf::campaign::tune::{parameters_at, tunable};
    let rows = tunable(ControllerKind::Orca);
    let names: Vec<&str> = rows.iter().map(|r| r.name).collect();
    assert_eq!(names, ["k_f", "k_v", "time_horizon", "wall_time_horizon"]);
    for x in [0.0, 0.5, 1.0] {
        let p = parameters_at(ControllerKind::Orca, &vec![x; rows.len()]).unwrap();
        assert_eq!(p.kind(), ControllerKind::Orca);
        p.validate().unwrap();
    }
}

#[test]
fn orca_parameters_are_validated_with_their_names() {
    let text = r#"{"name": "t", "time": {"dt": 0.01, "duration": 1.0},
        "agent": {"position": [0.0, 0.0]}, "goal": [1.0, 0.0],
        "controller": {"kind": "orca", "time_horizon": -1.0}}"#;
    let e = parse_world("t", text)
        .and_then(|f| f.validate("t").map(|_| ()))
        .expect_err("a negative horizon is refused");
    assert!(e.to_string().contains("time_horizon"), "{e}");
    let unknown = r#"{"name": "t", "time": {"dt": 0.01, "duration": 1.0},
        "agent": {"position": [0.0, 0.0]}, "goal": [1.0, 0.0],
        "controller": {"kind": "orca", "horizon": 1.0}}"#;
    assert!(parse_world("t", unknown).is_err());
}
