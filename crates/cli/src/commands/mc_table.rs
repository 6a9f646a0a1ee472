//! The console table of `titan-sim mc`, `merge` and `rerun`: the campaign summary with the
//! 95% confidence interval of each headline statistic (`(95% CI lo-hi)`, or `(lo-hi)` after
//! the first on a line).

use std::cell::Cell;
use std::io::Write;
use std::path::Path;

use titan_sim::campaign::Summary;
use titan_sim::campaign::intervals::Interval;

use super::mc_stream::Failure;

/// Formats intervals as `lo-hi`, remembering whether any side was open (NaN: too few runs).
#[derive(Default)]
struct Ci {
    open: Cell<bool>,
}

impl Ci {
    /// `lo-hi` of `i` times `scale`, with `decimals` digits; `open` for a NaN side.
    fn fmt(&self, i: Interval, scale: f64, decimals: usize) -> String {
        let side = |v: f64| {
            if v.is_nan() {
                self.open.set(true);
                "open".to_owned()
            } else {
                format!("{:.*}", decimals, v * scale)
            }
        };
        format!("{}-{}", side(i[0]), side(i[1]))
    }

    /// An interval of metres in metres, one decimal.
    fn m(&self, i: Interval) -> String {
        self.fmt(i, 1.0, 1)
    }

    /// An interval of a fraction in percent, one decimal.
    fn pct(&self, i: Interval) -> String {
        self.fmt(i, 100.0, 1)
    }
}

pub(crate) fn print_table(
    summary: &Summary,
    failures: &[Failure],
    out: &Path,
) -> std::io::Result<()> {
    let mut o = std::io::stdout().lock();
    let ci = Ci::default();
    let c = &summary.status_counts;
    writeln!(
        o,
        "{}: {} runs (seed {}, runs {}..{})",
        summary.scenario, summary.runs, summary.seed, summary.run_start, summary.run_end
    )?;
    writeln!(
        o,
        "  status          landed {}, unreachable {}, diverged {}, timeout {}, error {}",
        c.landed, c.unreachable, c.diverged, c.timeout, c.error
    )?;
    if let Some(l) = &summary.landing {
        writeln!(
            o,
            "  mean landing    {:.1} m N, {:.1} m E",
            l.mean_north_m, l.mean_east_m
        )?;
        writeln!(
            o,
            "  CEP50           {:.1} m (95% CI {}) about the target, {:.1} m ({}) about the mean",
            l.cep50_target_m,
            ci.m(l.cep50_target_m_ci95),
            l.cep50_mean_m,
            ci.m(l.cep50_mean_m_ci95)
        )?;
        writeln!(
            o,
            "  R90 / R95 / R99 {:.1} ({}) / {:.1} ({}) / {:.1} ({}) m",
            l.r90_m,
            ci.m(l.r90_m_ci95),
            l.r95_m,
            ci.m(l.r95_m_ci95),
            l.r99_m,
            ci.m(l.r99_m_ci95)
        )?;
        writeln!(
            o,
            "  p95 / p99 miss  {:.1} / {:.1} m; within 100 m {:.1}% ({}%), within 1 km {:.1}% ({}%) of landings",
            l.r95_m,
            l.r99_m,
            l.within_100m_fraction * 100.0,
            ci.pct(l.within_100m_fraction_ci95),
            l.within_1km_fraction * 100.0,
            ci.pct(l.within_1km_fraction_ci95)
        )?;
        for e in &l.ellipses {
            writeln!(
                o,
                "  {:>3.0}% Gaussian  {:.1} x {:.1} m (semi-axes; {} x {}), major axis at {:.1} deg from north, holds {:.1}% of runs",
                e.probability * 100.0,
                e.semi_major_m,
                e.semi_minor_m,
                ci.m(e.semi_major_m_ci95),
                ci.m(e.semi_minor_m_ci95),
                e.azimuth_deg,
                e.fraction_inside * 100.0
            )?;
        }
        for e in &l.empirical_ellipses {
            writeln!(
                o,
                "  {:>3.0}% holds     {:.1} x {:.1} m (semi-axes; {} x {}), major axis at {:.1} deg, {:.1}% of runs inside",
                e.probability * 100.0,
                e.semi_major_m,
                e.semi_minor_m,
                ci.m(e.semi_major_m_ci95),
                ci.m(e.semi_minor_m_ci95),
                e.azimuth_deg,
                e.fraction_inside * 100.0
            )?;
        }
        writeln!(
            o,
            "  ellipses        `Gaussian`: the fitted normal's p-ellipse about the mean; `holds`: its robust shape scaled to hold p of the landings (docs/physics.md section 24)"
        )?;
    }
    writeln!(
        o,
        "  unreachable     {:.1}% (95% CI {}%) of all runs touched down with the GNC judging the target out of reach",
        summary.unreachable_fraction * 100.0,
        ci.pct(summary.unreachable_fraction_ci95)
    )?;
    if let Some(r) = &summary.landing_reachable {
        writeln!(
            o,
            "  reachable       {} landings: CEP50 {:.1} m ({}), R90 {:.1} m ({}), p99 {:.1} m",
            r.count,
            r.cep50_target_m,
            ci.m(r.cep50_target_m_ci95),
            r.r90_m,
            ci.m(r.r90_m_ci95),
            r.r99_m
        )?;
    }
    if let Some(b) = &summary.baseline {
        writeln!(
            o,
            "  unguided        CEP50 {:.1} km ({}) about the target, p95 / p99 {:.1} / {:.1} km, 99% ellipse {:.1} x {:.1} km",
            b.unguided.cep50_target_m / 1000.0,
            ci.fmt(b.unguided.cep50_target_m_ci95, 1e-3, 1),
            b.p95_miss_m / 1000.0,
            b.p99_miss_m / 1000.0,
            b.unguided.ellipses[3].semi_major_m / 1000.0,
            b.unguided.ellipses[3].semi_minor_m / 1000.0
        )?;
        writeln!(
            o,
            "  delivery error  reduced by {:.1} km (median miss, unguided minus guided)",
            b.delivery_error_reduction_m / 1000.0
        )?;
    }
    if ci.open.get() {
        writeln!(
            o,
            "  95% CIs         `open`: too few runs to bound that side (a two-sided R99 needs 299 landings, R90 29, CEP50 6)"
        )?;
    }
    if let Some(t) = &summary.timing {
        writeln!(
            o,
            "  timing          {:.1} s wall on {} thread{}, {:.1} ms CPU per run (p95 {:.1} ms), parallel efficiency {:.0}%{}",
            t.wall_s,
            t.threads,
            if t.threads == 1 { "" } else { "s" },
            t.cpu_per_run_mean_s * 1e3,
            t.cpu_per_run_p95_s * 1e3,
            t.parallel_efficiency * 100.0,
            match t.steal_fraction {
                // Below half a percent the host's share is noise, not worth a word.
                Some(s) if s >= 0.005 => format!(", host stole {:.0}% of the CPU time", s * 100.0),
                _ => String::new(),
            }
        )?;
    }
    for f in failures {
        writeln!(o, "  run {} {}: {}", f.run, f.status, f.reason)?;
    }
    writeln!(
        o,
        "  outputs         {}/{{runs.csv, summary.json, dispersion.svg, scenario.yaml, campaign.json, progress.json}}",
        out.display()
    )?;
    Ok(())
}
