//! The state of the 6-DOF parafoil-payload model: NED position, body velocity, attitude, body
//! rates and the actual control deflections.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::actuator::Controls;

/// The 6-DOF state of the parafoil-payload system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofState {
    /// Position of the solid mass centre B, NED frame at the target, m.
    pub position_ned_m: Vector3<f64>,
    /// Ground-relative velocity of B, body frame (FRD), m/s.
    pub velocity_body_m_s: Vector3<f64>,
    /// Attitude: rotation from the body frame to NED (unit quaternion).
    pub attitude: UnitQuaternion<f64>,
    /// Angular velocity of the body relative to NED, body frame [p, q, r], rad/s.
    pub rates_body_rad_s: Vector3<f64>,
    /// Actual trailing-edge deflections (fractions of full deflection; [`crate::actuator`]).
    pub deflection: Controls,
}

impl SixDofState {
    /// State at `position_ned_m` (m, NED) with ground velocity `velocity_body_m_s` (m/s, body),
    /// attitude from Euler angles `roll_rad`, `pitch_rad`, `yaw_rad` (rad, ZYX), zero rates and
    /// neutral deflection.
    pub fn from_euler(
        position_ned_m: Vector3<f64>,
        velocity_body_m_s: Vector3<f64>,
        roll_rad: f64,
        pitch_rad: f64,
        yaw_rad: f64,
    ) -> Self {
        Self {
            position_ned_m,
            velocity_body_m_s,
            attitude: UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, yaw_rad),
            rates_body_rad_s: Vector3::zeros(),
            deflection: Controls::NEUTRAL,
        }
    }

    /// Ground-relative velocity of B in NED, m/s.
    #[inline]
    pub fn velocity_ned_m_s(&self) -> Vector3<f64> {
        self.attitude * self.velocity_body_m_s
    }

    /// Euler angles (roll, pitch, yaw), rad, ZYX convention, body to NED.
    #[inline]
    pub fn euler_angles(&self) -> (f64, f64, f64) {
        self.attitude.euler_angles()
    }

    /// True if every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        // Each component times zero is 0 when finite and NaN otherwise, and a sum with a NaN
        // term is NaN: one test of the sum checks all 16 (a plain sum could overflow to
        // infinity from finite terms).
        let zeroed = |x: f64| x * 0.0;
        let sum = self.position_ned_m.iter().map(|&x| zeroed(x)).sum::<f64>()
            + self
                .velocity_body_m_s
                .iter()
                .map(|&x| zeroed(x))
                .sum::<f64>()
            + self.attitude.coords.iter().map(|&x| zeroed(x)).sum::<f64>()
            + self
                .rates_body_rad_s
                .iter()
                .map(|&x| zeroed(x))
                .sum::<f64>()
            + zeroed(self.deflection.delta_a)
            + zeroed(self.deflection.delta_s);
        sum == 0.0
    }

    /// Every component NaN: what a step returns when it cannot be taken (a step-start density
    /// that is negative or not finite).
    pub fn nan() -> Self {
        let n = Vector3::repeat(f64::NAN);
        Self {
            position_ned_m: n,
            velocity_body_m_s: n,
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(
                f64::NAN,
                f64::NAN,
                f64::NAN,
                f64::NAN,
            )),
            rates_body_rad_s: n,
            deflection: Controls::new(f64::NAN, f64::NAN),
        }
    }
}
