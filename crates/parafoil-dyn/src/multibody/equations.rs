//! The right-hand side of the multibody model (docs/physics.md section 27): Kane's form of the
//! two Newton-Euler systems with the joint force eliminated.
//!
//! Generalised speeds u = [v; w_p; w_c] (9-DOF) or [v; w_p; sigma] (8-DOF): v the ground
//! velocity of the payload centre P in payload axes, w_p the payload's rates (payload axes),
//! w_c the canopy's rates (canopy axes) and sigma the relative yaw rate about the payload z
//! axis. The canopy centroid K moves at v_K = R_cp (v + w_p x e_p) - w_c x e_c (canopy axes),
//! e_p = PQ (payload axes) and e_c = KQ (canopy axes) the arms to the confluence point Q. With
//! J_K = [R_cp, -R_cp S(e_p), S(e_c)] the Jacobian of K's inertial acceleration
//! A_K = J_K du/dt + c_K, the joint force drops out of
//!
//! ```text
//! (diag(m_p, I_p, I_K) + J_K^T M_K J_K) du/dt = [F_p - m_p w_p x v; Q_p; Q_c] + J_K^T (G_c - M_K c_K)
//! ```
//!
//! M_K = (m_c + m_e) 1 + M_a and I_K = I_c + I_e + J_a are the canopy's translational and
//! rotational mass about K; G_c is the canopy's force side of Kirchhoff's linear equation with
//! the apparent-mass velocity terms moved to it. The 8-DOF form projects this system on
//! w_c = R_cp (w_p + sigma z).

use nalgebra::{Matrix3, Quaternion, Vector3};
#[cfg(test)]
use nalgebra::{SMatrix, SVector};

use crate::aero::loads;
use crate::equations::{StageEnv, quaternion_rate, rotation_body_to_ned};
use crate::multibody::{JointKind, MultibodyConstants};
use crate::real::V3;
use crate::rk4::Integrable;

/// The integrated state of one stage: payload (position of P, NED, m; velocity, payload
/// axes, m/s; quaternion payload -> NED; rates, rad/s), canopy (quaternion canopy -> NED,
/// rates in canopy axes; 9-DOF) and relative yaw (rad) and its rate (rad/s; 8-DOF).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyKinematics {
    pub(crate) pos: Vector3<f64>,
    pub(crate) vel: Vector3<f64>,
    pub(crate) qp: Quaternion<f64>,
    pub(crate) wp: Vector3<f64>,
    pub(crate) qc: Quaternion<f64>,
    pub(crate) wc: Vector3<f64>,
    pub(crate) yaw: f64,
    pub(crate) yaw_rate: f64,
}

impl Integrable for MultibodyKinematics {
    type Real = f64;
    type Derivative = MultibodyKinematics;

    #[inline]
    fn advance(&self, d: &Self, h: f64) -> Self {
        Self {
            pos: self.pos + d.pos * h,
            vel: self.vel + d.vel * h,
            qp: self.qp + d.qp * h,
            wp: self.wp + d.wp * h,
            qc: self.qc + d.qc * h,
            wc: self.wc + d.wc * h,
            yaw: self.yaw + d.yaw * h,
            yaw_rate: self.yaw_rate + d.yaw_rate * h,
        }
    }

    #[inline]
    fn renormalize(self) -> Self {
        Self {
            qp: self.qp.normalize(),
            qc: self.qc.normalize(),
            ..self
        }
    }
}

/// Body-to-NED rotation of a possibly unnormalised quaternion.
#[inline]
pub(crate) fn rotation(q: &Quaternion<f64>) -> Matrix3<f64> {
    Matrix3::from_row_slice(&rotation_body_to_ned(&[q.i, q.j, q.k, q.w]).0)
}

/// The canopy quaternion of the 8-DOF model: the payload's turned by `yaw` (rad) about its z.
#[inline]
pub(crate) fn canopy_of_yaw(qp: &Quaternion<f64>, yaw: f64) -> Quaternion<f64> {
    let (s, c) = (0.5 * yaw).sin_cos();
    qp * Quaternion::new(c, 0.0, 0.0, s)
}

/// Rotation vector (rad, payload axes) of the canopy relative to the payload, from the two
/// quaternions (body -> NED; normalised here).
#[inline]
pub(crate) fn relative_rotation_vector(qp: &Quaternion<f64>, qc: &Quaternion<f64>) -> Vector3<f64> {
    let mut q = qp.normalize().conjugate() * qc.normalize();
    if q.w < 0.0 {
        q = -q;
    }
    let v = q.vector().into_owned();
    let n = v.norm();
    if n < 1e-12 {
        return v * 2.0;
    }
    v * (2.0 * n.atan2(q.w) / n)
}

/// S(a) with S(a) b = a x b.
#[inline]
pub(crate) fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The canopy's attitude quaternion and rates (canopy axes) of stage state `k`.
#[inline]
pub(crate) fn canopy_motion(
    c: &MultibodyConstants,
    k: &MultibodyKinematics,
) -> (Quaternion<f64>, Vector3<f64>) {
    match c.joint.kind {
        JointKind::NineDof => (k.qc, k.wc),
        JointKind::EightDof => {
            let (s, co) = k.yaw.sin_cos();
            // R_cp = Rz(yaw)^T: canopy components of a payload-axes vector.
            let w = k.wp + Vector3::new(0.0, 0.0, k.yaw_rate);
            let wc = Vector3::new(co * w.x + s * w.y, -s * w.x + co * w.y, w.z);
            (canopy_of_yaw(&k.qp, k.yaw), wc)
        }
    }
}

/// The canopy's mass data at one density (per step, as the 6-DOF stepper's mass matrix):
/// translational and rotational mass about K, their inverses and S(e_c) I_K^-1 S(e_c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CanopyMass {
    ma: Matrix3<f64>,
    m_k: Matrix3<f64>,
    i_k: Matrix3<f64>,
    mk_inv: Matrix3<f64>,
    ik_inv: Matrix3<f64>,
    s_ik_s: Matrix3<f64>,
}

impl CanopyMass {
    /// At density `rho` (kg/m^3); None if a matrix is singular (a bad density).
    pub(crate) fn at(c: &MultibodyConstants, rho: f64) -> Option<Self> {
        let ma = c.apparent_mass_unit * rho;
        let m_k = Matrix3::identity() * (c.canopy_mass + c.enclosed_air_volume * rho) + ma;
        let i_k = c.canopy_inertia + (c.enclosed_air_inertia_unit + c.apparent_inertia_unit) * rho;
        let ik_inv = i_k.try_inverse()?;
        let sc = skew(&Vector3::new(0.0, 0.0, c.ec_z));
        Some(Self {
            ma,
            m_k,
            i_k,
            mk_inv: m_k.try_inverse()?,
            ik_inv,
            s_ik_s: sc * ik_inv * sc,
        })
    }
}

/// The loads and mass data of one stage, in each body's axes (see the module docs).
pub(crate) struct StageTerms {
    rp: Matrix3<f64>,
    wc: Vector3<f64>,
    r_cp: Matrix3<f64>,
    m_k: Matrix3<f64>,
    i_k: Matrix3<f64>,
    f_p: Vector3<f64>,
    q_p: Vector3<f64>,
    q_c: Vector3<f64>,
    g_cv: Vector3<f64>,
}

/// The [`StageTerms`] of stage state `k` with deflections `[delta_a, delta_s]` in the
/// environment `env` (NED), with the extra loads of the model's `external` field.
#[inline]
pub(crate) fn stage_terms(
    c: &MultibodyConstants,
    mass: &CanopyMass,
    k: &MultibodyKinematics,
    deflection: &[f64; 2],
    env: &StageEnv<f64>,
) -> StageTerms {
    let (qc, wc) = canopy_motion(c, k);
    let rp = rotation(&k.qp);
    let rc = rotation(&qc);
    let r_cp = rc.transpose() * rp;
    let (v, wp) = (k.vel, k.wp);
    let ep = Vector3::new(0.0, 0.0, c.ep_z);
    let ec = Vector3::new(0.0, 0.0, c.ec_z);
    let v_k = r_cp * (v + wp.cross(&ep)) - wc.cross(&ec);

    let nalg = |x: &V3<f64>| Vector3::new(x.x, x.y, x.z);
    let (wind, wind_rate, g) = (nalg(&env.wind), nalg(&env.wind_rate), nalg(&env.gravity));
    let (wind_c, wind_p) = (rc.tr_mul(&wind), rp.tr_mul(&wind));
    let (wdot_c, wdot_p) = (rc.tr_mul(&wind_rate), rp.tr_mul(&wind_rate));
    let (g_c, g_p) = (rc.tr_mul(&g), rp.tr_mul(&g));
    let rho = env.density;
    let v_rk = v_k - wind_c;
    let v_rp = v - wind_p;
    let aero = loads(
        &c.vehicle,
        &v_rk.into(),
        &v_rp.into(),
        &wc.into(),
        deflection,
        rho,
    );

    // Canopy about K: translational mass M_K, rotational I_K, Kirchhoff's force side G_c.
    let (ma, m_k, i_k) = (mass.ma, mass.m_k, mass.i_k);
    let p_a = ma * v_rk;
    let a_w = wc.cross(&wind_c) - wdot_c;
    let f_c = nalg(&aero.canopy_force)
        + g_c * c.canopy_mass
        + wdot_c * (rho * c.enclosed_air_volume)
        + rc.tr_mul(&c.external.canopy_force_ned_n);
    let g_cv = f_c - wc.cross(&p_a) + ma * wc.cross(&v_k) - ma * a_w;
    // Munk moment v_rK x M_a v_rK about K; off, dropped whole, as eq. 7 and the rigid model
    // do (docs/physics.md sections 12 and 27).
    let munk = if c.munk {
        v_rk.cross(&p_a)
    } else {
        Vector3::zeros()
    };

    // Joint torque on the canopy (payload axes): -(K phi + C w_rel), the opposite on the payload.
    let (phi, w_rel) = match c.joint.kind {
        JointKind::NineDof => (relative_rotation_vector(&k.qp, &qc), r_cp.tr_mul(&wc) - wp),
        JointKind::EightDof => (
            Vector3::new(0.0, 0.0, k.yaw),
            Vector3::new(0.0, 0.0, k.yaw_rate),
        ),
    };
    let j = &c.joint;
    let tau_cp = -Vector3::new(
        j.bend_stiffness_n_m_rad * phi.x + j.bend_damping_n_m_s_rad * w_rel.x,
        j.bend_stiffness_n_m_rad * phi.y + j.bend_damping_n_m_s_rad * w_rel.y,
        j.yaw_stiffness_n_m_rad * phi.z + j.yaw_damping_n_m_s_rad * w_rel.z,
    );
    let q_c = nalg(&aero.canopy_moment) - wc.cross(&(i_k * wc)) - munk + r_cp * tau_cp;
    let f_p = nalg(&aero.payload_force)
        + g_p * c.payload_mass
        + (wdot_p - g_p) * (rho * c.payload_volume)
        + rp.tr_mul(&c.external.payload_force_ned_n);
    let q_p = -wp.cross(&(c.payload_inertia * wp)) - tau_cp;

    StageTerms {
        rp,
        wc,
        r_cp,
        m_k,
        i_k,
        f_p,
        q_p,
        q_c,
        g_cv,
    }
}

/// Time derivative of stage state `k` with deflections `[delta_a, delta_s]` in the
/// environment `env` (NED), with the extra loads of the model's `external` field.
pub(crate) fn derivative(
    c: &MultibodyConstants,
    mass: &CanopyMass,
    k: &MultibodyKinematics,
    deflection: &[f64; 2],
    env: &StageEnv<f64>,
) -> MultibodyKinematics {
    let StageTerms {
        rp,
        wc,
        r_cp,
        m_k,
        i_k,
        f_p,
        q_p,
        q_c,
        g_cv,
    } = stage_terms(c, mass, k, deflection, env);
    let (v, wp) = (k.vel, k.wp);
    let nan = Vector3::repeat(f64::NAN);
    let (dv, dwp, dwc, dsigma) = match c.joint.kind {
        JointKind::NineDof => match joint_force(c, mass, &r_cp, k, &wc, &f_p, &q_p, &q_c, &g_cv) {
            Some(x) => x,
            None => (nan, nan, nan, f64::NAN),
        },
        JointKind::EightDof => {
            let (m9, f9) = kane_system(c, &r_cp, k, &wc, &m_k, &i_k, &f_p, &q_p, &q_c, &g_cv);
            let (mut m7, mut f7) = project_on_relative_yaw(&m9, &f9, &r_cp, &wp, k.yaw_rate);
            if solve_spd(&mut m7, &mut f7) {
                let x = |i: usize| Vector3::new(f7[i], f7[i + 1], f7[i + 2]);
                (x(0), x(3), Vector3::zeros(), f7[6])
            } else {
                (nan, nan, nan, f64::NAN)
            }
        }
    };
    let qrate = |q: &Quaternion<f64>, w: &Vector3<f64>| {
        let [x, y, z, r] = quaternion_rate(&[q.i, q.j, q.k, q.w], &(*w).into());
        Quaternion::new(r, x, y, z)
    };
    let zero_q = Quaternion::new(0.0, 0.0, 0.0, 0.0);
    let nine = c.joint.kind == JointKind::NineDof;
    MultibodyKinematics {
        pos: rp * v,
        vel: dv,
        qp: qrate(&k.qp, &wp),
        wp: dwp,
        qc: if nine { qrate(&k.qc, &wc) } else { zero_q },
        wc: dwc,
        yaw: if nine { 0.0 } else { k.yaw_rate },
        yaw_rate: dsigma,
    }
}

/// dv/dt (m/s^2), dw_p/dt and dw_c/dt (rad/s^2), dsigma/dt (rad/s^2), each in its body's axes.
type Accelerations = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64);

/// The 9-DOF accelerations by constraint-force elimination: each body's Newton-Euler
/// equations give its accelerations in terms of the joint force Lambda (on the canopy, canopy
/// axes; the payload feels -R_pc Lambda), and equal accelerations of Q on both bodies give the
/// 3x3 system K Lambda = r with K = M_K^-1 + R_cp (1/m_p - S(e_p) I_p^-1 S(e_p)) R_pc minus
/// S(e_c) I_K^-1 S(e_c), symmetric positive definite (docs/physics.md section 27). Returns
/// (dv/dt, dw_p/dt, dw_c/dt, 0), or None if a mass matrix is singular.
#[allow(clippy::too_many_arguments)]
#[inline]
fn joint_force(
    c: &MultibodyConstants,
    mass: &CanopyMass,
    r_cp: &Matrix3<f64>,
    k: &MultibodyKinematics,
    wc: &Vector3<f64>,
    f_p: &Vector3<f64>,
    q_p: &Vector3<f64>,
    q_c: &Vector3<f64>,
    g_c: &Vector3<f64>,
) -> Option<Accelerations> {
    let (v, wp) = (k.vel, k.wp);
    let ep = Vector3::new(0.0, 0.0, c.ep_z);
    let ec = Vector3::new(0.0, 0.0, c.ec_z);
    let (mk_inv, ik_inv) = (&mass.mk_inv, &mass.ik_inv);
    let ip_inv = &c.payload_inertia_inv;
    let inv_mp = 1.0 / c.payload_mass;
    let k_mat = mk_inv + r_cp * c.payload_compliance * r_cp.transpose() - mass.s_ik_s;
    let rhs = r_cp * (f_p * inv_mp + (ip_inv * q_p).cross(&ep) + wp.cross(&wp.cross(&ep)))
        - (ik_inv * q_c).cross(&ec)
        - wc.cross(&wc.cross(&ec))
        - mk_inv * g_c;
    let lambda = k_mat.try_inverse()? * rhs;
    let on_payload = -r_cp.tr_mul(&lambda);
    let a_p = (f_p + on_payload) * inv_mp;
    Some((
        a_p - wp.cross(&v),
        ip_inv * (q_p + ep.cross(&on_payload)),
        ik_inv * (q_c + ec.cross(&lambda)),
        0.0,
    ))
}

/// Kane's 9-DOF system, M9 du/dt = f9 (lower triangle of M9 filled), for the 8-DOF projection
/// and as an independent check of [`joint_force`].
#[allow(clippy::too_many_arguments)]
fn kane_system(
    c: &MultibodyConstants,
    r_cp: &Matrix3<f64>,
    k: &MultibodyKinematics,
    wc: &Vector3<f64>,
    m_k: &Matrix3<f64>,
    i_k: &Matrix3<f64>,
    f_p: &Vector3<f64>,
    q_p: &Vector3<f64>,
    q_c: &Vector3<f64>,
    g_cv: &Vector3<f64>,
) -> ([[f64; 9]; 9], [f64; 9]) {
    let (v, wp, wc) = (k.vel, k.wp, *wc);
    let (r_cp, m_k, i_k) = (*r_cp, *m_k, *i_k);
    let ep = Vector3::new(0.0, 0.0, c.ep_z);
    let ec = Vector3::new(0.0, 0.0, c.ec_z);
    // A_K = J_K du/dt + c_K.
    let c_k = r_cp * (wp.cross(&v) + wp.cross(&wp.cross(&ep))) - wc.cross(&wc.cross(&ec));
    let jk = [r_cp, -r_cp * skew(&ep), skew(&ec)];
    let own = [Matrix3::identity() * c.payload_mass, c.payload_inertia, i_k];
    let g_k = g_cv - m_k * c_k;
    let rhs = [f_p - wp.cross(&v) * c.payload_mass, *q_p, *q_c];
    let mut m9 = [[0.0; 9]; 9];
    let mut f9 = [0.0; 9];
    for a in 0..3 {
        let mk_ja = m_k * jk[a];
        // The lower triangle only: the solver reads no more.
        for b in a..3 {
            let mut blk = jk[b].tr_mul(&mk_ja);
            if a == b {
                blk += own[a];
            }
            for i in 0..3 {
                for j in 0..3 {
                    m9[3 * b + i][3 * a + j] = blk[(i, j)];
                }
            }
        }
        let f = rhs[a] + jk[a].tr_mul(&g_k);
        f9[3 * a..3 * a + 3].copy_from_slice(f.as_slice());
    }

    (m9, f9)
}

/// The 9-DOF system `m9 du9/dt = f9` (lower triangle of `m9` filled) on the 8-DOF speeds
/// u7 = [v; w_p; sigma]: du9/dt = T du7/dt + c9 with the canopy rows
/// dw_c/dt = R_cp (dw_p/dt + dsigma/dt z + sigma w_p x z), so M7 = T^T M9 T and
/// f7 = T^T (f9 - M9 c9). Returns the lower triangle of M7 and f7.
#[allow(clippy::needless_range_loop)] // index arithmetic reads as the formulas
fn project_on_relative_yaw(
    m9: &[[f64; 9]; 9],
    f9: &[f64; 9],
    r_cp: &Matrix3<f64>,
    wp: &Vector3<f64>,
    sigma: f64,
) -> ([[f64; 7]; 7], [f64; 7]) {
    let m = |i: usize, j: usize| if i >= j { m9[i][j] } else { m9[j][i] };
    // Column j of T below the identity rows: t(r, j) for canopy row r (0-2).
    let t = |r: usize, j: usize| match j {
        3..=5 => r_cp[(r, j - 3)],
        6 => r_cp[(r, 2)],
        _ => 0.0,
    };
    let top = |i: usize, j: usize| {
        if i < 6 && j < 6 {
            (i == j) as u8 as f64
        } else {
            0.0
        }
    };
    // MT = M9 T (9 x 7).
    let mut mt = [[0.0; 7]; 9];
    for (i, row) in mt.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let mut s = if j < 6 { m(i, j) } else { 0.0 };
            for r in 0..3 {
                s += m(i, 6 + r) * t(r, j);
            }
            *x = s;
        }
    }
    let mut m7 = [[0.0; 7]; 7];
    for i in 0..7 {
        for j in 0..=i {
            let mut s = 0.0;
            for k in 0..6 {
                s += top(k, i) * mt[k][j];
            }
            for r in 0..3 {
                s += t(r, i) * mt[6 + r][j];
            }
            m7[i][j] = s;
        }
    }
    let ez = Vector3::new(0.0, 0.0, 1.0);
    let c9 = r_cp * wp.cross(&ez) * sigma;
    let mut g = *f9;
    for (i, gi) in g.iter_mut().enumerate() {
        for r in 0..3 {
            *gi -= m(i, 6 + r) * c9[r];
        }
    }
    let mut f7 = [0.0; 7];
    for (i, fi) in f7.iter_mut().enumerate() {
        let mut s = if i < 6 { g[i] } else { 0.0 };
        for r in 0..3 {
            s += t(r, i) * g[6 + r];
        }
        *fi = s;
    }
    (m7, f7)
}

/// Solves `a x = b` in place (x in `b`) for a symmetric positive definite `a` of which the
/// lower triangle is read, by Cholesky factorisation. False if `a` is not positive definite
/// (or not finite).
#[inline]
#[allow(clippy::needless_range_loop)] // index arithmetic reads as the formulas
fn solve_spd<const N: usize>(a: &mut [[f64; N]; N], b: &mut [f64; N]) -> bool {
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        let inv = 1.0 / d;
        for i in j + 1..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s * inv;
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::{JointParams, Multibody};
    use crate::{Controls, VehicleParams};
    use nalgebra::UnitQuaternion;

    #[test]
    fn constraint_force_elimination_matches_kanes_equations() {
        // Two independent reductions of the same Newton-Euler equations: the 3x3 joint-force
        // system of the 9-DOF path and Kane's 9x9 generalised mass matrix (kept for the 8-DOF
        // projection). A state far from trim, with wind, so every term is non-zero.
        let p = VehicleParams {
            munk_moment: true,
            ..VehicleParams::default()
        };
        let mb = Multibody::new(&p, JointParams::new(JointKind::NineDof)).unwrap();
        let qp = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        let s = crate::MultibodyState {
            position_ned_m: Vector3::new(3.0, -4.0, -2000.0),
            velocity_body_m_s: Vector3::new(9.0, 1.2, 4.0),
            attitude: qp,
            rates_body_rad_s: Vector3::new(0.2, -0.1, 0.3),
            canopy_attitude: qp * UnitQuaternion::from_euler_angles(-0.1, 0.2, 0.15),
            canopy_rates_rad_s: Vector3::new(-0.2, 0.3, 0.25),
            deflection: Controls::new(0.3, 0.2),
        };
        let env = titan_env::EnvSample {
            density_kg_m3: 3.1,
            gravity_ned_m_s2: Vector3::new(1e-3, 0.0, 1.35),
            wind_ned_m_s: Vector3::new(2.0, 7.0, 0.5),
            wind_rate_ned_m_s2: Vector3::new(0.02, -0.05, 0.01),
        };
        let (_, dv, dwp, dwc) = mb.accelerations(&s, &env);
        // Kane's system at the same stage, solved directly.
        let k = mb.kinematics(&s);
        let d = [s.deflection.delta_a, s.deflection.delta_s];
        let mass = CanopyMass::at(&mb.constants, env.density_kg_m3).unwrap();
        let t = stage_terms(&mb.constants, &mass, &k, &d, &StageEnv::from(&env));
        let (m9, f9) = kane_system(
            &mb.constants,
            &t.r_cp,
            &k,
            &t.wc,
            &t.m_k,
            &t.i_k,
            &t.f_p,
            &t.q_p,
            &t.q_c,
            &t.g_cv,
        );
        let (mut m, mut f) = (m9, f9);
        assert!(solve_spd(&mut m, &mut f));
        let got = [dv, dwp, dwc];
        for (b, g) in got.iter().enumerate() {
            for i in 0..3 {
                let want = f[3 * b + i];
                assert!(
                    (g[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
                    "{b}/{i}: {} vs {want}",
                    g[i]
                );
            }
        }
    }

    #[test]
    fn cholesky_solve_matches_lu() {
        // A random-looking SPD matrix B B^T + 9 I against nalgebra's LU.
        let b = SMatrix::<f64, 9, 9>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.4);
        let a = b * b.transpose() + SMatrix::<f64, 9, 9>::identity() * 9.0;
        let rhs = SVector::<f64, 9>::from_fn(|i, _| i as f64 - 3.5);
        let want = a.lu().solve(&rhs).unwrap();
        let mut arr = [[0.0; 9]; 9];
        for (i, row) in arr.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                // Only the lower triangle is read: poison the upper one.
                *x = if i >= j { a[(i, j)] } else { f64::NAN };
            }
        }
        let mut x = [0.0; 9];
        x.copy_from_slice(rhs.as_slice());
        assert!(solve_spd(&mut arr, &mut x));
        for i in 0..9 {
            assert!(
                (x[i] - want[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                x[i],
                want[i]
            );
        }
    }
}
