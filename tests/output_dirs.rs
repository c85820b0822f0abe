//! Run directories written whole: a directory holding someone else's files is refused,
//! readers check the manifest, leftovers of a killed process are cleaned. (Stale files
//! and signals: tests/regression/stale_outputs.rs, tests/regression/sigterm_temporaries.rs.)

mod common;
mod outdir_util;
use common::platoon;
use outdir_util::{entries, hidden};

use std::path::Path;
use std::time::{Duration, Instant};

fn run(world: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec!["run", world, "--quiet", "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    platoon(&a)
}

#[test]
fn a_directory_with_files_platoon_did_not_write_is_refused_and_kept() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("notes.txt"), "mine").unwrap();
    let t = Instant::now();
    let o = run("worlds/si-circle.ron", d.path(), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--out") && err.contains("notes.txt"), "{err}");
    assert!(t.elapsed() < Duration::from_secs(10));
    assert_eq!(entries(d.path()), ["notes.txt"]);
    assert_eq!(std::fs::read_to_string(d.path().join("notes.txt")).unwrap(), "mine");
}

#[test]
fn plot_and_replay_refuse_a_directory_without_a_complete_manifest() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    assert!(run("worlds/si-circle.ron", &out, &[]).status.success());
    // a trajectory cut short after the run
    let tp = out.join("trajectory.csv");
    let t = std::fs::read(&tp).unwrap();
    std::fs::write(&tp, &t[..t.len() / 2]).unwrap();
    for cmd in ["plot", "replay"] {
        let o = platoon(&[cmd, out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("trajectory.csv") && err.contains("manifest.json"),
            "{cmd}: {err}"
        );
    }
    // no manifest at all (a directory written by hand or by an interrupted older run)
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    for cmd in ["plot", "replay"] {
        let o = platoon(&[cmd, out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains("manifest.json") && err.contains("missing"), "{cmd}: {err}");
    }
}

#[test]
fn leftovers_of_a_killed_process_are_removed_by_the_next_write() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    // pid 4194304 is above Linux's pid_max, so no process has it
    let stale = d.path().join(".o.platoon-tmp-4194304-0");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("trajectory.csv"), "x").unwrap();
    assert!(run("worlds/si-circle.ron", &out, &[]).status.success());
    assert!(hidden(d.path()).is_empty(), "{:?}", hidden(d.path()));
}
