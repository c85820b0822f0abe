//! Recorded experiments in: pose logs read into one [`Recording`], judged by the same
//! analysis and safety code as a simulated run (`platoon assess`), compared with a run
//! (`platoon compare`) and used as a run's start (`platoon run --start-from`).
//!
//! Covered (docs/outputs.md, "Input: experiment logs"):
//! - a CSV with `t, robot, x, y, heading` and optional `z`, `omega`, `omega_dot`,
//!   `alive` (a run's trajectory.csv is one), or the one-vessel `t, x, y, heading` shape
//!   `identify` reads (`table.rs`);
//! - OptiTrack Motive's CSV export: its header block, rigid bodies by name, quaternion
//!   or Euler rotation, metres or millimetres, its Y-up frame converted to x east,
//!   y north, z up (`motive.rs`);
//! - a ROS 2 bag in MCAP: `geometry_msgs/msg/PoseStamped`, `TransformStamped` or
//!   `tf2_msgs/msg/TFMessage` per rigid body, and `std_msgs/msg/Float64` topics
//!   `<body>/omega` for a logged ω; CDR decoded by the `cdr-encoding` crate (`bag.rs`).
//!
//! Every source becomes per-body series that `align.rs` puts on one time grid: the
//! stamps of all bodies; a body without a pose at a grid instant is interpolated
//! linearly between its neighbours when they are at most `max_gap_s` apart, and the
//! instant is dropped otherwise (never interpolated across more). Duplicated stamps,
//! out-of-order messages, dropped frames and dropped instants are counted in warnings.
//! Times are taken relative to the first pose of the log.
//!
//! Not covered: markers (only rigid bodies), velocities from the log (velocities are
//! differences of the poses), ω when the log has none (it is never made up: claims 2–4,
//! the ordering and the gaps are then reported as not judged), other message types.

mod align;
mod assess;
mod bag;
mod compare;
mod motive;
mod table;

pub use assess::{assess, start_world, Assessed, Source, NOT_JUDGED_WITHOUT_OMEGA};
pub use compare::{compare, Comparison, VesselDifference};

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Most pose samples (rows, messages) a log may hold, and half the poses its common
/// grid may hold (about 180 bytes each, read and judged): 10⁷ rows of a CSV are refused
/// at the first row beyond, before they are stored.
pub const MAX_SAMPLES: usize = 2_000_000;
/// Largest |coordinate| of a logged position (m): beyond it the numbers are another
/// frame or unit.
pub const MAX_POSITION_M: f64 = 1e4;
/// Most rigid bodies (robots) in a log.
pub const MAX_BODIES: usize = 10_000;
/// Default largest gap (s) a body's pose is interpolated across.
pub const DEFAULT_MAX_GAP_S: f64 = 0.1;

/// Which kind of file a log came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// A CSV with `t, robot, x, y, heading` (or a one-vessel `t, x, y, heading`).
    Csv,
    /// OptiTrack Motive's CSV export.
    Motive,
    /// A ROS 2 bag in MCAP.
    Mcap,
}

/// Options of reading a log.
#[derive(Clone, Debug)]
pub struct ReadOptions {
    /// Rigid-body names to robot ids (1-based); empty: by order (Motive: its columns;
    /// MCAP: names in natural order).
    pub map: Vec<(String, usize)>,
    /// Largest gap (s) a body's pose is interpolated across.
    pub max_gap_s: f64,
    /// Motive: the export's up axis, `'y'` (Motive's default) or `'z'`.
    pub up: char,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            map: Vec::new(),
            max_gap_s: DEFAULT_MAX_GAP_S,
            up: 'y',
        }
    }
}

/// One body at one instant of the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LogPose {
    /// Position (m), world frame (x east, y north, z up).
    pub x: [f64; 3],
    /// Attitude, body to world, as a unit quaternion (w, x, y, z).
    pub q: [f64; 4],
    /// Heading ψ (rad): the yaw of the body x axis, unwrapped per body.
    pub heading: f64,
    /// ω as logged (NaN when the log has none).
    pub omega: f64,
    /// ω̇ as logged (NaN when not logged: differences of ω are taken instead).
    pub omega_dot: f64,
    /// Whether the robot works (the log's `alive`, else true).
    pub alive: bool,
}

/// A log on one time grid: `times.len() × robots` poses, sample-major.
#[derive(Clone, Debug)]
pub struct Recording {
    /// The file.
    pub path: PathBuf,
    /// What kind of file.
    pub format: Format,
    /// Number of robots.
    pub robots: usize,
    /// Each robot's name in the log (rigid body, topic or robot id).
    pub names: Vec<String>,
    /// Grid times (s) from the first pose, strictly increasing.
    pub times: Vec<f64>,
    /// Poses, `times.len() × robots`.
    pub poses: Vec<LogPose>,
    /// Whether every body has a logged ω.
    pub has_omega: bool,
    /// Whether the log gives headings (or attitudes); else the hulls of single
    /// integrators face their velocity, as in a run.
    pub has_heading: bool,
    /// Whether the log gives a third coordinate.
    pub has_z: bool,
    /// Frame conversions the reader made, for the report.
    pub frame_note: Option<String>,
    /// Warnings: duplicates, out of order, dropped frames, interpolations, a body that
    /// vanished.
    pub warnings: Vec<String>,
}

impl Recording {
    /// The robots at instant k.
    pub fn at(&self, k: usize) -> &[LogPose] {
        &self.poses[k * self.robots..(k + 1) * self.robots]
    }
}

/// Read the log at `path` (CSV, Motive CSV or MCAP, told apart by their first bytes).
pub fn read(path: &Path, opt: &ReadOptions) -> Result<Recording> {
    if !(opt.max_gap_s > 0.0 && opt.max_gap_s <= 10.0) {
        return Err(Error::invalid(
            path,
            "--max-gap",
            format!("{}: the largest interpolated gap must be in (0, 10] s", opt.max_gap_s),
        ));
    }
    let bytes = crate::config::read_bytes(path)?;
    let series = if bytes.starts_with(bag::MAGIC) {
        bag::read(&bytes, path)?
    } else {
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
            Error::Parse {
                path: path.to_path_buf(),
                line,
                col: 1,
                msg: "not UTF-8 text, nor an MCAP file (no MCAP magic)".into(),
            }
        })?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if motive::is_motive(text) {
            motive::read(text, path, opt.up)?
        } else {
            table::read(text, path)?
        }
    };
    drop(bytes);
    align::align(series, path, opt)
}

/// Per-body series as a reader gives them, before alignment.
#[derive(Debug)]
pub(crate) struct Series {
    pub(crate) format: Format,
    /// Bodies in the reader's order (their names).
    pub(crate) names: Vec<String>,
    /// Whether names are robot ids already (CSV `robot` column): no mapping.
    pub(crate) ids_given: bool,
    /// Per body: (stamp in ns, pose, where it came from for messages).
    pub(crate) samples: Vec<Vec<Stamped>>,
    /// Per body: ω logged apart from the poses (a bag's `<body>/omega` topic) as
    /// (stamp ns, ω); empty when ω rides in the pose rows.
    pub(crate) omega: Vec<Vec<(i64, f64)>>,
    /// Whether the pose rows carry ω (a CSV's `omega` column).
    pub(crate) has_omega_column: bool,
    pub(crate) has_heading: bool,
    pub(crate) has_z: bool,
    pub(crate) frame_note: Option<String>,
    pub(crate) warnings: Vec<String>,
}

/// One logged pose of one body.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stamped {
    /// Nanoseconds (from any origin).
    pub(crate) t_ns: i64,
    pub(crate) x: [f64; 3],
    /// (w, x, y, z), unit.
    pub(crate) q: [f64; 4],
    /// ω of the row (NaN when not in the row).
    pub(crate) omega: f64,
    /// ω̇ of the row (NaN when not in the row).
    pub(crate) omega_dot: f64,
    pub(crate) alive: bool,
}

/// Unit quaternion (w, x, y, z) of a rotation by ψ about z.
pub(crate) fn quat_z(psi: f64) -> [f64; 4] {
    let (s, c) = (0.5 * psi).sin_cos();
    [c, 0.0, 0.0, s]
}

/// Yaw (rad, in (−π, π]) of the body x axis of the unit quaternion (w, x, y, z).
pub(crate) fn yaw_of(q: [f64; 4]) -> f64 {
    let [w, x, y, z] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// A position and quaternion checked finite, within [`MAX_POSITION_M`] and of unit
/// length within 1e-3 (then normalised); the complaint names what is wrong.
pub(crate) fn check_pose(x: [f64; 3], q: [f64; 4]) -> std::result::Result<[f64; 4], String> {
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(format!("position component {v} is not a finite number"));
    }
    if let Some(v) = x.iter().find(|v| v.abs() > MAX_POSITION_M) {
        return Err(format!(
            "position component {v} m is beyond ±{MAX_POSITION_M} m (another frame or unit?)"
        ));
    }
    if q.iter().any(|v| !v.is_finite()) {
        return Err("the orientation has a component that is not a finite number".into());
    }
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !((n - 1.0).abs() <= 1e-3) {
        return Err(format!("the orientation quaternion has length {n}, not 1"));
    }
    Ok([q[0] / n, q[1] / n, q[2] / n, q[3] / n])
}
