//! `plot` and `replay` read run and sweep directories back: non-finite numbers in
//! trajectory.csv are refused with file and line, a results.csv cut mid-row is refused,
//! and the data embedded in replay.html is always valid JSON (parsed here with serde_json).

mod common;
mod outdir_util;
use common::platoon;
use outdir_util::{edit_line, reseal, set_field};

use std::path::Path;
use std::time::{Duration, Instant};

fn run_into(world: &str, out: &Path) {
    let o = platoon(&["run", world, "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The JSON object replay.html embeds (`const D=…;`), parsed.
fn embedded(dir: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(dir.join("replay.html")).unwrap();
    let a = html.find("const D=").expect("const D=") + "const D=".len();
    let b = a + html[a..].find(";\nconst K=").expect("end of the data");
    serde_json::from_str(&html[a..b]).unwrap_or_else(|e| panic!("embedded data is not JSON: {e}"))
}

#[test]
fn plot_and_replay_refuse_nan_and_inf_in_trajectory_csv_with_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    // header: t,robot,alive,x,y,omega,omega_hat,phi_x,phi_y,omega_dot
    for (line, col, bad) in [(5, 3, "NaN"), (9, 5, "inf"), (2, 0, "-inf"), (7, 9, "nan")] {
        let out = d.path().join(format!("o{line}"));
        run_into("worlds/si-circle.ron", &out);
        edit_line(&out.join("trajectory.csv"), line, |l| set_field(l, col, bad));
        reseal(&out);
        for cmd in ["plot", "replay"] {
            let t = Instant::now();
            let o = platoon(&[cmd, out.to_str().unwrap()]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd} {bad}: {err}");
            assert!(
                err.contains(&format!("trajectory.csv:{line}:")) && err.contains("not a finite number"),
                "{cmd} {bad}: {err}"
            );
            assert!(!err.contains("panicked"));
            println!(
                "{cmd} refuses {bad} on line {line} in {:.3} s",
                t.elapsed().as_secs_f64()
            );
            assert!(t.elapsed() < Duration::from_secs(2), "{cmd}: {:?}", t.elapsed());
        }
        assert!(!out.join("replay.html").exists() && !out.join("top.svg").exists());
    }
}

#[test]
fn replay_embeds_valid_json_for_extreme_finite_values() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    run_into("worlds/si-circle.ron", &out);
    // the largest positions replay draws (±1e7 m) and a subnormal embed as JSON numbers
    edit_line(&out.join("trajectory.csv"), 2, |l| set_field(l, 3, "9999999.5"));
    edit_line(&out.join("trajectory.csv"), 3, |l| set_field(l, 4, "-9999999.5"));
    edit_line(&out.join("trajectory.csv"), 4, |l| set_field(l, 5, "5e-324"));
    reseal(&out);
    let o = platoon(&["replay", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    for bad in ["inf", "NaN"] {
        assert!(
            !html.contains(&format!(",{bad}")) && !html.contains(&format!("[{bad}")),
            "bare {bad}"
        );
    }
    let v = embedded(&out);
    let x = v["x"].as_array().unwrap();
    let y = v["y"].as_array().unwrap();
    assert!((x[0].as_f64().unwrap() - 9999999.5).abs() < 1e-3);
    assert!((y[1].as_f64().unwrap() + 9999999.5).abs() < 1e-3);
    // beyond them, refused with the cell (issue 20, finding 8)
    edit_line(&out.join("trajectory.csv"), 2, |l| set_field(l, 3, "1e308"));
    reseal(&out);
    let o = platoon(&["replay", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("trajectory.csv:2:") && err.contains("1e308"), "{err}");
}

#[test]
fn replay_data_of_shipped_worlds_parses_as_json() {
    let d = tempfile::tempdir().unwrap();
    for w in ["worlds/pool-breakdown.ron", "worlds/lissajous3d.ron"] {
        let out = d.path().join(Path::new(w).file_stem().unwrap());
        run_into(w, &out);
        assert!(platoon(&["replay", out.to_str().unwrap()]).status.success());
        let v = embedded(&out);
        let n = v["n"].as_u64().unwrap() as usize;
        assert_eq!(v["t"].as_array().unwrap().len() * n, v["x"].as_array().unwrap().len());
        assert!(v["r"].as_f64().unwrap() < v["R"].as_f64().unwrap());
    }
}

/// The columns a tank run adds after `omega_dot` (docs/outputs.md).
const TANK: [&str; 11] = [
    "roll",
    "pitch",
    "yaw",
    "surge",
    "sway",
    "heave",
    "roll_rate",
    "pitch_rate",
    "yaw_rate",
    "thrust_total",
    "saturated",
];

#[test]
fn tank_runs_record_attitude_and_body_velocity_and_readers_check_them() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("tank");
    run_into("worlds/tank-breakdown.ron", &out);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[..12].join(","),
        "t,robot,alive,x,y,z,omega,omega_hat,phi_x,phi_y,phi_z,omega_dot"
    );
    assert_eq!(&header[12..], TANK);
    let mut saturated = 0;
    for l in csv.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!(c.len(), header.len());
        for (k, v) in c.iter().enumerate() {
            if matches!(header[k], "robot" | "alive" | "saturated") {
                assert!(v.parse::<u64>().is_ok(), "{}: {v}", header[k]);
            } else {
                let x: f64 = v.parse().unwrap();
                assert!(
                    x.is_finite() && (v.contains('.') || v.contains('e')),
                    "{}: {v}",
                    header[k]
                );
            }
        }
        let f = |k: usize| c[k].parse::<f64>().unwrap();
        // roll and yaw in [−π, π], pitch in [−π/2, π/2]
        let pi = std::f64::consts::PI;
        assert!(f(12).abs() <= pi && f(13).abs() <= pi / 2.0 + 1e-15 && f(14).abs() <= pi);
        assert!(f(21) >= 0.0);
        saturated += usize::from(c[22] == "1");
        assert!(c[22] == "0" || c[22] == "1");
    }
    println!("tank-breakdown: {saturated} rows with a clipped allocation");
    // plot and replay refuse a damaged tank field with its line
    for (line, col, bad, msg) in [
        (7, 12, "nan", "column `roll`: `nan` is not a finite number"),
        (9, 19, "fast", "column `pitch_rate`: `fast` is not a number"),
        (4, 22, "2", "column `saturated`: `2` must be 0 or 1"),
    ] {
        let o2 = d.path().join(format!("bad{line}"));
        run_into("worlds/tank-breakdown.ron", &o2);
        edit_line(&o2.join("trajectory.csv"), line, |l| set_field(l, col, bad));
        reseal(&o2);
        for cmd in ["plot", "replay"] {
            let o = platoon(&[cmd, o2.to_str().unwrap()]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
            assert!(
                err.contains(&format!("trajectory.csv:{line}:")) && err.contains(msg),
                "{cmd}: {err}"
            );
        }
    }
    // some tank columns without the others: a damaged file, named
    edit_line(&out.join("trajectory.csv"), 1, |l| l.replace(",pitch,", ",pitch_deg,"));
    reseal(&out);
    let o = platoon(&["replay", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("trajectory.csv:1:") && err.contains("no column `pitch`"),
        "{err}"
    );
}

#[test]
fn plot_refuses_a_results_csv_cut_mid_row_and_malformed_rows() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("s");
    let o = platoon(&[
        "sweep",
        "worlds/sweep-si-disturbance.ron",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rp = out.join("results.csv");
    let good = std::fs::read_to_string(&rp).unwrap();
    let rows = good.lines().count();
    // cut in the middle of the last row
    let cut = &good[..good.len() - 9];
    let mut cases: Vec<(String, String)> = vec![(cut.to_string(), format!("results.csv:{rows}:"))];
    // a NaN in a number column, an extra column, a claim that is not 0/1
    let lines: Vec<&str> = good.lines().collect();
    let with = |k: usize, l: String| {
        let mut v: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        v[k] = l;
        v.join("\n") + "\n"
    };
    cases.push((with(2, set_field(lines[2], 15, "NaN")), "results.csv:3:".into()));
    cases.push((with(3, format!("{},1", lines[3])), "results.csv:4:".into()));
    cases.push((with(4, set_field(lines[4], 7, "yes")), "results.csv:5:".into()));
    for (text, want) in cases {
        std::fs::write(&rp, &text).unwrap();
        reseal(&out);
        let t = Instant::now();
        let o = platoon(&["plot", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{want}: {err}");
        assert!(err.contains(&want), "{want}: {err}");
        assert!(t.elapsed() < Duration::from_secs(2));
        assert!(!out.join("success.svg").exists(), "a partial figure was drawn");
    }
    std::fs::write(&rp, &good).unwrap();
    reseal(&out);
    let o = platoon(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
