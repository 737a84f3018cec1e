//! One line of `results.jsonl`: the outcome of one world of a campaign.

use serde::{Deserialize, Serialize};

use crate::output::{Report, Verdict};
use crate::sim::social::SocialMetrics;
use crate::world::WorldFile;

/// Why a world failed; a result lists each kind at most once, in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// The agent penetrated an obstacle or a wall: a certified contact in some step interval
    /// (or a negative clearance at a sample).
    Collision,
    /// The goal was not reached within the duration.
    Timeout,
    /// The agent left the bounds.
    OutOfBounds,
    /// Some step interval could be neither certified clear nor shown in contact.
    Undecided,
    /// A NaN or infinite number, or another failure the simulator reported that is none of the
    /// other kinds.
    Numerical,
    /// The analytic closest point disagreed with parry's beyond the tolerance.
    Crosscheck,
    /// The run itself failed (the simulator returned an error or panicked); no numbers.
    Error,
}

impl FailureKind {
    /// Every kind, in the order of the enum.
    pub const ALL: [FailureKind; 7] = [
        FailureKind::Collision,
        FailureKind::Timeout,
        FailureKind::OutOfBounds,
        FailureKind::Undecided,
        FailureKind::Numerical,
        FailureKind::Crosscheck,
        FailureKind::Error,
    ];

    /// The kinds of a report's failures, from its structured fields: timeout, collision,
    /// undecided and out-of-bounds from the counters, crosscheck from `closest_point_violations`,
    /// numerical from `numerical_failure` or a non-finite number in the report.
    pub fn classify(report: &Report) -> Vec<FailureKind> {
        let mut kinds = Vec::new();
        if report.penetration_steps > 0 || report.contact_intervals > 0 {
            kinds.push(FailureKind::Collision);
        }
        if !report.reached_goal {
            kinds.push(FailureKind::Timeout);
        }
        if report.left_bounds_steps > 0 || report.bounds_intervals > 0 {
            kinds.push(FailureKind::OutOfBounds);
        }
        if report.undecided_intervals > 0 {
            kinds.push(FailureKind::Undecided);
        }
        if report.numerical_failure.is_some() || report.first_non_finite().is_some() {
            kinds.push(FailureKind::Numerical);
        }
        if report.closest_point_violations > 0 {
            kinds.push(FailureKind::Crosscheck);
        }
        kinds.sort();
        kinds
    }
}

/// The outcome of one world (one line of `results.jsonl`). Holds no wall-clock time, so the
/// same world gives the same line on every run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldResult {
    /// The world's seed.
    pub seed: u64,
    /// The world's name (`campaign-<dim>d-<seed>`).
    pub world: String,
    /// Pass or fail.
    pub verdict: Verdict,
    /// The kinds of failure (empty on a pass), each once, in [`FailureKind`] order.
    pub failures: Vec<FailureKind>,
    /// Smallest clearance over the samples, m; null when there was nothing to collide with or
    /// the run failed.
    pub min_clearance: Option<f64>,
    /// The certified lower bound of the clearance over the whole run in continuous time, m;
    /// null when there was nothing to collide with or the run failed.
    #[serde(default)]
    pub certified_min_clearance: Option<f64>,
    /// (step interval, obstacle) pairs with a certified contact.
    #[serde(default)]
    pub contact_intervals: u64,
    /// (step interval, obstacle) pairs left undecided.
    #[serde(default)]
    pub undecided_intervals: u64,
    /// Time to reach the goal, s; null if never.
    pub time_to_goal: Option<f64>,
    /// Path length / straight-line distance from start to goal; null when the two coincide or
    /// the run failed.
    pub path_ratio: Option<f64>,
    /// Control effort `∫‖u‖² dt`, m²/s³; null when the run failed or it is not finite.
    pub control_effort: Option<f64>,
    /// Steps on which the input was saturated; null when the run failed.
    pub saturated_steps: Option<u64>,
    /// The simulator's failure messages (or the run's error).
    pub details: Vec<String>,
    /// For a timeout, what the agent was doing at the end ([`TimeoutKind`]); null otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timeout: Option<TimeoutKind>,
    /// The class of the first certified contact, `"passive"` or `"active"`
    /// (docs/contacts.md); absent without a classified contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_class: Option<String>,
    /// Length of the agent's path, m; absent when the run failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_length: Option<f64>,
    /// The social-navigation metrics of the run (docs/crowds.md); absent when the run failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub social: Option<SocialMetrics>,
}

/// What an agent that timed out was doing at the end of the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeoutKind {
    /// Stalled: at its final speed the agent would cover less than 1 % of its remaining
    /// distance in another whole duration ([`STALL_FRACTION`]).
    Stall,
    /// Slow: still moving toward the goal (a positive approach speed).
    Slow,
    /// Moving, but not toward the goal.
    Away,
}

/// A timeout is a stall when `‖V‖ · duration < STALL_FRACTION · ‖P − Pf‖` at the end.
pub const STALL_FRACTION: f64 = 0.01;

impl TimeoutKind {
    /// The kind of a report's timeout; `None` when the goal was reached.
    pub fn of(report: &Report) -> Option<Self> {
        if report.reached_goal {
            return None;
        }
        Some(
            if !(report.final_speed * report.duration >= STALL_FRACTION * report.final_distance) {
                TimeoutKind::Stall
            } else if report.final_approach_speed > 0.0 {
                TimeoutKind::Slow
            } else {
                TimeoutKind::Away
            },
        )
    }
}

/// `Some(x)` for a finite `x`.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl WorldResult {
    /// The result of a run of `world` (generated from `seed`) that produced `report` and the
    /// control effort `control_effort = ∫‖u‖² dt`.
    ///
    /// Non-finite numbers are written as null and make the result a failure of kind
    /// [`FailureKind::Numerical`] (JSON cannot hold them).
    pub fn from_report(seed: u64, world: &WorldFile, report: &Report, control_effort: f64) -> Self {
        let straight: f64 = world
            .agent
            .position
            .iter()
            .zip(&world.goal)
            .map(|(p, g)| (g - p) * (g - p))
            .sum::<f64>()
            .sqrt();
        let path_ratio = if straight > 0.0 {
            finite(report.path_length / straight)
        } else {
            None
        };
        let mut failures = FailureKind::classify(report);
        let mut details = report.failures.clone();
        if !control_effort.is_finite() && !failures.contains(&FailureKind::Numerical) {
            failures.push(FailureKind::Numerical);
            failures.sort();
            details.push(format!("control effort is not finite: {control_effort}"));
        }
        let verdict = if failures.is_empty() && report.verdict == Verdict::Pass {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        if verdict == Verdict::Fail && failures.is_empty() {
            // A failing report without a recognisable reason.
            failures.push(FailureKind::Numerical);
        }
        Self {
            seed,
            world: world.name.clone(),
            verdict,
            failures,
            min_clearance: report.min_clearance.and_then(finite),
            certified_min_clearance: report.certified_min_clearance.and_then(finite),
            contact_intervals: report.contact_intervals,
            undecided_intervals: report.undecided_intervals,
            time_to_goal: report.time_to_goal.and_then(finite),
            path_ratio,
            control_effort: finite(control_effort),
            saturated_steps: Some(report.saturated_steps),
            details,
            timeout: TimeoutKind::of(report),
            contact_class: report.first_contact.as_ref().and_then(|c| c.class.clone()),
            path_length: finite(report.path_length),
            social: report.social.as_ref().map(|m| SocialMetrics {
                min_human_clearance: m.min_human_clearance.and_then(finite),
                discomfort: m.discomfort.and_then(finite),
                path_irregularity: m.path_irregularity.and_then(finite),
                jerk: m.jerk.and_then(finite),
            }),
        }
    }

    /// The result of a world whose run did not complete: `message` says why.
    pub fn from_error(seed: u64, world: &str, message: impl Into<String>) -> Self {
        Self {
            seed,
            world: world.to_string(),
            verdict: Verdict::Fail,
            failures: vec![FailureKind::Error],
            min_clearance: None,
            certified_min_clearance: None,
            contact_intervals: 0,
            undecided_intervals: 0,
            time_to_goal: None,
            path_ratio: None,
            control_effort: None,
            saturated_steps: None,
            details: vec![message.into()],
            timeout: None,
            contact_class: None,
            path_length: None,
            social: None,
        }
    }

    /// Whether the world passed.
    pub fn passed(&self) -> bool {
        self.verdict == Verdict::Pass
    }

    /// The result as one line of JSON, with its final newline.
    pub fn to_line(&self) -> String {
        // Plain struct, string keys, only finite numbers: serialising cannot fail.
        let mut s = serde_json::to_string(self).unwrap_or_default();
        s.push('\n');
        s
    }
}
