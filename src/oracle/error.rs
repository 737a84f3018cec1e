//! Errors of the parry oracle.

use crate::convert::ConvertError;

/// A shape or query that the oracle refuses, or a parry algorithm that did not conclude.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OracleError {
    /// A semi-axis is zero, negative or not finite.
    #[error("semi-axis {axis} must be positive and finite, got {value}")]
    BadSemiAxis {
        /// Index of the offending semi-axis.
        axis: usize,
        /// Its value.
        value: f64,
    },
    /// The agent's radius is negative or not finite.
    #[error("agent radius must be finite and non-negative, got {0}")]
    BadRadius(f64),
    /// A query point, displacement or velocity has a NaN or infinite coordinate.
    #[error("{what} is not finite")]
    NonFinite {
        /// The name of the offending input.
        what: &'static str,
    },
    /// The obstacle's pose cannot be converted to parry (see [`ConvertError`]).
    #[error("obstacle pose: {0}")]
    Pose(#[from] ConvertError),
    /// parry's GJK stopped without an answer (iteration limit), so the oracle has none.
    #[error("parry GJK did not converge in the {query} query")]
    NoConvergence {
        /// The query that failed.
        query: &'static str,
    },
}
