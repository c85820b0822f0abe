//! The sweep's summaries with their uncertainty, from the rows of results.csv and
//! thresholds.csv: rates.csv (success and every claim per variant, kind and speed, with
//! Wilson 95 % intervals), compare.csv (every pair of variants on the same cases: the
//! 2×2 table, the difference with the Bonett–Price interval, the exact McNemar p and its Holm
//! adjustment), threshold_stats.csv (bootstrap intervals of the mean and median
//! threshold) and the sample-size plan. Every number is a function of the rows, so the
//! files are the same however the jobs were sharded.
//!
//! Not covered: the statistics themselves ([`super::stats`]) and the readable table
//! (`files`), which prints these.

use super::stats::{self, Paired, Z95};
use super::{Results, Sweep};
use crate::output::report::float_text;
use std::fmt::Write as _;

/// What one case's row says: (success, the four claims, no contact).
#[derive(Clone, Copy, Debug)]
pub(super) struct Verdict {
    pub(super) success: bool,
    pub(super) claims: [bool; 4],
    pub(super) no_contact: bool,
}

/// The verdict of each case present in `res`, by case index.
pub(super) fn verdicts(sweep: &Sweep, res: &Results) -> Vec<Option<Verdict>> {
    let mut v = vec![None; sweep.cases.len()];
    for (j, row) in &res.cases {
        let c: Vec<&str> = row.split(',').collect();
        if *j < v.len() && c.len() > 13 {
            v[*j] = Some(Verdict {
                success: c[13] == "1",
                claims: [c[7] == "1", c[8] == "1", c[9] == "1", c[10] == "1"],
                no_contact: c[12] == "0",
            });
        }
    }
    v
}

/// One cell of the grid: (variant, kind, speed index) and its cases.
pub(super) struct Cell {
    pub(super) variant: usize,
    pub(super) kind: usize,
    pub(super) speed: f64,
    pub(super) cases: Vec<usize>,
}

/// The cells in job order (variant, kind, speed), each with its case indices.
pub(super) fn cells(sweep: &Sweep) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::new();
    for c in &sweep.cases {
        match out.last_mut() {
            Some(l) if l.variant == c.variant && l.kind == c.kind && l.speed == c.speed => l.cases.push(c.index),
            _ => out.push(Cell {
                variant: c.variant,
                kind: c.kind,
                speed: c.speed,
                cases: vec![c.index],
            }),
        }
    }
    out
}

/// Counts of a cell: (n, successes, per claim, no contact).
pub(super) fn counts(cell: &Cell, v: &[Option<Verdict>]) -> (usize, usize, [usize; 4], usize) {
    let (mut n, mut ok, mut cl, mut nc) = (0, 0, [0usize; 4], 0);
    for &j in &cell.cases {
        if let Some(x) = v[j] {
            n += 1;
            ok += usize::from(x.success);
            for k in 0..4 {
                cl[k] += usize::from(x.claims[k]);
            }
            nc += usize::from(x.no_contact);
        }
    }
    (n, ok, cl, nc)
}

fn rate(k: usize, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        k as f64 / n as f64
    }
}

/// rate, ci_low, ci_high as CSV fields (6 decimals).
fn with_interval(k: usize, n: usize) -> String {
    let (lo, hi) = stats::wilson(k, n, Z95);
    format!("{:.6},{:.6},{:.6}", rate(k, n), lo, hi)
}

/// The text of rates.csv.
pub fn rates_csv(sweep: &Sweep, res: &Results) -> String {
    let v = verdicts(sweep, res);
    let mut o = sweep.variant_columns().join(",");
    o.push_str(",kind,speed_m_s,n,successes,rate,ci_low,ci_high");
    for c in ["claim1", "claim2", "claim3", "claim4", "no_contact"] {
        let _ = write!(o, ",{c}_rate,{c}_ci_low,{c}_ci_high");
    }
    o.push('\n');
    for cell in cells(sweep) {
        let (n, ok, cl, nc) = counts(&cell, &v);
        if n == 0 {
            continue;
        }
        let _ = write!(
            o,
            "{},{},{},{n},{ok},{}",
            sweep.variants[cell.variant].columns.join(","),
            super::jobs::kind_label(&sweep.file.current_kind[cell.kind]),
            float_text(cell.speed),
            with_interval(ok, n)
        );
        for k in cl.iter().chain(std::iter::once(&nc)) {
            let _ = write!(o, ",{}", with_interval(*k, n));
        }
        o.push('\n');
    }
    o
}

/// One row of compare.csv.
pub(super) struct Comparison {
    pub(super) a: usize,
    pub(super) b: usize,
    pub(super) kind: usize,
    pub(super) speed: f64,
    pub(super) table: Paired,
    pub(super) diff: (f64, f64, f64),
    pub(super) p: f64,
    pub(super) p_holm: f64,
}

/// Every pair of variants (a < b) per kind and speed, on the cases both ran; Holm's
/// adjustment over all of them.
pub(super) fn comparisons(sweep: &Sweep, res: &Results) -> Vec<Comparison> {
    let v = verdicts(sweep, res);
    let nv = sweep.variants.len();
    let per = sweep.cases.len() / nv.max(1);
    let cells = cells(sweep);
    let mut out = Vec::new();
    for a in 0..nv {
        for b in a + 1..nv {
            for cell in cells.iter().filter(|c| c.variant == a) {
                let mut t = Paired::default();
                for &j in &cell.cases {
                    // the same case of variant b: the grid repeats per variant
                    let k = j + (b - a) * per;
                    if let (Some(x), Some(y)) = (v[j], v.get(k).copied().flatten()) {
                        match (x.success, y.success) {
                            (true, true) => t.both += 1,
                            (true, false) => t.a_only += 1,
                            (false, true) => t.b_only += 1,
                            (false, false) => t.neither += 1,
                        }
                    }
                }
                if t.n() == 0 {
                    continue;
                }
                out.push(Comparison {
                    a,
                    b,
                    kind: cell.kind,
                    speed: cell.speed,
                    diff: stats::paired_difference(&t),
                    p: stats::mcnemar_exact(t.a_only, t.b_only),
                    p_holm: 1.0,
                    table: t,
                });
            }
        }
    }
    let adj = stats::holm(&out.iter().map(|c| c.p).collect::<Vec<_>>());
    for (c, h) in out.iter_mut().zip(adj) {
        c.p_holm = h;
    }
    out
}

/// The text of compare.csv.
pub fn compare_csv(sweep: &Sweep, res: &Results) -> String {
    let mut o = String::new();
    for s in ["a", "b"] {
        for c in sweep.variant_columns() {
            let _ = write!(o, "{c}_{s},");
        }
    }
    o.push_str("kind,speed_m_s,n_pairs,both,a_only,b_only,neither,rate_a,rate_b,difference,diff_ci_low,diff_ci_high,mcnemar_p,holm_p\n");
    for c in comparisons(sweep, res) {
        let t = c.table;
        let n = t.n();
        let _ = writeln!(
            o,
            "{},{},{},{},{n},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{},{}",
            sweep.variants[c.a].columns.join(","),
            sweep.variants[c.b].columns.join(","),
            super::jobs::kind_label(&sweep.file.current_kind[c.kind]),
            float_text(c.speed),
            t.both,
            t.a_only,
            t.b_only,
            t.neither,
            rate(t.both + t.a_only, n),
            rate(t.both + t.b_only, n),
            c.diff.0,
            c.diff.1,
            c.diff.2,
            float_text(c.p),
            float_text(c.p_holm)
        );
    }
    o
}

/// Seed of variant `v`'s threshold bootstrap: fixed, so the intervals are a function of
/// the thresholds alone.
pub const BOOTSTRAP_SEED: u64 = 0x7468_7265_7368_0000;

/// Per variant: its thresholds and their bootstrap intervals (mean, median).
pub(super) type ThresholdStats = (usize, usize, (f64, f64, f64), (f64, f64, f64));

/// Per variant with thresholds: (variant, n, mean interval, median interval).
pub(super) fn threshold_stats(sweep: &Sweep, res: &Results) -> Vec<ThresholdStats> {
    let mut out = Vec::new();
    for v in 0..sweep.variants.len() {
        let t = thresholds_of(sweep, res, v);
        if t.is_empty() {
            continue;
        }
        let (m, md) = stats::bootstrap(&t, BOOTSTRAP_SEED ^ v as u64);
        out.push((v, t.len(), m, md));
    }
    out
}

/// The thresholds of variant `v` in job order.
pub(super) fn thresholds_of(sweep: &Sweep, res: &Results, v: usize) -> Vec<f64> {
    let mut rows = res.thresholds.clone();
    rows.sort_by_key(|r| r.0);
    rows.iter()
        .filter(|(j, _)| {
            j.checked_sub(sweep.cases.len())
                .and_then(|k| sweep.bisections.get(k))
                .is_some_and(|b| b.0 == v)
        })
        .filter_map(|(_, l)| l.split(',').nth(5).and_then(|x| x.parse().ok()))
        .collect()
}

/// The text of threshold_stats.csv (header only without thresholds).
pub fn threshold_stats_csv(sweep: &Sweep, res: &Results) -> String {
    let mut o = sweep.variant_columns().join(",");
    o.push_str(",kind,n,mean_m_s,mean_ci_low,mean_ci_high,median_m_s,median_ci_low,median_ci_high\n");
    for (v, n, m, md) in threshold_stats(sweep, res) {
        let _ = writeln!(
            o,
            "{},{},{n},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            sweep.variants[v].columns.join(","),
            super::jobs::kind_label(&sweep.file.current_kind[0]),
            m.0,
            m.1,
            m.2,
            md.0,
            md.1,
            md.2
        );
    }
    o
}

/// The sample-size plan: cases per cell and the Wilson 95 % half-width they give.
pub fn plan(sweep: &Sweep) -> String {
    let f = &sweep.file;
    let cells = cells(sweep);
    let per_cell = cells.first().map_or(0, |c| c.cases.len());
    let mut o = String::new();
    let _ = writeln!(
        o,
        "sweep {}: {} variants × {} kinds × {} speeds = {} cells of {per_cell} cases (directions {} × seeds {} × perturbations {})",
        f.name,
        sweep.variants.len(),
        f.current_kind.len(),
        f.current_speed.values().len(),
        cells.len(),
        f.current_direction_deg.values().len(),
        per_cell / (f.current_direction_deg.values().len() * f.perturbations.len()).max(1),
        f.perturbations.len()
    );
    let _ = writeln!(
        o,
        "jobs: {} cases + {} bisections ({} per variant)",
        sweep.cases.len(),
        sweep.bisections.len(),
        sweep.bisections.len() / sweep.variants.len().max(1)
    );
    let _ = writeln!(
        o,
        "Wilson 95 % half-width per cell: ±{:.1} points at a 50 % rate, ±{:.1} at 80 % or 20 %, ±{:.1} at 95 % or 5 %",
        100.0 * stats::wilson_half_width(0.5, per_cell),
        100.0 * stats::wilson_half_width(0.8, per_cell),
        100.0 * stats::wilson_half_width(0.95, per_cell)
    );
    // the smallest discordant count that reaches p < 0.05 when all pairs are discordant
    // one way: 2 · 2⁻ᵐ < 0.05 ⇔ m ≥ 6
    let _ = writeln!(
        o,
        "paired comparisons: an exact McNemar p < 0.05 needs at least 6 discordant cases, all one way ({per_cell} pairs per cell)"
    );
    o
}
