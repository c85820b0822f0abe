//! Re-running into a used `--out` left the previous run's `contacts.csv` and
//! `clearance.png` beside the new files; now the directory is replaced whole.

use crate::common::platoon;
use crate::outdir_util::{complete, entries, hidden, listed};

use std::path::Path;

fn run(world: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec!["run", world, "--quiet", "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    platoon(&a)
}

#[test]
fn a_rerun_into_a_used_out_leaves_no_file_of_the_previous_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = run("worlds/pool-breakdown.ron", &out, &["--plot"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let first = entries(&out);
    for f in [
        "contacts.csv",
        "clearance.png",
        "clearance.svg",
        "top.png",
        "manifest.json",
    ] {
        assert!(first.contains(&f.to_string()), "{f} in {first:?}");
    }
    let o = platoon(&["replay", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("replay.html").exists());
    // a kinematic world has no contacts and, without --plot, no figures
    let o = run("worlds/si-circle.ron", &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        entries(&out),
        ["manifest.json", "summary.json", "trajectory.csv", "world.ron"],
        "stale files of the pool run remain"
    );
    assert_eq!(listed(&out), ["summary.json", "trajectory.csv", "world.ron"]);
    assert!(complete(&out));
    assert!(hidden(d.path()).is_empty(), "{:?}", hidden(d.path()));
    // `plot` twice: the second replaces the first's figures, and keeps the run's files
    for _ in 0..2 {
        let o = platoon(&["plot", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let names = entries(&out);
    assert!(names.contains(&"top.svg".to_string()) && !names.contains(&"clearance.svg".to_string()));
    assert!(complete(&out));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("si-circle") || summary.contains("\"claims\""));
}
