//! Dynamical-system modulation (Khansari-Zadeh & Billard 2012, "A dynamical system approach to
//! realtime obstacle avoidance", Auton. Robots 32; Huber, Billard & Slotine 2019, "Avoidance of
//! convex and concave obstacles with convergence ensured through contraction", RA-L 4(2)),
//! tracked by the double integrator.
//!
//! For obstacle k at time t (semi-axes inflated by the agent's radius, `a = s + r`; body
//! coordinates `y = Qᵀ (P − c)`):
//!
//! - the Γ-function of the ellipse/ellipsoid, `Γ_k = Σ_i (y_i / a_i)²` (KZB 2012, eq. 3 with
//!   `p_i = 1`): 1 on the boundary, > 1 outside (clamped to ≥ 1 inside, as in Huber's code);
//! - the normal `n_k ∝ Q (y ∘ a⁻²)` (the gradient of Γ) and the reference direction
//!   `r_k = (P − c)/‖P − c‖` (Huber 2019, reference point at the center);
//! - the modulation `M_k = E_k D_k E_k⁻¹` with `E_k = [r_k, e_1, …, e_{D−1}]` (`e_j` an
//!   orthonormal basis of the tangent hyperplane `n_k⊥`) and
//!   `D_k = diag(1 − w_k/Γ_k^(1/ρ), 1 + w_k/Γ_k^(1/ρ), …)` (Huber 2019, eq. 8–10; the weights
//!   inside the eigenvalues as in KZB 2012, eq. 19). Since every tangent eigenvalue is the
//!   same, `M_k f = λ_e f + (λ_r − λ_e) α r_k` with `α = (n_k·f)/(n_k·r_k)`: no inverse;
//! - without the tail effect (KZB 2012, eq. 13, the default), `λ_r = 1` when the relative
//!   velocity leaves the obstacle (`n_k·(f − ξ̇_o) ≥ 0`);
//! - inverse-distance weights, squared, `w_k = (Γ_k − 1)⁻² / Σ_j (Γ_j − 1)⁻²` (the power 2 is
//!   cavf's choice for this variant; Huber's library normalises `(Γ_k − 1)⁻¹`, see
//!   `huber`); the obstacles with `Γ = 1` share the weight when there are some;
//! - moving obstacles through the relative velocity (KZB 2012, eq. 21–23):
//!   `v_d = M̄ (f − ξ̇_o) + ξ̇_o`, `M̄ = Π_k M_k`, `ξ̇_o = Σ_k w_k V_b,k`, where `V_b,k` is the
//!   velocity of obstacle k's closest boundary point (translation, rotation and growth,
//!   [`ObstacleState::boundary_velocity`](crate::geometry::ObstacleState::boundary_velocity));
//! - the world's box domain (center `c`, half-sides shrunk by the agent's radius, `h`) is one
//!   inverted obstacle (Huber, Billard & Slotine 2019, §V "inverted obstacles": the free space
//!   is the inside of the boundary, with `Γ` of the inside): `Γ_b = 1/‖(P − c) ⊘ h‖_q`, 1 on
//!   the boundary, growing to ∞ at the center, the reference point; `r_b = −(P − c)/‖P − c‖`,
//!   `n_b = −∇‖(P − c) ⊘ h‖_q` (into the free space), velocity 0. With `q = 16`
//!   ([`BOUNDARY_NORM`]) the boundary is the superellipse inscribed in the box, touching each
//!   face at its center and cutting its corners (to 2^(−1/16) ≈ 0.958 of the corner's distance
//!   along a diagonal): smooth, so that `v_d` and its central difference stay continuous (the
//!   exact box, `q = ∞`, would switch normals on the diagonals);
//! - the nominal dynamical system is the linear attractor `f(P) = −k_f (P − Pf)` (KZB 2012);
//! - tracked by `u = k (v_d − V) + v̇_d`, with `v̇_d = ∂v_d/∂t + (∇v_d) V` by the central
//!   difference `(v_d(t + τ, P + τV) − v_d(t − τ, P − τV)) / 2τ`, saturated to `ū`.
//!
//! Two variants (`"variant"` of the `controller` section):
//!
//! - `"kzb"` (the default), the form above: KZB 2012's `Γ` and its weights inside the
//!   eigenvalues, the product of the modulations, the boundary point's velocity;
//! - `"huber"`, the modulation of Huber's library (`dynamic_obstacle_avoidance`), in
//!   `huber`: its distance-based `Γ`, weights of power 1, each obstacle's modulation combined
//!   by a directional weighted mean, and its own treatment of moving obstacles. Its velocities
//!   equal the library's to 1e-9 (`tests/huber.rs`).
//!
//! Defaults: `ρ = 1` (both papers), `k_f = 1 s⁻¹` (KZB 2012's `f = −(ξ − ξ*)`), tracking gain
//! `k = 3 s⁻¹` (the CAVF's `kp`), no tail effect, `τ = 10⁻⁴ s`.

mod huber;

use nalgebra::SVector;

use super::params::{ParameterError, require};
use super::{Domain, Environment, finite};
use crate::control::saturate;
use crate::geometry::Obstacle;
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};

/// The exponent `q` of the boundary's `Γ = 1/‖(P − c) ⊘ h‖_q` (module docs).
pub const BOUNDARY_NORM: f64 = 16.0;

/// Which modulation (module docs): KZB's form or the one of Huber's library.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModulationVariant {
    /// Khansari-Zadeh & Billard 2012: `Γ = ‖y ⊘ a‖²`, squared weights inside the eigenvalues,
    /// the product of the modulations.
    #[default]
    Kzb,
    /// Huber's `dynamic_obstacle_avoidance` library: the distance-based `Γ`, weights of power
    /// 1, the directional weighted mean of the modulations, its treatment of moving obstacles.
    Huber,
}

/// Parameters of the modulation (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModulationParams {
    /// Reactivity `ρ > 0` of the eigenvalues `1 ∓ 1/Γ^(1/ρ)`.
    pub rho: f64,
    /// Gain `k_f > 0` of the linear attractor `f = −k_f (P − Pf)`, s⁻¹.
    pub k_f: f64,
    /// Tracking gain `k > 0` of `u = k (v_d − V) + v̇_d`, s⁻¹.
    pub tracking_gain: f64,
    /// Keep the modulation behind the obstacle (KZB 2012's "tail effect"); off by default.
    pub tail_effect: bool,
    /// Step `τ > 0` of the central difference of `v̇_d`, s.
    pub time_step: f64,
    /// The modulation's form: `kzb` (the default) or `huber`.
    pub variant: ModulationVariant,
}

impl Default for ModulationParams {
    fn default() -> Self {
        Self {
            rho: 1.0,
            k_f: 1.0,
            tracking_gain: 3.0,
            tail_effect: false,
            time_step: 1e-4,
            variant: ModulationVariant::Kzb,
        }
    }
}

impl ModulationParams {
    /// Checks that every number is finite and positive.
    pub fn validate(&self) -> Result<(), ParameterError> {
        require("rho", self.rho, self.rho > 0.0, "a number > 0")?;
        require("k_f", self.k_f, self.k_f > 0.0, "a number > 0")?;
        require(
            "tracking_gain",
            self.tracking_gain,
            self.tracking_gain > 0.0,
            "a number > 0",
        )?;
        require(
            "time_step",
            self.time_step,
            self.time_step > 0.0,
            "a number > 0",
        )
    }
}

/// A numerical failure of the modulation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the modulated {what} is not finite at t = {t}")]
pub struct ModulationError {
    /// What was computed.
    pub what: &'static str,
    /// Time of the evaluation.
    pub t: f64,
}

/// One obstacle's part of the modulation at a point.
struct Part<const D: usize> {
    gamma: f64,
    normal: SVector<f64, D>,
    reference: SVector<f64, D>,
    velocity: SVector<f64, D>,
}

/// The modulated dynamical system, tracked by the double integrator (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Modulation<const D: usize> {
    params: ModulationParams,
    goal: SVector<f64, D>,
    obstacles: Vec<Obstacle<D>>,
    domain: Option<Domain<D>>,
    radius: f64,
    max_input: Option<f64>,
}

impl<const D: usize> Modulation<D> {
    /// The law for `env`.
    pub fn new(params: ModulationParams, env: Environment<D>) -> Result<Self, ParameterError> {
        params.validate()?;
        Ok(Self {
            params,
            goal: env.goal,
            obstacles: env.obstacles,
            domain: env.domain.map(|(d, _)| d),
            radius: env.agent_radius,
            max_input: env.max_input,
        })
    }

    fn part(&self, o: &Obstacle<D>, t: f64, p: &SVector<f64, D>) -> Part<D> {
        let st = o.at(t);
        let a = st.semi_axes.add_scalar(self.radius);
        let rel = p - st.center;
        let y = st.rotation.tr_mul(&rel);
        let z = y.component_div(&a);
        let gamma = z.norm_squared().max(1.0);
        let normal = st.rotation * z.component_div(&a);
        let norm = rel.norm();
        let reference = if norm > 0.0 { rel / norm } else { normal };
        let pb = st.project(p).point;
        Part {
            gamma,
            normal,
            reference,
            velocity: st.boundary_velocity(&pb),
        }
    }

    /// The domain's part: the inside of the box, shrunk by the agent's radius to half-sides
    /// `h`, as an inverted obstacle (module docs). `None` at the box's center, where its weight
    /// is 0.
    fn boundary_part(&self, d: &Domain<D>, p: &SVector<f64, D>) -> Option<Part<D>> {
        let h = d
            .half_sides()
            .add_scalar(-self.radius)
            .map(|x| x.max(f64::MIN_POSITIVE));
        let rel = p - d.center();
        let z = rel.component_div(&h);
        let largest = z.amax();
        if !(largest > 0.0) {
            return None;
        }
        let q = BOUNDARY_NORM;
        let w = z / largest;
        let norm = largest * w.iter().map(|x| x.abs().powf(q)).sum::<f64>().powf(1.0 / q);
        // ∇‖z‖_q = (|z_k|/‖z‖_q)^(q−1) sign(z_k) / h_k: outward; the normal into the free space
        // is its opposite.
        let gradient = SVector::<f64, D>::from_fn(|k, _| {
            (z[k].abs() / norm).powf(q - 1.0) * z[k].signum() / h[k]
        });
        Some(Part {
            gamma: (1.0 / norm).max(1.0),
            normal: -gradient,
            reference: -rel / rel.norm(),
            velocity: SVector::zeros(),
        })
    }

    /// The modulated velocity `v_d(t, P)` and the smallest `Γ` (module docs).
    pub fn desired_velocity(&self, t: f64, position: &SVector<f64, D>) -> (SVector<f64, D>, f64) {
        let f = -(position - self.goal) * self.params.k_f;
        if self.obstacles.is_empty() && self.domain.is_none() {
            return (f, f64::INFINITY);
        }
        let huber = self.params.variant == ModulationVariant::Huber;
        let mut parts: Vec<Part<D>> = Vec::with_capacity(self.obstacles.len() + 1);
        parts.extend(self.obstacles.iter().filter(|o| o.present(t)).map(|o| {
            if huber {
                self.huber_part(o, t, position)
            } else {
                self.part(o, t, position)
            }
        }));
        if let Some(d) = &self.domain {
            parts.extend(self.boundary_part(d, position));
        }
        if parts.is_empty() {
            return (f, f64::INFINITY);
        }
        let min_gamma = parts.iter().map(|q| q.gamma).fold(f64::INFINITY, f64::min);
        if huber {
            return (self.huber_combine(&parts, f), min_gamma);
        }
        (self.kzb_combine(&parts, f), min_gamma)
    }

    /// KZB's combination of the parts at P with the nominal velocity `f` (module docs).
    fn kzb_combine(&self, parts: &[Part<D>], f: SVector<f64, D>) -> SVector<f64, D> {
        // Inverse-distance weights; obstacles touched (Γ = 1) take the whole weight.
        let touching = parts.iter().filter(|q| q.gamma <= 1.0).count();
        let weight = |q: &Part<D>| -> f64 {
            if touching > 0 {
                if q.gamma <= 1.0 {
                    1.0 / touching as f64
                } else {
                    0.0
                }
            } else {
                (q.gamma - 1.0).powi(-2)
            }
        };
        let total: f64 = if touching > 0 {
            1.0
        } else {
            parts.iter().map(weight).sum()
        };
        let mut obstacle_velocity = SVector::<f64, D>::zeros();
        for q in parts {
            obstacle_velocity += q.velocity * (weight(q) / total);
        }
        let relative = f - obstacle_velocity;
        let mut g = relative;
        for q in parts.iter().rev() {
            let w = weight(q) / total;
            if w == 0.0 {
                continue;
            }
            let delta = w / q.gamma.powf(1.0 / self.params.rho);
            let lambda_e = 1.0 + delta;
            let leaving = q.normal.dot(&relative) >= 0.0;
            let lambda_r = if leaving && !self.params.tail_effect {
                1.0
            } else {
                1.0 - delta
            };
            let alpha = q.normal.dot(&g) / q.normal.dot(&q.reference);
            g = g * lambda_e + q.reference * ((lambda_r - lambda_e) * alpha);
        }
        g + obstacle_velocity
    }
}

impl<const D: usize> Controller<D> for Modulation<D> {
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        let tau = self.params.time_step;
        let (v_d, min_gamma) = self.desired_velocity(t, position);
        let (plus, _) = self.desired_velocity(t + tau, &(position + velocity * tau));
        let (minus, _) = self.desired_velocity(t - tau, &(position - velocity * tau));
        let v_d_rate = (plus - minus) / (2.0 * tau);
        let u = (v_d - velocity) * self.params.tracking_gain + v_d_rate;
        if !finite(&u) {
            return Err(ModulationError { what: "control", t }.into());
        }
        let (u, saturated) = saturate(u, self.max_input);
        let mut diagnostics = Diagnostics::new();
        for (k, name) in ["vd_x", "vd_y", "vd_z"].into_iter().take(D).enumerate() {
            diagnostics.push(name, v_d[k]);
        }
        if min_gamma.is_finite() {
            diagnostics.push("min_gamma", min_gamma);
        }
        Ok(ControlOutput {
            u,
            saturated,
            diagnostics,
        })
    }

    /// The modulated velocity `v_d(t, P)`.
    fn velocity_field(&self, t: f64, position: &SVector<f64, D>) -> Option<SVector<f64, D>> {
        let v = self.desired_velocity(t, position).0;
        finite(&v).then_some(v)
    }
}

impl super::ControllerConfig for ModulationParams {
    fn validate(&self) -> Result<(), ParameterError> {
        ModulationParams::validate(self)
    }

    fn build<const D: usize>(
        &self,
        env: Environment<D>,
    ) -> Option<Result<super::BoxedController<D>, ParameterError>> {
        Some(Modulation::new(*self, env).map(|c| Box::new(c) as super::BoxedController<D>))
    }
}
