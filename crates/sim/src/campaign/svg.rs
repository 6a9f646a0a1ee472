//! `dispersion.svg`: the landing points of a campaign, its 50% and 99% ellipses and, when
//! flown, the unguided landings, drawn by hand as SVG text (no plotting dependency).

use std::fmt::Write as _;
use std::path::Path;

use super::output::write_text;
use super::{Outcome, Summary};
use crate::RunStatus;
use crate::record::RecordError;

/// Writes dispersion.svg: landing points, target, 50% and 99% ellipses (probability written on
/// each) and, when given, the unguided landings; axes east/north in km.
pub fn write_dispersion_svg(
    path: &Path,
    title: &str,
    outcomes: &[Outcome],
    summary: &Summary,
) -> Result<(), RecordError> {
    let guided: Vec<(f64, f64)> = outcomes
        .iter()
        .filter(|o| matches!(o.status, RunStatus::Landed | RunStatus::Unreachable))
        .map(|o| o.landing)
        .collect();
    let unguided: Vec<(f64, f64)> = outcomes.iter().filter_map(|o| o.baseline).collect();
    // Plot extent in km (east on x, north on y), square, with the target included.
    let mut xs: Vec<f64> = vec![0.0];
    let mut ys: Vec<f64> = vec![0.0];
    for &(n, e) in guided.iter().chain(&unguided) {
        xs.push(e / 1000.0);
        ys.push(n / 1000.0);
    }
    if let Some(l) = &summary.landing {
        for el in &l.ellipses {
            let r = el.semi_major_m / 1000.0;
            xs.extend([l.mean_east_m / 1000.0 - r, l.mean_east_m / 1000.0 + r]);
            ys.extend([l.mean_north_m / 1000.0 - r, l.mean_north_m / 1000.0 + r]);
        }
    }
    let (xmin, xmax) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (ymin, ymax) = ys
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let span = (xmax - xmin).max(ymax - ymin).max(0.02) * 1.1;
    let (cx, cy) = ((xmin + xmax) / 2.0, (ymin + ymax) / 2.0);
    let (x0, y0) = (cx - span / 2.0, cy - span / 2.0);
    let (w, h, m) = (640.0, 640.0, 70.0);
    let sx = |e_km: f64| m + (e_km - x0) / span * (w - 2.0 * m);
    let sy = |n_km: f64| h - m - (n_km - y0) / span * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
        w / 2.0,
        xml_escape(title)
    );
    // Axes with ticks.
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{m}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        w - 2.0 * m,
        h - 2.0 * m
    );
    let step = nice_step(span / 6.0);
    let mut t = (x0 / step).ceil() * step;
    while t <= x0 + span {
        let x = sx(t);
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="black"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"#,
            h - m,
            h - m + 5.0,
            h - m + 18.0,
            fmt_tick(t, step)
        );
        t += step;
    }
    let mut t = (y0 / step).ceil() * step;
    while t <= y0 + span {
        let y = sy(t);
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{y:.1}" x2="{m}" y2="{y:.1}" stroke="black"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"#,
            m - 5.0,
            m - 8.0,
            y + 4.0,
            fmt_tick(t, step)
        );
        t += step;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">east of target [km]</text>"#,
        w / 2.0,
        h - 25.0
    );
    let _ = writeln!(
        s,
        r#"<text x="20" y="{}" text-anchor="middle" transform="rotate(-90 20 {})">north of target [km]</text>"#,
        h / 2.0,
        h / 2.0
    );
    for &(n, e) in &unguided {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="2" fill="#d62728" fill-opacity="0.5"/>"##,
            sx(e / 1000.0),
            sy(n / 1000.0)
        );
    }
    if let Some(l) = &summary.landing {
        for el in l
            .ellipses
            .iter()
            .filter(|e| e.probability == 0.5 || e.probability == 0.99)
        {
            let px_per_km = (w - 2.0 * m) / span;
            let (rx, ry) = (
                el.semi_major_m / 1000.0 * px_per_km,
                el.semi_minor_m / 1000.0 * px_per_km,
            );
            let (ex, ey) = (sx(l.mean_east_m / 1000.0), sy(l.mean_north_m / 1000.0));
            // Major axis at azimuth from north: in screen coordinates (x east, y down) the
            // rotation from the +x axis is azimuth - 90 deg.
            let rot = el.azimuth_deg - 90.0;
            let _ = writeln!(
                s,
                r##"<ellipse cx="{ex:.1}" cy="{ey:.1}" rx="{rx:.2}" ry="{ry:.2}" transform="rotate({rot:.2} {ex:.1} {ey:.1})" fill="none" stroke="#2ca02c" stroke-width="1.5"/>"##
            );
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" fill="#2ca02c">{:.0}% ellipse (semi-axes {:.0} x {:.0} m)</text>"##,
                ex + rx.max(ry).min(w) * 0.3 + 6.0,
                if el.probability > 0.9 {
                    ey - 10.0
                } else {
                    ey + 18.0
                },
                el.probability * 100.0,
                el.semi_major_m,
                el.semi_minor_m
            );
        }
    }
    for &(n, e) in &guided {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#1f77b4" fill-opacity="0.7"/>"##,
            sx(e / 1000.0),
            sy(n / 1000.0)
        );
    }
    let (tx, ty) = (sx(0.0), sy(0.0));
    let _ = writeln!(
        s,
        r#"<path d="M {} {ty:.1} L {} {ty:.1} M {tx:.1} {} L {tx:.1} {}" stroke="black" stroke-width="2"/><text x="{}" y="{}">target</text>"#,
        tx - 8.0,
        tx + 8.0,
        ty - 8.0,
        ty + 8.0,
        tx + 10.0,
        ty + 14.0
    );
    let _ = writeln!(
        s,
        r##"<circle cx="{}" cy="46" r="4" fill="#1f77b4"/><text x="{}" y="50">guided landings ({})</text>"##,
        m + 10.0,
        m + 20.0,
        guided.len()
    );
    if !unguided.is_empty() {
        let _ = writeln!(
            s,
            r##"<circle cx="{}" cy="46" r="4" fill="#d62728"/><text x="{}" y="50">unguided parachute ({})</text>"##,
            m + 230.0,
            m + 240.0,
            unguided.len()
        );
    }
    let _ = writeln!(s, "</svg>");
    write_text(path, &s)
}

fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    mag * if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!(
        "{:.*}",
        decimals,
        if v.abs() < step * 1e-6 { 0.0 } else { v }
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
