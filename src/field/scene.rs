//! A scene: a goal, obstacles with their parameters, the agent radius, the modulation exponent
//! and an optional input bound; it evaluates the complete field
//! `h(P, t) = Σ_i w_i(P) h_i(P, t)` (paper, eq. hmult; `docs/field.md`, "Several obstacles").

use nalgebra::SVector;

use super::destination::Destination;
use super::error::{FieldError, all_finite, check};
use super::obstacle_field::{ObstacleField, ObstacleTerm};
use super::params::FieldParams;
use super::routine::ProjectionRoutine;
use super::variant::FieldVariant;
use super::walls::walls_from_box;
use super::weights::WeightedSum;
use crate::geometry::Obstacle;

/// The goal, the obstacles and the field's global parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene<const D: usize> {
    /// The goal `Pf`.
    pub goal: SVector<f64, D>,
    /// The obstacles (walls of a bounded domain included), each with its `d_i`, `a_i`, `b_i`.
    pub obstacles: Vec<ObstacleField<D>>,
    /// Agent radius `r ≥ 0`: distances are clearances `d − r` (`docs/field.md`, "Distance and normal").
    pub agent_radius: f64,
    /// Modulation exponent `p ∈ [0, 1)`.
    pub p: f64,
    /// Input bound `ū > 0` (`None`: unbounded). It inflates the obstacles (`docs/field.md`,
    /// "Bounded input"); the saturation of `u` is the control law's.
    pub max_input: Option<f64>,
    /// The closest-point routine (default: the fast one).
    pub routine: ProjectionRoutine,
    /// The authors' departures from the paper and the opt-in remedy (default: none, the
    /// paper's field).
    pub variant: FieldVariant,
}

/// The field with the weights and terms of every obstacle (for tests and diagnostics; this
/// allocates, [`Scene::field`] does not).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldEvaluation<const D: usize> {
    /// `h = Σ w_i h_i`, the same value as [`Scene::field`].
    pub h: SVector<f64, D>,
    /// The destination field `h_f` at the point.
    pub h_f: SVector<f64, D>,
    /// `w_i`, in the order of the obstacles.
    pub weights: Vec<f64>,
    /// The terms `h_i` with their distances, `γ`, `β`, ...
    pub terms: Vec<ObstacleTerm<D>>,
}

impl<const D: usize> Scene<D> {
    /// A scene with point agent and unbounded input; validates everything.
    pub fn new(
        goal: SVector<f64, D>,
        p: f64,
        obstacles: Vec<ObstacleField<D>>,
    ) -> Result<Self, FieldError> {
        let scene = Self {
            goal,
            obstacles,
            agent_radius: 0.0,
            p,
            max_input: None,
            routine: ProjectionRoutine::Fast,
            variant: FieldVariant::PAPER,
        };
        scene.validate()?;
        Ok(scene)
    }

    /// A scene whose obstacles all take `params` (`d_i`, `a_i`, `b_i`, and `p`).
    pub fn from_obstacles(
        goal: SVector<f64, D>,
        params: &FieldParams,
        obstacles: impl IntoIterator<Item = Obstacle<D>>,
    ) -> Result<Self, FieldError> {
        params.validate()?;
        let obstacles = obstacles
            .into_iter()
            .map(|o| ObstacleField::new(o, params))
            .collect();
        Self::new(goal, params.p, obstacles)
    }

    /// Sets the agent radius `r ≥ 0`.
    pub fn with_agent_radius(mut self, agent_radius: f64) -> Result<Self, FieldError> {
        check(
            "agent radius",
            agent_radius,
            agent_radius >= 0.0,
            "the agent radius must be non-negative",
        )?;
        self.agent_radius = agent_radius;
        Ok(self)
    }

    /// Sets the input bound `ū > 0` (`None`: unbounded).
    pub fn with_max_input(mut self, max_input: Option<f64>) -> Result<Self, FieldError> {
        if let Some(u) = max_input {
            check("max input", u, u > 0.0, "the input bound must be positive")?;
        }
        self.max_input = max_input;
        Ok(self)
    }

    /// Chooses which of the authors' departures from the paper (and the remedy) apply.
    pub fn with_variant(mut self, variant: FieldVariant) -> Self {
        self.variant = variant;
        self
    }

    /// Chooses the closest-point routine.
    pub fn with_routine(mut self, routine: ProjectionRoutine) -> Self {
        self.routine = routine;
        self
    }

    /// Adds the walls of the box `{min, max}` ([`walls_from_box`]) with the parameters
    /// `params` (its `d_i`, `a_i`, `b_i`), valid over `[0, t_end]`.
    pub fn add_box_walls(
        &mut self,
        min: &SVector<f64, D>,
        max: &SVector<f64, D>,
        params: &FieldParams,
        t_end: f64,
    ) -> Result<(), FieldError> {
        params.validate()?;
        let walls = walls_from_box(min, max, t_end)?;
        self.obstacles
            .extend(walls.into_iter().map(|w| ObstacleField::new(w, params)));
        Ok(())
    }

    /// Checks the goal, `p`, `r`, `ū` and every obstacle's parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        if !all_finite(self.goal.as_slice()) {
            return Err(FieldError::InvalidParameter {
                what: "goal",
                value: f64::NAN,
                reason: "the goal must be finite",
            });
        }
        check(
            "p",
            self.p,
            (0.0..1.0).contains(&self.p),
            "the modulation exponent must lie in [0, 1)",
        )?;
        check(
            "agent radius",
            self.agent_radius,
            self.agent_radius >= 0.0,
            "the agent radius must be non-negative",
        )?;
        if let Some(u) = self.max_input {
            check("max input", u, u > 0.0, "the input bound must be positive")?;
        }
        self.obstacles.iter().try_for_each(|o| o.validate())
    }

    /// The smallest influence distance `d_i` of the obstacles (`None` without obstacles).
    pub fn min_influence(&self) -> Option<f64> {
        self.obstacles.iter().map(|o| o.d_i).reduce(f64::min)
    }

    /// The field `h(P, t) = Σ w_i h_i` at `position` and time `t`; `velocity` enters the
    /// inflation only (bounded input). O(M), no allocation. Errors if the result is not finite.
    #[inline]
    pub fn field(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<SVector<f64, D>, FieldError> {
        let (h, acc, _) = self.accumulate(t, position, velocity, |_| {});
        self.inside_check(&acc, t)?;
        finite(h, t)
    }

    /// As [`Scene::field`], also returning the weights and the term of every obstacle.
    pub fn field_with_weights(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<FieldEvaluation<D>, FieldError> {
        let mut terms = Vec::with_capacity(self.obstacles.len());
        let (h, acc, dest) = self.accumulate(t, position, velocity, |term| terms.push(*term));
        self.inside_check(&acc, t)?;
        let only_influence = self.variant.influence_only_weights;
        let weights = terms
            .iter()
            .map(|term| {
                if only_influence && !term.in_influence {
                    0.0
                } else {
                    acc.sum.weight_of(term.distance)
                }
            })
            .collect();
        Ok(FieldEvaluation {
            h: finite(h, t)?,
            h_f: dest.h_f,
            weights,
            terms,
        })
    }

    /// [`FieldError::InsideObstacle`] when `nan_inside` is on and the evaluated point is on or
    /// inside an obstacle.
    #[inline]
    fn inside_check(&self, acc: &Accumulated<D>, t: f64) -> Result<(), FieldError> {
        match acc.inside {
            Some(obstacle) => Err(FieldError::InsideObstacle { obstacle, t }),
            None => Ok(()),
        }
    }

    /// The one pass over the obstacles; `visit` sees every term.
    #[inline]
    fn accumulate(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
        mut visit: impl FnMut(&ObstacleTerm<D>),
    ) -> (SVector<f64, D>, Accumulated<D>, Destination<D>) {
        let v = &self.variant;
        let p = if v.unscaled_destination { 0.0 } else { self.p };
        let dest = Destination::new(&self.goal, position, p);
        let mut acc = Accumulated {
            sum: WeightedSum::new(),
            inside: None,
        };
        for (k, obstacle) in self.obstacles.iter().enumerate() {
            if !obstacle.obstacle.present(t) {
                continue;
            }
            let term = obstacle.term_with(
                t,
                position,
                velocity,
                &dest,
                self.agent_radius,
                self.max_input,
                self.routine,
                v,
            );
            visit(&term);
            acc.add(k, &term, self.agent_radius, v);
        }
        (acc.sum.finish(&dest.h_f), acc, dest)
    }

    /// The field at each of `N` points at one time `t`, each result the one [`Scene::field`]
    /// gives at that point, bit for bit. One pass over the obstacles: each obstacle's state at
    /// `t` is computed once and shared by the points (the gradient stencil's evaluations).
    #[inline]
    pub fn fields<const N: usize>(
        &self,
        t: f64,
        positions: &[SVector<f64, D>; N],
        velocity: &SVector<f64, D>,
    ) -> [Result<SVector<f64, D>, FieldError>; N] {
        let v = &self.variant;
        let p = if v.unscaled_destination { 0.0 } else { self.p };
        let dests = positions.map(|q| Destination::new(&self.goal, &q, p));
        let mut accs: [Accumulated<D>; N] = std::array::from_fn(|_| Accumulated {
            sum: WeightedSum::new(),
            inside: None,
        });
        for (k, obstacle) in self.obstacles.iter().enumerate() {
            if !obstacle.obstacle.present(t) {
                continue;
            }
            let state = obstacle.obstacle.at(t);
            for ((position, dest), acc) in positions.iter().zip(&dests).zip(&mut accs) {
                let term = obstacle.term_at(
                    &state,
                    t,
                    position,
                    velocity,
                    dest,
                    self.agent_radius,
                    self.max_input,
                    self.routine,
                    v,
                );
                acc.add(k, &term, self.agent_radius, v);
            }
        }
        std::array::from_fn(|n| {
            let h = accs[n].sum.finish(&dests[n].h_f);
            self.inside_check(&accs[n], t)?;
            finite(h, t)
        })
    }
}

/// The weighted sum of one pass, and the first obstacle the agent is inside (when
/// `nan_inside` is on).
struct Accumulated<const D: usize> {
    sum: WeightedSum<D>,
    inside: Option<usize>,
}

impl<const D: usize> Accumulated<D> {
    /// Adds the term of obstacle `k`.
    #[inline]
    fn add(&mut self, k: usize, term: &ObstacleTerm<D>, agent_radius: f64, v: &FieldVariant) {
        if v.nan_inside && self.inside.is_none() && term.signed_distance - agent_radius <= 0.0 {
            self.inside = Some(k);
        }
        if v.influence_only_weights && !term.in_influence {
            return;
        }
        self.sum
            .add(term.distance, term.in_influence.then_some(&term.h));
    }
}

/// `h` if all its components are finite, else [`FieldError::NonFinite`].
#[inline]
fn finite<const D: usize>(h: SVector<f64, D>, t: f64) -> Result<SVector<f64, D>, FieldError> {
    if all_finite(h.as_slice()) {
        Ok(h)
    } else {
        Err(FieldError::NonFinite { what: "field", t })
    }
}
