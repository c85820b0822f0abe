//! Regression: a log with a hole in its time column (rows up to t = 30 s, then rows from
//! t = 10¹² s) made `platoon identify` allocate one filter centre per tenth of a kernel
//! across the hole: 80 TB, an allocation failure with a backtrace (a 10⁷ s hole ran for
//! minutes at 8 GB). A gap wider than the equation kernel is now refused, naming the line.

use crate::common::platoon;
use std::fmt::Write;

/// A plain log of `rows` rows at 200 Hz whose times after 30 s are shifted by `gap`.
fn log(gap: f64) -> String {
    let mut s = String::from("t,x,y,heading,tau1,tau2\n");
    for k in 0..12_000 {
        let t = k as f64 * 0.005;
        let tt = if t > 30.0 { t + gap } else { t };
        let (x, y, h) = ((0.3 * t).cos(), (0.5 * t).sin(), (0.1 * t).sin() * 3.0);
        writeln!(s, "{tt},{x},{y},{h},{},{}", 1.0 + t.sin(), 0.1 * (1.3 * t).sin()).unwrap();
    }
    s
}

#[test]
fn a_hole_in_time_is_refused_at_its_line_not_allocated() {
    let dir = tempfile::tempdir().unwrap();
    for gap in [1e12, 1e7, 2.0] {
        let f = dir.path().join("gap.csv");
        std::fs::write(&f, log(gap)).unwrap();
        let started = std::time::Instant::now();
        let out = platoon(&["identify", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "gap {gap}: {err}");
        // the first row after 30 s is record 6002, line 6003 of the file
        assert!(err.contains("gap.csv:6003:1:"), "gap {gap}: {err}");
        assert!(
            err.contains("a gap between rows must be at most the equation kernel's width 1 s"),
            "{err}"
        );
        assert!(!err.contains("panicked") && !err.contains("memory allocation"), "{err}");
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "gap {gap}: {:?}",
            started.elapsed()
        );
    }
}

#[test]
fn a_gap_within_the_kernel_is_not_refused_as_a_gap() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("gap.csv");
    std::fs::write(&f, log(0.5)).unwrap();
    let out = platoon(&["identify", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("a gap between rows"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
