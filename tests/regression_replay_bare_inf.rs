//! `replay.html` embedded bare `inf` (invalid JavaScript) for a trajectory holding
//! ±1e308: rounding to 4 decimals multiplied by 1e4 and overflowed.

mod common;
use common::platoon;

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
    let o = platoon(&["replay", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    let a = html.find("const D=").unwrap() + 8;
    let b = a + html[a..].find(";\nconst K=").unwrap();
    let v: serde_json::Value = serde_json::from_str(&html[a..b]).expect("valid JSON");
    assert_eq!(v["x"][0].as_f64(), Some(1e308));
    assert_eq!(v["y"][0].as_f64(), Some(-1e308));
}
