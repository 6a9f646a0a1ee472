//! `environment.surface:` the terrain-class map and optional elevation model a scenario
//! carries, as written in the file, and its resolution into a [`titan_env::SurfaceMap`].
//!
//! ```yaml
//! environment:
//!   surface:
//!     classes_file: maps/shoreline-classes.asc   # ESRI ASCII grid of class codes 0/1/2
//!     elevation_file: maps/shoreline-dem.asc      # optional ESRI ASCII grid, m
//!     outside: featureless                        # textured (default) | featureless | liquid
//! ```
//!
//! The grids are read by [`super::esri_grid`] (x east, y north, metres of the target NED
//! frame); paths are relative to the scenario file ([`super::files`]). Without the section the
//! ground is [`titan_env::SurfaceMap::default`]: textured and flat everywhere.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use titan_env::{EnvError, SurfaceMap, TerrainClass};

use super::esri_grid;
use super::files::{self, Base};
use crate::error::ScenarioError;

/// `environment.surface:` the ground under the descent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceFile {
    /// ESRI ASCII grid of terrain class codes (0 textured, 1 featureless, 2 liquid), relative
    /// to the scenario file; its x axis east and y axis north, m, NED at the target. A
    /// `NODATA_value` cell takes the `outside` class.
    pub classes_file: PathBuf,
    /// Optional ESRI ASCII grid of ground elevations, m above the reference sphere, on its own
    /// grid (relative to the scenario file; every cell given): the ground every run touches
    /// down on, the altimeter ranges to and the GNC's onboard map lands on. Without it the
    /// ground is flat at elevation 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_file: Option<PathBuf>,
    /// The class assumed beyond the class grid (default `textured`).
    #[serde(default)]
    pub outside: TerrainClassFile,
}

/// A terrain class as a scenario file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TerrainClassFile {
    /// Ground a camera can match (code 0).
    #[default]
    Textured,
    /// Dry ground without matchable features: dune fields, plains (code 1).
    Featureless,
    /// A lake or sea surface (code 2).
    Liquid,
}

impl From<TerrainClassFile> for TerrainClass {
    fn from(c: TerrainClassFile) -> Self {
        match c {
            TerrainClassFile::Textured => Self::Textured,
            TerrainClassFile::Featureless => Self::Featureless,
            TerrainClassFile::Liquid => Self::Liquid,
        }
    }
}

const CLASSES_FIELD: &str = "environment.surface.classes_file";
const ELEVATION_FIELD: &str = "environment.surface.elevation_file";

/// Reads the grids `surface` names, its paths located against `base` and rewritten as the
/// resolved scenario names them (absolute, or an embedded file's name).
pub(crate) fn resolve(
    surface: &mut SurfaceFile,
    base: Base<'_>,
) -> Result<SurfaceMap, ScenarioError> {
    let outside = TerrainClass::from(surface.outside);
    surface.classes_file = files::locate(base, &surface.classes_file, CLASSES_FIELD)?;
    let text = files::read_text(&surface.classes_file, CLASSES_FIELD)?;
    let classes = esri_grid::parse_classes(&text, &surface.classes_file, CLASSES_FIELD, outside)?;
    let elevation = match &mut surface.elevation_file {
        Some(path) => {
            *path = files::locate(base, path, ELEVATION_FIELD)?;
            let text = files::read_text(path, ELEVATION_FIELD)?;
            Some(esri_grid::parse_elevation(&text, path, ELEVATION_FIELD)?)
        }
        None => None,
    };
    SurfaceMap::from_rasters(classes, elevation, outside).map_err(|e| {
        let of_elevation = match &e {
            EnvError::InvalidRaster { raster, .. } => *raster == "elevation",
            EnvError::InvalidParameter { field, .. } => field.starts_with("elevation"),
            _ => false,
        };
        let (path, field): (&Path, _) = match &surface.elevation_file {
            Some(p) if of_elevation => (p, ELEVATION_FIELD),
            _ => (&surface.classes_file, CLASSES_FIELD),
        };
        ScenarioError::Table {
            path: path.to_path_buf(),
            field: field.to_owned(),
            line: 0,
            message: e.to_string(),
        }
    })
}
