//! The constants of a vehicle as the aerodynamics and the equations of motion read them, for
//! one vehicle (`f64`) or several in lanes (a Monte Carlo run disperses the mass and the
//! aerodynamic coefficients, so two lanes are two vehicles). Units SI, body frame
//! forward-right-down.

use crate::real::{Real, V3};
use crate::vehicle::Vehicle;

/// What the derivative reads of a vehicle, per lane (a Monte Carlo run disperses the mass and
/// the aerodynamic coefficients, so two lanes are two vehicles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleConstants<T> {
    pub(crate) z_canopy: T,
    pub(crate) z_payload: T,
    pub(crate) cos_mu: T,
    pub(crate) sin_mu: T,
    pub(crate) area: T,
    pub(crate) span: T,
    pub(crate) chord: T,
    pub(crate) cd_base: T,
    pub(crate) k: [T; 17],
    pub(crate) payload_cd: T,
    pub(crate) payload_area_factors: V3<T>,
    pub(crate) payload_volume: T,
    pub(crate) enclosed_air_volume: T,
    pub(crate) solid_mass: T,
    /// Steady Munk moment on: 1 or 0 per lane (compared with 0.5).
    pub(crate) munk: T,
}

impl VehicleConstants<f64> {
    /// The constants of `vehicle` (built once per model: [`crate::SixDof`] caches them).
    pub fn of(vehicle: &Vehicle) -> Self {
        let p = vehicle.params();
        let k = &p.aero;
        let (cos_mu, sin_mu) = vehicle.rigging_cos_sin();
        Self {
            z_canopy: vehicle.z_canopy_m(),
            z_payload: vehicle.z_payload_m(),
            cos_mu,
            sin_mu,
            area: vehicle.area_m2(),
            span: p.canopy.span_m,
            chord: p.canopy.chord_m,
            cd_base: vehicle.cd_base(),
            k: [
                k.cl0,
                k.cl_alpha,
                k.cl_delta_s,
                k.cd_alpha2,
                k.cd_delta_s,
                k.cy_beta,
                k.cl_beta,
                k.cl_p,
                k.cl_r,
                k.cl_delta_a,
                k.cm0,
                k.cm_alpha,
                k.cm_q,
                k.cn_beta,
                k.cn_p,
                k.cn_r,
                k.cn_delta_a,
            ],
            payload_cd: p.payload.drag_coefficient,
            payload_area_factors: (*vehicle.payload_area_factors_m2()).into(),
            payload_volume: vehicle.payload_volume_m3(),
            enclosed_air_volume: vehicle.enclosed_air_volume_m3(),
            solid_mass: vehicle.solid_mass_kg(),
            munk: if p.munk_moment { 1.0 } else { 0.0 },
        }
    }
}

impl<T: Real> VehicleConstants<T> {
    /// Lane `i` from the constants `one(i)` of one vehicle.
    pub fn pack<'a>(one: impl Fn(usize) -> &'a VehicleConstants<f64>) -> Self {
        let f = |g: fn(&VehicleConstants<f64>) -> f64| T::from_lanes(|i| g(one(i)));
        Self {
            z_canopy: f(|v| v.z_canopy),
            z_payload: f(|v| v.z_payload),
            cos_mu: f(|v| v.cos_mu),
            sin_mu: f(|v| v.sin_mu),
            area: f(|v| v.area),
            span: f(|v| v.span),
            chord: f(|v| v.chord),
            cd_base: f(|v| v.cd_base),
            k: std::array::from_fn(|j| T::from_lanes(|i| one(i).k[j])),
            payload_cd: f(|v| v.payload_cd),
            payload_area_factors: V3::new(
                f(|v| v.payload_area_factors.x),
                f(|v| v.payload_area_factors.y),
                f(|v| v.payload_area_factors.z),
            ),
            payload_volume: f(|v| v.payload_volume),
            enclosed_air_volume: f(|v| v.enclosed_air_volume),
            solid_mass: f(|v| v.solid_mass),
            munk: f(|v| v.munk),
        }
    }
}
