//! The replay of Huygens' parachute descent through the measured atmosphere and winds.

use std::path::PathBuf;

use nalgebra::Vector3;
use parafoil_dyn::drogue::{DrogueParams, DrogueState, rk4_step};

use crate::run::descent::{DescentStep, Floor, fly_down};
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{
    Atmosphere, AtmosphereModel, EnvError, EnvSample, EnvSampler, Environment, GravityModel,
    TabulatedWind, WindModel, WindProfile, WindRow, frame,
};

use super::pds::{
    DriftMeasure, HasiRow, dwe_wind, hasi_altitude_at_m, hasi_atmosphere, hasi_crossing_time_s,
    hasi_descent_rate_m_s, measured_profile_drift_m,
};
use super::report::{
    RateComparison, ReplayConfig, ReplayResult, StepCheck, WindInput, WindVariant,
};
use super::*;

/// The air's velocity recovered from a parachute's measured horizontal velocity.
///
/// A drag body falling at vertical airspeed V relaxes toward the wind with the time constant
/// `tau = 2 (m / C_D A) / (rho V)` (the linearised drag on a small horizontal airspeed), so
/// while it descends through a shear its velocity `u` trails the wind `w`:
/// `du/dt = (w - u) / tau`, and with `du/dt = -V du/dz`,
///
/// ```text
/// w(z) = u(z) - L(z) du/dz,    L = V tau = 2 (m / C_D A) / rho,
/// ```
///
/// a lag *length* independent of the descent rate (L is 2.3 km under Huygens' main canopy at
/// 144 km, 5 km under the stabilizer at 110 km, 120 m at 40 km, 20 m near the ground). The
/// derivative is the central difference of `probe` over L itself, which also keeps the sample
/// noise from being amplified: `w(z) = u(z) - u(z + L/2) + u(z - L/2)`. `lag_length_m(z)` gives
/// L (m) at altitude z (m). The rows are `probe`'s altitudes; north and east alike.
pub fn probe_lag_corrected_wind(
    probe: &TabulatedWind,
    lag_length_m: impl Fn(f64) -> f64,
) -> Result<TabulatedWind, EnvError> {
    use titan_env::WindField;
    let rows = probe
        .rows()
        .iter()
        .map(|r| {
            let half = 0.5 * lag_length_m(r.altitude_m);
            let above = probe.wind_ned_m_s(r.altitude_m + half);
            let below = probe.wind_ned_m_s(r.altitude_m - half);
            WindRow {
                altitude_m: r.altitude_m,
                north_m_s: r.north_m_s - above.x + below.x,
                east_m_s: r.east_m_s - above.y + below.y,
            }
        })
        .collect();
    TabulatedWind::new(rows)
}

/// The environment the replay flies through: HASI atmosphere, inverse-square gravity, the DWE
/// zonal wind (corrected for the probe's lag unless `config.wind` is
/// [`WindInput::AsMeasured`]), density scale 1.
pub fn huygens_environment(
    data: &HuygensData,
    config: &ReplayConfig,
) -> Result<Environment, ValidateError> {
    let table_err = |path: PathBuf| {
        move |e: EnvError| ValidateError::Table {
            path,
            message: e.to_string(),
        }
    };
    let hasi_path = data.dir.join(HASI_DESCENT_FILE);
    let wind_path = data.dir.join(ZONAL_WIND_FILE);
    let atmosphere = hasi_atmosphere(&data.hasi).map_err(table_err(hasi_path))?;
    let probe = dwe_wind(&data.wind).map_err(table_err(wind_path.clone()))?;
    let wind = match config.wind {
        WindInput::AsMeasured => probe,
        WindInput::ProbeLagCorrected => {
            // Huygens' own canopy at each altitude: the main above where HASI was at the
            // release time, the stabilizer below.
            let release_alt_m = hasi_altitude_at_m(&data.hasi, config.switch_time_s);
            let lag = |z: f64| {
                let m_per_cda = if z > release_alt_m {
                    config.main_mass_per_drag_area_kg_m2
                } else {
                    config.stabilizer_mass_per_drag_area_kg_m2
                };
                2.0 * m_per_cda / atmosphere.density_kg_m3(z)
            };
            probe_lag_corrected_wind(&probe, lag).map_err(table_err(wind_path))?
        }
    };
    Ok(Environment {
        atmosphere: AtmosphereModel::Table(atmosphere),
        gravity: GravityModel::default(),
        wind: WindModel {
            profile: WindProfile::Table(wind),
            meridional_m_s: 0.0,
        },
        density_scale: 1.0,
    })
}

/// The environment sample with its wind turned into the local horizontal plane.
///
/// `Environment` gives winds in the target's NED axes, which are horizontal only near the
/// target. Huygens drifts 166 km, 3.7 degrees of Titan's arc, where a 100 m/s "east" wind in
/// target axes would have a 6 m/s vertical part: a spurious climb or sink that is a tenth of
/// the descent rate. The wind's north and east parts are laid along the local north and east
/// (the target axes projected onto the local horizontal), as the DWE measured them.
#[inline]
pub(super) fn with_local_horizontal_wind(
    mut e: EnvSample,
    position_ned_m: &Vector3<f64>,
) -> EnvSample {
    let up = -frame::local_down_ned(position_ned_m);
    let horizontal = |axis: Vector3<f64>| (axis - up * axis.dot(&up)).normalize();
    let w = e.wind_ned_m_s;
    e.wind_ned_m_s = horizontal(Vector3::x()) * w.x + horizontal(Vector3::y()) * w.y + up * (-w.z);
    e
}

/// Signed eastward arc (m) on the reference sphere from `a` to `b` (target NED positions, m).
pub(super) fn east_arc_m(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let c = frame::centre_ned_m();
    let (ra, rb) = ((a - c).normalize(), (b - c).normalize());
    let angle = ra.cross(&rb).norm().atan2(ra.dot(&rb));
    let sign = if (b - a).y >= 0.0 { 1.0 } else { -1.0 };
    sign * MEAN_RADIUS_M * angle
}

/// The replay's state as it crossed an altitude (or the ground).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Mark {
    /// Time, s after T0.
    pub(super) time_s: f64,
    /// Position, target NED, m.
    pub(super) position_ned_m: Vector3<f64>,
    /// Descent rate, m/s (down).
    pub(super) descent_rate_m_s: f64,
    /// Eastward distance flown at altitude since the start, m: the integral of the velocity
    /// along the local east.
    pub(super) path_east_m: f64,
}

/// Simulated drifts, m east, from the first wind sample altitude.
#[derive(Debug, Clone, Copy)]
struct Drifts {
    /// Flown at altitude, to impact.
    at_altitude_m: f64,
    /// Flown at altitude, to 40 km.
    above_40km_m: f64,
    /// Arc on the surface, to impact.
    ground_m: f64,
}

/// Raw outcome of one replay.
pub(super) struct Flight {
    pub(super) start_speed_m_s: f64,
    pub(super) switch_altitude_m: f64,
    pub(super) impact: Mark,
    /// Crossings of the requested altitudes, in the order requested (`None` if never crossed).
    pub(super) crossings: Vec<Option<Mark>>,
}

/// Unit vector of the local east at `position_ned_m` (m): the target's east axis laid into the
/// local horizontal plane.
#[inline]
fn local_east_ned(position_ned_m: &Vector3<f64>) -> Vector3<f64> {
    let up = -frame::local_down_ned(position_ned_m);
    let y = Vector3::y();
    (y - up * y.dot(&up)).normalize()
}

#[inline]
fn east_speed_m_s(s: &DrogueState) -> f64 {
    s.velocity_ned_m_s.dot(&local_east_ned(&s.position_ned_m))
}

fn model_err(field: &'static str) -> impl Fn(parafoil_dyn::drogue::DrogueError) -> ValidateError {
    move |e| ValidateError::Model {
        field,
        message: e.to_string(),
    }
}

/// Flies the replay and records (time, position, descent rate) at each of `marks` (m).
pub(super) fn fly_replay(
    env: &Environment,
    start: &HasiRow,
    config: &ReplayConfig,
    marks: &[f64],
) -> Result<Flight, ValidateError> {
    if !(config.step_s.is_finite() && config.step_s > 0.0) {
        return Err(ValidateError::Model {
            field: "step_s",
            message: format!("must be finite and > 0, got {}", config.step_s),
        });
    }
    let main =
        DrogueParams::from_mass_per_drag_area(config.mass_kg, config.main_mass_per_drag_area_kg_m2)
            .map_err(model_err("main_mass_per_drag_area_kg_m2"))?;
    let stabilizer = DrogueParams::from_mass_per_drag_area(
        config.mass_kg,
        config.stabilizer_mass_per_drag_area_kg_m2,
    )
    .map_err(model_err("stabilizer_mass_per_drag_area_kg_m2"))?;

    let sampler = env.sampler(None);
    let sample = |t: f64, p: &Vector3<f64>, v: &Vector3<f64>| {
        with_local_horizontal_wind(sampler.sample(t, p, v), p)
    };
    // Above the target: only the sphere matters, the origin of the drift is arbitrary.
    let p0 = Vector3::new(0.0, 0.0, -start.altitude_m);
    let e0 = sample(start.time_s, &p0, &Vector3::zeros());
    let params_at = |t: f64| {
        if t < config.switch_time_s {
            &main
        } else {
            &stabilizer
        }
    };
    let vt =
        params_at(start.time_s).terminal_speed_m_s(e0.density_kg_m3, e0.gravity_ned_m_s2.norm());
    let start_state = DrogueState {
        position_ned_m: p0,
        velocity_ned_m_s: e0.wind_ned_m_s + frame::local_down_ned(&p0) * vt,
    };
    // Land a step exactly on the canopy release so each step sees one parachute.
    let step = |t: f64, s: &DrogueState, _alt: f64| {
        let mut h = config.step_s;
        if t < config.switch_time_s && t + h > config.switch_time_s {
            h = config.switch_time_s - t;
        }
        (h, rk4_step(params_at(t), s, t, h, sample))
    };
    let mut path_east_m = 0.0;
    let mut switch_altitude_m = f64::NAN;
    let mut crossings = vec![None; marks.len()];
    let mut impact = None;
    let each = |d: &DescentStep| {
        // Trapezoid: second order like the linear interpolation of the crossings.
        let next_path_east_m =
            path_east_m + 0.5 * d.h_s * (east_speed_m_s(&d.before) + east_speed_m_s(&d.after));
        let mark_at = |z: f64| {
            let f = d.fraction(z);
            let (s, time_s) = d.at(f);
            let p = s.position_ned_m;
            Mark {
                time_s,
                position_ned_m: p,
                descent_rate_m_s: -frame::climb_rate_m_s(&p, &s.velocity_ned_m_s),
                path_east_m: path_east_m + f * (next_path_east_m - path_east_m),
            }
        };
        for (z, slot) in marks.iter().zip(crossings.iter_mut()) {
            if slot.is_none() && d.crosses(*z) {
                *slot = Some(mark_at(*z));
            }
        }
        if d.alt_after_m <= 0.0 {
            impact = Some(mark_at(0.0));
            return;
        }
        path_east_m = next_path_east_m;
        if switch_altitude_m.is_nan() && d.t_s + d.h_s >= config.switch_time_s {
            switch_altitude_m = d.alt_after_m;
        }
    };
    let landed = fly_down(
        start_state,
        start.altitude_m,
        start.time_s,
        // The replay's altitudes are the probe's above its landing site: the ground is at 0.
        Floor::Altitude(0.0),
        config.max_time_s,
        step,
        each,
    );
    match (landed, impact) {
        (Some(_), Some(impact)) => Ok(Flight {
            start_speed_m_s: vt,
            switch_altitude_m,
            impact,
            crossings,
        }),
        _ => Err(ValidateError::NoImpact {
            limit_s: config.max_time_s,
        }),
    }
}

/// Replays Huygens' parachute descent through the measured atmosphere and winds and compares
/// it with the measurements (module docs give the set-up). Also flies it at half the step.
pub fn replay_huygens(
    data: &HuygensData,
    config: &ReplayConfig,
) -> Result<ReplayResult, ValidateError> {
    let env = huygens_environment(data, config)?;
    // The DWE profile as measured, for the drift the data imply on their own.
    let wind_table = dwe_wind(&data.wind).map_err(|e| ValidateError::Table {
        path: data.dir.join(ZONAL_WIND_FILE),
        message: e.to_string(),
    })?;
    let wind_table = &wind_table;
    let wind_top_altitude_m = wind_table.rows().last().map_or(f64::NAN, |r| r.altitude_m);
    let start = data
        .hasi
        .iter()
        .max_by(|a, b| a.altitude_m.total_cmp(&b.altitude_m))
        .copied()
        .ok_or_else(|| ValidateError::Table {
            path: data.dir.join(HASI_DESCENT_FILE),
            message: "no rows".into(),
        })?;
    // Drift counts from the first wind sample; if the start is below it, from the start.
    let drift_from_m = wind_top_altitude_m.min(start.altitude_m);
    let mut marks = vec![drift_from_m, DRIFT_SPLIT_ALTITUDE_M];
    marks.extend(MEASURED_DESCENT_RATES.iter().map(|r| r.0));

    let summarise = |flight: &Flight| {
        let from = flight.crossings[0].unwrap_or(flight.impact);
        let to_40 = flight.crossings[1].unwrap_or(flight.impact);
        Drifts {
            at_altitude_m: flight.impact.path_east_m - from.path_east_m,
            above_40km_m: to_40.path_east_m - from.path_east_m,
            ground_m: east_arc_m(&from.position_ned_m, &flight.impact.position_ned_m),
        }
    };
    let flight = fly_replay(&env, &start, config, &marks)?;
    let drifts = summarise(&flight);

    let half = ReplayConfig {
        step_s: 0.5 * config.step_s,
        ..*config
    };
    let fine = fly_replay(&env, &start, &half, &marks)?;
    let fine_drifts = summarise(&fine);

    let other_config = ReplayConfig {
        wind: config.wind.other(),
        ..*config
    };
    let other = fly_replay(
        &huygens_environment(data, &other_config)?,
        &start,
        &other_config,
        &marks,
    )?;
    let other_drifts = summarise(&other);

    let rates = MEASURED_DESCENT_RATES
        .iter()
        .zip(&flight.crossings[2..])
        .map(|(&(z, published), c)| RateComparison {
            altitude_m: z,
            simulated_m_s: c.map_or(f64::NAN, |c| c.descent_rate_m_s),
            published_m_s: published,
            hasi_m_s: hasi_descent_rate_m_s(&data.hasi, z),
            simulated_time_s: c.map_or(f64::NAN, |c| c.time_s),
            hasi_time_s: hasi_crossing_time_s(&data.hasi, z),
        })
        .collect();

    let time_error_fraction =
        (flight.impact.time_s - MEASURED_DESCENT_TIME_S) / MEASURED_DESCENT_TIME_S;
    let drift_error_m = drifts.at_altitude_m - MEASURED_DRIFT_M;
    let time_pass = time_error_fraction.abs() <= TIME_TOLERANCE_FRACTION;
    let drift_pass = drift_error_m.abs() <= DRIFT_TOLERANCE_M;
    let data_drift = |to_m: f64, measure: DriftMeasure| {
        measured_profile_drift_m(&data.hasi, wind_table, drift_from_m, to_m, measure)
    };
    Ok(ReplayResult {
        config: *config,
        start_time_s: start.time_s,
        start_altitude_m: start.altitude_m,
        start_speed_m_s: flight.start_speed_m_s,
        switch_altitude_m: flight.switch_altitude_m,
        wind_top_altitude_m,
        descent_time_s: flight.impact.time_s,
        measured_descent_time_s: MEASURED_DESCENT_TIME_S,
        time_error_fraction,
        drift_m: drifts.at_altitude_m,
        measured_drift_m: MEASURED_DRIFT_M,
        drift_error_m,
        drift_above_40km_m: drifts.above_40km_m,
        measured_drift_above_40km_m: MEASURED_DRIFT_ABOVE_40KM_M,
        ground_drift_m: drifts.ground_m,
        data_drift_m: data_drift(0.0, DriftMeasure::AtAltitude),
        data_drift_above_40km_m: data_drift(DRIFT_SPLIT_ALTITUDE_M, DriftMeasure::AtAltitude),
        data_ground_drift_m: data_drift(0.0, DriftMeasure::Ground),
        rates,
        impact_vertical_speed_m_s: flight.impact.descent_rate_m_s,
        measured_impact_speed_m_s: MEASURED_IMPACT_SPEED_M_S,
        time_pass,
        drift_pass,
        passed: time_pass && drift_pass,
        step_check: StepCheck {
            half_step_s: half.step_s,
            descent_time_change_s: fine.impact.time_s - flight.impact.time_s,
            drift_change_m: fine_drifts.at_altitude_m - drifts.at_altitude_m,
        },
        other_wind: WindVariant {
            wind: other_config.wind,
            descent_time_s: other.impact.time_s,
            drift_m: other_drifts.at_altitude_m,
            drift_above_40km_m: other_drifts.above_40km_m,
            ground_drift_m: other_drifts.ground_m,
        },
    })
}
