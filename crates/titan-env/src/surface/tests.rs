//! Hand-computable answers for the surface map's queries.

use super::*;
use TerrainClass::{Featureless, Liquid, Textured};

/// A 4 x 4 grid of 1 km cells centred on the target: its western half (east < 0) textured,
/// its eastern half liquid.
fn half_liquid(outside: TerrainClass) -> SurfaceMap {
    let grid = Grid {
        south_m: -2000.0,
        west_m: -2000.0,
        cell_m: 1000.0,
        rows: 4,
        cols: 4,
    };
    let values = (0..16)
        .map(|k| if k % 4 < 2 { Textured } else { Liquid })
        .collect();
    SurfaceMap::from_rasters(Raster { grid, values }, None, outside).unwrap()
}

/// `got` is `expected` to rounding.
#[track_caller]
fn close(got: f64, expected: f64) {
    assert!((got - expected).abs() < 1e-12, "{got} against {expected}");
}

#[test]
fn class_codes_and_names() {
    for c in TerrainClass::ALL {
        assert_eq!(TerrainClass::from_code(c.code()), Some(c));
    }
    assert_eq!(
        TerrainClass::ALL.map(TerrainClass::code),
        [0, 1, 2],
        "codes 0, 1, 2"
    );
    assert_eq!(TerrainClass::from_code(3), None);
    assert_eq!(Liquid.name(), "liquid");
}

#[test]
fn the_default_is_textured_and_flat_everywhere() {
    let m = SurfaceMap::default();
    assert_eq!(m, SurfaceMap::uniform(Textured));
    assert_eq!(m.class_at(1e6, -3e5), Textured);
    assert_eq!(m.elevation_m(12.0, 7.0), 0.0);
    close(m.textured_fraction(0.0, 0.0, 500.0), 1.0);
    let lake = SurfaceMap::uniform(Liquid);
    assert_eq!(lake.class_at(0.0, 0.0), Liquid);
    assert_eq!(lake.textured_fraction(0.0, 0.0, 500.0), 0.0);
    assert!(lake.classes().is_none() && lake.elevation().is_none());
}

#[test]
fn class_at_reads_the_cell_and_the_outside_class_beyond() {
    let m = half_liquid(Featureless);
    assert_eq!(m.class_at(0.0, -1500.0), Textured);
    assert_eq!(m.class_at(1999.0, -0.5), Textured);
    assert_eq!(m.class_at(0.0, 0.0), Liquid, "cells are closed on the west");
    assert_eq!(m.class_at(-2000.0, 1999.0), Liquid, "and on the south");
    assert_eq!(m.class_at(2000.0, 0.0), Featureless, "open on the north");
    assert_eq!(m.class_at(0.0, 2000.0), Featureless, "and on the east");
    assert_eq!(m.class_at(0.0, -2500.0), Featureless);
    assert_eq!(m.class_at(f64::NAN, 0.0), Featureless);
    assert_eq!(m.class_at(0.0, f64::INFINITY), Featureless);
    assert_eq!(m.outside(), Featureless);
}

#[test]
fn footprint_fraction_of_the_half_liquid_raster() {
    let m = half_liquid(Featureless);
    // The whole raster: half of it textured.
    close(m.textured_fraction(0.0, 0.0, 2000.0), 0.5);
    // The central 2 x 2 km: half.
    close(m.textured_fraction(0.0, 0.0, 1000.0), 0.5);
    // The western half alone.
    close(m.textured_fraction(0.0, -1000.0, 1000.0), 1.0);
    // East -1500..500 m: 1.5 km textured, 0.5 km liquid; cells cut in half count by area.
    close(m.textured_fraction(-300.0, -500.0, 1000.0), 0.75);
    // East -3000..-1000 m: the western 1 km is outside (featureless), the eastern textured.
    close(m.textured_fraction(0.0, -2000.0, 1000.0), 0.5);
    // Half the footprint north of the raster, over textured cells: 0.5 of it textured.
    close(m.textured_fraction(2000.0, -1000.0, 1000.0), 0.5);
    // A quarter of it inside, at the north-west corner: 0.25.
    close(m.textured_fraction(2000.0, -2000.0, 1000.0), 0.25);
    // With textured ground outside, the outer parts count as textured.
    let t = half_liquid(Textured);
    close(t.textured_fraction(0.0, -2000.0, 1000.0), 1.0);
    close(t.textured_fraction(0.0, 0.0, 4000.0), 0.875);
    // All outside.
    close(m.textured_fraction(10_000.0, 0.0, 1000.0), 0.0);
    close(t.textured_fraction(10_000.0, 0.0, 1000.0), 1.0);
}

#[test]
fn small_degenerate_and_non_finite_footprints() {
    let m = half_liquid(Featureless);
    // Smaller than a cell and inside one: that cell's class.
    close(m.textured_fraction(500.0, -500.0, 10.0), 1.0);
    close(m.textured_fraction(500.0, 500.0, 10.0), 0.0);
    // Across the shoreline at east 0: 30 m of 40 m textured.
    let f = m.textured_fraction(500.0, -10.0, 20.0);
    assert!((f - 0.75).abs() < 1e-9, "{f}");
    // Zero or negative half width: the class at the centre.
    close(m.textured_fraction(0.0, -1.0, 0.0), 1.0);
    close(m.textured_fraction(0.0, 1.0, -5.0), 0.0);
    // Non-finite: the outside class's share.
    close(m.textured_fraction(f64::NAN, 0.0, 100.0), 0.0);
    close(m.textured_fraction(0.0, -1000.0, f64::INFINITY), 0.0);
    close(
        half_liquid(Textured).textured_fraction(0.0, 0.0, 1e300),
        1.0,
    );
}

/// A small deterministic generator for the comparison below.
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn footprint_fraction_matches_the_overlap_of_every_cell() {
    let grid = Grid {
        south_m: -350.0,
        west_m: 120.0,
        cell_m: 50.0,
        rows: 7,
        cols: 9,
    };
    let mut state = 7;
    let values = (0..grid.cells())
        .map(|_| TerrainClass::ALL[(lcg(&mut state) * 3.0) as usize])
        .collect();
    for outside in TerrainClass::ALL {
        let m = SurfaceMap::from_rasters(
            Raster {
                grid,
                values: Clone::clone(&values),
            },
            None,
            outside,
        )
        .unwrap();
        for _ in 0..300 {
            let n = -500.0 + 500.0 * lcg(&mut state);
            let e = 0.0 + 700.0 * lcg(&mut state);
            let hw = 1.0 + 200.0 * lcg(&mut state);
            // Brute force: the overlap of the footprint with every cell, the rest outside.
            let overlap = |a0: f64, a1: f64, b0: f64, b1: f64| (a1.min(b1) - a0.max(b0)).max(0.0);
            let mut textured = 0.0;
            let mut covered = 0.0;
            for row in 0..grid.rows {
                for col in 0..grid.cols {
                    let s = grid.south_m + row as f64 * grid.cell_m;
                    let w = grid.west_m + col as f64 * grid.cell_m;
                    let a = overlap(n - hw, n + hw, s, s + grid.cell_m)
                        * overlap(e - hw, e + hw, w, w + grid.cell_m);
                    covered += a;
                    if values[row * grid.cols + col] == Textured {
                        textured += a;
                    }
                }
            }
            let total = 4.0 * hw * hw;
            if outside == Textured {
                textured += total - covered;
            }
            let expected = textured / total;
            let got = m.textured_fraction(n, e, hw);
            assert!(
                (got - expected).abs() < 1e-9,
                "at ({n}, {e}) half width {hw}: {got} against {expected}"
            );
        }
    }
}

/// Elevations 2 x 3 on 10 m cells from (100, 200) m: row 0 (south) 0, 10, 20; row 1 30, 40, 50.
fn ramp() -> SurfaceMap {
    let classes = Raster {
        grid: Grid {
            south_m: -5000.0,
            west_m: -5000.0,
            cell_m: 5000.0,
            rows: 2,
            cols: 2,
        },
        values: vec![Textured; 4],
    };
    let elevation = Raster {
        grid: Grid {
            south_m: 100.0,
            west_m: 200.0,
            cell_m: 10.0,
            rows: 2,
            cols: 3,
        },
        values: vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0],
    };
    SurfaceMap::from_rasters(classes, Some(elevation), Textured).unwrap()
}

#[test]
fn elevation_is_bilinear_between_cell_centres() {
    let m = ramp();
    // Cell centres: exact.
    assert_eq!(m.elevation_m(105.0, 205.0), 0.0);
    assert_eq!(m.elevation_m(105.0, 225.0), 20.0);
    assert_eq!(m.elevation_m(115.0, 215.0), 40.0);
    // Midpoints between centres: the mean of the two, and of four.
    assert_eq!(m.elevation_m(105.0, 210.0), 5.0);
    assert_eq!(m.elevation_m(110.0, 205.0), 15.0);
    assert_eq!(m.elevation_m(110.0, 210.0), 20.0);
    assert_eq!(m.elevation_m(110.0, 220.0), 30.0);
    // A quarter of the way east of the first centre, on the southern row.
    assert_eq!(m.elevation_m(105.0, 207.5), 2.5);
}

#[test]
fn elevation_holds_the_edge_beyond_the_raster() {
    let m = ramp();
    // Within half a cell of the edge and beyond: the edge centres' values.
    assert_eq!(m.elevation_m(101.0, 205.0), 0.0);
    assert_eq!(m.elevation_m(-1e6, 205.0), 0.0);
    assert_eq!(m.elevation_m(1e6, 225.0), 50.0);
    assert_eq!(m.elevation_m(1e6, 1e6), 50.0);
    assert_eq!(m.elevation_m(-1e6, 210.0), 5.0, "bilinear along the edge");
    assert_eq!(m.elevation_m(110.0, f64::NEG_INFINITY), 15.0);
    assert!(m.elevation_m(f64::NAN, 0.0).is_nan());
    // A flat map has none.
    assert!(half_liquid(Textured).elevation().is_none());
    assert_eq!(half_liquid(Textured).elevation_m(0.0, 0.0), 0.0);
}

#[test]
fn height_above_ground_is_the_altitude_less_the_elevation() {
    let m = ramp();
    assert_eq!(m.height_above_ground_m(100.0, 115.0, 215.0), 60.0);
    assert_eq!(
        m.height_above_ground_m(2.5, 105.0, 207.5),
        0.0,
        "on the ground"
    );
    assert_eq!(
        m.height_above_ground_m(0.0, 115.0, 225.0),
        -50.0,
        "under it"
    );
    // Without an elevation raster the altitude itself, to the bit: a flat map moves no
    // touchdown.
    let flat = half_liquid(Textured);
    for alt in [1234.5678, 1e-300, -0.0, -7.25] {
        let h = flat.height_above_ground_m(alt, 3.0, -4.0);
        assert_eq!(h.to_bits(), alt.to_bits(), "{alt}");
    }
}

#[test]
fn a_one_cell_elevation_raster_is_flat_at_its_value() {
    let dem = Raster {
        grid: Grid {
            south_m: 0.0,
            west_m: 0.0,
            cell_m: 1.0,
            rows: 1,
            cols: 1,
        },
        values: vec![-250.0],
    };
    let classes = Raster {
        grid: dem.grid,
        values: vec![Liquid],
    };
    let m = SurfaceMap::from_rasters(classes, Some(dem), Featureless).unwrap();
    assert_eq!(m.elevation_m(0.5, 0.5), -250.0);
    assert_eq!(m.elevation_m(-40.0, 90.0), -250.0);
}

#[test]
fn bad_rasters_are_refused_naming_the_raster() {
    let grid = Grid {
        south_m: 0.0,
        west_m: 0.0,
        cell_m: 10.0,
        rows: 2,
        cols: 2,
    };
    let classes = |grid: Grid, n: usize| Raster {
        grid,
        values: vec![Textured; n],
    };
    let err = |c, e| {
        SurfaceMap::from_rasters(c, e, Textured)
            .unwrap_err()
            .to_string()
    };
    let e = err(classes(grid, 3), None);
    assert!(e.contains("classes") && e.contains("has 3 values"), "{e}");
    let e = err(
        classes(
            Grid {
                cell_m: 0.0,
                ..grid
            },
            4,
        ),
        None,
    );
    assert!(e.contains("classes.grid.cell_m"), "{e}");
    let e = err(
        classes(
            Grid {
                south_m: f64::NAN,
                ..grid
            },
            4,
        ),
        None,
    );
    assert!(e.contains("classes.grid.south_m"), "{e}");
    let e = err(classes(Grid { rows: 0, ..grid }, 0), None);
    assert!(e.contains("at least one row"), "{e}");
    let e = err(
        classes(
            Grid {
                cell_m: 1e308,
                ..grid
            },
            4,
        ),
        None,
    );
    assert!(e.contains("far corner"), "{e}");
    let dem = |values: Vec<f64>| Raster { grid, values };
    let e = err(classes(grid, 4), Some(dem(vec![0.0; 5])));
    assert!(e.contains("elevation") && e.contains("has 5 values"), "{e}");
    let e = err(classes(grid, 4), Some(dem(vec![0.0, 0.0, f64::NAN, 0.0])));
    assert!(
        e.contains("elevation") && e.contains("row 1, column 0"),
        "{e}"
    );
    let e = err(classes(grid, 4), Some(dem(vec![0.0, 3e4, 0.0, 0.0])));
    assert!(e.contains("within +-20000 m"), "{e}");
}

#[test]
fn debug_shows_the_grid_not_the_cells() {
    let text = format!("{:?}", half_liquid(Liquid));
    assert!(
        text.contains("[16 values]") && text.contains("cell_m: 1000.0"),
        "{text}"
    );
}
