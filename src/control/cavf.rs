//! The paper's control law (section "Control Law"):
//!
//! `u = kp (h − V) + kv ḣ`, `ḣ = (∇h) V` (the paper drops `∂h/∂t`; it is an option here,
//! `docs/control.md`), then `u` saturated to `‖u‖ ≤ ū` when the scene has an input bound.
//!
//! Defaults: the gradient step `δ = min_i d_i / 100` over the scene's obstacles (`docs/control.md`,
//! `docs/departures.md`: the smallest `d_i` so that the step is small for every obstacle; `0.003`,
//! the paper's `d_i = 0.3` over 100, for a scene without obstacles), the directional central
//! difference ([`GradientMode::Directional`]), no time derivative, time step `τ = 10⁻³ s` for
//! the time derivative when enabled.

use nalgebra::SVector;

use super::gradient::{GradientMode, field_and_derivative, field_derivative, time_derivative};
use super::saturation::saturate;
use crate::field::error::{all_finite, check};
use crate::field::{FieldError, FieldParams, Scene};
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};

/// Default time step of the central difference `∂h/∂t`, in seconds.
pub const DEFAULT_TIME_STEP: f64 = 1e-3;

/// The CAVF controller: a scene and the gains of the law.
#[derive(Clone, Debug, PartialEq)]
pub struct Cavf<const D: usize> {
    /// The field.
    pub scene: Scene<D>,
    /// Proportional gain `kp`.
    pub kp: f64,
    /// Derivative gain `kv`.
    pub kv: f64,
    /// Central-difference step `δ > 0` of the gradient.
    pub gradient_step: f64,
    /// Which central difference approximates `(∇h) V`.
    pub gradient_mode: GradientMode,
    /// Whether `ḣ` also includes `∂h/∂t` (off by default, as in the paper).
    pub time_derivative: bool,
    /// Central-difference step `τ > 0` of `∂h/∂t`, in seconds.
    pub time_step: f64,
}

impl<const D: usize> Cavf<D> {
    /// The paper's law with gains `kp`, `kv` and the default steps (module docs).
    pub fn new(scene: Scene<D>, kp: f64, kv: f64) -> Result<Self, FieldError> {
        scene.validate()?;
        check("kp", kp, true, "the gain must be finite")?;
        check("kv", kv, true, "the gain must be finite")?;
        let gradient_step = scene.min_influence().unwrap_or(FieldParams::paper().d_i) / 100.0;
        Ok(Self {
            scene,
            kp,
            kv,
            gradient_step,
            gradient_mode: GradientMode::Directional,
            time_derivative: false,
            time_step: DEFAULT_TIME_STEP,
        })
    }

    /// Sets the gradient step `δ > 0` (`None`: the default `min d_i / 100`).
    pub fn with_gradient_step(mut self, step: Option<f64>) -> Result<Self, FieldError> {
        match step {
            Some(s) => {
                check("gradient step", s, s > 0.0, "the step must be positive")?;
                self.gradient_step = s;
            }
            None => {
                self.gradient_step = self
                    .scene
                    .min_influence()
                    .unwrap_or(FieldParams::paper().d_i)
                    / 100.0;
            }
        }
        Ok(self)
    }

    /// Chooses the central difference of `(∇h) V`.
    pub fn with_gradient_mode(mut self, mode: GradientMode) -> Self {
        self.gradient_mode = mode;
        self
    }

    /// Adds (`true`) or drops (`false`, the paper) the explicit `∂h/∂t`, with step `τ > 0`
    /// (`None`: [`DEFAULT_TIME_STEP`]).
    pub fn with_time_derivative(
        mut self,
        enabled: bool,
        time_step: Option<f64>,
    ) -> Result<Self, FieldError> {
        let tau = time_step.unwrap_or(DEFAULT_TIME_STEP);
        check("time step", tau, tau > 0.0, "the step must be positive")?;
        self.time_derivative = enabled;
        self.time_step = tau;
        Ok(self)
    }

    /// `ḣ = (∇h) V` (+ `∂h/∂t` when enabled) at `(t, P, V)`.
    #[inline]
    pub fn field_rate(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<SVector<f64, D>, FieldError> {
        let mut rate = field_derivative(
            &self.scene,
            self.gradient_mode,
            self.gradient_step,
            t,
            position,
            velocity,
        )?;
        if self.time_derivative {
            rate += time_derivative(&self.scene, self.time_step, t, position, velocity)?;
        }
        Ok(rate)
    }

    /// The control at `(t, P, V)`: `u = kp (h − V) + kv ḣ`, saturated, with `h` as the
    /// diagnostics `h_x`, `h_y` (, `h_z`). Errors (never NaN) on a
    /// numerical failure or non-finite input. No allocation.
    #[inline]
    pub fn evaluate(
        &self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, FieldError> {
        let (h, rate) = if self.kv != 0.0 {
            // The field and the stencil of (∇h) V in one pass (one state per obstacle).
            let (h, mut rate) = field_and_derivative(
                &self.scene,
                self.gradient_mode,
                self.gradient_step,
                t,
                position,
                velocity,
            )?;
            if self.time_derivative {
                rate += time_derivative(&self.scene, self.time_step, t, position, velocity)?;
            }
            (h, Some(rate))
        } else {
            (self.scene.field(t, position, velocity)?, None)
        };
        let mut u = (h - velocity) * self.kp;
        if let Some(rate) = rate {
            u += rate * self.kv;
        }
        if !all_finite(u.as_slice()) {
            return Err(FieldError::NonFinite { what: "control", t });
        }
        let (u, saturated) = saturate(u, self.scene.max_input);
        let mut diagnostics = Diagnostics::new();
        for (k, name) in ["h_x", "h_y", "h_z"].into_iter().take(D).enumerate() {
            diagnostics.push(name, h[k]);
        }
        Ok(ControlOutput {
            u,
            saturated,
            diagnostics,
        })
    }
}

impl<const D: usize> Controller<D> for Cavf<D> {
    #[inline]
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        Ok(self.evaluate(t, position, velocity)?)
    }

    /// The field `h(t, P, 0)` (the inflation vanishes at rest).
    fn velocity_field(&self, t: f64, position: &SVector<f64, D>) -> Option<SVector<f64, D>> {
        self.scene.field(t, position, &SVector::zeros()).ok()
    }
}
