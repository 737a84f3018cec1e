//! Motion models (waypoints, oscillation) against their definitions and against brute force.
//!
//! - interpolation is exact at the keyframes, and cubic interpolation is C¹ there;
//! - the rates of `state` agree with central finite differences of the pose (center, `Ṙ Rᵀ` vs
//!   `Ω`, semi-axes), in 2D and 3D, for every model;
//! - the speed bound is never below the densely sampled supremum of the true boundary speed
//!   `|ċ| + |ω| max s + max |ṡ|` over random intervals;
//! - `lowest_semi_axis` agrees with dense sampling (never above it, and close to it);
//! - the certificate, on each model, agrees with dense sampling of the exact clearance.

mod common;

use std::sync::Arc;

use cavf::geometry::motion::{
    Constant, Interpolation, Keyframe, Motion, Oscillation, Sinusoid, Waypoints,
};
use cavf::geometry::orientation::{rotation_2d, rotation_3d, rotation_of_vector, skew_2d, skew_3d};
use cavf::geometry::{Obstacle, ObstacleState};
use cavf::oracle::certificate::{AgentPath, InStep};
use common::{Step, Tally, check};
use nalgebra::{SMatrix, SVector, Vector3};
use proptest::prelude::*;

fn take<const D: usize>(a: &[f64]) -> SVector<f64, D> {
    SVector::<f64, D>::from_fn(|i, _| a[i])
}

/// Keyframes from raw numbers: `steps[k]` the time increments, `rows[k]` 9 numbers (center 3,
/// rotation 3, semi-axes 3), with given velocities when `given`.
fn keyframes<const D: usize>(
    t0: f64,
    steps: &[f64],
    rows: &[[f64; 9]],
    given: Option<&[[f64; 3]]>,
) -> Vec<Keyframe<D>> {
    let mut t = t0;
    rows.iter()
        .enumerate()
        .map(|(k, r)| {
            if k > 0 {
                t += steps[k - 1];
            }
            let mut kf = Keyframe::new(
                t,
                take::<D>(&r[0..3]),
                Vector3::new(r[3], r[4], r[5]),
                take::<D>(&r[6..9]),
            );
            if let Some(g) = given {
                kf.velocity = Some(take::<D>(&g[k]));
                kf.rotation_rate = Some(Vector3::from(g[k]) * 0.5);
            }
            kf
        })
        .collect()
}

/// The oscillation model from raw numbers.
fn oscillation<const D: usize>(base: &[[f64; 3]; 6], osc: &[[f64; 3]; 9]) -> Oscillation<D> {
    let (q, omega): (SMatrix<f64, D, D>, SMatrix<f64, D, D>) = if D == 2 {
        let (q, o) = (rotation_2d(base[2][0]), skew_2d(base[3][0]));
        (
            SMatrix::from_fn(|i, j| q[(i, j)]),
            SMatrix::from_fn(|i, j| o[(i, j)]),
        )
    } else {
        let (q, o) = (rotation_3d(base[2]), skew_3d(Vector3::from(base[3])));
        (
            SMatrix::from_fn(|i, j| q[(i, j)]),
            SMatrix::from_fn(|i, j| o[(i, j)]),
        )
    };
    let sin = |a: [f64; 3], f: [f64; 3], p: [f64; 3]| Sinusoid::<D> {
        amplitude: take(&a),
        frequency: take(&f),
        phase: take(&p),
    };
    Oscillation {
        base: Constant {
            center: take(&base[0]),
            velocity: take(&base[1]),
            orientation: q,
            angular_velocity: omega,
            semi_axes: take(&base[4]),
            semi_axes_rate: take(&base[5]),
        },
        center: sin(osc[0], osc[1], osc[2]),
        rotation: Sinusoid {
            amplitude: Vector3::from(osc[3]),
            frequency: Vector3::from(osc[4]),
            phase: Vector3::from(osc[5]),
        },
        semi_axes: sin(osc[6], osc[7], osc[8]),
    }
}

/// The true boundary speed `|ċ| + |ω| max s + max |ṡ|` of a state.
fn boundary_speed<const D: usize>(st: &ObstacleState<D>) -> f64 {
    let omega = (st.angular_velocity.norm_squared() / 2.0).sqrt();
    st.velocity.norm() + omega * st.semi_axes.max() + st.semi_axes_rate.abs().max()
}

/// Checks the rates of `m` at `t` against central differences with step `h`.
fn check_rates<const D: usize>(m: &dyn Motion<D>, t: f64, h: f64, tol: f64) {
    let (a, b, s) = (m.state(t - h), m.state(t + h), m.state(t));
    let dc = (b.center - a.center) / (2.0 * h);
    let ds = (b.semi_axes - a.semi_axes) / (2.0 * h);
    let omega = (b.rotation - a.rotation) / (2.0 * h) * s.rotation.transpose();
    let scale = 1.0 + boundary_speed(&s);
    assert!(
        (dc - s.velocity).norm() <= tol * scale,
        "ċ at {t}: {dc} vs {}",
        s.velocity
    );
    assert!(
        (ds - s.semi_axes_rate).norm() <= tol * scale,
        "ṡ at {t}: {ds} vs {}",
        s.semi_axes_rate
    );
    assert!(
        (omega - s.angular_velocity).norm() <= tol * scale,
        "Ω at {t}: {omega} vs {}",
        s.angular_velocity
    );
}

/// Checks the speed bound of `m` over `[t0, t1]` against `n` samples.
fn check_speed_bound<const D: usize>(m: &dyn Motion<D>, t0: f64, t1: f64, n: usize) {
    let k = m.speed_bound(t0, t1);
    for j in 0..=n {
        let t = t0 + (t1 - t0) * j as f64 / n as f64;
        let v = boundary_speed(&m.state(t));
        assert!(
            v <= k,
            "speed {v} at t = {t} above the bound {k} over [{t0}, {t1}]"
        );
    }
}

/// Checks `lowest_semi_axis` of `m` over `[0, t_end]` against `n` samples; `slack` is how far
/// the sampled minimum may lie above the exact one.
fn check_lowest<const D: usize>(m: &dyn Motion<D>, t_end: f64, n: usize, slack: f64) {
    let low = m.lowest_semi_axis(t_end);
    let mut sampled = f64::INFINITY;
    for j in 0..=n {
        let t = t_end * j as f64 / n as f64;
        sampled = sampled.min(m.state(t).semi_axes.min());
    }
    assert!(
        low.value <= sampled + 1e-12,
        "lowest {low:?} above a sampled {sampled}"
    );
    assert!(
        sampled - low.value <= slack,
        "lowest {low:?} far below the sampled {sampled}"
    );
    assert!((0.0..=t_end).contains(&low.time), "{low:?}");
}

fn row() -> impl Strategy<Value = [f64; 9]> {
    (
        [-2.0..2.0f64, -2.0..2.0, -2.0..2.0],
        [-2.0..2.0f64, -2.0..2.0, -2.0..2.0],
        [0.2..1.5f64, 0.2..1.5, 0.2..1.5],
    )
        .prop_map(|(c, r, s)| [c[0], c[1], c[2], r[0], r[1], r[2], s[0], s[1], s[2]])
}

fn arr3(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 3]> {
    [lo..hi, lo..hi, lo..hi]
}

/// A random keyframe motion: first time, time steps, keyframe rows, given slopes, linear, 3D.
type WaypointInput = (
    f64,
    Vec<f64>,
    Vec<[f64; 9]>,
    Option<Vec<[f64; 3]>>,
    bool,
    bool,
);

/// Keyframe motions of random shape: 1 to 6 keyframes, cubic or linear, slopes given or not.
fn waypoint_inputs() -> impl Strategy<Value = WaypointInput> {
    (1usize..7).prop_flat_map(|n| {
        (
            -1.0..1.0f64,
            prop::collection::vec(0.1..2.0f64, n),
            prop::collection::vec(row(), n),
            prop::option::of(prop::collection::vec(arr3(-1.0, 1.0), n)),
            any::<bool>(),
            any::<bool>(),
        )
    })
}

fn waypoints<const D: usize>(
    t0: f64,
    steps: &[f64],
    rows: &[[f64; 9]],
    given: &Option<Vec<[f64; 3]>>,
    linear: bool,
) -> Waypoints<D> {
    let interpolation = if linear {
        Interpolation::Linear
    } else {
        Interpolation::Cubic
    };
    Waypoints::new(
        keyframes::<D>(t0, steps, rows, given.as_deref()),
        interpolation,
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Exact at the keyframes (center, rotation, semi-axes), cubic C¹ across them, and the
    /// rates against central differences inside the pieces.
    #[test]
    fn waypoints_interpolate_and_differentiate(
        (t0, steps, rows, given, linear, three) in waypoint_inputs(),
    ) {
        fn run<const D: usize>(t0: f64, steps: &[f64], rows: &[[f64; 9]], given: &Option<Vec<[f64; 3]>>, linear: bool) {
            let m = waypoints::<D>(t0, steps, rows, given, linear);
            let keys = m.keyframes().to_vec();
            for k in &keys {
                let st = m.state(k.t);
                assert_eq!(st.center, k.center);
                assert_eq!(st.semi_axes, k.semi_axes);
                assert_eq!(st.rotation, rotation_of_vector::<D>(&k.rotation));
            }
            // Holds: before the first and after the last keyframe, the pose with zero rates.
            for (t, k) in [(keys[0].t - 1.0, &keys[0]), (keys[keys.len() - 1].t + 1.0, &keys[keys.len() - 1])] {
                let st = m.state(t);
                assert_eq!(st.center, k.center);
                assert_eq!(st.velocity, SVector::<f64, D>::zeros());
                assert_eq!(st.semi_axes_rate, SVector::<f64, D>::zeros());
            }
            for w in keys.windows(2) {
                // Inside the piece: finite differences.
                for f in [0.13, 0.5, 0.87] {
                    let t = w[0].t + (w[1].t - w[0].t) * f;
                    check_rates::<D>(&m, t, 1e-6, 1e-6);
                }
            }
            if !linear {
                // C¹ at every keyframe, the ends included (zero slope meets the hold unless
                // given).
                for (i, k) in keys.iter().enumerate() {
                    let h = 1e-9;
                    let (a, b) = (m.state(k.t - h), m.state(k.t + h));
                    let tol = 1e-6 * (1.0 + boundary_speed(&m.state(k.t)));
                    let ends = i == 0 || i == keys.len() - 1;
                    if ends && given.is_some() {
                        continue;
                    }
                    assert!((a.velocity - b.velocity).norm() <= tol, "ċ jumps at keyframe {i}");
                    assert!((a.semi_axes_rate - b.semi_axes_rate).norm() <= tol, "ṡ jumps at keyframe {i}");
                    assert!((a.angular_velocity - b.angular_velocity).norm() <= tol, "Ω jumps at keyframe {i}");
                }
            }
        }
        if three { run::<3>(t0, &steps, &rows, &given, linear) } else { run::<2>(t0, &steps, &rows, &given, linear) }
    }

    /// The speed bound over random intervals (inside, across and outside the keyframes) is never
    /// below the sampled supremum, and `lowest_semi_axis` matches dense sampling.
    #[test]
    fn waypoints_bounds_hold(
        (t0, steps, rows, given, linear, three) in waypoint_inputs(),
        a in -1.5..8.0f64, len in 0.0..3.0f64, t_end in 0.1..10.0f64,
    ) {
        #[allow(clippy::too_many_arguments)]
        fn run<const D: usize>(t0: f64, steps: &[f64], rows: &[[f64; 9]], given: &Option<Vec<[f64; 3]>>, linear: bool, a: f64, len: f64, t_end: f64) {
            let m = waypoints::<D>(t0, steps, rows, given, linear);
            check_speed_bound::<D>(&m, a, a + len, 400);
            check_speed_bound::<D>(&m, a, a + len * 1e-3, 20);
            // The semi-axes' rates are at most ~ 30 (given slopes up to 1 m/s, values within
            // [0.2, 1.5] over pieces of ≥ 0.1 s): 20 000 samples over ≤ 10 s.
            let n = 20_000;
            check_lowest::<D>(&m, t_end, n, 40.0 * t_end / n as f64);
        }
        if three { run::<3>(t0, &steps, &rows, &given, linear, a, len, t_end) } else { run::<2>(t0, &steps, &rows, &given, linear, a, len, t_end) }
    }

    /// Oscillation: rates against finite differences, the speed bound against dense sampling,
    /// and the lowest semi-axis against dense sampling, 2D and 3D.
    #[test]
    fn oscillation_rates_and_bounds(
        c in arr3(-1.0, 1.0), v in arr3(-1.0, 1.0), q in arr3(-3.0, 3.0), w in arr3(-2.0, 2.0),
        s in arr3(1.0, 2.0), ds in arr3(-0.05, 0.2),
        ac in arr3(-0.5, 0.5), fc in arr3(0.0, 2.0), pc in arr3(-3.0, 3.0),
        ar in arr3(-1.0, 1.0), fr in arr3(0.0, 2.0), pr in arr3(-3.0, 3.0),
        a_s in arr3(-0.4, 0.4), fs in arr3(0.0, 2.0), ps in arr3(-3.0, 3.0),
        a in 0.0..5.0f64, len in 0.0..2.0f64, three in any::<bool>(),
    ) {
        fn run<const D: usize>(m: Oscillation<D>, a: f64, len: f64) {
            for t in [0.3, 1.7, 4.1] {
                check_rates::<D>(&m, t, 1e-6, 1e-6);
            }
            check_speed_bound::<D>(&m, a, a + len, 400);
            check_speed_bound::<D>(&m, a, a + len * 1e-3, 20);
            let n = 20_000;
            // |ṡ| ≤ 0.2 + 0.4·2π·2 ≈ 5.3.
            check_lowest::<D>(&m, 5.0, n, 6.0 * 5.0 / n as f64);
        }
        let base = [c, v, q, w, s, ds];
        let osc = [ac, fc, pc, ar, fr, pr, a_s, fs, ps];
        if three { run::<3>(oscillation::<3>(&base, &osc), a, len) } else { run::<2>(oscillation::<2>(&base, &osc), a, len) }
    }
}

#[test]
fn keyframes_out_of_order_or_empty_are_refused() {
    let k =
        |t: f64| Keyframe::<2>::new(t, SVector::zeros(), Vector3::zeros(), SVector::repeat(1.0));
    assert!(Waypoints::<2>::new(vec![], Interpolation::Cubic).is_err());
    let e = Waypoints::new(vec![k(0.0), k(1.0), k(1.0)], Interpolation::Cubic).unwrap_err();
    assert!(e.to_string().contains("increasing time order"), "{e}");
    let mut bad = k(0.5);
    bad.center[0] = f64::NAN;
    assert!(Waypoints::new(vec![k(0.0), bad], Interpolation::Linear).is_err());
}

#[test]
fn a_stop_in_the_keyframes_is_a_stop() {
    // Walk, stop for one second, walk on: the monotone slopes keep the obstacle still during
    // the stop (no overshoot), and the speed bound over the stop is zero.
    let k = |t: f64, x: f64| {
        Keyframe::<2>::new(
            t,
            SVector::from([x, 0.0]),
            Vector3::zeros(),
            SVector::from([0.3, 0.2]),
        )
    };
    let m = Waypoints::new(
        vec![k(0.0, 0.0), k(2.0, 2.0), k(3.0, 2.0), k(5.0, 4.0)],
        Interpolation::Cubic,
    )
    .unwrap();
    for j in 0..=100 {
        let t = 2.0 + j as f64 / 100.0;
        assert_eq!(m.state(t).center[0], 2.0, "moves at t = {t}");
    }
    assert!(
        m.speed_bound(2.0, 3.0) < 1e-12,
        "{}",
        m.speed_bound(2.0, 3.0)
    );
    // Monotone pieces never go beyond the keyframes.
    for j in 0..=500 {
        let x = m.state(5.0 * j as f64 / 500.0).center[0];
        assert!((0.0..=4.0).contains(&x), "{x}");
    }
}

#[test]
fn oscillation_lowest_semi_axis_is_exact_for_breathing() {
    let m = oscillation::<2>(
        &[
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [1.0, 1.0, 1.0],
            [0.0; 3],
        ],
        &[
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.3, 0.1, 0.0],
            [0.5, 1.0, 0.0],
            [0.0; 3],
        ],
    );
    // s0 = 1, A = 0.3 at 0.5 Hz: the trough 0.7 at t = 1.5 (phase 3π/2).
    let low = m.lowest_semi_axis(4.0);
    assert_eq!(low.axis, 0);
    assert!((low.value - 0.7).abs() < 1e-15, "{low:?}");
    assert!((low.time - 1.5).abs() < 1e-12, "{low:?}");
    // Over a span shorter than the trough: the end.
    let low = m.lowest_semi_axis(0.5);
    assert!(
        (low.value - (1.0 + 0.3 * (std::f64::consts::PI * 0.5).sin()).min(1.0)).abs() < 1e-15,
        "{low:?}"
    );
}

#[test]
fn oscillation_with_zero_amplitudes_is_the_constant_model() {
    let base = [
        [0.3, -0.2, 0.1],
        [0.5, 0.1, -0.2],
        [0.2, 0.4, -0.3],
        [0.7, -0.1, 0.4],
        [0.5, 0.3, 0.2],
        [0.01, 0.02, 0.03],
    ];
    let osc = [
        [0.0; 3], [1.0; 3], [0.2; 3], [0.0; 3], [1.0; 3], [0.2; 3], [0.0; 3], [1.0; 3], [0.2; 3],
    ];
    let m3 = oscillation::<3>(&base, &osc);
    let m2 = oscillation::<2>(&base, &osc);
    for t in [0.0, 0.37, 2.5] {
        let (a, b) = (m3.state(t), m3.base.state(t));
        assert!((a.center - b.center).norm() < 1e-15);
        assert!((a.rotation - b.rotation).norm() < 1e-15);
        assert!((a.angular_velocity - b.angular_velocity).norm() < 1e-15);
        assert!((a.semi_axes - b.semi_axes).norm() < 1e-15);
        let (a, b) = (m2.state(t), m2.base.state(t));
        assert!((a.rotation - b.rotation).norm() < 1e-15);
        assert!((a.angular_velocity - b.angular_velocity).norm() < 1e-15);
    }
}

// ---------------------------------------------------------------------------------------------
// The certificate on each model against dense sampling (the harness of tests/certificate.rs).

/// Runs the certificate along the agent's straight segments `points` among `obstacles` and
/// checks every (step, obstacle) pair against `samples` sub-samples (`common::check`).
fn check_certificate<const D: usize>(
    obstacles: &[Obstacle<D>],
    radius: f64,
    points: &[(f64, SVector<f64, D>)],
    samples: usize,
) -> Tally
where
    ObstacleState<D>: cavf::oracle::Oracle<D>,
{
    let path: Vec<Step<D>> = points
        .windows(2)
        .map(|w| {
            let ((t0, p0), (t1, p1)) = (w[0], w[1]);
            let v = (p1 - p0) / (t1 - t0);
            Step {
                path: AgentPath::new(InStep::Segment, t0, t1, (p0, v), (p1, v)),
            }
        })
        .collect();
    check(obstacles, radius, &path, samples)
}

/// An agent standing at `p` from `t0` to `t1` in `n` steps.
fn standing<const D: usize>(
    p: SVector<f64, D>,
    t0: f64,
    t1: f64,
    n: usize,
) -> Vec<(f64, SVector<f64, D>)> {
    (0..=n)
        .map(|k| (t0 + (t1 - t0) * k as f64 / n as f64, p))
        .collect()
}

#[test]
fn the_certificate_on_a_swinging_door() {
    // A 1 m door (semi-axes 0.5 × 0.03) swinging ±1.2 rad at 1 Hz about its end, keyframed every
    // 0.05 s; agents stand where the door sweeps through them and where it never reaches.
    let keys: Vec<Keyframe<2>> = (0..=40)
        .map(|k| {
            let t = k as f64 * 0.05;
            let theta = 1.2 * (std::f64::consts::TAU * t).sin();
            Keyframe::new(
                t,
                SVector::from([0.5 * theta.cos(), 0.5 * theta.sin()]),
                Vector3::new(theta, 0.0, 0.0),
                SVector::from([0.5, 0.03]),
            )
        })
        .collect();
    let door = Obstacle::with_motion(
        Arc::new(Waypoints::new(keys, Interpolation::Cubic).unwrap()),
        2.0,
    )
    .unwrap();
    let mut contacts = 0;
    for p in [[0.6, 0.3], [0.3, -0.5], [0.2, 0.1], [1.2, 0.0], [-0.3, 0.0]] {
        let t = check_certificate(
            std::slice::from_ref(&door),
            0.02,
            &standing(SVector::from(p), 0.0, 2.0, 100),
            200,
        );
        assert_eq!(t.undecided, 0, "{p:?}: {t:?}");
        contacts += t.contacts_certified;
        if p[0] > 1.1 || p[0] < 0.0 {
            assert_eq!(t.contacts_dense, 0, "{p:?}");
        }
    }
    assert!(contacts > 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The certificate against dense sampling on random keyframe and oscillation motions, an
    /// agent crossing them on random segments, 2D and 3D.
    #[test]
    fn the_certificate_agrees_with_dense_sampling_on_every_model(
        (t0, steps, rows, given, linear, _) in waypoint_inputs(),
        c in arr3(-0.5, 0.5), ac in arr3(-0.5, 0.5), fc in arr3(0.0, 3.0),
        ar in arr3(-2.0, 2.0), fr in arr3(0.0, 3.0), a_s in arr3(-0.1, 0.1), fs in arr3(0.0, 3.0),
        p0 in arr3(-1.5, 1.5), p1 in arr3(-1.5, 1.5), r in 0.0..0.2f64, three in any::<bool>(),
    ) {
        fn run<const D: usize>(w: Waypoints<D>, o: Oscillation<D>, p0: [f64; 3], p1: [f64; 3], r: f64)
        where
            ObstacleState<D>: cavf::oracle::Oracle<D>,
        {
            let obstacles = [
                Obstacle::with_motion(Arc::new(w), 3.0).unwrap(),
                Obstacle::with_motion(Arc::new(o), 3.0).unwrap(),
            ];
            let (a, b) = (take::<D>(&p0), take::<D>(&p1));
            let n = 30;
            let points: Vec<_> = (0..=n).map(|k| {
                let f = k as f64 / n as f64;
                (3.0 * f, a + (b - a) * f)
            }).collect();
            check_certificate(&obstacles, r, &points, 100);
        }
        // Semi-axes in [0.2, 1.5]: keep them small enough for the agent to pass near.
        let rows: Vec<[f64; 9]> = rows.iter().map(|x| {
            let mut x = *x;
            for v in &mut x[6..9] { *v *= 0.3; }
            x
        }).collect();
        let base = [c, [0.0; 3], [0.0; 3], [0.0; 3], [0.3, 0.2, 0.25], [0.0; 3]];
        let osc = [ac, fc, [0.0; 3], ar, fr, [0.0; 3], a_s, fs, [0.0; 3]];
        if three {
            run::<3>(waypoints::<3>(t0, &steps, &rows, &given, linear), oscillation::<3>(&base, &osc), p0, p1, r)
        } else {
            run::<2>(waypoints::<2>(t0, &steps, &rows, &given, linear), oscillation::<2>(&base, &osc), p0, p1, r)
        }
    }
}

// ---------------------------------------------------------------------------------------------
// World files: the motion section, its errors, tracks and the converter.

use cavf::world::recording::RecordingFormat;
use cavf::world::track::{ConvertOptions, TrackRow, convert_pedestrians, parse_track, write_track};
use cavf::world::{AnyWorld, load_world, parse_world};

/// A 2D world whose only obstacle is `obstacle` (JSON text).
fn world_with(obstacle: &str) -> String {
    format!(
        r#"{{"name": "m", "time": {{"dt": 0.01, "duration": 4}},
        "agent": {{"position": [-3, 0]}}, "goal": [3, 0], "obstacles": [{obstacle}]}}"#
    )
}

const DOOR: &str = r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
    {"t": 0, "center": [0, 0], "rotation": 0.0, "semi_axes": [0.5, 0.1]},
    {"t": 1, "center": [0, 1], "rotation": 1.0, "semi_axes": [0.5, 0.1]},
    {"t": 2, "center": [1, 1], "rotation": 1.5, "semi_axes": [0.6, 0.1]}]}}"#;

#[test]
fn a_waypoints_world_loads_and_follows_its_keyframes() {
    let file = parse_world("w.json", &world_with(DOOR)).unwrap();
    // The constant-model fields stay out of the serialised world, which parses back equal.
    let json = file.to_json();
    let obstacles = &json[json.find("\"obstacles\"").unwrap()..];
    assert!(
        !obstacles.contains("velocity") && !obstacles.contains("orientation"),
        "{json}"
    );
    assert_eq!(parse_world("again", &json).unwrap(), file);
    let AnyWorld::Two(w) = file.validate("w.json").unwrap() else {
        panic!()
    };
    let o = &w.obstacles[0].obstacle;
    assert_eq!(o.motion.kind(), "waypoints");
    assert_eq!(o.at(1.0).center, SVector::from([0.0, 1.0]));
    assert_eq!(o.at(9.0).semi_axes, SVector::from([0.6, 0.1]));
}

#[test]
fn motion_errors_name_their_json_path() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, 0.1]},
                {"t": 0, "center": [0, 1], "semi_axes": [0.5, 0.1]}]}}"#,
            "obstacles[0].motion.keyframes[1].t",
            "increasing time order",
        ),
        (
            // The keyframes' times are finite but their difference is not.
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
                {"t": -1.7e308, "center": [0, 0], "semi_axes": [0.5, 0.1]},
                {"t": 1.7e308, "center": [0, 1], "semi_axes": [0.5, 0.1]}]}}"#,
            "obstacles[0].motion.keyframes",
            "time span overflows",
        ),
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": []}}"#,
            "obstacles[0].motion.keyframes",
            "at least one",
        ),
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0, 1], "semi_axes": [0.5, 0.1]}]}}"#,
            "obstacles[0].motion.keyframes[0].center",
            "2-dimensional",
        ),
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, 0.1], "colour": 1}]}}"#,
            "obstacles[0].motion.keyframes[0].colour",
            "unknown field",
        ),
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, -0.1]}]}}"#,
            "obstacles[0].motion.keyframes[0].semi_axes",
            "semi-axis 1",
        ),
        (
            r#"{"name": "d", "motion": {"model": "waypoints", "interpolation": "linear", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, 0.1], "velocity": [1, 0]}]}}"#,
            "obstacles[0].motion.keyframes[0].velocity",
            "only with cubic",
        ),
        (
            r#"{"name": "d", "center": [0, 2], "semi_axes": [0.5, 0.1], "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, 0.1]}]}}"#,
            "obstacles[0].center",
            "leave this field out",
        ),
        (
            r#"{"name": "d", "velocity": [1, 0], "motion": {"model": "waypoints", "keyframes": [
                {"t": 0, "center": [0, 0], "semi_axes": [0.5, 0.1]}]}}"#,
            "obstacles[0].velocity",
            "leave this field out",
        ),
        (
            r#"{"name": "d", "center": [0, 2], "semi_axes": [0.5, 0.1],
                "motion": {"model": "oscillation", "keyframes": []}}"#,
            "obstacles[0].motion.keyframes",
            "unknown field `keyframes`",
        ),
        (
            // Breathing below zero: 0.3 + 0.4 sin(...) reaches -0.1.
            r#"{"name": "d", "center": [0, 2], "semi_axes": [0.5, 0.3],
                "motion": {"model": "oscillation", "semi_axes": {"amplitude": [0, 0.4], "frequency": 1}}}"#,
            "obstacles[0].motion.semi_axes",
            "not positive",
        ),
        (
            r#"{"name": "d", "center": [0, 2], "semi_axes": [0.5, 0.3],
                "motion": {"model": "oscillation", "center": {"amplitude": [0, 0.4], "frequency": -1}}}"#,
            "obstacles[0].motion.center.frequency",
            "negative",
        ),
        (
            r#"{"name": "d", "center": [0, 2], "semi_axes": [0.5, 0.3],
                "motion": {"model": "oscillation", "rotation": {"amplitude": [0, 0.4], "frequency": 1}}}"#,
            "obstacles[0].motion.rotation.amplitude",
            "expected",
        ),
        (
            r#"{"name": "d", "motion": {"model": "spline"}}"#,
            "obstacles[0].motion.model",
            "unknown variant",
        ),
        (
            r#"{"name": "d", "semi_axes": [0.5, 0.3]}"#,
            "obstacles[0].center",
            "missing field `center`",
        ),
    ];
    for (obstacle, path, needle) in cases {
        let err = parse_world("bad.json", &world_with(obstacle)).unwrap_err();
        assert_eq!(err.path(), *path, "{err}");
        assert!(err.to_string().contains(needle), "{err}");
        assert!(err.to_string().starts_with("bad.json: "), "{err}");
    }
}

#[test]
fn an_oscillation_world_adds_the_sinusoids_to_the_constant_fields() {
    let o = r#"{"name": "d", "center": [0, 2], "velocity": [0.5, 0], "semi_axes": [0.5, 0.3],
        "motion": {"model": "oscillation", "center": {"amplitude": [0, 1], "frequency": 0.25}}}"#;
    let AnyWorld::Two(w) = parse_world("o.json", &world_with(o))
        .unwrap()
        .into_typed()
        .unwrap()
    else {
        panic!()
    };
    let st = w.obstacles[0].obstacle.at(1.0);
    // c(1) = [0, 2] + [0.5, 0]·1 + [0, sin(π/2)].
    assert!(
        (st.center - SVector::from([0.5, 3.0])).norm() < 1e-15,
        "{}",
        st.center
    );
    assert!(
        (st.velocity - SVector::from([0.5, 0.0])).norm() < 1e-12,
        "{}",
        st.velocity
    );
}

fn rows_2d() -> Vec<TrackRow> {
    (0..12)
        .map(|k| {
            let t = 0.4 * k as f64;
            TrackRow {
                t,
                center: vec![-2.0 + 0.3 * t, (0.7 * t).sin()],
                rotation: vec![0.1 * t],
                semi_axes: vec![0.3, 0.2 + 0.01 * t],
            }
        })
        .collect()
}

#[test]
fn a_track_round_trips_and_moves_like_the_same_waypoints() {
    let rows = rows_2d();
    let text = write_track(&rows);
    assert!(text.starts_with("t,x,y,heading,a,b\n"));
    let track = parse_track("ped.csv", &text).unwrap();
    assert_eq!(track.rows, rows);
    assert_eq!(track.lines[0], 2);
    // A world that names the file, read relative to the world file's directory.
    let dir = std::env::temp_dir().join(format!("cavf-motion-track-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("tracks")).unwrap();
    std::fs::write(dir.join("tracks/ped.csv"), &text).unwrap();
    let obstacle = r#"{"name": "p", "motion": {"model": "track", "file": "tracks/ped.csv"}}"#;
    std::fs::write(dir.join("w.json"), world_with(obstacle)).unwrap();
    let file = load_world(&dir.join("w.json")).unwrap_or_else(|e| panic!("{e}"));
    let AnyWorld::Two(w) = file.validate("w.json").unwrap() else {
        panic!()
    };
    let keys = rows
        .iter()
        .map(|r| {
            Keyframe::new(
                r.t,
                take::<2>(&r.center),
                Vector3::new(r.rotation[0], 0.0, 0.0),
                take::<2>(&r.semi_axes),
            )
        })
        .collect();
    let same = Waypoints::new(keys, Interpolation::Cubic).unwrap();
    for t in [0.0, 0.3, 1.7, 4.4, 9.0] {
        assert_eq!(w.obstacles[0].obstacle.at(t), same.state(t), "t = {t}");
    }
    // Errors name the CSV file, the line and the column.
    let bad = text.replace("\n0.8,", "\n0.4,");
    std::fs::write(dir.join("tracks/ped.csv"), bad).unwrap();
    let err = load_world(&dir.join("w.json")).unwrap_err().to_string();
    assert!(
        err.contains("obstacles[0].motion.file")
            && err.contains("ped.csv: line 4, column t")
            && err.contains("strictly increasing"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // A track given as text has no file to read.
    let err = parse_world("w.json", &world_with(obstacle))
        .unwrap_err()
        .to_string();
    assert!(err.contains("cannot be resolved"), "{err}");
}

#[test]
fn track_csv_errors_name_line_and_column() {
    let head = "t,x,y,heading,a,b\n";
    for (body, needle) in [
        (
            "0,0,0,0,0.3,0.2\n1,1,0,x,0.3,0.2\n",
            "line 3, column heading: `x` is not a number",
        ),
        ("0,0,0,0,0.3,0.2\n1,1,0,0,0.3\n", "line 3: 5 fields"),
        (
            "0,0,0,0,0.3,-0.2\n",
            "line 2, column b: semi-axis -0.2 is not positive",
        ),
        ("0,0,0,0,0.3,inf\n", "line 2, column b"),
        ("", "no rows"),
    ] {
        let err = parse_track("p.csv", &format!("{head}{body}"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("p.csv: ") && err.contains(needle), "{err}");
    }
    let err = parse_track("p.csv", "time,x,y\n").unwrap_err().to_string();
    assert!(
        err.contains("line 1")
            && err.contains("not a track file: the header does not match `t,x,y,heading,a,b`")
            && !err.contains("time,x,y"),
        "{err}"
    );
    // 3D.
    let t = parse_track(
        "p.csv",
        "t,x,y,z,rx,ry,rz,a,b,c\n0,1,2,3,0.1,0.2,0.3,1,1,1\n",
    )
    .unwrap();
    assert_eq!(
        (t.dimension, t.rows[0].rotation.clone()),
        (3, vec![0.1, 0.2, 0.3])
    );
}

#[test]
fn the_converter_reads_frame_id_x_y_and_heads_along_the_velocity() {
    // Pedestrian 3 walks +x, stands still, then walks -y (a right turn of π/2) and curls on
    // round past ±π (the heading is unwrapped); pedestrian 4 is interleaved.
    let mut text = String::from("# frame id x y\n");
    let mut path = Vec::new();
    for f in 0..10 {
        path.push((f as f64 * 0.1, 0.0));
    }
    for _ in 0..3 {
        path.push((0.9, 0.0));
    }
    for f in 1..6 {
        path.push((0.9, -0.1 * f as f64));
    }
    for f in 1..6 {
        path.push((0.9 - 0.1 * f as f64, -0.5));
    }
    for f in 1..6 {
        path.push((0.4, -0.5 + 0.1 * f as f64));
    }
    for (k, (x, y)) in path.iter().enumerate() {
        let frame = 100 + 10 * k;
        text.push_str(&format!("{frame}, 3, {x}, {y}\n{frame}\t4\t5.0\t5.0\n"));
    }
    let options = ConvertOptions {
        format: RecordingFormat::FrameIdXY,
        fps: 25.0,
        id: 3,
        semi_axes: [0.3, 0.2],
    };
    let rows = convert_pedestrians("obs.txt", &text, &options).unwrap();
    assert_eq!(rows.len(), path.len());
    assert_eq!(rows[0].t, 0.0);
    assert!((rows[1].t - 0.4).abs() < 1e-15);
    assert_eq!(rows[3].rotation[0], 0.0);
    // Standing still (rows 10 and 11): the heading of the last motion is kept.
    assert_eq!(rows[11].rotation[0], rows[9].rotation[0]);
    assert!((rows[15].rotation[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // Walking -x after -y: heading -π, not +π; then +y: -3π/2 (unwrapped).
    assert!(
        (rows[21].rotation[0] + std::f64::consts::PI).abs() < 1e-12,
        "{}",
        rows[21].rotation[0]
    );
    assert!(
        (rows[26].rotation[0] + 1.5 * std::f64::consts::PI).abs() < 1e-12,
        "{}",
        rows[26].rotation[0]
    );
    for w in rows.windows(2) {
        assert!((w[1].rotation[0] - w[0].rotation[0]).abs() < 3.2, "jump");
    }
    assert!(rows.iter().all(|r| r.semi_axes == [0.3, 0.2]));
    // The result is a valid track file.
    assert_eq!(
        parse_track("t.csv", &write_track(&rows)).unwrap().rows,
        rows
    );
    // Errors: a bad number names its line and column; an absent pedestrian is an error.
    let err = convert_pedestrians("obs.txt", "1 3 0.0 zz\n", &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 1, column 4 (y)"), "{err}");
    let err = convert_pedestrians("obs.txt", "1 4 0 0\n", &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no rows of pedestrian 3"), "{err}");
}

#[test]
fn a_3d_waypoints_world_takes_rotation_vectors() {
    let world = |rotation: &str| {
        format!(
            r#"{{"name": "m3", "time": {{"duration": 4}}, "agent": {{"position": [-3, 0, 0]}},
            "goal": [3, 0, 0], "obstacles": [{{"name": "e", "motion": {{"model": "waypoints",
            "keyframes": [{{"t": 0, "center": [0, 0, 0], "rotation": {rotation}, "semi_axes": [1, 0.5, 0.3]}},
                          {{"t": 2, "center": [0, 1, 0], "rotation": [0, 0, 1.5], "semi_axes": [1, 0.5, 0.3]}}]}}}}]}}"#
        )
    };
    let AnyWorld::Three(w) = parse_world("w3.json", &world("[0.3, 0, 0]"))
        .unwrap()
        .into_typed()
        .unwrap()
    else {
        panic!()
    };
    let st = w.obstacles[0].obstacle.at(2.0);
    assert!((st.rotation - rotation_of_vector::<3>(&Vector3::new(0.0, 0.0, 1.5))).norm() < 1e-15);
    let err = parse_world("w3.json", &world("0.3")).unwrap_err();
    assert_eq!(
        err.path(),
        "obstacles[0].motion.keyframes[0].rotation",
        "{err}"
    );
    assert!(err.to_string().contains("rotation vector"), "{err}");
}

#[test]
fn track_convert_writes_a_track_and_refuses_bad_input_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("cavf-motion-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("obs.txt");
    let text: String = (0..20)
        .map(|k| format!("{} 3 {} 0.5\n{} 4 0 0\n", 10 * k, 0.1 * k as f64, 10 * k))
        .collect();
    std::fs::write(&input, text).unwrap();
    let out = dir.join("ped.csv");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args(args)
            .output()
            .unwrap()
    };
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let ok = run(&[
        "track",
        "convert",
        i,
        "--format",
        "frame-id-x-y",
        "--fps",
        "25",
        "--id",
        "3",
        "--semi-axes",
        "0.3,0.2",
        "-o",
        o,
    ]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let track = parse_track("ped.csv", &std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(track.rows.len(), 20);
    assert!((track.rows[19].t - 190.0 / 25.0).abs() < 1e-12);
    assert!(track.rows.iter().all(|r| r.rotation[0] == 0.0));
    let missing = dir.join("none.csv");
    let bad = run(&[
        "track",
        "convert",
        i,
        "--format",
        "frame-id-x-y",
        "--fps",
        "0",
        "--id",
        "3",
        "--semi-axes",
        "0.3,0.2",
        "-o",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("frame rate"));
    assert!(!missing.exists(), "no output on bad input");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// The "accelerating obstacles" campaign family.

use cavf::campaign::generate;
use cavf::campaign::spec::parse_spec;
use cavf::world::overlap::states_overlap;

/// Checks the generated worlds of `spec_text`: each validates, every obstacle oscillates, the
/// same seed gives the same world, and at sampled times no two obstacles overlap and the start
/// and goal stay clear (the enlarged bounding spheres hold).
fn check_family<const D: usize>(spec_text: &str, seeds: std::ops::Range<u64>) {
    let spec = parse_spec("acc.json", spec_text).unwrap();
    for seed in seeds {
        let file = generate(&spec, seed).unwrap();
        assert_eq!(file, generate(&spec, seed).unwrap(), "seed {seed}");
        assert_eq!(parse_world("again", &file.to_json()).unwrap(), file);
        let typed = file.validate("gen").unwrap();
        let w: cavf::world::World<D> = match typed {
            AnyWorld::Two(w) if D == 2 => same_type(w),
            AnyWorld::Three(w) if D == 3 => same_type(w),
            _ => panic!("dimension"),
        };
        assert!(
            w.obstacles
                .iter()
                .all(|o| o.obstacle.motion.kind() == "oscillation")
        );
        let n = 200;
        for j in 0..=n {
            let t = w.time.duration * j as f64 / n as f64;
            let states: Vec<_> = w.obstacles.iter().map(|o| o.obstacle.at(t)).collect();
            for (a, sa) in states.iter().enumerate() {
                for sb in &states[a + 1..] {
                    assert!(
                        !states_overlap(sa, sb),
                        "seed {seed}: obstacles overlap at t = {t}"
                    );
                }
                for p in [w.agent.position, w.goal] {
                    let c = sa.project(&p).signed_distance - w.agent.radius;
                    assert!(c > 0.0, "seed {seed}: start or goal inside at t = {t}");
                }
            }
        }
    }
}

/// The identity between two spellings of one `World<D>` type (the match above fixes `D`).
fn same_type<A: 'static + Clone, B: 'static + Clone>(a: A) -> B {
    (&a as &dyn std::any::Any)
        .downcast_ref::<B>()
        .unwrap()
        .clone()
}

#[test]
fn accelerating_campaign_worlds_oscillate_and_keep_the_assumptions() {
    let osc = r#""oscillation": {"frequency": [0.1, 1.0], "amplitude": [0.0, 0.15], "angular_amplitude": [0.0, 1.5], "breathing": [0.0, 0.5]}"#;
    check_family::<2>(&format!(r#"{{"obstacles": {{{osc}}}}}"#), 0..20);
    let osc3 = r#""oscillation": {"frequency": [0.05, 0.5], "amplitude": [0.0, 2.0], "angular_amplitude": [0.0, 1.5], "breathing": [0.0, 0.5]}"#;
    check_family::<3>(
        &format!(r#"{{"dimension": 3, "obstacles": {{{osc3}}}}}"#),
        0..8,
    );
    // The shipped spec files parse.
    for f in [
        "accelerating_2d",
        "accelerating_3d",
        "accelerating_dhdt_2d",
        "accelerating_dhdt_3d",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("specs/{f}.json"));
        let spec = cavf::campaign::spec::load_spec(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(spec.obstacles.oscillation.is_some(), "{f}");
    }
    // Without the option the default spec prints without it.
    let default = parse_spec("d.json", "{}").unwrap();
    assert!(!default.to_json().contains("oscillation"));
    // Bad knobs name their path.
    let err = parse_spec(
        "bad.json",
        r#"{"obstacles": {"oscillation": {"frequency": [0.1, 1.0], "breathing": [0.0, 1.2]}}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("obstacles.oscillation.breathing") && err.contains("[0, 1)"),
        "{err}"
    );
    let err = parse_spec(
        "bad.json",
        r#"{"obstacles": {"oscillation": {"amplitude": [0.1, 1.0]}}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("frequency"), "{err}");
}
