//! Campaigns: the seeded world generator (determinism, the paper's assumptions checked
//! independently with exact distances), campaign specs, Wilson intervals and quantiles, shards,
//! results files, merges, and the runner with a fake simulator (resume, shard + merge).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use cavf::campaign::jsonl::parse_results;
use cavf::campaign::shard::check_range;
use cavf::campaign::summary::quantile;
use cavf::campaign::{
    CampaignError, CampaignSpec, FAILURES_DIR, FailureKind, Placement, RESULTS_FILE, ResultsWriter,
    SUMMARY_FILE, Shard, Summary, WorldResult, generate, merge_dirs, parse_spec, pending_seeds,
    read_results, run_campaign, seed_range, wilson_interval, world_name,
};
use cavf::geometry::ObstacleState;
use cavf::output::{Report, Verdict};
use cavf::world::motion::MotionSpec;
use cavf::world::{AnyWorld, World, WorldFile, parse_world};
use nalgebra::SVector;
use proptest::prelude::*;
use rayon::prelude::*;

// ---------------------------------------------------------------------------------------------
// Determinism

fn bytes_of(spec: &CampaignSpec, seeds: std::ops::Range<u64>) -> Vec<String> {
    seeds
        .map(|s| generate(spec, s).unwrap().to_json())
        .collect()
}

/// FNV-1a over the worlds' bytes (a stability fingerprint, compared between passes only).
fn fingerprint(worlds: &[String]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in worlds {
        for b in w.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[test]
fn the_same_seed_gives_the_same_bytes_in_any_pass_and_on_any_thread() {
    for spec in [CampaignSpec::default_2d(), CampaignSpec::default_3d()] {
        let first = bytes_of(&spec, 0..200);
        let second = bytes_of(&spec, 0..200);
        assert_eq!(first, second);
        // Through the spec's own JSON (a spec read back from spec.json) and on another thread.
        let reread = parse_spec("spec.json", &spec.to_json()).unwrap();
        assert_eq!(reread, spec);
        let other = std::thread::spawn(move || bytes_of(&reread, 0..200))
            .join()
            .unwrap();
        assert_eq!(fingerprint(&first), fingerprint(&other));
        assert_eq!(first, other);
        // Seeds give different worlds.
        let distinct: BTreeSet<&String> = first.iter().collect();
        assert_eq!(distinct.len(), first.len());
    }
}

#[test]
fn generated_worlds_are_valid_files_that_read_back_equal() {
    for spec in [CampaignSpec::default_2d(), CampaignSpec::default_3d()] {
        for seed in [0u64, 1, 17, 12345, u64::MAX] {
            let world = generate(&spec, seed).unwrap();
            assert_eq!(world.name, world_name(spec.dimension, seed));
            assert_eq!(world.name, format!("campaign-{}d-{seed}", spec.dimension));
            assert!(world.description.contains(&spec.summary()));
            let text = world.to_json();
            let back = parse_world("generated", &text).unwrap();
            assert_eq!(back, world);
            assert_eq!(back.to_json(), text);
            assert_eq!(
                back.validate("generated").unwrap().dimension(),
                spec.dimension
            );
        }
    }
}

/// The generator keeps obstacles apart over the whole run, so the overlap warning of world
/// files never fires on a generated world (two independent implementations agree).
#[test]
fn generated_worlds_have_no_overlapping_obstacles() {
    for spec in [CampaignSpec::default_2d(), CampaignSpec::default_3d()] {
        for seed in 0..200u64 {
            let world = generate(&spec, seed).unwrap();
            let found = world.validate("generated").unwrap().overlaps();
            assert!(found.is_empty(), "seed {seed}: {}", found[0]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The paper's assumptions, verified independently: exact closest-point distances of the
// obstacles' true shapes at densely sampled times (no bounding spheres).

/// Unit directions: a dense circle in 2D, a latitude/longitude grid plus the poles in 3D.
fn directions<const D: usize>() -> Vec<SVector<f64, D>> {
    let mut out = Vec::new();
    if D == 2 {
        for k in 0..64 {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 64.0;
            let mut v = SVector::<f64, D>::zeros();
            v[0] = a.cos();
            v[1] = a.sin();
            out.push(v);
        }
    } else {
        for i in 0..=8 {
            let polar = std::f64::consts::PI * i as f64 / 8.0;
            let ring = if i == 0 || i == 8 { 1 } else { 16 };
            for j in 0..ring {
                let az = 2.0 * std::f64::consts::PI * j as f64 / 16.0;
                let mut v = SVector::<f64, D>::zeros();
                v[0] = polar.sin() * az.cos();
                v[1] = polar.sin() * az.sin();
                v[2] = polar.cos();
                out.push(v);
            }
        }
    }
    out
}

/// Checks every assumption of the generator on one world; returns the number of (ordered
/// obstacle pair, time) checked.
fn check_assumptions<const D: usize>(
    spec: &CampaignSpec,
    file: &WorldFile,
    world: &World<D>,
    time_samples: usize,
) -> usize {
    const TOL: f64 = 1e-9;
    let name = &world.name;
    let o = &spec.obstacles;
    let duration = world.time.duration;
    let r = world.agent.radius;
    let dirs = directions::<D>();
    let times: Vec<f64> = (0..=time_samples)
        .map(|k| duration * k as f64 / time_samples as f64)
        .collect();

    // The spec's ranges.
    let n = world.obstacles.len();
    assert!(o.count[0] <= n && n <= o.count[1], "{name}: {n} obstacles");
    assert!(spec.agent.radius[0] <= r && r <= spec.agent.radius[1]);
    assert_eq!(
        world.agent.max_input.is_some(),
        spec.agent.max_input.is_some()
    );
    assert_eq!(world.bounds.is_some(), spec.bounds);
    for (k, ob) in file.obstacles.iter().enumerate() {
        if ob.motion.is_some() {
            // Keyframed obstacles: their knobs are checked by `check_waypoints`.
            continue;
        }
        let s = &ob.semi_axes;
        let major = s.iter().copied().fold(f64::MIN, f64::max);
        let minor = s.iter().copied().fold(f64::MAX, f64::min);
        assert!(
            o.semi_axis[0] <= major && major <= o.semi_axis[1],
            "{name} o{k}"
        );
        let ratio = major / minor;
        assert!(
            o.axis_ratio[0] * (1.0 - 1e-12) <= ratio && ratio <= o.axis_ratio[1] * (1.0 + 1e-12),
            "{name} o{k}: ratio {ratio}"
        );
        let v = ob.velocity.as_ref().unwrap();
        let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            o.speed[0] * (1.0 - 1e-12) - 1e-15 <= speed && speed <= o.speed[1] * (1.0 + 1e-12),
            "{name} o{k}: speed {speed}"
        );
        for rate in ob.semi_axes_rate.as_ref().unwrap() {
            assert!(o.growth_rate[0] <= *rate && *rate <= o.growth_rate[1]);
        }
        let w = ob.angular_velocity.as_ref().unwrap().values();
        let w = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            o.angular_speed[0] * (1.0 - 1e-12) - 1e-15 <= w
                && w <= o.angular_speed[1] * (1.0 + 1e-12),
            "{name} o{k}: angular speed {w}"
        );
    }

    // Start and goal: inside the region shrunk by the inset, at the requested distance, on
    // opposite faces when asked.
    let (start, goal) = (world.agent.position, world.goal);
    let e = spec.start_goal.inset;
    for p in [&start, &goal] {
        for k in 0..D {
            assert!(
                spec.region.min[k] + e <= p[k] && p[k] <= spec.region.max[k] - e,
                "{name}: start/goal outside the inset region"
            );
        }
    }
    assert!((goal - start).norm() >= spec.start_goal.min_distance * (1.0 - 1e-12));
    if spec.start_goal.placement != Placement::Uniform {
        let on_face = |p: &SVector<f64, D>, k: usize| {
            p[k] == spec.region.min[k] + e || p[k] == spec.region.max[k] - e
        };
        let axis = (0..D).find(|&k| on_face(&start, k) && on_face(&goal, k) && start[k] != goal[k]);
        assert!(
            axis.is_some(),
            "{name}: start and goal not on opposite faces"
        );
        if spec.start_goal.placement == Placement::LeftRight {
            assert_eq!(start[0], spec.region.min[0] + e);
            assert_eq!(goal[0], spec.region.max[0] - e);
        }
    }

    let mut pairs = 0;
    for &t in &times {
        let states: Vec<ObstacleState<D>> =
            world.obstacles.iter().map(|w| w.obstacle.at(t)).collect();
        for (i, si) in states.iter().enumerate() {
            // Semi-axes positive.
            assert!(
                si.semi_axes.iter().all(|s| *s > 0.0),
                "{name}: semi-axes at t = {t}"
            );
            // Start and goal clear of the obstacle, with the margin, at every time.
            for (what, p) in [("start", &start), ("goal", &goal)] {
                let clearance = si.project(p).signed_distance - r;
                assert!(
                    !si.contains(p) && clearance >= spec.start_goal.margin - TOL,
                    "{name}: {what} clearance {clearance} to o{} at t = {t}",
                    i + 1
                );
            }
            // Inside the bounds (with the obstacle margin from the faces): the exact extent of
            // the ellipse along axis k is sqrt(Σ_j (Q_kj s_j)²).
            if let Some(b) = &world.bounds {
                for k in 0..D {
                    let half = (0..D)
                        .map(|j| (si.rotation[(k, j)] * si.semi_axes[j]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let c = si.center[k];
                    assert!(
                        b.min[k] + o.margin - TOL <= c - half
                            && c + half <= b.max[k] - o.margin + TOL,
                        "{name}: o{} leaves the bounds along axis {k} at t = {t}",
                        i + 1
                    );
                }
            }
            // No other obstacle within the margin: every boundary point of i (dense sampling of
            // the boundary) is at least `margin` from obstacle j (exact point-to-ellipse
            // distance; no bounding sphere).
            let boundary: Vec<SVector<f64, D>> =
                dirs.iter().map(|u| si.boundary_point(u)).collect();
            for (j, sj) in states.iter().enumerate() {
                if i == j {
                    continue;
                }
                pairs += 1;
                for q in &boundary {
                    let d = sj.project(q).signed_distance;
                    assert!(
                        !sj.contains(q) && d >= o.margin - TOL,
                        "{name}: o{} comes within {d} of o{} at t = {t}",
                        i + 1,
                        j + 1
                    );
                }
            }
        }
    }
    pairs
}

fn check_many(spec: &CampaignSpec, seeds: std::ops::Range<u64>, time_samples: usize) -> usize {
    assert!(seeds.end - seeds.start >= 500);
    seeds
        .into_par_iter()
        .map(|seed| {
            let file = generate(spec, seed).unwrap_or_else(|e| panic!("{e}"));
            match file.validate("generated").unwrap() {
                AnyWorld::Two(w) => check_assumptions(spec, &file, &w, time_samples),
                AnyWorld::Three(w) => check_assumptions(spec, &file, &w, time_samples),
            }
        })
        .sum()
}

#[test]
fn default_2d_worlds_respect_the_assumptions_on_500_seeds() {
    let close = check_many(&CampaignSpec::default_2d(), 0..500, 100);
    assert!(close > 1000, "only {close} obstacle pairs were checked");
}

#[test]
fn default_3d_worlds_respect_the_assumptions_on_500_seeds() {
    let close = check_many(&CampaignSpec::default_3d(), 1000..1500, 40);
    assert!(close > 1000, "only {close} obstacle pairs were checked");
}

// ---------------------------------------------------------------------------------------------
// The "keyframed obstacles" family: `obstacles.waypoints`.

/// Checks that every obstacle of `file` is keyframed within the knobs of `spec`: the first
/// keyframe at t = 0 with a shape from the spec's ranges, the gaps, the centers' distances, the
/// turns and the scale factors within theirs.
fn check_waypoints(spec: &CampaignSpec, file: &WorldFile) {
    let k = spec.obstacles.waypoints.as_ref().unwrap();
    let o = &spec.obstacles;
    let name = &file.name;
    assert!(!file.obstacles.is_empty());
    for ob in &file.obstacles {
        let Some(MotionSpec::Waypoints(m)) = ob.motion.as_ref() else {
            panic!("{name}: an obstacle without a waypoints motion");
        };
        assert_eq!(m.interpolation, Some(k.interpolation));
        assert!(ob.center.is_empty() && ob.semi_axes.is_empty(), "{name}");
        assert!(
            ob.velocity.is_none() && ob.semi_axes_rate.is_none(),
            "{name}"
        );
        assert!(
            ob.orientation.is_none() && ob.angular_velocity.is_none(),
            "{name}"
        );
        let keys = m.keyframes.as_ref().unwrap();
        assert!(
            k.keyframes[0] <= keys.len() && keys.len() <= k.keyframes[1],
            "{name}"
        );
        let first = &keys[0];
        assert_eq!(first.t, 0.0);
        let major = first.semi_axes.iter().copied().fold(f64::MIN, f64::max);
        assert!(o.semi_axis[0] <= major && major <= o.semi_axis[1], "{name}");
        let rot = |r: &Option<cavf::world::AngleSpec>| r.as_ref().unwrap().values().to_vec();
        let r0 = rot(&first.rotation);
        let rel = 1e-12;
        for pair in keys.windows(2) {
            let gap = pair[1].t - pair[0].t;
            assert!(
                k.interval[0] * (1.0 - rel) - 1e-12 <= gap
                    && gap <= k.interval[1] * (1.0 + rel) + 1e-12,
                "{name}: gap {gap}"
            );
        }
        for key in &keys[1..] {
            let dist = key
                .center
                .iter()
                .zip(&first.center)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            assert!(
                k.reach[0] * (1.0 - 1e-9) - 1e-12 <= dist
                    && dist <= k.reach[1] * (1.0 + 1e-9) + 1e-12,
                "{name}: center {dist} from the first"
            );
            let turn = rot(&key.rotation)
                .iter()
                .zip(&r0)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            assert!(
                k.turn[0] * (1.0 - 1e-9) - 1e-12 <= turn
                    && turn <= k.turn[1] * (1.0 + 1e-9) + 1e-12,
                "{name}: turn {turn}"
            );
            let factors: Vec<f64> = key
                .semi_axes
                .iter()
                .zip(&first.semi_axes)
                .map(|(a, b)| a / b)
                .collect();
            for f in &factors {
                assert!(
                    (f - factors[0]).abs() <= 1e-12,
                    "{name}: one factor per keyframe"
                );
                assert!(
                    1.0 - k.breathing[1] - 1e-12 <= *f && *f <= 1.0 + k.breathing[1] + 1e-12,
                    "{name}: factor {f}"
                );
            }
        }
    }
}

fn waypoint_spec(text: &str) -> CampaignSpec {
    let spec = parse_spec("wp.json", text).unwrap_or_else(|e| panic!("{e}"));
    assert!(spec.obstacles.waypoints.is_some());
    spec
}

#[test]
fn waypoint_worlds_are_valid_deterministic_and_keep_the_assumptions() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/waypoints_2d.json");
    let shipped = cavf::campaign::load_spec(&shipped).unwrap_or_else(|e| panic!("{e}"));
    let specs = [
        (shipped, 0..500u64, 100),
        (
            waypoint_spec(
                r#"{"obstacles": {"count": [2, 4], "waypoints": {"keyframes": [2, 8], "interval": [0.2, 1.5], "reach": [0.05, 0.25], "turn": [0.5, 2], "breathing": [0.1, 0.4], "interpolation": "linear"}}}"#,
            ),
            0..500,
            100,
        ),
        (
            waypoint_spec(
                r#"{"bounds": true, "obstacles": {"count": [1, 3], "semi_axis": [0.03, 0.1], "waypoints": {"keyframes": [3, 5], "interval": [0.5, 3], "reach": [0, 0.1], "turn": [0, 1], "breathing": [0, 0.3]}}}"#,
            ),
            0..500,
            100,
        ),
        (
            waypoint_spec(
                r#"{"dimension": 3, "obstacles": {"waypoints": {"keyframes": [3, 6], "interval": [0.5, 2], "reach": [0, 2], "turn": [0, 1], "breathing": [0, 0.3]}}}"#,
            ),
            1000..1500,
            30,
        ),
    ];
    for (spec, seeds, samples) in specs {
        // Same bytes in two passes and through the spec's own JSON; seeds give different worlds.
        let first = bytes_of(&spec, seeds.start..seeds.start + 50);
        let reread = parse_spec("spec.json", &spec.to_json()).unwrap();
        assert_eq!(reread, spec);
        assert_eq!(first, bytes_of(&reread, seeds.start..seeds.start + 50));
        let distinct: BTreeSet<&String> = first.iter().collect();
        assert_eq!(distinct.len(), first.len());
        for seed in seeds.start..seeds.start + 50 {
            let world = generate(&spec, seed).unwrap();
            check_waypoints(&spec, &world);
            assert!(world.description.contains("waypoints:"));
            let back = parse_world("generated", &world.to_json()).unwrap();
            assert_eq!(back, world);
            let found = world.validate("generated").unwrap().overlaps();
            assert!(found.is_empty(), "seed {seed}: {}", found[0]);
        }
        // Exact distances at sampled times: no overlap within the margin, start and goal clear.
        let close = check_many(&spec, seeds, samples);
        assert!(close > 1000, "only {close} obstacle pairs were checked");
    }
}

#[test]
fn the_waypoints_knob_leaves_other_specs_unchanged() {
    // Without the knob the spec prints without it, and the default worlds hold no motion.
    let default = CampaignSpec::default_2d();
    assert!(!default.to_json().contains("waypoints"));
    for seed in 0..50 {
        let w = generate(&default, seed).unwrap();
        assert!(w.obstacles.iter().all(|o| o.motion.is_none()));
    }
    // Start and goal are drawn before the obstacles: the same with and without the knob.
    let spec = waypoint_spec(
        r#"{"obstacles": {"count": [1, 1], "waypoints": {"keyframes": [3, 3], "interval": [1, 1]}}}"#,
    );
    let mut plain = spec.clone();
    plain.obstacles.waypoints = None;
    for seed in 0..50 {
        let (a, b) = (
            generate(&plain, seed).unwrap(),
            generate(&spec, seed).unwrap(),
        );
        assert_eq!(a.agent, b.agent);
        assert_eq!(a.goal, b.goal);
        let Some(MotionSpec::Waypoints(m)) = b.obstacles[0].motion.as_ref() else {
            panic!("seed {seed}: the first obstacle has no waypoints motion");
        };
        let keys = m.keyframes.clone().unwrap();
        assert_eq!(keys.len(), 3);
        // Zero reach, turn and breathing: the keyframes repeat the first pose.
        for k in &keys[1..] {
            assert_eq!(
                (&k.center, &k.semi_axes, &k.rotation),
                (&keys[0].center, &keys[0].semi_axes, &keys[0].rotation)
            );
        }
        assert_eq!((keys[1].t, keys[2].t), (1.0, 2.0));
    }
}

#[test]
fn bounded_worlds_with_an_agent_radius_and_input_bound_respect_the_assumptions() {
    let mut s2 = CampaignSpec::default_2d();
    s2.bounds = true;
    s2.obstacles.speed = [0.0, 0.03];
    s2.obstacles.growth_rate = [-0.005, 0.01];
    s2.agent.radius = [0.0, 0.02];
    s2.agent.max_input = Some([0.5, 2.0]);
    s2.start_goal.placement = Placement::Uniform;
    let close = check_many(&s2, 0..500, 50);
    assert!(close > 1000, "only {close} obstacle pairs were checked");

    let mut s3 = CampaignSpec::default_3d();
    s3.bounds = true;
    s3.obstacles.speed = [0.0, 0.2];
    s3.obstacles.growth_rate = [0.0, 0.03];
    s3.agent.radius = [0.2, 0.4];
    s3.start_goal.placement = Placement::LeftRight;
    let close = check_many(&s3, 0..500, 20);
    assert!(close > 1000, "only {close} obstacle pairs were checked");
}

#[test]
fn an_infeasible_spec_is_an_error_not_a_hang() {
    let mut spec = CampaignSpec::default_2d();
    spec.bounds = true;
    spec.obstacles.count = [40, 40];
    spec.obstacles.semi_axis = [0.3, 0.4];
    spec.max_attempts = 50;
    match generate(&spec, 3) {
        Err(CampaignError::Infeasible { seed, what, .. }) => {
            assert_eq!(seed, 3);
            assert!(what.contains("obstacle"), "{what}");
        }
        other => panic!("expected an infeasible spec, got {other:?}"),
    }
    // Start and goal that cannot be far enough apart.
    let mut spec = CampaignSpec::default_2d();
    spec.start_goal.min_distance = 5.0;
    spec.max_attempts = 10;
    assert!(matches!(
        generate(&spec, 0),
        Err(CampaignError::Infeasible { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Campaign specs

#[test]
fn specs_lay_the_file_over_the_default_of_its_dimension() {
    assert_eq!(parse_spec("s", "{}").unwrap(), CampaignSpec::default_2d());
    assert_eq!(
        parse_spec("s", r#"{"dimension": 3}"#).unwrap(),
        CampaignSpec::default_3d()
    );
    let spec = parse_spec(
        "s",
        r#"{"dimension": 3, "obstacles": {"count": [4, 8]}, "agent": {"max_input": [1, 2]},
            "region": {"max": [10, 10, 30]}, "start_goal": {"placement": "uniform"}}"#,
    )
    .unwrap();
    let mut want = CampaignSpec::default_3d();
    want.obstacles.count = [4, 8];
    want.agent.max_input = Some([1.0, 2.0]);
    want.region.max = vec![10.0, 10.0, 30.0];
    want.start_goal.placement = Placement::Uniform;
    assert_eq!(spec, want);
    // Every default reads back from its own JSON.
    for spec in [CampaignSpec::default_2d(), CampaignSpec::default_3d()] {
        assert_eq!(parse_spec("s", &spec.to_json()).unwrap(), spec);
    }
}

#[test]
fn spec_errors_name_the_file_and_the_json_path() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{"obstacles": {"cout": [1, 2]}}"#,
            "obstacles.cout",
            "unknown field",
        ),
        (r#"{"colour": 1}"#, "colour", "unknown field"),
        (
            r#"{"obstacles": {"speed": [0.3, 0.1]}}"#,
            "obstacles.speed",
            "not a range",
        ),
        (
            r#"{"obstacles": {"speed": [0, 1, 2]}}"#,
            "obstacles.speed",
            "",
        ),
        (
            r#"{"obstacles": {"semi_axis": [0, 1]}}"#,
            "obstacles.semi_axis",
            "> 0",
        ),
        (
            r#"{"obstacles": {"axis_ratio": [0.5, 1]}}"#,
            "obstacles.axis_ratio",
            "≥ 1",
        ),
        (
            r#"{"obstacles": {"count": [3, 2]}}"#,
            "obstacles.count",
            "not a range",
        ),
        (
            r#"{"obstacles": {"count": [1, 5000]}}"#,
            "obstacles.count",
            "at most",
        ),
        (r#"{"dimension": 4}"#, "dimension", "expected 2 or 3"),
        (
            r#"{"region": {"min": [0, 0, 0]}}"#,
            "region.min",
            "2-dimensional",
        ),
        (r#"{"region": {"min": [2, 0]}}"#, "region", "not below"),
        (r#"{"field": {"d_i": -1}}"#, "field.d_i", "out of range"),
        (r#"{"field": {"p": 1}}"#, "field.p", "out of range"),
        (r#"{"control": {"kp": 0}}"#, "control.kp", "out of range"),
        (r#"{"time": {"dt": 0}}"#, "time.dt", "out of range"),
        (r#"{"goal_tolerance": 0}"#, "goal_tolerance", "out of range"),
        (r#"{"agent": {"mass": -2}}"#, "agent.mass", "out of range"),
        (
            r#"{"agent": {"max_input": [0, 1]}}"#,
            "agent.max_input",
            "> 0",
        ),
        (
            r#"{"start_goal": {"placement": "diagonal"}}"#,
            "start_goal.placement",
            "unknown variant",
        ),
        (
            r#"{"start_goal": {"inset": 0.6}}"#,
            "start_goal.inset",
            "no room",
        ),
        (
            r#"{"bounds": true, "agent": {"radius": [0, 0.1]}}"#,
            "start_goal.inset",
            "exceed",
        ),
        (r#"{"max_attempts": 0}"#, "max_attempts", "out of range"),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [0, 3], "interval": [1, 2]}}}"#,
            "obstacles.waypoints.keyframes",
            "within 1 to 1000",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [4, 3], "interval": [1, 2]}}}"#,
            "obstacles.waypoints.keyframes",
            "[min, max]",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [0, 2]}}}"#,
            "obstacles.waypoints.interval",
            "> 0",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [1, 2], "reach": [-0.1, 0.2]}}}"#,
            "obstacles.waypoints.reach",
            "≥ 0",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [1, 2], "turn": [0.5, 0.2]}}}"#,
            "obstacles.waypoints.turn",
            "[min, max]",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [1, 2], "breathing": [0, 1]}}}"#,
            "obstacles.waypoints.breathing",
            "[0, 1)",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [1, 2], "interpolation": "spline"}}}"#,
            "obstacles.waypoints.interpolation",
            "unknown variant",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3]}}}"#,
            "obstacles.waypoints.interval",
            "missing field",
        ),
        (
            r#"{"obstacles": {"waypoints": {"keyframes": [2, 3], "interval": [1, 2]}, "oscillation": {"frequency": [0.1, 1]}}}"#,
            "obstacles.waypoints",
            "not with obstacles.oscillation",
        ),
        (r#"[1, 2]"#, "top level", "JSON object"),
        (r#"{"dimension": 2"#, "top level", "EOF"),
    ];
    for (text, path, needle) in cases {
        let err = parse_spec("specs/x.json", text).unwrap_err();
        let message = err.to_string();
        match &err {
            CampaignError::Spec { file, path: p, .. } => {
                assert_eq!(file, "specs/x.json");
                assert_eq!(p, path, "{text}: {message}");
            }
            other => panic!("{text}: not a spec error: {other:?}"),
        }
        assert!(
            message.starts_with(&format!("specs/x.json: {path}: ")),
            "{message}"
        );
        assert!(
            message.contains(needle),
            "{text}: {message:?} lacks {needle:?}"
        );
    }
}

#[test]
fn generate_refuses_a_bad_spec_built_in_code() {
    let mut spec = CampaignSpec::default_2d();
    spec.obstacles.speed = [f64::NAN, 1.0];
    assert!(matches!(
        generate(&spec, 0),
        Err(CampaignError::Spec { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Wilson intervals and quantiles

#[test]
fn wilson_intervals_have_their_known_values() {
    let (lo, hi) = wilson_interval(0, 10);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.277_532).abs() < 1e-5, "{hi}");
    let (lo, hi) = wilson_interval(10, 10);
    assert_eq!(hi, 1.0);
    assert!((lo - (1.0 - 0.277_532)).abs() < 1e-5, "{lo}");
    let (lo, hi) = wilson_interval(5, 10);
    assert!((lo - 0.236_593).abs() < 1e-5 && (hi - 0.763_407).abs() < 1e-5);
    assert_eq!(wilson_interval(0, 0), (0.0, 1.0));
}

proptest! {
    #[test]
    fn wilson_intervals_contain_the_estimate_and_lie_in_the_unit_interval(
        n in 1u64..100_000, frac in 0.0f64..=1.0
    ) {
        let k = ((n as f64) * frac).floor() as u64;
        let (lo, hi) = wilson_interval(k, n);
        let p = k as f64 / n as f64;
        prop_assert!(0.0 <= lo && lo <= p && p <= hi && hi <= 1.0, "{k}/{n}: [{lo}, {hi}]");
        // Symmetry: the interval of the complement is the mirror image.
        let (clo, chi) = wilson_interval(n - k, n);
        prop_assert!((clo - (1.0 - hi)).abs() < 1e-12 && (chi - (1.0 - lo)).abs() < 1e-12);
        // More trials at the same proportion give a narrower interval.
        let (wlo, whi) = wilson_interval(4 * k, 4 * n);
        prop_assert!(whi - wlo <= hi - lo + 1e-12);
    }

    #[test]
    fn quantiles_are_ordered_and_hit_the_extremes(values in proptest::collection::vec(-1e3f64..1e3, 1..60)) {
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let q = cavf::campaign::Quantiles::of(values.iter().copied()).unwrap();
        prop_assert_eq!(q.count, values.len());
        prop_assert_eq!(q.p0, sorted[0]);
        prop_assert_eq!(q.p100, *sorted.last().unwrap());
        let all = [q.p0, q.p5, q.p25, q.p50, q.p75, q.p95, q.p100];
        prop_assert!(all.windows(2).all(|w| w[0] <= w[1]), "{:?}", all);
        if values.len() % 2 == 1 {
            prop_assert_eq!(q.p50, sorted[values.len() / 2]);
        }
    }

    #[test]
    fn shard_slices_are_disjoint_and_cover_the_range(
        first in 0u64..1_000_000, count in 0u64..500, n in 1u64..12
    ) {
        let all = seed_range(first, count).unwrap();
        prop_assert_eq!(all.len() as u64, count);
        let mut union = Vec::new();
        for k in 0..n {
            let shard = Shard { index: k, count: n };
            let seeds = shard.seeds(first, count).unwrap();
            prop_assert!(seeds.windows(2).all(|w| w[0] < w[1]));
            prop_assert!(seeds.iter().all(|s| shard.holds(s - first)));
            // Growing the campaign keeps every seed in its shard.
            let grown = shard.seeds(first, count + 37).unwrap();
            prop_assert_eq!(&grown[..seeds.len()], &seeds[..]);
            union.extend(seeds);
        }
        let distinct: BTreeSet<u64> = union.iter().copied().collect();
        prop_assert_eq!(distinct.len(), union.len());
        union.sort();
        prop_assert_eq!(union, all);
    }
}

#[test]
fn quantile_interpolates_between_closest_ranks() {
    let v = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(quantile(&v, 0.5), Some(2.5));
    assert_eq!(quantile(&v, 0.0), Some(1.0));
    assert_eq!(quantile(&v, 1.0), Some(4.0));
    assert_eq!(quantile(&[], 0.5), None);
}

// ---------------------------------------------------------------------------------------------
// Shards

#[test]
fn shard_arguments_parse_and_auto_reads_the_scheduler_index() {
    let none = |_: &str| None;
    assert_eq!(
        Shard::parse_with_env("2/4", none).unwrap(),
        Shard { index: 2, count: 4 }
    );
    let slurm = |v: &str| (v == "SLURM_ARRAY_TASK_ID").then(|| "3".to_string());
    assert_eq!(Shard::parse_with_env("auto/4", slurm).unwrap().index, 3);
    let k8s = |v: &str| (v == "JOB_COMPLETION_INDEX").then(|| "1".to_string());
    assert_eq!(Shard::parse_with_env("auto/4", k8s).unwrap().index, 1);
    let both = |v: &str| Some(if v == "SLURM_ARRAY_TASK_ID" { "0" } else { "2" }.to_string());
    assert_eq!(Shard::parse_with_env("auto/4", both).unwrap().index, 0);

    let err = |arg: &str, env: &dyn Fn(&str) -> Option<String>| {
        Shard::parse_with_env(arg, env).unwrap_err().to_string()
    };
    let unset = err("auto/4", &none);
    assert!(unset.contains("SLURM_ARRAY_TASK_ID") && unset.contains("JOB_COMPLETION_INDEX"));
    let high = |v: &str| (v == "SLURM_ARRAY_TASK_ID").then(|| "4".to_string());
    let out = err("auto/4", &high);
    assert!(
        out.contains("out of range") && out.contains("SLURM_ARRAY_TASK_ID"),
        "{out}"
    );
    assert!(out.contains("--array=0-3"), "{out}");
    let junk = |v: &str| (v == "JOB_COMPLETION_INDEX").then(|| "x1".to_string());
    assert!(err("auto/4", &junk).contains("JOB_COMPLETION_INDEX"));
    assert!(err("4/4", &none).contains("out of range"));
    assert!(err("1/0", &none).contains("at least 1"));
    assert!(err("a/3", &none).contains("K = \"a\""));
    assert!(err("3", &none).contains("K/N"));
    assert!(err("1/-2", &none).contains("N = "));
}

#[test]
fn seed_ranges_that_overflow_are_refused() {
    assert!(check_range(u64::MAX, 1).is_ok());
    assert!(check_range(u64::MAX, 2).is_err());
    assert_eq!(
        seed_range(u64::MAX - 1, 2).unwrap(),
        vec![u64::MAX - 1, u64::MAX]
    );
}

// ---------------------------------------------------------------------------------------------
// Results files

fn fake_result(seed: u64) -> WorldResult {
    let fail = seed.is_multiple_of(3);
    WorldResult {
        seed,
        world: format!("campaign-2d-{seed}"),
        verdict: if fail { Verdict::Fail } else { Verdict::Pass },
        failures: if fail {
            vec![FailureKind::Collision]
        } else {
            vec![]
        },
        min_clearance: Some(seed as f64 * 0.001 - 0.01),
        certified_min_clearance: Some(seed as f64 * 0.001 - 0.011),
        contact_intervals: u64::from(fail),
        undecided_intervals: 0,
        time_to_goal: (!fail).then_some(3.0 + seed as f64 * 0.01),
        path_ratio: Some(1.0 + 1.0 / (seed as f64 + 1.0)),
        control_effort: Some(0.1 * seed as f64),
        saturated_steps: Some(0),
        details: vec![],
        timeout: None,
        contact_class: fail.then(|| "active".to_string()),
        path_length: None,
        social: None,
    }
}

#[test]
fn a_truncated_last_line_is_ignored_and_rewritten() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(RESULTS_FILE);
    let mut text: String = (0..3).map(|s| fake_result(s).to_line()).collect();
    let partial = fake_result(3).to_line();
    text.push_str(&partial[..partial.len() / 2]);
    std::fs::write(&path, &text).unwrap();

    let content = read_results(&path).unwrap();
    assert!(content.truncated);
    assert_eq!(content.results, (0..3).map(fake_result).collect::<Vec<_>>());
    assert_eq!(
        pending_seeds(dir.path(), &[0, 1, 2, 3, 4]).unwrap(),
        vec![3, 4]
    );

    // A complete line without its newline is still a partial line.
    let no_newline = fake_result(3).to_line();
    let content = parse_results(&path, no_newline.trim_end().as_bytes()).unwrap();
    assert!(content.truncated && content.results.is_empty());

    let (mut writer, content) = ResultsWriter::open(&path).unwrap();
    assert_eq!(content.results.len(), 3);
    writer.append(&fake_result(3)).unwrap();
    writer.append(&fake_result(4)).unwrap();
    drop(writer);
    let content = read_results(&path).unwrap();
    assert!(!content.truncated);
    assert_eq!(content.results, (0..5).map(fake_result).collect::<Vec<_>>());
}

#[test]
fn a_corrupt_complete_line_is_an_error_with_its_line_number() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(RESULTS_FILE);
    let text = format!(
        "{}{{\"seed\": 1}}\n{}",
        fake_result(0).to_line(),
        fake_result(2).to_line()
    );
    std::fs::write(&path, text).unwrap();
    match read_results(&path) {
        Err(CampaignError::Results { line, .. }) => assert_eq!(line, 2),
        other => panic!("{other:?}"),
    }
}

#[test]
fn result_lines_hold_only_finite_numbers_and_classify_failures() {
    let world = generate(&CampaignSpec::default_2d(), 5).unwrap();
    let mut report = fake_report(&world);
    report.min_clearance = Some(f64::NAN);
    report.failures = vec!["did not reach the goal within 10 s".into()];
    report.reached_goal = false;
    report.time_to_goal = None;
    report.verdict = Verdict::Fail;
    let r = WorldResult::from_report(5, &world, &report, f64::INFINITY);
    assert_eq!(r.min_clearance, None);
    assert_eq!(r.control_effort, None);
    assert_eq!(
        r.failures,
        vec![FailureKind::Timeout, FailureKind::Numerical]
    );
    let line = r.to_line();
    assert!(!line.contains("NaN") && !line.contains("inf"));
    let back: WorldResult = serde_json::from_str(&line).unwrap();
    assert_eq!(back, r);

    let mut report = fake_report(&world);
    report.failures = vec![
        "closest-point discrepancy 0.1 exceeds the tolerance 1e-6".into(),
        "outside the bounds on 3 steps".into(),
    ];
    report.left_bounds_steps = 3;
    report.closest_point_violations = 2;
    report.reached_goal = true;
    report.time_to_goal = Some(4.0);
    report.verdict = Verdict::Fail;
    let r = WorldResult::from_report(5, &world, &report, 1.0);
    assert_eq!(
        r.failures,
        vec![FailureKind::OutOfBounds, FailureKind::Crosscheck]
    );
    let straight = (SVector::<f64, 2>::from_column_slice(&world.goal)
        - SVector::<f64, 2>::from_column_slice(&world.agent.position))
    .norm();
    assert_eq!(r.path_ratio, Some(report.path_length / straight));
}

#[test]
fn histograms_are_drawn_for_any_finite_values_and_refuse_nan() {
    use cavf::campaign::histogram::bins;
    use cavf::campaign::plot_clearance_histogram;
    let dir = tempfile::tempdir().unwrap();
    for (name, values) in [
        ("empty.svg", vec![]),
        ("constant.svg", vec![0.5; 7]),
        (
            "spread.svg",
            (0..100).map(|k| k as f64 * 0.01 - 0.2).collect(),
        ),
    ] {
        let path = dir.path().join(name);
        plot_clearance_histogram(&path, &values).unwrap();
        assert!(read(&path).starts_with("<svg"));
        let (lo, width, counts) = bins(&values);
        assert!(width > 0.0 && (5..=40).contains(&counts.len()));
        assert_eq!(counts.iter().sum::<u64>(), values.len() as u64);
        for &x in &values {
            assert!(lo <= x && x <= lo + width * counts.len() as f64);
        }
    }
    let path = dir.path().join("nan.svg");
    assert!(plot_clearance_histogram(&path, &[0.1, f64::NAN]).is_err());
    assert!(!path.exists());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// When clearances straddle 0, 0 is a bin edge: every collision (clearance < 0) is in a
    /// bin that ends at or below 0, every other value in a bin that starts at or above 0.
    #[test]
    fn the_histogram_puts_a_bin_edge_at_zero(
        negative in prop::collection::vec(-1.0e-1..-1.0e-12f64, 1..20),
        positive in prop::collection::vec(0.0..5.0f64, 1..400),
        scale in prop_oneof![Just(1.0), Just(1.0e-6), Just(1.0e3)],
    ) {
        let values: Vec<f64> = negative.iter().chain(&positive).map(|x| x * scale).collect();
        let (lo, width, counts) = cavf::campaign::histogram::bins(&values);
        prop_assert!((5..=40).contains(&counts.len()), "{} bins", counts.len());
        prop_assert_eq!(counts.iter().sum::<u64>(), values.len() as u64);
        let zero = (0..=counts.len()).find(|&b| lo + width * b as f64 == 0.0);
        prop_assert!(zero.is_some(), "no edge at 0: lo {} width {}", lo, width);
        let zero = zero.unwrap();
        let below: u64 = counts[..zero].iter().sum();
        prop_assert_eq!(below, values.iter().filter(|&&x| x < 0.0).count() as u64);
        for &x in &values {
            prop_assert!(lo <= x && x < lo + width * counts.len() as f64);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Merges and the runner, with a fake simulator

/// A deterministic stand-in for the simulator: the verdict depends on the world only.
fn fake_report(world: &WorldFile) -> Report {
    let start = &world.agent.position;
    let straight: f64 = start
        .iter()
        .zip(&world.goal)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let n = world.obstacles.len();
    let collide = n >= 4;
    let timeout = world.agent.position[1] > 0.8;
    let clearance = world
        .obstacles
        .iter()
        .map(|o| {
            let d: f64 = o
                .center
                .iter()
                .zip(start)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            d - o.semi_axes[0]
        })
        .fold(f64::INFINITY, f64::min)
        - if collide { 1.0 } else { 0.0 };
    let mut report = Report {
        world: world.name.clone(),
        dimension: world.dimension(),
        backend: "fake".into(),
        perception: None,
        steps: 1000,
        dt: world.time.dt,
        duration: world.time.duration,
        reached_goal: !timeout,
        time_to_goal: (!timeout).then_some(2.0 + straight),
        final_distance: if timeout { 0.5 } else { 0.0 },
        final_speed: 0.0,
        final_approach_speed: 0.0,
        min_clearance: clearance.is_finite().then_some(clearance),
        min_clearance_obstacle: None,
        penetration_steps: u64::from(collide) * 7,
        max_penetration_depth: 0.0,
        first_penetration_time: collide.then_some(1.0),
        certified_min_clearance: clearance.is_finite().then_some(clearance),
        certified_min_clearance_obstacle: None,
        certified_path: None,
        certified_intervals: 1000,
        contact_intervals: u64::from(collide) * 3,
        undecided_intervals: 0,
        first_contact: None,
        bounds_intervals: 0,
        certificate_evaluations: 0,
        left_bounds_steps: 0,
        closest_point_max_discrepancy: Some(1e-12),
        closest_point_violations: 0,
        rapier_intersection_steps: None,
        rapier_oracle_disagreement_steps: None,
        numerical_failure: None,
        max_input_norm: 1.0,
        saturated_steps: 0,
        path_length: straight * (1.0 + 0.1 * n as f64),
        social: None,
        wall_time_s: 0.001,
        verdict: Verdict::Pass,
        failures: Vec::new(),
    };
    report.judge(1e-6);
    report
}

fn fake_run(world: &WorldFile) -> Result<(Report, f64), String> {
    if world.obstacles.len() == 2 && world.goal[1] < 0.1 {
        return Err("the fake simulator refuses this world".into());
    }
    Ok((fake_report(world), 0.5 * world.obstacles.len() as f64))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

fn seeds_of(dir: &Path) -> Vec<u64> {
    read_results(&dir.join(RESULTS_FILE))
        .unwrap()
        .results
        .iter()
        .map(|r| r.seed)
        .collect()
}

#[test]
fn a_mini_campaign_records_every_world_and_replayable_failures() {
    let spec = CampaignSpec::default_2d();
    let seeds = seed_range(100, 40).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // A temporary left by a run killed mid-write is removed.
    std::fs::create_dir_all(dir.path().join("failures")).unwrap();
    let stale = dir.path().join("failures").join(".7.json.AbCdEf.tmp");
    std::fs::write(&stale, "{").unwrap();
    let summary = run_campaign(&spec, &seeds, dir.path(), 2, false, fake_run).unwrap();
    assert!(!stale.exists());

    let results = read_results(&dir.path().join(RESULTS_FILE))
        .unwrap()
        .results;
    assert_eq!(results.len(), 40);
    let got: BTreeSet<u64> = results.iter().map(|r| r.seed).collect();
    assert_eq!(got, seeds.iter().copied().collect());
    assert_eq!(summary.worlds, 40);
    assert_eq!(summary, Summary::from_results(&results).unwrap());
    assert_eq!(read(&dir.path().join(SUMMARY_FILE)), summary.to_json());
    assert!(read(&dir.path().join("min_clearance.svg")).starts_with("<svg"));
    assert!(summary.failed > 0 && summary.passed > 0, "{summary:?}");

    // Every line is what the fake simulator says of the generated world.
    for r in &results {
        let world = generate(&spec, r.seed).unwrap();
        let want = match fake_run(&world) {
            Ok((report, effort)) => WorldResult::from_report(r.seed, &world, &report, effort),
            Err(m) => WorldResult::from_error(r.seed, &world.name, m),
        };
        assert_eq!(r, &want);
        // Failing worlds are saved, and replay as the same world.
        let saved = dir
            .path()
            .join(FAILURES_DIR)
            .join(format!("{}.json", r.seed));
        assert_eq!(saved.is_file(), !r.passed(), "seed {}", r.seed);
        if saved.is_file() {
            let replay = parse_world(&saved.display().to_string(), &read(&saved)).unwrap();
            assert_eq!(replay, world);
        }
    }
    assert!(
        results
            .iter()
            .any(|r| r.failures == vec![FailureKind::Error])
    );

    // Running again does nothing new and gives the same summary.
    let calls = AtomicUsize::new(0);
    let again = run_campaign(&spec, &seeds, dir.path(), 2, false, |w: &WorldFile| {
        calls.fetch_add(1, Ordering::Relaxed);
        fake_run(w)
    })
    .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 0);
    assert_eq!(again.to_json(), summary.to_json());
    assert_eq!(seeds_of(dir.path()).len(), 40);

    // Another spec in the same directory is refused.
    let mut other = spec.clone();
    other.obstacles.count = [2, 2];
    assert!(matches!(
        run_campaign(&other, &seeds, dir.path(), 1, false, fake_run),
        Err(CampaignError::SpecMismatch { .. })
    ));

    // Seeds that leave some recorded results out are refused, and nothing changes; a superset
    // extends the campaign, and the summary counts every line of results.jsonl.
    let lines_before = read(&dir.path().join(RESULTS_FILE));
    for fewer in [seed_range(100, 39).unwrap(), seed_range(101, 40).unwrap()] {
        match run_campaign(&spec, &fewer, dir.path(), 1, false, fake_run) {
            Err(CampaignError::OtherSeeds {
                outside,
                recorded,
                first,
                last,
                ..
            }) => {
                assert_eq!((outside, recorded, first, last), (1, 40, 100, 139));
            }
            other => panic!("{other:?}"),
        }
    }
    assert_eq!(read(&dir.path().join(RESULTS_FILE)), lines_before);
    assert_eq!(read(&dir.path().join(SUMMARY_FILE)), summary.to_json());
    let more = seed_range(100, 45).unwrap();
    let grown = run_campaign(&spec, &more, dir.path(), 2, false, fake_run).unwrap();
    assert_eq!(grown.worlds, 45);
    assert_eq!(seeds_of(dir.path()).len(), 45);
}

#[test]
fn an_interrupted_campaign_resumes_where_it_stopped() {
    let spec = CampaignSpec::default_2d();
    let seeds = seed_range(7, 40).unwrap();
    let full = tempfile::tempdir().unwrap();
    run_campaign(&spec, &seeds, full.path(), 2, false, fake_run).unwrap();
    let full_summary = read(&full.path().join(SUMMARY_FILE));
    let lines: Vec<String> = read(&full.path().join(RESULTS_FILE))
        .lines()
        .map(|l| format!("{l}\n"))
        .collect();

    // The state after a Ctrl-C: half the lines, then a line cut in the middle, and the spec.
    let dir = tempfile::tempdir().unwrap();
    let mut text: String = lines[..20].concat();
    text.push_str(&lines[20][..lines[20].len() / 3]);
    std::fs::write(dir.path().join(RESULTS_FILE), text).unwrap();
    std::fs::write(dir.path().join("spec.json"), spec.to_json()).unwrap();
    assert_eq!(pending_seeds(dir.path(), &seeds).unwrap().len(), 20);

    let calls = AtomicUsize::new(0);
    let resumed = run_campaign(&spec, &seeds, dir.path(), 2, false, |w: &WorldFile| {
        calls.fetch_add(1, Ordering::Relaxed);
        fake_run(w)
    })
    .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 20);
    let content = read_results(&dir.path().join(RESULTS_FILE)).unwrap();
    assert!(!content.truncated);
    assert_eq!(content.results.len(), 40);
    assert_eq!(read(&dir.path().join(SUMMARY_FILE)), full_summary);
    assert_eq!(resumed.to_json(), full_summary);
}

#[test]
fn merged_shards_give_the_unsharded_summary_byte_for_byte() {
    let spec = CampaignSpec::default_2d();
    let (first, count) = (1000, 41);
    let whole = tempfile::tempdir().unwrap();
    let seeds = seed_range(first, count).unwrap();
    run_campaign(&spec, &seeds, whole.path(), 2, false, fake_run).unwrap();

    let parts: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (k, part) in parts.iter().enumerate() {
        let shard = Shard {
            index: k as u64,
            count: 3,
        };
        let seeds = shard.seeds(first, count).unwrap();
        run_campaign(&spec, &seeds, part.path(), 1, false, fake_run).unwrap();
    }
    let dirs: Vec<PathBuf> = parts.iter().map(|p| p.path().to_path_buf()).collect();
    let out = tempfile::tempdir().unwrap();
    let merged = merge_dirs(&dirs, out.path()).unwrap();
    assert_eq!(
        read(&out.path().join(SUMMARY_FILE)),
        read(&whole.path().join(SUMMARY_FILE))
    );
    assert_eq!(merged.worlds, count);
    assert_eq!(
        read(&out.path().join("min_clearance.svg")),
        read(&whole.path().join("min_clearance.svg"))
    );
    // The merged results are sorted by seed; failures are all there.
    assert_eq!(seeds_of(out.path()), seeds);
    for r in read_results(&out.path().join(RESULTS_FILE))
        .unwrap()
        .results
    {
        let saved = out
            .path()
            .join(FAILURES_DIR)
            .join(format!("{}.json", r.seed));
        assert_eq!(saved.is_file(), !r.passed());
    }

    // Merging a shard twice changes nothing; a conflicting line is an error.
    let twice = vec![
        dirs[0].clone(),
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
    ];
    let again = tempfile::tempdir().unwrap();
    assert_eq!(merge_dirs(&twice, again.path()).unwrap(), merged);
    let mut bad = read_results(&dirs[1].join(RESULTS_FILE)).unwrap().results[0].clone();
    bad.min_clearance = Some(123.0);
    let conflict = tempfile::tempdir().unwrap();
    std::fs::write(conflict.path().join(RESULTS_FILE), bad.to_line()).unwrap();
    let with_conflict = vec![dirs[1].clone(), conflict.path().to_path_buf()];
    match merge_dirs(&with_conflict, out.path()) {
        Err(CampaignError::Conflict { seed, .. }) => assert_eq!(seed, bad.seed),
        other => panic!("{other:?}"),
    }
    // Shards of different specs do not merge.
    let mut other = spec.clone();
    other.time.duration = 5.0;
    let foreign = tempfile::tempdir().unwrap();
    run_campaign(&other, &[5000], foreign.path(), 1, false, fake_run).unwrap();
    let mixed = vec![dirs[0].clone(), foreign.path().to_path_buf()];
    assert!(matches!(
        merge_dirs(&mixed, out.path()),
        Err(CampaignError::SpecMismatch { .. })
    ));
}

#[test]
fn a_panicking_simulator_is_recorded_as_an_error() {
    let spec = CampaignSpec::default_3d();
    let dir = tempfile::tempdir().unwrap();
    let summary = run_campaign(&spec, &[1, 2, 3], dir.path(), 2, false, |w: &WorldFile| {
        if w.name.ends_with("-2") {
            panic!("boom");
        }
        Ok((fake_report(w), 1.0))
    })
    .unwrap();
    assert_eq!(summary.worlds, 3);
    assert_eq!(summary.error.count, 1);
    let results = read_results(&dir.path().join(RESULTS_FILE))
        .unwrap()
        .results;
    let r = results.iter().find(|r| r.seed == 2).unwrap();
    assert_eq!(r.failures, vec![FailureKind::Error]);
    assert!(r.details[0].contains("boom"));
}
