//! Axes of a plot panel: linear scales, nice tick values and the frame with its tick labels
//! and axis titles, every label placed through the document's placer.

use super::canvas::{Doc, FONT, SMALL};
use super::layout::{Align, Rect, text_width};

/// A linear map from data values to pixels.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    /// Data value at `p0`.
    pub d0: f64,
    /// Data value at `p1` (differs from `d0`: see [`padded_range`]).
    pub d1: f64,
    /// Pixel of `d0`.
    pub p0: f64,
    /// Pixel of `d1`.
    pub p1: f64,
}

impl Scale {
    /// The scale mapping the data range (lo, hi) to pixels `p0`..`p1`.
    pub fn from_range((d0, d1): (f64, f64), p0: f64, p1: f64) -> Self {
        Self { d0, d1, p0, p1 }
    }

    /// The pixel of data value `v`.
    pub fn px(&self, v: f64) -> f64 {
        self.p0 + (v - self.d0) / (self.d1 - self.d0) * (self.p1 - self.p0)
    }

    /// Nice ticks inside the data range: (pixel, label), at most about `max` of them.
    pub fn ticks(&self, max: usize) -> Vec<(f64, String)> {
        let (lo, hi) = (self.d0.min(self.d1), self.d0.max(self.d1));
        let step = nice_step((hi - lo) / max.max(1) as f64);
        let mut out = Vec::new();
        let mut k = (lo / step - 1e-9).ceil();
        while k * step <= hi + step * 1e-9 && out.len() < 4 * max + 2 {
            let v = k * step;
            out.push((self.px(v), fmt_tick(v, step)));
            k += 1.0;
        }
        out
    }
}

/// The smallest of 1, 2, 5 x 10^n at or above `raw` (1 for a zero or non-finite `raw`).
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    mag * if f <= 1.0 + 1e-9 {
        1.0
    } else if f <= 2.0 + 1e-9 {
        2.0
    } else if f <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    }
}

/// Tick value `v` with as many decimals as the step `step` needs ("-0" written as "0").
pub fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

/// A value with three significant digits (cell values, grid values, legends).
pub fn fmt_value(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        // Three significant digits, trailing zeros of the mantissa dropped: 4e-4, 1.5e6.
        let s = format!("{v:.2e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exp}");
    }
    let decimals = (2.0 - a.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The range of the finite `values`, widened by `pad` of its width on each side; a single
/// value gets +-10% of itself (+-1 for 0), and no finite value gives [0, 1], so that a scale
/// never divides by zero.
pub fn padded_range(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let width = hi - lo;
    if width <= hi.abs().max(lo.abs()) * 1e-12 || width == 0.0 {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    (lo - pad * width, hi + pad * width)
}

/// Titles of a panel's axes.
pub struct AxisTitles<'a> {
    /// Below the x axis.
    pub x: &'a str,
    /// Left of the y axis, reading upwards.
    pub y: &'a str,
}

/// The bold title of a panel `area`, centred above it.
pub fn panel_title(doc: &mut Doc, area: &Rect, title: &str) {
    doc.text_at(
        (area.x0 + area.x1) / 2.0,
        area.y0 - 12.0,
        title,
        FONT,
        Align::Middle,
        r#"font-weight="bold""#,
    );
}

/// Draws the frame of `area`, the ticks (pixel, label) on its bottom and left edges and the
/// axis titles. A tick label that would hit another label is left out, as are empty ones
/// (the tick stays).
pub fn draw_axes(
    doc: &mut Doc,
    area: Rect,
    xticks: &[(f64, String)],
    yticks: &[(f64, String)],
    titles: &AxisTitles,
) {
    // The id names the frame for the tests, which check that no label crosses it.
    doc.rect(
        &area,
        &format!(
            r#"id="frame-{:.0}-{:.0}" fill="none" stroke="black""#,
            area.x0, area.y0
        ),
    );
    let ylab_w = yticks
        .iter()
        .map(|(_, l)| text_width(l, SMALL))
        .fold(0.0, f64::max);
    // The titles first: they must be there, the tick labels may be thinned.
    doc.text_at(
        (area.x0 + area.x1) / 2.0,
        area.y1 + 18.0 + 1.2 * FONT,
        titles.x,
        FONT,
        Align::Middle,
        "",
    );
    doc.text_up(
        area.x0 - 8.0 - ylab_w - 4.0 - 0.25 * FONT - FONT / 3.0,
        (area.y0 + area.y1) / 2.0,
        titles.y,
        FONT,
        "",
    );
    for (x, label) in xticks {
        doc.line(*x, area.y1, *x, area.y1 + 4.0, r#"stroke="black""#);
        if label.is_empty() {
            continue;
        }
        doc.text_at(*x, area.y1 + 15.0, label, SMALL, Align::Middle, "");
    }
    for (y, label) in yticks {
        doc.line(area.x0 - 4.0, *y, area.x0, *y, r#"stroke="black""#);
        if label.is_empty() {
            continue;
        }
        doc.text_at(area.x0 - 6.0, y + 3.5, label, SMALL, Align::End, "");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_degenerate_ranges_are_widened() {
        let s = Scale {
            d0: -0.13,
            d1: 0.42,
            p0: 0.0,
            p1: 100.0,
        };
        let labels: Vec<String> = s.ticks(6).into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["-0.1", "0.0", "0.1", "0.2", "0.3", "0.4"]);
        assert_eq!(padded_range([3.0, 3.0], 0.05), (2.7, 3.3));
        assert_eq!(padded_range([0.0], 0.05), (-1.0, 1.0));
        assert_eq!(padded_range([f64::NAN], 0.05), (0.0, 1.0));
        assert_eq!(nice_step(0.0), 1.0);
        assert_eq!(fmt_value(1234.4), "1234");
        assert_eq!(fmt_value(0.012345), "0.0123");
        assert_eq!(fmt_value(f64::NAN), "n/a");
        assert_eq!(fmt_value(4e-4), "4e-4");
    }
}
