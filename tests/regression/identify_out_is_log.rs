//! Regression: `platoon identify LOG --out LOG` overwrote the log with the identified
//! vessel (exit 0), and a `--vessel` that is not a vessel file was silently ignored
//! without `--out`. Both are refused now, and the log is left as it was.

use crate::common::platoon;

fn trial_log(dir: &std::path::Path) -> std::path::PathBuf {
    let out = dir.join("ex");
    let run = platoon(&[
        "trial",
        "vessels/huster-0.3.ron",
        "--maneuver",
        "excitation",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // away from its trial.json, as a lab's log would be
    let log = dir.join("lab.csv");
    std::fs::copy(out.join("trial.csv"), &log).unwrap();
    log
}

#[test]
fn out_naming_the_log_is_refused_and_the_log_kept() {
    let dir = tempfile::tempdir().unwrap();
    let log = trial_log(dir.path());
    let before = std::fs::read(&log).unwrap();
    let l = log.to_str().unwrap();
    let out = platoon(&["identify", l, "--vessel", "vessels/huster-0.3.ron", "--out", l]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--out: is the log being identified"), "{err}");
    assert_eq!(std::fs::read(&log).unwrap(), before, "the log was overwritten");
}

#[test]
fn a_bad_vessel_is_refused_without_out() {
    let dir = tempfile::tempdir().unwrap();
    let log = trial_log(dir.path());
    let l = log.to_str().unwrap();
    let out = platoon(&["identify", l, "--vessel", l]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("lab.csv:1:"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
