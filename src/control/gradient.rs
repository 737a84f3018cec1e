//! The rate of change of the field along the agent's motion, `ḣ = (∇h) V` (+ `∂h/∂t` as an
//! option), by central differences — the paper's "symmetric difference quotient" (section
//! "Control Law").
//!
//! Two central-difference forms, both `O(δ²)` accurate for a smooth field:
//! - [`GradientMode::Directional`] (default): `(∇h) V ≈ (h(P + δV̂) − h(P − δV̂))·‖V‖/(2δ)`,
//!   2 field evaluations;
//! - [`GradientMode::Jacobian`]: `(∇h) V ≈ Σ_j V_j (h(P + δe_j) − h(P − δe_j))/(2δ)`,
//!   up to `2D` evaluations.
//!
//! `V` is held fixed in the shifted evaluations (it enters the field through the inflation).
//! The explicit time derivative is `∂h/∂t ≈ (h(P, t + τ) − h(P, t − τ))/(2τ)`.

use nalgebra::SVector;

use crate::field::{FieldError, Scene};

/// Which central difference approximates `(∇h) V`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GradientMode {
    /// Along `V̂` (2 evaluations).
    #[default]
    Directional,
    /// Along each axis (full Jacobian times V, up to `2D` evaluations).
    Jacobian,
}

/// `(∇h) V` at `(t, P)` with step `delta` (module docs). Zero when `V = 0`.
#[inline]
pub fn field_derivative<const D: usize>(
    scene: &Scene<D>,
    mode: GradientMode,
    delta: f64,
    t: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> Result<SVector<f64, D>, FieldError> {
    match mode {
        GradientMode::Directional => {
            let speed = velocity.norm();
            if speed == 0.0 {
                return Ok(SVector::zeros());
            }
            let step = velocity * (delta / speed);
            let plus = scene.field(t, &(position + step), velocity)?;
            let minus = scene.field(t, &(position - step), velocity)?;
            Ok((plus - minus) * (speed / (2.0 * delta)))
        }
        GradientMode::Jacobian => {
            let mut out = SVector::zeros();
            for j in 0..D {
                if velocity[j] == 0.0 {
                    continue;
                }
                let mut shifted = *position;
                shifted[j] += delta;
                let plus = scene.field(t, &shifted, velocity)?;
                shifted[j] = position[j] - delta;
                let minus = scene.field(t, &shifted, velocity)?;
                out += (plus - minus) * (velocity[j] / (2.0 * delta));
            }
            Ok(out)
        }
    }
}

/// `∂h/∂t ≈ (h(P, t + τ) − h(P, t − τ))/(2τ)`.
#[inline]
pub fn time_derivative<const D: usize>(
    scene: &Scene<D>,
    tau: f64,
    t: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> Result<SVector<f64, D>, FieldError> {
    let plus = scene.field(t + tau, position, velocity)?;
    let minus = scene.field(t - tau, position, velocity)?;
    Ok((plus - minus) / (2.0 * tau))
}
