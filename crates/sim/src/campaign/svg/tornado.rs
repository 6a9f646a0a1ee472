//! `tornado.svg` of `titan-sim sensitivity`: one panel per output (north, east, miss), one
//! bar per input, the most important at the top. A Sobol design draws each group's total
//! index (light) with its first-order index (dark) inside it; a rank regression draws the
//! signed SRRC about zero (the classic tornado). Whiskers are the 95% bootstrap intervals.

use std::path::Path;

use super::axes::{AxisTitles, Scale, draw_axes, panel_title};
use super::canvas::{Doc, PALETTE, SMALL, TITLE};
use super::layout::{Align, Rect, text_width};
use crate::campaign::intervals::Interval;
use crate::campaign::output::write_text;
use crate::campaign::pick_freeze::{OutputSensitivity, Sensitivity};
use crate::record::RecordError;

/// One bar: its label, the outer value (total index or SRRC) with its interval, and the
/// inner value (first-order index) with its interval when there is one.
struct Bar {
    label: String,
    outer: (f64, Interval),
    inner: Option<(f64, Interval)>,
}

fn bars(o: &OutputSensitivity) -> Vec<Bar> {
    match &o.sobol {
        Some(s) => s
            .inputs
            .iter()
            .map(|r| Bar {
                label: r.input.clone(),
                outer: (r.total, r.total_ci95),
                inner: Some((r.first_order, r.first_order_ci95)),
            })
            .collect(),
        None => o
            .srrc
            .inputs
            .iter()
            .map(|r| Bar {
                label: r.input.clone(),
                outer: (r.srrc, r.srrc_ci95),
                inner: None,
            })
            .collect(),
    }
}

const ROW_PX: f64 = 20.0;
const PLOT_W: f64 = 520.0;
const TOP: f64 = 56.0;
const PANEL_GAP: f64 = 86.0;

/// The tornado plot of `s` as SVG text, titled `title`.
pub fn tornado_svg(title: &str, s: &Sensitivity) -> String {
    let panels: Vec<(&OutputSensitivity, Vec<Bar>)> =
        s.outputs.iter().map(|o| (o, bars(o))).collect();
    let label_w = panels
        .iter()
        .flat_map(|(_, b)| b.iter().map(|b| text_width(&b.label, SMALL)))
        .fold(60.0, f64::max);
    let left = 40.0 + label_w + 12.0;
    let w = left + PLOT_W + 30.0;
    let h = TOP
        + panels
            .iter()
            .map(|(_, b)| b.len().max(1) as f64 * ROW_PX + PANEL_GAP)
            .sum::<f64>();
    let mut doc = Doc::new(w, h);
    doc.text_at(
        w / 2.0,
        24.0,
        title,
        TITLE,
        Align::Middle,
        r#"font-weight="bold""#,
    );
    let sobol = panels.iter().any(|(o, _)| o.sobol.is_some());
    let legend = if sobol {
        "light: total index S_T, dark: first-order S_1; whiskers: 95% bootstrap intervals"
    } else {
        "standardised rank regression coefficient; whiskers: 95% bootstrap intervals"
    };
    doc.text_at(w / 2.0, 42.0, legend, SMALL, Align::Middle, "");
    let mut y = TOP + 24.0;
    for (o, bars) in &panels {
        let area = Rect::new(left, y, PLOT_W, bars.len().max(1) as f64 * ROW_PX);
        panel(&mut doc, area, o, bars);
        y = area.y1 + PANEL_GAP;
    }
    doc.finish()
}

fn panel(doc: &mut Doc, area: Rect, o: &OutputSensitivity, bars: &[Bar]) {
    let values = bars.iter().flat_map(|b| {
        let mut v = vec![b.outer.0, b.outer.1[0], b.outer.1[1]];
        if let Some((x, ci)) = b.inner {
            v.extend([x, ci[0], ci[1]]);
        }
        v
    });
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    // Indices are shares: the axis holds at least 0..1 (SRRC -1..1), wider if an estimate
    // or its interval strays outside.
    let (lo, hi) = if o.sobol.is_some() {
        (lo.min(0.0) - 0.02, hi.max(1.0) + 0.02)
    } else {
        (lo.min(-1.0) - 0.02, hi.max(1.0) + 0.02)
    };
    let scale = Scale::from_range((lo, hi), area.x0, area.x1);
    let (what, x_title) = match &o.sobol {
        Some(s) => (
            format!("Sobol indices, {} design rows", s.rows),
            "share of the variance",
        ),
        None => (
            format!(
                "rank regression, {} runs, R^2 {:.2}",
                o.srrc.rows, o.srrc.r2
            ),
            "SRRC",
        ),
    };
    panel_title(doc, &area, &format!("{}: {what}", o.output));
    let yticks: Vec<(f64, String)> = bars
        .iter()
        .enumerate()
        .map(|(i, b)| (area.y0 + (i as f64 + 0.5) * ROW_PX, b.label.clone()))
        .collect();
    let x0 = scale.px(0.0);
    doc.line(
        x0,
        area.y0,
        x0,
        area.y1,
        r##"stroke="#888" stroke-dasharray="3 3""##,
    );
    for (i, b) in bars.iter().enumerate() {
        let yc = area.y0 + (i as f64 + 0.5) * ROW_PX;
        let bar = |doc: &mut Doc, v: f64, half: f64, colour: &str| {
            if v.is_finite() {
                let (a, z) = (x0.min(scale.px(v)), x0.max(scale.px(v)));
                doc.rect(
                    &Rect::new(a, yc - half, z - a, 2.0 * half),
                    &format!(r#"fill="{colour}""#),
                );
            }
        };
        let whisker = |doc: &mut Doc, ci: Interval, dy: f64| {
            if ci.iter().all(|v| v.is_finite()) {
                let (a, z) = (scale.px(ci[0]), scale.px(ci[1]));
                doc.line(a, yc + dy, z, yc + dy, r#"stroke="black""#);
                doc.line(a, yc + dy - 3.0, a, yc + dy + 3.0, r#"stroke="black""#);
                doc.line(z, yc + dy - 3.0, z, yc + dy + 3.0, r#"stroke="black""#);
            }
        };
        match b.inner {
            Some((first, first_ci)) => {
                bar(doc, b.outer.0, 7.0, "#aec7e8");
                bar(doc, first, 3.5, PALETTE[0]);
                whisker(doc, b.outer.1, -5.0);
                whisker(doc, first_ci, 0.0);
            }
            None => {
                let colour = if b.outer.0 >= 0.0 {
                    PALETTE[0]
                } else {
                    PALETTE[3]
                };
                bar(doc, b.outer.0, 6.0, colour);
                whisker(doc, b.outer.1, 0.0);
            }
        }
    }
    draw_axes(
        doc,
        area,
        &scale.ticks(8),
        &yticks,
        &AxisTitles { x: x_title, y: "" },
    );
}

/// Writes tornado.svg.
pub fn write_tornado_svg(path: &Path, title: &str, s: &Sensitivity) -> Result<(), RecordError> {
    write_text(path, &tornado_svg(title, s))
}
