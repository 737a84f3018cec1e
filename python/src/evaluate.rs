//! `cavf._cavf._evaluate`: a controller at given states (`cavf::run::evaluate`), the native
//! part of `cavf.evaluate`.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use cavf::controllers::ControllerParams;
use cavf::run::evaluate::evaluate_table;

use crate::PyWorld;

/// Evaluates the controller `controller` (a `controller` section as JSON text; None: the
/// world's own) of `world` at time `t` and each row of `positions`, `velocities` (N × D);
/// returns a dict of `u` (N × D), `saturated` (N), `names`, `diagnostics` (N × K), `field`
/// (N × D or None) and `errors` (N messages or None).
#[pyfunction]
#[pyo3(signature = (world, controller, t, positions, velocities))]
pub fn _evaluate<'py>(
    py: Python<'py>,
    world: &PyWorld,
    controller: Option<&str>,
    t: f64,
    positions: PyReadonlyArray2<'py, f64>,
    velocities: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut w = world.world.clone();
    if let Some(text) = controller {
        let params: ControllerParams = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("controller {text}: {e}")))?;
        params
            .validate()
            .map_err(|e| PyValueError::new_err(format!("controller {text}: {e}")))?;
        w = w.with_controller(params);
    }
    let d = w.dimension();
    let (p, v) = (positions.as_array(), velocities.as_array());
    if p.ncols() != d || p.shape() != v.shape() {
        return Err(PyValueError::new_err(format!(
            "position and velocity must both be N × {d} for this {d}D world (got {:?} and {:?})",
            p.shape(),
            v.shape()
        )));
    }
    let flat = |a: numpy::ndarray::ArrayView2<'_, f64>| a.iter().copied().collect::<Vec<f64>>();
    let (pf, vf) = (flat(p), flat(v));
    let table = py
        .detach(|| evaluate_table(&w, t, &pf, &vf))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let n = table.len();
    let k = table.names.len();
    let shaped = |data: Vec<f64>, cols: usize| {
        Array2::from_shape_vec((n, cols), data).map_err(|e| PyValueError::new_err(e.to_string()))
    };
    let out = PyDict::new(py);
    out.set_item("u", shaped(table.u, d)?.into_pyarray(py))?;
    out.set_item(
        "saturated",
        Array1::from_vec(table.saturated).into_pyarray(py),
    )?;
    out.set_item("names", table.names.clone())?;
    out.set_item(
        "diagnostics",
        shaped(table.diagnostics, k)?.into_pyarray(py),
    )?;
    match table.field {
        Some(f) => out.set_item("field", shaped(f, d)?.into_pyarray(py))?,
        None => out.set_item("field", py.None())?,
    }
    out.set_item("errors", table.errors)?;
    Ok(out)
}
