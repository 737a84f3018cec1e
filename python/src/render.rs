//! Frames of `cavf.gym.CavfEnv` (`render_mode="rgb_array"`): the figure of the episode so far,
//! drawn by the crate's own figure code exactly as `cavf run --out` draws it (`path.svg` in
//! 2D, `projections.svg` in 3D), then rasterised by resvg into an RGB image.
//!
//! The rasteriser is a dependency of this binding only, so the crate itself does not depend on
//! it. It is built without text support (no font database): the titles, axis labels and
//! time labels of the figure are left out of the frame, which keeps the frame the same on
//! every machine, whatever fonts it has.

use std::path::Path;

use nalgebra::SVector;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use cavf::geometry::{Obstacle, ObstacleState};
use cavf::oracle::Oracle;
use cavf::output::{
    Mark, OutputError, Sample, Scene, certificate_marks, plot_path_2d, plot_projections_3d,
    snapshot_times,
};
use cavf::run::Session;

/// How many obstacle snapshots a figure draws in `D` dimensions (as `cavf run --out`).
fn snapshots(dimension: usize) -> usize {
    if dimension == 2 { 5 } else { 4 }
}

/// What a figure of a session draws: its samples (with the current state appended while the
/// episode runs, so that the frame shows where the agent is now), the obstacles, the
/// certificate's marks and the snapshot times.
struct Drawn<const D: usize> {
    samples: Vec<Sample<D>>,
    obstacles: Vec<Obstacle<D>>,
    marks: Vec<Mark<D>>,
    times: Vec<f64>,
}

fn drawn<const D: usize>(session: &mut Session<'static, D>) -> Drawn<D>
where
    ObstacleState<D>: Oracle<D>,
{
    let mut samples = session.samples().to_vec();
    if session.end().is_none() {
        // A running session records a sample when it steps from it: the current state is not
        // recorded yet. Once the run has ended, the final sample is recorded.
        let st = *session.state();
        samples.push(Sample {
            t: session.time(),
            position: st.position,
            velocity: st.velocity,
            control: SVector::zeros(),
            clearance: session.clearance(),
        });
    }
    let findings = session.findings();
    let marks = certificate_marks(&samples, &findings.certificate.events);
    let obstacles = session.obstacles().iter().map(|(_, o)| o.clone()).collect();
    let end = samples.last().map_or(0.0, |s| s.t);
    Drawn {
        samples,
        obstacles,
        marks,
        times: snapshot_times(end, snapshots(D)),
    }
}

/// Draws a figure into a temporary file with `plot` (the crate's figures write files) and
/// returns its SVG text.
fn svg_via_file(plot: impl FnOnce(&Path) -> Result<(), OutputError>) -> Result<String, String> {
    let dir = tempfile::tempdir().map_err(|e| format!("a temporary directory: {e}"))?;
    let path = dir.path().join("frame.svg");
    plot(&path).map_err(|e| e.to_string())?;
    std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The SVG of the 2D episode so far: `path.svg` of `cavf run --out`.
pub fn svg_2d(session: &mut Session<'static, 2>) -> Result<String, String> {
    let d = drawn(session);
    let w = session.world();
    let scene = Scene {
        obstacles: &d.obstacles,
        goal: w.goal,
        bounds: w.bounds.map(|b| (b.min, b.max)),
    };
    svg_via_file(|p| plot_path_2d(p, &w.name, &scene, &d.samples, &d.times, &d.marks))
}

/// The SVG of the 3D episode so far: `projections.svg` of `cavf run --out`.
pub fn svg_3d(session: &mut Session<'static, 3>) -> Result<String, String> {
    let d = drawn(session);
    let w = session.world();
    let scene = Scene {
        obstacles: &d.obstacles,
        goal: w.goal,
        bounds: w.bounds.map(|b| (b.min, b.max)),
    };
    svg_via_file(|p| plot_projections_3d(p, &w.name, &scene, &d.samples, &d.times, &d.marks))
}

/// Rasterises an SVG document onto white: `(height, width, RGB bytes row by row)`.
pub fn rasterize(svg: &str) -> Result<(usize, usize, Vec<u8>), String> {
    use resvg::{tiny_skia, usvg};
    let tree =
        usvg::Tree::from_str(svg, &usvg::Options::default()).map_err(|e| format!("SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("an image of {}×{} px", size.width(), size.height()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    // Opaque onto white: the premultiplied RGBA is the RGB colour; alpha is dropped.
    let rgb = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok((size.height() as usize, size.width() as usize, rgb))
}

/// An image `(height, width, RGB)` as a NumPy `(H, W, 3)` array of `uint8`.
pub fn image<'py>(
    py: Python<'py>,
    (h, w, rgb): (usize, usize, Vec<u8>),
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let a =
        Array3::from_shape_vec((h, w, 3), rgb).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// `rasterize_svg(text)`: an SVG document rasterised as `CavfEnv.render()` rasterises its
/// frames, a NumPy `(H, W, 3)` array of `uint8` (text is not drawn).
#[pyfunction]
fn rasterize_svg<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyArray3<u8>>> {
    image(py, rasterize(text).map_err(PyValueError::new_err)?)
}

/// Registers the functions of this file in the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rasterize_svg, m)?)?;
    Ok(())
}
