//! `cavf._cavf`: the native part of the Python package `cavf` (PyO3 + rust-numpy).
//!
//! A thin binding: worlds are the crate's [`WorldFile`]/[`AnyWorld`] (same parser, same
//! validation, same messages), runs are the crate's [`run`]/[`run_with`], campaigns the crate's
//! generator and summary, and the Gymnasium environment steps a [`Session`]. The Python-facing
//! API (`cavf.World`, `cavf.run`, `cavf.campaign`, `cavf.gym.CavfEnv`) is completed in
//! `python/cavf/*.py`.

mod evaluate;
mod outputs;
mod render;
mod vector_env;

use std::sync::Arc;

use nalgebra::SVector;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use cavf::campaign::{CampaignError, CampaignSpec, Summary, WorldResult, generate, parse_spec};
use cavf::controllers::{BoxedController, ControllerKind};
use cavf::geometry::{Obstacle, ObstacleState};
use cavf::oracle::Oracle;
use cavf::output::Report;
use cavf::run::setup::controller_for;
use cavf::run::{
    AnyOutcome, BackendFor, BackendKind, FileRun, RunOptions, RunOutcome, run, run_with,
    run_world_file,
};
use cavf::search::falsify::{FalsifyOptions, Until, falsify};
use cavf::search::optimizer::Method;
use cavf::search::robustness::{Objective, Outcome, infeasible, judge};
use cavf::search::space::WORLD_CLEARANCE_CAP;
use cavf::search::{Point, SearchSpace};
use cavf::sim::{ControlError, ControlOutput, Controller};
use cavf::world::{AnyWorld, World as TypedWorld, WorldFile, builtin, builtin_worlds};

create_exception!(
    _cavf,
    WorldError,
    PyValueError,
    "A world that cannot be read, parsed or accepted; `.file` names the source and `.path` the JSON path of the offending value (`.` for the whole document)."
);

/// The Python `WorldError` of a crate [`cavf::world::WorldError`], with `.file` and `.path`.
fn world_error(py: Python<'_>, e: &cavf::world::WorldError) -> PyErr {
    let err = WorldError::new_err(e.to_string());
    let value = err.value(py);
    let _ = value.setattr("file", e.file());
    let _ = value.setattr("path", e.path());
    err
}

/// As [`world_error`], for a world that came from a Python dict: the JSON text it was turned
/// into is internal, so a parser message names the JSON path alone, without serde's
/// "at line L column C" of that text.
fn dict_world_error(py: Python<'_>, e: &cavf::world::WorldError) -> PyErr {
    let cavf::world::Problem::Json(inner) = e.problem() else {
        return world_error(py, e);
    };
    let message = inner.to_string();
    let location = format!(" at line {} column {}", inner.line(), inner.column());
    let message = message.strip_suffix(&location).unwrap_or(&message);
    let err = WorldError::new_err(format!("{}: {}: {message}", e.file(), e.path()));
    let value = err.value(py);
    let _ = value.setattr("file", e.file());
    let _ = value.setattr("path", e.path());
    err
}

fn world_error_at(py: Python<'_>, file: &str, message: String) -> PyErr {
    let top = cavf::world::TOP_LEVEL;
    let err = WorldError::new_err(format!("{file}: {top}: {message}"));
    let value = err.value(py);
    let _ = value.setattr("file", file);
    let _ = value.setattr("path", top);
    err
}

create_exception!(
    _cavf,
    SpecError,
    PyValueError,
    "A campaign spec that cannot be parsed or accepted; `.file` names the source and `.path` the JSON path of the offending value (`top level` for the whole document)."
);

/// The Python error of a crate campaign error: a [`SpecError`] with `.file` and `.path` for a
/// bad spec, a `ValueError` otherwise.
fn campaign_error(py: Python<'_>, e: CampaignError) -> PyErr {
    match &e {
        CampaignError::Spec { file, path, .. } => {
            let err = SpecError::new_err(e.to_string());
            let value = err.value(py);
            let _ = value.setattr("file", file.as_str());
            let _ = value.setattr("path", path.as_str());
            err
        }
        _ => value_error(e),
    }
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `json.loads(text)`.
fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

// ---------------------------------------------------------------------------------------------
// Worlds

/// A validated world (a world file and its typed form).
#[pyclass(module = "cavf._cavf", name = "World", frozen)]
#[derive(Clone)]
pub struct PyWorld {
    file: WorldFile,
    world: AnyWorld,
    label: String,
}

/// The load options of `data_dirs` (the default limits).
fn load_options(data_dirs: Option<Vec<std::path::PathBuf>>) -> cavf::world::LoadOptions {
    cavf::world::LoadOptions {
        data_dirs: data_dirs.unwrap_or_default(),
        ..cavf::world::LoadOptions::default()
    }
}

impl PyWorld {
    fn from_text(py: Python<'_>, label: &str, text: &str) -> PyResult<Self> {
        Self::from_text_in(py, label, text, None, None, world_error)
    }

    /// From JSON text whose files are named relative to `base_dir` (default: the working
    /// directory) and confined to it and `data_dirs`; `error` turns a crate error into the
    /// Python one.
    fn from_text_in(
        py: Python<'_>,
        label: &str,
        text: &str,
        base_dir: Option<std::path::PathBuf>,
        data_dirs: Option<Vec<std::path::PathBuf>>,
        error: fn(Python<'_>, &cavf::world::WorldError) -> PyErr,
    ) -> PyResult<Self> {
        let base = base_dir.unwrap_or_else(|| std::path::PathBuf::from("."));
        let file = cavf::world::parse_world_with(label, text, &base, &load_options(data_dirs))
            .map_err(|e| error(py, &e))?;
        let world = file.validate(label).map_err(|e| error(py, &e))?;
        Ok(Self {
            file,
            world,
            label: label.to_string(),
        })
    }
}

#[pymethods]
impl PyWorld {
    /// Reads and validates the world file at `path`; the files it names must lie in its
    /// directory or one of `data_dirs` (after symlinks are resolved).
    #[staticmethod]
    #[pyo3(signature = (path, data_dirs = None))]
    fn load(
        py: Python<'_>,
        path: std::path::PathBuf,
        data_dirs: Option<Vec<std::path::PathBuf>>,
    ) -> PyResult<Self> {
        let label = path.display().to_string();
        let file = cavf::world::load_world_with(&path, &load_options(data_dirs))
            .map_err(|e| world_error(py, &e))?;
        let world = file.validate(&label).map_err(|e| world_error(py, &e))?;
        Ok(Self { file, world, label })
    }

    /// The built-in world `name` (see `cavf.worlds()`).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Self> {
        match builtin(name) {
            Some(text) => Self::from_text(py, &format!("built-in world {name}"), text),
            None => Err(world_error_at(
                py,
                name,
                format!(
                    "no built-in world of that name (built-in worlds: {})",
                    builtin_worlds()
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    /// Parses and validates a world from its JSON text; `label` names it in error messages.
    #[staticmethod]
    /// The files it names are relative to `base_dir` (default: the working directory) and
    /// must lie in it or one of `data_dirs`.
    #[pyo3(signature = (text, label = "<json>", base_dir = None, data_dirs = None))]
    fn from_json(
        py: Python<'_>,
        text: &str,
        label: &str,
        base_dir: Option<std::path::PathBuf>,
        data_dirs: Option<Vec<std::path::PathBuf>>,
    ) -> PyResult<Self> {
        Self::from_text_in(py, label, text, base_dir, data_dirs, world_error)
    }

    /// Parses and validates a world from a dict of the world file's structure; an error names
    /// the JSON path of the offending value (`obstacles[0].semi_axes`). The files it names are
    /// relative to `base_dir` (default: the working directory) and must lie in it or one of
    /// `data_dirs`.
    #[staticmethod]
    #[pyo3(signature = (d, label = "<dict>", base_dir = None, data_dirs = None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyAny>,
        label: &str,
        base_dir: Option<std::path::PathBuf>,
        data_dirs: Option<Vec<std::path::PathBuf>>,
    ) -> PyResult<Self> {
        let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
        Self::from_text_in(py, label, &text, base_dir, data_dirs, dict_world_error)
    }

    /// The world file as JSON text, every default filled in.
    fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// The world file as a dict (every default filled in); `World.from_dict` reads it back.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.file.to_json())
    }

    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.file.name.clone()
    }

    /// Where the world came from (a path, `built-in world NAME`, `<dict>`).
    #[getter]
    fn label(&self) -> String {
        self.label.clone()
    }

    /// 2 or 3.
    #[getter]
    fn dimension(&self) -> usize {
        self.world.dimension()
    }

    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.file.time.dt
    }

    /// The duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.file.time.duration
    }

    /// The goal `Pf`.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.file.goal)
    }

    /// The controller of the world's `controller` section (`cavf` by default).
    #[getter]
    fn controller(&self) -> &'static str {
        self.world.controller().kind().name()
    }

    fn __repr__(&self) -> String {
        format!(
            "World({:?}, {}D, {} obstacles, dt={}, duration={})",
            self.file.name,
            self.world.dimension(),
            self.file.obstacles.len(),
            self.file.time.dt,
            self.file.time.duration
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyWorld>()
            .is_ok_and(|o| o.get().file.to_json() == self.file.to_json())
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.file.to_json().hash(&mut h);
        h.finish()
    }

    /// Pickles as its JSON text (so that worlds cross process boundaries).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py.import("cavf._cavf")?.getattr("_world_from_json")?;
        PyTuple::new(
            py,
            [
                f,
                PyTuple::new(
                    py,
                    [
                        self.file.to_json().into_pyobject(py)?,
                        self.label.clone().into_pyobject(py)?,
                    ],
                )?
                .into_any(),
            ],
        )
    }
}

/// Unpickling helper of `World`.
#[pyfunction]
fn _world_from_json(py: Python<'_>, text: &str, label: &str) -> PyResult<PyWorld> {
    PyWorld::from_text(py, label, text)
}

/// The names of the built-in worlds, in order.
#[pyfunction]
fn worlds() -> Vec<&'static str> {
    builtin_worlds().iter().map(|(n, _)| *n).collect()
}

// ---------------------------------------------------------------------------------------------
// Obstacles as seen by a Python controller

enum ObstacleSet {
    Two(Arc<Vec<Obstacle<2>>>),
    Three(Arc<Vec<Obstacle<3>>>),
}

/// The obstacles (walls included) at time `t`, as NumPy arrays with one row per obstacle:
/// `center` (n, D), `velocity` (n, D), `orientation` (n, D, D) rotation matrices whose columns
/// are the body axes, `angular_velocity` (n,) in 2D (rad/s, counter-clockwise) or (n, 3) in 3D,
/// `semi_axes` (n, D), `semi_axes_rate` (n, D); `names` (list of n strings); `len(obstacles)`.
/// Arrays are computed when read. The snapshot also carries what a controller needs of the
/// task: `goal` (D,), `agent_radius` and `max_input` (None when unbounded).
#[pyclass(module = "cavf._cavf", name = "Obstacles", frozen)]
pub struct PyObstacles {
    t: f64,
    set: ObstacleSet,
    names: Arc<Vec<String>>,
    task: Arc<Task>,
}

/// The goal, the agent's radius and input bound.
struct Task {
    goal: Vec<f64>,
    agent_radius: f64,
    max_input: Option<f64>,
}

fn rows<const D: usize>(
    v: &[ObstacleState<D>],
    f: impl Fn(&ObstacleState<D>) -> SVector<f64, D>,
) -> Array2<f64> {
    let mut a = Array2::zeros((v.len(), D));
    for (i, s) in v.iter().enumerate() {
        let x = f(s);
        for j in 0..D {
            a[(i, j)] = x[j];
        }
    }
    a
}

macro_rules! per_dim {
    ($self:ident, $states:ident => $body:expr) => {
        match &$self.set {
            ObstacleSet::Two(o) => {
                let $states: Vec<ObstacleState<2>> = o.iter().map(|o| o.at($self.t)).collect();
                $body
            }
            ObstacleSet::Three(o) => {
                let $states: Vec<ObstacleState<3>> = o.iter().map(|o| o.at($self.t)).collect();
                $body
            }
        }
    };
}

fn rotations<const D: usize>(v: &[ObstacleState<D>]) -> Array3<f64> {
    let mut a = Array3::zeros((v.len(), D, D));
    for (i, s) in v.iter().enumerate() {
        for r in 0..D {
            for c in 0..D {
                a[(i, r, c)] = s.rotation[(r, c)];
            }
        }
    }
    a
}

#[pymethods]
impl PyObstacles {
    /// The time of the snapshot, s.
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }

    /// The obstacles' names (walls are `wall[k]`).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.to_vec()
    }

    fn __len__(&self) -> usize {
        self.names.len()
    }

    /// The goal `Pf`, shape (D,).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.task.goal)
    }

    /// The agent's radius, m.
    #[getter]
    fn agent_radius(&self) -> f64 {
        self.task.agent_radius
    }

    /// The input bound `ū` (m/s²), None when unbounded.
    #[getter]
    fn max_input(&self) -> Option<f64> {
        self.task.max_input
    }

    /// Centers `c`, shape (n, D).
    #[getter]
    fn center<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        per_dim!(self, s => rows(&s, |s| s.center).into_pyarray(py).into_any())
    }

    /// Center velocities `ċ`, shape (n, D).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        per_dim!(self, s => rows(&s, |s| s.velocity).into_pyarray(py).into_any())
    }

    /// Semi-axes `s`, shape (n, D).
    #[getter]
    fn semi_axes<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        per_dim!(self, s => rows(&s, |s| s.semi_axes).into_pyarray(py).into_any())
    }

    /// Semi-axes rates `ṡ`, shape (n, D).
    #[getter]
    fn semi_axes_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        per_dim!(self, s => rows(&s, |s| s.semi_axes_rate).into_pyarray(py).into_any())
    }

    /// Rotation matrices `Q` (body axes as columns), shape (n, D, D).
    #[getter]
    fn orientation<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        per_dim!(self, s => rotations(&s).into_pyarray(py).into_any())
    }

    /// Angular velocities: (n,) in 2D (rad/s, counter-clockwise), (n, 3) in 3D (world frame).
    #[getter]
    fn angular_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        match &self.set {
            ObstacleSet::Two(o) => o
                .iter()
                .map(|o| o.at(self.t).angular_velocity[(1, 0)])
                .collect::<Array1<f64>>()
                .into_pyarray(py)
                .into_any(),
            ObstacleSet::Three(o) => {
                let s: Vec<ObstacleState<3>> = o.iter().map(|o| o.at(self.t)).collect();
                rows(&s, |s| {
                    let w = s.angular_velocity;
                    SVector::<f64, 3>::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
                })
                .into_pyarray(py)
                .into_any()
            }
        }
    }

    fn __repr__(&self) -> String {
        format!("Obstacles(t={}, names={:?})", self.t, self.names)
    }
}

trait Dim<const D: usize>: Sized {
    fn obstacle_set(o: Arc<Vec<Obstacle<D>>>) -> ObstacleSet;
}
impl Dim<2> for () {
    fn obstacle_set(o: Arc<Vec<Obstacle<2>>>) -> ObstacleSet {
        ObstacleSet::Two(o)
    }
}
impl Dim<3> for () {
    fn obstacle_set(o: Arc<Vec<Obstacle<3>>>) -> ObstacleSet {
        ObstacleSet::Three(o)
    }
}

// ---------------------------------------------------------------------------------------------
// Python controllers

/// A Python callable `u = f(t, position, velocity, obstacles)` as a [`Controller`]. An
/// exception inside it is kept (with its traceback) and ends the run; the binding re-raises it.
struct PyController<'py, const D: usize> {
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    obstacles: Arc<Vec<Obstacle<D>>>,
    names: Arc<Vec<String>>,
    task: Arc<Task>,
    error: Option<PyErr>,
}

/// `u` from a Python value: a float64 NumPy array of length D, or any sequence of D numbers.
fn extract_u<const D: usize>(value: &Bound<'_, PyAny>) -> PyResult<SVector<f64, D>> {
    if let Ok(a) = value.cast::<PyArray1<f64>>() {
        // A copy of a contiguous array, without registering a borrow (which costs more than
        // the copy of D numbers); a strided array takes the sequence path below.
        if let Ok(s) = a.to_vec() {
            if s.len() == D {
                return Ok(SVector::from_column_slice(&s));
            }
            return Err(PyValueError::new_err(format!(
                "the control has {} components, expected {D}",
                s.len()
            )));
        }
    }
    let v: Vec<f64> = value.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "the control must be a sequence of {D} numbers, got {}",
            value
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string())
        ))
    })?;
    if v.len() != D {
        return Err(PyValueError::new_err(format!(
            "the control has {} components, expected {D}",
            v.len()
        )));
    }
    Ok(SVector::from_column_slice(&v))
}

impl<const D: usize> Controller<D> for PyController<'_, D>
where
    (): Dim<D>,
{
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        if self.error.is_some() {
            return Err(ControlError::msg(
                "the Python controller raised an exception",
            ));
        }
        let py = self.py;
        let result = (|| -> PyResult<SVector<f64, D>> {
            let p = PyArray1::from_slice(py, position.as_slice());
            let v = PyArray1::from_slice(py, velocity.as_slice());
            let obstacles = Bound::new(
                py,
                PyObstacles {
                    t,
                    set: <() as Dim<D>>::obstacle_set(self.obstacles.clone()),
                    names: self.names.clone(),
                    task: self.task.clone(),
                },
            )?;
            let out = self.f.call1((t, p, v, obstacles))?;
            extract_u::<D>(&out)
        })();
        match result {
            Ok(u) => Ok(ControlOutput::new(u)),
            Err(e) => {
                self.error = Some(e);
                Err(ControlError::msg(
                    "the Python controller raised an exception",
                ))
            }
        }
    }
}

/// The names of the registered backends, the default first.
#[pyfunction]
fn backends() -> Vec<&'static str> {
    BackendKind::all().map(BackendKind::name).collect()
}

/// A registered backend by name (`cavf::run::backend::BACKENDS`).
fn backend_kind(name: &str) -> PyResult<BackendKind> {
    BackendKind::named(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown backend {name:?}: expected one of {}",
            BackendKind::names()
        ))
    })
}

fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::parse(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown controller {name:?}: expected one of {}",
            ControllerKind::ALL.map(|k| k.name()).join(", ")
        ))
    })
}

// ---------------------------------------------------------------------------------------------
// Runs

/// The outcome of a run as a dict of NumPy arrays and the report's JSON.
fn outcome_dict<'py, const D: usize>(
    py: Python<'py>,
    o: &RunOutcome<D>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = o.samples.len();
    let d = PyDict::new(py);
    let t: Array1<f64> = o.samples.iter().map(|s| s.t).collect();
    let mut p = Array2::zeros((n, D));
    let mut v = Array2::zeros((n, D));
    let mut u = Array2::zeros((n, D));
    for (i, s) in o.samples.iter().enumerate() {
        for j in 0..D {
            p[(i, j)] = s.position[j];
            v[(i, j)] = s.velocity[j];
            u[(i, j)] = s.control[j];
        }
    }
    let c: Array1<f64> = o.samples.iter().map(|s| s.clearance).collect();
    d.set_item("t", t.into_pyarray(py))?;
    d.set_item("position", p.into_pyarray(py))?;
    d.set_item("velocity", v.into_pyarray(py))?;
    d.set_item("control", u.into_pyarray(py))?;
    d.set_item("clearance", c.into_pyarray(py))?;
    // Diagnostics: one column per name in order of first appearance, NaN where absent.
    let mut names: Vec<&'static str> = Vec::new();
    for dg in &o.diagnostics {
        for (name, _) in dg.entries() {
            if !names.contains(name) {
                names.push(name);
            }
        }
    }
    let diag = PyDict::new(py);
    for name in names {
        let col: Array1<f64> = o
            .diagnostics
            .iter()
            .map(|dg| dg.get(name).unwrap_or(f64::NAN))
            .collect();
        diag.set_item(name, col.into_pyarray(py))?;
    }
    d.set_item("diagnostics", diag)?;
    d.set_item(
        "report",
        serde_json::to_string(&o.report).map_err(value_error)?,
    )?;
    d.set_item("control_effort", o.control_effort)?;
    d.set_item(
        "obstacles",
        o.obstacles
            .iter()
            .map(|(n, _)| n.clone())
            .collect::<Vec<_>>(),
    )?;
    let timing = PyDict::new(py);
    timing.set_item("controller_s", o.timing.controller_s)?;
    timing.set_item("oracle_s", o.timing.oracle_s)?;
    timing.set_item("physics_s", o.timing.physics_s)?;
    d.set_item("timing", timing)?;
    Ok(d)
}

fn any_outcome_dict<'py>(py: Python<'py>, o: &AnyOutcome) -> PyResult<Bound<'py, PyDict>> {
    match o {
        AnyOutcome::Two(o) => outcome_dict(py, o),
        AnyOutcome::Three(o) => outcome_dict(py, o),
    }
}

fn run_callback<'py, const D: usize>(
    py: Python<'py>,
    world: &PyWorld,
    w: &TypedWorld<D>,
    f: &Bound<'py, PyAny>,
    options: &RunOptions,
) -> PyResult<Bound<'py, PyDict>>
where
    (): Dim<D>,
    TypedWorld<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    let s = cavf::run::setup::setup(w).map_err(value_error)?;
    // What the controller sees: the believed obstacles under a perception model, else the truth.
    let seen = s
        .seen
        .clone()
        .unwrap_or_else(|| s.obstacles.iter().map(|(_, o)| o.clone()).collect());
    let (_, obstacles, drivers) = cavf::run::setup::into_controller(w, s).map_err(value_error)?;
    let stepper = w.stepper(&obstacles, options).map_err(value_error)?;
    let mut c = PyController {
        py,
        f: f.clone(),
        obstacles: Arc::new(seen),
        names: Arc::new(obstacles.iter().map(|(n, _)| n.clone()).collect()),
        task: Arc::new(Task {
            goal: w.goal.as_slice().to_vec(),
            agent_radius: w.agent.radius,
            max_input: w.agent.max_input,
        }),
        error: None,
    };
    let outcome = run_with(w, &mut c, obstacles, drivers, stepper).map_err(value_error)?;
    if let Some(e) = c.error.take() {
        return Err(e);
    }
    let d = outcome_dict(py, &outcome)?;
    let files = outputs::RunFiles::new(
        world.file.clone(),
        world.world.clone(),
        outputs::any_outcome(outcome),
        false,
    );
    d.set_item("_files", files)?;
    Ok(d)
}

/// Runs `world` with the built-in controller `controller` (None: the world's own) or a Python
/// callable, through `backend`, under the oracle; returns a dict (see `cavf.Result`).
#[pyfunction]
#[pyo3(signature = (world, controller = None, backend = "rapier", contacts = false))]
fn _run<'py>(
    py: Python<'py>,
    world: &PyWorld,
    controller: Option<&Bound<'py, PyAny>>,
    backend: &str,
    contacts: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let options = RunOptions {
        backend: backend_kind(backend)?,
        contacts,
    };
    let mut w = world.world.clone();
    match controller {
        Some(c) if c.is_callable() => match &w {
            AnyWorld::Two(w) => run_callback(py, world, w, c, &options),
            AnyWorld::Three(w) => run_callback(py, world, w, c, &options),
        },
        Some(c) => {
            let name: String = c.extract().map_err(|_| {
                PyValueError::new_err("controller must be None, a controller name or a callable")
            })?;
            let params = controller_kind(&name)?.defaults();
            w = w.with_controller(params);
            let outcome = py.detach(|| run(&w, &options)).map_err(value_error)?;
            let file = outputs::file_with_controller(&world.file, params);
            let d = any_outcome_dict(py, &outcome)?;
            d.set_item("_files", outputs::RunFiles::new(file, w, outcome, true))?;
            Ok(d)
        }
        None => {
            let outcome = py.detach(|| run(&w, &options)).map_err(value_error)?;
            let d = any_outcome_dict(py, &outcome)?;
            d.set_item(
                "_files",
                outputs::RunFiles::new(world.file.clone(), w, outcome, true),
            )?;
            Ok(d)
        }
    }
}

// ---------------------------------------------------------------------------------------------
// A native controller callable from Python

enum NativeInner {
    Two(BoxedController<2>),
    Three(BoxedController<3>),
}

/// A built-in controller of a world as a Python callable with the signature of a Python
/// controller: `u = c(t, position, velocity, obstacles=None)` (the obstacles are ignored: the
/// controller was built from the world). Stateful exactly as in a native run.
#[pyclass(module = "cavf._cavf", name = "NativeController", unsendable)]
pub struct NativeController {
    inner: NativeInner,
    kind: ControllerKind,
}

fn native_call<const D: usize>(
    c: &mut BoxedController<D>,
    t: f64,
    p: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
) -> PyResult<Vec<f64>> {
    let p = extract_u::<D>(p)?;
    let v = extract_u::<D>(v)?;
    let out = c
        .control(t, &p, &v)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(out.u.as_slice().to_vec())
}

#[pymethods]
impl NativeController {
    #[pyo3(signature = (t, position, velocity, obstacles = None))]
    fn __call__<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        obstacles: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let _ = obstacles;
        let u = match &mut self.inner {
            NativeInner::Two(c) => native_call(c, t, position, velocity)?,
            NativeInner::Three(c) => native_call(c, t, position, velocity)?,
        };
        Ok(PyArray1::from_vec(py, u))
    }

    /// The controller's name (`cavf`, `nominal`, ...).
    #[getter]
    fn name(&self) -> &'static str {
        self.kind.name()
    }

    fn __repr__(&self) -> String {
        format!("NativeController({:?})", self.kind.name())
    }
}

/// The error of a world whose obstacles move with the run (a crowd, a perception model).
fn driven_world<const D: usize>(name: &str, drivers: &cavf::sim::Drivers<D>) -> PyErr {
    PyValueError::new_err(format!(
        "world {name:?}: its {drivers:?} move with the run; a native controller cannot be \
         detached from it (run the world with cavf.run instead)"
    ))
}

/// The built-in controller `name` (None: the world's own) of `world`, callable from Python.
#[pyfunction]
#[pyo3(signature = (world, name = None))]
fn native_controller(world: &PyWorld, name: Option<&str>) -> PyResult<NativeController> {
    let mut w = world.world.clone();
    if let Some(n) = name {
        w = w.with_controller(controller_kind(n)?.defaults());
    }
    let kind = w.controller().kind();
    // A crowd or a perception model moves with the run that owns it: a controller detached
    // from its run would see obstacles that never move.
    let inner = match &w {
        AnyWorld::Two(w) => {
            let (c, _, drivers) = controller_for(w).map_err(value_error)?;
            if !drivers.is_empty() {
                return Err(driven_world(&w.name, &drivers));
            }
            NativeInner::Two(c)
        }
        AnyWorld::Three(w) => {
            let (c, _, drivers) = controller_for(w).map_err(value_error)?;
            if !drivers.is_empty() {
                return Err(driven_world(&w.name, &drivers));
            }
            NativeInner::Three(c)
        }
    };
    Ok(NativeController { inner, kind })
}

// ---------------------------------------------------------------------------------------------
// Campaigns

/// The canonical JSON of a campaign spec given as JSON text (`label` names it in errors).
#[pyfunction]
fn _parse_spec(py: Python<'_>, text: &str, label: &str) -> PyResult<String> {
    let spec = parse_spec(label, text).map_err(|e| campaign_error(py, e))?;
    spec.check(label).map_err(|e| campaign_error(py, e))?;
    Ok(spec.to_json())
}

/// The default campaign spec of a dimension, as JSON.
#[pyfunction]
fn _default_spec(dimension: usize) -> PyResult<String> {
    match dimension {
        2 | 3 => Ok(CampaignSpec::default_for(dimension).to_json()),
        d => Err(PyValueError::new_err(format!(
            "dimension {d}: must be 2 or 3"
        ))),
    }
}

fn spec_of(text: &str) -> PyResult<CampaignSpec> {
    parse_spec("campaign spec", text).map_err(value_error)
}

/// The world that the campaign spec (JSON) generates from `seed`.
#[pyfunction]
fn _generate(py: Python<'_>, spec: &str, seed: u64) -> PyResult<PyWorld> {
    let spec = spec_of(spec)?;
    let file = py.detach(|| generate(&spec, seed)).map_err(value_error)?;
    let label = file.name.clone();
    let world = file.validate(&label).map_err(|e| world_error(py, &e))?;
    Ok(PyWorld { file, world, label })
}

/// One campaign result line (JSON) from a run's report (JSON) and control effort.
#[pyfunction]
fn _world_result(
    seed: u64,
    world: &PyWorld,
    report: &str,
    control_effort: f64,
) -> PyResult<String> {
    let report: Report = serde_json::from_str(report).map_err(value_error)?;
    Ok(
        WorldResult::from_report(seed, &world.file, &report, control_effort)
            .to_line()
            .trim_end()
            .to_string(),
    )
}

/// Runs the campaign's worlds for `seeds` natively (Rapier or RK4, the oracle on), in `jobs`
/// threads (0: one per core), the GIL released; returns one result line (JSON) per seed, in
/// seed order.
#[pyfunction]
#[pyo3(signature = (spec, seeds, controller = None, backend = "rapier", jobs = 0))]
fn _campaign_native(
    py: Python<'_>,
    spec: &str,
    seeds: Vec<u64>,
    controller: Option<&str>,
    backend: &str,
    jobs: usize,
) -> PyResult<Vec<String>> {
    let spec = spec_of(spec)?;
    spec.check("campaign spec").map_err(value_error)?;
    let kind = controller.map(controller_kind).transpose()?;
    let options = RunOptions {
        backend: backend_kind(backend)?,
        contacts: false,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(value_error)?;
    let lines = py.detach(|| {
        use rayon::prelude::*;
        pool.install(|| {
            seeds
                .par_iter()
                .map(|&seed| -> Result<String, String> {
                    let file = generate(&spec, seed).map_err(|e| e.to_string())?;
                    let how = FileRun {
                        controller: kind.map(ControllerKind::defaults),
                        options,
                        ..FileRun::default()
                    };
                    let result = match run_world_file(&file, &how) {
                        Ok((r, e)) => WorldResult::from_report(seed, &file, &r, e),
                        Err(m) => WorldResult::from_error(seed, &file.name, m),
                    };
                    Ok(result.to_line().trim_end().to_string())
                })
                .collect::<Result<Vec<String>, String>>()
        })
    });
    lines.map_err(PyValueError::new_err)
}

/// The campaign summary (JSON) of result lines (JSON), in any order.
#[pyfunction]
fn _summarize(lines: Vec<String>) -> PyResult<String> {
    let results: Vec<WorldResult> = lines
        .iter()
        .map(|l| serde_json::from_str(l).map_err(value_error))
        .collect::<PyResult<_>>()?;
    Ok(Summary::from_results(&results)
        .map_err(value_error)?
        .to_json())
}

// ---------------------------------------------------------------------------------------------
// Search spaces, robustness and the falsifier (docs/search.md)

/// A search space: the points `z ∈ [0, 1]^d` of a campaign spec, or a world file's free
/// parameters, each mapping to one world or to an explicit infeasibility.
#[pyclass(module = "cavf._cavf", name = "Space", frozen)]
pub struct PySpace {
    space: SearchSpace,
    label: String,
}

fn objective_of(name: &str) -> PyResult<Objective> {
    match name {
        "clearance" => Ok(Objective::Clearance),
        "liveness" => Ok(Objective::Liveness),
        other => Err(PyValueError::new_err(format!(
            "objective {other:?}: must be \"clearance\" or \"liveness\""
        ))),
    }
}

/// Runs `file` with `controller` (None: the world's own) on Rapier under the oracle.
fn run_report(file: &WorldFile, controller: Option<ControllerKind>) -> Result<Report, String> {
    let world = file.validate(&file.name).map_err(|e| e.to_string())?;
    let world = match controller {
        Some(kind) => world.with_controller(kind.defaults()),
        None => world,
    };
    let outcome = run(
        &world,
        &RunOptions {
            backend: BackendKind::Rapier,
            contacts: false,
        },
    )
    .map_err(|e| e.to_string())?;
    Ok(match outcome {
        AnyOutcome::Two(o) => o.report,
        AnyOutcome::Three(o) => o.report,
    })
}

/// `(robustness, outcome, report JSON or None)` of a world under the search's judge.
fn judged(
    file: &WorldFile,
    controller: Option<ControllerKind>,
    objective: Objective,
    cap: f64,
) -> PyResult<(f64, String, Option<String>)> {
    let report = run_report(file, controller).map_err(PyRuntimeError::new_err)?;
    let (rho, outcome) = judge(file, &report, objective, cap);
    let json = serde_json::to_string(&report).map_err(value_error)?;
    Ok((rho, outcome.name().to_string(), Some(json)))
}

#[pymethods]
impl PySpace {
    /// The space of a campaign spec given as JSON text (`label` names it in errors).
    #[staticmethod]
    #[pyo3(signature = (text, label = "campaign spec"))]
    fn from_spec_json(text: &str, label: &str) -> PyResult<Self> {
        let spec = parse_spec(label, text).map_err(value_error)?;
        let space = SearchSpace::of_spec(spec, label).map_err(PyValueError::new_err)?;
        Ok(Self {
            space,
            label: label.to_string(),
        })
    }

    /// The space of the file at `path`: a campaign spec, or a world file with a
    /// `parameters` section.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        let space = SearchSpace::load(&path).map_err(PyValueError::new_err)?;
        Ok(Self {
            space,
            label: path.display().to_string(),
        })
    }

    /// The dimension `d`.
    #[getter]
    fn dimension(&self) -> usize {
        self.space.dimension()
    }

    /// The clearance cap of the robustness signal, m.
    #[getter]
    fn clearance_cap(&self) -> f64 {
        self.space.clearance_cap()
    }

    /// Where the space came from.
    #[getter]
    fn label(&self) -> String {
        self.label.clone()
    }

    /// Every coordinate: `(index, name, map)`.
    fn layout(&self) -> Vec<(usize, String, String)> {
        self.space
            .layout()
            .into_iter()
            .map(|s| (s.index, s.name, s.map))
            .collect()
    }

    /// The world of `z`, or `None` and the infeasibility (JSON: `distance`, `violations`).
    /// Raises `ValueError` when `z` has the wrong length or a coordinate outside `[0, 1]`.
    fn point(&self, py: Python<'_>, z: Vec<f64>) -> PyResult<(Option<PyWorld>, Option<String>)> {
        match self.space.world(&z).map_err(value_error)? {
            Point::Feasible(file) => {
                let label = format!("{} at z", self.label);
                let world = file.validate(&label).map_err(|e| world_error(py, &e))?;
                Ok((
                    Some(PyWorld {
                        file: *file,
                        world,
                        label,
                    }),
                    None,
                ))
            }
            Point::Infeasible(why) => Ok((
                None,
                Some(serde_json::to_string(&why).map_err(value_error)?),
            )),
        }
    }

    /// `(robustness, outcome, report JSON or None)` of the point `z` (docs/search.md): the
    /// run of its world under `controller` (None: the world's own), or the infeasibility
    /// robustness `cap + distance` (outcome "infeasible", no run). The GIL is released.
    #[pyo3(signature = (z, controller = None, objective = "clearance"))]
    fn robustness(
        &self,
        py: Python<'_>,
        z: Vec<f64>,
        controller: Option<&str>,
        objective: &str,
    ) -> PyResult<(f64, String, Option<String>)> {
        let objective = objective_of(objective)?;
        let controller = controller.map(controller_kind).transpose()?;
        let cap = self.space.clearance_cap();
        match self.space.world(&z).map_err(value_error)? {
            Point::Feasible(file) => py.detach(|| judged(&file, controller, objective, cap)),
            Point::Infeasible(why) => Ok((
                infeasible(why.distance, cap),
                Outcome::Infeasible.name().to_string(),
                None,
            )),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Space({:?}, dimension={})",
            self.label,
            self.space.dimension()
        )
    }
}

/// `(robustness, outcome, report JSON)` of `world` run with `controller` (None: the world's
/// own), under the search's judge with the clearance cap `cap`. The GIL is released.
#[pyfunction]
#[pyo3(signature = (world, controller = None, objective = "clearance", cap = WORLD_CLEARANCE_CAP))]
fn _robustness(
    py: Python<'_>,
    world: &PyWorld,
    controller: Option<&str>,
    objective: &str,
    cap: f64,
) -> PyResult<(f64, String, Option<String>)> {
    let objective = objective_of(objective)?;
    let controller = controller.map(controller_kind).transpose()?;
    let file = world.file.clone();
    py.detach(|| judged(&file, controller, objective, cap))
}

/// Runs `cavf falsify`'s search on `space` (docs/search.md): `methods` by name (`cmaes`, `ce`,
/// `random`), each with `budget` evaluations, `until` "first" or "budget", `objective`
/// "clearance" or "liveness", `controller` a built-in name (None: the world's own), `jobs`
/// threads (0: one per core). Returns the runs as JSON (one object per method: `method`,
/// `simulations`, `first_falsification`, `best`, `evaluations`). The GIL is released.
#[pyfunction]
#[pyo3(signature = (space, methods, budget, seed = 0, until = "first", objective = "clearance", controller = None, jobs = 0))]
#[allow(clippy::too_many_arguments)]
fn _falsify(
    py: Python<'_>,
    space: &PySpace,
    methods: Vec<String>,
    budget: usize,
    seed: u64,
    until: &str,
    objective: &str,
    controller: Option<&str>,
    jobs: usize,
) -> PyResult<String> {
    let methods = methods
        .iter()
        .map(|m| match m.as_str() {
            "cmaes" => Ok(Method::Cmaes),
            "ce" => Ok(Method::Ce),
            "random" => Ok(Method::Random),
            other => Err(PyValueError::new_err(format!(
                "method {other:?}: must be \"cmaes\", \"ce\" or \"random\""
            ))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    if methods.is_empty() {
        return Err(PyValueError::new_err("methods: give at least one method"));
    }
    let until = match until {
        "first" => Until::First,
        "budget" => Until::Budget,
        other => {
            return Err(PyValueError::new_err(format!(
                "until {other:?}: must be \"first\" or \"budget\""
            )));
        }
    };
    let options = FalsifyOptions {
        methods,
        budget,
        seed,
        until,
        objective: objective_of(objective)?,
        jobs,
    };
    let controller = controller.map(controller_kind).transpose()?;
    let simulate = |w: &WorldFile| run_report(w, controller);
    let runs = py
        .detach(|| falsify(&space.space, &options, &simulate, &|_| {}))
        .map_err(PyValueError::new_err)?;
    serde_json::to_string(&runs).map_err(value_error)
}

/// The native module.
#[pymodule]
fn _cavf(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("BACKENDS", backends())?;
    m.add(
        "CONTROLLERS",
        ControllerKind::ALL.map(|k| k.name()).to_vec(),
    )?;
    m.add_class::<PyWorld>()?;
    m.add_class::<PyObstacles>()?;
    m.add_class::<NativeController>()?;
    m.add_class::<PySpace>()?;
    vector_env::register(m)?;
    outputs::register(m)?;
    render::register(m)?;
    m.add_function(wrap_pyfunction!(_robustness, m)?)?;
    m.add_function(wrap_pyfunction!(_falsify, m)?)?;
    m.add_function(wrap_pyfunction!(worlds, m)?)?;
    m.add_function(wrap_pyfunction!(backends, m)?)?;
    m.add_function(wrap_pyfunction!(_world_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(native_controller, m)?)?;
    m.add_function(wrap_pyfunction!(_parse_spec, m)?)?;
    m.add_function(wrap_pyfunction!(_default_spec, m)?)?;
    m.add_function(wrap_pyfunction!(_generate, m)?)?;
    m.add_function(wrap_pyfunction!(_world_result, m)?)?;
    m.add_function(wrap_pyfunction!(_campaign_native, m)?)?;
    m.add_function(wrap_pyfunction!(_summarize, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::_evaluate, m)?)?;
    Ok(())
}
