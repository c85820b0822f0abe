//! File formats shared by every input: reading RON with one set of options and
//! errors that name the file, line and column; the work limits a run accepts.
//!
//! Not covered: what the files mean. Each schema lives next to the model it builds
//! (`world`, `vessel`, `sweep`), validated field by field with [`crate::error::Bound`].

use crate::error::{Error, Result};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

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

/// Default largest input file, in MiB (`--max-input-mb` raises it): far above any
/// world, vessel, sweep or grid, and above the trajectory.csv of a run within the
/// default 2 GiB memory limit's share for CSV text.
pub const DEFAULT_MAX_INPUT_MB: u64 = 1024;

/// The largest file [`read_bytes`] reads, in bytes (process-wide: set once by the
/// command line's `--max-input-mb` or Python's `platoon.set_max_input_mb`).
static MAX_INPUT_BYTES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_INPUT_MB << 20);

/// Set the largest input file [`read_bytes`] reads, in MiB (at least 1).
pub fn set_max_input_mb(mb: u64) {
    MAX_INPUT_BYTES.store(mb.max(1).saturating_mul(1 << 20), Ordering::Relaxed);
}

/// The largest input file, in bytes.
pub fn max_input_bytes() -> u64 {
    MAX_INPUT_BYTES.load(Ordering::Relaxed)
}

/// What a file system entry is, in words, for messages ("a FIFO", "a symbolic link").
pub fn kind_of(ft: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO";
        }
        if ft.is_socket() {
            return "a socket";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
    }
    if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a directory"
    } else if ft.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

fn read_error(path: &Path, msg: String) -> Error {
    Error::Read {
        path: path.to_path_buf(),
        source: std::io::Error::other(msg),
    }
}

/// Read a whole input file with a bound: it must be a regular file (after following
/// links) of at most [`max_input_bytes`]. Devices, FIFOs, sockets and directories are
/// refused before they are read, and the file is opened non-blocking, so a FIFO never
/// blocks and `/dev/zero` is never read; a file growing while read stops at the limit.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read as _;
    let limit = max_input_bytes();
    let ioerr = |source| Error::Read {
        path: path.to_path_buf(),
        source,
    };
    let check = |md: &std::fs::Metadata| -> Result<()> {
        if !md.is_file() {
            return Err(read_error(
                path,
                format!(
                    "is {}, not a regular file: platoon reads inputs from regular files only",
                    kind_of(&md.file_type())
                ),
            ));
        }
        if md.len() > limit {
            return Err(too_big(path, md.len(), limit));
        }
        Ok(())
    };
    check(&std::fs::metadata(path).map_err(ioerr)?)?;
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // a FIFO swapped in after the check above must not block the open
        opts.custom_flags(libc::O_NONBLOCK);
    }
    let f = opts.open(path).map_err(ioerr)?;
    check(&f.metadata().map_err(ioerr)?)?;
    let mut bytes = Vec::new();
    f.take(limit + 1).read_to_end(&mut bytes).map_err(ioerr)?;
    if bytes.len() as u64 > limit {
        return Err(too_big(path, bytes.len() as u64, limit));
    }
    Ok(bytes)
}

fn too_big(path: &Path, len: u64, limit: u64) -> Error {
    read_error(
        path,
        format!(
            "{} bytes or more, over the input limit of {} MiB (raise it with --max-input-mb, or platoon.set_max_input_mb in Python)",
            len,
            limit >> 20
        ),
    )
}

/// Read a text file with [`read_bytes`]'s checks; text that is not UTF-8 is an error
/// naming `path`.
pub fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        read_error(
            path,
            format!("not UTF-8 text (byte {} is invalid)", e.utf8_error().valid_up_to() + 1),
        )
    })
}
