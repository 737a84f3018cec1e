//! Text labels placed on a chart without overlapping each other.

use super::*;

/// Text labels placed on a chart without overlapping each other: a label that would overlap
/// one already placed tries a few other spots around its anchor, then is left out.
/// The labels are drawn last ([`Labels::draw`]), over every line.
#[derive(Default)]
pub(crate) struct Labels {
    placed: Vec<(i32, i32, i32, i32)>,
    pending: Vec<PendingLabel>,
}

/// A placed label: text, anchor (data), pixel offset of its top-left corner, colour.
type PendingLabel = (String, (f64, f64), (i32, i32), RGBColor);

impl Labels {
    /// The pixel box of `text` with its top-left corner at `(x, y)`.
    fn text_box(text: &str, (x, y): (i32, i32)) -> (i32, i32, i32, i32) {
        let w = (0.56 * FONT_PX * text.chars().count() as f64).ceil() as i32;
        let h = (1.1 * FONT_PX).ceil() as i32;
        (x, y, x + w, y + h)
    }

    /// Reserves the pixel box `(x0, y0, x1, y1)` (a marker, a legend) so no label covers it.
    pub fn reserve(&mut self, rect: (i32, i32, i32, i32)) {
        self.placed.push(rect);
    }

    /// Draws `text` near the data point `at` (right, above, left or below it, `gap` px away),
    /// in `color`, at the first spot that overlaps no earlier label and stays in the plot.
    /// With `above`, the spot above the anchor is tried first.
    pub fn place(
        &mut self,
        chart: &mut Chart<'_, '_>,
        text: &str,
        at: (f64, f64),
        gap: i32,
        color: RGBColor,
        above: bool,
    ) -> DrawResult {
        let (px, py) = chart.backend_coord(&at);
        let (_, _, w, h) = Self::text_box(text, (0, 0));
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (ax0, ax1, ay0, ay1) = (xr.start, xr.end, yr.start, yr.end);
        let mut spots = [
            (px + gap, py - h / 2),
            (px - w / 2, py - gap - h),
            (px - gap - w, py - h / 2),
            (px - w / 2, py + gap),
            (px + gap, py - gap - h),
            (px + gap, py + gap),
        ];
        if above {
            spots.swap(0, 1);
        }
        for spot in spots {
            let b = Self::text_box(text, spot);
            let fits = b.0 >= ax0 && b.2 <= ax1 && b.1 >= ay0 && b.3 <= ay1;
            let free = self
                .placed
                .iter()
                .all(|p| b.2 <= p.0 || p.2 <= b.0 || b.3 <= p.1 || p.3 <= b.1);
            if fits && free {
                self.placed.push(b);
                self.pending
                    .push((text.to_string(), at, (spot.0 - px, spot.1 - py), color));
                return Ok(());
            }
        }
        Ok(())
    }

    /// Draws the placed labels, each on a translucent white patch so that it reads over lines.
    pub fn draw(&self, chart: &mut Chart<'_, '_>) -> DrawResult {
        for (text, at, offset, color) in &self.pending {
            let (x0, y0, x1, y1) = Self::text_box(text, *offset);
            let style = TextStyle::from(("sans-serif", FONT).into_font()).color(color);
            chart.draw_series(std::iter::once(
                EmptyElement::at(*at)
                    + Rectangle::new([(x0 - 1, y0), (x1 + 1, y1)], WHITE.mix(0.75).filled())
                    + Text::new(text.clone(), *offset, style),
            ))?;
        }
        Ok(())
    }
}
