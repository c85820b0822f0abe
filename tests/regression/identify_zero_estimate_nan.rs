//! Regression: a log whose hull never moves while its thrust is on (a constant row
//! repeated) gave l₃ and l₅ estimates of exactly 0 ± 0, and the refusal said "its
//! standard error is NaN % of its value". It now says the estimate is 0 and why.

use crate::common::platoon;
use std::fmt::Write;

#[test]
fn a_zero_estimate_is_explained_without_nan() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("still.csv");
    let mut s = String::from("t,x,y,heading,tau1,tau2\n");
    for k in 0..2000 {
        writeln!(s, "{},0.1,0.2,0.3,0.5,0.01", k as f64 * 0.005).unwrap();
    }
    std::fs::write(&f, s).unwrap();
    let out = platoon(&["identify", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("l3: its estimate is exactly 0"), "{err}");
    assert!(err.contains("l5: its estimate is exactly 0"), "{err}");
    assert!(!err.contains("NaN"), "{err}");
}
