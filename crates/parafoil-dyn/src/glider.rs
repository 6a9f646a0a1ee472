//! The point-mass vehicle: the 3-DOF glider of [`crate::point_mass`] (paper eq. 13) flown as a
//! plant with the same controls as the 6-DOF model, for cheap screening campaigns
//! (docs/physics.md section 25).
//!
//! The controls reach the point mass through what a parafoil does with them:
//! - the deflections follow the command through the vehicle's own actuator (lag, rate limit,
//!   saturation: [`crate::ActuatorParams`]);
//! - the bank angle follows the steady bank of the actual asymmetric deflection through a
//!   first-order lag. The steady bank phi(delta_a) is the coordinated-turn bank of the 6-DOF
//!   steady turn at that deflection, tan(phi) = V r / g' (turn rate r, airspeed V, effective
//!   gravity g'); the lag is the 6-DOF's turn-rate step response less the actuator's;
//! - lift and drag coefficients follow the symmetric deflection, from 6-DOF straight trims
//!   ([`PointMassParams::from_trim`]).
//!
//! Everything is derived from one vehicle's 6-DOF model at one density, so a dispersed
//! vehicle gets its own point mass. Units SI, angles in radians; positions in the target NED
//! frame.

use nalgebra::{UnitQuaternion, Vector3};
use titan_env::{EnvSample, UniformEnv};

use crate::point_mass::{PointMassParams, PointMassState, sampled_derivative};
use crate::rk4::{Rk4Midpoint, Stage};
use crate::{ActuatorParams, Controls, DynError, SixDof, SixDofState, Trim, trim};

/// Symmetric deflections of the coefficient table, fractions of full deflection: few, since
/// every run trims its own vehicle at each (the coefficients are close to linear in delta_s).
const BRAKE_GRID: [f64; 3] = [0.0, 0.5, 1.0];
/// Asymmetric deflections of the bank table, fractions of full deflection (0 is implied).
const TURN_GRID: [f64; 3] = [0.2, 0.5, 1.0];
/// Asymmetric deflection of the step response that sets the bank lag.
const STEP_DELTA_A: f64 = 0.2;

/// The point-mass plant of one vehicle (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PointMassVehicle {
    /// Mass, area and buoyancy of the vehicle with its straight-glide coefficients at zero
    /// symmetric deflection.
    pub params: PointMassParams,
    /// The actuator of the vehicle (the same as the 6-DOF's).
    pub actuator: ActuatorParams,
    /// (delta_s, C_L, C_D, canopy angle of attack in rad, body pitch above the air path in
    /// rad) from straight 6-DOF trims, delta_s ascending.
    pub brake_table: Vec<[f64; 5]>,
    /// (delta_a, steady bank in rad) for delta_a >= 0, ascending from (0, 0); the bank is odd
    /// in delta_a (the vehicle is mirror-symmetric).
    pub bank_table: Vec<[f64; 2]>,
    /// Time constant of the bank's lag behind its steady value, s.
    pub bank_time_constant_s: f64,
}

/// The state of the point-mass plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassVehicleState {
    /// Speed, direction and position of the point ([`PointMassState`]).
    pub glide: PointMassState,
    /// Bank angle, rad (positive: right wing down, turning right).
    pub bank_rad: f64,
    /// Actual deflections.
    pub deflection: Controls,
}

/// Linear interpolation in column `col` of `table` at `x` (column 0 ascending), clamped.
fn interpolate<const N: usize>(table: &[[f64; N]], x: f64, col: usize) -> f64 {
    let last = table.len() - 1;
    if x <= table[0][0] {
        return table[0][col];
    }
    for w in table.windows(2) {
        if x <= w[1][0] {
            let f = (x - w[0][0]) / (w[1][0] - w[0][0]);
            return w[0][col] + f * (w[1][col] - w[0][col]);
        }
    }
    table[last][col]
}

impl PointMassVehicle {
    /// The point mass of `model` at density `density_kg_m3` (kg/m^3) and gravity
    /// `gravity_m_s2` (m/s^2), with buoyancy of the displaced volume `buoyancy_volume_m3`
    /// (m^3). Deflections that do not trim (a spiral at large delta_a) end the tables.
    ///
    /// # Errors
    /// The 6-DOF trim's error when even the straight glide does not trim.
    pub fn from_six_dof(
        model: &SixDof,
        density_kg_m3: f64,
        gravity_m_s2: f64,
        buoyancy_volume_m3: f64,
    ) -> Result<Self, DynError> {
        let straight = trim(model, density_kg_m3, gravity_m_s2, &Controls::NEUTRAL)?;
        Ok(Self::from_straight_trim(
            model,
            &straight,
            buoyancy_volume_m3,
        ))
    }

    /// [`PointMassVehicle::from_six_dof`] from the straight trim `straight` of `model` already
    /// found (at the density and gravity it was trimmed at).
    pub fn from_straight_trim(model: &SixDof, straight: &Trim, buoyancy_volume_m3: f64) -> Self {
        let (density_kg_m3, gravity_m_s2) = (straight.density_kg_m3, straight.gravity_m_s2);
        let actuator = model.vehicle().params().actuator;
        let max = actuator.max_deflection;
        let params = PointMassParams::from_trim(model, straight, buoyancy_volume_m3);
        let above = |t: &Trim| t.pitch_rad + t.glide_angle_rad;
        let mut brake_table = vec![[
            0.0,
            params.cl,
            params.cd,
            straight.alpha_rad,
            above(straight),
        ]];
        for &ds in &BRAKE_GRID[1..] {
            let Ok(t) = trim(
                model,
                density_kg_m3,
                gravity_m_s2,
                &Controls::new(0.0, ds * max),
            ) else {
                break;
            };
            let p = PointMassParams::from_trim(model, &t, buoyancy_volume_m3);
            brake_table.push([ds * max, p.cl, p.cd, t.alpha_rad, above(&t)]);
        }
        let g_eff = params.effective_gravity_m_s2(density_kg_m3, gravity_m_s2);
        let mut bank_table = vec![[0.0, 0.0]];
        let mut step_turn_rate = f64::NAN;
        for &da in &TURN_GRID {
            let Ok(t) = trim(
                model,
                density_kg_m3,
                gravity_m_s2,
                &Controls::new(da * max, 0.0),
            ) else {
                break;
            };
            if da == STEP_DELTA_A {
                step_turn_rate = t.turn_rate_rad_s;
            }
            let bank = (t.airspeed_m_s * t.turn_rate_rad_s / g_eff).atan();
            bank_table.push([da * max, bank]);
        }
        let response = turn_response_time_s(
            model,
            &straight.state,
            density_kg_m3,
            gravity_m_s2,
            STEP_DELTA_A * max,
            step_turn_rate,
        );
        Self {
            params,
            actuator,
            brake_table,
            bank_table,
            // The point mass has the actuator's lag already; a floor keeps the lag defined
            // when the 6-DOF responds faster than its winches.
            bank_time_constant_s: (response - actuator.time_constant_s).max(0.1),
        }
    }

    /// This point mass rescaled to the straight trim `straight` of `model` (a dispersed copy
    /// of the vehicle it was built from): mass, area and straight-glide coefficients from the
    /// trim, the brake table's coefficients scaled by the same ratios, the bank table and lag
    /// kept. A campaign builds the tables once for the nominal vehicle ([`Self::from_six_dof`],
    /// five 6-DOF trims) and each run trims only its straight glide.
    pub fn rescaled(&self, model: &SixDof, straight: &Trim, buoyancy_volume_m3: f64) -> Self {
        let params = PointMassParams::from_trim(model, straight, buoyancy_volume_m3);
        let (cl_ratio, cd_ratio) = (
            params.cl / self.brake_table[0][1],
            params.cd / self.brake_table[0][2],
        );
        let alpha_shift = straight.alpha_rad - self.brake_table[0][3];
        let above_shift = straight.pitch_rad + straight.glide_angle_rad - self.brake_table[0][4];
        Self {
            params,
            actuator: model.vehicle().params().actuator,
            brake_table: self
                .brake_table
                .iter()
                .map(|&[ds, cl, cd, alpha, above]| {
                    [
                        ds,
                        cl * cl_ratio,
                        cd * cd_ratio,
                        alpha + alpha_shift,
                        above + above_shift,
                    ]
                })
                .collect(),
            bank_table: self.bank_table.clone(),
            bank_time_constant_s: self.bank_time_constant_s,
        }
    }

    /// Steady bank at asymmetric deflection `delta_a` (fraction), rad.
    pub fn steady_bank_rad(&self, delta_a: f64) -> f64 {
        interpolate(&self.bank_table, delta_a.abs(), 1).copysign(delta_a)
    }

    /// The parameters at symmetric deflection `delta_s` (fraction) and the trim angle of
    /// attack there, rad.
    pub fn params_at(&self, delta_s: f64) -> (PointMassParams, f64) {
        let t = &self.brake_table;
        let p = PointMassParams {
            cl: interpolate(t, delta_s, 1),
            cd: interpolate(t, delta_s, 2),
            ..self.params
        };
        (p, interpolate(t, delta_s, 3))
    }

    /// One step of `dt_s` (s) from `state` at time `t_s` (s) with `command` held. The
    /// deflection moves by the actuator over the step and the coefficients and steady bank
    /// are taken at its mean; the bank's lag is integrated exactly within the RK4 stages.
    /// `env(t, position_ned, velocity_ned)` gives the environment at a stage.
    pub fn step<F>(
        &self,
        state: &PointMassVehicleState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        mut env: F,
    ) -> PointMassVehicleState
    where
        F: FnMut(f64, &Vector3<f64>, &Vector3<f64>) -> EnvSample,
    {
        let next = self.actuator.advance(&state.deflection, command, dt_s);
        let mean = state.deflection.lerp(&next, 0.5);
        let (params, _) = self.params_at(mean.delta_s);
        let target = self.steady_bank_rad(mean.delta_a);
        let tau = self.bank_time_constant_s;
        let bank0 = state.bank_rad;
        // The stages sit at 0, dt/2 and dt: one exponential for each of the two later ones.
        let decay = [
            titan_env::fastmath::exp(-0.5 * dt_s / tau),
            titan_env::fastmath::exp(-dt_s / tau),
        ];
        let bank_at = |stage: Stage| match stage.index {
            1 => bank0,
            2 | 3 => target + (bank0 - target) * decay[0],
            _ => target + (bank0 - target) * decay[1],
        };
        let mut at = |stage: Stage, s: &PointMassState| {
            let t = t_s + stage.offset_s;
            sampled_derivative(&params, s, bank_at(stage), |p, v| env(t, p, v))
        };
        let glide = Rk4Midpoint::begin(&state.glide, dt_s, &mut at).finish(&mut at);
        PointMassVehicleState {
            glide,
            bank_rad: bank_at(Stage {
                index: 4,
                offset_s: dt_s,
            }),
            deflection: next,
        }
    }

    /// The aerodynamic force on the point mass in environment `env`, N (NED), with the
    /// dynamic pressure (Pa) and the trim angle of attack (rad) it flies at.
    pub fn aero_force_ned(
        &self,
        state: &PointMassVehicleState,
        env: &EnvSample,
    ) -> (Vector3<f64>, f64, f64) {
        let (params, alpha) = self.params_at(state.deflection.delta_s);
        let g = &state.glide;
        let v = g.airspeed_m_s;
        let q = 0.5 * env.density_kg_m3 * v * v;
        let (sg, cg) = g.flight_path_angle_rad.sin_cos();
        let (sc, cc) = g.heading_rad.sin_cos();
        let (sp, cp) = state.bank_rad.sin_cos();
        // Along the air path t, its upward normal n_g and the right horizontal h, as in
        // point_mass::derivative.
        let t = Vector3::new(cg * cc, cg * sc, -sg);
        let n_g = Vector3::new(-sg * cc, -sg * sc, -cg);
        let h = Vector3::new(-sc, cc, 0.0);
        let qs = q * params.area_m2;
        let local = -t * (qs * params.cd) + (n_g * cp + h * sp) * (qs * params.cl);
        (g.local_frame().to_ned(&local), q, alpha)
    }

    /// The 6-DOF state this point mass stands for, for recorders: at its position, flying
    /// with the wind `wind_ned_m_s` (m/s, NED), its attitude the heading, the air path's pitch
    /// plus the straight trim's body pitch above its path at this symmetric deflection, and
    /// the bank; body rates zero.
    pub fn six_dof_state(
        &self,
        state: &PointMassVehicleState,
        wind_ned_m_s: &Vector3<f64>,
    ) -> SixDofState {
        let pitch_above_path = interpolate(&self.brake_table, state.deflection.delta_s, 4);
        let g = &state.glide;
        let frame = g.local_frame();
        let attitude_local = UnitQuaternion::from_euler_angles(
            state.bank_rad,
            g.flight_path_angle_rad + pitch_above_path,
            g.heading_rad,
        );
        // The local horizon frame differs from the target's by the small angle of the
        // distance travelled over Titan's radius.
        let local_to_ned =
            UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
                nalgebra::Matrix3::from_columns(&[frame.north, frame.east, frame.down]),
            ));
        let attitude = local_to_ned * attitude_local;
        let v_ned = g.air_velocity_ned() + wind_ned_m_s;
        SixDofState {
            position_ned_m: g.position_ned(),
            velocity_body_m_s: attitude.inverse() * v_ned,
            attitude,
            rates_body_rad_s: Vector3::zeros(),
            deflection: state.deflection,
        }
    }
}

/// Time for the 6-DOF turn rate to reach 63% of its steady value `steady_rate_rad_s` after a
/// step of the asymmetric command to `delta_a`, from the straight trim `start`, in still air
/// at density `rho` (kg/m^3) and gravity `g` (m/s^2), s. 2 s when the response cannot be
/// measured (no steady turn at that deflection).
fn turn_response_time_s(
    model: &SixDof,
    start: &SixDofState,
    rho: f64,
    g: f64,
    delta_a: f64,
    steady_rate_rad_s: f64,
) -> f64 {
    const FALLBACK_S: f64 = 2.0;
    const STEP_S: f64 = 0.05;
    if !steady_rate_rad_s.is_finite() || steady_rate_rad_s == 0.0 {
        return FALLBACK_S;
    }
    let env = UniformEnv::new(rho, g, Vector3::zeros());
    let command = Controls::new(delta_a, 0.0);
    let heading = |s: &SixDofState| {
        let v = s.velocity_ned_m_s();
        v.y.atan2(v.x)
    };
    let mut s = *start;
    let mut t = 0.0;
    while t < 30.0 {
        let next = model.step(&s, &command, t, STEP_S, &env);
        let mut d = heading(&next) - heading(&s);
        d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let rate = d / STEP_S;
        if !rate.is_finite() {
            break;
        }
        if rate / steady_rate_rad_s >= 1.0 - (-1.0f64).exp() {
            // The rate is the mean over the step: its time is the step's middle.
            return t + 0.5 * STEP_S;
        }
        s = next;
        t += STEP_S;
    }
    FALLBACK_S
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VehicleParams;

    fn paper_vehicle() -> (SixDof, PointMassVehicle) {
        let model = SixDof::new(&VehicleParams::default()).unwrap();
        let pm = PointMassVehicle::from_six_dof(&model, 3.5, 1.35, 0.125).unwrap();
        (model, pm)
    }

    /// The point mass's steady turn reproduces the 6-DOF turn it was built from: the turn
    /// rate of `PointMassParams::steady_turn` at the tabulated bank equals the 6-DOF trim's
    /// within the airspeed change in the turn (a few per cent).
    #[test]
    fn steady_turn_matches_the_six_dof_trim() {
        let (model, pm) = paper_vehicle();
        for da in [0.2, 0.5] {
            let t6 = trim(&model, 3.5, 1.35, &Controls::new(da, 0.0)).unwrap();
            let turn = pm
                .params
                .steady_turn(3.5, 1.35, pm.steady_bank_rad(da))
                .unwrap();
            let rel = turn.turn_rate_rad_s / t6.turn_rate_rad_s - 1.0;
            assert!(rel.abs() < 0.05, "delta_a {da}: {rel:+.3}");
            assert!((pm.steady_bank_rad(-da) + pm.steady_bank_rad(da)).abs() < 1e-15);
        }
        // The 6-DOF's heading answers delta_a through its slow spiral mode, 5-15 s
        // (docs/physics.md section 23).
        assert!(pm.bank_time_constant_s > 2.0 && pm.bank_time_constant_s < 15.0);
        // Table 2's lift grows with delta_s (C_L,delta_s = 0.15): so does the point mass's,
        // by that coefficient to within the trim's change of angle of attack.
        let (p0, _) = pm.params_at(0.0);
        let (p1, _) = pm.params_at(1.0);
        let d_cl = p1.cl - p0.cl;
        assert!(d_cl > 0.05 && d_cl < 0.3, "{d_cl}");
    }

    /// A held command settles on the steady bank, at the lag's rate (exact exponential).
    #[test]
    fn bank_settles_on_its_steady_value() {
        let (_, pm) = paper_vehicle();
        let env = UniformEnv::new(3.5, 1.35, Vector3::zeros()).0;
        let glide = PointMassState::from_north_east_altitude(0.0, 0.0, 5000.0, 20.0, -0.6, 0.0);
        let mut s = PointMassVehicleState {
            glide,
            bank_rad: 0.0,
            deflection: Controls::NEUTRAL,
        };
        let cmd = Controls::new(0.3, 0.0);
        // 200 s: some 25 time constants of the lag.
        for i in 0..2000 {
            s = pm.step(&s, &cmd, i as f64 * 0.1, 0.1, |_, _, _| env);
        }
        assert!((s.bank_rad - pm.steady_bank_rad(0.3)).abs() < 1e-6);
        assert!(s.glide.airspeed_m_s.is_finite() && s.glide.altitude_m() < 5000.0);
    }
}
