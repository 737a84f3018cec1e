//! The 2D oracle: the queries of [`crate::oracle`] on parry2d-f64, for an agent disk and an
//! [`Ellipse`].

use nalgebra::Vector2;
use parry2d_f64 as parry;

pub use super::ellipse::Ellipse;
use crate::convert::{vec2_from_glam, vec2_to_glam};

/// The obstacle shape of this dimension.
type ObstacleShape = Ellipse;

/// The dimension.
const DIM: usize = 2;

/// The local coordinate axes of the obstacle (probe directions of the depth bound).
const LOCAL_AXES: [parry::math::Vector; DIM] = [parry::math::Vector::X, parry::math::Vector::Y];

fn to_glam(v: &Vector2<f64>) -> parry::math::Vector {
    vec2_to_glam(v)
}

fn to_na(v: parry::math::Vector) -> Vector2<f64> {
    vec2_from_glam(v)
}

// The same query code for both dimensions, on this module's `parry`, `DIM`, shape and
// conversions.
#[allow(clippy::duplicate_mod)]
#[path = "queries.rs"]
mod queries;
pub use queries::*;
