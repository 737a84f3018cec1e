//! Clipping of outlines to a chart's frame: polylines (Liang–Barsky) and polygons
//! (Sutherland–Hodgman), and the frame obstacles are clipped to.

use super::*;

/// The part of the polyline `points` inside `frame`, as pieces (Liang–Barsky on each segment).
pub(crate) fn clip_polyline(points: &[(f64, f64)], frame: &Extent) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let (mut a, mut b) = (0.0f64, 1.0f64);
        let mut inside = true;
        for (p, q) in [
            (-dx, x0 - frame.x0),
            (dx, frame.x1 - x0),
            (-dy, y0 - frame.y0),
            (dy, frame.y1 - y0),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    inside = false;
                }
            } else if p < 0.0 {
                a = a.max(q / p);
            } else {
                b = b.min(q / p);
            }
        }
        if !inside || a > b {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        // Exact end points when the segment is not cut, so that pieces join.
        let start = if a == 0.0 {
            (x0, y0)
        } else {
            (x0 + a * dx, y0 + a * dy)
        };
        let end = if b == 1.0 {
            (x1, y1)
        } else {
            (x0 + b * dx, y0 + b * dy)
        };
        if current.last() != Some(&start) {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current = vec![start];
        }
        current.push(end);
        if b < 1.0 {
            pieces.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// The part of the polygon `points` inside `frame` (Sutherland–Hodgman against each side).
pub(crate) fn clip_polygon(points: &[(f64, f64)], frame: &Extent) -> Vec<(f64, f64)> {
    let mut poly: Vec<(f64, f64)> = points.to_vec();
    // Each side as (inside test, intersection of a segment with the side line).
    let sides: [(usize, f64, bool); 4] = [
        (0, frame.x0, true),
        (0, frame.x1, false),
        (1, frame.y0, true),
        (1, frame.y1, false),
    ];
    for (axis, edge, lower) in sides {
        let coord = |p: &(f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let inside = |p: &(f64, f64)| {
            if lower {
                coord(p) >= edge
            } else {
                coord(p) <= edge
            }
        };
        let cut = |a: &(f64, f64), b: &(f64, f64)| {
            let s = (edge - coord(a)) / (coord(b) - coord(a));
            (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1))
        };
        let mut out = Vec::with_capacity(poly.len());
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            match (inside(&a), inside(&b)) {
                (true, true) => out.push(b),
                (true, false) => out.push(cut(&a, &b)),
                (false, true) => {
                    out.push(cut(&a, &b));
                    out.push(b);
                }
                (false, false) => {}
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly
}

/// The area of a polygon (shoelace formula), ≥ 0.
pub(super) fn polygon_area(points: &[(f64, f64)]) -> f64 {
    let n = points.len();
    let twice: f64 = (0..n)
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    0.5 * twice.abs()
}

/// The extent obstacles are clipped to: `frame`, intersected with the bounds on `axes` if any.
pub(crate) fn obstacle_clip<const D: usize>(
    frame: &Extent,
    bounds: &Option<(SVector<f64, D>, SVector<f64, D>)>,
    (i, j): (usize, usize),
) -> Extent {
    match bounds {
        Some((min, max)) => Extent {
            x0: frame.x0.max(min[i]),
            x1: frame.x1.min(max[i]),
            y0: frame.y0.max(min[j]),
            y1: frame.y1.min(max[j]),
        },
        None => *frame,
    }
}
