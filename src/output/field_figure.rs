//! Figure (b): the vector field at one time as normalised arrows on a grid (paper, Figs. 1–2).

use std::path::Path;

use nalgebra::Vector2;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{
    BIG_FONT, Extent, FONT, FONT_PX, GOAL_RED, Labels, MARGIN, PATH_BLUE, START_GREEN, STATIC_FILL,
    Symbol, WALL_BROWN, WIDTH, X_LABELS, build_chart, check_point, check_samples, draw_bounds,
    draw_legend, draw_obstacles, draw_path, format_time, is_static, legend_columns, legend_height,
    obstacle_clip, plot_px, render_svg, scene_extent,
};
use super::error::OutputError;
use super::sample::Sample;
use super::scene::Scene;

/// Width of the colour bar's area at the right of the chart, px.
const BAR_AREA: u32 = (FONT_PX * 5.3) as u32;
/// Height of the title, px.
const TITLE: u32 = 40;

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

/// Draws `field` on a grid as arrows of equal length along `h/‖h‖`, coloured by `‖h‖` (m/s,
/// with a colour bar), skipping grid points inside an obstacle at `view.t` or outside the
/// bounds and points where the field is zero or not finite, with the obstacles at `view.t` (plain black), the bounds,
/// the goal (red cross), the path of `samples` if any and a legend; the title gets the time
/// (`"{title}, t = 1.25 s"`). A bounded world is framed to its bounds. Writes the SVG to
/// `path` atomically.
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
    let extent = checked_extent(path, scene, view, samples)?;
    let legend = legend(scene, view, samples);
    let axes = (0, 1);
    let columns = legend_columns(&legend, WIDTH);
    let legend_h = legend_height(legend.len(), columns);
    // A square chart (before framing) plus the colour bar.
    let (pw, _) = plot_px((WIDTH - BAR_AREA, WIDTH - BAR_AREA));
    let chart_h = pw + 2 * MARGIN + X_LABELS;
    let height = TITLE + chart_h + legend_h;
    let full_title = format!("{title}, t = {} s", format_time(view.t));
    render_svg(path, (WIDTH, height), |root| {
        let (top, legend_area) = root.split_vertically(TITLE + chart_h);
        let area = top.titled(&full_title, ("sans-serif", BIG_FONT))?;
        let (chart_area, bar_area) = area.split_horizontally(WIDTH - BAR_AREA);
        let (w, h) = plot_px(chart_area.dim_in_pixel());
        let pad = if view.area.is_some() { 0.0 } else { 0.04 };
        let frame = extent.framed(pad, w, h);
        let mut chart = build_chart(&chart_area, frame, "x [m]", "y [m]")?;
        let arrows = arrows(frame, scene, &field, view);
        let top_norm = arrows.iter().map(|(_, n)| *n).fold(0.0, f64::max);
        for (shaft_and_head, norm) in arrows {
            let color = colormap(norm / top_norm);
            chart.draw_series(std::iter::once(PathElement::new(
                shaft_and_head,
                color.stroke_width(2),
            )))?;
        }
        let mut labels = Labels::default();
        let clip = obstacle_clip(&frame, &scene.bounds, axes);
        draw_obstacles(
            &mut chart,
            scene.obstacles,
            &[view.t],
            axes,
            &clip,
            &mut labels,
        )?;
        if let Some(bounds) = &scene.bounds {
            draw_bounds(&mut chart, bounds, axes)?;
        }
        if samples.is_empty() {
            chart.draw_series(std::iter::once(Cross::new(
                (scene.goal[0], scene.goal[1]),
                7,
                GOAL_RED.stroke_width(3),
            )))?;
        } else {
            draw_path(&mut chart, samples, &scene.goal, &[], axes, &mut labels)?;
        }
        labels.draw(&mut chart)?;
        let (_, yr) = chart.plotting_area().get_pixel_range();
        let (y0, y1) = (yr.start, yr.end);
        draw_colour_bar(&bar_area, top_norm, (y0, y1))?;
        draw_legend(&legend_area, &legend, columns)?;
        Ok(())
    })
}

/// Checks the inputs of [`plot_field_2d`] and returns the extent to frame.
fn checked_extent(
    path: &Path,
    scene: &Scene<'_, 2>,
    view: &FieldView,
    samples: &[Sample<2>],
) -> Result<Extent, OutputError> {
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
    if let Some((min, max)) = &scene.bounds {
        check_point(path, "the bounds", min)?;
        check_point(path, "the bounds", max)?;
    }
    let axes = (0, 1);
    Ok(match &view.area {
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
            let mut e = Extent::empty();
            e.include(min[0], min[1]);
            e.include(max[0], max[1]);
            e
        }
        None => scene_extent(scene, samples, &[view.t], axes),
    })
}

/// The legend's entries of [`plot_field_2d`].
fn legend(scene: &Scene<'_, 2>, view: &FieldView, samples: &[Sample<2>]) -> Vec<(Symbol, String)> {
    let mut legend = Vec::new();
    if !samples.is_empty() {
        legend.push((Symbol::Line(PATH_BLUE, 2), "path".to_string()));
        legend.push((Symbol::Dot(START_GREEN, 6), "start".to_string()));
    }
    legend.push((Symbol::Cross(GOAL_RED), "goal".to_string()));
    if scene.obstacles.iter().any(|o| !is_static(o)) {
        legend.push((
            Symbol::Line(BLACK, 2),
            format!("obstacle at t = {} s", format_time(view.t)),
        ));
    }
    if scene.obstacles.iter().any(is_static) {
        legend.push((Symbol::Patch(STATIC_FILL), "static obstacle".to_string()));
    }
    if scene.bounds.is_some() {
        legend.push((Symbol::Line(WALL_BROWN, 3), "walls (bounds)".to_string()));
    }
    legend
}

/// The arrows of [`plot_field_2d`] on a grid covering `frame` (each with the norm of `field`),
/// skipping grid points outside the bounds, inside an obstacle at `view.t`, or where the field is
/// zero or not finite.
fn arrows<F>(
    frame: Extent,
    scene: &Scene<'_, 2>,
    field: &F,
    view: &FieldView,
) -> Vec<(Vec<(f64, f64)>, f64)>
where
    F: Fn(Vector2<f64>) -> Vector2<f64>,
{
    let states: Vec<_> = scene.obstacles.iter().map(|o| o.at(view.t)).collect();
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
            let outside = scene
                .bounds
                .is_some_and(|(min, max)| p.x < min.x || p.x > max.x || p.y < min.y || p.y > max.y);
            if outside || states.iter().any(|s| s.contains(&p)) {
                continue;
            }
            let h = field(p);
            let norm = h.norm();
            if !(norm.is_finite() && norm > 0.0) {
                continue;
            }
            arrows.push((arrow(p, h / norm, length), norm));
        }
    }
    arrows
}

/// The colour of a magnitude `s ∈ [0, 1]` (viridis from dark purple to green; the palest
/// yellow end is left out to stay visible on white).
pub fn colormap(s: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 8] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = s * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A vertical colour bar from 0 (bottom, pixel row `y1`) to `top` (row `y0`), with its ticks
/// and the quantity's name and unit above it.
fn draw_colour_bar(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    top: f64,
    (y0, y1): (i32, i32),
) -> Result<(), Box<dyn std::error::Error>> {
    let (_, oy) = area.get_base_pixel();
    let (x0, x1) = (6, 24);
    // The bar starts below its title.
    let (y0, y1) = (y0 - oy + (2.0 * FONT_PX) as i32, y1 - oy);
    let steps = 64;
    for k in 0..steps {
        let a = y1 - (y1 - y0) * k / steps;
        let b = y1 - (y1 - y0) * (k + 1) / steps;
        area.draw(&Rectangle::new(
            [(x0, b), (x1, a)],
            colormap(k as f64 / (steps - 1) as f64).filled(),
        ))?;
    }
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))?;
    let style = TextStyle::from(("sans-serif", FONT).into_font());
    for k in 0..=2 {
        let v = top * k as f64 / 2.0;
        let y = y1 - (y1 - y0) * k / 2;
        area.draw(&PathElement::new(
            vec![(x1, y), (x1 + 5, y)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(
            format_magnitude(v),
            (x1 + 8, y),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    area.draw(&Text::new(
        "‖h‖ [m/s]".to_string(),
        (0, y0 - (0.5 * FONT_PX) as i32),
        style.pos(Pos::new(HPos::Left, VPos::Bottom)),
    ))?;
    Ok(())
}

/// A magnitude for the colour bar: 3 significant digits.
fn format_magnitude(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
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
