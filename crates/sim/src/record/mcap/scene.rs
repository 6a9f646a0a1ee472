//! The 3-D scene of a recording: the vehicle's shape, the ground and target, the guidance
//! waypoints and the flown path, as `foxglove.SceneUpdate` messages.

use gnc::Phase;
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::Vehicle;

use super::foxglove::{
    Color, Cylinder, Entity, KeyValue, LINE_LIST, LINE_STRIP, Pose, SceneUpdate, Shape, V3, at,
    ball, label, line, quat, rgba, to_cm, v3,
};
use super::{BODY, CANOPY, NED, PAYLOAD, WORLD};
use crate::Scenario;
use crate::phase_name;

/// Most carrots kept in the guidance scene (the latest), so its messages stay small when a
/// plan runs for the whole descent.
const MAX_CARROTS: usize = 60;

/// Rotation taking NED vectors to `world` (east-north-up) vectors: 180 deg about the
/// north-east bisector (north -> y, east -> x, down -> -z).
pub(super) fn world_from_ned() -> UnitQuaternion<f64> {
    let axis = nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0));
    UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI)
}

/// The canopy cells of `scenario`'s vehicle in the body frame: (centre, orientation) of each,
/// along the arc of the lines from the confluence point `q_point` (m, FRD).
fn canopy_cells(
    scenario: &Scenario,
    q_point: &Vector3<f64>,
) -> Vec<(Vector3<f64>, UnitQuaternion<f64>)> {
    let c = &scenario.vehicle.canopy;
    let cells = 7;
    let rigging = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), c.rigging_rad);
    (0..cells)
        .map(|i| {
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
            (centre, roll * rigging)
        })
        .collect()
}

/// A canopy cell at `centre` (m) with orientation `q` in its entity's frame.
fn cell(
    scenario: &Scenario,
    centre: &Vector3<f64>,
    q: &UnitQuaternion<f64>,
    cells: usize,
) -> Shape {
    let c = &scenario.vehicle.canopy;
    Shape {
        pose: Pose {
            position: v3(centre),
            orientation: quat(q),
        },
        size: V3 {
            x: c.chord_m,
            y: c.span_m / cells as f64,
            z: c.thickness_m,
        },
        color: rgba(0.95, 0.55, 0.1, 0.95),
    }
}

/// The payload box at `centre` (m) in its entity's frame.
fn payload_box(scenario: &Scenario, centre: &Vector3<f64>) -> Shape {
    let p = &scenario.vehicle.payload;
    Shape {
        pose: at(centre),
        size: V3 {
            x: p.length_m,
            y: p.width_m,
            z: p.height_m,
        },
        color: rgba(0.75, 0.75, 0.8, 1.0),
    }
}

fn line_colour() -> Color {
    rgba(0.85, 0.85, 0.85, 1.0)
}

/// The vehicle in the body frame: canopy cells along the arc of the lines, the lines, the
/// payload box, and markers at B (origin) and the canopy centroid K.
pub(super) fn vehicle_scene(scenario: &Scenario, vehicle: &Vehicle) -> SceneUpdate {
    let p = &scenario.vehicle.payload;
    let q_point = vehicle.r_confluence_m();
    let mut body = Entity::new(0, BODY, "vehicle");
    body.frame_locked = true;
    let mut rigging_lines = Vec::new();
    let cells = canopy_cells(scenario, q_point);
    for (centre, q) in &cells {
        body.cubes.push(cell(scenario, centre, q, cells.len()));
        rigging_lines.push(v3(q_point));
        rigging_lines.push(v3(centre));
    }
    let payload = vehicle.r_payload_m();
    rigging_lines.push(v3(q_point));
    rigging_lines.push(v3(&(payload - Vector3::new(0.0, 0.0, 0.5 * p.height_m))));
    body.lines
        .push(line(LINE_LIST, rigging_lines, 1.0, line_colour()));
    body.cubes.push(payload_box(scenario, payload));
    body.spheres
        .push(ball(v3(&Vector3::zeros()), 0.12, rgba(1.0, 1.0, 0.0, 1.0)));
    body.spheres.push(ball(
        v3(vehicle.r_canopy_m()),
        0.12,
        rgba(1.0, 0.0, 1.0, 1.0),
    ));
    body.texts.push(label(
        &(vehicle.r_canopy_m() - Vector3::new(0.0, 0.0, 1.0)),
        "parafoil",
        rgba(1.0, 1.0, 1.0, 1.0),
    ));
    SceneUpdate::of(vec![body])
}

/// The two bodies of a multibody vehicle, each frame-locked to its own frame: the canopy
/// cells, their lines to the confluence point Q and a marker at the centroid K in `canopy`
/// (origin K, canopy FRD axes), and the payload box with its line up to Q in `payload`
/// (origin the payload centre P, payload FRD axes). Drawn in the undeflected geometry, which
/// fixes each body's shape in its own frame.
pub(super) fn two_body_scene(scenario: &Scenario, vehicle: &Vehicle) -> SceneUpdate {
    let p = &scenario.vehicle.payload;
    let k = vehicle.r_canopy_m();
    let q_point = vehicle.r_confluence_m();
    let mut canopy = Entity::new(0, CANOPY, "canopy");
    canopy.frame_locked = true;
    let mut lines = Vec::new();
    let cells = canopy_cells(scenario, q_point);
    for (centre, q) in &cells {
        let centre = centre - k;
        canopy.cubes.push(cell(scenario, &centre, q, cells.len()));
        lines.push(v3(&(q_point - k)));
        lines.push(v3(&centre));
    }
    canopy
        .lines
        .push(line(LINE_LIST, lines, 1.0, line_colour()));
    canopy
        .spheres
        .push(ball(v3(&Vector3::zeros()), 0.12, rgba(1.0, 0.0, 1.0, 1.0)));
    canopy.texts.push(label(
        &Vector3::new(0.0, 0.0, -1.0),
        "parafoil",
        rgba(1.0, 1.0, 1.0, 1.0),
    ));
    let mut payload = Entity::new(0, PAYLOAD, "payload");
    payload.frame_locked = true;
    let top = Vector3::new(0.0, 0.0, -0.5 * p.height_m);
    payload.lines.push(line(
        LINE_LIST,
        vec![v3(&(q_point - vehicle.r_payload_m())), v3(&top)],
        1.0,
        line_colour(),
    ));
    payload.cubes.push(payload_box(scenario, &Vector3::zeros()));
    SceneUpdate::of(vec![canopy, payload])
}

/// Ground plane (sized to the flown path `points`, in `ned`) and target, at time 0.
pub(super) fn environment_scene(points: &[V3]) -> SceneUpdate {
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
    SceneUpdate::of(vec![ground, target])
}

/// The carrots (guidance waypoints) aimed at since the last replan, in `ned`, rounded to
/// centimetres.
#[derive(Default)]
pub(super) struct CarrotTrail {
    /// The latest [`MAX_CARROTS`] distinct carrots, oldest first.
    carrots: Vec<V3>,
    last: Option<V3>,
}

impl CarrotTrail {
    /// Notes the carrot of this tick (`(north, east, altitude)` in m, if any) and returns it
    /// as a point in `ned`; it joins the trail when it moved more than 1 m.
    pub(super) fn update(&mut self, carrot: Option<(f64, f64, f64)>) -> Option<V3> {
        let carrot = carrot.map(|(n, e, h)| to_cm(guidance_point(n, e, h)));
        let changed = match (carrot, self.last) {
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
        self.last = carrot;
        carrot
    }

    /// Starts a new trail: the carrots of a new plan are its own waypoints.
    pub(super) fn clear(&mut self) {
        self.carrots.clear();
        self.last = None;
    }

    /// The trail and the current `carrot` at time `ns`, labelled with the guidance `phase`.
    pub(super) fn scene(&self, ns: u64, carrot: Option<V3>, phase: Phase) -> SceneUpdate {
        let mut ent = Entity::new(ns, NED, "guidance");
        let orange = rgba(1.0, 0.6, 0.0, 1.0);
        let yellow = rgba(1.0, 0.9, 0.2, 0.8);
        for p in &self.carrots {
            ent.spheres.push(ball(*p, 30.0, yellow));
        }
        if self.carrots.len() > 1 {
            ent.lines
                .push(line(LINE_STRIP, self.carrots.clone(), 1.5, yellow));
        }
        if let Some(c) = carrot {
            ent.spheres.push(ball(c, 60.0, orange));
            ent.texts.push(label(
                &Vector3::new(c.x, c.y, c.z - 80.0),
                &format!("carrot ({})", phase_name(phase)),
                orange,
            ));
        }
        SceneUpdate::of(vec![ent])
    }
}

/// The flown path in `ned` from `first_ns` on, with markers at parafoil deployment (at
/// `deploy_altitude_m`, m) and at the end.
pub(super) fn path_scene(first_ns: u64, points: Vec<V3>, deploy_altitude_m: f64) -> SceneUpdate {
    let mut path = Entity::new(first_ns, NED, "flown_path");
    let green = rgba(0.1, 0.8, 0.2, 1.0);
    let cyan = rgba(0.2, 0.8, 1.0, 1.0);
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
    SceneUpdate::of(vec![path])
}

/// The plan made at `ns`: its waypoints in `ned` joined in flight order, the first and last
/// marked, replacing the previous plan's entity.
pub(super) fn plan_scene(ns: u64, waypoints: &[gnc::Waypoint], plan_index: u32) -> SceneUpdate {
    let mut ent = Entity::new(ns, NED, "plan");
    let magenta = rgba(0.9, 0.3, 0.9, 0.9);
    let points: Vec<V3> = waypoints
        .iter()
        .map(|w| to_cm(guidance_point(w.north_m, w.east_m, w.altitude_m)))
        .collect();
    for p in &points {
        ent.spheres.push(ball(*p, 20.0, magenta));
    }
    if let Some(first) = points.first() {
        ent.texts.push(label(
            &Vector3::new(first.x, first.y, first.z - 80.0),
            &format!("plan {plan_index}: {} waypoints", points.len()),
            magenta,
        ));
    }
    if points.len() > 1 {
        ent.lines.push(line(LINE_STRIP, points, 1.5, magenta));
    }
    SceneUpdate::of(vec![ent])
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
