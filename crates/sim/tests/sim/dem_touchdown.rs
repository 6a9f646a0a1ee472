//! Touchdown on the scenario's elevation model (`environment.surface.elevation_file`): every
//! vehicle model lands where its height above the terrain crosses zero, and the GNC, which
//! knows the terrain only from its onboard map, guides to the target's ground and flares above
//! the terrain under it.

use std::path::Path;

use gnc::Phase;
use titan_env::frame;
use titan_sim::scenario::screening::screening;
use titan_sim::{Observer, RunResult, RunStatus, Sample, Scenario, fly};

use crate::gnc_support::{HELD_OUT_SEED, SHORT_DESCENT, median};

/// Elevation of the plateau, m above the reference sphere.
const PLATEAU_M: f64 = 500.0;

/// Every cell of the test's class map textured: only the elevation differs from the flat case.
const CLASSES: &str = "ncols 1\nnrows 1\nxllcorner -1000\nyllcorner -1000\ncellsize 2000\n\
NODATA_value -9999\n0\n";

/// An ESRI ASCII elevation grid of 1 km cells over north and east -40..40 km (m, NED at the
/// target), each cell's value `elevation(north_m, east_m)` at its centre (m).
fn dem(elevation: impl Fn(f64, f64) -> f64) -> String {
    let n = 80;
    let mut text =
        format!("ncols {n}\nnrows {n}\nxllcorner -40000\nyllcorner -40000\ncellsize 1000\n");
    // ESRI grids list the northernmost row first.
    for row in (0..n).rev() {
        let north = -39_500.0 + 1000.0 * f64::from(row);
        let cells: Vec<String> = (0..n)
            .map(|col| {
                let east = -39_500.0 + 1000.0 * f64::from(col);
                format!("{}", elevation(north, east))
            })
            .collect();
        text.push_str(&cells.join(" "));
        text.push('\n');
    }
    text
}

/// A plateau at [`PLATEAU_M`] wherever a cell's centre is within 20 km of the target, the
/// reference sphere beyond (the rim a 1 km bilinear slope).
fn plateau(north_m: f64, east_m: f64) -> f64 {
    if north_m.hypot(east_m) <= 20_000.0 {
        PLATEAU_M
    } else {
        0.0
    }
}

/// The embedded default with the YAML `overlay` (no `environment` section), the YAML
/// `environment` (lines indented under `environment:`) and the elevation grid `dem`, written
/// to `dir` beside a textured class map.
fn on_terrain(dir: &Path, overlay: &str, environment: &str, dem: &str) -> Scenario {
    std::fs::write(dir.join("classes.asc"), CLASSES).unwrap();
    std::fs::write(dir.join("dem.asc"), dem).unwrap();
    let yaml = format!(
        "{overlay}\nenvironment:\n{environment}  surface:\n    classes_file: classes.asc\n    \
         elevation_file: dem.asc\n"
    );
    Scenario::from_yaml_str(&yaml, "dem test", Some(dir)).expect("valid test scenario")
}

/// Turbulence off (the `environment` lines of [`on_terrain`]). The model's boundary layer
/// (its weaker, shorter turbulence) is the lowest 300 m of spherical altitude, so a plateau
/// 500 m up is flown in the aloft turbulence down to its surface: where a test compares a
/// few runs over terrain with flat ground, or needs a glide to be straight, it turns the
/// turbulence off to compare like with like.
const NO_TURBULENCE: &str = "  wind:\n    perturbations:\n      turbulence: {enabled: false}\n";

/// The embedded default with the YAML `overlay` on flat ground.
fn flat(overlay: &str) -> Scenario {
    Scenario::from_yaml_str(overlay, "flat test", None).expect("valid test scenario")
}

/// What a run's last sample (its touchdown) showed, and where the flare began.
#[derive(Debug, Default)]
struct Touchdown {
    /// Spherical altitude (m) and north and east (m) of the first sample in the flare.
    flare_start: Option<(f64, f64, f64)>,
    /// The sample's reported altitude, m.
    reported_altitude_m: f64,
    /// The spherical altitude of the sample's position, m (the payload's for a multibody
    /// vehicle).
    altitude_m: f64,
    /// North and east of the sample's position, m.
    north_east_m: (f64, f64),
    phase: Option<Phase>,
}

impl Observer for Touchdown {
    fn sample(&mut self, s: &Sample<'_>) {
        let p = s.state.position_ned_m;
        self.reported_altitude_m = s.altitude_m;
        self.altitude_m = frame::altitude_m(&p);
        self.north_east_m = (p.x, p.y);
        self.phase = Some(s.phase);
        if s.phase == Phase::Flare && self.flare_start.is_none() {
            self.flare_start = Some((self.altitude_m, p.x, p.y));
        }
    }
}

/// Flies run `run` of the held-out seed, with its touchdown sample.
fn fly_to_touchdown(s: &Scenario, run: u64) -> (RunResult, Touchdown) {
    let mut td = Touchdown::default();
    let r = fly(s, HELD_OUT_SEED, run, &mut td).expect("the scenario runs");
    (r, td)
}

/// Checks that `s` (`label`) lands run `run` on its terrain: touched down, at the map's
/// elevation under the landing point (within 1 m, the sample and the truth alike), the last
/// sample at the row's landing point. Returns the row, the elevation there (m) and the
/// touchdown's observer.
fn lands_on_the_terrain(s: &Scenario, run: u64, label: &str) -> (RunResult, f64, Touchdown) {
    let (r, td) = fly_to_touchdown(s, run);
    let ground = s.surface().elevation_m(r.landing_north_m, r.landing_east_m);
    eprintln!(
        "{label} run {run}: {} miss {:.1} m, vz {:.2} m/s, touchdown at {:.2} m on ground at \
         {ground:.2} m, phase {:?}",
        r.status.as_str(),
        r.miss_m,
        r.touchdown_vertical_m_s,
        td.altitude_m,
        td.phase
    );
    assert!(r.status.touched_down(), "{label} run {run}: {r:?}");
    assert_eq!(
        td.north_east_m,
        (r.landing_north_m, r.landing_east_m),
        "{label} run {run}: the touchdown sample"
    );
    assert!(
        (td.altitude_m - ground).abs() < 1.0,
        "{label} run {run}: touched down at {} m over ground at {ground} m",
        td.altitude_m
    );
    assert!(
        (td.reported_altitude_m - ground).abs() < 1.0,
        "{label} run {run}: reported {} m",
        td.reported_altitude_m
    );
    (r, ground, td)
}

#[test]
fn descents_from_40_km_land_on_a_plateau_at_the_target() {
    // The default descent (40 km up, 42 km out, in the default turbulence) onto a 500 m
    // plateau 20 km in radius. The GNC reads the plateau from its onboard map: it plans down to
    // the target's ground and flares 25 m above the terrain under it. Were it to plan to the
    // sphere it would arrive with 500 m to spare (700 m of glide at the surface's glide ratio
    // of 1.4) and never flare; were the truth to end at the sphere it would touch down 500 m low.
    let dir = tempfile::tempdir().unwrap();
    let on_plateau = on_terrain(dir.path(), "", "", &dem(plateau));
    let flat = flat("");
    let (mut misses, mut flat_misses) = (Vec::new(), Vec::new());
    for run in 0..16 {
        let (r, ground, td) = lands_on_the_terrain(&on_plateau, run, "plateau");
        let (f, flat_td) = fly_to_touchdown(&flat, run);
        eprintln!(
            "flat run {run}: miss {:.1} m, vz {:.2} m/s",
            f.miss_m, f.touchdown_vertical_m_s
        );
        assert_eq!(r.status, RunStatus::Landed, "run {run}");
        assert_eq!(ground, PLATEAU_M, "run {run}: on the plateau");
        // The flat run still lands on the sphere.
        assert_eq!(flat_td.reported_altitude_m, 0.0, "run {run}");
        assert!(flat_td.altitude_m.abs() < 1.0, "run {run}");
        // The flare began 25 m above the plateau, give or take the navigation's vertical
        // error once the altimeter has lost its lock at 150 m (within 12 m over 16 runs).
        assert_eq!(td.phase, Some(Phase::Flare), "run {run}");
        let (alt, n, e) = td.flare_start.expect("a flare");
        let flare_height = alt - on_plateau.surface().elevation_m(n, e);
        assert!(
            (10.0..40.0).contains(&flare_height),
            "run {run}: flare at {flare_height} m above the ground"
        );
        // The usual band of the flared touchdown: full brakes from 25 m bring the sink to
        // ~3.9 m/s, without them ~4.5 m/s (gnc_landing). 16 runs gave 3.2-3.7 m/s on flat
        // ground and 3.2-4.2 m/s on the plateau, whose air is 2.5% thinner (1.3% on the
        // speed) and whose surface lies in the aloft turbulence ([`NO_TURBULENCE`]).
        let vz = r.touchdown_vertical_m_s;
        assert!((3.0..4.4).contains(&vz), "run {run}: {vz} m/s");
        // The landing acceptance of the flat descents (gnc_landing: every run within 150 m,
        // the median within 50 m): the plateau changes what the guidance lands on, not how
        // it navigates or steers, so it is held to the same bounds (these 16 runs: median 23 m
        // on the plateau, 21 m flat; the largest 91 and 78 m).
        assert!(r.miss_m < 150.0, "run {run}: miss {} m", r.miss_m);
        misses.push(r.miss_m);
        flat_misses.push(f.miss_m);
    }
    misses.sort_by(f64::total_cmp);
    flat_misses.sort_by(f64::total_cmp);
    assert!(median(&misses) <= 50.0, "{misses:?} (flat {flat_misses:?})");
}

#[test]
fn every_vehicle_model_touches_down_on_the_plateau() {
    // A short descent (5 km up, 3.6 km out, no turbulence) over the plateau: the point mass,
    // its screening form (1 Hz GNC) and the multibody vehicle stop at its surface as the
    // rigid body does, and land within the short descent's per-run acceptance (150 m,
    // gnc_landing; 8 runs of each without turbulence: at most 128 m, flat ground 186 m).
    let dir = tempfile::tempdir().unwrap();
    let grid = dem(plateau);
    let point_mass = format!("{SHORT_DESCENT}vehicle: {{model: point_mass}}\n");
    let multibody = format!("{SHORT_DESCENT}vehicle: {{model: multibody_9dof}}\n");
    let rigid = on_terrain(dir.path(), SHORT_DESCENT, NO_TURBULENCE, &grid);
    let screened = screening(&rigid).unwrap();
    for (label, s) in [
        ("rigid", rigid),
        (
            "point mass",
            on_terrain(dir.path(), &point_mass, NO_TURBULENCE, &grid),
        ),
        ("screening", screened),
        (
            "multibody",
            on_terrain(dir.path(), &multibody, NO_TURBULENCE, &grid),
        ),
    ] {
        for run in 0..2 {
            let (r, ground, td) = lands_on_the_terrain(&s, run, label);
            assert_eq!(ground, PLATEAU_M, "{label} run {run}");
            assert_eq!(r.status, RunStatus::Landed, "{label} run {run}");
            assert_eq!(td.phase, Some(Phase::Flare), "{label} run {run}");
            assert!(r.miss_m < 150.0, "{label} run {run}: miss {} m", r.miss_m);
        }
    }
}

#[test]
fn an_unguided_glide_stops_on_the_hillside_in_its_way() {
    // GNC off, brakes off, calm: a straight glide north from 1.5 km up, 3 km south of the
    // target, which on flat ground carries it 2.1 km (the glide ratio of 1.4 at the surface).
    // A ridge rises from the sphere at 2 km south of the target to 1 km at the target, one
    // in two: the glide meets its slope at ~1.35 km south, ~320 m up, and touches down there,
    // ~450 m short of where it lands on flat ground (where, flying through the ridge, it
    // would stop 550 m under its surface).
    let overlay = "
mission:
  initial: {north_m: -3000, east_m: 0, altitude_m: 1500, airspeed_m_s: 7, heading_deg: 0}
gnc: {mode: off, off_delta_a: 0.0, off_delta_s: 0.0}
";
    let calm = "  wind:\n    profile: {model: calm}\n    perturbations:\n      \
                large_scale: {enabled: false}\n      turbulence: {enabled: false}\n";
    let ridge = |north_m: f64, _east_m: f64| (0.5 * (north_m + 2000.0)).clamp(0.0, 1000.0);
    let dir = tempfile::tempdir().unwrap();
    let hill = on_terrain(dir.path(), overlay, calm, &dem(ridge));
    let flat_dir = tempfile::tempdir().unwrap();
    let level = on_terrain(flat_dir.path(), overlay, calm, &dem(|_, _| 0.0));
    let (r, ground, _) = lands_on_the_terrain(&hill, 0, "ridge");
    let (f, _, _) = lands_on_the_terrain(&level, 0, "level");
    assert!(
        ground > 100.0 && ground < 900.0,
        "on the slope: ground at {ground} m"
    );
    assert!(
        r.landing_north_m < f.landing_north_m - 300.0,
        "stopped by the ridge at {} m north, {} m on flat ground",
        r.landing_north_m,
        f.landing_north_m
    );
}
