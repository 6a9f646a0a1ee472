//! Wind perturbations beyond the mean profile: the three seeded layers of docs/physics.md section 6
//! ("gust models extrapolated from Mars").
//!
//! 1. Large scale ([`LargeScaleConfig`]): altitude-correlated random offsets of the zonal and
//!    meridional mean wind, drawn once per run (GRAM-style perturbations).
//! 2. Small scale ([`TurbulenceConfig`]): Dryden-like turbulence (MIL-F-8785C length scales)
//!    as a first-order autoregressive process per NED axis on its own fixed clock.
//! 3. Discrete 1-cosine gusts ([`DiscreteGust`]).
//!
//! All vectors are in the target NED frame (x north, y east, z down), m/s. The wind the vehicle
//! sees is the mean wind plus [`WindPerturbation::offset_ned_m_s`]; the time derivative along
//! its path is [`WindPerturbation::offset_rate_ned_m_s2`]. Both are continuous in time and
//! altitude, so the apparent-mass terms in dW/dt stay bounded.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::EnvError;

mod gusts;
mod large_scale;
mod turbulence;

pub use gusts::DiscreteGust;
pub use large_scale::LargeScaleConfig;
pub use turbulence::{TURBULENCE_HISTORY, TurbulenceConfig};

use large_scale::LargeScaleProfile;
use turbulence::{TurbulenceSegment, TurbulenceState};

/// Which perturbation layers to use and their parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct PerturbationConfig {
    /// Large-scale altitude-correlated offsets, or `None` for none.
    pub large_scale: Option<LargeScaleConfig>,
    /// Small-scale turbulence, or `None` for none.
    pub turbulence: Option<TurbulenceConfig>,
    /// Discrete gusts (may be empty).
    pub gusts: Vec<DiscreteGust>,
}

impl Default for PerturbationConfig {
    /// Both random layers with their docs/physics.md defaults, no discrete gusts (docs/physics.md calls
    /// them optional).
    fn default() -> Self {
        Self {
            large_scale: Some(LargeScaleConfig::default()),
            turbulence: Some(TurbulenceConfig::default()),
            gusts: Vec::new(),
        }
    }
}

impl PerturbationConfig {
    /// No perturbation at all.
    pub fn none() -> Self {
        Self {
            large_scale: None,
            turbulence: None,
            gusts: Vec::new(),
        }
    }

    /// Checks every layer; errors name the field.
    pub fn validate(&self) -> Result<(), EnvError> {
        if let Some(ls) = &self.large_scale {
            ls.validate()?;
        }
        if let Some(tc) = &self.turbulence {
            tc.validate()?;
        }
        for (i, g) in self.gusts.iter().enumerate() {
            g.validate(i)?;
        }
        Ok(())
    }
}

/// A standard deviation that ramps linearly from `low` below `start_m` to `high` above
/// `start_m + depth`, with its reciprocal depth and slope precomputed: built once per run for
/// the per-sample path, and behind the configurations' public `sigma_m_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ramp {
    start_m: f64,
    inv_depth: f64,
    low: f64,
    high: f64,
    slope: f64,
}

impl Ramp {
    fn new(start_m: f64, depth_m: f64, low: f64, high: f64) -> Self {
        Self {
            start_m,
            inv_depth: 1.0 / depth_m,
            low,
            high,
            slope: (high - low) / depth_m,
        }
    }

    /// Value (m/s) and altitude slope ((m/s)/m) at `alt_m` (m).
    #[inline]
    fn eval(&self, alt_m: f64) -> (f64, f64) {
        let f = (alt_m - self.start_m) * self.inv_depth;
        if f <= 0.0 {
            (self.low, 0.0)
        } else if f >= 1.0 {
            (self.high, 0.0)
        } else {
            (self.low + f * (self.high - self.low), self.slope)
        }
    }
}

#[inline]
fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// The per-run state of the wind perturbations: a large-scale profile drawn at construction,
/// a turbulence process advanced on its own clock, and deterministic gusts.
///
/// Use in a run loop:
/// 1. build once per run with [`WindPerturbation::new`] (draws the large-scale profile);
/// 2. before each integration step from `t` to `t + h`, call
///    [`advance`](WindPerturbation::advance)`(t + h, airspeed, altitude, rng)` (the first call
///    sets the turbulence clock's origin: make it at the run's start time, e.g. `advance(t0,
///    ..)`);
/// 3. evaluate [`offset_ned_m_s`](WindPerturbation::offset_ned_m_s) and
///    [`offset_rate_ned_m_s2`](WindPerturbation::offset_rate_ned_m_s2) anywhere in
///    `[t, t + h]`; they do not draw and do not mutate.
///
/// Determinism: the turbulence draws exactly 3 standard normals per sample interval elapsed
/// since the origin, whatever the integration step or how often `advance` is called. With
/// constant airspeed and altitude the samples are bit-identical for any call pattern; when they
/// vary, each sample uses the airspeed and altitude of the `advance` call that draws it.
/// Times older than the last [`TURBULENCE_HISTORY`] samples hold the oldest retained sample;
/// times beyond the newest sample hold the newest (zero rate). Before the first `advance` the
/// turbulence is zero.
#[derive(Debug, Clone, PartialEq)]
pub struct WindPerturbation {
    large_scale: Option<LargeScaleProfile>,
    turbulence: Option<TurbulenceState>,
    gusts: Vec<DiscreteGust>,
}

impl WindPerturbation {
    /// Validates `config` and draws the large-scale profile from `profile_rng` (the only draws
    /// made here; turbulence draws come from the stream handed to [`advance`](Self::advance)).
    pub fn new<R: Rng + ?Sized>(
        config: &PerturbationConfig,
        profile_rng: &mut R,
    ) -> Result<Self, EnvError> {
        config.validate()?;
        Ok(Self {
            large_scale: config
                .large_scale
                .map(|c| LargeScaleProfile::draw(c, profile_rng)),
            turbulence: config.turbulence.map(TurbulenceState::new),
            gusts: config.gusts.clone(),
        })
    }

    /// Advances the turbulence clock so its samples cover time `t_s` (s), drawing from `rng`
    /// (zero, one or several AR(1) samples). `airspeed_m_s` (m/s, air-relative speed) and
    /// `alt_m` (m) set the AR(1) coefficient of the samples drawn now. Non-finite `t_s` is
    /// ignored.
    pub fn advance<R: Rng + ?Sized>(
        &mut self,
        t_s: f64,
        airspeed_m_s: f64,
        alt_m: f64,
        rng: &mut R,
    ) {
        if let Some(tb) = &mut self.turbulence {
            tb.advance(t_s, airspeed_m_s, alt_m, rng);
        }
    }

    /// Sum of all perturbation layers, m/s, NED, at time `t_s` (s) and altitude `alt_m` (m).
    #[inline]
    pub fn offset_ned_m_s(&self, t_s: f64, alt_m: f64) -> Vector3<f64> {
        self.offset_and_rate_ned(t_s, alt_m, 0.0).0
    }

    /// Total time derivative of [`offset_ned_m_s`](Self::offset_ned_m_s), m/s^2, NED, along a
    /// path at altitude `alt_m` (m) climbing at `climb_rate_m_s` (m/s, positive up): explicit
    /// time rate plus altitude gradient times climb rate.
    #[inline]
    pub fn offset_rate_ned_m_s2(&self, t_s: f64, alt_m: f64, climb_rate_m_s: f64) -> Vector3<f64> {
        self.offset_and_rate_ned(t_s, alt_m, climb_rate_m_s).1
    }

    /// Both [`offset_ned_m_s`](Self::offset_ned_m_s) and
    /// [`offset_rate_ned_m_s2`](Self::offset_rate_ned_m_s2) (m/s and m/s^2, NED) in one pass
    /// over the layers, each located once: what an environment sample evaluates.
    #[inline]
    pub fn offset_and_rate_ned(
        &self,
        t_s: f64,
        alt_m: f64,
        climb_rate_m_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        self.near(t_s, alt_m)
            .offset_and_rate_ned(t_s, 0.0, climb_rate_m_s)
    }

    /// The layers about time `t_s` (s) and altitude `alt_m` (m): the altitude-dependent parts
    /// to first order in the altitude, the turbulence piece that holds `t_s`; what
    /// [`crate::LocalEnv`] carries across one integration step.
    #[inline]
    pub(crate) fn near(&self, t_s: f64, alt_m: f64) -> PerturbationNear<'_> {
        PerturbationNear {
            large_scale: self
                .large_scale
                .as_ref()
                .map(|ls| ls.offset_and_gradient(alt_m)),
            turbulence: self
                .turbulence
                .as_ref()
                .map(|tb| (tb, tb.segment(t_s), tb.sigma.eval(alt_m))),
            gusts: &self.gusts,
        }
    }

    /// Large-scale offset alone, m/s, NED, at altitude `alt_m` (m); zero if the layer is off.
    pub fn large_scale_offset_ned_m_s(&self, alt_m: f64) -> Vector3<f64> {
        self.large_scale
            .as_ref()
            .map_or(Vector3::zeros(), |ls| ls.offset_and_gradient(alt_m).0)
    }

    /// Turbulence alone, m/s, NED, at time `t_s` (s) and altitude `alt_m` (m); zero if the
    /// layer is off or not yet advanced.
    pub fn turbulence_ned_m_s(&self, t_s: f64, alt_m: f64) -> Vector3<f64> {
        self.turbulence.as_ref().map_or(Vector3::zeros(), |tb| {
            Vector3::from(tb.unit(t_s).0) * tb.sigma.eval(alt_m).0
        })
    }

    /// Number of turbulence samples drawn so far (each costs 3 standard normals); 0 if the
    /// layer is off or not yet advanced.
    pub fn turbulence_samples_drawn(&self) -> u64 {
        self.turbulence
            .as_ref()
            .filter(|tb| tb.origin_s.is_some())
            .map_or(0, |tb| tb.newest + 1)
    }
}

/// A [`WindPerturbation`] seen from a reference altitude: the large-scale offset and the
/// turbulence intensity to first order in the altitude change `dalt` (the large-scale
/// profile and the intensity ramps are piecewise linear, so this is exact while no node is
/// crossed), the time-dependent parts (turbulence process, gusts) exact at any time (the
/// turbulence piece holding the reference time is kept, so later times in it need no lookup).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PerturbationNear<'a> {
    /// Large-scale offset (m/s, NED) and its altitude gradient ((m/s)/m) at the reference.
    large_scale: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The turbulence process, its piece at the reference time, and its intensity (m/s) and
    /// intensity slope ((m/s)/m) at the reference altitude.
    turbulence: Option<(&'a TurbulenceState, TurbulenceSegment, (f64, f64))>,
    gusts: &'a [DiscreteGust],
}

/// The parts of a [`PerturbationNear`] that do not borrow the perturbation state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NearParts {
    large_scale: Option<(Vector3<f64>, Vector3<f64>)>,
    turbulence_sigma: Option<(f64, f64)>,
}

impl NearParts {
    /// The layers of `perturbation` with these altitude parts and the turbulence piece that
    /// holds `t_s` (s).
    #[inline]
    pub(crate) fn attach(self, perturbation: &WindPerturbation, t_s: f64) -> PerturbationNear<'_> {
        PerturbationNear {
            large_scale: self.large_scale,
            turbulence: perturbation
                .turbulence
                .as_ref()
                .zip(self.turbulence_sigma)
                .map(|(tb, sigma)| (tb, tb.segment(t_s), sigma)),
            gusts: &perturbation.gusts,
        }
    }
}

impl PerturbationNear<'_> {
    /// The parts that do not borrow the perturbation state.
    #[inline]
    pub(crate) fn detach(&self) -> NearParts {
        NearParts {
            large_scale: self.large_scale,
            turbulence_sigma: self.turbulence.as_ref().map(|t| t.2),
        }
    }

    /// The same layers with the turbulence piece that holds `t_s` (s).
    #[inline]
    pub(crate) fn with_turbulence_piece_at(mut self, t_s: f64) -> Self {
        if let Some((tb, segment, _)) = &mut self.turbulence {
            *segment = tb.segment(t_s);
        }
        self
    }

    /// Offset (m/s, NED) and its total rate (m/s^2, NED) at time `t_s` (s), `dalt_m` (m) above
    /// the reference altitude, climbing at `climb_rate_m_s` (m/s). With `dalt_m` = 0 this is
    /// [`WindPerturbation::offset_and_rate_ned`] at the reference, to the bit.
    #[inline(always)]
    pub(crate) fn offset_and_rate_ned(
        &self,
        t_s: f64,
        dalt_m: f64,
        climb_rate_m_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut w = Vector3::zeros();
        let mut r = Vector3::zeros();
        if let Some((offset, gradient)) = &self.large_scale {
            w += offset + gradient * dalt_m;
            r += gradient * climb_rate_m_s;
        }
        if let Some((tb, segment, (sigma0, dsigma))) = &self.turbulence {
            let s = segment.position(t_s);
            let (x, dx) = if segment.contains(s) {
                segment.eval(s)
            } else {
                tb.unit(t_s)
            };
            let sigma = sigma0 + dsigma * dalt_m;
            let x = Vector3::from(x);
            w += x * sigma;
            r += Vector3::from(dx) * sigma + x * (dsigma * climb_rate_m_s);
        }
        for g in self.gusts {
            let (shape, rate) = g.shape(t_s);
            let a = Vector3::from(g.amplitude_ned_m_s);
            w += a * shape;
            r += a * rate;
        }
        (w, r)
    }
}

#[cfg(test)]
mod tests;
