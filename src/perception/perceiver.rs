//! The perceiver: the [`Driver`] that measures the true obstacles and extends the tracks the
//! believed obstacles read (docs/perception.md, "Timing").
//!
//! At control tick `k` (time `t_k = k·dt`, before the controller is evaluated):
//!
//! 1. when `k ≥ 1` and `k` is a multiple of the period, every true obstacle whose surface is
//!    within the sensing range of the agent's center at `t_k` (signed distance from the center
//!    to the true surface ≤ range; an agent inside counts as within) is measured: measurement
//!    index `k / period` of that obstacle, with the noise of its own stream
//!    ([`GaussianStream`]); the measurement reaches the controller at tick
//!    `k + ⌈delay/dt⌉` ([`PerceptionParams::delay_steps`]);
//! 2. every measurement that reached the controller by tick `k` updates its obstacle's filter,
//!    in the order the measurements were taken;
//! 3. the estimate in use becomes the last one, predicted to any time of the step by the
//!    believed motion.
//!
//! The initial map (measurement index 0, see [`Estimate::initial`]) is in use from t = 0 for
//! every obstacle, whatever the range.

use std::collections::VecDeque;
use std::sync::{Arc, RwLock};

use super::PerceptionParams;
use super::belief::{BeliefTrack, BelievedMotion, Estimate, Measurement};
use super::noise::GaussianStream;
use crate::geometry::{GeometryError, Obstacle};
use crate::sim::Driver;
use crate::sim::ode::AgentState;

/// A measurement on its way to the controller.
#[derive(Clone, Copy, Debug)]
struct Pending<const D: usize> {
    /// The tick from which the controller uses it.
    arrival: u64,
    /// The obstacle.
    obstacle: usize,
    /// The measurement.
    z: Measurement<D>,
}

/// Measurements taken, used and skipped, for reports and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PerceptionCounts {
    /// Measurements taken (the obstacle was within range), initial map excluded.
    pub taken: u64,
    /// Measurements that reached the controller and updated a filter.
    pub used: u64,
    /// Scheduled measurements not taken because the obstacle was out of range.
    pub out_of_range: u64,
}

/// The perception driver of a run (module documentation).
#[derive(Debug)]
pub struct Perceiver<const D: usize> {
    params: PerceptionParams,
    dt: f64,
    truth: Vec<Obstacle<D>>,
    tracks: Vec<Arc<RwLock<BeliefTrack<D>>>>,
    pending: VecDeque<Pending<D>>,
    counts: Arc<RwLock<PerceptionCounts>>,
}

impl<const D: usize> Perceiver<D> {
    /// The perceiver of the true obstacles `truth` with a step `dt`, and the believed obstacles
    /// (one per true one, in order, each valid over the true one's time span), their estimates
    /// the initial map.
    pub fn new(
        params: PerceptionParams,
        dt: f64,
        truth: &[Obstacle<D>],
    ) -> Result<(Self, Vec<Obstacle<D>>), GeometryError> {
        let mut tracks = Vec::with_capacity(truth.len());
        let mut believed = Vec::with_capacity(truth.len());
        for (i, o) in truth.iter().enumerate() {
            let mut g = GaussianStream::new(params.seed, i, 0);
            let e = Estimate::initial(&o.at(0.0), &params, &mut g);
            let track = Arc::new(RwLock::new(BeliefTrack {
                history: vec![(0, e)],
                current: 0,
            }));
            let motion = BelievedMotion {
                track: track.clone(),
                process: params.process,
                inflation_k: params.inflation_k,
            };
            believed.push(Obstacle::with_motion(Arc::new(motion), o.t_end)?);
            tracks.push(track);
        }
        let p = Self {
            params,
            dt,
            truth: truth.to_vec(),
            tracks,
            pending: VecDeque::new(),
            counts: Arc::default(),
        };
        Ok((p, believed))
    }

    /// The tracks, in obstacle order (shared with the believed obstacles).
    pub fn tracks(&self) -> &[Arc<RwLock<BeliefTrack<D>>>] {
        &self.tracks
    }

    /// The counts so far, shared (they stay readable after the perceiver moved into a run).
    pub fn counts(&self) -> Arc<RwLock<PerceptionCounts>> {
        self.counts.clone()
    }

    /// Steps 1–3 of the module documentation at tick `k`.
    fn tick(&mut self, k: u64, agent: &AgentState<D>) {
        let t = k as f64 * self.dt;
        let period = self.params.period_steps.max(1);
        let mut counts = *self.counts.read().unwrap_or_else(|p| p.into_inner());
        if k >= 1 && k.is_multiple_of(period) {
            let index = k / period;
            let arrival = k + self.params.delay_steps(self.dt);
            for (i, o) in self.truth.iter().enumerate() {
                let truth = o.at(t);
                let within = self.params.range == f64::INFINITY
                    || truth.contains(&agent.position)
                    || truth.project(&agent.position).signed_distance <= self.params.range;
                if !within {
                    counts.out_of_range += 1;
                    continue;
                }
                let mut g = GaussianStream::new(self.params.seed, i, index);
                let z = Measurement::of(&truth, t, &self.params.noise, &mut g);
                self.pending.push_back(Pending {
                    arrival,
                    obstacle: i,
                    z,
                });
                counts.taken += 1;
            }
        }
        while self.pending.front().is_some_and(|p| p.arrival <= k) {
            let Some(p) = self.pending.pop_front() else {
                break;
            };
            let mut track = self.tracks[p.obstacle]
                .write()
                .unwrap_or_else(|e| e.into_inner());
            let last = track.history[track.history.len() - 1].1;
            let next = last.update(&p.z, &self.params.noise, &self.params.process);
            track.history.push((k, next));
            track.current = track.history.len() - 1;
            counts.used += 1;
        }
        *self.counts.write().unwrap_or_else(|p| p.into_inner()) = counts;
    }
}

impl<const D: usize> Driver<D> for Perceiver<D> {
    fn kind(&self) -> &'static str {
        "perception"
    }

    fn advance(&mut self, t: f64, dt: f64, agent: &AgentState<D>) {
        let k = (t / dt).round().max(0.0) as u64;
        self.tick(k, agent);
    }
}
