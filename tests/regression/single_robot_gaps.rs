//! Regression: a single robot printed "adjacent gaps in [inf, -inf]" and null gap fields
//! without saying why. It has no gaps; the report says so and the JSON holds no infinity.

use std::process::Command;

#[test]
fn a_single_robot_has_no_gaps_and_no_infinities() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("one.ron");
    std::fs::write(
        &world,
        r#"World(
    name: "one",
    path: Circle(radius: 0.8),
    robots: Explicit([(position: [1.0, 0.0], omega: 0.1)]),
    controller: Dgvf(k: [1.0, 1.0], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7),
    time: (t_end: 10.0),
)"#,
    )
    .unwrap();
    let bin = env!("CARGO_BIN_EXE_platoon");
    let text = Command::new(bin).args(["run", "--quiet"]).arg(&world).output().unwrap();
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("no gaps: fewer than two robots alive"), "{text}");
    assert!(!text.contains("inf"), "{text}");
    let json = Command::new(bin)
        .args(["run", "--quiet", "--json"])
        .arg(&world)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert!(v["window_min_gap"].is_null() && v["window_max_gap"].is_null());
    assert_eq!(v["final_gaps"].as_array().unwrap().len(), 0);
    assert!(
        v["platoon"].as_bool().unwrap(),
        "one robot on the path at speed is a platoon of one"
    );
}
