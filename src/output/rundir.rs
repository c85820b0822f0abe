//! Reading a run directory back (`trajectory.csv`, `summary.json`, `world.ron`,
//! `contacts.csv`) for figures and replays: they only use what the run recorded. Every
//! row is checked (width, numbers finite, robots in order, times increasing) and
//! refused with its line.
//!
//! Not covered: writing these files (`output::report`) or checking the manifest
//! (`output::outdir::verify`, which [`RunData::load`] calls first).

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// One recorded run.
pub struct RunData {
    /// The run directory.
    pub dir: PathBuf,
    /// The world the run simulated (from `world.ron`).
    pub world: crate::World,
    /// `summary.json` as read.
    pub summary: serde_json::Value,
    /// Number of robots.
    pub robots: usize,
    /// Dimension of the path (2 or 3).
    pub dim: usize,
    /// Sample times (s), increasing.
    pub times: Vec<f64>,
    /// Position (m), per sample and robot.
    pub pos: Vec<Vec<[f64; 3]>>,
    /// Path parameter ω, per sample and robot.
    pub omega: Vec<Vec<f64>>,
    /// maxⱼ |φᵢⱼ| (m), per sample and robot.
    pub phi: Vec<Vec<f64>>,
    /// dω/dt (1/s), per sample and robot.
    pub omega_dot: Vec<Vec<f64>>,
    /// Whether the robot is alive, per sample and robot.
    pub alive: Vec<Vec<bool>>,
    /// Pool runs: heading (rad); otherwise derived from the motion.
    pub heading: Vec<Vec<f64>>,
    /// Tank runs: the vehicles' attitude, body velocity and thrust, per sample and
    /// robot (empty when `trajectory.csv` has no tank columns).
    pub vehicles: Vec<Vec<VehicleRow>>,
    /// The rows of `contacts.csv` (empty without the file).
    pub contacts: Vec<ContactRow>,
    /// The rows of `barrier.csv` (runs with a safety filter; empty without the file).
    pub barrier: Vec<BarrierRow>,
}

/// One row of `barrier.csv`: a guidance tick of the safety filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierRow {
    /// Time (s).
    pub t: f64,
    /// Robots whose command the filter changed.
    pub active: usize,
    /// Largest ‖u − u_nom‖ (m/s).
    pub max_correction: f64,
    /// Smallest barrier value (m); None when nothing was within reach.
    pub min_barrier: Option<f64>,
}

/// A tank vehicle at one sample: the columns tank runs add to `trajectory.csv`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleRow {
    /// Roll, pitch, yaw (rad): ZYX Euler angles of body to world.
    pub attitude: [f64; 3],
    /// Surge, sway, heave (m/s) and roll, pitch, yaw rates (rad/s) through the water,
    /// body frame.
    pub nu: [f64; 6],
    /// Σ |T_k| (N).
    pub thrust_total: f64,
    /// The allocation clipped at the step before the sample.
    pub saturated: bool,
}

/// The tank columns in the order [`VehicleRow`] holds them (the last is `saturated`):
/// those trajectory.csv's writer appends ([`super::report::TANK_COLUMNS`]).
fn tank_names() -> impl Iterator<Item = &'static str> {
    super::report::TANK_COLUMNS.trim_start_matches(',').split(',')
}

/// One row of `contacts.csv` (the columns figures use).
#[derive(Clone, Debug)]
pub struct ContactRow {
    /// `hull` or `wall`.
    pub kind: String,
    /// First robot id (from 1).
    pub a: usize,
    /// Second robot id (from 1); 0 for a wall.
    pub b: usize,
    /// Start of the contact (s).
    pub start: f64,
    /// End of the contact (s); none when it lasted to the end.
    pub end: Option<f64>,
}

/// Columns of `trajectory.csv` that figures use.
struct Columns {
    t: usize,
    robot: usize,
    alive: usize,
    x: usize,
    y: usize,
    z: Option<usize>,
    omega: usize,
    omega_dot: usize,
    phis: Vec<usize>,
    heading: Option<usize>,
    /// The tank columns (all or none), as [`tank_names`].
    tank: Option<[usize; 11]>,
}

impl Columns {
    /// Find the columns in `header` (the required ones in this order).
    fn find(tp: &Path, header: &[&str]) -> Result<Columns> {
        let col = |name: &str| header.iter().position(|h| *h == name);
        let need = |name: &str| {
            col(name).ok_or_else(|| Error::Parse {
                path: tp.to_path_buf(),
                line: 1,
                col: 1,
                msg: format!("no column `{name}`"),
            })
        };
        let (t, robot, alive, x, y, omega) = (
            need("t")?,
            need("robot")?,
            need("alive")?,
            need("x")?,
            need("y")?,
            need("omega")?,
        );
        let z = col("z");
        let omega_dot = need("omega_dot")?;
        let phis: Vec<usize> = ["phi_x", "phi_y", "phi_z"].iter().filter_map(|n| col(n)).collect();
        let heading = col("heading");
        // a tank run has all its columns; some without the others is a damaged file
        // (surge, sway and yaw_rate are the pool's too)
        let only_tank = |n: &str| !matches!(n, "surge" | "sway" | "yaw_rate");
        let tank = if tank_names().any(|n| only_tank(n) && col(n).is_some()) {
            let mut t = [0; 11];
            for (k, name) in tank_names().enumerate() {
                t[k] = need(name)?;
            }
            Some(t)
        } else {
            None
        };
        Ok(Columns {
            t,
            robot,
            alive,
            x,
            y,
            z,
            omega,
            omega_dot,
            phis,
            heading,
            tank,
        })
    }
}

fn read(p: &Path) -> Result<String> {
    crate::config::read_text(p)
}

impl RunData {
    /// Load a complete run directory: its manifest is checked first.
    pub fn load(dir: &Path) -> Result<RunData> {
        crate::output::outdir::verify(dir, Some("run"))?;
        RunData::load_unverified(dir)
    }

    /// Load run files without a manifest (a directory being staged).
    pub fn load_unverified(dir: &Path) -> Result<RunData> {
        // the world already ran: the limits of its run (perhaps raised) are not re-judged
        let world = crate::world::LoadOptions::new()
            .limits(crate::config::WorkLimits::unlimited())
            .check(false)
            .load(&dir.join("world.ron"))?;
        let sp = dir.join("summary.json");
        let summary: serde_json::Value = serde_json::from_str(&read(&sp)?).map_err(|e| Error::Parse {
            path: sp.clone(),
            line: e.line(),
            col: e.column(),
            msg: e.to_string(),
        })?;
        check_summary(&sp, &summary)?;
        let tp = dir.join("trajectory.csv");
        let text = read(&tp)?;
        let n = world.len();
        let dim = world.dim;
        let mut d = RunData {
            dir: dir.to_path_buf(),
            world,
            summary,
            robots: n,
            dim,
            times: vec![],
            pos: vec![],
            omega: vec![],
            phi: vec![],
            omega_dot: vec![],
            alive: vec![],
            heading: vec![],
            vehicles: vec![],
            contacts: vec![],
            barrier: vec![],
        };
        let has_heading = d.read_trajectory(&tp, &text)?;
        if !has_heading {
            d.derive_heading();
        }
        let cp = dir.join("contacts.csv");
        if cp.exists() {
            d.contacts = read_contacts(&cp, n)?;
        }
        let bp = dir.join("barrier.csv");
        if bp.exists() {
            d.barrier = read_barrier(&bp, n)?;
        }
        Ok(d)
    }

    /// Fill the samples from the text of `trajectory.csv` at `tp`; returns whether it
    /// has a heading column.
    fn read_trajectory(&mut self, tp: &Path, text: &str) -> Result<bool> {
        let n = self.robots;
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let cols = Columns::find(tp, &header)?;
        for (k, l) in lines.enumerate() {
            self.read_row(tp, &header, &cols, k, l)?;
        }
        if !self.times.is_empty() && self.pos.len() * n != text.lines().count().saturating_sub(1) {
            return Err(Error::Parse {
                path: tp.to_path_buf(),
                line: 1,
                col: 1,
                msg: format!("the last sample lacks robots (expected {n} rows per sample)"),
            });
        }
        if self.times.is_empty() {
            return Err(Error::Parse {
                path: tp.to_path_buf(),
                line: 2,
                col: 1,
                msg: "no samples".into(),
            });
        }
        Ok(cols.heading.is_some() || cols.tank.is_some())
    }

    /// Row `k` (0 for the first after the header) of `trajectory.csv`.
    fn read_row(&mut self, tp: &Path, header: &[&str], cols: &Columns, k: usize, l: &str) -> Result<()> {
        let n = self.robots;
        let c: Vec<&str> = l.split(',').collect();
        let bad = |m: &str| Error::Parse {
            path: tp.to_path_buf(),
            line: k + 2,
            col: 1,
            msg: m.to_string(),
        };
        if c.len() != header.len() {
            return Err(bad(&format!(
                "{} columns, the header has {} (a row cut short or with extra fields)",
                c.len(),
                header.len()
            )));
        }
        let f = |i: usize| finite_field(tp, header, &c, k, i);
        let cell = c.get(cols.robot).copied().unwrap_or("");
        let robot = cell
            .parse::<usize>()
            .ok()
            .filter(|r| (1..=n).contains(r))
            .ok_or_else(|| {
                bad(&format!(
                    "column `robot`: `{cell}` is not a robot id; allowed whole numbers 1 to {n} (the world's robots)"
                ))
            })?;
        if robot == 1 {
            let t = f(cols.t)?;
            if self.times.last().is_some_and(|&p| t <= p) {
                return Err(bad(&format!("time {t} s does not follow the previous sample's")));
            }
            self.times.push(t);
            for v in [&mut self.omega, &mut self.phi, &mut self.omega_dot, &mut self.heading] {
                v.push(vec![0.0; n]);
            }
            self.pos.push(vec![[0.0; 3]; n]);
            self.alive.push(vec![true; n]);
            if cols.tank.is_some() {
                self.vehicles.push(vec![VehicleRow::default(); n]);
            }
        }
        let s = self
            .times
            .len()
            .checked_sub(1)
            .ok_or_else(|| bad("rows must start with robot 1"))?;
        let i = robot - 1;
        // rows come sample by sample, robots 1..N in order
        if robot != k % n + 1 {
            return Err(bad(&format!(
                "expected robot {} here (rows are sample-major, robots 1..{n})",
                k % n + 1
            )));
        }
        self.pos[s][i] = [
            f(cols.x)?,
            f(cols.y)?,
            match cols.z {
                Some(z) => f(z)?,
                None => 0.0,
            },
        ];
        self.omega[s][i] = f(cols.omega)?;
        self.omega_dot[s][i] = f(cols.omega_dot)?;
        self.alive[s][i] = match c.get(cols.alive).copied() {
            Some("1") => true,
            Some("0") => false,
            v => return Err(bad(&format!("column `alive`: {v:?} must be 0 or 1"))),
        };
        let mut m = 0.0_f64;
        for &p in &cols.phis {
            m = m.max(f(p)?.abs());
        }
        self.phi[s][i] = m;
        if let Some(h) = cols.heading {
            self.heading[s][i] = f(h)?;
        }
        if let Some(tc) = &cols.tank {
            let v = vehicle_row(tp, header, &c, k, tc)?;
            // the yaw is the heading figures and replays draw
            self.heading[s][i] = v.attitude[2];
            self.vehicles[s][i] = v;
        }
        Ok(())
    }

    /// Heading along the motion (kept while at rest), for runs that did not record one.
    fn derive_heading(&mut self) {
        let d = self;
        let n = d.robots;
        for s in 0..d.times.len() {
            for i in 0..n {
                let (a, b) = if s + 1 < d.times.len() {
                    (s, s + 1)
                } else {
                    (s.saturating_sub(1), s)
                };
                let (p, q) = (d.pos[a][i], d.pos[b][i]);
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                d.heading[s][i] = if dx.hypot(dy) > 1e-9 {
                    dy.atan2(dx)
                } else if s > 0 {
                    d.heading[s - 1][i]
                } else {
                    0.0
                };
            }
        }
    }

    /// "world name (seed N)", the title of figures and replays.
    pub fn title(&self) -> String {
        format!("{} (seed {})", self.world.name, self.world.seed)
    }
}

/// Field `i` of row `k` (0 for the first after the header) as a finite number.
fn finite_field(tp: &Path, header: &[&str], c: &[&str], k: usize, i: usize) -> Result<f64> {
    let v = c.get(i).copied().unwrap_or("");
    // figures and replays scale their axes to the data: a value no run writes is refused
    let (most, what) = match header[i] {
        "x" | "y" | "z" => (MAX_POSITION, "m, ten times the largest start a world allows"),
        _ => (MAX_VALUE, "beyond any run's numbers"),
    };
    let msg = match v.parse::<f64>() {
        Ok(x) if x.is_finite() && x.abs() <= most => return Ok(x),
        Ok(x) if x.is_finite() => format!(
            "column `{}`: {} is beyond ±{} ({what})",
            header[i],
            crate::error::num(x),
            crate::error::num(most)
        ),
        Ok(_) => format!("column `{}`: `{v}` is not a finite number", header[i]),
        Err(_) => format!("column `{}`: `{v}` is not a number", header[i]),
    };
    Err(Error::Parse {
        path: tp.to_path_buf(),
        line: k + 2,
        col: 1,
        msg,
    })
}

/// Largest |x|, |y|, |z| read back (m).
const MAX_POSITION: f64 = 1e7;
/// Largest magnitude of any other column read back.
const MAX_VALUE: f64 = 1e12;

/// The schema summary.json follows (docs/summary.schema.json).
const SUMMARY_SCHEMA: &str = include_str!("../../docs/summary.schema.json");

/// Check summary.json's top level against [`SUMMARY_SCHEMA`]: an object, every required
/// key, no key the schema does not list, each key's type, enum or const (a trial.json or
/// another program's file in its place is refused, naming the key).
fn check_summary(sp: &Path, s: &serde_json::Value) -> Result<()> {
    use serde_json::Value;
    let bad = |field: &str, msg: String| Error::invalid(sp, field, msg);
    let schema: Value = serde_json::from_str(SUMMARY_SCHEMA)
        .map_err(|e| bad("schema", format!("the built-in schema does not parse: {e}")))?;
    let Some(obj) = s.as_object() else {
        return Err(bad(
            "(top level)",
            "not a JSON object: not a platoon summary.json".into(),
        ));
    };
    let empty = serde_json::Map::new();
    let props = schema["properties"].as_object().unwrap_or(&empty);
    if let Some(req) = schema["required"].as_array() {
        for k in req.iter().filter_map(Value::as_str) {
            if !obj.contains_key(k) {
                return Err(bad(
                    k,
                    "missing: not a platoon run's summary.json (docs/summary.schema.json)".into(),
                ));
            }
        }
    }
    for (k, v) in obj {
        let Some(p) = props.get(k) else {
            return Err(bad(k, "not a key of summary.json (docs/summary.schema.json)".into()));
        };
        let type_ok = |t: &str| match t {
            "string" => v.is_string(),
            "integer" => v.is_u64() || v.is_i64(),
            "number" => v.is_number(),
            "boolean" => v.is_boolean(),
            "object" => v.is_object(),
            "array" => v.is_array(),
            "null" => v.is_null(),
            _ => true,
        };
        let ok = match &p["type"] {
            Value::String(t) => type_ok(t),
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).any(type_ok),
            _ => true,
        } && p["enum"].as_array().is_none_or(|e| e.contains(v))
            && (p.get("const").is_none() || p["const"] == *v);
        if !ok {
            let want = if p.get("const").is_some() {
                format!("{}", p["const"])
            } else if let Some(e) = p["enum"].as_array() {
                format!("one of {}", Value::Array(e.clone()))
            } else {
                format!("of type {}", p["type"])
            };
            return Err(bad(k, format!("{v} is not {want} (docs/summary.schema.json)")));
        }
    }
    Ok(())
}

/// The tank columns `tc` of row `k`.
fn vehicle_row(tp: &Path, header: &[&str], c: &[&str], k: usize, tc: &[usize; 11]) -> Result<VehicleRow> {
    let f = |i: usize| finite_field(tp, header, c, k, i);
    let mut v = VehicleRow::default();
    for j in 0..3 {
        v.attitude[j] = f(tc[j])?;
    }
    for j in 0..6 {
        v.nu[j] = f(tc[3 + j])?;
    }
    v.thrust_total = f(tc[9])?;
    v.saturated = match c.get(tc[10]).copied() {
        Some("1") => true,
        Some("0") => false,
        s => {
            return Err(Error::Parse {
                path: tp.to_path_buf(),
                line: k + 2,
                col: 1,
                msg: format!("column `saturated`: `{}` must be 0 or 1", s.unwrap_or("")),
            })
        }
    };
    Ok(v)
}

/// The rows of `barrier.csv` at `bp`: finite times, counts of at most `n` robots,
/// finite corrections of at most 10⁶ m/s and barrier values within ±10⁷ m.
fn read_barrier(bp: &Path, n: usize) -> Result<Vec<BarrierRow>> {
    let text = read(bp)?;
    if text.lines().next() != Some("t,active,max_correction_m_s,min_barrier_m") {
        return Err(Error::Parse {
            path: bp.to_path_buf(),
            line: 1,
            col: 1,
            msg: "the header must be `t,active,max_correction_m_s,min_barrier_m`".into(),
        });
    }
    let mut out = Vec::new();
    for (k, l) in text.lines().enumerate().skip(1) {
        let bad = |m: String| Error::Parse {
            path: bp.to_path_buf(),
            line: k + 1,
            col: 1,
            msg: m,
        };
        let c: Vec<&str> = l.split(',').collect();
        if c.len() != 4 {
            return Err(bad(format!("{} columns, the header has 4", c.len())));
        }
        let real = |v: &str, what: &str, lim: f64| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && x.abs() <= lim)
                .ok_or_else(|| bad(format!("{what} `{v}` must be a finite number within ±{lim:e}")))
        };
        let active = c[1]
            .parse::<usize>()
            .ok()
            .filter(|a| *a <= n)
            .ok_or_else(|| bad(format!("active `{}` must be a count of robots in 0..={n}", c[1])))?;
        out.push(BarrierRow {
            t: real(c[0], "t", 1e9)?,
            active,
            max_correction: real(c[2], "max_correction_m_s", 1e6)?,
            min_barrier: if c[3].is_empty() {
                None
            } else {
                Some(real(c[3], "min_barrier_m", 1e7)?)
            },
        });
    }
    Ok(out)
}

/// The rows of `contacts.csv` at `cp`, robot ids checked against `n` robots.
fn read_contacts(cp: &Path, n: usize) -> Result<Vec<ContactRow>> {
    let text = read(cp)?;
    let mut out = Vec::new();
    // the first five columns are what figures use; later ones may grow
    let width = text.lines().next().map_or(0, |h| h.split(',').count());
    if !text.starts_with("kind,a,b,start,end") {
        return Err(Error::Parse {
            path: cp.to_path_buf(),
            line: 1,
            col: 1,
            msg: "the header must start with `kind,a,b,start,end`".into(),
        });
    }
    for (k, l) in text.lines().enumerate().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        let bad = |m: String| Error::Parse {
            path: cp.to_path_buf(),
            line: k + 1,
            col: 1,
            msg: m,
        };
        if c.len() != width {
            return Err(bad(format!("{} columns, the header has {width}", c.len())));
        }
        let wall = c[0] == "wall";
        if !wall && c[0] != "hull" {
            return Err(bad(format!("kind `{}` must be hull or wall", c[0])));
        }
        // a wall contact has b = 0
        let id = |v: &str, zero: bool| {
            v.parse::<usize>()
                .ok()
                .filter(|r| (1..=n).contains(r) || (zero && *r == 0))
                .ok_or_else(|| bad(format!("`{v}` is not a robot id in 1..={n}")))
        };
        let time = |v: &str| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("`{v}` is not a finite time")))
        };
        let (a, b, start) = (id(c[1], false)?, id(c[2], wall)?, time(c[3])?);
        let end = if c[4].is_empty() { None } else { Some(time(c[4])?) };
        out.push(ContactRow {
            kind: c[0].to_string(),
            a,
            b,
            start,
            end,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::read_barrier;

    #[test]
    fn barrier_rows_are_checked_naming_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("barrier.csv");
        let head = "t,active,max_correction_m_s,min_barrier_m\n";
        std::fs::write(&p, format!("{head}0,1,0.5,0.2\n0.1,0,0,\n")).unwrap();
        let rows = read_barrier(&p, 3).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(
            (rows[0].active, rows[0].min_barrier, rows[1].min_barrier),
            (1, Some(0.2), None)
        );
        for (bad, what) in [
            ("0.1,1,NaN,0.1", "max_correction_m_s"),
            ("0.1,4,0,0.1", "active"),
            ("0.1,1,0,1e9", "min_barrier_m"),
            ("0.1,1,0", "columns"),
        ] {
            std::fs::write(&p, format!("{head}0,1,0.5,0.2\n{bad}\n")).unwrap();
            let e = read_barrier(&p, 3).unwrap_err().to_string();
            assert!(
                e.contains("barrier.csv") && e.contains(":3") && e.contains(what),
                "{bad}: {e}"
            );
        }
    }
}
