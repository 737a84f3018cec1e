//! Shared drawing machinery of the SVG figures: data extents with equal aspect, rendering to an
//! in-memory SVG written atomically, and the paper's style for obstacle snapshots. By concern:
//!
//! - this module: the style (sizes, fonts, colours), extents, charts and rendering;
//! - `clip`: clipping polylines and polygons to the frame;
//! - `labels`: text labels placed without overlaps;
//! - `draw`: obstacles, bounds, the path and its marks;
//! - `legend`: legends;
//! - `checks`: checks of the inputs.
//!
//! Text is emitted as SVG `<text>` elements (plotters' SVG backend without the `ttf` feature),
//! so no system font is read or needed; the viewer renders the labels.

use std::path::Path;

use nalgebra::SVector;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::geometry::Obstacle;

mod checks;
mod clip;
mod draw;
mod labels;
mod legend;

pub(crate) use checks::{check_point, check_samples, checked_times, nearest_sample};
pub(crate) use clip::{clip_polygon, clip_polyline, obstacle_clip};
pub(crate) use draw::{
    draw_bounds, draw_mark, draw_marks, draw_obstacles, draw_path, label_marks, reserve_ends,
};
pub(crate) use labels::Labels;
pub(crate) use legend::{Symbol, draw_legend, legend_columns, legend_height, scene_legend};

use super::atomic::write_bytes_atomically;
use super::error::OutputError;
use super::marks::{Mark, MarkKind};
use super::outline::{projected_box, projected_outline};
use super::sample::Sample;
use super::scene::Scene;

/// A chart on an SVG string with f64 axes.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Errors of a drawing closure (plotters' errors are boxed as they come).
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Width of every figure, px. Figures are meant to be printed one journal column wide
/// ([`COLUMN_CM`]); the fonts are sized for that scale.
pub(crate) const WIDTH: u32 = 600;
/// The width of a journal column, cm.
pub(crate) const COLUMN_CM: f64 = 8.5;
/// The smallest font of a figure printed [`COLUMN_CM`] wide, pt (journals ask for ≥ 8 pt).
pub(crate) const MIN_PT: f64 = 8.2;
/// plotters' SVG backend writes `font-size = size / 1.24`.
const PLOTTERS_FONT_RATIO: f64 = 1.24;
/// The SVG font size (px) of the smallest text: [`MIN_PT`] at [`COLUMN_CM`] for [`WIDTH`] px.
pub(crate) const FONT_PX: f64 = MIN_PT / 72.0 * 2.54 / COLUMN_CM * WIDTH as f64;
/// The plotters font size of tick labels, legends and annotations.
pub(crate) const FONT: f64 = FONT_PX * PLOTTERS_FONT_RATIO;
/// The plotters font size of titles and axis descriptions.
pub(crate) const BIG_FONT: f64 = FONT * 1.1;
/// Space around a chart, px.
pub(crate) const MARGIN: u32 = 10;
/// Height of the x-axis label area, px (tick labels and the axis description).
pub(crate) const X_LABELS: u32 = (FONT_PX * 2.9) as u32;
/// Width of the y-axis label area, px.
pub(crate) const Y_LABELS: u32 = (FONT_PX * 4.3) as u32;
/// Points of an obstacle outline.
pub(crate) const OUTLINE_POINTS: usize = 180;

/// The agent's path.
pub(crate) const PATH_BLUE: RGBColor = RGBColor(30, 90, 200);
/// The start.
pub(crate) const START_GREEN: RGBColor = RGBColor(20, 150, 60);
/// The goal.
pub(crate) const GOAL_RED: RGBColor = RGBColor(220, 30, 30);
/// Obstacles at the first snapshot time.
pub(crate) const FIRST_GRAY: RGBColor = RGBColor(150, 150, 150);
/// The walls of a bounded world.
pub(crate) const WALL_BROWN: RGBColor = RGBColor(120, 80, 40);
/// Static obstacles are filled with this.
pub(crate) const STATIC_FILL: RGBColor = RGBColor(215, 215, 215);
/// Contact marks.
pub(crate) const CONTACT_RED: RGBColor = RGBColor(200, 0, 0);
/// Undecided marks.
pub(crate) const UNDECIDED_ORANGE: RGBColor = RGBColor(230, 140, 0);

/// A time in seconds for labels: at most 3 decimals, trailing zeros dropped (`1.25`, `5`).
pub fn format_time(t: f64) -> String {
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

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

/// The frame of a scene figure on `axes`: the bounds (and the path, in case it leaves them)
/// when the world has bounds, else the path, the start, the goal and the obstacles at `times`.
/// The walls made from the bounds are far larger than the domain; they are clipped to it.
pub(crate) fn scene_extent<const D: usize>(
    scene: &Scene<'_, D>,
    samples: &[Sample<D>],
    times: &[f64],
    axes: (usize, usize),
) -> Extent {
    let mut extent = Extent::empty();
    extent.include_samples(samples, axes);
    extent.include(scene.goal[axes.0], scene.goal[axes.1]);
    match &scene.bounds {
        Some((min, max)) => {
            extent.include(min[axes.0], min[axes.1]);
            extent.include(max[axes.0], max[axes.1]);
        }
        None => extent.include_obstacles(scene.obstacles, times, axes),
    }
    extent
}

/// The frame of `extent` on a plotting area of `w × h` px ([`Extent::framed`] with a 4% pad),
/// with room at the top for a line of labels when some obstacle moves (its snapshots are
/// labelled above their outlines).
pub(crate) fn frame_with_labels<const D: usize>(
    extent: Extent,
    obstacles: &[Obstacle<D>],
    (w, h): (u32, u32),
) -> Extent {
    let frame = extent.framed(0.04, w, h);
    if obstacles.iter().all(is_static) {
        return frame;
    }
    let per_px = (frame.y1 - frame.y0) / h.max(1) as f64;
    let mut room = extent;
    room.include(extent.x0, extent.y1 + 1.4 * FONT_PX * per_px);
    room.framed(0.04, w, h)
}

/// A chart with f64 axes over `extent`, labelled `x_desc` / `y_desc`, with a light mesh and
/// fonts of [`FONT`].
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
    // As many ticks as fit with room for labels of about 4 characters, at most 5.
    let (pw, ph) = plot_px(area.dim_in_pixel());
    let fit = |px: u32| ((px as f64 / (3.2 * FONT_PX)) as usize).clamp(3, 5);
    let tick = |v: &f64| format_time(*v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(fit(pw))
        .y_labels(fit(ph))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .max_light_lines(1)
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", FONT))
        .axis_desc_style(("sans-serif", BIG_FONT))
        .draw()?;
    Ok(chart)
}

/// Whether an obstacle looks the same at every time (no motion, rotation or deformation).
pub(crate) fn is_static<const D: usize>(o: &Obstacle<D>) -> bool {
    o.is_static()
}

/// About `count` snapshot times from 0 to `t_end`, at round values for legible labels: the
/// multiples of the step among 1, 2, 2.5 and 5 × 10ⁿ nearest (in ratio) to
/// `t_end / (count − 1)` that stay at least half a step before `t_end`, then `t_end` itself.
/// `[0]` if `count < 2` or `t_end` is not positive and finite.
pub fn snapshot_times(t_end: f64, count: usize) -> Vec<f64> {
    if count < 2 || !(t_end.is_finite() && t_end > 0.0) {
        return vec![0.0];
    }
    let raw = t_end / (count - 1) as f64;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .min_by(|a, b| (a / raw).ln().abs().total_cmp(&(b / raw).ln().abs()))
        .unwrap_or(raw);
    let mut times: Vec<f64> = (0..)
        .map(|k| k as f64 * step)
        .take_while(|&t| t <= t_end - 0.5 * step)
        .collect();
    times.push(t_end);
    times
}
