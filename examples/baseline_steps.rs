//! Runs a campaign spec's worlds with one controller (its defaults) and tallies, over every
//! step, what the controller did: the steps run, the numerical failures (e.g. an infeasible CBF
//! program) and for the CBF the steps with the QP solved and with obstacles beyond its horizon;
//! and the largest distance of the agent from the domain's center; then the fraction of
//! evaluations not relaxed (feasible QP, no backup) and the worlds passed and collided, with
//! 95 % Wilson intervals.
//!
//! `cargo run --release --example baseline_steps -- SPEC CONTROLLER COUNT [SEED]`, where
//! CONTROLLER is a name or a `controller` section (`'{"kind": "cbf", "alpha": 4}'`).
use cavf::campaign::results::FailureKind;
use cavf::campaign::summary::wilson_interval;
use cavf::campaign::{generate, load_spec};
use cavf::controllers::{ControllerKind, ControllerParams};
use cavf::output::Verdict;
use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use rayon::prelude::*;

#[derive(Default, Clone, Copy)]
struct Tally {
    worlds: u64,
    steps: u64,
    failed_worlds: u64,
    qp_steps: u64,
    beyond_steps: u64,
    relaxed_steps: u64,
    non_finite_worlds: u64,
    passed_worlds: u64,
    collision_worlds: u64,
    evaluations: u64,
    max_distance: f64,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let spec = load_spec(std::path::Path::new(&args[0])).unwrap();
    // A controller name (its defaults) or a `controller` section as JSON.
    let params = match ControllerKind::parse(&args[1]) {
        Some(kind) => kind.defaults(),
        None => serde_json::from_str::<ControllerParams>(&args[1])
            .expect("a controller name or section"),
    };
    let kind = params.kind();
    let count: u64 = args[2].parse().unwrap();
    let seed: u64 = args.get(3).map_or(0, |s| s.parse().unwrap());
    let tallies: Vec<Tally> = (seed..seed + count)
        .into_par_iter()
        .map(|s| {
            let file = generate(&spec, s).unwrap();
            let world = file.validate(&file.name).unwrap().with_controller(params);
            let options = RunOptions {
                backend: BackendKind::Rapier,
                contacts: false,
            };
            let AnyOutcome::Two(o) = run(&world, &options).unwrap() else {
                panic!("2D specs only")
            };
            let mut t = Tally {
                worlds: 1,
                ..Tally::default()
            };
            t.steps = o.samples.len().saturating_sub(1) as u64;
            t.evaluations = o.diagnostics.len() as u64;
            t.passed_worlds = u64::from(o.report.verdict == Verdict::Pass);
            t.collision_worlds =
                u64::from(FailureKind::classify(&o.report).contains(&FailureKind::Collision));
            if o.report.numerical_failure.is_some() {
                t.failed_worlds = 1;
                if std::env::var("VERBOSE").is_ok() {
                    eprintln!("seed {s}: {:?}", o.report.numerical_failure);
                }
            }
            for d in &o.diagnostics {
                if d.get("qp") == Some(1.0) {
                    t.qp_steps += 1;
                }
                if d.get("relaxed") == Some(1.0) {
                    t.relaxed_steps += 1;
                }
                if d.get("beyond").is_some_and(|b| b > 0.0) {
                    t.beyond_steps += 1;
                }
            }
            let center = o.samples[0].position;
            for x in &o.samples {
                let d = (x.position - center).norm();
                if !d.is_finite() || !x.velocity.norm().is_finite() {
                    t.non_finite_worlds = 1;
                } else {
                    t.max_distance = t.max_distance.max(d);
                }
            }
            t
        })
        .collect();
    let mut total = Tally::default();
    for t in &tallies {
        total.worlds += t.worlds;
        total.steps += t.steps;
        total.failed_worlds += t.failed_worlds;
        total.qp_steps += t.qp_steps;
        total.beyond_steps += t.beyond_steps;
        total.relaxed_steps += t.relaxed_steps;
        total.non_finite_worlds += t.non_finite_worlds;
        total.passed_worlds += t.passed_worlds;
        total.collision_worlds += t.collision_worlds;
        total.evaluations += t.evaluations;
        total.max_distance = total.max_distance.max(t.max_distance);
    }
    println!(
        "{kind}: {} worlds, {} steps; numerical failures {} worlds; QP solved on {} steps, relaxed on {}; \
         obstacles beyond the horizon on {} steps; non-finite in {} worlds; largest distance \
         from the start {:.3} m",
        total.worlds,
        total.steps,
        total.failed_worlds,
        total.qp_steps,
        total.relaxed_steps,
        total.beyond_steps,
        total.non_finite_worlds,
        total.max_distance
    );
    let feasible = total.evaluations - total.relaxed_steps;
    let (lo, hi) = wilson_interval(feasible, total.evaluations);
    let (plo, phi) = wilson_interval(total.passed_worlds, total.worlds);
    let (clo, chi) = wilson_interval(total.collision_worlds, total.worlds);
    println!(
        "  not relaxed on {feasible} of {} evaluations: {:.2} % [{:.2}, {:.2}]; pass {} worlds \
         {:.1} % [{:.1}, {:.1}]; collision {} worlds {:.1} % [{:.1}, {:.1}]",
        total.evaluations,
        100.0 * feasible as f64 / total.evaluations.max(1) as f64,
        100.0 * lo,
        100.0 * hi,
        total.passed_worlds,
        100.0 * total.passed_worlds as f64 / total.worlds.max(1) as f64,
        100.0 * plo,
        100.0 * phi,
        total.collision_worlds,
        100.0 * total.collision_worlds as f64 / total.worlds.max(1) as f64,
        100.0 * clo,
        100.0 * chi
    );
}
