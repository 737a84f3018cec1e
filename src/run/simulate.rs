//! A run to its end: a world, a backend and the oracle, to a report and a trajectory (the loop
//! itself is [`Session`]).

use std::time::Instant;

use super::backend::{BackendFor, BackendKind};
use super::deadline::Deadline;
use super::error::RunError;
use super::monitor::{Findings, Monitor};
use super::session::Session;
use super::setup::{Setup, setup};
use super::stepper::Stepper;
use crate::geometry::{Obstacle, ObstacleState};
use crate::oracle::Oracle;
use crate::output::{FirstContact, Report, Sample, Verdict};
use crate::sim::Drivers;
use crate::sim::controller::{Controller, Diagnostics};
use crate::world::{AnyWorld, World};

/// Options of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// The backend.
    pub backend: BackendKind,
    /// Let Rapier resolve agent–obstacle contacts (off by default, so that physics cannot
    /// hide a controller failure; ignored by the ODE backend).
    pub contacts: bool,
}

/// Where the time of a run went (seconds of wall time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// Controller evaluations (field, gradient, law).
    pub controller_s: f64,
    /// The oracle's checks.
    pub oracle_s: f64,
    /// The backend's steps (Rapier's pipeline, or RK4 with its extra controller stages).
    pub physics_s: f64,
}

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunOutcome<const D: usize> {
    /// The report (its fields are listed in docs/usage.md, "Outputs").
    pub report: Report,
    /// One sample per step, t = 0 included.
    pub samples: Vec<Sample<D>>,
    /// Every obstacle, walls included, with its name.
    pub obstacles: Vec<(String, Obstacle<D>)>,
    /// What the oracle found, in detail.
    pub findings: Findings,
    /// The control effort `∫‖u‖² dt` (rectangle rule over the steps).
    pub control_effort: f64,
    /// Where the time went.
    pub timing: Timing,
    /// The controller's diagnostics at each sample (empty entries for a controller without).
    pub diagnostics: Vec<Diagnostics>,
}

/// A run of a 2D or 3D world.
#[derive(Clone, Debug)]
pub enum AnyOutcome {
    /// A 2D run.
    Two(RunOutcome<2>),
    /// A 3D run.
    Three(RunOutcome<3>),
}

impl AnyOutcome {
    /// The report of the run.
    pub fn report(&self) -> &Report {
        match self {
            AnyOutcome::Two(o) => &o.report,
            AnyOutcome::Three(o) => &o.report,
        }
    }
}

/// Runs a world with the chosen backend, the oracle watching every step.
pub fn run(world: &AnyWorld, options: &RunOptions) -> Result<AnyOutcome, RunError> {
    run_within(world, options, None)
}

/// As [`run`], stopped after `max_wall_time` seconds of wall time (from the start of the run)
/// with a whole report and a `wall_time_limit` failure ([`Deadline`]).
pub fn run_within(
    world: &AnyWorld,
    options: &RunOptions,
    max_wall_time: Option<f64>,
) -> Result<AnyOutcome, RunError> {
    let deadline = Deadline::after(max_wall_time);
    match world {
        AnyWorld::Two(w) => run_typed_with_options(w, options, deadline).map(AnyOutcome::Two),
        AnyWorld::Three(w) => run_typed_with_options(w, options, deadline).map(AnyOutcome::Three),
    }
}

fn run_typed_with_options<const D: usize>(
    w: &World<D>,
    options: &RunOptions,
    deadline: Deadline,
) -> Result<RunOutcome<D>, RunError>
where
    World<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    let s = setup(w)?;
    let stepper = w.stepper(&s.obstacles, options)?;
    let (mut controller, obstacles, drivers) = super::setup::into_controller(w, s)?;
    run_with_deadline(
        w,
        controller.as_mut(),
        obstacles,
        drivers,
        stepper,
        deadline,
    )
}

/// Runs a typed world with its controller (the CAVF of its [`Setup`], or the baseline of its
/// `controller` section) and every obstacle of the setup through `stepper` (see [`run_with`]).
pub fn run_typed<const D: usize>(
    world: &World<D>,
    s: Setup<D>,
    stepper: Box<dyn Stepper<D>>,
) -> Result<RunOutcome<D>, RunError>
where
    ObstacleState<D>: Oracle<D>,
{
    let (mut controller, obstacles, drivers) = super::setup::into_controller(world, s)?;
    run_with(world, controller.as_mut(), obstacles, drivers, stepper)
}

/// Runs a typed world with any controller to its end: a [`Session`] stepped by `controller`
/// until the goal, the end of the duration or a numerical failure (reported in `failures`,
/// never a panic). The loop reaches the controller only through the [`Controller`] trait, so
/// other controllers run in the same worlds under the same oracle, watching `obstacles`
/// (walls included) through `stepper`; `wall_time_s` is the wall time of the whole call.
pub fn run_with<const D: usize>(
    world: &World<D>,
    controller: &mut dyn Controller<D>,
    obstacles: Vec<(String, Obstacle<D>)>,
    drivers: Drivers<D>,
    stepper: Box<dyn Stepper<D>>,
) -> Result<RunOutcome<D>, RunError>
where
    ObstacleState<D>: Oracle<D>,
{
    run_with_deadline(
        world,
        controller,
        obstacles,
        drivers,
        stepper,
        Deadline::none(),
    )
}

/// As [`run_with`], the run ended at `deadline` with a whole report and a `wall_time_limit`
/// failure ([`Session::set_deadline`]).
pub fn run_with_deadline<const D: usize>(
    world: &World<D>,
    controller: &mut dyn Controller<D>,
    obstacles: Vec<(String, Obstacle<D>)>,
    drivers: Drivers<D>,
    stepper: Box<dyn Stepper<D>>,
    deadline: Deadline,
) -> Result<RunOutcome<D>, RunError>
where
    ObstacleState<D>: Oracle<D>,
{
    let started = Instant::now();
    let mut session = Session::new(
        world,
        Some(Box::new(controller)),
        obstacles,
        drivers,
        stepper,
    );
    session.set_deadline(deadline);
    let mut outcome = session.run_to_end();
    outcome.report.wall_time_s = started.elapsed().as_secs_f64();
    Ok(outcome)
}

/// What a run (or a session so far) tallied, for [`build_report`].
pub(crate) struct RunTally<'a, const D: usize> {
    /// The world.
    pub world: &'a World<D>,
    /// The oracle that watched it.
    pub monitor: &'a Monitor<D>,
    /// Its findings ([`Monitor::finish`]).
    pub findings: &'a Findings,
    /// The backend's name.
    pub backend: &'static str,
    /// The engine's last intersection flag (`None` without an engine).
    pub engine: Option<bool>,
    /// Steps taken.
    pub done_steps: u64,
    /// The agent's last state.
    pub state: &'a crate::sim::ode::AgentState<D>,
    /// Whether the goal was reached.
    pub reached: bool,
    /// When.
    pub time_to_goal: Option<f64>,
    /// The numerical failure that stopped the run, if any.
    pub numerical: Option<String>,
    /// The `wall_time_limit` failure that stopped the run, if any ([`Deadline`]).
    pub wall_time_limit: Option<String>,
    /// The clearance at the last sample.
    pub last_clearance: f64,
    /// `Some(total steps)` for a run that has not ended yet.
    pub unfinished: Option<u64>,
    /// Largest `‖u‖`.
    pub max_u: f64,
    /// Saturated steps.
    pub saturated: u64,
    /// Path length.
    pub path: f64,
}

/// The failures of a run from its tally, in their fixed order (wall-time limit, numerical
/// failure, timeout, first penetration, first certified contact, first undecided interval,
/// oracle errors).
fn failures<const D: usize>(r: &RunTally<'_, D>) -> Vec<String>
where
    ObstacleState<D>: Oracle<D>,
{
    let (dt, f, monitor) = (r.world.time.dt, r.findings, r.monitor);
    let cert = &f.certificate;
    let name = |i: usize| monitor.name(i).to_string();
    let mut failures: Vec<String> = r.wall_time_limit.iter().cloned().collect();
    failures.extend(r.numerical.iter().cloned());
    if !r.reached && failures.is_empty() {
        let nearest = monitor.nearest().map_or("none".to_string(), name);
        let at = format!(
            "at t = {} the agent is at {:?}, speed {:.3e}, nearest obstacle {nearest} at clearance {:.3e}",
            r.done_steps as f64 * dt,
            r.state.position.as_slice(),
            r.state.velocity.norm(),
            r.last_clearance
        );
        failures.push(match r.unfinished {
            None => format!("timeout: {at}"),
            Some(total) => format!("not finished ({} of {total} steps): {at}", r.done_steps),
        });
    }
    if let Some((t, k, i, depth)) = f.first_penetration {
        failures.push(format!(
            "first penetration: {} at t = {t} (step {k}), depth {depth:.3e}",
            name(i)
        ));
    }
    if let Some(c) = cert.first_contact {
        failures.push(format!(
            "first certified contact: {} at t = {}, depth {:.3e}",
            name(c.obstacle),
            c.time,
            c.depth
        ));
    }
    if let Some((t0, t1, i)) = cert.first_undecided {
        failures.push(format!(
            "undecided: the clearance to {} over [{t0}, {t1}] could be neither certified positive nor shown negative",
            name(i)
        ));
    }
    if f.oracle_errors > 0 {
        failures.push(format!(
            "the oracle failed to answer {} queries",
            f.oracle_errors
        ));
    }
    failures
}

/// The report of a run from its tally: the failures in their fixed order (wall-time limit,
/// numerical failure,
/// timeout, first penetration, first certified contact, first undecided interval, oracle
/// errors, then the pass criteria of [`Report::judge`]), non-finite values replaced and
/// reported, the verdict judged; `wall_time_s` is left at 0 for the caller.
pub(crate) fn build_report<const D: usize>(r: &RunTally<'_, D>) -> Report
where
    ObstacleState<D>: Oracle<D>,
{
    let (world, f, monitor) = (r.world, r.findings, r.monitor);
    let dt = world.time.dt;
    let cert = &f.certificate;
    let certified = cert.certified_min_clearance.filter(|_| cert.intervals > 0);
    let name = |i: usize| monitor.name(i).to_string();
    let failures = failures(r);
    let mut report = Report {
        world: world.name.clone(),
        dimension: D,
        backend: r.backend.to_string(),
        perception: world
            .perception
            .map(|p| crate::world::PerceptionSpec::from_params(&p, dt)),
        steps: r.done_steps,
        dt,
        duration: world.time.duration,
        reached_goal: r.reached,
        time_to_goal: r.time_to_goal,
        final_distance: (r.state.position - world.goal).norm(),
        final_speed: r.state.velocity.norm(),
        final_approach_speed: {
            let e = r.state.position - world.goal;
            let d = e.norm();
            if d > 0.0 {
                -r.state.velocity.dot(&e) / d
            } else {
                0.0
            }
        },
        min_clearance: f.min_clearance.map(|(c, _)| c),
        min_clearance_obstacle: f.min_clearance.map(|(_, i)| name(i)),
        penetration_steps: f.penetration_steps,
        max_penetration_depth: f.max_penetration_depth,
        first_penetration_time: f.first_penetration.map(|(t, ..)| t),
        // A run of 0 steps certified no interval: it has no certified minimum (its instant's
        // contacts are still reported).
        certified_min_clearance: certified.map(|(c, _)| c),
        certified_min_clearance_obstacle: certified.map(|(_, i)| name(i)),
        certified_path: cert.certified_path.map(|p| p.as_str().to_string()),
        certified_intervals: cert.intervals,
        contact_intervals: cert.contact_intervals,
        undecided_intervals: cert.undecided_intervals,
        first_contact: cert.first_contact.map(|c| FirstContact {
            time: c.time,
            obstacle: name(c.obstacle),
            depth: c.depth,
            class: c.class.map(|k| k.name().to_string()),
            avoidable: "not checked".to_string(),
        }),
        bounds_intervals: cert.bounds_violations + cert.bounds_undecided,
        certificate_evaluations: cert.evaluations,
        left_bounds_steps: f.left_bounds_steps,
        closest_point_max_discrepancy: f.closest_point_max_discrepancy,
        closest_point_violations: f.crosscheck_violations,
        rapier_intersection_steps: r.engine.map(|_| f.engine_intersection_steps),
        rapier_oracle_disagreement_steps: r.engine.map(|_| f.engine_disagreement_steps),
        numerical_failure: r.numerical.clone(),
        max_input_norm: r.max_u,
        saturated_steps: r.saturated,
        path_length: r.path,
        social: Some(crate::sim::social::SocialMetrics {
            min_human_clearance: f.min_human_clearance.filter(|c| c.is_finite()),
            discomfort: f
                .min_human_clearance
                .filter(|_| f.samples > 0)
                .map(|_| f.discomfort_samples as f64 / f.samples as f64),
            path_irregularity: None,
            jerk: None,
        }),
        wall_time_s: 0.0,
        verdict: Verdict::Fail,
        failures,
    };
    let replaced = report.replace_non_finite();
    if !replaced.is_empty() {
        let what: Vec<String> = replaced.iter().map(|(n, v)| format!("{n} = {v}")).collect();
        let why = format!("numerical failure: non-finite {}", what.join(", "));
        report.numerical_failure.get_or_insert(why.clone());
        report.failures.insert(0, why);
    }
    // The cross-check's tolerance is the oracle's own accuracy: the widest certified interval.
    report.judge(f.closest_point_tolerance + 1e-12);
    report
}
