//! Aerodynamic forces and moments: canopy (paper eq. 6, Tables 2-3) plus payload drag.
//!
//! The canopy coefficients are evaluated from the air-relative velocity of the canopy centroid K,
//! `v_K = v_r + w x r_K` (the rotation term matters: at p = 0.3 rad/s the canopy 2.9 m above B
//! moves sideways at 0.9 m/s), expressed in the canopy frame (body frame rotated by the rigging
//! angle), so alpha is measured from the canopy chord:
//!
//! * alpha = atan2(w_c, u_c), beta = atan2(v_c, sqrt(u_c^2 + w_c^2)) (= asin(v_c / V));
//! * C_L = C_L0 + C_La alpha + C_Lds delta_s, C_D = C_D0 + C_Da2 alpha^2 + C_Dds delta_s plus the
//!   Table 2 extras (inlet, lines, roughness), C_Y = C_Yb beta;
//! * force, canopy frame: q S [(-C_D u + C_L w) / V, C_Y, (-C_D w - C_L u) / V] exactly as eq. 6
//!   (lift normal to the air velocity in the symmetry plane, drag opposite its x-z part);
//! * moment about K, canopy frame: q S [b C_l, c C_m, b C_n] with the rate terms p b / (2V),
//!   q c / (2V), r b / (2V) of the canopy-frame rates; no chordwise offset of the aerodynamic
//!   centre (eq. 6's x_pa) since the force already acts at K.
//!
//! The payload is a box with drag coefficient C_Ds on its projected area normal to the local air
//! velocity `v_P = v_r + w x r_P`: A = (|u| A_yz + |v| A_xz + |w| A_xy) / V, so the force
//! -1/2 rho C_Ds A V v_P needs no square root. Controls are fractions of full deflection
//! ([`crate::actuator`]); this module takes them as given (already saturated).
//!
//! The linear coefficient model has no stall: it is meant for the attached-flow range
//! (alpha roughly 0..0.8 rad) that steady gliding explores.

use nalgebra::Vector3;

use crate::actuator::Controls;
use crate::real::{Real, V3};
use crate::symmetric::{cross_z, z_cross};
use crate::vehicle::Vehicle;
use crate::vehicle_constants::VehicleConstants;

/// Below this canopy airspeed (m/s) the canopy coefficients are undefined and the aerodynamic
/// force is taken as zero (it is O(V^2) anyway).
pub const MIN_AIRSPEED_M_S: f64 = 1e-9;

/// Aerodynamic loads and air data at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroOutput {
    /// Total aerodynamic force (canopy plus payload), body frame, N.
    pub force_body_n: Vector3<f64>,
    /// Total aerodynamic moment about the solid mass centre B, body frame, N m.
    pub moment_body_n_m: Vector3<f64>,
    /// Aerodynamic force on the canopy alone (lines and inlet drag included), body frame, N.
    pub canopy_force_body_n: Vector3<f64>,
    /// Aerodynamic moment of the canopy about its own centroid K (the C_l, C_m, C_n part),
    /// body frame, N m.
    pub canopy_moment_n_m: Vector3<f64>,
    /// Drag force on the payload, body frame, N.
    pub payload_force_body_n: Vector3<f64>,
    /// Air-relative speed of the canopy centroid, m/s.
    pub airspeed_m_s: f64,
    /// Canopy angle of attack, rad, measured from the canopy chord (includes rigging).
    pub alpha_rad: f64,
    /// Canopy sideslip angle, rad (positive: air coming from the right).
    pub beta_rad: f64,
    /// Dynamic pressure at the canopy, Pa.
    pub dynamic_pressure_pa: f64,
}

/// Aerodynamic loads on `vehicle` for air-relative velocity of B `v_rel_body_m_s` (m/s, body
/// frame: v_B - R_bn W), body rates `rates_body_rad_s` (rad/s), actual trailing-edge
/// deflections `deflection` (fractions) and air density `density_kg_m3` (kg/m^3).
#[inline]
pub fn aerodynamics(
    vehicle: &Vehicle,
    v_rel_body_m_s: &Vector3<f64>,
    rates_body_rad_s: &Vector3<f64>,
    deflection: &Controls,
    density_kg_m3: f64,
) -> AeroOutput {
    aerodynamics_with(
        &VehicleConstants::of(vehicle),
        v_rel_body_m_s,
        rates_body_rad_s,
        deflection,
        density_kg_m3,
    )
}

/// [`aerodynamics`] from a vehicle's constants as [`loads`] reads them (which
/// [`crate::SixDof`] keeps, so its per-sample loads do not rebuild them).
#[inline]
pub(crate) fn aerodynamics_with(
    veh: &VehicleConstants<f64>,
    v_rel_body_m_s: &Vector3<f64>,
    rates_body_rad_s: &Vector3<f64>,
    deflection: &Controls,
    density_kg_m3: f64,
) -> AeroOutput {
    let v_k = v_rel_body_m_s + cross_z(rates_body_rad_s, veh.z_canopy);
    let v_p = v_rel_body_m_s + cross_z(rates_body_rad_s, veh.z_payload);
    let a = loads(
        veh,
        &v_k.into(),
        &v_p.into(),
        &(*rates_body_rad_s).into(),
        &[deflection.delta_a, deflection.delta_s],
        density_kg_m3,
    );
    let (canopy_force, canopy_moment, payload_force): (Vector3<f64>, Vector3<f64>, Vector3<f64>) = (
        a.canopy_force.into(),
        a.canopy_moment.into(),
        a.payload_force.into(),
    );
    AeroOutput {
        force_body_n: canopy_force + payload_force,
        moment_body_n_m: canopy_moment
            + z_cross(veh.z_canopy, &canopy_force)
            + z_cross(veh.z_payload, &payload_force),
        canopy_force_body_n: canopy_force,
        canopy_moment_n_m: canopy_moment,
        payload_force_body_n: payload_force,
        airspeed_m_s: a.airspeed,
        alpha_rad: a.alpha,
        beta_rad: a.beta,
        dynamic_pressure_pa: a.qbar,
    }
}

/// Canopy and payload loads and air data, per lane ([`crate::AeroOutput`]'s parts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroLoads<T> {
    /// Canopy force, body frame, N.
    pub canopy_force: V3<T>,
    /// Canopy moment about its centroid, body frame, N m.
    pub canopy_moment: V3<T>,
    /// Payload drag, body frame, N.
    pub payload_force: V3<T>,
    /// Canopy airspeed, m/s.
    pub airspeed: T,
    /// Angle of attack, rad.
    pub alpha: T,
    /// Sideslip, rad.
    pub beta: T,
    /// Dynamic pressure, Pa.
    pub qbar: T,
}

/// The canopy and payload loads (paper eq. 6 and the payload drag above) from the
/// canopy-centroid and payload-centre air velocities `v_k`, `v_p` (m/s, body frame), rates `w` (rad/s), deflections and density.
#[inline(always)]
pub fn loads<T: Real>(
    veh: &VehicleConstants<T>,
    v_k: &V3<T>,
    v_p: &V3<T>,
    w: &V3<T>,
    deflection: &[T; 2],
    rho: T,
) -> AeroLoads<T> {
    let c = T::splat;
    let k = &veh.k;
    let [delta_a, delta_s] = *deflection;
    let (cmu, smu) = (veh.cos_mu, veh.sin_mu);
    // Canopy frame = body frame rotated by mu about y: x_c = T^T x_b.
    let vc = V3::new(cmu * v_k.x - smu * v_k.z, v_k.y, smu * v_k.x + cmu * v_k.z);
    let wc = V3::new(cmu * w.x - smu * w.z, w.y, smu * w.x + cmu * w.z);
    let v2 = vc.x * vc.x + vc.y * vc.y + vc.z * vc.z;
    let airspeed = v2.sqrt();
    let zero = V3::zero();
    let (canopy_force, canopy_moment, alpha, beta, qbar) = if airspeed.any_gt(MIN_AIRSPEED_M_S) {
        let inv_v = c(1.0) / airspeed;
        let alpha = T::alpha(vc.z, vc.x);
        // beta = atan(v_c / sqrt(u_c^2 + w_c^2)) (= asin(v_c / V), without the libm call).
        let beta = (vc.y / (vc.x * vc.x + vc.z * vc.z).sqrt()).atan();
        let qbar = c(0.5) * rho * v2;
        let qs = qbar * veh.area;
        let (b, ch) = (veh.span, veh.chord);
        let cl = k[0] + k[1] * alpha + k[2] * delta_s;
        let cd = veh.cd_base + k[3] * alpha * alpha + k[4] * delta_s;
        let cy = k[5] * beta;
        let fx = (-cd * vc.x + cl * vc.z) * inv_v * qs;
        let fy = cy * qs;
        let fz = (-cd * vc.z - cl * vc.x) * inv_v * qs;
        let hb = c(0.5) * b * inv_v;
        let hc = c(0.5) * ch * inv_v;
        let c_roll = k[6] * beta + hb * (k[7] * wc.x + k[8] * wc.z) + k[9] * delta_a;
        let c_pitch = k[10] + k[11] * alpha + hc * k[12] * wc.y;
        let c_yaw = k[13] * beta + hb * (k[14] * wc.x + k[15] * wc.z) + k[16] * delta_a;
        let (mx, my, mz) = (b * c_roll * qs, ch * c_pitch * qs, b * c_yaw * qs);
        let force = V3::new(cmu * fx + smu * fz, fy, -smu * fx + cmu * fz);
        let moment = V3::new(cmu * mx + smu * mz, my, -smu * mx + cmu * mz);
        if T::LANES == 1 {
            (force, moment, alpha, beta, qbar)
        } else {
            // A lane at rest has no canopy loads (the coefficients are undefined there).
            let keep = |x: T| T::select_gt(airspeed, MIN_AIRSPEED_M_S, x, c(0.0));
            let keep3 = |v: V3<T>| V3::new(keep(v.x), keep(v.y), keep(v.z));
            (
                keep3(force),
                keep3(moment),
                keep(alpha),
                keep(beta),
                keep(qbar),
            )
        }
    } else {
        (zero, zero, c(0.0), c(0.0), c(0.0))
    };
    // Payload: -1/2 rho C_D (projected area x V) v_P, with area x V = |v_P| . face areas.
    let abs = |x: T| T::from_lanes(|i| x.lane(i).abs());
    let af = &veh.payload_area_factors;
    let area_times_speed = abs(v_p.x) * af.x + abs(v_p.y) * af.y + abs(v_p.z) * af.z;
    let payload_force = v_p.scale(c(-0.5) * rho * veh.payload_cd * area_times_speed);
    AeroLoads {
        canopy_force,
        canopy_moment,
        payload_force,
        airspeed,
        alpha,
        beta,
        qbar,
    }
}

#[cfg(test)]
use titan_env::fastmath::atan;

#[cfg(test)]
mod tests {
    #[test]
    fn inline_atan_matches_libm() {
        // Dense sweep over all three reduction ranges and both signs; relative error within
        // 4 ulp of libm's correctly rounded-ish result.
        for i in -20_000..=20_000 {
            let x = (i as f64 / 2000.0).powi(3);
            let (ours, reference) = (super::atan(x), x.atan());
            let err = (ours - reference).abs();
            assert!(
                err <= 4.0 * f64::EPSILON * reference.abs(),
                "x {x}: {ours} vs {reference}"
            );
        }
        assert_eq!(super::atan(0.0), 0.0);
        assert!((super::atan(1e300) - std::f64::consts::FRAC_PI_2).abs() < 1e-16);
    }

    use super::*;
    use crate::params::VehicleParams;

    fn vehicle() -> Vehicle {
        Vehicle::new(&VehicleParams::default()).unwrap()
    }

    #[test]
    fn lift_and_drag_match_coefficients() {
        // Pure translation at canopy alpha = 0.3 rad: the force along the air velocity must be
        // -q S C_D - payload drag, the normal component q S C_L (eq. 6 by hand).
        let veh = vehicle();
        let mu = veh.params().canopy.rigging_rad;
        let alpha_c: f64 = 0.3;
        let v = 6.0;
        // Canopy alpha = body alpha + mu.
        let a_b = alpha_c - mu;
        let vr = Vector3::new(v * a_b.cos(), 0.0, v * a_b.sin());
        let rho = 5.43;
        let out = aerodynamics(&veh, &vr, &Vector3::zeros(), &Controls::NEUTRAL, rho);
        assert!((out.alpha_rad - alpha_c).abs() < 1e-12);
        assert!(out.beta_rad.abs() < 1e-15);
        let k = veh.params().aero;
        let qs = 0.5 * rho * v * v * veh.area_m2();
        let cd = k.cd0 + k.cd_inlet + k.cd_lines + k.cd_roughness + k.cd_alpha2 * alpha_c.powi(2);
        let cl = k.cl0 + k.cl_alpha * alpha_c;
        let dir = vr / v;
        let drag = -out.canopy_force_body_n.dot(&dir);
        let lift = (out.canopy_force_body_n + dir * drag).norm();
        assert!((drag - qs * cd).abs() < 1e-9 * qs);
        assert!((lift - qs * cl).abs() < 1e-9 * qs);
        // Lift points "up" in the body (negative z) for a forward glide.
        assert!(out.canopy_force_body_n.z < 0.0);
        // Payload: cube 0.5 m, projected area (|cos a| + |sin a|) 0.25 m^2.
        let area = 0.25 * (a_b.cos().abs() + a_b.sin().abs());
        let pd = 0.5 * rho * v * v * 0.4 * area;
        assert!((out.payload_force_body_n.norm() - pd).abs() < 1e-9 * pd);
        assert!((out.payload_force_body_n.normalize() + dir).norm() < 1e-12);
    }

    #[test]
    fn positive_delta_a_yaws_right() {
        // Table 3: C_n_da = +0.0115 > 0, so the yawing moment about body z is positive.
        let veh = vehicle();
        let vr = Vector3::new(6.0, 0.0, 2.0);
        let base = aerodynamics(&veh, &vr, &Vector3::zeros(), &Controls::NEUTRAL, 5.0);
        let right = aerodynamics(&veh, &vr, &Vector3::zeros(), &Controls::new(0.5, 0.0), 5.0);
        let dn = right.moment_body_n_m.z - base.moment_body_n_m.z;
        assert!(dn > 0.0, "{dn}");
    }

    #[test]
    fn rotation_term_changes_canopy_sideslip() {
        // Roll rate p with the canopy above B (r_K = (0, 0, -h)): w x r_K = (0, p h, 0), the
        // canopy moves to the right through the air, i.e. the air meets it from the right:
        // beta = asin(p h / V_K) > 0, with V_K = |(6, p h, 2)|. (Rigging about y leaves the
        // y component unchanged.)
        let veh = vehicle();
        let vr = Vector3::new(6.0, 0.0, 2.0);
        let out = aerodynamics(
            &veh,
            &vr,
            &Vector3::new(0.2, 0.0, 0.0),
            &Controls::NEUTRAL,
            5.0,
        );
        let h = -veh.r_canopy_m().z;
        let expected = (0.2 * h / (40.0 + (0.2 * h).powi(2)).sqrt()).asin();
        assert!((out.beta_rad - expected).abs() < 1e-12, "{}", out.beta_rad);
    }
}
