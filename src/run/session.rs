//! The simulation loop, one step at a time: the oracle at every sample, the certificate of
//! every step interval, and the run's report. [`run_with`](super::run_with) is this loop run to
//! its end; the Python binding's Gymnasium environment drives it from outside.
//!
//! A [`Session`] is built from a world, its obstacle list and a backend's stepper, with or
//! without a controller. Each call of [`Session::step`] (an external input `u`, held over the
//! step) or [`Session::step_controller`] (the session's controller at the step's start)
//! advances one step `[t_k, t_{k+1}]`: the backend moves the agent, the oracle checks it at
//! `t_{k+1}` and the certificate decides the interval; the call returns that step's
//! [`StepFindings`]. [`Session::report`] gives the run's [`Report`] at any time.
//!
//! The order of operations at each sample k: the oracle observes the agent, the drivers
//! (crowds, perception) advance over `[t_k, t_{k+1}]` (while a step remains), the controller
//! gives `u(t_k)`, the sample is recorded, the goal is checked, then the backend steps. An
//! external `u` takes the controller's place (and is held over the RK4 stages of the ODE
//! backend: a zero-order hold).

use nalgebra::SVector;

use super::deadline::Deadline;
use super::monitor::{Findings, Monitor};
use super::simulate::{RunOutcome, RunTally, Timing, build_report};
use super::stepper::Stepper;
use crate::geometry::{Obstacle, ObstacleState};
use crate::oracle::Oracle;
use crate::oracle::certificate::AgentPath;
use crate::output::{Report, Sample};
use crate::sim::Drivers;
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};
use crate::sim::ode::AgentState;
use crate::world::World;

/// Why a session ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// The agent is within the goal tolerance.
    Goal,
    /// The last step of the duration was taken.
    Duration,
    /// The controller or the backend failed (non-finite input or state, or an error); the
    /// message is the report's `numerical_failure`.
    Numerical(String),
    /// The wall-time limit passed ([`Session::set_deadline`]); the message is the report's
    /// first failure.
    WallTimeLimit(String),
}

/// What the oracle found over one step `[t0, t1]` (and at its end sample `t1`).
#[derive(Clone, Debug, PartialEq)]
pub struct StepFindings {
    /// Start of the step, s.
    pub t0: f64,
    /// End of the step (the time of the new state), s.
    pub t1: f64,
    /// Smallest signed clearance at `t1` to any obstacle or wall (`+∞` without any), m.
    pub clearance: f64,
    /// Whether the agent penetrates an obstacle or wall at `t1`.
    pub penetrating: bool,
    /// (obstacle, interval) pairs of this step with a certified contact.
    pub contact_intervals: u64,
    /// (obstacle, interval) pairs of this step left undecided by the certificate.
    pub undecided_intervals: u64,
    /// Whether the certificate found the agent's ball leaving the bounds (or could not decide)
    /// during this step.
    pub left_bounds: bool,
    /// Whether the physics engine reported an intersection at `t1` (`None` for the ODE
    /// backend).
    pub engine_intersection: Option<bool>,
    /// `‖P(t1) − Pf‖`, m.
    pub distance_to_goal: f64,
    /// Set when the run ended with this step.
    pub end: Option<End>,
}

impl StepFindings {
    /// A collision in this step: a penetration at `t1` or a certified contact in `[t0, t1]`.
    pub fn collision(&self) -> bool {
        self.penetrating || self.contact_intervals > 0
    }
}

/// A controller that returns the same `u` at every call (an external input held over a step).
struct Held<const D: usize>(SVector<f64, D>);

impl<const D: usize> Controller<D> for Held<D> {
    fn control(
        &mut self,
        _t: f64,
        _position: &SVector<f64, D>,
        _velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        Ok(ControlOutput::new(self.0))
    }
}

fn finite<const D: usize>(v: &SVector<f64, D>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The controller of a session: owned (`Box<dyn Controller<D>>`, `'c = 'static`) or borrowed
/// for `'c` (a `&mut dyn Controller<D>` boxed, as [`run_with`](super::run_with) does).
pub type SessionController<'c, const D: usize> = Box<dyn Controller<D> + 'c>;

/// A run advanced one step at a time (see the module documentation).
pub struct Session<'c, const D: usize> {
    world: World<D>,
    controller: Option<SessionController<'c, D>>,
    stepper: Box<dyn Stepper<D>>,
    monitor: Monitor<D>,
    drivers: Drivers<D>,
    state: AgentState<D>,
    /// Index of the current sample (time `k·dt`).
    k: u64,
    steps: u64,
    samples: Vec<Sample<D>>,
    diagnostics: Vec<Diagnostics>,
    timing: Timing,
    /// Clearance of the current sample (observed, not yet recorded as a sample).
    clearance: f64,
    engine: Option<bool>,
    max_u: f64,
    saturated: u64,
    effort: f64,
    path: f64,
    time_to_goal: Option<f64>,
    end: Option<End>,
    deadline: Deadline,
    /// Whether each step interval is certified (on unless [`Session::set_certificate`]).
    certify: bool,
}

impl<'c, const D: usize> Session<'c, D>
where
    ObstacleState<D>: Oracle<D>,
{
    /// A session of `world` watching `obstacles` (walls included) through `stepper`, driven
    /// by `controller` (for [`Session::step_controller`]) or by external inputs, with the
    /// `drivers` advanced at each sample before the control is taken; the oracle observes the
    /// initial state at once. A world whose agent starts at the goal ends at once.
    pub fn new(
        world: &World<D>,
        controller: Option<SessionController<'c, D>>,
        obstacles: Vec<(String, Obstacle<D>)>,
        drivers: Drivers<D>,
        stepper: Box<dyn Stepper<D>>,
    ) -> Self {
        let steps = world.time.steps();
        let mut monitor = Monitor::new(obstacles, world.agent.radius, world.bounds);
        let state = world.initial_state();
        let clock = std::time::Instant::now();
        let clearance = monitor.observe(0, 0.0, &state.position, None);
        let timing = Timing {
            oracle_s: clock.elapsed().as_secs_f64(),
            ..Timing::default()
        };
        let mut s = Self {
            world: world.clone(),
            controller,
            stepper,
            monitor,
            drivers,
            state,
            k: 0,
            steps,
            samples: Vec::with_capacity(steps as usize + 1),
            diagnostics: Vec::with_capacity(steps as usize + 1),
            timing,
            clearance,
            engine: None,
            max_u: 0.0,
            saturated: 0,
            effort: 0.0,
            path: 0.0,
            time_to_goal: None,
            end: None,
            deadline: Deadline::none(),
            certify: true,
        };
        if s.at_goal() && s.controller.is_none() {
            s.close_without_controller(End::Goal);
        }
        s.advance_drivers();
        s
    }

    /// Advances the drivers to the current step's interval, while one remains.
    fn advance_drivers(&mut self) {
        if self.end.is_none() && self.k < self.steps && !self.drivers.is_empty() {
            let clock = std::time::Instant::now();
            self.drivers
                .advance(self.time(), self.world.time.dt, &self.state);
            self.timing.physics_s += clock.elapsed().as_secs_f64();
        }
    }

    /// The world of the session.
    pub fn world(&self) -> &World<D> {
        &self.world
    }

    /// The current time `k·dt`, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.world.time.dt
    }

    /// The number of steps taken.
    pub fn steps_taken(&self) -> u64 {
        self.k
    }

    /// The number of steps of the whole duration.
    pub fn total_steps(&self) -> u64 {
        self.steps
    }

    /// The agent's current state.
    pub fn state(&self) -> &AgentState<D> {
        &self.state
    }

    /// The oracle's clearance at the current sample.
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// Why the run ended, once it has.
    pub fn end(&self) -> Option<&End> {
        self.end.as_ref()
    }

    /// The watched obstacles (walls included) with their names.
    pub fn obstacles(&self) -> &[(String, Obstacle<D>)] {
        self.monitor.obstacles()
    }

    /// The samples recorded so far (one per step taken; the final one once the run ended).
    pub fn samples(&self) -> &[Sample<D>] {
        &self.samples
    }

    fn at_goal(&self) -> bool {
        (self.state.position - self.world.goal).norm() <= self.world.goal_tolerance
    }

    fn numerical(&self, why: impl std::fmt::Display) -> End {
        End::Numerical(format!(
            "numerical failure at t = {} (step {}): {why}",
            self.time(),
            self.k
        ))
    }

    /// The control at the current sample from the session's controller, checked finite.
    fn evaluate(&mut self) -> Result<ControlOutput<D>, End> {
        let clock = std::time::Instant::now();
        let (t, p, v) = (self.time(), self.state.position, self.state.velocity);
        let out = match self.controller.as_mut() {
            Some(c) => c.control(t, &p, &v),
            None => Err(ControlError::msg("the session has no controller")),
        };
        self.timing.controller_s += clock.elapsed().as_secs_f64();
        match out {
            Ok(o) if finite(&o.u) => Ok(o),
            Ok(o) => Err(self.numerical(format!("non-finite control {:?}", o.u.as_slice()))),
            Err(e) => Err(self.numerical(e)),
        }
    }

    /// Records the current sample with the control `out`.
    fn record(&mut self, out: &ControlOutput<D>) {
        self.samples.push(Sample {
            t: self.time(),
            position: self.state.position,
            velocity: self.state.velocity,
            control: out.u,
            clearance: self.clearance,
        });
        self.diagnostics.push(out.diagnostics);
        self.max_u = self.max_u.max(out.u.norm());
        if out.saturated {
            self.saturated += 1;
        }
    }

    /// Ends the run at the current sample: with a controller, its last control is recorded;
    /// an error there makes the end a numerical failure.
    fn close(&mut self, end: End) {
        if self.controller.is_some() {
            match self.evaluate() {
                Ok(out) => {
                    self.record(&out);
                    self.end = Some(if self.at_goal() { End::Goal } else { end });
                }
                Err(failure) => {
                    self.record_zero();
                    self.end = Some(failure);
                }
            }
        } else {
            self.close_without_controller(end);
        }
        if self.end == Some(End::Goal) {
            self.time_to_goal = Some(self.time());
        }
    }

    fn close_without_controller(&mut self, end: End) {
        self.record_zero();
        if end == End::Goal {
            self.time_to_goal = Some(self.time());
        }
        self.end = Some(end);
    }

    fn record_zero(&mut self) {
        self.samples.push(Sample {
            t: self.time(),
            position: self.state.position,
            velocity: self.state.velocity,
            control: SVector::zeros(),
            clearance: self.clearance,
        });
        self.diagnostics.push(Diagnostics::new());
    }

    /// Stops the session at `deadline`: the first step asked for after it has passed ends the
    /// run ([`End::WallTimeLimit`]) at the current sample, as `run_with_deadline` does.
    pub fn set_deadline(&mut self, deadline: Deadline) {
        self.deadline = deadline;
    }

    /// Turns the continuous-time certificate of the step intervals on (the default) or off;
    /// off, the oracle still checks every sample, and the report's certificate counts only
    /// the intervals certified while it was on.
    pub fn set_certificate(&mut self, on: bool) {
        self.certify = on;
    }

    /// Ends the run at the current sample if the deadline has passed.
    fn past_deadline(&mut self) -> Option<StepFindings> {
        let why = self.deadline.check(self.time(), self.k)?;
        self.record_zero();
        self.end = Some(End::WallTimeLimit(why));
        Some(self.findings_without_step())
    }

    /// Advances one step with the session's controller evaluated at the step's start; `None`
    /// once the run has ended.
    pub fn step_controller(&mut self) -> Option<StepFindings> {
        if self.end.is_some() {
            return None;
        }
        if let Some(f) = self.past_deadline() {
            return Some(f);
        }
        match self.evaluate() {
            Ok(out) => Some(self.advance(out, false)),
            Err(failure) => {
                self.record_zero();
                self.end = Some(failure);
                Some(self.findings_without_step())
            }
        }
    }

    /// Advances one step with the external input `u` (an acceleration, held over the step);
    /// `None` once the run has ended. A non-finite `u` ends the run as a numerical failure.
    pub fn step(&mut self, u: &SVector<f64, D>) -> Option<StepFindings> {
        if self.end.is_some() {
            return None;
        }
        if let Some(f) = self.past_deadline() {
            return Some(f);
        }
        if !finite(u) {
            let failure = self.numerical(format!("non-finite control {:?}", u.as_slice()));
            self.record_zero();
            self.end = Some(failure);
            return Some(self.findings_without_step());
        }
        Some(self.advance(ControlOutput::new(*u), true))
    }

    /// The findings of a step that could not be taken (the run ended at `t_k`).
    fn findings_without_step(&self) -> StepFindings {
        let t = self.time();
        StepFindings {
            t0: t,
            t1: t,
            clearance: self.clearance,
            penetrating: self.clearance < 0.0,
            contact_intervals: 0,
            undecided_intervals: 0,
            left_bounds: false,
            engine_intersection: self.engine,
            distance_to_goal: (self.state.position - self.world.goal).norm(),
            end: self.end.clone(),
        }
    }

    fn advance(&mut self, out: ControlOutput<D>, external: bool) -> StepFindings {
        self.record(&out);
        let dt = self.world.time.dt;
        let t0 = self.time();
        // The goal is checked at the sample, before stepping.
        if self.at_goal() {
            self.time_to_goal = Some(t0);
            self.end = Some(End::Goal);
            return self.findings_without_step();
        }
        if self.k == self.steps {
            self.end = Some(End::Duration);
            return self.findings_without_step();
        }
        let clock = std::time::Instant::now();
        let next = if external {
            let mut held = Held(out.u);
            self.stepper.step(&mut held, t0, dt, &self.state, &out.u)
        } else {
            let c = self.controller.as_mut().expect("a controller steps");
            self.stepper.step(c.as_mut(), t0, dt, &self.state, &out.u)
        };
        self.timing.physics_s += clock.elapsed().as_secs_f64();
        let next = match next {
            Ok(n) if finite(&n.position) && finite(&n.velocity) => n,
            Ok(_) => {
                self.end = Some(self.numerical("non-finite state after the step"));
                return self.findings_without_step();
            }
            Err(e) => {
                self.end = Some(self.numerical(e));
                return self.findings_without_step();
            }
        };
        let t1 = (self.k + 1) as f64 * dt;
        if self.certify {
            self.monitor.observe_step(
                AgentPath::new(
                    self.stepper.in_step(),
                    t0,
                    t1,
                    (self.state.position, self.state.velocity),
                    (next.position, next.velocity),
                )
                .with_acceleration_bound(self.world.agent.max_input),
            );
        }
        self.effort += out.u.norm_squared() * dt;
        self.path += (next.position - self.state.position).norm();
        self.state = next;
        self.k += 1;
        let pen_before = self.monitor.findings.penetration_steps;
        let cert_before = self.certificate_counts();
        // The engine's flag after this step is compared with the oracle at `t1`.
        self.engine = self.stepper.engine_intersection();
        let clock = std::time::Instant::now();
        self.clearance = self
            .monitor
            .observe(self.k, t1, &self.state.position, self.engine);
        self.timing.oracle_s += clock.elapsed().as_secs_f64();
        let cert_after = self.certificate_counts();
        let penetrating = self.monitor.findings.penetration_steps > pen_before;
        // The drivers advance over the next step before the control at this sample is taken,
        // whether or not the run ends here.
        self.advance_drivers();
        if self.at_goal() {
            self.close(End::Goal);
        } else if self.k == self.steps {
            self.close(End::Duration);
        }
        StepFindings {
            t0,
            t1,
            clearance: self.clearance,
            penetrating,
            contact_intervals: cert_after.0 - cert_before.0,
            undecided_intervals: cert_after.1 - cert_before.1,
            left_bounds: cert_after.2 > cert_before.2,
            engine_intersection: self.engine,
            distance_to_goal: (self.state.position - self.world.goal).norm(),
            end: self.end.clone(),
        }
    }

    /// (contact, undecided, bounds) interval counts of the certificate so far.
    fn certificate_counts(&self) -> (u64, u64, u64) {
        let c = &self.monitor.certifier.findings;
        (
            c.contact_intervals,
            c.undecided_intervals,
            c.bounds_violations + c.bounds_undecided,
        )
    }

    /// The findings of the oracle so far. Before the first step they hold the checks of the
    /// initial sample only (the certificate starts with the first interval).
    pub fn findings(&mut self) -> Findings {
        if self.k == 0 && self.end.is_none() {
            self.monitor.findings.clone()
        } else {
            self.monitor.finish(self.time())
        }
    }

    /// The report of the run so far: once the run has ended, the run's report (with `wall_time_s` the time spent in the session's steps); before, the verdict is a
    /// failure saying where the run stands.
    pub fn report(&mut self) -> Report {
        let f = self.findings();
        let numerical = match &self.end {
            Some(End::Numerical(why)) => Some(why.clone()),
            _ => None,
        };
        let mut report = build_report(&RunTally {
            world: &self.world,
            monitor: &self.monitor,
            findings: &f,
            backend: self.stepper.name(),
            engine: self.stepper.engine_intersection(),
            done_steps: self.k,
            state: &self.state,
            reached: self.end == Some(End::Goal),
            time_to_goal: self.time_to_goal,
            numerical,
            wall_time_limit: match &self.end {
                Some(End::WallTimeLimit(why)) => Some(why.clone()),
                _ => None,
            },
            last_clearance: self.clearance,
            unfinished: self.end.is_none().then_some(self.steps),
            max_u: self.max_u,
            saturated: self.saturated,
            path: self.path,
        });
        report.wall_time_s =
            self.timing.controller_s + self.timing.oracle_s + self.timing.physics_s;
        if let Some(social) = &mut report.social {
            let v: Vec<SVector<f64, D>> = self.samples.iter().map(|s| s.velocity).collect();
            social.path_irregularity =
                crate::sim::social::path_irregularity(&v, report.path_length);
            social.jerk = crate::sim::social::mean_squared_jerk(&v, self.world.time.dt);
        }
        report
    }

    /// Runs the session to its end with its controller and returns the outcome (the samples,
    /// findings and report).
    pub fn run_to_end(mut self) -> RunOutcome<D> {
        while self.step_controller().is_some() {}
        self.into_outcome()
    }

    /// The outcome of the run so far (see [`Session::report`]).
    pub fn into_outcome(mut self) -> RunOutcome<D> {
        let report = self.report();
        let findings = self.findings();
        RunOutcome {
            report,
            obstacles: self.monitor.obstacles().to_vec(),
            samples: self.samples,
            findings,
            control_effort: self.effort,
            timing: self.timing,
            diagnostics: self.diagnostics,
        }
    }
}
