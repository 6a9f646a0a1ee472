//! What the Huygens replay is asked ([`ReplayConfig`]) and what it reports ([`ReplayResult`]).

use parafoil_dyn::drogue::{
    HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2, HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2,
};
use serde::Serialize;

#[cfg(doc)]
use super::{
    DRIFT_TOLERANCE_M, MEASURED_DESCENT_TIME_S, MEASURED_DRIFT_ABOVE_40KM_M, MEASURED_DRIFT_M,
    MEASURED_IMPACT_SPEED_M_S, TIME_TOLERANCE_FRACTION,
    pds::{DriftMeasure, measured_profile_drift_m},
    replay::probe_lag_corrected_wind,
};

/// What the replay uses as the wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WindInput {
    /// The DWE profile with the probe's parachute lag removed ([`probe_lag_corrected_wind`]).
    /// The DWE measured the probe's horizontal velocity (the Doppler shift of its radio
    /// signal), which trails the air by the very lag the drag model adds again; using the
    /// profile as the wind counts that lag twice.
    ProbeLagCorrected,
    /// The DWE profile used directly as the wind.
    AsMeasured,
}

impl WindInput {
    /// The other choice.
    pub fn other(self) -> Self {
        match self {
            Self::ProbeLagCorrected => Self::AsMeasured,
            Self::AsMeasured => Self::ProbeLagCorrected,
        }
    }
}

/// Settings of the Huygens replay; [`Default`] is the documented probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplayConfig {
    /// Suspended mass, kg: the descent module, ~200 kg (the 319 kg probe less its front shield
    /// and back cover). Without buoyancy only the mass per drag area shapes the trajectory.
    pub mass_kg: f64,
    /// Mass per drag area under the main canopy, kg/m^2.
    pub main_mass_per_drag_area_kg_m2: f64,
    /// Mass per drag area under the stabilizer, kg/m^2.
    pub stabilizer_mass_per_drag_area_kg_m2: f64,
    /// Main canopy release (stabilizer takes over), s after T0.
    pub switch_time_s: f64,
    /// Fixed RK4 step, s.
    pub step_s: f64,
    /// Give up after this time, s after T0.
    pub max_time_s: f64,
    /// Wind: the DWE profile corrected for the probe's lag, or as measured.
    pub wind: WindInput,
}

impl Default for ReplayConfig {
    /// docs/physics.md section 5: 7.1 kg/m^2 until T0 + 900 s, then 41.6 kg/m^2; 200 kg; 0.2 s step.
    fn default() -> Self {
        Self {
            mass_kg: 200.0,
            main_mass_per_drag_area_kg_m2: HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2,
            stabilizer_mass_per_drag_area_kg_m2: HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2,
            switch_time_s: 900.0,
            // The velocity relaxes to terminal in v_t / g ~ 4-40 s; halving 0.2 s changes the
            // descent time by well under 0.01 s (see `ReplayResult::step_check`).
            step_s: 0.2,
            max_time_s: 20_000.0,
            wind: WindInput::ProbeLagCorrected,
        }
    }
}

/// State of the replay as it crossed an altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// The altitude, m.
    pub altitude_m: f64,
    /// Time, s after T0.
    pub time_s: f64,
    /// Descent rate, m/s (positive down).
    pub descent_rate_m_s: f64,
    /// Eastward ground distance from the start point, m (arc on the reference sphere).
    pub east_m: f64,
}

/// The simulated descent rate and time next to Huygens' at one altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RateComparison {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Simulated descent rate, m/s (positive down).
    pub simulated_m_s: f64,
    /// Published rate (docs/physics.md section 5), m/s.
    pub published_m_s: f64,
    /// Rate from the HASI time and altitude columns ([`hasi_descent_rate_m_s`](super::hasi_descent_rate_m_s)), m/s.
    pub hasi_m_s: Option<f64>,
    /// Simulated time at this altitude, s after T0.
    pub simulated_time_s: f64,
    /// HASI time at this altitude, s after T0.
    pub hasi_time_s: Option<f64>,
}

/// The replay flown with the other [`WindInput`], for comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindVariant {
    /// The wind input of this replay.
    pub wind: WindInput,
    /// Descent time from T0 to impact, s.
    pub descent_time_s: f64,
    /// Drift at altitude from the first wind sample altitude to impact, m.
    pub drift_m: f64,
    /// Drift at altitude down to 40 km, m.
    pub drift_above_40km_m: f64,
    /// Drift over the ground to impact, m.
    pub ground_drift_m: f64,
}

/// Sensitivity of the replay to its step: the same replay at half the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepCheck {
    /// The halved step, s.
    pub half_step_s: f64,
    /// Descent time at the halved step minus the nominal one, s.
    pub descent_time_change_s: f64,
    /// Drift at the halved step minus the nominal one, m.
    pub drift_change_m: f64,
}

/// The simulated Huygens descent next to the measured one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayResult {
    /// The settings flown.
    pub config: ReplayConfig,
    /// Start time (first HASI row), s after T0.
    pub start_time_s: f64,
    /// Start altitude (first HASI row), m.
    pub start_altitude_m: f64,
    /// Terminal (start) descent speed under the main canopy, m/s.
    pub start_speed_m_s: f64,
    /// Altitude at the main canopy release, m.
    pub switch_altitude_m: f64,
    /// Altitude of the first (highest) DWE wind sample, where the drift starts counting, m.
    pub wind_top_altitude_m: f64,
    /// Simulated descent time from T0 to impact, s.
    pub descent_time_s: f64,
    /// Measured descent time, s ([`MEASURED_DESCENT_TIME_S`]).
    pub measured_descent_time_s: f64,
    /// (simulated - measured) / measured descent time.
    pub time_error_fraction: f64,
    /// Simulated eastward drift from the first wind sample altitude to impact, m, flown at
    /// altitude ([`DriftMeasure::AtAltitude`], as the measured value is defined).
    pub drift_m: f64,
    /// Measured drift, m ([`MEASURED_DRIFT_M`]).
    pub measured_drift_m: f64,
    /// Simulated minus measured drift, m.
    pub drift_error_m: f64,
    /// Simulated drift at altitude from the first wind sample altitude down to 40 km, m.
    pub drift_above_40km_m: f64,
    /// Measured drift above 40 km, m ([`MEASURED_DRIFT_ABOVE_40KM_M`]).
    pub measured_drift_above_40km_m: f64,
    /// Simulated drift over the ground ([`DriftMeasure::Ground`]) to impact, m: how far east
    /// of the point below the 144 km crossing the probe landed.
    pub ground_drift_m: f64,
    /// Drift at altitude implied by the HASI timeline and the DWE speeds alone
    /// ([`measured_profile_drift_m`]), m: the measured drift recomputed from the data files.
    pub data_drift_m: f64,
    /// Same as `data_drift_m`, above 40 km, m.
    pub data_drift_above_40km_m: f64,
    /// Same as `data_drift_m`, over the ground, m.
    pub data_ground_drift_m: f64,
    /// Descent rates at the published altitudes.
    pub rates: Vec<RateComparison>,
    /// Simulated vertical speed at impact, m/s (down).
    pub impact_vertical_speed_m_s: f64,
    /// Measured impact speed, m/s ([`MEASURED_IMPACT_SPEED_M_S`]).
    pub measured_impact_speed_m_s: f64,
    /// Whether the descent time is within [`TIME_TOLERANCE_FRACTION`] of the measured one.
    pub time_pass: bool,
    /// Whether the drift is within [`DRIFT_TOLERANCE_M`] of the measured one.
    pub drift_pass: bool,
    /// Both acceptance checks pass.
    pub passed: bool,
    /// The same replay at half the step.
    pub step_check: StepCheck,
    /// The same replay with the other wind input.
    pub other_wind: WindVariant,
}
