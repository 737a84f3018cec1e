//! The social force model of Helbing & Molnár, "Social force model for pedestrian dynamics",
//! Phys. Rev. E 51, 4282 (1995), with the elliptical specification of the repulsion.
//!
//! Equation numbers are the paper's. Pedestrian α walks to its next goal `r_α^k` along
//! `e_α = (r_α^k − r_α)/‖r_α^k − r_α‖` (eq. (1)), and its acceleration is the sum (eq. (8))
//!
//! - the driving term `(v_α⁰ e_α − v_α)/τ_α` (eq. (2));
//! - the repulsion of every other pedestrian β, `f_αβ = −∇_r V(b(r))` with `r = r_α − r_β`,
//!   `V(b) = V⁰ exp(−b/σ)` and the semi-minor axis `b` of the ellipse around β stretched along
//!   β's step: `2b = √((‖r‖ + ‖r − v_β Δt e_β‖)² − (v_β Δt)²)` (eqs. (3), (4));
//! - the repulsion of each wall B of the world's box, `F_αB = −∇_r U(‖r_αB‖)` with
//!   `U = U⁰ exp(−‖r_αB‖/R)` and `r_αB` from the wall's nearest point to α (eq. (5));
//! - optionally, the repulsion of the agent, as of a pedestrian walking with the agent's velocity
//!   and a strength of its own;
//!
//! each repulsion `f` weighted by the field of view `w(e_α, −f) = 1` if `e_α·(−f) ≥ ‖f‖ cos φ`,
//! `c` otherwise (eq. (7)). The attraction terms and the fluctuations of the paper (eqs. (6),
//! (9)) are left out: the crowd is deterministic. The velocity is capped at `v_max = 1.3 v⁰`
//! (eq. (11)). The model is planar: in a 3D world it acts on the horizontal (x, y) components.
//!
//! Integration: semi-implicit Euler at the world's dt ([`SocialForce::step`]).

use nalgebra::Vector2;

use super::neighbours::{self, CellList};

/// The model's parameters (defaults: the paper's values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SocialForceParams {
    /// Relaxation time `τ`, s (0.5).
    pub tau: f64,
    /// Pedestrian repulsion strength `V⁰_αβ`, m²/s² (2.1).
    pub strength: f64,
    /// Pedestrian repulsion range `σ`, m (0.3).
    pub sigma: f64,
    /// Wall repulsion strength `U⁰_αB`, m²/s² (10).
    pub wall_strength: f64,
    /// Wall repulsion range `R`, m (0.2).
    pub wall_range: f64,
    /// The step time `Δt` of the elliptical specification, s (2).
    pub step_time: f64,
    /// `cos φ`, with `2φ` the angle of the field of view (`2φ = 200°`).
    pub cos_phi: f64,
    /// The weight `c` of what lies outside the field of view (0.5).
    pub outside_weight: f64,
    /// The speed cap as a multiple of the desired speed, `v_max = 1.3 v⁰`.
    pub max_speed_factor: f64,
    /// A pedestrian has reached its goal when within this distance, m.
    pub arrival_radius: f64,
    /// Pairs whose `b` is certainly beyond this value are skipped (their force is below
    /// `(V⁰/σ)·exp(−cutoff/σ)·√(1 + (v_β Δt)²/(4 cutoff²))`); infinite: every pair counts.
    pub cutoff: f64,
}

impl Default for SocialForceParams {
    fn default() -> Self {
        Self {
            tau: 0.5,
            strength: 2.1,
            sigma: 0.3,
            wall_strength: 10.0,
            wall_range: 0.2,
            step_time: 2.0,
            cos_phi: (100.0f64).to_radians().cos(),
            outside_weight: 0.5,
            max_speed_factor: 1.3,
            arrival_radius: 0.3,
            cutoff: 4.5,
        }
    }
}

/// What happens when a pedestrian reaches its last goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OnArrival {
    /// It stops: its desired velocity becomes zero, the driving term `−v/τ` brakes it.
    #[default]
    Stop,
    /// It walks to its first goal again (a round trip over its goals, forever).
    Loop,
}

/// The state of one pedestrian at a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PedestrianState {
    /// Position `r_α` (horizontal), m.
    pub position: Vector2<f64>,
    /// Velocity `v_α`, m/s.
    pub velocity: Vector2<f64>,
    /// Heading θ (rad, unwrapped: successive headings differ by at most π).
    pub heading: f64,
    /// The index of the goal it walks to.
    pub goal: usize,
    /// Whether it has reached its last goal and stopped ([`OnArrival::Stop`]).
    pub stopped: bool,
}

/// What does not change: the goals and the desired speed of one pedestrian.
#[derive(Clone, Debug, PartialEq)]
pub struct PedestrianGoals {
    /// The goals `r_α^k`, walked to in order (at least one).
    pub goals: Vec<Vector2<f64>>,
    /// Desired speed `v_α⁰`, m/s (> 0).
    pub desired_speed: f64,
}

/// The agent as the crowd sees it: horizontal position and velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentSeen {
    /// Position.
    pub position: Vector2<f64>,
    /// Velocity.
    pub velocity: Vector2<f64>,
}

/// The repulsion of a pedestrian at `y = v_β Δt e_β` ahead of its own position on a point at
/// `r` from it (eqs. (3), (4)): `−∇_r V(b(r))`, with `V = strength·exp(−b/σ)`.
///
/// With `A = ‖r‖ + ‖r − y‖` and `s = ‖y‖`, `2b = √(A² − s²)`, so
/// `∇_r b = A/(4b)·(r/‖r‖ + (r − y)/‖r − y‖)` and `−∇V = (V/σ)·∇_r b`. `b` is floored at
/// 10⁻⁶ m (it is 0 only on the segment from β to β + y, where the force is unbounded).
pub fn elliptical_repulsion(
    r: &Vector2<f64>,
    y: &Vector2<f64>,
    strength: f64,
    sigma: f64,
) -> Vector2<f64> {
    repulsion_parts(r, r.norm(), y, y.norm_squared(), strength, sigma)
}

/// [`elliptical_repulsion`] with `‖r‖` and `‖y‖²` given.
#[inline]
fn repulsion_parts(
    r: &Vector2<f64>,
    norm_r: f64,
    y: &Vector2<f64>,
    s2: f64,
    strength: f64,
    sigma: f64,
) -> Vector2<f64> {
    let ry = r - y;
    let (nr, nry) = (norm_r.max(1e-12), ry.norm().max(1e-12));
    let a = nr + nry;
    let b = (0.5 * (a * a - s2).max(0.0).sqrt()).max(1e-6);
    let v = strength * (-b / sigma).exp();
    let grad_b = (r / nr + ry / nry) * (a / (4.0 * b));
    grad_b * (v / sigma)
}

/// The potential `V(b(r)) = strength·exp(−b/σ)` of [`elliptical_repulsion`] (for tests).
pub fn elliptical_potential(r: &Vector2<f64>, y: &Vector2<f64>, strength: f64, sigma: f64) -> f64 {
    let a = r.norm() + (r - y).norm();
    let b = 0.5 * (a * a - y.norm_squared()).max(0.0).sqrt();
    strength * (-b / sigma).exp()
}

/// The social force model over a crowd: parameters, goals, and the world's walls.
#[derive(Clone, Debug, PartialEq)]
pub struct SocialForce {
    /// The parameters.
    pub params: SocialForceParams,
    /// Goals and desired speed of each pedestrian.
    pub pedestrians: Vec<PedestrianGoals>,
    /// What happens at the last goal.
    pub on_arrival: OnArrival,
    /// The strength of the agent's repulsion (`None`: the crowd ignores the agent).
    pub agent_strength: Option<f64>,
    /// The walls: the horizontal box `(min, max)` whose four edges repel (eq. (5)).
    pub walls: Option<(Vector2<f64>, Vector2<f64>)>,
}

impl SocialForce {
    /// The field-of-view weight `w(e, −f)` of eq. (7).
    fn weight(&self, e: &Vector2<f64>, f: &Vector2<f64>) -> f64 {
        if -e.dot(f) >= f.norm() * self.params.cos_phi {
            1.0
        } else {
            self.params.outside_weight
        }
    }

    /// The goal index and stop flag of pedestrian `i` after the arrival test at `state`.
    fn arrive(&self, i: usize, st: &PedestrianState) -> (usize, bool) {
        let goals = &self.pedestrians[i].goals;
        let (mut goal, mut stopped) = (st.goal, st.stopped);
        if !stopped && (goals[goal] - st.position).norm() <= self.params.arrival_radius {
            if goal + 1 < goals.len() {
                goal += 1;
            } else {
                match self.on_arrival {
                    OnArrival::Stop => stopped = true,
                    OnArrival::Loop => goal = 0,
                }
            }
        }
        (goal, stopped)
    }

    /// The acceleration of pedestrian `i` (eq. (8)) in the crowd `states`, with its goal index
    /// and stop flag already updated, and the direction `e_α` it wants to walk in. Every pair
    /// is visited (the reference of [`SocialForce::step`], which visits only the candidates of
    /// a cell list and gives the same sum bit for bit).
    ///
    /// `reach[j]`, when given, is `(‖v_j‖ Δt + cutoff)²` (see [`SocialForce::reach`]): pairs
    /// farther apart are skipped without computing `b`, as the cutoff would skip them.
    pub fn acceleration(
        &self,
        i: usize,
        states: &[PedestrianState],
        agent: Option<&AgentSeen>,
        reach: Option<&[f64]>,
    ) -> Vector2<f64> {
        let (mut a, e) = self.driving(i, states);
        let me = states[i].position;
        for (j, other) in states.iter().enumerate() {
            if j == i {
                continue;
            }
            let source = Source::of(other, &self.params);
            let reach = reach.and_then(|reach| reach.get(j)).copied();
            if let Some(f) = self.repulsion_from(&me, &e, &source, reach) {
                a += f;
            }
        }
        self.others(i, states, &e, agent, a)
    }

    /// The driving term `(v⁰ e − v)/τ` of pedestrian `i` (eq. (2)) and its direction `e_α`.
    fn driving(&self, i: usize, states: &[PedestrianState]) -> (Vector2<f64>, Vector2<f64>) {
        let me = &states[i];
        let info = &self.pedestrians[i];
        let heading = Vector2::new(me.heading.cos(), me.heading.sin());
        let (desired, e) = if me.stopped {
            (Vector2::zeros(), heading)
        } else {
            let to_goal = info.goals[me.goal] - me.position;
            let n = to_goal.norm();
            if n > 0.0 {
                let e = to_goal / n;
                (e * info.desired_speed, e)
            } else {
                (Vector2::zeros(), heading)
            }
        };
        ((desired - me.velocity) / self.params.tau, e)
    }

    /// The weighted repulsion of `source` on a pedestrian at `me` walking along `e`, or `None`
    /// when the cutoff skips the pair: beyond `reach` (when given, `(s + cutoff)²`), or when
    /// `b ≥ √(‖r‖(‖r‖ − s)) > cutoff` (from `‖r − y‖ ≥ ‖r‖ − s`, when `‖r‖ > s`).
    #[inline]
    fn repulsion_from(
        &self,
        me: &Vector2<f64>,
        e: &Vector2<f64>,
        source: &Source,
        reach: Option<f64>,
    ) -> Option<Vector2<f64>> {
        let p = &self.params;
        let r = me - source.position;
        let nr2 = r.norm_squared();
        // A fast path of the test below: ‖r‖ > s + cutoff implies ‖r‖(‖r‖ − s) > cutoff².
        if reach.is_some_and(|reach| nr2 > reach) {
            return None;
        }
        let s = source.s;
        let nr = nr2.sqrt();
        if nr2 > s * s && nr * (nr - s) > p.cutoff * p.cutoff {
            return None;
        }
        let f = repulsion_parts(&r, nr, &source.y, source.s2, p.strength, p.sigma);
        Some(f * self.weight(e, &f))
    }

    /// `a` plus the repulsions of the agent (when the crowd reacts to it) and of the walls.
    fn others(
        &self,
        i: usize,
        states: &[PedestrianState],
        e: &Vector2<f64>,
        agent: Option<&AgentSeen>,
        mut a: Vector2<f64>,
    ) -> Vector2<f64> {
        let p = &self.params;
        let me = &states[i];
        if let (Some(agent), Some(strength)) = (agent, self.agent_strength) {
            let r = me.position - agent.position;
            let y = agent.velocity * p.step_time;
            let f = elliptical_repulsion(&r, &y, strength, p.sigma);
            a += f * self.weight(e, &f);
        }
        if let Some((lo, hi)) = &self.walls {
            for axis in 0..2 {
                for (d, sign) in [
                    (me.position[axis] - lo[axis], 1.0),
                    (hi[axis] - me.position[axis], -1.0),
                ] {
                    let mut f = Vector2::zeros();
                    f[axis] =
                        sign * p.wall_strength / p.wall_range * (-d.max(0.0) / p.wall_range).exp();
                    a += f * self.weight(e, &f);
                }
            }
        }
        a
    }

    /// `(‖v_j‖ Δt + cutoff)²` for every pedestrian j: beyond this squared distance from j, the
    /// cutoff skips the pair.
    pub fn reach(&self, states: &[PedestrianState], out: &mut Vec<f64>) {
        out.clear();
        out.extend(states.iter().map(|st| {
            let r = (st.velocity * self.params.step_time).norm() + self.params.cutoff;
            r * r
        }));
    }

    /// The accelerations of every pedestrian into `scratch.accelerations`: each the sum of
    /// [`SocialForce::acceleration`], over the candidates of a cell list of radius
    /// `max_j (s_j + cutoff)` (every pair when the cutoff is infinite).
    fn accelerations(
        &self,
        states: &[PedestrianState],
        agent: Option<&AgentSeen>,
        scratch: &mut StepScratch,
    ) {
        let p = &self.params;
        scratch.sources.clear();
        scratch
            .sources
            .extend(states.iter().map(|st| Source::of(st, p)));
        let radius = scratch
            .sources
            .iter()
            .map(|s| s.s + p.cutoff)
            .fold(0.0, f64::max);
        scratch.positions.clear();
        scratch
            .positions
            .extend(states.iter().map(|st| st.position));
        let grid = scratch.cells.build(&scratch.positions, radius);
        scratch.mask.clear();
        scratch.mask.resize(states.len().div_ceil(64), 0);
        scratch.accelerations.clear();
        for i in 0..states.len() {
            let (mut a, e) = self.driving(i, states);
            let me = states[i].position;
            let mut add = |j: usize| {
                let source = &scratch.sources[j];
                if j != i
                    && let Some(f) = self.repulsion_from(&me, &e, source, Some(source.reach))
                {
                    a += f;
                }
            };
            if grid {
                scratch.mask.fill(0);
                scratch.cells.candidates(i, &mut scratch.mask);
                neighbours::set_bits(&scratch.mask).for_each(&mut add);
            } else {
                (0..states.len()).for_each(&mut add);
            }
            let a = self.others(i, states, &e, agent, a);
            scratch.accelerations.push(a);
        }
    }

    /// One step of semi-implicit Euler from the states at `t_k`: goals are updated (arrival),
    /// then `w = v_k + dt·a(x_k, v_k)`, `v_{k+1} = w` capped at `v_max` (eq. (11)),
    /// `x_{k+1} = x_k + dt·v_{k+1}`, and the heading `θ_{k+1}` is the direction of `v_{k+1}`,
    /// unwrapped to within π of `θ_k` (kept when the speed is below 10⁻⁹ m/s).
    pub fn step(&self, states: &mut [PedestrianState], dt: f64, agent: Option<&AgentSeen>) {
        let mut scratch = StepScratch::default();
        self.step_with(states, dt, agent, &mut scratch);
    }

    /// [`SocialForce::step`] with buffers kept between steps.
    pub fn step_with(
        &self,
        states: &mut [PedestrianState],
        dt: f64,
        agent: Option<&AgentSeen>,
        scratch: &mut StepScratch,
    ) {
        for i in 0..states.len() {
            let (goal, stopped) = self.arrive(i, &states[i]);
            states[i].goal = goal;
            states[i].stopped = stopped;
        }
        self.accelerations(states, agent, scratch);
        for (i, (st, a)) in states.iter_mut().zip(&scratch.accelerations).enumerate() {
            let mut v = st.velocity + a * dt;
            let v_max = self.params.max_speed_factor * self.pedestrians[i].desired_speed;
            let speed = v.norm();
            if speed > v_max {
                v *= v_max / speed;
            }
            st.position += v * dt;
            st.velocity = v;
            if v.norm() > 1e-9 {
                st.heading = unwrap_towards(st.heading, v.y.atan2(v.x));
            }
        }
    }
}

/// Buffers of [`SocialForce::step_with`].
#[derive(Clone, Debug, Default)]
pub struct StepScratch {
    sources: Vec<Source>,
    positions: Vec<Vector2<f64>>,
    cells: CellList,
    mask: Vec<u64>,
    accelerations: Vec<Vector2<f64>>,
}

/// What the repulsion of one pedestrian needs, computed once per step: its position, the
/// step `y = v Δt` of its ellipse, `s = ‖y‖`, `s²` and the reach `(s + cutoff)²`.
#[derive(Clone, Copy, Debug)]
struct Source {
    position: Vector2<f64>,
    y: Vector2<f64>,
    s: f64,
    s2: f64,
    reach: f64,
}

impl Source {
    fn of(st: &PedestrianState, p: &SocialForceParams) -> Self {
        let y = st.velocity * p.step_time;
        let s2 = y.norm_squared();
        let s = s2.sqrt();
        let r = s + p.cutoff;
        Self {
            position: st.position,
            y,
            s,
            s2,
            reach: r * r,
        }
    }
}

/// `target + 2πn` nearest to `previous` (the difference wrapped into `[−π, π]`).
pub fn unwrap_towards(previous: f64, target: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut d = (target - previous) % TAU;
    if d > PI {
        d -= TAU;
    } else if d < -PI {
        d += TAU;
    }
    previous + d
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A crowd of `n` pedestrians from a flat list of numbers in `[0, 1)`.
    fn crowd(n: usize, u: &[f64], side: f64, cutoff: f64) -> (SocialForce, Vec<PedestrianState>) {
        let at = |k: usize| u[k % u.len()];
        let mut states = Vec::new();
        let mut goals = Vec::new();
        for i in 0..n {
            let k = 7 * i;
            states.push(PedestrianState {
                position: Vector2::new(at(k) * side, at(k + 1) * side * 0.3),
                velocity: Vector2::new(at(k + 2) * 3.0 - 1.5, at(k + 3) * 3.0 - 1.5),
                heading: at(k + 4) * 6.0 - 3.0,
                goal: 0,
                stopped: at(k + 5) < 0.1,
            });
            goals.push(PedestrianGoals {
                goals: vec![Vector2::new(at(k + 6) * side, at(k) * side * 0.3)],
                desired_speed: 1.0 + at(k + 3),
            });
        }
        let model = SocialForce {
            params: SocialForceParams {
                cutoff,
                ..SocialForceParams::default()
            },
            pedestrians: goals,
            on_arrival: OnArrival::Loop,
            agent_strength: Some(1.5),
            walls: Some((Vector2::zeros(), Vector2::new(side, side * 0.3))),
        };
        (model, states)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The cell list visits the pairs the all-pairs loop keeps, in the same order: the
        /// accelerations are equal bit for bit.
        #[test]
        fn the_cell_list_sum_is_the_all_pairs_sum_bit_for_bit(
            n in 1usize..150,
            u in proptest::collection::vec(0.0f64..1.0, 64..256),
            side in 0.5f64..200.0,
            cutoff in prop_oneof![Just(4.5), Just(f64::INFINITY), 0.01f64..10.0],
        ) {
            let (model, states) = crowd(n, &u, side, cutoff);
            let agent = AgentSeen {
                position: Vector2::new(side * 0.5, side * 0.1),
                velocity: Vector2::new(1.0, -0.5),
            };
            let mut scratch = StepScratch::default();
            model.accelerations(&states, Some(&agent), &mut scratch);
            let mut reach = Vec::new();
            model.reach(&states, &mut reach);
            for i in 0..n {
                let all = model.acceleration(i, &states, Some(&agent), Some(&reach));
                let fast = scratch.accelerations[i];
                prop_assert_eq!(all.x.to_bits(), fast.x.to_bits());
                prop_assert_eq!(all.y.to_bits(), fast.y.to_bits());
            }
        }
    }
}
