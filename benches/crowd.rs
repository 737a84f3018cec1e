//! One whole step among 50 (and 200) pedestrians of a crowd: the CAVF (paper's law), the crowd
//! model (the social force step and the tracks), the oracle (the monitor's samples and the
//! continuous-time certificate) and Rapier. The target is 50 µs per step in all (50
//! pedestrians).
//!
//! The world: a corridor 30 m × 6 m with walls, 50 pedestrians pacing both ways, the agent
//! crossing it; for 200 pedestrians, the same density in a corridor 120 m × 6 m. Each measured step continues a run from step 100 (the crowd already walking);
//! runs restart every 500 steps (not timed). Before timing, prints the mean split over 2000
//! steps. Run: `cargo bench --bench crowd`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use cavf::control::Cavf;
use cavf::geometry::Obstacle;
use cavf::oracle::certificate::{AgentPath, InStep};
use cavf::run::monitor::Monitor;
use cavf::run::setup::setup;
use cavf::run::{Rapier2d, Stepper};
use cavf::sim::Drivers;
use cavf::sim::controller::Controller;
use cavf::sim::ode::AgentState;
use cavf::world::{AnyWorld, World, parse_world};
use criterion::{Criterion, criterion_group, criterion_main};

/// The corridor world of `count` pedestrians, `length` m long.
fn world_text(count: usize, length: f64) -> String {
    format!(
        r#"{{
  "name": "crowd{count}", "time": {{ "dt": 0.01, "duration": 60.0 }},
  "agent": {{ "position": [0.5, 3.0], "radius": 0.2 }}, "goal": [{goal}, 3.0], "goal_tolerance": 0.05,
  "field": {{ "d_i": 1.0, "a_i": 0.1 }},
  "bounds": {{ "min": [0.0, 0.0], "max": [{length}, 6.0] }},
  "crowd": {{ "on_arrival": "loop",
    "generate": {{ "count": {count}, "seed": 11, "region": {{ "min": [2.0, 0.0], "max": [{end}, 6.0] }} }} }}
}}"#,
        goal = length - 0.5,
        end = length - 2.0,
    )
}

struct Sim {
    world: World<2>,
    controller: Cavf<2>,
    drivers: Drivers<2>,
    rapier: Rapier2d,
    monitor: Monitor<2>,
    state: AgentState<2>,
    engine: Option<bool>,
    k: u64,
}

/// Time per part of the last step, s: controller, crowd, oracle, Rapier.
type Split = [f64; 4];

impl Sim {
    fn new(world: &World<2>) -> Self {
        let s = setup(world).unwrap();
        let obstacles: Vec<(String, Obstacle<2>)> = s.obstacles.clone();
        assert_eq!(
            obstacles
                .iter()
                .filter(|(n, _)| n.starts_with("crowd["))
                .count(),
            world.crowd.as_ref().map_or(0, |c| c.pedestrians.len())
        );
        let state = world.initial_state();
        let rapier = Rapier2d::new(
            &state,
            world.agent.radius,
            world.agent.mass,
            &obstacles,
            false,
        )
        .unwrap();
        let mut sim = Self {
            world: world.clone(),
            controller: s.controller,
            drivers: s.drivers,
            rapier,
            monitor: Monitor::new(obstacles, world.agent.radius, world.bounds),
            state,
            engine: None,
            k: 0,
        };
        for _ in 0..100 {
            sim.step();
        }
        sim
    }

    fn step(&mut self) -> Split {
        let dt = self.world.time.dt;
        let t = self.k as f64 * dt;
        let c0 = Instant::now();
        black_box(
            self.monitor
                .observe(self.k, t, &self.state.position, self.engine),
        );
        let c1 = Instant::now();
        self.drivers.advance(t, dt, &self.state);
        let c2 = Instant::now();
        let out = self
            .controller
            .control(t, &self.state.position, &self.state.velocity)
            .unwrap();
        let c3 = Instant::now();
        let next = self
            .rapier
            .step(&mut self.controller, t, dt, &self.state, &out.u)
            .unwrap();
        let c4 = Instant::now();
        // The step's end as the run loop computes it, (k + 1)·dt: the crowd's motion is
        // defined up to that knot exactly.
        self.monitor.observe_step(AgentPath::new(
            InStep::Segment,
            t,
            (self.k + 1) as f64 * dt,
            (self.state.position, self.state.velocity),
            (next.position, next.velocity),
        ));
        self.engine = self.rapier.engine_intersection();
        let c5 = Instant::now();
        self.state = next;
        self.k += 1;
        let s = |a: Instant, b: Instant| (b - a).as_secs_f64();
        [s(c2, c3), s(c1, c2), s(c0, c1) + s(c4, c5), s(c3, c4)]
    }
}

/// The CPU time of this thread so far, s (Linux: `/proc/thread-self/schedstat`), to correct the
/// wall-time split on a loaded machine.
fn cpu_time() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Prints the mean split over 2000 steps of `world` (runs restarted every 500 steps).
fn print_split(count: usize, world: &World<2>) {
    let mut total: Split = [0.0; 4];
    let n = 2000;
    let (mut wall, mut cpu) = (0.0, 0.0);
    for _ in 0..n / 500 {
        let mut sim = Sim::new(world);
        let (w0, c0) = (Instant::now(), cpu_time());
        for _ in 0..500 {
            let s = sim.step();
            for k in 0..4 {
                total[k] += s[k];
            }
        }
        let (w1, c1) = (Instant::now(), cpu_time());
        wall += (w1 - w0).as_secs_f64();
        if let (Some(a), Some(b)) = (c0, c1) {
            cpu += b - a;
        }
    }
    if cpu > 0.0 {
        // On a loaded machine the wall time includes waiting for a core; scale the split by
        // the share of the steps' wall time that was spent on the CPU.
        let f = (cpu / wall).min(1.0);
        println!("\nCPU time / wall time over the steps: {f:.3} (the split below is scaled by it)");
        for t in &mut total {
            *t *= f;
        }
    }
    let us = |x: f64| x / n as f64 * 1e6;
    println!(
        "crowd of {count}, mean per step: controller {:.2} µs, crowd {:.2} µs, oracle {:.2} µs, rapier {:.2} µs, total {:.2} µs",
        us(total[0]),
        us(total[1]),
        us(total[2]),
        us(total[3]),
        us(total.iter().sum())
    );
}

fn bench(c: &mut Criterion) {
    // CAVF_CROWD_STEPS=N: only N steps after the warm-up, of the 50-pedestrian world (or of
    // the 200-pedestrian one with CAVF_CROWD_COUNT=200), nothing printed or timed (for an
    // instruction count under callgrind).
    if let Some(steps) = std::env::var("CAVF_CROWD_STEPS")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
    {
        let world = match std::env::var("CAVF_CROWD_COUNT").as_deref() {
            Ok("200") => corridor(200, 120.0),
            _ => corridor(50, 30.0),
        };
        let mut sim = Sim::new(&world);
        for _ in 0..steps {
            black_box(sim.step());
        }
        return;
    }
    for (count, length) in [(50, 30.0), (200, 120.0)] {
        let world = corridor(count, length);
        print_split(count, &world);
        c.bench_function(&format!("crowd/step_{count}_pedestrians"), |b| {
            b.iter_custom(|iters| {
                let mut sim = Sim::new(&world);
                let mut elapsed = Duration::ZERO;
                for i in 0..iters {
                    if i > 0 && i % 500 == 0 {
                        sim = Sim::new(&world);
                    }
                    let start = Instant::now();
                    black_box(sim.step());
                    elapsed += start.elapsed();
                }
                elapsed
            })
        });
    }
}

/// The validated corridor world.
fn corridor(count: usize, length: f64) -> World<2> {
    let name = format!("crowd{count}");
    let AnyWorld::Two(world) = parse_world(&name, &world_text(count, length))
        .unwrap()
        .validate(&name)
        .unwrap()
    else {
        unreachable!()
    };
    world
}

criterion_group!(benches, bench);
criterion_main!(benches);
