//! # cavf — collision-avoidance vector fields among moving, deforming ellipses and ellipsoids
//!
//! An implementation of Braquet & Bakolas, "Vector Field-based Collision Avoidance for Moving
//! Obstacles with Time-Varying Elliptical Shape", in 2D and 3D, with Rapier worlds and an
//! independent parry oracle.
//!
//! Layers (each depends only on those above it):
//! - [`geometry`] — the core geometry (nalgebra only): closest points on ellipses/ellipsoids,
//!   the obstacle model and boundary velocities.
//! - [`world`] — world files (JSON): parsing, validation, typed worlds, the paper's scenarios.
//! - [`output`] — trajectory CSV, report JSON and SVG figures, written atomically.
//! - [`campaign`] — seeded random worlds, campaign results, summaries, shards and merges.

#![warn(missing_docs)]

pub mod campaign;
pub mod geometry;
pub mod output;
pub mod world;
