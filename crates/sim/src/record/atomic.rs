//! Output files that appear complete or not at all.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Error of a recorder: the output file could not be created or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {message}", path.display())]
pub struct RecordError {
    /// The output file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

impl RecordError {
    /// The error `message` about `path`.
    pub(crate) fn new(path: &Path, message: impl std::fmt::Display) -> Self {
        Self {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// The temporary name of a file being written: hidden, in the same folder (so the final
/// rename stays on one file system), and unique to this process. It is removed when dropped
/// uncommitted, so a failure never leaves a half-written file behind.
pub(crate) struct PartialFile {
    path: PathBuf,
    /// Empty once renamed into place.
    temp: PathBuf,
}

impl PartialFile {
    /// Creates the temporary file for `path`; fails early if the folder is not writable.
    pub(crate) fn create(path: &Path) -> Result<(Self, File), RecordError> {
        let name = path
            .file_name()
            .ok_or_else(|| RecordError::new(path, "not a file name"))?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.partial", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let file = File::create(&temp).map_err(|e| RecordError::new(path, e))?;
        let partial = Self {
            path: path.to_path_buf(),
            temp,
        };
        Ok((partial, file))
    }

    /// The final path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// An error about the final path.
    pub(crate) fn error(&self, message: impl std::fmt::Display) -> RecordError {
        RecordError::new(&self.path, message)
    }

    /// Syncs `file` (the one [`Self::create`] returned, fully written) to disk and renames it
    /// into place.
    pub(crate) fn commit(mut self, file: File) -> Result<(), RecordError> {
        file.sync_all().map_err(|e| self.error(e))?;
        drop(file);
        std::fs::rename(&self.temp, &self.path).map_err(|e| self.error(e))?;
        // Renamed: nothing left for Drop to remove.
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// A file written under a temporary name in the same folder and renamed into place only when
/// complete, so a failure never leaves a half-written file behind.
pub struct AtomicFile {
    // The writer drops (closing the file) before the partial file is removed.
    writer: BufWriter<File>,
    partial: PartialFile,
}

impl AtomicFile {
    /// Creates the temporary file next to `path`; fails early if the folder is not writable.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let (partial, file) = PartialFile::create(path)?;
        Ok(Self {
            writer: BufWriter::new(file),
            partial,
        })
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        &mut self.writer
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        self.partial.path()
    }

    /// Flushes and renames the file into place.
    pub fn commit(self) -> Result<(), RecordError> {
        let Self {
            mut writer,
            partial,
        } = self;
        writer.flush().map_err(|e| partial.error(e))?;
        let file = writer.into_inner().map_err(|e| partial.error(e.error()))?;
        partial.commit(file)
    }
}
