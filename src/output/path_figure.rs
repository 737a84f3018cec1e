//! Figure (a): the 2D path among the obstacles drawn at several times (paper, Fig. 4 style).

use std::path::Path;

use super::canvas::{
    Extent, MARGIN, X_LABELS, build_chart, check_point, check_samples, checked_times, draw_bounds,
    draw_obstacles, draw_path, plot_px, render_svg,
};
use super::error::OutputError;
use super::sample::Sample;
use super::scene::Scene;

/// Width of the path figure, px (its height follows the data's aspect ratio).
const WIDTH: u32 = 800;
/// Height of the title, px.
const TITLE: u32 = 36;

/// Draws the agent's path in the plane (blue; start: green dot; goal: red cross), the obstacles
/// at `snapshot_times` (plain gray first, dashed black in between, plain black last; the agent's
/// position at those times as small blue dots) and the bounds, with equal axis scales, and
/// writes the SVG to `path` atomically.
pub fn plot_path_2d(
    path: &Path,
    title: &str,
    scene: &Scene<'_, 2>,
    samples: &[Sample<2>],
    snapshot_times: &[f64],
) -> Result<(), OutputError> {
    check_samples(path, samples)?;
    check_point(path, "the goal", &scene.goal)?;
    let times = checked_times(path, snapshot_times)?;
    let snapshot_times = times.as_slice();
    let axes = (0, 1);
    let mut extent = Extent::empty();
    extent.include_samples(samples, axes);
    extent.include(scene.goal[0], scene.goal[1]);
    extent.include_obstacles(scene.obstacles, snapshot_times, axes);
    if let Some((min, max)) = &scene.bounds {
        check_point(path, "the bounds", min)?;
        check_point(path, "the bounds", max)?;
        extent.include(min[0], min[1]);
        extent.include(max[0], max[1]);
    }
    // Height from the data's aspect ratio, within [0.4, 1.6] × width; the extent is then
    // framed to the exact plotting area so that both axes have the same scale.
    let (w, h) = (extent.x1 - extent.x0, extent.y1 - extent.y0);
    let data_ratio = if w > 0.0 && h > 0.0 && (h / w).is_finite() {
        (h / w).clamp(0.4, 1.6)
    } else {
        1.0
    };
    let (pw, _) = plot_px((WIDTH, WIDTH));
    let height = (pw as f64 * data_ratio).round() as u32 + 2 * MARGIN + X_LABELS + TITLE;
    render_svg(path, (WIDTH, height), |root| {
        let area = root.titled(title, ("sans-serif", 22))?;
        let (w, h) = plot_px(area.dim_in_pixel());
        let mut chart = build_chart(&area, extent.framed(0.04, w, h), "x", "y")?;
        if let Some(bounds) = &scene.bounds {
            draw_bounds(&mut chart, bounds, axes)?;
        }
        draw_obstacles(&mut chart, scene.obstacles, snapshot_times, axes)?;
        draw_path(&mut chart, samples, &scene.goal, snapshot_times, axes)?;
        Ok(())
    })
}
