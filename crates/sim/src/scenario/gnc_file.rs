//! The `gnc:` section of a scenario file: the flight computer's design. Its sensor suite is the
//! hardware each run flies (before the campaign's dispersions) and, without the biases, the
//! models the GNC assumes; its wind prior and planning model are what the GNC knows of the
//! world before it measures anything.

use serde::{Deserialize, Serialize};

use super::units::{
    Finite, Fraction, NonNegative, Positive, SignedFraction, WindSpeed, fin, frac, nonneg, pos,
    sfrac,
};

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

/// `gnc.sensors:` the sensor suite as designed (defaults: `gnc::SensorConfig::default`, with
/// the sources given there). Noise levels, rates and ranges are both the hardware flown and
/// what the GNC's filters assume; biases are the hardware's alone (the GNC does not know them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsFile {
    /// 1-sigma white noise of each NED ground-velocity component, m/s (0.1).
    pub velocity_sigma_m_s: NonNegative,
    /// 1-sigma airspeed noise, m/s (0.2).
    pub airspeed_sigma_m_s: NonNegative,
    /// 1-sigma air-relative flight-path-angle noise, degrees (0.5).
    pub flight_path_sigma_deg: NonNegative,
    /// 1-sigma air-relative heading noise, degrees (1).
    pub heading_sigma_deg: NonNegative,
    /// Radar altimeter.
    pub altimeter: AltimeterFile,
    /// TRN position fixes.
    pub nav_fix: NavFixFile,
    /// Navigation hand-over at parafoil deployment.
    pub handover: HandoverFile,
}

impl Default for SensorsFile {
    fn default() -> Self {
        let d = gnc::SensorConfig::default();
        Self {
            velocity_sigma_m_s: nonneg(d.velocity_sigma_m_s),
            airspeed_sigma_m_s: nonneg(d.airspeed_sigma_m_s),
            // The literals of gnc::SensorConfig's defaults (0.5 and 1 degree): a round trip
            // through radians would not give them back exactly.
            flight_path_sigma_deg: nonneg(0.5),
            heading_sigma_deg: nonneg(1.0),
            altimeter: AltimeterFile::default(),
            nav_fix: NavFixFile::default(),
            handover: HandoverFile::default(),
        }
    }
}

/// `gnc.sensors.altimeter:` radar altimeter (defaults after Huygens, docs/physics.md
/// correction 8, and paper eq. 12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AltimeterFile {
    /// Highest altitude with lock, m (34000).
    pub max_range_m: NonNegative,
    /// Lowest altitude with lock, m (150).
    pub min_range_m: NonNegative,
    /// Relative 1-sigma noise above `switch_altitude_m` (0.05).
    pub relative_sigma_high: NonNegative,
    /// Relative 1-sigma noise below `switch_altitude_m` (0.02).
    pub relative_sigma_low: NonNegative,
    /// Altitude separating the two noise levels, m (5000).
    pub switch_altitude_m: NonNegative,
    /// Relative bias of the hardware, unknown to the GNC (0; Huygens' error was 2.4%).
    pub relative_bias: Finite,
}

impl Default for AltimeterFile {
    fn default() -> Self {
        let d = gnc::AltimeterConfig::default();
        Self {
            max_range_m: nonneg(d.max_range_m),
            min_range_m: nonneg(d.min_range_m),
            relative_sigma_high: nonneg(d.relative_sigma_high),
            relative_sigma_low: nonneg(d.relative_sigma_low),
            switch_altitude_m: nonneg(d.switch_altitude_m),
            relative_bias: fin(d.relative_bias),
        }
    }
}

/// `gnc.sensors.nav_fix:` terrain-relative-navigation fixes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavFixFile {
    /// Fix rate, Hz (1).
    pub rate_hz: Positive,
    /// 1-sigma noise per NED axis, m (15).
    pub sigma_m: Positive,
    /// Northward bias of the hardware's fixes (map-tie error), m, unknown to the GNC (0).
    pub bias_north_m: Finite,
    /// Eastward bias of the hardware's fixes, m, unknown to the GNC (0).
    pub bias_east_m: Finite,
    /// Highest altitude at which a fix is made, m (40000: the paper's camera limit).
    pub max_altitude_m: NonNegative,
    /// Time from image to fix, s (0).
    pub latency_s: NonNegative,
    /// Altitude band `[low, high]`, m, without fixes (none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outage_band_m: Option<[Finite; 2]>,
    /// Windows `[start, end]` of time since deployment, s, without fixes (none).
    pub outage_windows_s: Vec<[Finite; 2]>,
    /// Probability that any one fix is lost, 0..1 (0).
    pub outage_probability: Fraction,
}

impl Default for NavFixFile {
    fn default() -> Self {
        let d = gnc::NavFixConfig::default();
        Self {
            rate_hz: pos(d.rate_hz),
            sigma_m: pos(d.sigma_m),
            bias_north_m: fin(0.0),
            bias_east_m: fin(0.0),
            max_altitude_m: nonneg(d.max_altitude_m),
            latency_s: nonneg(d.latency_s),
            outage_band_m: None,
            outage_windows_s: Vec::new(),
            outage_probability: frac(d.outage_probability),
        }
    }
}

/// `gnc.sensors.handover:` the entry navigation's error at parafoil deployment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandoverFile {
    /// 1-sigma horizontal error per axis, m (100).
    pub position_sigma_m: Positive,
    /// 1-sigma altitude error, m (100).
    pub altitude_sigma_m: Positive,
}

impl Default for HandoverFile {
    fn default() -> Self {
        Self {
            position_sigma_m: pos(100.0),
            altitude_sigma_m: pos(100.0),
        }
    }
}

impl SensorsFile {
    /// The hardware as designed, in SI units and radians (biases included).
    pub fn hardware(&self) -> gnc::SensorConfig {
        let a = &self.altimeter;
        let f = &self.nav_fix;
        gnc::SensorConfig {
            velocity_sigma_m_s: self.velocity_sigma_m_s.get(),
            airspeed_sigma_m_s: self.airspeed_sigma_m_s.get(),
            flight_path_sigma_rad: self.flight_path_sigma_deg.get().to_radians(),
            heading_sigma_rad: self.heading_sigma_deg.get().to_radians(),
            altimeter: gnc::AltimeterConfig {
                max_range_m: a.max_range_m.get(),
                min_range_m: a.min_range_m.get(),
                relative_sigma_high: a.relative_sigma_high.get(),
                relative_sigma_low: a.relative_sigma_low.get(),
                switch_altitude_m: a.switch_altitude_m.get(),
                relative_bias: a.relative_bias.get(),
            },
            nav_fix: gnc::NavFixConfig {
                rate_hz: f.rate_hz.get(),
                sigma_m: f.sigma_m.get(),
                bias_ned_m: [f.bias_north_m.get(), f.bias_east_m.get(), 0.0],
                max_altitude_m: f.max_altitude_m.get(),
                latency_s: f.latency_s.get(),
                outage_altitude_band_m: f.outage_band_m.map(|[lo, hi]| (lo.get(), hi.get())),
                outage_windows_s: f
                    .outage_windows_s
                    .iter()
                    .map(|[lo, hi]| (lo.get(), hi.get()))
                    .collect(),
                outage_probability: f.outage_probability.get(),
            },
            handover: gnc::HandoverConfig {
                position_sigma_m: self.handover.position_sigma_m.get(),
                altitude_sigma_m: self.handover.altitude_sigma_m.get(),
            },
        }
    }
}

/// The sensor models a GNC assumes for `hardware` as designed: the same noise levels, rates and
/// ranges, no biases (its filters model none).
pub fn assumed_sensors(hardware: &gnc::SensorConfig) -> gnc::SensorConfig {
    let mut s = hardware.clone();
    s.altimeter.relative_bias = 0.0;
    s.nav_fix.bias_ned_m = [0.0; 3];
    s
}
