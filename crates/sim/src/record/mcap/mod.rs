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
//!   recorded tick (translation = position, rotation = attitude). Single-body models only.
//! - `payload` and `canopy` (multibody models, instead of `body`): forward-right-down at the
//!   payload centre P and at the canopy centroid K, each placed in `ned` on `/tf` at every
//!   recorded tick with its own body's position and attitude.
//!
//! The ground plane is flat: far from the target the real (spherical) surface lies below it
//! by d^2 / (2 R_Titan), so only the end of the descent sits on it.
//!
//! # Channels
//! Scene (`foxglove.SceneUpdate`):
//! - `/scene/environment`: ground plane sized to the flight and the target; one message at
//!   time 0, written when the run ends.
//! - `/scene/vehicle`: canopy cells, lines and payload in `body`, frame-locked; once. For a
//!   multibody model two entities: the canopy with its lines in `canopy`, the payload in
//!   `payload`.
//! - `/scene/guidance`: the carrot waypoint aimed at and the latest 60 carrots aimed at since
//!   the last replan; at 1 Hz and at phase changes.
//! - `/scene/plan`: the guidance plan's waypoints joined in flight order; at every plan
//!   (deployment and each replan), replacing the previous one.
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

mod foxglove;
mod json;
mod scene;
mod timegrid;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use gnc::Phase;
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::Vehicle;
use serde::Serialize;
use serde_json::Value;

pub use foxglove::{
    SCHEMA_FRAME_TRANSFORM, SCHEMA_LOG, SCHEMA_SCENE_UPDATE, frame_transform_schema, log_schema,
    scene_update_schema,
};
pub use json::table_schema;

use self::foxglove::{FrameTransform, Log, Time, V3, quat, quat_rounded, round_to, to_cm, v3};
use self::scene::CarrotTrail;
use self::timegrid::{DUE_EPS_S, TimeGrid};
use super::atomic::{PartialFile, RecordError};
use super::channels::{TABLES, Tick};
use crate::Scenario;
use crate::{EventKind, Observer, RunEvent, Sample};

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
/// Topic of the guidance plan's waypoints.
pub const TOPIC_SCENE_PLAN: &str = "/scene/plan";
/// Topic of the flown trajectory line.
pub const TOPIC_SCENE_PATH: &str = "/scene/path";

/// Frame names.
const WORLD: &str = "world";
const NED: &str = "ned";
const BODY: &str = "body";
const CANOPY: &str = "canopy";
const PAYLOAD: &str = "payload";

/// Spacing of the points of the flown-path line, s.
const PATH_SPACING_S: f64 = 0.5;
/// Longest interval between two guidance-scene messages, s.
const GUIDANCE_PERIOD_S: f64 = 1.0;

/// Simulation time in s to an MCAP log time in ns (times before 0 clamp to 0).
pub fn time_ns(time_s: f64) -> u64 {
    (time_s * 1e9).round().max(0.0) as u64
}

#[derive(Default)]
struct ChannelIds {
    tf: u16,
    tf_static: u16,
    events: u16,
    scene_env: u16,
    scene_vehicle: u16,
    scene_guidance: u16,
    scene_plan: u16,
    scene_path: u16,
    tables: Vec<u16>,
}

/// Writes one run as an MCAP file for Foxglove (see the module docs for frames and channels).
///
/// The file is written under a temporary name in the same folder and renamed into place by
/// [`McapRecorder::finish`]; dropping the recorder unfinished (or a failed finish) removes
/// the temporary file, so a failed run never leaves a half-written recording.
pub struct McapRecorder {
    // Declared before `file`: the MCAP writer finishes into the temporary file before
    // dropping `file` removes it.
    writer: Option<::mcap::Writer<BufWriter<File>>>,
    file: PartialFile,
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
    carrots: CarrotTrail,
    last_phase: Option<Phase>,
    last_guidance_s: f64,
    samples: u64,
    plans: u32,
    /// Whether the vehicle is two bodies (a multibody model): frames `payload` and `canopy`.
    two_body: bool,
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
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(RecordError::new(
                path,
                format!("the recording rate must be a positive number of Hz, got {rate_hz}"),
            ));
        }
        let vehicle = Vehicle::new(&scenario.vehicle).map_err(|e| RecordError::new(path, e))?;
        let (file, output) = PartialFile::create(path)?;
        let mut rec = Self {
            writer: None,
            file,
            ids: ChannelIds::default(),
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
            carrots: CarrotTrail::default(),
            last_phase: None,
            last_guidance_s: f64::NEG_INFINITY,
            samples: 0,
            plans: 0,
            two_body: scenario.joint.is_some(),
        };
        // From here on, dropping `rec` on error removes the temporary file.
        let options = ::mcap::WriteOptions::new()
            .compression(Some(::mcap::Compression::Zstd))
            .compression_threads(0)
            .profile("")
            .library(concat!("titan-sim ", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(output))
            .map_err(|e| rec.file.error(e))?;
        rec.writer = Some(writer);
        rec.declare_channels().map_err(|e| rec.file.error(e))?;
        rec.write_static(scenario, &vehicle)
            .map_err(|e| rec.file.error(e))?;
        Ok(rec)
    }

    fn declare_channels(&mut self) -> ::mcap::McapResult<()> {
        let w = self.writer.as_mut().expect("writer open");
        let meta = BTreeMap::new();
        let mut schema = |name: &str, value: &Value| -> ::mcap::McapResult<u16> {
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
        self.ids.scene_plan = channel(scene, TOPIC_SCENE_PLAN)?;
        self.ids.scene_path = channel(scene, TOPIC_SCENE_PATH)?;
        self.ids.events = channel(log, TOPIC_EVENTS)?;
        for (t, s) in TABLES.iter().zip(table_schemas) {
            let id = channel(s, t.topic)?;
            self.ids.tables.push(id);
        }
        Ok(())
    }

    /// Writes `data` on `channel` at `ns` (clamped to the channel's last time).
    fn put(&mut self, channel: u16, ns: u64, data: &[u8]) -> ::mcap::McapResult<()> {
        let last = self.last_ns.entry(channel).or_insert(0);
        let ns = ns.max(*last);
        *last = ns;
        self.sequence = self.sequence.wrapping_add(1);
        let header = ::mcap::records::MessageHeader {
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

    fn put_json<T: Serialize>(&mut self, channel: u16, ns: u64, msg: &T) -> ::mcap::McapResult<()> {
        let data = serde_json::to_vec(msg).expect("recorder messages serialise");
        self.put(channel, ns, &data)
    }

    fn write_static(&mut self, scenario: &Scenario, vehicle: &Vehicle) -> ::mcap::McapResult<()> {
        self.put_json(
            self.ids.tf_static,
            0,
            &FrameTransform {
                timestamp: Time::from_ns(0),
                parent_frame_id: WORLD,
                child_frame_id: NED,
                translation: v3(&Vector3::zeros()),
                rotation: quat(&scene::world_from_ned()),
            },
        )?;
        let shape = if self.two_body {
            scene::two_body_scene(scenario, vehicle)
        } else {
            scene::vehicle_scene(scenario, vehicle)
        };
        self.put_json(self.ids.scene_vehicle, 0, &shape)
    }

    /// The `/tf` transform placing `frame` in `ned` at `ns`: translation `position` (m,
    /// rounded to mm) and rotation `attitude` (frame to NED).
    fn put_frame(
        &mut self,
        ns: u64,
        frame: &'static str,
        position: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
    ) -> ::mcap::McapResult<()> {
        self.put_json(
            self.ids.tf,
            ns,
            &FrameTransform {
                timestamp: Time::from_ns(ns),
                parent_frame_id: NED,
                child_frame_id: frame,
                translation: v3(&position.map(|x| round_to(x, 1e-3))),
                rotation: quat_rounded(attitude),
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
        let e = |e: ::mcap::McapError| e.to_string();

        let (position, attitude) = (&s.state.position_ned_m, &s.state.attitude);
        match (self.two_body, s.canopy) {
            (false, _) => self.put_frame(ns, BODY, position, attitude).map_err(e)?,
            (true, Some(c)) => {
                self.put_frame(ns, PAYLOAD, position, attitude).map_err(e)?;
                self.put_frame(ns, CANOPY, &c.position_ned_m, &c.attitude)
                    .map_err(e)?;
            }
            (true, None) => {
                return Err(format!(
                    "the sample at {} s of a multibody run has no canopy pose",
                    s.time_s
                ));
            }
        }

        let tick = Tick::new(s);
        let mut buf = std::mem::take(&mut self.buf);
        for (i, table) in TABLES.iter().enumerate() {
            json::write_table_message(&mut buf, table, &tick);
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

        let carrot = self.carrots.update(
            s.telemetry
                .carrot
                .map(|w| (w.north_m, w.east_m, w.altitude_m)),
        );
        // At most once a second (a pursuit carrot moves every few ticks), and at phase changes.
        if self.last_phase != Some(s.phase)
            || s.time_s >= self.last_guidance_s + GUIDANCE_PERIOD_S - DUE_EPS_S
            || self.force_next
        {
            self.last_phase = Some(s.phase);
            self.last_guidance_s = s.time_s;
            let update = self.carrots.scene(ns, carrot, s.phase);
            self.put_json(self.ids.scene_guidance, ns, &update)
                .map_err(e)?;
        }
        Ok(())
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
        if let Some(message) = self.error.take() {
            return Err(self.file.error(message));
        }
        if let Some(first) = self.first_ns {
            let points = std::mem::take(&mut self.path_points);
            let environment = scene::environment_scene(&points);
            self.put_json(self.ids.scene_env, 0, &environment)
                .map_err(|e| self.file.error(e))?;
            let path = scene::path_scene(first, points, self.first_altitude_m);
            self.put_json(self.ids.scene_path, first, &path)
                .map_err(|e| self.file.error(e))?;
        }
        let Self { writer, file, .. } = self;
        let mut writer = writer.expect("writer open until finish");
        writer.finish().map_err(|e| file.error(e))?;
        let output = writer
            .into_inner()
            .into_inner()
            .map_err(|e| file.error(e.error()))?;
        file.commit(output)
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
        if event.kind == EventKind::Replan {
            // The carrots aimed at since the last replan are this plan's waypoints.
            self.carrots.clear();
        }
        if event.kind == EventKind::Touchdown {
            // The runner reports the touchdown state right after this event.
            self.force_next = true;
        }
        if let Err(e) = self.write_event(event) {
            self.error = Some(e);
        }
    }

    fn plan(&mut self, time_s: f64, waypoints: &[gnc::Waypoint]) {
        if self.error.is_some() {
            return;
        }
        if !time_s.is_finite() {
            self.error = Some(format!("plan time {time_s} s is not finite"));
            return;
        }
        self.plans += 1;
        let update = scene::plan_scene(time_ns(time_s), waypoints, self.plans);
        if let Err(e) = self.put_json(self.ids.scene_plan, time_ns(time_s), &update) {
            self.error = Some(e.to_string());
        }
    }
}
