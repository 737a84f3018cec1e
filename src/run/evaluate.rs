//! A controller at given states: what the world's controller would do at `(t, P, V)`, without
//! running the world. For each state it gives the input `u`, whether `u` was saturated, the
//! controller's diagnostics and, where the controller has one, the velocity field it tracks at
//! `(t, P)` ([`crate::sim::Controller::velocity_field`]: the CAVF's
//! `h` with the agent at rest, the modulated velocity `v_d`, the nominal law's velocity; none
//! for the CBF and the APF). Python's `cavf.evaluate` and `cavf field --csv` are this function.
//!
//! Each state gets a controller built afresh from the world, so that the numbers at one state do
//! not depend on the others nor on their order: they are what the first step of a run started
//! at that state would compute (a stateful controller, in a run, also carries its history).
//! A world whose obstacles move with the run (a crowd, a perception model) is refused: its
//! obstacles at `t` are only known by running it.

use nalgebra::{SVector, Vector2};

use super::error::RunError;
use super::setup::controller_for;
use crate::sim::controller::{ControlOutput, Controller};
use crate::world::{AnyWorld, World};

/// Why states could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum EvaluateError {
    /// The world's controller could not be built.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The world's obstacles move with the run (a crowd, a perception model).
    #[error(
        "world {world}: its obstacles move with the run (a crowd or a perception model); \
         evaluate a world whose motions are functions of time"
    )]
    Driven {
        /// The world's name.
        world: String,
    },
    /// A time, position or velocity that is not finite, or of the wrong length.
    #[error("{0}")]
    BadInput(String),
}

/// One state's evaluation: the controller's output (or its error message) and its field.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation<const D: usize> {
    /// The controller's output at `(t, P, V)`, or its error's message.
    pub output: Result<ControlOutput<D>, String>,
    /// The velocity field at `(t, P)`, if the controller has one there.
    pub field: Option<SVector<f64, D>>,
}

/// The world's controller (its `controller` section) at time `t` and each `(P, V)` of `states`.
pub fn evaluate<const D: usize>(
    world: &World<D>,
    t: f64,
    states: &[(SVector<f64, D>, SVector<f64, D>)],
) -> Result<Vec<Evaluation<D>>, EvaluateError> {
    if !t.is_finite() {
        return Err(EvaluateError::BadInput(format!(
            "t = {t}: not a finite time"
        )));
    }
    if let Some(k) = states
        .iter()
        .position(|(p, v)| !p.iter().chain(v.iter()).all(|x| x.is_finite()))
    {
        return Err(EvaluateError::BadInput(format!(
            "state {k}: the position and velocity must be finite"
        )));
    }
    let (_, _, drivers) = controller_for(world)?;
    if !drivers.is_empty() {
        return Err(EvaluateError::Driven {
            world: world.name.clone(),
        });
    }
    states
        .iter()
        .map(|(p, v)| {
            let (mut c, _, _) = controller_for(world)?;
            let output = c.control(t, p, v).map_err(|e| e.to_string());
            let field = c.velocity_field(t, p);
            Ok(Evaluation { output, field })
        })
        .collect()
}

/// The evaluations of `n` states as flat, row-major columns (what Python returns as arrays and
/// `cavf field --csv` writes): `u` and `field` are `n × D`, `diagnostics` `n × names.len()`,
/// NaN where a state has no value (an error, a diagnostic it does not report, no field).
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The world's dimension `D`.
    pub dimension: usize,
    /// The inputs `u`, `n × D` (NaN rows where the controller failed).
    pub u: Vec<f64>,
    /// Whether each `u` was saturated.
    pub saturated: Vec<bool>,
    /// The diagnostics' names, in order of first appearance over the states.
    pub names: Vec<&'static str>,
    /// The diagnostics, `n × names.len()`.
    pub diagnostics: Vec<f64>,
    /// The velocity field, `n × D`; `None` when the controller has none at any state.
    pub field: Option<Vec<f64>>,
    /// Each state's error message, if the controller failed there.
    pub errors: Vec<Option<String>>,
}

impl Table {
    /// The number of states.
    pub fn len(&self) -> usize {
        self.saturated.len()
    }

    /// Whether there is no state.
    pub fn is_empty(&self) -> bool {
        self.saturated.is_empty()
    }

    /// The value of diagnostic `name` at state `k`, if the table has that column.
    pub fn diagnostic(&self, k: usize, name: &str) -> Option<f64> {
        let j = self.names.iter().position(|n| *n == name)?;
        Some(self.diagnostics[k * self.names.len() + j])
    }

    fn of<const D: usize>(evaluations: &[Evaluation<D>]) -> Self {
        let mut names: Vec<&'static str> = Vec::new();
        for e in evaluations {
            if let Ok(o) = &e.output {
                for (name, _) in o.diagnostics.entries() {
                    if !names.contains(name) {
                        names.push(name);
                    }
                }
            }
        }
        let mut t = Table {
            dimension: D,
            u: Vec::with_capacity(evaluations.len() * D),
            saturated: Vec::with_capacity(evaluations.len()),
            diagnostics: Vec::with_capacity(evaluations.len() * names.len()),
            names,
            field: evaluations
                .iter()
                .any(|e| e.field.is_some())
                .then(|| Vec::with_capacity(evaluations.len() * D)),
            errors: Vec::with_capacity(evaluations.len()),
        };
        for e in evaluations {
            match &e.output {
                Ok(o) => {
                    t.u.extend(o.u.iter());
                    t.saturated.push(o.saturated);
                    let d = &o.diagnostics;
                    t.diagnostics
                        .extend(t.names.iter().map(|n| d.get(n).unwrap_or(f64::NAN)));
                    t.errors.push(None);
                }
                Err(message) => {
                    t.u.extend([f64::NAN; D]);
                    t.saturated.push(false);
                    t.diagnostics.extend(t.names.iter().map(|_| f64::NAN));
                    t.errors.push(Some(message.clone()));
                }
            }
            if let Some(f) = &mut t.field {
                match &e.field {
                    Some(v) => f.extend(v.iter()),
                    None => f.extend([f64::NAN; D]),
                }
            }
        }
        t
    }
}

/// [`evaluate`] for a world of either dimension, with the states as flat row-major
/// `positions` and `velocities` (`n × D` each).
pub fn evaluate_table(
    world: &AnyWorld,
    t: f64,
    positions: &[f64],
    velocities: &[f64],
) -> Result<Table, EvaluateError> {
    match world {
        AnyWorld::Two(w) => typed_table(w, t, positions, velocities),
        AnyWorld::Three(w) => typed_table(w, t, positions, velocities),
    }
}

fn typed_table<const D: usize>(
    world: &World<D>,
    t: f64,
    positions: &[f64],
    velocities: &[f64],
) -> Result<Table, EvaluateError> {
    if !positions.len().is_multiple_of(D) || positions.len() != velocities.len() {
        return Err(EvaluateError::BadInput(format!(
            "positions ({} numbers) and velocities ({} numbers) must both be n × {D}",
            positions.len(),
            velocities.len()
        )));
    }
    let states: Vec<_> = positions
        .chunks_exact(D)
        .zip(velocities.chunks_exact(D))
        .map(|(p, v)| {
            (
                SVector::<f64, D>::from_column_slice(p),
                SVector::<f64, D>::from_column_slice(v),
            )
        })
        .collect();
    Ok(Table::of(&evaluate(world, t, &states)?))
}

/// The `n × n` grid of `cavf field --csv`: cell centres of `area` (`min`, `max`), or, without
/// one, of the world's bounds, or else of the box around the obstacles at `t`, the start and
/// the goal, padded by a tenth of its size on each side. Rows run along x first, then y.
pub fn grid_2d(
    world: &World<2>,
    t: f64,
    n: usize,
    area: Option<(Vector2<f64>, Vector2<f64>)>,
) -> Vec<Vector2<f64>> {
    let (min, max) = area.unwrap_or_else(|| match &world.bounds {
        Some(b) => (b.min, b.max),
        None => {
            let mut lo = world.agent.position.inf(&world.goal);
            let mut hi = world.agent.position.sup(&world.goal);
            for o in &world.obstacles {
                let s = o.obstacle.at(t);
                let r = s.semi_axes.max();
                lo = lo.inf(&s.center.add_scalar(-r));
                hi = hi.sup(&s.center.add_scalar(r));
            }
            let pad = (hi - lo) * 0.1;
            (lo - pad, hi + pad)
        }
    });
    let cell = (max - min) / n as f64;
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            out.push(Vector2::new(
                min.x + (i as f64 + 0.5) * cell.x,
                min.y + (j as f64 + 0.5) * cell.y,
            ));
        }
    }
    out
}
