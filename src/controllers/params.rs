//! The registry of controller kinds: one line per kind in [`controllers!`](crate::controllers)
//! below generates [`ControllerKind`] (the names) and [`ControllerParams`] (the world file's
//! `controller` section, internally tagged by `kind`, which the command line and Python use
//! too), and dispatches [`ControllerConfig`] to each kind's parameters; and the errors of bad
//! parameters.

use std::fmt;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{BoxedController, Environment};

/// The parameters of one controller kind: the fields of its world-file `controller` section
/// (every field optional, with the default of [`Default`]; unknown keys are errors), their
/// ranges, and how the controller is built. A kind is one file under `src/controllers/` with
/// its controller and an implementation of this trait, plus its line in the registry.
///
/// ```
/// use cavf::controllers::{BoxedController, ControllerConfig, Environment, ParameterError};
/// use cavf::sim::{ControlError, ControlOutput, Controller};
/// use nalgebra::SVector;
/// use serde::{Deserialize, Serialize};
///
/// /// Parameters of a law `u = −k (P − Pf)`.
/// #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
/// #[serde(default, deny_unknown_fields)]
/// pub struct SpringParams {
///     /// Gain, s⁻².
///     pub k: f64,
/// }
///
/// impl Default for SpringParams {
///     fn default() -> Self {
///         Self { k: 1.0 }
///     }
/// }
///
/// struct Spring<const D: usize> {
///     k: f64,
///     goal: SVector<f64, D>,
/// }
///
/// impl<const D: usize> Controller<D> for Spring<D> {
///     fn control(
///         &mut self,
///         _t: f64,
///         p: &SVector<f64, D>,
///         _v: &SVector<f64, D>,
///     ) -> Result<ControlOutput<D>, ControlError> {
///         Ok(ControlOutput::new(-(p - self.goal) * self.k))
///     }
/// }
///
/// impl ControllerConfig for SpringParams {
///     fn validate(&self) -> Result<(), ParameterError> {
///         cavf::controllers::require("k", self.k, self.k > 0.0, "a number > 0")
///     }
///
///     fn build<const D: usize>(
///         &self,
///         env: Environment<D>,
///     ) -> Option<Result<BoxedController<D>, ParameterError>> {
///         Some(self.validate().map(|()| {
///             Box::new(Spring { k: self.k, goal: env.goal }) as BoxedController<D>
///         }))
///     }
/// }
///
/// let p: SpringParams = serde_json::from_str(r#"{"k": 2.0}"#).unwrap();
/// assert_eq!(p.k, 2.0);
/// assert!(SpringParams { k: -1.0 }.validate().is_err());
/// ```
pub trait ControllerConfig:
    Copy + Default + PartialEq + fmt::Debug + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// Checks every parameter's range.
    fn validate(&self) -> Result<(), ParameterError>;

    /// The controller for `env`, checked; `None` for the CAVF, which is built from the world's
    /// `field` and `control` sections (`run::setup`).
    fn build<const D: usize>(
        &self,
        env: Environment<D>,
    ) -> Option<Result<BoxedController<D>, ParameterError>>;
}

/// Generates the registry from one line per kind: `Variant = "name" => ParamsType,`.
macro_rules! controllers {
    ($($(#[$doc:meta])* $kind:ident = $name:literal => $params:ty,)+) => {
        /// Which controller drives the agent.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum ControllerKind {
            #[default]
            $($(#[$doc])* $kind,)+
        }

        impl ControllerKind {
            /// Every kind, in the order of the registry.
            pub const ALL: [ControllerKind; [$($name),+].len()] = [$(ControllerKind::$kind),+];

            /// The name used in world files, on the command line and in reports.
            pub fn name(self) -> &'static str {
                match self {
                    $(ControllerKind::$kind => $name,)+
                }
            }

            /// The kind's parameters with their defaults.
            pub fn defaults(self) -> ControllerParams {
                match self {
                    $(ControllerKind::$kind => ControllerParams::$kind(<$params>::default()),)+
                }
            }
        }

        /// A controller and its parameters: the world file's `controller` section
        /// (`{"kind": "cbf", "alpha": 2.0}`; `{"kind": "cavf"}` by default, the CAVF taking
        /// the `field` and `control` sections).
        #[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "kind")]
        pub enum ControllerParams {
            $($(#[$doc])* #[serde(rename = $name)] $kind($params),)+
        }

        impl ControllerParams {
            /// The kind of controller.
            pub fn kind(&self) -> ControllerKind {
                match self {
                    $(ControllerParams::$kind(_) => ControllerKind::$kind,)+
                }
            }

            /// Checks every parameter's range.
            pub fn validate(&self) -> Result<(), ParameterError> {
                match self {
                    $(ControllerParams::$kind(p) => ControllerConfig::validate(p),)+
                }
            }

            /// The controller for `env`; `None` for the CAVF (see [`ControllerConfig::build`]).
            pub fn build<const D: usize>(
                &self,
                env: Environment<D>,
            ) -> Option<Result<BoxedController<D>, ParameterError>> {
                match self {
                    $(ControllerParams::$kind(p) => ControllerConfig::build(p, env),)+
                }
            }
        }
    };
}

// The registry: one line per controller kind, the default (the CAVF) first.
controllers! {
    /// The collision-avoidance vector field of Braquet & Bakolas (the default).
    Cavf = "cavf" => super::cavf::CavfParams,
    /// PD to the goal, obstacle-blind.
    Nominal = "nominal" => super::nominal::NominalParams,
    /// Dynamical-system modulation (Khansari-Zadeh & Billard 2012; Huber et al. 2019).
    Modulation = "modulation" => super::modulation::ModulationParams,
    /// Second-order CBF safety filter over the nominal law.
    Cbf = "cbf" => super::cbf::CbfParams,
    /// Artificial potential fields (Khatib 1986; Ge & Cui 2002).
    Apf = "apf" => super::apf::ApfParams,
    /// Optimal reciprocal collision avoidance (van den Berg et al. 2011), 2D.
    Orca = "orca" => super::orca::OrcaParams,
}

impl ControllerKind {
    /// The kind of a name, if it is one.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the kind runs in worlds of `dimension` (ORCA, through `dodgy_2d`, in 2D only).
    pub fn supports(self, dimension: usize) -> bool {
        !matches!(self, Self::Orca) || dimension == 2
    }

    /// The registered names, comma-separated.
    pub fn names() -> String {
        Self::ALL.map(|k| k.name()).join(", ")
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerKind::default().defaults()
    }
}

impl ControllerParams {
    /// Whether this is the default (the CAVF): then the section is left out when writing.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// A parameter outside its range (or not finite).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value} is out of range: expected {expected}")]
pub struct ParameterError {
    /// The parameter's name (its key in the world file's `controller` section).
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// The accepted range, in words.
    pub expected: &'static str,
}

/// `Ok` when `value` is finite and `ok`, else a [`ParameterError`].
pub fn require(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), ParameterError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParameterError {
            field,
            value,
            expected,
        })
    }
}
