//! Unguided descent under a parachute: a drag-area point mass carried by the wind.
//!
//! One descent loop ([`fly_down`]) serves the drogue stage before a parafoil opens, the
//! Huygens-like baseline ([`baseline_landing`]: the same deployment flown to the ground under
//! a parachute, no guidance) and the Huygens replay ([`crate::validation::huygens`]).

use nalgebra::Vector3;
use parafoil_dyn::drogue::{DrogueParams, DrogueState, rk4_step};
use serde::Serialize;
use titan_env::{EnvSampler, Environment, SurfaceMap, WindPerturbation, frame};

use super::rng::{Purpose, stream};
use crate::Scenario;

/// Integration step of the parachute point mass, s: the baseline's, the Huygens replay's and
/// the drogue stage's default (`mission.drogue.step_s`). Its velocity relaxes to terminal in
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

/// One step of a parachute descent, as [`fly_down`] hands it to its caller: the states at
/// the step's two ends and their altitudes.
#[derive(Debug, Clone, Copy)]
pub struct DescentStep {
    /// Time at the step's start, s.
    pub t_s: f64,
    /// Step length, s.
    pub h_s: f64,
    /// State at the step's start.
    pub before: DrogueState,
    /// State at the step's end.
    pub after: DrogueState,
    /// Altitude at the step's start, m.
    pub alt_before_m: f64,
    /// Altitude at the step's end, m.
    pub alt_after_m: f64,
}

impl DescentStep {
    /// Fraction of the step at which the descent crosses `alt_m` (m), linear in altitude.
    #[inline]
    pub fn fraction(&self, alt_m: f64) -> f64 {
        crossing_fraction(self.alt_before_m, self.alt_after_m, alt_m)
    }

    /// Whether the step goes down through `alt_m` (m): at or above it at the start, below it
    /// at the end.
    #[inline]
    pub fn crosses(&self, alt_m: f64) -> bool {
        self.alt_before_m >= alt_m && self.alt_after_m < alt_m
    }

    /// The state and time (s) a fraction `f` into the step, interpolated linearly.
    #[inline]
    pub fn at(&self, f: f64) -> (DrogueState, f64) {
        let state = DrogueState {
            position_ned_m: self
                .before
                .position_ned_m
                .lerp(&self.after.position_ned_m, f),
            velocity_ned_m_s: self
                .before
                .velocity_ned_m_s
                .lerp(&self.after.velocity_ned_m_s, f),
        };
        (state, self.t_s + f * self.h_s)
    }
}

/// Where a parachute descent stops.
#[derive(Debug, Clone, Copy)]
pub enum Floor<'a> {
    /// A spherical altitude, m: the drogue's parafoil deployment, Huygens' flat ground.
    Altitude(f64),
    /// The terrain of an elevation model: a touchdown (the baseline's), where the height
    /// above the map's ground crosses zero ([`SurfaceMap::height_above_ground_m`]).
    Terrain(&'a SurfaceMap),
}

impl Floor<'_> {
    /// Height above the floor, m, of a point at spherical altitude `altitude_m` (m) and
    /// `position_ned_m` (m, NED): zero or less once the descent has reached it.
    #[inline]
    pub fn height_m(&self, altitude_m: f64, position_ned_m: &Vector3<f64>) -> f64 {
        match *self {
            Self::Altitude(a) => altitude_m - a,
            Self::Terrain(map) => {
                map.height_above_ground_m(altitude_m, position_ned_m.x, position_ned_m.y)
            }
        }
    }

    /// Fraction of `step` at which the descent reaches the floor: linear in the altitude
    /// for an altitude floor (as [`DescentStep::fraction`]), in the height above the ground
    /// under each end of the step for the terrain.
    #[inline]
    pub fn fraction(&self, step: &DescentStep) -> f64 {
        match *self {
            Self::Altitude(a) => step.fraction(a),
            Self::Terrain(_) => crossing_fraction(
                self.height_m(step.alt_before_m, &step.before.position_ned_m),
                self.height_m(step.alt_after_m, &step.after.position_ned_m),
                0.0,
            ),
        }
    }
}

/// Fraction of a step from altitude `alt_before_m` to `alt_after_m` (m) at which it crosses
/// `alt_m` (m): the linear interpolation every run loop finds its touchdown with.
#[inline]
pub fn crossing_fraction(alt_before_m: f64, alt_after_m: f64, alt_m: f64) -> f64 {
    (alt_before_m - alt_m) / (alt_before_m - alt_after_m)
}

/// The parachute descent loop: from `start` (at altitude `start_alt_m`, m, as the caller
/// has it) at `t0_s` (s), takes the steps `step` gives
/// (`step(t, state, altitude)` returns the step length, s, and the state at its end) until the
/// descent reaches the floor `until` (its height above it zero or less), showing each step to
/// `each`. Returns the step that got there; `None` if the state went non-finite or the time
/// reached `end_time_s` (s) first.
///
/// The drogue stage, the Huygens-like baseline and the Huygens replay all descend through
/// it; only their dynamics and what they record of each step differ.
pub fn fly_down(
    start: DrogueState,
    start_alt_m: f64,
    t0_s: f64,
    until: Floor<'_>,
    end_time_s: f64,
    mut step: impl FnMut(f64, &DrogueState, f64) -> (f64, DrogueState),
    mut each: impl FnMut(&DescentStep),
) -> Option<DescentStep> {
    let mut s = start;
    let mut t = t0_s;
    let mut alt = start_alt_m;
    while t < end_time_s {
        let (h, next) = step(t, &s, alt);
        let next_alt = frame::altitude_m(&next.position_ned_m);
        if !next_alt.is_finite() {
            return None;
        }
        let done = DescentStep {
            t_s: t,
            h_s: h,
            before: s,
            after: next,
            alt_before_m: alt,
            alt_after_m: next_alt,
        };
        each(&done);
        if until.height_m(next_alt, &next.position_ned_m) <= 0.0 {
            return Some(done);
        }
        s = next;
        alt = next_alt;
        t += h;
    }
    None
}

/// Flies a parachute (`params`) from `start` at time `t0_s` (s) down to the floor `until`
/// through `air`, in RK4 steps of `step_s` (s), the turbulence drawn over each step from the
/// airspeed at its start. Returns the state and time where it reaches the floor; `None` if it
/// did not get there by the time `end_time_s` (s).
pub fn descend<R: rand::Rng + ?Sized>(
    air: &mut Air<'_, R>,
    params: &DrogueParams,
    (start, t0_s): (DrogueState, f64),
    until: Floor<'_>,
    end_time_s: f64,
    step_s: f64,
) -> Option<(DrogueState, f64)> {
    let env = air.env;
    let h = step_s;
    let step = |t: f64, s: &DrogueState, alt: f64| {
        let wind = env
            .sampler(Some(air.perturbation))
            .sample(t, &s.position_ned_m, &s.velocity_ned_m_s)
            .wind_ned_m_s;
        let airspeed = (s.velocity_ned_m_s - wind).norm();
        air.perturbation
            .advance(t + h, airspeed, alt, air.turbulence_rng);
        let sampler = env.sampler(Some(air.perturbation));
        (
            h,
            rk4_step(params, s, t, h, |tt, p, v| sampler.sample(tt, p, v)),
        )
    };
    let alt0 = frame::altitude_m(&start.position_ned_m);
    let last = fly_down(start, alt0, t0_s, until, end_time_s, step, |_| {})?;
    Some(last.at(until.fraction(&last)))
}

/// The landing of a parachute descent that starts at `start` (time 0), on the terrain of
/// `ground`.
pub fn parachute_landing<R: rand::Rng + ?Sized>(
    env: &Environment,
    ground: &SurfaceMap,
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
    let (end, t) = descend(
        &mut air,
        params,
        (start, 0.0),
        Floor::Terrain(ground),
        max_time_s,
        PARACHUTE_STEP_S,
    )?;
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

/// The Huygens-like baseline: the same deployment flown to the ground (the scenario's
/// terrain) under an unguided parachute of the scenario's
/// `mission.baseline_mass_per_drag_area_kg_m2`, through the same wind realisation (same
/// random streams as the guided run).
pub fn baseline_landing(s: &Scenario, seed: u64, run: u64) -> Option<ParachuteLanding> {
    let mass = s.vehicle.canopy.mass_kg + s.vehicle.payload.mass_kg;
    let params =
        DrogueParams::from_mass_per_drag_area(mass, s.mission.baseline_mass_per_drag_area_kg_m2)
            .ok()?;
    let mut profile_rng = stream(seed, run, Purpose::WindLargeScale);
    let mut turbulence_rng = stream(seed, run, Purpose::Turbulence);
    let mut perturbation = WindPerturbation::new(&s.perturbations, &mut profile_rng).ok()?;
    let start = drifting_start(
        &s.environment,
        &perturbation,
        &params,
        s.mission.initial_position_ned_m,
    );
    parachute_landing(
        &s.environment,
        s.surface(),
        &mut perturbation,
        &mut turbulence_rng,
        &params,
        start,
        10.0 * s.mission.max_flight_time_s,
    )
}
