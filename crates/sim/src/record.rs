//! Recorders: observers that write what a run did. They read, never steer.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::runner::{Observer, Sample, phase_name};

/// Error of a recorder: the output file could not be created or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {message}", path.display())]
pub struct RecordError {
    /// The output file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// A file written under a temporary name in the same folder and renamed into place only when
/// complete, so a failure never leaves a half-written file behind.
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates the temporary file next to `path`; fails early if the folder is not writable.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let err = |e: std::io::Error| RecordError {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let name = path.file_name().ok_or_else(|| RecordError {
            path: path.to_path_buf(),
            message: "not a file name".to_owned(),
        })?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.partial", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let file = File::create(&temp).map_err(err)?;
        Ok(Self {
            path: path.to_path_buf(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Flushes and renames the file into place.
    pub fn commit(mut self) -> Result<(), RecordError> {
        let err = |e: std::io::Error| RecordError {
            path: self.path.clone(),
            message: e.to_string(),
        };
        let mut w = self.writer.take().expect("writer present until commit");
        w.flush().map_err(err)?;
        w.get_ref().sync_all().map_err(err)?;
        drop(w);
        std::fs::rename(&self.temp, &self.path).map_err(err)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            // Not committed: remove the partial file.
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Column names of the trajectory CSV, with units.
pub const TRAJECTORY_COLUMNS: &[&str] = &[
    "time_s",
    "north_m",
    "east_m",
    "down_m",
    "altitude_m",
    "vel_north_m_s",
    "vel_east_m_s",
    "vel_down_m_s",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "airspeed_m_s",
    "alpha_deg",
    "beta_deg",
    "delta_a_cmd",
    "delta_s_cmd",
    "delta_a",
    "delta_s",
    "phase",
    "density_kg_m3",
    "density_est_kg_m3",
    "wind_north_m_s",
    "wind_east_m_s",
    "wind_est_north_m_s",
    "wind_est_east_m_s",
    "nav_north_m",
    "nav_east_m",
    "altitude_est_m",
    "heading_cmd_deg",
    "heading_deg",
    "distance_to_target_m",
];

/// Writes the trajectory, one row per GNC tick, as CSV (NED at the target, SI, angles in degrees).
pub struct CsvTrajectory {
    file: AtomicFile,
    error: Option<std::io::Error>,
}

impl CsvTrajectory {
    /// Opens `path` (atomically: see [`AtomicFile`]) and writes the header.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let mut file = AtomicFile::create(path)?;
        writeln!(file.writer(), "{}", TRAJECTORY_COLUMNS.join(",")).map_err(|e| RecordError {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(Self { file, error: None })
    }

    /// Completes the file; reports the first write error, if any.
    pub fn finish(self) -> Result<(), RecordError> {
        if let Some(e) = self.error {
            return Err(RecordError {
                path: self.file.path.clone(),
                message: e.to_string(),
            });
        }
        self.file.commit()
    }
}

impl Observer for CsvTrajectory {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() {
            return;
        }
        let p = s.state.position_ned_m;
        let v = s.state.velocity_ned_m_s();
        let (roll, pitch, yaw) = s.state.euler_angles();
        let w = s.state.rates_body_rad_s;
        let tel = s.telemetry;
        let d = s.state.deflection;
        let a = s.aero;
        let row = format!(
            "{:.2},{:.3},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.4},{:.3},{:.3},{:.4},{:.4},{:.4},{:.4},{},{:.6},{:.6},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
            s.time_s,
            p.x,
            p.y,
            p.z,
            s.altitude_m,
            v.x,
            v.y,
            v.z,
            roll.to_degrees(),
            pitch.to_degrees(),
            yaw.to_degrees(),
            w.x.to_degrees(),
            w.y.to_degrees(),
            w.z.to_degrees(),
            a.airspeed_m_s,
            a.alpha_rad.to_degrees(),
            a.beta_rad.to_degrees(),
            s.command.delta_a,
            s.command.delta_s,
            d.delta_a,
            d.delta_s,
            phase_name(s.phase),
            s.env.density_kg_m3,
            tel.density_est_kg_m3,
            s.env.wind_ned_m_s.x,
            s.env.wind_ned_m_s.y,
            tel.wind_est_ned_m_s.x,
            tel.wind_est_ned_m_s.y,
            tel.position_est_ned_m.x,
            tel.position_est_ned_m.y,
            tel.altitude_est_m,
            tel.heading_cmd_rad.to_degrees(),
            yaw.to_degrees(),
            p.x.hypot(p.y),
        );
        if let Err(e) = writeln!(self.file.writer(), "{row}") {
            self.error = Some(e);
        }
    }
}

/// The trajectory kept in memory, one entry per GNC tick (for the Python bindings and tests).
/// Vectors are NED at the target (m, m/s); angles in radians.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrajectoryBuffer {
    /// Simulation time, s.
    pub time_s: Vec<f64>,
    /// Position, m, NED.
    pub position_ned_m: Vec<[f64; 3]>,
    /// Altitude above the reference sphere, m.
    pub altitude_m: Vec<f64>,
    /// Ground velocity, m/s, NED.
    pub velocity_ned_m_s: Vec<[f64; 3]>,
    /// Euler angles (roll, pitch, yaw), rad.
    pub euler_rad: Vec<[f64; 3]>,
    /// Body rates (p, q, r), rad/s.
    pub rates_body_rad_s: Vec<[f64; 3]>,
    /// Airspeed, m/s.
    pub airspeed_m_s: Vec<f64>,
    /// Canopy angle of attack, rad.
    pub alpha_rad: Vec<f64>,
    /// Canopy sideslip, rad.
    pub beta_rad: Vec<f64>,
    /// Commanded (delta_a, delta_s), fractions of full deflection.
    pub command: Vec<[f64; 2]>,
    /// Actual (delta_a, delta_s), fractions of full deflection.
    pub deflection: Vec<[f64; 2]>,
    /// Guidance phase name.
    pub phase: Vec<&'static str>,
    /// True density, kg/m^3.
    pub density_kg_m3: Vec<f64>,
    /// Estimated density, kg/m^3.
    pub density_est_kg_m3: Vec<f64>,
    /// True wind, m/s, NED.
    pub wind_ned_m_s: Vec<[f64; 3]>,
    /// Estimated wind, m/s, NED.
    pub wind_est_ned_m_s: Vec<[f64; 3]>,
    /// Navigation position estimate, m, NED.
    pub position_est_ned_m: Vec<[f64; 3]>,
    /// Commanded heading, rad.
    pub heading_cmd_rad: Vec<f64>,
}

impl Observer for TrajectoryBuffer {
    fn sample(&mut self, s: &Sample<'_>) {
        let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let (roll, pitch, yaw) = s.state.euler_angles();
        let tel = s.telemetry;
        self.time_s.push(s.time_s);
        self.position_ned_m.push(v3(&s.state.position_ned_m));
        self.altitude_m.push(s.altitude_m);
        self.velocity_ned_m_s.push(v3(&s.state.velocity_ned_m_s()));
        self.euler_rad.push([roll, pitch, yaw]);
        self.rates_body_rad_s.push(v3(&s.state.rates_body_rad_s));
        self.airspeed_m_s.push(s.aero.airspeed_m_s);
        self.alpha_rad.push(s.aero.alpha_rad);
        self.beta_rad.push(s.aero.beta_rad);
        self.command.push([s.command.delta_a, s.command.delta_s]);
        self.deflection
            .push([s.state.deflection.delta_a, s.state.deflection.delta_s]);
        self.phase.push(phase_name(s.phase));
        self.density_kg_m3.push(s.env.density_kg_m3);
        self.density_est_kg_m3.push(tel.density_est_kg_m3);
        self.wind_ned_m_s.push(v3(&s.env.wind_ned_m_s));
        self.wind_est_ned_m_s.push(v3(&tel.wind_est_ned_m_s));
        self.position_est_ned_m.push(v3(&tel.position_est_ned_m));
        self.heading_cmd_rad.push(tel.heading_cmd_rad);
    }
}
