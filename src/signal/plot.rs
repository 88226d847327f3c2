//! PNG plots with plotters: line plots (min/max envelope for long series) and
//! spectrograms with overlaid lines (mesh harmonics, natural frequencies).

use super::legend::{draw_legend, legend_beside, split_for_legend, LegendEntry};
use super::stft::Spectrogram;
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

pub(super) fn perr(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// A tick label: as few digits as show the value (`2000`, `0.25`, `1.5e-4`), never
/// `2000.0` or `0.00046`; very large or small magnitudes in exponent form.
pub fn tick_label(v: &f64) -> String {
    let v = *v;
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        // mantissa to 3 significant digits, trailing zeros dropped
        let s = format!("{v:.2e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    // up to 4 significant digits, trailing zeros (and a bare point) dropped
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Reduce a long series to at most `2 * bins` points keeping each bin's min and max.
pub fn envelope(x: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64)> {
    if x.len() <= 2 * bins {
        return x.iter().copied().zip(y.iter().copied()).collect();
    }
    let per = x.len().div_ceil(bins);
    let mut out = Vec::with_capacity(2 * bins);
    for c in x.chunks(per).zip(y.chunks(per)) {
        let (xs, ys) = c;
        let (mut imin, mut imax) = (0, 0);
        for i in 0..ys.len() {
            if ys[i] < ys[imin] {
                imin = i;
            }
            if ys[i] > ys[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((xs[a], ys[a]));
        out.push((xs[b], ys[b]));
    }
    out
}

/// A named series.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// x values.
    pub x: &'a [f64],
    /// y values.
    pub y: &'a [f64],
}

/// Line plot of one or more series.
pub fn line_plot(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<()> {
    line_plot_within(path, title, xlabel, ylabel, series, None)
}

/// [`line_plot`] with the y axis fixed to `y_range` (`None`: the data's range);
/// values outside are drawn at the axis' edge, so that a run that diverges late
/// keeps its readable part readable. Say so in the title.
pub fn line_plot_within(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    y_range: Option<(f64, f64)>,
) -> Result<()> {
    let root = BitMapBackend::new(path, (1200, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| perr(path, e))?;
    // the title over the whole width, then the chart and (several series) their
    // legend in a strip right of it
    let body = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| perr(path, e))?;
    let labels: Vec<&str> = series.iter().map(|s| s.label).collect();
    let (plot_area, legend_area) = if series.len() > 1 {
        let (a, b, row) = split_for_legend(&body, &labels);
        (a, Some((b, row)))
    } else {
        (body.clone(), None)
    };
    let mut pts: Vec<Vec<(f64, f64)>> = series.iter().map(|s| envelope(s.x, s.y, 2000)).collect();
    if let Some((lo, hi)) = y_range.filter(|r| r.1 > r.0) {
        for p in pts.iter_mut().flatten() {
            p.1 = p.1.clamp(lo, hi);
        }
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in pts.iter().flatten() {
        if p.0.is_finite() && p.1.is_finite() {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
    }
    if !(x1 > x0) {
        x1 = x0 + 1.0;
    }
    if !(y1 > y0) {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(12)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| perr(path, e))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(|e| perr(path, e))?;
    let colors = [BLUE, RED, GREEN, MAGENTA, BLACK, CYAN];
    let mut entries = Vec::new();
    for (i, (s, p)) in series.iter().zip(pts).enumerate() {
        let c = colors[i % colors.len()];
        chart
            .draw_series(LineSeries::new(p, c.stroke_width(1)))
            .map_err(|e| perr(path, e))?;
        entries.push(LegendEntry {
            label: s.label,
            colour: c,
            width: 2,
            dot: false,
            dashed: false,
            outline: false,
        });
    }
    if let Some((area, row)) = &legend_area {
        legend_beside(area, *row, &entries, path)?;
    }
    root.present().map_err(|e| perr(path, e))?;
    Ok(())
}

/// A line over a spectrogram: frequency [Hz] as a function of time [s].
pub struct Overlay {
    /// Label.
    pub label: String,
    /// Points (t [s], f [Hz]).
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`OVERLAY_COLOURS`] (0-3 the mesh harmonics, 4 white).
    pub color: usize,
    /// Dashed (an aliased line, a limit such as the Nyquist frequency).
    pub dashed: bool,
}

/// Overlay colours over the viridis spectrogram: red, orange, magenta, cyan (the
/// 1st-4th mesh harmonics), white (natural frequencies), light grey (limits).
pub const OVERLAY_COLOURS: [RGBColor; 6] = [
    RGBColor(230, 30, 30),
    RGBColor(255, 150, 0),
    RGBColor(240, 60, 220),
    RGBColor(0, 230, 255),
    RGBColor(255, 255, 255),
    RGBColor(200, 200, 200),
];

/// Line colours of the harmonics (orders) of a Campbell diagram, distinct from its
/// blue/red/green mode sets: orange, purple, teal, brown, olive, grey.
const ORDER_COLOURS: [RGBColor; 6] = [
    RGBColor(230, 120, 0),
    RGBColor(130, 50, 170),
    RGBColor(0, 140, 140),
    RGBColor(140, 90, 40),
    RGBColor(120, 130, 0),
    RGBColor(110, 110, 110),
];

/// Spectrogram in dB (re max) up to `fmax_hz`, with overlays. `time_to_x` maps frame
/// times to the x axis (for example speed in rpm).
pub fn spectrogram_plot(
    path: &Path,
    title: &str,
    spec: &Spectrogram,
    fmax_hz: f64,
    xlabel: &str,
    time_to_x: &dyn Fn(f64) -> f64,
    overlays: &[Overlay],
) -> Result<()> {
    // the legend in a band below the spectrogram, four entries a row, so that it
    // covers no data (the right-hand strip holds the dB colour bar)
    let labelled: Vec<&Overlay> = overlays.iter().filter(|o| !o.label.is_empty()).collect();
    let legend_rows = labelled.len().div_ceil(4) as u32;
    let band = if legend_rows > 0 {
        24 * legend_rows + 16
    } else {
        0
    };
    let full = BitMapBackend::new(path, (1200, 700 + band)).into_drawing_area();
    full.fill(&WHITE).map_err(|e| perr(path, e))?;
    let (root, legend) = full.split_vertically(700);
    if spec.times_s.is_empty() {
        return Err(perr(path, "signal shorter than one STFT window"));
    }
    let nb = spec
        .freqs_hz
        .iter()
        .take_while(|&&f| f <= fmax_hz)
        .count()
        .max(2);
    let amax = spec
        .amplitude
        .iter()
        .flat_map(|r| r[..nb].iter())
        .fold(0.0f64, |a, &b| a.max(b))
        .max(1e-300);
    let x0 = time_to_x(spec.times_s[0]);
    let x1 = time_to_x(*spec.times_s.last().unwrap()).max(x0 + 1e-9);
    let db_floor = -80.0;
    // the colour scale on the right: dB re the largest amplitude shown
    let (area, scale) = root.split_horizontally(1090);
    {
        let mut bar = ChartBuilder::on(&scale)
            .margin_top(46)
            .margin_bottom(57)
            .margin_right(8)
            .y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, db_floor..0.0)
            .map_err(|e| perr(path, e))?;
        bar.configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .disable_y_mesh()
            .y_desc("dB re max")
            .y_labels(9)
            .y_label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .y_label_formatter(&tick_label)
            .draw()
            .map_err(|e| perr(path, e))?;
        let steps = 160;
        bar.draw_series((0..steps).map(|i| {
            let a = db_floor * (1.0 - i as f64 / steps as f64);
            let b = db_floor * (1.0 - (i + 1) as f64 / steps as f64);
            let c = ViridisRGB::get_color(1.0 - 0.5 * (a + b) / db_floor);
            Rectangle::new([(0.0, a), (1.0, b)], c.filled())
        }))
        .map_err(|e| perr(path, e))?;
    }
    let mut chart = ChartBuilder::on(&area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, 0.0..spec.freqs_hz[nb - 1])
        .map_err(|e| perr(path, e))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("frequency [Hz]")
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .disable_mesh()
        .draw()
        .map_err(|e| perr(path, e))?;
    let nf = spec.times_s.len();
    let df = spec.freqs_hz[1] - spec.freqs_hz[0];
    let mut rects = Vec::with_capacity(nf * nb);
    for (fi, t) in spec.times_s.iter().enumerate() {
        let xa = time_to_x(*t);
        let xb = if fi + 1 < nf {
            time_to_x(spec.times_s[fi + 1])
        } else {
            x1
        };
        for k in 0..nb {
            let db = (20.0 * (spec.amplitude[fi][k] / amax).max(1e-12).log10()).max(db_floor);
            let v = 1.0 - db / db_floor; // 0..1
            let c = ViridisRGB::get_color(v);
            rects.push(Rectangle::new(
                [
                    (xa, spec.freqs_hz[k] - 0.5 * df),
                    (xb, spec.freqs_hz[k] + 0.5 * df),
                ],
                c.filled(),
            ));
        }
    }
    chart.draw_series(rects).map_err(|e| perr(path, e))?;
    for o in overlays {
        let c = OVERLAY_COLOURS[o.color % OVERLAY_COLOURS.len()];
        let pts: Vec<(f64, f64)> = o
            .points
            .iter()
            .filter(|p| p.1 <= spec.freqs_hz[nb - 1])
            .map(|&(t, f)| (time_to_x(t), f))
            .collect();
        if pts.len() < 2 {
            continue;
        }
        // the harmonics (colours 0-3) bold, natural frequencies and limits thin
        let width = if o.color % OVERLAY_COLOURS.len() < 4 {
            2
        } else {
            1
        };
        if o.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 6, c.stroke_width(width)))
                .map_err(|e| perr(path, e))?;
        } else {
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(width)))
                .map_err(|e| perr(path, e))?;
        }
    }
    // the legend band, four entries a row (white and light-grey lines get a dark edge)
    let entries: Vec<LegendEntry> = labelled
        .iter()
        .map(|o| LegendEntry {
            label: &o.label,
            colour: OVERLAY_COLOURS[o.color % OVERLAY_COLOURS.len()],
            width: 2,
            dot: false,
            dashed: o.dashed,
            outline: o.color % OVERLAY_COLOURS.len() >= 4,
        })
        .collect();
    draw_legend(&legend, (92, 14), (4, 270), &entries, path)?;
    full.present().map_err(|e| perr(path, e))?;
    Ok(())
}

/// A set of natural frequencies drawn as horizontal lines in a Campbell diagram.
pub struct NaturalSet<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Frequencies [Hz].
    pub freqs_hz: &'a [f64],
    /// Colour index (0 blue, 1 red, 2 green).
    pub color: usize,
}

/// Campbell-style diagram of a run-up: excitation orders `f = slope * rpm` (one
/// line per harmonic, `(label, Hz per rpm)`, each its own colour) against natural
/// frequencies (horizontal lines); every crossing inside the speed range is circled
/// and, where the label overlaps no other, labelled `<harmonic>x <rpm>` in its
/// harmonic's colour.
pub fn campbell_plot(
    path: &Path,
    title: &str,
    rpm_range: (f64, f64),
    fmax_hz: f64,
    harmonics: &[(String, f64)],
    naturals: &[NaturalSet],
) -> Result<()> {
    let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| perr(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(rpm_range.0..rpm_range.1, 0.0..fmax_hz)
        .map_err(|e| perr(path, e))?;
    chart
        .configure_mesh()
        .x_desc("pinion speed [rpm]")
        .y_desc("frequency [Hz]")
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(|e| perr(path, e))?;
    let cols = [BLUE, RED, GREEN];
    // crossing labels placed so far (pixel boxes) and the plot's right edge
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    let plot_right = chart.backend_coord(&(rpm_range.1, 0.0)).0;
    for (k, (label, slope)) in harmonics.iter().enumerate() {
        let c = ORDER_COLOURS[k % ORDER_COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                vec![
                    (rpm_range.0, slope * rpm_range.0),
                    (rpm_range.1, slope * rpm_range.1),
                ],
                c.stroke_width(2),
            ))
            .map_err(|e| perr(path, e))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    for ns in naturals {
        let c = cols[ns.color % 3];
        let mut first = true;
        for &f in ns.freqs_hz.iter().filter(|&&f| f > 1.0 && f < fmax_hz) {
            let s = chart
                .draw_series(LineSeries::new(
                    vec![(rpm_range.0, f), (rpm_range.1, f)],
                    c.mix(0.6).stroke_width(1),
                ))
                .map_err(|e| perr(path, e))?;
            if first {
                s.label(ns.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
                first = false;
            }
            // every crossing circled and labelled with its order and speed, in the
            // order's colour
            let pts: Vec<(usize, f64)> = harmonics
                .iter()
                .enumerate()
                .map(|(k, (_, slope))| (k, f / slope))
                .filter(|&(_, r)| r >= rpm_range.0 && r <= rpm_range.1)
                .collect();
            for (k, r) in pts {
                let order = ORDER_COLOURS[k % ORDER_COLOURS.len()];
                let tag = format!("{}x {}", k + 1, tick_label(&r.round()));
                // a label only where it overlaps no earlier one (pixel boxes; the
                // circle alone marks the rest, and report.txt lists them all)
                let (px, py) = chart.backend_coord(&(r, f));
                let (w, h) = (8 * tag.len() as i32, 14);
                let bx = (px + 6, py - 16, px + 6 + w, py - 16 + h);
                let free = bx.2 < plot_right
                    && !placed.iter().any(|b: &(i32, i32, i32, i32)| {
                        bx.0 < b.2 && b.0 < bx.2 && bx.1 < b.3 && b.1 < bx.3
                    });
                let circle = EmptyElement::at((r, f)) + Circle::new((0, 0), 5, c.stroke_width(2));
                if free {
                    placed.push(bx);
                    chart
                        .draw_series(std::iter::once(
                            circle
                                + Text::new(
                                    tag,
                                    (6, -16),
                                    ("sans-serif", 12).into_font().color(&order),
                                ),
                        ))
                        .map_err(|e| perr(path, e))?;
                } else {
                    chart
                        .draw_series(std::iter::once(circle))
                        .map_err(|e| perr(path, e))?;
                }
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| perr(path, e))?;
    root.present().map_err(|e| perr(path, e))?;
    Ok(())
}

/// Line plot of point series `(x, y)` (no envelope), for binned quantities.
pub fn points_plot(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<()> {
    let xs: Vec<Vec<f64>> = series
        .iter()
        .map(|s| s.1.iter().map(|p| p.0).collect())
        .collect();
    let ys: Vec<Vec<f64>> = series
        .iter()
        .map(|s| s.1.iter().map(|p| p.1).collect())
        .collect();
    let ser: Vec<Series> = series
        .iter()
        .enumerate()
        .map(|(i, s)| Series {
            label: s.0,
            x: &xs[i],
            y: &ys[i],
        })
        .collect();
    line_plot(path, title, xlabel, ylabel, &ser)
}

/// Point series `(x, y)` on a logarithmic y axis (errors that span decades),
/// series in pairs sharing a colour: even index solid line, odd index line with
/// circles (e.g. two variants of one case). Non-positive `y` are skipped.
pub fn log_points_plot(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<()> {
    let root = BitMapBackend::new(path, (1200, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| perr(path, e))?;
    let body = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| perr(path, e))?;
    let labels: Vec<&str> = series.iter().map(|s| s.0).collect();
    // several series: their legend in a strip beside or below the chart
    let (plot_area, legend_area) = if series.len() > 1 {
        let (a, b, row) = split_for_legend(&body, &labels);
        (a, Some((b, row)))
    } else {
        (body.clone(), None)
    };
    let ok = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite() && p.1 > 0.0;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in series.iter().flat_map(|s| s.1.iter()).filter(ok) {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if !(x1 > x0) {
        x0 = 0.0;
        x1 = 1.0;
    }
    if !(y1 > y0) {
        y0 = 1e-3;
        y1 = 1.0;
    }
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(12)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, ((y0 / 1.5)..(y1 * 1.5)).log_scale())
        .map_err(|e| perr(path, e))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(|e| perr(path, e))?;
    let colors = [BLUE, RED, GREEN, MAGENTA, BLACK, CYAN];
    let mut entries = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let c = colors[(i / 2) % colors.len()];
        let pts: Vec<(f64, f64)> = s.1.iter().filter(ok).copied().collect();
        let width = if i % 2 == 0 { 1 } else { 2 };
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(width)))
            .map_err(|e| perr(path, e))?;
        entries.push(LegendEntry {
            label: s.0,
            colour: c,
            width,
            dot: i % 2 == 1,
            dashed: false,
            outline: false,
        });
        if i % 2 == 1 {
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))
                .map_err(|e| perr(path, e))?;
        }
    }
    if let Some((area, row)) = &legend_area {
        legend_beside(area, *row, &entries, path)?;
    }
    root.present().map_err(|e| perr(path, e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_show_the_digits_that_matter() {
        for (v, want) in [
            (2000.0, "2000"),
            (10000.0, "10000"),
            (0.25, "0.25"),
            (0.00046, "4.6e-4"),
            (1.5, "1.5"),
            (-3.0, "-3"),
            (0.0, "0"),
            (2.5e7, "2.5e7"),
            (123456.0, "123456"),
        ] {
            assert_eq!(super::tick_label(&v), want, "{v}");
        }
    }
}
