//! Brake-line fault detection and isolation from the turn response (docs/physics.md section 28).
//!
//! The GNC knows what it told each winch and measures how the vehicle turns (the IMU's rates,
//! less the filter's gyro bias, about the local vertical); it has no winch encoder. A parafoil's
//! steady heading rate is the airspeed times the asymmetric deflection over a length
//! (`r = V (right - left) / l`, `l` ~ 47 m for the paper's vehicle from its 6-DOF trims), reached
//! through the spiral mode's lag of 5-15 s. The monitor passes each commanded pull through that
//! lag and fits, by exponentially weighted least squares over the last minute,
//!
//! `r l / V = a * right_lagged - b * left_lagged + c`,
//!
//! where `a` and `b` are the two lines' effectiveness (1 for the nominal vehicle, 0.7-1.3 with a
//! dispersed one) and `c` a steady turn offset (rigging, or the pull a stuck winch holds). A
//! line whose effectiveness stays below the threshold while its commands have moved enough to
//! tell is declared failed: stuck (holding the pull `c` says) or broken (holding none; the two
//! look the same to the turn response once the pull is near zero). Why a fit and not a
//! residual threshold: a dispersed vehicle turns 30% more or less than the nominal one, which a
//! residual test would flag in every hard turn; the fit separates a weaker line from a dead one.

use crate::error::{GncError, in_range, positive};

/// One of the two trailing-edge lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BrakeLine {
    /// The left line (pulling it turns left).
    Left,
    /// The right line (pulling it turns right).
    Right,
}

impl BrakeLine {
    /// The other line.
    pub fn other(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Left,
        }
    }

    /// `left` or `right`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

/// Brake-monitor settings (`gnc.fault_detection`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeMonitorConfig {
    /// Whether the monitor runs and the GNC recovers on its verdict (default true).
    pub enabled: bool,
    /// The nominal turn length l: steady heading rate = airspeed x delta_a / l, m (default 47,
    /// the paper's vehicle from its 6-DOF trims).
    pub turn_length_m: f64,
    /// Lag of the heading rate behind a pull near the ground, s (default 5: the spiral mode's
    /// time constant there), ...
    pub response_lag_s: f64,
    /// ... growing linearly with the altitude to this at 40 km and above, s (default 15).
    pub response_lag_40km_s: f64,
    /// Memory of the fit, s (default 60).
    pub memory_s: f64,
    /// A line is failed while its fitted effectiveness stays below this (default 0.25).
    pub max_effectiveness: f64,
    /// ... and its lagged pull has carried at least the information of this many seconds at a
    /// pull of 0.05 within the memory (default 10), ...
    pub min_excitation_s: f64,
    /// ... for this long, s (default 3).
    pub persist_s: f64,
    /// Weight of the nominal prior (a = b = 1, c = 0): seconds of data at a pull of 0.05 for
    /// a and b, seconds for c (default 5).
    pub prior_s: f64,
}

impl Default for BrakeMonitorConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            turn_length_m: 47.0,
            response_lag_s: 5.0,
            response_lag_40km_s: 15.0,
            memory_s: 60.0,
            max_effectiveness: 0.25,
            min_excitation_s: 10.0,
            persist_s: 3.0,
            prior_s: 5.0,
        }
    }
}

impl BrakeMonitorConfig {
    /// Checks every field; the error names the first bad one by its path under
    /// `fault_detection.`.
    pub fn validate(&self) -> Result<(), GncError> {
        positive("fault_detection.turn_length_m", self.turn_length_m)?;
        positive("fault_detection.response_lag_s", self.response_lag_s)?;
        positive(
            "fault_detection.response_lag_40km_s",
            self.response_lag_40km_s,
        )?;
        positive("fault_detection.memory_s", self.memory_s)?;
        in_range(
            "fault_detection.max_effectiveness",
            self.max_effectiveness,
            0.0,
            0.9,
            "must be in [0, 0.9]",
        )?;
        positive("fault_detection.min_excitation_s", self.min_excitation_s)?;
        positive("fault_detection.prior_s", self.prior_s)?;
        in_range(
            "fault_detection.persist_s",
            self.persist_s,
            0.0,
            600.0,
            "must be in [0, 600]",
        )
    }
}

/// A line found failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeVerdict {
    /// Which line.
    pub line: BrakeLine,
    /// When, s.
    pub time_s: f64,
    /// The pull it holds, fraction of full deflection in [0, 1] (0: broken or stuck released).
    pub held_pull: f64,
}

/// A failed line's fitted held pull below minus this (fraction of full deflection) is the
/// other line's held pull.
const INCONSISTENT_PULL: f64 = 0.02;
/// Reference pull of the excitation criterion, fraction of full deflection.
const REFERENCE_PULL: f64 = 0.05;

/// The monitor of one run.
#[derive(Debug, Clone)]
pub struct BrakeMonitor {
    config: BrakeMonitorConfig,
    /// Lagged commanded pulls (left, right), fractions of full deflection.
    lagged: [f64; 2],
    /// Exponentially weighted normal equations of the fit (data only), regressors
    /// (right, -left, 1).
    normal: [[f64; 3]; 3],
    rhs: [f64; 3],
    /// Since when each line's test has failed (left, right), s.
    failing_since: [Option<f64>; 2],
    verdict: Option<BrakeVerdict>,
    /// The last period (s) and its decay factor over the memory.
    keep: (f64, f64),
}

impl BrakeMonitor {
    /// A monitor with no data yet.
    pub fn new(config: BrakeMonitorConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            lagged: [0.0; 2],
            normal: [[0.0; 3]; 3],
            rhs: [0.0; 3],
            failing_since: [None; 2],
            verdict: None,
            keep: (f64::NAN, 1.0),
        })
    }

    /// The verdict, once a line is found failed (it stands for the rest of the run).
    pub fn verdict(&self) -> Option<BrakeVerdict> {
        self.verdict
    }

    /// The fitted (a, b, c): right and left effectiveness and turn offset.
    pub fn fit(&self) -> [f64; 3] {
        // The prior holds the fit where the commands have not moved.
        let e = REFERENCE_PULL * REFERENCE_PULL * self.config.prior_s;
        let prior = [e, e, self.config.prior_s];
        let mut m = self.normal;
        let mut r = self.rhs;
        for i in 0..3 {
            m[i][i] += prior[i];
        }
        r[0] += prior[0];
        r[1] += prior[1];
        solve3(&m, &r)
    }

    /// Adds the tick at `time_s` (s), `dt_s` (s) after the previous one: the pulls commanded
    /// over that interval (`left`, `right`, fractions of full deflection), the measured heading
    /// rate (rad/s, positive turning right), airspeed (m/s) and estimated altitude (m). Returns
    /// the verdict when this tick finds a line failed.
    pub fn update(
        &mut self,
        time_s: f64,
        dt_s: f64,
        pulls: (f64, f64),
        heading_rate_rad_s: f64,
        airspeed_m_s: f64,
        altitude_m: f64,
    ) -> Option<BrakeVerdict> {
        let c = self.config;
        if !c.enabled || self.verdict.is_some() || dt_s <= 0.0 || airspeed_m_s < 1.0 {
            return None;
        }
        if !heading_rate_rad_s.is_finite() || !pulls.0.is_finite() || !pulls.1.is_finite() {
            return None;
        }
        let lag = c.response_lag_s
            + (c.response_lag_40km_s - c.response_lag_s) * (altitude_m / 40_000.0).clamp(0.0, 1.0);
        let f = dt_s / (lag + dt_s);
        self.lagged[0] += f * (pulls.0 - self.lagged[0]);
        self.lagged[1] += f * (pulls.1 - self.lagged[1]);
        let y = heading_rate_rad_s * c.turn_length_m / airspeed_m_s;
        let phi = [self.lagged[1], -self.lagged[0], 1.0];
        // The GNC's period is fixed: the decay's exponential is computed once per period.
        if dt_s != self.keep.0 {
            self.keep = (dt_s, (-dt_s / c.memory_s).exp());
        }
        let keep = self.keep.1;
        for i in 0..3 {
            for j in 0..3 {
                self.normal[i][j] = keep * self.normal[i][j] + phi[i] * phi[j] * dt_s;
            }
            self.rhs[i] = keep * self.rhs[i] + phi[i] * y * dt_s;
        }
        let needed = REFERENCE_PULL * REFERENCE_PULL * c.min_excitation_s;
        // Without the information to judge either line there is nothing to fit.
        if self.normal[0][0] < needed && self.normal[1][1] < needed {
            self.failing_since = [None; 2];
            return None;
        }
        let [a, b, offset] = self.fit();
        // Left: effectiveness b with the information of the left regressor; right: a.
        let tests = [
            (BrakeLine::Left, b, self.normal[1][1]),
            (BrakeLine::Right, a, self.normal[0][0]),
        ];
        for (k, (line, effectiveness, info)) in tests.into_iter().enumerate() {
            if effectiveness < c.max_effectiveness && info >= needed {
                let since = *self.failing_since[k].get_or_insert(time_s);
                if time_s - since + 1e-9 >= c.persist_s {
                    // y = a R - b L + c: a dead right line leaves c = its pull; a dead left
                    // line leaves c = minus its pull.
                    let held = match line {
                        BrakeLine::Right => offset,
                        BrakeLine::Left => -offset,
                    };
                    // A dead line holds a pull >= 0. A fit that gives it a negative one has
                    // found the other line stuck holding that pull: the vehicle turns toward
                    // the other side uncommanded, and this side's pulls only offset it.
                    let (line, held) = if held < -INCONSISTENT_PULL {
                        (line.other(), -held)
                    } else {
                        (line, held)
                    };
                    let v = BrakeVerdict {
                        line,
                        time_s,
                        held_pull: held.clamp(0.0, 1.0),
                    };
                    self.verdict = Some(v);
                    return Some(v);
                }
            } else {
                self.failing_since[k] = None;
            }
        }
        None
    }
}

/// The deflections (delta_a, delta_s) that give the effective asymmetric deflection `desired`
/// with `line` failed holding `held` (fractions of full deflection): the healthy line is pulled
/// against the held one, `healthy = held -/+ desired`, within [0, 1].
pub fn recovery_command(line: BrakeLine, held: f64, desired_delta_a: f64) -> (f64, f64) {
    match line {
        // Effective delta_a = held - left: pull left to held - desired.
        BrakeLine::Right => (-(held - desired_delta_a).clamp(0.0, 1.0), 0.0),
        // Effective delta_a = right - held.
        BrakeLine::Left => ((held + desired_delta_a).clamp(0.0, 1.0), 0.0),
    }
}

/// Solves the symmetric 3 x 3 system `m x = r` by Cramer's rule (the prior keeps it regular).
fn solve3(m: &[[f64; 3]; 3], r: &[f64; 3]) -> [f64; 3] {
    let det = |a: &[[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut out = [0.0; 3];
    for (k, x) in out.iter_mut().enumerate() {
        let mut a = *m;
        for i in 0..3 {
            a[i][k] = r[i];
        }
        *x = det(&a) / d;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order turn response to the pulls (the monitor's own model, with gain `gain_r` on
    /// the right line and `gain_l` on the left), flown against a square-wave command.
    fn fly(gain_l: f64, gain_r: f64, broken: Option<BrakeLine>, t_end: f64) -> BrakeMonitor {
        let mut m = BrakeMonitor::new(BrakeMonitorConfig::default()).unwrap();
        let (dt, v, l, lag) = (0.1, 12.0, 47.0, 5.0);
        let mut rate = 0.0;
        let mut t = 0.0;
        while t < t_end {
            // Commands alternating sides every 20 s, 0.1 of full pull.
            let da = if (t / 20.0) as i64 % 2 == 0 {
                0.1
            } else {
                -0.1
            };
            let (mut left, mut right) = (f64::max(-da, 0.0), f64::max(da, 0.0));
            let (cl, cr) = (left, right);
            match broken {
                Some(BrakeLine::Left) => left = 0.0,
                Some(BrakeLine::Right) => right = 0.0,
                None => {}
            }
            let target = v * (gain_r * right - gain_l * left) / l;
            rate += dt / lag * (target - rate);
            m.update(t, dt, (cl, cr), rate, v, 0.0);
            t += dt;
        }
        m
    }

    #[test]
    fn a_weaker_vehicle_is_healthy_and_a_dead_line_is_found() {
        // 30% less turn on both lines: fitted near 0.7, no verdict (a residual test would flag it).
        let m = fly(0.7, 0.7, None, 600.0);
        assert!(m.verdict().is_none());
        let [a, b, c] = m.fit();
        assert!(
            (a - 0.7).abs() < 0.1 && (b - 0.7).abs() < 0.1 && c.abs() < 0.02,
            "{a} {b} {c}"
        );
        for line in [BrakeLine::Left, BrakeLine::Right] {
            let v = fly(1.0, 1.0, Some(line), 600.0).verdict().expect("found");
            assert_eq!(v.line, line);
            assert!(v.held_pull < 0.03, "{v:?}");
            // Within the first two command cycles that use the line.
            assert!(v.time_s < 80.0, "{v:?}");
        }
    }

    #[test]
    fn the_recovery_pulls_the_healthy_line_against_the_held_one() {
        use parafoil_dyn::Controls;
        for (line, held) in [(BrakeLine::Right, 0.2), (BrakeLine::Left, 0.15)] {
            for desired in [-0.3, -0.05, 0.0, 0.1] {
                let (da, ds) = recovery_command(line, held, desired);
                let (mut l, mut r) = Controls::new(da, ds).left_right();
                match line {
                    BrakeLine::Right => r = held,
                    BrakeLine::Left => l = held,
                }
                let got = r - l;
                // Reachable: [held - 1, held] with the right line held, [-held, 1 - held] with
                // the left.
                let want = match line {
                    BrakeLine::Right => desired.clamp(held - 1.0, held),
                    BrakeLine::Left => desired.clamp(-held, 1.0 - held),
                };
                assert!(
                    (got - want).abs() < 1e-12,
                    "{line:?} {desired}: {got} vs {want}"
                );
            }
        }
    }
}
