//! The `oscillation` model: the obstacle's constant model plus sinusoids of its center,
//! orientation and semi-axes ([`crate::geometry::motion::oscillation`]).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{At, MotionConfig};
use crate::geometry::motion::{Constant, Motion, Oscillation, Sinusoid};
use crate::world::angle::AngleSpec;
use crate::world::error::WorldError;

/// `{"model": "oscillation", ...}`: each sinusoid optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OscillationSpec {
    /// The center's sinusoid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<SinusoidSpec>,
    /// The orientation's sinusoid: heading (2D) or rotation vector (3D).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<SinusoidSpec>,
    /// The semi-axes' sinusoid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_axes: Option<SinusoidSpec>,
}

/// `A ⊙ sin(2π f t + φ)`: amplitudes, frequencies (Hz; one number for every component, or one
/// per component) and phases (rad; default 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidSpec {
    /// Amplitudes: an array (a number for the 2D heading).
    pub amplitude: AngleSpec,
    /// Frequencies, Hz (≥ 0).
    pub frequency: AngleSpec,
    /// Phases, rad (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<AngleSpec>,
}

impl MotionConfig for OscillationSpec {
    const KEYFRAMED: bool = false;
    const FIELD: &'static str = "model";
    const SHAPE_FIELD: &'static str = "semi_axes";

    fn build<const D: usize>(
        &self,
        at: &At,
        constant: impl FnOnce() -> Result<Constant<D>, WorldError>,
    ) -> Result<Arc<dyn Motion<D>>, WorldError> {
        Ok(Arc::new(oscillation::<D>(at, self, constant()?)?))
    }
}

/// The constant part plus the sinusoids.
fn oscillation<const D: usize>(
    at: &At,
    m: &OscillationSpec,
    base: Constant<D>,
) -> Result<Oscillation<D>, WorldError> {
    fn sinusoid<const N: usize>(
        at: &At,
        path: &str,
        s: &Option<SinusoidSpec>,
        n: usize,
        scalar: bool,
    ) -> Result<Sinusoid<N>, WorldError> {
        let Some(s) = s else {
            return Ok(Sinusoid::zero());
        };
        let amplitude = at.components(&format!("{path}.amplitude"), &s.amplitude, n, scalar)?;
        let frequency = at.components(&format!("{path}.frequency"), &s.frequency, n, true)?;
        let phase = match &s.phase {
            None => vec![0.0; n],
            Some(p) => at.components(&format!("{path}.phase"), p, n, true)?,
        };
        if let Some(k) = frequency.iter().position(|f| !(*f >= 0.0)) {
            return Err(at.err(
                &format!("{path}.frequency"),
                format!(
                    "component {k} = {} is negative: expected a frequency ≥ 0 Hz",
                    frequency[k]
                ),
            ));
        }
        let mut out = Sinusoid::<N>::zero();
        for k in 0..n {
            out.amplitude[k] = amplitude[k];
            out.frequency[k] = frequency[k];
            out.phase[k] = phase[k];
        }
        Ok(out)
    }
    let k = if D == 2 { 1 } else { 3 };
    let osc = Oscillation {
        center: sinusoid::<D>(at, "center", &m.center, D, false)?,
        rotation: sinusoid::<3>(at, "rotation", &m.rotation, k, D == 2)?,
        semi_axes: sinusoid::<D>(at, "semi_axes", &m.semi_axes, D, false)?,
        base,
    };
    Ok(osc)
}
