//! Figure (d): a 3D run projected on the xy, xz and yz planes, with the exact outline of each
//! ellipsoid's projection (see [`super::outline`]).

use std::path::Path;

use super::canvas::{
    Extent, axis_name, build_chart, check_point, check_samples, checked_times, draw_bounds,
    draw_obstacles, draw_path, plot_px, render_svg,
};
use super::error::OutputError;
use super::sample::Sample;
use super::scene::Scene;

/// Size of the figure, px: three square panels side by side.
const SIZE: (u32, u32) = (1500, 560);

/// Draws the path, the start, the goal, the bounds and the obstacles at `snapshot_times`
/// (same style as [`super::plot_path_2d`]) projected on the planes xy, xz and yz, each panel
/// with equal axis scales, and writes the SVG to `path` atomically.
pub fn plot_projections_3d(
    path: &Path,
    title: &str,
    scene: &Scene<'_, 3>,
    samples: &[Sample<3>],
    snapshot_times: &[f64],
) -> Result<(), OutputError> {
    check_samples(path, samples)?;
    check_point(path, "the goal", &scene.goal)?;
    let times = checked_times(path, snapshot_times)?;
    let snapshot_times = times.as_slice();
    if let Some((min, max)) = &scene.bounds {
        check_point(path, "the bounds", min)?;
        check_point(path, "the bounds", max)?;
    }
    let planes = [(0, 1), (0, 2), (1, 2)];
    render_svg(path, SIZE, |root| {
        let area = root.titled(title, ("sans-serif", 22))?;
        for (panel, axes) in area.split_evenly((1, 3)).iter().zip(planes) {
            let mut extent = Extent::empty();
            extent.include_samples(samples, axes);
            extent.include(scene.goal[axes.0], scene.goal[axes.1]);
            extent.include_obstacles(scene.obstacles, snapshot_times, axes);
            if let Some((min, max)) = &scene.bounds {
                extent.include(min[axes.0], min[axes.1]);
                extent.include(max[axes.0], max[axes.1]);
            }
            let (w, h) = plot_px(panel.dim_in_pixel());
            let mut chart = build_chart(
                panel,
                extent.framed(0.04, w, h),
                axis_name(axes.0),
                axis_name(axes.1),
            )?;
            if let Some(bounds) = &scene.bounds {
                draw_bounds(&mut chart, bounds, axes)?;
            }
            draw_obstacles(&mut chart, scene.obstacles, snapshot_times, axes)?;
            draw_path(&mut chart, samples, &scene.goal, snapshot_times, axes)?;
        }
        Ok(())
    })
}
