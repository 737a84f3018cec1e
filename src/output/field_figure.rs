//! Figure (b): the vector field at one time as normalised arrows on a grid (paper, Figs. 1–2).

use std::path::Path;

use nalgebra::Vector2;
use plotters::prelude::*;

use super::canvas::{
    Extent, build_chart, check_point, check_samples, draw_bounds, draw_obstacles, draw_path,
    plot_px, render_svg,
};
use super::error::OutputError;
use super::sample::Sample;
use super::scene::Scene;

/// Size of the field figure, px.
const SIZE: (u32, u32) = (800, 800);

/// What to draw of a field.
#[derive(Clone, Copy, Debug)]
pub struct FieldView {
    /// The time at which the obstacles are drawn (the field closure is evaluated as given).
    pub t: f64,
    /// Number of arrows along the longer side of the area (≥ 2).
    pub grid: usize,
    /// The area `(min, max)` to draw; `None`: the obstacles at `t`, the goal, the bounds and the
    /// samples, padded.
    pub area: Option<(Vector2<f64>, Vector2<f64>)>,
}

/// Draws `field` as arrows of equal length on a grid (direction only: `h/‖h‖`), skipping grid
/// points inside an obstacle at `view.t` and points where the field is zero or not finite,
/// with the obstacles at `view.t` (plain black), the bounds, the goal (red cross) and the path
/// of `samples` if any; writes the SVG to `path` atomically.
pub fn plot_field_2d<F>(
    path: &Path,
    title: &str,
    scene: &Scene<'_, 2>,
    field: F,
    view: &FieldView,
    samples: &[Sample<2>],
) -> Result<(), OutputError>
where
    F: Fn(Vector2<f64>) -> Vector2<f64>,
{
    check_samples(path, samples)?;
    check_point(path, "the goal", &scene.goal)?;
    if view.grid < 2 || !view.t.is_finite() {
        let message = format!(
            "a field figure needs grid ≥ 2 and a finite time (grid {}, t = {})",
            view.grid, view.t
        );
        return Err(OutputError::BadInput {
            path: path.to_path_buf(),
            message,
        });
    }
    let axes = (0, 1);
    let mut extent = Extent::empty();
    match &view.area {
        Some((min, max)) => {
            check_point(path, "the area", min)?;
            check_point(path, "the area", max)?;
            if !(min[0] < max[0] && min[1] < max[1]) {
                let message = format!("the area [{min:?}, {max:?}] is empty");
                return Err(OutputError::BadInput {
                    path: path.to_path_buf(),
                    message,
                });
            }
            extent.include(min[0], min[1]);
            extent.include(max[0], max[1]);
        }
        None => {
            extent.include_samples(samples, axes);
            extent.include(scene.goal[0], scene.goal[1]);
            extent.include_obstacles(scene.obstacles, &[view.t], axes);
            if let Some((min, max)) = &scene.bounds {
                extent.include(min[0], min[1]);
                extent.include(max[0], max[1]);
            }
        }
    }
    let states: Vec<_> = scene.obstacles.iter().map(|o| o.at(view.t)).collect();
    render_svg(path, SIZE, |root| {
        let area = root.titled(title, ("sans-serif", 22))?;
        let (w, h) = plot_px(area.dim_in_pixel());
        let pad = if view.area.is_some() { 0.0 } else { 0.04 };
        let frame = extent.framed(pad, w, h);
        let mut chart = build_chart(&area, frame, "x", "y")?;
        // Grid of cell size `cell` covering the frame, arrows of 0.8 cell.
        let cell = (frame.x1 - frame.x0).max(frame.y1 - frame.y0) / view.grid as f64;
        let (nx, ny) = (
            ((frame.x1 - frame.x0) / cell).floor() as usize,
            ((frame.y1 - frame.y0) / cell).floor() as usize,
        );
        let length = 0.8 * cell;
        let mut arrows = Vec::new();
        for a in 0..nx.max(1) {
            for b in 0..ny.max(1) {
                let p = Vector2::new(
                    frame.x0 + (a as f64 + 0.5) * cell,
                    frame.y0 + (b as f64 + 0.5) * cell,
                );
                if states.iter().any(|s| s.contains(&p)) {
                    continue;
                }
                let h = field(p);
                let norm = h.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    continue;
                }
                arrows.push(arrow(p, h / norm, length));
            }
        }
        let color = RGBColor(70, 70, 70);
        for shaft_and_head in arrows {
            chart.draw_series(std::iter::once(PathElement::new(
                shaft_and_head,
                color.stroke_width(1),
            )))?;
        }
        if let Some(bounds) = &scene.bounds {
            draw_bounds(&mut chart, bounds, axes)?;
        }
        draw_obstacles(&mut chart, scene.obstacles, &[view.t], axes)?;
        if samples.is_empty() {
            chart.draw_series(std::iter::once(Cross::new(
                (scene.goal[0], scene.goal[1]),
                7,
                RED.stroke_width(3),
            )))?;
        } else {
            draw_path(&mut chart, samples, &scene.goal, &[], axes)?;
        }
        Ok(())
    })
}

/// An arrow centred on `p` along the unit vector `dir`, of total `length`, as one polyline:
/// tail → tip → one barb, back to the tip → the other barb.
fn arrow(p: Vector2<f64>, dir: Vector2<f64>, length: f64) -> Vec<(f64, f64)> {
    let tail = p - 0.5 * length * dir;
    let tip = p + 0.5 * length * dir;
    let back = -dir * (0.3 * length);
    let (s, c) = (25f64).to_radians().sin_cos();
    let barb1 = tip + Vector2::new(c * back.x - s * back.y, s * back.x + c * back.y);
    let barb2 = tip + Vector2::new(c * back.x + s * back.y, -s * back.x + c * back.y);
    vec![
        (tail.x, tail.y),
        (tip.x, tip.y),
        (barb1.x, barb1.y),
        (tip.x, tip.y),
        (barb2.x, barb2.y),
    ]
}
