//! Cost of the field and of the full control (field + directional central-difference gradient +
//! law) for M = 1, 10, 100, 1000 obstacles, 2D and 3D.
//!
//! Obstacles: translating, deforming ellipses/ellipsoids (the paper's kinds of motion) with
//! seeded random semi-axes and orientations, one per cell of a grid of unit cells (so they do not
//! overlap), the paper's parameters (d_i = 0.3, a_i = b_i = 0.01, p = 0.5, kp = 3, kv = 1).
//! Each iteration evaluates at the next of 64 seeded agent positions spread over the grid (so the
//! closest-point iterations vary as in a run), with a non-zero velocity (so the gradient is
//! computed: 3 field evaluations per control). Run: `cargo bench --bench field`.

use std::hint::black_box;

use cavf::control::Cavf;
use cavf::field::{FieldParams, Scene};
use cavf::geometry::Obstacle;
use cavf::geometry::orientation::{rotation_2d, rotation_3d};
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

/// M obstacles on a grid of unit cells (side ⌈M^(1/D)⌉), and 64 agent positions in the grid.
fn world<const D: usize>(m: usize, seed: u64) -> (Scene<D>, Vec<SVector<f64, D>>) {
    let mut rng = Rng(seed);
    let side = (m as f64).powf(1.0 / D as f64).ceil() as usize;
    let mut obstacles = Vec::with_capacity(m);
    for k in 0..m {
        let mut c = SVector::<f64, D>::zeros();
        let mut v = SVector::<f64, D>::zeros();
        let mut s = SVector::<f64, D>::zeros();
        let mut rate = SVector::<f64, D>::zeros();
        let mut idx = k;
        for j in 0..D {
            c[j] = (idx % side) as f64 + 0.5;
            idx /= side;
            v[j] = 0.02 * (rng.next() - 0.5);
            s[j] = 0.05 + 0.15 * rng.next();
            rate[j] = 0.01 * rng.next();
        }
        let mut q = SMatrix::<f64, D, D>::identity();
        if D == 2 {
            let r = rotation_2d(std::f64::consts::TAU * rng.next());
            q.copy_from(&SMatrix::<f64, D, D>::from_fn(|i, j| r[(i, j)]));
        } else {
            let r = rotation_3d([rng.next() * 6.0, rng.next() * 3.0, rng.next() * 6.0]);
            q.copy_from(&SMatrix::<f64, D, D>::from_fn(|i, j| r[(i, j)]));
        }
        obstacles.push(Obstacle::new(c, v, q, SMatrix::zeros(), s, rate, 10.0).unwrap());
    }
    let goal = SVector::<f64, D>::repeat(side as f64 + 0.5);
    let scene = Scene::from_obstacles(goal, &FieldParams::paper(), obstacles).unwrap();
    let points = (0..POINTS)
        .map(|_| SVector::<f64, D>::from_fn(|_, _| rng.next() * side as f64))
        .collect();
    (scene, points)
}

fn bench_dim<const D: usize>(c: &mut Criterion, name: &str) {
    let mut group = c.benchmark_group(name);
    for m in [1usize, 10, 100, 1000] {
        let (scene, points) = world::<D>(m, 0x9E37_79B9_7F4A_7C15 ^ m as u64);
        let velocity = SVector::<f64, D>::from_fn(|i, _| 0.3 - 0.1 * i as f64);
        let t = 0.5;
        let mut i = 0;
        group.bench_with_input(BenchmarkId::new("field", m), &m, |b, _| {
            b.iter(|| {
                i = (i + 1) % POINTS;
                black_box(scene.field(t, black_box(&points[i]), &velocity))
            })
        });
        let cavf = Cavf::new(scene.clone(), 3.0, 1.0).unwrap();
        let mut i = 0;
        group.bench_with_input(BenchmarkId::new("control", m), &m, |b, _| {
            b.iter(|| {
                i = (i + 1) % POINTS;
                black_box(cavf.evaluate(t, black_box(&points[i]), &velocity))
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_dim::<2>(c, "2d");
    bench_dim::<3>(c, "3d");
}

criterion_group! {
    name = field;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(800))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(field);
