//! Monte Carlo dispersions drawn for one run and applied to the nominal scenario.
//!
//! Each dispersed quantity draws from its own random stream, keyed by the campaign seed, the
//! run index and the quantity's name ([`crate::run::rng::named_stream`]), so run k's value of
//! one quantity does not depend on the thread count, the shard split, or which other
//! quantities are dispersed.

use super::sampling::{Design, Sampling};
use crate::run::rng::named_stream;
use crate::scenario::dispersion::{DispersionsFile, Distribution, PositionDispersion};

/// Draws `name`'s value for run `run` of campaign `seed` from its own stream.
pub fn draw(dist: &Distribution, seed: u64, run: u64, name: &str) -> f64 {
    dist.sample(&mut named_stream(seed, run, name))
}

/// The dispersed inputs of one run, by name, in [`DispersionsFile::scalars`] order (only the
/// dispersed ones), preceded by the deployment offsets when the position is dispersed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DispersedInputs {
    /// (column name, value) pairs.
    pub values: Vec<(&'static str, f64)>,
}

impl DispersedInputs {
    /// The value of `name`, if dispersed.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, v)| v)
    }
}

/// Draws run `run`'s dispersed inputs of campaign `seed`.
pub fn draw_inputs(spec: &DispersionsFile, seed: u64, run: u64) -> DispersedInputs {
    let mut values = Vec::new();
    if spec.deploy_position != PositionDispersion::None {
        let (dn, de) = spec
            .deploy_position
            .sample(&mut named_stream(seed, run, "deploy_position"));
        values.push(("deploy_offset_north_m", dn));
        values.push(("deploy_offset_east_m", de));
    }
    for (name, d) in spec.scalars() {
        if let Some(d) = d {
            values.push((name, draw(d, seed, run, name)));
        }
    }
    if let Some(d) = &spec.nav_fix_bias_m {
        for name in ["nav_fix_bias_north_m", "nav_fix_bias_east_m"] {
            values.push((name, draw(d, seed, run, name)));
        }
    }
    DispersedInputs { values }
}

/// Draws run `run`'s dispersed inputs under `design` ([`super::sampling`]): the random
/// design is [`draw_inputs`]; the others take one design dimension per dispersed scalar, in
/// the order of the columns (two for the deployment position, radius and azimuth or north
/// and east), and map it through the quantity's inverse CDF.
pub fn draw_design(spec: &DispersionsFile, design: &Design, run: u64) -> DispersedInputs {
    if design.sampling == Sampling::Random {
        return draw_inputs(spec, design.seed, run);
    }
    let mut dim = 0;
    let mut u = |name: &str| {
        dim += 1;
        design
            .uniform(run, dim - 1, name)
            .expect("a designed sampling gives every dimension a uniform")
    };
    let mut values = Vec::new();
    if spec.deploy_position != PositionDispersion::None {
        let u1 = u("deploy_position_1");
        let u2 = u("deploy_position_2");
        let (dn, de) = spec.deploy_position.inverse_cdf(u1, u2);
        values.push(("deploy_offset_north_m", dn));
        values.push(("deploy_offset_east_m", de));
    }
    for (name, d) in spec.scalars() {
        if let Some(d) = d {
            values.push((name, d.inverse_cdf(u(name))));
        }
    }
    if let Some(d) = &spec.nav_fix_bias_m {
        for name in ["nav_fix_bias_north_m", "nav_fix_bias_east_m"] {
            values.push((name, d.inverse_cdf(u(name))));
        }
    }
    DispersedInputs { values }
}

/// The number of design dimensions `spec` needs ([`draw_design`]).
pub fn design_dimensions(spec: &DispersionsFile) -> usize {
    let position = if spec.deploy_position == PositionDispersion::None {
        0
    } else {
        2
    };
    position
        + spec.scalars().iter().filter(|(_, d)| d.is_some()).count()
        + if spec.nav_fix_bias_m.is_some() { 2 } else { 0 }
}

/// Column names of the dispersed inputs of a spec (the same for every run).
pub fn input_columns(spec: &DispersionsFile) -> Vec<&'static str> {
    draw_inputs(spec, 0, 0)
        .values
        .into_iter()
        .map(|(n, _)| n)
        .collect()
}

/// The scenario of one run: `nominal` with `inputs` applied to its runtime fields. Its
/// `file` stays the nominal file, and [`crate::Scenario::dispersed`] says so.
pub fn apply(nominal: &crate::Scenario, inputs: &DispersedInputs) -> crate::Scenario {
    use titan_env::WindProfile;

    let mut s = nominal.clone();
    s.dispersed = true;
    let get = |n: &str| inputs.get(n);
    let m = &mut s.mission;
    let north = m.initial_position_ned_m.x + get("deploy_offset_north_m").unwrap_or(0.0);
    let east = m.initial_position_ned_m.y + get("deploy_offset_east_m").unwrap_or(0.0);
    // Altitudes stay above 100 m so a wild draw cannot start the run underground.
    m.initial_altitude_m =
        (m.initial_altitude_m + get("deploy_altitude_m").unwrap_or(0.0)).max(100.0);
    m.initial_position_ned_m = crate::scenario::ned_at_altitude(north, east, m.initial_altitude_m);
    m.initial_heading_rad += get("deploy_heading_deg").unwrap_or(0.0).to_radians();
    m.initial_airspeed_m_s =
        (m.initial_airspeed_m_s + get("deploy_airspeed_m_s").unwrap_or(0.0)).max(1.0);

    let wind = &mut s.environment.wind;
    if let Some(k) = get("wind_speed_scale") {
        match &mut wind.profile {
            WindProfile::Calm => {}
            WindProfile::Logistic(l) => l.w300_m_s *= k,
            WindProfile::Table(t) => {
                let rows = t
                    .rows()
                    .iter()
                    .map(|r| titan_env::WindRow {
                        north_m_s: r.north_m_s * k,
                        east_m_s: r.east_m_s * k,
                        ..*r
                    })
                    .collect();
                // Scaling finite rows keeps them valid; keep the nominal table otherwise.
                if let Ok(scaled) = titan_env::TabulatedWind::new(rows) {
                    *t = scaled;
                }
            }
        }
    }
    if let WindProfile::Logistic(l) = &mut wind.profile {
        l.z0_m *= get("wind_z0_scale").unwrap_or(1.0);
        l.scale_length_m *= get("wind_length_scale").unwrap_or(1.0);
    }
    wind.meridional_m_s += get("wind_meridional_m_s").unwrap_or(0.0);
    if let (Some(k), Some(t)) = (get("turbulence_scale"), s.perturbations.turbulence.as_mut()) {
        t.sigma_aloft_m_s *= k;
        t.sigma_boundary_m_s *= k;
    }
    s.environment.density_scale *= get("density_scale").unwrap_or(1.0);
    s.vehicle.payload.mass_kg *= get("payload_mass_scale").unwrap_or(1.0);
    if let Some(k) = get("lift_scale") {
        let a = &mut s.vehicle.aero;
        a.cl0 *= k;
        a.cl_alpha *= k;
        a.cl_delta_s *= k;
    }
    if let Some(k) = get("drag_scale") {
        let a = &mut s.vehicle.aero;
        a.cd0 *= k;
        a.cd_alpha2 *= k;
        a.cd_delta_s *= k;
        a.cd_inlet *= k;
        a.cd_lines *= k;
        a.cd_roughness *= k;
    }
    if let Some(k) = get("sensor_noise_scale") {
        let sensors = &mut s.sensors;
        sensors.imu = sensors.imu.scaled(k);
        sensors.pitot.sigma_m_s *= k;
        sensors.pitot.bias_sigma_m_s *= k;
        sensors.pitot.scale_factor_sigma *= k;
        sensors.altimeter.relative_sigma_high *= k;
        sensors.altimeter.relative_sigma_low *= k;
        sensors.altimeter.relative_bias_sigma *= k;
        sensors.nav_fix.match_sigma_px *= k;
        sensors.nav_fix.floor_sigma_m *= k;
        sensors.nav_fix.registration_sigma_m *= k;
    }
    s.sensors.altimeter.relative_bias += get("altimeter_bias").unwrap_or(0.0);
    s.sensors.nav_fix.bias_ned_m[0] += get("nav_fix_bias_north_m").unwrap_or(0.0);
    s.sensors.nav_fix.bias_ned_m[1] += get("nav_fix_bias_east_m").unwrap_or(0.0);
    if let (Some(k), Some(d)) = (get("drogue_drag_area_scale"), s.mission.drogue.as_mut()) {
        d.mass_per_drag_area_kg_m2 /= k;
    }
    let (dt, dh) = (get("fault_at_s"), get("fault_below_altitude_m"));
    for f in &mut s.faults {
        use crate::scenario::faults::FaultTrigger;
        match &mut f.trigger {
            FaultTrigger::AtTime(t) => *t = (*t + dt.unwrap_or(0.0)).max(0.0),
            FaultTrigger::BelowAltitude(h) => *h = (*h + dh.unwrap_or(0.0)).max(0.0),
        }
    }
    s
}
