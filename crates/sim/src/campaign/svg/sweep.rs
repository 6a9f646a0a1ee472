//! Plots of a trade-study sweep: metrics over a grid of swept scenario parameters.
//!
//! One axis: small multiples, one panel per metric against the parameter. Two axes: one heat
//! map per metric (the heatmap module). More axes: one panel per metric against the first
//! axis, one line per combination of the others, named in a legend.

use std::path::Path;

use super::axes::{AxisTitles, Scale, draw_axes, fmt_value, padded_range, panel_title};
use super::canvas::{Doc, FONT, PALETTE, SMALL, TITLE};
use super::heatmap;
use super::layout::{Align, Rect, text_width};
use crate::campaign::output::write_text;
use crate::record::RecordError;

/// A swept parameter and its grid values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The parameter: a dotted scenario path (`gnc.wind_prior_sigma_mps`), in the units of
    /// the scenario file (which the name carries, when it has a unit).
    pub name: String,
    /// Its grid values, in the order of the grid (at least one).
    pub values: Vec<f64>,
}

/// A metric of a sweep: one value per grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMetric {
    /// Name (`miss_p99`).
    pub name: String,
    /// Unit of the values (`m`, `%`; empty for none).
    pub unit: String,
    /// One value per grid point, row-major over the axes (the first axis varies slowest):
    /// point (i0, i1, ..) is at i0 n1 n2 .. + i1 n2 .. + ..; NaN where not available.
    pub values: Vec<f64>,
}

impl SweepMetric {
    /// "name [unit]", or the name alone without a unit.
    pub fn title(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }
}

/// Plot area of a line panel, px.
const LINE_W: f64 = 280.0;
const LINE_H: f64 = 200.0;
/// Margins around a panel's plot area (left, top, right, bottom), px.
const MARGIN: (f64, f64, f64, f64) = (78.0, 34.0, 22.0, 58.0);
/// Height of the document title band, px.
const HEAD: f64 = 44.0;

/// Writes the plot of a sweep over `axes` (see the module documentation) with one panel per
/// metric. Fails, writing nothing, when there is no axis or metric, an axis has no value or
/// a metric does not have one value per grid point.
pub fn write_sweep_svg(
    path: &Path,
    title: &str,
    axes: &[SweepAxis],
    metrics: &[SweepMetric],
) -> Result<(), RecordError> {
    let svg = sweep_svg(title, axes, metrics).map_err(|message| RecordError {
        path: path.to_path_buf(),
        message,
    })?;
    write_text(path, &svg)
}

fn sweep_svg(title: &str, axes: &[SweepAxis], metrics: &[SweepMetric]) -> Result<String, String> {
    if axes.is_empty() || metrics.is_empty() {
        return Err("a sweep plot needs at least one axis and one metric".into());
    }
    if let Some(a) = axes.iter().find(|a| a.values.is_empty()) {
        return Err(format!("sweep axis {} has no value", a.name));
    }
    let points: usize = axes.iter().map(|a| a.values.len()).product();
    if let Some(m) = metrics.iter().find(|m| m.values.len() != points) {
        return Err(format!(
            "sweep metric {} has {} values for {points} grid points",
            m.name,
            m.values.len()
        ));
    }
    if axes.len() == 2 {
        return Ok(heatmap::heatmaps_svg(title, axes, metrics));
    }
    let lines = combinations(&axes[1..]);
    let legend_w = if lines.len() > 1 {
        lines
            .iter()
            .map(|(label, _)| text_width(label, FONT))
            .fold(text_width(&others_title(axes), FONT), f64::max)
            + 50.0
    } else {
        0.0
    };
    let cols = metrics.len().min(3);
    let rows = metrics.len().div_ceil(cols);
    let (cell_w, cell_h) = (MARGIN.0 + LINE_W + MARGIN.2, MARGIN.1 + LINE_H + MARGIN.3);
    let legend_h = 40.0 + 18.0 * lines.len() as f64;
    let w = (cols as f64 * cell_w + legend_w).max(text_width(title, TITLE) + 40.0);
    let h = HEAD + (rows as f64 * cell_h).max(legend_h);
    let mut doc = Doc::new(w, h);
    doc.text_at(w / 2.0, 28.0, title, TITLE, Align::Middle, "");
    if lines.len() > 1 {
        legend(
            &mut doc,
            cols as f64 * cell_w + 10.0,
            HEAD + MARGIN.1,
            axes,
            &lines,
        );
    }
    let stride0 = points / axes[0].values.len();
    for (k, m) in metrics.iter().enumerate() {
        let (col, row) = ((k % cols) as f64, (k / cols) as f64);
        let area = Rect::new(
            col * cell_w + MARGIN.0,
            HEAD + row * cell_h + MARGIN.1,
            LINE_W,
            LINE_H,
        );
        line_panel(&mut doc, area, &axes[0], m, stride0, &lines);
    }
    Ok(doc.finish())
}

/// The combinations of the values of `axes`, row-major: ("a=1, b=2", flat offset of the
/// combination in the grid of these axes, which is its offset in the full grid too since
/// they are the fastest axes).
fn combinations(axes: &[SweepAxis]) -> Vec<(String, usize)> {
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    (0..n)
        .map(|flat| {
            let mut rest = flat;
            let mut parts = Vec::with_capacity(axes.len());
            for a in axes.iter().rev() {
                let i = rest % a.values.len();
                rest /= a.values.len();
                parts.push(format!(
                    "{}={}",
                    short_name(&a.name),
                    fmt_value(a.values[i])
                ));
            }
            parts.reverse();
            (parts.join(", "), flat)
        })
        .collect()
}

/// The last component of a dotted path (the legend names it in full in its title).
fn short_name(name: &str) -> &str {
    name.rsplit('.').next().unwrap_or(name)
}

fn others_title(axes: &[SweepAxis]) -> String {
    let names: Vec<&str> = axes[1..].iter().map(|a| a.name.as_str()).collect();
    format!("lines: {}", names.join(", "))
}

/// Colour and dash of line `i`: the palette, then the palette dashed, then dotted.
fn style(i: usize) -> (&'static str, &'static str) {
    let dash = match (i / PALETTE.len()) % 3 {
        0 => "",
        1 => r#" stroke-dasharray="6 3""#,
        _ => r#" stroke-dasharray="2 2""#,
    };
    (PALETTE[i % PALETTE.len()], dash)
}

fn legend(doc: &mut Doc, x: f64, y: f64, axes: &[SweepAxis], lines: &[(String, usize)]) {
    doc.text_at(x, y + 4.0, &others_title(axes), FONT, Align::Start, "");
    for (i, (label, _)) in lines.iter().enumerate() {
        let yy = y + 24.0 + 18.0 * i as f64;
        let (c, dash) = style(i);
        doc.raw(&format!(
            r#"<path d="M {x} {yy} L {} {yy}" stroke="{c}" stroke-width="2"{dash}/>"#,
            x + 24.0
        ));
        doc.circle(x + 12.0, yy, 3.0, &format!(r#"fill="{c}""#));
        doc.text_at(x + 32.0, yy + 4.0, label, FONT, Align::Start, "");
    }
}

/// One metric against the first axis in `area`: one line per combination of the other axes
/// (point i0 of line `offset` at i0 `stride0` + offset), broken at NaN values, which are
/// marked by a grey cross on the bottom edge.
fn line_panel(
    doc: &mut Doc,
    area: Rect,
    axis: &SweepAxis,
    m: &SweepMetric,
    stride0: usize,
    lines: &[(String, usize)],
) {
    let xs = Scale::from_range(
        padded_range(axis.values.iter().copied(), 0.05),
        area.x0,
        area.x1,
    );
    let ys = Scale::from_range(
        padded_range(m.values.iter().copied(), 0.08),
        area.y1,
        area.y0,
    );
    panel_title(doc, &area, &m.name);
    let titles = AxisTitles {
        x: &axis.name,
        y: &m.title(),
    };
    draw_axes(doc, area, &xs.ticks(5), &ys.ticks(5), &titles);
    if m.values.iter().all(|v| !v.is_finite()) {
        doc.text_at(
            (area.x0 + area.x1) / 2.0,
            (area.y0 + area.y1) / 2.0,
            "no data",
            FONT,
            Align::Middle,
            r##"fill="#777""##,
        );
    }
    for (i, (_, offset)) in lines.iter().enumerate() {
        let (c, dash) = style(i);
        let mut pts: Vec<(f64, f64)> = (0..axis.values.len())
            .map(|i0| (axis.values[i0], m.values[i0 * stride0 + offset]))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for run in pts.split(|p| !p.1.is_finite()) {
            let px: Vec<(f64, f64)> = run.iter().map(|&(x, y)| (xs.px(x), ys.px(y))).collect();
            doc.polyline(&px, &format!(r#"stroke="{c}" stroke-width="1.8"{dash}"#));
            for (x, y) in px {
                doc.circle(x, y, 3.0, &format!(r#"fill="{c}""#));
                doc.placer.block(Rect::around(x, y, 3.0));
            }
        }
        for &(x, _) in pts.iter().filter(|p| !p.1.is_finite()) {
            let (x, y) = (xs.px(x), area.y1 - 5.0);
            doc.raw(&format!(
                r##"<path d="M {} {} L {} {} M {} {} L {} {}" stroke="#888" stroke-width="1.5"/>"##,
                x - 4.0,
                y - 4.0,
                x + 4.0,
                y + 4.0,
                x - 4.0,
                y + 4.0,
                x + 4.0,
                y - 4.0
            ));
        }
    }
    if m.values.iter().any(|v| v.is_nan()) {
        // In a corner of the panel that the data leaves free.
        let (l, r, t, b) = (area.x0 + 4.0, area.x1 - 4.0, area.y0 + 14.0, area.y1 - 14.0);
        doc.text_first(
            &[
                (r, t, Align::End),
                (l, t, Align::Start),
                (r, b, Align::End),
                (l, b, Align::Start),
                ((l + r) / 2.0, t, Align::Middle),
            ],
            "\u{d7} not available",
            SMALL,
            r##"fill="#777""##,
        );
    }
}
