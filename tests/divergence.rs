//! No baseline diverges: over the crowd family's first 200 seeds (`specs/crowd_2d.json`) and a
//! few seeds of every campaign spec in `specs/`, every controller's state stays finite and the
//! agent stays within 10³ × the spec's region (each coordinate within the region's center ±
//! 10³ × its side), at every sample of the run.

use std::path::Path;

use cavf::campaign::{CampaignSpec, generate, load_spec};
use cavf::controllers::ControllerKind;
use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use nalgebra::SVector;
use rayon::prelude::*;

/// The first sample at which the state is not finite or the agent is outside 10³ × the region,
/// as a message.
fn departure<const D: usize>(
    o: &cavf::run::RunOutcome<D>,
    min: &SVector<f64, D>,
    max: &SVector<f64, D>,
) -> Option<String> {
    let center = (min + max) * 0.5;
    let side = max - min;
    o.samples.iter().find_map(|s| {
        let finite = s
            .position
            .iter()
            .chain(s.velocity.iter())
            .all(|x| x.is_finite());
        let inside = (0..D).all(|k| (s.position[k] - center[k]).abs() <= 1e3 * side[k]);
        (!(finite && inside)).then(|| {
            format!(
                "at t = {}: P = {:?}, V = {:?}",
                s.t,
                s.position.as_slice(),
                s.velocity.as_slice()
            )
        })
    })
}

/// Runs `seeds` of `spec` with every controller; the failures as messages.
fn check(name: &str, spec: &CampaignSpec, seeds: std::ops::Range<u64>) -> Vec<String> {
    let runs: Vec<(u64, ControllerKind)> = seeds
        .flat_map(|s| ControllerKind::ALL.into_iter().map(move |k| (s, k)))
        // ORCA is 2D only (a 3D world is a setup error, tests/orca.rs).
        .filter(|(_, k)| spec.dimension == 2 || *k != ControllerKind::Orca)
        .collect();
    runs.into_par_iter()
        .filter_map(|(seed, kind)| {
            let file = generate(spec, seed).unwrap();
            let world = file
                .validate(&file.name)
                .unwrap()
                .with_controller(kind.defaults());
            let options = RunOptions {
                backend: BackendKind::Rapier,
                contacts: false,
            };
            let min = &spec.region.min;
            let max = &spec.region.max;
            let found = match run(&world, &options).unwrap() {
                AnyOutcome::Two(o) => departure(
                    &o,
                    &SVector::<f64, 2>::from_column_slice(min),
                    &SVector::<f64, 2>::from_column_slice(max),
                ),
                AnyOutcome::Three(o) => departure(
                    &o,
                    &SVector::<f64, 3>::from_column_slice(min),
                    &SVector::<f64, 3>::from_column_slice(max),
                ),
            };
            found.map(|m| format!("{name} seed {seed} {kind}: {m}"))
        })
        .collect()
}

#[test]
fn no_controller_diverges_in_the_first_200_crowd_worlds() {
    let spec = load_spec(Path::new("specs/crowd_2d.json")).unwrap();
    let failures = check("crowd_2d", &spec, 0..200);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn no_controller_diverges_in_any_campaign_spec() {
    let mut failures = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir("specs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 10, "the specs/ directory lost its specs");
    for path in &paths {
        let spec = load_spec(path).unwrap();
        failures.extend(check(&path.display().to_string(), &spec, 0..4));
    }
    for dim in [2, 3] {
        let spec = CampaignSpec::default_for(dim);
        failures.extend(check(&format!("default {dim}D"), &spec, 0..4));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
