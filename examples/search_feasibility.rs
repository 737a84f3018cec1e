//! Measures the feasible fraction of the search spaces (docs/search.md, "Candidates"): for the
//! built-in 2D and 3D specs and every spec of `specs/`, the fraction of `N` uniform points of
//! `[0, 1]^d` that map to a world, with the Wilson interval: with one draw per element (the map
//! before candidates), with 4 and 8 candidate segments per element in `z`, and with the
//! default (one segment, then shifted candidates up to the spec's `max_attempts`). No
//! simulation is run. Prints a Markdown table.
//!
//! `cargo run --release --example search_feasibility -- [N]` (default 10000).
use cavf::campaign::summary::wilson_interval;
use cavf::campaign::{CampaignSpec, load_spec};
use cavf::search::{Point, SpecSpace};

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("N: a number of points"))
        .unwrap_or(10_000);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut specs: Vec<(String, CampaignSpec)> = vec![
        ("built-in 2D".into(), CampaignSpec::default_2d()),
        ("built-in 3D".into(), CampaignSpec::default_3d()),
    ];
    let mut files: Vec<_> = std::fs::read_dir(root.join("specs"))
        .expect("specs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    // A CrowdNav spec has no search space (docs/search.md).
    files.retain(|p| load_spec(p).is_ok_and(|s| s.crowdnav.is_none()));
    files.sort();
    for p in files {
        let name = format!("specs/{}", p.file_name().unwrap().to_string_lossy());
        specs.push((name, load_spec(&p).expect("a spec")));
    }
    let ks = [
        (1usize, Some(1usize)),
        (4, Some(4)),
        (8, Some(8)),
        (1, None),
    ];
    print!("| spec |");
    for (k, a) in ks {
        match a {
            Some(a) => print!(" {k} segments, {a} draws: d | feasible |"),
            None => print!(" default ({k} segment + shifts): d | feasible |"),
        }
    }
    println!();
    println!("|---|{}", "---|---|".repeat(ks.len()));
    for (name, spec) in specs {
        print!("| {name} |");
        for (k, a) in ks {
            let attempts = a.unwrap_or(spec.max_attempts as usize);
            let space =
                SpecSpace::with_candidates(spec.clone(), &name, k, attempts).expect("a space");
            let d = space.dimension();
            let mut rng = cavf::rng::Rng::from_seed(2026);
            let mut feasible = 0u64;
            for _ in 0..n {
                let z: Vec<f64> = (0..d).map(|_| rng.unit()).collect();
                if matches!(space.world(&z), Ok(Point::Feasible(_))) {
                    feasible += 1;
                }
            }
            let (lo, hi) = wilson_interval(feasible, n);
            print!(
                " {d} | {:.1} % [{:.1}, {:.1}] |",
                100.0 * feasible as f64 / n as f64,
                100.0 * lo,
                100.0 * hi
            );
        }
        println!();
    }
}
