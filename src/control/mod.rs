//! The control law of the paper (section "Control Law") on top of the field: `u = kp (h − V) +
//! kv (∇h) V`, with central differences and the optional saturation `‖u‖ ≤ ū`.
//!
//! - [`cavf`]: the controller [`Cavf`] (implements [`crate::sim::Controller`]).
//! - [`gradient`]: the central differences of `(∇h) V` and `∂h/∂t`.
//! - [`saturation`]: `‖u‖ ≤ ū`.

pub mod cavf;
pub mod gradient;
pub mod saturation;

pub use cavf::{Cavf, DEFAULT_TIME_STEP};
pub use gradient::{GradientMode, field_derivative, time_derivative};
pub use saturation::saturate;
