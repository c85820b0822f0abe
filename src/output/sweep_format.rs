//! The sweep's output files (results.csv, thresholds.csv) as a format: headers and
//! row checks, shared by the sweep that writes them and the figures that read them.
//!
//! Not covered: building the rows (`sweep`) or putting the files in place
//! (`output::outdir`).

use crate::error::{Error, Result};
use std::path::Path;

/// Halvings of a bisection bracket (2⁻⁴⁰ of it is far below any tolerance that matters,
/// and well above float precision).
pub const MAX_BISECTION_STEPS: u32 = 40;

/// Header of results.csv.
pub const CASES_HEADER: &str = "case,controller,kind,speed_m_s,direction_deg,seed,perturbation,path_convergence,common_speed,gaps_in_band,no_overlap,platoon,contacts,success,convergence_time_s,final_max_abs_phi_m,final_rms_phi_m,min_hull_clearance_m,stopped,start_fingerprint";
/// Header of thresholds.csv.
pub const THRESHOLDS_HEADER: &str = "job,controller,seed,direction_deg,kind,threshold_m_s,runs";

/// Lines of a CSV file as this crate writes them: the exact header, then rows of the
/// header's width, each ending in a newline (a file cut mid-row is refused). Returns
/// (line number, fields).
pub fn csv_rows<'a>(path: &Path, text: &'a str, header: &str) -> Result<Vec<(usize, Vec<&'a str>)>> {
    let bad = |line: usize, msg: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        col: 1,
        msg,
    };
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(|l| l.trim_end_matches('\n')) != Some(header) {
        return Err(bad(1, format!("not a platoon file: the header must be `{header}`")));
    }
    let width = header.split(',').count();
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let line = k + 2;
        let Some(l) = l.strip_suffix('\n') else {
            return Err(bad(line, "the file ends mid-row (no newline): cut short?".into()));
        };
        let c: Vec<&str> = l.split(',').collect();
        if c.len() != width {
            return Err(bad(line, format!("{} fields, the header has {width}", c.len())));
        }
        rows.push((line, c));
    }
    Ok(rows)
}

/// Check the fields of a results.csv row as `sweep::run` writes them.
pub fn check_case_row(c: &[&str]) -> std::result::Result<(), String> {
    let h: Vec<&str> = CASES_HEADER.split(',').collect();
    let flag = |i: usize| match c[i] {
        "0" => Ok(false),
        "1" => Ok(true),
        v => Err(format!("`{}`: `{v}` must be 0 or 1", h[i])),
    };
    let num = |i: usize, empty: bool, nonneg: bool| -> std::result::Result<(), String> {
        if c[i].is_empty() && empty {
            return Ok(());
        }
        match c[i].parse::<f64>() {
            Ok(x) if x.is_finite() && (!nonneg || x >= 0.0) => Ok(()),
            _ => Err(format!(
                "`{}`: `{}` must be a finite number{}{}",
                h[i],
                c[i],
                if nonneg { " ≥ 0" } else { "" },
                if empty { " or empty" } else { "" }
            )),
        }
    };
    c[0].parse::<usize>()
        .map_err(|_| format!("`case`: `{}` is not a job index", c[0]))?;
    for i in [1, 2, 6] {
        if c[i].is_empty() {
            return Err(format!("`{}` is empty", h[i]));
        }
    }
    num(3, false, true)?;
    num(4, false, false)?;
    c[5].parse::<u64>()
        .map_err(|_| format!("`seed`: `{}` is not a seed", c[5]))?;
    let claims = [flag(7)?, flag(8)?, flag(9)?, flag(10)?];
    let platoon = flag(11)?;
    c[12]
        .parse::<usize>()
        .map_err(|_| format!("`contacts`: `{}` is not a count", c[12]))?;
    flag(13)?;
    num(14, true, true)?;
    num(15, true, true)?;
    num(16, true, true)?;
    num(17, true, false)?;
    flag(18)?;
    if !(c[19].len() == 16 && c[19].bytes().all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())) {
        return Err(format!(
            "`start_fingerprint`: `{}` must be 16 lowercase hex digits",
            c[19]
        ));
    }
    if platoon != claims.iter().all(|x| *x) {
        return Err("`platoon` must be 1 exactly when the four claims are".into());
    }
    // `success` follows the sweep's own definition: `merge` checks it against the sweep
    Ok(())
}

/// Check the fields of a thresholds.csv row as `sweep::run` writes them.
pub fn check_threshold_row(c: &[&str]) -> std::result::Result<(), String> {
    c[0].parse::<usize>()
        .map_err(|_| format!("`job`: `{}` is not a job index", c[0]))?;
    c[2].parse::<u64>()
        .map_err(|_| format!("`seed`: `{}` is not a seed", c[2]))?;
    if !c[3].parse::<f64>().is_ok_and(f64::is_finite) {
        return Err(format!("`direction_deg`: `{}` must be a finite number", c[3]));
    }
    if !c[5].parse::<f64>().is_ok_and(|x| x.is_finite() && x >= 0.0) {
        return Err(format!("`threshold_m_s`: `{}` must be a finite number ≥ 0", c[5]));
    }
    if !c[6]
        .parse::<u32>()
        .is_ok_and(|r| (1..=MAX_BISECTION_STEPS + 2).contains(&r))
    {
        return Err(format!(
            "`runs`: `{}` must be a count in 1..={}",
            c[6],
            MAX_BISECTION_STEPS + 2
        ));
    }
    Ok(())
}
