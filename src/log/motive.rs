//! OptiTrack Motive's CSV export: the first line `Format Version,…` with `Rotation Type`
//! (`Quaternion`, or an Euler order such as `XYZ`, angles in degrees) and `Length Units`
//! (`Meters`, `Centimeters` or `Millimeters`); then the rows `Type` (`Rigid Body` for
//! the columns read; markers are skipped), `Name`, `ID`, the quantity row (`Rotation`,
//! `Position`) and the component row (`Frame`, `Time (Seconds)`, `X`, `Y`, `Z`, `W`).
//! A frame in which a rigid body was not tracked has empty cells: it is a missing
//! sample of that body.
//!
//! Frames: Motive's world is right-handed with Y up; it is turned into this crate's
//! x east, y north, z up by x = X, y = −Z, z = Y (a quarter turn about x), and a rigid
//! body's attitude R by C R Cᵀ with the same turn C, so its heading is the yaw of its
//! own X axis. An export made with Z up (`--up z`) is taken as it is. An Euler order
//! `ABC` is the rotation R = R_A(a) R_B(b) R_C(c) of the angles in the A, B, C columns.

use super::{check_pose, Format, Series, Stamped, MAX_BODIES, MAX_SAMPLES};
use crate::error::{Error, Result};
use std::path::Path;

/// Whether `text` starts like a Motive export.
pub(crate) fn is_motive(text: &str) -> bool {
    text.trim_start().starts_with("Format Version")
}

/// The columns of one rigid body: rotation components (x, y, z, w or the Euler
/// angles in the order's columns) and position x, y, z.
struct Body {
    name: String,
    rot: Vec<(char, usize)>,
    pos: [Option<usize>; 3],
}

/// The header's `key,value` pairs.
fn header_value<'a>(cells: &'a [&'a str], key: &str) -> Option<&'a str> {
    cells
        .iter()
        .position(|c| c.trim() == key)
        .and_then(|i| cells.get(i + 1))
        .map(|s| s.trim())
}

/// Rotation kind: None for quaternions, else the Euler order.
fn rotation_kind(v: &str, path: &Path) -> Result<Option<[char; 3]>> {
    if v.eq_ignore_ascii_case("quaternion") {
        return Ok(None);
    }
    let c: Vec<char> = v.chars().map(|c| c.to_ascii_uppercase()).collect();
    match c.as_slice() {
        [a, b, d] if [*a, *b, *d].iter().all(|x| "XYZ".contains(*x)) && a != b && b != d && a != d => {
            Ok(Some([*a, *b, *d]))
        }
        _ => Err(Error::parse(
            path,
            1,
            1,
            format!("`Rotation Type` {v}: expected Quaternion or an Euler order such as XYZ"),
        )),
    }
}

/// Metres per length unit.
fn unit(v: &str, path: &Path) -> Result<f64> {
    match v.to_ascii_lowercase().as_str() {
        "meters" | "metres" | "m" => Ok(1.0),
        "centimeters" | "centimetres" | "cm" => Ok(0.01),
        "millimeters" | "millimetres" | "mm" => Ok(0.001),
        _ => Err(Error::parse(
            path,
            1,
            1,
            format!("`Length Units` {v}: expected Meters, Centimeters or Millimeters"),
        )),
    }
}

/// The rigid bodies' columns from the header rows.
fn bodies(rows: &[Vec<&str>], at: &[usize], path: &Path) -> Result<Vec<Body>> {
    let find = |label: &str| {
        rows.iter()
            .position(|r| r.iter().take(2).any(|c| c.trim() == label))
            .ok_or_else(|| Error::parse(path, at[0], 1, format!("no `{label}` row in the header block")))
    };
    let (ty, name, qty) = (find("Type")?, find("Name")?, rows.len() - 2);
    let comp = rows.len() - 1;
    let mut out: Vec<Body> = Vec::new();
    for c in 2..rows[comp].len() {
        let cell = |r: usize| rows[r].get(c).map_or("", |s| s.trim());
        if cell(ty) != "Rigid Body" {
            continue;
        }
        let nm = cell(name).to_string();
        let b = match out.iter().position(|b| b.name == nm) {
            Some(i) => &mut out[i],
            None => {
                if out.len() >= MAX_BODIES {
                    return Err(Error::parse(
                        path,
                        at[name],
                        c + 1,
                        format!("more than {MAX_BODIES} rigid bodies"),
                    ));
                }
                out.push(Body {
                    name: nm,
                    rot: Vec::new(),
                    pos: [None; 3],
                });
                out.last_mut().unwrap_or_else(|| unreachable!())
            }
        };
        let axis = cell(comp).chars().next().unwrap_or(' ').to_ascii_uppercase();
        match cell(qty) {
            "Rotation" if "XYZW".contains(axis) => b.rot.push((axis, c)),
            "Position" if "XYZ".contains(axis) => b.pos["XYZ".find(axis).unwrap_or(0)] = Some(c),
            _ => {}
        }
    }
    if out.is_empty() {
        return Err(Error::parse(
            path,
            at[ty],
            1,
            "no `Rigid Body` columns: export the rigid bodies",
        ));
    }
    for b in &out {
        if b.pos.iter().any(|p| p.is_none()) || b.rot.len() < 3 {
            return Err(Error::parse(
                path,
                at[qty],
                1,
                format!("rigid body `{}` lacks its Position X, Y, Z or Rotation columns", b.name),
            ));
        }
    }
    Ok(out)
}

/// Parse a Motive export; `up` is the export's up axis.
pub(crate) fn read(text: &str, path: &Path, up: char) -> Result<Series> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (l1, first) = lines.next().unwrap_or((1, ""));
    let cells: Vec<&str> = first.split(',').collect();
    let rot = rotation_kind(header_value(&cells, "Rotation Type").unwrap_or("Quaternion"), path)?;
    let scale = unit(header_value(&cells, "Length Units").unwrap_or("Meters"), path)?;
    let _ = l1;
    let mut head: Vec<Vec<&str>> = Vec::new();
    let mut at: Vec<usize> = Vec::new();
    for (n, l) in lines.by_ref() {
        if l.trim().is_empty() {
            continue;
        }
        head.push(l.split(',').collect());
        at.push(n);
        if l.starts_with("Frame") {
            break;
        }
        if head.len() > 10 {
            return Err(Error::parse(
                path,
                n,
                1,
                "no `Frame,Time (Seconds),…` row within the header block",
            ));
        }
    }
    if head.last().is_none_or(|r| !r[0].starts_with("Frame")) {
        return Err(Error::parse(
            path,
            at.last().copied().unwrap_or(1),
            1,
            "the header block ends before its `Frame` row",
        ));
    }
    let bs = bodies(&head, &at, path)?;
    let mut samples: Vec<Vec<Stamped>> = vec![Vec::new(); bs.len()];
    let mut total = 0usize;
    let mut cells: Vec<&str> = Vec::new();
    for (n, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        cells.clear();
        cells.extend(l.split(','));
        let t: f64 = cells.get(1).map_or("", |s| s.trim()).parse().map_err(|_| {
            Error::parse(
                path,
                n,
                2,
                format!("`Time (Seconds)`: `{}` is not a number", cells.get(1).unwrap_or(&"")),
            )
        })?;
        if !(t.is_finite() && t.abs() <= 1e9) {
            return Err(Error::parse(path, n, 2, format!("`Time (Seconds)`: {t} is not a time")));
        }
        for (b, body) in bs.iter().enumerate() {
            if let Some(s) = sample(&cells, body, rot, scale, up, path, n)? {
                total += 1;
                if total > MAX_SAMPLES {
                    return Err(Error::parse(
                        path,
                        n,
                        1,
                        format!("more than {MAX_SAMPLES} rigid-body poses: split the take"),
                    ));
                }
                samples[b].push(Stamped {
                    t_ns: (t * 1e9).round() as i64,
                    ..s
                });
            }
        }
    }
    let note = match up {
        'z' => "Motive export taken as Z up (--up z): x, y, z as exported".to_string(),
        _ => "Motive's Y-up frame converted: x = X, y = −Z, z = Y (a quarter turn about x); heading is the yaw of the rigid body's X axis".to_string(),
    };
    Ok(Series {
        format: Format::Motive,
        names: bs.iter().map(|b| b.name.clone()).collect(),
        ids_given: false,
        omega: vec![Vec::new(); bs.len()],
        samples,
        has_omega_column: false,
        has_heading: true,
        has_z: true,
        frame_note: Some(note + if scale != 1.0 { "; lengths scaled to metres" } else { "" }),
        warnings: Vec::new(),
    })
}

/// One body's pose in a frame row; None when it was not tracked (empty cells).
#[allow(clippy::too_many_arguments)]
fn sample(
    cells: &[&str],
    b: &Body,
    rot: Option<[char; 3]>,
    scale: f64,
    up: char,
    path: &Path,
    line: usize,
) -> Result<Option<Stamped>> {
    let get = |c: usize| cells.get(c).map_or("", |s| s.trim());
    let cols: Vec<usize> = b
        .pos
        .iter()
        .flatten()
        .copied()
        .chain(b.rot.iter().map(|r| r.1))
        .collect();
    if cols.iter().all(|&c| get(c).is_empty()) {
        return Ok(None);
    }
    let num = |c: usize| -> Result<f64> {
        get(c).parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            Error::parse(
                path,
                line,
                c + 1,
                format!("`{}` is not a finite number (rigid body `{}`)", get(c), b.name),
            )
        })
    };
    let p = [
        num(b.pos[0].unwrap_or(0))?,
        num(b.pos[1].unwrap_or(0))?,
        num(b.pos[2].unwrap_or(0))?,
    ]
    .map(|v| v * scale);
    let comp = |a: char| b.rot.iter().find(|r| r.0 == a).map(|r| r.1);
    let q_m = match rot {
        None => {
            let c = |a: char| {
                comp(a).ok_or_else(|| {
                    Error::parse(
                        path,
                        line,
                        1,
                        format!("rigid body `{}` has no Rotation {a} column", b.name),
                    )
                })
            };
            [num(c('W')?)?, num(c('X')?)?, num(c('Y')?)?, num(c('Z')?)?]
        }
        Some(order) => {
            let mut q = [1.0, 0.0, 0.0, 0.0];
            for a in order {
                let c = comp(a).ok_or_else(|| {
                    Error::parse(
                        path,
                        line,
                        1,
                        format!("rigid body `{}` has no Rotation {a} column", b.name),
                    )
                })?;
                let h = 0.5 * num(c)?.to_radians();
                let (s, co) = h.sin_cos();
                let e = match a {
                    'X' => [co, s, 0.0, 0.0],
                    'Y' => [co, 0.0, s, 0.0],
                    _ => [co, 0.0, 0.0, s],
                };
                q = qmul(q, e);
            }
            q
        }
    };
    // Y up → z up: x = X, y = −Z, z = Y; the quaternion's vector part turns alike
    let (x, q) = match up {
        'z' => (p, q_m),
        _ => ([p[0], -p[2], p[1]], [q_m[0], q_m[1], -q_m[3], q_m[2]]),
    };
    let q = check_pose(x, q).map_err(|m| {
        Error::parse(
            path,
            line,
            b.pos[0].unwrap_or(0) + 1,
            format!("rigid body `{}`: {m}", b.name),
        )
    })?;
    Ok(Some(Stamped {
        t_ns: 0,
        x,
        q,
        omega: f64::NAN,
        omega_dot: f64::NAN,
        alive: true,
    }))
}

/// Hamilton product of (w, x, y, z) quaternions.
fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
