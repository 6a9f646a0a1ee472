//! Rigid-body 6-DOF equations of motion with apparent mass, in momentum (Kirchhoff) form.
//!
//! # Equations (body frame FRD, about the solid mass centre B)
//!
//! Generalised velocities ν = [v_B; w] (ground-relative) and ν_r = [v_r; w] with
//! v_r = v_B - W_b, W_b = R_bn W the wind in body axes. Two quadratic forms carry the kinetic
//! energy:
//!
//! * the rigid parts, `M_rb(ρ)` ([`crate::Vehicle::rigid_mass_matrix`]): the solid canopy and
//!   payload (mass centre at B, so block-diagonal) plus the enclosed air, a mass ρ V_e at the
//!   canopy centroid K moving with the canopy (ground-relative velocity);
//! * the fluid, `M_f(ρ)` ([`crate::Vehicle::fluid_mass_matrix`]): the Lissaman & Brown apparent mass
//!   and inertia at K, acting on the air-relative ν_r.
//!
//! Momenta P_rb = M_rb ν and P_f = M_f ν_r split as [linear; angular about B]:
//! P = P_rb,lin + p_a, H = H_rb + h_a. Kirchhoff's equations in the rotating body frame,
//! with the point B moving at v_B (rigid parts) or v_r relative to the fluid (fluid part):
//!
//! ```text
//! dP/dt + w x P                            = F
//! dH/dt + w x H + v_B x P_rb,lin + v_r x p_a = M_B
//! ```
//!
//! This is docs/physics.md section 2 (there B is the mass centre of everything rigid, so
//! v_B x P_rb,lin vanishes; here the enclosed air sits off B and the term stays, which is what
//! lets B stay fixed in the structure as the air mass changes with altitude). Expanding
//! dν_r/dt = dν/dt + [a_W; 0] with a_W = w x W_b - R_bn dW/dt (the body-frame derivative of
//! -R_bn W) gives
//!
//! ```text
//! (M_rb + M_f) dν/dt = [F; M_B] - [w x P; w x H + v_B x P_rb,lin + v_r x p_a] - M_f [a_W; 0]
//! ```
//!
//! where M_rb + M_f = [[m I + M_a, -M_a S(r)], [S(r) M_a, I_B + J_a - S(r) M_a S(r)]] plus the
//! enclosed-air block: symmetric positive definite. The right-hand side is not copied from the
//! paper's eq. 7; the tests check it through invariants (momentum, angular momentum and energy
//! conservation in free motion, steady glide balance, Galilean invariance under constant wind).
//!
//! The Munk moment about the apparent-mass centre K, v_K x (M_a v_K) with v_K = v_r + w x r_K
//! the air velocity of K, is kept only with
//! [`VehicleParams::munk_moment`](crate::VehicleParams::munk_moment) (default off: Table 3's C_m
//! and damping derivatives were identified in flight and already contain it). Off, the term
//! v_r x p_a becomes v_r x p_a - v_K x p_a = p_a x (w x r_K), as the paper's eq. 7 writes the
//! apparent-mass moment about K (docs/physics.md sections 1, row 11, and 12). Only with it on
//! is the model exactly energy-conserving in free motion.
//!
//! External loads: aerodynamics ([`crate::aero`]) from the stage density; the solid weight
//! m g at B; buoyancy plus Froude-Krylov force ρ V (dW/dt - g) on the payload volume at its
//! centre; the enclosed air is neutrally buoyant (its weight and the buoyancy of its volume
//! cancel) and feels the Froude-Krylov force ρ V_e dW/dt at K. The apparent-mass rate term
//! (dρ/dt) M_f ν_r is neglected: ρ̇/ρ ~ 1.5e-4 /s in descent, and EnvSample carries no dρ/dt.

use crate::aero::loads;
use crate::mass_matrix::MassAtDensity;
use crate::real::{M3, Real, V3};
use crate::vehicle_constants::VehicleConstants;

/// The environment at one stage, per lane ([`titan_env::EnvSample`]), NED.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageEnv<T> {
    /// Density, kg/m^3.
    pub density: T,
    /// Gravity, m/s^2.
    pub gravity: V3<T>,
    /// Wind, m/s.
    pub wind: V3<T>,
    /// Wind rate along the path, m/s^2.
    pub wind_rate: V3<T>,
}

impl From<&titan_env::EnvSample> for StageEnv<f64> {
    #[inline(always)]
    fn from(e: &titan_env::EnvSample) -> Self {
        Self {
            density: e.density_kg_m3,
            gravity: e.gravity_ned_m_s2.into(),
            wind: e.wind_ned_m_s.into(),
            wind_rate: e.wind_rate_ned_m_s2.into(),
        }
    }
}

impl<T: Real> StageEnv<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> StageEnv<f64>) -> Self {
        Self {
            density: T::from_lanes(|i| one(i).density),
            gravity: V3::pack(|i| one(i).gravity),
            wind: V3::pack(|i| one(i).wind),
            wind_rate: V3::pack(|i| one(i).wind_rate),
        }
    }
}

/// The integrated state at one stage, per lane: NED velocity is not needed, the quaternion is
/// `[x, y, z, w]` (vector part first; possibly off unit norm), the deflections are `[delta_a, delta_s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageState<T> {
    /// Body velocity, m/s.
    pub velocity: V3<T>,
    /// Body rates, rad/s.
    pub rates: V3<T>,
    /// Attitude quaternion components.
    pub quat: [T; 4],
    /// Actual deflections (fractions).
    pub deflection: [T; 2],
}

impl<T: Real> StageState<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> StageState<f64>) -> Self {
        Self {
            velocity: V3::pack(|i| one(i).velocity),
            rates: V3::pack(|i| one(i).rates),
            quat: std::array::from_fn(|j| T::from_lanes(|i| one(i).quat[j])),
            deflection: std::array::from_fn(|j| T::from_lanes(|i| one(i).deflection[j])),
        }
    }
}

impl StageState<f64> {
    /// The stage of `state` with actual deflections `deflection`.
    #[inline(always)]
    pub fn of(state: &crate::SixDofState, deflection: &crate::Controls) -> Self {
        let q = state.attitude.quaternion();
        Self {
            velocity: state.velocity_body_m_s.into(),
            rates: state.rates_body_rad_s.into(),
            quat: [q.i, q.j, q.k, q.w],
            deflection: [deflection.delta_a, deflection.delta_s],
        }
    }
}

/// Body-to-NED rotation of a quaternion `[x, y, z, w]` (vector part first, nalgebra's storage
/// order) that may be slightly off unit norm:
/// the exact rotation of the normalised quaternion, without a square root.
#[inline(always)]
pub fn rotation_body_to_ned<T: Real>(q: &[T; 4]) -> M3<T> {
    let [x, y, z, w] = *q;
    let s = T::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (x * x * s, y * y * s, z * z * s);
    let (xy, xz, yz) = (x * y * s, x * z * s, y * z * s);
    let (wx, wy, wz) = (w * x * s, w * y * s, w * z * s);
    let one = T::splat(1.0);
    M3([
        one - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        one - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        one - xx - yy,
    ])
}

/// `(0, 0, z) x v`.
#[inline(always)]
fn z_cross<T: Real>(z: T, v: &V3<T>) -> V3<T> {
    V3::new(-z * v.y, z * v.x, T::splat(0.0))
}

/// `v x (0, 0, z)`.
#[inline(always)]
fn cross_z<T: Real>(v: &V3<T>, z: T) -> V3<T> {
    V3::new(v.y * z, -v.x * z, T::splat(0.0))
}

/// The rates of one stage, per lane ([`crate::SixDofDerivative`]'s parts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageRates<T> {
    /// Ground velocity, NED, m/s.
    pub position_rate: V3<T>,
    /// Body velocity rate, m/s^2.
    pub velocity_rate: V3<T>,
    /// Quaternion component rates `[x, y, z, w]`, 1/s.
    pub quat_rate: [T; 4],
    /// Angular acceleration, rad/s^2.
    pub rates_rate: V3<T>,
}

/// The 6-DOF right-hand side of [`crate::sixdof`] at stage state `s` with body-to-NED rotation
/// `r_nb` (from [`rotation_body_to_ned`] of `s.quat`), environment `env` and the step's mass
/// data `mass`, per lane.
#[inline(always)]
pub fn derivative<T: Real>(
    veh: &VehicleConstants<T>,
    s: &StageState<T>,
    r_nb: &M3<T>,
    env: &StageEnv<T>,
    mass: &MassAtDensity<T>,
) -> StageRates<T> {
    let v = s.velocity;
    let w = s.rates;
    let wind_b = r_nb.tr_mul(&env.wind);
    let wind_rate_b = r_nb.tr_mul(&env.wind_rate);
    let g_b = r_nb.tr_mul(&env.gravity);
    let v_r = v.sub(wind_b);
    let rho = env.density;
    // K and P lie on the body z axis (crate::symmetric): cross products have two terms.
    let zk = veh.z_canopy;
    let zp = veh.z_payload;
    let m_a = &mass.apparent_mass;

    // Momenta. Rigid: P = m_t v + m_e w x r_K, H = I_rb w + m_e r_K x v.
    // Fluid: p_a = M_a (v_r + w x r_K) = M_a v_K, h_a = J_a w + r_K x p_a.
    let w_x_rk = cross_z(&w, zk);
    let v_k = v_r.add(w_x_rk);
    let v_p = v_r.add(cross_z(&w, zp));
    let m_e = mass.enclosed_air_mass;
    let p_rb = v.scale(mass.rigid_mass).add(w_x_rk.scale(m_e));
    let p_a = m_a.mul_lanes(&v_k);
    let p_tot = p_rb.add(p_a);
    let h_tot = mass
        .inertia_sum
        .mul_lanes(&w)
        .add(z_cross(zk, &v.scale(m_e).add(p_a)));

    let aero = loads(veh, &v_k, &v_p, &w, &s.deflection, rho);
    let f_payload_fluid = wind_rate_b.sub(g_b).scale(rho * veh.payload_volume);
    let f_air_fk = wind_rate_b.scale(rho * veh.enclosed_air_volume);
    // Wind part of d(v_r)/dt, moved to the right-hand side: M_f [a_W; 0] =
    // [M_a a_W; r_K x M_a a_W].
    let a_w = w.cross(wind_b).sub(wind_rate_b);
    let fw_lin = m_a.mul_lanes(&a_w);
    let f_at_k = aero.canopy_force.add(f_air_fk).sub(fw_lin);
    let f_at_p = aero.payload_force.add(f_payload_fluid);
    let force = f_at_k.add(f_at_p).add(g_b.scale(veh.solid_mass));
    let moment = aero
        .canopy_moment
        .add(z_cross(zk, &f_at_k))
        .add(z_cross(zp, &f_at_p));

    // v_r x p_a, or without the whole Munk moment about K, v_K x p_a (eq. 7, docs/physics.md
    // section 12): (v_r - v_K) x p_a = p_a x (w x r_K).
    let without = || p_a.cross(w_x_rk);
    let munk_like = if !veh.munk.any_gt(0.5) {
        without()
    } else if T::LANES == 1 {
        v_r.cross(p_a)
    } else {
        let (with, without) = (v_r.cross(p_a), without());
        let pick = |a: T, b: T| T::select_gt(veh.munk, 0.5, a, b);
        V3::new(
            pick(with.x, without.x),
            pick(with.y, without.y),
            pick(with.z, without.z),
        )
    };
    let gyro_ang = w.cross(h_tot).add(v.cross(p_rb)).add(munk_like);
    let lin = force.sub(w.cross(p_tot));
    let ang = moment.sub(gyro_ang);
    let xl = mass.factor.lon.solve([lin.x, lin.z, ang.y]);
    let xa = mass.factor.lat.solve([lin.y, ang.x, ang.z]);

    StageRates {
        position_rate: r_nb.mul(&v),
        velocity_rate: V3::new(xl[0], xa[0], xl[1]),
        quat_rate: quaternion_rate(&s.quat, &w),
        rates_rate: V3::new(xa[1], xl[2], xa[2]),
    }
}

/// 1/2 q (0, w): the rate of the quaternion `q` = `[x, y, z, w]` for body rates `w` (rad/s),
/// without the products by the zero real part that a generic quaternion product would spend.
#[inline(always)]
pub fn quaternion_rate<T: Real>(q: &[T; 4], w: &V3<T>) -> [T; 4] {
    let half = T::splat(0.5);
    let [qx, qy, qz, qw] = q.map(|c| half * c);
    [
        qw * w.x + qy * w.z - qz * w.y,
        qw * w.y + qz * w.x - qx * w.z,
        qw * w.z + qx * w.y - qy * w.x,
        -qx * w.x - qy * w.y - qz * w.z,
    ]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::real::F64x2;
    use crate::{Controls, SixDof, SixDofState, VehicleParams, trim};
    use nalgebra::{UnitQuaternion, Vector3};
    use titan_env::EnvSample;

    /// Two different vehicles: the default and one with dispersed masses, coefficients and
    /// the Munk moment on (so every vehicle constant differs between the lanes).
    pub(crate) fn models() -> [SixDof; 2] {
        let mut p = VehicleParams::default();
        p.payload.mass_kg *= 1.07;
        p.canopy.mass_kg *= 0.95;
        p.aero.cl_alpha *= 1.05;
        p.aero.cd0 *= 0.9;
        p.aero.cn_r *= 1.1;
        p.munk_moment = true;
        [
            SixDof::new(&VehicleParams::default()).unwrap(),
            SixDof::new(&p).unwrap(),
        ]
    }

    fn env(rho: f64, wind: Vector3<f64>) -> EnvSample {
        EnvSample {
            density_kg_m3: rho,
            gravity_ned_m_s2: Vector3::new(1e-4, -2e-4, 1.35),
            wind_ned_m_s: wind,
            wind_rate_ned_m_s2: Vector3::new(0.01, -0.03, 0.002),
        }
    }

    /// The derivative of both models in the lanes of [`F64x2`] against each alone, bit for bit.
    fn check_lanes(states: [SixDofState; 2], envs: [EnvSample; 2]) {
        let m = models();
        let masses = [
            m[0].mass_matrix(envs[0].density_kg_m3).unwrap(),
            m[1].mass_matrix(envs[1].density_kg_m3).unwrap(),
        ];
        let veh = VehicleConstants::<F64x2>::pack(|i| m[i].constants());
        let stage =
            StageState::<F64x2>::pack(|i| StageState::of(&states[i], &states[i].deflection));
        let r = rotation_body_to_ned(&stage.quat);
        let e = StageEnv::<F64x2>::pack(|i| StageEnv::from(&envs[i]));
        let mass = MassAtDensity::<F64x2>::pack(|i| masses[i].parts());
        let d = derivative(&veh, &stage, &r, &e, &mass);
        for i in 0..2 {
            let alone =
                m[i].derivative_with(&states[i], &states[i].deflection, &envs[i], &masses[i]);
            let q = alone.attitude_rate;
            let want = [
                alone.position_rate_ned_m_s.as_slice(),
                alone.velocity_rate_body_m_s2.as_slice(),
                &[q.i, q.j, q.k, q.w],
                alone.rates_rate_body_rad_s2.as_slice(),
            ]
            .concat();
            let got = [
                d.position_rate.lane(i).as_slice(),
                d.velocity_rate.lane(i).as_slice(),
                &d.quat_rate.map(|x| x.lane(i)),
                d.rates_rate.lane(i).as_slice(),
            ]
            .concat();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&got),
                bits(&want),
                "lane {i}: {got:?} against {want:?}"
            );
            assert!(want.iter().all(|x| x.is_finite()));
        }
    }

    fn glide(model: &SixDof, alt_density: f64) -> SixDofState {
        trim(model, alt_density, 1.34, &Controls::new(0.2, 0.1))
            .unwrap()
            .state
    }

    #[test]
    fn two_vehicles_in_lanes_match_each_flown_alone() {
        let m = models();
        let mut a = glide(&m[0], 3.5);
        let mut b = glide(&m[1], 1.2);
        a.rates_body_rad_s = Vector3::new(0.05, -0.02, 0.11);
        b.rates_body_rad_s = Vector3::new(-0.2, 0.07, -0.04);
        b.deflection = Controls::new(-0.4, 0.3);
        check_lanes(
            [a, b],
            [
                env(3.5, Vector3::new(1.0, 20.0, 0.3)),
                env(1.2, Vector3::new(-3.0, 35.0, -0.5)),
            ],
        );
    }

    #[test]
    fn lanes_fall_back_to_the_scalar_branches_per_lane() {
        let m = models();
        let fast = glide(&m[0], 3.5);
        // High angle of attack (|w / u| > 0.66: atan's other branch), backward flow
        // (atan2), and a vehicle at rest in still air (no canopy loads), each beside a
        // normal glide.
        let mut steep = glide(&m[1], 3.5);
        steep.velocity_body_m_s = Vector3::new(4.0, 0.5, 6.5);
        let mut backward = steep;
        backward.velocity_body_m_s = Vector3::new(-3.0, 0.2, 2.0);
        let mut rest = steep;
        rest.velocity_body_m_s = Vector3::zeros();
        rest.rates_body_rad_s = Vector3::zeros();
        let calm = env(3.5, Vector3::zeros());
        for other in [steep, backward, rest] {
            check_lanes(
                [fast, other],
                [env(3.5, Vector3::new(1.0, 20.0, 0.3)), calm],
            );
            check_lanes(
                [other, fast],
                [calm, env(3.5, Vector3::new(1.0, 20.0, 0.3))],
            );
        }
        // An attitude far from level changes every rotation entry.
        let mut rolled = fast;
        rolled.attitude = UnitQuaternion::from_euler_angles(0.6, -0.3, 2.0);
        check_lanes([rolled, fast], [calm, calm]);
    }

    /// Correction 11 (eq. 7, docs/physics.md section 12): with the Munk moment off the model
    /// drops exactly the Munk moment about the apparent-mass centre K, v_K x M_a v_K with
    /// v_K = v_r + w x r_K, for any rates, and nothing else: the generalised force of the
    /// difference between the two switches, M (dnu_on - dnu_off), is [0; -v_K x M_a v_K].
    /// Tolerance 1e-9 of the term's size: the roundoff of two 3x3 LDL^T solves.
    #[test]
    fn munk_off_drops_the_whole_munk_moment_about_the_apparent_mass_centre() {
        let on = SixDof::new(&VehicleParams {
            munk_moment: true,
            ..VehicleParams::default()
        })
        .unwrap();
        let off = SixDof::new(&VehicleParams::default()).unwrap();
        let rho = 3.5;
        let e = env(rho, Vector3::new(1.0, 20.0, 0.3));
        let veh = off.vehicle();
        let (m6, m_a, r_k) = (
            veh.mass_matrix(rho),
            veh.apparent_mass_kg(rho),
            *veh.r_canopy_m(),
        );
        let (mass_on, mass_off) = (on.mass_matrix(rho).unwrap(), off.mass_matrix(rho).unwrap());
        let mut s = glide(&off, rho);
        s.attitude = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7);
        for w in [
            Vector3::zeros(),
            Vector3::new(0.3, 0.0, 0.0),
            Vector3::new(0.0, -0.2, 0.0),
            Vector3::new(0.0, 0.0, 0.25),
            Vector3::new(0.1, -0.05, 0.2),
        ] {
            s.rates_body_rad_s = w;
            let d_on = on.derivative_with(&s, &s.deflection, &e, &mass_on);
            let d_off = off.derivative_with(&s, &s.deflection, &e, &mass_off);
            let dnu = nalgebra::Vector6::from_iterator(
                (d_on.velocity_rate_body_m_s2 - d_off.velocity_rate_body_m_s2)
                    .iter()
                    .chain((d_on.rates_rate_body_rad_s2 - d_off.rates_rate_body_rad_s2).iter())
                    .copied(),
            );
            let g = m6 * dnu;
            let wind_b = s.attitude.inverse() * e.wind_ned_m_s;
            let v_k = s.velocity_body_m_s - wind_b + w.cross(&r_k);
            let munk_k = v_k.cross(&(m_a * v_k));
            let scale = munk_k.norm().max(1.0);
            assert!(g.fixed_rows::<3>(0).norm() < 1e-9 * scale, "force {g:?}");
            let moment = g.fixed_rows::<3>(3).into_owned();
            assert!(
                (moment + munk_k).norm() < 1e-9 * scale,
                "w {w:?}: {moment:?} against -{munk_k:?}"
            );
        }
    }

    /// The remainder the former convention left (dropping only v_r x M_a v_r):
    /// v_K x M_a v_K minus v_r x M_a v_r. With rigging 0 (M_a = diag(A, B, C)), v_r = V (cos a, 0, sin a) and a
    /// roll rate p about B, the hand calculation of docs/physics.md section 12 gives the roll
    /// moment (B - C) p z_K V sin a and the yaw moment (A - B) p z_K V cos a (w x r_K lies on
    /// y, so its own Munk couple vanishes). Checked to 1e-12 relative on the model's M_a, r_K.
    #[test]
    fn the_former_remainder_matches_the_hand_calculation() {
        let mut p = VehicleParams::default();
        p.canopy.rigging_rad = 0.0;
        let veh = SixDof::new(&p).unwrap();
        let veh = veh.vehicle();
        let rho = 5.43;
        let m_a = veh.apparent_mass_kg(rho);
        let z_k = veh.r_canopy_m().z;
        let (a, b, c) = (m_a[(0, 0)], m_a[(1, 1)], m_a[(2, 2)]);
        assert!(m_a[(0, 2)].abs() < 1e-12 * a, "diagonal at rigging 0");
        let (v, alpha, roll_rate) = (7.7, 22.2_f64.to_radians(), 0.2);
        let v_r = Vector3::new(v * alpha.cos(), 0.0, v * alpha.sin());
        let v_k = v_r + Vector3::new(roll_rate, 0.0, 0.0).cross(veh.r_canopy_m());
        let rem = v_k.cross(&(m_a * v_k)) - v_r.cross(&(m_a * v_r));
        let hand = Vector3::new(
            (b - c) * roll_rate * z_k * v * alpha.sin(),
            0.0,
            (a - b) * roll_rate * z_k * v * alpha.cos(),
        );
        assert!(
            (rem - hand).norm() < 1e-12 * hand.norm(),
            "{rem:?} vs {hand:?}"
        );
    }

    #[test]
    fn quaternion_rate_matches_product() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        let w = Vector3::new(0.4, -0.1, 0.25);
        let reference = q * nalgebra::Quaternion::from_imag(w) * 0.5;
        let [i, j, k, r] = quaternion_rate(&[q.i, q.j, q.k, q.w], &w.into());
        let ours = nalgebra::Quaternion::new(r, i, j, k);
        assert!((ours - reference).norm() < 1e-16);
    }

    #[test]
    fn rotation_matrix_matches_nalgebra_and_ignores_scale() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let parts = |q: &nalgebra::Quaternion<f64>| [q.i, q.j, q.k, q.w];
        // Row-major entries as a nalgebra matrix.
        let nalgebra_of = |m: M3<f64>| nalgebra::Matrix3::from_row_slice(&m.0);
        let r = nalgebra_of(rotation_body_to_ned(&parts(q.quaternion())));
        assert!((r - q.to_rotation_matrix().into_inner()).abs().max() < 1e-15);
        let r2 = nalgebra_of(rotation_body_to_ned(&parts(&(q.quaternion() * 1.3))));
        assert!((r2 - r).abs().max() < 1e-15);
        // And `M3::mul` applies it.
        let v = Vector3::new(1.0, -2.0, 0.5);
        let rotated: Vector3<f64> = rotation_body_to_ned(&parts(q.quaternion()))
            .mul(&v.into())
            .into();
        assert!((rotated - q * v).norm() < 1e-15);
    }
}
