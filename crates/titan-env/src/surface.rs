//! The surface under the descent: terrain classes and an optional elevation model, on regular
//! grids in the horizontal plane of the target NED frame.
//!
//! A descent camera's terrain-relative navigation (TRN) can fix the position only over
//! [`TerrainClass::Textured`] ground: over liquid (Titan's lakes and seas) or featureless
//! ground (dune fields, plains) it finds nothing to match. [`SurfaceMap`] answers the questions
//! a flight loop asks of that map, in O(1) and without allocating: the class under a point
//! ([`SurfaceMap::class_at`]), the share of textured ground in a square camera footprint
//! ([`SurfaceMap::textured_fraction`], from a summed-area table built once) and the ground's
//! elevation ([`SurfaceMap::elevation_m`], bilinear).
//!
//! Coordinates are metres north and east of the target in the target NED frame (x north,
//! y east); the map is flat in that plane (the curvature of Titan's sphere is in the
//! altitude, [`crate::frame`], not in the map). Elevations are metres above the reference
//! sphere.

use std::fmt;

use crate::error::{EnvError, check_finite, check_positive};

/// The largest elevation magnitude a map may hold, m above or below the reference sphere
/// (20 km; Titan's highest known peaks rise about 3.3 km, its seas lie a few hundred metres
/// below the mean radius).
pub const MAX_ELEVATION_M: f64 = 20_000.0;

/// What a descent camera sees on a patch of ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum TerrainClass {
    /// Ground with features a camera can match against the map (code 0): TRN fixes here.
    #[default]
    Textured = 0,
    /// Dry ground without matchable features (code 1): dune fields, plains.
    Featureless = 1,
    /// A lake or sea surface (code 2).
    Liquid = 2,
}

impl TerrainClass {
    /// Every class, in code order.
    pub const ALL: [Self; 3] = [Self::Textured, Self::Featureless, Self::Liquid];

    /// The class's code in map files: 0 textured, 1 featureless, 2 liquid.
    #[inline]
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The class of map code `code` (0, 1 or 2), None for any other code.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Textured),
            1 => Some(Self::Featureless),
            2 => Some(Self::Liquid),
            _ => None,
        }
    }

    /// The class's name in scenario files: `textured`, `featureless` or `liquid`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Textured => "textured",
            Self::Featureless => "featureless",
            Self::Liquid => "liquid",
        }
    }
}

/// A regular grid of square cells in the target NED horizontal plane, rows along north and
/// columns along east.
///
/// Cell (row, col) covers north in `[south_m + row cell_m, south_m + (row + 1) cell_m)` and
/// east in `[west_m + col cell_m, west_m + (col + 1) cell_m)` (m), so row 0 is the
/// southernmost and column 0 the westernmost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// North coordinate of the grid's southern edge (its lower-left corner), m, NED at the
    /// target.
    pub south_m: f64,
    /// East coordinate of the grid's western edge (its lower-left corner), m, NED at the
    /// target.
    pub west_m: f64,
    /// Side of a square cell, m.
    pub cell_m: f64,
    /// Number of rows (cells along north).
    pub rows: usize,
    /// Number of columns (cells along east).
    pub cols: usize,
}

impl Grid {
    /// Number of cells, rows x cols (saturating).
    pub fn cells(&self) -> usize {
        self.rows.saturating_mul(self.cols)
    }

    /// North coordinate of the grid's northern edge, m, NED at the target.
    pub fn north_m(&self) -> f64 {
        self.south_m + self.rows as f64 * self.cell_m
    }

    /// East coordinate of the grid's eastern edge, m, NED at the target.
    pub fn east_m(&self) -> f64 {
        self.west_m + self.cols as f64 * self.cell_m
    }

    /// The index `row * cols + col` of the cell holding the point `north_m`, `east_m` (m, NED
    /// at the target), None outside the grid (and for a NaN coordinate).
    #[inline]
    pub fn cell_index(&self, north_m: f64, east_m: f64) -> Option<usize> {
        let y = (north_m - self.south_m) / self.cell_m;
        let x = (east_m - self.west_m) / self.cell_m;
        // Written so that NaN fails the test.
        if y >= 0.0 && y < self.rows as f64 && x >= 0.0 && x < self.cols as f64 {
            Some((y as usize).min(self.rows - 1) * self.cols + (x as usize).min(self.cols - 1))
        } else {
            None
        }
    }

    fn validate(&self, raster: &'static str) -> Result<(), EnvError> {
        check_finite(format!("{raster}.grid.south_m"), self.south_m)?;
        check_finite(format!("{raster}.grid.west_m"), self.west_m)?;
        check_positive(format!("{raster}.grid.cell_m"), self.cell_m)?;
        if self.rows == 0 || self.cols == 0 {
            return Err(EnvError::InvalidRaster {
                raster,
                reason: format!(
                    "needs at least one row and one column, got {} x {}",
                    self.rows, self.cols
                ),
            });
        }
        if !(self.north_m().is_finite() && self.east_m().is_finite()) {
            return Err(EnvError::InvalidRaster {
                raster,
                reason: "its far corner is not finite".to_owned(),
            });
        }
        Ok(())
    }
}

/// Values on a [`Grid`], row-major from the south-west corner: `values[row * cols + col]` is
/// cell (row, col), row 0 the southernmost and column 0 the westernmost.
#[derive(Clone, PartialEq)]
pub struct Raster<T> {
    /// Where the cells lie.
    pub grid: Grid,
    /// One value per cell, `grid.rows * grid.cols` of them.
    pub values: Vec<T>,
}

impl<T> Raster<T> {
    /// The value of cell (`row`, `col`) (row 0 southernmost, column 0 westernmost); panics
    /// outside the grid.
    pub fn get(&self, row: usize, col: usize) -> &T {
        assert!(row < self.grid.rows && col < self.grid.cols, "cell outside");
        &self.values[row * self.grid.cols + col]
    }

    fn check_size(&self, raster: &'static str) -> Result<(), EnvError> {
        self.grid.validate(raster)?;
        let needed = self.grid.cells();
        if self.values.len() != needed {
            return Err(EnvError::InvalidRaster {
                raster,
                reason: format!(
                    "has {} values, its {} x {} grid needs {needed}",
                    self.values.len(),
                    self.grid.rows,
                    self.grid.cols
                ),
            });
        }
        Ok(())
    }
}

impl<T> fmt::Debug for Raster<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The values can be millions of cells: show the grid only.
        f.debug_struct("Raster")
            .field("grid", &self.grid)
            .field("values", &format_args!("[{} values]", self.values.len()))
            .finish()
    }
}

/// Terrain classes and an optional elevation model of the ground about the target.
///
/// Outside the class raster every point has the class [`SurfaceMap::outside`]; outside the
/// elevation raster the elevation of its nearest edge is held; without one the ground is flat
/// at elevation 0 (the reference sphere). The default is [`SurfaceMap::uniform`] of
/// [`TerrainClass::Textured`]: textured and flat everywhere.
///
/// Every query is O(1) and allocates nothing. Clone it behind an `Arc` where many runs share
/// one map: the rasters are not small.
#[derive(Clone, PartialEq)]
pub struct SurfaceMap {
    classes: Option<Raster<TerrainClass>>,
    /// Summed-area table of the textured cells: `(rows + 1) x (cols + 1)`, entry
    /// `j * (cols + 1) + i` the number of textured cells with row < j and col < i.
    textured_sum: Vec<u32>,
    elevation: Option<Raster<f64>>,
    outside: TerrainClass,
}

impl Default for SurfaceMap {
    fn default() -> Self {
        Self::uniform(TerrainClass::Textured)
    }
}

impl fmt::Debug for SurfaceMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SurfaceMap")
            .field("classes", &self.classes)
            .field("elevation", &self.elevation)
            .field("outside", &self.outside)
            .finish_non_exhaustive()
    }
}

impl SurfaceMap {
    /// The same class `class` everywhere, flat at elevation 0 m.
    pub fn uniform(class: TerrainClass) -> Self {
        Self {
            classes: None,
            textured_sum: Vec::new(),
            elevation: None,
            outside: class,
        }
    }

    /// A map of the class raster `classes`, the optional elevation raster `elevation` (m
    /// above the reference sphere, on its own grid or the same one) and the class `outside`
    /// assumed beyond the class raster. Refused, naming the raster and what is wrong: a grid
    /// with a non-finite corner, a cell size not finite and > 0, no rows or columns, more
    /// than `u32::MAX` class cells, a value count other than rows x cols, or an elevation not
    /// finite or beyond [`MAX_ELEVATION_M`].
    pub fn from_rasters(
        classes: Raster<TerrainClass>,
        elevation: Option<Raster<f64>>,
        outside: TerrainClass,
    ) -> Result<Self, EnvError> {
        classes.check_size("classes")?;
        if u32::try_from(classes.values.len()).is_err() {
            return Err(EnvError::InvalidRaster {
                raster: "classes",
                reason: format!("has {} cells, at most {}", classes.values.len(), u32::MAX),
            });
        }
        if let Some(e) = &elevation {
            e.check_size("elevation")?;
            if let Some(k) = e
                .values
                .iter()
                .position(|z| !(z.is_finite() && z.abs() <= MAX_ELEVATION_M))
            {
                return Err(EnvError::InvalidRaster {
                    raster: "elevation",
                    reason: format!(
                        "cell (row {}, column {}) = {} m: must be finite and within \
                         +-{MAX_ELEVATION_M} m",
                        k / e.grid.cols,
                        k % e.grid.cols,
                        e.values[k]
                    ),
                });
            }
        }
        let textured_sum = summed_area(&classes);
        Ok(Self {
            classes: Some(classes),
            textured_sum,
            elevation,
            outside,
        })
    }

    /// The class assumed outside the class raster (everywhere for a uniform map).
    pub fn outside(&self) -> TerrainClass {
        self.outside
    }

    /// The class raster, None for a uniform map.
    pub fn classes(&self) -> Option<&Raster<TerrainClass>> {
        self.classes.as_ref()
    }

    /// The elevation raster (m above the reference sphere), None for a flat map.
    pub fn elevation(&self) -> Option<&Raster<f64>> {
        self.elevation.as_ref()
    }

    /// The class of the ground at `north_m`, `east_m` (m, NED at the target): the class of the
    /// cell holding the point (cells are closed on their south and west sides), or
    /// [`SurfaceMap::outside`] beyond the raster and for a NaN coordinate.
    #[inline]
    pub fn class_at(&self, north_m: f64, east_m: f64) -> TerrainClass {
        match &self.classes {
            Some(r) => r
                .grid
                .cell_index(north_m, east_m)
                .map_or(self.outside, |k| r.values[k]),
            None => self.outside,
        }
    }

    /// Elevation of the ground at `north_m`, `east_m` (m, NED at the target), m above the
    /// reference sphere: bilinear between the elevation raster's cell centres (exact at a
    /// centre), the nearest edge's value held beyond the outermost centres, 0 without an
    /// elevation raster. NaN for a NaN coordinate.
    #[inline]
    pub fn elevation_m(&self, north_m: f64, east_m: f64) -> f64 {
        let Some(r) = &self.elevation else {
            return 0.0;
        };
        let g = &r.grid;
        let lerp_index = |offset_m: f64, n: usize| {
            let u = (offset_m / g.cell_m - 0.5).clamp(0.0, (n - 1) as f64);
            let lo = (u as usize).min(n - 1);
            (lo, (lo + 1).min(n - 1), u - lo as f64)
        };
        let (j0, j1, fy) = lerp_index(north_m - g.south_m, g.rows);
        let (i0, i1, fx) = lerp_index(east_m - g.west_m, g.cols);
        let z = |j: usize, i: usize| r.values[j * g.cols + i];
        let south = (1.0 - fx) * z(j0, i0) + fx * z(j0, i1);
        let north = (1.0 - fx) * z(j1, i0) + fx * z(j1, i1);
        (1.0 - fy) * south + fy * north
    }

    /// Height above the ground, m, of a point at the spherical altitude `altitude_m` (m above
    /// the reference sphere) over `north_m`, `east_m` (m, NED at the target): the altitude
    /// less [`SurfaceMap::elevation_m`] there. Exactly `altitude_m` without an elevation
    /// raster, so that a flat map changes no result by a bit. What a run touches down on
    /// (height zero) and a radar altimeter ranges to.
    #[inline]
    pub fn height_above_ground_m(&self, altitude_m: f64, north_m: f64, east_m: f64) -> f64 {
        altitude_m - self.elevation_m(north_m, east_m)
    }

    /// The share of textured ground, in [0, 1], in the square footprint of half width
    /// `half_width_m` (m) centred at `north_m`, `east_m` (m, NED at the target), sides along
    /// north and east: what a nadir camera's TRN can match.
    ///
    /// Area-weighted and exact to rounding: a cell the footprint covers in part counts by the
    /// part it covers (the summed-area table, built once, is integrated bilinearly inside a
    /// cell), and the part of the footprint beyond the class raster counts as
    /// [`SurfaceMap::outside`]. A half width of zero or less gives the class at the centre
    /// (1 if textured, else 0); a NaN or infinite argument gives the outside class's share.
    #[inline]
    pub fn textured_fraction(&self, north_m: f64, east_m: f64, half_width_m: f64) -> f64 {
        let textured = |c: TerrainClass| {
            if c == TerrainClass::Textured {
                1.0
            } else {
                0.0
            }
        };
        let outside = textured(self.outside);
        let Some(r) = &self.classes else {
            return outside;
        };
        if !(north_m.is_finite() && east_m.is_finite() && half_width_m.is_finite()) {
            return outside;
        }
        if half_width_m <= 0.0 {
            return textured(self.class_at(north_m, east_m));
        }
        let g = &r.grid;
        // The footprint in cell units from the grid's south-west corner.
        let (x0, x1) = (
            (east_m - half_width_m - g.west_m) / g.cell_m,
            (east_m + half_width_m - g.west_m) / g.cell_m,
        );
        let (y0, y1) = (
            (north_m - half_width_m - g.south_m) / g.cell_m,
            (north_m + half_width_m - g.south_m) / g.cell_m,
        );
        let area = (x1 - x0) * (y1 - y0);
        let (cols, rows) = (g.cols as f64, g.rows as f64);
        let (cx0, cx1) = (x0.clamp(0.0, cols), x1.clamp(0.0, cols));
        let (cy0, cy1) = (y0.clamp(0.0, rows), y1.clamp(0.0, rows));
        if area.is_infinite() {
            // Beyond any raster: the footprint is all outside but for a vanishing share.
            return outside;
        }
        let inside = (cx1 - cx0) * (cy1 - cy0);
        // Within one cell (the common case of a footprint smaller than the cells, and of one
        // too small for its area to be represented) the answer is that cell's, without the
        // summed-area table's cancellation.
        if area <= 0.0 || (inside == area && x0.floor() == x1.floor() && y0.floor() == y1.floor()) {
            return textured(self.class_at(north_m, east_m));
        }
        let textured_inside = if inside > 0.0 {
            self.integral(cx1, cy1) - self.integral(cx0, cy1) - self.integral(cx1, cy0)
                + self.integral(cx0, cy0)
        } else {
            0.0
        };
        ((textured_inside + outside * (area - inside)) / area).clamp(0.0, 1.0)
    }

    /// The textured area (cells^2) of the raster's part west of `x` and south of `y` (cell
    /// units from the south-west corner, within the raster): the summed-area table,
    /// bilinear inside a cell, where the integrand is constant.
    #[inline]
    fn integral(&self, x: f64, y: f64) -> f64 {
        let g = &self.classes.as_ref().expect("a class raster").grid;
        let i = (x as usize).min(g.cols - 1);
        let j = (y as usize).min(g.rows - 1);
        let (fx, fy) = (x - i as f64, y - j as f64);
        let w = g.cols + 1;
        let s = |j: usize, i: usize| f64::from(self.textured_sum[j * w + i]);
        let (s00, s01, s10, s11) = (s(j, i), s(j, i + 1), s(j + 1, i), s(j + 1, i + 1));
        s00 + fx * (s01 - s00) + fy * (s10 - s00) + fx * fy * (s11 - s10 - s01 + s00)
    }
}

/// The summed-area table of the textured cells of `classes` (see [`SurfaceMap`]'s field).
fn summed_area(classes: &Raster<TerrainClass>) -> Vec<u32> {
    let (rows, cols) = (classes.grid.rows, classes.grid.cols);
    let w = cols + 1;
    let mut sum = vec![0u32; (rows + 1) * w];
    for j in 0..rows {
        let mut row_sum = 0u32;
        for i in 0..cols {
            row_sum += u32::from(classes.values[j * cols + i] == TerrainClass::Textured);
            // At most rows x cols <= u32::MAX (checked by the caller).
            sum[(j + 1) * w + i + 1] = sum[j * w + i + 1] + row_sum;
        }
    }
    sum
}

#[cfg(test)]
mod tests;
