//! Three-degree-of-freedom point-mass glider on a spherical, non-rotating Titan (paper section
//! 10, eq. 13), used for motion planning and as a cheap plant in GNC tests.
//!
//! # State and coordinates
//!
//! Position is kept in *target-centred spherical coordinates*: radius `r` from Titan's centre and
//! a latitude/longitude pair (`lambda`, `Lambda`) on a sphere whose pole is rotated so that the
//! landing target sits at `lambda = Lambda = 0`, with `+lambda` toward the target frame's north and
//! `+Lambda` toward its east. The target NED frame of `titan_env::frame` and these coordinates map
//! exactly onto each other:
//!
//! ```text
//! p_ned = c + r u,   c = (0, 0, R),   u = (sin lambda, cos lambda sin Lambda, -cos lambda cos Lambda)
//! local north  n = du/dlambda                = (cos lambda, -sin lambda sin Lambda, sin lambda cos Lambda)
//! local east   e = du/dLambda / cos lambda   = (0, cos Lambda, sin Lambda)
//! local down   d = -u
//! ```
//!
//! so `p_ned.x` is exactly `r sin lambda` and the spherical altitude is `r - R`. Titan's real
//! latitude does not enter: on a non-rotating sphere every pole is as good as another. Titan's
//! rotation (Omega = 4.56e-6 rad/s, Coriolis ~2e-4 m/s^2 against g ~ 1.3 m/s^2) is neglected.
//!
//! The velocity state is the air-relative velocity in the local horizon frame (n, e, d) at the
//! vehicle: airspeed `V`, flight-path angle `gamma` (positive climbing) and heading `chi` (from local
//! north toward local east, so a positive heading rate is a right turn). Near the target the local
//! north differs from the target frame's north by O(distance / R) (1e-4 rad at 40 km).
//!
//! # Equations (replacing the garbled printed eq. 13)
//!
//! With the air velocity `v_a = V t`, `t = (cos g cos chi, cos g sin chi, -sin g)`, its normal in the
//! vertical plane `n_g = dt/dgamma` and the horizontal right normal `h = (-sin chi, cos chi, 0)`,
//! Newton's law for the ground velocity `v_g = v_a + w` gives `dv_a/dt = F/m - dw/dt`, and
//! projecting onto (t, n_g, h) in the local frame, which turns at the transport rate
//! `omega = (v_gE / r, -v_gN / r, -v_gE tan(lambda) / r)`:
//!
//! ```text
//! dV/dt             = -D/m - g' sin gamma                           - wdot . t
//! V dgamma/dt       =  L cos(phi)/m - g' cos gamma - V (omega . h)  - wdot . n_g
//! V cos(g) dchi/dt  =  L sin(phi)/m                + V (omega . n_g) - wdot . h
//! dr/dt = v_g,up,   dlambda/dt = v_gN / r,   dLambda/dt = v_gE / (r cos lambda)
//! ```
//!
//! with `L = rho V^2 S C_L / 2`, `D = rho V^2 S C_D / 2`, bank `phi` (positive: lift tilted to the
//! right, right turn) and the buoyancy-reduced gravity `g' = g (1 - rho V_b / m)`: buoyancy acts
//! along the local vertical, so it enters `dV/dt` as well as `dgamma/dt`. In still air the transport
//! terms reduce to the familiar `+ V cos(gamma) / r` in `dgamma/dt` and
//! `+ V cos(gamma) sin(chi) tan(lambda) / r` in `dchi/dt` (meridian convergence; Vinh 1981).
//! The wind rate `wdot` is the total derivative of the wind seen by the moving vehicle; the wind
//! itself only moves the position.

use nalgebra::Vector3;
use thiserror::Error;
use titan_env::EnvSample;
use titan_env::constants::{GM_M3_S2, MEAN_RADIUS_M};
use titan_env::fastmath::sin_cos;

/// A point-mass parameter or argument out of its physical range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PointMassError {
    /// A field of [`PointMassParams`] or a function argument is out of range; `field` names it.
    #[error("invalid point-mass value `{field}` = {value}: {reason}")]
    Invalid {
        /// Name of the offending field or argument, e.g. `mass_kg` or `density_kg_m3`.
        field: &'static str,
        /// The rejected value, in the field's SI unit.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
}

fn check_positive(field: &'static str, value: f64) -> Result<(), PointMassError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PointMassError::Invalid {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Aerodynamic and mass parameters of the point-mass glider.
///
/// The lift and drag coefficients are those of the whole system at its trimmed angle of attack
/// (they will come from the 6-DOF trim); the defaults are an *approximate trim of the paper
/// vehicle*: C_L = 0.5, C_D = 0.37 (glide ratio 1.35), reference area S = b c = 3.07 m x 1.02 m,
/// mass 201.4 kg (200 kg payload + 1.4 kg canopy, paper Table 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassParams {
    /// Total mass, kg (the inertia of the point; the enclosed canopy air is excluded together
    /// with its buoyancy, since it is neutrally buoyant).
    pub mass_kg: f64,
    /// Aerodynamic reference area, m^2.
    pub area_m2: f64,
    /// Trim lift coefficient, dimensionless, > 0.
    pub cl: f64,
    /// Trim drag coefficient, dimensionless, > 0.
    pub cd: f64,
    /// Displaced volume of the solid parts, m^3 (buoyancy = rho g V_b, along the local up).
    /// Default 0.125 m^3: the 0.5 m payload cube of Table 4.
    pub buoyancy_volume_m3: f64,
}

impl PointMassParams {
    /// The point mass matching a 6-DOF straight-glide trim `trim` of `model`: the solid mass,
    /// the canopy area, and C_L, C_D that reproduce the trim's airspeed and glide angle with
    /// buoyancy of the displaced volume `buoyancy_volume_m3` (m^3): the net weight
    /// (m - rho V_b) g balances the aerodynamic force q S C_R, split by the glide angle.
    pub fn from_trim(model: &crate::SixDof, trim: &crate::Trim, buoyancy_volume_m3: f64) -> Self {
        let v = trim.airspeed_m_s;
        let area = model.vehicle().area_m2();
        let q_s = 0.5 * trim.density_kg_m3 * v * v * area;
        let mass = model.vehicle().solid_mass_kg();
        let force = (mass - trim.density_kg_m3 * buoyancy_volume_m3) * trim.gravity_m_s2;
        Self {
            mass_kg: mass,
            area_m2: area,
            cl: force * trim.glide_angle_rad.cos() / q_s,
            cd: force * trim.glide_angle_rad.sin() / q_s,
            buoyancy_volume_m3,
        }
    }
}

impl Default for PointMassParams {
    fn default() -> Self {
        Self {
            mass_kg: 201.4,
            area_m2: 3.07 * 1.02,
            cl: 0.5,
            cd: 0.37,
            buoyancy_volume_m3: 0.125,
        }
    }
}

/// Steady straight glide at one density and gravity (curvature of Titan neglected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyGlide {
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Air-relative flight-path angle, rad (negative: descending).
    pub flight_path_angle_rad: f64,
    /// Air-relative sink rate, m/s (positive down).
    pub sink_rate_m_s: f64,
    /// Horizontal component of the airspeed, m/s.
    pub horizontal_speed_m_s: f64,
    /// Air-relative glide ratio (horizontal distance per height lost) = C_L / C_D.
    pub glide_ratio: f64,
}

/// Steady coordinated turn at constant bank (curvature of Titan neglected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyTurn {
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Air-relative flight-path angle, rad (negative: descending).
    pub flight_path_angle_rad: f64,
    /// Air-relative sink rate, m/s (positive down).
    pub sink_rate_m_s: f64,
    /// Heading rate, rad/s (positive: right turn, for positive bank).
    pub turn_rate_rad_s: f64,
    /// Radius of the air-relative horizontal circle, m (infinite for zero bank).
    pub turn_radius_m: f64,
}

impl PointMassParams {
    /// Parameters with validation: mass, area and both coefficients finite and > 0, buoyancy
    /// volume finite and >= 0. Units as in the fields.
    pub fn new(
        mass_kg: f64,
        area_m2: f64,
        cl: f64,
        cd: f64,
        buoyancy_volume_m3: f64,
    ) -> Result<Self, PointMassError> {
        let p = Self {
            mass_kg,
            area_m2,
            cl,
            cd,
            buoyancy_volume_m3,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field (see [`PointMassParams::new`]); the error names the first bad field.
    pub fn validate(&self) -> Result<(), PointMassError> {
        check_positive("mass_kg", self.mass_kg)?;
        check_positive("area_m2", self.area_m2)?;
        check_positive("cl", self.cl)?;
        check_positive("cd", self.cd)?;
        if !(self.buoyancy_volume_m3.is_finite() && self.buoyancy_volume_m3 >= 0.0) {
            return Err(PointMassError::Invalid {
                field: "buoyancy_volume_m3",
                value: self.buoyancy_volume_m3,
                reason: "must be finite and >= 0",
            });
        }
        Ok(())
    }

    /// Effective gravity g' = g (1 - rho V_b / m), m/s^2, at density `density_kg_m3` (kg/m^3)
    /// and gravity `gravity_m_s2` (m/s^2): weight minus buoyancy, per unit mass.
    #[inline]
    pub fn effective_gravity_m_s2(&self, density_kg_m3: f64, gravity_m_s2: f64) -> f64 {
        gravity_m_s2 * (1.0 - density_kg_m3 * self.buoyancy_volume_m3 / self.mass_kg)
    }

    /// Steady straight glide at density `density_kg_m3` (kg/m^3) and gravity `gravity_m_s2`
    /// (m/s^2): tan(-gamma) = C_D / C_L, V^2 = 2 m g' / (rho S sqrt(C_L^2 + C_D^2)).
    pub fn steady_glide(
        &self,
        density_kg_m3: f64,
        gravity_m_s2: f64,
    ) -> Result<SteadyGlide, PointMassError> {
        let t = self.steady_turn(density_kg_m3, gravity_m_s2, 0.0)?;
        Ok(SteadyGlide {
            airspeed_m_s: t.airspeed_m_s,
            flight_path_angle_rad: t.flight_path_angle_rad,
            sink_rate_m_s: t.sink_rate_m_s,
            horizontal_speed_m_s: t.airspeed_m_s * t.flight_path_angle_rad.cos(),
            glide_ratio: self.cl / self.cd,
        })
    }

    /// Steady turn at bank `bank_rad` (rad, |bank| < pi/2), density `density_kg_m3` (kg/m^3)
    /// and gravity `gravity_m_s2` (m/s^2). Along the velocity D = -m g' sin(gamma); in the vertical
    /// plane L cos(phi) = m g' cos(gamma), so tan(-gamma) = C_D / (C_L cos phi),
    /// V^2 = 2 m g' cos(gamma) / (rho S C_L cos phi) and dchi/dt = g' tan(phi) / V.
    pub fn steady_turn(
        &self,
        density_kg_m3: f64,
        gravity_m_s2: f64,
        bank_rad: f64,
    ) -> Result<SteadyTurn, PointMassError> {
        check_positive("density_kg_m3", density_kg_m3)?;
        check_positive("gravity_m_s2", gravity_m_s2)?;
        if !(bank_rad.is_finite() && bank_rad.abs() < 1.5) {
            return Err(PointMassError::Invalid {
                field: "bank_rad",
                value: bank_rad,
                reason: "must be finite with |bank| < 1.5 rad",
            });
        }
        let g_eff = self.effective_gravity_m_s2(density_kg_m3, gravity_m_s2);
        if g_eff <= 0.0 {
            return Err(PointMassError::Invalid {
                field: "buoyancy_volume_m3",
                value: self.buoyancy_volume_m3,
                reason: "buoyancy exceeds weight at this density",
            });
        }
        let cos_phi = bank_rad.cos();
        let gamma = -(self.cd / (self.cl * cos_phi)).atan();
        let v2 = 2.0 * self.mass_kg * g_eff * gamma.cos()
            / (density_kg_m3 * self.area_m2 * self.cl * cos_phi);
        let v = v2.sqrt();
        let turn_rate = g_eff * bank_rad.tan() / v;
        let radius = if turn_rate == 0.0 {
            f64::INFINITY
        } else {
            (v * gamma.cos() / turn_rate).abs()
        };
        Ok(SteadyTurn {
            airspeed_m_s: v,
            flight_path_angle_rad: gamma,
            sink_rate_m_s: -v * gamma.sin(),
            turn_rate_rad_s: turn_rate,
            turn_radius_m: radius,
        })
    }
}

/// Gravity of a spherical Titan at radius `radius_m` (m) from its centre: GM / r^2, m/s^2.
#[inline]
pub fn spherical_gravity_m_s2(radius_m: f64) -> f64 {
    GM_M3_S2 / (radius_m * radius_m)
}

/// The local horizon frame at a point, as unit vectors in the target NED frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    /// Local north (toward increasing latitude), unit vector in target NED.
    pub north: Vector3<f64>,
    /// Local east (toward increasing longitude), unit vector in target NED.
    pub east: Vector3<f64>,
    /// Local down (toward Titan's centre), unit vector in target NED.
    pub down: Vector3<f64>,
}

impl LocalFrame {
    /// Components (north, east, down) in the local frame of a vector given in target NED.
    #[inline]
    pub fn to_local(&self, v_ned: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.north.dot(v_ned),
            self.east.dot(v_ned),
            self.down.dot(v_ned),
        )
    }

    /// The target-NED vector whose local (north, east, down) components are `v_local`.
    #[inline]
    pub fn to_ned(&self, v_local: &Vector3<f64>) -> Vector3<f64> {
        self.north * v_local.x + self.east * v_local.y + self.down * v_local.z
    }
}

/// State of the point-mass glider (see the module docs for the coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassState {
    /// Airspeed V, m/s.
    pub airspeed_m_s: f64,
    /// Air-relative flight-path angle gamma, rad (positive climbing), in the local horizon frame.
    pub flight_path_angle_rad: f64,
    /// Air-relative heading chi, rad, from local north toward local east.
    pub heading_rad: f64,
    /// Distance from Titan's centre, m.
    pub radius_m: f64,
    /// Target-centred latitude lambda, rad (+ toward target-frame north; target at 0).
    pub latitude_rad: f64,
    /// Target-centred longitude Lambda, rad (+ toward target-frame east; target at 0).
    pub longitude_rad: f64,
}

/// Time derivative of a [`PointMassState`]: each field is the rate of the same-named state field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassDerivative {
    /// dV/dt, m/s^2.
    pub airspeed_rate_m_s2: f64,
    /// dgamma/dt, rad/s.
    pub flight_path_rate_rad_s: f64,
    /// dchi/dt, rad/s (positive: right turn).
    pub heading_rate_rad_s: f64,
    /// dr/dt, m/s (climb rate).
    pub radius_rate_m_s: f64,
    /// dlambda/dt, rad/s.
    pub latitude_rate_rad_s: f64,
    /// dLambda/dt, rad/s.
    pub longitude_rate_rad_s: f64,
}

impl PointMassState {
    /// State at target-NED position `position_ned_m` (m) with airspeed `airspeed_m_s` (m/s),
    /// flight-path angle `flight_path_angle_rad` and heading `heading_rad` (rad, local frame).
    /// Valid within a quarter of Titan's circumference of the target (|longitude| < pi/2).
    pub fn from_ned(
        position_ned_m: &Vector3<f64>,
        airspeed_m_s: f64,
        flight_path_angle_rad: f64,
        heading_rad: f64,
    ) -> Self {
        let rel = position_ned_m - Vector3::new(0.0, 0.0, MEAN_RADIUS_M);
        let r = rel.norm();
        let lat = (rel.x / r).clamp(-1.0, 1.0).asin();
        // cos(lat) sin(lon) = y / r and cos(lat) cos(lon) = -z_rel / r.
        let lon = rel.y.atan2(-rel.z);
        Self {
            airspeed_m_s,
            flight_path_angle_rad,
            heading_rad,
            radius_m: r,
            latitude_rad: lat,
            longitude_rad: lon,
        }
    }

    /// State at north `north_m`, east `east_m` (m, target NED components of the position) and
    /// spherical altitude `altitude_m` (m), with the given airspeed (m/s), flight-path angle and
    /// heading (rad). The inverse of [`PointMassState::position_ned`] in those coordinates.
    pub fn from_north_east_altitude(
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
        airspeed_m_s: f64,
        flight_path_angle_rad: f64,
        heading_rad: f64,
    ) -> Self {
        let r = MEAN_RADIUS_M + altitude_m;
        let lat = (north_m / r).clamp(-1.0, 1.0).asin();
        let lon = (east_m / (r * lat.cos())).clamp(-1.0, 1.0).asin();
        Self {
            airspeed_m_s,
            flight_path_angle_rad,
            heading_rad,
            radius_m: r,
            latitude_rad: lat,
            longitude_rad: lon,
        }
    }

    /// Spherical altitude above Titan's reference sphere, m.
    #[inline]
    pub fn altitude_m(&self) -> f64 {
        self.radius_m - MEAN_RADIUS_M
    }

    /// Unit radial vector u (from Titan's centre to the vehicle) in target NED.
    #[inline]
    fn radial_unit(&self) -> Vector3<f64> {
        let (sl, cl) = self.latitude_rad.sin_cos();
        let (so, co) = self.longitude_rad.sin_cos();
        Vector3::new(sl, cl * so, -cl * co)
    }

    /// Position in the target NED frame, m.
    #[inline]
    pub fn position_ned(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, MEAN_RADIUS_M) + self.radial_unit() * self.radius_m
    }

    /// The local horizon frame at the vehicle, as target-NED unit vectors.
    #[inline]
    pub fn local_frame(&self) -> LocalFrame {
        let (sl, cl) = self.latitude_rad.sin_cos();
        let (so, co) = self.longitude_rad.sin_cos();
        LocalFrame {
            north: Vector3::new(cl, -sl * so, sl * co),
            east: Vector3::new(0.0, co, so),
            down: Vector3::new(-sl, -cl * so, cl * co),
        }
    }

    /// Air-relative velocity in the local (north, east, down) frame, m/s.
    #[inline]
    pub fn air_velocity_local(&self) -> Vector3<f64> {
        let (sg, cg) = self.flight_path_angle_rad.sin_cos();
        let (sc, cc) = self.heading_rad.sin_cos();
        Vector3::new(cg * cc, cg * sc, -sg) * self.airspeed_m_s
    }

    /// Air-relative velocity in the target NED frame, m/s.
    #[inline]
    pub fn air_velocity_ned(&self) -> Vector3<f64> {
        self.local_frame().to_ned(&self.air_velocity_local())
    }

    /// The state advanced along `d` for `h_s` seconds (Euler update, the building block of RK4).
    #[inline]
    pub fn advanced(&self, d: &PointMassDerivative, h_s: f64) -> Self {
        Self {
            airspeed_m_s: self.airspeed_m_s + h_s * d.airspeed_rate_m_s2,
            flight_path_angle_rad: self.flight_path_angle_rad + h_s * d.flight_path_rate_rad_s,
            heading_rad: self.heading_rad + h_s * d.heading_rate_rad_s,
            radius_m: self.radius_m + h_s * d.radius_rate_m_s,
            latitude_rad: self.latitude_rad + h_s * d.latitude_rate_rad_s,
            longitude_rad: self.longitude_rad + h_s * d.longitude_rate_rad_s,
        }
    }
}

/// Time derivative of the point-mass state at bank `bank_rad` (rad, positive right) in the
/// environment `env` (density kg/m^3; gravity, wind and wind rate as target-NED vectors in SI
/// units). Gravity enters through its component along the local down. Pure and allocation-free.
pub fn derivative(
    params: &PointMassParams,
    state: &PointMassState,
    bank_rad: f64,
    env: &EnvSample,
) -> PointMassDerivative {
    sampled_derivative(params, state, bank_rad, |_, _| *env)
}

/// [`derivative`] in the environment `env(position_ned, air_velocity_ned)` sampled at the
/// state's own position (m) and air velocity (m/s), both target NED: each sine and cosine of
/// the state's angles is computed once for the sample and the derivative, by
/// [`titan_env::fastmath`] (within 2 ulp of libm), since the plant of a screening campaign
/// evaluates it four times per GNC period.
#[inline]
pub fn sampled_derivative<F>(
    params: &PointMassParams,
    state: &PointMassState,
    bank_rad: f64,
    env: F,
) -> PointMassDerivative
where
    F: FnOnce(&Vector3<f64>, &Vector3<f64>) -> EnvSample,
{
    let (sl, cl) = sin_cos(state.latitude_rad);
    let (so, co) = sin_cos(state.longitude_rad);
    let frame = LocalFrame {
        north: Vector3::new(cl, -sl * so, sl * co),
        east: Vector3::new(0.0, co, so),
        down: Vector3::new(-sl, -cl * so, cl * co),
    };
    let v = state.airspeed_m_s;
    let r = state.radius_m;
    let (sg, cg) = sin_cos(state.flight_path_angle_rad);
    let (sc, cc) = sin_cos(state.heading_rad);
    let t = Vector3::new(cg * cc, cg * sc, -sg);
    let n_g = Vector3::new(-sg * cc, -sg * sc, -cg);
    let h = Vector3::new(-sc, cc, 0.0);

    let position = Vector3::new(0.0, 0.0, MEAN_RADIUS_M) - frame.down * r;
    let env = env(&position, &frame.to_ned(&(t * v)));
    let wind = frame.to_local(&env.wind_ned_m_s);
    let wind_rate = frame.to_local(&env.wind_rate_ned_m_s2);
    let g = frame.down.dot(&env.gravity_ned_m_s2);
    let rho = env.density_kg_m3;
    let g_eff = params.effective_gravity_m_s2(rho, g);

    let v_g = t * v + wind;
    let tan_lat = sl / cl;
    let omega = Vector3::new(v_g.y / r, -v_g.x / r, -v_g.y * tan_lat / r);

    let q_s = 0.5 * rho * v * v * params.area_m2;
    let lift_acc = q_s * params.cl / params.mass_kg;
    let drag_acc = q_s * params.cd / params.mass_kg;
    let (sp, cp) = sin_cos(bank_rad);

    let v_dot = -drag_acc - g_eff * sg - wind_rate.dot(&t);
    let gamma_dot = (lift_acc * cp - g_eff * cg - v * omega.dot(&h) - wind_rate.dot(&n_g)) / v;
    let chi_dot = (lift_acc * sp + v * omega.dot(&n_g) - wind_rate.dot(&h)) / (v * cg);

    PointMassDerivative {
        airspeed_rate_m_s2: v_dot,
        flight_path_rate_rad_s: gamma_dot,
        heading_rate_rad_s: chi_dot,
        radius_rate_m_s: -v_g.z,
        latitude_rate_rad_s: v_g.x / r,
        longitude_rate_rad_s: v_g.y / (r * cl),
    }
}

/// One classical RK4 step of `dt_s` seconds from `state` at time `t_s` (s) with the bank held at
/// `bank_rad` (rad). `env(t, position_ned, velocity_ned)` returns the environment at a time (s),
/// target-NED position (m) and velocity (m/s); it is called four times per step with the
/// *air-relative* velocity, which equals the ground velocity's climb rate whenever the wind has no
/// vertical component (all it needs for an altitude-dependent wind rate). Allocation-free.
pub fn rk4_step<F>(
    params: &PointMassParams,
    state: &PointMassState,
    bank_rad: f64,
    t_s: f64,
    dt_s: f64,
    mut env: F,
) -> PointMassState
where
    F: FnMut(f64, &Vector3<f64>, &Vector3<f64>) -> EnvSample,
{
    crate::rk4::rk4_step(state, t_s, dt_s, |t: f64, s: &PointMassState| {
        let e = env(t, &s.position_ned(), &s.air_velocity_ned());
        derivative(params, s, bank_rad, &e)
    })
}

impl crate::rk4::Integrable for PointMassState {
    type Real = f64;
    type Derivative = PointMassDerivative;

    #[inline]
    fn advance(&self, d: &PointMassDerivative, h_s: f64) -> Self {
        self.advanced(d, h_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_fields_by_name() {
        let e = PointMassParams::new(201.4, 3.1, 0.5, -0.1, 0.0).unwrap_err();
        assert!(matches!(e, PointMassError::Invalid { field: "cd", .. }));
        let e = PointMassParams::new(f64::NAN, 3.1, 0.5, 0.3, 0.0).unwrap_err();
        assert!(matches!(
            e,
            PointMassError::Invalid {
                field: "mass_kg",
                ..
            }
        ));
        assert!(PointMassParams::default().validate().is_ok());
    }

    #[test]
    fn ned_and_spherical_coordinates_round_trip() {
        let p = Vector3::new(-30_000.0, 25_000.0, -40_000.0);
        let s = PointMassState::from_ned(&p, 20.0, -0.6, 1.0);
        assert!((s.position_ned() - p).norm() < 1e-6);
        assert!((s.altitude_m() - titan_env::frame::altitude_m(&p)).abs() < 1e-6);
        let s2 = PointMassState::from_north_east_altitude(
            s.position_ned().x,
            s.position_ned().y,
            s.altitude_m(),
            20.0,
            -0.6,
            1.0,
        );
        assert!((s2.position_ned() - p).norm() < 1e-6);
        let f = s.local_frame();
        assert!((f.down - titan_env::frame::local_down_ned(&p)).norm() < 1e-12);
        assert!((f.north.cross(&f.east) - f.down).norm() < 1e-12);
    }
}
