//! Follows the field exactly (`Ṗ = h(P, t)`, RK4 with dt = 1e-3) in world files and prints the
//! minimum clearance of each streamline: whether the field itself (the paper's propositions)
//! or the double-integrator tracking of it is at fault in a failing world.
//! `cargo run --release --example streamline -- campaign/failures/*.json`.
use cavf::run::setup::setup;
use cavf::world::{AnyWorld, load_world};
use nalgebra::SVector;
fn follow<const D: usize>(w: &cavf::world::World<D>, dt: f64) -> (f64, f64, bool) {
    let s = setup(w).unwrap();
    let scene = &s.controller.scene;
    let z = SVector::<f64, D>::zeros();
    let h = |t: f64, p: &SVector<f64, D>| scene.field(t, p, &z).unwrap();
    let mut p = w.agent.position;
    let mut t = 0.0;
    let mut min = f64::INFINITY;
    let mut reached = false;
    while t < w.time.duration {
        for (_, o) in &s.obstacles {
            min = min.min(o.at(t).project(&p).signed_distance - w.agent.radius);
        }
        if (p - w.goal).norm() <= w.goal_tolerance {
            reached = true;
            break;
        }
        let k1 = h(t, &p);
        let k2 = h(t + dt / 2.0, &(p + k1 * dt / 2.0));
        let k3 = h(t + dt / 2.0, &(p + k2 * dt / 2.0));
        let k4 = h(t + dt, &(p + k3 * dt));
        p += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * dt / 6.0;
        t += dt;
    }
    (min, t, reached)
}
fn main() {
    for path in std::env::args().skip(1) {
        let w = load_world(std::path::Path::new(&path))
            .unwrap()
            .validate(&path)
            .unwrap();
        let r = match &w {
            AnyWorld::Two(w) => follow(w, 1e-3),
            AnyWorld::Three(w) => follow(w, 1e-3),
        };
        println!(
            "{path}: streamline min clearance {:.3e}, t {:.2}, reached {}",
            r.0, r.1, r.2
        );
    }
}
