//! Tests of the Huygens readers and replay.

use nalgebra::Vector3;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{
    AtmosphereModel, EnvSample, Environment, Exponential, GravityModel, TabulatedWind, WindField,
    WindModel, WindProfile, WindRow, frame,
};

use super::pds::*;
use super::replay::*;
use super::*;

/// The repository's Huygens folder: the tests that need it fail when it is missing.
fn data_dir() -> PathBuf {
    let d = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/huygens"));
    assert!(
        d.is_dir(),
        "the Huygens data folder {} is missing",
        d.display()
    );
    d
}

const HASI_SAMPLE: &str = "   60545; 146797.0;   275.00000; 167.0835; 0.0056589\r\n\
                           65226; 146527.0;   276.00000; 166.5414; 0.0056572\r\n\
                           69906; 146260.0;   278.00000; 165.6781; 0.0057393\r\n";

fn hasi_err(text: &str) -> (usize, String) {
    match parse_hasi_descent(text, Path::new("H.TAB")).unwrap_err() {
        ValidateError::Row { line, message, .. } => (line, message),
        e => panic!("expected a row error, got {e}"),
    }
}

#[test]
fn reads_hasi_rows_with_units() {
    let rows = parse_hasi_descent(HASI_SAMPLE, Path::new("H.TAB")).unwrap();
    assert_eq!(rows.len(), 3);
    // The file's first row, converted: ms -> s.
    assert_eq!(rows[0].time_s, 60.545);
    assert_eq!(rows[0].altitude_m, 146_797.0);
    assert_eq!(rows[0].pressure_pa, 275.0);
    assert_eq!(rows[0].temperature_k, 167.0835);
    assert_eq!(rows[0].density_kg_m3, 0.0056589);
}

#[test]
fn malformed_hasi_rows_name_the_line() {
    let bad = HASI_SAMPLE.replace("65226; 146527.0;", "65226; 146527.0; 1.0;");
    let (line, msg) = hasi_err(&bad);
    assert_eq!(line, 2);
    assert!(msg.contains("5") && msg.contains("columns"), "{msg}");
    let (line, msg) = hasi_err(&HASI_SAMPLE.replace("165.6781", "hot"));
    assert_eq!(line, 3);
    assert!(msg.contains("temperature") && msg.contains("hot"), "{msg}");
    let (line, msg) = hasi_err(&HASI_SAMPLE.replace("0.0057393", "-0.0057393"));
    assert_eq!(line, 3);
    assert!(msg.contains("density"), "{msg}");
    let (line, msg) = hasi_err(&HASI_SAMPLE.replace("69906", "60000"));
    assert_eq!(line, 3);
    assert!(msg.contains("time"), "{msg}");
    let (line, _) = hasi_err(&HASI_SAMPLE.replace("65226", "65.2"));
    assert_eq!(line, 2);
    // The message names the file and the line.
    let e = parse_hasi_descent(&HASI_SAMPLE.replace("65226", "x"), Path::new("H.TAB"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("H.TAB:2:"), "{e}");
    assert!(e.contains("time `x`"), "{e}");
}

#[test]
fn reads_zonal_wind_and_rejects_bad_rows() {
    let text = "2005-01-14T09:12:20.596           144.03633            98.00738             0.77428\r\n\
                2005-01-14T11:39:14.142             0.00000             0.05486             0.09049\r\n";
    let rows = parse_zonal_wind(text, Path::new("Z.TAB")).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].utc, "2005-01-14T09:12:20.596");
    assert!((rows[0].altitude_m - 144_036.33).abs() < 1e-6);
    assert_eq!(rows[0].east_m_s, 98.00738);
    assert_eq!(rows[1].error_m_s, 0.09049);
    for (broken, what) in [
        (text.replace("09:12:20.596", "09:72:20.596"), "UTC"),
        (text.replace("98.00738", "98.00738 1.0"), "4 columns"),
        (text.replace("0.77428", "-0.77428"), "error"),
        (text.replace("144.03633", "NaN"), "finite"),
    ] {
        match parse_zonal_wind(&broken, Path::new("Z.TAB")).unwrap_err() {
            ValidateError::Row { line, message, .. } => {
                assert_eq!(line, 1, "{message}");
                assert!(message.contains(what), "{message} lacks {what}");
            }
            e => panic!("expected a row error, got {e}"),
        }
    }
    assert!(matches!(
        parse_zonal_wind(text.lines().next().unwrap(), Path::new("Z.TAB")),
        Err(ValidateError::Table { .. })
    ));
}

fn wind_row(z_m: f64, east: f64) -> ZonalWindRow {
    ZonalWindRow {
        utc: "2005-01-14T10:00:00.000".into(),
        altitude_m: z_m,
        east_m_s: east,
        error_m_s: 0.0,
    }
}

#[test]
fn wind_table_sorts_and_averages_repeated_altitudes() {
    let rows = [
        wind_row(1000.0, 4.0),
        wind_row(0.0, 1.0),
        wind_row(0.0, -0.5),
        wind_row(0.0, 0.5),
    ];
    let w = dwe_wind(&rows).unwrap();
    // Hand calculation: (1 - 0.5 + 0.5) / 3 = 1/3 at 0 m; halfway to 4 m/s at 500 m.
    assert_eq!(w.rows().len(), 2);
    assert!((w.rows()[0].east_m_s - 1.0 / 3.0).abs() < 1e-12);
    assert!((w.wind_ned_m_s(500.0).y - (1.0 / 3.0 + 4.0) / 2.0).abs() < 1e-12);
    assert_eq!(w.wind_ned_m_s(500.0).x, 0.0);
}

fn hasi_row(t: f64, z: f64) -> HasiRow {
    HasiRow {
        time_s: t,
        altitude_m: z,
        pressure_pa: 1000.0,
        temperature_k: 100.0,
        density_kg_m3: 0.01 + 1e-6 * (10_000.0 - z),
    }
}

#[test]
fn atmosphere_table_sorts_and_keeps_the_first_of_repeats() {
    let mut rows = vec![
        hasi_row(0.0, 300.0),
        hasi_row(1.0, 200.0),
        hasi_row(2.0, 100.0),
    ];
    let mut repeat = hasi_row(3.0, 200.0);
    repeat.density_kg_m3 = 1.0;
    rows.push(repeat);
    let atm = hasi_atmosphere(&rows).unwrap();
    let alts: Vec<f64> = atm.rows().iter().map(|r| r.altitude_m).collect();
    assert_eq!(alts, [100.0, 200.0, 300.0]);
    assert_eq!(atm.rows()[1].density_kg_m3, rows[1].density_kg_m3);
}

#[test]
fn hasi_rate_and_data_drift_on_a_hand_profile() {
    // 10 m/s down from 10 km, one row every 5 s.
    let rows: Vec<HasiRow> = (0..=200)
        .map(|i| hasi_row(5.0 * i as f64, 10_000.0 - 50.0 * i as f64))
        .collect();
    for z in [9_000.0, 5_000.0, 120.0] {
        let rate = hasi_descent_rate_m_s(&rows, z).unwrap();
        assert!((rate - 10.0).abs() < 1e-9, "{rate}");
    }
    assert!(hasi_descent_rate_m_s(&rows, 20_000.0).is_none());
    // Constant 20 m/s east: 8 km -> 2 km takes 600 s, so 12 km at altitude; over the
    // ground the mean of R / (R + z) over 2-8 km is R ln((R + 8 km) / (R + 2 km)) / 6 km.
    let wind = TabulatedWind::new(vec![
        WindRow {
            altitude_m: 0.0,
            north_m_s: 0.0,
            east_m_s: 20.0,
        },
        WindRow {
            altitude_m: 20_000.0,
            north_m_s: 0.0,
            east_m_s: 20.0,
        },
    ])
    .unwrap();
    let at_alt = measured_profile_drift_m(&rows, &wind, 8_000.0, 2_000.0, DriftMeasure::AtAltitude);
    assert!((at_alt - 12_000.0).abs() < 1e-6, "{at_alt}");
    let ground = measured_profile_drift_m(&rows, &wind, 8_000.0, 2_000.0, DriftMeasure::Ground);
    let r = MEAN_RADIUS_M;
    let expected = 12_000.0 * r * ((r + 8_000.0) / (r + 2_000.0)).ln() / 6_000.0;
    assert!((ground - expected).abs() < 0.01, "{ground} vs {expected}");
}

#[test]
fn lag_correction_of_a_linear_profile_is_a_shift_by_the_lag_length() {
    // u = 2 + 0.01 z: w = u - L du/dz = u - 0.01 L exactly (central difference of a line).
    let probe = TabulatedWind::new(
        [0.0, 1_000.0, 2_000.0, 3_000.0]
            .iter()
            .map(|&z| WindRow {
                altitude_m: z,
                north_m_s: 0.0,
                east_m_s: 2.0 + 0.01 * z,
            })
            .collect(),
    )
    .unwrap();
    let w = probe_lag_corrected_wind(&probe, |_| 200.0).unwrap();
    for (r, p) in w.rows()[1..3].iter().zip(&probe.rows()[1..3]) {
        assert!((r.east_m_s - (p.east_m_s - 2.0)).abs() < 1e-9, "{r:?}");
        assert_eq!(r.north_m_s, 0.0);
    }
}

/// A drogue in a uniform shear lags by the lag length L = 2 (m / C_D A) / rho that
/// `probe_lag_corrected_wind` removes: it carries the wind from L above, so between two
/// altitudes it drifts `b L dz / V` further than the air it falls through.
#[test]
fn drogue_lags_a_shear_by_the_lag_length() {
    let (rho, m_per_cda, b) = (0.01, 7.1, 0.005);
    let lag_length = 2.0 * m_per_cda / rho; // 1420 m
    let env = Environment {
        // A 1e12 m scale height: uniform density for this purpose.
        atmosphere: AtmosphereModel::Exponential(Exponential::new(rho, 1e12).unwrap()),
        gravity: GravityModel::constant(1.35).unwrap(),
        wind: WindModel {
            profile: WindProfile::Table(
                TabulatedWind::new(
                    [0.0, 30_000.0]
                        .iter()
                        .map(|&z| WindRow {
                            altitude_m: z,
                            north_m_s: 0.0,
                            east_m_s: b * z,
                        })
                        .collect(),
                )
                .unwrap(),
            ),
            meridional_m_s: 0.0,
        },
        density_scale: 1.0,
    };
    let config = ReplayConfig {
        main_mass_per_drag_area_kg_m2: m_per_cda,
        switch_time_s: 1e9,
        ..ReplayConfig::default()
    };
    let start = hasi_row(0.0, 20_000.0);
    let (z1, z2) = (15_000.0, 5_000.0);
    let f = fly_replay(&env, &start, &config, &[z1, z2]).unwrap();
    let (a, c) = (f.crossings[0].unwrap(), f.crossings[1].unwrap());
    let v = (z1 - z2) / (c.time_s - a.time_s);
    // The air's own drift along the same timeline: integral of b z dt = b (z1^2 - z2^2) / 2V.
    let air = b * (z1 * z1 - z2 * z2) / (2.0 * v);
    let excess = (c.path_east_m - a.path_east_m) - air;
    let expected = b * lag_length * (z1 - z2) / v; // ~1.6 km
    // 2%: the horizontal airspeed (~7 m/s of ~44) adds ~1.3% to |v_r|, shortening the lag.
    assert!(
        ((excess - expected) / expected).abs() < 0.02,
        "excess {excess} m, expected {expected} m"
    );
}

#[test]
fn wind_is_laid_into_the_local_horizontal_and_arcs_follow_the_sphere() {
    // 3 degrees east of the target at 100 km.
    let theta = 3.0_f64.to_radians();
    let r = MEAN_RADIUS_M + 100_000.0;
    let p = frame::centre_ned_m() + Vector3::new(0.0, theta.sin(), -theta.cos()) * r;
    let e = EnvSample {
        density_kg_m3: 0.02,
        gravity_ned_m_s2: Vector3::zeros(),
        wind_ned_m_s: Vector3::new(0.0, 100.0, 0.0),
        wind_rate_ned_m_s2: Vector3::zeros(),
    };
    let w = with_local_horizontal_wind(e, &p).wind_ned_m_s;
    let up = -frame::local_down_ned(&p);
    assert!(w.dot(&up).abs() < 1e-9, "vertical part {}", w.dot(&up));
    assert!((w.norm() - 100.0).abs() < 1e-9);
    // Hand calculation: arc = R theta on the reference sphere, whatever the altitudes.
    let above_target = Vector3::new(0.0, 0.0, -50_000.0);
    assert!((east_arc_m(&above_target, &p) - MEAN_RADIUS_M * theta).abs() < 1e-6);
    assert!((east_arc_m(&p, &above_target) + MEAN_RADIUS_M * theta).abs() < 1e-6);
}

#[test]
fn missing_folder_and_bad_settings_are_classified() {
    let e = load_huygens(Path::new("/nonexistent/huygens")).unwrap_err();
    assert!(e.is_input());
    assert!(e.to_string().contains("/nonexistent/huygens"));
    let data = HuygensData {
        dir: PathBuf::from("."),
        hasi: vec![
            hasi_row(0.0, 2_000.0),
            hasi_row(100.0, 1_000.0),
            hasi_row(200.0, 0.0),
        ],
        wind: vec![wind_row(0.0, 1.0), wind_row(2_000.0, 2.0)],
    };
    let config = ReplayConfig {
        stabilizer_mass_per_drag_area_kg_m2: -1.0,
        ..ReplayConfig::default()
    };
    let e = replay_huygens(&data, &config).unwrap_err();
    assert!(
        matches!(
            e,
            ValidateError::Model {
                field: "stabilizer_mass_per_drag_area_kg_m2",
                ..
            }
        ),
        "{e}"
    );
    assert!(!e.is_input());
}

/// The data files alone reproduce the published drift: Bird et al.'s 165.8 km is the DWE
/// speed summed at altitude along the descent (not the ground arc, ~5 km shorter).
#[test]
fn data_files_reproduce_the_published_drift() {
    let dir = data_dir();
    let data = load_huygens(&dir).unwrap();
    assert_eq!(data.hasi.len(), 1816); // .LBL: ROWS = 1816
    assert_eq!(data.wind.len(), 2915); // .LBL: ROWS = 2915
    let wind = dwe_wind(&data.wind).unwrap();
    let top = wind.rows().last().unwrap().altitude_m;
    let d = measured_profile_drift_m(&data.hasi, &wind, top, 0.0, DriftMeasure::AtAltitude);
    assert!((d - MEASURED_DRIFT_M).abs() < 1_000.0, "{d}");
    let g = measured_profile_drift_m(&data.hasi, &wind, top, 0.0, DriftMeasure::Ground);
    assert!(d - g > 4_000.0 && d - g < 7_000.0, "{d} vs {g}");
    // HASI's own descent rates agree with the published ones to their last digit.
    for (z, published) in MEASURED_DESCENT_RATES {
        let rate = hasi_descent_rate_m_s(&data.hasi, z).unwrap();
        assert!(
            (rate - published).abs() < 0.06,
            "{z}: {rate} vs {published}"
        );
    }
}

#[test]
fn replay_matches_huygens_and_the_step_is_converged() {
    let dir = data_dir();
    let data = load_huygens(&dir).unwrap();
    let r = replay_huygens(&data, &ReplayConfig::default()).unwrap();
    // Acceptance (data README 8869.8 s within 2%; Bird et al. 165.8 km within 3 km).
    assert!(
        r.time_error_fraction.abs() <= 0.02,
        "{}",
        r.time_error_fraction
    );
    assert!(r.drift_error_m.abs() <= 3_000.0, "{}", r.drift_error_m);
    assert!(r.passed);
    // The main canopy is released at T0 + 900 s near 111 km (docs/physics.md section 5).
    assert!((r.switch_altitude_m - 111_000.0).abs() < 1_000.0);
    // The replay follows the HASI timeline: within 30 s at every published altitude.
    for rate in &r.rates {
        let hasi = rate.hasi_time_s.unwrap();
        assert!((rate.simulated_time_s - hasi).abs() < 30.0, "{rate:?}");
    }
    // Halving the 0.2 s step changes nothing at the scale of the comparison.
    assert!(r.step_check.descent_time_change_s.abs() < 0.01);
    assert!(r.step_check.drift_change_m.abs() < 1.0);
}

/// The tables built into the binary are the repository's files, read the same way.
#[test]
fn embedded_tables_are_the_repository_files() {
    let embedded = embedded_huygens().unwrap();
    let loaded = load_huygens(&data_dir()).unwrap();
    assert_eq!(embedded.hasi, loaded.hasi);
    assert_eq!(embedded.wind, loaded.wind);
    assert_eq!(embedded.dir, PathBuf::from(EMBEDDED_SOURCE));
}
