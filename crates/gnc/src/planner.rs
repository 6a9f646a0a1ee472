//! Motion planner (paper section 10): simulates the point mass on spherical Titan, with the
//! planning wind and the bank-angle limit, flying the guidance laws of [`crate::guidance`] from
//! the current estimated state to the ground, and samples the simulated path into waypoints
//! (north, east, altitude) that end at the predicted landing point. The ground is the target's
//! ([`PlanningModel::ground_altitude_m`], the onboard map's elevation there): the simulated
//! descent flares at the flare height above it and lands where it reaches it.
//!
//! The simulated point mass is quasi-steady ([`crate::quasi_steady`]): the steady glide or turn
//! of the point-mass model at every step, positions and heading integrated with a step of
//! seconds. A plan from 40 km costs ~1300 cheap steps instead of ~5000 RK4 steps of the six-state
//! dynamic model, whose airspeed and flight-path transients decay in tens of seconds.
//!
//! Every loop is bounded: one simulation covers at most `max_plan_duration_s` (and takes at most
//! that over `terminal_plan_step_s` steps), and a plan is at most two simulations (with energy management, then a direct retry
//! when that falls short of the target). A target that even the direct path cannot reach is
//! reported `reachable = false`; the direct path, which flies toward the target as far as the
//! glide allows, then serves as the path to the closest reachable point.

use std::mem;

use crate::angles::{bearing_rad, norm2, wind_corrected_heading};
use crate::guidance::{Loiter, Phase, PlanningModel, Weave};
use crate::quasi_steady::QuasiSteadyState;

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
    /// Waypoints from the start to the predicted landing point (the last one at the spherical
    /// altitude of the target's ground, [`PlanningModel::ground_altitude_m`]).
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
    /// Whether this plan is the direct retry (homing on the target without energy
    /// management).
    pub direct: bool,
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

/// The energy-management pattern for a vehicle at distance `distance_m` (m) from the target
/// with excess glide distance `excess_m` (m): a loiter (when allowed) if the excess exceeds the
/// terminal margin plus what the S-turns can burn from the terminal entry in; S-turns if it
/// exceeds the margin and the vehicle is within the terminal-entry distance; none otherwise
/// (far out with a modest excess: home on the target and decide on arrival). Shared by the
/// planner and the real-time loop.
pub fn choose_pattern(
    model: &PlanningModel<'_>,
    distance_m: f64,
    excess_m: f64,
    allow_loiter: bool,
) -> EnergyPattern {
    let cfg = model.config;
    let margin = cfg.terminal_margin(distance_m);
    let capacity = cfg.weave_capacity(distance_m.min(cfg.terminal_entry_distance_m));
    if allow_loiter && excess_m > margin + capacity {
        EnergyPattern::Loiter
    } else if excess_m > margin && distance_m <= cfg.terminal_entry_distance_m {
        EnergyPattern::STurns
    } else {
        EnergyPattern::None
    }
}

impl Planner {
    /// A planner with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Plans from `start` with `model` into `out` (its waypoint buffer is reused). Simulates
    /// the guidance with energy management; if that lands farther than `unreachable_miss_m`
    /// from the target while still homing, retries a direct path (no loiter) and keeps the
    /// better of the two.
    pub fn plan(&mut self, model: &PlanningModel<'_>, start: &PlanStart, out: &mut Plan) {
        let cfg = model.config;
        simulate(model, start, true, out);
        if !(out.complete && out.miss_m <= cfg.unreachable_miss_m) && start.phase <= Phase::Homing {
            simulate(model, start, false, &mut self.scratch);
            if self.scratch.complete && (!out.complete || self.scratch.miss_m < out.miss_m) {
                mem::swap(out, &mut self.scratch);
            }
        }
        out.reachable = out.complete && out.miss_m <= cfg.unreachable_miss_m;
    }
}

#[allow(clippy::too_many_lines)]
fn simulate(model: &PlanningModel<'_>, start: &PlanStart, allow_loiter: bool, out: &mut Plan) {
    let cfg = model.config;
    out.waypoints.clear();
    out.complete = false;
    out.reachable = false;
    out.direct = !allow_loiter;
    out.planned_at_s = start.time_s;

    let ground = model.ground_altitude_m;
    let h0 = start.altitude_m.max(ground);
    let mut s = QuasiSteadyState {
        north_m: start.north_m,
        east_m: start.east_m,
        altitude_m: h0,
        heading_rad: start.heading_rad,
    };
    let mut phase = start.phase.max(Phase::Homing);
    let mut loiter = start.loiter;
    let mut weave = start.weave;
    let course0 = s.ground_course_rad(model);
    let d0 = norm2(start.north_m, start.east_m);
    let e0 = model.energy_excess_m(start.north_m, start.east_m, h0, course0);
    out.initial_excess_m = e0;
    out.pattern = EnergyPattern::None;
    if phase == Phase::Homing {
        out.pattern = choose_pattern(model, d0, e0, allow_loiter);
        loiter = if out.pattern == EnergyPattern::Loiter {
            Some(
                loiter
                    .unwrap_or_else(|| Loiter::choose(model, start.north_m, start.east_m, course0)),
            )
        } else {
            None
        };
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

    let dt_terminal = cfg.terminal_plan_step_s.min(cfg.plan_step_s);
    let max_steps = (cfg.max_plan_duration_s / dt_terminal).ceil() as usize;
    let t_end = start.time_s + cfg.max_plan_duration_s;
    let mut t = start.time_s;
    let mut next_waypoint_t = t + cfg.waypoint_interval_s;
    let mut next_energy_check_t = t;
    let mut flare_course = course0;
    let mut landed_at = None;
    let mut max_abs_tan_bank: f64 = 0.0;

    for _ in 0..max_steps {
        if t >= t_end {
            break;
        }
        let (n, e, h) = (s.north_m, s.east_m, s.altitude_m);
        let d = norm2(n, e);
        let air = model.air(h);
        let ground_course = |s: &QuasiSteadyState| s.ground_course_in(&air);

        // Phase transitions (the same rules as the real-time loop; the flare on the height
        // above the target's ground, the only ground the plan knows).
        if h - ground <= cfg.flare_altitude_m && phase < Phase::Flare {
            phase = Phase::Flare;
            flare_course = ground_course(&s);
        }
        // The excess is needed only to leave a loiter (or skip it): on the same schedule as
        // the real-time loop.
        let mut excess_below_margin = || {
            if t + 1e-9 < next_energy_check_t {
                return false;
            }
            let course = ground_course(&s);
            let margin = cfg.terminal_margin(d);
            let excess = model.energy_excess_against_m(n, e, h, course, margin);
            let w = air.wind_ne_m_s;
            let vg = air.speeds.horizontal_m_s + norm2(w[0], w[1]);
            next_energy_check_t = t + cfg.energy_recheck_s(excess, margin, vg);
            excess <= margin
        };
        match phase {
            Phase::Homing | Phase::Unguided => match loiter {
                Some(l) => {
                    if excess_below_margin() {
                        // As in the real-time loop: far out the loiter is dropped for homing
                        // on the target, close in the approach begins.
                        if d > cfg.terminal_entry_distance_m {
                            loiter = None;
                        } else {
                            phase = Phase::TerminalApproach;
                            weave = Some(
                                weave.unwrap_or_else(|| Weave::start(n, e, ground_course(&s))),
                            );
                        }
                    } else if l.distance_m(n, e)
                        <= cfg.loiter_capture_factor * model.loiter_radius_from(&air)
                    {
                        phase = Phase::EnergyManagement;
                    }
                }
                None => {
                    if out.pattern == EnergyPattern::STurns || d <= cfg.terminal_entry_distance_m {
                        // On arrival the real-time loop re-plans: the same pattern choice here.
                        let course = ground_course(&s);
                        let excess = model.energy_excess_m(n, e, h, course);
                        if out.pattern == EnergyPattern::None
                            && choose_pattern(model, d, excess, allow_loiter)
                                == EnergyPattern::Loiter
                        {
                            loiter = Some(Loiter::choose(model, n, e, course));
                            out.loiter = loiter;
                            out.pattern = EnergyPattern::Loiter;
                        } else {
                            phase = Phase::TerminalApproach;
                            weave = Some(weave.unwrap_or_else(|| Weave::start(n, e, course)));
                        }
                    }
                }
            },
            Phase::EnergyManagement => {
                if excess_below_margin() {
                    phase = Phase::TerminalApproach;
                    weave = Some(Weave::start(n, e, ground_course(&s)));
                }
            }
            Phase::TerminalApproach | Phase::Flare => {}
        }

        // Desired ground course.
        let aim_course = match phase {
            Phase::Homing | Phase::Unguided => match loiter {
                Some(l) => bearing_rad(n, e, l.centre_north_m, l.centre_east_m),
                None => bearing_rad(n, e, 0.0, 0.0),
            },
            Phase::EnergyManagement => {
                let l =
                    *loiter.get_or_insert_with(|| Loiter::choose(model, n, e, ground_course(&s)));
                l.course_rad(n, e, model.loiter_radius_from(&air))
            }
            Phase::TerminalApproach => {
                let w = weave.get_or_insert_with(|| Weave::start(n, e, ground_course(&s)));
                w.course_rad(model, n, e, h)
            }
            Phase::Flare => flare_course,
        };
        let w = air.wind_ne_m_s;
        let vh = air.speeds.horizontal_m_s;
        let chi_des = wind_corrected_heading(aim_course, vh, w[0], w[1]);
        let dt = if phase >= Phase::TerminalApproach {
            dt_terminal
        } else {
            cfg.plan_step_s
        };
        let (next, tan_bank) = s.step_in(model, &air, chi_des, dt);
        max_abs_tan_bank = max_abs_tan_bank.max(tan_bank.abs());
        t += dt;
        if !(next.north_m.is_finite() && next.east_m.is_finite() && next.altitude_m.is_finite()) {
            break;
        }
        let h_next = next.altitude_m;
        if h_next <= ground {
            let f = (h - ground) / (h - h_next);
            let (ln, le) = (n + f * (next.north_m - n), e + f * (next.east_m - e));
            landed_at = Some((
                ln,
                le,
                t - dt + f * dt,
                phase,
                titan_env::fastmath::atan(tan_bank),
            ));
            break;
        }
        s = next;
        if t >= next_waypoint_t {
            out.waypoints.push(Waypoint {
                north_m: s.north_m,
                east_m: s.east_m,
                altitude_m: s.altitude_m,
                time_s: t,
                phase,
                bank_rad: titan_env::fastmath::atan(tan_bank),
            });
            next_waypoint_t += cfg.waypoint_interval_s;
        }
    }

    out.max_abs_bank_rad = titan_env::fastmath::atan(max_abs_tan_bank);
    match landed_at {
        Some((ln, le, lt, ph, bank)) => {
            out.waypoints.push(Waypoint {
                north_m: ln,
                east_m: le,
                altitude_m: ground,
                time_s: lt,
                phase: ph,
                bank_rad: bank,
            });
            out.complete = true;
            out.landing_north_m = ln;
            out.landing_east_m = le;
            out.miss_m = norm2(ln, le);
        }
        None => {
            out.landing_north_m = s.north_m;
            out.landing_east_m = s.east_m;
            out.miss_m = f64::INFINITY;
        }
    }
}
