//! The paper's line-of-sight guidance law (section 10; `gnc.guidance.law: line_of_sight`): steer
//! the ground course toward the nearest waypoint of the plan below the current altitude.
//!
//! With the bearing `chi_d` to the aim point at distance `d`, the law commands the course rate
//! `chi_dot = 2 V cos(gamma) sin(chi_d - chi) / L`, `L = k d` (the paper's eq. for the 3-DOF
//! guidance): a pursuit whose look-ahead shrinks with the distance. The bank that turns at that
//! rate, `atan(V chi_dot / g')`, is limited to the law's bank limit. The heading controller is
//! handed the course `chi + chi_dot tau` (tau the closed loop's heading time constant,
//! [`super::GuidanceConfig::heading_time_constant_s`]), which it reaches at about that rate.

use crate::angles::{bearing_rad, norm2, wrap_pi};
use crate::planner::Waypoint;

/// Shortest look-ahead, m: below it the bearing to the aim point is noise.
const MIN_LOOK_AHEAD_M: f64 = 20.0;

/// The aim point: the first waypoint of `waypoints` (in plan order) below `altitude_m` (m), or
/// the target (the origin) when none is; north and east, m.
pub fn aim_point(waypoints: &[Waypoint], altitude_m: f64) -> (f64, f64) {
    waypoints
        .iter()
        .find(|w| w.altitude_m < altitude_m)
        .map_or((0.0, 0.0), |w| (w.north_m, w.east_m))
}

/// The commanded course, rad from north: the law's course rate at ground speed
/// `ground_speed_m_s` (m/s, horizontal: `V cos(gamma)`) from the position (`north_m`,
/// `east_m`, m) and course `course_rad` toward `aim` (north, east, m), with look-ahead gain `k`,
/// bank limit `bank_max_rad` at airspeed `airspeed_m_s` (m/s) and effective gravity `g_eff`
/// (m/s^2), applied over the heading time constant `tau_s` (s).
#[allow(clippy::too_many_arguments)]
pub fn course_command(
    north_m: f64,
    east_m: f64,
    course_rad: f64,
    ground_speed_m_s: f64,
    airspeed_m_s: f64,
    aim: (f64, f64),
    k: f64,
    bank_max_rad: f64,
    g_eff: f64,
    tau_s: f64,
) -> f64 {
    let d = norm2(aim.0 - north_m, aim.1 - east_m);
    let chi_d = bearing_rad(north_m, east_m, aim.0, aim.1);
    let look_ahead = (k * d).max(MIN_LOOK_AHEAD_M);
    let rate = 2.0 * ground_speed_m_s * wrap_pi(chi_d - course_rad).sin() / look_ahead;
    let max_rate = g_eff * bank_max_rad.tan() / airspeed_m_s.max(1.0);
    wrap_pi(course_rad + rate.clamp(-max_rate, max_rate) * tau_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Phase;

    fn wp(altitude_m: f64, north_m: f64) -> Waypoint {
        Waypoint {
            north_m,
            east_m: 0.0,
            altitude_m,
            time_s: 0.0,
            phase: Phase::Homing,
            bank_rad: 0.0,
        }
    }

    #[test]
    fn aims_at_the_first_waypoint_below_and_at_the_target_past_the_plan() {
        let plan = [wp(3000.0, 100.0), wp(2000.0, 200.0), wp(1000.0, 300.0)];
        assert_eq!(aim_point(&plan, 2500.0), (200.0, 0.0));
        assert_eq!(aim_point(&plan, 500.0), (0.0, 0.0));
    }

    /// On the line of sight the course holds; off it the rate is the law's, 2 V sin(eta) / (k d),
    /// until the bank limit's g' tan(phi_max) / V (hand values).
    #[test]
    fn turns_at_the_law_s_rate_within_the_bank_limit() {
        let (v, g) = (10.0, 1.35);
        let on = course_command(0.0, 0.0, 0.0, v, v, (1000.0, 0.0), 1.0, 0.7, g, 1.0);
        assert!(on.abs() < 1e-12);
        // 30 deg off at 1 km, k = 2: 2 x 10 x 0.5 / 2000 = 0.005 rad/s, under the limit.
        let c = course_command(
            0.0,
            0.0,
            -30f64.to_radians(),
            v,
            v,
            (1000.0, 0.0),
            2.0,
            0.7,
            g,
            1.0,
        );
        assert!((c - (-30f64.to_radians() + 0.005)).abs() < 1e-12, "{c}");
        // 90 deg off at 100 m: 0.2 rad/s wanted, limited to 1.35 tan(0.7) / 10 = 0.1134 rad/s.
        let c = course_command(
            0.0,
            0.0,
            -90f64.to_radians(),
            v,
            v,
            (100.0, 0.0),
            1.0,
            0.7,
            g,
            1.0,
        );
        let limit = g * 0.7f64.tan() / v;
        assert!((c - (-90f64.to_radians() + limit)).abs() < 1e-12, "{c}");
    }
}
