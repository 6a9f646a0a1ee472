//! The SVG document the plots are written into: shapes as text, and every label placed
//! through one [`Placer`] so that no two labels of the document overlap.

use std::fmt::Write as _;

use super::layout::{Align, Placer, Rect, baseline_of, candidates_around, text_box, text_width};

/// Colours of successive series (matplotlib's tab10).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Font size of ordinary labels, px.
pub const FONT: f64 = 12.0;
/// Font size of small labels (ticks, cell values), px.
pub const SMALL: f64 = 10.0;
/// Font size of titles, px.
pub const TITLE: f64 = 15.0;

/// An SVG document of `w` x `h` px under construction.
pub struct Doc {
    body: String,
    defs: String,
    /// Width, px.
    pub w: f64,
    /// Height, px.
    pub h: f64,
    /// The boxes of the labels written so far and of the blocked areas.
    pub placer: Placer,
}

impl Doc {
    /// An empty white document of `w` x `h` px; labels must stay 2 px inside its edges.
    pub fn new(w: f64, h: f64) -> Self {
        let mut d = Self {
            body: String::new(),
            defs: String::new(),
            w,
            h,
            placer: Placer::new(Rect::new(0.0, 0.0, w, h).inflate(-2.0)),
        };
        d.raw(&format!(r#"<rect width="{w}" height="{h}" fill="white"/>"#));
        d
    }

    /// Appends an SVG element as written.
    pub fn raw(&mut self, element: &str) {
        self.body.push_str(element);
        self.body.push('\n');
    }

    /// Appends a definition (clip path, pattern) to `<defs>`.
    pub fn def(&mut self, element: &str) {
        self.defs.push_str(element);
        self.defs.push('\n');
    }

    /// A rectangle, px; `attrs` are extra SVG attributes (fill, stroke, id).
    pub fn rect(&mut self, r: &Rect, attrs: &str) {
        let _ = writeln!(
            self.body,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" {attrs}/>"#,
            r.x0,
            r.y0,
            r.w(),
            r.h()
        );
    }

    /// A line from (x1, y1) to (x2, y2), px.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, attrs: &str) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" {attrs}/>"#
        );
    }

    /// A polyline through `pts` (px); nothing for fewer than two points.
    pub fn polyline(&mut self, pts: &[(f64, f64)], attrs: &str) {
        if pts.len() < 2 {
            return;
        }
        let mut d = String::new();
        for (i, (x, y)) in pts.iter().enumerate() {
            let _ = write!(d, "{}{x:.2} {y:.2} ", if i == 0 { "M" } else { "L" });
        }
        let _ = writeln!(
            self.body,
            r#"<path d="{}" fill="none" {attrs}/>"#,
            d.trim_end()
        );
    }

    /// A circle of radius `r` at (x, y), px.
    pub fn circle(&mut self, x: f64, y: f64, r: f64, attrs: &str) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r}" {attrs}/>"#
        );
    }

    /// Writes `text` with its box `r` (from [`Self::fit_text`] or the placer), left-aligned.
    fn emit(&mut self, r: &Rect, text: &str, size: f64, attrs: &str) {
        let (x, y) = baseline_of(r, size);
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.2}" y="{y:.2}" font-size="{size}" {attrs}>{}</text>"#,
            xml_escape(text)
        );
    }

    /// Writes `text` with its baseline through (x, y), aligned by `align`, if its box is
    /// free; whether it was written.
    pub fn text_at(
        &mut self,
        x: f64,
        y: f64,
        text: &str,
        size: f64,
        align: Align,
        attrs: &str,
    ) -> bool {
        let r = text_box(x, y, text, size, align);
        let ok = self.placer.try_take(r);
        if ok {
            self.emit(&r, text, size, attrs);
        }
        ok
    }

    /// Writes `text` at the first of the baseline points (x, y, alignment) `at` where its box
    /// is free, if any; whether it was written.
    pub fn text_first(
        &mut self,
        at: &[(f64, f64, Align)],
        text: &str,
        size: f64,
        attrs: &str,
    ) -> bool {
        let boxes = at.iter().map(|&(x, y, a)| text_box(x, y, text, size, a));
        match self.placer.take_first(boxes) {
            Some(r) => {
                self.emit(&r, text, size, attrs);
                true
            }
            None => false,
        }
    }

    /// Writes `text` at the first free place around `target` (a marker's box), if any.
    pub fn text_near(&mut self, target: Rect, text: &str, size: f64, attrs: &str) -> bool {
        let (w, h) = (
            text_width(text, size),
            text_box(0.0, 0.0, text, size, Align::Start).h(),
        );
        match self.placer.take_first(candidates_around(target, w, h, 4.0)) {
            Some(r) => {
                self.emit(&r, text, size, attrs);
                true
            }
            None => false,
        }
    }

    /// Writes `text` rotated by -90 degrees (reading upwards), centred on (x, y) and with its
    /// baseline `size` / 3 right of x, if its box is free; whether it was written.
    pub fn text_up(&mut self, x: f64, y: f64, text: &str, size: f64, attrs: &str) -> bool {
        let (w, h) = (text_width(text, size), 1.2 * size);
        // Rotated, the box is h wide and w tall; the baseline sits 0.95 em from its left.
        let r = Rect::new(x - 0.95 * size + size / 3.0, y - w / 2.0, h, w);
        let ok = self.placer.try_take(r);
        if ok {
            let bx = x + size / 3.0;
            let _ = writeln!(
                self.body,
                r#"<text x="{bx:.2}" y="{y:.2}" font-size="{size}" text-anchor="middle" transform="rotate(-90 {bx:.2} {y:.2})" {attrs}>{}</text>"#,
                xml_escape(text)
            );
        }
        ok
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\">\n<defs>\n{}</defs>\n{}</svg>\n",
            self.defs,
            self.body,
            w = self.w,
            h = self.h
        )
    }
}

/// `s` with the XML special characters escaped.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
