//! Shared helpers for the integration tests: small environment samplers and vehicle variants.
#![allow(dead_code)] // each test binary uses a different subset

use nalgebra::Vector3;
use parafoil_dyn::{AeroCoefficients, VehicleParams};
use titan_env::constants::GM_M3_S2;
use titan_env::frame::{altitude_m, centre_ned_m};
use titan_env::{EnvSample, EnvSampler};

/// Surface density of the corrected exponential atmosphere, kg/m^3 (docs/physics.md note 1).
pub const RHO0: f64 = 5.43;
/// Its scale height, m (docs/physics.md note 1: 19.5 km).
pub const SCALE_HEIGHT_M: f64 = 19_500.0;
/// Titan surface gravity GM/R^2, m/s^2 (docs/physics.md section 3).
pub const G0: f64 = 1.3543;

/// Exponential density rho = 5.43 exp(-h / 19.5 km) with inverse-square gravity toward Titan's
/// centre and a constant wind (zero wind rate).
pub struct ExpEnv {
    pub wind_ned_m_s: Vector3<f64>,
}

impl ExpEnv {
    pub fn still() -> Self {
        Self {
            wind_ned_m_s: Vector3::zeros(),
        }
    }
}

pub fn exp_density(h_m: f64) -> f64 {
    RHO0 * (-h_m / SCALE_HEIGHT_M).exp()
}

pub fn gravity_ned(p: &Vector3<f64>) -> Vector3<f64> {
    let d = centre_ned_m() - p;
    let r = d.norm();
    d * (GM_M3_S2 / (r * r * r))
}

impl EnvSampler for ExpEnv {
    fn sample(&self, _t: f64, p: &Vector3<f64>, _v: &Vector3<f64>) -> EnvSample {
        EnvSample {
            density_kg_m3: exp_density(altitude_m(p)),
            gravity_ned_m_s2: gravity_ned(p),
            wind_ned_m_s: self.wind_ned_m_s,
            wind_rate_ned_m_s2: Vector3::zeros(),
        }
    }
}

/// The paper's vehicle with every aerodynamic coefficient and the payload drag set to zero:
/// only inertia (rigid, enclosed air, apparent mass) remains.
pub fn no_aero_params() -> VehicleParams {
    let mut p = VehicleParams {
        aero: AeroCoefficients {
            cd0: 0.0,
            cd_alpha2: 0.0,
            cd_delta_s: 0.0,
            cy_beta: 0.0,
            cl0: 0.0,
            cl_alpha: 0.0,
            cl_delta_s: 0.0,
            cm0: 0.0,
            cm_alpha: 0.0,
            cm_q: 0.0,
            cl_beta: 0.0,
            cl_p: 0.0,
            cl_r: 0.0,
            cl_delta_a: 0.0,
            cn_beta: 0.0,
            cn_p: 0.0,
            cn_r: 0.0,
            cn_delta_a: 0.0,
            cd_inlet: 0.0,
            cd_lines: 0.0,
            cd_roughness: 0.0,
        },
        ..VehicleParams::default()
    };
    p.payload.drag_coefficient = 0.0;
    p
}

/// Heading (yaw) unwrapped across steps: `prev` is the previous unwrapped value (rad).
pub fn unwrap_angle(prev: f64, new_wrapped: f64) -> f64 {
    let mut d = new_wrapped - prev.rem_euclid(std::f64::consts::TAU);
    while d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    }
    while d < -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    prev + d
}

/// Yaw inertias about the common z axis (kg m^2) of the canopy (shell, enclosed air and the
/// Lissaman & Brown apparent inertia I_C) and of the payload box, by hand from Table 4 with
/// rigging 0 (so z is a principal axis of every part).
pub fn hand_yaw_inertias(p: &VehicleParams, rho: f64) -> (f64, f64) {
    let c = &p.canopy;
    let (b, ch, e) = (c.span_m, c.chord_m, c.anhedral_rad);
    let r = b / (2.0 * e);
    let syy = r * r * 0.5 * (1.0 - (2.0 * e).sin() / (2.0 * e));
    let sxx = ch * ch / 12.0;
    let v_e = 0.09 * ch * ch * b;
    let a_star = c.arc_height_m / b;
    let i_c = 0.0555 * rho * (1.0 + 8.0 * a_star * a_star) * c.thickness_m.powi(2) * b.powi(3);
    let canopy = (c.mass_kg + rho * v_e) * (sxx + syy) + i_c;
    let q = &p.payload;
    let payload = q.mass_kg * (q.length_m.powi(2) + q.width_m.powi(2)) / 12.0;
    (canopy, payload)
}
