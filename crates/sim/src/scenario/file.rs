//! The scenario file as written by users: serde types with defaults and unit-carrying names.
//!
//! Every section and every field has a default, so an empty file is the default scenario
//! (the paper's vehicle deployed at 40 km). Angles are in degrees where the field name says
//! `_deg`; everything else is SI with the unit in the name. Unknown fields are errors.
//! These types are converted into the validated runtime [`crate::Scenario`] by
//! [`crate::scenario::resolve`].

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use super::gnc_file::{
    AltimeterFile, DensityModelFile, GncFile, GncModeFile, GuidanceLawFile, HandoverFile,
    NavFixFile, PlanningVehicleFile, SensorsFile, WindPriorFile,
};
use super::raw;
pub use super::surface_file::{SurfaceFile, TerrainClassFile};
use super::units::{
    Altitude, Finite, FlightTime, NonNegative, Positive, WindSpeed, alt, fin, flight_time, nonneg,
    pos, wind,
};
pub use super::vehicle_file::{
    ActuatorFile, AeroFile, CanopyFile, JointFile, PayloadFile, VehicleFile, VehicleModel,
};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioFile {
    /// Free-form name, reported in outputs.
    pub name: String,
    /// Atmosphere, gravity and wind.
    pub environment: EnvironmentFile,
    /// Parafoil-payload geometry, mass, aerodynamics and actuators.
    pub vehicle: VehicleFile,
    /// Target, initial state at parafoil deployment and run limits.
    pub mission: MissionFile,
    /// Guidance, navigation and control.
    pub gnc: GncFile,
    /// What a Monte Carlo campaign scatters from run to run.
    pub dispersions: super::dispersion::DispersionsFile,
    /// Numerical integration settings.
    pub integration: IntegrationFile,
    /// Hardware faults injected into each run's truth side (none by default).
    #[serde(
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "super::faults::deserialize_bounded"
    )]
    pub faults: Vec<super::faults::FaultFile>,
}

impl Default for ScenarioFile {
    fn default() -> Self {
        Self {
            name: "titan-default".to_owned(),
            environment: EnvironmentFile::default(),
            vehicle: VehicleFile::default(),
            mission: MissionFile::default(),
            gnc: GncFile::default(),
            dispersions: super::dispersion::DispersionsFile::default(),
            integration: IntegrationFile::default(),
            faults: Vec::new(),
        }
    }
}

// ---------------------------------------------------------------- environment

/// `environment:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvironmentFile {
    /// Density (and temperature/pressure) versus altitude.
    pub atmosphere: AtmosphereFile,
    /// Multiplier on the model density (1 = nominal), dimensionless. For dispersion studies.
    pub density_scale: Positive,
    /// Gravity model.
    pub gravity: GravityFile,
    /// Mean wind profile and its perturbations.
    pub wind: WindFile,
    /// The ground's terrain classes and optional elevation model (absent: textured and flat
    /// everywhere, [`titan_env::SurfaceMap::default`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceFile>,
}

impl Default for EnvironmentFile {
    fn default() -> Self {
        Self {
            atmosphere: AtmosphereFile::default(),
            density_scale: pos(1.0),
            gravity: GravityFile::default(),
            wind: WindFile::default(),
            surface: None,
        }
    }
}

/// `environment.atmosphere:`, chosen by `model:`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "model",
    rename_all = "snake_case",
    try_from = "raw::AtmosphereRaw"
)]
pub enum AtmosphereFile {
    /// `rho0 * exp(-h / H)`; defaults are the corrected Yelle fit (docs/physics.md correction 1).
    Exponential {
        /// Density at zero altitude, kg/m^3 (default 5.43).
        rho0_kg_m3: Positive,
        /// Scale height, m (default 19 500).
        scale_height_m: Positive,
    },
    /// Built-in table of Huygens/HASI densities, temperatures and pressures (0-140 km).
    Huygens,
    /// Table read from a CSV file with columns `altitude_m,density_kg_m3` and optionally
    /// `temperature_k`, `pressure_pa`; altitudes strictly increasing. Log-linear in density.
    Table {
        /// Path of the CSV file, relative to the scenario file.
        file: PathBuf,
    },
}

pub(super) fn default_rho0() -> Positive {
    pos(5.43)
}
pub(super) fn default_scale_height() -> Positive {
    pos(19_500.0)
}

impl Default for AtmosphereFile {
    fn default() -> Self {
        Self::Exponential {
            rho0_kg_m3: default_rho0(),
            scale_height_m: default_scale_height(),
        }
    }
}

/// `environment.gravity:`, chosen by `model:`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", try_from = "raw::GravityRaw")]
pub enum GravityFile {
    /// `GM / (R + h)^2` toward Titan's centre (defaults: JPL SSD GM and mean radius).
    InverseSquare {
        /// Gravitational parameter, m^3/s^2 (default 8.978137e12).
        gm_m3_s2: Positive,
        /// Reference radius, m (default 2 574 760).
        radius_m: Positive,
    },
    /// Constant magnitude, for tests and comparisons.
    Constant {
        /// Gravitational acceleration, m/s^2.
        g_m_s2: Positive,
    },
}

pub(super) fn default_gm() -> Positive {
    pos(titan_env::constants::GM_M3_S2)
}
pub(super) fn default_radius() -> Positive {
    pos(titan_env::constants::MEAN_RADIUS_M)
}

impl Default for GravityFile {
    fn default() -> Self {
        Self::InverseSquare {
            gm_m3_s2: default_gm(),
            radius_m: default_radius(),
        }
    }
}

/// `environment.wind:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindFile {
    /// Mean wind versus altitude.
    pub profile: WindProfileFile,
    /// Constant northward (meridional) component added at every altitude, m/s.
    pub meridional_m_s: WindSpeed,
    /// Seeded perturbations of the mean wind (docs/physics.md section 6). `titan-sim env` shows the
    /// mean wind only; runs draw these from their own random streams.
    pub perturbations: PerturbationsFile,
}

impl Default for WindFile {
    fn default() -> Self {
        Self {
            profile: WindProfileFile::default(),
            meridional_m_s: wind(0.0),
            perturbations: PerturbationsFile::default(),
        }
    }
}

/// `environment.wind.perturbations:` the three-layer model of docs/physics.md section 6.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerturbationsFile {
    /// Altitude-correlated random offsets of the mean zonal and meridional wind.
    pub large_scale: LargeScaleFile,
    /// Dryden turbulence, an AR(1) process on its own clock.
    pub turbulence: TurbulenceFile,
    /// Discrete 1-cosine gusts (none by default).
    pub gusts: Vec<GustFile>,
}

/// `perturbations.large_scale:` (defaults: titan-env `LargeScaleConfig`, from docs/physics.md section 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LargeScaleFile {
    /// Draw large-scale offsets at all.
    pub enabled: bool,
    /// Standard deviation per horizontal axis aloft, m/s (2.0).
    pub sigma_aloft_m_s: NonNegative,
    /// Standard deviation per horizontal axis in the lowest layer, m/s (0.75).
    pub sigma_low_m_s: NonNegative,
    /// Top of the low layer, m (5000).
    pub low_layer_top_m: NonNegative,
    /// Depth over which sigma ramps from the low to the aloft value, m (5000).
    pub transition_depth_m: NonNegative,
    /// Correlation length in altitude, m (3000).
    pub correlation_length_m: Positive,
    /// Spacing of the drawn altitude grid, m (500).
    pub grid_spacing_m: Positive,
    /// Highest altitude of the drawn grid, m (200 000).
    pub top_altitude_m: Positive,
}

impl Default for LargeScaleFile {
    fn default() -> Self {
        let d = titan_env::LargeScaleConfig::default();
        Self {
            enabled: true,
            sigma_aloft_m_s: nonneg(d.sigma_aloft_m_s),
            sigma_low_m_s: nonneg(d.sigma_low_m_s),
            low_layer_top_m: nonneg(d.low_layer_top_m),
            transition_depth_m: nonneg(d.transition_depth_m),
            correlation_length_m: pos(d.correlation_length_m),
            grid_spacing_m: pos(d.grid_spacing_m),
            top_altitude_m: pos(d.top_altitude_m),
        }
    }
}

/// `perturbations.turbulence:` (defaults: titan-env `TurbulenceConfig`, MIL-F-8785C forms).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbulenceFile {
    /// Draw turbulence at all.
    pub enabled: bool,
    /// The process's own clock, s (0.1), independent of the integration step.
    pub sample_interval_s: Positive,
    /// Depth of the surface boundary layer, m (300).
    pub boundary_layer_depth_m: Positive,
    /// Standard deviation per axis in the boundary layer, m/s (0.1, Lorenz 2017 / Huygens).
    pub sigma_boundary_m_s: NonNegative,
    /// Standard deviation per axis aloft, m/s (0.3; an assumption, no Titan measurement).
    pub sigma_aloft_m_s: NonNegative,
    /// Dryden length scale aloft, m (533.4 = 1750 ft).
    pub length_scale_aloft_m: Positive,
    /// Smallest length scale near the ground, m (10).
    pub min_length_scale_m: Positive,
}

impl Default for TurbulenceFile {
    fn default() -> Self {
        let d = titan_env::TurbulenceConfig::default();
        Self {
            enabled: true,
            sample_interval_s: pos(d.sample_interval_s),
            boundary_layer_depth_m: pos(d.boundary_layer_depth_m),
            sigma_boundary_m_s: nonneg(d.sigma_boundary_m_s),
            sigma_aloft_m_s: nonneg(d.sigma_aloft_m_s),
            length_scale_aloft_m: pos(d.length_scale_aloft_m),
            min_length_scale_m: pos(d.min_length_scale_m),
        }
    }
}

/// One entry of `perturbations.gusts:`, a discrete 1-cosine gust in time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustFile {
    /// Start, s of simulation time.
    pub start_time_s: NonNegative,
    /// Duration, s.
    pub duration_s: Positive,
    /// Peak gust velocity, m/s, NED `[north, east, down]`.
    pub amplitude_ned_m_s: [WindSpeed; 3],
}

/// `environment.wind.profile:`, chosen by `model:`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "model",
    rename_all = "snake_case",
    try_from = "raw::WindProfileRaw"
)]
pub enum WindProfileFile {
    /// No mean wind.
    Calm,
    /// Corrected Lorenz logistic zonal wind (eastward), `W300 / (1 + exp((z0 - z) / L))`
    /// (docs/physics.md correction 2; defaults from the fit to the Huygens Doppler winds).
    Logistic {
        /// Asymptotic wind speed aloft, m/s (default 46.5).
        w300_m_s: WindSpeed,
        /// Reference altitude z0, m (default 45 200).
        z0_m: Finite,
        /// Length scale L, m (default 10 700).
        scale_length_m: Positive,
    },
    /// Built-in Huygens Doppler zonal winds (docs/physics.md section 4), linear between rows.
    Huygens,
    /// Table read from a CSV file with columns `altitude_m,north_m_s,east_m_s`.
    Table {
        /// Path of the CSV file, relative to the scenario file.
        file: PathBuf,
    },
}

pub(super) fn default_w300() -> WindSpeed {
    wind(46.5)
}
pub(super) fn default_z0() -> Finite {
    fin(45_200.0)
}
pub(super) fn default_wind_scale() -> Positive {
    pos(10_700.0)
}

impl Default for WindProfileFile {
    fn default() -> Self {
        Self::Logistic {
            w300_m_s: default_w300(),
            z0_m: default_z0(),
            scale_length_m: default_wind_scale(),
        }
    }
}

// ---------------------------------------------------------------- mission

/// `mission:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MissionFile {
    /// The landing target: origin of the NED frame.
    pub target: TargetFile,
    /// State at the start of the run: parafoil deployment, or drogue deployment when the
    /// drogue stage is enabled.
    pub initial: InitialFile,
    /// Optional unguided drogue stage flown before the parafoil opens.
    pub drogue: DrogueFile,
    /// A run that has not touched down after this long stops with status `timeout`, s.
    pub max_flight_time_s: FlightTime,
    /// Mass per drag area m / (C_D A) of the unguided parachute flown by the Huygens-like
    /// baseline (`titan-sim mc --baseline`), kg/m^2 (41.6: Huygens' stabilizer, docs/physics.md
    /// section 5).
    pub baseline_mass_per_drag_area_kg_m2: Positive,
}

impl Default for MissionFile {
    fn default() -> Self {
        Self {
            target: TargetFile::default(),
            initial: InitialFile::default(),
            drogue: DrogueFile::default(),
            max_flight_time_s: flight_time(20_000.0),
            baseline_mass_per_drag_area_kg_m2: pos(41.6),
        }
    }
}

/// `mission.target:`: where the NED origin sits on Titan (used only to report latitude and
/// longitude of landing points; the dynamics work in the target NED frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TargetFile {
    /// Planetocentric latitude, degrees (default -10.25, Huygens' landing site).
    pub latitude_deg: Finite,
    /// East longitude, degrees (default 167.7: Huygens' landing site, 192.3 deg W in the west
    /// longitudes Titan's maps use).
    pub longitude_deg: Finite,
}

impl Default for TargetFile {
    fn default() -> Self {
        Self {
            latitude_deg: fin(-10.25),
            longitude_deg: fin(167.7),
        }
    }
}

/// `mission.initial:`: position and velocity at parafoil deployment, NED at the target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialFile {
    /// North of the target, m (default -30 000: 30 km south).
    pub north_m: Finite,
    /// East of the target, m (default -30 000: 30 km west, i.e. upwind of the eastward wind).
    pub east_m: Finite,
    /// Altitude above the reference sphere, m (default 40 000).
    pub altitude_m: Altitude,
    /// Air-relative speed at deployment, m/s (default 22, the paper's value).
    pub airspeed_m_s: Positive,
    /// Heading of the canopy, degrees clockwise from north (default 45: toward the target).
    pub heading_deg: Finite,
}

impl Default for InitialFile {
    fn default() -> Self {
        Self {
            north_m: fin(-30_000.0),
            east_m: fin(-30_000.0),
            altitude_m: alt(40_000.0),
            airspeed_m_s: pos(22.0),
            heading_deg: fin(45.0),
        }
    }
}

/// `mission.drogue:`: an unguided drogue descent (drag-area point mass) from `mission.initial`
/// down to `parafoil_deploy_altitude_m`, where the parafoil opens and GNC starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrogueFile {
    /// Fly the drogue stage (default off: the run starts at parafoil deployment).
    pub enabled: bool,
    /// Mass per drag area m / (C_D A) under the drogue, kg/m^2 (41.6: Huygens' stabilizer,
    /// which falls fast through the windy upper atmosphere).
    pub mass_per_drag_area_kg_m2: Positive,
    /// Altitude at which the parafoil opens, m (40 000: the paper's).
    pub parafoil_deploy_altitude_m: Altitude,
    /// RK4 step of the drogue descent, s (0.2, [`crate::run::descent::PARACHUTE_STEP_S`]), in
    /// [0.01, 2]: the drogue's speed relaxes to terminal in v_t / g, 5-40 s above 10 km.
    pub step_s: Positive,
}

impl Default for DrogueFile {
    fn default() -> Self {
        Self {
            enabled: false,
            mass_per_drag_area_kg_m2: pos(41.6),
            parafoil_deploy_altitude_m: alt(40_000.0),
            step_s: pos(crate::run::descent::PARACHUTE_STEP_S),
        }
    }
}

/// `integration:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegrationFile {
    /// Fixed RK4 step of the 6-DOF dynamics, s (default 0.2: one step per two 10 Hz GNC
    /// ticks, the second at the step's midpoint, [`crate::run::StepPlan`]; at most two GNC
    /// periods; any whole fraction of one period steps between ticks instead). The embedded
    /// default scenario gives the justification; check another scenario's step with
    /// `examples/step_check.rs` (how far the landing point moves when it is halved).
    pub step_s: Positive,
}

impl Default for IntegrationFile {
    fn default() -> Self {
        Self { step_s: pos(0.2) }
    }
}
