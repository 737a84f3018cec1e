//! Motion models: how an obstacle's center, orientation and semi-axes evolve in time.
//!
//! A model answers two questions, and they are all the rest of cavf asks of an obstacle:
//!
//! - [`Motion::state`]: the exact pose `c(t)`, `Q(t)`, `s(t)` at a time t with its true rates
//!   `ċ`, `Ω = Q̇ Qᵀ`, `ṡ` (the field's boundary velocity `V_b` is built from them, paper eq. (4));
//! - [`Motion::speed_bound`]: a rigorous upper bound, over an interval, of the speed of every
//!   boundary point, `sup (|ċ| + |ω|·max_j s_j + max_j |ṡ_j|)` (the Lipschitz constant the
//!   certificate needs, docs/certificate.md).
//!
//! One file per model: [`constant`] (the paper's model), [`waypoints`] (timed keyframes,
//! cubic Hermite or linear), [`oscillation`] (the constant model plus sinusoids); [`hermite`]
//! holds the cubic pieces and Bernstein bounds they share.

pub mod constant;
pub mod hermite;
pub mod oscillation;
pub mod presence;
pub mod waypoints;

use std::any::Any;
use std::fmt::Debug;

pub use constant::Constant;
pub use oscillation::{Oscillation, Sinusoid};
pub use presence::Present;
pub use waypoints::{Interpolation, Keyframe, KeyframeError, Waypoints};

use super::obstacle::ObstacleState;

/// The smallest value of one semi-axis over a time span and where it is reached (for the
/// validation that every semi-axis stays positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SemiAxisLow {
    /// The body axis (0-based).
    pub axis: usize,
    /// The time of the smallest value.
    pub time: f64,
    /// The smallest value (a lower bound for models whose minimum is not exact).
    pub value: f64,
}

/// The size of the numbers behind a computed state: the computed center and semi-axes are within
/// `16 ε · magnitude` of the model's exact ones, and the computed rotation moves a point at
/// distance ρ from the center by at most `16 ε (1 + angle) ρ` from where the model's exact
/// rotation puts it (its angle is computed within a few ulps of `angle` and its entries are
/// within a few ulps of orthonormal). The certificate's allowance is built on these two bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoundingScale {
    /// A bound of the sum of the magnitudes of the terms that make up the center and the
    /// semi-axes (e.g. `|c0| + |v||t| + max s0 + max|ṡ||t|` for the constant model).
    pub magnitude: f64,
    /// A bound of the magnitude of the rotation angle (`|ω||t|` for the constant model).
    pub angle: f64,
}

/// A motion model of an ellipse (`D = 2`) or ellipsoid (`D = 3`).
pub trait Motion<const D: usize>: Debug + Send + Sync + Any {
    /// The model's name as written in world files (`"constant"`, `"waypoints"`, ...).
    fn kind(&self) -> &'static str;

    /// The exact state at time `t`: pose, semi-axes and their time derivatives.
    fn state(&self, t: f64) -> ObstacleState<D>;

    /// A rigorous upper bound, over `[t0, t1]`, of
    /// `|ċ(t)| + |ω(t)|·max_j s_j(t) + max_j |ṡ_j(t)|`, rounded up (docs/certificate.md,
    /// "The Lipschitz bound").
    fn speed_bound(&self, t0: f64, t1: f64) -> f64;

    /// The smallest semi-axis over `[0, t_end]`: exact, or a rigorous lower bound.
    fn lowest_semi_axis(&self, t_end: f64) -> SemiAxisLow;

    /// The size of the numbers from which [`Motion::state`] computes the state at `t`, for the
    /// certificate's rounding allowance (docs/certificate.md, "Rounding").
    fn rounding_scale(&self, t: f64) -> RoundingScale;

    /// Whether the obstacle never moves, turns or deforms.
    fn is_static(&self) -> bool {
        false
    }

    /// Whether the semi-axes may change over time.
    fn is_deforming(&self) -> bool {
        true
    }

    /// The closed interval `[from, until]` outside which the obstacle does not exist
    /// ([`Present`]); `None` (the default): it exists at every time.
    fn presence(&self) -> Option<(f64, f64)> {
        None
    }

    /// The model as [`Any`], so that code which knows a model (the authors' variant, the
    /// overlap check of constant motions) can read its parameters.
    fn as_any(&self) -> &dyn Any;

    /// Whether `other` is an equal model of the same kind (obstacle equality): a model with
    /// parameters answers [`same_model`]`(self, other)`; a model extended online (a crowd's
    /// pedestrian, a belief) answers `false`, so that it equals only itself (the same shared
    /// motion).
    fn same_as(&self, other: &dyn Motion<D>) -> bool;
}

/// Whether `other` is a model of type `M` equal to `model`.
pub fn same_model<M: PartialEq + 'static, const D: usize>(
    model: &M,
    other: &dyn Motion<D>,
) -> bool {
    other.as_any().downcast_ref::<M>() == Some(model)
}

/// `x·(1 + 16ε)`: an upper bound rounded up by more than the rounding of the few operations
/// that produced `x`.
pub fn round_up(x: f64) -> f64 {
    x * (1.0 + 16.0 * f64::EPSILON)
}
