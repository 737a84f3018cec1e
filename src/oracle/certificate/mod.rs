//! The continuous-time certificate: every step interval `[t_k, t_{k+1}]`, for every obstacle
//! and wall, ends certified clear (with a rigorous lower bound of the clearance over the whole
//! interval), in contact (with a witness instant where the exact clearance is negative), or
//! undecided (at the bisection limit; never counted as clear).
//!
//! The clearance `σ(t) = sd(P(t), E(t)) − r` of the agent's ball to an obstacle moving exactly
//! (translation, rotation and growth together) is Lipschitz in t with the constant
//!
//! `K = max ‖Ṗ‖ + ‖ċ‖ + |ω| · max_j s_j + max_j |ṡ_j|`
//!
//! over the interval (the agent's speed on its in-step path, [`path`]; the obstacle's
//! [`Obstacle::speed_bound`](crate::geometry::Obstacle::speed_bound)), because `sd(p, E) =
//! max_{‖n‖=1} (n·p − h_E(n))` and `|∂h_{E(t)}(n)/∂t| ≤ ‖ċ‖ + |ω| s_max + max|ṡ|` for the
//! support function `h_E(n) = n·c + ‖S Qᵀ n‖` (docs/certificate.md derives it, in 2D and 3D).
//! Lower bounds of `σ` at the instants evaluated ([`pointwise`]) and this constant give a lower
//! bound over each piece, refined by bisection ([`interval`]); [`certifier`] runs it over a run.
//!
//! Every bound subtracts an allowance for floating-point rounding, so that "certified" stays
//! true in floating point; tests/certificate.rs checks each bound against brute force.

pub mod certifier;
pub mod interval;
pub mod path;
pub mod pointwise;

pub use certifier::{CertificateFindings, Certifier, Contact, Event, EventKind, MAX_EVENTS};
pub use interval::{IntervalState, Limits};
pub use path::{AgentPath, CertifiedPath, InStep};
pub use pointwise::PointBound;
