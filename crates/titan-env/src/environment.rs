//! The environment of one run: atmosphere, gravity and mean wind, plus a density dispersion
//! factor, and the [`EnvSampler`] view the equations of motion evaluate.

use nalgebra::Vector3;

use crate::atmosphere::{Atmosphere, AtmosphereModel, Exponential};
use crate::error::{EnvError, check_positive};
use crate::frame;
use crate::gravity::{Gravity, GravityModel};
use crate::perturbation::WindPerturbation;
use crate::sample::{EnvSample, EnvSampler};
use crate::wind::{WindField, WindModel};

/// Titan's environment for one run. Read-only during the run; the random wind perturbation
/// state lives separately in a [`WindPerturbation`] so this can be shared.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// Atmosphere model.
    pub atmosphere: AtmosphereModel,
    /// Gravity model.
    pub gravity: GravityModel,
    /// Mean wind model.
    pub wind: WindModel,
    /// Factor (dimensionless, > 0) applied to the model density, for density dispersions;
    /// 1 for the nominal model. Pressure and temperature are not scaled.
    pub density_scale: f64,
}

impl Default for Environment {
    /// Same as [`Environment::nominal`].
    fn default() -> Self {
        Self::nominal()
    }
}

impl Environment {
    /// Default models ([`AtmosphereModel::default`], [`GravityModel::default`],
    /// [`WindModel::default`]) with a density scale of 1.
    pub fn nominal() -> Self {
        Self {
            atmosphere: AtmosphereModel::Exponential(Exponential::default()),
            gravity: GravityModel::default(),
            wind: WindModel::default(),
            density_scale: 1.0,
        }
    }

    /// Checks the public parameters (tables are checked when built); errors name the field.
    pub fn validate(&self) -> Result<(), EnvError> {
        check_positive("density_scale", self.density_scale)?;
        if let AtmosphereModel::Exponential(e) = &self.atmosphere {
            Exponential::new(e.rho0_kg_m3, e.scale_height_m)?;
        }
        self.gravity.validate()?;
        self.wind.validate()
    }

    /// Density, kg/m^3, at altitude `alt_m` (m): `density_scale` times the model's.
    #[inline]
    pub fn density_kg_m3(&self, alt_m: f64) -> f64 {
        self.density_scale * self.atmosphere.density_kg_m3(alt_m)
    }

    /// Temperature, K, at altitude `alt_m` (m), if the atmosphere model has one.
    #[inline]
    pub fn temperature_k(&self, alt_m: f64) -> Option<f64> {
        self.atmosphere.temperature_k(alt_m)
    }

    /// Pressure, Pa, at altitude `alt_m` (m), if the atmosphere model has one (unscaled).
    #[inline]
    pub fn pressure_pa(&self, alt_m: f64) -> Option<f64> {
        self.atmosphere.pressure_pa(alt_m)
    }

    /// Gravitational acceleration magnitude, m/s^2, at altitude `alt_m` (m).
    #[inline]
    pub fn gravity_m_s2(&self, alt_m: f64) -> f64 {
        self.gravity.gravity_m_s2(alt_m)
    }

    /// Mean wind, m/s, NED, at altitude `alt_m` (m), without perturbations.
    #[inline]
    pub fn mean_wind_ned_m_s(&self, alt_m: f64) -> Vector3<f64> {
        self.wind.wind_ned_m_s(alt_m)
    }

    /// Altitude gradient of the mean wind, (m/s)/m, NED, at altitude `alt_m` (m).
    #[inline]
    pub fn mean_wind_gradient_ned(&self, alt_m: f64) -> Vector3<f64> {
        self.wind.wind_gradient_ned(alt_m)
    }

    /// A cheap [`EnvSampler`] over this environment plus an optional perturbation state.
    pub fn sampler<'a>(&'a self, perturbation: Option<&'a WindPerturbation>) -> EnvView<'a> {
        EnvView {
            env: self,
            perturbation,
        }
    }
}

/// [`Environment`] plus an optional [`WindPerturbation`], evaluated at a vehicle's position.
///
/// Each sample computes the spherical altitude and local down once: density = scale x model,
/// gravity along the local down toward Titan's centre, wind = mean + perturbation offset,
/// wind rate = mean gradient x climb rate + perturbation rate along the path. Borrowing the
/// perturbation immutably makes sampling side-effect free: advance it between steps.
#[derive(Debug, Clone, Copy)]
pub struct EnvView<'a> {
    env: &'a Environment,
    perturbation: Option<&'a WindPerturbation>,
}

impl EnvSampler for EnvView<'_> {
    // Always inlined: the integrator samples at every RK4 stage, on the critical path between
    // one stage's derivative and the next stage's state.
    #[inline(always)]
    fn sample(
        &self,
        t_s: f64,
        position_ned_m: &Vector3<f64>,
        velocity_ned_m_s: &Vector3<f64>,
    ) -> EnvSample {
        let (alt, down) = frame::altitude_and_down_ned(position_ned_m);
        let climb = -down.dot(velocity_ned_m_s);
        let env = self.env;
        let (mut wind, gradient) = env.wind.wind_and_gradient_ned(alt);
        let mut wind_rate = gradient * climb;
        if let Some(p) = self.perturbation {
            let (offset, rate) = p.offset_and_rate_ned(t_s, alt, climb);
            wind += offset;
            wind_rate += rate;
        }
        EnvSample {
            density_kg_m3: env.density_scale * env.atmosphere.density_kg_m3(alt),
            gravity_ned_m_s2: down * env.gravity.gravity_m_s2(alt),
            wind_ned_m_s: wind,
            wind_rate_ned_m_s2: wind_rate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::TabulatedAtmosphere;
    use crate::perturbation::{DiscreteGust, PerturbationConfig};
    use crate::wind::{TabulatedWind, WindProfile};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn huygens_env() -> Environment {
        Environment {
            atmosphere: AtmosphereModel::Table(TabulatedAtmosphere::huygens()),
            gravity: GravityModel::default(),
            wind: WindModel {
                profile: WindProfile::Table(TabulatedWind::huygens_zonal()),
                meridional_m_s: 0.7,
            },
            density_scale: 1.1,
        }
    }

    #[test]
    fn sample_matches_models_at_spherical_altitude() {
        let env = huygens_env();
        let view = env.sampler(None);
        // 60 km north, 30 km west, 20 km above the target plane: the spherical altitude is
        // sqrt((R + 20 km)^2 + d^2) - R with d^2 = 4.5e9 m^2: about 20 km + d^2 / (2 (R + 20 km))
        // = 20 000 + 4.5e9 / 5 189 520 = 20 867.1 m (next term -d^4 / 8 r^3 ~ -0.14 m).
        let p = Vector3::new(60_000.0, -30_000.0, -20_000.0);
        let v = Vector3::new(3.0, 10.0, 4.0);
        let alt = frame::altitude_m(&p);
        assert!((alt - 20_867.1).abs() < 0.5, "alt {alt}");
        let s = view.sample(12.0, &p, &v);
        assert_eq!(s.density_kg_m3, 1.1 * env.atmosphere.density_kg_m3(alt));
        let g = s.gravity_ned_m_s2;
        assert!((g.norm() - env.gravity_m_s2(alt)).abs() < 1e-12);
        assert!((g.normalize() - frame::local_down_ned(&p)).norm() < 1e-12);
        let w = env.mean_wind_ned_m_s(alt);
        assert!((s.wind_ned_m_s - w).norm() < 1e-12);
        assert!((w.x - 0.7).abs() < 1e-12);
        let climb = frame::climb_rate_m_s(&p, &v);
        let expected_rate = env.mean_wind_gradient_ned(alt) * climb;
        assert!((s.wind_rate_ned_m_s2 - expected_rate).norm() < 1e-12);
    }

    #[test]
    fn default_environment_is_nominal() {
        let env = Environment::default();
        assert_eq!(env.density_scale, 1.0);
        assert_eq!(env.density_kg_m3(0.0), 5.43);
        assert!(env.validate().is_ok());
        let bad = Environment {
            density_scale: 0.0,
            ..Environment::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("density_scale")
        );
    }

    #[test]
    fn wind_rate_is_derivative_along_moving_point() {
        // Logistic mean wind + all perturbation layers (including a gust in progress).
        let env = Environment::default();
        let cfg = PerturbationConfig {
            gusts: vec![DiscreteGust {
                start_time_s: 0.0,
                duration_s: 8.0,
                amplitude_ned_m_s: [0.5, 1.5, -0.3],
            }],
            ..PerturbationConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut pert = WindPerturbation::new(&cfg, &mut rng).unwrap();
        // A descending, drifting point off the target's vertical.
        let p0 = Vector3::new(-5_000.0, 12_000.0, -8_123.0);
        let v = Vector3::new(2.0, 9.0, 6.0);
        pert.advance(0.0, 10.0, 8_000.0, &mut rng);
        pert.advance(4.0, 10.0, 8_000.0, &mut rng);
        let view = env.sampler(Some(&pert));
        // Away from turbulence sample times (multiples of 0.1 s) and large-scale nodes, where
        // the piecewise-linear layers have kinks.
        for t in [1.234, 2.567, 3.349] {
            let h = 1e-4;
            let at = |tt: f64| view.sample(tt, &(p0 + v * tt), &v).wind_ned_m_s;
            let fd = (at(t + h) - at(t - h)) / (2.0 * h);
            let s = view.sample(t, &(p0 + v * t), &v);
            let err = (fd - s.wind_rate_ned_m_s2).norm();
            // Central-difference truncation ~ h^2 (smooth parts) and rounding ~ 1e-16 / h.
            assert!(err < 1e-6, "t {t}: fd {fd} vs {}", s.wind_rate_ned_m_s2);
            assert!(s.wind_rate_ned_m_s2.norm() > 1e-3);
        }
        // The perturbed wind is the mean plus the offset at the sampled altitude.
        let t = 2.0;
        let p = p0 + v * t;
        let alt = frame::altitude_m(&p);
        let s = view.sample(t, &p, &v);
        let expected = env.mean_wind_ned_m_s(alt) + pert.offset_ned_m_s(t, alt);
        assert!((s.wind_ned_m_s - expected).norm() < 1e-12);
    }
}
