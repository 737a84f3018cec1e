//! Resource limits of a world file, checked before any costly work (docs/world-format.md,
//! "Limits").
//!
//! A world file may come from anyone, so what it can ask for is bounded up front: the size of
//! the file and of every file it names, the number of obstacles, pedestrians, keyframes and
//! track rows, and `steps × bodies` (the number of obstacle states the oracle checks and
//! `obstacles.csv` / the replay hold). Each bound has a command-line flag; an error names the
//! JSON path, the value, the limit and the flag that raises it.
//!
//! The defaults are at least 100× the largest value of every built-in world and campaign spec
//! (measured in `tests/limits.rs`): 5 obstacles, 24 pedestrians, 41 keyframes, no track file,
//! 3,000 steps, 84,000 steps × bodies, 7 kB of JSON.

use super::error::{Problem, TOP_LEVEL, WorldError};
use super::file::WorldFile;
use super::motion::MotionSpec;

/// The bounds on what a world file may ask for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Obstacles in `obstacles` (`--max-obstacles`).
    pub obstacles: usize,
    /// Pedestrians of `crowd`, listed and generated (`--max-pedestrians`).
    pub pedestrians: usize,
    /// Keyframes of `waypoints` motions, summed over the world (`--max-keyframes`).
    pub keyframes: usize,
    /// Rows of one track file (`--max-track-rows`).
    pub track_rows: usize,
    /// Bytes of the world file and of each file it names (`--max-file-bytes`).
    pub file_bytes: u64,
    /// `duration / dt` times the number of bodies (obstacles, walls, pedestrians):
    /// the obstacle states a run checks and records (`--max-steps-bodies`).
    pub steps_bodies: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            obstacles: 10_000,
            pedestrians: 2_500,
            keyframes: 100_000,
            track_rows: 1_000_000,
            file_bytes: 64 << 20,
            steps_bodies: 1.0e7,
        }
    }
}

/// One exceeded limit: what, how much, the limit and the flag that raises it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what} = {value} exceeds the limit of {limit} (raise it with {flag})")]
pub struct LimitExceeded {
    /// What is counted.
    pub what: &'static str,
    /// The count.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// The command-line flag of the limit.
    pub flag: &'static str,
}

/// `Ok` when `value ≤ limit`.
pub fn check(
    what: &'static str,
    value: f64,
    limit: f64,
    flag: &'static str,
) -> Result<(), LimitExceeded> {
    if value <= limit {
        Ok(())
    } else {
        Err(LimitExceeded {
            what,
            value,
            limit,
            flag,
        })
    }
}

impl Limits {
    /// The file-size limit for a file of `bytes` bytes.
    pub fn check_file(&self, bytes: u64) -> Result<(), LimitExceeded> {
        check(
            "the file size in bytes",
            bytes as f64,
            self.file_bytes as f64,
            "--max-file-bytes",
        )
    }

    /// The track-row limit for a track of `rows` rows (so far).
    pub fn check_track_rows(&self, rows: usize) -> Result<(), LimitExceeded> {
        check(
            "the number of rows",
            rows as f64,
            self.track_rows as f64,
            "--max-track-rows",
        )
    }

    /// Checks the counts of a parsed (not yet validated) world; errors name `file` and the
    /// JSON path of the section that is too large.
    pub fn check_world(&self, world: &WorldFile, file: &str) -> Result<(), WorldError> {
        let at = |path: &str, e: LimitExceeded| WorldError::new(file, path, Problem::Limit(e));
        let obstacles = world.obstacles.len();
        check(
            "the number of obstacles",
            obstacles as f64,
            self.obstacles as f64,
            "--max-obstacles",
        )
        .map_err(|e| at("obstacles", e))?;
        let mut keyframes = 0usize;
        for (i, o) in world.obstacles.iter().enumerate() {
            if let Some(MotionSpec::Waypoints(m)) = &o.motion
                && let Some(k) = &m.keyframes
            {
                keyframes += k.len();
                check(
                    "the number of keyframes in the world",
                    keyframes as f64,
                    self.keyframes as f64,
                    "--max-keyframes",
                )
                .map_err(|e| at(&format!("obstacles[{i}].motion.keyframes"), e))?;
            }
        }
        let listed = world.crowd.as_ref().map_or(0, |c| c.pedestrians.len());
        let pedestrians = world.crowd.as_ref().map_or(0, |c| {
            listed.saturating_add(c.generate.as_ref().map_or(0, |g| g.count))
        });
        let path = if listed > self.pedestrians {
            "crowd.pedestrians"
        } else {
            "crowd.generate.count"
        };
        check(
            "the number of pedestrians (listed and generated)",
            pedestrians as f64,
            self.pedestrians as f64,
            "--max-pedestrians",
        )
        .map_err(|e| at(path, e))?;
        // Walls: one per face of the bounds (2 per axis).
        let walls = world.bounds.as_ref().map_or(0, |b| 2 * b.min.len());
        let bodies = obstacles + pedestrians + walls;
        let steps = world.time.duration / world.time.dt;
        // Invalid times (zero, negative, not finite) are left to validation.
        if steps.is_finite() && steps > 0.0 {
            check(
                "(duration / dt) × bodies (obstacles, walls, pedestrians)",
                steps.ceil() * bodies as f64,
                self.steps_bodies,
                "--max-steps-bodies",
            )
            .map_err(|e| at("time.duration", e))?;
        }
        Ok(())
    }
}

/// A [`WorldError`] at the top level of `file` for a file-size limit.
pub fn file_too_large(file: &str, e: LimitExceeded) -> WorldError {
    WorldError::new(file, TOP_LEVEL, Problem::Limit(e))
}
