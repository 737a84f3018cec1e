//! Conservative separation tests with bounding spheres of linearly moving, linearly growing
//! obstacles, exact over a time interval.
//!
//! An obstacle with center `c0 + v t` and semi-axes `s0 + ṡ t` lies, at every `t ≥ 0`, inside
//! the ball of center `c0 + v t` and radius `R(t) = max_k s0_k + (max_k ṡ_k)·t`: each semi-axis
//! `s0_k + ṡ_k t ≤ max s0 + max ṡ · t`, and an ellipse/ellipsoid lies in the ball of its
//! largest semi-axis whatever its orientation (so rotation needs no test at all).
//!
//! Two such balls (or a ball and a point) are apart by more than a margin `m` over `[0, T]`
//! iff `f(t) = ‖Δc + Δv t‖² − (S + σ t)² > 0` on `[0, T]`, with `S = R_a(0) + R_b(0) + m`
//! and `σ` the sum of the radius rates, as long as `S + σ t > 0` there. `f` is a quadratic
//! `a t² + b t + c`; its minimum over `[0, T]` is at an end or at the vertex `−b / 2a` (when
//! `a > 0`), evaluated exactly (IEEE basic operations only, so the decision is portable).

/// A ball whose center and radius move linearly: `center + velocity·t`, `radius + rate·t`.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingBall {
    /// Center at t = 0.
    pub center: Vec<f64>,
    /// Velocity of the center.
    pub velocity: Vec<f64>,
    /// Radius at t = 0 (≥ 0).
    pub radius: f64,
    /// Rate of the radius.
    pub rate: f64,
}

impl MovingBall {
    /// The bounding ball of an obstacle: radius `max s0`, rate `max ṡ`.
    pub fn of_obstacle(
        center: &[f64],
        velocity: &[f64],
        semi_axes: &[f64],
        semi_axes_rate: &[f64],
    ) -> Self {
        let max = |x: &[f64]| x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self {
            center: center.to_vec(),
            velocity: velocity.to_vec(),
            radius: max(semi_axes),
            rate: max(semi_axes_rate),
        }
    }

    /// A fixed point with a radius (the agent's ball at the start or goal).
    pub fn point(p: &[f64], radius: f64) -> Self {
        Self {
            center: p.to_vec(),
            velocity: vec![0.0; p.len()],
            radius,
            rate: 0.0,
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Whether the two balls stay more than `margin` apart (gap between their surfaces) at every
/// time of `[0, t_end]`. Conservative by construction; exact up to rounding of `f`'s minimum.
/// Returns `false` when the radius sum is not positive somewhere on the interval (the
/// precondition of the test) or a number is not finite.
pub fn separated(a: &MovingBall, b: &MovingBall, margin: f64, t_end: f64) -> bool {
    let dc: Vec<f64> = a.center.iter().zip(&b.center).map(|(x, y)| x - y).collect();
    let dv: Vec<f64> = a
        .velocity
        .iter()
        .zip(&b.velocity)
        .map(|(x, y)| x - y)
        .collect();
    let s = a.radius + b.radius + margin;
    let sigma = a.rate + b.rate;
    if !(s > 0.0 && s + sigma * t_end > 0.0) {
        return false;
    }
    let qa = dot(&dv, &dv) - sigma * sigma;
    let qb = 2.0 * (dot(&dc, &dv) - s * sigma);
    let qc = dot(&dc, &dc) - s * s;
    let f_end = (qa * t_end + qb) * t_end + qc;
    let mut min = qc.min(f_end);
    if qa > 0.0 {
        let vertex = -qb / (2.0 * qa);
        if vertex > 0.0 && vertex < t_end {
            let f_vertex = (qa * vertex + qb) * vertex + qc;
            min = min.min(f_vertex);
        }
    }
    min > 0.0
}

/// Whether the ball stays inside the box `[min + margin, max − margin]` on every axis over
/// `[0, t_end]` (linear bounds: checked at both ends).
pub fn inside_box(ball: &MovingBall, min: &[f64], max: &[f64], margin: f64, t_end: f64) -> bool {
    (0..ball.center.len()).all(|k| {
        [0.0, t_end].iter().all(|&t| {
            let c = ball.center[k] + ball.velocity[k] * t;
            let r = ball.radius + ball.rate * t;
            c - r >= min[k] + margin && c + r <= max[k] - margin
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: sample the gap densely.
    fn sampled_gap(a: &MovingBall, b: &MovingBall, t_end: f64) -> f64 {
        (0..=20_000)
            .map(|k| {
                let t = t_end * k as f64 / 20_000.0;
                let d: f64 = (0..a.center.len())
                    .map(|i| {
                        let x = a.center[i] + a.velocity[i] * t - b.center[i] - b.velocity[i] * t;
                        x * x
                    })
                    .sum::<f64>()
                    .sqrt();
                d - (a.radius + a.rate * t) - (b.radius + b.rate * t)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn agrees_with_dense_sampling() {
        let mut rng = super::super::rng::Rng::from_seed(5);
        let mut both = [0usize; 2];
        for _ in 0..3000 {
            let ball = |rng: &mut super::super::rng::Rng| MovingBall {
                center: vec![rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
                velocity: vec![rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)],
                radius: rng.uniform(0.05, 0.3),
                rate: rng.uniform(-0.004, 0.02),
            };
            let (a, b) = (ball(&mut rng), ball(&mut rng));
            let gap = sampled_gap(&a, &b, 10.0);
            let sep = separated(&a, &b, 0.01, 10.0);
            // Sampling can only miss a dip, never invent one.
            if sep {
                assert!(gap > 0.01 - 1e-12, "separated but sampled gap {gap}");
            } else if gap > 0.01 + 1e-6 {
                panic!("not separated but sampled gap {gap}");
            }
            both[sep as usize] += 1;
        }
        assert!(both[0] > 100 && both[1] > 100, "{both:?}");
    }

    #[test]
    fn a_crossing_in_the_middle_of_the_interval_is_found() {
        // Ends far apart, the centers meet at t = 5.
        let a = MovingBall {
            center: vec![-5.0, 0.0],
            velocity: vec![1.0, 0.0],
            radius: 0.1,
            rate: 0.0,
        };
        let b = MovingBall::point(&[0.0, 0.0], 0.0);
        assert!(!separated(&a, &b, 0.0, 10.0));
        assert!(separated(&a, &b, 0.0, 4.0));
    }
}
