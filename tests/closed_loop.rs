//! The closed loop (field + control law + RK4, no Rapier) on the paper's scenarios
//! single_ellipse (Fig. 1) and moving_ellipse (Fig. 3), with the paper's numbers (design.md,
//! "The paper's scenarios"): the agent reaches the goal within 0.01 and never touches the
//! obstacle.

use cavf::control::Cavf;
use cavf::field::{FieldParams, Scene};
use cavf::geometry::Obstacle;
use cavf::geometry::orientation::rotation_2d;
use cavf::sim::{AgentState, SimOptions, SimResult, simulate};
use nalgebra::{Matrix2, Vector2};

const KP: f64 = 3.0;
const KV: f64 = 1.0;
const DT: f64 = 0.01;
const TOLERANCE: f64 = 0.01;

fn params() -> FieldParams {
    FieldParams::new(0.3, 0.01, 0.01, 0.5).unwrap()
}

fn run(
    obstacle: Obstacle<2>,
    start: Vector2<f64>,
    goal: Vector2<f64>,
    duration: f64,
) -> SimResult<2> {
    let scene = Scene::from_obstacles(goal, &params(), [obstacle.clone()]).unwrap();
    let mut cavf = Cavf::new(scene, KP, KV).unwrap();
    let options = SimOptions {
        dt: DT,
        duration,
        goal,
        goal_tolerance: TOLERANCE,
        agent_radius: 0.0,
        stop_at_goal: false,
    };
    let initial = AgentState {
        position: start,
        velocity: Vector2::zeros(),
    };
    simulate(&mut cavf, &[obstacle], &initial, &options).unwrap()
}

fn summary(name: &str, r: &SimResult<2>) {
    let last = r.samples.last().unwrap();
    println!(
        "{name}: reached {} at {:?} s, final distance {:.3e}, final speed {:.3e}, \
         min clearance {:.4} (t = {:.2}), max |u| {:.3}, failure {:?}",
        r.reached_goal,
        r.time_to_goal,
        r.final_distance,
        last.velocity.norm(),
        r.min_clearance,
        r.samples
            .iter()
            .min_by(|a, b| a.clearance.total_cmp(&b.clearance))
            .unwrap()
            .t,
        r.max_input_norm,
        r.failure
    );
}

fn check(r: &SimResult<2>, goal: Vector2<f64>) {
    assert!(r.failure.is_none(), "numerical failure: {:?}", r.failure);
    assert!(
        r.reached_goal,
        "goal not reached: final distance {}",
        r.final_distance
    );
    assert!(
        r.min_clearance > 0.0,
        "touched the obstacle: {}",
        r.min_clearance
    );
    // Once reached, the agent stays at the goal (the field vanishes there).
    let t_goal = r.time_to_goal.unwrap();
    for s in r.samples.iter().filter(|s| s.t >= t_goal) {
        let d = (s.position - goal).norm();
        assert!(d <= TOLERANCE, "left the goal at t = {}: {d}", s.t);
    }
}

#[test]
fn single_ellipse_reaches_the_goal_without_contact() {
    let ellipse = Obstacle::fixed(
        Vector2::new(0.3, 0.5),
        rotation_2d(0.0),
        Vector2::new(0.1, 0.2),
    )
    .unwrap();
    let goal = Vector2::new(1.0, 0.75);
    let r = run(ellipse, Vector2::new(0.0, 0.25), goal, 5.0);
    summary("single_ellipse", &r);
    check(&r, goal);
}

#[test]
fn moving_ellipse_reaches_the_goal_without_contact() {
    let ellipse = Obstacle::new(
        Vector2::new(0.6, 0.2),
        Vector2::new(0.0, 0.5),
        rotation_2d(0.0),
        Matrix2::zeros(),
        Vector2::new(0.1, 0.2),
        Vector2::zeros(),
        5.0,
    )
    .unwrap();
    let goal = Vector2::new(0.8, 0.6);
    let r = run(ellipse, Vector2::new(0.2, 0.2), goal, 5.0);
    summary("moving_ellipse", &r);
    check(&r, goal);
}
