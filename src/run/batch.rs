//! Reinforcement-learning environments over [`Session`]s: one environment ([`Env`]) and a
//! batch of them stepped together across threads ([`Batch`]), with normalised, bounded
//! observations and actions and next-step autoreset. The Python package's `cavf.gym` is a thin
//! layer over these types (`docs/python.md`).
//!
//! **Action** `a ∈ [-1, 1]^D`: each component is clipped into `[-1, 1]`, scaled by the action
//! bound (`u = a · action_bound`, m/s²), and, when the world bounds its input (`max_input`, a
//! bound on `‖u‖`), saturated to that norm. The step reports whether the applied `u` differs
//! from `a · action_bound` (`clipped`).
//!
//! **Observation**, every entry clipped into `[-1, 1]` (the length scale `L` and the speed
//! scale `S` are [`EnvConfig`]'s):
//!
//! - `(Pf − P) / L` (D), `V / S` (D), `t / duration` (1);
//! - for each of the `k` obstacles (walls included) nearest to the agent's center by the
//!   signed distance of their boundary: `present` (1; an empty slot is all zeros), the
//!   clearance `(d − r) / L` (1), the closest boundary point `(P^c − P) / L` (D), the center
//!   `(c − P) / L` (D), the relative velocity `(ċ − V) / S` (D), the semi-axes `/ L` (D) and
//!   the rotation matrix (D·D, row-major).
//!
//! **Reward**: the progress toward the goal over the step (m), plus `goal_reward` at the goal
//! and `collision_reward` at a collision. **Terminated** at the goal, a collision (a
//! penetration at the sample or a certified contact in the step) or a numerical failure;
//! **truncated** at the end of the duration.
//!
//! A batch steps its environments on `threads` threads; each thread owns its environments
//! (sessions hold a backend's engine and are built and stepped on one thread), and the
//! caller's thread steps the first share. With `autoreset`, an environment that ended at the
//! last step is reset at the next one (its action ignored, reward 0, `autoreset` set), as
//! Gymnasium's next-step autoreset mode does.

use std::any::Any;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

use nalgebra::SVector;

use super::backend::{BackendFor, BackendKind};
use super::session::{End, Session};
use super::setup::controller_for;
use super::simulate::RunOptions;
use crate::geometry::ObstacleState;
use crate::oracle::Oracle;
use crate::output::Report;
use crate::rng::Rng;
use crate::world::{AnyWorld, World};

/// A world drawn from a seed (a campaign spec's generator), or an error message.
pub type Draw<const D: usize> = dyn Fn(u64) -> Result<World<D>, String> + Send + Sync;

/// Where an environment's worlds come from.
#[derive(Clone)]
pub enum Source<const D: usize> {
    /// One world, restarted at every reset.
    Fixed(Box<World<D>>),
    /// A world drawn at every reset from its world seed.
    Drawn(Arc<Draw<D>>),
}

/// The settings of an environment (see the module documentation).
#[derive(Clone, Copy, Debug)]
pub struct EnvConfig {
    /// The backend of the sessions.
    pub backend: BackendKind,
    /// How many nearest obstacles the observation holds.
    pub k: usize,
    /// `u` (m/s²) of the action 1 on an axis.
    pub action_bound: f64,
    /// The length scale `L` of the observation, m.
    pub length_scale: f64,
    /// The speed scale `S` of the observation, m/s.
    pub speed_scale: f64,
    /// Reward at the goal.
    pub goal_reward: f64,
    /// Reward at a collision.
    pub collision_reward: f64,
    /// Whether every step interval is certified in continuous time.
    pub certificate: bool,
    /// Whether a step after the end resets the environment (else it is an error).
    pub autoreset: bool,
}

/// Default action bound where the world's input is unbounded, m/s².
pub const DEFAULT_ACTION_BOUND: f64 = 10.0;

impl EnvConfig {
    /// The defaults for worlds like `world`: the action bound is its `max_input` (else
    /// [`DEFAULT_ACTION_BOUND`]); `L` is the largest side of its bounds, else twice the
    /// distance from start to goal (1 m if they coincide); `S = √(2 · action_bound · L)`, the
    /// speed reached from rest over `L` at the action bound. 3 obstacles, rewards 1 and −1, the
    /// certificate on, no autoreset.
    pub fn defaults_for<const D: usize>(world: &World<D>, backend: BackendKind) -> Self {
        let action_bound = world.agent.max_input.unwrap_or(DEFAULT_ACTION_BOUND);
        let length_scale = match &world.bounds {
            Some(b) => (b.max - b.min).max(),
            None => 2.0 * (world.goal - world.agent.position).norm(),
        };
        let length_scale = if length_scale > 0.0 {
            length_scale
        } else {
            1.0
        };
        Self {
            backend,
            k: 3,
            action_bound,
            length_scale,
            speed_scale: (2.0 * action_bound * length_scale).sqrt(),
            goal_reward: 1.0,
            collision_reward: -1.0,
            certificate: true,
            autoreset: false,
        }
    }

    /// The width of one obstacle's slot in the observation.
    pub fn slot_width(dimension: usize) -> usize {
        2 + 4 * dimension + dimension * dimension
    }

    /// The length of the observation of a `dimension`-D world.
    pub fn observation_size(&self, dimension: usize) -> usize {
        2 * dimension + 1 + self.k * Self::slot_width(dimension)
    }

    /// Checks the settings; the message names the offending one.
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("action_bound", self.action_bound),
            ("length_scale", self.length_scale),
            ("speed_scale", self.speed_scale),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be finite and > 0, got {v}"));
            }
        }
        if !(self.goal_reward.is_finite() && self.collision_reward.is_finite()) {
            return Err("the rewards must be finite".into());
        }
        Ok(())
    }
}

/// Why an episode ended, as a small code (for arrays): 0 not ended.
pub mod end_code {
    /// Not ended.
    pub const NONE: u8 = 0;
    /// The goal.
    pub const GOAL: u8 = 1;
    /// The end of the duration.
    pub const DURATION: u8 = 2;
    /// A numerical failure.
    pub const NUMERICAL: u8 = 3;
    /// The wall-time limit.
    pub const WALL_TIME: u8 = 4;
}

/// What one step (or reset) of an environment gives besides the observation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvStep {
    /// The reward.
    pub reward: f64,
    /// The episode ended (goal, collision, numerical failure).
    pub terminated: bool,
    /// The episode was cut at the end of the duration.
    pub truncated: bool,
    /// The time of the new state, s.
    pub t: f64,
    /// The oracle's clearance at the new state, m.
    pub clearance: f64,
    /// A penetration at the new state or a certified contact in the step.
    pub collision: bool,
    /// Certified contact intervals in the step.
    pub contact_intervals: u64,
    /// Intervals the certificate left undecided in the step.
    pub undecided_intervals: u64,
    /// The agent's ball left the bounds (or could not be shown inside) in the step.
    pub left_bounds: bool,
    /// `‖P − Pf‖`, m.
    pub distance_to_goal: f64,
    /// The applied input differs from `a · action_bound` (clipping or saturation).
    pub clipped: bool,
    /// The environment was reset by this call (a reset, or an autoreset in a step).
    pub reset: bool,
    /// Why the episode ended ([`end_code`]).
    pub end: u8,
    /// The world seed of the episode (drawn worlds; 0 for a fixed world).
    pub world_seed: u64,
}

/// One environment: a session of the current episode and the generator of its world seeds.
pub struct Env<const D: usize> {
    session: Option<Session<'static, D>>,
    rng: Rng,
    distance: f64,
    world_seed: u64,
    /// The inputs applied in this episode (to rebuild the episode: [`Env::replay`]).
    inputs: Vec<SVector<f64, D>>,
    ended: bool,
}

/// The typed world of dimension `D` in `w`, if it has that dimension.
pub fn typed<const D: usize>(w: AnyWorld) -> Option<World<D>> {
    let b: Box<dyn Any> = match w {
        AnyWorld::Two(w) => Box::new(w),
        AnyWorld::Three(w) => Box::new(w),
    };
    b.downcast::<World<D>>().ok().map(|w| *w)
}

impl<const D: usize> Env<D>
where
    World<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    /// An environment whose world seeds are drawn from `seed` (not yet reset).
    pub fn new(seed: u64) -> Self {
        Self {
            session: None,
            rng: Rng::from_seed(seed),
            distance: 0.0,
            world_seed: 0,
            inputs: Vec::new(),
            ended: false,
        }
    }

    /// Starts an episode: reseeds the generator with `seed` if given, then takes the world of
    /// `world_seed` (drawn from the generator if `None`; ignored for a fixed world); writes
    /// the observation into `obs`.
    pub fn reset(
        &mut self,
        source: &Source<D>,
        cfg: &EnvConfig,
        seed: Option<u64>,
        world_seed: Option<u64>,
        obs: &mut [f64],
    ) -> Result<EnvStep, String> {
        if let Some(s) = seed {
            self.rng = Rng::from_seed(s);
        }
        let world = match source {
            Source::Fixed(w) => {
                self.world_seed = 0;
                (**w).clone()
            }
            Source::Drawn(draw) => {
                // 62 bits: the seed is exact as a Python int and as an f64-free JSON number.
                self.world_seed = world_seed.unwrap_or_else(|| self.rng.next_u64() >> 2);
                draw(self.world_seed)?
            }
        };
        let options = RunOptions {
            backend: cfg.backend,
            contacts: false,
        };
        let (_, obstacles, drivers) = controller_for(&world).map_err(|e| e.to_string())?;
        let stepper = world
            .stepper(&obstacles, &options)
            .map_err(|e| e.to_string())?;
        let mut session = Session::new(&world, None, obstacles, drivers, stepper);
        session.set_certificate(cfg.certificate);
        self.distance = (session.state().position - world.goal).norm();
        self.inputs.clear();
        self.ended = session.end().is_some();
        observe(&session, cfg, obs);
        let st = EnvStep {
            t: 0.0,
            clearance: session.clearance(),
            distance_to_goal: self.distance,
            reset: true,
            world_seed: self.world_seed,
            ..EnvStep::default()
        };
        self.session = Some(session);
        Ok(st)
    }

    /// One step with the action `action` (D numbers, see the module documentation); with
    /// `cfg.autoreset`, a step after the end resets instead.
    pub fn step(
        &mut self,
        source: &Source<D>,
        cfg: &EnvConfig,
        action: &[f64],
        obs: &mut [f64],
    ) -> Result<EnvStep, String> {
        if self.ended && cfg.autoreset {
            return self.reset(source, cfg, None, None, obs);
        }
        let session = self.session.as_ref().ok_or("call reset() before step()")?;
        let mut u = SVector::<f64, D>::zeros();
        let mut clipped = false;
        for (j, a) in action.iter().enumerate().take(D) {
            let c = a.clamp(-1.0, 1.0);
            clipped |= c != *a;
            u[j] = c * cfg.action_bound;
        }
        if let Some(m) = session.world().agent.max_input {
            let n = u.norm();
            if n > m {
                u *= m / n;
                clipped = true;
            }
        }
        let mut st = self.input(cfg, &u, obs)?;
        st.clipped = clipped;
        Ok(st)
    }

    /// One step with the input `u` (m/s²) as given: no clipping, no saturation.
    pub fn input(
        &mut self,
        cfg: &EnvConfig,
        u: &SVector<f64, D>,
        obs: &mut [f64],
    ) -> Result<EnvStep, String> {
        let session = self.session.as_mut().ok_or("call reset() before step()")?;
        let f = session
            .step(u)
            .ok_or("the episode has ended: call reset()")?;
        self.inputs.push(*u);
        let mut reward = self.distance - f.distance_to_goal;
        self.distance = f.distance_to_goal;
        let end = match &f.end {
            None => end_code::NONE,
            Some(End::Goal) => end_code::GOAL,
            Some(End::Duration) => end_code::DURATION,
            Some(End::Numerical(_)) => end_code::NUMERICAL,
            Some(End::WallTimeLimit(_)) => end_code::WALL_TIME,
        };
        if end == end_code::GOAL {
            reward += cfg.goal_reward;
        }
        if f.collision() {
            reward += cfg.collision_reward;
        }
        let terminated = end == end_code::GOAL || end == end_code::NUMERICAL || f.collision();
        let truncated = !terminated && end != end_code::NONE;
        self.ended = terminated || truncated;
        observe(session, cfg, obs);
        Ok(EnvStep {
            reward,
            terminated,
            truncated,
            t: f.t1,
            clearance: f.clearance,
            collision: f.collision(),
            contact_intervals: f.contact_intervals,
            undecided_intervals: f.undecided_intervals,
            left_bounds: f.left_bounds,
            distance_to_goal: f.distance_to_goal,
            clipped: false,
            reset: false,
            end,
            world_seed: self.world_seed,
        })
    }

    /// The inputs applied in this episode, in order.
    pub fn inputs(&self) -> &[SVector<f64, D>] {
        &self.inputs
    }

    /// Rebuilds an episode: resets to `world_seed` and applies `inputs` (an episode's
    /// [`Env::inputs`]); the same world, backend and inputs give the same state bit for bit.
    pub fn replay(
        &mut self,
        source: &Source<D>,
        cfg: &EnvConfig,
        world_seed: u64,
        inputs: &[SVector<f64, D>],
        obs: &mut [f64],
    ) -> Result<(), String> {
        self.reset(source, cfg, None, Some(world_seed), obs)?;
        for u in inputs {
            self.input(cfg, u, obs)?;
        }
        Ok(())
    }

    /// The session of the current episode.
    pub fn session(&self) -> Option<&Session<'static, D>> {
        self.session.as_ref()
    }

    /// The session of the current episode, mutably (its findings and report need it).
    pub fn session_mut(&mut self) -> Option<&mut Session<'static, D>> {
        self.session.as_mut()
    }

    /// The report of the current episode so far.
    pub fn report(&mut self) -> Option<Report> {
        self.session.as_mut().map(Session::report)
    }

    /// Whether the episode has ended.
    pub fn ended(&self) -> bool {
        self.ended
    }
}

/// Writes the observation of `session` into `obs` (see the module documentation).
pub fn observe<const D: usize>(session: &Session<'static, D>, cfg: &EnvConfig, obs: &mut [f64])
where
    ObstacleState<D>: Oracle<D>,
{
    let (l, s) = (cfg.length_scale, cfg.speed_scale);
    let w = session.world();
    let st = session.state();
    let p = st.position;
    let mut i = 0;
    let mut put = |x: f64, i: &mut usize| {
        obs[*i] = x.clamp(-1.0, 1.0);
        *i += 1;
    };
    for j in 0..D {
        put((w.goal[j] - p[j]) / l, &mut i);
    }
    for j in 0..D {
        put(st.velocity[j] / s, &mut i);
    }
    put(session.time() / w.time.duration, &mut i);
    let t = session.time();
    let mut near: Vec<(f64, SVector<f64, D>, ObstacleState<D>)> = session
        .obstacles()
        .iter()
        .filter(|(_, o)| o.present(t))
        .map(|(_, o)| {
            let state = o.at(t);
            let pr = state.project(&p);
            (pr.signed_distance, pr.point, state)
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    for slot in 0..cfg.k {
        let Some((d, pc, o)) = near.get(slot) else {
            for _ in 0..EnvConfig::slot_width(D) {
                put(0.0, &mut i);
            }
            continue;
        };
        put(1.0, &mut i);
        put((d - w.agent.radius) / l, &mut i);
        for j in 0..D {
            put((pc[j] - p[j]) / l, &mut i);
        }
        for j in 0..D {
            put((o.center[j] - p[j]) / l, &mut i);
        }
        for j in 0..D {
            put((o.velocity[j] - st.velocity[j]) / s, &mut i);
        }
        for j in 0..D {
            put(o.semi_axes[j] / l, &mut i);
        }
        for r in 0..D {
            for c in 0..D {
                put(o.rotation[(r, c)], &mut i);
            }
        }
    }
}

/// A share of a batch's environments, owned by one thread.
struct Shard<const D: usize> {
    envs: Vec<Env<D>>,
    source: Source<D>,
    cfg: EnvConfig,
}

impl<const D: usize> Shard<D>
where
    World<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    fn run(&mut self, cmd: &Cmd, obs: &mut [f64], out: &mut [EnvStep]) -> Result<(), String> {
        let n = self.cfg.observation_size(D);
        for (i, env) in self.envs.iter_mut().enumerate() {
            let o = &mut obs[i * n..(i + 1) * n];
            out[i] = match cmd {
                Cmd::Reset { seeds, world_seeds } => {
                    env.reset(&self.source, &self.cfg, seeds[i], world_seeds[i], o)?
                }
                Cmd::Step { actions } => {
                    env.step(&self.source, &self.cfg, &actions[i * D..(i + 1) * D], o)?
                }
            };
        }
        Ok(())
    }
}

/// A command to a shard: per environment of the shard.
enum Cmd {
    Reset {
        seeds: Vec<Option<u64>>,
        world_seeds: Vec<Option<u64>>,
    },
    Step {
        actions: Vec<f64>,
    },
}

type Reply = Result<(Vec<f64>, Vec<EnvStep>), String>;

/// A worker thread and its channels.
struct Worker {
    commands: Sender<Cmd>,
    replies: Receiver<Reply>,
    handle: Option<std::thread::JoinHandle<()>>,
    len: usize,
}

/// `num_envs` environments stepped together on `threads` threads (see the module
/// documentation); actions, observations and results are flat arrays, environment-major.
pub struct Batch<const D: usize> {
    local: Shard<D>,
    workers: Vec<Worker>,
    cfg: EnvConfig,
    num_envs: usize,
}

impl<const D: usize> Batch<D>
where
    World<D>: BackendFor<D> + Send + 'static,
    ObstacleState<D>: Oracle<D>,
{
    /// `num_envs` environments of `source` on `threads` threads (at least 1, at most one
    /// per environment); environment `i` draws its world seeds from `seed + i`.
    pub fn new(
        source: Source<D>,
        cfg: EnvConfig,
        num_envs: usize,
        threads: usize,
        seed: u64,
    ) -> Result<Self, String> {
        cfg.check()?;
        if num_envs == 0 {
            return Err("num_envs must be ≥ 1".into());
        }
        let threads = threads.clamp(1, num_envs);
        let envs = |lo: usize, hi: usize| -> Vec<Env<D>> {
            (lo..hi)
                .map(|i| Env::new(seed.wrapping_add(i as u64)))
                .collect()
        };
        let bounds: Vec<usize> = (0..=threads).map(|t| t * num_envs / threads).collect();
        let local = Shard {
            envs: envs(bounds[0], bounds[1]),
            source: source.clone(),
            cfg,
        };
        let mut workers = Vec::new();
        for t in 1..threads {
            let (lo, hi) = (bounds[t], bounds[t + 1]);
            let (commands, rx) = channel::<Cmd>();
            let (tx, replies) = channel::<Reply>();
            let source = source.clone();
            let handle = std::thread::Builder::new()
                .name(format!("cavf-batch-{t}"))
                .spawn(move || {
                    let mut shard = Shard {
                        envs: (lo..hi)
                            .map(|i| Env::new(seed.wrapping_add(i as u64)))
                            .collect(),
                        source,
                        cfg,
                    };
                    let n = cfg.observation_size(D);
                    while let Ok(cmd) = rx.recv() {
                        let mut obs = vec![0.0; (hi - lo) * n];
                        let mut out = vec![EnvStep::default(); hi - lo];
                        let r = shard.run(&cmd, &mut obs, &mut out).map(|()| (obs, out));
                        if tx.send(r).is_err() {
                            break;
                        }
                    }
                })
                .map_err(|e| format!("cannot start a batch thread: {e}"))?;
            workers.push(Worker {
                commands,
                replies,
                handle: Some(handle),
                len: hi - lo,
            });
        }
        Ok(Self {
            local,
            workers,
            cfg,
            num_envs,
        })
    }

    /// The number of environments.
    pub fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// The settings.
    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }

    /// Resets every environment (`seeds[i]` reseeds environment `i`'s generator;
    /// `world_seeds[i]` picks its world): writes the observations (`num_envs × size`) and one
    /// [`EnvStep`] per environment.
    pub fn reset(
        &mut self,
        seeds: &[Option<u64>],
        world_seeds: &[Option<u64>],
        obs: &mut [f64],
        out: &mut [EnvStep],
    ) -> Result<(), String> {
        self.dispatch(
            |lo, hi| Cmd::Reset {
                seeds: seeds[lo..hi].to_vec(),
                world_seeds: world_seeds[lo..hi].to_vec(),
            },
            obs,
            out,
        )
    }

    /// Steps every environment with its action (`actions`: `num_envs × D`, row-major).
    pub fn step(
        &mut self,
        actions: &[f64],
        obs: &mut [f64],
        out: &mut [EnvStep],
    ) -> Result<(), String> {
        if actions.len() != self.num_envs * D {
            return Err(format!(
                "expected {} actions of {D} numbers, got {} numbers",
                self.num_envs,
                actions.len()
            ));
        }
        self.dispatch(
            |lo, hi| Cmd::Step {
                actions: actions[lo * D..hi * D].to_vec(),
            },
            obs,
            out,
        )
    }

    /// Sends each worker its share of the command, runs the local share, and gathers.
    fn dispatch(
        &mut self,
        make: impl Fn(usize, usize) -> Cmd,
        obs: &mut [f64],
        out: &mut [EnvStep],
    ) -> Result<(), String> {
        let n = self.cfg.observation_size(D);
        if obs.len() != self.num_envs * n || out.len() != self.num_envs {
            return Err("internal error: output buffers of the wrong size".into());
        }
        let mut lo = self.local.envs.len();
        for w in &self.workers {
            w.commands
                .send(make(lo, lo + w.len))
                .map_err(|_| "a batch thread has stopped")?;
            lo += w.len;
        }
        let m = self.local.envs.len();
        let local = self
            .local
            .run(&make(0, m), &mut obs[..m * n], &mut out[..m]);
        let mut lo = m;
        let mut first_error = local.err();
        for w in &self.workers {
            match w.replies.recv() {
                Ok(Ok((o, s))) => {
                    obs[lo * n..(lo + w.len) * n].copy_from_slice(&o);
                    out[lo..lo + w.len].copy_from_slice(&s);
                }
                Ok(Err(e)) => {
                    first_error.get_or_insert(e);
                }
                Err(_) => {
                    first_error.get_or_insert("a batch thread has stopped".into());
                }
            }
            lo += w.len;
        }
        first_error.map_or(Ok(()), Err)
    }
}

impl<const D: usize> Drop for Batch<D> {
    fn drop(&mut self) {
        for w in &mut self.workers {
            // Closing the command channel ends the worker's loop.
            let (dead, _) = channel();
            drop(std::mem::replace(&mut w.commands, dead));
            if let Some(h) = w.handle.take() {
                let _ = h.join();
            }
        }
    }
}
