//! The sweep's files as data: the CSV texts of a run's rows, reading a shard's rows
//! back for `merge` (every row checked as [`super::run`] would have written it), and the
//! readable table.
//!
//! Not covered here: the headers and row checks themselves
//! (`output::sweep_format`) and putting the files in place (`output::outdir`).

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
            if (c[13] == "1") != row_success(sweep, &c) {
                return Err(bad(format!(
                    "`success` {} does not follow the sweep's success definition {:?} from the row's claims and contacts",
                    c[13], sweep.success
                )));
            }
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

/// The text of [`table`] into `o`: success by cell, then the paired comparisons of
/// variants, then the threshold speeds (the last two only when the sweep has them).
fn write_table(o: &mut String, sweep: &Sweep, res: &Results) -> std::fmt::Result {
    // the variant column fits the longest name, at least 8 characters
    let width = sweep
        .variants
        .iter()
        .map(|v| v.name().chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    write_success(o, sweep, res, width)?;
    write_comparisons(o, sweep, res)?;
    write_thresholds(o, sweep, res, width)
}

/// One line per cell (variant × current speed): the success rate with its Wilson
/// interval and the rate of each claim, in one block per current kind.
fn write_success(o: &mut String, sweep: &Sweep, res: &Results, width: usize) -> std::fmt::Result {
    use super::report;
    use super::stats::{wilson, Z95};
    let f = &sweep.file;
    let crit: Vec<String> = sweep.success.iter().map(|c| format!("{c:?}")).collect();
    writeln!(
        o,
        "success ({}) by variant and current speed (m/s), with Wilson 95 % intervals; per-claim rates:",
        crit.join(" + ")
    )?;
    let v = report::verdicts(sweep, res);
    let multi_kind = f.current_kind.len() > 1;
    let mut last_kind = usize::MAX;
    let mut cells = report::cells(sweep);
    // one block per kind, the variants one after another within it (stable: speeds in order)
    cells.sort_by_key(|c| (c.kind, c.variant));
    for cell in cells {
        if cell.kind != last_kind {
            if multi_kind {
                writeln!(o, "kind {}", super::jobs::kind_label(&f.current_kind[cell.kind]))?;
            }
            writeln!(
                o,
                "{:<width$} {:>6} {:>5} {:>5} {:>15}  {:>6} {:>6} {:>6} {:>6} {:>8}",
                "variant", "speed", "n", "ok", "success [95 %]", "claim1", "claim2", "claim3", "claim4", "no-cont."
            )?;
            last_kind = cell.kind;
        }
        let (n, ok, cl, nc) = report::counts(&cell, &v);
        if n == 0 {
            continue;
        }
        let (lo, hi) = wilson(ok, n, Z95);
        let pc = |k: usize| 100.0 * k as f64 / n as f64;
        writeln!(
            o,
            "{:<width$} {:>6.3} {n:>5} {ok:>5} {:>4.0}% [{:>3.0},{:>4.0}]  {:>5.0}% {:>5.0}% {:>5.0}% {:>5.0}% {:>7.0}%",
            sweep.variants[cell.variant].name(),
            cell.speed,
            pc(ok),
            100.0 * lo,
            100.0 * hi,
            pc(cl[0]),
            pc(cl[1]),
            pc(cl[2]),
            pc(cl[3]),
            pc(nc)
        )?;
    }
    Ok(())
}

/// The paired comparisons of variants on the same cases, with Holm's correction
/// marked, so a difference is read against its chance of being noise.
fn write_comparisons(o: &mut String, sweep: &Sweep, res: &Results) -> std::fmt::Result {
    let f = &sweep.file;
    let multi_kind = f.current_kind.len() > 1;
    let cmp = super::report::comparisons(sweep, res);
    if !cmp.is_empty() {
        writeln!(
            o,
            "paired comparisons on the same cases: success difference a − b (Bonett–Price 95 % interval), discordant cases, exact McNemar p; * p < 0.05, ** also after Holm over the {} comparisons:",
            cmp.len()
        )?;
        for c in &cmp {
            let mark = if c.p_holm < 0.05 {
                " **"
            } else if c.p < 0.05 {
                " *"
            } else {
                ""
            };
            writeln!(
                o,
                "  {} − {}{} at {:.3} m/s: {:+.0} points [{:+.0}, {:+.0}], a only {}, b only {}, p = {}{mark}",
                sweep.variants[c.a].name(),
                sweep.variants[c.b].name(),
                if multi_kind {
                    format!(" ({})", super::jobs::kind_label(&f.current_kind[c.kind]))
                } else {
                    String::new()
                },
                c.speed,
                100.0 * c.diff.0,
                100.0 * c.diff.1,
                100.0 * c.diff.2,
                c.table.a_only,
                c.table.b_only,
                if c.p >= 0.001 {
                    format!("{:.3}", c.p)
                } else {
                    format!("{:.0e}", c.p)
                }
            )?;
        }
    }
    Ok(())
}

/// The threshold current speed of each variant from its bisections: mean and median
/// with bootstrap intervals, spread and range.
fn write_thresholds(o: &mut String, sweep: &Sweep, res: &Results, width: usize) -> std::fmt::Result {
    use super::report;
    if !res.thresholds.is_empty() {
        writeln!(
            o,
            "threshold current speed (largest with success, bisection per seed and direction), bootstrap 95 % intervals ({} resamples):",
            super::stats::BOOTSTRAP_RESAMPLES
        )?;
        for (vi, n, m, md) in report::threshold_stats(sweep, res) {
            let t = report::thresholds_of(sweep, res, vi);
            let sd = (t.iter().map(|x| (x - m.0).powi(2)).sum::<f64>() / t.len() as f64).sqrt();
            let lo = t.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            writeln!(
                o,
                "  {:<width$} mean {:.3} [{:.3}, {:.3}] m/s, median {:.3} [{:.3}, {:.3}], sd {sd:.3}, min {lo:.3}, max {hi:.3} ({n} bisections)",
                sweep.variants[vi].name(),
                m.0,
                m.1,
                m.2,
                md.0,
                md.1,
                md.2
            )?;
        }
    }
    Ok(())
}

/// Whether a results.csv row meets the sweep's success criteria (a case that could not
/// finish, with no final |φ|, never does).
pub(super) fn row_success(sweep: &Sweep, c: &[&str]) -> bool {
    !c[15].is_empty()
        && sweep.success.iter().all(|k| match k {
            super::Criterion::NoContact => c[12] == "0",
            _ => c[k.column()] == "1",
        })
}
