//! The CLI's outputs: JSON keys, files under --out, byte-identical reruns, and the
//! resolved world.ron repeating the run.

mod common;
use common::platoon;

use std::path::Path;

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

#[test]
fn json_summary_has_the_documented_keys() {
    let out = platoon(&["run", "worlds/lissajous3d-breakdown.ron", "--json", "--quiet"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["path_convergence", "common_speed", "gaps_in_band", "no_overlap"] {
        assert!(v["claims"][k].is_boolean(), "claims.{k}");
    }
    for k in [
        "convergence_time_s",
        "ordering",
        "final_gaps",
        "final_omega_dot",
        "final_max_abs_phi",
        "min_virtual_gap",
        "alive",
    ] {
        assert!(v.get(k).is_some(), "{k} missing");
    }
    assert_eq!(v["alive"], serde_json::json!([1, 6, 7, 8, 9, 10]));
    assert_eq!(v["ordering"].as_array().unwrap().len(), 6);
}

#[test]
fn same_world_and_seed_give_byte_identical_files_and_world_ron_repeats_the_run() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let c = tempfile::tempdir().unwrap();
    for d in [&a, &b] {
        let o = platoon(&[
            "run",
            "worlds/lissajous3d.ron",
            "--quiet",
            "--seed",
            "7",
            "--out",
            d.path().to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in ["trajectory.csv", "summary.json", "world.ron"] {
        assert_eq!(read(a.path(), f), read(b.path(), f), "{f} differs between runs");
    }
    // the resolved world (explicit start, seed 7) repeats the run exactly
    let resolved = a.path().join("world.ron");
    let o = platoon(&[
        "run",
        resolved.to_str().unwrap(),
        "--quiet",
        "--out",
        c.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(a.path(), "trajectory.csv"), read(c.path(), "trajectory.csv"));
    // another seed is another start
    let d = tempfile::tempdir().unwrap();
    platoon(&[
        "run",
        "worlds/lissajous3d.ron",
        "--quiet",
        "--seed",
        "8",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert_ne!(read(a.path(), "trajectory.csv"), read(d.path(), "trajectory.csv"));
}

#[test]
fn trajectory_csv_has_one_row_per_sample_and_robot() {
    let d = tempfile::tempdir().unwrap();
    let o = platoon(&[
        "run",
        "worlds/si-circle.ron",
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let csv = String::from_utf8(read(d.path(), "trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,robot,alive,x,y,omega,omega_hat,phi_x,phi_y,omega_dot"
    );
    // 60 s at 20 Hz: samples 0..=1200, 3 robots
    assert_eq!(lines.count(), 1201 * 3);
    // no temporary files left behind: the three outputs and their manifest
    let mut names: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["manifest.json", "summary.json", "trajectory.csv", "world.ron"],
        "{names:?}"
    );
}
