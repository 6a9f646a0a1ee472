//! The console table and the markdown (sensitivity.md) of `titan-sim sensitivity`: the same
//! rows, aligned for a terminal or as markdown tables.

use std::io::Write;
use std::path::Path;

use titan_sim::campaign::intervals::Interval;
use titan_sim::campaign::pick_freeze::{Method, OutputSensitivity, PROCESSES, Sensitivity};

/// A block of the report: a line of text, or a table (header and rows).
enum Block {
    Line(String),
    Table(Vec<&'static str>, Vec<Vec<String>>),
}

fn ci(i: Interval) -> String {
    let side = |v: f64| {
        if v.is_finite() {
            format!("{v:.2}")
        } else {
            "open".to_owned()
        }
    };
    format!("[{}, {}]", side(i[0]), side(i[1]))
}

fn header(name: &str, s: &Sensitivity) -> String {
    match s.method {
        Method::Srrc => format!(
            "{name}: rank regression (SRRC) on {} runs of the campaign with seed {} \
             ({} left out: did not touch down); 95% bootstrap intervals of {} resamples",
            s.runs_flown, s.seed, s.dropped, s.bootstrap
        ),
        Method::Sobol => format!(
            "{name}: Sobol indices by a pick-freeze design, seed {}: {} input groups \
             ({PROCESSES}: the large-scale wind, turbulence, sensor noise and navigation fixes \
             of the run index), ({} + 2) x {} = {} runs ({} design rows left out: a run did \
             not touch down); 95% bootstrap intervals of {} resamples",
            s.seed,
            s.groups.len(),
            s.groups.len(),
            s.base_rows,
            s.runs_flown,
            s.dropped,
            s.bootstrap
        ),
    }
}

/// The sentence naming the largest and the next contributor, and the ratio between them.
fn answer(o: &OutputSensitivity) -> String {
    let ranked: Vec<(String, f64, Interval, &str)> = match &o.sobol {
        Some(s) => s
            .inputs
            .iter()
            .map(|r| (r.input.clone(), r.total, r.total_ci95, "S_T"))
            .collect(),
        None => o
            .srrc
            .inputs
            .iter()
            .map(|r| {
                let [a, b] = r.srrc_ci95;
                let sq = [a * a, b * b];
                let lo = if a <= 0.0 && b >= 0.0 {
                    0.0
                } else {
                    sq[0].min(sq[1])
                };
                (
                    r.input.clone(),
                    r.rank_variance_share,
                    [lo, sq[0].max(sq[1])],
                    "SRRC^2",
                )
            })
            .collect(),
    };
    match ranked.as_slice() {
        [] => String::new(),
        [(n, v, i, what)] => format!("{}: {n} alone ({what} {v:.2} {}).", o.output, ci(*i)),
        [(n1, v1, i1, what), (n2, v2, i2, _), ..] => format!(
            "{}: largest {n1} ({what} {v1:.2} {}), then {n2} ({what} {v2:.2} {}): {:.1} times \
             as large.",
            o.output,
            ci(*i1),
            ci(*i2),
            v1 / v2
        ),
    }
}

fn blocks(name: &str, s: &Sensitivity) -> Vec<Block> {
    let mut b = vec![Block::Line(header(name, s))];
    for o in &s.outputs {
        b.push(Block::Line(format!(
            "{} (standard deviation {:.1} m)",
            o.output, o.std_m
        )));
        if let Some(sobol) = &o.sobol {
            b.push(Block::Table(
                vec!["input group", "S_1", "S_1 95% CI", "S_T", "S_T 95% CI"],
                sobol
                    .inputs
                    .iter()
                    .map(|r| {
                        vec![
                            r.input.clone(),
                            format!("{:.3}", r.first_order),
                            ci(r.first_order_ci95),
                            format!("{:.3}", r.total),
                            ci(r.total_ci95),
                        ]
                    })
                    .collect(),
            ));
            b.push(Block::Line(format!(
                "sum of S_1 {:.2} over {} design rows",
                sobol.sum_first_order, sobol.rows
            )));
        }
        b.push(Block::Table(
            vec!["input", "SRRC", "SRRC 95% CI", "SRRC^2"],
            o.srrc
                .inputs
                .iter()
                .map(|r| {
                    vec![
                        r.input.clone(),
                        format!("{:+.3}", r.srrc),
                        ci(r.srrc_ci95),
                        format!("{:.3}", r.rank_variance_share),
                    ]
                })
                .collect(),
        ));
        b.push(Block::Line(format!(
            "R^2 of the rank regression {:.2} {} over {} runs",
            o.srrc.r2,
            ci(o.srrc.r2_ci95),
            o.srrc.rows
        )));
        b.push(Block::Line(answer(o)));
    }
    b
}

/// Prints the report to stdout, with where its files are.
pub(crate) fn print_table(name: &str, s: &Sensitivity, out: &Path) -> std::io::Result<()> {
    let mut o = std::io::stdout().lock();
    for block in blocks(name, s) {
        match block {
            Block::Line(l) => writeln!(o, "{l}")?,
            Block::Table(head, rows) => {
                let widths: Vec<usize> = (0..head.len())
                    .map(|c| {
                        rows.iter()
                            .map(|r| r[c].len())
                            .chain([head[c].len()])
                            .max()
                            .unwrap_or(0)
                    })
                    .collect();
                let line = |cells: Vec<&str>| {
                    let mut l = String::from(" ");
                    for (c, cell) in cells.iter().enumerate() {
                        if c == 0 {
                            l.push_str(&format!(" {cell:<w$}", w = widths[c]));
                        } else {
                            l.push_str(&format!("  {cell:>w$}", w = widths[c]));
                        }
                    }
                    l
                };
                writeln!(o, "{}", line(head.clone()))?;
                for r in &rows {
                    writeln!(o, "{}", line(r.iter().map(String::as_str).collect()))?;
                }
            }
        }
    }
    writeln!(
        o,
        "wrote {}/summary.json (sensitivity), tornado.svg, sensitivity.md",
        out.display()
    )
}

/// The report as markdown (sensitivity.md).
pub(crate) fn markdown(name: &str, s: &Sensitivity) -> String {
    let mut m = String::new();
    for block in blocks(name, s) {
        match block {
            Block::Line(l) => {
                m.push_str(&l);
                m.push_str("\n\n");
            }
            Block::Table(head, rows) => {
                m.push_str(&format!("| {} |\n", head.join(" | ")));
                m.push_str(&format!(
                    "|{}\n",
                    head.iter()
                        .enumerate()
                        .map(|(c, _)| if c == 0 { "---|" } else { "---:|" })
                        .collect::<String>()
                ));
                for r in rows {
                    m.push_str(&format!("| {} |\n", r.join(" | ")));
                }
                m.push('\n');
            }
        }
    }
    m
}
