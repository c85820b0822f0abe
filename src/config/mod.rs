//! File formats shared by every input: reading RON with one set of options and
//! errors that name the file, line and column; the work limits a run accepts.
//!
//! Not covered: what the files mean. Each schema lives next to the model it builds
//! (`world`, `vessel`, `sweep`), validated field by field with [`crate::error::Bound`].

use crate::error::{Error, Result};
use std::path::Path;

pub(crate) mod limits;
pub use limits::WorkLimits;

/// RON options shared by every file the crate reads: `Some(..)` may be omitted.
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    )
}

/// Parse RON text into `T`; a syntax or schema error names `path`, line and column.
pub fn parse_ron<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    ron_options().from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.position.line,
        col: e.position.col,
        msg: e.code.to_string(),
    })
}

/// Read a RON file into `T`: the file's own error (missing, a directory, not UTF-8)
/// or [`parse_ron`]'s, both naming `path`.
pub fn read_ron<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    parse_ron(&read_text(path)?, path)
}

/// Read a text file; a directory or an unreadable file is an error naming `path`.
pub fn read_text(path: &Path) -> Result<String> {
    if path.is_dir() {
        return Err(Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::other("is a directory, not a file"),
        });
    }
    std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })
}
