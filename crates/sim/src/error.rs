//! Errors of the titan-sim engine.

use std::path::PathBuf;

/// A scenario (or a file it refers to) could not be read or is invalid.
///
/// Every variant names what is wrong precisely enough to fix it: the field path, and for
/// files the line and column.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The YAML did not parse into a scenario (syntax, unknown field, wrong type, value out of range).
    #[error("{source_name}:{line}:{column}: `{field}`: {message}")]
    Parse {
        /// File name, or `<embedded default>` / `<string>`.
        source_name: String,
        /// Dotted path of the offending field, e.g. `vehicle.payload.mass_kg`.
        field: String,
        /// 1-based line of the offending value.
        line: usize,
        /// 1-based column of the offending value.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's explanation.
        message: String,
    },
    /// A CSV table referred to by the scenario is malformed.
    #[error("{}:{line}: {message} (table for `{field}`)", path.display())]
    Table {
        /// The CSV file.
        path: PathBuf,
        /// Scenario field that named the file.
        field: String,
        /// 1-based line in the CSV file (0 when the problem is the table as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is valid on its own but not in combination with others, or was rejected by a model.
    #[error("`{field}`: {message}")]
    Invalid {
        /// Dotted path of the offending field.
        field: String,
        /// What is wrong.
        message: String,
    },
}
