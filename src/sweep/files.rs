//! The sweep's files as data: the CSV texts of a run's rows, reading a shard's rows
//! back for `merge` (every row checked as [`super::run`] would have written it), and the
//! readable table.
//!
//! Not covered here: the headers and row checks themselves
//! (`output::sweep_files`) and putting the files in place (`output::outdir`).

use super::{check_case_row, check_threshold_row, csv_rows, Results, Sweep, CASES_HEADER, THRESHOLDS_HEADER};
use crate::error::{Error, Result};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

/// The CSV texts (results, thresholds, timing) of `res`, rows by job index.
pub fn csv(res: &Results) -> (String, String, String) {
    let mut c = res.cases.clone();
    c.sort_by_key(|r| r.0);
    let mut t = res.thresholds.clone();
    t.sort_by_key(|r| r.0);
    let mut w = res.timing.clone();
    w.sort_by_key(|r| r.0);
    let join = |h: &str, rows: &[(usize, String)]| {
        let mut s = String::from(h);
        s.push('\n');
        for (_, r) in rows {
            s.push_str(r);
            s.push('\n');
        }
        s
    };
    let mut timing = String::from("job,wall_s\n");
    for (j, s) in &w {
        timing.push_str(&format!("{j},{s:.6}\n"));
    }
    (join(CASES_HEADER, &c), join(THRESHOLDS_HEADER, &t), timing)
}

/// Read back rows written by [`csv`] (for `merge`), checking each as [`super::run`]
/// would have written it for this sweep: the directory's manifest, the header, the
/// width, every field's type and range, that the identifying columns match the job, and
/// that no job appears twice.
pub fn read(dir: &Path, sweep: &Sweep) -> Result<Results> {
    crate::output::outdir::verify(dir, Some("sweep"))?;
    check_fingerprint(dir, sweep)?;
    let mut res = Results::default();
    let mut first_line = HashMap::new();
    for (name, header, dest) in [
        ("results.csv", CASES_HEADER, 0),
        ("thresholds.csv", THRESHOLDS_HEADER, 1),
    ] {
        read_rows(dir, sweep, (name, header, dest), &mut first_line, &mut res)?;
    }
    read_timing(dir, &first_line, &mut res)?;
    Ok(res)
}

/// The text of `dir/name`.
fn read_text(dir: &Path, name: &str) -> Result<String> {
    crate::config::read_text(&dir.join(name))
}

/// `dir/sweep.id` must hold this sweep's fingerprint.
fn check_fingerprint(dir: &Path, sweep: &Sweep) -> Result<()> {
    let idp = dir.join("sweep.id");
    let id = crate::config::read_text(&idp)?;
    let fp = sweep.fingerprint()?;
    if id.trim() != fp {
        return Err(Error::invalid(
            &idp,
            "fingerprint",
            format!(
                "these rows come from another sweep ({}), not {} ({})",
                id.trim(),
                sweep.source.display(),
                fp
            ),
        ));
    }
    Ok(())
}

/// Read the rows of results.csv (`dest` 0) or thresholds.csv (`dest` 1) into `res`,
/// recording the line of each job in `first_line`.
fn read_rows(
    dir: &Path,
    sweep: &Sweep,
    (name, header, dest): (&str, &str, usize),
    first_line: &mut HashMap<usize, usize>,
    res: &mut Results,
) -> Result<()> {
    let total = sweep.cases.len() + sweep.bisections.len();
    let text = read_text(dir, name)?;
    let path = dir.join(name);
    for (line, c) in csv_rows(&path, &text, header)? {
        let bad = |msg: String| Error::Parse {
            path: path.clone(),
            line,
            col: 1,
            msg,
        };
        let j = c[0]
            .parse::<usize>()
            .map_err(|_| bad("row does not start with a job index".into()))?;
        let is_case = j < sweep.cases.len();
        if j >= total || is_case != (dest == 0) {
            return Err(bad(format!("job {j} does not belong in {name} of this sweep")));
        }
        if let Some(first) = first_line.insert(j, line) {
            return Err(bad(format!(
                "job {j} appears twice in this shard (first on line {first})"
            )));
        }
        let (prefix, width) = if dest == 0 {
            check_case_row(&c).map_err(bad)?;
            (sweep.case_prefix(&sweep.cases[j]), 7)
        } else {
            check_threshold_row(&c).map_err(bad)?;
            if let Some(t) = &sweep.file.thresholds {
                // check_threshold_row made it a finite number
                let v: f64 = c[5].parse().unwrap_or(f64::NAN);
                if v > t.max_speed {
                    return Err(bad(format!(
                        "threshold {} m/s above the sweep's max_speed {}",
                        c[5], t.max_speed
                    )));
                }
            }
            (sweep.threshold_prefix(j), 5)
        };
        let got = c[..width].join(",");
        if got != prefix {
            return Err(bad(format!(
                "`{got}` does not match job {j} of this sweep (`{prefix}`)"
            )));
        }
        let row = c.join(",");
        if dest == 0 {
            res.cases.push((j, row));
        } else {
            res.thresholds.push((j, row));
        }
    }
    Ok(())
}

/// Read timing.csv into `res`: one row per job of this shard (those in `first_line`).
fn read_timing(dir: &Path, first_line: &HashMap<usize, usize>, res: &mut Results) -> Result<()> {
    let tp = dir.join("timing.csv");
    let text = read_text(dir, "timing.csv")?;
    let mut timed = HashSet::new();
    for (line, c) in csv_rows(&tp, &text, "job,wall_s")? {
        let bad = |msg: String| Error::Parse {
            path: tp.clone(),
            line,
            col: 1,
            msg,
        };
        let j = c[0]
            .parse::<usize>()
            .ok()
            .filter(|j| first_line.contains_key(j))
            .ok_or_else(|| bad(format!("`{}` is not a job of this shard", c[0])))?;
        let w = c[1]
            .parse::<f64>()
            .ok()
            .filter(|w| w.is_finite() && *w >= 0.0)
            .ok_or_else(|| bad(format!("`{}` must be a finite number of seconds ≥ 0", c[1])))?;
        if !timed.insert(j) {
            return Err(bad(format!("job {j} appears twice")));
        }
        res.timing.push((j, w));
    }
    Ok(())
}

/// Success rate by controller and speed, and threshold spread by controller.
pub fn table(sweep: &Sweep, res: &Results) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_table(&mut o, sweep, res);
    o
}

/// The text of [`table`] into `o`.
fn write_table(o: &mut String, sweep: &Sweep, res: &Results) -> std::fmt::Result {
    let f = &sweep.file;
    let speeds = f.current_speed.values();
    write!(
        o,
        "success rate (all four claims, no contact) by controller and current speed (m/s):\n{:<28}",
        "controller"
    )?;
    for s in &speeds {
        write!(o, " {s:>6.3}")?;
    }
    o.push('\n');
    let mut rows = res.cases.clone();
    rows.sort_by_key(|r| r.0);
    for (ci, c) in f.controllers.iter().enumerate() {
        write!(o, "{:<28}", c.label())?;
        for &s in &speeds {
            let (mut n, mut ok) = (0, 0);
            for (j, line) in &rows {
                let case = &sweep.cases[*j];
                if case.controller == ci && case.speed == s {
                    n += 1;
                    ok += usize::from(line.split(',').nth(13) == Some("1"));
                }
            }
            if n == 0 {
                write!(o, " {:>6}", "-")?;
            } else {
                write!(o, " {:>5.0}%", 100.0 * ok as f64 / n as f64)?;
            }
        }
        o.push('\n');
    }
    if !res.thresholds.is_empty() {
        writeln!(
            o,
            "threshold current speed (largest with success, bisection per seed and direction):"
        )?;
        for (ci, c) in f.controllers.iter().enumerate() {
            let v: Vec<f64> = res
                .thresholds
                .iter()
                .filter(|(j, _)| sweep.bisections[*j - sweep.cases.len()].0 == ci)
                .filter_map(|(_, l)| l.split(',').nth(5).and_then(|x| x.parse().ok()))
                .collect();
            if v.is_empty() {
                continue;
            }
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            writeln!(
                o,
                "  {:<28} mean {mean:.3} m/s, sd {sd:.3}, min {lo:.3}, max {hi:.3} ({} bisections)",
                c.label(),
                v.len()
            )?;
        }
    }
    Ok(())
}
