//! `platoon assess`, `compare`, `run --start-from`, `export --mcap` (issue 25): a
//! simulated run's own files judged as a log, hand-made logs in each format (MCAP
//! messages CDR-encoded here byte by byte, not by the decoder's crate), and hostile
//! logs: truncated MCAP, wrong schemas, NaN poses, 10⁷ rows, a vanishing rigid body,
//! duplicated and out-of-order stamps. Expected values are computed here.

mod common;
use common::platoon;
use platoon::log::{read, ReadOptions};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A pool world at the physics rate (samples = clearance instants), as a file in `dir`.
fn world(dir: &Path, name: &str, t_end: f64) -> PathBuf {
    let text = std::fs::read_to_string(format!("{ROOT}/worlds/{name}.ron"))
        .unwrap()
        .replace("\"../vessels/", &format!("\"{ROOT}/vessels/"));
    let i = text.find("time: (t_end:").unwrap();
    let j = i + text[i..].find(')').unwrap();
    let text = format!(
        "{}time: (t_end: {t_end}, sample_rate_hz: 200.0{}",
        &text[..i],
        &text[j..]
    );
    let p = dir.join(format!("{name}.ron"));
    std::fs::write(&p, text).unwrap();
    p
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = platoon(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// stderr of a refused command: exit 2 (an error), never a panic (101).
fn refused(args: &[&str]) -> String {
    let o = platoon(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn a_runs_trajectory_is_judged_as_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let w = world(dir.path(), "pool-circle", 30.0);
    let out = dir.path().join("run");
    let (ws, os) = (w.to_str().unwrap(), out.to_str().unwrap());
    let run = json(&["run", ws, "--out", os, "--json", "--quiet"]);
    let log = out.join("trajectory.csv");
    let a = json(&["assess", log.to_str().unwrap(), "--world", ws, "--json"]);
    assert_eq!(a["source"]["kind"], "log");
    assert_eq!(a["source"]["omega_dot"], "logged");
    for k in [
        "claims",
        "platoon",
        "ordering",
        "final_gaps",
        "final_omega_dot",
        "convergence_time_s",
    ] {
        assert_eq!(a[k], run[k], "{k}");
    }
    // the same hull poses at the same instants: the same monitor's numbers
    for k in [
        "ticks",
        "min_hull_clearance_m",
        "min_wall_clearance_m",
        "hull_contacts",
        "near_misses",
    ] {
        let (x, y) = (&a["safety"][k], &run["safety"][k]);
        match (x.as_f64(), y.as_f64()) {
            (Some(p), Some(q)) => assert!((p - q).abs() <= 1e-12, "{k}: {p} vs {q}"),
            _ => assert_eq!(x, y, "{k}"),
        }
    }
    // compare with itself: zeros
    let c = json(&["compare", log.to_str().unwrap(), os, "--json"]);
    for v in c["comparison"]["vessels"].as_array().unwrap() {
        assert_eq!(v["rms_m"], 0.0);
        assert_eq!(v["max_m"], 0.0);
    }
    // compare --out: the CSV (every instant of every vessel, all zero), the JSON, figures
    let cdir = dir.path().join("cmp");
    let o = platoon(&["compare", log.to_str().unwrap(), os, "--out", cdir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(cdir.join("compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 6001);
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",0.0")));
    for f in [
        "compare.json",
        "overlay.svg",
        "overlay.png",
        "difference.svg",
        "difference.png",
    ] {
        assert!(cdir.join(f).is_file(), "{f}");
    }
    // --start-from its own log: the same run, bit for bit
    let again = dir.path().join("again");
    let r2 = json(&[
        "run",
        ws,
        "--start-from",
        log.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert_eq!(r2["claims"], run["claims"]);
    assert_eq!(
        std::fs::read(again.join("trajectory.csv")).unwrap(),
        std::fs::read(out.join("trajectory.csv")).unwrap()
    );
}

/// A CSV log of 2 robots on the unit circle, 10 Hz for 10 s, robot 2 half a turn ahead.
fn circle_rows(omega: bool) -> String {
    let mut s = String::from(if omega {
        "t,robot,x,y,heading,omega\n"
    } else {
        "t,robot,x,y,heading\n"
    });
    for k in 0..=100 {
        let t = k as f64 / 10.0;
        for r in 1..=2 {
            let w = t + if r == 2 { 3.0 } else { 0.0 };
            s += &format!("{t},{r},{},{},{}", w.cos(), w.sin(), w + std::f64::consts::FRAC_PI_2);
            if omega {
                s += &format!(",{w}");
            }
            s.push('\n');
        }
    }
    s
}

#[test]
fn hostile_csv_rows_name_their_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.csv");
    let text = circle_rows(true);
    // line 13 is t = 0.5, robot 2; its x becomes NaN
    let lines: Vec<&str> = text.lines().collect();
    let mut bad: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let cells: Vec<&str> = lines[12].split(',').collect();
    bad[12] = format!("{},{},NaN,{},{},{}", cells[0], cells[1], cells[3], cells[4], cells[5]);
    std::fs::write(&p, bad.join("\n")).unwrap();
    let e = read(&p, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("log.csv:13:3"), "{e}");
    assert!(e.contains("not a finite number"), "{e}");
    let w = format!("{ROOT}/worlds/si-circle.ron");
    let err = refused(&["assess", p.to_str().unwrap(), "--world", &w]);
    assert!(err.contains(":13:3"), "{err}");
    // a header without x
    std::fs::write(&p, "t,robot,y\n0,1,0\n").unwrap();
    let e = read(&p, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("log.csv:1:1") && e.contains("no `x` column"), "{e}");
    // a position beyond ±10⁴ m
    std::fs::write(&p, "t,robot,x,y\n0,1,0,0\n0.1,1,2e4,0\n").unwrap();
    let e = read(&p, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains(":3:3") && e.contains("beyond"), "{e}");
}

#[test]
fn ten_million_rows_are_refused_in_bounded_time() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("huge.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
    use std::io::Write;
    writeln!(f, "t,x,y").unwrap();
    for k in 0..10_000_000u64 {
        writeln!(f, "{k},0,0").unwrap();
    }
    drop(f);
    let start = std::time::Instant::now();
    let e = read(&p, &ReadOptions::default()).err().unwrap().to_string();
    assert!(
        e.contains(&format!("more than {} pose rows", platoon::log::MAX_SAMPLES)),
        "{e}"
    );
    // refused at the first row beyond the bound: its line names it
    assert!(
        e.contains(&format!("huge.csv:{}:1", platoon::log::MAX_SAMPLES + 2)),
        "{e}"
    );
    assert!(start.elapsed().as_secs_f64() < 60.0);
}

#[test]
fn duplicates_out_of_order_gaps_and_a_vanishing_body_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.csv");
    let text = circle_rows(true);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header = lines.remove(0);
    // robot 1: rows of t = 2.0 twice; t = 3.0 and 3.1 swapped; t = 5.0 … 5.5 missing
    // (0.7 s gap); robot 2 vanishes after t = 8.0
    let keep: Vec<String> = lines
        .iter()
        .filter(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            let (t, r) = (c[0], c[1] as i32);
            let gap = r == 1 && t > 4.95 && t < 5.55;
            let gone = r == 2 && t > 8.05;
            !(gap || gone)
        })
        .cloned()
        .collect();
    let mut rows = keep.clone();
    let dup = rows.iter().position(|l| l.starts_with("2,1,")).unwrap();
    rows.insert(dup + 1, rows[dup].clone());
    let a = rows.iter().position(|l| l.starts_with("3,1,")).unwrap();
    let b = rows.iter().position(|l| l.starts_with("3.1,1,")).unwrap();
    rows.swap(a, b);
    std::fs::write(&p, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    let rec = read(&p, &ReadOptions::default()).unwrap();
    let w = rec.warnings.join("\n");
    assert!(w.contains("1: 1 samples out of order"), "{w}");
    assert!(w.contains("1: 1 duplicated stamps"), "{w}");
    assert!(w.contains("about 6 frames missing in 1 gaps (largest 0.700 s"), "{w}");
    assert!(w.contains("2 vanishes: no pose after t = 8.000 s of 10.000 s"), "{w}");
    // robot 1's instants 5.0 … 5.5 (6) and robot 2's after 8.0 (20) are dropped; the
    // 0.1 s grid keeps the rest
    assert_eq!(rec.times.len(), 101 - 6 - 20);
    assert!(rec.times.iter().all(|t| !(4.95..5.55).contains(t) && *t < 8.05));
    // a larger --max-gap interpolates across the 0.7 s gap: linear in x between the
    // samples at 4.9 and 5.6
    let rec = read(
        &p,
        &ReadOptions {
            max_gap_s: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    let k = rec.times.iter().position(|t| (t - 5.2).abs() < 1e-9).unwrap();
    let want = (4.9f64.cos() * 4.0 + 5.6f64.cos() * 3.0) / 7.0;
    assert!((rec.at(k)[0].x[0] - want).abs() < 1e-12);
}

#[test]
fn a_log_without_omega_judges_claim_one_and_says_what_it_cannot() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.csv");
    std::fs::write(&p, circle_rows(false)).unwrap();
    let w = dir.path().join("w.ron");
    std::fs::write(
        &w,
        r#"World(name: "unit", path: Circle(radius: 1.0), robots: Explicit([(position: [1.0, 0.0], omega: 0.0), (position: [-1.0, 0.1], omega: 2.0)]),
        controller: Dgvf(k: [1.0, 1.0], c: 1.0, sensing_radius: 2.5, safety_radius: 0.5), time: (t_end: 10.0),
        metrics: (final_window_s: 2.0, tol_phi: 0.01, tol_omega_dot: 0.05))"#,
    )
    .unwrap();
    let a = json(&["assess", p.to_str().unwrap(), "--world", w.to_str().unwrap(), "--json"]);
    assert_eq!(a["claims"]["path_convergence"], true);
    for k in ["common_speed", "gaps_in_band", "no_overlap"] {
        assert!(a["claims"][k].is_null(), "{k}");
    }
    assert!(a["platoon"].is_null());
    assert_eq!(a["ordering"], serde_json::json!([]));
    // the poses are on the circle: φ to the closest point is rounding only
    assert!(a["window_max_abs_phi"].as_f64().unwrap() < 1e-12);
    assert_eq!(a["convergence_time_s"], 0.0);
    let text =
        String::from_utf8(platoon(&["assess", p.to_str().unwrap(), "--world", w.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("2 common speed      not judged"), "{text}");
    assert!(text.contains("the log has no ω"), "{text}");
}

/// A Motive export of one rigid body with a given rotation type and units.
fn motive(rot: &str, unit: &str, rows: &[(f64, [f64; 3], [f64; 4])]) -> String {
    let comps = if rot == "Quaternion" { "X,Y,Z,W" } else { "X,Y,Z" };
    let nr = comps.split(',').count();
    let mut s =
        format!("Format Version,1.23,Take Name,t,Rotation Type,{rot},Length Units,{unit},Coordinate Space,Global\n\n");
    let k = nr + 3;
    s += &format!(",Type,{}\n", vec!["Rigid Body"; k].join(","));
    s += &format!(",Name,{}\n", vec!["boat"; k].join(","));
    s += &format!(",ID,{}\n", vec!["1"; k].join(","));
    s += &format!(",,{},Position,Position,Position\n", vec!["Rotation"; nr].join(","));
    s += &format!("Frame,Time (Seconds),{comps},X,Y,Z\n");
    for (i, (t, p, r)) in rows.iter().enumerate() {
        let r: Vec<String> = r[..nr].iter().map(|v| v.to_string()).collect();
        s += &format!("{i},{t},{},{},{},{}\n", r.join(","), p[0], p[1], p[2]);
    }
    s
}

#[test]
fn motive_y_up_is_turned_to_z_up() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("take.csv");
    // a boat at (x, y) = (1, 2) heading 30°: Motive (Y up) has X = 1, Y = 0, Z = −2, and
    // the turn about its Y axis; then 2 mm higher at t = 0.1
    let psi = 30f64.to_radians();
    let (s, c) = (psi / 2.0).sin_cos();
    let rows = [
        (0.0, [1.0, 0.0, -2.0], [0.0, s, 0.0, c]),
        (0.1, [1.0, 0.002, -2.0], [0.0, s, 0.0, c]),
    ];
    std::fs::write(&p, motive("Quaternion", "Meters", &rows)).unwrap();
    let rec = read(&p, &ReadOptions::default()).unwrap();
    assert_eq!(rec.names, ["boat"]);
    let q = rec.at(1)[0];
    assert!((q.x[0] - 1.0).abs() < 1e-15 && (q.x[1] - 2.0).abs() < 1e-15 && (q.x[2] - 0.002).abs() < 1e-15);
    assert!((q.heading - psi).abs() < 1e-12, "{}", q.heading);
    // Euler XYZ in degrees and millimetres: the same pose (a turn about Y only)
    let rows = [
        (0.0, [1000.0, 0.0, -2000.0], [0.0, 30.0, 0.0, 0.0]),
        (0.1, [1000.0, 2.0, -2000.0], [0.0, 30.0, 0.0, 0.0]),
    ];
    std::fs::write(&p, motive("XYZ", "Millimeters", &rows)).unwrap();
    let rec = read(&p, &ReadOptions::default()).unwrap();
    let q = rec.at(1)[0];
    assert!((q.x[1] - 2.0).abs() < 1e-12 && (q.x[2] - 0.002).abs() < 1e-15);
    assert!((q.heading - psi).abs() < 1e-12);
    // --map names a body the take lacks
    let opt = ReadOptions {
        map: vec![("usv".into(), 1)],
        ..Default::default()
    };
    let e = read(&p, &opt).err().unwrap().to_string();
    assert!(e.contains("no rigid body `usv`") && e.contains("boat"), "{e}");
    // a tracked frame with a broken cell names its line and column
    std::fs::write(&p, motive("XYZ", "Millimeters", &rows).replace("1000,2,", "1000,x,")).unwrap();
    let e = read(&p, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("take.csv:9:7"), "{e}");
}

/// PoseStamped in little-endian CDR, encoded here field by field (ROS 2's layout:
/// alignment from the end of the 4-byte encapsulation header).
fn pose_cdr(sec: i32, nsec: u32, frame: &str, p: [f64; 3], q: [f64; 4]) -> Vec<u8> {
    let mut b = vec![0u8, 1, 0, 0];
    let mut body: Vec<u8> = Vec::new();
    body.extend(sec.to_le_bytes());
    body.extend(nsec.to_le_bytes());
    body.extend(((frame.len() + 1) as u32).to_le_bytes());
    body.extend(frame.as_bytes());
    body.push(0);
    while !body.len().is_multiple_of(8) {
        body.push(0);
    }
    for v in p.iter().chain(&q) {
        body.extend(v.to_le_bytes());
    }
    b.extend(body);
    b
}

fn float64_cdr(v: f64) -> Vec<u8> {
    let mut b = vec![0u8, 1, 0, 0];
    b.extend(v.to_le_bytes());
    b
}

/// A bag with the messages (topic, schema, log time ns, payload).
fn bag(path: &Path, msgs: &[(&str, &str, u64, Vec<u8>)]) {
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(f).unwrap();
    let mut chans: std::collections::BTreeMap<String, u16> = Default::default();
    for (i, (topic, schema, t, data)) in msgs.iter().enumerate() {
        let ch = match chans.get(*topic) {
            Some(&c) => c,
            None => {
                let s = w.add_schema(schema, "ros2msg", b"").unwrap();
                let c = w.add_channel(s, topic, "cdr", &Default::default()).unwrap();
                chans.insert(topic.to_string(), c);
                c
            }
        };
        let h = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: i as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&h, data).unwrap();
    }
    w.finish().unwrap();
}

/// (x, y, yaw quaternion) of body r at tick k: unit circle, ω = t (+3 for body 2).
fn circle_bag_msgs(ticks: usize, omega: bool) -> Vec<(&'static str, &'static str, u64, Vec<u8>)> {
    let mut m = Vec::new();
    for k in 0..ticks {
        let ns = 1_700_000_000_000_000_000u64 + k as u64 * 100_000_000;
        let t = k as f64 * 0.1;
        for (r, topic, otopic) in [
            (1, "/usv1/pose", "/usv1/omega"),
            (2, "/vrpn_mocap/usv2/pose", "/usv2/omega"),
        ] {
            let w = t + if r == 2 { 3.0 } else { 0.0 };
            let h = (w + std::f64::consts::FRAC_PI_2) / 2.0;
            let data = pose_cdr(
                (ns / 1_000_000_000) as i32,
                (ns % 1_000_000_000) as u32,
                "world",
                [w.cos(), w.sin(), 0.0],
                [0.0, 0.0, h.sin(), h.cos()],
            );
            m.push((topic, "geometry_msgs/msg/PoseStamped", ns, data));
            if omega {
                m.push((otopic, "std_msgs/msg/Float64", ns, float64_cdr(w)));
            }
        }
    }
    m
}

#[test]
fn a_ros2_bag_is_read_with_its_omega() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("b.mcap");
    bag(&p, &circle_bag_msgs(101, true));
    let rec = read(&p, &ReadOptions::default()).unwrap();
    assert_eq!(rec.names, ["usv1", "usv2"]);
    assert!(rec.has_omega);
    assert_eq!(rec.times.len(), 101);
    let k = 37;
    let t = k as f64 * 0.1;
    assert!((rec.times[k] - t).abs() < 1e-12);
    let b = rec.at(k)[1];
    assert!((b.x[0] - (t + 3.0).cos()).abs() < 1e-12 && (b.omega - (t + 3.0)).abs() < 1e-12);
    let want = crate_wrap(t + 3.0 + std::f64::consts::FRAC_PI_2);
    assert!((crate_wrap(b.heading) - want).abs() < 1e-9);
    // mapping by name swaps the robots
    let opt = ReadOptions {
        map: vec![("usv2".into(), 1), ("usv1".into(), 2)],
        ..Default::default()
    };
    let rec2 = read(&p, &opt).unwrap();
    assert_eq!(rec2.at(k)[0].x, rec.at(k)[1].x);
}

fn crate_wrap(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

#[test]
fn hostile_bags_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("b.mcap");
    bag(&p, &circle_bag_msgs(50, false));
    let bytes = std::fs::read(&p).unwrap();
    // truncated: cut in the middle of the data
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = read(&cut, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("truncated or corrupt"), "{e}");
    let w = format!("{ROOT}/worlds/si-circle.ron");
    refused(&["assess", cut.to_str().unwrap(), "--world", &w]);
    // a chunk that claims 2⁶² uncompressed bytes: an error, not an allocation
    let mut bomb = bytes.clone();
    let mut i = 8;
    while i + 9 <= bomb.len() {
        let len = u64::from_le_bytes(bomb[i + 1..i + 9].try_into().unwrap()) as usize;
        if bomb[i] == 0x06 {
            // after the opcode and length: start time, end time, then uncompressed_size
            bomb[i + 25..i + 33].copy_from_slice(&(1u64 << 62).to_le_bytes());
            break;
        }
        i += 9 + len;
    }
    let bp = dir.path().join("bomb.mcap");
    std::fs::write(&bp, &bomb).unwrap();
    let e = read(&bp, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("truncated or corrupt"), "{e}");
    // the wrong schema: only strings
    let s = dir.path().join("strings.mcap");
    bag(
        &s,
        &[(
            "/chatter",
            "std_msgs/msg/String",
            0,
            vec![0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0],
        )],
    );
    let e = read(&s, &ReadOptions::default()).err().unwrap().to_string();
    assert!(
        e.contains("no geometry_msgs/msg/PoseStamped") && e.contains("/chatter (std_msgs/msg/String)"),
        "{e}"
    );
    // a NaN pose names topic:index
    let mut msgs = circle_bag_msgs(5, false);
    msgs[3].3 = pose_cdr(1, 0, "world", [f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]);
    let n = dir.path().join("nan.mcap");
    bag(&n, &msgs);
    let e = read(&n, &ReadOptions::default()).err().unwrap().to_string();
    assert!(
        e.contains("/vrpn_mocap/usv2/pose:1") && e.contains("not a finite number"),
        "{e}"
    );
    // a string length of 4 GB in the CDR: an error, not an allocation
    let mut huge = pose_cdr(1, 0, "world", [0.0; 3], [0.0, 0.0, 0.0, 1.0]);
    huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    let mut msgs = circle_bag_msgs(3, false);
    msgs[0].3 = huge;
    bag(&n, &msgs);
    let e = read(&n, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("/usv1/pose:0") && e.contains("CDR"), "{e}");
    // a pose topic whose payload is cut short
    let mut msgs = circle_bag_msgs(3, false);
    msgs[2].3.truncate(30);
    bag(&n, &msgs);
    let e = read(&n, &ReadOptions::default()).err().unwrap().to_string();
    assert!(e.contains("/usv1/pose:1"), "{e}");
}

#[test]
fn a_vanishing_rigid_body_in_a_bag_is_a_warning_and_ends_the_judged_span() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("b.mcap");
    let msgs: Vec<_> = circle_bag_msgs(101, false)
        .into_iter()
        .enumerate()
        .filter(|(i, m)| !(m.0.contains("usv2") && *i > 121))
        .map(|(_, m)| m)
        .collect();
    bag(&p, &msgs);
    let rec = read(&p, &ReadOptions::default()).unwrap();
    let w = rec.warnings.join("\n");
    assert!(
        w.contains("usv2 vanishes: no pose after t = 6.000 s of 10.000 s"),
        "{w}"
    );
    assert_eq!(rec.times.len(), 61);
}

/// tf2_msgs/msg/TFMessage with one TransformStamped per body, encoded here.
fn tf_cdr(ns: u64, bodies: &[(&str, [f64; 3], [f64; 4])]) -> Vec<u8> {
    let mut body: Vec<u8> = Vec::new();
    let align = |b: &mut Vec<u8>, n: usize| {
        while !b.len().is_multiple_of(n) {
            b.push(0);
        }
    };
    body.extend((bodies.len() as u32).to_le_bytes());
    for (name, p, q) in bodies {
        align(&mut body, 4);
        body.extend(((ns / 1_000_000_000) as i32).to_le_bytes());
        body.extend(((ns % 1_000_000_000) as u32).to_le_bytes());
        for s in ["world", name] {
            align(&mut body, 4);
            body.extend(((s.len() + 1) as u32).to_le_bytes());
            body.extend(s.as_bytes());
            body.push(0);
        }
        align(&mut body, 8);
        for v in p.iter().chain(q) {
            body.extend(v.to_le_bytes());
        }
    }
    let mut b = vec![0u8, 1, 0, 0];
    b.extend(body);
    b
}

#[test]
fn tf_messages_give_one_body_per_child_frame() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tf.mcap");
    let psi: f64 = 0.3;
    let (s, c) = (psi / 2.0).sin_cos();
    let msgs: Vec<_> = (0..20u64)
        .map(|k| {
            let ns = k * 10_000_000;
            let t = k as f64 * 0.01;
            let data = tf_cdr(
                ns,
                &[
                    ("boat_b", [t, 1.0, 0.0], [0.0, 0.0, s, c]),
                    ("boat_a", [0.0, -t, 0.5], [0.0, 0.0, 0.0, 1.0]),
                ],
            );
            ("/tf", "tf2_msgs/msg/TFMessage", ns, data)
        })
        .collect();
    bag(&p, &msgs);
    let rec = read(&p, &ReadOptions::default()).unwrap();
    assert_eq!(rec.names, ["boat_a", "boat_b"]);
    assert!(!rec.has_omega);
    assert_eq!(rec.times.len(), 20);
    let k = 7;
    assert_eq!(rec.at(k)[0].x, [0.0, -0.07, 0.5]);
    assert_eq!(rec.at(k)[1].x, [0.07, 1.0, 0.0]);
    assert!((rec.at(k)[1].heading - psi).abs() < 1e-12);
}
