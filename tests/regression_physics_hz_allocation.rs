//! Regression: physics_hz 1e9 aborted on an allocation after 27 s, 1e12 tried to allocate 2.9 TB, 1e20 overflowed a vector's capacity; check called each valid.
//! Now refused at load by the physics rate's bound, by `check` and `run` alike.

mod common;
use common::platoon;

#[test]
fn refused_at_load_not_a_panic() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();
    for hz in "1e9 1e12 1e20".split(' ') {
        let text = std::fs::read_to_string(format!("{root}/worlds/pool-circle.ron"))
            .unwrap()
            .replacen("physics_hz: 200.0", &format!("physics_hz: {hz}"), 1)
            .replace(
                "\"../vessels/huster-0.3.ron\"",
                &format!("\"{root}/vessels/huster-0.3.ron\""),
            );
        let file = dir.path().join("w.ron");
        std::fs::write(&file, text).unwrap();
        for (cmd, code) in [("check", 1), ("run", 2)] {
            let started = std::time::Instant::now();
            let out = platoon(&[cmd, file.to_str().unwrap()]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(code), "{cmd} at {hz} Hz: {err}");
            assert!(
                err.contains("plant.Pool.physics_hz") && err.contains("1 ≤ physics_hz ≤ 2000"),
                "{err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            assert!(started.elapsed().as_secs_f64() < 2.0);
        }
    }
}
