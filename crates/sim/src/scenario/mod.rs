//! Scenario files: loading, defaults, validation, and the runtime [`Scenario`].
//!
//! Data flows one way: YAML text -> [`ScenarioFile`] (serde, defaults, range-checked numbers
//! with line/column errors) -> [`resolve`] -> [`Scenario`] (SI units, radians, model objects
//! ready for the physics crates).

mod design;
pub mod dispersion;
pub mod esri_grid;
pub mod faults;
pub mod file;
pub mod files;
mod gnc_file;
pub mod limits;
mod locate;
mod models;
pub mod onboard;
pub mod path;
mod raw;
pub mod screening;
mod sensors_file;
mod surface_file;
pub mod tables;
pub mod units;
mod vehicle_file;

use design::{deploy_altitude, onboard_from};
use models::{
    gravity_model, joint_params, nominal_point_mass, perturbation_config, vehicle_params,
};

use std::path::Path;
use std::sync::Arc;

use nalgebra::Vector3;
use titan_env::{
    AtmosphereModel, Environment, Exponential, LogisticZonal, PerturbationConfig, SurfaceMap,
    TabulatedAtmosphere, TabulatedWind, WindModel, WindProfile,
};

pub use file::ScenarioFile;

use parafoil_dyn::VehicleParams;

use crate::error::ScenarioError;
use files::Base;

/// The default scenario, `scenarios/titan-default.yaml`, embedded in the binary.
pub const DEFAULT_SCENARIO_YAML: &str = include_str!("../../../../scenarios/titan-default.yaml");

/// Name used in error messages for the embedded default scenario.
pub const DEFAULT_SCENARIO_NAME: &str = "<embedded titan-default.yaml>";

/// The scenarios embedded in the binary, by name: `titan-default` (parafoil deployment at
/// 40 km), `titan-full-descent` (drogue from 140 km, Huygens atmosphere and winds),
/// `titan-mission` (drogue from 145 km with a mission study's uncertainties) and
/// `titan-shoreline` (the default descent to a lake shore over a terrain-class map, whose
/// grid is embedded too: [`files::EMBEDDED_FILES`]).
pub const EMBEDDED_SCENARIOS: &[(&str, &str)] = &[
    ("titan-default", DEFAULT_SCENARIO_YAML),
    (
        "titan-full-descent",
        include_str!("../../../../scenarios/titan-full-descent.yaml"),
    ),
    (
        "titan-mission",
        include_str!("../../../../scenarios/titan-mission.yaml"),
    ),
    (
        "titan-shoreline",
        include_str!("../../../../scenarios/titan-shoreline.yaml"),
    ),
];

/// A validated scenario, ready to run. SI units and radians throughout; positions in the NED
/// frame at the target.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The fully resolved file this scenario was built from (every default filled in, table
    /// and map paths absolute, or `<embedded scenarios/NAME>` for a file embedded with the
    /// scenarios, [`files`]): what `titan-sim scenario show` prints and what a campaign records.
    /// For one run's dispersed scenario ([`crate::campaign::draws::apply`]) it stays the
    /// campaign's nominal file, and [`Scenario::dispersed`] is set: the draws live only in the
    /// runtime fields below (a scaled wind table has no file form), so readers of `file`
    /// ([`Scenario::to_yaml`], [`path`]) describe the nominal scenario, and [`path`] refuses a
    /// dispersed one. After truth-only dotted-path edits its `gnc:` section may state what
    /// the GNC knows of the nominal design explicitly (see [`Scenario::design_file`]).
    pub file: ScenarioFile,
    /// Whether Monte Carlo draws were applied to the runtime fields, so that they differ from
    /// `file` (which then describes the nominal scenario).
    pub dispersed: bool,
    /// Atmosphere, gravity and mean wind.
    pub environment: Environment,
    /// The ground's terrain classes and elevation (`environment.surface`), shared: see
    /// [`Scenario::surface`].
    surface: Arc<SurfaceMap>,
    /// The parafoil-payload vehicle (SI, radians).
    pub vehicle: VehicleParams,
    /// Which dynamics fly it (`vehicle.model`).
    pub vehicle_model: file::VehicleModel,
    /// With a multibody `vehicle.model`: its joint (`vehicle.joint`, validated); None for the
    /// other models.
    pub joint: Option<parafoil_dyn::JointParams>,
    /// With `vehicle.model: point_mass`: the nominal vehicle's point mass at the nominal
    /// deployment altitude, which each run rescales to its own straight trim
    /// ([`parafoil_dyn::glider::PointMassVehicle::rescaled`]).
    pub point_mass: Option<parafoil_dyn::glider::PointMassVehicle>,
    /// Seeded wind perturbations drawn by each run.
    pub perturbations: PerturbationConfig,
    /// The sensor hardware this run flies, SI and radians: the `gnc.sensors` design with the
    /// campaign's draws applied (biases and all).
    pub sensors: gnc::SensorConfig,
    /// What the GNC knows: built from the nominal scenario only ([`onboard`]).
    gnc: onboard::Onboard,
    /// The nominal file the GNC's knowledge was resolved from, when truth-only dotted-path
    /// edits ([`path::set_all`], [`path::Knowledge::TruthOnly`]) made the truth depart from
    /// it; None when `file` is its own design. Later edits apply their design-shared part to
    /// it, so the GNC follows only those. `file` stays self-contained: where the GNC's
    /// knowledge of the truth-only sections differs from `file`'s, `file`'s `gnc:` section
    /// says it explicitly (`wind_prior: {model: logistic, ...}`,
    /// `planning_vehicle: {model: coefficients, ...}`), so resolving `file` alone gives this
    /// very scenario (what `scenario show`, campaign folders and replays rely on).
    design: Option<Box<ScenarioFile>>,
    /// What a Monte Carlo campaign scatters (validated).
    pub dispersions: dispersion::DispersionsFile,
    /// Target and initial state.
    pub mission: Mission,
    /// Integration settings.
    pub integration: Integration,
    /// Hardware faults of the run (`faults:`; the GNC is not told).
    pub faults: Vec<faults::Fault>,
}

/// Target and initial conditions, in SI units and radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// Target latitude, rad (planetocentric).
    pub target_latitude_rad: f64,
    /// Target east longitude, rad.
    pub target_longitude_rad: f64,
    /// Deployment position, m, NED at the target; its depth is chosen so the spherical
    /// altitude equals the file's `altitude_m`.
    pub initial_position_ned_m: Vector3<f64>,
    /// Deployment altitude above the reference sphere, m.
    pub initial_altitude_m: f64,
    /// Air-relative speed at deployment, m/s.
    pub initial_airspeed_m_s: f64,
    /// Heading at deployment, rad clockwise from north.
    pub initial_heading_rad: f64,
    /// Maximum flight time before a `timeout` status, s.
    pub max_flight_time_s: f64,
    /// Mass per drag area of the unguided baseline parachute, kg/m^2.
    pub baseline_mass_per_drag_area_kg_m2: f64,
    /// The unguided drogue stage before parafoil deployment, if any.
    pub drogue: Option<DrogueStage>,
}

/// An unguided drogue stage: from the initial state down to the parafoil deployment altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrogueStage {
    /// Mass per drag area under the drogue, kg/m^2.
    pub mass_per_drag_area_kg_m2: f64,
    /// Altitude at which the parafoil opens, m.
    pub parafoil_deploy_altitude_m: f64,
    /// RK4 step of the descent, s.
    pub step_s: f64,
}

/// Numerical integration settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integration {
    /// Requested RK4 step of the 6-DOF dynamics, s (at most two GNC periods). The run loop
    /// takes two GNC periods per step when this is (up to rounding) two periods, otherwise the
    /// largest whole fraction of one period not above it ([`crate::run::StepPlan`]).
    pub step_s: f64,
}

impl Scenario {
    /// The ground under the descent (`environment.surface`; without it
    /// [`SurfaceMap::default`], textured and flat everywhere): terrain classes and elevation
    /// in the target NED horizontal plane, what a camera's terrain-relative navigation may
    /// query ([`SurfaceMap::class_at`], [`SurfaceMap::textured_fraction`],
    /// [`SurfaceMap::elevation_m`]). Read once when the scenario is resolved and shared by
    /// reference count: every run of a campaign, whose scenario is a clone of the nominal
    /// one, holds the same map; a run that keeps it takes `Arc::clone` of it (no copy of the
    /// rasters).
    pub fn surface(&self) -> &Arc<SurfaceMap> {
        &self.surface
    }

    /// What the GNC of every run starts from: the nominal design ([`onboard`]).
    pub fn gnc(&self) -> &gnc::GncConfig {
        self.gnc.config()
    }

    /// The nominal file the GNC's knowledge comes from: `file` itself unless truth-only
    /// dotted-path edits moved the truth away from it (see [`path::Knowledge`]).
    pub fn design_file(&self) -> &ScenarioFile {
        self.design.as_deref().unwrap_or(&self.file)
    }

    /// This scenario with its onboard GNC configuration changed by `edit` (a design study:
    /// a different prior, gain or sensor model assumed), validated. Refused for a dispersed
    /// scenario, whose GNC must stay the campaign's nominal one.
    pub fn with_gnc(
        mut self,
        edit: impl FnOnce(&mut gnc::GncConfig),
    ) -> Result<Self, ScenarioError> {
        if self.dispersed {
            return Err(invalid(
                "gnc",
                "a dispersed run's GNC is the nominal design's; edit the nominal scenario",
            ));
        }
        self.gnc = self.gnc.edited(edit)?;
        Ok(self)
    }

    /// The embedded default scenario.
    pub fn default_scenario() -> Result<Self, ScenarioError> {
        resolve_in(
            parse_yaml(DEFAULT_SCENARIO_YAML, DEFAULT_SCENARIO_NAME)?,
            Base::Embedded,
        )
    }

    /// The embedded scenario called `name` (see [`EMBEDDED_SCENARIOS`]), if there is one. The
    /// files it refers to are embedded with it ([`files::EMBEDDED_FILES`]), so it resolves
    /// from any working directory.
    pub fn embedded(name: &str) -> Option<Result<Self, ScenarioError>> {
        EMBEDDED_SCENARIOS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, yaml)| {
                resolve_in(
                    parse_yaml(yaml, &format!("<embedded {n}.yaml>"))?,
                    Base::Embedded,
                )
            })
    }

    /// Reads and validates a scenario file. Relative table and map paths are resolved
    /// against the file's directory.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let base = path.parent().map(Path::to_path_buf);
        Self::from_yaml_str(&text, &path.display().to_string(), base.as_deref())
    }

    /// Parses and validates scenario YAML. `source_name` appears in error messages;
    /// `base_dir` resolves relative table and map paths (the current directory when `None`).
    pub fn from_yaml_str(
        yaml: &str,
        source_name: &str,
        base_dir: Option<&Path>,
    ) -> Result<Self, ScenarioError> {
        let file = parse_yaml(yaml, source_name)?;
        resolve(file, base_dir).map_err(|e| locate::with_location(e, yaml, source_name))
    }

    /// The resolved scenario as YAML; parsing it back gives the same scenario (for a
    /// [`Scenario::dispersed`] one, the nominal scenario it was drawn from).
    pub fn to_yaml(&self) -> String {
        to_yaml(&self.file)
    }
}

/// The most RK4 steps per GNC period a scenario may ask for (`integration.step_s`).
pub const MAX_STEPS_PER_GNC_PERIOD: f64 = 100.0;

/// NED depth (m) at which the point `north`, `east` (m) has spherical altitude `alt_m` (m).
fn depth_for_altitude(north: f64, east: f64, alt_m: f64) -> f64 {
    let r = titan_env::constants::MEAN_RADIUS_M;
    let radial = r + alt_m;
    r - (radial * radial - north * north - east * east)
        .max(0.0)
        .sqrt()
}

/// The NED position (m) `north`, `east` at spherical altitude `alt_m` (m).
pub fn ned_at_altitude(north: f64, east: f64, alt_m: f64) -> Vector3<f64> {
    Vector3::new(north, east, depth_for_altitude(north, east, alt_m))
}

/// Serialises a scenario file to YAML.
pub fn to_yaml(file: &ScenarioFile) -> String {
    // Serialising plain structs of numbers, strings and paths cannot fail.
    serde_saphyr::to_string(file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
}

/// Parses scenario YAML into the file form, reporting the field path, line and column of the
/// first problem. An empty document is the default scenario.
pub fn parse_yaml(yaml: &str, source_name: &str) -> Result<ScenarioFile, ScenarioError> {
    if yaml.trim().is_empty()
        || yaml
            .lines()
            .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        return Ok(ScenarioFile::default());
    }
    let mut field = String::new();
    let parsed: Result<ScenarioFile, serde_saphyr::Error> =
        serde_saphyr::with_deserializer_from_str(yaml, |de| {
            serde_path_to_error::deserialize::<_, ScenarioFile>(de).map_err(|e| {
                field = e.path().to_string();
                e.into_inner()
            })
        });
    parsed.map_err(|e| {
        let (line, column) = e
            .location()
            .map_or((0, 0), |l| (l.line() as usize, l.column() as usize));
        let mut message = first_line_of_message(&e);
        // The path stops at the section holding the repeated key (its last segment unknown):
        // name the key itself, in the file's terms rather than the parser's options.
        if let serde_saphyr::Error::DuplicateMappingKey { key, .. } = e.without_snippet() {
            let parent = field.trim_end_matches('?').trim_end_matches('.');
            let key = key.as_deref().unwrap_or("?");
            field = if parent.is_empty() {
                key.to_owned()
            } else {
                format!("{parent}.{key}")
            };
            message = "the key appears twice in its section; keep one".to_owned();
        }
        // A check across an entry's fields names the field in its message: move it to the path.
        if let Some((sub, rest)) = faults::split_field_message(&message) {
            field = format!("{}.{sub}", field.trim_end_matches('.'));
            message = rest.to_owned();
        }
        ScenarioError::Parse {
            source_name: source_name.to_owned(),
            field: if field.is_empty() || field == "." {
                "<document>".to_owned()
            } else {
                field
            },
            line,
            column,
            message,
        }
    })
}

/// serde-saphyr renders a multi-line snippet; keep the message itself (the location is
/// reported separately).
fn first_line_of_message(e: &serde_saphyr::Error) -> String {
    let text = e.to_string();
    let first = text.lines().next().unwrap_or_default();
    // "error: line 2 column 12: must be positive" -> "must be positive"
    let stripped = first.strip_prefix("error: ").unwrap_or(first);
    match stripped.split_once(": ") {
        Some((loc, rest)) if loc.starts_with("line ") => rest.to_owned(),
        _ => stripped.to_owned(),
    }
}

fn invalid(field: &str, e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_owned(),
        message: e.to_string(),
    }
}

/// Validates a parsed scenario and builds the runtime models; `base_dir` resolves relative
/// table and map paths (the current directory when `None`).
pub fn resolve(file: ScenarioFile, base_dir: Option<&Path>) -> Result<Scenario, ScenarioError> {
    resolve_in(file, Base::Dir(base_dir))
}

/// [`resolve`], relative paths pointing into `base`.
fn resolve_in(mut file: ScenarioFile, base: Base<'_>) -> Result<Scenario, ScenarioError> {
    use file::{AtmosphereFile, WindProfileFile};

    let env_file = &mut file.environment;
    let atmosphere = match &mut env_file.atmosphere {
        AtmosphereFile::Exponential {
            rho0_kg_m3,
            scale_height_m,
        } => AtmosphereModel::Exponential(
            Exponential::new(rho0_kg_m3.get(), scale_height_m.get())
                .map_err(|e| invalid("environment.atmosphere", e))?,
        ),
        AtmosphereFile::Huygens => AtmosphereModel::Table(TabulatedAtmosphere::huygens()),
        AtmosphereFile::Table { file: path } => {
            const FIELD: &str = "environment.atmosphere.file";
            *path = files::locate(base, path, FIELD)?;
            let rows = tables::read_atmosphere_csv(path, FIELD)?;
            AtmosphereModel::Table(TabulatedAtmosphere::new(rows).map_err(|e| {
                ScenarioError::Table {
                    path: path.clone(),
                    field: FIELD.to_owned(),
                    line: 0,
                    message: e.to_string(),
                }
            })?)
        }
    };
    let gravity = gravity_model(&env_file.gravity);
    let profile = match &mut env_file.wind.profile {
        WindProfileFile::Calm => WindProfile::Calm,
        WindProfileFile::Logistic {
            w300_m_s,
            z0_m,
            scale_length_m,
        } => WindProfile::Logistic(LogisticZonal {
            w300_m_s: w300_m_s.get(),
            z0_m: z0_m.get(),
            scale_length_m: scale_length_m.get(),
        }),
        WindProfileFile::Huygens => WindProfile::Table(TabulatedWind::huygens_zonal()),
        WindProfileFile::Table { file: path } => {
            const FIELD: &str = "environment.wind.profile.file";
            *path = files::locate(base, path, FIELD)?;
            let rows = tables::read_wind_csv(path, FIELD)?;
            WindProfile::Table(TabulatedWind::new(rows).map_err(|e| ScenarioError::Table {
                path: path.clone(),
                field: FIELD.to_owned(),
                line: 0,
                message: e.to_string(),
            })?)
        }
    };
    let environment = Environment {
        atmosphere,
        gravity,
        wind: WindModel {
            profile,
            meridional_m_s: env_file.wind.meridional_m_s.get(),
        },
        density_scale: env_file.density_scale.get(),
    };
    let surface = Arc::new(match &mut file.environment.surface {
        Some(s) => surface_file::resolve(s, base)?,
        None => SurfaceMap::default(),
    });

    let perturbations = perturbation_config(&file.environment.wind.perturbations)?;
    let vehicle = vehicle_params(&file.vehicle)?;
    file.dispersions
        .validate()
        .map_err(|(field, message)| ScenarioError::Invalid { field, message })?;
    limits::check_dispersion_scales(&file.dispersions)?;
    limits::check_dispersion_winds(&environment.wind, &file.dispersions)?;
    let dispersions = file.dispersions.clone();
    let faults = faults::resolve(&file.faults)?;

    let m = &file.mission;
    let initial_altitude_m = m.initial.altitude_m.get();
    let north = m.initial.north_m.get();
    let east = m.initial.east_m.get();
    let radial = titan_env::constants::MEAN_RADIUS_M + initial_altitude_m;
    if north * north + east * east >= radial * radial {
        return Err(invalid(
            "mission.initial",
            "the deployment point is farther from the target than Titan's radius",
        ));
    }
    let down = depth_for_altitude(north, east, initial_altitude_m);
    let mission = Mission {
        target_latitude_rad: m.target.latitude_deg.get().to_radians(),
        target_longitude_rad: m.target.longitude_deg.get().to_radians(),
        initial_position_ned_m: Vector3::new(north, east, down),
        initial_altitude_m,
        initial_airspeed_m_s: m.initial.airspeed_m_s.get(),
        initial_heading_rad: m.initial.heading_deg.get().to_radians(),
        max_flight_time_s: m.max_flight_time_s.get(),
        baseline_mass_per_drag_area_kg_m2: m.baseline_mass_per_drag_area_kg_m2.get(),
        drogue: m.drogue.enabled.then(|| DrogueStage {
            mass_per_drag_area_kg_m2: m.drogue.mass_per_drag_area_kg_m2.get(),
            parafoil_deploy_altitude_m: m.drogue.parafoil_deploy_altitude_m.get(),
            step_s: m.drogue.step_s.get(),
        }),
    };
    let drogue_step_s = m.drogue.step_s.get();
    if !(0.01..=2.0).contains(&drogue_step_s) {
        return Err(invalid(
            "mission.drogue.step_s",
            format!("{drogue_step_s} s is outside [0.01, 2] s"),
        ));
    }
    if let Some(d) = &mission.drogue
        && d.parafoil_deploy_altitude_m >= mission.initial_altitude_m
    {
        return Err(invalid(
            "mission.drogue.parafoil_deploy_altitude_m",
            format!(
                "{} m is not below the drogue start altitude mission.initial.altitude_m = {} m",
                d.parafoil_deploy_altitude_m, mission.initial_altitude_m
            ),
        ));
    }
    let integration = Integration {
        step_s: file.integration.step_s.get(),
    };
    if integration.step_s > 1.0 {
        return Err(invalid(
            "integration.step_s",
            format!(
                "{} s is too coarse for the 6-DOF dynamics (at most 1 s)",
                integration.step_s
            ),
        ));
    }
    let (deploy_altitude_m, _) = deploy_altitude(&file.mission);
    let nominal_wind = match &environment.wind.profile {
        WindProfile::Logistic(l) => Some(*l),
        _ => None,
    };
    let gnc = onboard_from(&file, &vehicle, nominal_wind, &environment.gravity)?;
    let sensors = file.gnc.sensors.hardware();
    let max_step_s = 2.0 / gnc.config().rate_hz;
    // Steps far below the GNC period add run time, not accuracy: a hundred per period is
    // already beyond any convergence study's need, and a millionth would never finish.
    let min_step_s = max_step_s / (2.0 * MAX_STEPS_PER_GNC_PERIOD);
    if integration.step_s < min_step_s * (1.0 - 1e-9) {
        return Err(invalid(
            "integration.step_s",
            format!(
                "{} s is far below the GNC period (at least 1 / ({MAX_STEPS_PER_GNC_PERIOD} \
                 gnc.rate_hz) = {min_step_s} s)",
                integration.step_s
            ),
        ));
    }
    if integration.step_s > max_step_s * (1.0 + 1e-9) {
        return Err(invalid(
            "integration.step_s",
            format!(
                "{} s spans more than two GNC periods (at most 2 / gnc.rate_hz = {max_step_s} s: \
                 a step may contain one GNC tick, at its midpoint)",
                integration.step_s
            ),
        ));
    }
    let vehicle_model = file.vehicle.model;
    let point_mass = match vehicle_model {
        file::VehicleModel::Rigid6Dof
        | file::VehicleModel::Multibody9Dof
        | file::VehicleModel::Multibody8Dof => None,
        file::VehicleModel::PointMass => Some(nominal_point_mass(
            &vehicle,
            &environment,
            deploy_altitude_m,
        )?),
    };
    let joint = joint_params(&file.vehicle)?;
    Ok(Scenario {
        file,
        design: None,
        dispersed: false,
        environment,
        surface,
        vehicle,
        vehicle_model,
        joint,
        point_mass,
        perturbations,
        sensors,
        gnc,
        dispersions,
        mission,
        integration,
        faults,
    })
}
