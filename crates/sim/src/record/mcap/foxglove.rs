//! Foxglove's well-known message types (JSON encoding), their JSON Schemas, and small
//! constructors for the scene.
//!
//! The structs serialise field for field as Foxglove's schemas name them; the empty arrays
//! (`arrows`, `triangles`, ...) are there because Foxglove requires every field.

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::{Value, json};

/// Schema name of a frame transform.
pub const SCHEMA_FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
/// Schema name of a 3-D scene update.
pub const SCHEMA_SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of a log message.
pub const SCHEMA_LOG: &str = "foxglove.Log";

#[derive(Serialize, Clone, Copy)]
pub(super) struct Time {
    pub(super) sec: u64,
    pub(super) nsec: u32,
}

impl Time {
    pub(super) fn from_ns(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct V3 {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
}

pub(super) fn v3(v: &Vector3<f64>) -> V3 {
    V3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Quat {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) w: f64,
}

pub(super) fn quat(q: &UnitQuaternion<f64>) -> Quat {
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
pub(super) fn quat_rounded(q: &UnitQuaternion<f64>) -> Quat {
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
pub(super) fn to_cm(p: V3) -> V3 {
    V3 {
        x: round_to(p.x, 1e-2),
        y: round_to(p.y, 1e-2),
        z: round_to(p.z, 1e-2),
    }
}

/// `x` rounded to a multiple of `step` (a power of ten below 1).
pub(super) fn round_to(x: f64, step: f64) -> f64 {
    let inv = (1.0 / step).round();
    (x * inv).round() / inv
}

pub(super) const IDENTITY: Quat = Quat {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

#[derive(Serialize, Clone, Copy)]
pub(super) struct Pose {
    pub(super) position: V3,
    pub(super) orientation: Quat,
}

pub(super) fn at(p: &Vector3<f64>) -> Pose {
    Pose {
        position: v3(p),
        orientation: IDENTITY,
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Color {
    pub(super) r: f64,
    pub(super) g: f64,
    pub(super) b: f64,
    pub(super) a: f64,
}

pub(super) const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// A sphere of diameter `d` (m) centred on `p`.
pub(super) fn ball(p: V3, d: f64, color: Color) -> Shape {
    Shape {
        pose: Pose {
            position: p,
            orientation: IDENTITY,
        },
        size: V3 { x: d, y: d, z: d },
        color,
    }
}

#[derive(Serialize)]
pub(super) struct Shape {
    pub(super) pose: Pose,
    pub(super) size: V3,
    pub(super) color: Color,
}

#[derive(Serialize)]
pub(super) struct Cylinder {
    pub(super) pose: Pose,
    pub(super) size: V3,
    pub(super) bottom_scale: f64,
    pub(super) top_scale: f64,
    pub(super) color: Color,
}

#[derive(Serialize)]
pub(super) struct Line {
    #[serde(rename = "type")]
    pub(super) kind: u8,
    pub(super) pose: Pose,
    pub(super) thickness: f64,
    pub(super) scale_invariant: bool,
    pub(super) points: Vec<V3>,
    pub(super) color: Color,
    pub(super) colors: [Color; 0],
    pub(super) indices: [u32; 0],
}

pub(super) const LINE_STRIP: u8 = 0;
pub(super) const LINE_LIST: u8 = 2;

pub(super) fn line(kind: u8, points: Vec<V3>, thickness_px: f64, color: Color) -> Line {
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
pub(super) struct Text {
    pub(super) pose: Pose,
    pub(super) billboard: bool,
    pub(super) font_size: f64,
    pub(super) scale_invariant: bool,
    pub(super) color: Color,
    pub(super) text: String,
}

pub(super) fn label(p: &Vector3<f64>, text: &str, color: Color) -> Text {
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
pub(super) struct KeyValue {
    pub(super) key: String,
    pub(super) value: String,
}

#[derive(Serialize)]
pub(super) struct Entity {
    pub(super) timestamp: Time,
    pub(super) frame_id: &'static str,
    pub(super) id: &'static str,
    pub(super) lifetime: Time,
    pub(super) frame_locked: bool,
    pub(super) metadata: Vec<KeyValue>,
    pub(super) arrows: [u8; 0],
    pub(super) cubes: Vec<Shape>,
    pub(super) spheres: Vec<Shape>,
    pub(super) cylinders: Vec<Cylinder>,
    pub(super) lines: Vec<Line>,
    pub(super) triangles: [u8; 0],
    pub(super) texts: Vec<Text>,
    pub(super) models: [u8; 0],
}

impl Entity {
    pub(super) fn new(ns: u64, frame_id: &'static str, id: &'static str) -> Self {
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
pub(super) struct SceneUpdate {
    pub(super) deletions: [u8; 0],
    pub(super) entities: Vec<Entity>,
}

impl SceneUpdate {
    /// An update that adds or replaces `entities` and deletes nothing.
    pub(super) fn of(entities: Vec<Entity>) -> Self {
        Self {
            deletions: [],
            entities,
        }
    }
}

#[derive(Serialize)]
pub(super) struct FrameTransform {
    pub(super) timestamp: Time,
    pub(super) parent_frame_id: &'static str,
    pub(super) child_frame_id: &'static str,
    pub(super) translation: V3,
    pub(super) rotation: Quat,
}

#[derive(Serialize)]
pub(super) struct Log<'a> {
    pub(super) timestamp: Time,
    pub(super) level: u8,
    pub(super) message: &'a str,
    pub(super) name: &'a str,
    pub(super) file: &'a str,
    pub(super) line: u32,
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
