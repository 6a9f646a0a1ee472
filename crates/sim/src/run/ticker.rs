//! The GNC tick of a run and what the run records of it: the command statistics, the events
//! and the observer. The knowledge boundary is here: the truth goes to the run's sensors, and
//! only their measurements go to the GNC.

use gnc::{Gnc, GncEventKind, GncOutput, SensorRngs, Sensors, TruthSample};
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{AeroOutput, Controls, SixDof, SixDofState};
use rand_chacha::ChaCha8Rng;
use titan_env::{EnvSample, SurfaceMap, frame};

use super::descent::crossing_fraction;
use super::faults::Faults;
use super::{CanopyPose, EventKind, Observer, RunEvent, RunResult, RunStatus, Sample, phase_name};

/// Appends the events the GNC raised during its last tick, and keeps `unreachable` (the
/// predicted miss while the GNC judges the target out of reach) up to date.
fn push_gnc_events(gnc: &Gnc, events: &mut Vec<RunEvent>, unreachable: &mut Option<f64>) {
    for e in gnc.events() {
        match e.kind {
            GncEventKind::Unreachable { predicted_miss_m } => *unreachable = Some(predicted_miss_m),
            GncEventKind::Reachable { .. } => *unreachable = None,
            _ => {}
        }
        let (kind, detail) = match e.kind {
            GncEventKind::PhaseChange { from, to } => (
                EventKind::Phase,
                format!("{} -> {}", phase_name(from), phase_name(to)),
            ),
            GncEventKind::Replan {
                reason,
                predicted_miss_m,
            } => (
                EventKind::Replan,
                format!("{reason:?}, predicted miss {predicted_miss_m:.0} m"),
            ),
            GncEventKind::Unreachable { predicted_miss_m } => (
                EventKind::Unreachable,
                format!("target out of reach, predicted miss {predicted_miss_m:.0} m"),
            ),
            GncEventKind::Reachable { predicted_miss_m } => (
                EventKind::Reachable,
                format!("target reachable again, predicted miss {predicted_miss_m:.0} m"),
            ),
            GncEventKind::AltimeterLock { locked } => (
                EventKind::Altimeter,
                if locked { "lock acquired" } else { "lock lost" }.to_owned(),
            ),
            GncEventKind::NavFixOutage { active } => (
                EventKind::NavFix,
                if active {
                    "outage began"
                } else {
                    "fixes resumed"
                }
                .to_owned(),
            ),
            GncEventKind::BrakeFault { line, held_pull } => (
                EventKind::SensorFault,
                format!(
                    "brakes: {} line failed, holding {held_pull:.2} of full pull, detected",
                    line.as_str()
                ),
            ),
            GncEventKind::NavFixRejected => (
                EventKind::NavFix,
                "fix rejected by the navigation filter's gate".to_owned(),
            ),
            GncEventKind::SensorFault {
                channel,
                fault,
                active,
            } => (
                EventKind::SensorFault,
                format!(
                    "{}: {} {}",
                    channel.as_str(),
                    fault.as_str(),
                    if active { "detected" } else { "cleared" }
                ),
            ),
        };
        events.push(RunEvent {
            time_s: e.time_s,
            kind,
            detail,
        });
    }
}

/// The GNC, the run's sensor hardware, and what the run records of its ticks: counters,
/// events, the observer.
pub(super) struct Ticker<'o, O: Observer + ?Sized> {
    pub(super) gnc: Gnc,
    pub(super) sensors: Sensors,
    pub(super) sensor_rngs: SensorRngs<ChaCha8Rng>,
    /// The truth the sensors measured at the latest tick.
    pub(super) last_truth: Option<TruthSample>,
    pub(super) observer: &'o mut O,
    pub(super) events: Vec<RunEvent>,
    pub(super) actuator_limit: f64,
    pub(super) ticks: u64,
    pub(super) sum_abs_da: f64,
    pub(super) travel_da: f64,
    pub(super) saturated_ticks: u64,
    pub(super) last_cmd: Controls,
    /// Deployment point, m (NED), and altitude, m, for the run's row.
    pub(super) deploy_ned_m: Vector3<f64>,
    pub(super) deploy_altitude_m: f64,
    /// The predicted miss, m, while the GNC judges the target out of reach.
    pub(super) unreachable: Option<f64>,
    /// Plans the observer has been shown.
    pub(super) plans_seen: u32,
    /// The run's hardware faults (truth side).
    pub(super) faults: Faults,
}

impl<O: Observer + ?Sized> Ticker<'_, O> {
    /// One GNC tick at `t` (s) on the truth `state` with the environment `here` there.
    #[inline]
    pub(super) fn tick(
        &mut self,
        t: f64,
        state: &SixDofState,
        here: &EnvSample,
        model: &SixDof,
    ) -> GncOutput {
        let v_ned = state.velocity_ned_m_s();
        self.tick_with(t, state.position_ned_m, v_ned, state.attitude, here, || {
            (*state, model.aero(state, here), None)
        })
    }

    /// [`Ticker::tick`] on the truth at `position_ned_m` (m, NED) moving at `v_ned` (m/s,
    /// NED) with the IMU's body in `attitude` (body -> NED), with the state, aerodynamic
    /// breakdown and (for a multibody vehicle) canopy pose for the observer from `sample`
    /// (called only when the observer wants samples).
    pub(super) fn tick_with(
        &mut self,
        t: f64,
        position_ned_m: Vector3<f64>,
        v_ned: Vector3<f64>,
        attitude: UnitQuaternion<f64>,
        here: &EnvSample,
        sample: impl FnOnce() -> (SixDofState, AeroOutput, Option<CanopyPose>),
    ) -> GncOutput {
        let truth = TruthSample::new(
            t,
            position_ned_m,
            v_ned,
            v_ned - here.wind_ned_m_s,
            attitude,
            here.gravity_ned_m_s2,
            here.density_kg_m3,
        );
        let mut measured = self.sensors.measure(&truth, &mut self.sensor_rngs);
        if !self.faults.is_empty() {
            let (events, observer) = (&mut self.events, &mut *self.observer);
            self.faults
                .update(t, truth.altitude_m, &self.last_cmd, &measured, |e| {
                    observer.event(&e);
                    events.push(e);
                });
            self.faults.corrupt(&mut measured);
        }
        let mut out = self.gnc.tick(&measured);
        if !self.faults.is_empty() {
            self.faults.actuate(&mut out);
        }
        self.last_truth = Some(truth);
        let command = command_of(&out);
        self.ticks += 1;
        self.sum_abs_da += command.delta_a.abs();
        self.travel_da += (command.delta_a - self.last_cmd.delta_a).abs();
        if command.delta_a.abs() >= self.actuator_limit - 1e-9 {
            self.saturated_ticks += 1;
        }
        self.last_cmd = command;
        let plans = self.gnc.plan_count();
        if plans != self.plans_seen {
            self.plans_seen = plans;
            self.observer.plan(t, self.gnc.waypoints());
        }
        if self.observer.wants_samples() {
            let (state, aero, canopy) = sample();
            self.observer.sample(&Sample {
                time_s: t,
                altitude_m: truth.altitude_m,
                state: &state,
                canopy,
                env: here,
                aero: &aero,
                command,
                phase: out.phase,
                telemetry: &self.gnc.telemetry(),
            });
        }
        let before = self.events.len();
        push_gnc_events(&self.gnc, &mut self.events, &mut self.unreachable);
        for e in &self.events[before..] {
            self.observer.event(e);
        }
        out
    }

    /// The run's row: `status` (with `reason`) at `t_end` (s), final position `p` (m, NED) and
    /// ground velocity `v` (m/s, NED); takes the recorded events.
    pub(super) fn result(
        &mut self,
        status: RunStatus,
        reason: Option<String>,
        t_end: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
    ) -> RunResult {
        let tel = self.gnc.telemetry();
        let (wind_true, density_true) = self
            .last_truth
            .map_or((Vector3::repeat(f64::NAN), f64::NAN), |t| {
                (t.wind_ned(), t.density_kg_m3)
            });
        let wind_err = tel.wind_est_ned_m_s - wind_true;
        let nav = self.gnc.navigation();
        let nav_err = match (&self.last_truth, nav.is_initialized()) {
            (Some(t), true) => (nav.position_ned() - t.position_ned_m).xy().norm(),
            _ => f64::NAN,
        };
        let (fixes_used, fixes_rejected) = nav.fix_counts();
        let n = self.ticks.max(1) as f64;
        let mut events = std::mem::take(&mut self.events);
        events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        RunResult {
            status,
            reason,
            landing_north_m: p.x,
            landing_east_m: p.y,
            miss_m: p.x.hypot(p.y),
            flight_time_s: t_end,
            touchdown_vertical_m_s: -frame::climb_rate_m_s(&p, &v),
            touchdown_horizontal_m_s: {
                let down = frame::local_down_ned(&p);
                (v - down * down.dot(&v)).norm()
            },
            deploy_north_m: self.deploy_ned_m.x,
            deploy_east_m: self.deploy_ned_m.y,
            deploy_altitude_m: self.deploy_altitude_m,
            mean_abs_delta_a: self.sum_abs_da / n,
            delta_a_travel: self.travel_da,
            delta_a_saturated_fraction: self.saturated_ticks as f64 / n,
            final_wind_error_m_s: wind_err.x.hypot(wind_err.y),
            final_density_error: tel.density_est_kg_m3 / density_true - 1.0,
            gnc_unreachable: self.unreachable.is_some(),
            gnc_predicted_miss_m: self.unreachable.unwrap_or(f64::NAN),
            final_nav_error_m: nav_err,
            nav_fixes_used: fixes_used,
            nav_fixes_rejected: fixes_rejected,
            brake_fault_detected_s: self.gnc.brake_verdict().map_or(f64::NAN, |v| v.time_s),
            brake_fault_line: self.gnc.brake_verdict().map(|v| v.line.as_str()),
            events,
        }
    }

    /// Records the event of a run that ended without touching down (`kind`: diverged or timed
    /// out) at `time_s` (s) and returns its `reason`, for the run's row.
    pub(super) fn end(&mut self, time_s: f64, kind: EventKind, reason: String) -> String {
        self.event(RunEvent {
            time_s,
            kind,
            detail: reason.clone(),
        });
        reason
    }

    /// Ends a run whose state left the physical range in the step from `t` to `t + h` (s):
    /// `unphysical` says how, None for a non-finite state. The row reports the last good
    /// state, position `p` (m, NED) and ground velocity `v` (m/s, NED), at `t`; the run ends,
    /// in its flight time as in its reason and event, at `t + h`, where it left the range.
    pub(super) fn diverged(
        &mut self,
        t: f64,
        h: f64,
        unphysical: Option<&str>,
        p: Vector3<f64>,
        v: Vector3<f64>,
    ) -> RunResult {
        let how =
            unphysical.map_or_else(|| "non-finite".to_owned(), |u| format!("unphysical ({u})"));
        let reason = format!("state became {how} at t = {:.2} s", t + h);
        let reason = self.end(t + h, EventKind::Diverged, reason);
        self.result(RunStatus::Diverged, Some(reason), t + h, p, v)
    }

    /// Ends a run still flying at `t` (s) = the scenario's `max_time` (s), at position `p`
    /// (m, NED) with ground velocity `v` (m/s, NED).
    pub(super) fn timed_out(
        &mut self,
        t: f64,
        max_time: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
    ) -> RunResult {
        let reason = format!("still flying after {max_time:.0} s");
        let reason = self.end(t, EventKind::Timeout, reason);
        self.result(RunStatus::Timeout, Some(reason), t, p, v)
    }

    /// Ends a run at its ground crossing `c`: records the touchdown, shows an observer that
    /// wants samples the touchdown sample that `sample` builds (state, environment, loads and,
    /// for a multibody vehicle, the canopy pose there), and returns the row; `unreachable` as
    /// for [`Ticker::touchdown`].
    pub(super) fn landed(
        &mut self,
        c: &GroundCrossing,
        unreachable: bool,
        sample: impl FnOnce() -> (SixDofState, EnvSample, AeroOutput, Option<CanopyPose>),
    ) -> RunResult {
        let status = self.touchdown(c.time_s, &c.position_ned_m, unreachable);
        if self.observer.wants_samples() {
            let (state, env, aero, canopy) = sample();
            let telemetry = self.gnc.telemetry();
            self.observer.sample(&Sample {
                time_s: c.time_s,
                altitude_m: c.ground_altitude_m,
                state: &state,
                canopy,
                env: &env,
                aero: &aero,
                command: self.last_cmd,
                phase: self.gnc.phase(),
                telemetry: &telemetry,
            });
        }
        self.result(status, None, c.time_s, c.position_ned_m, c.velocity_ned_m_s)
    }

    /// Records the touchdown at `time_s` (s) and position `p` (m, NED) and returns the run's
    /// status: `unreachable` when the GNC judged the target out of reach at its last tick.
    pub(super) fn touchdown(
        &mut self,
        time_s: f64,
        p: &Vector3<f64>,
        unreachable: bool,
    ) -> RunStatus {
        let miss = p.x.hypot(p.y);
        self.event(RunEvent {
            time_s,
            kind: EventKind::Touchdown,
            detail: format!("landed {miss:.1} m from the target"),
        });
        if unreachable {
            RunStatus::Unreachable
        } else {
            RunStatus::Landed
        }
    }

    /// Records a run event and shows it to the observer.
    pub(super) fn event(&mut self, event: RunEvent) {
        self.observer.event(&event);
        self.events.push(event);
    }
}

/// Where a step touched down on the terrain, interpolated linearly in the height above it.
pub(super) struct GroundCrossing {
    /// Time of the crossing, s.
    pub(super) time_s: f64,
    /// Position there, m (target NED).
    pub(super) position_ned_m: Vector3<f64>,
    /// The velocity handed in, interpolated to the crossing, m/s (target NED).
    pub(super) velocity_ned_m_s: Vector3<f64>,
    /// Elevation of the ground under the crossing, m above the reference sphere: the
    /// touchdown's spherical altitude (0 on a flat map).
    pub(super) ground_altitude_m: f64,
}

impl GroundCrossing {
    /// The touchdown on the terrain of `ground` (the scenario's map, the truth) in a step from
    /// `t` (s) of `h` (s) with spherical altitudes `alt` (m), positions `p` (m, NED) and
    /// velocities `v` (m/s, NED) at its start and end, or None if the end is still above the
    /// ground.
    ///
    /// The test and the interpolation are on the height above the terrain under each end (the
    /// altitude less the map's elevation there), so a run lands on a plateau or a hillside
    /// rather than on the reference sphere; on a flat map the heights are the altitudes, bit
    /// for bit.
    pub(super) fn of_step(
        t: f64,
        h: f64,
        ground: &SurfaceMap,
        alt: (f64, f64),
        p: (&Vector3<f64>, &Vector3<f64>),
        v: (&Vector3<f64>, &Vector3<f64>),
    ) -> Option<Self> {
        let end = ground.height_above_ground_m(alt.1, p.1.x, p.1.y);
        if end > 0.0 {
            return None;
        }
        let start = ground.height_above_ground_m(alt.0, p.0.x, p.0.y);
        // A step that starts on or under the ground (only a deployment below the terrain
        // does: every other step starts where the previous one ended above it) touches down
        // at its start.
        let f = if start > 0.0 {
            crossing_fraction(start, end, 0.0)
        } else {
            0.0
        };
        let position_ned_m = p.0.lerp(p.1, f);
        Some(Self {
            time_s: t + f * h,
            ground_altitude_m: ground.elevation_m(position_ned_m.x, position_ned_m.y),
            position_ned_m,
            velocity_ned_m_s: v.0.lerp(v.1, f),
        })
    }
}

/// The deflections a GNC tick commands.
#[inline]
pub(crate) fn command_of(out: &GncOutput) -> Controls {
    Controls {
        delta_a: out.delta_a,
        delta_s: out.delta_s,
    }
}
