//! `replay.html` embedded bare `inf` (invalid JavaScript) for a trajectory holding
//! ±1e308: rounding to 4 decimals multiplied by 1e4 and overflowed.

use crate::common::platoon;

fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 14695981039346656037;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(1099511628211);
    }
    format!("{h:016x}")
}

#[test]
fn extreme_positions_embed_as_json_numbers() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    assert!(
        platoon(&["run", "worlds/si-circle.ron", "--quiet", "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    let tp = out.join("trajectory.csv");
    let text = std::fs::read_to_string(&tp).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut c: Vec<String> = lines[1].split(',').map(String::from).collect();
    c[3] = "1e308".into();
    c[4] = "-1e308".into();
    lines[1] = c.join(",");
    let new = lines.join("\n") + "\n";
    std::fs::write(&tp, &new).unwrap();
    // record the edit in the manifest, as a run would have
    let mp = out.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&mp).unwrap()).unwrap();
    for e in m["files"].as_array_mut().unwrap() {
        if e["name"] == "trajectory.csv" {
            e["bytes"] = serde_json::json!(new.len());
            e["fnv1a64"] = serde_json::json!(fnv1a64(new.as_bytes()));
        }
    }
    std::fs::write(&mp, m.to_string()).unwrap();
    // replay now refuses positions beyond ±1e7 m (issue 20, finding 8), naming the
    // cell, so ±1e308 never reaches the page
    let o = platoon(&["replay", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("trajectory.csv:2:") && err.contains("1e308") && err.contains("1e7"),
        "{err}"
    );
    assert!(!out.join("replay.html").exists());
}
