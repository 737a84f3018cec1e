//! `obstacles.csv`: every obstacle's and wall's pose and size at every step.
//!
//! One row per step and obstacle present at that step, in step order then in the run's obstacle
//! order: an obstacle with a presence interval (a recorded pedestrian that enters or leaves,
//! docs/recordings.md, "Absence") has no row at a step where it is absent. Header:
//!
//! - 2D: `t,obstacle,name,cx,cy,angle,sx,sy`
//! - 3D: `t,obstacle,name,cx,cy,cz,qw,qx,qy,qz,sx,sy,sz`
//!
//! `t` is the time (s) of the step, `obstacle` the obstacle's index (0-based) in the run,
//! `name` its name, `c` its center `c(t)` (m), `s` its semi-axes `s(t)` (m) along the body
//! axes. The orientation is the body-to-world rotation `Q(t)`: in 2D the angle (rad) with
//! `Q = [[cos, −sin], [sin, cos]]`, `atan2(Q₁₀, Q₀₀)` in `(−π, π]`; in 3D the unit quaternion
//! `(w, x, y, z)` of `Q`, with `w ≥ 0`. Numbers are in Rust's shortest round-trip form, as in
//! `trajectory.csv`.

use std::path::Path;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::atomic::write_atomically;
use super::error::OutputError;
use crate::geometry::{Obstacle, ObstacleState};

/// The header of `obstacles.csv` in dimension `dimension` (2 or 3), or `None`.
pub fn obstacles_header(dimension: usize) -> Option<Vec<&'static str>> {
    match dimension {
        2 => Some(vec![
            "t", "obstacle", "name", "cx", "cy", "angle", "sx", "sy",
        ]),
        3 => Some(vec![
            "t", "obstacle", "name", "cx", "cy", "cz", "qw", "qx", "qy", "qz", "sx", "sy", "sz",
        ]),
        _ => None,
    }
}

/// The orientation columns of a state: `[angle]` in 2D, `[w, x, y, z]` in 3D (see the module
/// documentation).
pub fn orientation_columns<const D: usize>(state: &ObstacleState<D>) -> Vec<f64> {
    let q = &state.rotation;
    if D == 2 {
        vec![q[(1, 0)].atan2(q[(0, 0)])]
    } else {
        let m = Matrix3::from_fn(|r, c| q[(r, c)]);
        let u = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
        let sign = if u.w < 0.0 { -1.0 } else { 1.0 };
        vec![sign * u.w, sign * u.i, sign * u.j, sign * u.k]
    }
}

/// Writes `obstacles.csv` to `path` atomically: every obstacle of `obstacles` (name,
/// obstacle) at every time of `times`. Fails (writing nothing) on another dimension than 2 or
/// 3, or on a non-finite time or value.
pub fn write_obstacles<const D: usize>(
    path: &Path,
    times: &[f64],
    obstacles: &[(String, Obstacle<D>)],
) -> Result<(), OutputError> {
    let Some(header) = obstacles_header(D) else {
        return Err(OutputError::BadInput {
            path: path.to_path_buf(),
            message: format!("obstacles have 2 or 3 dimensions, not {D}"),
        });
    };
    let mut rows: Vec<Vec<String>> = Vec::with_capacity(times.len() * obstacles.len());
    for &t in times {
        for (k, (name, o)) in obstacles.iter().enumerate() {
            if !o.present(t) {
                continue;
            }
            let state = o.at(t);
            let mut numbers = vec![t];
            numbers.extend(state.center.iter());
            numbers.extend(orientation_columns(&state));
            numbers.extend(state.semi_axes.iter());
            if let Some(&value) = numbers.iter().find(|v| !v.is_finite()) {
                return Err(OutputError::NonFinite {
                    path: path.to_path_buf(),
                    what: format!("obstacle {k} ({name}) at t = {t}"),
                    value,
                });
            }
            let mut row: Vec<String> = numbers.iter().map(|x| format!("{x:?}")).collect();
            row.insert(1, k.to_string());
            row.insert(2, name.clone());
            rows.push(row);
        }
    }
    write_atomically(path, |w| {
        let csv_error = |source| OutputError::Csv {
            path: path.to_path_buf(),
            source,
        };
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(&header).map_err(csv_error)?;
        for row in &rows {
            csv.write_record(row).map_err(csv_error)?;
        }
        csv.flush().map_err(|e| csv_error(e.into()))?;
        Ok(())
    })
}
