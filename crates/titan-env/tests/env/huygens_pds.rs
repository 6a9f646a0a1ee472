//! Compares the built-in Huygens tables and the exponential fit against the HASI PDS product
//! HASI_L4_ATMO_PROFILE_DESCEN (data set HP-SSA-HASI-2-3-4-MISSION-V1.1) and the DWE product
//! ZONALWIND, read from the repository's copy in `data/huygens/`. A missing file fails the
//! test: without the data nothing here is checked.

use std::path::PathBuf;

use titan_env::{Atmosphere, Exponential, TabulatedAtmosphere, TabulatedWind, WindField};

/// The repository's copy of the Huygens PDS products.
const DATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/huygens");

/// The text of `file` in [`DATA_DIR`]; panics with the path if it cannot be read.
fn read_data(file: &str) -> String {
    let path = PathBuf::from(DATA_DIR).join(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "Huygens PDS file {} cannot be read ({e}); it ships with the repository in \
             data/huygens/ (see data/huygens/README.md)",
            path.display()
        )
    })
}

/// One HASI descent sample: altitude m, pressure Pa, temperature K, density kg/m^3.
struct HasiRow {
    alt_m: f64,
    p_pa: f64,
    t_k: f64,
    rho: f64,
}

/// Reads the `;`-separated HASI descent table (columns per the .LBL: time ms; altitude m;
/// pressure Pa; temperature K; density kg/m^3), sorted by increasing altitude.
fn read_hasi() -> Vec<HasiRow> {
    let text = read_data("HASI_L4_ATMO_PROFILE_DESCEN.TAB");
    let mut rows: Vec<HasiRow> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<f64> = l.split(';').map(|x| x.trim().parse().unwrap()).collect();
            HasiRow {
                alt_m: c[1],
                p_pa: c[2],
                t_k: c[3],
                rho: c[4],
            }
        })
        .collect();
    assert_eq!(rows.len(), 1816, "the .LBL says 1816 rows");
    rows.sort_by(|a, b| a.alt_m.total_cmp(&b.alt_m));
    rows
}

/// HASI sample nearest to `alt_m`.
fn nearest(rows: &[HasiRow], alt_m: f64) -> &HasiRow {
    rows.iter()
        .min_by(|a, b| (a.alt_m - alt_m).abs().total_cmp(&(b.alt_m - alt_m).abs()))
        .unwrap()
}

#[test]
fn builtin_table_interpolates_within_3_percent_of_hasi() {
    let hasi = read_hasi();
    let table = TabulatedAtmosphere::huygens();
    // Between the tabulated rows: log-linear interpolation of density and pressure versus the
    // measured profile (3%, the brief's tolerance; the actual gaps are ~1-2%). Not across the
    // 60-80 km temperature inversion, where 20 km rows are too coarse (14% at 70 km): the
    // table is only as good as its row spacing there.
    for z in [15_000.0, 25_000.0, 50_000.0] {
        let m = nearest(&hasi, z);
        assert!((m.alt_m - z).abs() < 200.0);
        let rho = table.density_kg_m3(m.alt_m);
        let p = table.pressure_pa(m.alt_m).unwrap();
        let t = table.temperature_k(m.alt_m).unwrap();
        assert!(
            (rho / m.rho - 1.0).abs() < 0.03,
            "z {z}: rho {rho} vs {}",
            m.rho
        );
        assert!(
            (p / m.p_pa - 1.0).abs() < 0.03,
            "z {z}: p {p} vs {}",
            m.p_pa
        );
        // Temperature is linear between rows: close to the profile in the troposphere (below
        // the ~44 km tropopause, docs/physics.md section 3) within 1.5 K; across the tropopause the
        // 40-60 km interpolation is 2.2 K warm at 50 km, so 3 K there.
        let tol = if z < 44_000.0 { 1.5 } else { 3.0 };
        assert!((t - m.t_k).abs() < tol, "z {z}: T {t} vs {}", m.t_k);
    }
}

#[test]
fn builtin_rows_match_hasi_samples() {
    let hasi = read_hasi();
    // Each built-in row against the nearest HASI sample (within ~150 m of the row altitude):
    // density and pressure within 1%, temperature within 0.5 K. docs/physics.md rounds to 4 digits.
    for r in TabulatedAtmosphere::huygens().rows() {
        let m = nearest(&hasi, r.altitude_m);
        assert!((m.alt_m - r.altitude_m).abs() < 150.0);
        assert!(
            (r.density_kg_m3 / m.rho - 1.0).abs() < 0.01,
            "z {}",
            r.altitude_m
        );
        assert!(
            (r.pressure_pa.unwrap() / m.p_pa - 1.0).abs() < 0.01,
            "z {}",
            r.altitude_m
        );
        assert!(
            (r.temperature_k.unwrap() - m.t_k).abs() < 0.5,
            "z {}",
            r.altitude_m
        );
    }
}

#[test]
fn exponential_within_11_percent_of_hasi_to_45_km() {
    let hasi = read_hasi();
    // docs/physics.md section 4: "within about 11% of Huygens up to 45 km" (max 10.9% near 19 km).
    let m = Exponential::default();
    let mut checked = 0;
    for r in hasi.iter().filter(|r| r.alt_m <= 45_000.0) {
        let rel = m.density_kg_m3(r.alt_m) / r.rho - 1.0;
        assert!(rel.abs() < 0.11, "z {} rel {rel}", r.alt_m);
        checked += 1;
    }
    assert!(checked > 500);
    // ...and poor above: at 80 km it is off by more than 50%.
    let r = nearest(&hasi, 80_000.0);
    assert!((m.density_kg_m3(r.alt_m) / r.rho - 1.0).abs() > 0.5);
}

#[test]
fn huygens_zonal_table_matches_dwe_product() {
    // ZONALWIND.TAB: UTC, altitude km, zonal wind m/s (+east), systematic error m/s.
    let text = read_data("ZONALWIND.TAB");
    let samples: Vec<(f64, f64)> = text
        .lines()
        .filter_map(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            (c.len() >= 3).then(|| (c[1].parse::<f64>().unwrap() * 1000.0, c[2].parse().unwrap()))
        })
        .collect();
    let table = TabulatedWind::huygens_zonal();
    // docs/physics.md's values are smoothed (40 km falls in a 39.4-40.7 km gap of the product, and
    // the samples vary by several m/s within 1 km at 80-120 km), so each built-in row must lie
    // within the range of the DWE samples within 1 km of its altitude, widened by 0.3 m/s.
    for r in table.rows() {
        let near: Vec<f64> = samples
            .iter()
            .filter(|(z, _)| (z - r.altitude_m).abs() < 1_000.0)
            .map(|s| s.1)
            .collect();
        assert!(!near.is_empty(), "no DWE samples near {} m", r.altitude_m);
        let lo = near.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = near.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w = table.wind_ned_m_s(r.altitude_m).y;
        assert!(
            (lo - 0.3..=hi + 0.3).contains(&w),
            "z {}: {w} outside DWE range [{lo}, {hi}]",
            r.altitude_m
        );
    }
}
