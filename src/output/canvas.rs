//! Shared drawing machinery of the SVG figures: data extents with equal aspect, rendering to an
//! in-memory SVG written atomically, and the paper's style for obstacle snapshots.
//!
//! Text is emitted as SVG `<text>` elements (plotters' SVG backend without the `ttf` feature),
//! so no system font is read or needed; the viewer renders the labels.

use std::path::Path;

use nalgebra::SVector;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::geometry::Obstacle;

use super::atomic::write_bytes_atomically;
use super::error::OutputError;
use super::outline::{projected_box, projected_outline};
use super::sample::Sample;

/// A chart on an SVG string with f64 axes.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Errors of a drawing closure (plotters' errors are boxed as they come).
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Space around a chart, px.
pub(crate) const MARGIN: u32 = 12;
/// Height of the x-axis label area, px.
pub(crate) const X_LABELS: u32 = 40;
/// Width of the y-axis label area, px.
pub(crate) const Y_LABELS: u32 = 64;
/// Points of an obstacle outline.
pub(crate) const OUTLINE_POINTS: usize = 180;

/// Renders a figure of `size` pixels into memory with `draw`, then writes it to `path`
/// atomically. Nothing is written if drawing fails.
pub(crate) fn render_svg<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), OutputError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult,
{
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let plot_error = |e: Box<dyn std::error::Error>| OutputError::Plot {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        root.fill(&WHITE).map_err(|e| plot_error(e.into()))?;
        draw(&root).map_err(plot_error)?;
        root.present().map_err(|e| plot_error(e.into()))?;
    }
    write_bytes_atomically(path, svg.as_bytes())
}

/// The axis label of coordinate `k`.
pub(crate) fn axis_name(k: usize) -> &'static str {
    ["x", "y", "z"].get(k).copied().unwrap_or("?")
}

/// A rectangle of data coordinates `[x0, x1] × [y0, y1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Extent {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Extent {
    /// The empty extent (includes nothing yet).
    pub fn empty() -> Self {
        Self {
            x0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y0: f64::INFINITY,
            y1: f64::NEG_INFINITY,
        }
    }

    /// Grows to include the point (non-finite points are ignored).
    pub fn include(&mut self, x: f64, y: f64) {
        if x.is_finite() && y.is_finite() {
            self.x0 = self.x0.min(x);
            self.x1 = self.x1.max(x);
            self.y0 = self.y0.min(y);
            self.y1 = self.y1.max(y);
        }
    }

    /// A drawable extent: padded by `frac` of its size on each side, never degenerate (a single
    /// point gets a unit square), with the aspect ratio `height_px / width_px` of the plotting
    /// area so that one unit has the same length on both axes (ellipses look like themselves).
    pub fn framed(self, frac: f64, width_px: u32, height_px: u32) -> Self {
        let mut e = if self.x0 <= self.x1 {
            self
        } else {
            Self {
                x0: -0.5,
                x1: 0.5,
                y0: -0.5,
                y1: 0.5,
            }
        };
        let (mut w, mut h) = (e.x1 - e.x0, e.y1 - e.y0);
        let unit = w.max(h).max(1e-9);
        w = w.max(unit * 1e-3);
        h = h.max(unit * 1e-3);
        let (cx, cy) = (0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1));
        w *= 1.0 + 2.0 * frac;
        h *= 1.0 + 2.0 * frac;
        let aspect = height_px.max(1) as f64 / width_px.max(1) as f64;
        if h / w < aspect {
            h = w * aspect;
        } else {
            w = h / aspect;
        }
        e = Self {
            x0: cx - 0.5 * w,
            x1: cx + 0.5 * w,
            y0: cy - 0.5 * h,
            y1: cy + 0.5 * h,
        };
        e
    }

    /// Includes the bounding box of the projection of every obstacle onto `(i, j)` at `times`.
    pub fn include_obstacles<const D: usize>(
        &mut self,
        obstacles: &[Obstacle<D>],
        times: &[f64],
        axes: (usize, usize),
    ) {
        for o in obstacles {
            for &t in times {
                let (a0, a1, b0, b1) = projected_box(&o.at(t), axes);
                self.include(a0, b0);
                self.include(a1, b1);
            }
        }
    }

    /// Includes every sample position projected onto `(i, j)`.
    pub fn include_samples<const D: usize>(
        &mut self,
        samples: &[Sample<D>],
        (i, j): (usize, usize),
    ) {
        for s in samples {
            self.include(s.position[i], s.position[j]);
        }
    }
}

/// The plotting area (px) of a chart built with [`build_chart`] on an area of `dims` px.
pub(crate) fn plot_px(dims: (u32, u32)) -> (u32, u32) {
    (
        dims.0.saturating_sub(2 * MARGIN + Y_LABELS).max(1),
        dims.1.saturating_sub(2 * MARGIN + X_LABELS).max(1),
    )
}

/// A chart with f64 axes over `extent`, labelled `x_desc` / `y_desc`, with a light mesh.
pub(crate) fn build_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    extent: Extent,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(extent.x0..extent.x1, extent.y0..extent.y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    Ok(chart)
}

/// Whether an obstacle looks the same at every time (no motion, rotation or deformation).
pub(crate) fn is_static<const D: usize>(o: &Obstacle<D>) -> bool {
    o.velocity.iter().all(|v| *v == 0.0)
        && o.angular_velocity.iter().all(|w| *w == 0.0)
        && !o.is_deforming()
}

/// `count` evenly spaced times from 0 to `t_end` (both included); `[0]` if `count < 2` or
/// `t_end` is not positive and finite.
pub fn snapshot_times(t_end: f64, count: usize) -> Vec<f64> {
    if count < 2 || !(t_end.is_finite() && t_end > 0.0) {
        return vec![0.0];
    }
    (0..count)
        .map(|k| t_end * k as f64 / (count - 1) as f64)
        .collect()
}

/// Draws the obstacles' outlines projected onto `axes` at `times`, in the paper's style (Fig. 4
/// of the paper): plain gray at the first time, dashed black in between, plain black at the
/// last; a static obstacle is drawn once, plain black.
pub(crate) fn draw_obstacles<const D: usize>(
    chart: &mut Chart<'_, '_>,
    obstacles: &[Obstacle<D>],
    times: &[f64],
    axes: (usize, usize),
) -> DrawResult {
    let gray = RGBColor(160, 160, 160);
    for o in obstacles {
        if is_static(o) || times.len() < 2 {
            let t = times.first().copied().unwrap_or(0.0);
            chart.draw_series(LineSeries::new(
                projected_outline(&o.at(t), axes, OUTLINE_POINTS),
                BLACK.stroke_width(2),
            ))?;
            continue;
        }
        let last = times.len() - 1;
        for (k, &t) in times.iter().enumerate() {
            let outline = projected_outline(&o.at(t), axes, OUTLINE_POINTS);
            if k == 0 {
                chart.draw_series(LineSeries::new(outline, gray.stroke_width(2)))?;
            } else if k == last {
                chart.draw_series(LineSeries::new(outline, BLACK.stroke_width(2)))?;
            } else {
                chart.draw_series(DashedLineSeries::new(outline, 6, 4, BLACK.stroke_width(1)))?;
            }
        }
    }
    Ok(())
}

/// Draws the box `[min, max]` projected onto `axes` (the walls of a bounded world).
pub(crate) fn draw_bounds<const D: usize>(
    chart: &mut Chart<'_, '_>,
    bounds: &(SVector<f64, D>, SVector<f64, D>),
    (i, j): (usize, usize),
) -> DrawResult {
    let (min, max) = bounds;
    let corners = vec![
        (min[i], min[j]),
        (max[i], min[j]),
        (max[i], max[j]),
        (min[i], max[j]),
        (min[i], min[j]),
    ];
    chart.draw_series(LineSeries::new(
        corners,
        RGBColor(90, 60, 30).stroke_width(3),
    ))?;
    Ok(())
}

/// Draws the agent's path (blue), the start (green dot), the agent at the snapshot times (small
/// blue dots, matching the obstacle outlines) and the goal (red cross), projected on `axes`.
pub(crate) fn draw_path<const D: usize>(
    chart: &mut Chart<'_, '_>,
    samples: &[Sample<D>],
    goal: &SVector<f64, D>,
    times: &[f64],
    (i, j): (usize, usize),
) -> DrawResult {
    let blue = RGBColor(30, 90, 200);
    chart.draw_series(LineSeries::new(
        samples.iter().map(|s| (s.position[i], s.position[j])),
        blue.stroke_width(2),
    ))?;
    for &t in times {
        if let Some(s) = nearest_sample(samples, t) {
            chart.draw_series(std::iter::once(Circle::new(
                (s.position[i], s.position[j]),
                3,
                blue.filled(),
            )))?;
        }
    }
    if let Some(s) = samples.first() {
        chart.draw_series(std::iter::once(Circle::new(
            (s.position[i], s.position[j]),
            6,
            RGBColor(20, 150, 60).filled(),
        )))?;
    }
    chart.draw_series(std::iter::once(Cross::new(
        (goal[i], goal[j]),
        7,
        RED.stroke_width(3),
    )))?;
    Ok(())
}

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
