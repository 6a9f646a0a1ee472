//! The plots checked as images: each SVG is rendered with resvg, with the font shipped in
//! tests/data/fonts (no system font), and every text's rendered box must lie inside the
//! canvas, hit no other text and no marker, and not cross a plot frame; the data must show
//! up as coloured pixels.
//!
//! Against the hand-placed labels of the first dispersion.svg these fail: the ellipse labels
//! were written over the landing dots and the target label, and the inset did not exist.
//!
//! Set `TITAN_SIM_PLOT_PNG_DIR` to also write the renderings there as PNG files.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, Node, Rect};
use titan_sim::RunStatus;
use titan_sim::campaign::svg::{
    MAX_MARKERS, SweepAxis, SweepMetric, write_dispersion_svg, write_sweep_svg,
};
use titan_sim::campaign::{Outcome, summarize};

/// A parsed and rendered SVG.
struct Rendered {
    tree: usvg::Tree,
    pixmap: Pixmap,
}

fn font_resolver() -> usvg::FontdbResolver {
    usvg::FontdbResolver::new(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fonts/DejaVuSans.ttf");
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(std::fs::read(&path).expect("the test font is in the repository"));
        // Every generic family resolves to the one font, whatever the SVG asks for.
        db.set_sans_serif_family("DejaVu Sans");
        db.set_serif_family("DejaVu Sans");
        db
    })
}

fn render(svg_path: &Path, name: &str) -> Rendered {
    let text = std::fs::read_to_string(svg_path).unwrap();
    let fonts = font_resolver();
    let resolvers = usvg::Resolvers {
        font: &fonts,
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(&text, &usvg::Options::default(), &resolvers).unwrap();
    let size = tree.size().to_int_size();
    let mut pixmap = Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(&tree, Transform::default(), &mut pixmap.as_mut());
    if let Some(dir) = std::env::var_os("TITAN_SIM_PLOT_PNG_DIR") {
        std::fs::create_dir_all(&dir).unwrap();
        pixmap
            .save_png(PathBuf::from(dir).join(format!("{name}.png")))
            .unwrap();
    }
    Rendered { tree, pixmap }
}

/// (text, rendered box) of every text node, in document order.
fn texts(g: &usvg::Group, out: &mut Vec<(String, Rect)>) {
    for n in g.children() {
        match n {
            Node::Group(g) => texts(g, out),
            Node::Text(t) => {
                let s: String = t.chunks().iter().map(|c| c.text()).collect();
                out.push((s, t.abs_bounding_box()));
            }
            _ => {}
        }
    }
}

/// Boxes of the markers: shapes at most 20 px wide and high that are not lines (landing
/// dots, the target's cross, line-plot markers, legend symbols), found by size so that the
/// check holds for any way of drawing them.
fn markers(g: &usvg::Group, out: &mut Vec<Rect>) {
    for n in g.children() {
        match n {
            Node::Group(g) => markers(g, out),
            Node::Path(p) => {
                if let Some(b) = p.abs_stroke_bounding_box() {
                    let small = b.width() <= 20.0 && b.height() <= 20.0;
                    if small && b.width() > 2.0 && b.height() > 2.0 {
                        out.push(b);
                    }
                }
            }
            _ => {}
        }
    }
}

/// Boxes of the plot frames: elements whose id starts with `frame`.
fn frames(g: &usvg::Group, out: &mut Vec<Rect>) {
    for n in g.children() {
        match n {
            Node::Group(g) => frames(g, out),
            Node::Path(p) if p.id().starts_with("frame") => out.extend(p.abs_bounding_box()),
            _ => {}
        }
    }
}

fn overlap(a: &Rect, b: &Rect) -> bool {
    // Half a pixel of tolerance: anti-aliased edges that touch are not an overlap.
    let e = 0.5;
    a.left() + e < b.right()
        && b.left() + e < a.right()
        && a.top() + e < b.bottom()
        && b.top() + e < a.bottom()
}

/// Asserts the label rules on the rendering; returns the texts.
fn check_labels(r: &Rendered, min_texts: usize) -> Vec<String> {
    let mut t = Vec::new();
    texts(r.tree.root(), &mut t);
    assert!(
        t.len() >= min_texts,
        "only {} texts rendered (font not found?)",
        t.len()
    );
    let size = r.tree.size();
    for (s, b) in &t {
        assert!(
            b.left() >= 0.0
                && b.top() >= 0.0
                && b.right() <= size.width()
                && b.bottom() <= size.height(),
            "text {s:?} at {b:?} leaves the {}x{} canvas",
            size.width(),
            size.height()
        );
    }
    for (i, (s, a)) in t.iter().enumerate() {
        for (u, b) in &t[i + 1..] {
            assert!(!overlap(a, b), "texts {s:?} {a:?} and {u:?} {b:?} overlap");
        }
    }
    let mut m = Vec::new();
    markers(r.tree.root(), &mut m);
    for (s, a) in &t {
        for b in &m {
            assert!(!overlap(a, b), "text {s:?} {a:?} covers a marker at {b:?}");
        }
    }
    let mut f = Vec::new();
    frames(r.tree.root(), &mut f);
    for (s, a) in &t {
        for b in &f {
            let inside = a.left() >= b.left()
                && a.right() <= b.right()
                && a.top() >= b.top()
                && a.bottom() <= b.bottom();
            assert!(
                inside || !overlap(a, b),
                "text {s:?} {a:?} crosses the frame {b:?}"
            );
        }
    }
    t.into_iter().map(|(s, _)| s).collect()
}

/// Pixels inside `r` (px) for which `pred(red, green, blue)` holds.
fn count_pixels(p: &Pixmap, r: Rect, pred: impl Fn(u8, u8, u8) -> bool) -> usize {
    let mut n = 0;
    for y in r.top().max(0.0) as u32..(r.bottom() as u32).min(p.height()) {
        for x in r.left().max(0.0) as u32..(r.right() as u32).min(p.width()) {
            let c = p.pixel(x, y).unwrap().demultiply();
            if pred(c.red(), c.green(), c.blue()) {
                n += 1;
            }
        }
    }
    n
}

fn blue(r: u8, g: u8, b: u8) -> bool {
    b as i32 > r as i32 + 60 && b as i32 > g as i32 + 20
}

fn bbox_of(r: &Rendered, id: &str) -> Rect {
    r.tree
        .node_by_id(id)
        .unwrap_or_else(|| panic!("no element {id}"))
        .abs_bounding_box()
        .expect("a visible element")
}

/// `n` landings of a Gaussian, (north, east) in m: mean (mn, me), sigmas along the axes of
/// azimuth `az_deg`.
fn gaussian(
    n: usize,
    seed: u64,
    mean: (f64, f64),
    sig: (f64, f64),
    az_deg: f64,
) -> Vec<(f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let (s, c) = az_deg.to_radians().sin_cos();
    (0..n)
        .map(|_| {
            let (u, v): (f64, f64) = (sig.0 * unit.sample(&mut rng), sig.1 * unit.sample(&mut rng));
            (mean.0 + u * c - v * s, mean.1 + u * s + v * c)
        })
        .collect()
}

fn outcomes(guided: &[(f64, f64)], unguided: Option<&[(f64, f64)]>) -> Vec<Outcome> {
    guided
        .iter()
        .enumerate()
        .map(|(i, &p)| Outcome {
            run: i as u64,
            status: if i % 17 == 3 {
                RunStatus::Unreachable
            } else {
                RunStatus::Landed
            },
            landing: p,
            baseline: unguided.map(|u| u[i]),
        })
        .collect()
}

fn dispersion(name: &str, o: &[Outcome]) -> Rendered {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dispersion.svg");
    let summary = summarize("test", 1, o, None);
    write_dispersion_svg(
        &path,
        &format!("{name}: {} runs, seed 1", o.len()),
        o,
        &summary,
    )
    .unwrap();
    render(&path, name)
}

#[test]
fn dispersion_labels_stay_apart_and_in_the_frame() {
    // A cluster biased east of the target, as with a steady wind the GNC underestimates.
    let g = gaussian(400, 1, (40.0, 120.0), (60.0, 20.0), 30.0);
    let r = dispersion("dispersion", &outcomes(&g, None));
    let t = check_labels(&r, 15);
    // The ellipses are named with their semi-axes (in the legend) and the target is named.
    assert!(t.iter().any(|s| s.starts_with("guided 50%")), "{t:?}");
    assert!(t.iter().any(|s| s.starts_with("guided 99%")), "{t:?}");
    assert!(t.iter().filter(|s| *s == "target").count() >= 1);
    // The landings show, and with no baseline there is no inset.
    assert!(
        count_pixels(
            &r.pixmap,
            Rect::from_xywh(80.0, 50.0, 540.0, 540.0).unwrap(),
            blue
        ) > 500
    );
    assert!(r.tree.node_by_id("inset-frame").is_none());
}

#[test]
fn dispersion_with_baseline_has_a_readable_inset() {
    let g = gaussian(300, 2, (-10.0, 15.0), (45.0, 25.0), 110.0);
    let u = gaussian(300, 3, (30_000.0, 55_000.0), (9_000.0, 4_000.0), 60.0);
    let r = dispersion("dispersion_baseline", &outcomes(&g, Some(&u)));
    let t = check_labels(&r, 15);
    assert!(t.iter().any(|s| s.starts_with("unguided 99%")), "{t:?}");
    assert!(
        t.iter().any(|s| s.contains("[m]")),
        "the inset is in metres: {t:?}"
    );
    assert!(
        t.iter().any(|s| s.contains("[km]")),
        "the main plot is in km: {t:?}"
    );
    // The guided landings fill the inset (not a dot): many blue pixels spread over it.
    let inset = bbox_of(&r, "inset-frame");
    let n = count_pixels(&r.pixmap, inset, blue);
    assert!(n > 1500, "{n} blue pixels in the inset");
    let half = |k: f32| {
        Rect::from_xywh(
            inset.left() + k * inset.width() / 2.0,
            inset.top(),
            inset.width() / 2.0,
            inset.height(),
        )
        .unwrap()
    };
    assert!(
        count_pixels(&r.pixmap, half(0.0), blue) > 200
            && count_pixels(&r.pixmap, half(1.0), blue) > 200
    );
    // The zoom area is marked on the main plot, around the target.
    let zoom = bbox_of(&r, "zoom-area");
    assert!(zoom.width() >= 9.0 && zoom.width() < 100.0, "{zoom:?}");
}

#[test]
fn dispersion_degenerate_cases_render() {
    // One landing; every landing at the target; no landing at all.
    let one = outcomes(&[(12.0, -7.0)], None);
    check_labels(&dispersion("dispersion_one", &one), 10);
    let same = outcomes(&[(0.0, 0.0); 20], Some(&[(500.0, 800.0); 20]));
    check_labels(&dispersion("dispersion_same", &same), 10);
    let none: Vec<Outcome> = (0..5)
        .map(|run| Outcome {
            run,
            status: RunStatus::Error,
            landing: (f64::NAN, f64::NAN),
            baseline: None,
        })
        .collect();
    let t = check_labels(&dispersion("dispersion_none", &none), 5);
    assert!(t.iter().any(|s| s == "no landings"), "{t:?}");
}

#[test]
fn a_long_campaign_draws_a_bounded_stated_subset_of_its_landings() {
    // 5 MAX_MARKERS runs with a baseline: each set is drawn as MAX_MARKERS markers, evenly
    // spread over the run order, while the statistics and the frame cover every run.
    let n = 5 * MAX_MARKERS;
    let mut g = gaussian(n, 4, (20.0, -30.0), (50.0, 30.0), 45.0);
    // One far landing that the subset skips (run 1 of every 5 is not drawn): the frame
    // must still hold it.
    g[1] = (3000.0, 0.0);
    let u = gaussian(n, 5, (20_000.0, 40_000.0), (8_000.0, 3_000.0), 70.0);
    let o = outcomes(&g, Some(&u));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dispersion.svg");
    let summary = summarize("test", 1, &o, None);
    write_dispersion_svg(&path, "long", &o, &summary).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    // Main plot: MAX_MARKERS guided + MAX_MARKERS unguided; inset: MAX_MARKERS guided; the
    // legend: two dots.
    let circles = text.matches("<circle ").count();
    assert_eq!(circles, 3 * MAX_MARKERS + 2, "{circles} circles");
    // The legend says how many of how many are drawn.
    for stated in [
        format!("guided landings ({n})"),
        format!("unguided parachute ({n})"),
    ] {
        assert!(text.contains(&stated), "`{stated}` not in the legend");
    }
    let note = format!(">{MAX_MARKERS} of {n} drawn<");
    assert_eq!(
        text.matches(&note).count(),
        2,
        "`{note}` not twice in the legend"
    );
    // The statistics are of every run.
    assert_eq!(summary.landing.as_ref().unwrap().count, n);
    // The same campaign draws the same file.
    let again = dir.path().join("again.svg");
    write_dispersion_svg(&again, "long", &o, &summary).unwrap();
    assert_eq!(std::fs::read(&again).unwrap(), text.as_bytes());
    // The inset is in metres and spans the far landing: its north axis reaches 3 km.
    let r = render(&path, "dispersion_long");
    let t = check_labels(&r, 15);
    assert!(
        t.iter().any(|s| s == "3000" || s == "3500"),
        "no tick near the far landing's 3 km in {t:?}"
    );
    // A campaign under the bound draws every landing and states the plain count.
    let few = outcomes(&g[..50], None);
    write_dispersion_svg(&path, "few", &few, &summarize("test", 1, &few, None)).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("guided landings (50)") && !text.contains(" drawn<"));
    assert_eq!(text.matches("<circle ").count(), 50 + 1);
}

fn sweep(name: &str, axes: &[SweepAxis], metrics: &[SweepMetric]) -> Rendered {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.svg");
    write_sweep_svg(&path, &format!("sweep {name}"), axes, metrics).unwrap();
    render(&path, name)
}

fn axis(name: &str, values: &[f64]) -> SweepAxis {
    SweepAxis {
        name: name.into(),
        values: values.to_vec(),
    }
}

fn metric(name: &str, unit: &str, values: Vec<f64>) -> SweepMetric {
    SweepMetric {
        name: name.into(),
        unit: unit.into(),
        values,
    }
}

#[test]
fn sweep_1d_small_multiples() {
    let a = [axis(
        "gnc.wind_prior_sigma_mps",
        &[0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0],
    )];
    let x = &a[0].values;
    let ms = [
        metric(
            "miss_p50",
            "m",
            x.iter().map(|v| 20.0 + 8.0 * v * v).collect(),
        ),
        metric(
            "miss_p99",
            "m",
            x.iter()
                .map(|v| if *v == 1.5 { f64::NAN } else { 80.0 + 30.0 * v })
                .collect(),
        ),
        metric("unreachable", "%", vec![2.0; 7]),
        metric(
            "flight_time",
            "s",
            x.iter().map(|v| 1200.0 - 10.0 * v).collect(),
        ),
    ];
    let r = sweep("sweep_1d", &a, &ms);
    let t = check_labels(&r, 30);
    for s in [
        "miss_p99 [m]",
        "unreachable [%]",
        "gnc.wind_prior_sigma_mps",
    ] {
        assert!(t.iter().any(|u| u == s), "{s} missing: {t:?}");
    }
    assert!(
        count_pixels(
            &r.pixmap,
            Rect::from_xywh(0.0, 0.0, 400.0, 340.0).unwrap(),
            blue
        ) > 100
    );
}

#[test]
fn sweep_2d_heat_maps() {
    let a = [
        axis("vehicle.mass_kg", &[20.0, 25.0, 30.0, 35.0]),
        axis("wind.scale", &[0.5, 1.0, 1.5, 2.0, 2.5]),
    ];
    let v: Vec<f64> = (0..20)
        .map(|k| {
            if k == 7 {
                f64::NAN
            } else {
                10.0 + (k * k) as f64 * 1.7
            }
        })
        .collect();
    let ms = [
        metric("miss_p99", "m", v),
        metric("unreachable", "%", vec![1.0; 20]),
    ];
    let r = sweep("sweep_2d", &a, &ms);
    let t = check_labels(&r, 40);
    assert!(t.iter().any(|s| s == "not available"), "{t:?}");
    // The cell values are written, and the hatched NaN cell is grey.
    assert!(t.iter().any(|s| s == "37.2"), "{t:?}");
    // Grid point 7 is (row 1, column 2): a 52 x 55 px cell of the 260 x 220 px map whose
    // top left corner is at (84, 78); its inside (bar the "n/a") is hatched grey.
    let cell = Rect::from_xywh(
        84.0 + 2.0 * 52.0 + 3.0,
        78.0 + 220.0 - 2.0 * 55.0 + 3.0,
        46.0,
        49.0,
    )
    .unwrap();
    let grey = |r: u8, g: u8, b: u8| r == g && g == b && (0x90..0xe0).contains(&r);
    let n = count_pixels(&r.pixmap, cell, grey);
    assert!(n > 46 * 49 / 2, "{n} grey pixels in the NaN cell");
    // The other cells are coloured.
    let coloured = |r: u8, g: u8, b: u8| r.abs_diff(g) > 30 || g.abs_diff(b) > 30;
    assert!(
        count_pixels(
            &r.pixmap,
            Rect::from_xywh(84.0, 78.0, 260.0, 220.0).unwrap(),
            coloured
        ) > 40_000
    );
}

#[test]
fn sweep_more_axes_one_line_per_combination() {
    let a = [
        axis("a.x", &[1.0, 2.0, 3.0, 4.0, 5.0]),
        axis("b.y", &[10.0, 20.0]),
        axis("c.z", &[0.1, 0.2, 0.3]),
    ];
    let v: Vec<f64> = (0..30)
        .map(|k| (k % 6) as f64 * 3.0 + (k / 6) as f64)
        .collect();
    let r = sweep(
        "sweep_3d",
        &a,
        &[metric("miss", "m", v.clone()), metric("time", "s", v)],
    );
    let t = check_labels(&r, 20);
    assert!(t.iter().any(|s| s == "y=20, z=0.3"), "{t:?}");
}

#[test]
fn sweep_degenerate_cases_render() {
    let one = [axis("p", &[3.0])];
    check_labels(
        &sweep(
            "sweep_one_point",
            &one,
            &[metric("m", "m", vec![5.0]), metric("n", "", vec![f64::NAN])],
        ),
        5,
    );
    let flat = [axis("p", &[1.0, 2.0]), axis("q", &[0.0])];
    check_labels(
        &sweep("sweep_2d_flat", &flat, &[metric("m", "m", vec![0.0, 0.0])]),
        5,
    );
    let many = [
        axis("p", &(0..30).map(f64::from).collect::<Vec<_>>()),
        axis(
            "q",
            &(0..40).map(|k| f64::from(k) * 1e-4).collect::<Vec<_>>(),
        ),
    ];
    check_labels(
        &sweep(
            "sweep_2d_dense",
            &many,
            &[metric("m", "m", (0..1200).map(f64::from).collect())],
        ),
        10,
    );
}

#[test]
fn sweep_rejects_a_grid_of_the_wrong_size() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.svg");
    let e = write_sweep_svg(
        &path,
        "t",
        &[axis("p", &[1.0, 2.0])],
        &[metric("m", "m", vec![1.0])],
    )
    .unwrap_err();
    assert!(
        e.message.contains("1 values for 2 grid points"),
        "{}",
        e.message
    );
    assert!(!path.exists());
}

/// Renders and checks the SVG named by `TITAN_SIM_RENDER_SVG` (a real campaign's plot, say),
/// written as given.png under `TITAN_SIM_PLOT_PNG_DIR`:
/// `cargo test -p titan-sim --test sim svg_plots -- --ignored`.
#[test]
#[ignore = "checks a file named in the environment"]
fn render_a_given_svg() {
    let Some(svg) = std::env::var_os("TITAN_SIM_RENDER_SVG") else {
        return;
    };
    check_labels(&render(Path::new(&svg), "given"), 1);
}
