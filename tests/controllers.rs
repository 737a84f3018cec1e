//! The baselines under the same loop and oracle as the CAVF: each reaches the goal without
//! obstacles and avoids one static ellipse/ellipsoid (2D and 3D), the obstacle-blind nominal law
//! collides where the obstacle blocks the straight line, the CBF's barrier derivatives (ellipse and bounding disc) match
//! finite differences for moving, rotating, growing obstacles, the `controller` section parses
//! and is validated with JSON paths, a custom controller gets the full outputs through
//! `run_with`, and `cavf compare` is deterministic.

use std::process::Command;

use cavf::controllers::ControllerKind;
use cavf::controllers::cbf::{barrier, disc_barrier};
use cavf::geometry::Obstacle;
use cavf::geometry::orientation::{rotation_2d, rotation_3d, skew_2d, skew_3d};
use cavf::output::Verdict;
use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use cavf::world::{AnyWorld, parse_world};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

#[allow(dead_code)]
#[path = "../examples/custom_controller.rs"]
mod example;

const BASELINES: [&str; 4] = ["nominal", "modulation", "cbf", "apf"];

/// A world from JSON, with the controller section `controller` (raw JSON, or none).
fn world(dim: usize, obstacle: bool, controller: Option<&str>) -> AnyWorld {
    let (start, goal, ob) = if dim == 2 {
        (
            "[0.0, 0.0]",
            "[1.0, 0.05]",
            r#"{"name": "e", "center": [0.5, 0.0], "semi_axes": [0.12, 0.2], "orientation": 0.3}"#,
        )
    } else {
        (
            "[0.0, 0.0, 0.0]",
            "[1.0, 0.05, 0.03]",
            r#"{"name": "e", "center": [0.5, 0.0, 0.0], "semi_axes": [0.12, 0.2, 0.15], "orientation": [0.1, 0.2, 0.3]}"#,
        )
    };
    let obstacles = if obstacle { ob } else { "" };
    let controller = controller.map_or(String::new(), |c| format!(r#", "controller": {c}"#));
    let text = format!(
        r#"{{"name": "t{dim}", "time": {{"dt": 0.01, "duration": 12.0}},
            "agent": {{"position": {start}}}, "goal": {goal},
            "obstacles": [{obstacles}]{controller}}}"#
    );
    parse_world("test", &text)
        .unwrap()
        .validate("test")
        .unwrap()
}

fn run_kind(w: AnyWorld, kind: &str) -> AnyOutcome {
    let w = w.with_controller(ControllerKind::parse(kind).unwrap().defaults());
    run(
        &w,
        &RunOptions {
            backend: BackendKind::Rapier,
            contacts: false,
        },
    )
    .unwrap()
}

#[test]
fn every_baseline_reaches_the_goal_without_obstacles() {
    for dim in [2, 3] {
        for kind in BASELINES {
            let o = run_kind(world(dim, false, None), kind);
            let r = o.report();
            assert_eq!(r.verdict, Verdict::Pass, "{kind} {dim}D: {:?}", r.failures);
            assert!(
                r.reached_goal && r.time_to_goal.unwrap() < 12.0,
                "{kind} {dim}D"
            );
        }
    }
}

#[test]
fn every_avoiding_baseline_avoids_one_static_obstacle_and_nominal_collides() {
    for dim in [2, 3] {
        for kind in ["modulation", "cbf", "apf", "cavf"] {
            let o = run_kind(world(dim, true, None), kind);
            let r = o.report();
            assert_eq!(r.penetration_steps, 0, "{kind} {dim}D: {:?}", r.failures);
            assert_eq!(r.verdict, Verdict::Pass, "{kind} {dim}D: {:?}", r.failures);
            assert!(r.min_clearance.unwrap() > 0.0, "{kind} {dim}D");
        }
        let o = run_kind(world(dim, true, None), "nominal");
        let r = o.report();
        assert!(
            r.penetration_steps > 0,
            "nominal {dim}D goes through the obstacle"
        );
        assert_eq!(r.verdict, Verdict::Fail);
    }
}

#[test]
fn the_controller_section_selects_the_controller_and_is_validated() {
    // The default (no section) is the CAVF, bit for bit the same run as `"kind": "cavf"`.
    let a = run_kind(world(2, true, None), "cavf");
    let b = run(
        &world(2, true, Some(r#"{"kind": "cavf"}"#)),
        &RunOptions::default(),
    )
    .unwrap();
    let (AnyOutcome::Two(a), AnyOutcome::Two(b)) = (a, b) else {
        panic!("2D")
    };
    assert_eq!(a.samples, b.samples);
    // Parameters other than the defaults change the run.
    let c = run(
        &world(2, true, Some(r#"{"kind": "cbf", "alpha": 8.0}"#)),
        &RunOptions::default(),
    )
    .unwrap();
    let d = run_kind(world(2, true, None), "cbf");
    assert_ne!(c.report().min_clearance, d.report().min_clearance);
    // Bad parameters and unknown keys name the JSON path.
    for (section, path) in [
        (r#"{"kind": "cbf", "alpha": -1.0}"#, "controller.alpha"),
        (r#"{"kind": "modulation", "rho": 0.0}"#, "controller.rho"),
        (r#"{"kind": "apf", "rho0": -2.0}"#, "controller.rho0"),
        (r#"{"kind": "nominal", "kp": 1.0, "kq": 2.0}"#, "controller"),
        (r#"{"kind": "pid"}"#, "controller"),
    ] {
        let text = format!(
            r#"{{"name": "x", "time": {{"duration": 1.0}}, "agent": {{"position": [0.0, 0.0]}},
                "goal": [1.0, 0.0], "controller": {section}}}"#
        );
        let e = parse_world("bad.json", &text).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains(path), "{section}: {e}");
    }
    // A world without the section is written without it.
    let file = parse_world("w", cavf::world::builtin("walls").unwrap()).unwrap();
    assert!(!file.to_json().contains("controller"));
}

/// Central differences of `h` along the motion: `ḣ` and `ḧ` match the barrier's closed forms.
/// With `disc`, the distance barrier of the bounding disc ([`disc_barrier`]), else the
/// ellipse's.
fn check_barrier<const D: usize>(
    o: &Obstacle<D>,
    t: f64,
    p: SVector<D>,
    v: SVector<D>,
    u: SVector<D>,
    disc: bool,
) -> Result<(), TestCaseError> {
    let h_at = |s: f64| {
        // The agent under constant u: P(t + s) = P + V s + u s²/2.
        let q = p + v * s + u * (0.5 * s * s);
        let w = v + u * s;
        if disc {
            disc_barrier(o, 0.0, 1.0, t + s, &q, &w).expect("off the center")
        } else {
            barrier(o, 0.0, 1.0, t + s, &q, &w)
        }
    };
    let c = h_at(0.0);
    let eps = 1e-4;
    let (hp, hm) = (h_at(eps), h_at(-eps));
    let h_dot_fd = (hp.h - hm.h) / (2.0 * eps);
    let h_ddot_fd = (hp.h - 2.0 * c.h + hm.h) / (eps * eps);
    // ḧ = A·u + b, b recovered from β = −b − 2α ḣ − α² h with α = 1.
    let b = -c.beta - 2.0 * c.h_dot - c.h;
    let h_ddot = c.a.dot(&u) + b;
    let scale = 1.0 + c.h.abs() + c.h_dot.abs() + h_ddot.abs();
    prop_assert!(
        (c.h_dot - h_dot_fd).abs() <= 1e-6 * scale,
        "ḣ {} vs {}",
        c.h_dot,
        h_dot_fd
    );
    prop_assert!(
        (h_ddot - h_ddot_fd).abs() <= 1e-4 * scale,
        "ḧ {} vs {}",
        h_ddot,
        h_ddot_fd
    );
    Ok(())
}

type SVector<const D: usize> = nalgebra::SVector<f64, D>;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The CBF's barrier derivatives include the obstacle's motion, rotation and growth.
    #[test]
    fn cbf_barrier_derivatives_match_finite_differences_2d(
        c in prop::array::uniform2(-1.0..1.0f64), vel in prop::array::uniform2(-1.0..1.0f64),
        theta in -3.0..3.0f64, omega in -2.0..2.0f64,
        s in prop::array::uniform2(0.2..1.0f64), sr in prop::array::uniform2(-0.05..0.2f64),
        p in prop::array::uniform2(-3.0..3.0f64), v in prop::array::uniform2(-2.0..2.0f64),
        u in prop::array::uniform2(-2.0..2.0f64), t in 0.0..1.0f64,
    ) {
        let o = Obstacle::new(Vector2::from(c), Vector2::from(vel), rotation_2d(theta), skew_2d(omega),
            Vector2::from(s), Vector2::from(sr), 2.0).unwrap();
        check_barrier(&o, t, Vector2::from(p), Vector2::from(v), Vector2::from(u), false)?;
    }

    #[test]
    fn cbf_barrier_derivatives_match_finite_differences_3d(
        c in prop::array::uniform3(-1.0..1.0f64), vel in prop::array::uniform3(-1.0..1.0f64),
        rpy in prop::array::uniform3(-3.0..3.0f64), omega in prop::array::uniform3(-2.0..2.0f64),
        s in prop::array::uniform3(0.2..1.0f64), sr in prop::array::uniform3(-0.05..0.2f64),
        p in prop::array::uniform3(-3.0..3.0f64), v in prop::array::uniform3(-2.0..2.0f64),
        u in prop::array::uniform3(-2.0..2.0f64), t in 0.0..1.0f64,
    ) {
        let o = Obstacle::new(Vector3::from(c), Vector3::from(vel), rotation_3d(rpy),
            skew_3d(Vector3::from(omega)), Vector3::from(s), Vector3::from(sr), 2.0).unwrap();
        check_barrier(&o, t, Vector3::from(p), Vector3::from(v), Vector3::from(u), false)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The bounding disc's distance barrier: its derivatives include the obstacle's motion and
    /// growth, and do not depend on its rotation. Agents within 0.1 m of the center, where the
    /// normal turns fast, and near-equal semi-axes (the largest one switches) are left out.
    #[test]
    fn cbf_disc_barrier_derivatives_match_finite_differences_2d(
        c in prop::array::uniform2(-1.0..1.0f64), vel in prop::array::uniform2(-1.0..1.0f64),
        theta in -3.0..3.0f64, omega in -2.0..2.0f64,
        s in prop::array::uniform2(0.2..1.0f64), sr in prop::array::uniform2(-0.05..0.2f64),
        p in prop::array::uniform2(-3.0..3.0f64), v in prop::array::uniform2(-2.0..2.0f64),
        u in prop::array::uniform2(-2.0..2.0f64), t in 0.0..1.0f64,
    ) {
        let o = Obstacle::new(Vector2::from(c), Vector2::from(vel), rotation_2d(theta), skew_2d(omega),
            Vector2::from(s), Vector2::from(sr), 2.0).unwrap();
        let st = o.at(t);
        prop_assume!((st.semi_axes[0] - st.semi_axes[1]).abs() > 0.01);
        prop_assume!((Vector2::from(p) - st.center).norm() > 0.1);
        check_barrier(&o, t, Vector2::from(p), Vector2::from(v), Vector2::from(u), true)?;
        let turning = Obstacle::new(Vector2::from(c), Vector2::from(vel), rotation_2d(theta),
            skew_2d(omega + 100.0), Vector2::from(s), Vector2::from(sr), 2.0).unwrap();
        let (a, b) = (
            disc_barrier(&o, 0.0, 1.0, t, &Vector2::from(p), &Vector2::from(v)).unwrap(),
            disc_barrier(&turning, 0.0, 1.0, t, &Vector2::from(p), &Vector2::from(v)).unwrap(),
        );
        prop_assert!((a.beta - b.beta).abs() <= 1e-9 * (1.0 + a.beta.abs()) && a.a == b.a);
    }
}

#[test]
fn a_custom_controller_gets_the_full_outputs_through_run_with() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    example::run_example(&out);
    for f in [
        "trajectory.csv",
        "diagnostics.csv",
        "report.json",
        "path.svg",
        "field.svg",
        "convergence.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let header = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(header.starts_with("t,px,py,vx,vy,ux,uy,clearance\n"));
    let diag = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert!(diag.starts_with("t,clearance\n"));
    assert_eq!(diag.lines().count(), header.lines().count());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["verdict"], "pass", "{report}");
}

#[test]
fn run_with_a_baseline_writes_its_diagnostics_and_keeps_the_trajectory_header() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cbf");
    let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(["run", "moving_ellipse", "--controller", "cbf", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let t = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(t.starts_with("t,px,py,vx,vy,ux,uy,clearance\n"));
    let d = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert!(
        d.starts_with("t,active,qp,h_min,constraints,beyond,discs,relaxed,slack,backup\n"),
        "{}",
        &d[..60]
    );
    assert!(
        !out.join("field.svg").exists(),
        "the CBF has no velocity field to draw"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(["run", "moving_ellipse", "--controller", "pid"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn compare_is_deterministic_and_counts_every_controller() {
    let dir = tempfile::tempdir().unwrap();
    let run_compare = |out: &std::path::Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args([
                "compare",
                "--controllers",
                "cavf,nominal,cbf,cavf-dhdt",
                "walls",
                "single_ellipse",
                "moving_ellipse",
                "--out",
            ])
            .arg(out)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_compare(&a);
    run_compare(&b);
    for f in ["compare.json", "compare.md", "rates.svg", "clearance.svg"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between reruns");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("compare.json")).unwrap()).unwrap();
    let rows = json["controllers"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    // `cavf-dhdt` is the CAVF with ∂h/∂t: the same run among static obstacles (∂h/∂t = 0),
    // another one where the obstacle moves.
    assert_eq!(rows[3]["controller"], "cavf-dhdt");
    assert_eq!(rows[3]["results"][0], rows[0]["results"][0]);
    assert_ne!(rows[3]["results"][2], rows[0]["results"][2]);
    assert_eq!(rows[0]["controller"], "cavf");
    assert_eq!(rows[0]["summary"]["worlds"], 3);
    assert_eq!(rows[0]["summary"]["passed"], 3);
    // The nominal law goes through single_ellipse's obstacle.
    assert!(rows[1]["summary"]["collision"]["count"].as_u64().unwrap() >= 1);
}

#[test]
fn compare_on_a_spec_shards_and_merges_to_the_unsharded_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let compare = |out: &std::path::Path, shard: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_cavf"));
        c.args([
            "compare",
            "--controllers",
            "cbf,nominal",
            "--spec",
            "2d",
            "--count",
            "6",
        ]);
        c.args(["--seed", "3", "--jobs", "1", "--out"]).arg(out);
        if let Some(s) = shard {
            c.args(["--shard", s]);
        }
        let o = c.output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let whole = dir.path().join("whole");
    compare(&whole, None);
    let (s0, s1) = (dir.path().join("s0"), dir.path().join("s1"));
    compare(&s0, Some("0/2"));
    compare(&s1, Some("1/2"));
    let merged = dir.path().join("merged");
    let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(["compare-merge"])
        .args([&s0, &s1])
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in [
        "compare.json",
        "compare.md",
        "rates.svg",
        "clearance.svg",
        "cbf/summary.json",
    ] {
        let (x, y) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
        );
        assert!(x == y, "{f}: the merged shards differ from the whole run");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("compare.json")).unwrap()).unwrap();
    assert_eq!(json["source"], "campaign");
    assert_eq!(json["controllers"][0]["summary"]["worlds"], 6);
    assert_eq!(json["controllers"][0]["summary"]["first_seed"], 3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// One static ellipse: the modulation scales the normal part of `f` by `λ_r = 1 − 1/Γ` when
    /// `f` approaches the obstacle (0 on the boundary: impenetrable) and keeps it when it leaves
    /// (no tail effect), so `n·v_d = λ_r (n·f)` (Huber et al. 2019, eq. 8–10).
    #[test]
    fn modulation_scales_the_normal_velocity_by_the_reference_eigenvalue(
        theta in -3.0..3.0f64, s in prop::array::uniform2(0.1..0.5f64),
        dir in -3.2..3.2f64, gap in 0.001..2.0f64,
    ) {
        use cavf::controllers::{Environment, Modulation, ModulationParams};
        let o = Obstacle::fixed(Vector2::new(0.3, -0.2), rotation_2d(theta), Vector2::from(s)).unwrap();
        let goal = Vector2::new(3.0, 1.0);
        let st = o.at(0.0);
        // A point outside: a boundary point pushed out along its normal.
        let pb = st.boundary_point(&Vector2::new(dir.cos(), dir.sin()));
        let n_b = st.project(&pb).normal;
        let p = pb + n_b * gap;
        let env = Environment { goal, obstacles: vec![o.clone()], influence: vec![0.3], domain: None, agent_radius: 0.0, max_input: None };
        let m = Modulation::new(ModulationParams::default(), env).unwrap();
        let (v_d, gamma) = m.desired_velocity(0.0, &p);
        let y = st.to_local(&p);
        let n = (st.rotation * y.component_div(&st.semi_axes.component_mul(&st.semi_axes))).normalize();
        let f = goal - p;
        let lambda_r = if n.dot(&f) < 0.0 { 1.0 - 1.0 / gamma } else { 1.0 };
        prop_assert!((gamma - y.component_div(&st.semi_axes).norm_squared()).abs() < 1e-12 * gamma);
        prop_assert!((n.dot(&v_d) - lambda_r * n.dot(&f)).abs() <= 1e-9 * (1.0 + f.norm()),
            "n·v_d {} vs λ_r n·f {}", n.dot(&v_d), lambda_r * n.dot(&f));
    }
}

#[test]
fn compare_refuses_bad_input_before_writing_anything() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["compare", "--controllers", "cavf,pid", "walls"],
        vec!["compare", "--controllers", "cavf,cavf", "walls"],
        vec!["compare", "--controllers", "cavf", "walls", "no_such_world"],
        vec![
            "compare",
            "--controllers",
            "cavf",
            "--spec",
            "no_such_spec.json",
        ],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// The CBF's exact projection (the solver's back-up) is feasible and no feasible point of a
    /// dense sample is closer to `u_nom`; when it finds none, no sampled point is feasible.
    #[test]
    fn cbf_enumeration_projects_exactly(
        rows in prop::collection::vec((-3.2..3.2f64, -2.0..2.0f64), 1..5),
        u_nom in prop::array::uniform2(-3.0..3.0f64),
    ) {
        use cavf::controllers::cbf::{BarrierConstraint, project_by_enumeration};
        let cs: Vec<BarrierConstraint<2>> = rows.iter().map(|(angle, beta)| BarrierConstraint {
            a: Vector2::new(angle.cos(), angle.sin()) * 2.0, beta: *beta, h: 1.0, h_dot: 0.0,
        }).collect();
        let u_nom = Vector2::from(u_nom);
        let feasible = |u: &Vector2<f64>| cs.iter().all(|c| c.a.dot(u) >= c.beta - 1e-9);
        let found = project_by_enumeration(&cs, &u_nom);
        let mut closest = f64::INFINITY;
        for i in 0..120 {
            for j in 0..120 {
                let v = Vector2::new(-6.0 + 0.1 * i as f64, -6.0 + 0.1 * j as f64);
                if feasible(&v) {
                    closest = closest.min((v - u_nom).norm());
                }
            }
        }
        match found {
            Some(u) => {
                prop_assert!(feasible(&u));
                prop_assert!((u - u_nom).norm() <= closest + 1e-9, "{} > {}", (u - u_nom).norm(), closest);
            }
            None => prop_assert!(closest.is_infinite(), "feasible sample at {closest}"),
        }
    }
}

#[test]
fn a_campaign_directory_is_never_resumed_with_another_controller() {
    let dir = tempfile::tempdir().unwrap();
    let campaign = |out: &std::path::Path, controller: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_cavf"));
        c.args(["campaign", "--count", "2", "--jobs", "1", "--out"])
            .arg(out);
        if let Some(k) = controller {
            c.args(["--controller", k]);
        }
        c.output().unwrap().status.code()
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    assert_eq!(campaign(&a, Some("nominal")), Some(0));
    assert_eq!(
        campaign(&a, Some("nominal")),
        Some(0),
        "the same controller resumes"
    );
    assert_eq!(
        campaign(&a, None),
        Some(2),
        "a nominal campaign is not resumed by the CAVF"
    );
    assert_eq!(campaign(&b, None), Some(0));
    assert_eq!(
        campaign(&b, Some("cbf")),
        Some(2),
        "a CAVF campaign is not resumed by the CBF"
    );
    assert_eq!(campaign(&b, Some("cavf")), Some(0));
}
