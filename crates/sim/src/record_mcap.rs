//! MCAP recording of one run for Foxglove: the parafoil in 3-D and every internal signal as
//! a time series, on one simulation clock.
//!
//! # Frames (Foxglove's 3-D panel is Z-up)
//! - `world`: x east, y north, z up, origin at the target. It is the root frame: pick it as
//!   the display frame. The ground plane (the plane tangent to Titan at the target) is z = 0.
//! - `ned`: the simulator's frame (x north, y east, z down at the target), placed in `world` by
//!   one fixed transform on `/tf_static` (a 180 deg turn about the north-east bisector). Every
//!   position in the scene is published in `ned` exactly as the simulator computes it.
//! - `body`: forward-right-down at the solid mass centre B, placed in `ned` on `/tf` at every
//!   recorded tick (translation = position, rotation = attitude).
//!
//! The ground plane is flat: far from the target the real (spherical) surface lies below it
//! by d^2 / (2 R_Titan) (340 m at 42 km), so only the end of the descent sits on it.
//!
//! # Channels
//! Scene (`foxglove.SceneUpdate`):
//! - `/scene/environment`: ground plane sized to the flight and the target; one message at
//!   time 0, written when the run ends.
//! - `/scene/vehicle`: canopy cells, lines and payload in `body`, frame-locked; once.
//! - `/scene/guidance`: the carrot waypoint aimed at and the latest 60 carrots aimed at since
//!   the last replan; at 1 Hz and at phase changes.
//! - `/scene/path`: the whole flown trajectory with the deployment and end points; one message
//!   at the first sample's time, written when the run ends.
//!
//! Frames (`foxglove.FrameTransform`): `/tf_static`, `/tf`. Events (`foxglove.Log`):
//! `/events`. Time series with `titan.*` JSON schemas: see [`TABLES`]. Time-series values are
//! rounded to 7 significant digits; angles are in degrees where the field name says `_deg`
//! (for reading plots), as in the CSV trajectory.
//!
//! Log and publish times are simulation time in nanoseconds since the start of the run on every
//! channel, non-decreasing per channel. Messages are JSON with JSON Schemas, in zstd-compressed
//! chunks.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use gnc::Phase;
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::Vehicle;
use serde::Serialize;
use serde_json::{Value, json};

use crate::Scenario;
use crate::record::RecordError;
use crate::runner::{Observer, RunEvent, Sample, phase_name};

/// Default recording rate, Hz: the default GNC rate, so every tick is recorded.
pub const DEFAULT_RATE_HZ: f64 = 10.0;

/// Topic of the body-frame transform, one message per recorded tick.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the fixed `world` -> `ned` transform, one message.
pub const TOPIC_TF_STATIC: &str = "/tf_static";
/// Topic of the run events ([`RunEvent`]) as `foxglove.Log`.
pub const TOPIC_EVENTS: &str = "/events";
/// Topic of the ground plane and the target.
pub const TOPIC_SCENE_ENVIRONMENT: &str = "/scene/environment";
/// Topic of the vehicle's shape in the body frame.
pub const TOPIC_SCENE_VEHICLE: &str = "/scene/vehicle";
/// Topic of the guidance waypoints (carrots).
pub const TOPIC_SCENE_GUIDANCE: &str = "/scene/guidance";
/// Topic of the flown trajectory line.
pub const TOPIC_SCENE_PATH: &str = "/scene/path";

/// Schema name of a frame transform.
pub const SCHEMA_FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
/// Schema name of a 3-D scene update.
pub const SCHEMA_SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of a log message.
pub const SCHEMA_LOG: &str = "foxglove.Log";

/// Frame names.
const WORLD: &str = "world";
const NED: &str = "ned";
const BODY: &str = "body";

/// Significant digits kept in time-series values: sub-millimetre at 40 km, and far smaller
/// files than full 17-digit doubles.
const SIG_DIGITS: i32 = 7;
/// Spacing of the points of the flown-path line, s.
const PATH_SPACING_S: f64 = 0.5;
/// Longest interval between two guidance-scene messages, s.
const GUIDANCE_PERIOD_S: f64 = 1.0;
/// Most carrots kept in the guidance scene (the latest), so its messages stay small when a
/// plan runs for the whole descent.
const MAX_CARROTS: usize = 60;
/// Tolerance on tick times when deciding whether a tick is due, s (tick times accumulate
/// integration steps and are not exact multiples of the period).
const DUE_EPS_S: f64 = 1e-6;

/// Multiples of a period on the simulation clock, for decimating ticks: a tick is due once it
/// reaches the next multiple (within [`DUE_EPS_S`]), so the mean spacing is the period even
/// when the tick period does not divide it.
#[derive(Debug, Clone, Copy)]
struct TimeGrid {
    period_s: f64,
    /// Index of the next multiple.
    next: u64,
}

impl TimeGrid {
    fn new(period_s: f64) -> Self {
        Self { period_s, next: 0 }
    }

    fn is_due(&self, t_s: f64) -> bool {
        t_s >= self.next as f64 * self.period_s - DUE_EPS_S
    }

    /// Moves past time `t_s` (s): the next due time is the first multiple after it.
    fn pass(&mut self, t_s: f64) {
        let k = ((t_s + DUE_EPS_S) / self.period_s).floor();
        self.next = (k as u64 + 1).max(self.next);
    }
}

// ------------------------------------------------------------------------------------------
// Time-series tables: the schema and the message come from the same field list, so they
// cannot disagree.

/// JSON type of a time-series field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// A number (`null` when not finite).
    Number,
    /// A non-negative integer.
    Integer,
    /// `true` or `false`.
    Boolean,
    /// A string.
    String,
}

impl FieldKind {
    /// The JSON Schema type name.
    pub fn json_type(self) -> &'static str {
        match self {
            Self::Number => "number",
            Self::Integer => "integer",
            Self::Boolean => "boolean",
            Self::String => "string",
        }
    }
}

/// What a field getter sees: the sample and quantities derived from it once per tick.
struct Ctx<'a, 'b> {
    s: &'a Sample<'b>,
    v_ned: Vector3<f64>,
    euler: (f64, f64, f64),
}

enum Val {
    Num(f64),
    Int(u64),
    Bool(bool),
    Str(&'static str),
}

/// One field of a time-series channel.
pub struct Field {
    /// Key in the JSON message (the unit is its suffix).
    pub name: &'static str,
    /// Meaning, unit and frame.
    pub description: &'static str,
    /// JSON type.
    pub kind: FieldKind,
    get: fn(&Ctx<'_, '_>) -> Val,
}

/// A time-series channel: one JSON object per recorded tick.
pub struct Table {
    /// MCAP topic.
    pub topic: &'static str,
    /// Schema name.
    pub schema: &'static str,
    /// What the channel holds.
    pub description: &'static str,
    /// Fields, in message order.
    pub fields: &'static [Field],
}

macro_rules! field {
    ($kind:ident, $name:literal, $desc:literal, |$c:ident| $e:expr) => {
        Field {
            name: $name,
            description: $desc,
            kind: FieldKind::$kind,
            get: |$c: &Ctx<'_, '_>| field!(@wrap $kind, $e),
        }
    };
    (@wrap Number, $e:expr) => { Val::Num($e) };
    (@wrap Integer, $e:expr) => { Val::Int($e) };
    (@wrap Boolean, $e:expr) => { Val::Bool($e) };
    (@wrap String, $e:expr) => { Val::Str($e) };
}

fn phase_index(p: Phase) -> u64 {
    match p {
        Phase::Unguided => 0,
        Phase::Homing => 1,
        Phase::EnergyManagement => 2,
        Phase::TerminalApproach => 3,
        Phase::Flare => 4,
    }
}

fn hypot2(v: &Vector3<f64>) -> f64 {
    v.x.hypot(v.y)
}

const STATE_FIELDS: &[Field] = &[
    field!(
        Number,
        "north_m",
        "Position of the mass centre B, m north of the target (NED)",
        |c| c.s.state.position_ned_m.x
    ),
    field!(
        Number,
        "east_m",
        "Position of B, m east of the target (NED)",
        |c| c.s.state.position_ned_m.y
    ),
    field!(
        Number,
        "down_m",
        "Position of B, m down from the target's tangent plane (NED)",
        |c| c.s.state.position_ned_m.z
    ),
    field!(
        Number,
        "altitude_m",
        "Altitude above the reference sphere, m",
        |c| c.s.altitude_m
    ),
    field!(
        Number,
        "vel_north_m_s",
        "Ground velocity, north component, m/s (NED)",
        |c| c.v_ned.x
    ),
    field!(
        Number,
        "vel_east_m_s",
        "Ground velocity, east component, m/s (NED)",
        |c| c.v_ned.y
    ),
    field!(
        Number,
        "vel_down_m_s",
        "Ground velocity, down component, m/s (NED)",
        |c| c.v_ned.z
    ),
    field!(
        Number,
        "ground_speed_m_s",
        "Horizontal ground speed, m/s",
        |c| hypot2(&c.v_ned)
    ),
    field!(
        Number,
        "roll_deg",
        "Roll angle (ZYX Euler, body relative to NED), deg",
        |c| c.euler.0.to_degrees()
    ),
    field!(Number, "pitch_deg", "Pitch angle (ZYX Euler), deg", |c| c
        .euler
        .1
        .to_degrees()),
    field!(
        Number,
        "yaw_deg",
        "Yaw angle (ZYX Euler), deg from north",
        |c| c.euler.2.to_degrees()
    ),
    field!(Number, "p_deg_s", "Roll rate p, body frame, deg/s", |c| c
        .s
        .state
        .rates_body_rad_s
        .x
        .to_degrees()),
    field!(Number, "q_deg_s", "Pitch rate q, body frame, deg/s", |c| c
        .s
        .state
        .rates_body_rad_s
        .y
        .to_degrees()),
    field!(Number, "r_deg_s", "Yaw rate r, body frame, deg/s", |c| c
        .s
        .state
        .rates_body_rad_s
        .z
        .to_degrees()),
    field!(
        Number,
        "airspeed_m_s",
        "Air-relative speed of the canopy centroid, m/s",
        |c| c.s.aero.airspeed_m_s
    ),
    field!(
        Number,
        "alpha_deg",
        "Canopy angle of attack (from the chord, rigging included), deg",
        |c| c.s.aero.alpha_rad.to_degrees()
    ),
    field!(
        Number,
        "beta_deg",
        "Canopy sideslip (positive: air from the right), deg",
        |c| c.s.aero.beta_rad.to_degrees()
    ),
    field!(
        Number,
        "dynamic_pressure_pa",
        "Dynamic pressure at the canopy, Pa",
        |c| c.s.aero.dynamic_pressure_pa
    ),
    field!(
        Number,
        "delta_a",
        "Actual asymmetric trailing-edge deflection, fraction of full",
        |c| c.s.state.deflection.delta_a
    ),
    field!(
        Number,
        "delta_s",
        "Actual symmetric trailing-edge deflection, fraction of full",
        |c| c.s.state.deflection.delta_s
    ),
];

const AERO_FIELDS: &[Field] = &[
    field!(
        Number,
        "force_x_n",
        "Total aerodynamic force, body x (forward), N",
        |c| c.s.aero.force_body_n.x
    ),
    field!(
        Number,
        "force_y_n",
        "Total aerodynamic force, body y (right), N",
        |c| c.s.aero.force_body_n.y
    ),
    field!(
        Number,
        "force_z_n",
        "Total aerodynamic force, body z (down), N",
        |c| c.s.aero.force_body_n.z
    ),
    field!(
        Number,
        "moment_x_n_m",
        "Total aerodynamic moment about B, body x, N m",
        |c| c.s.aero.moment_body_n_m.x
    ),
    field!(
        Number,
        "moment_y_n_m",
        "Total aerodynamic moment about B, body y, N m",
        |c| c.s.aero.moment_body_n_m.y
    ),
    field!(
        Number,
        "moment_z_n_m",
        "Total aerodynamic moment about B, body z, N m",
        |c| c.s.aero.moment_body_n_m.z
    ),
    field!(
        Number,
        "canopy_force_x_n",
        "Canopy force (lines and inlet included), body x, N",
        |c| c.s.aero.canopy_force_body_n.x
    ),
    field!(Number, "canopy_force_y_n", "Canopy force, body y, N", |c| c
        .s
        .aero
        .canopy_force_body_n
        .y),
    field!(Number, "canopy_force_z_n", "Canopy force, body z, N", |c| c
        .s
        .aero
        .canopy_force_body_n
        .z),
    field!(
        Number,
        "canopy_moment_x_n_m",
        "Canopy moment about its centroid K, body x, N m",
        |c| c.s.aero.canopy_moment_n_m.x
    ),
    field!(
        Number,
        "canopy_moment_y_n_m",
        "Canopy moment about K, body y, N m",
        |c| c.s.aero.canopy_moment_n_m.y
    ),
    field!(
        Number,
        "canopy_moment_z_n_m",
        "Canopy moment about K, body z, N m",
        |c| c.s.aero.canopy_moment_n_m.z
    ),
    field!(
        Number,
        "payload_force_x_n",
        "Payload drag, body x, N",
        |c| c.s.aero.payload_force_body_n.x
    ),
    field!(
        Number,
        "payload_force_y_n",
        "Payload drag, body y, N",
        |c| c.s.aero.payload_force_body_n.y
    ),
    field!(
        Number,
        "payload_force_z_n",
        "Payload drag, body z, N",
        |c| c.s.aero.payload_force_body_n.z
    ),
];

const ENV_FIELDS: &[Field] = &[
    field!(
        Number,
        "density_kg_m3",
        "True air density at the vehicle, kg/m^3",
        |c| c.s.env.density_kg_m3
    ),
    field!(
        Number,
        "wind_north_m_s",
        "True wind, north component, m/s (NED)",
        |c| c.s.env.wind_ned_m_s.x
    ),
    field!(
        Number,
        "wind_east_m_s",
        "True wind, east component, m/s (NED)",
        |c| c.s.env.wind_ned_m_s.y
    ),
    field!(
        Number,
        "wind_down_m_s",
        "True wind, down component, m/s (NED)",
        |c| c.s.env.wind_ned_m_s.z
    ),
    field!(
        Number,
        "wind_speed_m_s",
        "True horizontal wind speed, m/s",
        |c| hypot2(&c.s.env.wind_ned_m_s)
    ),
    field!(
        Number,
        "gravity_m_s2",
        "Magnitude of the gravitational acceleration, m/s^2",
        |c| c.s.env.gravity_ned_m_s2.norm()
    ),
];

const GUIDANCE_FIELDS: &[Field] = &[
    field!(String, "phase", "Guidance phase", |c| phase_name(c.s.phase)),
    field!(
        Integer,
        "phase_index",
        "Guidance phase as a number: 0 unguided, 1 homing, 2 energy management, 3 terminal approach, 4 flare",
        |c| phase_index(c.s.phase)
    ),
    field!(
        Number,
        "heading_cmd_deg",
        "Commanded air heading, deg from north",
        |c| c.s.telemetry.heading_cmd_rad.to_degrees()
    ),
    field!(
        Number,
        "heading_meas_deg",
        "Measured air heading, deg from north",
        |c| c.s.telemetry.heading_meas_rad.to_degrees()
    ),
    field!(
        Number,
        "heading_true_deg",
        "True air heading, deg from north",
        |c| c.s.telemetry.heading_true_rad.to_degrees()
    ),
    field!(
        Number,
        "course_cmd_deg",
        "Commanded ground course, deg from north",
        |c| c.s.telemetry.course_cmd_rad.to_degrees()
    ),
    field!(
        Number,
        "delta_a_cmd",
        "Commanded asymmetric deflection, fraction of full",
        |c| c.s.command.delta_a
    ),
    field!(
        Number,
        "delta_s_cmd",
        "Commanded symmetric deflection, fraction of full",
        |c| c.s.command.delta_s
    ),
    field!(
        Number,
        "distance_est_m",
        "Estimated horizontal distance to the target, m",
        |c| c.s.telemetry.distance_est_m
    ),
    field!(
        Number,
        "distance_true_m",
        "True horizontal distance to the target, m",
        |c| hypot2(&c.s.state.position_ned_m)
    ),
    field!(
        Number,
        "energy_excess_m",
        "Excess glide distance from the estimates, m",
        |c| c.s.telemetry.energy_excess_m
    ),
    field!(Integer, "plan_count", "Plans made so far", |c| u64::from(
        c.s.telemetry.plan_count
    )),
    field!(
        Number,
        "planning_glide_ratio",
        "Glide ratio the planner uses",
        |c| c.s.telemetry.planning_glide_ratio
    ),
    field!(
        Number,
        "carrot_north_m",
        "Waypoint aimed at, m north of the target (null when none)",
        |c| c.s.telemetry.carrot.map_or(f64::NAN, |w| w.north_m)
    ),
    field!(
        Number,
        "carrot_east_m",
        "Waypoint aimed at, m east of the target (null when none)",
        |c| c.s.telemetry.carrot.map_or(f64::NAN, |w| w.east_m)
    ),
    field!(
        Number,
        "carrot_altitude_m",
        "Planned altitude at the waypoint aimed at, m (null when none)",
        |c| c.s.telemetry.carrot.map_or(f64::NAN, |w| w.altitude_m)
    ),
];

const ESTIMATE_FIELDS: &[Field] = &[
    field!(
        Number,
        "wind_est_north_m_s",
        "Estimated wind, north, m/s",
        |c| c.s.telemetry.wind_est_ned_m_s.x
    ),
    field!(
        Number,
        "wind_est_east_m_s",
        "Estimated wind, east, m/s",
        |c| c.s.telemetry.wind_est_ned_m_s.y
    ),
    field!(
        Number,
        "wind_true_north_m_s",
        "True wind, north, m/s",
        |c| c.s.env.wind_ned_m_s.x
    ),
    field!(Number, "wind_true_east_m_s", "True wind, east, m/s", |c| c
        .s
        .env
        .wind_ned_m_s
        .y),
    field!(
        Number,
        "wind_sample_north_m_s",
        "Latest raw wind sample (eq. 9), north, m/s",
        |c| c.s.telemetry.wind_sample_ned_m_s.x
    ),
    field!(
        Number,
        "wind_sample_east_m_s",
        "Latest raw wind sample (eq. 9), east, m/s",
        |c| c.s.telemetry.wind_sample_ned_m_s.y
    ),
    field!(
        Number,
        "wind_error_m_s",
        "Horizontal wind-estimate error |estimate - truth|, m/s",
        |c| hypot2(&(c.s.telemetry.wind_est_ned_m_s - c.s.env.wind_ned_m_s))
    ),
    field!(
        Number,
        "density_est_kg_m3",
        "Estimated air density, kg/m^3",
        |c| c.s.telemetry.density_est_kg_m3
    ),
    field!(
        Number,
        "density_true_kg_m3",
        "True air density, kg/m^3",
        |c| c.s.env.density_kg_m3
    ),
    field!(
        Number,
        "density_ratio",
        "Estimated over true density",
        |c| c.s.telemetry.density_est_kg_m3 / c.s.env.density_kg_m3
    ),
];

const SENSOR_FIELDS: &[Field] = &[
    field!(
        Boolean,
        "altimeter_locked",
        "Whether the radar altimeter had lock this tick",
        |c| c.s.telemetry.altimeter_locked
    ),
    field!(Number, "altitude_est_m", "Estimated altitude, m", |c| c
        .s
        .telemetry
        .altitude_est_m),
    field!(Number, "altitude_true_m", "True altitude, m", |c| c
        .s
        .altitude_m),
    field!(
        Number,
        "altitude_error_m",
        "Altitude estimate minus truth, m",
        |c| c.s.telemetry.altitude_est_m - c.s.altitude_m
    ),
    field!(
        Boolean,
        "nav_fix_received",
        "Whether a terrain-relative navigation fix arrived this tick",
        |c| c.s.telemetry.nav_fix_received
    ),
    field!(
        Number,
        "nav_north_m",
        "Estimated position, m north of the target",
        |c| c.s.telemetry.position_est_ned_m.x
    ),
    field!(
        Number,
        "nav_east_m",
        "Estimated position, m east of the target",
        |c| c.s.telemetry.position_est_ned_m.y
    ),
    field!(
        Number,
        "nav_error_m",
        "Horizontal navigation error |estimate - truth|, m",
        |c| hypot2(&(c.s.telemetry.position_est_ned_m - c.s.state.position_ned_m))
    ),
    field!(
        Number,
        "nav_sigma_north_m",
        "1-sigma of the navigation estimate, north, m",
        |c| c.s.telemetry.nav_sigma_m[0]
    ),
    field!(
        Number,
        "nav_sigma_east_m",
        "1-sigma of the navigation estimate, east, m",
        |c| c.s.telemetry.nav_sigma_m[1]
    ),
    field!(
        Number,
        "nav_sigma_altitude_m",
        "1-sigma of the navigation estimate, altitude, m",
        |c| c.s.telemetry.nav_sigma_m[2]
    ),
    field!(
        Number,
        "vel_meas_north_m_s",
        "Measured ground velocity, north, m/s",
        |c| c.s.telemetry.velocity_meas_ned_m_s.x
    ),
    field!(
        Number,
        "vel_meas_east_m_s",
        "Measured ground velocity, east, m/s",
        |c| c.s.telemetry.velocity_meas_ned_m_s.y
    ),
    field!(
        Number,
        "vel_meas_down_m_s",
        "Measured ground velocity, down, m/s",
        |c| c.s.telemetry.velocity_meas_ned_m_s.z
    ),
    field!(
        Integer,
        "calibration_samples",
        "Straight-flight samples accepted by the glide calibration",
        |c| c.s.telemetry.calibration_samples
    ),
];

/// The time-series channels, one message per recorded tick each.
pub const TABLES: &[Table] = &[
    Table {
        topic: "/truth/state",
        schema: "titan.TruthState",
        description: "6-DOF truth state and air data",
        fields: STATE_FIELDS,
    },
    Table {
        topic: "/truth/aero",
        schema: "titan.AeroLoads",
        description: "Aerodynamic forces and moments, body frame",
        fields: AERO_FIELDS,
    },
    Table {
        topic: "/truth/environment",
        schema: "titan.Environment",
        description: "Environment at the vehicle",
        fields: ENV_FIELDS,
    },
    Table {
        topic: "/gnc/guidance",
        schema: "titan.Guidance",
        description: "Guidance phase, headings, commands and distance to the target",
        fields: GUIDANCE_FIELDS,
    },
    Table {
        topic: "/gnc/estimates",
        schema: "titan.Estimates",
        description: "Wind and density estimates next to the truth",
        fields: ESTIMATE_FIELDS,
    },
    Table {
        topic: "/gnc/sensors",
        schema: "titan.Sensors",
        description: "Altimeter, navigation fixes and the navigation estimate",
        fields: SENSOR_FIELDS,
    },
];

/// JSON Schema of a time-series table.
pub fn table_schema(table: &Table) -> Value {
    let mut props = serde_json::Map::new();
    for f in table.fields {
        let ty = if f.kind == FieldKind::Number {
            json!(["number", "null"])
        } else {
            json!(f.kind.json_type())
        };
        props.insert(
            f.name.to_owned(),
            json!({"type": ty, "description": f.description}),
        );
    }
    let required: Vec<&str> = table.fields.iter().map(|f| f.name).collect();
    json!({
        "title": table.schema,
        "description": table.description,
        "type": "object",
        "properties": props,
        "required": required,
    })
}

// ------------------------------------------------------------------------------------------
// JSON writing.

/// Rounds `x` to `digits` significant digits (non-finite and zero unchanged).
fn round_sig(x: f64, digits: i32) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    if !(-300..=300).contains(&p) {
        x
    } else if p >= 0 {
        let f = 10f64.powi(p);
        (x * f).round() / f
    } else {
        let f = 10f64.powi(-p);
        (x / f).round() * f
    }
}

fn push_json_number(out: &mut String, x: f64) {
    if x.is_finite() {
        let r = round_sig(x, SIG_DIGITS);
        // `{}` never uses an exponent: 1e-20 would take 24 characters.
        if r != 0.0 && !(1e-4..1e15).contains(&r.abs()) {
            let _ = write!(out, "{r:e}");
        } else {
            let _ = write!(out, "{r}");
        }
    } else {
        out.push_str("null");
    }
}

fn push_json_str(out: &mut String, s: &str) {
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn write_table_message(out: &mut String, table: &Table, ctx: &Ctx<'_, '_>) {
    out.clear();
    out.push('{');
    for (i, f) in table.fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_json_str(out, f.name);
        out.push(':');
        match (f.get)(ctx) {
            Val::Num(x) => push_json_number(out, x),
            Val::Int(n) => {
                let _ = write!(out, "{n}");
            }
            Val::Bool(b) => out.push_str(if b { "true" } else { "false" }),
            Val::Str(s) => push_json_str(out, s),
        }
    }
    out.push('}');
}

// ------------------------------------------------------------------------------------------
// Foxglove well-known messages (JSON encoding) and their schemas.

#[derive(Serialize, Clone, Copy)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn from_ns(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
struct V3 {
    x: f64,
    y: f64,
    z: f64,
}

fn v3(v: &Vector3<f64>) -> V3 {
    V3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

#[derive(Serialize, Clone, Copy)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

fn quat(q: &UnitQuaternion<f64>) -> Quat {
    let c = q.coords;
    Quat {
        x: c[0],
        y: c[1],
        z: c[2],
        w: c[3],
    }
}

/// `q` with components rounded to 1e-7 (a 1e-7 rad attitude error: invisible, and the
/// noise digits would only cost file size).
fn quat_rounded(q: &UnitQuaternion<f64>) -> Quat {
    let c = q.coords;
    Quat {
        x: round_to(c[0], 1e-7),
        y: round_to(c[1], 1e-7),
        z: round_to(c[2], 1e-7),
        w: round_to(c[3], 1e-7),
    }
}

/// `p` rounded to centimetres: scene positions need no more, and size counts (a 60-point
/// guidance scene at 1 Hz).
fn to_cm(p: V3) -> V3 {
    V3 {
        x: round_to(p.x, 1e-2),
        y: round_to(p.y, 1e-2),
        z: round_to(p.z, 1e-2),
    }
}

/// `x` rounded to a multiple of `step` (a power of ten below 1).
fn round_to(x: f64, step: f64) -> f64 {
    let inv = (1.0 / step).round();
    (x * inv).round() / inv
}

const IDENTITY: Quat = Quat {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

#[derive(Serialize, Clone, Copy)]
struct Pose {
    position: V3,
    orientation: Quat,
}

fn at(p: &Vector3<f64>) -> Pose {
    Pose {
        position: v3(p),
        orientation: IDENTITY,
    }
}

#[derive(Serialize, Clone, Copy)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

#[derive(Serialize)]
struct Shape {
    pose: Pose,
    size: V3,
    color: Color,
}

#[derive(Serialize)]
struct Cylinder {
    pose: Pose,
    size: V3,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

#[derive(Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    pose: Pose,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<V3>,
    color: Color,
    colors: [Color; 0],
    indices: [u32; 0],
}

const LINE_STRIP: u8 = 0;
const LINE_LIST: u8 = 2;

fn line(kind: u8, points: Vec<V3>, thickness_px: f64, color: Color) -> Line {
    Line {
        kind,
        pose: at(&Vector3::zeros()),
        thickness: thickness_px,
        scale_invariant: true,
        points,
        color,
        colors: [],
        indices: [],
    }
}

#[derive(Serialize)]
struct Text {
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: String,
}

fn label(p: &Vector3<f64>, text: &str, color: Color) -> Text {
    Text {
        pose: at(p),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color,
        text: text.to_owned(),
    }
}

#[derive(Serialize)]
struct KeyValue {
    key: String,
    value: String,
}

#[derive(Serialize)]
struct Entity {
    timestamp: Time,
    frame_id: &'static str,
    id: &'static str,
    lifetime: Time,
    frame_locked: bool,
    metadata: Vec<KeyValue>,
    arrows: [u8; 0],
    cubes: Vec<Shape>,
    spheres: Vec<Shape>,
    cylinders: Vec<Cylinder>,
    lines: Vec<Line>,
    triangles: [u8; 0],
    texts: Vec<Text>,
    models: [u8; 0],
}

impl Entity {
    fn new(ns: u64, frame_id: &'static str, id: &'static str) -> Self {
        Self {
            timestamp: Time::from_ns(ns),
            frame_id,
            id,
            lifetime: Time::from_ns(0),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: [],
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: Vec::new(),
            models: [],
        }
    }
}

#[derive(Serialize)]
struct SceneUpdate {
    deletions: [u8; 0],
    entities: Vec<Entity>,
}

#[derive(Serialize)]
struct FrameTransform {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: V3,
    rotation: Quat,
}

#[derive(Serialize)]
struct Log<'a> {
    timestamp: Time,
    level: u8,
    message: &'a str,
    name: &'a str,
    file: &'a str,
    line: u32,
}

fn s_time() -> Value {
    json!({"type": "object", "title": "time", "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}},
        "required": ["sec", "nsec"]})
}

fn s_duration() -> Value {
    json!({"type": "object", "title": "duration", "properties": {
        "sec": {"type": "integer"},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}},
        "required": ["sec", "nsec"]})
}

fn s_vec3(title: &str) -> Value {
    json!({"title": title, "type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
        "required": ["x", "y", "z"]})
}

fn s_quat() -> Value {
    json!({"title": "foxglove.Quaternion", "type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"},
        "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]})
}

fn s_pose() -> Value {
    json!({"title": "foxglove.Pose", "type": "object", "properties": {
        "position": s_vec3("foxglove.Vector3"), "orientation": s_quat()},
        "required": ["position", "orientation"]})
}

fn s_color() -> Value {
    json!({"title": "foxglove.Color", "type": "object", "properties": {
        "r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"},
        "a": {"type": "number"}}, "required": ["r", "g", "b", "a"]})
}

fn s_object(title: &str, props: Value) -> Value {
    let required: Vec<String> = props
        .as_object()
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    json!({"title": title, "type": "object", "properties": props, "required": required})
}

fn s_array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

/// JSON Schema of `foxglove.FrameTransform` (Foxglove's well-known schema).
pub fn frame_transform_schema() -> Value {
    s_object(
        SCHEMA_FRAME_TRANSFORM,
        json!({
            "timestamp": s_time(),
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": s_vec3("foxglove.Vector3"),
            "rotation": s_quat(),
        }),
    )
}

/// JSON Schema of `foxglove.Log` (Foxglove's well-known schema; levels 0 unknown, 1 debug,
/// 2 info, 3 warning, 4 error, 5 fatal).
pub fn log_schema() -> Value {
    let levels: Vec<Value> = ["UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"]
        .iter()
        .enumerate()
        .map(|(i, t)| json!({"title": t, "const": i}))
        .collect();
    s_object(
        SCHEMA_LOG,
        json!({
            "timestamp": s_time(),
            "level": {"title": "foxglove.LogLevel", "oneOf": levels},
            "message": {"type": "string"},
            "name": {"type": "string"},
            "file": {"type": "string"},
            "line": {"type": "integer", "minimum": 0},
        }),
    )
}

/// JSON Schema of `foxglove.SceneUpdate` (Foxglove's well-known schema; triangle lists and
/// models, which this recorder never sends, are left unspecified).
pub fn scene_update_schema() -> Value {
    let shape = |title: &str| {
        s_object(
            title,
            json!({"pose": s_pose(), "size": s_vec3("foxglove.Vector3"), "color": s_color()}),
        )
    };
    let line_types: Vec<Value> = ["LINE_STRIP", "LINE_LOOP", "LINE_LIST"]
        .iter()
        .enumerate()
        .map(|(i, t)| json!({"title": t, "const": i}))
        .collect();
    let entity = s_object(
        "foxglove.SceneEntity",
        json!({
            "timestamp": s_time(),
            "frame_id": {"type": "string"},
            "id": {"type": "string"},
            "lifetime": s_duration(),
            "frame_locked": {"type": "boolean"},
            "metadata": s_array(s_object("foxglove.KeyValuePair",
                json!({"key": {"type": "string"}, "value": {"type": "string"}}))),
            "arrows": s_array(s_object("foxglove.ArrowPrimitive", json!({
                "pose": s_pose(), "shaft_length": {"type": "number"},
                "shaft_diameter": {"type": "number"}, "head_length": {"type": "number"},
                "head_diameter": {"type": "number"}, "color": s_color()}))),
            "cubes": s_array(shape("foxglove.CubePrimitive")),
            "spheres": s_array(shape("foxglove.SpherePrimitive")),
            "cylinders": s_array(s_object("foxglove.CylinderPrimitive", json!({
                "pose": s_pose(), "size": s_vec3("foxglove.Vector3"),
                "bottom_scale": {"type": "number"}, "top_scale": {"type": "number"},
                "color": s_color()}))),
            "lines": s_array(s_object("foxglove.LinePrimitive", json!({
                "type": {"title": "foxglove.LineType", "oneOf": line_types},
                "pose": s_pose(), "thickness": {"type": "number"},
                "scale_invariant": {"type": "boolean"},
                "points": s_array(s_vec3("foxglove.Point3")),
                "color": s_color(), "colors": s_array(s_color()),
                "indices": s_array(json!({"type": "integer", "minimum": 0}))}))),
            "triangles": s_array(json!({"title": "foxglove.TriangleListPrimitive", "type": "object"})),
            "texts": s_array(s_object("foxglove.TextPrimitive", json!({
                "pose": s_pose(), "billboard": {"type": "boolean"},
                "font_size": {"type": "number"}, "scale_invariant": {"type": "boolean"},
                "color": s_color(), "text": {"type": "string"}}))),
            "models": s_array(json!({"title": "foxglove.ModelPrimitive", "type": "object"})),
        }),
    );
    let deletion = s_object(
        "foxglove.SceneEntityDeletion",
        json!({
            "timestamp": s_time(),
            "type": {"title": "foxglove.SceneEntityDeletionType", "oneOf": [
                {"title": "MATCHING_ID", "const": 0}, {"title": "ALL", "const": 1}]},
            "id": {"type": "string"},
        }),
    );
    s_object(
        SCHEMA_SCENE_UPDATE,
        json!({"deletions": s_array(deletion), "entities": s_array(entity)}),
    )
}

/// Rotation taking NED vectors to `world` (east-north-up) vectors: 180 deg about the
/// north-east bisector (north -> y, east -> x, down -> -z).
fn world_from_ned() -> UnitQuaternion<f64> {
    let axis = nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0));
    UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI)
}

// ------------------------------------------------------------------------------------------
// The recorder.

/// Simulation time in s to an MCAP log time in ns (times before 0 clamp to 0).
pub fn time_ns(time_s: f64) -> u64 {
    (time_s * 1e9).round().max(0.0) as u64
}

struct ChannelIds {
    tf: u16,
    tf_static: u16,
    events: u16,
    scene_env: u16,
    scene_vehicle: u16,
    scene_guidance: u16,
    scene_path: u16,
    tables: Vec<u16>,
}

/// Writes one run as an MCAP file for Foxglove (see the module docs for frames and channels).
///
/// The file is written under a temporary name in the same folder and renamed into place by
/// [`McapRecorder::finish`]; dropping the recorder unfinished (or a failed finish) removes
/// the temporary file, so a failed run never leaves a half-written recording.
pub struct McapRecorder {
    path: PathBuf,
    temp: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    ids: ChannelIds,
    /// The recording rate's grid of simulation times.
    sample_grid: TimeGrid,
    force_next: bool,
    /// Last log time written per channel id, ns (clamps keep every channel non-decreasing).
    last_ns: BTreeMap<u16, u64>,
    sequence: u32,
    buf: String,
    error: Option<String>,
    first_ns: Option<u64>,
    first_altitude_m: f64,
    path_points: Vec<V3>,
    /// The path's grid: it keeps the mean spacing at PATH_SPACING_S for tick periods that do
    /// not divide it.
    path_grid: TimeGrid,
    carrots: Vec<V3>,
    last_carrot: Option<V3>,
    last_phase: Option<Phase>,
    last_guidance_s: f64,
    samples: u64,
}

impl McapRecorder {
    /// Opens `path` (under a temporary name until [`Self::finish`]) and writes the static
    /// scene: the `world` -> `ned` frame and the shape of `scenario`'s vehicle.
    /// Samples are kept every `1 / rate_hz` s of simulation time (every GNC tick when
    /// `rate_hz` is at least the GNC rate), plus the touchdown sample.
    ///
    /// # Errors
    /// A non-positive or non-finite `rate_hz`, a vehicle the model rejects, or a file that
    /// cannot be created (e.g. a missing or read-only folder): before any simulation work.
    pub fn create(path: &Path, scenario: &Scenario, rate_hz: f64) -> Result<Self, RecordError> {
        let fail = |message: String| RecordError {
            path: path.to_path_buf(),
            message,
        };
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(fail(format!(
                "the recording rate must be a positive number of Hz, got {rate_hz}"
            )));
        }
        let vehicle = Vehicle::new(&scenario.vehicle).map_err(|e| fail(e.to_string()))?;
        let name = path
            .file_name()
            .ok_or_else(|| fail("not a file name".to_owned()))?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.partial", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let file = File::create(&temp).map_err(|e| fail(e.to_string()))?;
        let mut rec = Self {
            path: path.to_path_buf(),
            temp,
            writer: None,
            ids: ChannelIds {
                tf: 0,
                tf_static: 0,
                events: 0,
                scene_env: 0,
                scene_vehicle: 0,
                scene_guidance: 0,
                scene_path: 0,
                tables: Vec::new(),
            },
            sample_grid: TimeGrid::new(1.0 / rate_hz),
            force_next: false,
            last_ns: BTreeMap::new(),
            sequence: 0,
            buf: String::with_capacity(1024),
            error: None,
            first_ns: None,
            first_altitude_m: f64::NAN,
            path_points: Vec::new(),
            path_grid: TimeGrid::new(PATH_SPACING_S),
            carrots: Vec::new(),
            last_carrot: None,
            last_phase: None,
            last_guidance_s: f64::NEG_INFINITY,
            samples: 0,
        };
        // From here on, dropping `rec` on error removes the temporary file.
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .profile("")
            .library(concat!("titan-sim ", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|e| fail(e.to_string()))?;
        rec.writer = Some(writer);
        rec.declare_channels().map_err(|e| fail(e.to_string()))?;
        rec.write_static(scenario, &vehicle)
            .map_err(|e| fail(e.to_string()))?;
        Ok(rec)
    }

    fn declare_channels(&mut self) -> mcap::McapResult<()> {
        let w = self.writer.as_mut().expect("writer open");
        let meta = BTreeMap::new();
        let mut schema = |name: &str, value: &Value| -> mcap::McapResult<u16> {
            let data = serde_json::to_vec(value).expect("a JSON value serialises");
            w.add_schema(name, "jsonschema", &data)
        };
        let tf = schema(SCHEMA_FRAME_TRANSFORM, &frame_transform_schema())?;
        let scene = schema(SCHEMA_SCENE_UPDATE, &scene_update_schema())?;
        let log = schema(SCHEMA_LOG, &log_schema())?;
        let mut table_schemas = Vec::new();
        for t in TABLES {
            table_schemas.push(schema(t.schema, &table_schema(t))?);
        }
        let mut channel = |schema: u16, topic: &str| w.add_channel(schema, topic, "json", &meta);
        self.ids.tf_static = channel(tf, TOPIC_TF_STATIC)?;
        self.ids.tf = channel(tf, TOPIC_TF)?;
        self.ids.scene_env = channel(scene, TOPIC_SCENE_ENVIRONMENT)?;
        self.ids.scene_vehicle = channel(scene, TOPIC_SCENE_VEHICLE)?;
        self.ids.scene_guidance = channel(scene, TOPIC_SCENE_GUIDANCE)?;
        self.ids.scene_path = channel(scene, TOPIC_SCENE_PATH)?;
        self.ids.events = channel(log, TOPIC_EVENTS)?;
        for (t, s) in TABLES.iter().zip(table_schemas) {
            let id = channel(s, t.topic)?;
            self.ids.tables.push(id);
        }
        Ok(())
    }

    /// Writes `data` on `channel` at `ns` (clamped to the channel's last time).
    fn put(&mut self, channel: u16, ns: u64, data: &[u8]) -> mcap::McapResult<()> {
        let last = self.last_ns.entry(channel).or_insert(0);
        let ns = ns.max(*last);
        *last = ns;
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .as_mut()
            .expect("writer open")
            .write_to_known_channel(&header, data)
    }

    fn put_json<T: Serialize>(&mut self, channel: u16, ns: u64, msg: &T) -> mcap::McapResult<()> {
        let data = serde_json::to_vec(msg).expect("recorder messages serialise");
        self.put(channel, ns, &data)
    }

    fn write_static(&mut self, scenario: &Scenario, vehicle: &Vehicle) -> mcap::McapResult<()> {
        let t0 = Time::from_ns(0);
        self.put_json(
            self.ids.tf_static,
            0,
            &FrameTransform {
                timestamp: t0,
                parent_frame_id: WORLD,
                child_frame_id: NED,
                translation: v3(&Vector3::zeros()),
                rotation: quat(&world_from_ned()),
            },
        )?;

        // The vehicle in the body frame: canopy cells along the arc of the lines, the lines,
        // the payload box, and markers at B (origin) and the canopy centroid K.
        let c = &scenario.vehicle.canopy;
        let p = &scenario.vehicle.payload;
        let q_point = vehicle.r_confluence_m();
        let cells = 7;
        let rigging = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), c.rigging_rad);
        let mut body = Entity::new(0, BODY, "vehicle");
        body.frame_locked = true;
        let mut rigging_lines = Vec::new();
        for i in 0..cells {
            // The model's canopy: an arc of length b and radius b / (2 eps) whose apex is
            // one line length above the confluence point (parafoil-dyn `CanopyShape`).
            let along = c.span_m * ((i as f64 + 0.5) / cells as f64 - 0.5);
            let (theta, y, sag) = if c.anhedral_rad > 1e-6 {
                let radius = c.span_m / (2.0 * c.anhedral_rad);
                let theta = along / radius;
                (theta, radius * theta.sin(), radius * (1.0 - theta.cos()))
            } else {
                (0.0, along, 0.0)
            };
            let centre = q_point + Vector3::new(0.0, y, -c.line_length_m + sag);
            let roll = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta);
            body.cubes.push(Shape {
                pose: Pose {
                    position: v3(&centre),
                    orientation: quat(&(roll * rigging)),
                },
                size: V3 {
                    x: c.chord_m,
                    y: c.span_m / cells as f64,
                    z: c.thickness_m,
                },
                color: rgba(0.95, 0.55, 0.1, 0.95),
            });
            rigging_lines.push(v3(q_point));
            rigging_lines.push(v3(&centre));
        }
        let payload = vehicle.r_payload_m();
        rigging_lines.push(v3(q_point));
        rigging_lines.push(v3(&(payload - Vector3::new(0.0, 0.0, 0.5 * p.height_m))));
        body.lines.push(line(
            LINE_LIST,
            rigging_lines,
            1.0,
            rgba(0.85, 0.85, 0.85, 1.0),
        ));
        body.cubes.push(Shape {
            pose: at(payload),
            size: V3 {
                x: p.length_m,
                y: p.width_m,
                z: p.height_m,
            },
            color: rgba(0.75, 0.75, 0.8, 1.0),
        });
        let marker = |pos: &Vector3<f64>, color: Color| Shape {
            pose: at(pos),
            size: V3 {
                x: 0.12,
                y: 0.12,
                z: 0.12,
            },
            color,
        };
        body.spheres
            .push(marker(&Vector3::zeros(), rgba(1.0, 1.0, 0.0, 1.0)));
        body.spheres
            .push(marker(vehicle.r_canopy_m(), rgba(1.0, 0.0, 1.0, 1.0)));
        body.texts.push(label(
            &(vehicle.r_canopy_m() - Vector3::new(0.0, 0.0, 1.0)),
            "parafoil",
            rgba(1.0, 1.0, 1.0, 1.0),
        ));
        self.put_json(
            self.ids.scene_vehicle,
            0,
            &SceneUpdate {
                deletions: [],
                entities: vec![body],
            },
        )
    }

    /// Ground plane (sized to the flown path) and target, at log time 0.
    fn write_environment(&mut self, points: &[V3]) -> mcap::McapResult<()> {
        let far = points
            .iter()
            .map(|p| p.x.hypot(p.y))
            .fold(2000.0_f64, f64::max);
        let reach = 2.4 * far;
        let top = points.iter().map(|p| -p.z).fold(0.0_f64, f64::max);
        let mut ground = Entity::new(0, WORLD, "ground");
        ground.cubes.push(Shape {
            pose: at(&Vector3::new(0.0, 0.0, -0.5)),
            size: V3 {
                x: reach,
                y: reach,
                z: 1.0,
            },
            color: rgba(0.55, 0.42, 0.25, 0.6),
        });
        let red = rgba(0.9, 0.1, 0.1, 1.0);
        let mut target = Entity::new(0, WORLD, "target");
        target.cylinders.push(Cylinder {
            pose: at(&Vector3::new(0.0, 0.0, 1.0)),
            size: V3 {
                x: 50.0,
                y: 50.0,
                z: 2.0,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: red,
        });
        // A vertical line above the target, to find it from afar.
        target.lines.push(line(
            LINE_STRIP,
            vec![v3(&Vector3::zeros()), v3(&Vector3::new(0.0, 0.0, top))],
            1.0,
            rgba(0.9, 0.1, 0.1, 0.5),
        ));
        target
            .texts
            .push(label(&Vector3::new(0.0, 0.0, 30.0), "target", red));
        self.put_json(
            self.ids.scene_env,
            0,
            &SceneUpdate {
                deletions: [],
                entities: vec![ground, target],
            },
        )
    }

    fn due(&self, t: f64) -> bool {
        self.force_next || self.sample_grid.is_due(t)
    }

    fn record(&mut self, s: &Sample<'_>) -> Result<(), String> {
        if !(s.time_s.is_finite() && s.time_s >= 0.0) {
            return Err(format!(
                "sample time {} s is not a finite non-negative time",
                s.time_s
            ));
        }
        let ns = time_ns(s.time_s);
        if self.first_ns.is_none() {
            self.first_ns = Some(ns);
            self.first_altitude_m = s.altitude_m;
        }
        self.samples += 1;
        let e = |e: mcap::McapError| e.to_string();

        self.put_json(
            self.ids.tf,
            ns,
            &FrameTransform {
                timestamp: Time::from_ns(ns),
                parent_frame_id: NED,
                child_frame_id: BODY,
                translation: v3(&s.state.position_ned_m.map(|x| round_to(x, 1e-3))),
                rotation: quat_rounded(&s.state.attitude),
            },
        )
        .map_err(e)?;

        let ctx = Ctx {
            s,
            v_ned: s.state.velocity_ned_m_s(),
            euler: s.state.euler_angles(),
        };
        let mut buf = std::mem::take(&mut self.buf);
        for (i, table) in TABLES.iter().enumerate() {
            write_table_message(&mut buf, table, &ctx);
            let id = self.ids.tables[i];
            if let Err(err) = self.put(id, ns, buf.as_bytes()) {
                self.buf = buf;
                return Err(err.to_string());
            }
        }
        self.buf = buf;

        if self.path_grid.is_due(s.time_s) || self.force_next {
            self.path_points.push(to_cm(v3(&s.state.position_ned_m)));
            self.path_grid.pass(s.time_s);
        }

        let carrot = s
            .telemetry
            .carrot
            .map(|w| to_cm(guidance_point(w.north_m, w.east_m, w.altitude_m)));
        let changed = match (carrot, self.last_carrot) {
            (Some(a), Some(b)) => (a.x - b.x).hypot(a.y - b.y) > 1.0 || (a.z - b.z).abs() > 1.0,
            (None, None) => false,
            _ => true,
        };
        if let (true, Some(c)) = (changed, carrot) {
            if self.carrots.len() == MAX_CARROTS {
                self.carrots.remove(0);
            }
            self.carrots.push(c);
        }
        self.last_carrot = carrot;
        // At most once a second (a pursuit carrot moves every few ticks), and at phase changes.
        if self.last_phase != Some(s.phase)
            || s.time_s >= self.last_guidance_s + GUIDANCE_PERIOD_S - DUE_EPS_S
            || self.force_next
        {
            self.last_phase = Some(s.phase);
            self.last_guidance_s = s.time_s;
            self.write_guidance(ns, carrot, s.phase).map_err(e)?;
        }
        Ok(())
    }

    fn write_guidance(
        &mut self,
        ns: u64,
        carrot: Option<V3>,
        phase: Phase,
    ) -> mcap::McapResult<()> {
        let mut ent = Entity::new(ns, NED, "guidance");
        let orange = rgba(1.0, 0.6, 0.0, 1.0);
        let yellow = rgba(1.0, 0.9, 0.2, 0.8);
        for p in &self.carrots {
            ent.spheres.push(Shape {
                pose: Pose {
                    position: *p,
                    orientation: IDENTITY,
                },
                size: V3 {
                    x: 30.0,
                    y: 30.0,
                    z: 30.0,
                },
                color: yellow,
            });
        }
        if self.carrots.len() > 1 {
            ent.lines
                .push(line(LINE_STRIP, self.carrots.clone(), 1.5, yellow));
        }
        if let Some(c) = carrot {
            ent.spheres.push(Shape {
                pose: Pose {
                    position: c,
                    orientation: IDENTITY,
                },
                size: V3 {
                    x: 60.0,
                    y: 60.0,
                    z: 60.0,
                },
                color: orange,
            });
            ent.texts.push(label(
                &Vector3::new(c.x, c.y, c.z - 80.0),
                &format!("carrot ({})", phase_name(phase)),
                orange,
            ));
        }
        self.put_json(
            self.ids.scene_guidance,
            ns,
            &SceneUpdate {
                deletions: [],
                entities: vec![ent],
            },
        )
    }

    fn write_event(&mut self, event: &RunEvent) -> Result<(), String> {
        if !event.time_s.is_finite() {
            return Err(format!("event time {} s is not finite", event.time_s));
        }
        let ns = time_ns(event.time_s);
        let level = match event.kind.as_str() {
            "replan" => 1,
            "unreachable" | "timeout" => 3,
            "diverged" => 4,
            _ => 2,
        };
        self.put_json(
            self.ids.events,
            ns,
            &Log {
                timestamp: Time::from_ns(ns),
                level,
                message: &event.detail,
                name: event.kind.as_str(),
                file: "",
                line: 0,
            },
        )
        .map_err(|e| e.to_string())
    }

    /// Samples recorded so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Writes the flown path, the summary and the index, and renames the file into place.
    ///
    /// # Errors
    /// The first error met while recording (e.g. a write failure or an invalid time), or a
    /// failure to complete the file; the temporary file is removed in every error case.
    pub fn finish(mut self) -> Result<(), RecordError> {
        let fail = |path: &Path, message: String| RecordError {
            path: path.to_path_buf(),
            message,
        };
        if let Some(message) = self.error.take() {
            return Err(fail(&self.path, message));
        }
        if let Some(first) = self.first_ns {
            let points = std::mem::take(&mut self.path_points);
            self.write_environment(&points)
                .map_err(|e| fail(&self.path, e.to_string()))?;
            let update = SceneUpdate {
                deletions: [],
                entities: vec![path_entity(first, points, self.first_altitude_m)],
            };
            self.put_json(self.ids.scene_path, first, &update)
                .map_err(|e| fail(&self.path, e.to_string()))?;
        }
        let mut writer = self.writer.take().expect("writer open until finish");
        writer
            .finish()
            .map_err(|e| fail(&self.path, e.to_string()))?;
        let buffered = writer.into_inner();
        let file = buffered
            .into_inner()
            .map_err(|e| fail(&self.path, e.error().to_string()))?;
        file.sync_all()
            .map_err(|e| fail(&self.path, e.to_string()))?;
        drop(file);
        std::fs::rename(&self.temp, &self.path).map_err(|e| fail(&self.path, e.to_string()))?;
        // Renamed: nothing left for Drop to remove.
        self.temp = PathBuf::new();
        Ok(())
    }
}

/// The flown path in `ned`, with markers at parafoil deployment and at the end.
fn path_entity(first_ns: u64, points: Vec<V3>, deploy_altitude_m: f64) -> Entity {
    let mut path = Entity::new(first_ns, NED, "flown_path");
    let green = rgba(0.1, 0.8, 0.2, 1.0);
    let cyan = rgba(0.2, 0.8, 1.0, 1.0);
    let ball = |p: V3, d: f64, color: Color| Shape {
        pose: Pose {
            position: p,
            orientation: IDENTITY,
        },
        size: V3 { x: d, y: d, z: d },
        color,
    };
    if let (Some(first), Some(last)) = (points.first().copied(), points.last().copied()) {
        path.spheres.push(ball(first, 100.0, green));
        path.texts.push(label(
            &Vector3::new(first.x, first.y, first.z - 150.0),
            &format!("parafoil deployment, {deploy_altitude_m:.0} m"),
            green,
        ));
        path.spheres.push(ball(last, 40.0, cyan));
    }
    path.lines.push(line(LINE_STRIP, points, 2.0, cyan));
    path.metadata.push(KeyValue {
        key: "note".to_owned(),
        value: "the whole flight, shown from the first sample on".to_owned(),
    });
    path
}

/// A waypoint (north, east, spherical altitude) as a point in `ned`: the local down at a
/// waypoint differs from `-altitude` by the sphere's drop, d^2 / (2 R).
fn guidance_point(north_m: f64, east_m: f64, altitude_m: f64) -> V3 {
    let r = titan_env::constants::MEAN_RADIUS_M;
    let d2 = north_m * north_m + east_m * east_m;
    // |p - (0, 0, R)| = R + h  =>  down = R - sqrt((R + h)^2 - d^2).
    let down = r - ((r + altitude_m).powi(2) - d2).max(0.0).sqrt();
    V3 {
        x: north_m,
        y: east_m,
        z: down,
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        // Finish the MCAP writer (which writes to the temporary file) before removing it.
        drop(self.writer.take());
        if !self.temp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

impl Observer for McapRecorder {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() || !self.due(s.time_s) {
            return;
        }
        let force = self.force_next;
        if let Err(e) = self.record(s) {
            self.error = Some(e);
            return;
        }
        if force {
            self.force_next = false;
        }
        self.sample_grid.pass(s.time_s);
    }

    fn event(&mut self, event: &RunEvent) {
        if self.error.is_some() {
            return;
        }
        if event.kind.as_str() == "replan" {
            // The carrots aimed at since the last replan are this plan's waypoints.
            self.carrots.clear();
            self.last_carrot = None;
        }
        if event.kind.as_str() == "touchdown" {
            // The runner reports the touchdown state right after this event.
            self.force_next = true;
        }
        if let Err(e) = self.write_event(event) {
            self.error = Some(e);
        }
    }
}

// ------------------------------------------------------------------------------------------
// Observer combinators.

/// Both observers see every sample and event, the first one first.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn sample(&mut self, sample: &Sample<'_>) {
        self.0.sample(sample);
        self.1.sample(sample);
    }
    fn event(&mut self, event: &RunEvent) {
        self.0.event(event);
        self.1.event(event);
    }
}

/// An optional observer: `None` records nothing.
impl<O: Observer> Observer for Option<O> {
    fn sample(&mut self, sample: &Sample<'_>) {
        if let Some(o) = self {
            o.sample(sample);
        }
    }
    fn event(&mut self, event: &RunEvent) {
        if let Some(o) = self {
            o.event(event);
        }
    }
}

// ------------------------------------------------------------------------------------------
// Reading back.

/// One channel of a recording, as `inspect` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name (empty when the channel has none).
    pub schema_name: String,
    /// Schema encoding (e.g. `jsonschema`).
    pub schema_encoding: String,
    /// Message encoding (e.g. `json`).
    pub message_encoding: String,
    /// Number of messages.
    pub message_count: u64,
    /// Log time of the first message, ns (None without messages).
    pub start_ns: Option<u64>,
    /// Log time of the last message, ns.
    pub end_ns: Option<u64>,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct McapInfo {
    /// File size, bytes.
    pub bytes: u64,
    /// Writer library named in the header.
    pub library: String,
    /// Total number of messages.
    pub message_count: u64,
    /// Earliest log time, ns.
    pub start_ns: Option<u64>,
    /// Latest log time, ns.
    pub end_ns: Option<u64>,
    /// Channels, by topic.
    pub channels: Vec<ChannelInfo>,
    /// Whether the counts come from the file's index (true) or from reading every message.
    pub indexed: bool,
}

fn read_err(path: &Path, message: impl std::fmt::Display) -> RecordError {
    RecordError {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Lists the channels of the MCAP file at `path` with their message counts and time spans,
/// from the summary and message indexes when present (no decompression), otherwise by
/// reading every message.
///
/// # Errors
/// The file cannot be read or is not a valid MCAP file.
pub fn inspect(path: &Path) -> Result<McapInfo, RecordError> {
    let data = std::fs::read(path).map_err(|e| read_err(path, e))?;
    let library = header_library(&data).map_err(|e| read_err(path, e))?;
    let summary = mcap::Summary::read(&data).map_err(|e| read_err(path, e))?;
    let mut spans: BTreeMap<u16, (u64, u64, u64)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, std::sync::Arc<mcap::Channel<'_>>> = BTreeMap::new();
    let mut indexed = false;
    let add = |spans: &mut BTreeMap<u16, (u64, u64, u64)>, id: u16, t: u64| {
        let e = spans.entry(id).or_insert((0, u64::MAX, 0));
        e.0 += 1;
        e.1 = e.1.min(t);
        e.2 = e.2.max(t);
    };
    if let Some(summary) = summary.as_ref().filter(|s| {
        !s.chunk_indexes.is_empty()
            && s.chunk_indexes
                .iter()
                .all(|c| !c.message_index_offsets.is_empty())
    }) {
        indexed = true;
        for (id, ch) in &summary.channels {
            channels.insert(*id, ch.clone());
        }
        for chunk in &summary.chunk_indexes {
            let indexes = summary
                .read_message_indexes(&data, chunk)
                .map_err(|e| read_err(path, e))?;
            for (ch, entries) in indexes {
                for entry in entries {
                    add(&mut spans, ch.id, entry.log_time);
                }
            }
        }
    } else {
        for msg in mcap::MessageStream::new(&data).map_err(|e| read_err(path, e))? {
            let msg = msg.map_err(|e| read_err(path, e))?;
            add(&mut spans, msg.channel.id, msg.log_time);
            channels
                .entry(msg.channel.id)
                .or_insert_with(|| msg.channel.clone());
        }
    }
    let mut out: Vec<ChannelInfo> = channels
        .iter()
        .map(|(id, ch)| {
            let span = spans.get(id).copied();
            ChannelInfo {
                topic: ch.topic.clone(),
                schema_name: ch.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
                schema_encoding: ch
                    .schema
                    .as_ref()
                    .map_or(String::new(), |s| s.encoding.clone()),
                message_encoding: ch.message_encoding.clone(),
                message_count: span.map_or(0, |s| s.0),
                start_ns: span.map(|s| s.1),
                end_ns: span.map(|s| s.2),
            }
        })
        .collect();
    out.sort_by(|a, b| a.topic.cmp(&b.topic));
    Ok(McapInfo {
        bytes: data.len() as u64,
        library,
        message_count: out.iter().map(|c| c.message_count).sum(),
        start_ns: out.iter().filter_map(|c| c.start_ns).min(),
        end_ns: out.iter().filter_map(|c| c.end_ns).max(),
        channels: out,
        indexed,
    })
}

fn header_library(data: &[u8]) -> mcap::McapResult<String> {
    let reader = mcap::read::LinearReader::new(data)?;
    for record in reader {
        if let mcap::records::Record::Header(h) = record? {
            return Ok(h.library);
        }
    }
    Ok(String::new())
}

/// The messages on `topic` of the MCAP file at `path`, in file order, as (log time in ns,
/// decoded JSON).
///
/// # Errors
/// The file cannot be read, is not a valid MCAP file, or a message is not JSON.
pub fn read_json_messages(path: &Path, topic: &str) -> Result<Vec<(u64, Value)>, RecordError> {
    let data = std::fs::read(path).map_err(|e| read_err(path, e))?;
    let mut out = Vec::new();
    for msg in mcap::MessageStream::new(&data).map_err(|e| read_err(path, e))? {
        let msg = msg.map_err(|e| read_err(path, e))?;
        if msg.channel.topic == topic {
            let value: Value = serde_json::from_slice(&msg.data)
                .map_err(|e| read_err(path, format!("{topic}: {e}")))?;
            out.push((msg.log_time, value));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_seven_significant_digits() {
        // Hand values: 7 significant digits of each.
        assert_eq!(round_sig(40_000.123_456, 7), 40_000.12);
        assert_eq!(round_sig(-0.005_123_456_7, 7), -0.005_123_457);
        assert_eq!(round_sig(123_456_789.0, 7), 123_456_800.0);
        assert_eq!(round_sig(0.0, 7), 0.0);
        assert!(round_sig(f64::NAN, 7).is_nan());
        let mut s = String::new();
        push_json_number(&mut s, 1.0 / 3.0);
        assert_eq!(s, "0.3333333");
        // Tiny and huge values use an exponent; every form is valid JSON for the same value.
        for (x, text) in [
            (1.234_567_891e-20, "1.234568e-20"),
            (-2.5e17, "-2.5e17"),
            (0.0, "0"),
            (1e-4, "0.0001"),
        ] {
            s.clear();
            push_json_number(&mut s, x);
            assert_eq!(s, text);
            let back: f64 = serde_json::from_str(&s).unwrap();
            assert_eq!(back, round_sig(x, 7));
        }
    }

    #[test]
    fn world_from_ned_maps_north_east_down_to_y_x_minus_z() {
        // Definition of the world frame: x east, y north, z up.
        let q = world_from_ned();
        let n = q * Vector3::x();
        let e = q * Vector3::y();
        let d = q * Vector3::z();
        assert!((n - Vector3::y()).norm() < 1e-12);
        assert!((e - Vector3::x()).norm() < 1e-12);
        assert!((d + Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn guidance_point_lies_at_its_altitude() {
        // Checked with titan-env's own spherical altitude of the NED point.
        let p = guidance_point(20_000.0, -15_000.0, 3_000.0);
        let alt = titan_env::frame::altitude_m(&Vector3::new(p.x, p.y, p.z));
        assert!((alt - 3_000.0).abs() < 1e-6, "{alt}");
        assert!(
            p.z > -3_000.0,
            "the sphere falls away from the tangent plane"
        );
    }

    #[test]
    fn json_strings_are_escaped() {
        let mut s = String::new();
        push_json_str(&mut s, "a\"b\\c\n");
        let back: String = serde_json::from_str(&s).unwrap();
        assert_eq!(back, "a\"b\\c\n");
    }
}
