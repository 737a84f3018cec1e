//! Obstacles present over an interval only (a recorded pedestrian that enters and leaves,
//! docs/recordings.md, "Absence"): the certificate against brute force across the entry and
//! exit instants, an obstacle appearing on the agent, and controllers and backends that ignore
//! an absent obstacle.

mod common;

use std::process::Command;
use std::sync::Arc;

use cavf::geometry::Obstacle;
use cavf::geometry::motion::{Motion, Present};
use cavf::geometry::orientation::{rotation_2d, skew_2d};
use cavf::oracle::certificate::{AgentPath, Certifier, EventKind, InStep};
use common::clearance;
use nalgebra::Vector2;
use proptest::prelude::*;

/// A constant-motion ellipse present over `[from, until]` only.
fn present(
    c: [f64; 2],
    v: [f64; 2],
    s: [f64; 2],
    theta: f64,
    from: f64,
    until: f64,
) -> Obstacle<2> {
    let o = Obstacle::new(
        Vector2::from(c),
        Vector2::from(v),
        rotation_2d(theta),
        skew_2d(0.0),
        Vector2::from(s),
        Vector2::zeros(),
        1.0,
    )
    .unwrap();
    let motion: Arc<dyn Motion<2>> = Arc::new(Present::new(o.motion.clone(), from, until).unwrap());
    Obstacle::with_motion(motion, 1.0).unwrap()
}

/// Certifies the agent moving straight from `p0` to `p1` over `[0, 0.05]` in `n` steps among
/// `obstacles`, and checks every (step, obstacle) pair against `samples` sub-samples at which
/// the obstacle is present (plus its entry and exit instants when inside the step):
/// certified clear means no present sub-sample in contact; a contact is at an instant where the
/// obstacle is present and the clearance is negative; a present sub-sample in contact is a
/// contact or undecided, never clear. Returns (contacts certified, contacts sampled).
fn check(
    obstacles: &[Obstacle<2>],
    r: f64,
    p0: Vector2<f64>,
    p1: Vector2<f64>,
    n: usize,
) -> (usize, usize) {
    let named: Vec<(String, Obstacle<2>)> = obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("o{i}"), o.clone()))
        .collect();
    let mut cert = Certifier::new(&named, r, None);
    let states = |t: f64| named.iter().map(|(_, o)| o.at(t)).collect::<Vec<_>>();
    cert.start(&named, &states(0.0), 0.0, &p0);
    let v = (p1 - p0) / 0.05;
    let (mut certified, mut sampled) = (0, 0);
    for k in 0..n {
        let (t0, t1) = (0.05 * k as f64 / n as f64, 0.05 * (k + 1) as f64 / n as f64);
        let at = |t: f64| p0 + (p1 - p0) * (t / 0.05);
        let path = AgentPath::new(InStep::Segment, t0, t1, (at(t0), v), (at(t1), v));
        let before = cert.findings.events.len();
        cert.step(&named, &states(t0), &states(t1), &path);
        let events = &cert.findings.events[before..];
        for (i, o) in obstacles.iter().enumerate() {
            let (from, until) = o.motion.presence().unwrap();
            let mut times: Vec<f64> = (0..=200)
                .map(|j| t0 + (t1 - t0) * j as f64 / 200.0)
                .collect();
            times.extend([from, until].into_iter().filter(|t| (t0..=t1).contains(t)));
            let dense = times
                .iter()
                .filter(|&&t| o.present(t))
                .map(|&t| clearance(&o.at(t), &path.position(t), r))
                .fold(f64::INFINITY, f64::min);
            let event = events.iter().find(|e| e.obstacle == i).map(|e| e.kind);
            match event {
                None => assert!(
                    dense >= 0.0,
                    "clear, but {dense} at a present sub-sample of [{t0}, {t1}]"
                ),
                Some(EventKind::Contact { time, .. }) => {
                    certified += 1;
                    assert!(
                        o.present(time),
                        "a contact at {time}, outside [{from}, {until}]"
                    );
                    let c = clearance(&o.at(time), &path.position(time), r);
                    assert!(c < 0.0, "spurious contact at {time}: clearance {c}");
                }
                Some(EventKind::Undecided) => {}
                Some(EventKind::Bounds { .. }) => unreachable!(),
            }
            if dense < -1e-9 {
                sampled += 1;
                assert!(
                    event.is_some(),
                    "a present contact ({dense}) certified clear"
                );
            }
        }
    }
    (certified, sampled)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Random presence intervals (entry and exit inside steps, on sample instants, or outside
    /// the run), random obstacles and agent segments.
    #[test]
    fn the_certificate_is_sound_across_entry_and_exit(
        c in [-0.5..0.5f64, -0.5..0.5f64], v in [-3.0..3.0f64, -3.0..3.0f64],
        s in [0.05..0.6f64, 0.05..0.6f64], theta in -3.0..3.0f64,
        from in -0.01..0.05f64, length in 0.0..0.06f64, on_sample in any::<bool>(),
        p0 in [-1.0..1.0f64, -1.0..1.0f64], p1 in [-1.0..1.0f64, -1.0..1.0f64], r in 0.0..0.2f64,
    ) {
        let from = if on_sample { (from / 0.005).round() * 0.005 } else { from };
        let o = present(c, v, s, theta, from, from + length);
        check(&[o], r, Vector2::from(p0), Vector2::from(p1), 10);
    }
}

/// An obstacle that appears on the agent inside a step is a certified contact at the instant
/// it appears; over the steps before, the agent is clear (the obstacle is absent).
#[test]
fn an_obstacle_appearing_on_the_agent_is_a_contact_at_its_entry() {
    let entry = 0.0237;
    let o = present([0.0, 0.0], [0.0, 0.0], [0.5, 0.3], 0.4, entry, 0.04);
    let named = vec![("o".to_string(), o.clone())];
    let mut cert = Certifier::new(&named, 0.1, None);
    let p = Vector2::new(0.1, 0.0);
    cert.start(&named, &[o.at(0.0)], 0.0, &p);
    for k in 0..5 {
        let (t0, t1) = (0.01 * k as f64, 0.01 * (k + 1) as f64);
        let path = AgentPath::new(
            InStep::Segment,
            t0,
            t1,
            (p, Vector2::zeros()),
            (p, Vector2::zeros()),
        );
        cert.step(&named, &[o.at(t0)], &[o.at(t1)], &path);
    }
    let first = cert.findings.first_contact.expect("a contact");
    assert_eq!(first.time, entry);
    // [0.02, 0.03] from the entry, [0.03, 0.04], and the last instant of presence, 0.04, in
    // [0.04, 0.05] (the presence interval is closed).
    assert_eq!(cert.findings.contact_intervals, 3);
    let (certified, sampled) = check(&[o], 0.1, p, p, 5);
    assert_eq!((certified, sampled), (3, 3));
}

fn cavf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .unwrap()
}

/// A world crossing a pedestrian's track that is present only after the agent has arrived
/// (from t = 8 s): every controller and both backends give the trajectory of the same world
/// without the pedestrian, bit for bit; with `"presence": "always"` (held at its first
/// keyframe, on the path) the controllers that avoid obstacles do not. Every world also holds a far static obstacle with the
/// pedestrian's `d_i`: the CAVF's finite-difference step is `min d_i / 100` over the world's
/// obstacles, present or not.
#[test]
fn controllers_and_backends_ignore_an_absent_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("ped.csv"),
        "t,x,y,heading,a,b\n8,1,0,0,0.3,0.2\n9,1,1,0,0.3,0.2\n",
    )
    .unwrap();
    let world = |obstacles: &str| {
        format!(
            r#"{{"name": "w", "time": {{"dt": 0.01, "duration": 10.0}},
              "agent": {{"position": [0, 0], "radius": 0.1}}, "goal": [2, 0],
              "goal_tolerance": 0.05, "field": {{"d_i": 1.0, "a_i": 0.1}},
              "obstacles": [{{"name": "far", "center": [50, 50], "semi_axes": [0.3, 0.2]}}{obstacles}]}}"#
        )
    };
    let ped = |presence: &str| {
        format!(
            r#", {{"name": "ped", "motion": {{"model": "track", "file": "ped.csv", "interpolation": "linear", "presence": "{presence}"}}}}"#
        )
    };
    for (name, text) in [
        ("none", world("")),
        ("absent", world(&ped("keyframes"))),
        ("held", world(&ped("always"))),
    ] {
        std::fs::write(dir.path().join(format!("{name}.json")), text).unwrap();
    }
    for backend in ["ode", "rapier"] {
        for controller in ["cavf", "nominal", "modulation", "cbf", "apf", "orca"] {
            let trajectory = |name: &str| {
                let out = dir.path().join(format!("{name}-{backend}-{controller}"));
                let w = dir.path().join(format!("{name}.json"));
                let o = cavf(&[
                    "run",
                    w.to_str().unwrap(),
                    "--backend",
                    backend,
                    "--controller",
                    controller,
                    "--out",
                    out.to_str().unwrap(),
                ]);
                std::fs::read_to_string(out.join("trajectory.csv")).unwrap_or_else(|_| {
                    panic!(
                        "{name} {backend} {controller}: {}",
                        String::from_utf8_lossy(&o.stderr)
                    )
                })
            };
            let (none, absent, held) =
                (trajectory("none"), trajectory("absent"), trajectory("held"));
            let positions = |t: &str| -> Vec<String> {
                t.lines()
                    .map(|l| l.split(',').take(3).collect::<Vec<_>>().join(","))
                    .collect()
            };
            assert_eq!(
                positions(&none),
                positions(&absent),
                "{backend} {controller}"
            );
            if controller == "nominal" {
                // It walks through the pedestrian's first keyframe: a certified contact where
                // the pedestrian is held there, none where it is absent, and Rapier (its collider
                // disabled while absent) sees an intersection only where it is held.
                let report = |name: &str| -> serde_json::Value {
                    let out = dir.path().join(format!("{name}-{backend}-{controller}"));
                    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                        .unwrap()
                };
                let (absent, held) = (report("absent"), report("held"));
                assert_eq!(absent["verdict"], "pass", "{backend}: {absent}");
                assert_eq!(held["verdict"], "fail", "{backend}");
                if backend == "rapier" {
                    assert_eq!(absent["rapier_intersection_steps"], 0);
                    assert_eq!(absent["rapier_oracle_disagreement_steps"], 0);
                    assert!(held["rapier_intersection_steps"].as_u64().unwrap() > 0);
                }
            } else {
                // The nominal law ignores every obstacle.
                assert_ne!(positions(&none), positions(&held), "{backend} {controller}");
            }
        }
    }
}
