//! The default limits are at least 100× the largest value of every built-in world and of the
//! worlds generated from every built-in campaign spec (the shipped `specs/` and the two
//! defaults), and every such world passes them.

use cavf::campaign::{CampaignSpec, generate, load_spec};
use cavf::world::motion::MotionSpec;
use cavf::world::{Limits, WorldFile, builtin_worlds, parse_world};

/// The largest counts seen: obstacles, pedestrians, keyframes, steps × bodies, bytes.
#[derive(Default, Debug)]
struct Largest {
    obstacles: usize,
    pedestrians: usize,
    keyframes: usize,
    steps_bodies: f64,
    bytes: usize,
}

impl Largest {
    fn see(&mut self, w: &WorldFile, bytes: usize) {
        let pedestrians = w.crowd.as_ref().map_or(0, |c| {
            c.pedestrians.len() + c.generate.as_ref().map_or(0, |g| g.count)
        });
        let keyframes: usize = w
            .obstacles
            .iter()
            .filter_map(|o| match &o.motion {
                Some(MotionSpec::Waypoints(m)) => m.keyframes.as_ref().map(Vec::len),
                _ => None,
            })
            .sum();
        let walls = w.bounds.as_ref().map_or(0, |b| 2 * b.min.len());
        let bodies = w.obstacles.len() + pedestrians + walls;
        let steps = (w.time.duration / w.time.dt).ceil();
        self.obstacles = self.obstacles.max(w.obstacles.len());
        self.pedestrians = self.pedestrians.max(pedestrians);
        self.keyframes = self.keyframes.max(keyframes);
        self.steps_bodies = self.steps_bodies.max(steps * bodies as f64);
        self.bytes = self.bytes.max(bytes);
        Limits::default().check_world(w, &w.name).unwrap();
    }
}

#[test]
fn the_defaults_are_at_least_100_times_every_built_in_world_and_spec() {
    let mut largest = Largest::default();
    for (name, text) in builtin_worlds() {
        let w = parse_world(name, text).unwrap();
        largest.see(&w, text.len());
    }
    let mut specs = vec![CampaignSpec::default_for(2), CampaignSpec::default_for(3)];
    let mut dir: Vec<_> = std::fs::read_dir("specs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dir.sort();
    for path in dir {
        specs.push(load_spec(&path).unwrap());
    }
    for spec in &specs {
        for seed in 0..20 {
            let w = generate(spec, seed).unwrap();
            largest.see(&w, w.to_json().len());
        }
    }
    let l = Limits::default();
    println!("largest built-in values: {largest:?}");
    assert!(l.obstacles >= 100 * largest.obstacles, "{largest:?}");
    assert!(l.pedestrians >= 100 * largest.pedestrians, "{largest:?}");
    assert!(l.keyframes >= 100 * largest.keyframes, "{largest:?}");
    assert!(
        l.steps_bodies >= 100.0 * largest.steps_bodies,
        "{largest:?}"
    );
    assert!(l.file_bytes >= 100 * largest.bytes as u64, "{largest:?}");
    // Campaign specs accept up to 1000 obstacles per world: within the default too.
    assert!(l.obstacles >= cavf::campaign::spec::MAX_OBSTACLES);
}
