//! Legends: entries (a symbol and a text) laid out in columns under a chart.

use super::*;

/// The symbol of a legend entry.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Symbol {
    /// A plain line of a colour and width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor, u32),
    /// A filled dot of a radius.
    Dot(RGBColor, i32),
    /// A cross.
    Cross(RGBColor),
    /// A filled patch with a black outline.
    Patch(RGBColor),
    /// A mark.
    Mark(MarkKind),
}

/// The number of columns (2 or 1) in which every entry of a legend `width` px wide fits.
pub(crate) fn legend_columns(entries: &[(Symbol, String)], width: u32) -> usize {
    let col_w = (width as f64 - 2.0 * MARGIN as f64) / 2.0;
    let fits = entries
        .iter()
        .all(|(_, text)| 42.0 + 0.52 * FONT_PX * text.chars().count() as f64 <= col_w);
    if fits { 2 } else { 1 }
}

/// The height of a legend of `entries` laid out in `columns` columns, px.
pub(crate) fn legend_height(entries: usize, columns: usize) -> u32 {
    let rows = entries.div_ceil(columns.max(1));
    (rows as f64 * 1.45 * FONT_PX + 0.8 * FONT_PX).ceil() as u32
}

/// Draws a legend of `(symbol, text)` entries in `columns` columns on `area` (pixel
/// coordinates), row by row.
pub(crate) fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[(Symbol, String)],
    columns: usize,
) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let columns = columns.max(1);
    let col_w = (w as i32 - 2 * MARGIN as i32) / columns as i32;
    let row_h = (1.45 * FONT_PX) as i32;
    let style = TextStyle::from(("sans-serif", FONT).into_font());
    for (k, (symbol, text)) in entries.iter().enumerate() {
        let x = MARGIN as i32 + (k % columns) as i32 * col_w;
        let y = (0.4 * FONT_PX) as i32 + (k / columns) as i32 * row_h + row_h / 2;
        let (a, b) = (x, x + 34);
        let mid = (x + 17, y);
        match *symbol {
            Symbol::Line(c, width) => area.draw(&PathElement::new(
                vec![(a, y), (b, y)],
                c.stroke_width(width),
            ))?,
            Symbol::Dashed(c, width) => area.draw(&DashedPathElement::new(
                vec![(a, y), (b, y)],
                7,
                4,
                c.stroke_width(width),
            ))?,
            Symbol::Dot(c, r) => area.draw(&Circle::new(mid, r, c.filled()))?,
            Symbol::Cross(c) => area.draw(&Cross::new(mid, 7, c.stroke_width(3)))?,
            Symbol::Patch(c) => {
                area.draw(&Rectangle::new(
                    [(a + 4, y - 8), (b - 4, y + 8)],
                    c.filled(),
                ))?;
                area.draw(&Rectangle::new(
                    [(a + 4, y - 8), (b - 4, y + 8)],
                    BLACK.stroke_width(2),
                ))?;
            }
            Symbol::Mark(MarkKind::Contact) => {
                area.draw(&TriangleMarker::new(mid, 8, CONTACT_RED.filled()))?
            }
            Symbol::Mark(MarkKind::Undecided) => area.draw(&PathElement::new(
                vec![
                    (mid.0, y - 8),
                    (mid.0 + 8, y),
                    (mid.0, y + 8),
                    (mid.0 - 8, y),
                    (mid.0, y - 8),
                ],
                UNDECIDED_ORANGE.stroke_width(3),
            ))?,
        }
        area.draw(&Text::new(
            text.clone(),
            (b + 8, y),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// The legend entries of a scene figure: path, start, goal, agent/obstacles at the snapshot
/// times, static obstacles, walls, contacts and undecided times (with their counts).
pub(crate) fn scene_legend<const D: usize>(
    scene: &Scene<'_, D>,
    times: &[f64],
    marks: &[Mark<D>],
) -> Vec<(Symbol, String)> {
    let mut entries = vec![
        (Symbol::Line(PATH_BLUE, 2), "path".to_string()),
        (Symbol::Dot(START_GREEN, 6), "start".to_string()),
        (Symbol::Cross(GOAL_RED), "goal".to_string()),
        (Symbol::Dot(PATH_BLUE, 4), "agent at t (s)".to_string()),
    ];
    if scene.obstacles.iter().any(|o| !is_static(o)) {
        let list = |ts: &[f64]| {
            ts.iter()
                .map(|&t| format_time(t))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if times.len() > 1 {
            let last = times.len() - 1;
            entries.push((
                Symbol::Line(FIRST_GRAY, 2),
                format!("obstacle at t = {} s", list(&times[..1])),
            ));
            if last > 1 {
                entries.push((
                    Symbol::Dashed(BLACK, 1),
                    format!("at t = {} s", list(&times[1..last])),
                ));
            }
            entries.push((
                Symbol::Line(BLACK, 2),
                format!("obstacle at t = {} s", list(&times[last..])),
            ));
        } else {
            entries.push((
                Symbol::Line(BLACK, 2),
                format!("obstacle at t = {} s", list(times)),
            ));
        }
    }
    if scene.obstacles.iter().any(is_static) {
        entries.push((Symbol::Patch(STATIC_FILL), "static obstacle".to_string()));
    }
    if scene.bounds.is_some() {
        entries.push((Symbol::Line(WALL_BROWN, 3), "walls (bounds)".to_string()));
    }
    for (kind, name) in [
        (MarkKind::Contact, "contact"),
        (MarkKind::Undecided, "undecided"),
    ] {
        let n = marks.iter().filter(|m| m.kind == kind).count();
        entries.push((Symbol::Mark(kind), format!("{name} ({n})")));
    }
    entries
}
