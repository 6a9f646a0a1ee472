//! The `gnc:` section of a scenario file: the flight computer's design. Its sensor suite is the
//! hardware each run flies (before the campaign's dispersions) and, without the biases, the
//! models the GNC assumes; its wind prior and planning model are what the GNC knows of the
//! world before it measures anything.

use serde::{Deserialize, Serialize};

pub use super::sensors_file::{
    AltimeterFile, HandoverFile, NavFixFile, SensorsFile, assumed_sensors,
};
use super::units::{Finite, Fraction, Positive, SignedFraction, WindSpeed, fin, frac, pos, sfrac};

/// `gnc:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GncFile {
    /// `guided` (default) or `off` (hold `off_delta_a` / `off_delta_s`: the unguided comparison).
    pub mode: GncModeFile,
    /// Asymmetric deflection held with `mode: off`, fraction of full in [-1, 1].
    pub off_delta_a: SignedFraction,
    /// Symmetric deflection held with `mode: off`, fraction of full in [0, 1].
    pub off_delta_s: Fraction,
    /// Rate of the GNC loop, Hz (10).
    pub rate_hz: Positive,
    /// The sensor suite as designed.
    pub sensors: SensorsFile,
    /// The a-priori wind profile the planner blends its estimate into.
    pub wind_prior: WindPriorFile,
    /// The onboard density model the estimator and the planner evaluate.
    pub density_model: DensityModelFile,
    /// The planner's point-mass model of the vehicle.
    pub planning_vehicle: PlanningVehicleFile,
    /// The course law of the guided phases.
    pub guidance: GuidanceLawFile,
    /// The motion planner's integration steps.
    pub planner: PlannerFile,
    /// What the GNC watches for besides its sensors (docs/physics.md section 28).
    pub fault_detection: FaultDetectionFile,
}

/// `gnc.fault_detection:` the flight computer's monitors of its actuators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultDetectionFile {
    /// Whether the brake monitor runs and the GNC steers with the healthy line on its verdict
    /// (true).
    pub brakes: bool,
}

impl Default for FaultDetectionFile {
    fn default() -> Self {
        Self { brakes: true }
    }
}

/// `gnc.planner:` the steps of the planner's quasi-steady descent simulation (docs/physics.md
/// section 10): what a plan costs, and how finely it resolves the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerFile {
    /// Step above the terminal approach, s (4), in [0.01, 10].
    pub step_s: Positive,
    /// Step in the terminal approach, s (1), in [0.01, 10]; the smaller of the two is used.
    pub terminal_step_s: Positive,
}

impl Default for PlannerFile {
    fn default() -> Self {
        let paper = gnc::guidance::GuidanceConfig::default();
        Self {
            step_s: pos(paper.plan_step_s),
            terminal_step_s: pos(paper.terminal_plan_step_s),
        }
    }
}

/// `gnc.guidance:`, chosen by `law:` (docs/physics.md section 23).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum GuidanceLawFile {
    /// Each phase's own law: pursuit, loiter circle, S-turn weave (default).
    Planner,
    /// The paper's line-of-sight law toward the nearest waypoint below the current altitude.
    LineOfSight {
        /// Look-ahead gain k (L = k times the distance to the waypoint); default 1.
        #[serde(default = "unit_gain")]
        k: Positive,
        /// Bank limit, rad; default 0.7 (the paper's).
        #[serde(default = "paper_bank_limit")]
        bank_max_rad: Positive,
    },
}

fn unit_gain() -> Positive {
    pos(1.0)
}

fn paper_bank_limit() -> Positive {
    pos(0.7)
}

/// `gnc.density_model:` the onboard exponential density profile `rho0 exp(-h / H)` (default:
/// the corrected paper eq. 2, rho0 = 5.43 kg/m^3, H = 1000 / 0.0512 m; docs/physics.md
/// correction 1). It is the flight computer's, never the run's atmosphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DensityModelFile {
    /// Density at the reference sphere, kg/m^3.
    pub rho0_kg_m3: Positive,
    /// Scale height, m.
    pub scale_height_m: Positive,
}

impl Default for DensityModelFile {
    fn default() -> Self {
        Self {
            rho0_kg_m3: pos(5.43),
            scale_height_m: pos(1000.0 / 0.0512),
        }
    }
}

/// `gnc.planning_vehicle:`, chosen by `model:`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlanningVehicleFile {
    /// The nominal vehicle's trim at the nominal deployment altitude (default).
    NominalTrim,
    /// Given lift and drag coefficients on the nominal vehicle's mass and canopy area.
    Coefficients {
        /// Trim lift coefficient.
        cl: Positive,
        /// Trim drag coefficient.
        cd: Positive,
        /// The trim's air-flow direction in body axes (unit vector, forward-right-down) the
        /// navigation assumes; default: the nominal vehicle's trim at deployment.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        trim_air_direction_body: Option<[Finite; 3]>,
    },
}

impl Default for GncFile {
    fn default() -> Self {
        Self {
            mode: GncModeFile::Guided,
            off_delta_a: sfrac(0.0),
            off_delta_s: frac(0.0),
            rate_hz: pos(10.0),
            sensors: SensorsFile::default(),
            wind_prior: WindPriorFile::Nominal,
            density_model: DensityModelFile::default(),
            planning_vehicle: PlanningVehicleFile::NominalTrim,
            guidance: GuidanceLawFile::Planner,
            planner: PlannerFile::default(),
            fault_detection: FaultDetectionFile::default(),
        }
    }
}

/// `gnc.mode:`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GncModeFile {
    /// Full guidance and control.
    Guided,
    /// Fixed controls.
    Off,
}

/// `gnc.wind_prior:`, chosen by `model:`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindPriorFile {
    /// The scenario's own mean zonal profile when it is logistic (the nominal design's
    /// climatology), else the docs/physics.md fit to the Huygens winds. Default.
    Nominal,
    /// A logistic zonal profile `W(h) = w300 / (1 + exp((z0 - h) / L))`.
    Logistic {
        /// Speed aloft, m/s.
        w300_m_s: WindSpeed,
        /// Reference altitude, m.
        z0_m: Finite,
        /// Length scale, m.
        scale_length_m: Positive,
        /// Direction the wind blows toward, degrees from north toward east (90 = eastward).
        #[serde(default = "eastward")]
        toward_deg: Finite,
    },
    /// No prior: the current estimate is taken to hold at every altitude.
    None,
}

fn eastward() -> Finite {
    fin(90.0)
}
