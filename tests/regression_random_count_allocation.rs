//! Regression: `Random(count: 10000000, …)` aborted with "memory allocation of
//! 240000000 bytes failed" after `check` had accepted the world in 15 s. Now the count
//! is bounded (≤ 100,000) and refused at load, by `check` and `run` alike, at once.

mod common;
use common::platoon;

#[test]
fn refused_at_load_not_an_abort() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!("{root}/worlds/bench-circle-1000.ron"))
        .unwrap()
        .replacen("count: 1000,", "count: 10000000,", 1);
    let file = dir.path().join("w.ron");
    std::fs::write(&file, text).unwrap();
    for (cmd, code) in [("check", 1), ("run", 2)] {
        let started = std::time::Instant::now();
        let out = platoon(&[cmd, file.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{cmd}: {err}");
        assert!(
            err.contains("robots.Random.count") && err.contains("1 ≤ count ≤ 100000"),
            "{err}"
        );
        assert!(started.elapsed().as_secs_f64() < 2.0);
    }
}
