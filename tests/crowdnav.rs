//! The CrowdNav protocol family (`specs/crowdnav_2d.json`, docs/crowds.md) and the
//! social-navigation metrics:
//!
//! - the family generates the same world for a seed, by CrowdNav's placement rule, and names
//!   500 test seeds disjoint from 100 validation seeds;
//! - the humans decide every 0.25 s (straight walks in between) and do not see the agent: two
//!   controllers meet the same humans;
//! - the metrics agree with the samples (the minimum human clearance with the oracle's, the
//!   discomfort with the clearance column), and a short campaign runs and summarises them.

use std::path::Path;

use cavf::campaign::crowdnav::SeedSets;
use cavf::campaign::spec::{CampaignSpec, load_spec, parse_spec};
use cavf::campaign::{Summary, WorldResult, generate, run_campaign};
use cavf::controllers::ControllerParams;
use cavf::run::{AnyOutcome, FileRun, RunOptions, run, run_world_file};
use cavf::sim::social::DISCOMFORT_DISTANCE;
use cavf::world::{AnyWorld, WorldFile};

fn spec() -> CampaignSpec {
    load_spec(&Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/crowdnav_2d.json")).unwrap()
}

fn norm(p: &[f64]) -> f64 {
    p.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn the_family_generates_the_circle_crossing_scene_deterministically() {
    let spec = spec();
    let k = spec.crowdnav.clone().unwrap();
    for seed in (0..30).chain(1000..1030) {
        let a = generate(&spec, seed).unwrap();
        assert_eq!(a, generate(&spec, seed).unwrap(), "seed {seed}");
        assert_eq!(a.agent.position, vec![0.0, -4.0]);
        assert_eq!(a.goal, vec![0.0, 4.0]);
        assert_eq!(a.agent.radius, 0.3);
        assert!(a.obstacles.is_empty() && a.bounds.is_none());
        assert_eq!(a.time.duration, 25.0);
        let crowd = a.crowd.as_ref().unwrap();
        assert_eq!(crowd.decision_period, Some(0.25));
        assert!(!crowd.react_to_agent && !crowd.walls);
        assert_eq!(crowd.pedestrians.len(), 5);
        // (position, goal, radius) of the agent, then of each human in order.
        let mut placed: Vec<(Vec<f64>, Vec<f64>, f64)> =
            vec![(a.agent.position.clone(), a.goal.clone(), 0.3)];
        for p in &crowd.pedestrians {
            // On the 4 m circle, each coordinate perturbed by at most 0.5 m.
            let r = norm(&p.position);
            assert!((r - 4.0).abs() <= 0.5 * 2f64.sqrt() + 1e-12, "radius {r}");
            let g: Vec<f64> = p.position.iter().map(|x| -x).collect();
            assert_eq!(p.goals, vec![g.clone()]);
            assert_eq!(p.desired_speed, 1.0);
            assert_eq!(p.semi_axes, Some(vec![0.3, 0.3]));
            for (q, h, rq) in &placed {
                let min = 0.3 + rq + 0.2;
                assert!(dist(&p.position, q) >= min && dist(&p.position, h) >= min);
            }
            placed.push((p.position.clone(), g, 0.3));
        }
        a.validate("generated").unwrap();
    }
    // Different seeds, different scenes.
    assert_ne!(
        generate(&spec, 1000).unwrap().crowd,
        generate(&spec, 1001).unwrap().crowd
    );
    // The named seed sets: 500 test seeds from 1000, 100 validation seeds from 0, disjoint.
    let test: Vec<u64> = SeedSets::seeds(k.seeds.test).collect();
    let validation: Vec<u64> = SeedSets::seeds(k.seeds.validation).collect();
    assert_eq!((test.len(), validation.len()), (500, 100));
    assert_eq!((test[0], validation[0]), (1000, 0));
    assert!(test.iter().all(|s| !validation.contains(s)));
    let e = parse_spec(
        "bad.json",
        r#"{ "crowdnav": { "seeds": { "test": [50, 549], "validation": [0, 99] } } }"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("crowdnav.seeds"), "{e}");
    let e = parse_spec("bad.json", r#"{ "crowdnav": { "humans": 0 } }"#).unwrap_err();
    assert!(e.to_string().contains("crowdnav.humans"), "{e}");
}

fn run_with(file: &WorldFile, controller: Option<&str>) -> cavf::run::RunOutcome<2> {
    let mut file = file.clone();
    if let Some(kind) = controller {
        file.controller =
            serde_json::from_str::<ControllerParams>(&format!(r#"{{"kind": "{kind}"}}"#)).unwrap();
    }
    let AnyWorld::Two(w) = file.validate("crowdnav").unwrap() else {
        panic!("2D")
    };
    let AnyOutcome::Two(o) = run(&AnyWorld::Two(w), &RunOptions::default()).unwrap() else {
        unreachable!()
    };
    o
}

#[test]
fn humans_decide_every_quarter_second_and_ignore_the_agent() {
    let world = generate(&spec(), 1003).unwrap();
    let a = run_with(&world, Some("cavf"));
    let b = run_with(&world, Some("nominal"));
    let steps = a.samples.len().min(b.samples.len());
    assert!(steps > 100, "{steps} samples");
    let humans: Vec<_> = a
        .obstacles
        .iter()
        .filter(|(n, _)| n.starts_with("crowd["))
        .collect();
    assert_eq!(humans.len(), 5);
    let others: Vec<_> = b
        .obstacles
        .iter()
        .filter(|(n, _)| n.starts_with("crowd["))
        .collect();
    for ((name, oa), (_, ob)) in humans.iter().zip(&others) {
        for k in 0..steps {
            let t = a.samples[k].t;
            // The same walk whatever the agent does: the agent is invisible to them.
            assert_eq!(oa.at(t).center, ob.at(t).center, "{name} at t = {t}");
        }
        // Straight between decisions: within each 0.25 s (25 steps of 0.01 s) the center
        // moves by equal increments.
        for period in 0..(steps - 1) / 25 {
            let t0 = period as f64 * 0.25;
            let c0 = oa.at(t0).center;
            let c1 = oa.at(t0 + 0.25).center;
            for j in 1..25 {
                let c = oa.at(t0 + j as f64 * 0.01).center;
                let want = c0 + (c1 - c0) * (j as f64 / 25.0);
                assert!((c - want).norm() < 1e-12, "{name} at {t0} + {j} dt");
            }
        }
    }
}

#[test]
fn the_social_metrics_agree_with_the_samples() {
    let spec = spec();
    let mut with_discomfort = 0;
    for seed in 1000..1006 {
        let o = run_with(&generate(&spec, seed).unwrap(), None);
        let r = &o.report;
        let s = r.social.as_ref().unwrap();
        // The only obstacles are the humans: their minimum (analytic closest points) is the
        // oracle's minimum clearance (parry's GJK) within the cross-check's tolerance.
        let h = s.min_human_clearance.unwrap();
        let m = r.min_clearance.unwrap();
        assert!((h - m).abs() < 1e-9, "seed {seed}: {h} vs {m}");
        // Discomfort: the fraction of the samples whose clearance column is below 0.2 m; a
        // sample may differ only where the two clearances straddle 0.2 m within rounding.
        let below = o
            .samples
            .iter()
            .filter(|x| x.clearance < DISCOMFORT_DISTANCE)
            .count();
        let near = o
            .samples
            .iter()
            .filter(|x| (x.clearance - DISCOMFORT_DISTANCE).abs() < 1e-9)
            .count();
        let got = s.discomfort.unwrap() * o.samples.len() as f64;
        assert!(
            (got - below as f64).abs() <= near as f64 + 1e-6,
            "seed {seed}: {got} vs {below}"
        );
        with_discomfort += usize::from(below > 0);
        // Irregularity and jerk exist and are non-negative; the path is at least the
        // straight line minus the goal tolerance.
        assert!(s.path_irregularity.unwrap() >= 0.0 && s.jerk.unwrap() >= 0.0);
        assert!(r.path_length >= 8.0 - 0.3 - 1e-9, "{}", r.path_length);
    }
    eprintln!("{with_discomfort} of 6 runs came within 0.2 m of a human");
}

#[test]
fn a_short_campaign_of_the_family_runs_and_summarises_the_metrics() {
    let spec = spec();
    let dir = tempfile::tempdir().unwrap();
    let seeds: Vec<u64> = (1000..1008).collect();
    let how = FileRun::default();
    let summary = run_campaign(&spec, &seeds, dir.path(), 1, false, |w| {
        run_world_file(w, &how)
    })
    .unwrap();
    assert_eq!(summary.worlds, 8);
    assert_eq!(summary.success.count + summary.failed, 8, "{summary:?}");
    let text = std::fs::read_to_string(dir.path().join("results.jsonl")).unwrap();
    let results: Vec<WorldResult> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // Every world has humans, so every result has the metrics, and the summary counts them.
    for r in &results {
        let s = r.social.as_ref().unwrap();
        let d = s.discomfort.unwrap();
        assert!((0.0..=1.0).contains(&d));
        assert!(r.path_length.unwrap() > 0.0);
        // A classified first contact is a certified one, a collision.
        if r.contact_class.is_some() {
            assert!(r.contact_intervals > 0);
            assert!(r.failures.contains(&cavf::campaign::FailureKind::Collision));
        }
    }
    assert_eq!(summary.discomfort.as_ref().unwrap().count, 8);
    assert_eq!(summary.min_human_clearance.as_ref().unwrap().count, 8);
    let classified = results.iter().filter(|r| r.contact_class.is_some()).count() as u64;
    assert_eq!(
        summary.passive_contact.count + summary.active_contact.count,
        classified
    );
    assert_eq!(summary.passive_share.count, summary.passive_contact.count);
    // The summary is a function of the results.
    assert_eq!(Summary::from_results(&results).unwrap(), summary);
}
