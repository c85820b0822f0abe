//! Output directories written whole: `run --out`, `--plot`, `plot`, `replay`, `sweep`
//! and `merge` stage every file in a hidden sibling directory `.NAME.platoon-tmp-PID`,
//! fsync it, write `manifest.json` (format, program version, kind, and each file's
//! name, size, FNV-1a 64 hash and producer), then put the staged directory in place in
//! one step:
//!
//! - a new `DIR`: one `rename`;
//! - an existing `DIR` (Linux): `renameat2(RENAME_EXCHANGE)` swaps the two directories
//!   atomically, then the old one (now the temporary) is removed;
//! - where the exchange is not supported: `DIR` is renamed to `.NAME.platoon-old-PID`,
//!   the staged directory to `DIR`, then the old one is removed. Between the two
//!   renames `DIR` is missing (never half-written); a reader then finds no manifest.
//!
//! Readers (`plot`, `replay`, `merge`) call [`verify`] first: a directory without a
//! manifest, or with a file whose size or hash differs, is refused. The hash detects
//! truncation and mixing of runs, not deliberate tampering.
//!
//! Only an empty directory or one platoon wrote (files of its manifest, or the names an
//! earlier version wrote) is replaced, so `--out .` or `--out worlds` never deletes
//! anyone's files. SIGINT, SIGTERM and SIGHUP remove the temporaries before the process
//! dies of the signal ([`install_signal_cleanup`]); leftovers of a SIGKILLed process are
//! removed by the next write beside them.
//!
//! This module only stages, checks and swaps directories; what goes in them is written
//! by `output::report`, `output::plot`, `output::replay` and the sweep.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Name of the manifest inside an output directory.
pub const MANIFEST: &str = "manifest.json";
/// The manifest's format tag.
pub const FORMAT: &str = "platoon-output/1";

/// Temporaries to remove on a signal (staging directories, old directories being removed).
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Held while writing into a staging directory or swapping directories, so a signal's
/// cleanup never races a write.
static IO: Mutex<()> = Mutex::new(());
static TERMINATING: AtomicBool = AtomicBool::new(false);
static SEQ: AtomicUsize = AtomicUsize::new(0);

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The write lock; once a signal arrived, writers wait here for the process to end.
pub fn io_lock() -> MutexGuard<'static, ()> {
    let g = lock(&IO);
    if TERMINATING.load(Ordering::SeqCst) {
        drop(g);
        loop {
            std::thread::park();
        }
    }
    g
}

fn register(p: &Path) {
    lock(&TEMPS).push(p.to_path_buf());
}

fn unregister(p: &Path) {
    lock(&TEMPS).retain(|q| q != p);
}

/// On SIGINT, SIGTERM or SIGHUP: wait for the write in progress, remove the
/// temporaries, then die of the same signal (exit status as without the handler).
pub fn install_signal_cleanup() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        // no handler: a signal leaves the temporaries, which the next write beside them removes
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            TERMINATING.store(true, Ordering::SeqCst);
            let _g = lock(&IO);
            for p in lock(&TEMPS).drain(..) {
                // best effort while dying: a leftover is removed by the next write beside it
                let _ = std::fs::remove_dir_all(&p);
            }
            // if the default action cannot be emulated, the exit below reports the signal
            let _ = signal_hook::low_level::emulate_default_handler(sig);
            std::process::exit(128 + sig);
        }
    });
}

/// FNV-1a, 64 bit, as 16 hex digits.
pub fn hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One file of a manifest.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// File name inside the directory.
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// FNV-1a 64 hash of the contents, 16 hex digits.
    pub fnv1a64: String,
    /// What wrote it: `run`, `plot`, `replay`, `sweep`.
    pub by: String,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The format tag, `platoon-output/1`.
    pub format: String,
    /// `platoon VERSION` that wrote the directory.
    pub program: String,
    /// `run` or `sweep`.
    pub kind: String,
    /// Every file of the directory but the manifest, by name.
    pub files: Vec<Entry>,
}

impl Manifest {
    /// Whether the manifest lists a file `name`.
    pub fn has(&self, name: &str) -> bool {
        self.files.iter().any(|e| e.name == name)
    }
}

/// Names earlier versions wrote (directories without a manifest may be replaced when
/// they hold only these, and their hidden temporaries).
fn known_name(n: &str) -> bool {
    const FILES: &[&str] = &[
        "trajectory.csv",
        "summary.json",
        "world.ron",
        "contacts.csv",
        "barrier.csv",
        "results.csv",
        "thresholds.csv",
        "timing.csv",
        "table.txt",
        "sweep.id",
        "replay.html",
        MANIFEST,
    ];
    const FIGS: &[&str] = &[
        "top",
        "side_xz",
        "side_yz",
        "projection",
        "phi",
        "omega_dot",
        "gaps",
        "clearance",
        "barrier",
        "success",
        "thresholds",
    ];
    FILES.contains(&n)
        || FIGS.iter().any(|f| n == format!("{f}.svg") || n == format!("{f}.png"))
        || (n.starts_with('.') && n.contains(".tmp"))
}

fn read_manifest(dir: &Path) -> Result<Option<Manifest>> {
    let p = dir.join(MANIFEST);
    if std::fs::symlink_metadata(&p).is_err() {
        return Ok(None);
    }
    let text = crate::config::read_text(&p)?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: p.clone(),
        line: e.line(),
        col: e.column(),
        msg: format!("not a platoon manifest: {e}"),
    })?;
    if m.format != FORMAT {
        return Err(Error::invalid(
            &p,
            "format",
            format!("{:?}: this platoon reads {FORMAT:?}", m.format),
        ));
    }
    Ok(Some(m))
}

/// Check that `dir` is a complete platoon output directory (of `kind` if given): its
/// manifest lists files that are all there with the recorded size and hash.
pub fn verify(dir: &Path, kind: Option<&str>) -> Result<Manifest> {
    if !dir.is_dir() {
        return Err(Error::Read {
            path: dir.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                if dir.exists() {
                    "not a directory"
                } else {
                    "no such directory"
                },
            ),
        });
    }
    let mp = dir.join(MANIFEST);
    let m = read_manifest(dir)?.ok_or_else(|| {
        Error::invalid(
            &mp,
            "manifest",
            "missing: not a complete platoon output directory (written by an interrupted run, by hand, or by a platoon before manifests); run it again",
        )
    })?;
    if let Some(k) = kind {
        if m.kind != k {
            return Err(Error::invalid(
                &mp,
                "kind",
                format!("{:?}: a {k} directory is needed here", m.kind),
            ));
        }
    }
    for e in &m.files {
        let p = dir.join(&e.name);
        if e.name.contains(['/', '\\']) || e.name.starts_with('.') || e.name == MANIFEST {
            return Err(Error::invalid(
                &mp,
                "files",
                format!("{:?} is not a file name platoon writes", e.name),
            ));
        }
        // a file replaced by a link to /dev/zero or a FIFO is refused, not read
        let bytes = crate::config::read_bytes(&p)?;
        if bytes.len() as u64 != e.bytes || hash(&bytes) != e.fnv1a64 {
            return Err(Error::invalid(
                &p,
                "contents",
                format!(
                    "{} bytes with hash {}, but {MANIFEST} records {} bytes with hash {}: the file was changed or cut after the run",
                    bytes.len(),
                    hash(&bytes),
                    e.bytes,
                    e.fnv1a64
                ),
            ));
        }
    }
    Ok(m)
}

/// A directory being staged beside its target.
pub struct Staging {
    target: PathBuf,
    tmp: PathBuf,
    kind: String,
    files: BTreeMap<String, Entry>,
    done: bool,
}

fn werr(p: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        path: p.to_path_buf(),
        source,
    }
}

fn fsync_dir(p: &Path) {
    // best effort: some filesystems refuse fsync on directories
    if let Ok(f) = std::fs::File::open(p) {
        // ignored on purpose (see above)
        let _ = f.sync_all();
    }
}

/// Whether process `pid` is gone (Linux: no /proc entry); elsewhere assume alive.
fn dead(pid: u32) -> bool {
    cfg!(target_os = "linux") && Path::new("/proc").is_dir() && !Path::new("/proc").join(pid.to_string()).exists()
}

impl Staging {
    /// Stage a new `kind` directory for `target`. An existing target must be a
    /// directory platoon wrote, or empty.
    pub fn new(target: &Path, kind: &str) -> Result<Staging> {
        check_out_kind(target, true)?;
        let target = if target.exists() {
            let t = target.canonicalize().map_err(werr(target))?;
            if !t.is_dir() {
                return Err(Error::invalid(target, "--out", "exists and is not a directory"));
            }
            check_replaceable(&t)?;
            t
        } else {
            std::path::absolute(target).map_err(werr(target))?
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| Error::invalid(&target, "--out", "needs a directory name (not `/` or `..`)"))?;
        let parent = target.parent().unwrap_or(Path::new("/")).to_path_buf();
        std::fs::create_dir_all(&parent).map_err(werr(&parent))?;
        clean_leftovers(&parent, &name);
        let tmp = parent.join(format!(
            ".{name}.platoon-tmp-{}-{}",
            std::process::id(),
            SEQ.fetch_add(1, Ordering::SeqCst)
        ));
        {
            let _g = io_lock();
            std::fs::create_dir(&tmp).map_err(werr(&tmp))?;
            register(&tmp);
        }
        Ok(Staging {
            target,
            tmp,
            kind: kind.to_string(),
            files: BTreeMap::new(),
            done: false,
        })
    }

    /// Stage a new version of the complete directory `dir` (verified), carrying over
    /// its files except those written by `by` (which the caller writes anew).
    pub fn update(dir: &Path, by: &str) -> Result<Staging> {
        let m = verify(dir, None)?;
        // `plot LINK` / `replay LINK` update the directory the link names and keep the link
        let dir = &dir.canonicalize().map_err(werr(dir))?;
        let mut st = Staging::new(dir, &m.kind)?;
        let src = st.target.clone();
        for e in m.files.iter().filter(|e| e.by != by) {
            let (from, to) = (src.join(&e.name), st.tmp.join(&e.name));
            let _g = io_lock();
            if std::fs::hard_link(&from, &to).is_err() {
                std::fs::copy(&from, &to).map_err(werr(&to))?;
                if let Ok(f) = std::fs::File::open(&to) {
                    f.sync_all().map_err(werr(&to))?;
                }
            }
            st.files.insert(e.name.clone(), e.clone());
        }
        Ok(st)
    }

    /// The staging directory (for writers that need a path, e.g. PNG encoders; hold
    /// `io_lock` while writing and call [`Staging::adopt`] after).
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// The directory the outputs will be in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Write `name` (fsynced).
    pub fn write(&mut self, name: &str, by: &str, bytes: &[u8]) -> Result<()> {
        let p = self.tmp.join(name);
        {
            let _g = io_lock();
            let mut f = std::fs::File::create(&p).map_err(werr(&p))?;
            f.write_all(bytes).map_err(werr(&p))?;
            f.sync_all().map_err(werr(&p))?;
        }
        self.files.insert(
            name.to_string(),
            Entry {
                name: name.to_string(),
                bytes: bytes.len() as u64,
                fnv1a64: hash(bytes),
                by: by.to_string(),
            },
        );
        Ok(())
    }

    /// Record `name`, written into [`Staging::dir`] by the caller (fsynced here).
    pub fn adopt(&mut self, name: &str, by: &str) -> Result<()> {
        let p = self.tmp.join(name);
        let bytes = std::fs::read(&p).map_err(|source| Error::Read {
            path: p.clone(),
            source,
        })?;
        if let Ok(f) = std::fs::File::open(&p) {
            f.sync_all().map_err(werr(&p))?;
        }
        self.files.insert(
            name.to_string(),
            Entry {
                name: name.to_string(),
                bytes: bytes.len() as u64,
                fnv1a64: hash(&bytes),
                by: by.to_string(),
            },
        );
        Ok(())
    }

    /// Write the manifest and put the staged directory in place of the target.
    pub fn commit(mut self) -> Result<()> {
        let m = Manifest {
            format: FORMAT.into(),
            program: format!("platoon {}", env!("CARGO_PKG_VERSION")),
            kind: self.kind.clone(),
            files: self.files.values().cloned().collect(),
        };
        let mp = self.tmp.join(MANIFEST);
        let text = serde_json::to_string_pretty(&m).map_err(|e| Error::Write {
            path: mp.clone(),
            source: std::io::Error::other(format!("cannot encode the manifest: {e}")),
        })? + "\n";
        {
            let _g = io_lock();
            let mut f = std::fs::File::create(&mp).map_err(werr(&mp))?;
            f.write_all(text.as_bytes()).map_err(werr(&mp))?;
            f.sync_all().map_err(werr(&mp))?;
        }
        fsync_dir(&self.tmp);
        let parent = self.target.parent().unwrap_or(Path::new("/")).to_path_buf();
        let _g = io_lock();
        if self.target.exists() {
            if exchange(&self.tmp, &self.target).is_ok() {
                // self.tmp now holds the previous outputs
                fsync_dir(&parent);
                // best-effort cleanup: the outputs are in place; a leftover is removed later
                let _ = std::fs::remove_dir_all(&self.tmp);
            } else {
                // the target always has a file name (checked by `Staging::new`)
                let old = parent.join(format!(
                    ".{}.platoon-old-{}-{}",
                    self.target.file_name().map(|n| n.to_string_lossy()).unwrap_or_default(),
                    std::process::id(),
                    SEQ.fetch_add(1, Ordering::SeqCst)
                ));
                register(&old);
                std::fs::rename(&self.target, &old).map_err(werr(&self.target))?;
                if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
                    // put the previous outputs back (best effort: the rename's error is returned)
                    let _ = std::fs::rename(&old, &self.target);
                    unregister(&old);
                    return Err(werr(&self.target)(e));
                }
                fsync_dir(&parent);
                // best-effort cleanup: the outputs are in place; a leftover is removed later
                let _ = std::fs::remove_dir_all(&old);
                unregister(&old);
            }
        } else {
            std::fs::rename(&self.tmp, &self.target).map_err(werr(&self.target))?;
            fsync_dir(&parent);
        }
        unregister(&self.tmp);
        self.done = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _g = lock(&IO);
            // best-effort cleanup of an abandoned staging directory (nothing to report in drop)
            let _ = std::fs::remove_dir_all(&self.tmp);
            unregister(&self.tmp);
        }
    }
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let ca = std::ffi::CString::new(a.as_os_str().as_bytes())?;
    let cb = std::ffi::CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both are valid NUL-terminated paths; the call only reads them.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

/// Refuse an output path that exists and is not the kind platoon replaces (a
/// directory for `want_dir`, else a regular file): symbolic links (followed or not, a
/// link is not ours to replace), devices, FIFOs and sockets are refused by name.
pub fn check_out_kind(path: &Path, want_dir: bool) -> Result<()> {
    let Ok(md) = std::fs::symlink_metadata(path) else {
        // missing (or unreachable: creating it then fails with its own error)
        return Ok(());
    };
    let ft = md.file_type();
    if (want_dir && ft.is_dir()) || (!want_dir && ft.is_file()) {
        return Ok(());
    }
    Err(Error::invalid(
        path,
        "--out",
        format!(
            "exists and is {}: platoon writes {} and never replaces anything else (nor follows a link); give a new name",
            crate::config::kind_of(&ft),
            if want_dir {
                "output directories (new, empty, or written by platoon)"
            } else {
                "regular files"
            }
        ),
    ))
}

/// Refuse to replace a directory holding files platoon did not write.
fn check_replaceable(dir: &Path) -> Result<()> {
    // an unreadable or foreign manifest: judge the names alone, as without one
    let m = read_manifest(dir).ok().flatten();
    let rd = std::fs::read_dir(dir).map_err(|source| Error::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut foreign = Vec::new();
    // an entry that cannot be read is not listed, and the rename replaces it as a whole
    for e in rd.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(true);
        let ours = match &m {
            Some(m) => m.has(&n) || n == MANIFEST || (n.starts_with('.') && n.contains(".tmp")),
            None => known_name(&n),
        };
        if is_dir || !ours {
            foreign.push(n);
        }
    }
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let n = foreign.len();
    foreign.truncate(3);
    Err(Error::invalid(
        dir,
        "--out",
        format!(
            "holds {n} entr{} platoon did not write (e.g. {}); outputs replace the directory whole, so give a new or empty directory, or one platoon wrote",
            if n == 1 { "y" } else { "ies" },
            foreign.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", ")
        ),
    ))
}

/// Remove `.NAME.platoon-{tmp,old}-PID-*` beside `NAME` left by processes that died.
fn clean_leftovers(parent: &Path, name: &str) {
    let Ok(rd) = std::fs::read_dir(parent) else {
        return;
    };
    for e in rd.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        for tag in ["platoon-tmp-", "platoon-old-"] {
            let prefix = format!(".{name}.{tag}");
            if let Some(rest) = n.strip_prefix(&prefix) {
                let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
                if pid.is_some_and(|p| p != std::process::id() && dead(p)) {
                    // best-effort cleanup of another process's leftovers
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
    }
}

/// Write `contents` to `path` through a fsynced temporary file in the same directory
/// and a rename (a single file; directories go through [`Staging`]).
pub fn write_atomic(path: &Path, contents: &str) -> Result<()> {
    write_atomic_bytes(path, contents.as_bytes())
}

/// [`write_atomic`] of bytes.
pub fn write_atomic_bytes(path: &Path, contents: &[u8]) -> Result<()> {
    check_out_kind(path, false)?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // a path without a file name fails at the rename below, with its error
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let e = werr(path);
    let _g = io_lock();
    let res = (|| {
        // a stale temporary (or a link planted under its name) is removed, not followed
        match std::fs::remove_file(&tmp) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if res.is_err() {
        // best-effort cleanup of the temporary; the write's error is returned
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(e)
}
