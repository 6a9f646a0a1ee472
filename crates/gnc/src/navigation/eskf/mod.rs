//! The error-state Kalman filter's state, propagation and measurement updates.

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector2, Vector3};
use titan_env::constants::{GM_M3_S2, MEAN_RADIUS_M};
use titan_env::frame;

use super::NavConfig;
use crate::angles::small_rotation;
use crate::error::GncError;
use crate::sensors::{ImuSample, NavHandover, SensorConfig};

mod measurements;

/// Size of the error state.
pub const STATE_DIM: usize = 22;
const P: usize = 0;
const V: usize = 3;
const TH: usize = 6;
const BA: usize = 9;
const BG: usize = 12;
const W: usize = 15;
const BT: usize = 17;
const KA: usize = 19;
const AB: usize = 20;
const WZ: usize = 21;
/// Ticks of integrated displacement kept for delayed TRN fixes (12.8 s at 10 Hz).
const HISTORY: usize = 128;
/// TRN fixes one update can take.
const MAX_QUEUED_FIXES: usize = 8;

type Cov = SMatrix<f64, STATE_DIM, STATE_DIM>;

/// The filter's estimate at one instant, with the uncertainty it claims.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSolution {
    /// Estimated position, m (target NED).
    pub position_ned_m: Vector3<f64>,
    /// Estimated ground velocity, m/s NED.
    pub velocity_ned_m_s: Vector3<f64>,
    /// Estimated attitude, body -> NED.
    pub attitude: UnitQuaternion<f64>,
    /// Covariance of the position error, m^2 (NED).
    pub position_cov_m2: Matrix3<f64>,
    /// Covariance of the velocity error, m^2/s^2 (NED).
    pub velocity_cov_m2_s2: Matrix3<f64>,
    /// 1-sigma of the attitude error about the NED axes, rad.
    pub attitude_sigma_rad: Vector3<f64>,
    /// Estimated horizontal wind (north, east), m/s.
    pub wind_ne_m_s: Vector2<f64>,
    /// Estimated vertical wind (turbulence), m/s down.
    pub wind_down_m_s: f64,
    /// Estimated accelerometer bias, m/s^2 body.
    pub accel_bias_m_s2: Vector3<f64>,
    /// Estimated gyro bias, rad/s body.
    pub gyro_bias_rad_s: Vector3<f64>,
    /// Estimated altimeter relative bias.
    pub altimeter_bias: f64,
}

/// The ESKF of one run (see the module docs of [`crate::navigation`]).
#[derive(Debug, Clone)]
pub struct NavFilter {
    config: NavConfig,
    sensors: SensorConfig,
    trim_dir: Vector3<f64>,
    /// The body axis across the trim air flow (trim direction x body z).
    lateral_dir: Vector3<f64>,
    /// The body axis normal to the trim air flow in the symmetry plane.
    normal_dir: Vector3<f64>,
    p: Vector3<f64>,
    v: Vector3<f64>,
    q: UnitQuaternion<f64>,
    ba: Vector3<f64>,
    bg: Vector3<f64>,
    w: Vector2<f64>,
    /// Vertical wind, m/s down: a first-order Gauss-Markov turbulence state.
    wz: f64,
    bt: Vector2<f64>,
    ka: f64,
    /// The vehicle's angle-of-attack offset from the nominal trim direction, rad.
    ab: f64,
    cov: Cov,
    initialized: bool,
    wind_initialized: bool,
    last_time_s: f64,
    next_update_s: f64,
    /// Since the last covariance propagation: time, velocity change by the specific force
    /// (m/s NED), and time flown without the IMU (s).
    acc_dt: f64,
    acc_dv_ned: Vector3<f64>,
    acc_blind_s: f64,
    /// Integrated nominal displacement (m NED) and its history (time s, north-east m).
    disp: Vector3<f64>,
    history: [(f64, Vector2<f64>); HISTORY],
    hist_next: usize,
    hist_len: usize,
    /// TRN fixes queued for the next update: (image time s, north-east m).
    pending_fixes: [(f64, Vector2<f64>); MAX_QUEUED_FIXES],
    pending_len: usize,
    fixes_used: u32,
    fixes_rejected: u32,
}

#[inline]
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Inverse-square Titan gravity at `p` (m NED), m/s^2 NED: the nominal model the flight
/// computer carries.
#[inline]
fn gravity(p: &Vector3<f64>) -> Vector3<f64> {
    let (h, down) = frame::altitude_and_down_ned(p);
    let r = MEAN_RADIUS_M + h;
    down * (GM_M3_S2 / (r * r))
}

/// The point at north `n`, east `e` (m) whose spherical altitude is `h` (m), NED.
fn position_at(n: f64, e: f64, h: f64) -> Vector3<f64> {
    let r = MEAN_RADIUS_M + h;
    let down = MEAN_RADIUS_M - (r * r - n * n - e * e).max(0.0).sqrt();
    Vector3::new(n, e, down)
}

impl NavFilter {
    /// A filter for the sensors the GNC assumes, `sensors`. Not initialised until
    /// [`NavFilter::start`].
    pub fn new(config: NavConfig, sensors: &SensorConfig) -> Result<Self, GncError> {
        config.validate()?;
        sensors.validate()?;
        let d = config.trim_air_direction_body;
        Ok(Self {
            config,
            sensors: sensors.clone(),
            trim_dir: Vector3::new(d[0], d[1], d[2]).normalize(),
            lateral_dir: Vector3::new(d[0], d[1], d[2])
                .cross(&Vector3::z())
                .normalize(),
            normal_dir: {
                let t = Vector3::new(d[0], d[1], d[2]).normalize();
                t.cross(&Vector3::z()).normalize().cross(&t)
            },
            p: Vector3::zeros(),
            v: Vector3::zeros(),
            q: UnitQuaternion::identity(),
            ba: Vector3::zeros(),
            bg: Vector3::zeros(),
            w: Vector2::zeros(),
            wz: 0.0,
            bt: Vector2::zeros(),
            ka: 0.0,
            ab: 0.0,
            cov: Cov::zeros(),
            initialized: false,
            wind_initialized: false,
            last_time_s: 0.0,
            next_update_s: 0.0,
            acc_dt: 0.0,
            acc_dv_ned: Vector3::zeros(),
            acc_blind_s: 0.0,
            disp: Vector3::zeros(),
            history: [(f64::NEG_INFINITY, Vector2::zeros()); HISTORY],
            hist_next: 0,
            hist_len: 0,
            pending_fixes: [(0.0, Vector2::zeros()); MAX_QUEUED_FIXES],
            pending_len: 0,
            fixes_used: 0,
            fixes_rejected: 0,
        })
    }

    /// Whether the filter has been initialised.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// Starts the filter at `time_s` (s) from the entry navigation's hand-over `h`, with the
    /// assumed hand-over, IMU, map and altimeter uncertainties.
    pub fn start(&mut self, time_s: f64, h: &NavHandover) {
        let s = &self.sensors;
        self.p = position_at(h.north_m, h.east_m, h.altitude_m);
        self.v = h.velocity_ned_m_s;
        self.q = h.attitude;
        let mut d = SVector::<f64, STATE_DIM>::zeros();
        let ho = &s.handover;
        d.fixed_rows_mut::<3>(P).copy_from(&Vector3::new(
            ho.position_sigma_m,
            ho.position_sigma_m,
            ho.altitude_sigma_m,
        ));
        d.fixed_rows_mut::<3>(V).fill(ho.velocity_sigma_m_s);
        d.fixed_rows_mut::<3>(TH).copy_from(&Vector3::new(
            ho.tilt_sigma_rad,
            ho.tilt_sigma_rad,
            ho.yaw_sigma_rad,
        ));
        d.fixed_rows_mut::<3>(BA)
            .fill(s.imu.accel_bias_m_s2.max(1e-9));
        d.fixed_rows_mut::<3>(BG)
            .fill(s.imu.gyro_bias_rad_s.max(1e-12));
        d.fixed_rows_mut::<2>(W)
            .fill(self.config.initial_wind_sigma_m_s);
        d.fixed_rows_mut::<2>(BT)
            .fill(s.nav_fix.registration_sigma_m.max(1e-3));
        d[KA] = s.altimeter.relative_bias_sigma.max(1e-6);
        d[AB] = self.config.angle_of_attack_offset_sigma_rad.max(1e-6);
        d[WZ] = self.config.vertical_wind_sigma_m_s.max(1e-6);
        self.cov = Cov::from_diagonal(&d.component_mul(&d));
        self.initialized = true;
        self.last_time_s = time_s;
        self.next_update_s = time_s + self.config.update_interval_s;
        self.push_history(time_s);
    }

    /// Strapdown integration to `time_s` (s) with the IMU's increments `imu`, or, without an
    /// accepted IMU sample, with the velocity `fallback_ned_m_s` (m/s NED; the attitude held).
    #[inline]
    pub fn propagate(
        &mut self,
        time_s: f64,
        imu: Option<&ImuSample>,
        fallback_ned_m_s: Vector3<f64>,
    ) {
        let dt = (time_s - self.last_time_s).max(0.0);
        self.last_time_s = time_s;
        if dt > 0.0 {
            let p0 = self.p;
            match imu {
                Some(s) if s.dt_s > 0.0 => {
                    let dth = s.delta_theta_body_rad - self.bg * s.dt_s;
                    let dv = s.delta_v_body_m_s - self.ba * s.dt_s;
                    let half = small_rotation(&(dth * 0.5));
                    let dv_ned = (self.q * half) * dv;
                    let v1 = self.v + dv_ned + gravity(&self.p) * dt;
                    self.p += (self.v + v1) * (0.5 * dt);
                    self.v = v1;
                    self.q *= half * half;
                    self.acc_dv_ned += dv_ned;
                }
                _ => {
                    self.p += fallback_ned_m_s * dt;
                    self.v = fallback_ned_m_s;
                    self.acc_blind_s += dt;
                }
            }
            self.disp += self.p - p0;
            self.acc_dt += dt;
        }
        self.push_history(time_s);
    }

    fn push_history(&mut self, t: f64) {
        self.history[self.hist_next] = (t, self.disp.xy());
        self.hist_next = (self.hist_next + 1) % HISTORY;
        self.hist_len = (self.hist_len + 1).min(HISTORY);
    }

    /// The integrated displacement (north, east, m) at time `t` (s): the newest entry at or
    /// before it (the oldest kept if `t` is older).
    fn displacement_at(&self, t: f64) -> Vector2<f64> {
        let mut out = self.history[(self.hist_next + HISTORY - self.hist_len) % HISTORY].1;
        for k in 1..=self.hist_len {
            let (tk, d) = self.history[(self.hist_next + HISTORY - k) % HISTORY];
            if tk <= t + 1e-9 {
                out = d;
                break;
            }
        }
        out
    }

    /// Queues a TRN fix `ne_m` (m north-east) of an image taken at `image_time_s` (s) for the
    /// next update.
    pub fn queue_fix(&mut self, image_time_s: f64, ne_m: Vector2<f64>) {
        if self.pending_len == MAX_QUEUED_FIXES {
            // More fixes than an update interval can hold: keep the newest.
            self.pending_fixes.rotate_left(1);
            self.pending_len -= 1;
        }
        self.pending_fixes[self.pending_len] = (image_time_s, ne_m);
        self.pending_len += 1;
    }

    /// Whether the update clock is due at the latest propagation time.
    #[inline]
    pub fn update_due(&self) -> bool {
        self.initialized && self.last_time_s + 1e-9 >= self.next_update_s
    }

    /// The covariance propagation over the time since the last one, then the queued TRN fix,
    /// the altimeter range `altimeter_m` (m) and the pitot airspeed `airspeed_m_s` (m/s) of
    /// this tick, each when given. `terrain_m` is the onboard map's elevation under the
    /// estimate (m above the reference sphere): what the range is measured from, and what the
    /// TRN camera's range, on which a fix's noise depends, is taken from with or without an
    /// altimeter lock. Returns whether a TRN fix was rejected by the gate.
    pub fn update(
        &mut self,
        altimeter_m: Option<f64>,
        terrain_m: f64,
        airspeed_m_s: Option<f64>,
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.update_avx2(altimeter_m, terrain_m, airspeed_m_s) };
        }
        self.update_inline(altimeter_m, terrain_m, airspeed_m_s)
    }

    /// [`NavFilter::update`] compiled for AVX2: the covariance loops in 256-bit registers.
    /// AVX2 without FMA, so every operation rounds as the baseline build's does (same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn update_avx2(
        &mut self,
        altimeter_m: Option<f64>,
        terrain_m: f64,
        airspeed_m_s: Option<f64>,
    ) -> bool {
        self.update_inline(altimeter_m, terrain_m, airspeed_m_s)
    }

    #[inline(always)]
    fn update_inline(
        &mut self,
        altimeter_m: Option<f64>,
        terrain_m: f64,
        airspeed_m_s: Option<f64>,
    ) -> bool {
        let interval = self.config.update_interval_s;
        self.next_update_s += interval;
        if self.next_update_s <= self.last_time_s {
            self.next_update_s = self.last_time_s + interval;
        }
        self.time_update();
        let mut rejected = false;
        for i in 0..self.pending_len {
            let (t_img, z) = self.pending_fixes[i];
            if self.correct_fix(t_img, z, terrain_m) {
                self.fixes_used += 1;
            } else {
                self.fixes_rejected += 1;
                rejected = true;
            }
        }
        self.pending_len = 0;
        if let Some(range) = altimeter_m {
            self.correct_altimeter(range, terrain_m);
        }
        if let Some(va) = airspeed_m_s {
            self.correct_air(va);
        }
        rejected
    }

    #[inline(always)]
    fn time_update(&mut self) {
        let dt = self.acc_dt;
        if dt <= 0.0 {
            return;
        }
        let c = self.q.to_rotation_matrix().into_inner();
        let a = skew(&(self.acc_dv_ned / dt));
        let ac = a * c;
        // Phi = I + G with G nonzero in rows p, v, th (0..9) and columns v, th, ba, bg
        // (3..15): second order in dt where it couples position to attitude and biases.
        let mut g = [[0.0; 12]; 9];
        let h2 = 0.5 * dt * dt;
        let mut put = |r0: usize, k0: usize, m: &Matrix3<f64>, f: f64| {
            for i in 0..3 {
                for j in 0..3 {
                    g[r0 + i][k0 + j] = m[(i, j)] * f;
                }
            }
        };
        put(0, 0, &Matrix3::identity(), dt);
        put(0, 3, &a, -h2);
        put(0, 6, &c, -h2);
        put(3, 3, &a, -dt);
        put(3, 6, &c, -dt);
        put(3, 9, &ac, h2);
        put(6, 9, &c, -dt);
        let p = self.cov.as_mut_slice();
        // G P (9 x N), from the old P; P is symmetric, so its row k is its column k, stored
        // contiguously.
        let mut gp = [[0.0; STATE_DIM]; 9];
        for (r, row) in gp.iter_mut().enumerate() {
            for (k, &grk) in g[r].iter().enumerate() {
                if grk != 0.0 {
                    let col = &p[(V + k) * STATE_DIM..(V + k + 1) * STATE_DIM];
                    for (x, &pc) in row.iter_mut().zip(col) {
                        *x += grk * pc;
                    }
                }
            }
        }
        // G P G^T (9 x 9).
        let mut gpg = [[0.0; 9]; 9];
        for (r1, out) in gpg.iter_mut().enumerate() {
            for (r2, x) in out.iter_mut().enumerate() {
                let mut sum = 0.0;
                for k in 0..12 {
                    sum += gp[r1][V + k] * g[r2][k];
                }
                *x = sum;
            }
        }
        // P + G P + P G^T + G P G^T.
        for (r, row) in gp.iter().enumerate() {
            for (cidx, &x) in row.iter().enumerate() {
                p[r + STATE_DIM * cidx] += x;
                p[cidx + STATE_DIM * r] += x;
            }
        }
        for (r1, out) in gpg.iter().enumerate() {
            for (r2, &x) in out.iter().enumerate() {
                p[r1 + STATE_DIM * r2] += x;
            }
        }
        let s = &self.sensors.imu;
        let n = &self.config;
        let blind = self.acc_blind_s;
        let qv = (s.velocity_random_walk_m_s_rt_s.powi(2) + n.velocity_walk_m_s_rt_s.powi(2)) * dt
            + blind * 1.0;
        let qt = (s.angle_random_walk_rad_rt_s.powi(2) + n.attitude_walk_rad_rt_s.powi(2)) * dt
            + blind * 2.5e-3;
        let qba = s.accel_bias_walk_m_s2_rt_s.powi(2) * dt;
        let qbg = s.gyro_bias_walk_rad_s_rt_s.powi(2) * dt;
        let qw = n.wind_walk_m_s_rt_s.powi(2) * dt;
        for i in 0..3 {
            self.cov[(V + i, V + i)] += qv;
            self.cov[(TH + i, TH + i)] += qt;
            self.cov[(BA + i, BA + i)] += qba;
            self.cov[(BG + i, BG + i)] += qbg;
        }
        for i in 0..2 {
            self.cov[(W + i, W + i)] += qw;
        }
        self.cov[(V + 2, V + 2)] += n.vertical_velocity_walk_m_s_rt_s.powi(2) * dt;
        // The vertical wind decays over the turbulence's correlation time L / V (the air
        // crossed per second): its row and column scale by phi, its variance refills to sigma^2.
        let air = self.v - self.air_wind();
        let tau = n.vertical_wind_length_m / air.norm().max(0.5);
        let phi = (-dt / tau).exp();
        self.wz *= phi;
        for k in 0..STATE_DIM {
            self.cov[(WZ, k)] *= phi;
            self.cov[(k, WZ)] *= phi;
        }
        self.cov[(WZ, WZ)] += n.vertical_wind_sigma_m_s.powi(2) * (1.0 - phi * phi);
        self.acc_dt = 0.0;
        self.acc_dv_ned = Vector3::zeros();
        self.acc_blind_s = 0.0;
    }

    /// `P h^T` for the sparse row `h` ((index, value) pairs).
    #[inline(always)]
    fn p_h(&self, h: &[(usize, f64)]) -> [f64; STATE_DIM] {
        let p = self.cov.as_slice();
        let mut ph = [0.0; STATE_DIM];
        for &(j, hj) in h {
            for (x, &pc) in ph.iter_mut().zip(&p[j * STATE_DIM..(j + 1) * STATE_DIM]) {
                *x += pc * hj;
            }
        }
        ph
    }

    /// The scalar update: innovation `r` of a measurement with the sparse Jacobian row `h`
    /// and noise variance `rn` (no gate).
    #[inline(always)]
    fn correct_scalar(&mut self, h: &[(usize, f64)], r: f64, rn: f64) {
        let ph = self.p_h(h);
        self.apply(h, &ph, r, rn);
    }

    /// The scalar update of [`NavFilter::correct_scalar`] with `P h^T` given.
    #[inline(always)]
    fn apply(&mut self, h: &[(usize, f64)], ph: &[f64; STATE_DIM], r: f64, rn: f64) {
        let s = h.iter().map(|&(j, hj)| hj * ph[j]).sum::<f64>() + rn;
        // A NaN variance fails this too.
        if s.is_nan() || s <= 0.0 {
            return;
        }
        let inv = 1.0 / s;
        let p = self.cov.as_mut_slice();
        for (j, &phj) in ph.iter().enumerate() {
            let f = phj * inv;
            for (x, &phi) in p[j * STATE_DIM..(j + 1) * STATE_DIM].iter_mut().zip(ph) {
                *x -= phi * f;
            }
        }
        let mut dx = SVector::<f64, STATE_DIM>::zeros();
        for (x, &phi) in dx.iter_mut().zip(ph) {
            *x = phi * inv * r;
        }
        self.inject(&dx);
    }

    /// A gated scalar update: rejected (false) when the squared normalised innovation of `r`
    /// exceeds the gate.
    #[inline(always)]
    fn correct(&mut self, h: &[(usize, f64)], r: f64, rn: f64) -> bool {
        let ph = self.p_h(h);
        let s = h.iter().map(|&(j, hj)| hj * ph[j]).sum::<f64>() + rn;
        // A NaN innovation fails the gate.
        if r.is_nan() || r * r > self.config.gate * s {
            return false;
        }
        self.apply(h, &ph, r, rn);
        true
    }

    #[inline(always)]
    fn inject(&mut self, dx: &SVector<f64, STATE_DIM>) {
        self.p += dx.fixed_rows::<3>(P);
        self.v += dx.fixed_rows::<3>(V);
        self.q = small_rotation(&dx.fixed_rows::<3>(TH).into_owned()) * self.q;
        self.ba += dx.fixed_rows::<3>(BA);
        self.bg += dx.fixed_rows::<3>(BG);
        self.w += dx.fixed_rows::<2>(W);
        self.wz += dx[WZ];
        self.bt += dx.fixed_rows::<2>(BT);
        self.ka += dx[KA];
        self.ab += dx[AB];
    }

    /// The estimated wind, m/s NED.
    #[inline]
    fn air_wind(&self) -> Vector3<f64> {
        Vector3::new(self.w.x, self.w.y, self.wz)
    }

    /// The estimated gyro bias, rad/s body.
    #[inline]
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.bg
    }

    /// The current estimate and its claimed uncertainty.
    pub fn solution(&self) -> NavSolution {
        let th = self.cov.fixed_view::<3, 3>(TH, TH);
        NavSolution {
            position_ned_m: self.p,
            velocity_ned_m_s: self.v,
            attitude: self.q,
            position_cov_m2: self.cov.fixed_view::<3, 3>(P, P).into_owned(),
            velocity_cov_m2_s2: self.cov.fixed_view::<3, 3>(V, V).into_owned(),
            attitude_sigma_rad: Vector3::new(th[(0, 0)], th[(1, 1)], th[(2, 2)]).map(f64::sqrt),
            wind_ne_m_s: self.w,
            wind_down_m_s: self.wz,
            accel_bias_m_s2: self.ba,
            gyro_bias_rad_s: self.bg,
            altimeter_bias: self.ka,
        }
    }

    /// Estimated position, m (target NED).
    #[inline]
    pub fn position_ned(&self) -> Vector3<f64> {
        self.p
    }

    /// Estimated ground velocity, m/s NED.
    #[inline]
    pub fn velocity_ned(&self) -> Vector3<f64> {
        self.v
    }

    /// Estimated attitude, body -> NED.
    #[inline]
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        self.q
    }

    /// The nominal trim air-flow direction in body axes (unit vector).
    #[inline]
    pub fn trim_air_direction_body(&self) -> Vector3<f64> {
        self.trim_dir
    }

    /// Estimated north position, m (target NED).
    #[inline]
    pub fn north_m(&self) -> f64 {
        self.p.x
    }

    /// Estimated east position, m (target NED).
    #[inline]
    pub fn east_m(&self) -> f64 {
        self.p.y
    }

    /// Estimated spherical altitude, m.
    #[inline]
    pub fn altitude_m(&self) -> f64 {
        frame::altitude_m(&self.p)
    }

    /// 1-sigma of the (north, east, down) position estimates, m (down: the altitude's, to
    /// within the curvature over the flight).
    pub fn sigma_m(&self) -> [f64; 3] {
        [
            self.cov[(P, P)].sqrt(),
            self.cov[(P + 1, P + 1)].sqrt(),
            self.cov[(P + 2, P + 2)].sqrt(),
        ]
    }

    /// Estimated relative bias of the radar altimeter.
    #[inline]
    pub fn altimeter_bias(&self) -> f64 {
        self.ka
    }

    /// TRN fixes accepted and rejected by the gate so far.
    pub fn fix_counts(&self) -> (u32, u32) {
        (self.fixes_used, self.fixes_rejected)
    }
}
