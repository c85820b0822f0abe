//! Reading a vessel log for identification (docs/outputs.md, "Input: vessel logs"): a
//! trial's `trial.csv`, a pool run's `trajectory.csv` (one vessel, `--robot N`), or a
//! lab's CSV with at least `t, x, y, heading, tau1, tau2`. Columns in any order, a header
//! line, `#` comment and blank lines skipped, a UTF-8 byte-order mark and a pandas index
//! column accepted. Every error names the file, the line and the column.

use crate::error::{Error, Result};
use crate::vessel::wrap;
use std::path::{Path, PathBuf};

/// Most rows a log may hold (≈ 2.8 h at 200 Hz; about 200 MB in memory).
pub const MAX_ROWS: usize = 2_000_000;

/// Largest |x|, |y| in a log (m): a pool or a lab's tank, with room; beyond it the
/// numbers are another frame or unit.
pub const MAX_POSITION_M: f64 = 1e4;
/// Largest |heading| (rad): unwrapped over 1.6 × 10⁵ turns, still resolved to 10⁻¹⁰ rad.
pub const MAX_HEADING_RAD: f64 = 1e6;
/// Largest |tau1|, |tau2|, |thrust_left|, |thrust_right| (N, N·m): a vessel file's motor limit.
pub const MAX_FORCE: f64 = 1e5;
/// A row's implied speed (m/s) or turn rate (rad/s) from the previous row is a jump
/// when it exceeds this many times the log's median and [`JUMP_FLOOR_SPEED`] (or
/// [`JUMP_FLOOR_RATE`]): a re-zeroed or swapped motion-capture sample, not motion.
pub const JUMP_FACTOR: f64 = 50.0;
/// Speed (m/s) below which no row is a jump: above any pool vessel's.
pub const JUMP_FLOOR_SPEED: f64 = 10.0;
/// Turn rate (rad/s) below which no row is a jump.
pub const JUMP_FLOOR_RATE: f64 = 30.0;

/// Which kind of file a log came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LogFormat {
    /// Columns t, x, y, heading, tau1, tau2 (and optional ones), one vessel: a trial's
    /// trial.csv or a lab's file.
    Plain,
    /// A pool run's trajectory.csv (a `robot` column): the rows of one vessel.
    Trajectory,
}

/// A vessel log, rows in increasing time.
#[derive(Clone, Debug)]
pub struct Log {
    /// The file.
    pub source: PathBuf,
    /// What kind of file.
    pub format: LogFormat,
    /// The vessel chosen from a trajectory.csv.
    pub robot: Option<usize>,
    /// Time (s), strictly increasing.
    pub t: Vec<f64>,
    /// Position x (m, world frame).
    pub x: Vec<f64>,
    /// Position y (m).
    pub y: Vec<f64>,
    /// Heading ψ (rad), unwrapped (continuous) from the file's.
    pub heading: Vec<f64>,
    /// Surge force (N).
    pub tau1: Vec<f64>,
    /// Yaw moment (N·m).
    pub tau2: Vec<f64>,
    /// Surge through the water (m/s), if the file has it.
    pub surge: Option<Vec<f64>>,
    /// Sway through the water (m/s), if given.
    pub sway: Option<Vec<f64>>,
    /// Yaw rate (rad/s), if given.
    pub yaw_rate: Option<Vec<f64>>,
    /// Velocity over ground x (m/s, world frame), if given.
    pub vx: Option<Vec<f64>>,
    /// Velocity over ground y (m/s), if given.
    pub vy: Option<Vec<f64>>,
    /// The file's line of each row.
    pub lines: Vec<usize>,
}

impl Log {
    /// A trial's rows as a log (what parsing its trial.csv gives), named `source`.
    pub fn from_samples(rows: &[crate::trial::Sample], source: &Path) -> Log {
        let col = |f: fn(&crate::trial::Sample) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        Log {
            source: source.to_path_buf(),
            format: LogFormat::Plain,
            robot: None,
            t: col(|s| s.t),
            x: col(|s| s.x),
            y: col(|s| s.y),
            heading: col(|s| s.heading),
            tau1: col(|s| s.tau1),
            tau2: col(|s| s.tau2),
            surge: Some(col(|s| s.surge)),
            sway: Some(col(|s| s.sway)),
            yaw_rate: Some(col(|s| s.yaw_rate)),
            vx: None,
            vy: None,
            lines: (2..rows.len() + 2).collect(),
        }
    }
}

/// Required columns, then optional ones, in [`Log`]'s order.
const REQUIRED: [&str; 6] = ["t", "x", "y", "heading", "tau1", "tau2"];
const OPTIONAL: [&str; 5] = ["surge", "sway", "yaw_rate", "vx", "vy"];
/// Columns not used by the fit but checked in every row (a trial.csv's thrusts, from
/// which tau1 and tau2 came: a bad cell there means a corrupt row).
const CHECKED: [&str; 2] = ["thrust_left", "thrust_right"];

/// Read and parse the log at `path`; `robot` chooses the vessel of a trajectory.csv.
pub fn read_log(path: &Path, robot: Option<usize>) -> Result<Log> {
    let text = crate::config::read_text(path)?;
    parse_log(&text, path, robot)
}

/// Where each column is in the file's rows.
struct Columns {
    width: usize,
    need: [usize; 6],
    opt: [Option<usize>; 5],
    robot: Option<usize>,
    alive: Option<usize>,
    checked: Vec<usize>,
    names: Vec<String>,
}

fn header(rec: &csv::StringRecord, path: &Path, line: usize) -> Result<Columns> {
    let names: Vec<String> = rec.iter().map(|s| s.trim().to_string()).collect();
    let find = |n: &str| names.iter().position(|h| h == n);
    let mut need = [0; 6];
    let missing: Vec<&str> = REQUIRED.iter().copied().filter(|n| find(n).is_none()).collect();
    if !missing.is_empty() {
        return Err(Error::parse(
            path,
            line,
            1,
            format!(
                "no column {} in the header `{}`; a log needs t, x, y, heading, tau1, tau2 (docs/outputs.md, \"Input: vessel logs\")",
                missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", "),
                names.join(",")
            ),
        ));
    }
    for (j, n) in REQUIRED.iter().enumerate() {
        need[j] = find(n).unwrap_or(0);
    }
    let mut opt = [None; 5];
    for (j, n) in OPTIONAL.iter().enumerate() {
        opt[j] = find(n);
    }
    Ok(Columns {
        width: names.len(),
        need,
        opt,
        robot: find("robot"),
        alive: find("alive"),
        checked: CHECKED.iter().filter_map(|n| find(n)).collect(),
        names,
    })
}

/// One cell as a finite number.
fn cell(rec: &csv::StringRecord, c: usize, cols: &Columns, path: &Path, line: usize) -> Result<f64> {
    let s = rec.get(c).unwrap_or("").trim();
    s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
        Error::parse(
            path,
            line,
            c + 1,
            format!("column {} (`{}`): `{s}` is not a finite number", c + 1, cols.names[c]),
        )
    })
}

/// A `robot` cell: a vessel's id (a trajectory.csv counts from 1), 0 ≤ id ≤ MAX_ROBOTS.
fn robot_id(rec: &csv::StringRecord, c: usize, cols: &Columns, path: &Path, line: usize) -> Result<usize> {
    let v = cell(rec, c, cols, path, line)?;
    let max = crate::world::world_bounds::MAX_ROBOTS;
    if v.fract() == 0.0 && v >= 0.0 && v <= max as f64 {
        return Ok(v as usize);
    }
    Err(Error::parse(
        path,
        line,
        c + 1,
        format!(
            "column {} (`robot`): {} is not a vessel id; allowed whole numbers 0 ≤ id ≤ {max}",
            c + 1,
            crate::error::num(v)
        ),
    ))
}

/// Parse log text (see the module doc); `path` names errors.
pub fn parse_log(text: &str, path: &Path, robot: Option<usize>) -> Result<Log> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // blank and comment lines are dropped before the reader; `lines[k]` is record k's line
    let mut lines = Vec::new();
    let mut kept = String::with_capacity(text.len());
    for (k, l) in text.split_inclusive('\n').enumerate() {
        let s = l.trim();
        if !(s.is_empty() || s.starts_with('#')) {
            lines.push(k + 1);
            kept.push_str(l.trim_end_matches(['\n', '\r']));
            kept.push('\n');
        }
    }
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(kept.as_bytes());
    let mut rec = csv::StringRecord::new();
    let mut cols: Option<Columns> = None;
    let mut log = empty(path, robot);
    // the vessels in the order met, and the same as a set (a file may hold many)
    let mut ids: Vec<usize> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut stopped = false;
    for record in 0usize.. {
        let line = lines.get(record).copied().unwrap_or(1);
        match rd.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(Error::parse(path, line, 1, format!("not readable as CSV: {e}"))),
        }
        let Some(c) = &cols else {
            cols = Some(header(&rec, path, line)?);
            continue;
        };
        if rec.len() != c.width {
            return Err(Error::parse(
                path,
                line,
                1,
                format!(
                    "{} fields, but the header has {} ({})",
                    rec.len(),
                    c.width,
                    c.names.join(",")
                ),
            ));
        }
        if let Some(rc) = c.robot {
            log.format = LogFormat::Trajectory;
            let id = robot_id(&rec, rc, c, path, line)?;
            if seen.insert(id) {
                ids.push(id);
            }
            if robot.is_some_and(|r| r != id) || (robot.is_none() && id != ids[0]) || stopped {
                continue;
            }
            if let Some(ac) = c.alive {
                if cell(&rec, ac, c, path, line)? == 0.0 {
                    // after a breakdown the hull drifts with its motors off, often into a wall
                    stopped = true;
                    continue;
                }
            }
        }
        push_row(&mut log, &rec, c, path, line)?;
    }
    let Some(c) = cols else {
        return Err(Error::parse(path, 1, 1, "empty: no header and no rows"));
    };
    finish(log, &c, &ids, path)
}

fn empty(path: &Path, robot: Option<usize>) -> Log {
    Log {
        source: path.to_path_buf(),
        format: LogFormat::Plain,
        robot,
        t: Vec::new(),
        x: Vec::new(),
        y: Vec::new(),
        heading: Vec::new(),
        tau1: Vec::new(),
        tau2: Vec::new(),
        surge: None,
        sway: None,
        yaw_rate: None,
        vx: None,
        vy: None,
        lines: Vec::new(),
    }
}

/// Append one data row: required cells, optional cells (all present or all absent),
/// time increasing, heading unwrapped.
fn push_row(log: &mut Log, rec: &csv::StringRecord, c: &Columns, path: &Path, line: usize) -> Result<()> {
    if log.t.len() >= MAX_ROWS {
        return Err(Error::parse(path, line, 1, format!("more than {MAX_ROWS} rows")));
    }
    let v = required_cells(rec, c, path, line)?;
    check_motor_cells(rec, c, path, line)?;
    if let Some(&prev) = log.t.last() {
        if !(v[0] > prev) {
            return Err(Error::parse(
                path,
                line,
                c.need[0] + 1,
                format!(
                    "column {} (`t`): {} is not after the previous row's {}; times must increase",
                    c.need[0] + 1,
                    crate::error::num(v[0]),
                    crate::error::num(prev)
                ),
            ));
        }
    }
    // unwrapped: the step from the previous heading taken in (−π, π]
    let heading = log.heading.last().map_or(v[3], |&h| h + wrap(v[3] - h));
    log.t.push(v[0]);
    log.x.push(v[1]);
    log.y.push(v[2]);
    log.heading.push(heading);
    log.tau1.push(v[4]);
    log.tau2.push(v[5]);
    log.lines.push(line);
    push_optional_cells(log, rec, c, path, line)
}

/// The row's required cells t, x, y, heading, τ₁, τ₂, each refused beyond what a
/// vessel in a pool can show, so a wrong column or unit is named at its cell.
fn required_cells(rec: &csv::StringRecord, c: &Columns, path: &Path, line: usize) -> Result<[f64; 6]> {
    let mut v = [0.0; 6];
    for (j, &col) in c.need.iter().enumerate() {
        v[j] = cell(rec, col, c, path, line)?;
        let (most, unit) = match j {
            1 | 2 => (MAX_POSITION_M, "m"),
            3 => (MAX_HEADING_RAD, "rad"),
            4 | 5 => (MAX_FORCE, "N or N·m"),
            _ => continue,
        };
        if v[j].abs() > most {
            return Err(Error::parse(
                path,
                line,
                col + 1,
                format!(
                    "column {} (`{}`): {} is beyond ±{} {unit}, not a vessel's",
                    col + 1,
                    c.names[col],
                    crate::error::num(v[j]),
                    crate::error::num(most)
                ),
            ));
        }
    }
    Ok(v)
}

/// The row's other force columns (per-motor thrusts), read only to refuse values
/// no motor gives.
fn check_motor_cells(rec: &csv::StringRecord, c: &Columns, path: &Path, line: usize) -> Result<()> {
    for &col in &c.checked {
        let x = cell(rec, col, c, path, line)?;
        if x.abs() > MAX_FORCE {
            return Err(Error::parse(
                path,
                line,
                col + 1,
                format!(
                    "column {} (`{}`): {} N is beyond ±{} N, not a motor's",
                    col + 1,
                    c.names[col],
                    crate::error::num(x),
                    crate::error::num(MAX_FORCE)
                ),
            ));
        }
    }
    Ok(())
}

/// The row's optional cells (surge, sway, yaw rate, vx, vy): the first row decides
/// whether a column is given, and every later row must agree, so each series is
/// either whole or absent.
fn push_optional_cells(log: &mut Log, rec: &csv::StringRecord, c: &Columns, path: &Path, line: usize) -> Result<()> {
    let first = log.t.len() == 1;
    let slots = [
        &mut log.surge,
        &mut log.sway,
        &mut log.yaw_rate,
        &mut log.vx,
        &mut log.vy,
    ];
    for (slot, col) in slots.into_iter().zip(c.opt) {
        let Some(col) = col else { continue };
        let s = rec.get(col).unwrap_or("").trim();
        if s.is_empty() {
            if first || slot.is_none() {
                *slot = None;
                continue;
            }
            return Err(Error::parse(
                path,
                line,
                col + 1,
                format!(
                    "column {} (`{}`) is empty here but not in earlier rows: give it in every row or in none",
                    col + 1,
                    c.names[col]
                ),
            ));
        }
        if slot.is_none() && !first {
            return Err(Error::parse(
                path,
                line,
                col + 1,
                format!(
                    "column {} (`{}`) was empty in earlier rows: give it in every row or in none",
                    col + 1,
                    c.names[col]
                ),
            ));
        }
        slot.get_or_insert_with(Vec::new).push(cell(rec, col, c, path, line)?);
    }
    Ok(())
}

fn finish(log: Log, c: &Columns, ids: &[usize], path: &Path) -> Result<Log> {
    if c.robot.is_some() && log.robot.is_none() && ids.len() > 1 {
        return Err(Error::invalid(
            path,
            "--robot",
            format!(
                "the file holds vessels {}: choose one with --robot N",
                ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    if let (Some(r), None) = (log.robot, c.robot) {
        return Err(Error::invalid(
            path,
            "--robot",
            format!("{r}: the file has no `robot` column (it is one vessel's log)"),
        ));
    }
    if let Some(r) = log.robot {
        if !ids.contains(&r) {
            return Err(Error::invalid(
                path,
                "--robot",
                format!(
                    "{r}: the file holds vessels {}",
                    ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    let mut log = log;
    if c.robot.is_some() && log.robot.is_none() {
        log.robot = ids.first().copied();
    }
    jumps(&log, c, path)?;
    Ok(log)
}

/// Refuse a row whose implied speed or turn rate from the previous row is a jump
/// (see [`JUMP_FACTOR`]): one such sample every minute biases the fit without a word.
fn jumps(log: &Log, c: &Columns, path: &Path) -> Result<()> {
    let n = log.t.len();
    if n < 3 {
        return Ok(());
    }
    let speed: Vec<f64> = (1..n)
        .map(|k| (log.x[k] - log.x[k - 1]).hypot(log.y[k] - log.y[k - 1]) / (log.t[k] - log.t[k - 1]))
        .collect();
    let rate: Vec<f64> = (1..n)
        .map(|k| (log.heading[k] - log.heading[k - 1]).abs() / (log.t[k] - log.t[k - 1]))
        .collect();
    let median = |v: &[f64]| {
        let mut s = v.to_vec();
        let m = s.len() / 2;
        s.select_nth_unstable_by(m, f64::total_cmp);
        s[m]
    };
    for (v, floor, what, unit, col) in [
        (&speed, JUMP_FLOOR_SPEED, "position", "m/s", c.need[1]),
        (&rate, JUMP_FLOOR_RATE, "heading", "rad/s", c.need[3]),
    ] {
        let limit = (JUMP_FACTOR * median(v)).max(floor);
        if let Some(k) = v.iter().position(|&s| !(s <= limit)) {
            return Err(Error::parse(
                path,
                log.lines[k + 1],
                col + 1,
                format!(
                    "the {what} jumps from the previous row: {} {unit} over {} s, more than {} × the log's median {} {unit} and above {} {unit}; a motion-capture glitch, not motion (remove or repair the row)",
                    crate::error::num4(v[k]),
                    crate::error::num4(log.t[k + 1] - log.t[k]),
                    crate::error::num(JUMP_FACTOR),
                    crate::error::num4(median(v)),
                    crate::error::num(floor)
                ),
            ));
        }
    }
    Ok(())
}
