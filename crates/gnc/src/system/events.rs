//! What a GNC tick reports besides its commands: phase changes, plans, reachability and sensor
//! state changes.

use super::screen::{SensorChannel, SensorFaultKind};
use crate::guidance::Phase;

/// Why a plan was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplanReason {
    /// First guided tick.
    Initial,
    /// The replanning interval elapsed.
    Interval,
    /// Cross-track error from the plan exceeded its threshold.
    CrossTrack,
    /// Altitude error against the plan exceeded its threshold.
    AltitudeError,
    /// The wind estimate departed from the plan's wind at the current altitude by more than
    /// its threshold.
    WindMismatch,
    /// Homing without a loiter reached the terminal-entry distance: choose the energy
    /// management on arrival.
    TerminalEntry,
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GncEventKind {
    /// The phase changed.
    PhaseChange {
        /// Previous phase.
        from: Phase,
        /// New phase.
        to: Phase,
    },
    /// A new plan was made.
    Replan {
        /// Why.
        reason: ReplanReason,
        /// Its predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// The target was found out of reach: flying to the closest reachable point.
    Unreachable {
        /// Predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// A later plan found the target reachable again.
    Reachable {
        /// Predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// The radar altimeter acquired (true) or lost (false) lock.
    AltimeterLock {
        /// Lock state after the event.
        locked: bool,
    },
    /// TRN fixes stopped arriving (true) or resumed (false).
    NavFixOutage {
        /// Outage state after the event.
        active: bool,
    },
    /// The brake monitor found a line failed (`crate::brake_monitor`): from now on the GNC
    /// steers with the other line alone.
    BrakeFault {
        /// Which line.
        line: crate::brake_monitor::BrakeLine,
        /// The pull it holds, fraction of full deflection.
        held_pull: f64,
    },
    /// The navigation filter rejected a TRN fix whose innovation failed its gate (a false
    /// match).
    NavFixRejected,
    /// The measurement screen judged a sensor faulty (true: its readings are rejected from
    /// now on) or healthy again (false).
    SensorFault {
        /// Which sensor.
        channel: SensorChannel,
        /// What was found (for `active: false`, the fault that cleared).
        fault: SensorFaultKind,
        /// Fault state after the event.
        active: bool,
    },
}

/// An event with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GncEvent {
    /// Time, s.
    pub time_s: f64,
    /// What happened.
    pub kind: GncEventKind,
}
