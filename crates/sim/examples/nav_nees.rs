//! Tunes the navigation filter: flies N dispersed runs of a scenario (default: the embedded
//! one) on a tuning seed and prints, every 100 s after deployment, the run-averaged NEES of
//! the horizontal position, position and velocity, and each axis' mean squared normalised
//! error (1 for a consistent filter). The consistency test uses a held-out seed.
//!
//! `cargo run --release -p titan-sim --example nav_nees -- [N] [seed] [scenario.yaml]`
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use titan_sim::campaign::draws;
use titan_sim::{Observer, Sample};

const STEP_S: f64 = 100.0;
const TIMES: usize = 50;

/// Per sampled time: [hNEES, pNEES, vNEES, eN, eE, eD, evN, evE, evD] (normalised squares).
#[derive(Default)]
struct Rows {
    rows: Vec<[f64; 9]>,
    /// Per sampled time: [wind down m/s, alpha rad, beta rad, signed evD m/s, altitude m].
    truth: Vec<[f64; 9]>,
}

fn nees(e: &Vector3<f64>, p: &Matrix3<f64>) -> f64 {
    p.try_inverse()
        .map_or(f64::INFINITY, |inv| (e.transpose() * inv * e)[(0, 0)])
}

impl Observer for Rows {
    fn sample(&mut self, s: &Sample<'_>) {
        let due = (self.rows.len() + 1) as f64 * STEP_S;
        if self.rows.len() >= TIMES || s.time_s + 1e-9 < due {
            return;
        }
        let Some(n) = s.telemetry.nav else { return };
        let ep = n.position_ned_m - s.state.position_ned_m;
        let ev = n.velocity_ned_m_s - s.state.velocity_ned_m_s();
        let (pc, vc) = (n.position_cov_m2, n.velocity_cov_m2_s2);
        let ph = pc.fixed_view::<2, 2>(0, 0).into_owned();
        let h = ph.try_inverse().map_or(f64::INFINITY, |inv| {
            (ep.xy().transpose() * inv * ep.xy())[(0, 0)]
        });
        let mut r = [
            h,
            nees(&ep, &pc),
            nees(&ev, &vc),
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        for i in 0..3 {
            r[3 + i] = ep[i] * ep[i] / pc[(i, i)];
            r[6 + i] = ev[i] * ev[i] / vc[(i, i)];
        }
        self.rows.push(r);
        self.truth.push([
            s.env.wind_ned_m_s.z,
            s.aero.alpha_rad,
            s.aero.beta_rad,
            ev.z,
            s.altitude_m,
            ev.x,
            vc[(0, 0)].sqrt(),
            ep.z,
            pc[(2, 2)].sqrt(),
        ]);
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(100);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let nominal = match args.next() {
        Some(path) => titan_sim::Scenario::from_path(std::path::Path::new(&path)),
        None => titan_sim::Scenario::default_scenario(),
    }
    .unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    // Tuning knobs: NAV_<FIELD>=value overrides a navigation-filter setting.
    let knob = |name: &str| {
        std::env::var(format!("NAV_{name}"))
            .ok()
            .and_then(|v| v.parse().ok())
    };
    let nominal = nominal
        .with_gnc(|g| {
            let n = &mut g.navigation;
            for (name, field) in [
                ("VELOCITY_WALK", &mut n.velocity_walk_m_s_rt_s),
                ("VZ_WALK", &mut n.vertical_velocity_walk_m_s_rt_s),
                ("ATTITUDE_WALK", &mut n.attitude_walk_rad_rt_s),
                ("WIND_WALK", &mut n.wind_walk_m_s_rt_s),
                ("WZ_SIGMA", &mut n.vertical_wind_sigma_m_s),
                ("WZ_LENGTH", &mut n.vertical_wind_length_m),
                ("AOA_SIGMA", &mut n.angle_of_attack_sigma_rad),
                ("AOA_OFFSET_SIGMA", &mut n.angle_of_attack_offset_sigma_rad),
                ("SIDESLIP_SIGMA", &mut n.sideslip_sigma_rad),
                ("AIRSPEED_EXTRA", &mut n.airspeed_extra_sigma_m_s),
            ] {
                if let Some(v) = knob(name) {
                    *field = v;
                }
            }
            // NAV_IMU_<FIELD>=k scales what the filter assumes of the IMU (the hardware keeps
            // the scenario's).
            let i = &mut g.sensors.imu;
            for (name, field) in [
                ("IMU_ACCEL_BIAS", &mut i.accel_bias_m_s2),
                ("IMU_ACCEL_WALK", &mut i.accel_bias_walk_m_s2_rt_s),
                ("IMU_GYRO_BIAS", &mut i.gyro_bias_rad_s),
                ("IMU_GYRO_WALK", &mut i.gyro_bias_walk_rad_s_rt_s),
            ] {
                if let Some(k) = knob(name) {
                    *field *= k;
                }
            }
        })
        .unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        });
    // NAV_HW_ALT_BIAS=k scales the altimeter's per-run bias sigma, hardware and filter alike.
    let mut nominal = nominal;
    if let Some(k) = knob("HW_ALT_BIAS") {
        nominal.sensors.altimeter.relative_bias_sigma *= k;
        nominal = nominal
            .with_gnc(|g| g.sensors.altimeter.relative_bias_sigma *= k)
            .expect("valid");
    }
    if let Some(k) = knob("HW_ALT_NOISE") {
        nominal.sensors.altimeter.relative_sigma_low *= k;
        nominal.sensors.altimeter.relative_sigma_high *= k;
        nominal = nominal
            .with_gnc(|g| {
                g.sensors.altimeter.relative_sigma_low *= k;
                g.sensors.altimeter.relative_sigma_high *= k;
            })
            .expect("valid");
    }
    let runs: Vec<Rows> = (0..n)
        .into_par_iter()
        .map(|run| {
            let inputs = draws::draw_inputs(&nominal.dispersions, seed, run);
            let s = draws::apply(&nominal, &inputs);
            let mut obs = Rows::default();
            titan_sim::fly(&s, seed, run, &mut obs).expect("flies");
            obs
        })
        .collect();
    let times = runs.iter().map(|r| r.rows.len()).min().unwrap_or(0);
    let k = n as f64;
    let bounds = |dof: f64| {
        let q = |z: f64| {
            let a = 2.0 / (9.0 * dof * k);
            dof * k * (1.0 - a + z * a.sqrt()).powi(3) / k
        };
        (q(-1.959_964), q(1.959_964))
    };
    let (h2, p3) = (bounds(2.0), bounds(3.0));
    let p1 = bounds(1.0);
    println!("  t s   hNEES  pNEES  vNEES |   eN    eE    eD |  evN   evE   evD");
    let mut inside = [0usize; 3];
    for i in 0..times {
        let mut m = [0.0; 9];
        for r in &runs {
            for (a, b) in m.iter_mut().zip(r.rows[i]) {
                *a += b / k;
            }
        }
        inside[0] += (h2.0..=h2.1).contains(&m[0]) as usize;
        inside[1] += (p3.0..=p3.1).contains(&m[1]) as usize;
        inside[2] += (p3.0..=p3.1).contains(&m[2]) as usize;
        println!(
            "{:5.0} {:6.2} {:6.2} {:6.2} | {:5.2} {:5.2} {:5.2} | {:5.2} {:5.2} {:5.2}",
            (i + 1) as f64 * STEP_S,
            m[0],
            m[1],
            m[2],
            m[3],
            m[4],
            m[5],
            m[6],
            m[7],
            m[8]
        );
    }
    println!(
        "  t s  alt km  wD rms  alpha mean sd   beta mean sd   evD mean sd  | evN rms sig | eD rms sig"
    );
    for i in 0..times {
        let col = |j: usize| {
            let v: Vec<f64> = runs.iter().map(|r| r.truth[i][j]).collect();
            let m = v.iter().sum::<f64>() / k;
            let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / k).sqrt();
            (m, sd, (v.iter().map(|x| x * x).sum::<f64>() / k).sqrt())
        };
        let (w, a, b, e, h) = (col(0), col(1), col(2), col(3), col(4));
        println!(
            "{:5.0} {:6.1} {:7.3} {:7.3} {:6.3} {:7.3} {:6.3} {:7.3} {:6.3} | {:6.3} {:6.3} | {:6.1} {:6.1}",
            (i + 1) as f64 * STEP_S,
            h.0 / 1e3,
            w.2,
            a.0,
            a.1,
            b.0,
            b.1,
            e.0,
            e.1,
            col(5).2,
            col(6).0,
            col(7).2,
            col(8).0
        );
    }
    println!(
        "inside: horizontal {}/{times} [{:.2},{:.2}], position {}/{times}, velocity {}/{times} \
         [{:.2},{:.2}]; 1-dof [{:.2},{:.2}]",
        inside[0], h2.0, h2.1, inside[1], inside[2], p3.0, p3.1, p1.0, p1.1
    );
}
