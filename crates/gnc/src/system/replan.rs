//! When and how the GNC replans: the plan decides the energy-management pattern and
//! reachability while homing; tracking and wind errors trigger a new one while the decision
//! is close.

use super::Gnc;
use super::events::{GncEventKind, ReplanReason};
use crate::angles::norm2;
use crate::guidance::{Phase, PlanningModel};
use crate::planner::{EnergyPattern, PlanStart};
use crate::sensors::Observation;

impl Gnc {
    /// Planned horizontal position at altitude `h` and the errors against it:
    /// (cross-track m, altitude error m), or None outside the plan's altitude span.
    fn tracking_errors(&mut self, n: f64, e: f64, h: f64) -> Option<(f64, f64)> {
        let w = &self.plan.waypoints;
        if w.len() < 2 {
            return None;
        }
        let mut i = self.track_index.min(w.len() - 2);
        while i + 2 < w.len() && w[i + 1].altitude_m > h {
            i += 1;
        }
        self.track_index = i;
        let (a, b) = (&w[i], &w[i + 1]);
        if !(a.altitude_m >= h && h >= b.altitude_m) || a.altitude_m <= b.altitude_m {
            return None;
        }
        let f = (a.altitude_m - h) / (a.altitude_m - b.altitude_m);
        let (pn, pe) = (
            a.north_m + f * (b.north_m - a.north_m),
            a.east_m + f * (b.east_m - a.east_m),
        );
        let (sn, se) = (b.north_m - a.north_m, b.east_m - a.east_m);
        let len = norm2(sn, se);
        let (en, ee) = (n - pn, e - pe);
        if len < 1e-6 {
            return Some((norm2(en, ee), 0.0));
        }
        let (un, ue) = (sn / len, se / len);
        let along = en * un + ee * ue;
        let cross = (en * ue - ee * un).abs();
        let slope = (a.altitude_m - b.altitude_m) / len;
        Some((cross, (along * slope).abs()))
    }

    pub(super) fn replan_reason(&mut self, t: f64, n: f64, e: f64, h: f64) -> Option<ReplanReason> {
        let g = &self.config.guidance;
        if !self.planned {
            return Some(ReplanReason::Initial);
        }
        // Plans decide the energy-management pattern and reachability; once the vehicle is
        // over the target area the real-time laws take the current estimates directly.
        if self.phase != Phase::Homing {
            return None;
        }
        let d = norm2(n, e);
        if self.loiter.is_none()
            && d <= g.terminal_entry_distance_m
            && self.plan_distance_m > g.terminal_entry_distance_m
        {
            return Some(ReplanReason::TerminalEntry);
        }
        let since = t - self.last_plan_time_s;
        if since >= g.replan_interval_s {
            return Some(ReplanReason::Interval);
        }
        let p = &self.plan;
        let d0 = self.plan_distance_m;
        let settled = p.reachable
            && p.pattern == EnergyPattern::Loiter
            && p.initial_excess_m
                - g.terminal_margin(d0)
                - g.weave_capacity(d0.min(g.terminal_entry_distance_m))
                > g.replan_excess_band_m;
        if since >= g.min_replan_interval_s && !settled {
            if let Some(pw) = &self.plan_wind {
                let planned = pw.wind_ne(h);
                let w = self.wind.estimate();
                if norm2(w.x - planned[0], w.y - planned[1]) > g.replan_wind_error_m_s {
                    return Some(ReplanReason::WindMismatch);
                }
            }
            let (xt_thr, alt_thr) = (g.replan_cross_track_m, g.replan_altitude_error_m);
            if let Some((xt, dh)) = self.tracking_errors(n, e, h) {
                if xt > xt_thr {
                    return Some(ReplanReason::CrossTrack);
                }
                if dh > alt_thr {
                    return Some(ReplanReason::AltitudeError);
                }
            }
        }
        None
    }

    pub(super) fn replan(&mut self, reason: ReplanReason, m: &Observation, n: f64, e: f64, h: f64) {
        let t = m.time_s;
        let g = &self.config.guidance;
        let w = self.wind.estimate();
        let wind = self.base_wind.rebased([w.x, w.y], h);
        let model = PlanningModel {
            params: &self.planning_params,
            density: self.density.model(),
            wind,
            config: g,
            ground_altitude_m: self.target_ground_m,
        };
        let start = PlanStart {
            time_s: t,
            north_m: n,
            east_m: e,
            altitude_m: h,
            heading_rad: m.heading_rad,
            phase: self.phase,
            loiter: self.loiter,
            weave: self.weave,
        };
        self.planner.plan(&model, &start, &mut self.plan);
        if self.phase <= Phase::Homing {
            self.loiter = self.plan.loiter.map(|l| self.oriented(l));
            self.pattern = self.plan.pattern;
        }
        self.plan_wind = Some(wind);
        self.plan_distance_m = norm2(n, e);
        self.planned = true;
        self.last_plan_time_s = t;
        self.track_index = 0;
        // A new loiter (or none) changes what the excess is compared with: check it now.
        self.next_energy_check_s = t;
        self.telemetry.plan_count += 1;
        let miss = self.plan.miss_m;
        self.push(
            t,
            GncEventKind::Replan {
                reason,
                predicted_miss_m: miss,
            },
        );
        if !self.plan.reachable && !self.unreachable {
            self.unreachable = true;
            self.push(
                t,
                GncEventKind::Unreachable {
                    predicted_miss_m: miss,
                },
            );
        } else if self.plan.reachable && self.unreachable {
            self.unreachable = false;
            self.push(
                t,
                GncEventKind::Reachable {
                    predicted_miss_m: miss,
                },
            );
        }
    }
}
