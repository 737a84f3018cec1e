//! The rate of change of the field along the agent's motion, `ḣ = (∇h) V` (+ `∂h/∂t` as an
//! option), by central differences — the paper's "symmetric difference quotient" (section
//! "Control Law").
//!
//! Two central-difference forms, both `O(δ²)` accurate for a smooth field:
//! - [`GradientMode::Directional`] (default): `(∇h) V ≈ (h(P + δV̂) − h(P − δV̂))·‖V‖/(2δ)`,
//!   2 field evaluations;
//! - [`GradientMode::Jacobian`]: `(∇h) V ≈ Σ_j V_j (h(P + δe_j) − h(P − δe_j))/(2δ)`,
//!   up to `2D` evaluations;
//! - [`GradientMode::JumpLimited`] (a remedy): the directional form, limited to the smaller
//!   one-sided quotient where the stencil straddles a jump of the field.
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
    /// Along `V̂`, but where the forward and backward quotients `a = (h(P+δV̂) − h(P))/δ` and
    /// `b = (h(P) − h(P−δV̂))/δ` disagree by more than a factor [`JUMP_RATIO`] in norm (a jump
    /// of the field inside the stencil, e.g. the half-line behind an obstacle), each component
    /// is the minmod of `a` and `b` (the one nearer 0 when they share a sign, else 0); the
    /// central difference elsewhere (3 evaluations). A remedy, not the paper's law.
    JumpLimited,
}

/// The disagreement of the one-sided quotients, in norm, above which
/// [`GradientMode::JumpLimited`] limits the difference.
pub const JUMP_RATIO: f64 = 4.0;

/// `minmod(a, b)`: the one of `a`, `b` nearer 0 when they share a sign, else 0.
#[inline]
fn minmod(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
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
        GradientMode::JumpLimited => {
            let speed = velocity.norm();
            if speed == 0.0 {
                return Ok(SVector::zeros());
            }
            let step = velocity * (delta / speed);
            let center = scene.field(t, position, velocity)?;
            let plus = scene.field(t, &(position + step), velocity)?;
            let minus = scene.field(t, &(position - step), velocity)?;
            Ok(jump_limited(&center, &plus, &minus, speed, delta))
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

/// The [`GradientMode::JumpLimited`] quotient from `h` at `P`, `P + δV̂` and `P − δV̂`.
#[inline]
fn jump_limited<const D: usize>(
    center: &SVector<f64, D>,
    plus: &SVector<f64, D>,
    minus: &SVector<f64, D>,
    speed: f64,
    delta: f64,
) -> SVector<f64, D> {
    let (a, b) = (plus - center, center - minus);
    let (na, nb) = (a.norm(), b.norm());
    if na.max(nb) <= JUMP_RATIO * na.min(nb) {
        return (plus - minus) * (speed / (2.0 * delta));
    }
    a.zip_map(&b, minmod) * (speed / delta)
}

/// `h(t, P)` and `(∇h) V`, the values of [`Scene::field`] and [`field_derivative`] bit for
/// bit (and the first of their errors, in that order). The stencil along `V̂` is one pass of
/// [`Scene::fields`] over the points `P`, `P + δV̂`, `P − δV̂`: each obstacle's state at `t`
/// is computed once for the three evaluations.
#[inline]
pub fn field_and_derivative<const D: usize>(
    scene: &Scene<D>,
    mode: GradientMode,
    delta: f64,
    t: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> Result<(SVector<f64, D>, SVector<f64, D>), FieldError> {
    let speed = velocity.norm();
    if mode == GradientMode::Jacobian || speed == 0.0 {
        let h = scene.field(t, position, velocity)?;
        let rate = field_derivative(scene, mode, delta, t, position, velocity)?;
        return Ok((h, rate));
    }
    let step = velocity * (delta / speed);
    let [center, plus, minus] =
        scene.fields(t, &[*position, position + step, position - step], velocity);
    let (center, plus, minus) = (center?, plus?, minus?);
    let rate = if mode == GradientMode::Directional {
        (plus - minus) * (speed / (2.0 * delta))
    } else {
        jump_limited(&center, &plus, &minus, speed, delta)
    };
    Ok((center, rate))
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
