//! Measurement screening: what a flight computer can tell about its own sensors from their
//! readings alone (docs/physics.md section 28). A reading that is not finite is rejected; a
//! noisy sensor whose reading stays bit-identical over [`FROZEN_REPEATS`] ticks has stopped
//! updating (its noise makes a repeat impossible in practice) and is rejected until it changes;
//! a radar altimeter that loses lock while the navigation altitude is well inside its range
//! has failed. The GNC then substitutes what it can ([`Gnc::tick`](super::Gnc::tick)): ground
//! velocity from air data plus the wind estimate, air data from ground velocity minus the
//! wind estimate, altitude from the navigation filter; with neither velocity source it holds
//! the last accepted values and flies straight.

use nalgebra::Vector3;

use crate::sensors::{AltimeterConfig, Measurements, SensorConfig};

/// Consecutive bit-identical readings after the first (0.5 s at 10 Hz) after which a noisy
/// channel is judged frozen.
pub const FROZEN_REPEATS: u32 = 5;

/// A measurement channel the GNC screens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorChannel {
    /// The NED ground-velocity sensor.
    Velocity,
    /// Air data: airspeed, flight-path angle and heading.
    AirData,
    /// The radar altimeter.
    Altimeter,
}

impl SensorChannel {
    /// The snake-case name used in files (`velocity`, `air_data`, `altimeter`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Velocity => "velocity",
            Self::AirData => "air_data",
            Self::Altimeter => "altimeter",
        }
    }
}

/// What the GNC found wrong with a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorFaultKind {
    /// A reading was NaN or infinite.
    NonFinite,
    /// A noisy channel repeated its reading bit for bit for [`FROZEN_REPEATS`] ticks.
    Frozen,
    /// The radar altimeter had no lock while the navigation altitude was inside its range.
    NoLock,
}

impl SensorFaultKind {
    /// The snake-case name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NonFinite => "non_finite",
            Self::Frozen => "frozen",
            Self::NoLock => "no_lock",
        }
    }
}

/// The screening state of one channel.
#[derive(Debug, Clone, Copy)]
struct Channel {
    /// Whether the sensor model the GNC assumes is noisy (only then is a repeat a fault).
    noisy: bool,
    last: [u64; 3],
    seen: bool,
    repeats: u32,
}

impl Channel {
    fn new(noisy: bool) -> Self {
        Self {
            noisy,
            last: [0; 3],
            seen: false,
            repeats: 0,
        }
    }

    /// The fault of the reading `x`, if any (no reading: none, and the repeat count restarts).
    fn judge(&mut self, x: Option<[f64; 3]>) -> Option<SensorFaultKind> {
        let Some(x) = x else {
            self.seen = false;
            self.repeats = 0;
            return None;
        };
        if x.iter().any(|v| !v.is_finite()) {
            self.seen = false;
            self.repeats = 0;
            return Some(SensorFaultKind::NonFinite);
        }
        let bits = x.map(f64::to_bits);
        self.repeats = if self.seen && bits == self.last {
            self.repeats.saturating_add(1)
        } else {
            0
        };
        self.last = bits;
        self.seen = true;
        (self.noisy && self.repeats >= FROZEN_REPEATS).then_some(SensorFaultKind::Frozen)
    }
}

/// A change of a channel's judged state: `active` with the fault found, or cleared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Change {
    pub(super) channel: SensorChannel,
    pub(super) fault: SensorFaultKind,
    pub(super) active: bool,
}

/// The screen of the three channels and the last accepted values.
#[derive(Debug, Clone)]
pub(super) struct Screen {
    velocity: Channel,
    air: Channel,
    altimeter: Channel,
    altimeter_model: AltimeterConfig,
    /// The judged fault of each channel (velocity, air data, altimeter).
    state: [Option<SensorFaultKind>; 3],
    altimeter_ever_locked: bool,
    /// The last accepted (or substituted) ground velocity, m/s NED, and air data (m/s, rad).
    held_velocity: Vector3<f64>,
    held_air: [f64; 3],
    /// Whether the latest tick had no usable velocity source.
    blind: bool,
    /// Whether the latest tick substituted the velocity or the air data.
    substituted: bool,
}

impl Screen {
    /// A screen for the sensors the GNC assumes, `sensors`.
    pub(super) fn new(sensors: &SensorConfig) -> Self {
        let a = sensors.altimeter;
        Self {
            velocity: Channel::new(sensors.velocity_sigma_m_s > 0.0),
            air: Channel::new(
                sensors.airspeed_sigma_m_s > 0.0
                    && sensors.flight_path_sigma_rad > 0.0
                    && sensors.heading_sigma_rad > 0.0,
            ),
            altimeter: Channel::new(a.relative_sigma_high > 0.0 && a.relative_sigma_low > 0.0),
            altimeter_model: a,
            state: [None; 3],
            altimeter_ever_locked: false,
            held_velocity: Vector3::zeros(),
            held_air: [0.0; 3],
            blind: false,
            substituted: false,
        }
    }

    /// Whether the latest tick had neither an accepted velocity nor accepted air data.
    pub(super) fn blind(&self) -> bool {
        self.blind
    }

    /// Whether the latest tick used a substituted velocity or air data (the estimators that
    /// learn from their difference must skip it).
    pub(super) fn substituted(&self) -> bool {
        self.substituted
    }

    /// Screens `m` in place with the current wind estimate `wind_ned_m_s` (m/s NED) and the
    /// navigation altitude `nav_altitude_m` (m) with its 1-sigma `nav_sigma_m` (m): rejected
    /// readings are replaced or removed, and each channel whose judged state changed is
    /// handed to `changed` (in channel order). A tick whose readings are all accepted leaves
    /// `m` unchanged.
    #[inline]
    pub(super) fn screen(
        &mut self,
        m: &mut Measurements,
        wind_ned_m_s: Vector3<f64>,
        nav_altitude_m: f64,
        nav_sigma_m: f64,
        mut changed: impl FnMut(Change),
    ) {
        let v = m.velocity_ned_m_s;
        let velocity = self.velocity.judge(Some([v.x, v.y, v.z]));
        let air = self.air.judge(Some([
            m.airspeed_m_s,
            m.flight_path_angle_rad,
            m.heading_rad,
        ]));
        let mut altimeter = self.altimeter.judge(m.altimeter_m.map(|h| [h, 0.0, 0.0]));
        if m.altimeter_m.is_some() && altimeter.is_none() {
            self.altimeter_ever_locked = true;
        }
        if m.altimeter_m.is_none() {
            if self.lock_expected(nav_altitude_m, nav_sigma_m) {
                altimeter = Some(SensorFaultKind::NoLock);
            } else if self.state[2] == Some(SensorFaultKind::NoLock) {
                // Below or above its range it cannot be judged: the failure stands.
                altimeter = self.state[2];
            }
        }
        let clean = velocity.is_none()
            && air.is_none()
            && altimeter.is_none()
            && self.state == [None; 3]
            && m.nav_fix_ned_m
                .is_none_or(|f| f.iter().all(|c| c.is_finite()));
        if clean {
            self.blind = false;
            self.substituted = false;
            self.held_velocity = v;
            self.held_air = [m.airspeed_m_s, m.flight_path_angle_rad, m.heading_rad];
            return;
        }
        self.repair(m, velocity, air, altimeter, wind_ned_m_s);
        let channels = [
            SensorChannel::Velocity,
            SensorChannel::AirData,
            SensorChannel::Altimeter,
        ];
        for (i, now) in [velocity, air, altimeter].into_iter().enumerate() {
            let before = self.state[i];
            if now == before {
                continue;
            }
            self.state[i] = now;
            let (fault, active) = match (before, now) {
                (_, Some(fault)) => (fault, true),
                (Some(fault), None) => (fault, false),
                (None, None) => continue,
            };
            changed(Change {
                channel: channels[i],
                fault,
                active,
            });
        }
    }

    /// Replaces or removes the rejected readings of `m` (the judged faults of this tick).
    #[cold]
    fn repair(
        &mut self,
        m: &mut Measurements,
        velocity: Option<SensorFaultKind>,
        air: Option<SensorFaultKind>,
        altimeter: Option<SensorFaultKind>,
        wind_ned_m_s: Vector3<f64>,
    ) {
        if altimeter.is_some() {
            m.altimeter_m = None;
        }
        if m.nav_fix_ned_m
            .is_some_and(|f| !f.iter().all(|c| c.is_finite()))
        {
            m.nav_fix_ned_m = None;
            m.nav_fix_time_s = f64::NAN;
        }
        self.blind = velocity.is_some() && air.is_some();
        self.substituted = velocity.is_some() || air.is_some();
        match (velocity.is_some(), air.is_some()) {
            (false, false) => {}
            (true, false) => m.velocity_ned_m_s = m.air_velocity_ned() + wind_ned_m_s,
            (false, true) => set_air(m, m.velocity_ned_m_s - wind_ned_m_s),
            (true, true) => {
                m.velocity_ned_m_s = self.held_velocity;
                [m.airspeed_m_s, m.flight_path_angle_rad, m.heading_rad] = self.held_air;
            }
        }
        self.held_velocity = m.velocity_ned_m_s;
        self.held_air = [m.airspeed_m_s, m.flight_path_angle_rad, m.heading_rad];
    }

    /// Whether an altimeter that has had lock should have it at the navigation altitude
    /// `h` (m, 1-sigma `sigma` m): inside its range by three sigmas and a tenth of the
    /// altitude (its relative noise is a few percent).
    fn lock_expected(&self, h: f64, sigma: f64) -> bool {
        let a = &self.altimeter_model;
        let margin = 3.0 * sigma + 0.1 * h.abs();
        self.altimeter_ever_locked
            && h.is_finite()
            && h - margin > a.min_range_m
            && h + margin < a.max_range_m
    }
}

/// Sets the air data of `m` from the air-relative velocity `a` (m/s NED).
fn set_air(m: &mut Measurements, a: Vector3<f64>) {
    let horizontal = a.x.hypot(a.y);
    m.airspeed_m_s = a.norm();
    m.flight_path_angle_rad = (-a.z).atan2(horizontal);
    m.heading_rad = a.y.atan2(a.x);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measurements(t: f64, k: f64) -> Measurements {
        Measurements {
            time_s: t,
            velocity_ned_m_s: Vector3::new(3.0 + k, 1.0, 2.0),
            airspeed_m_s: 5.0 + k,
            flight_path_angle_rad: -0.4,
            heading_rad: 0.2 + k,
            altimeter_m: Some(2000.0 + k),
            nav_fix_ned_m: None,
            nav_fix_time_s: f64::NAN,
            handover: None,
        }
    }

    #[test]
    fn clean_readings_pass_unchanged_and_a_repeat_is_frozen_after_the_count() {
        let mut s = Screen::new(&SensorConfig::default());
        let w = Vector3::new(1.0, 0.0, 0.0);
        for i in 0..20 {
            let m = measurements(i as f64 * 0.1, i as f64 * 1e-3);
            let mut out = m;
            s.screen(&mut out, w, 2000.0, 10.0, |c| panic!("{c:?}"));
            // Debug text compares NaN fields (no TRN fix) as equal, as bit-identity means.
            assert_eq!(format!("{out:?}"), format!("{m:?}"));
        }
        // The same velocity reading over and over: rejected on the FROZEN_REPEATS-th repeat.
        let mut frozen_at = None;
        for i in 0..10 {
            let mut m = measurements(2.0 + i as f64 * 0.1, 0.1 + i as f64 * 1e-3);
            m.velocity_ned_m_s = Vector3::new(9.0, 9.0, 9.0);
            let mut out = m;
            let mut changes = Vec::new();
            s.screen(&mut out, w, 2000.0, 10.0, |c| changes.push(c));
            if let Some(c) = changes.first() {
                assert_eq!(c.channel, SensorChannel::Velocity);
                assert_eq!((c.fault, c.active), (SensorFaultKind::Frozen, true));
                frozen_at = Some(i);
                // Dead reckoning: air velocity plus the wind estimate.
                let expect = m.air_velocity_ned() + w;
                assert!((out.velocity_ned_m_s - expect).norm() < 1e-12);
            }
        }
        assert_eq!(frozen_at, Some(FROZEN_REPEATS as usize));
    }

    #[test]
    fn nan_air_data_is_replaced_by_velocity_minus_wind_and_lock_loss_in_range_is_a_fault() {
        let mut s = Screen::new(&SensorConfig::default());
        let w = Vector3::new(1.0, -2.0, 0.0);
        let mut m0 = measurements(0.0, 0.0);
        s.screen(&mut m0, w, 2000.0, 10.0, |c| panic!("{c:?}"));
        let mut m = measurements(0.1, 0.01);
        m.airspeed_m_s = f64::NAN;
        m.altimeter_m = None;
        let mut out = m;
        let mut changes = Vec::new();
        s.screen(&mut out, w, 2000.0, 10.0, |c| changes.push(c));
        assert_eq!(changes.len(), 2, "{changes:?}");
        let c = changes[0];
        assert_eq!(c.channel, SensorChannel::AirData);
        assert_eq!((c.fault, c.active), (SensorFaultKind::NonFinite, true));
        // The substituted air velocity reproduces velocity - wind to rounding.
        let a = out.air_velocity_ned();
        assert!((a - (m.velocity_ned_m_s - w)).norm() < 1e-9, "{a}");
        assert_eq!(changes[1].channel, SensorChannel::Altimeter);
        assert_eq!(changes[1].fault, SensorFaultKind::NoLock);
        // Below its range (150 m) no lock is normal: but the failure stands.
        let mut low = measurements(0.2, 0.02);
        low.altimeter_m = None;
        let mut changes = Vec::new();
        s.screen(&mut low, w, 100.0, 10.0, |c| changes.push(c));
        assert!(
            changes
                .iter()
                .all(|c| c.channel != SensorChannel::Altimeter)
        );
    }
}
