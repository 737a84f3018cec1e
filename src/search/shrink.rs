//! Shrinking a failing world: delta debugging (A. Zeller & R. Hildebrandt, "Simplifying and
//! isolating failure-inducing input", IEEE Transactions on Software Engineering 28(2), 2002,
//! the `ddmin` algorithm) with "the run still has a certified contact" as the test.
//!
//! The passes, in order, each keeping a change only when the test still fails:
//!
//! 1. **obstacles**: `ddmin` over the list of obstacles: split it into `n` parts (first `n = 2`),
//!    keep a part or a complement that still fails (then `n ← max(n − 1, 2)`), else double `n`
//!    until the parts are single obstacles. The result is 1-minimal: removing any one more
//!    obstacle loses the contact;
//! 2. **start**: the world started later, at a time `t_s` of the run: the agent at the point
//!    `P(t_s)` of its path (at rest) and every obstacle as it is at `t_s` ([`retimed`]), for
//!    the latest `t_s` of a bisection over `[0, t_c]` (`t_c` the first contact) that still
//!    gives a contact after `t = 0` (a start already inside an obstacle is not a shrink). Only
//!    worlds whose obstacles all follow the constant model (no `motion`) and that have no crowd
//!    can be retimed in the world format; the pass is skipped for the others;
//! 3. **duration**: cut to the step after the first certified contact;
//! 4. **digits**: every non-integer number of the world rounded to the fewest significant
//!    digits among 1, 2, 3, 4, 6, 8 that keeps the contact (integers, such as seeds, are kept).
//!
//! At every accepted step the run's first certified contact is with the same obstacle (or
//! wall) as the input's, so the shrunk world fails for the same reason as the input, with no
//! more obstacles.

use serde::Serialize;
use serde_json::Value;

use crate::output::Report;
use crate::world::WorldFile;

/// One run of a candidate: its report and the agent's path `(t, P(t))`.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The report.
    pub report: Report,
    /// The agent's positions at the samples.
    pub path: Vec<(f64, Vec<f64>)>,
}

/// Runs a candidate world.
pub type Runner<'a> = dyn Fn(&WorldFile) -> Result<Trial, String> + 'a;

/// What shrinking did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShrinkSummary {
    /// Obstacles of the input.
    pub obstacles_before: usize,
    /// Obstacles kept.
    pub obstacles_after: usize,
    /// The names of the obstacles removed.
    pub removed: Vec<String>,
    /// Duration of the input and of the shrunk world, s.
    pub duration: [f64; 2],
    /// The start of the input and of the shrunk world.
    pub start: [Vec<f64>; 2],
    /// The time of the input's run at which the shrunk world starts (its obstacles are
    /// retimed to it), s; 0 when the start was not moved.
    pub start_time: f64,
    /// Significant digits the numbers were rounded to (null: none kept).
    pub digits: Option<u32>,
    /// First certified contact of the input and of the shrunk world: time, s.
    pub first_contact_time: [f64; 2],
    /// Simulations run by the shrinking.
    pub simulations: usize,
}

/// The first certified contact's time of a trial, if any.
fn contact(trial: &Trial) -> Option<f64> {
    (trial.report.contact_intervals > 0)
        .then(|| trial.report.first_contact.as_ref().map(|c| c.time))
        .flatten()
}

struct Tester<'a> {
    run: &'a Runner<'a>,
    simulations: usize,
    /// The obstacle of the input's first contact, once known.
    obstacle: Option<String>,
}

impl Tester<'_> {
    /// The trial of `world` when its first certified contact is with the input's obstacle.
    fn fails(&mut self, world: &WorldFile) -> Option<Trial> {
        if world.validate(&world.name).is_err() {
            return None;
        }
        self.simulations += 1;
        let trial = (self.run)(world).ok()?;
        contact(&trial)?;
        let hit = trial
            .report
            .first_contact
            .as_ref()
            .map(|c| c.obstacle.clone());
        match &self.obstacle {
            Some(name) if hit.as_ref() != Some(name) => None,
            _ => Some(trial),
        }
    }
}

fn with_obstacles(world: &WorldFile, keep: &[usize]) -> WorldFile {
    let mut w = world.clone();
    w.obstacles = keep.iter().map(|&i| world.obstacles[i].clone()).collect();
    w
}

/// `ddmin` over the obstacle indices of `world` (module documentation).
fn ddmin(world: &WorldFile, tester: &mut Tester<'_>) -> Vec<usize> {
    let mut items: Vec<usize> = (0..world.obstacles.len()).collect();
    let mut n = 2usize;
    while items.len() >= 2 {
        let size = items.len().div_ceil(n);
        let parts: Vec<Vec<usize>> = items.chunks(size).map(|c| c.to_vec()).collect();
        let mut reduced = None;
        for part in &parts {
            if tester.fails(&with_obstacles(world, part)).is_some() {
                reduced = Some((part.clone(), 2));
                break;
            }
        }
        if reduced.is_none() && parts.len() > 2 {
            for k in 0..parts.len() {
                let complement: Vec<usize> = parts
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != k)
                    .flat_map(|(_, p)| p.iter().copied())
                    .collect();
                if tester.fails(&with_obstacles(world, &complement)).is_some() {
                    reduced = Some((complement, (n - 1).max(2)));
                    break;
                }
            }
        }
        match reduced {
            Some((kept, next)) => {
                items = kept;
                n = next;
            }
            None if n >= items.len() => break,
            None => n = (2 * n).min(items.len()),
        }
    }
    items
}

/// The number `x` rounded to `digits` significant digits (through Rust's correctly rounded
/// decimal formatting, so the same on every machine).
fn round(x: f64, digits: u32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.saturating_sub(1) as usize, x)
        .parse()
        .unwrap_or(x)
}

fn round_value(v: &mut Value, digits: u32) {
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64()
                && let Some(r) = serde_json::Number::from_f64(round(x, digits))
            {
                *n = r;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| round_value(x, digits)),
        Value::Object(o) => o.values_mut().for_each(|x| round_value(x, digits)),
        _ => {}
    }
}

fn rounded(world: &WorldFile, digits: u32) -> Option<WorldFile> {
    let mut value = serde_json::to_value(world).ok()?;
    if let Some(o) = value.as_object_mut() {
        // The name and description are text; the rest is rounded.
        for (k, v) in o.iter_mut() {
            if k != "name" && k != "description" {
                round_value(v, digits);
            }
        }
    }
    serde_json::from_value(value).ok()
}

/// `world` started at its time `ts`: every obstacle of the constant model moved to its state
/// at `ts` (center `c + v·ts`, semi-axes `s + ṡ·ts`, orientation `θ + ω·ts` in 2D and
/// `exp(Ω·ts)·Q₀` in 3D, written back as roll, pitch and yaw), the duration shortened by
/// `ts`. `None` when an obstacle has another motion or the world has a crowd (no time offset
/// exists in the world format for them).
pub fn retimed(world: &WorldFile, ts: f64) -> Option<WorldFile> {
    use crate::world::AngleSpec;
    if world.crowd.is_some() || world.obstacles.iter().any(|o| o.motion.is_some()) {
        return None;
    }
    let mut w = world.clone();
    for o in &mut w.obstacles {
        if let Some(v) = &o.velocity {
            for (c, v) in o.center.iter_mut().zip(v) {
                *c += v * ts;
            }
        }
        if let Some(r) = &o.semi_axes_rate {
            for (s, r) in o.semi_axes.iter_mut().zip(r) {
                *s += r * ts;
            }
        }
        o.orientation = match (&o.orientation, &o.angular_velocity) {
            (Some(AngleSpec::Scalar(th)), Some(AngleSpec::Scalar(om))) => {
                Some(AngleSpec::Scalar(th + om * ts))
            }
            (Some(AngleSpec::Vector(rpy)), Some(AngleSpec::Vector(om))) if rpy.len() == 3 => {
                let q0 = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
                let axis = nalgebra::Vector3::new(om[0], om[1], om[2]) * ts;
                let (r, p, y) = (nalgebra::Rotation3::new(axis) * q0).euler_angles();
                Some(AngleSpec::Vector(vec![r, p, y]))
            }
            (Some(a), _) => Some(a.clone()),
            (None, Some(AngleSpec::Scalar(om))) => Some(AngleSpec::Scalar(om * ts)),
            (None, Some(AngleSpec::Vector(om))) if om.len() == 3 => {
                let axis = nalgebra::Vector3::new(om[0], om[1], om[2]) * ts;
                let (r, p, y) = nalgebra::Rotation3::new(axis).euler_angles();
                Some(AngleSpec::Vector(vec![r, p, y]))
            }
            (None, _) => None,
        };
    }
    w.time.duration = world.time.duration - ts;
    Some(w)
}

/// The steps of `world` to just past `t_contact`: the step holding it and one more.
fn cut(world: &WorldFile, t_contact: f64) -> WorldFile {
    let dt = world.time.dt;
    let steps = (t_contact / dt).floor() + 2.0;
    let mut w = world.clone();
    let duration = steps * dt;
    if duration < w.time.duration {
        w.time.duration = duration;
    }
    w
}

/// Shrinks `world`, which must fail with a certified contact under `run`. Returns the shrunk
/// world and what was done; `Err` when the input has no certified contact (or cannot run).
pub fn shrink(world: &WorldFile, run: &Runner<'_>) -> Result<(WorldFile, ShrinkSummary), String> {
    let mut tester = Tester {
        run,
        simulations: 0,
        obstacle: None,
    };
    let first = tester.fails(world).ok_or_else(|| {
        format!(
            "{}: the run has no certified contact: nothing to shrink",
            world.name
        )
    })?;
    let t0 = contact(&first).unwrap_or(0.0);
    tester.obstacle = first
        .report
        .first_contact
        .as_ref()
        .map(|c| c.obstacle.clone());

    // 1. Obstacles.
    let keep = ddmin(world, &mut tester);
    let mut current = with_obstacles(world, &keep);
    let mut trial = match tester.fails(&current) {
        Some(t) => t,
        None => {
            current = world.clone();
            first.clone()
        }
    };

    // 2. The start, along the path, with the obstacles retimed.
    let tc = contact(&trial).unwrap_or(0.0);
    let (mut lo, mut hi) = (0.0, tc);
    let path = trial.path.clone();
    let base = current.clone();
    let mut start_time = 0.0;
    for _ in 0..6 {
        let ts = 0.5 * (lo + hi);
        let Some((t_path, p)) = path.iter().rev().find(|(t, _)| *t <= ts) else {
            break;
        };
        let Some(mut candidate) = retimed(&base, *t_path) else {
            break;
        };
        candidate.agent.position = p.clone();
        candidate.agent.velocity = Some(vec![0.0; p.len()]);
        match tester.fails(&candidate) {
            Some(t) if contact(&t).is_some_and(|c| c > 0.0) => {
                current = candidate;
                trial = t;
                lo = ts;
                start_time = *t_path;
            }
            _ => hi = ts,
        }
    }

    // 3. The duration.
    let tc = contact(&trial).unwrap_or(0.0);
    let candidate = cut(&current, tc);
    if candidate.time.duration < current.time.duration
        && let Some(t) = tester.fails(&candidate)
    {
        current = candidate;
        trial = t;
    }

    // 4. Digits.
    let mut digits = None;
    for d in [1, 2, 3, 4, 6, 8] {
        if let Some(candidate) = rounded(&current, d)
            && let Some(t) = tester.fails(&candidate)
        {
            current = candidate;
            trial = t;
            digits = Some(d);
            break;
        }
    }

    let removed: Vec<String> = world
        .obstacles
        .iter()
        .filter(|o| !current.obstacles.iter().any(|k| k.name == o.name))
        .map(|o| o.name.clone())
        .collect();
    let summary = ShrinkSummary {
        obstacles_before: world.obstacles.len(),
        obstacles_after: current.obstacles.len(),
        removed,
        duration: [world.time.duration, current.time.duration],
        start: [world.agent.position.clone(), current.agent.position.clone()],
        start_time,
        digits,
        first_contact_time: [t0, contact(&trial).unwrap_or(0.0)],
        simulations: tester.simulations,
    };
    Ok((current, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_significant_digits() {
        assert_eq!(round(0.123456, 2), 0.12);
        assert_eq!(round(-1234.5, 3), -1230.0);
        assert_eq!(round(0.0, 1), 0.0);
    }
}
