//! Heat maps of a two-axis sweep: one panel per metric, the first axis up, the second to the
//! right, one cell per grid point coloured on a viridis scale with a labelled colour bar;
//! cell values written where they fit, cells without a value hatched grey.

use super::axes::{AxisTitles, Scale, draw_axes, fmt_value, padded_range, panel_title};
use super::canvas::{Doc, FONT, SMALL, TITLE};
use super::layout::{Align, Rect, text_width};
use super::sweep::{SweepAxis, SweepMetric};

/// Viridis at 0, 1/4, 1/2, 3/4 and 1 (sRGB); readable in grey and for most colour-blind
/// readers, dark at the low end.
const VIRIDIS: [(u8, u8, u8); 5] = [
    (0x44, 0x01, 0x54),
    (0x3b, 0x52, 0x8b),
    (0x21, 0x91, 0x8c),
    (0x5e, 0xc9, 0x62),
    (0xfd, 0xe7, 0x25),
];

/// The colour at `t` in [0, 1] of the scale, as `#rrggbb`.
fn colour(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// Plot area of a panel, px.
const AREA_W: f64 = 260.0;
const AREA_H: f64 = 220.0;
/// Left and top margins of the plot area in its panel, px.
const LEFT: f64 = 84.0;
const TOP: f64 = 34.0;
/// Width and height of a panel, px (the colour bar and its labels right of the area).
const CELL_W: f64 = 490.0;
const CELL_H: f64 = TOP + AREA_H + 62.0;
const HEAD: f64 = 44.0;

/// The document of the heat maps of `metrics` over `axes` (exactly two, checked by the
/// caller along with the number of values).
pub(super) fn heatmaps_svg(title: &str, axes: &[SweepAxis], metrics: &[SweepMetric]) -> String {
    let cols = metrics.len().min(2);
    let rows = metrics.len().div_ceil(cols);
    let w = (cols as f64 * CELL_W).max(text_width(title, TITLE) + 40.0);
    let h = HEAD + rows as f64 * CELL_H;
    let mut doc = Doc::new(w, h);
    doc.text_at(w / 2.0, 28.0, title, TITLE, Align::Middle, "");
    doc.def(
        r##"<pattern id="nan-hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#d9d9d9"/><line x1="0" y1="0" x2="0" y2="6" stroke="#9a9a9a" stroke-width="2"/></pattern>"##,
    );
    let stops: String = (0..VIRIDIS.len())
        .map(|i| {
            let t = i as f64 / (VIRIDIS.len() - 1) as f64;
            format!(r#"<stop offset="{t}" stop-color="{}"/>"#, colour(t))
        })
        .collect();
    doc.def(&format!(
        r#"<linearGradient id="viridis" x1="0" y1="1" x2="0" y2="0">{stops}</linearGradient>"#
    ));
    for (k, m) in metrics.iter().enumerate() {
        let (col, row) = ((k % cols) as f64, (k / cols) as f64);
        let area = Rect::new(
            col * CELL_W + LEFT,
            HEAD + row * CELL_H + TOP,
            AREA_W,
            AREA_H,
        );
        panel(&mut doc, area, axes, m);
    }
    doc.finish()
}

/// The ticks of a categorical axis: one per grid value at its cell centre (`step` px
/// apart), labelled every k-th, k the smallest stride at which labels `room(label)` px long
/// along the axis keep 6 px apart, so that a dense axis is thinned evenly.
fn grid_ticks(
    values: &[f64],
    p0: f64,
    step: f64,
    room: impl Fn(&str) -> f64,
) -> Vec<(f64, String)> {
    let labels: Vec<String> = values.iter().map(|&v| fmt_value(v)).collect();
    let need = labels.iter().map(|l| room(l)).fold(0.0, f64::max) + 6.0;
    let stride = ((need / step.abs()).ceil() as usize).max(1);
    labels
        .into_iter()
        .enumerate()
        .map(|(i, l)| {
            let label = if i % stride == 0 { l } else { String::new() };
            (p0 + (i as f64 + 0.5) * step, label)
        })
        .collect()
}

fn panel(doc: &mut Doc, area: Rect, axes: &[SweepAxis], m: &SweepMetric) {
    let (rows, cols) = (&axes[0].values, &axes[1].values);
    let (cw, ch) = (area.w() / cols.len() as f64, area.h() / rows.len() as f64);
    let (lo, hi) = padded_range(m.values.iter().copied(), 0.0);
    let t = |v: f64| (v - lo) / (hi - lo);
    panel_title(doc, &area, &m.name);
    // Cells first, so that the frame and ticks are drawn over their edges.
    for (i0, _) in rows.iter().enumerate() {
        for (i1, _) in cols.iter().enumerate() {
            let v = m.values[i0 * cols.len() + i1];
            // Row 0 at the bottom: the first axis goes up.
            let cell = Rect::new(
                area.x0 + i1 as f64 * cw,
                area.y1 - (i0 + 1) as f64 * ch,
                cw,
                ch,
            );
            let fill = if v.is_finite() {
                colour(t(v))
            } else {
                "url(#nan-hatch)".into()
            };
            // A hair wider than the cell, so that no white seam shows between cells.
            let r = Rect::new(cell.x0, cell.y0, cw + 0.3, ch + 0.3);
            doc.rect(
                &r,
                &format!(r#"fill="{fill}" shape-rendering="crispEdges""#),
            );
            let label = fmt_value(v);
            let fits = text_width(&label, SMALL) + 4.0 <= cw && 1.2 * SMALL + 2.0 <= ch;
            if fits {
                let ink = if v.is_finite() && t(v) < 0.6 {
                    "white"
                } else {
                    "black"
                };
                let (cx, cy) = ((cell.x0 + cell.x1) / 2.0, (cell.y0 + cell.y1) / 2.0);
                doc.text_at(
                    cx,
                    cy + 3.5,
                    &label,
                    SMALL,
                    Align::Middle,
                    &format!(r#"fill="{ink}""#),
                );
            }
        }
    }
    let xticks = grid_ticks(cols, area.x0, cw, |l| text_width(l, SMALL));
    let mut yticks = grid_ticks(rows, area.y1, -ch, |_| 1.2 * SMALL);
    yticks.reverse();
    let titles = AxisTitles {
        x: &axes[1].name,
        y: &axes[0].name,
    };
    draw_axes(doc, area, &xticks, &yticks, &titles);
    colour_bar(
        doc,
        area,
        (lo, hi),
        m,
        m.values.iter().any(|v| !v.is_finite()),
    );
}

/// The colour bar right of `area`: the scale from `lo` (bottom) to `hi`, nice ticks, the
/// metric's title reading upwards and, if some cells have no value, the hatch's key.
fn colour_bar(doc: &mut Doc, area: Rect, (lo, hi): (f64, f64), m: &SweepMetric, nan: bool) {
    let bar = Rect::new(area.x1 + 18.0, area.y0, 14.0, area.h());
    doc.rect(
        &bar,
        r#"fill="url(#viridis)" stroke="black" stroke-width="0.5""#,
    );
    let scale = Scale::from_range((lo, hi), bar.y1, bar.y0);
    let ticks = scale.ticks(5);
    let mut label_w: f64 = 0.0;
    for (y, label) in &ticks {
        doc.line(bar.x1, *y, bar.x1 + 4.0, *y, r#"stroke="black""#);
        if doc.text_at(bar.x1 + 6.0, y + 3.5, label, SMALL, Align::Start, "") {
            label_w = label_w.max(text_width(label, SMALL));
        }
    }
    doc.text_up(
        bar.x1 + 6.0 + label_w + 8.0 + 0.95 * FONT - FONT / 3.0,
        (bar.y0 + bar.y1) / 2.0,
        &m.title(),
        FONT,
        "",
    );
    if nan {
        let key = Rect::new(bar.x0, area.y1 + 26.0, 14.0, 12.0);
        doc.rect(
            &key,
            r#"fill="url(#nan-hatch)" stroke="black" stroke-width="0.5""#,
        );
        doc.text_at(
            key.x1 + 5.0,
            key.y1 - 1.5,
            "not available",
            SMALL,
            Align::Start,
            "",
        );
    }
}
