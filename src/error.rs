//! The crate's error type: every failure names the file, the field (or line and
//! column) and what is allowed, so the CLI can print it and exit non-zero.

use std::path::PathBuf;

/// Everything that can go wrong between a world file and a written report.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// An output could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    /// The file is not well-formed RON, or does not match the schema.
    #[error("{}:{line}:{col}: {msg}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        col: usize,
        msg: String,
    },
    /// A field holds a value outside what is allowed.
    #[error("{}: {field}: {msg}", path.display())]
    Invalid { path: PathBuf, field: String, msg: String },
    /// The simulation could not continue (step size underflow away from any
    /// safety-radius event, non-finite state).
    #[error("simulation failed at t = {t} s: {msg}")]
    Simulation { t: f64, msg: String },
}

/// Shorthand used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An `Invalid` error for `field` of the file at `path`.
    pub fn invalid(path: &std::path::Path, field: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            msg: msg.into(),
        }
    }
}
