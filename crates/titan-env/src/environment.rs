//! The environment of one run: atmosphere, gravity and mean wind, plus a density dispersion
//! factor, and the [`EnvSampler`] view the equations of motion evaluate.

use nalgebra::Vector3;

use crate::atmosphere::{Atmosphere, AtmosphereModel, Exponential};
use crate::error::{EnvError, check_positive};
use crate::frame;
use crate::gravity::{Gravity, GravityModel};
use crate::perturbation::{PerturbationNear, WindPerturbation};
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

impl<'a> EnvView<'a> {
    /// The environment about `position_ned_m` (m, NED) at time `t_s` (s), to first order in
    /// the displacement: exact there, and the sampler one integration step uses at its later
    /// stages ([`LocalEnv`]).
    #[inline(always)]
    pub fn around(&self, t_s: f64, position_ned_m: &Vector3<f64>) -> LocalEnv<'a> {
        let (alt, down) = frame::altitude_and_down_ned(position_ned_m);
        let inv_radius_m = 1.0 / (alt + crate::constants::MEAN_RADIUS_M);
        let env = self.env;
        let (density, log_slope) = env.atmosphere.density_and_log_slope(alt);
        let density_kg_m3 = env.density_scale * density;
        let (gravity_m_s2, gravity_gradient) = env.gravity.gravity_and_gradient(alt);
        let (wind, wind_gradient) = env.wind.wind_and_gradient_ned(alt);
        LocalEnv {
            base: Expansion {
                origin_ned_m: *position_ned_m,
                down_ned: down,
                inv_radius_m,
                density_kg_m3,
                density_gradient: density_kg_m3 * log_slope,
                gravity_m_s2,
                gravity_gradient,
                wind_ned_m_s: wind,
                wind_gradient_ned: wind_gradient,
            },
            perturbation: self.perturbation.map(|p| p.near(t_s, alt)),
        }
    }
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
        self.around(t_s, position_ned_m)
            .sample(t_s, position_ned_m, velocity_ned_m_s)
    }
}

/// The environment about one point (the origin), to first order in the displacement from it,
/// for the stages of one integration step ([`EnvView::around`]).
///
/// At the origin it is [`EnvView`]'s sample, to the bit. Elsewhere, with the displacement
/// `d = p - origin` and the altitude change `dalt = -down0 . d` along the origin's local down
/// `down0`: density, gravity magnitude, mean wind, large-scale offset and turbulence intensity
/// are their values at the origin plus their altitude derivatives times `dalt`; the local down
/// (the direction of gravity and of the climb rate) is `down0 - (d - down0 (down0 . d)) / r0`
/// at the distance r0 from Titan's centre; the time-dependent parts (the turbulence process
/// and gusts) are evaluated exactly at the sample's time. Within one step (|d| of a metre or
/// two) the neglected terms are of second order: ~1e-10 relative in density for a 19.5 km
/// scale height, (|d| / r0)^2 in the direction of the vertical, (dalt)^2 W''/2 ~
/// 4e-8 m/s per square metre of dalt in the default logistic wind (W300 / L^2 x 0.1). Where a stage crosses a node of a piecewise-linear profile
/// (large-scale nodes every 500 m by default, the ends of the intensity ramps) the origin's slope is
/// carried past the node: an error of at most the slope change times |dalt|.
///
/// Sampling it costs a few dozen flops instead of a full evaluation of the models (an
/// exponential for the density, one for the logistic wind, the spherical altitude, table
/// lookups), which is most of what an RK4 step spends on the environment.
#[derive(Debug, Clone, Copy)]
pub struct LocalEnv<'a> {
    base: Expansion,
    perturbation: Option<PerturbationNear<'a>>,
}

/// The mean models' part of a [`LocalEnv`]: values and altitude derivatives at the origin.
#[derive(Debug, Clone, Copy)]
struct Expansion {
    origin_ned_m: Vector3<f64>,
    down_ned: Vector3<f64>,
    /// 1 / distance from Titan's centre, 1/m.
    inv_radius_m: f64,
    density_kg_m3: f64,
    /// kg/m^3 per m of altitude.
    density_gradient: f64,
    gravity_m_s2: f64,
    /// m/s^2 per m of altitude.
    gravity_gradient: f64,
    wind_ned_m_s: Vector3<f64>,
    /// (m/s)/m of altitude, NED.
    wind_gradient_ned: Vector3<f64>,
}

impl LocalEnv<'_> {
    /// The point the expansion is about, m, NED.
    #[inline]
    pub fn origin_ned_m(&self) -> Vector3<f64> {
        self.base.origin_ned_m
    }

    /// The expansion without its borrow of the perturbation state: keep it across a
    /// [`WindPerturbation::advance`] and [`LocalExpansion::attach`] it again afterwards (the
    /// models are not evaluated twice).
    #[inline]
    pub fn detach(&self) -> LocalExpansion {
        LocalExpansion {
            base: self.base,
            perturbation: self.perturbation.map(|p| p.detach()),
        }
    }

    /// The same expansion (same origin, same altitude derivatives) keeping the turbulence
    /// piece that holds `t_s` (s) instead of the one holding the origin's time: for the
    /// stages of a step that crosses a turbulence sample time at `t_s`, so that they see the
    /// slope of the interval they integrate over. A time on a sample (up to rounding) gets the
    /// interval that starts there. Values are the same either way (the process is continuous);
    /// only which slope a time on the boundary takes changes.
    #[inline]
    pub fn with_turbulence_piece_at(&self, t_s: f64) -> Self {
        Self {
            perturbation: self.perturbation.map(|p| p.with_turbulence_piece_at(t_s)),
            ..*self
        }
    }
}

/// A [`LocalEnv`] without the perturbation state it reads ([`LocalEnv::detach`]).
#[derive(Debug, Clone, Copy)]
pub struct LocalExpansion {
    base: Expansion,
    perturbation: Option<crate::perturbation::NearParts>,
}

impl LocalExpansion {
    /// The expansion reading `perturbation` (the state it was detached from, possibly advanced
    /// since), with the turbulence piece that holds `t_s` (s).
    #[inline]
    pub fn attach<'a>(&self, perturbation: &'a WindPerturbation, t_s: f64) -> LocalEnv<'a> {
        LocalEnv {
            base: self.base,
            perturbation: self.perturbation.map(|p| p.attach(perturbation, t_s)),
        }
    }
}

impl EnvSampler for LocalEnv<'_> {
    #[inline(always)]
    fn sample(
        &self,
        t_s: f64,
        position_ned_m: &Vector3<f64>,
        velocity_ned_m_s: &Vector3<f64>,
    ) -> EnvSample {
        let e = &self.base;
        let d = position_ned_m - e.origin_ned_m;
        let along = e.down_ned.dot(&d);
        let dalt = -along;
        // The local down turns by the horizontal displacement over the radius.
        let down = e.down_ned - (d - e.down_ned * along) * e.inv_radius_m;
        let climb = -down.dot(velocity_ned_m_s);
        let mut wind = e.wind_ned_m_s + e.wind_gradient_ned * dalt;
        let mut wind_rate = e.wind_gradient_ned * climb;
        if let Some(p) = &self.perturbation {
            let (offset, rate) = p.offset_and_rate_ned(t_s, dalt, climb);
            wind += offset;
            wind_rate += rate;
        }
        EnvSample {
            density_kg_m3: e.density_kg_m3 + e.density_gradient * dalt,
            gravity_ned_m_s2: down * (e.gravity_m_s2 + e.gravity_gradient * dalt),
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

    /// The default perturbation layers drawn from `seed`, turbulence advanced over 0..2 s
    /// at 6 m/s and 10 km (samples every 0.1 s).
    fn default_perturbation_to_2_s(seed: u64) -> WindPerturbation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pert = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
        pert.advance(0.0, 6.0, 10_000.0, &mut rng);
        pert.advance(2.0, 6.0, 10_000.0, &mut rng);
        pert
    }

    /// The default perturbation layers plus an 8 s gust from t = 0.
    fn default_layers_and_a_gust() -> PerturbationConfig {
        PerturbationConfig {
            gusts: vec![DiscreteGust {
                start_time_s: 0.0,
                duration_s: 8.0,
                amplitude_ned_m_s: [0.5, 1.5, -0.3],
            }],
            ..PerturbationConfig::default()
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
        let cfg = default_layers_and_a_gust();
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

    #[test]
    fn local_env_is_exact_at_its_origin() {
        let env = huygens_env();
        let cfg = default_layers_and_a_gust();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut pert = WindPerturbation::new(&cfg, &mut rng).unwrap();
        pert.advance(0.0, 10.0, 8_000.0, &mut rng);
        pert.advance(3.0, 10.0, 8_000.0, &mut rng);
        let view = env.sampler(Some(&pert));
        let p = Vector3::new(-5_000.0, 12_000.0, -8_123.0);
        let v = Vector3::new(2.0, 9.0, 6.0);
        let local = view.around(1.234, &p);
        assert_eq!(local.origin_ned_m(), p);
        // Bit for bit: the exact sampler is the expansion evaluated at its origin, and the
        // perturbation's own one-pass evaluation agrees with it.
        let s = local.sample(1.234, &p, &v);
        assert_eq!(s, view.sample(1.234, &p, &v));
        let alt = frame::altitude_m(&p);
        let climb = frame::climb_rate_m_s(&p, &v);
        let (w, r) = pert.offset_and_rate_ned(1.234, alt, climb);
        let (mw, mg) = env.wind.wind_and_gradient_ned(alt);
        assert!((s.wind_ned_m_s - (mw + w)).norm() < 1e-13);
        assert!((s.wind_rate_ned_m_s2 - (mg * climb + r)).norm() < 1e-13);
    }

    #[test]
    fn local_env_matches_full_sample_to_second_order_over_a_step() {
        // The displacements of one step's stages: up to 0.6 m of descent and 1.5 m of
        // horizontal travel in 0.1 s at 10 km, 1.6 m and 8 m in the default 0.2 s step at
        // 40 km (sink 8 m/s, ground speed 40 m/s). Reference: the full model sample at the
        // displaced point (the spherical altitude, the models' own exponentials and lookups).
        for env in [Environment::default(), huygens_env()] {
            let pert = default_perturbation_to_2_s(9);
            let view = env.sampler(Some(&pert));
            // 10 123 m: 123 m above a large-scale node (every 500 m), inside the sigma ramps'
            // flat parts; the largest error is the second-order density and wind terms.
            let p0 = Vector3::new(3_000.0, -8_000.0, -10_123.0);
            let local = view.around(1.95, &p0);
            assert_ne!(
                view.sample(1.95, &p0, &Vector3::zeros()),
                view.sample(2.0, &p0, &Vector3::zeros())
            );
            for d in [
                Vector3::new(0.0, 0.0, 0.6),
                Vector3::new(1.5, 0.3, 0.6),
                Vector3::new(-1.0, 1.2, -0.4),
                Vector3::new(5.0, 6.2, 1.6),
            ] {
                let p = p0 + d;
                let v = Vector3::new(1.0, 12.0, 5.0);
                // The step's stage times (the last on the newest turbulence sample) and one
                // beyond the newest sample (held: the expansion's cached piece does not hold it).
                for t in [1.95, 2.0, 1.975, 2.05] {
                    let exact = view.sample(t, &p, &v);
                    let approx = local.sample(t, &p, &v);
                    // Density: (dalt / H)^2 / 2 ~ 5e-10 relative for dalt = 0.6 m and H =
                    // 19.5 km (3.4e-9 for 1.6 m); the Huygens table is log-linear inside a row
                    // interval, exact up to the spherical altitude's curvature term
                    // |d_h|^2 / 2R (3e-8 m for 8 m), times 1 / H.
                    let bound = 1.2 * (d.z / 19_500.0).powi(2) / 2.0 + 1e-12;
                    let rel = (approx.density_kg_m3 / exact.density_kg_m3 - 1.0).abs();
                    assert!(rel < bound, "density rel error {rel:e} at {d}");
                    // Gravity: second order in |d| / r0 (8e-13 m/s^2 for 2 m); frozen at the
                    // origin's down it would be off by |d_h| / r0 = 6e-7 rad of 1.3 m/s^2.
                    let dg = (approx.gravity_ned_m_s2 - exact.gravity_ned_m_s2).norm();
                    let r_ratio = d.norm() / crate::constants::MEAN_RADIUS_M;
                    assert!(
                        dg < 2.0 * 1.36 * r_ratio * r_ratio + 1e-12,
                        "gravity error {dg:e} at {d}"
                    );
                    // Wind: second-order terms of the logistic (4e-8 m/s per m^2 of dalt) and of
                    // the large-scale layer between nodes (none: it is linear there). Wind rate:
                    // the shear's own altitude change W'' dalt (4e-8 /s per m) times the climb rate
                    // of 5 m/s.
                    let dz2 = d.z * d.z;
                    let dw = (approx.wind_ned_m_s - exact.wind_ned_m_s).norm();
                    assert!(dw < 5e-8 * dz2 + 1e-9, "wind error {dw:e} at {d}");
                    let dr = (approx.wind_rate_ned_m_s2 - exact.wind_rate_ned_m_s2).norm();
                    assert!(
                        dr < 5.0 * 5e-8 * d.z.abs() + 1e-8,
                        "wind-rate error {dr:e} at {d}"
                    );
                    // The expansion does carry the altitude change: zeroth order would be off by
                    // the wind shear times dalt and the density by dalt / H.
                    let frozen = local.sample(t, &p0, &v);
                    if d.z != 0.0 {
                        assert!((frozen.density_kg_m3 / exact.density_kg_m3 - 1.0).abs() > 1e-5);
                    }
                }
            }
        }
    }

    #[test]
    fn turbulence_piece_can_be_taken_at_a_later_sample() {
        // A 0.2 s step from t = 1.8 s crosses the turbulence sample at 1.9 s (0.1 s clock).
        // The expansion about the step start keeps the piece [1.8, 1.9]; re-anchored at 1.9 s
        // it keeps [1.9, 2.0], the piece the full lookup gives at 1.9 s (a time on a sample
        // belongs to the interval starting there).
        let env = Environment::default();
        let pert = default_perturbation_to_2_s(4);
        let view = env.sampler(Some(&pert));
        let p0 = Vector3::new(3_000.0, -8_000.0, -10_123.0);
        let v = Vector3::new(1.0, 12.0, 5.0);
        let local = view.around(1.8, &p0);
        let later = local.with_turbulence_piece_at(1.9);
        // At the origin the re-anchored expansion is the full sample, to the bit, on the later
        // piece (1.9 s and inside it) and off it (1.85 s: looked up).
        for t in [1.9, 1.95, 2.0, 1.85] {
            assert_eq!(later.sample(t, &p0, &v), view.sample(t, &p0, &v), "t = {t}");
        }
        // On the shared sample the two expansions agree in value (the process is continuous)
        // and differ in rate: each has its own interval's slope.
        let (a, b) = (local.sample(1.9, &p0, &v), later.sample(1.9, &p0, &v));
        assert!((a.wind_ned_m_s - b.wind_ned_m_s).norm() < 1e-12);
        let slope_change = (a.wind_rate_ned_m_s2 - b.wind_rate_ned_m_s2).norm();
        assert!(slope_change > 1e-3, "slopes {slope_change:e}");
        let before = view.sample(1.85, &p0, &v);
        assert_eq!(a.wind_rate_ned_m_s2, before.wind_rate_ned_m_s2);
    }
}
