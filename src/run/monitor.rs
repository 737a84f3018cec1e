//! The per-step oracle: with parry's GJK only, the signed clearance of the agent to every
//! obstacle and wall at each sample (the `clearance` column), penetrations at the samples, the
//! agent inside the bounds, the analytic closest point against GJK's certified interval, and
//! agreement with Rapier's intersection events; and, between samples, the continuous-time
//! certificate ([`crate::oracle::certificate`]) of every step interval, which decides the
//! verdict.

use nalgebra::SVector;

use crate::geometry::{Obstacle, ObstacleState};
use crate::oracle::certificate::{AgentPath, CertificateFindings, Certifier};
use crate::oracle::{Clearance, Oracle};
use crate::world::Bounds;

/// Rounding allowance of the analytic distance in the cross-check, relative to
/// `max(1, |d|)` (the analytic routine is exact to ~1e-15; tests/geometry.rs).
const ANALYTIC_SLACK: f64 = 1e-12;

/// What the oracle saw over a run.
#[derive(Clone, Debug, Default)]
pub struct Findings {
    /// Smallest signed clearance (negative: penetration) over all steps, and its obstacle.
    pub min_clearance: Option<(f64, usize)>,
    /// Steps on which the agent penetrated an obstacle or wall.
    pub penetration_steps: u64,
    /// Largest penetration depth seen (0 if none).
    pub max_penetration_depth: f64,
    /// First penetration: time, step, obstacle index, depth at that step.
    pub first_penetration: Option<(f64, u64, usize, f64)>,
    /// The continuous-time certificate of every step interval.
    pub certificate: CertificateFindings,
    /// Steps on which the agent's ball was not inside the bounds.
    pub left_bounds_steps: u64,
    /// Largest `|d_analytic − d_GJK|` over separated agent–obstacle pairs.
    pub closest_point_max_discrepancy: Option<f64>,
    /// Largest width of GJK's certified interval `[lower, upper]` seen (the oracle's own
    /// accuracy), the tolerance of the cross-check.
    pub closest_point_tolerance: f64,
    /// Pairs where the analytic distance left GJK's certified interval (plus rounding).
    pub crosscheck_violations: u64,
    /// Steps on which the physics engine reported an intersection.
    pub engine_intersection_steps: u64,
    /// Steps on which the engine's intersection flag and the oracle's verdict differ.
    pub engine_disagreement_steps: u64,
    /// Oracle queries that returned an error (counted, never fatal).
    pub oracle_errors: u64,
    /// Smallest clearance to a human ([`crate::sim::social::is_human`]) over the samples
    /// (the analytic closest point), m; `None` without humans.
    pub min_human_clearance: Option<f64>,
    /// Samples observed.
    pub samples: u64,
    /// Samples at which the clearance to some human was below
    /// [`DISCOMFORT_DISTANCE`](crate::sim::social::DISCOMFORT_DISTANCE).
    pub discomfort_samples: u64,
}

/// The oracle watching one run.
pub struct Monitor<const D: usize> {
    obstacles: Vec<(String, Obstacle<D>)>,
    radius: f64,
    bounds: Option<Bounds<D>>,
    /// Current snapshots (refreshed at each observed time).
    states: Vec<ObstacleState<D>>,
    /// The snapshots of the previous observed time.
    prev_states: Vec<ObstacleState<D>>,
    /// The certificate of the step intervals.
    pub(crate) certifier: Certifier<D>,
    /// The agent's path over the step since the last observed time, certified at the next one.
    pending_path: Option<AgentPath<D>>,
    /// Whether a first time was observed.
    started: bool,
    /// Bounding-ball lower bounds of the clearances at the current time (reused buffer).
    bound: Vec<f64>,
    /// Obstacle indices in increasing order of `bound` (reused buffer).
    order: Vec<usize>,
    /// Clearances at the last observed time, per obstacle.
    last: Vec<f64>,
    /// The indices of the obstacles that are humans.
    humans: Vec<usize>,
    /// What was found so far.
    pub findings: Findings,
}

impl<const D: usize> Monitor<D>
where
    ObstacleState<D>: Oracle<D>,
{
    /// A monitor of the ball of radius `radius` among `obstacles`, inside `bounds` if any.
    pub fn new(
        obstacles: Vec<(String, Obstacle<D>)>,
        radius: f64,
        bounds: Option<Bounds<D>>,
    ) -> Self {
        let n = obstacles.len();
        let certifier = Certifier::new(&obstacles, radius, bounds.map(|b| (b.min, b.max)));
        let humans = (0..n)
            .filter(|&i| crate::sim::social::is_human(&obstacles[i].0))
            .collect();
        Self {
            obstacles,
            radius,
            bounds,
            states: Vec::with_capacity(n),
            prev_states: Vec::with_capacity(n),
            certifier,
            pending_path: None,
            started: false,
            bound: Vec::with_capacity(n),
            order: Vec::with_capacity(n),
            last: vec![f64::INFINITY; n],
            humans,
            findings: Findings::default(),
        }
    }

    /// The watched obstacles and their names.
    pub fn obstacles(&self) -> &[(String, Obstacle<D>)] {
        &self.obstacles
    }

    /// Checks the agent at `p` at time `t` (step `k`); returns the smallest signed clearance
    /// (`+∞` without obstacles), the `clearance` column of `trajectory.csv`.
    pub fn observe(
        &mut self,
        k: u64,
        t: f64,
        p: &SVector<f64, D>,
        engine_intersection: Option<bool>,
    ) -> f64 {
        std::mem::swap(&mut self.states, &mut self.prev_states);
        self.states.clear();
        self.states
            .extend(self.obstacles.iter().map(|(_, o)| o.at(t)));
        if let Some(path) = self.pending_path.take() {
            self.certifier
                .step(&self.obstacles, &self.prev_states, &self.states, &path);
        } else if !self.started {
            self.certifier.start(&self.obstacles, &self.states, t, p);
        }
        self.started = true;
        // Broad phase: the bounding ball B(c, s_max) ⊇ E gives the certified lower bound
        // ‖P − c‖ − s_max − r of each clearance. GJK runs in increasing order of that bound and
        // stops as soon as the bound exceeds the smallest clearance found: the other obstacles
        // can neither be the nearest nor be penetrated deeper, and their bound stands in for
        // their clearance (a lower bound).
        self.bound.clear();
        // An absent obstacle (docs/recordings.md, "Absence") is infinitely far.
        self.bound
            .extend(self.states.iter().zip(&self.obstacles).map(|(st, (_, o))| {
                if o.present(t) {
                    (p - st.center).norm() - st.semi_axes.max() - self.radius
                } else {
                    f64::INFINITY
                }
            }));
        self.order.clear();
        self.order.extend(0..self.states.len());
        let bound = &self.bound;
        self.order
            .sort_unstable_by(|&a, &b| bound[a].total_cmp(&bound[b]).then(a.cmp(&b)));
        let f = &mut self.findings;
        let mut min = f64::INFINITY;
        let mut penetrating = false;
        let mut deepest: Option<(usize, f64)> = None;
        for &i in &self.order {
            let st = &self.states[i];
            if self.bound[i] > min || self.bound[i] == f64::INFINITY {
                self.last[i] = self.bound[i];
                continue;
            }
            let c = match st.oracle_clearance(p, self.radius) {
                Ok(c) => c,
                Err(_) => {
                    f.oracle_errors += 1;
                    self.last[i] = f64::NEG_INFINITY;
                    continue;
                }
            };
            let signed = c.signed();
            self.last[i] = signed;
            if signed < min {
                min = signed;
                if f.min_clearance.is_none_or(|(m, _)| signed < m) {
                    f.min_clearance = Some((signed, i));
                }
            }
            match c {
                Clearance::Penetrating(_) => {
                    penetrating = true;
                    let depth = -signed;
                    if deepest.is_none_or(|(_, d)| depth > d) {
                        deepest = Some((i, depth));
                    }
                }
                Clearance::Separated(s) | Clearance::Touching(s) => {
                    let analytic = st.project(p).signed_distance - self.radius;
                    let discrepancy = (analytic - s.distance).abs();
                    f.closest_point_max_discrepancy = Some(
                        f.closest_point_max_discrepancy
                            .map_or(discrepancy, |m| m.max(discrepancy)),
                    );
                    f.closest_point_tolerance =
                        f.closest_point_tolerance.max(s.upper_bound - s.lower_bound);
                    let slack = ANALYTIC_SLACK * analytic.abs().max(1.0);
                    if analytic < s.lower_bound - slack || analytic > s.upper_bound + slack {
                        f.crosscheck_violations += 1;
                    }
                }
            }
        }
        if let Some((i, depth)) = deepest {
            f.penetration_steps += 1;
            f.max_penetration_depth = f.max_penetration_depth.max(depth);
            if f.first_penetration.is_none() {
                f.first_penetration = Some((t, k, i, depth));
            }
        }
        if let Some(b) = &self.bounds {
            let inside =
                (0..D).all(|j| b.min[j] + self.radius <= p[j] && p[j] <= b.max[j] - self.radius);
            if !inside {
                f.left_bounds_steps += 1;
            }
        }
        if let Some(hit) = engine_intersection {
            if hit {
                f.engine_intersection_steps += 1;
            }
            if hit != penetrating {
                f.engine_disagreement_steps += 1;
            }
        }
        self.observe_humans(p);
        min
    }

    /// The clearance to the humans at the current sample: the analytic closest point of every
    /// human whose bounding-ball lower bound is below `max(discomfort distance, smallest human
    /// clearance so far)` (a human beyond it can change neither the minimum nor the discomfort
    /// count; at the first sample every human is measured).
    fn observe_humans(&mut self, p: &SVector<f64, D>) {
        let f = &mut self.findings;
        f.samples += 1;
        if self.humans.is_empty() {
            return;
        }
        let limit = crate::sim::social::DISCOMFORT_DISTANCE;
        let reach = limit.max(f.min_human_clearance.unwrap_or(f64::INFINITY));
        let mut nearest = f64::INFINITY;
        for &i in &self.humans {
            if self.bound[i] >= reach {
                continue;
            }
            nearest = nearest.min(self.states[i].project(p).signed_distance - self.radius);
        }
        if nearest < f.min_human_clearance.unwrap_or(f64::INFINITY) {
            f.min_human_clearance = Some(nearest);
        }
        if nearest < limit {
            f.discomfort_samples += 1;
        }
    }

    /// Records the agent's path over the step just taken, from the last observed time; the
    /// next [`Monitor::observe`] certifies that interval for every obstacle and wall.
    pub fn observe_step(&mut self, path: AgentPath<D>) {
        self.pending_path = Some(path);
    }

    /// Ends the run: certifies the last instant when no step was taken, and returns the
    /// findings.
    pub fn finish(&mut self, t: f64) -> Findings {
        if self.certifier.findings.intervals == 0 {
            self.certifier.finish_without_steps(t);
        }
        let mut f = self.findings.clone();
        f.certificate = self.certifier.findings.clone();
        f
    }

    /// The obstacle nearest to the agent at the last observed time.
    pub fn nearest(&self) -> Option<usize> {
        (0..self.last.len()).min_by(|&a, &b| self.last[a].total_cmp(&self.last[b]))
    }

    /// The name of obstacle `i`.
    pub fn name(&self, i: usize) -> &str {
        &self.obstacles[i].0
    }
}
