//! # cavf — collision-avoidance vector fields among moving, deforming ellipses and ellipsoids
//!
//! An implementation of Braquet & Bakolas, "Vector Field-based Collision Avoidance for Moving
//! Obstacles with Time-Varying Elliptical Shape", in 2D and 3D, with Rapier worlds and an
//! independent parry oracle.
//!
//! Layers (each depends only on those above it):
//! - [`geometry`] — the core geometry (nalgebra only): closest points on ellipses/ellipsoids,
//!   the obstacle model and boundary velocities.
//! - [`field`] — the collision-avoidance vector field `h` (nalgebra and geometry only).
//! - [`sim`] — the controller interface and a plain RK4 closed-loop integrator.
//! - [`control`] — the control law `u = kp (h − V) + kv (∇h) V` with bounded input (implements
//!   the controller interface of [`sim`]).

#![warn(missing_docs)]

pub mod geometry;
pub mod field;
pub mod control;
pub mod sim;
