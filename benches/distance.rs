//! Distance routines compared on one shared, seeded set of 10^4 queries (2D and 3D):
//! the fast routine (Halley), the robust routine (bisection), parry's GJK on an exact
//! support-map ellipse/ellipsoid, and parry's `ConvexPolygon` (64 and 256 vertices) /
//! `ConvexPolyhedron` (~400 vertices) built from boundary samples.
//!
//! Before timing, prints each routine's max and median distance error against the robust
//! routine, relative to the larger semi-axis. Run: `cargo bench --bench distance`.

use std::hint::black_box;

use cavf::geometry::{Bisection, ClosestPointRoutine, Halley};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{SVector, Vector2, Vector3};
use parry2d_f64::query::PointQuery as _;
use parry3d_f64::query::PointQuery as _;

const SHAPES: usize = 100;
const PER_SHAPE: usize = 100;

/// A deterministic xorshift generator (the query set is the same on every machine).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A query: shape index and point in the shape's body frame.
#[derive(Clone, Copy)]
struct Query<const D: usize> {
    shape: usize,
    point: SVector<f64, D>,
}

/// 100 shapes (size 0.1–10, each minor axis 1–1000 times shorter), 100 queries each:
/// 20% near the boundary, 25% inside, 15% on or within 1e-12 of an axis, 15% far
/// (10–10^6 sizes), 25% at moderate distance.
fn query_set<const D: usize>(seed: u64) -> (Vec<SVector<f64, D>>, Vec<Query<D>>) {
    let mut rng = Rng(seed);
    let mut shapes = Vec::new();
    let mut queries = Vec::new();
    for s in 0..SHAPES {
        let size = 0.1 * 100f64.powf(rng.next());
        let mut e = SVector::<f64, D>::zeros();
        for k in 0..D {
            e[k] = size / 1000f64.powf(rng.next());
        }
        e[s % D] = size;
        shapes.push(e);
        for q in 0..PER_SHAPE {
            let mut dir = SVector::<f64, D>::zeros();
            for k in 0..D {
                dir[k] = rng.next() * 2.0 - 1.0;
            }
            let dir = dir / dir.norm().max(1e-300);
            let on_ellipse = dir.component_mul(&e) / dir.component_mul(&e).component_div(&e).norm();
            let kind = q % 20;
            let point = match kind {
                0..=3 => on_ellipse * (1.0 + (rng.next() - 0.5) * 0.02),
                4..=8 => on_ellipse * rng.next(),
                9..=11 => {
                    let mut p = SVector::<f64, D>::zeros();
                    let axis = (rng.next() * D as f64) as usize % D;
                    p[axis] = e[axis] * (rng.next() * 3.0 - 1.5);
                    if kind == 10 {
                        p[(axis + 1) % D] = 1e-12 * size * (rng.next() - 0.5);
                    }
                    p
                }
                12..=14 => on_ellipse * 10f64.powf(1.0 + 5.0 * rng.next()),
                _ => on_ellipse * (1.0 + 2.0 * rng.next()),
            };
            queries.push(Query { shape: s, point });
        }
    }
    (shapes, queries)
}

/// An exact support-map ellipse for parry's GJK: support(d) = S²d/‖Sd‖.
struct SupportEllipse(parry2d_f64::math::Vector);
impl parry2d_f64::shape::SupportMap for SupportEllipse {
    fn local_support_point(&self, d: parry2d_f64::math::Vector) -> parry2d_f64::math::Vector {
        let sd = self.0 * d;
        let n = sd.length();
        if n == 0.0 {
            parry2d_f64::math::Vector::new(self.0.x, 0.0)
        } else {
            self.0 * sd / n
        }
    }
}
/// An exact support-map ellipsoid for parry's GJK.
struct SupportEllipsoid(parry3d_f64::math::Vector);
impl parry3d_f64::shape::SupportMap for SupportEllipsoid {
    fn local_support_point(&self, d: parry3d_f64::math::Vector) -> parry3d_f64::math::Vector {
        let sd = self.0 * d;
        let n = sd.length();
        if n == 0.0 {
            parry3d_f64::math::Vector::new(self.0.x, 0.0, 0.0)
        } else {
            self.0 * sd / n
        }
    }
}

fn polygon(e: &Vector2<f64>, n: usize) -> Option<parry2d_f64::shape::ConvexPolygon> {
    let pts = (0..n)
        .map(|i| {
            let u = i as f64 * std::f64::consts::TAU / n as f64;
            parry2d_f64::math::Vector::new(e.x * u.cos(), e.y * u.sin())
        })
        .collect();
    parry2d_f64::shape::ConvexPolygon::from_convex_polyline(pts)
}

fn polyhedron(e: &Vector3<f64>, n: usize) -> Option<parry3d_f64::shape::ConvexPolyhedron> {
    // Fibonacci points on the sphere, stretched onto the ellipsoid.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let pts: Vec<_> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let th = golden * i as f64;
            parry3d_f64::math::Vector::new(e.x * r * th.cos(), e.y * r * th.sin(), e.z * z)
        })
        .collect();
    parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts)
}

fn signed(inside: bool, d: f64) -> f64 {
    if inside { -d } else { d }
}

fn gjk_2d(s: &SupportEllipse, p: &Vector2<f64>) -> f64 {
    let pt = parry2d_f64::math::Vector::new(p.x, p.y);
    let mut simplex = parry2d_f64::query::gjk::VoronoiSimplex::new();
    let pr = parry2d_f64::query::details::local_point_projection_on_support_map(
        s,
        &mut simplex,
        pt,
        false,
    );
    signed(pr.is_inside, (pr.point - pt).length())
}

fn gjk_3d(s: &SupportEllipsoid, p: &Vector3<f64>) -> f64 {
    let pt = parry3d_f64::math::Vector::new(p.x, p.y, p.z);
    let mut simplex = parry3d_f64::query::gjk::VoronoiSimplex::new();
    let pr = parry3d_f64::query::details::local_point_projection_on_support_map(
        s,
        &mut simplex,
        pt,
        false,
    );
    signed(pr.is_inside, (pr.point - pt).length())
}

fn poly_2d(s: &parry2d_f64::shape::ConvexPolygon, p: &Vector2<f64>) -> f64 {
    let pt = parry2d_f64::math::Vector::new(p.x, p.y);
    let pr = s.project_local_point(pt, false);
    signed(pr.is_inside, (pr.point - pt).length())
}

fn poly_3d(s: &parry3d_f64::shape::ConvexPolyhedron, p: &Vector3<f64>) -> f64 {
    let pt = parry3d_f64::math::Vector::new(p.x, p.y, p.z);
    let pr = s.project_local_point(pt, false);
    signed(pr.is_inside, (pr.point - pt).length())
}

/// Prints max and median |d − d_robust| / max(e_max, |d_robust|) of a routine over the queries
/// it can answer (relative to the larger semi-axis; for far points, whose distance is only
/// representable to its own ulp, relative to the distance).
fn error_row<const D: usize>(
    name: &str,
    shapes: &[SVector<f64, D>],
    qs: &[Query<D>],
    f: impl Fn(&Query<D>) -> Option<f64>,
) {
    let mut errs: Vec<f64> = Vec::new();
    let mut skipped = 0;
    for q in qs {
        let e = &shapes[q.shape];
        let reference = Bisection.project(e, &q.point).signed_distance;
        match f(q) {
            Some(d) => errs.push((d - reference).abs() / e.max().max(reference.abs())),
            None => skipped += 1,
        }
    }
    errs.sort_by(|a, b| a.total_cmp(b));
    let bad = errs.iter().filter(|e| **e > 1e-3).count();
    println!(
        "  {name:<28} max {:>9.2e}  median {:>9.2e}  >1e-3: {bad:>5}  no shape: {skipped}",
        errs.last().copied().unwrap_or(f64::NAN),
        errs.get(errs.len() / 2).copied().unwrap_or(f64::NAN),
    );
}

fn bench_2d(c: &mut Criterion) {
    let (shapes, qs) = query_set::<2>(0x2d2d_2d2d);
    let gjk: Vec<_> = shapes
        .iter()
        .map(|e| SupportEllipse(parry2d_f64::math::Vector::new(e.x, e.y)))
        .collect();
    let p64: Vec<_> = shapes.iter().map(|e| polygon(e, 64)).collect();
    let p256: Vec<_> = shapes.iter().map(|e| polygon(e, 256)).collect();
    println!(
        "\ndistance error vs robust routine, 2D ({} queries, relative to max(e_max, |d|)):",
        qs.len()
    );
    error_row("fast (Halley)", &shapes, &qs, |q| {
        Some(Halley.project(&shapes[q.shape], &q.point).signed_distance)
    });
    error_row("parry GJK support map", &shapes, &qs, |q| {
        Some(gjk_2d(&gjk[q.shape], &q.point))
    });
    error_row("parry ConvexPolygon 64", &shapes, &qs, |q| {
        p64[q.shape].as_ref().map(|s| poly_2d(s, &q.point))
    });
    error_row("parry ConvexPolygon 256", &shapes, &qs, |q| {
        p256[q.shape].as_ref().map(|s| poly_2d(s, &q.point))
    });
    let mut g = c.benchmark_group("distance_2d");
    g.throughput(Throughput::Elements(qs.len() as u64));
    g.bench_function("fast_halley", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| {
                    Halley
                        .project(&shapes[q.shape], black_box(&q.point))
                        .signed_distance
                })
                .sum::<f64>()
        })
    });
    g.bench_function("robust_bisection", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| {
                    Bisection
                        .project(&shapes[q.shape], black_box(&q.point))
                        .signed_distance
                })
                .sum::<f64>()
        })
    });
    g.bench_function("parry_gjk_support_map", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| gjk_2d(&gjk[q.shape], black_box(&q.point)))
                .sum::<f64>()
        })
    });
    for (name, polys) in [
        ("parry_convex_polygon_64", &p64),
        ("parry_convex_polygon_256", &p256),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                qs.iter()
                    .filter_map(|q| {
                        polys[q.shape]
                            .as_ref()
                            .map(|s| poly_2d(s, black_box(&q.point)))
                    })
                    .sum::<f64>()
            })
        });
    }
    g.finish();
}

fn bench_3d(c: &mut Criterion) {
    let (shapes, qs) = query_set::<3>(0x3d3d_3d3d);
    let gjk: Vec<_> = shapes
        .iter()
        .map(|e| SupportEllipsoid(parry3d_f64::math::Vector::new(e.x, e.y, e.z)))
        .collect();
    let p400: Vec<_> = shapes.iter().map(|e| polyhedron(e, 400)).collect();
    println!(
        "\ndistance error vs robust routine, 3D ({} queries, relative to max(e_max, |d|)):",
        qs.len()
    );
    error_row("fast (Halley)", &shapes, &qs, |q| {
        Some(Halley.project(&shapes[q.shape], &q.point).signed_distance)
    });
    error_row("parry GJK support map", &shapes, &qs, |q| {
        Some(gjk_3d(&gjk[q.shape], &q.point))
    });
    error_row("parry ConvexPolyhedron 400", &shapes, &qs, |q| {
        p400[q.shape].as_ref().map(|s| poly_3d(s, &q.point))
    });
    let mut g = c.benchmark_group("distance_3d");
    g.throughput(Throughput::Elements(qs.len() as u64));
    g.bench_function("fast_halley", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| {
                    Halley
                        .project(&shapes[q.shape], black_box(&q.point))
                        .signed_distance
                })
                .sum::<f64>()
        })
    });
    g.bench_function("robust_bisection", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| {
                    Bisection
                        .project(&shapes[q.shape], black_box(&q.point))
                        .signed_distance
                })
                .sum::<f64>()
        })
    });
    g.bench_function("parry_gjk_support_map", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| gjk_3d(&gjk[q.shape], black_box(&q.point)))
                .sum::<f64>()
        })
    });
    g.bench_function("parry_convex_polyhedron_400", |b| {
        b.iter(|| {
            qs.iter()
                .filter_map(|q| {
                    p400[q.shape]
                        .as_ref()
                        .map(|s| poly_3d(s, black_box(&q.point)))
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_2d, bench_3d
}
criterion_main!(benches);
