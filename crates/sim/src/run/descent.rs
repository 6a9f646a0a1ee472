//! Unguided descent under a parachute: a drag-area point mass carried by the wind.
//!
//! Used for the Huygens-like baseline (the same deployment flown to the ground under a
//! parachute, no guidance) and for drogue stages.

use nalgebra::Vector3;
use parafoil_dyn::drogue::{DrogueParams, DrogueState, rk4_step};
use serde::Serialize;
use titan_env::{EnvSampler, Environment, WindPerturbation, frame};

/// Integration step of the parachute point mass, s. Its velocity relaxes to terminal in
/// v_t / g ~ 3-40 s, so 0.2 s resolves it with RK4 (checked in the tests: halving it moves the
/// landing point by well under a metre).
pub const PARACHUTE_STEP_S: f64 = 0.2;

/// Where an unguided parachute descent ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParachuteLanding {
    /// Landing point, m north of the target.
    pub north_m: f64,
    /// Landing point, m east of the target.
    pub east_m: f64,
    /// Distance from the target, m.
    pub miss_m: f64,
    /// Descent time, s.
    pub flight_time_s: f64,
    /// Vertical speed at touchdown, m/s (down).
    pub touchdown_vertical_m_s: f64,
}

/// The air a parachute falls through: the environment, one run's wind perturbation, and the
/// turbulence stream that advances it.
pub struct Air<'a, R: ?Sized> {
    /// Atmosphere, gravity and mean wind.
    pub env: &'a Environment,
    /// The run's wind perturbation.
    pub perturbation: &'a mut WindPerturbation,
    /// The run's turbulence stream.
    pub turbulence_rng: &'a mut R,
}

/// Flies a parachute (`params`) from `start` at time `t0_s` (s) down to `until_alt_m` (m)
/// through `air`. Returns the final state and time; `None` if it did not get there within
/// `max_time_s` (s).
pub fn descend<R: rand::Rng + ?Sized>(
    air: &mut Air<'_, R>,
    params: &DrogueParams,
    start: DrogueState,
    t0_s: f64,
    until_alt_m: f64,
    max_time_s: f64,
) -> Option<(DrogueState, f64)> {
    let env = air.env;
    let h = PARACHUTE_STEP_S;
    let mut s = start;
    let mut t = t0_s;
    let mut alt = frame::altitude_m(&s.position_ned_m);
    while t - t0_s < max_time_s {
        let wind = env
            .sampler(Some(air.perturbation))
            .sample(t, &s.position_ned_m, &s.velocity_ned_m_s)
            .wind_ned_m_s;
        let airspeed = (s.velocity_ned_m_s - wind).norm();
        air.perturbation
            .advance(t + h, airspeed, alt, air.turbulence_rng);
        let sampler = env.sampler(Some(air.perturbation));
        let next = rk4_step(params, &s, t, h, |tt, p, v| sampler.sample(tt, p, v));
        let next_alt = frame::altitude_m(&next.position_ned_m);
        if !next_alt.is_finite() {
            return None;
        }
        if next_alt <= until_alt_m {
            let f = (alt - until_alt_m) / (alt - next_alt);
            let p = s.position_ned_m.lerp(&next.position_ned_m, f);
            let v = s.velocity_ned_m_s.lerp(&next.velocity_ned_m_s, f);
            return Some((
                DrogueState {
                    position_ned_m: p,
                    velocity_ned_m_s: v,
                },
                t + f * h,
            ));
        }
        s = next;
        alt = next_alt;
        t += h;
    }
    None
}

/// The landing of a parachute descent that starts at `start` (time 0).
pub fn parachute_landing<R: rand::Rng + ?Sized>(
    env: &Environment,
    perturbation: &mut WindPerturbation,
    turbulence_rng: &mut R,
    params: &DrogueParams,
    start: DrogueState,
    max_time_s: f64,
) -> Option<ParachuteLanding> {
    let mut air = Air {
        env,
        perturbation,
        turbulence_rng,
    };
    let (end, t) = descend(&mut air, params, start, 0.0, 0.0, max_time_s)?;
    let p = end.position_ned_m;
    Some(ParachuteLanding {
        north_m: p.x,
        east_m: p.y,
        miss_m: p.x.hypot(p.y),
        flight_time_s: t,
        touchdown_vertical_m_s: -frame::climb_rate_m_s(&p, &end.velocity_ned_m_s),
    })
}

/// A parachute state at `position_ned_m` (m) moving with the local wind and falling at its
/// terminal speed.
pub fn drifting_start(
    env: &Environment,
    perturbation: &WindPerturbation,
    params: &DrogueParams,
    position_ned_m: Vector3<f64>,
) -> DrogueState {
    let e = env
        .sampler(Some(perturbation))
        .sample(0.0, &position_ned_m, &Vector3::zeros());
    let vt = params.terminal_speed_m_s(e.density_kg_m3, e.gravity_ned_m_s2.norm());
    DrogueState {
        position_ned_m,
        velocity_ned_m_s: e.wind_ned_m_s + frame::local_down_ned(&position_ned_m) * vt,
    }
}
