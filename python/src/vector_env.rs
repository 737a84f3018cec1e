//! The native side of `cavf.gym`: one environment (`EnvCore`, under `CavfEnv`) and a batch
//! stepped in Rust across threads (`VectorCore`, under `CavfVectorEnv`), both over the crate's
//! [`cavf::run::batch`] (observation, action, reward and autoreset are defined there).

use std::sync::Arc;

use nalgebra::SVector;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use cavf::campaign::generate;
use cavf::geometry::ObstacleState;
use cavf::oracle::Oracle;
use cavf::run::BackendFor;
use cavf::run::batch::{Batch, Draw, Env, EnvConfig, EnvStep, Source, end_code, typed};
use cavf::world::{AnyWorld, World as TypedWorld};

use crate::{PyWorld, backend_kind, extract_u, spec_of, value_error};

/// The settings given from Python; `None` takes the default of [`EnvConfig::defaults_for`].
#[derive(Clone, Copy)]
struct Settings {
    k: usize,
    action_bound: Option<f64>,
    length_scale: Option<f64>,
    speed_scale: Option<f64>,
    goal_reward: f64,
    collision_reward: f64,
    certificate: bool,
}

/// The source of an environment's worlds and a world of it (the fixed world, or the spec's
/// world of seed 0) from which the defaults are taken.
enum AnySource {
    Two(Source<2>, Box<TypedWorld<2>>),
    Three(Source<3>, Box<TypedWorld<3>>),
}

fn drawn<const D: usize>(spec: cavf::campaign::CampaignSpec) -> Arc<Draw<D>> {
    Arc::new(move |seed| {
        let file = generate(&spec, seed).map_err(|e| e.to_string())?;
        let world = file.into_typed().map_err(|e| e.to_string())?;
        typed::<D>(world).ok_or_else(|| "a world of another dimension".to_string())
    })
}

fn source_of(world: Option<&PyWorld>, spec: Option<&str>) -> PyResult<AnySource> {
    match (world, spec) {
        (Some(w), None) => Ok(match &w.world {
            AnyWorld::Two(w) => {
                AnySource::Two(Source::Fixed(Box::new(w.clone())), Box::new(w.clone()))
            }
            AnyWorld::Three(w) => {
                AnySource::Three(Source::Fixed(Box::new(w.clone())), Box::new(w.clone()))
            }
        }),
        (None, Some(text)) => {
            let spec = spec_of(text)?;
            let probe = generate(&spec, 0)
                .map_err(value_error)?
                .into_typed()
                .map_err(value_error)?;
            Ok(match probe {
                AnyWorld::Two(w) => AnySource::Two(Source::Drawn(drawn(spec)), Box::new(w)),
                AnyWorld::Three(w) => AnySource::Three(Source::Drawn(drawn(spec)), Box::new(w)),
            })
        }
        _ => Err(PyValueError::new_err("give either a world or a spec")),
    }
}

fn config_of<const D: usize>(
    probe: &TypedWorld<D>,
    backend: &str,
    s: Settings,
    autoreset: bool,
) -> PyResult<EnvConfig> {
    let mut cfg = EnvConfig::defaults_for(probe, backend_kind(backend)?);
    cfg.k = s.k;
    if let Some(a) = s.action_bound {
        cfg.action_bound = a;
        cfg.speed_scale = (2.0 * a * cfg.length_scale).sqrt();
    }
    if let Some(l) = s.length_scale {
        cfg.length_scale = l;
        cfg.speed_scale = (2.0 * cfg.action_bound * l).sqrt();
    }
    if let Some(v) = s.speed_scale {
        cfg.speed_scale = v;
    }
    cfg.goal_reward = s.goal_reward;
    cfg.collision_reward = s.collision_reward;
    cfg.certificate = s.certificate;
    cfg.autoreset = autoreset;
    cfg.check().map_err(PyValueError::new_err)?;
    Ok(cfg)
}

fn end_name(code: u8) -> Option<&'static str> {
    match code {
        end_code::GOAL => Some("goal"),
        end_code::DURATION => Some("duration"),
        end_code::NUMERICAL => Some("numerical"),
        end_code::WALL_TIME => Some("wall_time_limit"),
        _ => None,
    }
}

fn info_dict<'py>(py: Python<'py>, s: &EnvStep) -> PyResult<Bound<'py, PyDict>> {
    // The keys are interned once: a step makes no key strings.
    let d = PyDict::new(py);
    d.set_item(intern!(py, "t"), s.t)?;
    d.set_item(intern!(py, "clearance"), s.clearance)?;
    d.set_item(intern!(py, "collision"), s.collision)?;
    d.set_item(intern!(py, "contact_intervals"), s.contact_intervals)?;
    d.set_item(intern!(py, "undecided_intervals"), s.undecided_intervals)?;
    d.set_item(intern!(py, "left_bounds"), s.left_bounds)?;
    d.set_item(intern!(py, "distance_to_goal"), s.distance_to_goal)?;
    d.set_item(intern!(py, "action_clipped"), s.clipped)?;
    d.set_item(intern!(py, "end"), end_name(s.end))?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------------
// One environment

/// A step of one environment: `(observation, reward, terminated, truncated, info)`.
type StepOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

struct Single<const D: usize> {
    env: Env<D>,
    source: Source<D>,
    cfg: EnvConfig,
}

enum SingleInner {
    Two(Box<Single<2>>),
    Three(Box<Single<3>>),
}

/// One environment of `cavf.gym.CavfEnv`: `reset`, `step` (a normalised action), the
/// episode's inputs (`inputs`, `replay`: pickling) and report.
#[pyclass(module = "cavf._cavf", name = "EnvCore", unsendable)]
pub struct EnvCore {
    inner: SingleInner,
    dimension: usize,
    size: usize,
    max_input: Option<f64>,
}

macro_rules! with_single {
    ($self:expr, $s:ident => $body:expr) => {
        match &mut $self.inner {
            SingleInner::Two($s) => $body,
            SingleInner::Three($s) => $body,
        }
    };
}

fn step_single<'py, const D: usize>(
    py: Python<'py>,
    s: &mut Single<D>,
    size: usize,
    action: &Bound<'py, PyAny>,
) -> PyResult<StepOut<'py>>
where
    TypedWorld<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    let a: SVector<f64, D> = extract_u::<D>(action)?;
    let mut obs = vec![0.0; size];
    let st = s
        .env
        .step(&s.source, &s.cfg, a.as_slice(), &mut obs)
        .map_err(PyRuntimeError::new_err)?;
    let info = info_dict(py, &st)?;
    Ok((
        PyArray1::from_vec(py, obs),
        st.reward,
        st.terminated,
        st.truncated,
        info,
    ))
}

/// One environment of `source` (not yet reset) and the length of its observation.
fn single_of<const D: usize>(
    source: Source<D>,
    probe: &TypedWorld<D>,
    backend: &str,
    s: Settings,
) -> PyResult<(Box<Single<D>>, usize)>
where
    TypedWorld<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    let cfg = config_of(probe, backend, s, false)?;
    let size = cfg.observation_size(D);
    let env = Env::new(0);
    Ok((Box::new(Single { env, source, cfg }), size))
}

/// Rebuilds the episode of `world_seed` from the inputs `a` (one row of D numbers per step).
fn replay_single<const D: usize>(
    s: &mut Single<D>,
    world_seed: u64,
    a: &numpy::ndarray::ArrayView2<'_, f64>,
    obs: &mut [f64],
) -> Result<(), String>
where
    TypedWorld<D>: BackendFor<D>,
    ObstacleState<D>: Oracle<D>,
{
    if a.ncols() != D {
        return Err(format!("inputs of {} columns, expected {D}", a.ncols()));
    }
    let us: Vec<SVector<f64, D>> = a
        .rows()
        .into_iter()
        .map(|r| SVector::from_iterator(r.iter().copied()))
        .collect();
    s.env.replay(&s.source, &s.cfg, world_seed, &us, obs)
}

#[pymethods]
impl EnvCore {
    /// An environment of `world` (a fixed world) or `spec` (campaign spec JSON).
    #[new]
    #[pyo3(signature = (world = None, spec = None, backend = "rapier", k = 3, action_bound = None,
        length_scale = None, speed_scale = None, goal_reward = 1.0, collision_reward = -1.0,
        certificate = true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: Option<&PyWorld>,
        spec: Option<&str>,
        backend: &str,
        k: usize,
        action_bound: Option<f64>,
        length_scale: Option<f64>,
        speed_scale: Option<f64>,
        goal_reward: f64,
        collision_reward: f64,
        certificate: bool,
    ) -> PyResult<Self> {
        let s = Settings {
            k,
            action_bound,
            length_scale,
            speed_scale,
            goal_reward,
            collision_reward,
            certificate,
        };
        let (inner, dimension, size, max_input) = match source_of(world, spec)? {
            AnySource::Two(source, probe) => {
                let (single, size) = single_of(source, &probe, backend, s)?;
                (SingleInner::Two(single), 2, size, probe.agent.max_input)
            }
            AnySource::Three(source, probe) => {
                let (single, size) = single_of(source, &probe, backend, s)?;
                (SingleInner::Three(single), 3, size, probe.agent.max_input)
            }
        };
        Ok(Self {
            inner,
            dimension,
            size,
            max_input,
        })
    }

    /// The dimension of the worlds.
    #[getter]
    fn dimension(&self) -> usize {
        self.dimension
    }

    /// The length of the observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.size
    }

    /// The settings: action_bound, length_scale, speed_scale (and the probe world's max_input).
    fn config<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cfg = with_single!(self, s => s.cfg);
        let d = PyDict::new(py);
        d.set_item("action_bound", cfg.action_bound)?;
        d.set_item("length_scale", cfg.length_scale)?;
        d.set_item("speed_scale", cfg.speed_scale)?;
        d.set_item("k", cfg.k)?;
        d.set_item("certificate", cfg.certificate)?;
        d.set_item("max_input", self.max_input)?;
        Ok(d)
    }

    /// Starts an episode (of world `world_seed` for a spec): `(observation, info)`.
    #[pyo3(signature = (world_seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        world_seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let mut obs = vec![0.0; self.size];
        let st =
            with_single!(self, s => s.env.reset(&s.source, &s.cfg, None, world_seed, &mut obs))
                .map_err(PyValueError::new_err)?;
        let info = PyDict::new(py);
        let name = with_single!(self, s => s.env.session().map(|x| x.world().name.clone()));
        info.set_item("world", name)?;
        if world_seed.is_some() {
            info.set_item("world_seed", st.world_seed)?;
        }
        Ok((PyArray1::from_vec(py, obs), info))
    }

    /// One step with the action (D numbers in [-1, 1]): `(observation, reward, terminated,
    /// truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepOut<'py>> {
        let size = self.size;
        match &mut self.inner {
            SingleInner::Two(s) => step_single(py, s, size, action),
            SingleInner::Three(s) => step_single(py, s, size, action),
        }
    }

    /// The inputs (m/s²) applied in this episode, `(steps, D)`.
    fn inputs<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let d = self.dimension;
        let flat: Vec<f64> = with_single!(self, s => s.env.inputs().iter().flat_map(|u| u.iter().copied()).collect());
        let n = flat.len() / d;
        Array2::from_shape_vec((n, d), flat)
            .expect("inputs of D numbers")
            .into_pyarray(py)
    }

    /// Rebuilds an episode from its world seed and inputs (`inputs()`); returns the observation.
    fn replay<'py>(
        &mut self,
        py: Python<'py>,
        world_seed: u64,
        inputs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut obs = vec![0.0; self.size];
        let a = inputs.as_array();
        with_single!(self, s => replay_single(s, world_seed, &a, &mut obs))
            .map_err(PyValueError::new_err)?;
        Ok(PyArray1::from_vec(py, obs))
    }

    /// Whether the episode has ended.
    #[getter]
    fn ended(&mut self) -> bool {
        with_single!(self, s => s.env.ended())
    }

    /// The figure of the episode so far as SVG: `path.svg` (2D) or `projections.svg` (3D) of
    /// `cavf run --out`, with the current state as the last point.
    fn render_svg(&mut self) -> PyResult<String> {
        let svg = match &mut self.inner {
            SingleInner::Two(s) => s.env.session_mut().map(crate::render::svg_2d),
            SingleInner::Three(s) => s.env.session_mut().map(crate::render::svg_3d),
        };
        svg.ok_or_else(|| PyRuntimeError::new_err("call reset() before render()"))?
            .map_err(PyRuntimeError::new_err)
    }

    /// The frame of the episode so far: [`EnvCore::render_svg`] rasterised, `(H, W, 3)` uint8.
    fn render<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let svg = self.render_svg()?;
        crate::render::image(
            py,
            crate::render::rasterize(&svg).map_err(PyRuntimeError::new_err)?,
        )
    }

    /// The report of the current episode so far, as JSON.
    fn report(&mut self) -> PyResult<String> {
        let r = with_single!(self, s => s.env.report())
            .ok_or_else(|| PyRuntimeError::new_err("call reset() first"))?;
        serde_json::to_string(&r).map_err(value_error)
    }
}

// ---------------------------------------------------------------------------------------------
// A batch

enum BatchInner {
    Two(Batch<2>),
    Three(Batch<3>),
}

/// The batch of `cavf.gym.CavfVectorEnv`: `num_envs` environments stepped in Rust on
/// `threads` threads, next-step autoreset.
#[pyclass(module = "cavf._cavf", name = "VectorCore", unsendable)]
pub struct VectorCore {
    inner: BatchInner,
    dimension: usize,
    size: usize,
    num_envs: usize,
    config: EnvConfig,
}

fn batch_of<const D: usize>(
    source: Source<D>,
    probe: &TypedWorld<D>,
    backend: &str,
    s: Settings,
    num_envs: usize,
    threads: usize,
    seed: u64,
) -> PyResult<(Batch<D>, EnvConfig)>
where
    TypedWorld<D>: BackendFor<D> + Send + 'static,
    ObstacleState<D>: Oracle<D>,
{
    let cfg = config_of(probe, backend, s, true)?;
    let b = Batch::new(source, cfg, num_envs, threads, seed).map_err(PyValueError::new_err)?;
    Ok((b, cfg))
}

/// The step results of a batch as NumPy arrays: `(observations, rewards, terminations,
/// truncations, infos)`.
type BatchOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

fn column<'py, T: numpy::Element>(
    py: Python<'py>,
    out: &[EnvStep],
    f: impl Fn(&EnvStep) -> T,
) -> Bound<'py, PyArray1<T>> {
    out.iter().map(f).collect::<Array1<T>>().into_pyarray(py)
}

fn batch_out<'py>(
    py: Python<'py>,
    obs: Vec<f64>,
    out: &[EnvStep],
    size: usize,
) -> PyResult<BatchOut<'py>> {
    let n = out.len();
    let obs = Array2::from_shape_vec((n, size), obs)
        .map_err(value_error)?
        .into_pyarray(py);
    let info = PyDict::new(py);
    info.set_item("t", column(py, out, |s| s.t))?;
    info.set_item("clearance", column(py, out, |s| s.clearance))?;
    info.set_item("collision", column(py, out, |s| s.collision))?;
    info.set_item(
        "contact_intervals",
        column(py, out, |s| s.contact_intervals),
    )?;
    info.set_item(
        "undecided_intervals",
        column(py, out, |s| s.undecided_intervals),
    )?;
    info.set_item("left_bounds", column(py, out, |s| s.left_bounds))?;
    info.set_item("distance_to_goal", column(py, out, |s| s.distance_to_goal))?;
    info.set_item("action_clipped", column(py, out, |s| s.clipped))?;
    info.set_item("autoreset", column(py, out, |s| s.reset))?;
    info.set_item("end", column(py, out, |s| s.end))?;
    info.set_item("world_seed", column(py, out, |s| s.world_seed))?;
    Ok((
        obs,
        column(py, out, |s| s.reward),
        column(py, out, |s| s.terminated),
        column(py, out, |s| s.truncated),
        info,
    ))
}

#[pymethods]
impl VectorCore {
    /// `num_envs` environments of `world` or `spec` on `threads` threads (0: one per core);
    /// environment `i` draws its world seeds from `seed + i`.
    #[new]
    #[pyo3(signature = (num_envs, world = None, spec = None, backend = "rapier", k = 3,
        action_bound = None, length_scale = None, speed_scale = None, goal_reward = 1.0,
        collision_reward = -1.0, certificate = true, threads = 0, seed = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        world: Option<&PyWorld>,
        spec: Option<&str>,
        backend: &str,
        k: usize,
        action_bound: Option<f64>,
        length_scale: Option<f64>,
        speed_scale: Option<f64>,
        goal_reward: f64,
        collision_reward: f64,
        certificate: bool,
        threads: usize,
        seed: u64,
    ) -> PyResult<Self> {
        let s = Settings {
            k,
            action_bound,
            length_scale,
            speed_scale,
            goal_reward,
            collision_reward,
            certificate,
        };
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            threads
        };
        let (inner, dimension, config) = match source_of(world, spec)? {
            AnySource::Two(src, probe) => {
                let (b, c) = batch_of(src, &probe, backend, s, num_envs, threads, seed)?;
                (BatchInner::Two(b), 2, c)
            }
            AnySource::Three(src, probe) => {
                let (b, c) = batch_of(src, &probe, backend, s, num_envs, threads, seed)?;
                (BatchInner::Three(b), 3, c)
            }
        };
        Ok(Self {
            inner,
            dimension,
            size: config.observation_size(dimension),
            num_envs,
            config,
        })
    }

    /// The length of one observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.size
    }

    /// The dimension of the worlds.
    #[getter]
    fn dimension(&self) -> usize {
        self.dimension
    }

    /// The action bound, m/s² per unit action.
    #[getter]
    fn action_bound(&self) -> f64 {
        self.config.action_bound
    }

    /// Resets every environment: `seeds[i]` (or None) reseeds environment `i`,
    /// `world_seeds[i]` (or None) picks its world; returns `(observations, infos)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        world_seeds: Vec<Option<u64>>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>)> {
        if seeds.len() != self.num_envs || world_seeds.len() != self.num_envs {
            return Err(PyValueError::new_err(format!(
                "expected {} seeds and world seeds",
                self.num_envs
            )));
        }
        let mut obs = vec![0.0; self.num_envs * self.size];
        let mut out = vec![EnvStep::default(); self.num_envs];
        match &mut self.inner {
            BatchInner::Two(b) => b.reset(&seeds, &world_seeds, &mut obs, &mut out),
            BatchInner::Three(b) => b.reset(&seeds, &world_seeds, &mut obs, &mut out),
        }
        .map_err(PyValueError::new_err)?;
        let (obs, _, _, _, info) = batch_out(py, obs, &out, self.size)?;
        Ok((obs, info))
    }

    /// Steps every environment with `actions` (`(num_envs, D)`, float64).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<BatchOut<'py>> {
        let a = actions.as_array();
        let shape = a.shape();
        if shape != [self.num_envs, self.dimension] {
            return Err(PyValueError::new_err(format!(
                "actions of shape {shape:?}: expected ({}, {})",
                self.num_envs, self.dimension
            )));
        }
        let flat: Vec<f64> = match a.as_slice() {
            Some(s) => s.to_vec(),
            None => a.iter().copied().collect(),
        };
        let mut obs = vec![0.0; self.num_envs * self.size];
        let mut out = vec![EnvStep::default(); self.num_envs];
        match &mut self.inner {
            BatchInner::Two(b) => b.step(&flat, &mut obs, &mut out),
            BatchInner::Three(b) => b.step(&flat, &mut obs, &mut out),
        }
        .map_err(PyRuntimeError::new_err)?;
        batch_out(py, obs, &out, self.size)
    }
}

/// Registers the classes of this file in the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<EnvCore>()?;
    m.add_class::<VectorCore>()?;
    Ok(())
}
