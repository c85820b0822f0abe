//! Regression: the `robot` column of a trajectory.csv was read with `as usize`, so a
//! robot −1 became vessel 0 and 1.5 became 1 without a word, and every row looked its
//! id up in a list: a file of 100,000 vessels with 10 rows each took about 10 s (quadratic). Ids are now
//! whole numbers 0 ≤ id ≤ MAX_ROBOTS, named with the line, and looked up in a set.

use crate::common::platoon;
use std::fmt::Write;

#[test]
fn a_robot_id_that_is_not_a_whole_number_in_range_is_named() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["-1", "1.5", "1e300"] {
        let f = dir.path().join("t.csv");
        std::fs::write(
            &f,
            format!("t,robot,x,y,heading,tau1,tau2\n0,1,0,0,0,0,0\n0,{bad},0,0,0,0,0\n"),
        )
        .unwrap();
        let out = platoon(&["identify", f.to_str().unwrap(), "--robot", "1"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("t.csv:3:2: column 2 (`robot`)"), "{bad}: {err}");
        assert!(
            err.contains("is not a vessel id; allowed whole numbers 0 ≤ id ≤ 100000"),
            "{bad}: {err}"
        );
    }
}

#[test]
fn many_distinct_robots_are_read_in_linear_time() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("many.csv");
    let mut s = String::from("t,robot,x,y,heading,tau1,tau2\n");
    for rep in 0..10 {
        for i in 1..=100_000 {
            writeln!(s, "{},{i},0,0,0,0,0", rep as f64 * 0.005).unwrap();
        }
    }
    std::fs::write(&f, s).unwrap();
    let started = std::time::Instant::now();
    let out = platoon(&["identify", f.to_str().unwrap(), "--robot", "5"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("10 rows: identification needs at least 20"), "{err}");
    assert!(started.elapsed().as_secs_f64() < 3.0, "took {:?}", started.elapsed());
}
