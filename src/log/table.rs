//! The CSV log: a header naming `t`, `x`, `y` and optionally `robot`, `heading`, `z`,
//! `omega`, `omega_dot`, `alive` (a tank run's `roll`, `pitch`, `yaw` give the attitude);
//! columns in any order, further columns ignored, `#` comment and blank lines skipped.
//! Without `robot` the file is one vessel (the shape `identify` reads). Errors name the
//! file, the line and the column.

use super::{check_pose, quat_z, Format, Series, Stamped, MAX_BODIES, MAX_SAMPLES};
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Column positions of the named fields.
struct Cols {
    t: usize,
    x: usize,
    y: usize,
    robot: Option<usize>,
    heading: Option<usize>,
    z: Option<usize>,
    omega: Option<usize>,
    omega_dot: Option<usize>,
    alive: Option<usize>,
    rpy: Option<[usize; 3]>,
    width: usize,
}

fn columns(names: &[String], path: &Path, line: usize) -> Result<Cols> {
    let find = |n: &str| names.iter().position(|h| h == n);
    let need = |n: &str| {
        find(n).ok_or_else(|| {
            Error::parse(
                path,
                line,
                1,
                format!("the header has no `{n}` column (a log needs t, x, y; robot, heading, z, omega, omega_dot, alive are optional); it has: {}", names.join(", ")),
            )
        })
    };
    let rpy = match (find("roll"), find("pitch"), find("yaw")) {
        (Some(r), Some(p), Some(y)) => Some([r, p, y]),
        _ => None,
    };
    Ok(Cols {
        t: need("t")?,
        x: need("x")?,
        y: need("y")?,
        robot: find("robot"),
        heading: find("heading"),
        z: find("z"),
        omega: find("omega"),
        omega_dot: find("omega_dot"),
        alive: find("alive"),
        rpy,
        width: names.len(),
    })
}

/// Unit quaternion of R = R_z(yaw) R_y(pitch) R_x(roll) (docs/outputs.md, tank runs).
fn quat_zyx(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// Parse the CSV log `text` of `path`.
pub(crate) fn read(text: &str, path: &Path) -> Result<Series> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut cols: Option<Cols> = None;
    let mut bodies: BTreeMap<i64, Vec<Stamped>> = BTreeMap::new();
    let mut total = 0usize;
    let mut rec = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut rec).map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            Error::parse(path, line, 1, format!("unreadable CSV: {e}"))
        })?;
        if !more {
            break;
        }
        let line = rec.position().map_or(0, |p| p.line() as usize);
        if rec.iter().all(|c| c.trim().is_empty()) {
            continue;
        }
        let Some(c) = &cols else {
            let names: Vec<String> = rec.iter().map(|s| s.trim().to_string()).collect();
            cols = Some(columns(&names, path, line)?);
            continue;
        };
        if rec.len() != c.width {
            return Err(Error::parse(
                path,
                line,
                1,
                format!("{} fields, the header has {}", rec.len(), c.width),
            ));
        }
        total += 1;
        if total > MAX_SAMPLES {
            return Err(Error::parse(
                path,
                line,
                1,
                format!(
                    "more than {MAX_SAMPLES} pose rows: split the log (a longer log would not fit the memory bound)"
                ),
            ));
        }
        let (id, s) = row(&rec, c, path, line)?;
        if !bodies.contains_key(&id) && bodies.len() >= MAX_BODIES {
            return Err(Error::parse(path, line, 1, format!("more than {MAX_BODIES} robots")));
        }
        bodies.entry(id).or_default().push(s);
    }
    let Some(c) = cols else {
        return Err(Error::parse(path, 1, 1, "empty log: no header and no rows"));
    };
    if bodies.is_empty() {
        return Err(Error::parse(path, 2, 1, "the log has a header but no rows"));
    }
    let names = bodies.keys().map(|k| k.to_string()).collect();
    let samples: Vec<Vec<Stamped>> = bodies.into_values().collect();
    let n = samples.len();
    Ok(Series {
        format: Format::Csv,
        names,
        ids_given: true,
        samples,
        omega: vec![Vec::new(); n],
        has_omega_column: c.omega.is_some(),
        has_heading: c.heading.is_some() || c.rpy.is_some(),
        has_z: c.z.is_some(),
        frame_note: None,
        warnings: Vec::new(),
    })
}

/// One row: the robot id and its pose.
fn row(rec: &csv::StringRecord, c: &Cols, path: &Path, line: usize) -> Result<(i64, Stamped)> {
    let num = |k: usize, name: &str| -> Result<f64> {
        let s = rec.get(k).unwrap_or("").trim();
        let v: f64 = s
            .parse()
            .map_err(|_| Error::parse(path, line, k + 1, format!("`{name}`: `{s}` is not a number")))?;
        if !v.is_finite() {
            return Err(Error::parse(
                path,
                line,
                k + 1,
                format!("`{name}`: {s} is not a finite number"),
            ));
        }
        Ok(v)
    };
    let t = num(c.t, "t")?;
    if !(t.abs() <= 1e9) {
        return Err(Error::parse(
            path,
            line,
            c.t + 1,
            format!("`t`: {t} s is beyond ±1e9 s"),
        ));
    }
    let id = match c.robot {
        Some(k) => {
            let v = num(k, "robot")?;
            if !(v.fract() == 0.0 && (0.0..=MAX_BODIES as f64).contains(&v)) {
                return Err(Error::parse(
                    path,
                    line,
                    k + 1,
                    format!("`robot`: {v} is not a whole number in 0..={MAX_BODIES}"),
                ));
            }
            v as i64
        }
        None => 1,
    };
    let z = match c.z {
        Some(k) => num(k, "z")?,
        None => 0.0,
    };
    let x = [num(c.x, "x")?, num(c.y, "y")?, z];
    let q = match (c.rpy, c.heading) {
        (Some([r, p, y]), _) => quat_zyx(num(r, "roll")?, num(p, "pitch")?, num(y, "yaw")?),
        (None, Some(h)) => quat_z(num(h, "heading")?),
        (None, None) => [1.0, 0.0, 0.0, 0.0],
    };
    let q = check_pose(x, q).map_err(|m| Error::parse(path, line, c.x + 1, m))?;
    let alive = match c.alive {
        Some(k) => match rec.get(k).unwrap_or("").trim() {
            "1" | "true" => true,
            "0" | "false" => false,
            s => return Err(Error::parse(path, line, k + 1, format!("`alive`: `{s}` is not 0 or 1"))),
        },
        None => true,
    };
    let omega = match c.omega {
        Some(k) => num(k, "omega")?,
        None => f64::NAN,
    };
    let omega_dot = match c.omega_dot {
        Some(k) => num(k, "omega_dot")?,
        None => f64::NAN,
    };
    Ok((
        id,
        Stamped {
            t_ns: (t * 1e9).round() as i64,
            x,
            q,
            omega,
            omega_dot,
            alive,
        },
    ))
}
