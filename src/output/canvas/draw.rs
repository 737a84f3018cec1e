//! Drawing a scene onto a chart: obstacles at their snapshot times, the bounds, the path
//! and its marks (contacts, undecided intervals).

use super::clip::polygon_area;
use super::*;

/// The most moving obstacles whose outlines are labelled with their times.
const MAX_TIME_LABELLED: usize = 8;

/// Draws the obstacles' outlines projected onto `axes` at `times`, clipped to `frame` (the
/// domain in a bounded world, so that the walls made from the bounds show only where they
/// meet it): plain
/// gray at the first time, dashed black in between, plain black at the last, each moving
/// obstacle's outline labelled with its time (s) when there are several times and at most
/// [`MAX_TIME_LABELLED`] moving obstacles; a static obstacle is drawn once, filled
/// light gray with a black outline.
pub(crate) fn draw_obstacles<const D: usize>(
    chart: &mut Chart<'_, '_>,
    obstacles: &[Obstacle<D>],
    times: &[f64],
    axes: (usize, usize),
    frame: &Extent,
    labels: &mut Labels,
) -> DrawResult {
    let last = times.len().saturating_sub(1);
    let t0 = times.first().copied().unwrap_or(0.0);
    for o in obstacles.iter().filter(|o| is_static(o)) {
        let outline = projected_outline(&o.at(t0), axes, OUTLINE_POINTS);
        let patch = clip_polygon(&outline, frame);
        if polygon_area(&patch) > 1e-6 * (frame.x1 - frame.x0) * (frame.y1 - frame.y0) {
            chart.draw_series(std::iter::once(Polygon::new(patch, STATIC_FILL.filled())))?;
        }
        for piece in clip_polyline(&outline, frame) {
            chart.draw_series(LineSeries::new(piece, BLACK.stroke_width(2)))?;
        }
    }
    let moving = obstacles.iter().filter(|o| !is_static(o)).count();
    for o in obstacles.iter().filter(|o| !is_static(o)) {
        for (k, &t) in times.iter().enumerate() {
            let state = o.at(t);
            let outline = projected_outline(&state, axes, OUTLINE_POINTS);
            for piece in clip_polyline(&outline, frame) {
                if k == 0 && last > 0 {
                    chart.draw_series(LineSeries::new(piece, FIRST_GRAY.stroke_width(2)))?;
                } else if k == last {
                    chart.draw_series(LineSeries::new(piece, BLACK.stroke_width(2)))?;
                } else {
                    chart.draw_series(DashedLineSeries::new(piece, 7, 4, BLACK.stroke_width(1)))?;
                }
            }
            // The label goes above the outline's top point; a figure of one time says it in
            // its legend and title instead, and so does a figure of a crowd, whose labels
            // would cover the plot (the legend gives the times of the line styles).
            if last == 0 || moving > MAX_TIME_LABELLED {
                continue;
            }
            let (a0, a1, _, b1) = projected_box(&state, axes);
            let color = if k == 0 && last > 0 {
                RGBColor(110, 110, 110)
            } else {
                BLACK
            };
            labels.place(
                chart,
                &format!("{} s", format_time(t)),
                (0.5 * (a0 + a1), b1),
                6,
                color,
                true,
            )?;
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
    chart.draw_series(LineSeries::new(corners, WALL_BROWN.stroke_width(3)))?;
    Ok(())
}

/// Reserves the boxes of the start (the first sample) and the goal, projected on `axes`, so that
/// no label placed afterwards covers them.
pub(crate) fn reserve_ends<const D: usize>(
    chart: &Chart<'_, '_>,
    samples: &[Sample<D>],
    goal: &SVector<f64, D>,
    (i, j): (usize, usize),
    labels: &mut Labels,
) {
    let mut reserve = |at: (f64, f64), r: i32| {
        let (x, y) = chart.backend_coord(&at);
        labels.reserve((x - r, y - r, x + r, y + r));
    };
    if let Some(s) = samples.first() {
        reserve((s.position[i], s.position[j]), 6);
    }
    reserve((goal[i], goal[j]), 7);
}

/// Draws the agent's path (blue), the agent at the snapshot times (blue dots labelled with
/// their time, matching the obstacle outlines), the start (green dot) and the goal (red
/// cross), projected on `axes`.
pub(crate) fn draw_path<const D: usize>(
    chart: &mut Chart<'_, '_>,
    samples: &[Sample<D>],
    goal: &SVector<f64, D>,
    times: &[f64],
    (i, j): (usize, usize),
    labels: &mut Labels,
) -> DrawResult {
    chart.draw_series(LineSeries::new(
        samples.iter().map(|s| (s.position[i], s.position[j])),
        PATH_BLUE.stroke_width(2),
    ))?;
    let reserve = |chart: &Chart<'_, '_>, labels: &mut Labels, at: (f64, f64), r: i32| {
        let (x, y) = chart.backend_coord(&at);
        labels.reserve((x - r, y - r, x + r, y + r));
    };
    if let Some(s) = samples.first() {
        let at = (s.position[i], s.position[j]);
        chart.draw_series(std::iter::once(Circle::new(at, 6, START_GREEN.filled())))?;
    }
    let g = (goal[i], goal[j]);
    chart.draw_series(std::iter::once(Cross::new(g, 7, GOAL_RED.stroke_width(3))))?;
    reserve_ends(chart, samples, goal, (i, j), labels);
    let dots: Vec<_> = times
        .iter()
        .filter_map(|&t| nearest_sample(samples, t).map(|s| (t, s)))
        .collect();
    for (_, s) in &dots {
        let at = (s.position[i], s.position[j]);
        chart.draw_series(std::iter::once(Circle::new(at, 4, PATH_BLUE.filled())))?;
        reserve(chart, labels, at, 4);
    }
    for (t, s) in &dots {
        let at = (s.position[i], s.position[j]);
        labels.place(
            chart,
            &format!("{} s", format_time(*t)),
            at,
            11,
            PATH_BLUE,
            false,
        )?;
    }
    Ok(())
}

/// Draws `marks` projected on `axes`: a contact as a filled red triangle, an undecided time as
/// a hollow orange diamond (labelled by [`label_marks`]).
pub(crate) fn draw_marks<const D: usize>(
    chart: &mut Chart<'_, '_>,
    marks: &[Mark<D>],
    (i, j): (usize, usize),
) -> DrawResult {
    for m in marks {
        draw_mark(chart, (m.position[i], m.position[j]), m.kind)?;
    }
    Ok(())
}

/// Labels each of `marks` with its time where the label fits; called before the other labels
/// so that the marks' come first.
pub(crate) fn label_marks<const D: usize>(
    chart: &mut Chart<'_, '_>,
    marks: &[Mark<D>],
    (i, j): (usize, usize),
    labels: &mut Labels,
) -> DrawResult {
    for m in marks {
        let (x, y) = chart.backend_coord(&(m.position[i], m.position[j]));
        labels.reserve((x - 8, y - 8, x + 8, y + 8));
    }
    for m in marks {
        let color = match m.kind {
            MarkKind::Contact => CONTACT_RED,
            MarkKind::Undecided => UNDECIDED_ORANGE,
        };
        let text = format!("{} s", format_time(m.t));
        labels.place(
            chart,
            &text,
            (m.position[i], m.position[j]),
            11,
            color,
            false,
        )?;
    }
    Ok(())
}

/// Draws one mark of `kind` at the data point `at`.
pub(crate) fn draw_mark(chart: &mut Chart<'_, '_>, at: (f64, f64), kind: MarkKind) -> DrawResult {
    match kind {
        MarkKind::Contact => {
            chart.draw_series(std::iter::once(TriangleMarker::new(
                at,
                8,
                CONTACT_RED.filled(),
            )))?;
        }
        MarkKind::Undecided => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(at)
                    + PathElement::new(
                        vec![(0, -8), (8, 0), (0, 8), (-8, 0), (0, -8)],
                        UNDECIDED_ORANGE.stroke_width(3),
                    ),
            ))?;
        }
    }
    Ok(())
}
