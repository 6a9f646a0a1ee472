//! The trajectory as CSV, one row per GNC tick, with the columns of [`CSV_COLUMNS`].

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use super::atomic::{AtomicFile, RecordError};
use super::channels::{CSV_COLUMNS, Tick, Value};
use crate::{Observer, Sample};

/// Writes the trajectory, one row per GNC tick, as CSV (NED at the target, SI, angles in
/// degrees; the columns are [`CSV_COLUMNS`]).
pub struct CsvTrajectory {
    file: AtomicFile,
    row: String,
    error: Option<std::io::Error>,
}

impl CsvTrajectory {
    /// Opens `path` (atomically: see [`AtomicFile`]) and writes the header.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let mut file = AtomicFile::create(path)?;
        let header: Vec<&str> = CSV_COLUMNS.iter().map(|c| c.field.name).collect();
        writeln!(file.writer(), "{}", header.join(",")).map_err(|e| RecordError::new(path, e))?;
        Ok(Self {
            file,
            row: String::with_capacity(512),
            error: None,
        })
    }

    /// Completes the file; reports the first write error, if any.
    pub fn finish(self) -> Result<(), RecordError> {
        if let Some(e) = self.error {
            return Err(RecordError::new(self.file.path(), e));
        }
        self.file.commit()
    }
}

/// Writes one row of `tick` into `out` (without the line end).
fn write_row(out: &mut String, tick: &Tick<'_, '_>) {
    out.clear();
    for (i, column) in CSV_COLUMNS.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = match column.field.shown(tick) {
            Value::Num(x) => write!(out, "{:.*}", column.decimals, x),
            Value::Int(n) => write!(out, "{n}"),
            Value::Bool(b) => write!(out, "{b}"),
            Value::Str(s) => write!(out, "{s}"),
        };
    }
}

impl Observer for CsvTrajectory {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() {
            return;
        }
        write_row(&mut self.row, &Tick::new(s));
        if let Err(e) = writeln!(self.file.writer(), "{}", self.row) {
            self.error = Some(e);
        }
    }
}
