//! The batch step of the reinforcement-learning environments (`run::batch`): one step of 256
//! moving_ellipse environments with random actions in the box (autoreset included), on one
//! thread and on one thread per core, with the continuous-time certificate on and off; and
//! one environment's step. Per environment step: divide a batch step's time by 256.
//! Run: `cargo bench --bench batch`.

use std::hint::black_box;

use cavf::rng::Rng;
use cavf::run::BackendKind;
use cavf::run::batch::{Batch, EnvConfig, EnvStep, Source, typed};
use cavf::world::{builtin, parse_world};
use criterion::{Criterion, criterion_group, criterion_main};

fn batch(n: usize, threads: usize, certificate: bool) -> Batch<2> {
    let name = "moving_ellipse";
    let any = parse_world(name, builtin(name).unwrap())
        .unwrap()
        .validate(name)
        .unwrap();
    let world = typed::<2>(any).unwrap();
    let mut cfg = EnvConfig::defaults_for(&world, BackendKind::default());
    cfg.certificate = certificate;
    cfg.autoreset = true;
    Batch::new(Source::Fixed(Box::new(world)), cfg, n, threads, 0).unwrap()
}

fn bench(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for (n, threads) in [(1, 1), (256, 1), (256, cores)] {
        for certificate in [true, false] {
            let mut b = batch(n, threads, certificate);
            let size = b.config().observation_size(2);
            let mut obs = vec![0.0; n * size];
            let mut out = vec![EnvStep::default(); n];
            b.reset(&vec![None; n], &vec![None; n], &mut obs, &mut out)
                .unwrap();
            let mut rng = Rng::from_seed(1);
            let actions: Vec<Vec<f64>> = (0..64)
                .map(|_| (0..2 * n).map(|_| rng.uniform(-1.0, 1.0)).collect())
                .collect();
            let mut i = 0;
            let cert = if certificate { "on" } else { "off" };
            c.bench_function(
                &format!("batch step N={n} threads={threads} certificate {cert}"),
                |bench| {
                    bench.iter(|| {
                        i = (i + 1) % actions.len();
                        b.step(black_box(&actions[i]), &mut obs, &mut out).unwrap();
                    })
                },
            );
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
