//! Legends drawn in their own strip beside or below a chart, so that they never cover
//! the data (used by [`super::plot`]).

use super::plot::perr;
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// Split `body` into the chart's area and a legend strip for these labels that never
/// covers the data: a column on the right for short labels, a band below the chart
/// for long ones (so that the chart keeps its width). The strip's first row is at
/// `first_row_px`.
#[allow(clippy::type_complexity)]
pub(crate) fn split_for_legend<DB: DrawingBackend>(
    body: &DrawingArea<DB, plotters::coord::Shift>,
    labels: &[&str],
) -> (
    DrawingArea<DB, plotters::coord::Shift>,
    DrawingArea<DB, plotters::coord::Shift>,
    i32,
) {
    let (w, h) = body.dim_in_pixel();
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    let column = (8 * longest + 60).max(150);
    if column <= 320 {
        let (a, b) = body.split_horizontally(w - column);
        (a, b, 60)
    } else {
        let band = 24 * labels.len() as u32 + 12;
        let (a, b) = body.split_vertically(h.saturating_sub(band));
        (a, b, 10)
    }
}

/// One row of a legend drawn in its own strip ([`draw_legend`]).
pub(crate) struct LegendEntry<'a> {
    pub label: &'a str,
    pub colour: RGBColor,
    /// Line width [px].
    pub width: u32,
    /// A dot on the line sample (a series drawn with markers).
    pub dot: bool,
    /// A broken line sample (a dashed overlay).
    pub dashed: bool,
    /// A dark edge under the sample (white or light lines on a white strip).
    pub outline: bool,
}

/// A legend in its own strip `area`, so that it never covers the data: entries in
/// `columns` columns `column_px` apart, rows 24 px apart from `(x0, first_row_px)`;
/// each a line sample in the series' colour and width, then its label.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x0, first_row_px): (i32, i32),
    (columns, column_px): (usize, i32),
    entries: &[LegendEntry],
    path: &Path,
) -> Result<()> {
    for (i, e) in entries.iter().enumerate() {
        let x = x0 + column_px * (i % columns.max(1)) as i32;
        let y = first_row_px + 24 * (i / columns.max(1)) as i32;
        let draw = |el: PathElement<(i32, i32)>| area.draw(&el).map_err(|er| perr(path, er));
        if e.outline {
            draw(PathElement::new(
                vec![(x, y), (x + 30, y)],
                BLACK.stroke_width(e.width + 2),
            ))?;
        }
        if e.dashed {
            draw(PathElement::new(
                vec![(x, y), (x + 10, y)],
                e.colour.stroke_width(e.width),
            ))?;
            draw(PathElement::new(
                vec![(x + 18, y), (x + 30, y)],
                e.colour.stroke_width(e.width),
            ))?;
        } else {
            draw(PathElement::new(
                vec![(x, y), (x + 30, y)],
                e.colour.stroke_width(e.width),
            ))?;
        }
        if e.dot {
            area.draw(&Circle::new((x + 15, y), 4, e.colour.filled()))
                .map_err(|er| perr(path, er))?;
        }
        area.draw(&Text::new(
            e.label.to_string(),
            (x + 38, y - 8),
            ("sans-serif", 15).into_font(),
        ))
        .map_err(|er| perr(path, er))?;
    }
    Ok(())
}

/// [`draw_legend`] in one column, in the strip [`split_for_legend`] made: beside the
/// chart, or below it lined up with the y axis (its label area is 90 px).
pub(crate) fn legend_beside<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    first_row_px: i32,
    entries: &[LegendEntry],
    path: &Path,
) -> Result<()> {
    let x0 = if first_row_px < 60 { 100 } else { 6 };
    draw_legend(area, (x0, first_row_px), (1, 0), entries, path)
}
