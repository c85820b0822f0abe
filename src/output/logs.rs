//! Outputs of a recorded experiment: its summary (a run's, with `source`), its
//! directory (the files and figures of a run directory, manifest kind `run`, so `plot`,
//! `replay` and `export` read it), and the text and CSV of `compare`.
//!
//! Not covered: reading logs and judging them (`log`).

use crate::error::{Error, Result};
use crate::log::{Assessed, Comparison};
use crate::output::report::Summary;
use crate::World;
use std::fmt::Write as _;
use std::path::Path;

/// The summary of an assessed log: the metrics by `analysis::evaluate` on its
/// trajectory, the safety report of its poses, and `source`; `t_end` is the log's end.
pub fn assess_summary(world: &World, a: &Assessed) -> Summary {
    let metrics = crate::analysis::evaluate(
        &a.run.trajectory,
        &world.metrics,
        world.safety_radius,
        world.sensing_radius,
    );
    let mut s = crate::output::report::summary(world, &a.run, metrics);
    s.t_end = s.metrics.t_final;
    s.source = Some(a.source.clone());
    s
}

/// Write an assessed log's directory (trajectory.csv of the logged states, world.ron,
/// contacts.csv, summary.json; with `plot` the run figures); returns the figure count.
pub fn write_assess(dir: &Path, world: &World, a: &Assessed, s: &Summary, plot: bool) -> Result<usize> {
    if plot && !a.source.omega_logged {
        return Err(Error::invalid(
            dir,
            "--plot",
            "the figures of a run draw ω, and the log has none: assess without --plot (the report and summary.json judge what the log has)",
        ));
    }
    let mut st = crate::output::outdir::Staging::new(dir, "run")?;
    crate::output::report::stage_outputs(&mut st, world, &a.run.trajectory, s)?;
    #[cfg(feature = "plot")]
    let figures = if plot {
        let d = crate::output::rundir::RunData::load_unverified(st.dir())?;
        crate::output::plot::render_run(&d, &mut st)?.len()
    } else {
        0
    };
    #[cfg(not(feature = "plot"))]
    let figures = 0;
    st.commit()?;
    Ok(figures)
}

/// The comparison's report: per vessel RMS and largest difference, then the claims
/// of the log and of the run side by side.
pub fn compare_text(c: &Comparison, log: &Summary, run: &serde_json::Value) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_comparison(&mut o, c, log, run);
    o
}

fn write_comparison(o: &mut String, c: &Comparison, log: &Summary, run: &serde_json::Value) -> std::fmt::Result {
    writeln!(
        o,
        "position difference log − run over [{:.3}, {:.3}] s (from --after {} s; log times from its first pose):",
        c.span_s[0], c.span_s[1], c.after_s
    )?;
    for v in &c.vessels {
        writeln!(
            o,
            "  vessel {} ({}): RMS {:.6} m, max {:.6} m at t = {:.3} s ({} instants)",
            v.robot, v.name, v.rms_m, v.max_m, v.max_t_s, v.samples
        )?;
    }
    let lj: serde_json::Value = serde_json::from_str(&crate::output::report::to_json(log)).unwrap_or_default();
    writeln!(o, "{:<22}{:>14}{:>14}", "", "log", "run")?;
    let show = |v: &serde_json::Value| match v {
        serde_json::Value::Null => "not judged".to_string(),
        serde_json::Value::Bool(b) => if *b { "yes" } else { "no" }.to_string(),
        serde_json::Value::Array(a) => a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","),
        serde_json::Value::Number(x) if !x.is_u64() => format!("{:.6}", x.as_f64().unwrap_or(f64::NAN)),
        x => x.to_string(),
    };
    for k in ["path_convergence", "common_speed", "gaps_in_band", "no_overlap"] {
        writeln!(
            o,
            "{k:<22}{:>14}{:>14}",
            show(&lj["claims"][k]),
            show(&run["claims"][k])
        )?;
    }
    for k in ["platoon", "convergence_time_s", "ordering"] {
        writeln!(o, "{k:<22}{:>14}{:>14}", show(&lj[k]), show(&run[k]))?;
    }
    let sf = |v: &serde_json::Value, k: &str| show(&v["safety"][k]);
    for k in ["min_hull_clearance_m", "hull_contacts", "wall_contacts", "near_misses"] {
        writeln!(o, "{k:<22}{:>14}{:>14}", sf(&lj, k), sf(run, k))?;
    }
    Ok(())
}

/// `t,robot,distance_m`: the difference at every compared instant.
pub fn compare_csv(c: &Comparison) -> String {
    let mut o = String::from("t,robot,distance_m\n");
    for &(t, r, d) in &c.series {
        let _ = writeln!(
            o,
            "{},{r},{}",
            crate::output::report::float_text(t),
            crate::output::report::float_text(d)
        );
    }
    o
}

/// Write `compare --out DIR`: compare.csv, compare.json (`json`, what `--json` prints)
/// and, with the `plot` feature, the figures `overlay` and `difference`; returns the
/// figure files.
pub fn write_compare(
    dir: &Path,
    d: &crate::output::rundir::RunData,
    rec: &crate::log::Recording,
    c: &Comparison,
    json: &str,
) -> Result<usize> {
    let mut st = crate::output::outdir::Staging::new(dir, "compare")?;
    st.write("compare.csv", "compare", compare_csv(c).as_bytes())?;
    st.write("compare.json", "compare", json.as_bytes())?;
    #[cfg(feature = "plot")]
    let figures = crate::output::plot::render_compare(d, rec, c, &mut st)?.len();
    #[cfg(not(feature = "plot"))]
    let figures = {
        let _ = (d, rec);
        0
    };
    st.commit()?;
    Ok(figures)
}
