//! Errors of the geometry core.

/// An obstacle or query that the geometry core refuses, with the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A semi-axis is zero or negative at some time of the requested span
    /// (`s0 + ṡ t ≤ 0` for some `t ∈ [0, t_end]`).
    #[error("semi-axis {axis} is not positive over [0, {t_end}]: {value} at t = {time}")]
    NonPositiveSemiAxis {
        /// Index of the offending semi-axis.
        axis: usize,
        /// End of the requested time span.
        t_end: f64,
        /// The time at which the semi-axis is smallest.
        time: f64,
        /// The semi-axis at that time.
        value: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// The name of the offending parameter.
        what: &'static str,
    },
    /// The time span is negative or not finite.
    #[error("the time span [0, {0}] is not a valid interval")]
    BadTimeSpan(f64),
}
