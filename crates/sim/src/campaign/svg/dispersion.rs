//! `dispersion.svg`: the landing points of a campaign about the target, their 50% and 99%
//! ellipses and, when flown, the unguided landings; a legend beside the plot names them and,
//! with unguided landings km away, an inset zooms on the guided ones.
//!
//! Coordinates are North-East-Down at the target: the plot has east to the right and north
//! up, at one scale on both axes so that ellipses keep their shape.

use std::path::Path;

use super::axes::{AxisTitles, Scale, draw_axes, padded_range};
use super::canvas::{Doc, FONT, PALETTE, TITLE};
use super::layout::{Align, Rect};
use crate::RunStatus;
use crate::campaign::output::write_text;
use crate::campaign::stats::LandingStats;
use crate::campaign::{Outcome, Summary};
use crate::record::RecordError;

const GUIDED: &str = PALETTE[0];
const UNGUIDED: &str = PALETTE[3];
/// The guided landings' empirical containment ellipses.
const EMPIRICAL: &str = PALETTE[2];
const W: f64 = 960.0;
const H: f64 = 650.0;
/// The main panel.
const MAIN: Rect = Rect {
    x0: 80.0,
    y0: 50.0,
    x1: 620.0,
    y1: 590.0,
};
/// The inset, in the side column under the legend.
const INSET: Rect = Rect {
    x0: 725.0,
    y0: 360.0,
    x1: 935.0,
    y1: 570.0,
};

/// A square view of the NED plane drawn into a panel, in metres or kilometres.
struct View {
    area: Rect,
    /// Metres per displayed unit (1 or 1000).
    unit_m: f64,
    x: Scale,
    y: Scale,
}

impl View {
    /// The square view of `area` holding the points (north, east) in m, with 6% margins.
    fn fit(area: Rect, pts: &[(f64, f64)], metres_only: bool) -> Self {
        let (n0, n1) = padded_range(pts.iter().map(|p| p.0), 0.06);
        let (e0, e1) = padded_range(pts.iter().map(|p| p.1), 0.06);
        let span = (n1 - n0).max(e1 - e0).max(1.0);
        // Kilometres from 5 km on: tick labels of 5 digits or more are hard to read.
        let unit_m = if metres_only || span < 5000.0 {
            1.0
        } else {
            1000.0
        };
        let (cn, ce) = ((n0 + n1) / 2.0 / unit_m, (e0 + e1) / 2.0 / unit_m);
        let half = span / 2.0 / unit_m;
        Self {
            area,
            unit_m,
            x: Scale {
                d0: ce - half,
                d1: ce + half,
                p0: area.x0,
                p1: area.x1,
            },
            y: Scale {
                d0: cn - half,
                d1: cn + half,
                p0: area.y1,
                p1: area.y0,
            },
        }
    }

    /// Pixel of the point (north, east), m.
    fn px(&self, (n, e): (f64, f64)) -> (f64, f64) {
        (self.x.px(e / self.unit_m), self.y.px(n / self.unit_m))
    }

    /// Pixels per metre.
    fn px_per_m(&self) -> f64 {
        (self.area.x1 - self.area.x0) / ((self.x.d1 - self.x.d0) * self.unit_m)
    }

    /// The displayed unit.
    fn unit(&self) -> &'static str {
        if self.unit_m == 1.0 { "m" } else { "km" }
    }

    /// Axes, ticks and titles, and the clip path `id` of the area for the data.
    fn axes(&self, doc: &mut Doc, id: &str) {
        let titles = AxisTitles {
            x: &format!("east of target [{}]", self.unit()),
            y: &format!("north of target [{}]", self.unit()),
        };
        let n = if self.area.w() < 300.0 { 5 } else { 7 };
        draw_axes(doc, self.area, &self.x.ticks(n), &self.y.ticks(n), &titles);
        let a = self.area;
        doc.def(&format!(
            r#"<clipPath id="{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            a.x0,
            a.y0,
            a.w(),
            a.h()
        ));
    }
}

/// The mean of `stats` and the corners of the boxes of the circles of radius semi-major of
/// its drawn ellipses, (north, east) in m: they hold the ellipses whatever their azimuth.
fn ellipse_extent(stats: &LandingStats, empirical: bool) -> Vec<(f64, f64)> {
    let mut out = vec![(stats.mean_north_m, stats.mean_east_m)];
    for el in drawn_ellipses(stats, empirical) {
        let (r, (n, e)) = (el.semi_major_m, el.centre);
        out.extend([(n - r, e - r), (n + r, e + r)]);
    }
    out
}

/// An ellipse to draw: centre (north, east) and semi-axes in m, azimuth of the major axis in
/// degrees from north, its probability and whether it is the empirical containment ellipse
/// (else the Gaussian fit's).
struct Drawn {
    centre: (f64, f64),
    semi_major_m: f64,
    semi_minor_m: f64,
    azimuth_deg: f64,
    probability: f64,
    empirical: bool,
}

/// The ellipses drawn: 50% and 99% of the Gaussian fit and, with `empirical`, the empirical
/// containment ellipses of the same probabilities (the 90% and 95% ones would crowd the
/// plot).
fn drawn_ellipses(stats: &LandingStats, empirical: bool) -> Vec<Drawn> {
    let shown = |p: f64| p == 0.5 || p == 0.99;
    let fitted = stats.ellipses.iter().map(|e| Drawn {
        centre: (stats.mean_north_m, stats.mean_east_m),
        semi_major_m: e.semi_major_m,
        semi_minor_m: e.semi_minor_m,
        azimuth_deg: e.azimuth_deg,
        probability: e.probability,
        empirical: false,
    });
    let held = stats.empirical_ellipses.iter().map(|e| Drawn {
        centre: (e.centre_north_m, e.centre_east_m),
        semi_major_m: e.semi_major_m,
        semi_minor_m: e.semi_minor_m,
        azimuth_deg: e.azimuth_deg,
        probability: e.probability,
        empirical: true,
    });
    fitted
        .chain(held.filter(|_| empirical))
        .filter(|e| shown(e.probability) && e.semi_major_m.is_finite() && e.centre.0.is_finite())
        .collect()
}

/// A set of landings to draw: points (north, east) in m, their statistics, colour and
/// marker radius in px.
struct Layer<'a> {
    pts: &'a [(f64, f64)],
    stats: Option<&'a LandingStats>,
    colour: &'a str,
    r: f64,
    /// Also draw the empirical containment ellipses.
    empirical: bool,
}

/// Draws the layers (points and the ellipses of their statistics) and the target into
/// `view`, clipped to its area (clip path `clip`); the markers are blocked for labels.
fn draw_data(doc: &mut Doc, view: &View, clip: &str, layers: &[Layer]) {
    doc.raw(&format!(r#"<g clip-path="url(#{clip})">"#));
    for &Layer {
        pts,
        stats,
        colour,
        r,
        empirical,
    } in layers
    {
        if let Some(stats) = stats {
            for el in drawn_ellipses(stats, empirical) {
                let (ex, ey) = view.px(el.centre);
                let colour = if el.empirical { EMPIRICAL } else { colour };
                let (rx, ry) = (
                    (el.semi_major_m * view.px_per_m()).max(0.5),
                    (el.semi_minor_m * view.px_per_m()).max(0.5),
                );
                // Azimuth from north, clockwise; on screen (x east, y down) the major axis
                // is at azimuth - 90 deg from +x.
                let rot = el.azimuth_deg - 90.0;
                let dash = if el.probability > 0.9 {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                };
                doc.raw(&format!(
                    r#"<ellipse cx="{ex:.2}" cy="{ey:.2}" rx="{rx:.2}" ry="{ry:.2}" transform="rotate({rot:.2} {ex:.2} {ey:.2})" fill="none" stroke="{colour}" stroke-width="1.5"{dash}/>"#
                ));
            }
        }
        for &p in pts {
            let (x, y) = view.px(p);
            doc.circle(x, y, r, &format!(r#"fill="{colour}" fill-opacity="0.6""#));
            if view.area.contains(&Rect::around(x, y, 0.0)) {
                doc.placer.block(Rect::around(x, y, r));
            }
        }
    }
    doc.raw("</g>");
    let (tx, ty) = view.px((0.0, 0.0));
    doc.raw(&format!(
        r#"<path id="marker-target-{clip}" d="M {:.2} {ty:.2} L {:.2} {ty:.2} M {tx:.2} {:.2} L {tx:.2} {:.2}" stroke="black" stroke-width="2"/>"#,
        tx - 8.0,
        tx + 8.0,
        ty - 8.0,
        ty + 8.0,
    ));
    doc.placer.block(Rect::around(tx, ty, 9.0));
}

/// Writes dispersion.svg: landing points (north, east in m, NED at the target) of the runs
/// that touched down, the target, the 50% (solid) and 99% (dashed) ellipses of the guided
/// landings and, when the outcomes have them, the unguided landings with their ellipses.
/// A legend beside the plot gives the semi-axes; with unguided landings an inset, in metres,
/// zooms on the guided landings, and a dashed rectangle marks its area on the main plot.
pub fn write_dispersion_svg(
    path: &Path,
    title: &str,
    outcomes: &[Outcome],
    summary: &Summary,
) -> Result<(), RecordError> {
    write_text(path, &dispersion_svg(title, outcomes, summary))
}

/// Most landing markers drawn per set (guided, unguided): beyond it the plot would only grow,
/// not show more, and the file would hold one element per run of a 100 000-run campaign.
pub const MAX_MARKERS: usize = 2000;

/// A set of landing points (north, east), m, of the runs that touched down, in run order:
/// how many there are, the corners of the box holding them all, and at most [`MAX_MARKERS`]
/// of them to draw, spread evenly over the run order so that the same campaign draws the same
/// points whatever its threads, slices or resumes.
struct Landings {
    count: usize,
    corners: Vec<(f64, f64)>,
    drawn: Vec<(f64, f64)>,
}

impl Landings {
    fn of(pts: impl Iterator<Item = (f64, f64)> + Clone) -> Self {
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let count = pts.clone().filter(finite).count();
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for (n, e) in pts.clone().filter(finite) {
            lo = (lo.0.min(n), lo.1.min(e));
            hi = (hi.0.max(n), hi.1.max(e));
        }
        let corners = if count == 0 { Vec::new() } else { vec![lo, hi] };
        // Landing i of n is drawn when floor(i M / n) steps: exactly M of them, evenly spaced.
        let m = MAX_MARKERS.min(count) as u128;
        let n = count.max(1) as u128;
        let drawn = pts
            .filter(finite)
            .enumerate()
            .filter(|&(i, _)| (i as u128 * m) / n != ((i as u128 + 1) * m) / n)
            .map(|(_, p)| p)
            .collect();
        Self {
            count,
            corners,
            drawn,
        }
    }

    fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The legend's line under the set's entry when only some of its landings are drawn.
    fn subset_note(&self) -> Option<String> {
        (self.drawn.len() < self.count)
            .then(|| format!("{} of {} drawn", self.drawn.len(), self.count))
    }
}

fn dispersion_svg(title: &str, outcomes: &[Outcome], summary: &Summary) -> String {
    let guided = Landings::of(
        outcomes
            .iter()
            .filter(|o| matches!(o.status, RunStatus::Landed | RunStatus::Unreachable))
            .map(|o| o.landing),
    );
    let unguided = Landings::of(outcomes.iter().filter_map(|o| o.baseline));
    let g_stats = summary.landing.as_ref();
    let u_stats = summary.baseline.as_ref().map(|b| &b.unguided);

    let mut doc = Doc::new(W, H);
    doc.text_at(W / 2.0, 28.0, title, TITLE, Align::Middle, "");
    let mut all = vec![(0.0, 0.0)];
    all.extend(guided.corners.iter().chain(&unguided.corners));
    all.extend(g_stats.map(|s| ellipse_extent(s, true)).unwrap_or_default());
    all.extend(
        u_stats
            .map(|s| ellipse_extent(s, false))
            .unwrap_or_default(),
    );
    let main = View::fit(MAIN, &all, false);
    main.axes(&mut doc, "clip-main");
    let with_inset = !unguided.is_empty() && !guided.is_empty();
    legend(&mut doc, &guided, &unguided, g_stats, u_stats, with_inset);

    draw_data(
        &mut doc,
        &main,
        "clip-main",
        &[
            Layer {
                pts: &unguided.drawn,
                stats: u_stats,
                colour: UNGUIDED,
                r: 2.0,
                empirical: false,
            },
            Layer {
                pts: &guided.drawn,
                stats: g_stats,
                colour: GUIDED,
                r: 2.5,
                empirical: true,
            },
        ],
    );
    let (tx, ty) = main.px((0.0, 0.0));
    if guided.is_empty() && unguided.is_empty() {
        doc.text_near(Rect::around(tx, ty, 9.0), "no landings", FONT, "");
    }
    if with_inset {
        let mut pts = vec![(0.0, 0.0)];
        pts.extend(&guided.corners);
        pts.extend(g_stats.map(|s| ellipse_extent(s, true)).unwrap_or_default());
        let inset = View::fit(INSET, &pts, true);
        // The inset's area on the main plot, at least 24 px so that it shows around the
        // target's 16 px cross.
        let (x0, y0) = main.px((inset.y.d1, inset.x.d0));
        let (x1, y1) = main.px((inset.y.d0, inset.x.d1));
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let half = ((x1 - x0) / 2.0).max(12.0);
        let zoom = Rect::around(cx, cy, half);
        doc.rect(
            &zoom,
            r##"id="zoom-area" fill="none" stroke="#555" stroke-width="1.2" stroke-dasharray="3 2""##,
        );
        doc.placer.block(zoom);
        doc.text_near(zoom, "inset", FONT, r##"fill="#555""##);
        doc.rect(&INSET, r##"id="inset-frame" fill="#fbfbfb""##);
        inset.axes(&mut doc, "clip-inset");
        doc.text_at(
            INSET.x0 - 55.0,
            INSET.y0 - 10.0,
            "inset: guided landings",
            FONT,
            Align::Start,
            "",
        );
        draw_data(
            &mut doc,
            &inset,
            "clip-inset",
            &[Layer {
                pts: &guided.drawn,
                stats: g_stats,
                colour: GUIDED,
                r: 2.0,
                empirical: true,
            }],
        );
    } else if g_stats.is_some() {
        doc.text_near(Rect::around(tx, ty, 9.0), "target", FONT, "");
    }
    doc.finish()
}

/// Semi-axes `a` x `b` (m) for the legend: in m, or both in km from `a` = 5 km on (where
/// the plot switches to km too).
fn fmt_axes(a: f64, b: f64) -> String {
    if a >= 5000.0 {
        format!("{:.1} x {:.1} km", a / 1000.0, b / 1000.0)
    } else {
        format!("{a:.0} x {b:.0} m")
    }
}

/// A distance in m, or in km from 5 km on, for the legend.
fn fmt_dist(m: f64) -> String {
    if m >= 5000.0 {
        format!("{:.1} km", m / 1000.0)
    } else {
        format!("{m:.0} m")
    }
}

/// The legend in the side column: marker, line style and semi-axes of each element.
fn legend(
    doc: &mut Doc,
    guided: &Landings,
    unguided: &Landings,
    g_stats: Option<&LandingStats>,
    u_stats: Option<&LandingStats>,
    with_inset: bool,
) {
    let (x, mut y) = (655.0, 58.0);
    let row = 19.0;
    let mut entry = |doc: &mut Doc, symbol: &str, text: &str| {
        doc.raw(
            &symbol
                .replace("{X}", &format!("{x}"))
                .replace("{Y}", &format!("{:.1}", y + row / 2.0)),
        );
        doc.text_at(x + 26.0, y + row / 2.0 + 4.0, text, FONT, Align::Start, "");
        y += row;
    };
    let dot = |c: &str| {
        format!(r#"<circle cx="{{X}}" cy="{{Y}}" r="4" fill="{c}" transform="translate(10 0)"/>"#)
    };
    let line = |c: &str, dash: &str| {
        format!(
            r#"<path d="M 0 0 L 20 0" stroke="{c}" stroke-width="1.5" {dash} transform="translate({{X}} {{Y}})"/>"#
        )
    };
    entry(
        doc,
        &dot(GUIDED),
        &format!("guided landings ({})", guided.count),
    );
    if let Some(note) = guided.subset_note() {
        entry(doc, "", &note);
    }
    if !unguided.is_empty() {
        entry(
            doc,
            &dot(UNGUIDED),
            &format!("unguided parachute ({})", unguided.count),
        );
        if let Some(note) = unguided.subset_note() {
            entry(doc, "", &note);
        }
    }
    entry(
        doc,
        r#"<path d="M 0 0 L 16 0 M 8 -8 L 8 8" stroke="black" stroke-width="2" transform="translate({X} {Y})"/>"#,
        "target",
    );
    if g_stats.is_some() {
        entry(doc, "", "ellipses, semi-axes:");
    }
    for (name, stats, colour) in [("guided", g_stats, GUIDED), ("unguided", u_stats, UNGUIDED)] {
        let Some(stats) = stats else { continue };
        for el in drawn_ellipses(stats, name == "guided") {
            let dash = if el.probability > 0.9 {
                r#"stroke-dasharray="6 4""#
            } else {
                ""
            };
            let (colour, kind) = if el.empirical {
                (EMPIRICAL, "holds")
            } else {
                (colour, "Gaussian")
            };
            entry(
                doc,
                &line(colour, dash),
                &format!(
                    "{name} {:.0}% {kind}: {}",
                    el.probability * 100.0,
                    fmt_axes(el.semi_major_m, el.semi_minor_m)
                ),
            );
        }
    }
    if with_inset {
        entry(
            doc,
            r##"<rect x="2" y="-6" width="16" height="12" fill="none" stroke="#555" stroke-dasharray="3 2" transform="translate({X} {Y})"/>"##,
            "area of the inset",
        );
    }
    if let Some(s) = g_stats {
        entry(
            doc,
            "",
            &format!("guided miss: median {}", fmt_dist(s.cep50_target_m)),
        );
    }
    let frame = Rect::new(x - 6.0, 50.0, W - 12.0 - (x - 6.0), y - 50.0 + 4.0);
    doc.rect(&frame, r##"fill="none" stroke="#999""##);
}
