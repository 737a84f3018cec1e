//! `report.json`: the summary of one run and its verdict.
//!
//! Quantities that do not exist for a run are `null` rather than a made-up number:
//! `time_to_goal` when the goal was not reached, `min_clearance` / `min_clearance_obstacle`
//! when there is nothing to collide with, `first_penetration_time` when nothing penetrated,
//! `closest_point_max_discrepancy` when the cross-check did not run (no obstacle), and
//! `rapier_intersection_steps` for a backend other than Rapier.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::atomic::write_atomically;
use super::error::OutputError;

/// The verdict of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Reached the goal within the duration, every step interval of every obstacle and wall
    /// certified clear, no step outside the bounds, and the closest-point cross-check within
    /// tolerance.
    Pass,
    /// Anything else; the reasons are in [`Report::failures`].
    Fail,
}

/// The earliest certified contact of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirstContact {
    /// The witness instant, s: the exact clearance is negative there.
    pub time: f64,
    /// The obstacle or wall.
    pub obstacle: String,
    /// The penetration depth at that instant, m.
    pub depth: f64,
    /// `"passive"` (the agent at rest or moving away from the obstacle's closest point) or
    /// `"active"`; null when not classified (docs/contacts.md).
    #[serde(default)]
    pub class: Option<String>,
    /// Whether the contact was avoidable: always `"not checked"` (docs/contacts.md).
    #[serde(default = "not_checked")]
    pub avoidable: String,
}

/// The avoidability of every contact: no search is run.
fn not_checked() -> String {
    "not checked".to_string()
}

/// The summary of one run (`report.json`; every field is described in docs/world-format.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The world's name.
    pub world: String,
    /// 2 or 3.
    pub dimension: usize,
    /// The simulation backend (e.g. `rapier`, `ode`).
    pub backend: String,
    /// The perception model between the true obstacles and the controller, with every value in
    /// use (docs/perception.md); absent when the controller sees the truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<crate::world::PerceptionSpec>,
    /// Number of steps taken (the trajectory has `steps + 1` rows).
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Simulated duration, s.
    pub duration: f64,
    /// Whether `‖P − Pf‖ ≤ goal_tolerance` was reached within the duration.
    pub reached_goal: bool,
    /// First time at which the goal was reached, s; null if never.
    pub time_to_goal: Option<f64>,
    /// `‖P − Pf‖` at the end, m.
    pub final_distance: f64,
    /// `‖V‖` at the end, m/s.
    #[serde(default)]
    pub final_speed: f64,
    /// The speed of approach to the goal at the end, `−V·(P − Pf)/‖P − Pf‖`, m/s (positive:
    /// approaching; 0 at the goal).
    #[serde(default)]
    pub final_approach_speed: f64,
    /// Smallest clearance over the run (the oracle's signed distance minus the agent radius;
    /// negative: penetration), m; null when there is nothing to collide with.
    pub min_clearance: Option<f64>,
    /// The obstacle or wall of the smallest clearance; null with `min_clearance`.
    pub min_clearance_obstacle: Option<String>,
    /// Number of steps with a negative clearance.
    pub penetration_steps: u64,
    /// Largest penetration depth (−clearance when negative), m; 0 when none.
    pub max_penetration_depth: f64,
    /// First time of a negative clearance, s; null when none.
    pub first_penetration_time: Option<f64>,
    /// A certified lower bound of the clearance over the whole run, in continuous time (every
    /// step interval, every obstacle and wall; docs/certificate.md), m; null when there is
    /// nothing to collide with.
    pub certified_min_clearance: Option<f64>,
    /// The obstacle or wall of `certified_min_clearance`.
    pub certified_min_clearance_obstacle: Option<String>,
    /// The in-step path the certificate decides: `"segment"` (the straight segment, Rapier's
    /// and Euler's own motion), `"closed_loop"` (`ode` with `max_input`: the exact closed loop
    /// over each step, within a derived gap of the RK4 states' cubic Hermite) or `"hermite"`
    /// (`ode` without `max_input`: the cubic Hermite only, not the closed loop between the
    /// samples; docs/certificate.md); null when no step was taken.
    #[serde(default)]
    pub certified_path: Option<String>,
    /// Number of step intervals certified (each for every obstacle and wall).
    pub certified_intervals: u64,
    /// Number of (step interval, obstacle) pairs with a certified contact: an instant inside the
    /// interval where the exact clearance is negative.
    pub contact_intervals: u64,
    /// Number of (step interval, obstacle) pairs that could be neither certified clear nor shown
    /// in contact at the bisection limit (never counted as clear).
    pub undecided_intervals: u64,
    /// The earliest certified contact; null when none.
    pub first_contact: Option<FirstContact>,
    /// Number of step intervals over which the agent's ball was not certified inside the
    /// bounds.
    pub bounds_intervals: u64,
    /// Instants the certificate evaluated between the samples (bisection).
    pub certificate_evaluations: u64,
    /// Number of steps with the agent outside the bounds.
    pub left_bounds_steps: u64,
    /// Largest difference between the analytic closest-point distance and parry's, m; null
    /// when the cross-check did not run.
    pub closest_point_max_discrepancy: Option<f64>,
    /// Number of agent–obstacle checks in which the analytic distance left the certified
    /// interval of parry's GJK (the cross-check's own tolerance).
    #[serde(default)]
    pub closest_point_violations: u64,
    /// Number of steps on which Rapier reported an intersection of the agent with an obstacle;
    /// null for a backend without Rapier.
    pub rapier_intersection_steps: Option<u64>,
    /// Number of steps on which Rapier's intersection flag and the oracle's verdict differ;
    /// null for a backend without Rapier.
    #[serde(default)]
    pub rapier_oracle_disagreement_steps: Option<u64>,
    /// The numerical failure (NaN, divergence) that stopped the run, if any.
    #[serde(default)]
    pub numerical_failure: Option<String>,
    /// Largest `‖u‖` applied, m/s².
    pub max_input_norm: f64,
    /// Number of steps on which `u` was saturated to `ū`.
    pub saturated_steps: u64,
    /// Length of the agent's path, m.
    pub path_length: f64,
    /// Social-navigation metrics (docs/crowds.md); absent in reports written before them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub social: Option<crate::sim::social::SocialMetrics>,
    /// Wall-clock time of the run, s (the only non-reproducible field).
    pub wall_time_s: f64,
    /// "pass" or "fail".
    pub verdict: Verdict,
    /// Why the run failed (empty on a pass), in a fixed order.
    pub failures: Vec<String>,
}

impl Report {
    /// The failures of the pass criteria, in a fixed order: goal not reached, penetration at a
    /// sample, certified contacts, undecided intervals, intervals not certified inside the
    /// bounds, steps outside the bounds, closest-point discrepancy above
    /// `closest_point_tolerance`. (Rapier's own intersection count is
    /// reported but is not a criterion: the parry oracle is the judge.)
    pub fn criteria_failures(&self, closest_point_tolerance: f64) -> Vec<String> {
        let mut failures = Vec::new();
        if !self.reached_goal {
            failures.push(format!(
                "did not reach the goal within {} s (final distance {})",
                self.duration, self.final_distance
            ));
        }
        if self.penetration_steps > 0 {
            let first = self
                .first_penetration_time
                .map_or_else(|| "?".to_string(), |t| t.to_string());
            failures.push(format!(
                "penetration on {} steps (max depth {}, first at t = {first})",
                self.penetration_steps, self.max_penetration_depth
            ));
        }
        if self.contact_intervals > 0 {
            let first = self.first_contact.as_ref().map_or_else(
                || "?".to_string(),
                |c| format!("{} at t = {}, depth {}", c.obstacle, c.time, c.depth),
            );
            failures.push(format!(
                "certified contact on {} step intervals (first: {first})",
                self.contact_intervals
            ));
        }
        if self.undecided_intervals > 0 {
            failures.push(format!(
                "{} step intervals undecided (neither certified clear nor in contact)",
                self.undecided_intervals
            ));
        }
        if self.bounds_intervals > 0 {
            failures.push(format!(
                "not certified inside the bounds on {} step intervals",
                self.bounds_intervals
            ));
        }
        if self.left_bounds_steps > 0 {
            failures.push(format!(
                "outside the bounds on {} steps",
                self.left_bounds_steps
            ));
        }
        if self.closest_point_violations > 0 {
            failures.push(format!(
                "closest-point cross-check: the analytic distance left GJK's certified interval {} times",
                self.closest_point_violations
            ));
        }
        if let Some(d) = self.closest_point_max_discrepancy
            && !(d <= closest_point_tolerance)
        {
            failures.push(format!(
                "closest-point discrepancy {d} exceeds the tolerance {closest_point_tolerance}"
            ));
        }
        failures
    }

    /// Appends the [`criteria_failures`](Report::criteria_failures) to `failures` (which may
    /// already hold other reasons, e.g. a numerical failure) and sets the verdict: pass iff no
    /// failure at all. Call once, when every field is final.
    pub fn judge(&mut self, closest_point_tolerance: f64) {
        let more = self.criteria_failures(closest_point_tolerance);
        self.failures.extend(more);
        self.verdict = if self.failures.is_empty() {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
    }

    /// The first field that is NaN or infinite, as `(name, value)` (JSON cannot hold them:
    /// serde_json would silently write `null`).
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        let fields = [
            ("dt", Some(self.dt)),
            ("duration", Some(self.duration)),
            ("time_to_goal", self.time_to_goal),
            ("final_distance", Some(self.final_distance)),
            ("min_clearance", self.min_clearance),
            ("certified_min_clearance", self.certified_min_clearance),
            (
                "first_contact.depth",
                self.first_contact.as_ref().map(|c| c.depth),
            ),
            ("max_penetration_depth", Some(self.max_penetration_depth)),
            ("first_penetration_time", self.first_penetration_time),
            (
                "closest_point_max_discrepancy",
                self.closest_point_max_discrepancy,
            ),
            ("max_input_norm", Some(self.max_input_norm)),
            ("path_length", Some(self.path_length)),
            ("wall_time_s", Some(self.wall_time_s)),
        ];
        fields
            .into_iter()
            .find_map(|(name, v)| v.filter(|x| !x.is_finite()).map(|x| (name, x)))
    }

    /// Replaces every NaN or infinite number by a JSON-representable one and returns what was
    /// replaced, as `(name, value)`: an optional field becomes null, a plain one `±f64::MAX`
    /// (NaN: `f64::MAX`). The run loop calls it before judging and reports each replacement as
    /// a numerical failure, so that a run that overflows still ends with a whole report.
    pub fn replace_non_finite(&mut self) -> Vec<(&'static str, f64)> {
        let mut replaced = Vec::new();
        let mut plain = |name: &'static str, x: &mut f64| {
            if !x.is_finite() {
                replaced.push((name, *x));
                *x = if *x < 0.0 { -f64::MAX } else { f64::MAX };
            }
        };
        plain("dt", &mut self.dt);
        plain("duration", &mut self.duration);
        plain("final_distance", &mut self.final_distance);
        plain("max_penetration_depth", &mut self.max_penetration_depth);
        plain("max_input_norm", &mut self.max_input_norm);
        plain("path_length", &mut self.path_length);
        plain("wall_time_s", &mut self.wall_time_s);
        let mut optional = |name: &'static str, x: &mut Option<f64>| {
            if let Some(v) = *x
                && !v.is_finite()
            {
                replaced.push((name, v));
                *x = None;
            }
        };
        optional("time_to_goal", &mut self.time_to_goal);
        optional("min_clearance", &mut self.min_clearance);
        optional("first_penetration_time", &mut self.first_penetration_time);
        optional(
            "closest_point_max_discrepancy",
            &mut self.closest_point_max_discrepancy,
        );
        optional("certified_min_clearance", &mut self.certified_min_clearance);
        if let Some(c) = &self.first_contact
            && !(c.depth.is_finite() && c.time.is_finite())
        {
            replaced.push(("first_contact.depth", c.depth));
            self.first_contact = None;
        }
        replaced
    }

    /// The report as pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let mut s = serde_json::to_string_pretty(self)?;
        s.push('\n');
        Ok(s)
    }
}

/// Writes `report` as JSON to `path`, atomically. Fails (writing nothing) if a number is not
/// finite.
pub fn write_report(path: &Path, report: &Report) -> Result<(), OutputError> {
    if let Some((what, value)) = report.first_non_finite() {
        return Err(OutputError::NonFinite {
            path: path.to_path_buf(),
            what: what.to_string(),
            value,
        });
    }
    let json = report.to_json().map_err(|source| OutputError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomically(path, |w| {
        w.write_all(json.as_bytes())
            .map_err(|source| OutputError::Io {
                path: path.to_path_buf(),
                source,
            })
    })
}
