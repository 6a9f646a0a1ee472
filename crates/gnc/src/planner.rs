//! Motion planner (paper section 10): simulates the 3-DOF point mass on spherical Titan, with
//! the planning wind and the bank-angle limit, flying the guidance laws of [`crate::guidance`]
//! from the current estimated state to the ground, and samples the simulated path into
//! waypoints (north, east, altitude) that end at the predicted landing point.
//!
//! Every loop is bounded: one simulation takes at most `max_plan_duration_s / plan_step_s`
//! steps, and a plan is at most two simulations (the shaped path, then a direct retry when the
//! shaped path falls short of the target). A target that even the direct path cannot reach is
//! reported `reachable = false`; the direct path, which flies toward the target as far as the
//! glide allows, then serves as the path to the closest reachable point.

use std::mem;

use nalgebra::Vector3;
use parafoil_dyn::point_mass::{PointMassState, rk4_step};
use titan_env::EnvSample;
use titan_env::constants::MEAN_RADIUS_M;

use crate::angles::{bearing_rad, wind_corrected_heading, wrap_pi};
use crate::guidance::{
    Loiter, Phase, PlanningModel, Weave, bank_for_heading_rate, shaping_heading_rate,
};

/// One waypoint of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// North, m (target NED).
    pub north_m: f64,
    /// East, m (target NED).
    pub east_m: f64,
    /// Spherical altitude, m.
    pub altitude_m: f64,
    /// Planned time of passage, s (simulation clock).
    pub time_s: f64,
    /// Phase the planned vehicle is in at this waypoint.
    pub phase: Phase,
    /// Planned bank angle, rad (positive right).
    pub bank_rad: f64,
}

/// How the plan disposes of excess altitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnergyPattern {
    /// No excess worth managing (or the target is out of reach).
    #[default]
    None,
    /// S-turns of the terminal weave from the start of the plan.
    STurns,
    /// Ground-fixed loiter (spiral) downwind of the target, then S-turns.
    Loiter,
}

/// Where a plan starts: the estimated state and the guidance memory that must carry over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanStart {
    /// Time, s.
    pub time_s: f64,
    /// Estimated north, m (target NED).
    pub north_m: f64,
    /// Estimated east, m (target NED).
    pub east_m: f64,
    /// Estimated spherical altitude, m.
    pub altitude_m: f64,
    /// Measured air-relative heading, rad.
    pub heading_rad: f64,
    /// Current phase (the plan never goes back to an earlier one).
    pub phase: Phase,
    /// The loiter being flown, if any (kept so that replanning does not move the circle).
    pub loiter: Option<Loiter>,
    /// The S-turn state, if in the terminal approach.
    pub weave: Option<Weave>,
}

/// A planned path and what the planner concluded.
#[derive(Debug, Clone, Default)]
pub struct Plan {
    /// Waypoints from the start to the predicted landing point (the last one, altitude 0).
    pub waypoints: Vec<Waypoint>,
    /// Whether the simulated flight reached the ground within the duration bound.
    pub complete: bool,
    /// Whether the predicted landing is within `unreachable_miss_m` of the target.
    pub reachable: bool,
    /// Predicted landing north, m.
    pub landing_north_m: f64,
    /// Predicted landing east, m.
    pub landing_east_m: f64,
    /// Predicted miss distance, m.
    pub miss_m: f64,
    /// Excess glide distance at the start, m ([`PlanningModel::energy_excess_m`]).
    pub initial_excess_m: f64,
    /// Energy-management pattern chosen.
    pub pattern: EnergyPattern,
    /// The loiter of the plan, if any.
    pub loiter: Option<Loiter>,
    /// Path-shaping parameter k used for homing.
    pub path_shaping_k: f64,
    /// Largest |bank| commanded along the plan, rad.
    pub max_abs_bank_rad: f64,
    /// Time the plan was made, s.
    pub planned_at_s: f64,
}

/// The planner; holds a scratch plan so that replanning does not allocate once warm.
#[derive(Debug, Clone, Default)]
pub struct Planner {
    scratch: Plan,
}

fn planning_env(model: &PlanningModel<'_>, p: &Vector3<f64>, v: &Vector3<f64>) -> EnvSample {
    let to_centre = Vector3::new(-p.x, -p.y, MEAN_RADIUS_M - p.z);
    let r = to_centre.norm();
    let down = to_centre / r;
    let h = r - MEAN_RADIUS_M;
    let w = model.wind.wind_ne(h);
    let dw = model.wind.wind_gradient_ne(h);
    let climb = -down.dot(v);
    EnvSample {
        density_kg_m3: model.density.density_kg_m3(h),
        gravity_ned_m_s2: down * model.gravity_m_s2(h),
        wind_ned_m_s: Vector3::new(w[0], w[1], 0.0),
        wind_rate_ned_m_s2: Vector3::new(dw[0] * climb, dw[1] * climb, 0.0),
    }
}

fn ground_course(model: &PlanningModel<'_>, s: &PointMassState) -> f64 {
    let v = s.air_velocity_local();
    let w = model.wind.wind_ne(s.altitude_m());
    (v.y + w[1]).atan2(v.x + w[0])
}

fn finite(s: &PointMassState) -> bool {
    s.airspeed_m_s.is_finite()
        && s.flight_path_angle_rad.is_finite()
        && s.heading_rad.is_finite()
        && s.radius_m.is_finite()
        && s.latitude_rad.is_finite()
        && s.longitude_rad.is_finite()
}

impl Planner {
    /// A planner with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Plans from `start` with `model` into `out` (its waypoint buffer is reused). Tries the
    /// shaped path (k = `path_shaping_k`) with energy management; if it lands farther than
    /// `unreachable_miss_m` from the target while still homing, retries a direct path
    /// (k = `direct_k`, no loiter) and keeps the better of the two.
    pub fn plan(&mut self, model: &PlanningModel<'_>, start: &PlanStart, out: &mut Plan) {
        let cfg = model.config;
        simulate(model, start, cfg.path_shaping_k, true, out);
        if !(out.complete && out.miss_m <= cfg.unreachable_miss_m) && start.phase <= Phase::Homing {
            simulate(model, start, cfg.direct_k, false, &mut self.scratch);
            if self.scratch.complete && (!out.complete || self.scratch.miss_m < out.miss_m) {
                mem::swap(out, &mut self.scratch);
            }
        }
        out.reachable = out.complete && out.miss_m <= cfg.unreachable_miss_m;
    }
}

#[allow(clippy::too_many_lines)]
fn simulate(
    model: &PlanningModel<'_>,
    start: &PlanStart,
    k: f64,
    allow_loiter: bool,
    out: &mut Plan,
) {
    let cfg = model.config;
    let params = model.params;
    out.waypoints.clear();
    out.complete = false;
    out.reachable = false;
    out.path_shaping_k = k;
    out.max_abs_bank_rad = 0.0;
    out.planned_at_s = start.time_s;

    let h0 = start.altitude_m.max(0.0);
    let sg = model.steady(h0);
    let mut s = PointMassState::from_north_east_altitude(
        start.north_m,
        start.east_m,
        h0,
        sg.airspeed_m_s,
        sg.flight_path_angle_rad,
        start.heading_rad,
    );
    let mut phase = start.phase.max(Phase::Homing);
    let mut loiter = start.loiter;
    let mut weave = start.weave;
    let course0 = ground_course(model, &s);
    let d0 = start.north_m.hypot(start.east_m);
    let e0 = model.energy_excess_m(start.north_m, start.east_m, h0, course0);
    out.initial_excess_m = e0;
    out.pattern = EnergyPattern::None;
    if phase == Phase::Homing {
        let margin = cfg.terminal_margin(d0);
        if allow_loiter && e0 > margin + cfg.weave_capacity(d0) {
            loiter =
                Some(loiter.unwrap_or_else(|| {
                    Loiter::choose(model, start.north_m, start.east_m, course0)
                }));
            out.pattern = EnergyPattern::Loiter;
        } else {
            loiter = None;
            if e0 > margin {
                out.pattern = EnergyPattern::STurns;
            }
        }
    } else if phase == Phase::EnergyManagement {
        if loiter.is_none() {
            loiter = Some(Loiter::choose(model, start.north_m, start.east_m, course0));
        }
        out.pattern = EnergyPattern::Loiter;
    }
    out.loiter = loiter;

    out.waypoints.push(Waypoint {
        north_m: start.north_m,
        east_m: start.east_m,
        altitude_m: h0,
        time_s: start.time_s,
        phase,
        bank_rad: 0.0,
    });

    let dt = cfg.plan_step_s;
    let max_steps = (cfg.max_plan_duration_s / dt).ceil() as usize;
    let mut t = start.time_s;
    let mut next_waypoint_t = t + cfg.waypoint_interval_s;
    let mut flare_course = course0;
    let mut landed_at = None;
    let env = |_t: f64, p: &Vector3<f64>, v: &Vector3<f64>| planning_env(model, p, v);

    for _ in 0..max_steps {
        let p = s.position_ned();
        let (n, e, h) = (p.x, p.y, s.altitude_m());
        let course = ground_course(model, &s);
        let d = n.hypot(e);

        // Phase transitions (the same rules as the real-time loop).
        if h <= cfg.flare_altitude_m && phase < Phase::Flare {
            phase = Phase::Flare;
            flare_course = course;
        }
        match phase {
            Phase::Homing | Phase::Unguided => {
                let to_terminal = match loiter {
                    Some(l) => {
                        if model.energy_excess_m(n, e, h, course) <= cfg.terminal_margin(d) {
                            true
                        } else {
                            if l.distance_m(n, e)
                                <= cfg.loiter_capture_factor * model.loiter_radius_m(h)
                            {
                                phase = Phase::EnergyManagement;
                            }
                            false
                        }
                    }
                    None => {
                        d <= cfg.terminal_entry_distance_m || out.pattern == EnergyPattern::STurns
                    }
                };
                if to_terminal {
                    phase = Phase::TerminalApproach;
                    weave = Some(weave.unwrap_or_else(|| Weave::start(n, e, course)));
                }
            }
            Phase::EnergyManagement => {
                if model.energy_excess_m(n, e, h, course) <= cfg.terminal_margin(d) {
                    phase = Phase::TerminalApproach;
                    weave = Some(Weave::start(n, e, course));
                }
            }
            Phase::TerminalApproach => {
                if h <= cfg.flare_altitude_m {
                    phase = Phase::Flare;
                    flare_course = course;
                }
            }
            Phase::Flare => {}
        }

        // Desired ground course and the distance that scales eq. 13.
        let (aim_course, aim_distance) = match phase {
            Phase::Homing | Phase::Unguided => match loiter {
                Some(l) => (
                    bearing_rad(n, e, l.centre_north_m, l.centre_east_m),
                    l.distance_m(n, e),
                ),
                None => (bearing_rad(n, e, 0.0, 0.0), d),
            },
            Phase::EnergyManagement => {
                let l = *loiter.get_or_insert_with(|| Loiter::choose(model, n, e, course));
                (l.course_rad(n, e, model.loiter_radius_m(h)), d)
            }
            Phase::TerminalApproach => {
                let w = weave.get_or_insert_with(|| Weave::start(n, e, course));
                (w.course_rad(model, n, e, h), d)
            }
            Phase::Flare => (flare_course, d),
        };
        let w = model.wind.wind_ne(h);
        let vh = s.airspeed_m_s * s.flight_path_angle_rad.cos();
        let chi_des = wind_corrected_heading(aim_course, vh, w[0], w[1]);
        let chi_dot = if phase == Phase::Homing {
            shaping_heading_rate(
                chi_des,
                s.heading_rad,
                s.airspeed_m_s,
                s.flight_path_angle_rad,
                aim_distance.max(cfg.min_shaping_distance_m),
                k,
            )
        } else {
            wrap_pi(chi_des - s.heading_rad) / cfg.heading_time_constant_s
        };
        let rho = model.density.density_kg_m3(h);
        let g_eff = params.effective_gravity_m_s2(rho, model.gravity_m_s2(h));
        let bank = bank_for_heading_rate(chi_dot, s.airspeed_m_s, g_eff, cfg.max_bank_rad);
        out.max_abs_bank_rad = out.max_abs_bank_rad.max(bank.abs());

        let next = rk4_step(params, &s, bank, t, dt, env);
        t += dt;
        if !finite(&next) {
            break;
        }
        let h_next = next.altitude_m();
        if h_next <= 0.0 {
            let f = h / (h - h_next);
            let pn = next.position_ned();
            let landing = p + (pn - p) * f;
            landed_at = Some((landing.x, landing.y, t - dt + f * dt, phase, bank));
            break;
        }
        s = next;
        if t >= next_waypoint_t {
            let p = s.position_ned();
            out.waypoints.push(Waypoint {
                north_m: p.x,
                east_m: p.y,
                altitude_m: h_next,
                time_s: t,
                phase,
                bank_rad: bank,
            });
            next_waypoint_t += cfg.waypoint_interval_s;
        }
    }

    match landed_at {
        Some((ln, le, lt, ph, bank)) => {
            out.waypoints.push(Waypoint {
                north_m: ln,
                east_m: le,
                altitude_m: 0.0,
                time_s: lt,
                phase: ph,
                bank_rad: bank,
            });
            out.complete = true;
            out.landing_north_m = ln;
            out.landing_east_m = le;
            out.miss_m = ln.hypot(le);
        }
        None => {
            let p = s.position_ned();
            out.landing_north_m = p.x;
            out.landing_east_m = p.y;
            out.miss_m = f64::INFINITY;
        }
    }
}
