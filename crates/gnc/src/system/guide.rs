//! Phase logic and the real-time guidance laws on the current estimates, then the heading
//! controller: one guided tick.

use super::Gnc;
use super::events::{GncEvent, GncEventKind};
use crate::angles::{bearing_rad, norm2, wind_corrected_heading, wrap_pi};
use crate::guidance::{GuidanceLaw, Loiter, Phase, PlanningModel, Weave, los};
use crate::planner::{EnergyPattern, Waypoint};
use crate::sensors::Observation;

impl Gnc {
    /// Guidance and control on the measurements `m`, whose flight-path angle has the cosine
    /// `cos_gamma`; returns (delta_a, delta_s, course, heading command, excess).
    pub(super) fn guide(
        &mut self,
        m: &Observation,
        cos_gamma: f64,
        dt: f64,
    ) -> (f64, f64, f64, f64, f64) {
        let t = m.time_s;
        let (n, e, h) = (self.nav.north_m(), self.nav.east_m(), self.nav.altitude_m());
        let w = self.wind.estimate();
        let v = m.velocity_ned_m_s;
        let course = titan_env::fastmath::atan2(v.y, v.x);
        let d = norm2(n, e);

        if let Some(reason) = self.replan_reason(t, n, e, h) {
            self.replan(reason, m, n, e, h);
        }

        let g = &self.config.guidance;
        // Built only where a scheduled law needs it: most ticks need none, and rebasing the
        // wind costs an exponential.
        let model = || PlanningModel {
            params: &self.planning_params,
            density: self.density.model(),
            wind: self.base_wind.rebased([w.x, w.y], h),
            config: g,
            ground_altitude_m: self.target_ground_m,
        };
        // The loiter radius follows the altitude slowly: refreshed once a second.
        if t + 1e-9 >= self.next_loiter_radius_s {
            self.loiter_radius_m = model().loiter_radius_m(h);
            self.next_loiter_radius_s = t + 1.0;
        }
        let loiter_radius = self.loiter_radius_m;

        // Phase logic: the planner's rules, on the estimates. The excess glide distance is
        // evaluated on its schedule (see `GuidanceConfig::energy_recheck_s`).
        let excess_below_margin = |excess: &mut f64, next: &mut f64| {
            if t + 1e-9 < *next {
                return false;
            }
            let margin = g.terminal_margin(d);
            let model = model();
            *excess = model.energy_excess_against_m(n, e, h, course, margin);
            *next = t + g.energy_recheck_s(*excess, margin, model.ground_speed_bound_m_s(h));
            *excess <= margin
        };
        let mut next_phase = self.phase;
        // The flare is on the height above the onboard map's terrain under the vehicle: where
        // it will touch down, which short of the target need not be the target's ground.
        let height = h - self.surface.elevation_m(n, e);
        if height <= g.flare_altitude_m && self.phase < Phase::Flare {
            // Flare near the ground whatever the phase (also short of an unreachable target).
            next_phase = Phase::Flare;
            self.flare_course_rad = course;
        } else {
            match self.phase {
                Phase::Homing | Phase::Unguided => match self.loiter {
                    Some(l) => {
                        if excess_below_margin(&mut self.excess_m, &mut self.next_energy_check_s) {
                            // Not enough energy left for the loiter: far out, home on the
                            // target (and choose again at the terminal entry); close in, begin
                            // the approach.
                            if d > g.terminal_entry_distance_m {
                                self.loiter = None;
                                self.pattern = EnergyPattern::None;
                            } else {
                                next_phase = Phase::TerminalApproach;
                            }
                        } else if l.distance_m(n, e) <= g.loiter_capture_factor * loiter_radius {
                            next_phase = Phase::EnergyManagement;
                        }
                    }
                    None => {
                        if d <= g.terminal_entry_distance_m || self.pattern == EnergyPattern::STurns
                        {
                            next_phase = Phase::TerminalApproach;
                        }
                    }
                },
                Phase::EnergyManagement => {
                    if excess_below_margin(&mut self.excess_m, &mut self.next_energy_check_s) {
                        next_phase = Phase::TerminalApproach;
                    }
                }
                Phase::TerminalApproach | Phase::Flare => {}
            }
        }
        if next_phase == Phase::TerminalApproach && self.phase < Phase::TerminalApproach {
            self.weave = Some(Weave::start(n, e, course));
            self.next_weave_update_s = t;
        }
        let phase_changed = next_phase != self.phase;
        if phase_changed {
            let from = self.phase;
            self.phase = next_phase;
            self.events.push(GncEvent {
                time_s: t,
                kind: GncEventKind::PhaseChange {
                    from,
                    to: next_phase,
                },
            });
        }

        // The course command is recomputed at the guidance rate and extrapolated at its last
        // rate in between (a loiter turns the command steadily; the controller sees a ramp).
        let (course_cmd, heading_cmd) = if phase_changed
            || t + 1e-9 >= self.next_guidance_s
            || self.last_guidance_s.is_none()
        {
            self.carrot = None;
            let los = match g.law {
                GuidanceLaw::LineOfSight { k, bank_max_rad }
                    if matches!(
                        self.phase,
                        Phase::Homing | Phase::EnergyManagement | Phase::TerminalApproach
                    ) =>
                {
                    Some((k, bank_max_rad))
                }
                _ => None,
            };
            let course_cmd = if let Some((k, bank_max_rad)) = los {
                let aim = los::aim_point(&self.plan.waypoints, h);
                los::course_command(
                    n,
                    e,
                    course,
                    norm2(v.x, v.y),
                    m.airspeed_m_s,
                    aim,
                    k,
                    bank_max_rad,
                    model().glide_speeds(h).g_eff_m_s2,
                    g.heading_time_constant_s,
                )
            } else {
                match self.phase {
                    Phase::Homing | Phase::Unguided => {
                        let (an, ae) = self
                            .loiter
                            .map_or((0.0, 0.0), |l| (l.centre_north_m, l.centre_east_m));
                        self.carrot = Some(Waypoint {
                            north_m: an,
                            east_m: ae,
                            altitude_m: h,
                            time_s: t,
                            phase: self.phase,
                            bank_rad: 0.0,
                        });
                        bearing_rad(n, e, an, ae)
                    }
                    Phase::EnergyManagement => {
                        let l = match self.loiter {
                            Some(l) => l,
                            None => {
                                let l = self.oriented(Loiter::choose(&model(), n, e, course));
                                self.loiter = Some(l);
                                l
                            }
                        };
                        l.course_rad(n, e, loiter_radius)
                    }
                    Phase::TerminalApproach => {
                        if t + 1e-9 >= self.next_weave_update_s || self.weave_offset.is_none() {
                            let off = Weave::offset(&model(), n, e, h);
                            // The excess the weave works on, for the telemetry.
                            self.excess_m = off.excess_m;
                            self.weave_offset = Some(off);
                            self.next_weave_update_s = t + g.weave_update_interval_s;
                        }
                        let off = self.weave_offset.expect("set above");
                        let weave = self.weave.get_or_insert_with(|| Weave::start(n, e, course));
                        weave.steer(g, n, e, &off)
                    }
                    Phase::Flare => self.flare_course_rad,
                }
            };
            let vh = m.airspeed_m_s * cos_gamma;
            let heading_cmd = wind_corrected_heading(course_cmd, vh, w.x, w.y);
            let max_rate = self.config.control.max_desired_rate_rad_s;
            self.guidance_rate_rad_s = match self.last_guidance_s {
                Some(t0) if !phase_changed && t > t0 => {
                    (wrap_pi(heading_cmd - self.held_heading_cmd_rad) / (t - t0))
                        .clamp(-max_rate, max_rate)
                }
                _ => 0.0,
            };
            self.held_course_cmd_rad = course_cmd;
            self.held_heading_cmd_rad = heading_cmd;
            self.last_guidance_s = Some(t);
            self.next_guidance_s = t + g.guidance_update_interval_s;
            (course_cmd, heading_cmd)
        } else {
            let ahead = self.guidance_rate_rad_s * (t - self.last_guidance_s.unwrap_or(t));
            (
                wrap_pi(self.held_course_cmd_rad + ahead),
                wrap_pi(self.held_heading_cmd_rad + ahead),
            )
        };
        let delta_a = self
            .controller
            .command_at(heading_cmd, m.heading_rad, m.airspeed_m_s, dt);
        let delta_s = if self.phase == Phase::Flare {
            g.flare_delta_s
        } else {
            0.0
        };
        (delta_a, delta_s, course_cmd, heading_cmd, self.excess_m)
    }
}
