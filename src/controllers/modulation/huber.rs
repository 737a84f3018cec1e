//! The modulation as Huber's library writes it (`"variant": "huber"`): the standard modulation
//! of Lukas Huber's `dynamic_obstacle_avoidance` (its `obs_avoidance_interpolation_moving`,
//! which `ModulationAvoider` calls), around its ellipse. Checked against that library's own
//! numbers in `tests/huber.rs` (`docs/controllers.md`, "The modulation against Huber's library").
//!
//! For obstacle k at time t (semi-axes inflated by the agent's radius, `a = s + r`; body
//! coordinates `y = Qᵀ (P − c)`):
//!
//! - the distance-based `Γ_k = 1 + ‖y − y/‖y ⊘ a‖‖ = 1 + ‖y‖ (1 − 1/‖y ⊘ a‖)` outside (one plus
//!   the distance to the boundary along the ray from the center), clamped to 1 inside;
//! - the unit normal `n_k ∝ Q (y ⊘ a²)`, the reference direction `r_k = (P − c)/‖P − c‖`;
//! - each obstacle's own modulation of the relative velocity `ṽ = f − ξ̇_o`, without weights in
//!   its eigenvalues: `ṽ_k = M_k ṽ`, `M_k = E_k diag(1 − δ_k, 1 + δ_k, …) E_k⁻¹`,
//!   `δ_k = 1/Γ_k^(1/ρ)` (Huber, Billard & Slotine 2019, eq. 8–10); without the tail effect the
//!   radial eigenvalue is 1 when `ṽ` leaves the obstacle (`n_k·ṽ > 0`);
//! - the weights of power 1, `w_k = (Γ_k − 1)⁻¹ / Σ_j (Γ_j − 1)⁻¹` (the obstacles with `Γ = 1`
//!   share the weight when there are some);
//! - the directions combined by the library's directional weighted sum (the weighted mean of
//!   the directions' angles from `ṽ/‖ṽ‖`, with its snap of angles within `acos(1 − 10⁻⁵)` of
//!   0 or π), the magnitudes by `Σ_k w_k ‖ṽ_k‖`;
//! - moving obstacles through `ξ̇_o = Σ_k w_k e^(1 − Γ_k) (1.3 max(0, n_k·v_k) n_k + Ω_k (P − c_k))`
//!   (the library's `get_relative_obstacle_velocity`: the normal part of the center's velocity
//!   `v_k`, scaled by 1.3, only when the obstacle comes toward the agent, and the rotation's
//!   velocity at P), and `v_d = ṽ_d + ξ̇_o`. The growth of the semi-axes does not enter (the
//!   library's ellipse has no deformation velocity).
//!
//! The world's box domain enters as the inverted obstacle of the KZB variant (its
//! `Γ_b = 1/‖(P − c) ⊘ h‖_q` is the library's `Γ` of a boundary, `1/‖y ⊘ a‖` inside it, with
//! the superellipse of [`super::BOUNDARY_NORM`] for the box), with velocity 0.

use nalgebra::SVector;

use super::{Modulation, Part};
use crate::geometry::Obstacle;

/// The library's factor on the normal velocity of an obstacle coming toward the agent
/// (`normal_weight_factor` of `get_relative_obstacle_velocity`).
pub const NORMAL_WEIGHT_FACTOR: f64 = 1.3;

/// The library's margin on the cosine under which a direction's angle snaps to 0 or π
/// (`UnitDirection.as_angle`'s `cos_margin`).
pub const COS_MARGIN: f64 = 1e-5;

impl<const D: usize> Modulation<D> {
    /// Obstacle `o`'s part at `(t, P)` in the library's terms (module docs).
    pub(super) fn huber_part(&self, o: &Obstacle<D>, t: f64, p: &SVector<f64, D>) -> Part<D> {
        let st = o.at(t);
        let a = st.semi_axes.add_scalar(self.radius);
        let rel = p - st.center;
        let y = st.rotation.tr_mul(&rel);
        let z = y.component_div(&a).norm();
        let gamma = if z > 1.0 {
            1.0 + (y - y / z).norm()
        } else {
            1.0
        };
        let local = y.component_div(&a).component_div(&a);
        let n = local.norm();
        let normal = if n > 0.0 {
            st.rotation * (local / n)
        } else {
            st.rotation * unit_x::<D>()
        };
        let norm = rel.norm();
        let reference = if norm > 0.0 { rel / norm } else { normal };
        let fade = (1.0 - gamma).exp();
        let toward = normal.dot(&st.velocity);
        let linear = if toward < 0.0 {
            SVector::zeros()
        } else {
            normal * (NORMAL_WEIGHT_FACTOR * toward)
        };
        Part {
            gamma,
            normal,
            reference,
            velocity: linear * fade + (st.angular_velocity * rel) * fade,
        }
    }

    /// The modulated velocity of the library (module docs) from the parts at P and the nominal
    /// velocity `f`.
    pub(super) fn huber_combine(&self, parts: &[Part<D>], f: SVector<f64, D>) -> SVector<f64, D> {
        let weights = huber_weights(parts);
        let mut obstacle_velocity = SVector::<f64, D>::zeros();
        for (q, w) in parts.iter().zip(&weights) {
            obstacle_velocity += q.velocity * *w;
        }
        let relative = f - obstacle_velocity;
        let speed = relative.norm();
        if speed == 0.0 {
            return obstacle_velocity;
        }
        let mut magnitude = 0.0;
        let mut directions: Vec<(f64, SVector<f64, D>)> = Vec::with_capacity(parts.len());
        for (q, w) in parts.iter().zip(&weights) {
            let delta = if q.gamma <= 1.0 {
                1.0
            } else {
                1.0 / q.gamma.powf(1.0 / self.params.rho)
            };
            let lambda_e = 1.0 + delta;
            let alpha = q.normal.dot(&relative) / q.normal.dot(&q.reference);
            let lambda_r = if alpha > 0.0 && !self.params.tail_effect {
                1.0
            } else {
                1.0 - delta
            };
            let modulated = relative * lambda_e + q.reference * ((lambda_r - lambda_e) * alpha);
            let m = modulated.norm();
            magnitude += m * w;
            if *w > 0.0 && m > 0.0 {
                directions.push((*w, modulated / m));
            }
        }
        let direction = directional_weighted_sum(&(relative / speed), &directions);
        direction * magnitude + obstacle_velocity
    }
}

/// The library's weights (`compute_weights` with power 1): `(Γ_k − 1)⁻¹` normalised, or equal
/// shares among the obstacles with `Γ ≤ 1` when there are some.
fn huber_weights<const D: usize>(parts: &[Part<D>]) -> Vec<f64> {
    let touching = parts.iter().filter(|q| q.gamma <= 1.0).count();
    if touching > 0 {
        let share = 1.0 / touching as f64;
        return parts
            .iter()
            .map(|q| if q.gamma <= 1.0 { share } else { 0.0 })
            .collect();
    }
    let raw: Vec<f64> = parts.iter().map(|q| 1.0 / (q.gamma - 1.0)).collect();
    let total: f64 = raw.iter().sum();
    if total == 0.0 {
        return raw;
    }
    raw.iter().map(|w| w / total).collect()
}

/// The first axis `(1, 0, …)`.
fn unit_x<const D: usize>() -> SVector<f64, D> {
    SVector::from_fn(|k, _| if k == 0 { 1.0 } else { 0.0 })
}

/// The library's orthonormal basis with first column `v` (unit), `get_orthogonal_basis`: in
/// 2D `[v, (−v_y, v_x)]`, in 3D `[v, b, v × b]` with `b ∝ (−v_y, v_x, 0)` (or `x̂`).
fn basis<const D: usize>(v: &SVector<f64, D>) -> Vec<SVector<f64, D>> {
    let mut out = vec![*v];
    match D {
        2 => out.push(SVector::from_fn(|k, _| if k == 0 { -v[1] } else { v[0] })),
        3 => {
            let b = SVector::<f64, D>::from_fn(|k, _| match k {
                0 => -v[1],
                1 => v[0],
                _ => 0.0,
            });
            let nb = b.norm();
            let b = if nb > 0.0 { b / nb } else { unit_x::<D>() };
            let c = SVector::<f64, D>::from_fn(|k, _| {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                v[i] * b[j] - v[j] * b[i]
            });
            let nc = c.norm();
            out.push(b);
            out.push(if nc > 0.0 { c / nc } else { c });
        }
        _ => {}
    }
    out
}

/// The library's `get_directional_weighted_sum` of unit `directions` with their weights, about
/// the unit `null` direction: one direction of weight ≥ 1 is returned as it is; otherwise each
/// direction's angle vector from `null` (in the tangent coordinates of [`basis`], snapped to 0
/// or π within [`COS_MARGIN`]) is summed with the weights, and the sum mapped back to a unit
/// vector.
fn directional_weighted_sum<const D: usize>(
    null: &SVector<f64, D>,
    directions: &[(f64, SVector<f64, D>)],
) -> SVector<f64, D> {
    let weight_sum: f64 = directions.iter().map(|d| d.0).sum();
    if directions.len() == 1 && weight_sum >= 1.0 {
        return directions[0].1;
    }
    let base = basis(null);
    let mut angle = vec![0.0; D - 1];
    for (w, d) in directions {
        let cos = base[0].dot(d);
        if cos >= 1.0 - COS_MARGIN {
            continue;
        }
        if cos <= -(1.0 - COS_MARGIN) {
            angle[0] += w * std::f64::consts::PI;
            continue;
        }
        let tangent: Vec<f64> = base[1..].iter().map(|b| b.dot(d)).collect();
        let tn = tangent.iter().map(|x| x * x).sum::<f64>().sqrt();
        let theta = cos.acos();
        for (a, x) in angle.iter_mut().zip(&tangent) {
            *a += w * (x / tn * theta);
        }
    }
    let norm = angle.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        return base[0];
    }
    let mut v = base[0] * norm.cos();
    for (b, a) in base[1..].iter().zip(&angle) {
        v += b * (norm.sin() * a / norm);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn the_basis_is_orthonormal_with_the_null_direction_first() {
        let v = Vector3::new(0.2, -0.5, 0.7).normalize();
        let b = basis(&v);
        assert_eq!(b[0], v);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((b[i].dot(&b[j]) - e).abs() < 1e-15);
            }
        }
        let v = Vector2::new(0.6, 0.8);
        assert_eq!(basis(&v)[1], Vector2::new(-0.8, 0.6));
    }

    #[test]
    fn equal_weights_of_two_directions_give_their_bisector() {
        let null = Vector2::new(1.0, 0.0);
        let a = Vector2::new(0.0, 1.0);
        let b = Vector2::new(1.0, 0.0);
        let d = directional_weighted_sum(&null, &[(0.5, a), (0.5, b)]);
        let expected = Vector2::new(1.0, 1.0).normalize();
        assert!((d - expected).norm() < 1e-15, "{d}");
    }
}
