//! The 3D oracle: the queries of [`crate::oracle`] on parry3d-f64, for an agent ball and an
//! [`Ellipsoid`].

use nalgebra::Vector3;
use parry3d_f64 as parry;

pub use super::ellipsoid::Ellipsoid;
use crate::convert::{vec3_from_glam, vec3_to_glam};

/// The obstacle shape of this dimension.
type ObstacleShape = Ellipsoid;

/// The dimension.
const DIM: usize = 3;

/// The local coordinate axes of the obstacle (probe directions of the depth bound).
const LOCAL_AXES: [parry::math::Vector; DIM] = [
    parry::math::Vector::X,
    parry::math::Vector::Y,
    parry::math::Vector::Z,
];

fn to_glam(v: &Vector3<f64>) -> parry::math::Vector {
    vec3_to_glam(v)
}

fn to_na(v: parry::math::Vector) -> Vector3<f64> {
    vec3_from_glam(v)
}

// The same query code for both dimensions, on this module's `parry`, `DIM`, shape and
// conversions.
#[allow(clippy::duplicate_mod)]
#[path = "queries.rs"]
mod queries;
pub use queries::*;
