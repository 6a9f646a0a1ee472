//! The environment as the equations of motion see it at one point and instant.

use nalgebra::Vector3;

/// Everything the vehicle dynamics need from the environment at one point and time.
///
/// All vectors are in the target NED frame (x north, y east, z down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvSample {
    /// Air density, kg/m^3.
    pub density_kg_m3: f64,
    /// Gravitational acceleration vector, m/s^2, NED (points toward Titan's centre).
    pub gravity_ned_m_s2: Vector3<f64>,
    /// Total wind velocity (mean plus perturbations), m/s, NED.
    pub wind_ned_m_s: Vector3<f64>,
    /// Total time derivative of the wind seen by the moving vehicle, m/s^2, NED:
    /// the explicit time rate of the perturbations plus the wind gradient times the
    /// vehicle's velocity. Enters the apparent-mass terms of the equations of motion.
    pub wind_rate_ned_m_s2: Vector3<f64>,
}

/// Something that produces an [`EnvSample`] for a vehicle at a given time, position and velocity.
///
/// Integrators call this once per derivative evaluation, so implementations should be cheap,
/// free of allocation and free of side effects (random processes advance elsewhere, on their
/// own clocks).
pub trait EnvSampler {
    /// The environment at simulation time `t_s` (s) for a vehicle at `position_ned_m` (m, NED)
    /// moving at `velocity_ned_m_s` (m/s, NED, ground-relative).
    fn sample(
        &self,
        t_s: f64,
        position_ned_m: &Vector3<f64>,
        velocity_ned_m_s: &Vector3<f64>,
    ) -> EnvSample;
}

/// The same environment everywhere: constant density, gravity and wind, no wind rate.
/// Useful for tests and for trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformEnv(pub EnvSample);

impl UniformEnv {
    /// Uniform environment with density `density_kg_m3` (kg/m^3), gravity `gravity_m_s2`
    /// (m/s^2, pointing down along NED z) and constant wind `wind_ned_m_s` (m/s, NED).
    pub fn new(density_kg_m3: f64, gravity_m_s2: f64, wind_ned_m_s: Vector3<f64>) -> Self {
        Self(EnvSample {
            density_kg_m3,
            gravity_ned_m_s2: Vector3::new(0.0, 0.0, gravity_m_s2),
            wind_ned_m_s,
            wind_rate_ned_m_s2: Vector3::zeros(),
        })
    }
}

impl EnvSampler for UniformEnv {
    #[inline]
    fn sample(&self, _t_s: f64, _p: &Vector3<f64>, _v: &Vector3<f64>) -> EnvSample {
        self.0
    }
}
