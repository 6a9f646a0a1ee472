//! The planning model: the point mass's steady glide and turn performance in the onboard
//! density model and the planned wind, on spherical Titan, down to the ground at the target.
//!
//! Altitudes are spherical (m above the reference sphere), as the density model, the wind
//! prior and gravity take them; the ground a plan lands on is the onboard map's elevation at
//! the target ([`PlanningModel::ground_altitude_m`]), so a glide "to the ground" ends there
//! rather than at the sphere.

use parafoil_dyn::point_mass::{PointMassParams, SteadyGlide, spherical_gravity_m_s2};
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::fastmath as fm;

use super::config::GuidanceConfig;
use super::wind::PlanningWind;
use crate::angles::norm2;
use crate::density_estimator::DensityModel;

/// The planning model: point-mass vehicle, onboard density model, planned wind, Titan's
/// spherical gravity and the guidance settings. Borrowed, cheap to build every tick.
#[derive(Debug, Clone, Copy)]
pub struct PlanningModel<'a> {
    /// Point-mass parameters (approximate trim of the vehicle).
    pub params: &'a PointMassParams,
    /// Onboard density model.
    pub density: &'a DensityModel,
    /// Planned wind profile.
    pub wind: PlanningWind,
    /// Guidance settings.
    pub config: &'a GuidanceConfig,
    /// Spherical altitude of the ground the plan lands on, m above the reference sphere: the
    /// onboard map's elevation at the target (the origin of the target NED frame), 0 on a
    /// flat map. Glide distances are integrated down to it and the planned descent ends
    /// where it reaches it.
    pub ground_altitude_m: f64,
}

/// Speeds of a steady glide or turn: airspeed, its horizontal part and the sink rate, m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlideSpeeds {
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Horizontal component of the airspeed, m/s.
    pub horizontal_m_s: f64,
    /// Sink rate, m/s (positive down).
    pub sink_m_s: f64,
    /// Effective gravity g' (weight less buoyancy, per unit mass), m/s^2.
    pub g_eff_m_s2: f64,
}

/// What the planning model says about one altitude: the straight glide and the planned wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirSample {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Steady straight glide.
    pub speeds: GlideSpeeds,
    /// Planned wind (north, east), m/s.
    pub wind_ne_m_s: [f64; 2],
    /// Its altitude derivative (north, east), 1/s.
    pub wind_gradient_ne: [f64; 2],
}

impl GlideSpeeds {
    /// The steady turn of the vehicle `params` at the altitude of this straight glide, at a bank
    /// of cosine `cos_bank`: `V^2` scales with `cos(gamma_turn) / (cos(gamma) cos(phi))`
    /// ([`PlanningModel::turn_speeds`] without re-evaluating the density).
    #[inline]
    pub fn banked(&self, params: &PointMassParams, cos_bank: f64) -> GlideSpeeds {
        let k = params.cd / params.cl;
        let cos_g0 = 1.0 / (1.0 + k * k).sqrt();
        let tan_g = k / cos_bank;
        let cos_g = 1.0 / (1.0 + tan_g * tan_g).sqrt();
        let v = self.airspeed_m_s * (cos_g / (cos_g0 * cos_bank)).sqrt();
        GlideSpeeds {
            airspeed_m_s: v,
            horizontal_m_s: v * cos_g,
            sink_m_s: v * cos_g * tan_g,
            g_eff_m_s2: self.g_eff_m_s2,
        }
    }
}

impl PlanningModel<'_> {
    /// The straight glide and the planned wind at altitude `altitude_m` (m), evaluated once for
    /// the several laws that need them.
    #[inline]
    pub fn air(&self, altitude_m: f64) -> AirSample {
        let (w, dw) = self.wind.wind_and_gradient_ne(altitude_m);
        AirSample {
            altitude_m,
            speeds: self.glide_speeds(altitude_m),
            wind_ne_m_s: w,
            wind_gradient_ne: dw,
        }
    }

    /// Gravity at altitude `altitude_m` (m), m/s^2 (spherical Titan).
    #[inline]
    pub fn gravity_m_s2(&self, altitude_m: f64) -> f64 {
        spherical_gravity_m_s2(MEAN_RADIUS_M + altitude_m)
    }

    /// Speeds of the steady turn at altitude `altitude_m` (m) and bank of cosine `cos_bank`
    /// (1 for straight flight): `tan(-gamma) = C_D / (C_L cos phi)`,
    /// `V^2 = 2 m g' cos(gamma) / (rho S C_L cos phi)` (the point mass of
    /// [`PointMassParams::steady_turn`], without its trigonometry: this is the planner's inner
    /// loop). Non-finite only for a model that [`crate::Gnc::new`] would have rejected.
    #[inline]
    pub fn turn_speeds(&self, altitude_m: f64, cos_bank: f64) -> GlideSpeeds {
        let p = self.params;
        let rho = self.density.density_kg_m3(altitude_m);
        let g_eff = p.effective_gravity_m_s2(rho, self.gravity_m_s2(altitude_m));
        let tan_g = p.cd / (p.cl * cos_bank);
        let cos_g = 1.0 / (1.0 + tan_g * tan_g).sqrt();
        let v = (2.0 * p.mass_kg * g_eff * cos_g / (rho * p.area_m2 * p.cl * cos_bank)).sqrt();
        GlideSpeeds {
            airspeed_m_s: v,
            horizontal_m_s: v * cos_g,
            sink_m_s: v * cos_g * tan_g,
            g_eff_m_s2: g_eff,
        }
    }

    /// Speeds of the steady straight glide at altitude `altitude_m` (m).
    #[inline]
    pub fn glide_speeds(&self, altitude_m: f64) -> GlideSpeeds {
        self.turn_speeds(altitude_m, 1.0)
    }

    /// Steady straight glide at altitude `altitude_m` (m). Non-finite only for a model that
    /// [`crate::Gnc::new`] would have rejected.
    #[inline]
    pub fn steady(&self, altitude_m: f64) -> SteadyGlide {
        let s = self.glide_speeds(altitude_m);
        SteadyGlide {
            airspeed_m_s: s.airspeed_m_s,
            flight_path_angle_rad: -fm::atan(self.params.cd / self.params.cl),
            sink_rate_m_s: s.sink_m_s,
            horizontal_speed_m_s: s.horizontal_m_s,
            glide_ratio: self.params.cl / self.params.cd,
        }
    }

    /// Highest heading rate, rad/s, of a vehicle gliding at `speeds`: the turn-rate limit, or
    /// the bank limit's `g' tan(phi_max) / V` if lower.
    #[inline]
    pub fn max_turn_rate_from(&self, speeds: &GlideSpeeds) -> f64 {
        let c = self.config;
        let (sin_bank, cos_bank) = fm::sin_cos(c.max_bank_rad);
        (speeds.g_eff_m_s2 * sin_bank / (cos_bank * speeds.airspeed_m_s)).min(c.max_turn_rate_rad_s)
    }

    /// Highest heading rate, rad/s, at altitude `altitude_m` (m)
    /// ([`PlanningModel::max_turn_rate_from`]).
    #[inline]
    pub fn max_turn_rate_rad_s(&self, altitude_m: f64) -> f64 {
        self.max_turn_rate_from(&self.glide_speeds(altitude_m))
    }

    /// Air-relative turn radius at the highest heading rate, m, at altitude `altitude_m` (m).
    #[inline]
    pub fn turn_radius_m(&self, altitude_m: f64) -> f64 {
        let s = self.glide_speeds(altitude_m);
        s.horizontal_m_s / self.max_turn_rate_from(&s)
    }

    /// Loiter radius at altitude `altitude_m` (m): the factor times the *ground* turn radius on
    /// the downwind side at the highest heading rate, `(V_h + |W|)^2 / (V_h omega_max)`, and at
    /// least the minimum radius.
    pub fn loiter_radius_m(&self, altitude_m: f64) -> f64 {
        self.loiter_radius_from(&self.air(altitude_m))
    }

    /// [`PlanningModel::loiter_radius_m`] from an [`AirSample`].
    #[inline]
    pub fn loiter_radius_from(&self, air: &AirSample) -> f64 {
        let s = &air.speeds;
        let w = air.wind_ne_m_s;
        let vg = s.horizontal_m_s + norm2(w[0], w[1]);
        let r = vg * vg / (s.horizontal_m_s * self.max_turn_rate_from(s));
        (self.config.loiter_radius_factor * r).max(self.config.loiter_min_radius_m)
    }
}
