//! Checks of a figure's inputs (finite samples, times and points), so that no `NaN` reaches
//! the SVG.

use super::*;

/// The sample whose time is closest to `t`.
pub(crate) fn nearest_sample<const D: usize>(samples: &[Sample<D>], t: f64) -> Option<&Sample<D>> {
    samples
        .iter()
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
}

/// Refuses samples with non-finite values (they would become `NaN` in the SVG).
pub(crate) fn check_samples<const D: usize>(
    path: &Path,
    samples: &[Sample<D>],
) -> Result<(), OutputError> {
    for (row, s) in samples.iter().enumerate() {
        if let Some((column, value)) = s.first_non_finite() {
            let what = format!("sample {row} (t = {}), {column}", s.t);
            return Err(OutputError::NonFinite {
                path: path.to_path_buf(),
                what,
                value,
            });
        }
    }
    Ok(())
}

/// The snapshot times to draw: `times`, or `[0]` when empty; a non-finite time is refused.
pub(crate) fn checked_times(path: &Path, times: &[f64]) -> Result<Vec<f64>, OutputError> {
    if let Some(&value) = times.iter().find(|t| !t.is_finite()) {
        let what = "a snapshot time".to_string();
        return Err(OutputError::NonFinite {
            path: path.to_path_buf(),
            what,
            value,
        });
    }
    Ok(if times.is_empty() {
        vec![0.0]
    } else {
        times.to_vec()
    })
}

/// Refuses a non-finite point (goal, bounds).
pub(crate) fn check_point<const D: usize>(
    path: &Path,
    what: &str,
    p: &SVector<f64, D>,
) -> Result<(), OutputError> {
    match p.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(OutputError::NonFinite {
            path: path.to_path_buf(),
            what: what.to_string(),
            value,
        }),
        None => Ok(()),
    }
}
