//! A comparison of controllers on the same worlds (`cavf compare`): one campaign directory per
//! controller (`DIR/<controller>/`, with its `results.jsonl` and `summary.json`), and over them
//! `compare.json`, `compare.md` and the charts `rates.svg` and `clearance.svg`.
//!
//! Everything here is a function of the per-controller result sets (sorted by seed), so reruns
//! and merged shards give the same files byte for byte.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::CampaignError;
use super::paired::{PairedDifference, PairedTable};
use super::results::{FailureKind, TimeoutKind, WorldResult};
use super::summary::{Quantiles, Rate, Summary, canonical_results};
use crate::output::{Verdict, write_bytes_atomically};

/// `compare.json`'s file name.
pub const COMPARE_JSON: &str = "compare.json";
/// `compare.md`'s file name.
pub const COMPARE_MD: &str = "compare.md";

/// One controller's row: its summary and its per-world results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerRow {
    /// The controller's name (`cavf`, `nominal`, ...).
    pub controller: String,
    /// Rates with 95 % Wilson intervals and quantiles over its worlds.
    pub summary: Summary,
    /// The timeouts that stalled ([`TimeoutKind::Stall`]), among all worlds.
    pub stall: Rate,
    /// The timeouts still approaching the goal at the end ([`TimeoutKind::Slow`]).
    pub slow: Rate,
    /// This controller against the reference (the CAVF) on the seeds both ran; null for the
    /// reference itself or without one.
    pub paired: Option<Paired>,
    /// For a tuned row (`KIND-tuned`, from `cavf tune`): it against the row `KIND` (the
    /// defaults) on the seeds both ran; null otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired_default: Option<Paired>,
    /// Its result per world, sorted by seed.
    pub results: Vec<WorldResult>,
}

/// One controller against the reference on the same seeds (`campaign::paired`): the
/// differences of the success and collision rates (this controller's minus the reference's)
/// with Newcombe's paired 95 % interval and McNemar's exact p-value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// The reference controller's name.
    pub against: String,
    /// Success (this controller first).
    pub success: PairedDifference,
    /// Collision (this controller first).
    pub collision: PairedDifference,
}

/// The name of the controller every other is paired against.
pub const REFERENCE: &str = "cavf";

/// The suffix of a tuned row's name (`cbf-tuned`), paired against the row without it.
pub const TUNED_SUFFIX: &str = "-tuned";

fn collided(r: &WorldResult) -> bool {
    r.failures.contains(&FailureKind::Collision)
}

fn paired(ours: &[WorldResult], reference: &[WorldResult], against: &str) -> Paired {
    // Both sorted by seed: the seeds both ran.
    let pairs: Vec<(&WorldResult, &WorldResult)> = ours
        .iter()
        .filter_map(|r| {
            reference
                .binary_search_by_key(&r.seed, |x| x.seed)
                .ok()
                .map(|i| (r, &reference[i]))
        })
        .collect();
    Paired {
        against: against.to_string(),
        success: PairedDifference::of(PairedTable::from_pairs(
            pairs.iter().map(|(x, y)| (x.passed(), y.passed())),
        )),
        collision: PairedDifference::of(PairedTable::from_pairs(
            pairs.iter().map(|(x, y)| (collided(x), collided(y))),
        )),
    }
}

/// The comparison (`compare.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// What the worlds are: `"worlds"` (named worlds, the seed is the world's index) or
    /// `"campaign"` (generated from a spec, the seed is the generator's).
    pub source: String,
    /// One row per controller, in the order asked for.
    pub controllers: Vec<ControllerRow>,
}

impl Comparison {
    /// The comparison of `rows` (controller name, its results in any order).
    pub fn new(source: &str, rows: Vec<(String, Vec<WorldResult>)>) -> Result<Self, CampaignError> {
        let mut controllers = rows
            .into_iter()
            .map(|(controller, results)| {
                let results =
                    canonical_results(results, |i| format!("{controller}: result #{}", i + 1))?;
                let n = results.len() as u64;
                let count =
                    |k: TimeoutKind| results.iter().filter(|r| r.timeout == Some(k)).count() as u64;
                Ok(ControllerRow {
                    summary: Summary::from_results(&results)?,
                    stall: Rate::new(count(TimeoutKind::Stall), n),
                    slow: Rate::new(count(TimeoutKind::Slow), n),
                    paired: None,
                    paired_default: None,
                    controller,
                    results,
                })
            })
            .collect::<Result<Vec<_>, CampaignError>>()?;
        if let Some(k) = controllers.iter().position(|r| r.controller == REFERENCE) {
            let reference = controllers[k].results.clone();
            for (i, row) in controllers.iter_mut().enumerate() {
                if i != k {
                    row.paired = Some(paired(&row.results, &reference, REFERENCE));
                }
            }
        }
        let defaults: Vec<(String, Vec<WorldResult>)> = controllers
            .iter()
            .map(|r| (r.controller.clone(), r.results.clone()))
            .collect();
        for row in &mut controllers {
            if let Some(base) = row.controller.strip_suffix(TUNED_SUFFIX)
                && let Some((_, reference)) = defaults.iter().find(|(n, _)| n == base)
            {
                row.paired_default = Some(paired(&row.results, reference, base));
            }
        }
        Ok(Self {
            source: source.to_string(),
            controllers,
        })
    }

    /// Pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// The Markdown tables: one row per controller (rates with their 95 % Wilson intervals,
    /// medians and clearance quantiles), then, for named worlds, one row per world.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# Controllers compared\n");
        let _ = writeln!(
            md,
            "Rates in percent with 95 % Wilson intervals and counts (a world may fail in several \
             ways; numerical: the controller returned an error, e.g. an infeasible CBF program); \
             quantiles over the worlds that have the value (time to goal: worlds that reached it). \
             Effort is `∫‖u‖² dt`.\n"
        );
        let _ = writeln!(
            md,
            "| controller | worlds | success | collision | timeout | stall | slow | numerical | time to goal p50 [s] | path ratio p50 | effort p50 | min clearance p5 / p50 / p95 [m] |"
        );
        let _ = writeln!(md, "|---|---:|---|---|---|---|---|---|---:|---:|---:|---|");
        for row in &self.controllers {
            let s = &row.summary;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.controller,
                s.worlds,
                rate(&s.success),
                rate(&s.collision),
                rate(&s.timeout),
                rate(&row.stall),
                rate(&row.slow),
                rate(&s.numerical),
                median(&s.time_to_goal, 2),
                median(&s.path_ratio, 3),
                effort(&s.control_effort),
                clearance(&s.min_clearance),
            );
        }
        self.contacts_and_social(&mut md);
        if self.controllers.iter().any(|r| r.paired.is_some()) {
            let _ = writeln!(
                md,
                "\n## Paired against the {REFERENCE} (same seeds)\n\nDifference of the rates \
                 (this controller's minus the {REFERENCE}'s) in percentage points, with \
                 Newcombe's paired 95 % interval (method 10), the discordant pairs (only this \
                 controller / only the {REFERENCE}) and McNemar's exact p-value. A stall is a \
                 timeout at a speed that would cover < 1 % of the remaining distance in another \
                 duration; slow, a timeout still approaching the goal.\n"
            );
            let _ = writeln!(
                md,
                "| controller | pairs | success difference | discordant | p | collision difference | discordant | p |"
            );
            let _ = writeln!(md, "|---|---:|---|---:|---:|---|---:|---:|");
            for row in &self.controllers {
                if let Some(p) = &row.paired {
                    paired_line(&mut md, &row.controller, p);
                }
            }
        }
        if self.controllers.iter().any(|r| r.paired_default.is_some()) {
            let _ = writeln!(
                md,
                "\n## Tuned against default (same seeds)\n\nDifference of the rates (the tuned \
                 parameters' minus the defaults') in percentage points, with Newcombe's paired \
                 95 % interval, the discordant pairs (only tuned / only default) and McNemar's \
                 exact p-value.\n"
            );
            let _ = writeln!(
                md,
                "| controller | pairs | success difference | discordant | p | collision difference | discordant | p |"
            );
            let _ = writeln!(md, "|---|---:|---|---:|---:|---|---:|---:|");
            for row in &self.controllers {
                if let Some(p) = &row.paired_default {
                    paired_line(&mut md, &row.controller, p);
                }
            }
        }
        if self.source == "worlds" && !self.controllers.is_empty() {
            let _ = writeln!(
                md,
                "\n## Per world (verdict, time to goal [s], min clearance [m])\n"
            );
            let mut header = "| world |".to_string();
            let mut rule = "|---|".to_string();
            for row in &self.controllers {
                let _ = write!(header, " {} |", row.controller);
                rule.push_str("---|");
            }
            let _ = writeln!(md, "{header}\n{rule}");
            let first = &self.controllers[0].results;
            for (i, r0) in first.iter().enumerate() {
                let mut line = format!("| {} |", r0.world);
                for row in &self.controllers {
                    let cell = row
                        .results
                        .iter()
                        .find(|r| r.seed == r0.seed)
                        .map_or("—".to_string(), cell);
                    let _ = write!(line, " {cell} |");
                }
                let _ = i;
                let _ = writeln!(md, "{line}");
            }
        }
        md
    }

    /// The table of contact classes and social-navigation metrics (docs/contacts.md,
    /// docs/crowds.md), one row per controller.
    fn contacts_and_social(&self, md: &mut String) {
        let _ = writeln!(
            md,
            "\n## Contacts and social-navigation metrics\n\nFirst certified contact passive (the \
             agent at rest or moving away) or active, in percent of the worlds with 95 % Wilson \
             intervals; passive share: passive among the classified contacts. Human: a crowd or \
             recorded pedestrian; discomfort: the fraction of time within 0.2 m of one (mean over \
             the worlds with humans); irregularity: heading change per metre; jerk: mean \
             `‖d³P/dt³‖²`; medians over the worlds.\n"
        );
        let _ = writeln!(
            md,
            "| controller | passive | active | passive share | min human clearance p5 / p50 [m] | discomfort mean | path length p50 [m] | irregularity p50 [rad/m] | jerk p50 [m²/s⁶] |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---:|---:|---:|---:|");
        for row in &self.controllers {
            let s = &row.summary;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.controller,
                rate(&s.passive_contact),
                rate(&s.active_contact),
                rate(&s.passive_share),
                s.min_human_clearance
                    .as_ref()
                    .map_or("—".into(), |q| format!("{:.3} / {:.3}", q.p5, q.p50)),
                s.mean_discomfort
                    .map_or("—".into(), |x| format!("{:.2} %", 100.0 * x)),
                median(&s.path_length, 2),
                median(&s.path_irregularity, 3),
                effort(&s.jerk),
            );
        }
    }

    /// Writes `compare.json` and `compare.md` into `dir`, atomically.
    pub fn write(&self, dir: &Path) -> Result<(), CampaignError> {
        write_bytes_atomically(&dir.join(COMPARE_JSON), self.to_json().as_bytes())?;
        write_bytes_atomically(&dir.join(COMPARE_MD), self.to_markdown().as_bytes())?;
        Ok(())
    }
}

fn paired_line(md: &mut String, name: &str, p: &Paired) {
    let _ = writeln!(
        md,
        "| {} | {} | {} | {} / {} | {} | {} | {} / {} | {} |",
        name,
        p.success.table.n(),
        difference(&p.success),
        p.success.table.first_only,
        p.success.table.second_only,
        p_value(p.success.p_value),
        difference(&p.collision),
        p.collision.table.first_only,
        p.collision.table.second_only,
        p_value(p.collision.p_value),
    );
}

/// `97.15 % [96.81, 97.46] (9715)`: the rate and its interval in percent, and the count.
fn rate(r: &Rate) -> String {
    match r.rate {
        Some(x) => format!(
            "{:.2} % [{:.2}, {:.2}] ({})",
            100.0 * x,
            100.0 * r.low,
            100.0 * r.high,
            r.count
        ),
        None => "—".into(),
    }
}

/// `−12.30 [−15.10, −9.40]`: a difference and its interval in percentage points.
fn difference(d: &PairedDifference) -> String {
    match d.difference {
        Some(x) => format!(
            "{:+.2} [{:+.2}, {:+.2}]",
            100.0 * x,
            100.0 * d.low,
            100.0 * d.high
        ),
        None => "—".into(),
    }
}

/// A p-value with three significant digits.
fn p_value(p: f64) -> String {
    if p >= 1e-3 {
        format!("{p:.3}")
    } else {
        format!("{p:.2e}")
    }
}

fn median(q: &Option<Quantiles>, digits: usize) -> String {
    q.as_ref()
        .map_or("—".into(), |q| format!("{:.*}", digits, q.p50))
}

fn effort(q: &Option<Quantiles>) -> String {
    q.as_ref().map_or("—".into(), |q| format!("{:.3e}", q.p50))
}

fn clearance(q: &Option<Quantiles>) -> String {
    q.as_ref().map_or("—".into(), |q| {
        format!("{:.2e} / {:.2e} / {:.2e}", q.p5, q.p50, q.p95)
    })
}

/// `pass 2.67, 2.1e-1` or `FAIL collision+timeout —, -3.0e-2`.
fn cell(r: &WorldResult) -> String {
    let verdict = match r.verdict {
        Verdict::Pass => "pass".to_string(),
        Verdict::Fail => {
            let kinds: Vec<String> = r.failures.iter().map(|k| kind_name(*k)).collect();
            format!("FAIL {}", kinds.join("+"))
        }
    };
    let time = r.time_to_goal.map_or("—".into(), |t| format!("{t:.2}"));
    let c = r.min_clearance.map_or("—".into(), |c| format!("{c:.2e}"));
    format!("{verdict} {time}, {c}")
}

/// The name of a failure kind as in `results.jsonl`.
pub fn kind_name(k: FailureKind) -> String {
    serde_json::to_value(k)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{k:?}"))
}
