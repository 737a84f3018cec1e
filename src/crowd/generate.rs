//! Pedestrians drawn at random: uniformly in a region with the crate's portable generator
//! ([`Rng`]), kept when their bounding circle is clear, by a margin, of every other pedestrian
//! and of given discs (the agent's ball at its start and at its goal), so that the same seed
//! gives the same crowd on every machine. The region is already inset from the walls.

use nalgebra::{SVector, Vector2};

use crate::rng::Rng;

use super::Pedestrian;

/// Draws per pedestrian before the drawing is declared infeasible.
pub const ATTEMPTS: usize = 10_000;

/// How drawn pedestrians get their goals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goals {
    /// Half walk towards +x, half towards −x: to the region's far x edge at their own y, then
    /// back to where they started.
    OppositeX,
    /// The same along y.
    OppositeY,
    /// Two goals uniform in the region.
    Uniform,
}

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw<const D: usize> {
    /// How many pedestrians.
    pub count: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// The horizontal box the centres are drawn in, `(min, max)`.
    pub region: (Vector2<f64>, Vector2<f64>),
    /// The heights drawn in 3D, `(min, max)` (unused in 2D).
    pub heights: (f64, f64),
    /// Desired speeds, `(min, max)`, m/s.
    pub speed: (f64, f64),
    /// The goals.
    pub goals: Goals,
    /// Semi-axes of every drawn pedestrian.
    pub semi_axes: SVector<f64, D>,
    /// Gap kept between bounding circles, m.
    pub margin: f64,
    /// Discs (centre, radius) no centre may fall in.
    pub keep_clear: Vec<(Vector2<f64>, f64)>,
}

impl<const D: usize> Draw<D> {
    /// Appends `count` pedestrians to `out`, clear of those already there; `Err(n)` when only
    /// `n` could be placed within [`ATTEMPTS`] draws each.
    pub fn draw(&self, out: &mut Vec<Pedestrian<D>>) -> Result<(), usize> {
        let (a, b) = self.region;
        let (lo, hi) = self.speed;
        let radius = self.semi_axes[0].max(self.semi_axes[1]);
        let mut rng = Rng::from_seed(self.seed);
        for n in 0..self.count {
            let mut placed = false;
            for _ in 0..ATTEMPTS {
                let p = Vector2::new(rng.uniform(a.x, b.x), rng.uniform(a.y, b.y));
                let height = if D == 3 {
                    rng.uniform(self.heights.0, self.heights.1)
                } else {
                    0.0
                };
                let speed = rng.uniform(lo, hi);
                let forward = rng.coin();
                let goals = match self.goals {
                    Goals::OppositeX => {
                        let far = if forward { b.x } else { a.x };
                        vec![Vector2::new(far, p.y), p]
                    }
                    Goals::OppositeY => {
                        let far = if forward { b.y } else { a.y };
                        vec![Vector2::new(p.x, far), p]
                    }
                    Goals::Uniform => (0..2)
                        .map(|_| Vector2::new(rng.uniform(a.x, b.x), rng.uniform(a.y, b.y)))
                        .collect(),
                };
                if self.keep_clear.iter().any(|(q, r)| (p - q).norm() < *r) {
                    continue;
                }
                let other_radius = |o: &Pedestrian<D>| o.semi_axes[0].max(o.semi_axes[1]);
                if out
                    .iter()
                    .any(|o| (p - o.position).norm() < radius + other_radius(o) + self.margin)
                {
                    continue;
                }
                let to_goal = goals[0] - p;
                let velocity = if to_goal.norm() > 0.0 {
                    to_goal * (speed / to_goal.norm())
                } else {
                    Vector2::zeros()
                };
                out.push(Pedestrian {
                    position: p,
                    height,
                    velocity,
                    goals,
                    desired_speed: speed,
                    semi_axes: self.semi_axes,
                });
                placed = true;
                break;
            }
            if !placed {
                return Err(n);
            }
        }
        Ok(())
    }
}
