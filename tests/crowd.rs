//! Crowds: the social force model, the pedestrians' motion, and crowd worlds under the oracle.
//!
//! - the model is deterministic, its repulsion is the gradient of its potential, and two
//!   pedestrians walking head-on avoid each other and reach their goals;
//! - a pedestrian's `state` rates are the derivatives of its pose, and its speed bound holds
//!   against dense sampling of the support function;
//! - on crowd runs, the certificate agrees with dense sampling of the exact clearance, a run
//!   repeated gives the same report, and Rapier's kinematic bodies sit at the motions' poses;
//! - bad `crowd` sections are refused with their JSON path.

mod common;

use cavf::crowd::social_force::{elliptical_potential, elliptical_repulsion};
use cavf::crowd::{Crowd, OnArrival, Pedestrian, SocialForceParams};
use cavf::geometry::{Obstacle, ObstacleState};
use cavf::oracle::certificate::InStep;
use cavf::output::Verdict;
use cavf::run::setup::setup;
use cavf::run::{AnyOutcome, BackendKind, Rapier2d, RunOptions, Stepper, run};
use cavf::sim::Driver;
use cavf::sim::ode::AgentState;
use cavf::world::{AnyWorld, World, parse_world};
use common::dense_min_typed;
use nalgebra::{SVector, Vector2};
use proptest::prelude::*;

fn world(text: &str) -> AnyWorld {
    parse_world("crowd.json", text)
        .unwrap()
        .validate("crowd.json")
        .unwrap()
}

fn two(w: &AnyWorld) -> &World<2> {
    match w {
        AnyWorld::Two(w) => w,
        AnyWorld::Three(_) => panic!("a 2D world"),
    }
}

/// A corridor 12 m × 4 m with `count` generated pedestrians pacing along x; the agent crosses
/// it along x.
fn corridor(count: usize, duration: f64, react: bool) -> String {
    format!(
        r#"{{
  "name": "corridor", "time": {{ "dt": 0.01, "duration": {duration} }},
  "agent": {{ "position": [0.5, 2.0], "radius": 0.2 }}, "goal": [11.5, 2.0], "goal_tolerance": 0.05,
  "field": {{ "d_i": 1.0, "a_i": 0.1 }},
  "bounds": {{ "min": [0.0, 0.0], "max": [12.0, 4.0] }},
  "crowd": {{ "react_to_agent": {react}, "on_arrival": "loop",
    "generate": {{ "count": {count}, "seed": 3, "region": {{ "min": [1.5, 0.0], "max": [10.5, 4.0] }} }} }}
}}"#
    )
}

fn head_on() -> Crowd<2> {
    let ped = |x: f64, y: f64, gx: f64| Pedestrian {
        position: Vector2::new(x, y),
        height: 0.0,
        velocity: Vector2::new((gx - x).signum() * 1.3, 0.0),
        goals: vec![Vector2::new(gx, y)],
        desired_speed: 1.3,
        semi_axes: SVector::<f64, 2>::new(0.15, 0.25),
    };
    Crowd {
        params: SocialForceParams::default(),
        on_arrival: OnArrival::Stop,
        agent_strength: None,
        walls: None,
        pedestrians: vec![ped(0.0, 0.05, 10.0), ped(10.0, -0.05, 0.0)],
        decision_period: None,
    }
}

fn far_agent() -> AgentState<2> {
    AgentState {
        position: SVector::<f64, 2>::new(100.0, 100.0),
        velocity: SVector::zeros(),
    }
}

/// The support function `h_E(n) = n·c + ‖S Qᵀ n‖`.
fn support(st: &ObstacleState<2>, n: &Vector2<f64>) -> f64 {
    let local = st.rotation.transpose() * n;
    n.dot(&st.center) + Vector2::new(st.semi_axes[0] * local.x, st.semi_axes[1] * local.y).norm()
}

#[test]
fn social_force_is_deterministic() {
    let crowd = head_on();
    let trajectories: Vec<Vec<(Vector2<f64>, f64)>> = (0..2)
        .map(|_| {
            let (obstacles, mut driver) = crowd.build(0.01, 10.0).unwrap();
            for k in 0..500 {
                driver.advance(k as f64 * 0.01, 0.01, &far_agent());
            }
            (0..=500)
                .flat_map(|k| {
                    let t = k as f64 * 0.01;
                    obstacles.iter().map(move |(_, o)| {
                        let st = o.at(t);
                        (
                            Vector2::new(st.center[0], st.center[1]),
                            st.rotation[(1, 0)],
                        )
                    })
                })
                .collect()
        })
        .collect();
    assert_eq!(trajectories[0].len(), 1002);
    for (a, b) in trajectories[0].iter().zip(&trajectories[1]) {
        assert_eq!(a.0.x.to_bits(), b.0.x.to_bits());
        assert_eq!(a.0.y.to_bits(), b.0.y.to_bits());
        assert_eq!(a.1.to_bits(), b.1.to_bits());
    }
    // They moved.
    assert!((trajectories[0][1000].0 - trajectories[0][0].0).norm() > 3.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `elliptical_repulsion` is `−∇_r V(b(r))`, by central differences of the potential.
    #[test]
    fn the_repulsion_is_minus_the_gradient_of_the_potential(
        rx in -3.0f64..3.0, ry in -3.0f64..3.0, yx in -3.0f64..3.0, yy in -3.0f64..3.0,
    ) {
        let r = Vector2::new(rx, ry);
        let y = Vector2::new(yx, yy);
        // Away from the segment [0, y] where b = 0 and the force is unbounded.
        let a = r.norm() + (r - y).norm();
        prop_assume!(a - y.norm() > 0.05);
        let f = elliptical_repulsion(&r, &y, 2.1, 0.3);
        let h = 1e-6;
        let mut fd = Vector2::zeros();
        for k in 0..2 {
            let mut e = Vector2::zeros();
            e[k] = h;
            fd[k] = -(elliptical_potential(&(r + e), &y, 2.1, 0.3)
                - elliptical_potential(&(r - e), &y, 2.1, 0.3)) / (2.0 * h);
        }
        prop_assert!((f - fd).norm() <= 1e-5 * (1.0 + fd.norm()), "{f:?} vs {fd:?}");
    }
}

#[test]
fn two_pedestrians_head_on_avoid_each_other_and_arrive() {
    let crowd = head_on();
    let (obstacles, mut driver) = crowd.build(0.01, 20.0).unwrap();
    let mut min_gap = f64::INFINITY;
    let mut max_lateral = 0.0f64;
    for k in 0..2000 {
        driver.advance(k as f64 * 0.01, 0.01, &far_agent());
        let s = driver.states();
        min_gap = min_gap.min((s[0].position - s[1].position).norm());
        max_lateral = max_lateral.max((s[0].position.y - s[1].position.y).abs());
    }
    let s = driver.states();
    // They side-step (the lateral offset grows from 0.1 m) and never come within the sum of
    // their across semi-axes.
    assert!(max_lateral > 0.5, "lateral offset {max_lateral}");
    assert!(min_gap > 0.5, "closest approach {min_gap}");
    assert!(s[0].stopped && s[1].stopped, "{s:?}");
    assert!((s[0].position - Vector2::new(10.0, 0.05)).norm() < 0.5);
    assert!((s[1].position - Vector2::new(0.0, -0.05)).norm() < 0.5);
    assert!(s[0].velocity.norm() < 0.05);
    // The obstacles follow the states.
    let st = obstacles[0].1.at(20.0);
    assert_eq!(st.center[0], s[0].position.x);
}

/// A crowd stepped `steps` times with an agent walking across it.
fn stepped(steps: usize) -> Vec<(String, Obstacle<2>)> {
    let w = world(&corridor(20, 30.0, true));
    let crowd = two(&w).crowd.clone().unwrap();
    let (obstacles, mut driver) = crowd.build(0.01, 30.0).unwrap();
    for k in 0..steps {
        let t = k as f64 * 0.01;
        let agent = AgentState {
            position: SVector::<f64, 2>::new(0.5 + t, 2.0),
            velocity: SVector::<f64, 2>::new(1.0, 0.0),
        };
        driver.advance(t, 0.01, &agent);
    }
    obstacles
}

#[test]
fn the_rates_are_the_derivatives_of_the_pose_within_a_segment() {
    let obstacles = stepped(300);
    for (name, o) in &obstacles {
        for k in [0usize, 17, 150, 299] {
            for frac in [0.25, 0.5, 0.75] {
                let t = (k as f64 + frac) * 0.01;
                let h = 1e-5;
                let (a, b, st) = (o.at(t - h), o.at(t + h), o.at(t));
                let v = (b.center - a.center) / (2.0 * h);
                assert!(
                    (v - st.velocity).norm() <= 1e-7 * (1.0 + v.norm()),
                    "{name} {t}: {v:?} vs {:?}",
                    st.velocity
                );
                let angle = |s: &ObstacleState<2>| s.rotation[(1, 0)].atan2(s.rotation[(0, 0)]);
                let mut d = angle(&b) - angle(&a);
                if d > std::f64::consts::PI {
                    d -= std::f64::consts::TAU;
                } else if d < -std::f64::consts::PI {
                    d += std::f64::consts::TAU;
                }
                let w = d / (2.0 * h);
                assert!(
                    (w - st.angular_velocity[(1, 0)]).abs() <= 1e-6 * (1.0 + w.abs()),
                    "{name} {t}: ω {w} vs {}",
                    st.angular_velocity[(1, 0)]
                );
                assert_eq!(st.semi_axes_rate, SVector::<f64, 2>::zeros());
            }
        }
    }
}

#[test]
fn the_speed_bound_holds_against_dense_sampling() {
    let obstacles = stepped(400);
    let normals: Vec<Vector2<f64>> = (0..32)
        .map(|j| {
            let a = j as f64 * std::f64::consts::TAU / 32.0;
            Vector2::new(a.cos(), a.sin())
        })
        .collect();
    let mut tight = 0.0f64;
    for (name, o) in &obstacles {
        for (t0, t1) in [
            (0.0, 0.01),
            (0.5, 0.51),
            (1.23, 1.24),
            (2.0, 2.5),
            (0.0, 4.0),
            (3.995, 4.2),
        ] {
            let bound = o.speed_bound(t0, t1);
            let n_samples = 200;
            for j in 0..n_samples {
                let (ta, tb) = (
                    t0 + (t1 - t0) * j as f64 / n_samples as f64,
                    t0 + (t1 - t0) * (j + 1) as f64 / n_samples as f64,
                );
                let (a, b) = (o.at(ta), o.at(tb));
                for n in &normals {
                    let rate = (support(&b, n) - support(&a, n)).abs() / (tb - ta);
                    assert!(
                        rate <= bound * (1.0 + 1e-9) + 1e-9,
                        "{name} [{t0}, {t1}]: {rate} > {bound}"
                    );
                    tight = tight.max(rate / bound.max(1e-12));
                }
                let st = o.at(ta);
                let pointwise =
                    st.velocity.norm() + st.angular_velocity[(1, 0)].abs() * st.semi_axes.max();
                assert!(pointwise <= bound, "{name} at {ta}: {pointwise} > {bound}");
            }
        }
    }
    // The bound is not vacuous: sampled rates come close to it.
    assert!(tight > 0.5, "{tight}");
}

#[test]
fn the_certificate_agrees_with_dense_sampling_on_crowd_runs() {
    // A dense crowd that ignores the agent (contacts likely), and one that avoids it.
    let mut contacts = 0;
    for (count, react) in [(30, false), (20, true)] {
        let w = world(&corridor(count, 6.0, react));
        for (backend, kind) in [
            (BackendKind::Rapier, InStep::Segment),
            (BackendKind::Ode, InStep::Hermite),
        ] {
            let out = run(
                &w,
                &RunOptions {
                    backend,
                    contacts: false,
                },
            )
            .unwrap();
            let AnyOutcome::Two(o) = &out else {
                unreachable!()
            };
            let r = &o.report;
            let dense = dense_min_typed(o, kind, 0.2, 20);
            let cert = r.certified_min_clearance.unwrap();
            assert!(
                cert <= dense + 1e-12,
                "{backend:?}: certified {cert} above dense {dense}"
            );
            if dense < -1e-9 {
                contacts += 1;
                assert!(
                    r.contact_intervals > 0 && r.verdict == Verdict::Fail,
                    "{backend:?}: missed {dense}: {r:?}"
                );
            }
            assert_eq!(r.undecided_intervals, 0, "{backend:?}");
        }
    }
    eprintln!("{contacts} runs with a contact");
}

#[test]
fn the_builtin_crowd_corridor_gets_its_expected_verdict_under_both_backends() {
    let text = cavf::world::builtin("crowd_corridor").unwrap();
    let w = world(text);
    assert_eq!(two(&w).crowd.as_ref().unwrap().pedestrians.len(), 24);
    for (backend, kind) in [
        (BackendKind::Rapier, InStep::Segment),
        (BackendKind::Ode, InStep::Hermite),
    ] {
        let out = run(
            &w,
            &RunOptions {
                backend,
                contacts: false,
            },
        )
        .unwrap();
        let AnyOutcome::Two(o) = &out else {
            unreachable!()
        };
        let r = &o.report;
        // Expected to fail: the pedestrians ignore the agent and walk into it.
        assert_eq!(r.verdict, Verdict::Fail, "{backend:?}");
        assert!(
            r.contact_intervals > 0 && r.penetration_steps > 0,
            "{backend:?}: {r:?}"
        );
        assert!(
            r.min_clearance_obstacle
                .as_deref()
                .unwrap()
                .starts_with("crowd["),
            "{r:?}"
        );
        assert_eq!(r.undecided_intervals, 0);
        let dense = dense_min_typed(o, kind, 0.2, 4);
        assert!(
            r.certified_min_clearance.unwrap() <= dense + 1e-12,
            "{backend:?}"
        );
    }
}

#[test]
fn a_crowd_run_twice_gives_identical_reports() {
    let w = world(&corridor(20, 5.0, true));
    let reports: Vec<String> = (0..2)
        .map(|_| {
            let out = run(&w, &RunOptions::default()).unwrap();
            let mut r = out.report().clone();
            r.wall_time_s = 0.0;
            format!("{r:?}")
        })
        .collect();
    assert_eq!(reports[0], reports[1]);
}

#[test]
fn rapier_poses_the_pedestrians_where_their_motions_are() {
    let w = world(&corridor(20, 2.0, true));
    let w = two(&w);
    let mut s = setup(w).unwrap();
    let mut state = w.initial_state();
    let mut rapier =
        Rapier2d::new(&state, w.agent.radius, w.agent.mass, &s.obstacles, false).unwrap();
    let mut controller = s.controller.clone();
    let dt = w.time.dt;
    let mut checked = 0;
    for k in 0..100 {
        let t = k as f64 * dt;
        s.drivers.advance(t, dt, &state);
        let u = SVector::<f64, 2>::new(1.0, 0.0);
        state = rapier.step(&mut controller, t, dt, &state, &u).unwrap();
        for ((name, o), (c, q)) in s.obstacles.iter().zip(rapier.obstacle_poses()) {
            let st = o.at(t + dt);
            assert!(
                (st.center - c).norm() <= 1e-12 * (1.0 + c.norm()),
                "{name} at {}: {c:?} vs {:?}",
                t + dt,
                st.center
            );
            assert!((st.rotation - q).norm() <= 1e-12, "{name} at {}", t + dt);
            checked += 1;
        }
    }
    assert_eq!(checked, 100 * s.obstacles.len());
}

#[test]
fn bad_crowd_sections_name_their_path() {
    let base = |crowd: &str| {
        format!(
            r#"{{ "name": "bad", "time": {{ "duration": 1.0 }}, "agent": {{ "position": [0.0, 0.0] }}, "goal": [5.0, 0.0],
                 "crowd": {crowd} }}"#
        )
    };
    let ped = r#"{ "position": [2.0, 2.0], "goals": [[4.0, 2.0]] }"#;
    for (crowd, path, words) in [
        (r#"{ "model": { "tau": 0.0 } }"#.to_string(), "crowd.model.tau", "> 0"),
        (r#"{ "model": { "view_angle": 400 } }"#.to_string(), "crowd.model.view_angle", "angle"),
        (r#"{ "pedestrians": [{ "position": [1.0], "goals": [[1.0, 1.0]] }] }"#.to_string(), "crowd.pedestrians[0].position", "components"),
        (format!(r#"{{ "pedestrians": [{ped}, {{ "position": [1.0, 1.0], "goals": [] }}] }}"#), "crowd.pedestrians[1].goals", "goal"),
        (r#"{ "pedestrians": [{ "position": [1.0, 1.0], "goals": [[1.0, 1.0], [2.0]] }] }"#.to_string(), "crowd.pedestrians[0].goals[1]", "components"),
        (r#"{ "pedestrians": [{ "position": [1.0, 1.0], "goals": [[3.0, 3.0]], "desired_speed": -1 }] }"#.to_string(), "crowd.pedestrians[0].desired_speed", "> 0"),
        (r#"{ "pedestrians": [{ "position": [0.1, 0.0], "goals": [[3.0, 3.0]] }] }"#.to_string(), "agent.position", "crowd[0]"),
        (r#"{ "pedestrians": [{ "position": [1.0, 1.0], "goals": [[3.0, 3.0]], "speed": 1 }] }"#.to_string(), "crowd.pedestrians[0].speed", "unknown field"),
        (r#"{ "generate": { "count": 5000, "seed": 1, "region": { "min": [1, 1], "max": [4, 4] } } }"#.to_string(), "crowd.generate.count", "--max-pedestrians"),
        (r#"{ "generate": { "count": 900, "seed": 1, "region": { "min": [1, 1], "max": [2, 2] } } }"#.to_string(), "crowd.generate.count", "could place only"),
        (r#"{ "on_arrival": "wander" }"#.to_string(), "crowd.on_arrival", "unknown variant"),
    ] {
        let text = base(&crowd);
        let e = parse_world("bad.json", &text).expect_err(&crowd);
        assert_eq!(e.path(), path, "{crowd}: {e}");
        assert!(e.to_string().contains(words), "{crowd}: {e}");
        assert!(e.to_string().starts_with("bad.json: "), "{e}");
    }
    // 3D: pedestrians walk in the horizontal plane.
    let text = r#"{ "name": "bad3", "time": { "duration": 1.0 }, "agent": { "position": [0.0, 0.0, 0.0] }, "goal": [5.0, 0.0, 0.0],
        "crowd": { "pedestrians": [{ "position": [2.0, 2.0, 0.0], "velocity": [1.0, 0.0, 0.5], "goals": [[4.0, 2.0, 0.0]] }] } }"#;
    let e = parse_world("bad3.json", text).unwrap_err();
    assert_eq!(e.path(), "crowd.pedestrians[0].velocity", "{e}");
}

#[test]
fn a_3d_crowd_runs_under_the_oracle() {
    let text = r#"{ "name": "crowd3", "time": { "dt": 0.01, "duration": 3.0 },
        "agent": { "position": [0.0, 0.0, 1.0], "radius": 0.2 }, "goal": [8.0, 0.0, 1.0], "goal_tolerance": 0.05,
        "field": { "d_i": 1.0, "a_i": 0.1 },
        "crowd": { "pedestrians": [
            { "position": [6.0, 0.3, 0.9], "goals": [[-2.0, 0.3, 0.9]] },
            { "position": [3.0, -2.0, 0.9], "goals": [[3.0, 3.0, 0.9]] } ] } }"#;
    let w = world(text);
    let out = run(&w, &RunOptions::default()).unwrap();
    let AnyOutcome::Three(o) = &out else {
        panic!("3D")
    };
    assert_eq!(
        o.obstacles
            .iter()
            .filter(|(n, _)| n.starts_with("crowd["))
            .count(),
        2
    );
    // The pedestrians moved horizontally at their height and turned about z.
    let st = o.obstacles[0].1.at(2.0);
    assert!(
        (st.center[2] - 0.9).abs() == 0.0 && st.center[0] < 4.5,
        "{st:?}"
    );
    assert_eq!(st.rotation[(2, 2)], 1.0);
    assert!(o.report.certified_min_clearance.is_some());
    assert_eq!(o.report.undecided_intervals, 0);
}

#[test]
fn the_crowd_campaign_spec_generates_crowds_deterministically() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/crowd_2d.json");
    let spec = cavf::campaign::spec::load_spec(&path).unwrap();
    let knobs = spec.crowd.clone().unwrap();
    // 9 m × 4 m of crowd region at 0.1–0.4 pedestrians per m².
    let area = 36.0;
    for seed in 0..20 {
        let a = cavf::campaign::generate(&spec, seed).unwrap();
        let b = cavf::campaign::generate(&spec, seed).unwrap();
        assert_eq!(a, b);
        let AnyWorld::Two(w) = a.validate("generated").unwrap() else {
            panic!("2D")
        };
        let crowd = w.crowd.unwrap();
        let n = crowd.pedestrians.len() as f64;
        assert!(
            n >= (knobs.density[0] * area).round() && n <= (knobs.density[1] * area).round(),
            "{n}"
        );
        for p in &crowd.pedestrians {
            assert!((1.5..=10.5).contains(&p.position.x) && (0.0..=4.0).contains(&p.position.y));
            assert!((1.08..=1.6).contains(&p.desired_speed));
            assert_eq!(p.goals.len(), 2);
        }
        assert!(w.obstacles.is_empty() && w.bounds.is_some());
    }
    let e = cavf::campaign::spec::parse_spec("bad.json", r#"{ "crowd": { "speed": [0.0, 1.0] } }"#)
        .unwrap_err();
    assert!(e.to_string().contains("crowd.speed"), "{e}");
}
