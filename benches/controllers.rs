//! Cost of one control evaluation of every controller (the CAVF and the five baselines) with
//! M = 1, 10, 50, 100 obstacles, 2D and 3D (ORCA, 2D only, is left out of the 3D group).
//!
//! Obstacles: translating, deforming ellipses/ellipsoids with seeded random semi-axes and
//! orientations, one per cell of a grid of unit cells (as in `benches/field.rs`); each
//! iteration evaluates at the next of 64 seeded agent positions outside every obstacle, with a
//! non-zero velocity. Run: `cargo bench --bench controllers`.

use std::hint::black_box;

use cavf::control::Cavf;
use cavf::controllers::{ControllerKind, Environment, build};
use cavf::field::{FieldParams, Scene};
use cavf::geometry::Obstacle;
use cavf::geometry::orientation::{rotation_2d, rotation_3d};
use cavf::sim::Controller;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector};

/// A deterministic xorshift generator.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

const POINTS: usize = 64;

/// M obstacles on a grid of unit cells, the goal past its corner, 64 free agent positions.
fn world<const D: usize>(
    m: usize,
    seed: u64,
) -> (Vec<Obstacle<D>>, SVector<f64, D>, Vec<SVector<f64, D>>) {
    let mut rng = Rng(seed);
    let side = (m as f64).powf(1.0 / D as f64).ceil() as usize;
    let mut obstacles = Vec::with_capacity(m);
    for k in 0..m {
        let (mut c, mut v, mut s, mut rate) = (
            SVector::<f64, D>::zeros(),
            SVector::<f64, D>::zeros(),
            SVector::<f64, D>::zeros(),
            SVector::<f64, D>::zeros(),
        );
        let mut idx = k;
        for j in 0..D {
            c[j] = (idx % side) as f64 + 0.5;
            idx /= side;
            v[j] = 0.02 * (rng.next() - 0.5);
            s[j] = 0.05 + 0.15 * rng.next();
            rate[j] = 0.01 * rng.next();
        }
        let q = if D == 2 {
            let r = rotation_2d(std::f64::consts::TAU * rng.next());
            SMatrix::<f64, D, D>::from_fn(|i, j| r[(i, j)])
        } else {
            let r = rotation_3d([rng.next() * 6.0, rng.next() * 3.0, rng.next() * 6.0]);
            SMatrix::<f64, D, D>::from_fn(|i, j| r[(i, j)])
        };
        obstacles.push(Obstacle::new(c, v, q, SMatrix::zeros(), s, rate, 10.0).unwrap());
    }
    let goal = SVector::<f64, D>::repeat(side as f64 + 0.5);
    let mut points = Vec::with_capacity(POINTS);
    while points.len() < POINTS {
        let p = SVector::<f64, D>::from_fn(|_, _| rng.next() * side as f64);
        if obstacles
            .iter()
            .all(|o| o.at(0.5).project(&p).signed_distance > 0.01)
        {
            points.push(p);
        }
    }
    (obstacles, goal, points)
}

fn bench_dim<const D: usize>(c: &mut Criterion, name: &str) {
    let mut group = c.benchmark_group(name);
    for m in [1usize, 10, 50, 100] {
        let (obstacles, goal, points) = world::<D>(m, 0x9E37_79B9_7F4A_7C15 ^ m as u64);
        let velocity = SVector::<f64, D>::from_fn(|i, _| 0.3 - 0.1 * i as f64);
        let t = 0.5;
        for kind in ControllerKind::ALL {
            if D != 2 && kind == ControllerKind::Orca {
                continue;
            }
            let mut controller: Box<dyn Controller<D>> = match kind {
                ControllerKind::Cavf => {
                    let scene =
                        Scene::from_obstacles(goal, &FieldParams::paper(), obstacles.clone())
                            .unwrap();
                    Box::new(Cavf::new(scene, 3.0, 1.0).unwrap())
                }
                _ => {
                    let env = Environment {
                        goal,
                        obstacles: obstacles.clone(),
                        influence: vec![0.3; m],
                        domain: None,
                        agent_radius: 0.0,
                        max_input: None,
                    };
                    build(&kind.defaults(), env).unwrap().unwrap()
                }
            };
            let mut i = 0;
            group.bench_with_input(BenchmarkId::new(kind.name(), m), &m, |b, _| {
                b.iter(|| {
                    i = (i + 1) % POINTS;
                    black_box(controller.control(t, black_box(&points[i]), &velocity).ok())
                })
            });
        }
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_dim::<2>(c, "2d");
    bench_dim::<3>(c, "3d");
}

criterion_group! {
    name = controllers;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(controllers);
