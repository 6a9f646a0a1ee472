//! The terminal approach: the weave law that burns the excess glide distance in S-turns.

use super::config::GuidanceConfig;
use super::model::PlanningModel;
use crate::angles::{bearing_rad, norm2, wrap_pi};

/// S-turn state of the terminal approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weave {
    /// Ground course of the approach line through the target, rad (the bearing to the target
    /// when the approach began).
    pub approach_course_rad: f64,
    /// +1: offset to the right of the bearing; -1: to the left.
    pub side: f64,
}

/// The weave offset at one point: the expensive part of the weave law (a glide-distance
/// integral), evaluated at a lower rate than the steering in the real-time loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeaveOffset {
    /// Offset from the bearing to the target, rad, >= 0.
    pub theta_rad: f64,
    /// Distance from the target at which the weave ends, m (final straight plus two turn radii).
    pub end_distance_m: f64,
    /// Excess glide distance `G - d` straight along the bearing, m (NaN within the end
    /// distance, where it is not evaluated).
    pub excess_m: f64,
}

impl Weave {
    /// Weave starting at (`north_m`, `east_m`) (m) on ground course `course_rad` (rad): the
    /// approach line is the current bearing to the target, the first offset on the side the
    /// vehicle already points to.
    pub fn start(north_m: f64, east_m: f64, course_rad: f64) -> Self {
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        Self {
            approach_course_rad: b,
            side: if wrap_pi(course_rad - b) >= 0.0 {
                1.0
            } else {
                -1.0
            },
        }
    }

    /// The offset of the weave law for a vehicle at (`north_m`, `east_m`) (m) and altitude
    /// `altitude_m` (m).
    pub fn offset(
        model: &PlanningModel<'_>,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
    ) -> WeaveOffset {
        let cfg = model.config;
        let d = norm2(north_m, east_m);
        // The weave ends two turn radii before the final straight: room to roll out of the
        // last reversal and line up on the target.
        // The glide speeds and wind here serve the turn radius, the glide distance's top node and
        // the turn-rate bound: evaluated once (this runs at every planner step of an approach).
        let top = model.glide_speeds(altitude_m);
        let max_turn_rate = model.max_turn_rate_from(&top);
        let turn_radius = top.horizontal_m_s / max_turn_rate;
        let ds = cfg.final_straight_m + cfg.weave_end_turn_radii * turn_radius;
        let mut theta = 0.0;
        let mut excess = f64::NAN;
        if d > ds {
            let b = bearing_rad(north_m, east_m, 0.0, 0.0);
            let w = model.wind.wind_ne(altitude_m);
            let g = model.glide_distance_from(altitude_m, b, &top, w);
            excess = g - d;
            if g > d {
                // Burning the excess E = G - d over the distance D' needs
                // cos(theta) = D' / (D' + E). Far out D' ~ D = d - d_s (the burn is spread, so
                // errors of the long-range prediction are corrected as it goes); within the burn
                // horizon D' = f D: E then shrinks faster than D, so the weave dies out before
                // d_s instead of peaking there.
                let dd = d - ds;
                let f_d = dd - (1.0 - cfg.weave_burn_fraction) * dd.min(cfg.weave_burn_horizon_m);
                let ratio = (f_d / (f_d + (g - d))).clamp(0.0, 1.0);
                theta = ratio.acos().min(cfg.weave_max_angle_rad);
                // Holding the offset turns the line of sight at v sin(theta) / d: keep that
                // within half the turn capability so the law stays flyable near the target.
                let vg = top.horizontal_m_s + norm2(w[0], w[1]);
                let sin_max = 0.5 * max_turn_rate * d / vg;
                if sin_max < 1.0 {
                    theta = theta.min(titan_env::fastmath::asin(sin_max));
                }
            }
        }
        WeaveOffset {
            theta_rad: theta,
            end_distance_m: ds,
            excess_m: excess,
        }
    }

    /// Desired ground course, rad, for a vehicle at (`north_m`, `east_m`) (m) flying the offset
    /// `offset` (from [`Weave::offset`], possibly evaluated a little earlier); switches sides when
    /// the cross-track from the approach line leaves the corridor.
    pub fn steer(
        &mut self,
        config: &GuidanceConfig,
        north_m: f64,
        east_m: f64,
        offset: &WeaveOffset,
    ) -> f64 {
        let d = norm2(north_m, east_m);
        if d < 1.0 {
            return self.approach_course_rad;
        }
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        let theta = if d > offset.end_distance_m {
            offset.theta_rad
        } else {
            0.0
        };
        if theta > 0.0 {
            let (sa, ca) = titan_env::fastmath::sin_cos(self.approach_course_rad);
            let y = -north_m * sa + east_m * ca;
            // The corridor narrows toward the final straight so the vehicle arrives there near
            // the approach line, but never below one turn diameter (two turn radii): a reversal
            // of 2 theta takes tens of seconds, and a corridor it cannot complete turns the
            // weave into continuous turning that burns little.
            let diameter = (offset.end_distance_m - config.final_straight_m).max(5.0);
            let corridor = config
                .weave_corridor_m
                .min(0.3 * (d - offset.end_distance_m))
                .max(diameter);
            if self.side > 0.0 && y > corridor {
                self.side = -1.0;
            } else if self.side < 0.0 && y < -corridor {
                self.side = 1.0;
            }
        }
        wrap_pi(b + self.side * theta)
    }

    /// Desired ground course, rad, of the terminal weave law for a vehicle at (`north_m`,
    /// `east_m`) (m) and altitude `altitude_m` (m): [`Weave::offset`] then [`Weave::steer`].
    pub fn course_rad(
        &mut self,
        model: &PlanningModel<'_>,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
    ) -> f64 {
        let off = Self::offset(model, north_m, east_m, altitude_m);
        self.steer(model.config, north_m, east_m, &off)
    }
}
