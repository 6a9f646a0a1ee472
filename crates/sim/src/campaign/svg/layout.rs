//! Label placement: boxes in SVG pixels (x right, y down), text sizes estimated from the font
//! size, and a [`Placer`] that puts each label at the first candidate position that stays in
//! its bounds and hits no box placed or blocked before it.
//!
//! The width estimate is per character class and errs wide, so that a label that fits with
//! the estimate also fits in the common sans-serif fonts (DejaVu Sans, Arial, Helvetica).

/// An axis-aligned box in SVG pixels: x to the right, y down, `x0 <= x1`, `y0 <= y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge, px.
    pub x0: f64,
    /// Top edge, px.
    pub y0: f64,
    /// Right edge, px.
    pub x1: f64,
    /// Bottom edge, px.
    pub y1: f64,
}

impl Rect {
    /// The box of corner (x, y), width `w` and height `h`, px.
    pub fn new(x: f64, y: f64, w: f64, h: f64) -> Self {
        Self {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// The box of half-width `r` about (x, y), px (a marker).
    pub fn around(x: f64, y: f64, r: f64) -> Self {
        Self::new(x - r, y - r, 2.0 * r, 2.0 * r)
    }

    /// Width, px.
    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height, px.
    pub fn h(&self) -> f64 {
        self.y1 - self.y0
    }

    /// Whether the interiors overlap (touching edges do not).
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// Whether `o` lies inside this box (edges included).
    pub fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }

    /// This box grown by `d` px on every side (shrunk for negative `d`).
    pub fn inflate(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
}

/// Distance from the top of a text box to the baseline, in em: above the ascent of the
/// common sans-serif fonts (DejaVu Sans 0.93 em).
pub const ASCENT_EM: f64 = 0.95;
/// Height of a text box, in em: ascent plus a descent of 0.25 em (DejaVu Sans 0.24 em).
pub const LINE_EM: f64 = 1.2;

/// Estimated advance width of `text` at `font_px`, px: 0.4 em for narrow characters, 1.0 em
/// for m, w, M, W and %, 0.75 em for other capitals, 0.65 em otherwise (DejaVu Sans digits
/// are 0.64 em wide; a flat 0.6 em would be too narrow for numbers).
pub fn text_width(text: &str, font_px: f64) -> f64 {
    let em: f64 = text
        .chars()
        .map(|c| match c {
            'i' | 'j' | 'l' | 'f' | 't' | 'r' | 'I' | '.' | ',' | ':' | ';' | '\'' | '!' | '|'
            | ' ' | '(' | ')' | '[' | ']' | '-' => 0.4,
            'm' | 'w' | 'M' | 'W' | '%' | '@' | '\u{d7}' => 1.0,
            c if c.is_uppercase() => 0.75,
            _ => 0.65,
        })
        .sum();
    em * font_px
}

/// Horizontal alignment of a text on its anchor point (SVG `text-anchor`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the left end.
    Start,
    /// The anchor is the middle.
    Middle,
    /// The anchor is the right end.
    End,
}

/// The estimated box of `text` at `font_px` drawn with its baseline through (x, y) and
/// aligned on x by `align`, px.
pub fn text_box(x: f64, y: f64, text: &str, font_px: f64, align: Align) -> Rect {
    let w = text_width(text, font_px);
    let left = match align {
        Align::Start => x,
        Align::Middle => x - w / 2.0,
        Align::End => x - w,
    };
    Rect::new(left, y - ASCENT_EM * font_px, w, LINE_EM * font_px)
}

/// The baseline start point (x, y) of a left-aligned text whose box is `r` at `font_px`.
pub fn baseline_of(r: &Rect, font_px: f64) -> (f64, f64) {
    (r.x0, r.y0 + ASCENT_EM * font_px)
}

/// Places boxes without overlap inside fixed bounds.
#[derive(Debug, Clone)]
pub struct Placer {
    bounds: Rect,
    taken: Vec<Rect>,
}

impl Placer {
    /// A placer whose boxes must lie inside `bounds`, px.
    pub fn new(bounds: Rect) -> Self {
        Self {
            bounds,
            taken: Vec::new(),
        }
    }

    /// Marks `r` as taken (a marker, a colour bar): no label is placed over it.
    pub fn block(&mut self, r: Rect) {
        self.taken.push(r);
    }

    /// Whether `r` lies inside the bounds and hits no taken box.
    pub fn fits(&self, r: &Rect) -> bool {
        self.bounds.contains(r) && !self.taken.iter().any(|t| t.intersects(r))
    }

    /// Takes `r` if it fits; whether it did.
    pub fn try_take(&mut self, r: Rect) -> bool {
        let ok = self.fits(&r);
        if ok {
            self.taken.push(r);
        }
        ok
    }

    /// Takes the first of `candidates` that fits, if any.
    pub fn take_first(&mut self, candidates: impl IntoIterator<Item = Rect>) -> Option<Rect> {
        let r = candidates.into_iter().find(|r| self.fits(r))?;
        self.taken.push(r);
        Some(r)
    }
}

/// Candidate positions of a `w` x `h` box around `target`, px: right, above, below and left
/// of it, then the corners, at a gap of `gap` px, then at 2, 4 and 8 gaps farther out, so that
/// a crowded anchor still finds a place near it.
pub fn candidates_around(target: Rect, w: f64, h: f64, gap: f64) -> Vec<Rect> {
    let mut out = Vec::new();
    for ring in [1.0, 3.0, 5.0, 9.0] {
        let g = gap * ring;
        let (cx, cy) = ((target.x0 + target.x1) / 2.0, (target.y0 + target.y1) / 2.0);
        let (left, right) = (target.x0 - g - w, target.x1 + g);
        let (top, bottom) = (target.y0 - g - h, target.y1 + g);
        out.extend([
            Rect::new(right, cy - h / 2.0, w, h),
            Rect::new(cx - w / 2.0, top, w, h),
            Rect::new(cx - w / 2.0, bottom, w, h),
            Rect::new(left, cy - h / 2.0, w, h),
            Rect::new(right, top, w, h),
            Rect::new(right, bottom, w, h),
            Rect::new(left, top, w, h),
            Rect::new(left, bottom, w, h),
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placer_skips_taken_and_out_of_bounds_positions() {
        let mut p = Placer::new(Rect::new(0.0, 0.0, 100.0, 100.0));
        // A marker at the right edge: right, above and below it the label would cross the
        // edge; left of it is free.
        let marker = Rect::around(95.0, 50.0, 3.0);
        p.block(marker);
        let got = p
            .take_first(candidates_around(marker, 20.0, 10.0, 2.0))
            .unwrap();
        assert!(!got.intersects(&marker));
        assert!(got.x1 <= marker.x0, "{got:?}");
        // The same label again goes elsewhere, never over the first.
        let again = p
            .take_first(candidates_around(marker, 20.0, 10.0, 2.0))
            .unwrap();
        assert!(!again.intersects(&got) && !again.intersects(&marker));
        // A box bigger than the bounds never fits.
        assert!(!p.try_take(Rect::new(0.0, 0.0, 200.0, 5.0)));
    }

    #[test]
    fn width_estimate_errs_wide_for_numbers() {
        // DejaVu Sans: digits 0.636 em, '.' 0.3179 em, '-' 0.361 em.
        let w = text_width("-12.50", 10.0);
        assert!(w >= (0.361 + 4.0 * 0.636 + 0.3179) * 10.0, "{w}");
        let b = text_box(50.0, 20.0, "ab", 10.0, Align::End);
        assert_eq!(b.x1, 50.0);
        assert!((b.y0 - (20.0 - 9.5)).abs() < 1e-12);
    }
}
