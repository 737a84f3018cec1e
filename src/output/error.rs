//! Errors of the output writers: every error names the file that was not written.

use std::path::PathBuf;

/// An output file that could not be produced. When a writer returns an error, the file it was
/// asked to write has not been created or changed (files are written whole or not at all).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating, writing or renaming the file failed.
    #[error("{}: cannot write the file: {source}", path.display())]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV writer failed.
    #[error("{}: cannot write the CSV table: {source}", path.display())]
    Csv {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying error.
        source: csv::Error,
    },
    /// The report could not be serialised.
    #[error("{}: cannot serialise the report: {source}", path.display())]
    Json {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// The plotting library failed to draw a figure.
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Plot {
        /// The file that was to be written.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// A value to be written is NaN (or infinite where only finite values make sense); nothing
    /// is written rather than a silent `NaN` or `null`.
    #[error("{}: {what} is not finite: {value}", path.display())]
    NonFinite {
        /// The file that was to be written.
        path: PathBuf,
        /// Which value (e.g. `row 12, column vx`, `min_clearance`).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// The data cannot be drawn or tabulated (no samples, unsupported dimension, empty area).
    #[error("{}: {message}", path.display())]
    BadInput {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the data.
        message: String,
    },
}
