//! Search (docs/search.md): worlds as points, falsification and shrinking.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use cavf::campaign::sphere::{MovingBall, separated};
use cavf::campaign::{CampaignSpec, load_spec};
use cavf::search::{Point, SearchSpace, SpaceError, SpecSpace};
use proptest::prelude::*;

fn cavf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .expect("cavf runs")
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn space_2d() -> SearchSpace {
    SearchSpace::of_spec(CampaignSpec::default_2d(), "2d").unwrap()
}

/// The default 2D space with `k` candidate segments per element and no shifted candidates.
fn space_2d_k(k: usize) -> SearchSpace {
    SearchSpace::Spec(Box::new(
        SpecSpace::with_candidates(CampaignSpec::default_2d(), "2d", k, k).unwrap(),
    ))
}

/// The dimension of the default 2D space.
fn d_2d() -> usize {
    space_2d().dimension()
}

/// The world of `z` as JSON text, or the infeasibility's distance as text.
fn bytes(space: &SearchSpace, z: &[f64]) -> String {
    match space.world(z).unwrap() {
        Point::Feasible(w) => w.to_json(),
        Point::Infeasible(i) => format!("infeasible {:?}", i),
    }
}

/// A brute-force check of the generator's assumptions on a world of the constant model: the
/// bounding balls of every two obstacles stay `margin` apart, and each stays
/// `start_goal.margin` from the start and the goal, over the duration.
fn assumptions_hold(spec: &CampaignSpec, world: &cavf::world::WorldFile) -> bool {
    let t = spec.time.duration;
    let balls: Vec<MovingBall> = world
        .obstacles
        .iter()
        .map(|o| {
            MovingBall::of_obstacle(
                &o.center,
                o.velocity.as_deref().unwrap(),
                &o.semi_axes,
                o.semi_axes_rate.as_deref().unwrap(),
            )
        })
        .collect();
    let r = world.agent.radius;
    let ends = [
        MovingBall::point(&world.agent.position, r),
        MovingBall::point(&world.goal, r),
    ];
    let d2: f64 = world
        .agent
        .position
        .iter()
        .zip(&world.goal)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    let apart = d2 >= spec.start_goal.min_distance * spec.start_goal.min_distance;
    apart
        && balls.iter().enumerate().all(|(i, a)| {
            ends.iter()
                .all(|e| separated(a, e, spec.start_goal.margin, t))
                && balls[..i]
                    .iter()
                    .all(|b| separated(a, b, spec.obstacles.margin, t))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The same point gives the same bytes twice; every point gives a valid world that
    /// satisfies the assumptions, or an infeasibility with a positive distance that is the sum
    /// of its listed violations.
    #[test]
    fn points_map_to_one_world_or_an_explicit_infeasibility(
        z in proptest::collection::vec(0.0f64..=1.0, 63)
    ) {
        let space = space_2d();
        prop_assert_eq!(bytes(&space, &z), bytes(&space, &z));
        match space.world(&z).unwrap() {
            Point::Feasible(w) => {
                prop_assert!(w.validate("point").is_ok());
                prop_assert!(assumptions_hold(&CampaignSpec::default_2d(), &w));
            }
            Point::Infeasible(i) => {
                prop_assert!(i.distance > 0.0);
                prop_assert!(!i.violations.is_empty());
                let sum: f64 = i.violations.iter().map(|v| v.metres).sum();
                prop_assert_eq!(sum, i.distance);
            }
        }
    }
}

/// Over many points of the one-candidate space (where both outcomes are common), the
/// feasibility decision agrees with a brute-force check of the assumptions in both directions.
#[test]
fn feasibility_is_the_generator_s_assumptions() {
    let space = space_2d_k(1);
    let spec = CampaignSpec::default_2d();
    let mut rng = cavf::rng::Rng::from_seed(3);
    let mut seen = [0usize; 2];
    for _ in 0..2000 {
        let z: Vec<f64> = (0..space.dimension()).map(|_| rng.unit()).collect();
        match space.world(&z).unwrap() {
            Point::Feasible(w) => {
                assert!(assumptions_hold(&spec, &w));
                seen[0] += 1;
            }
            Point::Infeasible(i) => {
                assert!(i.distance > 0.0);
                seen[1] += 1;
            }
        }
    }
    assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
}

/// The fraction of feasible uniform points, of `n` drawn from `seed`.
fn feasible_fraction(space: &SearchSpace, n: usize, seed: u64) -> f64 {
    let mut rng = cavf::rng::Rng::from_seed(seed);
    let mut feasible = 0;
    for _ in 0..n {
        let z: Vec<f64> = (0..space.dimension()).map(|_| rng.unit()).collect();
        if let Point::Feasible(w) = space.world(&z).unwrap() {
            assert!(assumptions_hold(space_spec(space), &w));
            feasible += 1;
        }
    }
    feasible as f64 / n as f64
}

fn space_spec(space: &SearchSpace) -> &CampaignSpec {
    match space {
        SearchSpace::Spec(s) => s.spec(),
        SearchSpace::World(_) => unreachable!("a spec's space"),
    }
}

/// With the shifted candidates, almost every point of the default 2D space is feasible (with
/// one draw per element most are not), and every feasible world satisfies the assumptions.
#[test]
fn candidates_make_almost_every_point_feasible() {
    let one = feasible_fraction(&space_2d_k(1), 2000, 21);
    let four = feasible_fraction(&space_2d_k(4), 2000, 21);
    let default = feasible_fraction(&space_2d(), 2000, 21);
    eprintln!("feasible: 1 draw {one}, 4 slots {four}, default {default}");
    assert!(one < 0.5, "{one}");
    assert!(four > one, "{four} {one}");
    assert!(default >= 0.98, "{default}");
}

/// Obstacle `i` is the first of its candidates that fits: when candidate 0 of every element
/// fits, the world is the one-candidate space's world of those segments, and the later
/// candidates' coordinates change nothing.
#[test]
fn the_first_fitting_candidate_is_taken() {
    let (one, four) = (space_2d_k(1), space_2d_k(4));
    let (agent, sg, obstacle) = (2, 6, 11);
    let mut rng = cavf::rng::Rng::from_seed(5);
    let mut checked = 0;
    for _ in 0..400 {
        let z1: Vec<f64> = (0..one.dimension()).map(|_| rng.unit()).collect();
        let Point::Feasible(w1) = one.world(&z1).unwrap() else {
            continue;
        };
        // Spread z1's segments into candidate 0 of each element; fill the rest at random.
        let mut z4: Vec<f64> = (0..four.dimension()).map(|_| rng.unit()).collect();
        z4[..agent].copy_from_slice(&z1[..agent]);
        z4[agent..agent + sg].copy_from_slice(&z1[agent..agent + sg]);
        let base = agent + 4 * sg;
        for i in 0..5 {
            let from = agent + sg + i * obstacle;
            let to = base + i * 4 * obstacle;
            z4[to..to + obstacle].copy_from_slice(&z1[from..from + obstacle]);
        }
        let Point::Feasible(w4) = four.world(&z4).unwrap() else {
            panic!("candidate 0 fits, so the point is feasible")
        };
        assert_eq!(w1.obstacles, w4.obstacles);
        assert_eq!(w1.agent.position, w4.agent.position);
        assert_eq!(w1.goal, w4.goal);
        checked += 1;
    }
    assert!(checked > 20, "{checked}");
}

/// Every spec of specs/ (oscillation, waypoints, crowd, perception families) and the 3D default
/// has a fixed dimension, and each of a few points maps deterministically to a valid world or
/// an explicit infeasibility.
#[test]
fn every_family_has_a_space() {
    // Every shipped spec but the CrowdNav scene, which has none (a test below).
    let mut specs: Vec<(String, CampaignSpec)> = std::fs::read_dir(repo("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| (p.display().to_string(), load_spec(&p).unwrap()))
        .filter(|(_, spec)| spec.crowdnav.is_none())
        .collect();
    specs.sort_by(|a, b| a.0.cmp(&b.0));
    specs.push(("3d".into(), CampaignSpec::default_3d()));
    assert!(specs.len() >= 5);
    let mut rng = cavf::rng::Rng::from_seed(11);
    for (name, spec) in specs {
        let space = SearchSpace::of_spec(spec, &name).unwrap();
        let d = space.dimension();
        assert_eq!(space.layout().len(), d, "{name}");
        let mut feasible = 0;
        for _ in 0..20 {
            let z: Vec<f64> = (0..d).map(|_| rng.unit()).collect();
            assert_eq!(bytes(&space, &z), bytes(&space, &z), "{name}");
            match space.world(&z).unwrap() {
                Point::Feasible(w) => {
                    assert!(w.validate(&name).is_ok());
                    feasible += 1;
                }
                Point::Infeasible(i) => assert!(i.distance > 0.0, "{name}"),
            }
        }
        eprintln!("{name}: d = {d}, {feasible}/20 feasible");
    }
}

#[test]
fn points_of_the_wrong_length_or_outside_the_cube_are_errors() {
    let space = space_2d();
    assert_eq!(
        space.world(&[0.5; 62]),
        Err(SpaceError::Length {
            expected: d_2d(),
            got: 62
        })
    );
    let mut z = vec![0.5; d_2d()];
    z[7] = 1.5;
    assert_eq!(
        space.world(&z),
        Err(SpaceError::OutOfRange {
            index: 7,
            value: 1.5
        })
    );
    z[7] = f64::NAN;
    assert!(matches!(
        space.world(&z),
        Err(SpaceError::OutOfRange { index: 7, .. })
    ));
}

/// A world file of the moving ellipse with `parameters` added.
fn parameter_world(dir: &Path, parameters: serde_json::Value) -> PathBuf {
    let mut w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo("worlds/moving_ellipse.json")).unwrap())
            .unwrap();
    w["parameters"] = parameters;
    let path = dir.join("scene.json");
    std::fs::write(&path, serde_json::to_string_pretty(&w).unwrap()).unwrap();
    path
}

#[test]
fn world_file_parameters_map_linearly_in_sorted_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = parameter_world(
        dir.path(),
        serde_json::json!({"obstacles[0].velocity[1]": [0.2, 1.0], "agent.position[0]": [0.0, 0.3]}),
    );
    let space = SearchSpace::load(&path).unwrap();
    assert_eq!(space.dimension(), 2);
    let names: Vec<String> = space.layout().into_iter().map(|s| s.name).collect();
    assert_eq!(names, ["agent.position[0]", "obstacles[0].velocity[1]"]);
    let Point::Feasible(w) = space.world(&[0.5, 0.25]).unwrap() else {
        panic!("infeasible")
    };
    assert_eq!(w.agent.position[0], 0.0 + (0.3 - 0.0) * 0.5);
    assert_eq!(
        w.obstacles[0].velocity.as_ref().unwrap()[1],
        0.2 + (1.0 - 0.2) * 0.25
    );
    // A point whose world breaks a rule of the format is infeasible, not an error.
    let bad = parameter_world(
        dir.path(),
        serde_json::json!({"obstacles[0].semi_axes[0]": [-1.0, 0.1]}),
    );
    let space = SearchSpace::load(&bad).unwrap();
    assert!(matches!(space.world(&[0.0]).unwrap(), Point::Infeasible(_)));
    assert!(matches!(space.world(&[1.0]).unwrap(), Point::Feasible(_)));
}

#[test]
fn bad_parameters_name_the_file_and_the_path() {
    let dir = tempfile::tempdir().unwrap();
    for (parameters, needle) in [
        (
            serde_json::json!({"obstacles[3].velocity[1]": [0.0, 1.0]}),
            "no such value",
        ),
        (
            serde_json::json!({"agent.position[0]": [0.3, 0.0]}),
            "empty range",
        ),
        (
            serde_json::json!({"agent.position[0]": [0.3]}),
            "expected a range",
        ),
        (
            serde_json::json!({"obstacles[0].name": [0.0, 1.0]}),
            "not a number",
        ),
        (
            serde_json::json!({"agent..position": [0.0, 1.0]}),
            "not a JSON path",
        ),
    ] {
        let path = parameter_world(dir.path(), parameters.clone());
        let err = SearchSpace::load(&path).unwrap_err();
        let key = parameters
            .as_object()
            .unwrap()
            .keys()
            .next()
            .unwrap()
            .clone();
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains(&key), "{err}");
        assert!(err.contains(needle), "{err}");
    }
}

#[test]
fn print_world_and_print_space_from_the_command_line() {
    let out = cavf(&["campaign", "--print-space"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains(&format!("d = {}", d_2d())), "{text}");
    assert!(text.contains("obstacles[4].center[1]"));
    // A feasible point: the printed world equals the library's.
    let space = space_2d();
    let mut rng = cavf::rng::Rng::from_seed(1);
    let z = loop {
        let z: Vec<f64> = (0..d_2d()).map(|_| rng.unit()).collect();
        if matches!(space.world(&z).unwrap(), Point::Feasible(_)) {
            break z;
        }
    };
    let arg: Vec<String> = z.iter().map(|x| x.to_string()).collect();
    let out = cavf(&["campaign", "--print-world", &arg.join(",")]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(String::from_utf8(out.stdout).unwrap(), bytes(&space, &z));
    let json = serde_json::to_string(&z).unwrap();
    let out = cavf(&["campaign", "--print-world", &json]);
    assert_eq!(String::from_utf8(out.stdout).unwrap(), bytes(&space, &z));
    let last = arg.len() - 1;
    let wrong_length = format!("dimension {}", d_2d());
    let outside = format!("z[{last}] = 1.5 is outside [0, 1]");
    let outside_z = format!("{},1.5", arg[..last].join(","));
    for (bad, needle) in [
        ("0.5,0.5", wrong_length.as_str()),
        (outside_z.as_str(), outside.as_str()),
        ("x", "--print-world"),
    ] {
        let out = cavf(&["campaign", "--print-world", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(out.stdout.is_empty());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--print-world") && err.contains(needle),
            "{err}"
        );
    }
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The evaluations of falsify.json without anything that could differ between runs.
fn evaluations(dir: &Path) -> String {
    let v = read_json(&dir.join("falsify.json"));
    serde_json::to_string(&v["methods"]).unwrap()
}

/// Random search on the default 2D spec under the paper's law finds a certified contact within
/// a small budget (about 3 % of feasible random worlds collide); the best world replays with
/// `cavf run` to a certified contact of the same depth; and the evaluations are the same with 1
/// and 2 threads.
#[test]
fn falsify_finds_a_contact_that_replays_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (out, jobs) in [(&a, "1"), (&b, "2")] {
        let out_s = out.to_str().unwrap();
        let o = cavf(&[
            "falsify",
            "--controller",
            "cavf",
            "--method",
            "random",
            "--budget",
            "400",
            "--seed",
            "0",
            "--jobs",
            jobs,
            "--out",
            out_s,
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert_eq!(evaluations(&a), evaluations(&b));
    let record = read_json(&a.join("falsify.json"));
    let m = &record["methods"][0];
    assert_eq!(m["best_verdict"], "contact", "{}", m["best_robustness"]);
    let first = m["simulations_to_first_falsification"].as_u64().unwrap();
    assert!(first >= 1 && first <= m["simulations"].as_u64().unwrap());
    // The evaluation of the first falsification is a contact with a negative robustness, and
    // no evaluation before it falsifies.
    let evals = m["evaluations"].as_array().unwrap();
    let k = evals
        .iter()
        .position(|e| e["verdict"] == "contact")
        .unwrap();
    assert_eq!(evals[k]["simulation"].as_u64(), Some(first));
    assert!(
        evals
            .iter()
            .all(|e| (e["verdict"] == "contact") == (e["robustness"].as_f64().unwrap() < 0.0))
    );
    assert!(
        evals
            .iter()
            .filter(|e| e["verdict"] == "infeasible")
            .all(|e| e["simulation"].is_null())
    );
    // Replay.
    let best = a.join("best-random.json");
    let replay = dir.path().join("replay");
    let o = cavf(&[
        "run",
        best.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let report = read_json(&replay.join("report.json"));
    assert!(report["contact_intervals"].as_u64().unwrap() > 0);
    assert_eq!(
        -report["first_contact"]["depth"].as_f64().unwrap(),
        m["best_robustness"].as_f64().unwrap()
    );
    // The points of the record map to the same worlds as in the library.
    let space = space_2d();
    let z: Vec<f64> = serde_json::from_value(evals[k]["z"].clone()).unwrap();
    assert!(matches!(space.world(&z).unwrap(), Point::Feasible(_)));
}

/// CMA-ES and the cross-entropy method run to their budget with `--until budget` and record
/// every evaluation; the figure is written.
#[test]
fn every_method_spends_its_budget_with_until_budget() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f");
    let o = cavf(&[
        "falsify",
        "--method",
        "all",
        "--budget",
        "60",
        "--until",
        "budget",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let record = read_json(&out.join("falsify.json"));
    let methods = record["methods"].as_array().unwrap();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["cmaes", "ce", "random"]);
    for m in methods {
        assert_eq!(m["evaluations"].as_array().unwrap().len(), 60);
        let best = m["evaluations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["robustness"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(m["best_robustness"].as_f64().unwrap(), best);
    }
    let svg = std::fs::read_to_string(out.join("falsify.svg")).unwrap();
    assert!(svg.contains("cmaes") && svg.contains("random"));
}

/// A world file with free parameters: falsify searches its parameters.
#[test]
fn falsify_searches_a_world_file_s_parameters() {
    let dir = tempfile::tempdir().unwrap();
    // The moving ellipse crosses the agent's way; its speed and the agent's start are free.
    let path = parameter_world(
        dir.path(),
        serde_json::json!({"obstacles[0].velocity[1]": [0.0, 1.0], "agent.position[1]": [0.0, 0.4]}),
    );
    let out = dir.path().join("f");
    let o = cavf(&[
        "falsify",
        path.to_str().unwrap(),
        "--budget",
        "40",
        "--until",
        "budget",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let record = read_json(&out.join("falsify.json"));
    assert_eq!(record["space"], "world");
    assert_eq!(record["dimension"], 2);
    assert_eq!(
        record["methods"][0]["evaluations"]
            .as_array()
            .unwrap()
            .len(),
        40
    );
}

#[test]
fn bad_falsify_input_is_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let empty = parameter_world(
        dir.path(),
        serde_json::json!({"agent.position[0]": [0.3, 0.1]}),
    );
    let missing = dir.path().join("missing");
    std::fs::create_dir(&missing).unwrap();
    let missing = parameter_world(
        &missing,
        serde_json::json!({"obstacles[3].velocity[1]": [0.0, 1.0]}),
    );
    let (empty_name, missing_name) = (empty.display().to_string(), missing.display().to_string());
    let plain = repo("worlds/moving_ellipse.json").display().to_string();
    let crowdnav = repo("specs/crowdnav_2d.json").display().to_string();
    // Each case and what its message must name (the option, or the file and the JSON path).
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (vec!["--budget".into(), "0".into()], vec!["--budget"]),
        (vec!["nope.json".into()], vec!["nope.json"]),
        (
            vec![empty_name.clone()],
            vec![empty_name.as_str(), "agent.position[0]", "empty range"],
        ),
        (
            vec![missing_name.clone()],
            vec![
                missing_name.as_str(),
                "obstacles[3].velocity[1]",
                "no such value",
            ],
        ),
        (vec![plain.clone()], vec![plain.as_str(), "parameters"]),
        (vec![crowdnav.clone()], vec![crowdnav.as_str(), "crowdnav"]),
        (vec!["--dimension".into(), "4".into()], vec!["4"]),
    ];
    for (i, (extra, needles)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("out{i}"));
        let mut args = vec![
            "falsify".to_string(),
            "--out".into(),
            out.display().to_string(),
        ];
        args.extend(extra.iter().cloned());
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let o = cavf(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        for needle in needles {
            assert!(err.contains(needle), "{extra:?}: {err}");
        }
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
}

/// A CrowdNav spec replaces the generator with a scene the space does not describe: printing
/// its space or a world of it is an error naming the spec and `crowdnav`, not a search of the
/// obstacle generator's worlds.
#[test]
fn a_crowdnav_spec_has_no_search_space() {
    let spec = repo("specs/crowdnav_2d.json");
    let name = spec.display().to_string();
    for extra in [vec!["--print-space"], vec!["--print-world", "0.5"]] {
        let mut args = vec!["campaign", name.as_str()];
        args.extend(extra.iter().copied());
        let o = cavf(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(o.stdout.is_empty(), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&name) && err.contains("crowdnav"), "{err}");
    }
    let loaded = SearchSpace::load(&spec).unwrap_err();
    assert!(loaded.contains("crowdnav"), "{loaded}");
}

/// A failing campaign world, shrunk: it still has a certified contact (replayed by `cavf
/// run`), with the same obstacle first, no more obstacles than the input, and no longer
/// duration.
#[test]
fn a_shrunk_world_still_fails_with_fewer_obstacles() {
    let dir = tempfile::tempdir().unwrap();
    // A failing world from a falsification.
    let f = dir.path().join("f");
    let o = cavf(&[
        "falsify",
        "--method",
        "random",
        "--budget",
        "400",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    let input = f.join("best-random.json");
    let before: cavf::world::WorldFile =
        serde_json::from_str(&std::fs::read_to_string(&input).unwrap()).unwrap();
    let s = dir.path().join("s");
    let o = cavf(&[
        "shrink",
        input.to_str().unwrap(),
        "--out",
        s.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let shrunk = s.join("shrunk.json");
    let after: cavf::world::WorldFile =
        serde_json::from_str(&std::fs::read_to_string(&shrunk).unwrap()).unwrap();
    assert!(after.obstacles.len() <= before.obstacles.len());
    assert!(after.time.duration <= before.time.duration);
    let replay = dir.path().join("r");
    let o = cavf(&[
        "run",
        shrunk.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let report = read_json(&replay.join("report.json"));
    assert!(report["contact_intervals"].as_u64().unwrap() > 0);
    let input_report = {
        let r = dir.path().join("ri");
        cavf(&["run", input.to_str().unwrap(), "--out", r.to_str().unwrap()]);
        read_json(&r.join("report.json"))
    };
    assert_eq!(
        report["first_contact"]["obstacle"],
        input_report["first_contact"]["obstacle"]
    );
    let summary = read_json(&s.join("shrink.json"));
    assert_eq!(
        summary["obstacles_after"].as_u64().unwrap() as usize,
        after.obstacles.len()
    );
    // A world without a contact is refused, and nothing is written.
    let none = dir.path().join("n");
    let o = cavf(&[
        "shrink",
        repo("worlds/moving_ellipse.json").to_str().unwrap(),
        "--out",
        none.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!none.exists());
}

/// The obstacles of a world at time `t`: center, rotation and semi-axes, flattened.
fn states_at(world: &cavf::world::WorldFile, t: f64) -> Vec<Vec<f64>> {
    use cavf::world::AnyWorld;
    match world.validate("w").unwrap() {
        AnyWorld::Two(w) => w
            .obstacles
            .iter()
            .map(|o| {
                let s = o.obstacle.at(t);
                [
                    s.center.as_slice(),
                    s.rotation.as_slice(),
                    s.semi_axes.as_slice(),
                ]
                .concat()
            })
            .collect(),
        AnyWorld::Three(w) => w
            .obstacles
            .iter()
            .map(|o| {
                let s = o.obstacle.at(t);
                [
                    s.center.as_slice(),
                    s.rotation.as_slice(),
                    s.semi_axes.as_slice(),
                ]
                .concat()
            })
            .collect(),
    }
}

/// A world started later by shrink sees the obstacles as they were at that time: the retimed
/// world's obstacles at `t` are the input's at `ts + t` (2D and 3D, moving, turning, growing).
#[test]
fn a_later_start_retimes_the_obstacles() {
    use cavf::search::shrink::retimed;
    for spec in [CampaignSpec::default_2d(), CampaignSpec::default_3d()] {
        let space = SearchSpace::of_spec(spec, "spec").unwrap();
        let mut rng = cavf::rng::Rng::from_seed(8);
        for _ in 0..5 {
            let z: Vec<f64> = (0..space.dimension()).map(|_| rng.unit()).collect();
            let Point::Feasible(w) = space.world(&z).unwrap() else {
                continue;
            };
            let ts = 3.7;
            let r = retimed(&w, ts).expect("constant-model obstacles retime");
            assert_eq!(r.time.duration, w.time.duration - ts);
            for t in [0.0, 1.3] {
                for (a, b) in states_at(&r, t).iter().zip(states_at(&w, ts + t)) {
                    for (x, y) in a.iter().zip(&b) {
                        assert!((x - y).abs() < 1e-9, "{a:?} vs {b:?}");
                    }
                }
            }
        }
    }
    // Keyframed obstacles cannot be retimed in the world format: the pass is skipped.
    let spec = load_spec(&repo("specs/waypoints_2d.json")).unwrap();
    let space = SearchSpace::of_spec(spec, "waypoints").unwrap();
    let mut rng = cavf::rng::Rng::from_seed(8);
    let w = loop {
        let z: Vec<f64> = (0..space.dimension()).map(|_| rng.unit()).collect();
        if let Point::Feasible(w) = space.world(&z).unwrap() {
            break w;
        }
    };
    assert!(retimed(&w, 1.0).is_none());
}
