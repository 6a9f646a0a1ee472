//! The energy-management pattern: a ground-fixed loiter circle and its course law.

use std::f64::consts::FRAC_PI_2;

use titan_env::fastmath as fm;

use super::model::PlanningModel;
use crate::angles::{norm2, wrap_pi};

/// A ground-fixed loiter circle (its radius follows the altitude, see
/// [`PlanningModel::loiter_radius_m`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loiter {
    /// Centre north, m (target NED).
    pub centre_north_m: f64,
    /// Centre east, m (target NED).
    pub centre_east_m: f64,
    /// Turning right (heading increasing) when true.
    pub clockwise: bool,
}

impl Loiter {
    /// The loiter for a vehicle at (`north_m`, `east_m`) (m) on ground course `course_rad`
    /// (rad): centred `loiter_centre_distance_m` downwind of the target (wind at the target's
    /// ground, [`PlanningModel::ground_altitude_m`], from the planning wind) or, in near calm,
    /// on the vehicle's side; turning toward the centre (clockwise when the centre lies to the
    /// right of the course).
    pub fn choose(model: &PlanningModel<'_>, north_m: f64, east_m: f64, course_rad: f64) -> Self {
        let cfg = model.config;
        let w = model.wind.wind_ne(model.ground_altitude_m);
        let wn = norm2(w[0], w[1]);
        let (un, ue) = if wn >= cfg.into_wind_min_m_s {
            (w[0] / wn, w[1] / wn)
        } else {
            let d = norm2(north_m, east_m);
            if d > 1.0 {
                (north_m / d, east_m / d)
            } else {
                (1.0, 0.0)
            }
        };
        let (cn, ce) = (
            un * cfg.loiter_centre_distance_m,
            ue * cfg.loiter_centre_distance_m,
        );
        let (sc, cc) = titan_env::fastmath::sin_cos(course_rad);
        let cross = cc * (ce - east_m) - sc * (cn - north_m);
        Self {
            centre_north_m: cn,
            centre_east_m: ce,
            clockwise: cross >= 0.0,
        }
    }

    /// Distance from (`north_m`, `east_m`) (m) to the centre, m.
    #[inline]
    pub fn distance_m(&self, north_m: f64, east_m: f64) -> f64 {
        norm2(north_m - self.centre_north_m, east_m - self.centre_east_m)
    }

    /// Desired ground course, rad, on the circle of radius `radius_m` (m) for a vehicle at
    /// (`north_m`, `east_m`) (m): the tangent, turned toward the circle by
    /// `atan((rho - R) / R)` (a vector field converging on the circle from inside and outside).
    pub fn course_rad(&self, north_m: f64, east_m: f64, radius_m: f64) -> f64 {
        let (dn, de) = (north_m - self.centre_north_m, east_m - self.centre_east_m);
        let rho = norm2(dn, de);
        let theta = titan_env::fastmath::atan2(de, dn);
        let s = if self.clockwise { 1.0 } else { -1.0 };
        let alpha = fm::atan((rho - radius_m) / radius_m);
        wrap_pi(theta + s * (FRAC_PI_2 + alpha))
    }
}
