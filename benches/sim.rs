//! Whole runs through the simulation loop with the oracle on: moving_ellipse (2D) and
//! multi_ellipsoid (3D), with the Rapier backend and with the plain RK4 backend.
//! Before timing, prints the per-step split (controller, oracle, physics) of one run of each.
//! Run: `cargo bench --bench sim`.

use std::hint::black_box;

use cavf::run::{AnyOutcome, BackendKind, RunOptions, run};
use cavf::world::{AnyWorld, builtin, parse_world};
use criterion::{Criterion, criterion_group, criterion_main};

fn world(name: &str) -> AnyWorld {
    parse_world(name, builtin(name).unwrap())
        .unwrap()
        .validate(name)
        .unwrap()
}

fn split(name: &str, w: &AnyWorld, backend: BackendKind) {
    // The median of 21 runs of each part, per step.
    let mut parts: Vec<(f64, f64, f64, u64)> = (0..21)
        .map(|_| {
            let o = run(
                w,
                &RunOptions {
                    backend,
                    contacts: false,
                },
            )
            .unwrap();
            let (t, steps) = match &o {
                AnyOutcome::Two(o) => (o.timing, o.report.steps),
                AnyOutcome::Three(o) => (o.timing, o.report.steps),
            };
            (t.controller_s, t.oracle_s, t.physics_s, steps)
        })
        .collect();
    let steps = parts[0].3.max(1) as f64;
    let median = |k: usize, parts: &mut Vec<(f64, f64, f64, u64)>| {
        let mut v: Vec<f64> = parts.iter().map(|p| [p.0, p.1, p.2][k]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2] / steps * 1e6
    };
    let (c, o, p) = (
        median(0, &mut parts),
        median(1, &mut parts),
        median(2, &mut parts),
    );
    println!(
        "{name:<16} {:<6} {steps:>5} steps: per step controller {c:.2} µs, oracle {o:.2} µs, physics {p:.2} µs",
        backend.name()
    );
}

fn bench(c: &mut Criterion) {
    // CAVF_SIM_RUN=WORLD: one run of WORLD through Rapier, nothing printed or timed (for an
    // instruction count under callgrind).
    if let Ok(name) = std::env::var("CAVF_SIM_RUN") {
        let options = RunOptions {
            backend: BackendKind::Rapier,
            contacts: false,
        };
        black_box(run(&world(&name), &options).unwrap());
        return;
    }
    println!();
    for name in ["moving_ellipse", "multi_ellipsoid"] {
        let w = world(name);
        for backend in [BackendKind::Rapier, BackendKind::Ode] {
            split(name, &w, backend);
        }
    }
    let mut g = c.benchmark_group("sim");
    for name in ["moving_ellipse", "multi_ellipsoid"] {
        let w = world(name);
        for backend in [BackendKind::Rapier, BackendKind::Ode] {
            g.bench_function(format!("{name}/{}", backend.name()), |b| {
                b.iter(|| {
                    run(
                        black_box(&w),
                        &RunOptions {
                            backend,
                            contacts: false,
                        },
                    )
                    .unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
