//! # cavf — collision-avoidance vector fields among moving, deforming ellipses and ellipsoids
//!
//! An implementation of Braquet & Bakolas, "Vector Field-based Collision Avoidance for Moving
//! Obstacles with Time-Varying Elliptical Shape", in 2D and 3D, with Rapier worlds and an
//! independent parry oracle.
//!
//! Layers (each depends only on those above it):
//! - [`geometry`] — the core geometry (nalgebra only): closest points on ellipses/ellipsoids,
//!   the obstacle model and boundary velocities.
//! - [`convert`] — the only nalgebra ↔ glam (parry/rapier) conversions.
//! - [`oracle`] — the independent parry oracle: exact support-map ellipses/ellipsoids, GJK/EPA
//!   clearance, intersection and swept tests.

#![warn(missing_docs)]

pub mod convert;
pub mod geometry;
pub mod oracle;
