//! Geometry of the target-centred NED frame on a spherical Titan.
//!
//! The NED origin is the target on the reference sphere; Titan's centre lies at
//! `(0, 0, R)` in NED. Altitude and the local vertical follow the sphere, so a point 40 km
//! away at constant NED depth is ~300 m higher above the surface than `-z` says.

use nalgebra::Vector3;

use crate::constants::MEAN_RADIUS_M;

/// Position of Titan's centre in the target NED frame, m.
#[inline]
pub fn centre_ned_m() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, MEAN_RADIUS_M)
}

/// Altitude above Titan's reference sphere, m, of a point given in the target NED frame (m).
#[inline]
pub fn altitude_m(position_ned_m: &Vector3<f64>) -> f64 {
    (position_ned_m - centre_ned_m()).norm() - MEAN_RADIUS_M
}

/// Unit vector, in the target NED frame, pointing from `position_ned_m` (m) toward Titan's
/// centre: the local "down" at that point.
#[inline]
pub fn local_down_ned(position_ned_m: &Vector3<f64>) -> Vector3<f64> {
    // One division, not the three of `normalize`: the GNC calls this every tick.
    let to_centre = centre_ned_m() - position_ned_m;
    to_centre * (1.0 / to_centre.norm())
}

/// Rate of change of altitude, m/s, for a point at `position_ned_m` (m) moving at
/// `velocity_ned_m_s` (m/s, NED): minus the velocity component along the local down.
#[inline]
pub fn climb_rate_m_s(position_ned_m: &Vector3<f64>, velocity_ned_m_s: &Vector3<f64>) -> f64 {
    let to_centre = centre_ned_m() - position_ned_m;
    -to_centre.dot(velocity_ned_m_s) / to_centre.norm()
}

/// Altitude above the reference sphere (m) and the local down unit vector (NED) of a point
/// given in the target NED frame (m), sharing one square root: the same values as
/// [`altitude_m`] and [`local_down_ned`], for callers that need both on a hot path.
#[inline]
pub fn altitude_and_down_ned(position_ned_m: &Vector3<f64>) -> (f64, Vector3<f64>) {
    let to_centre = centre_ned_m() - position_ned_m;
    let r = to_centre.norm();
    (r - MEAN_RADIUS_M, to_centre * (1.0 / r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn altitude_on_axis_is_minus_z() {
        let p = Vector3::new(0.0, 0.0, -40_000.0);
        assert!((altitude_m(&p) - 40_000.0).abs() < 1e-6);
    }

    #[test]
    fn altitude_off_axis_includes_curvature() {
        // Hand calculation: a point 42.43 km away horizontally at z = 0 sits
        // sqrt(R^2 + d^2) - R ~ d^2 / (2R) = 349.5 m above the sphere.
        let d = 30_000.0_f64 * 2.0_f64.sqrt();
        let p = Vector3::new(-30_000.0, -30_000.0, 0.0);
        let expected = d * d / (2.0 * MEAN_RADIUS_M);
        assert!(
            (altitude_m(&p) - expected).abs() < 0.1,
            "{}",
            altitude_m(&p)
        );
    }

    #[test]
    fn combined_helper_matches_separate_ones() {
        for p in [
            Vector3::new(0.0, 0.0, -40_000.0),
            Vector3::new(-30_000.0, 12_345.0, 150.0),
            Vector3::new(250_000.0, -80_000.0, -120_000.0),
        ] {
            let (alt, down) = altitude_and_down_ned(&p);
            assert!((alt - altitude_m(&p)).abs() <= 1e-9);
            assert!((down - local_down_ned(&p)).norm() <= 1e-15);
        }
    }

    #[test]
    fn descending_on_axis_has_negative_climb_rate() {
        let p = Vector3::new(0.0, 0.0, -1000.0);
        let v = Vector3::new(5.0, 0.0, 2.0);
        assert!((climb_rate_m_s(&p, &v) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn off_axis_climb_rate_is_along_the_local_vertical() {
        // 30 km north and 20 km east of the target the local vertical is tilted by ~14 mrad
        // from the target's: motion along it climbs at its full speed, motion across it not
        // at all (to round-off of the 2575 km radius), whatever the NED components say.
        let p = Vector3::new(30_000.0, 20_000.0, -8_000.0);
        let up = (p - centre_ned_m()) / (p - centre_ned_m()).norm();
        assert!((climb_rate_m_s(&p, &(up * 3.0)) - 3.0).abs() < 1e-12);
        let across = up.cross(&Vector3::x()).normalize() * 7.0;
        assert!(climb_rate_m_s(&p, &across).abs() < 1e-12);
        assert!((local_down_ned(&p) + up).norm() < 1e-15);
        // The target frame's own down axis is not the local vertical there.
        assert!((climb_rate_m_s(&p, &Vector3::new(0.0, 0.0, -3.0)) - 3.0).abs() > 1e-4);
    }
}
