//! The state of the multibody model: the payload's motion (where the sensors are) and the
//! canopy's attitude and rates.

use nalgebra::{UnitQuaternion, Vector3};

use crate::actuator::Controls;

/// The state of the two-body parafoil-payload system ([`crate::multibody`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyState {
    /// Position of the payload centre P, NED frame at the target, m.
    pub position_ned_m: Vector3<f64>,
    /// Ground-relative velocity of P, payload frame (FRD), m/s.
    pub velocity_body_m_s: Vector3<f64>,
    /// Payload attitude: rotation from the payload frame to NED.
    pub attitude: UnitQuaternion<f64>,
    /// Payload angular velocity relative to NED, payload frame, rad/s.
    pub rates_body_rad_s: Vector3<f64>,
    /// Canopy attitude: rotation from the canopy frame (FRD; the rigid model's body frame
    /// when the joint is undeflected) to NED.
    pub canopy_attitude: UnitQuaternion<f64>,
    /// Canopy angular velocity relative to NED, canopy frame, rad/s.
    pub canopy_rates_rad_s: Vector3<f64>,
    /// Actual trailing-edge deflections (fractions of full deflection).
    pub deflection: Controls,
}

impl MultibodyState {
    /// Ground velocity of P in NED, m/s.
    #[inline]
    pub fn velocity_ned_m_s(&self) -> Vector3<f64> {
        self.attitude * self.velocity_body_m_s
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        let q = |u: &UnitQuaternion<f64>| u.coords.iter().all(|x| x.is_finite());
        self.position_ned_m.iter().all(|x| x.is_finite())
            && self.velocity_body_m_s.iter().all(|x| x.is_finite())
            && self.rates_body_rad_s.iter().all(|x| x.is_finite())
            && self.canopy_rates_rad_s.iter().all(|x| x.is_finite())
            && q(&self.attitude)
            && q(&self.canopy_attitude)
            && self.deflection.delta_a.is_finite()
            && self.deflection.delta_s.is_finite()
    }
}
