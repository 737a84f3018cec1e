//! The search space of a campaign spec: a point `z ∈ [0, 1]^d` → one world, or an explicit
//! infeasibility.
//!
//! The point is cut into fixed segments, each read by a [`Cursor`] through the seeded
//! generator's own draw functions
//! ([`crate::campaign::generate`](mod@crate::campaign::generate)), in the generator's order:
//!
//! 1. the agent: the number of obstacles, the agent's radius, its input bound (when the spec
//!    bounds it);
//! 2. `K` **candidate** segments for the start and the goal (and, placement `opposite_sides`,
//!    the axis and the side);
//! 3. `obstacles.count[1]` obstacles, each with `K` candidate segments of equal length: the
//!    shape, growth, velocity, orientation, angular velocity and center of one obstacle, then its
//!    oscillation or its keyframes (room for `waypoints.keyframes[1]` of them; a world with fewer
//!    leaves the rest unused). Obstacle `i` of the world reads the candidates of obstacle `i`;
//!    the obstacles past the drawn count are unused;
//! 4. the crowd (its density and its seed), when the spec has one;
//! 5. the perception noise's seed (added to the spec's, as a world's seed is), when the spec
//!    has a perception model.
//!
//! **Candidates.** The seeded generator redraws an element that breaks one of its assumptions
//! (up to `max_attempts` draws). A point does the same, deterministically: each element (the
//! start and goal; each obstacle) has `K` candidate segments in `z` ([`DEFAULT_SLOTS`]) and
//! after them further candidates made from the last one by a fixed irrational shift,
//! `u_j = frac(u + j·α)` coordinate by coordinate, with `α_i = frac(√p_i)` (`p_i` the `i`-th
//! prime: the square roots of distinct primes are linearly independent over the rationals, so
//! the shifts of any `u` are equidistributed in the cube, Weyl's theorem), up to the spec's
//! `max_attempts` candidates in all. The start and goal are the first candidate that is
//! `min_distance` apart; obstacle `i` is the first candidate that satisfies the assumptions
//! with respect to the start, the goal and the obstacles already placed. Each shifted
//! coordinate is uniform when `u` is, so every candidate is drawn from the generator's
//! distribution; but the candidates of one point are not independent (they are shifts of one
//! another), and a point does not restart a world whose obstacle finds no place, so the
//! distribution of the worlds of uniform points is close to, but not exactly, the seeded
//! generator's.
//!
//! The map is deterministic and piecewise continuous: it is continuous in `z` wherever the
//! chosen candidates do not change and no shifted coordinate wraps around 1; where a
//! candidate becomes infeasible (or an earlier one feasible) the world jumps to another
//! candidate. [`SpecSpace::with_candidates`] sets `K` and the number of candidates (with both
//! 1, a point has one draw per element and most points of a crowded spec are infeasible).
//!
//! A point none of whose candidates fits an element is infeasible, never repaired: its
//! violations are measured ([`crate::search::feasibility`]) on the candidate closest to
//! feasibility (that candidate is then placed, so that the next elements are measured against
//! it), and the point's distance to feasibility is the sum over elements. A world whose crowd
//! cannot be placed, or that fails the world file's validation, has no measure: it gets the
//! distance [`UNMEASURED`].
//!
//! [`SpecSpace::layout`] names every slot (what `cavf campaign SPEC --print-space` prints).

use crate::campaign::generate::{
    Drawn, assemble, draw_agent, draw_motion, draw_obstacle, draw_start_goal,
};
use crate::campaign::spec::CampaignSpec;
use crate::campaign::sphere::MovingBall;
use crate::campaign::uniforms::Uniforms;
use crate::world::{ObstacleSpec, WorldFile};

use super::feasibility::{Infeasibility, Violation, outside, overlap, violation};
use super::point_source::{Cursor, RecordedSlot, Recorder};
use super::space::{Point, Slot, SpaceError, check_point};

/// The distance to feasibility of a violation that cannot be measured, m.
pub const UNMEASURED: f64 = 1.0;

/// Candidate segments per element (start and goal; each obstacle) in `z`.
pub const DEFAULT_SLOTS: usize = 1;

/// The `i`-th coordinate's shift `α_i = frac(√p_i)`, `p_i` the `i`-th prime (`i` from 0).
fn shifts(n: usize) -> Vec<f64> {
    let mut primes: Vec<u64> = Vec::with_capacity(n);
    let mut k = 2u64;
    while primes.len() < n {
        if primes
            .iter()
            .take_while(|p| *p * *p <= k)
            .all(|p| !k.is_multiple_of(*p))
        {
            primes.push(k);
        }
        k += 1;
    }
    primes
        .iter()
        .map(|&p| {
            let r = (p as f64).sqrt();
            r - r.floor()
        })
        .collect()
}

/// The candidates of one element: its `slots` segments of `part`, then shifts of the last
/// one, `attempts` in all.
struct Candidates<'a> {
    part: &'a [f64],
    per: usize,
    slots: usize,
    attempts: usize,
    alpha: &'a [f64],
    next: usize,
    buffer: Vec<f64>,
}

impl<'a> Candidates<'a> {
    fn new(part: &'a [f64], per: usize, slots: usize, attempts: usize, alpha: &'a [f64]) -> Self {
        Self {
            part,
            per,
            slots,
            attempts: attempts.max(slots),
            alpha,
            next: 0,
            buffer: vec![0.0; per],
        }
    }

    /// The next candidate segment, or `None` after the last.
    fn next_segment(&mut self) -> Option<&[f64]> {
        let k = self.next;
        if k >= self.attempts {
            return None;
        }
        self.next += 1;
        if k < self.slots {
            return Some(&self.part[k * self.per..(k + 1) * self.per]);
        }
        let last = &self.part[(self.slots - 1) * self.per..self.slots * self.per];
        let j = (k + 1 - self.slots) as f64;
        for ((b, u), a) in self.buffer.iter_mut().zip(last).zip(self.alpha) {
            let x = u + j * a;
            *b = x - x.floor();
        }
        Some(&self.buffer)
    }
}

/// The search space of one spec.
#[derive(Clone, Debug)]
pub struct SpecSpace {
    spec: CampaignSpec,
    candidates: usize,
    attempts: usize,
    alpha: Vec<f64>,
    agent: Vec<RecordedSlot>,
    start_goal: Vec<RecordedSlot>,
    obstacle: Vec<RecordedSlot>,
    crowd: Vec<RecordedSlot>,
    perception: Vec<RecordedSlot>,
}

/// An obstacle placed from its candidates, and what it violates (empty when one fits).
struct Placed {
    obstacle: ObstacleSpec,
    ball: MovingBall,
    violations: Vec<Violation>,
}

impl SpecSpace {
    /// The space of `spec` with [`DEFAULT_SLOTS`] candidate segments per element and the
    /// spec's `max_attempts` candidates in all (checked with [`CampaignSpec::check`]; errors
    /// name `file`).
    pub fn new(spec: CampaignSpec, file: &str) -> Result<Self, crate::campaign::CampaignError> {
        let attempts = spec.max_attempts as usize;
        Self::with_candidates(spec, file, DEFAULT_SLOTS, attempts)
    }

    /// The space of `spec` with `slots` (at least 1) candidate segments per element in `z` and
    /// `attempts` (at least `slots`) candidates per element in all.
    pub fn with_candidates(
        spec: CampaignSpec,
        file: &str,
        slots: usize,
        attempts: usize,
    ) -> Result<Self, crate::campaign::CampaignError> {
        spec.check(file)?;
        if spec.crowdnav.is_some() {
            // The CrowdNav scene replaces the generator: its humans are placed by rejection from
            // the world's seed, a family the slots below do not describe.
            return Err(crate::campaign::CampaignError::Spec {
                file: file.to_string(),
                path: "crowdnav".into(),
                message: "the search space does not cover the CrowdNav scene (it would search \
                          the obstacle generator's worlds instead); run this spec with \
                          `cavf campaign`, or search a spec without `crowdnav`"
                    .into(),
            });
        }
        let mut agent = Recorder::default();
        draw_agent(&spec, &mut agent);
        let mut start_goal = Recorder::default();
        draw_start_goal(&spec, &mut start_goal);
        let mut obstacle = Recorder::default();
        if let Some((candidate, _)) = draw_obstacle(&spec, &mut obstacle) {
            draw_motion(&spec, &mut obstacle, candidate);
        }
        let mut crowd = Recorder::default();
        if let Some(k) = &spec.crowd {
            k.draw(&spec, &mut crowd);
        }
        let mut perception = Recorder::default();
        if spec.perception.is_some() {
            perception.seed("perception.seed");
        }
        let slots = slots.max(1);
        let alpha = shifts(start_goal.slots.len().max(obstacle.slots.len()));
        Ok(Self {
            spec,
            candidates: slots,
            attempts: attempts.max(slots),
            alpha,
            agent: agent.slots,
            start_goal: start_goal.slots,
            obstacle: obstacle.slots,
            crowd: crowd.slots,
            perception: perception.slots,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &CampaignSpec {
        &self.spec
    }

    /// Candidate segments per element in `z`, and candidates per element in all.
    pub fn candidates(&self) -> (usize, usize) {
        (self.candidates, self.attempts)
    }

    fn max_count(&self) -> usize {
        self.spec.obstacles.count[1]
    }

    /// The dimension `d` of the space.
    pub fn dimension(&self) -> usize {
        self.agent.len()
            + self.candidates * (self.start_goal.len() + self.max_count() * self.obstacle.len())
            + self.crowd.len()
            + self.perception.len()
    }

    /// The slots: index, name and map, in order.
    pub fn layout(&self) -> Vec<Slot> {
        let mut slots = Vec::with_capacity(self.dimension());
        let mut add = |prefix: &str, recorded: &[RecordedSlot]| {
            for (name, map) in names(recorded) {
                slots.push(Slot {
                    index: slots.len(),
                    name: format!("{prefix}{name}"),
                    map,
                });
            }
        };
        // With one segment per element the names are the quantities' (`obstacles[2].speed`);
        // with more, each segment is a candidate (`obstacles[2].candidate[1].speed`).
        let k_of = |k: usize| {
            if self.candidates > 1 {
                format!("candidate[{k}].")
            } else {
                String::new()
            }
        };
        add("", &self.agent);
        for k in 0..self.candidates {
            let prefix = if self.candidates > 1 {
                format!("start_goal.{}", k_of(k))
            } else {
                String::new()
            };
            add(&prefix, &self.start_goal);
        }
        for i in 0..self.max_count() {
            for k in 0..self.candidates {
                add(&format!("obstacles[{i}].{}", k_of(k)), &self.obstacle);
            }
        }
        add("", &self.crowd);
        add("", &self.perception);
        slots
    }

    /// An upper bound of the certified clearance of every feasible world with an obstacle:
    /// the diagonal of the box holding the region and the crowd's region (the start and every
    /// obstacle's center at t = 0 are inside it, and the clearance at t = 0 is below their
    /// distance), m.
    pub fn clearance_bound(&self) -> f64 {
        let r = &self.spec.region;
        let c = self
            .spec
            .crowd
            .as_ref()
            .and_then(|k| k.region.clone())
            .unwrap_or_else(|| r.clone());
        (0..self.spec.dimension)
            .map(|k| {
                let w = r.max[k].max(c.max[k]) - r.min[k].min(c.min[k]);
                w * w
            })
            .sum::<f64>()
            .sqrt()
    }

    /// The first of the start–goal candidates that are `min_distance` apart, or the farthest
    /// apart with its shortfall.
    fn start_goal(&self, part: &[f64]) -> (Vec<f64>, Vec<f64>, Option<Violation>) {
        let min = self.spec.start_goal.min_distance;
        let per = self.start_goal.len();
        let mut best: Option<(Vec<f64>, Vec<f64>, f64)> = None;
        let mut all = Candidates::new(part, per, self.candidates, self.attempts, &self.alpha);
        while let Some(segment) = all.next_segment() {
            let mut c = Cursor::new(segment);
            let (start, goal, dist2) = draw_start_goal(&self.spec, &mut c);
            if dist2 >= min * min {
                return (start, goal, None);
            }
            if best.as_ref().is_none_or(|b| dist2 > b.2) {
                best = Some((start, goal, dist2));
            }
        }
        let (start, goal, dist2) = best.expect("at least one candidate");
        let shortfall = if dist2 >= 0.0 {
            min - dist2.sqrt()
        } else {
            min
        };
        let v = violation(
            "start_goal",
            format!(
                "start and goal closer than min_distance (all {} candidates)",
                self.attempts
            ),
            shortfall,
        );
        (start, goal, Some(v))
    }

    /// The violations of one obstacle candidate against the start, the goal and the obstacles
    /// already placed.
    fn candidate_violations(
        &self,
        element: &str,
        own: f64,
        ball: &MovingBall,
        agent_balls: &[MovingBall; 2],
        placed: &[MovingBall],
    ) -> Vec<Violation> {
        let spec = &self.spec;
        let (duration, margin) = (spec.time.duration, spec.obstacles.margin);
        let mut violations = Vec::new();
        if own > 0.0 {
            violations.push(violation(
                element,
                "semi-axis ends below a tenth of its start, or no center keeps it inside the bounds",
                own,
            ));
        }
        if spec.bounds
            && let Some(m) = outside(ball, &spec.region.min, &spec.region.max, margin, duration)
        {
            violations.push(violation(element, "leaves the bounded region", m));
        }
        for (a, which) in agent_balls.iter().zip(["start", "goal"]) {
            if let Some(m) = overlap(ball, a, spec.start_goal.margin, duration) {
                violations.push(violation(
                    element,
                    format!("comes within start_goal.margin of the {which}"),
                    m,
                ));
            }
        }
        for (j, b) in placed.iter().enumerate() {
            if let Some(m) = overlap(ball, b, margin, duration) {
                violations.push(violation(
                    element,
                    format!("comes within obstacles.margin of obstacles[{j}]"),
                    m,
                ));
            }
        }
        violations
    }

    /// Obstacle `i` from its candidates `part`: the first that fits, or the one closest to
    /// feasibility with its violations.
    fn place(
        &self,
        i: usize,
        part: &[f64],
        agent_balls: &[MovingBall; 2],
        placed: &[MovingBall],
    ) -> Placed {
        let element = format!("obstacles[{i}]");
        let per = self.obstacle.len();
        let mut best: Option<(f64, Placed)> = None;
        let mut all = Candidates::new(part, per, self.candidates, self.attempts, &self.alpha);
        while let Some(segment) = all.next_segment() {
            let mut c = Cursor::new(segment);
            // A cursor never stops at a rejection, so an obstacle is always drawn.
            let (candidate, own) = draw_obstacle(&self.spec, &mut c).expect("a cursor draws");
            let (candidate, ball) = draw_motion(&self.spec, &mut c, candidate);
            let violations = self.candidate_violations(&element, own, &ball, agent_balls, placed);
            let distance: f64 = violations.iter().map(|v| v.metres).sum();
            let p = Placed {
                obstacle: ObstacleSpec {
                    name: format!("o{}", i + 1),
                    ..candidate
                },
                ball,
                violations,
            };
            if p.violations.is_empty() {
                return p;
            }
            if best.as_ref().is_none_or(|b| distance < b.0) {
                best = Some((distance, p));
            }
        }
        let mut p = best.expect("at least one candidate").1;
        let k = self.attempts;
        for v in &mut p.violations {
            v.what = format!("{} (the closest of {k} candidates)", v.what);
        }
        p
    }

    /// The world of `z`, or its infeasibility; an error when `z` is not a point of the space.
    pub fn world(&self, z: &[f64]) -> Result<Point, SpaceError> {
        check_point(z, self.dimension())?;
        let spec = &self.spec;
        let d = spec.dimension;
        let mut violations = Vec::new();

        let (agent_part, rest) = z.split_at(self.agent.len());
        let (count, radius, max_input) = draw_agent(spec, &mut Cursor::new(agent_part));
        let (sg_part, rest) = rest.split_at(self.candidates * self.start_goal.len());
        let (start, goal, sg) = self.start_goal(sg_part);
        violations.extend(sg);
        let agent_balls = [
            MovingBall::point(&start, radius),
            MovingBall::point(&goal, radius),
        ];

        let per = self.candidates * self.obstacle.len();
        let (obstacle_part, rest) = rest.split_at(per * self.max_count());
        let mut obstacles = Vec::with_capacity(count);
        let mut balls: Vec<MovingBall> = Vec::with_capacity(count);
        for i in 0..count {
            let p = self.place(
                i,
                &obstacle_part[i * per..(i + 1) * per],
                &agent_balls,
                &balls,
            );
            violations.extend(p.violations);
            obstacles.push(p.obstacle);
            balls.push(p.ball);
        }

        let (crowd_part, perception_part) = rest.split_at(self.crowd.len());
        let crowd = spec
            .crowd
            .as_ref()
            .map(|k| k.draw(spec, &mut Cursor::new(crowd_part)));
        let noise_seed = if spec.perception.is_some() {
            Cursor::new(perception_part).seed("perception.seed")
        } else {
            0
        };
        if !violations.is_empty() {
            return Ok(Point::Infeasible(Infeasibility::of(violations)));
        }
        let world = assemble(
            spec,
            Drawn {
                name: format!("point-{d}d"),
                description: format!(
                    "World of a point of the search space of a cavf campaign spec ({d}D, {count} obstacles)"
                ),
                start,
                goal,
                radius,
                max_input,
                obstacles,
                noise_seed,
                crowd,
            },
        );
        Ok(validated(world))
    }
}

/// `world` if it passes the world file's validation, else an unmeasured infeasibility naming
/// the rule (a crowd that cannot be placed, for instance).
pub(crate) fn validated(world: WorldFile) -> Point {
    match world.validate(&world.name) {
        Ok(_) => Point::Feasible(Box::new(world)),
        Err(e) => {
            let element = if e.path().starts_with("crowd") {
                "crowd"
            } else {
                "world"
            };
            Point::Infeasible(Infeasibility::of(vec![violation(
                element,
                e.to_string(),
                UNMEASURED,
            )]))
        }
    }
}

/// The slot names of a recorded segment: a label drawn more than once gets an index
/// (`growth_rate[1]`); the keyframe labels get the keyframe's number (`keyframes[2].reach`,
/// keyframe 0 being the obstacle's drawn pose).
fn names(recorded: &[RecordedSlot]) -> Vec<(String, String)> {
    let total = |label: &str| recorded.iter().filter(|s| s.label == label).count();
    let mut seen: Vec<(&str, usize)> = Vec::new();
    recorded
        .iter()
        .map(|s| {
            let k = match seen.iter_mut().find(|(l, _)| *l == s.label) {
                Some((_, n)) => {
                    *n += 1;
                    *n - 1
                }
                None => {
                    seen.push((&s.label, 1));
                    0
                }
            };
            let name = if let Some(rest) = s.label.strip_prefix("keyframe.") {
                format!("keyframes[{}].{rest}", k + 1)
            } else if total(&s.label) > 1 {
                format!("{}[{k}]", s.label)
            } else {
                s.label.clone()
            };
            (name, s.map.clone())
        })
        .collect()
}
