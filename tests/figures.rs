//! Figures and replays: produced for a kinematic, a pool and a 3D run with what they
//! must contain; the replay page played to the end in headless Chromium.

mod common;
use common::platoon;

use std::path::{Path, PathBuf};
use std::process::Command;

fn run_plot(world: &str, dir: &Path) {
    let o = platoon(&["run", world, "--quiet", "--plot", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn svg(dir: &Path, name: &str) -> String {
    let s = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap_or_else(|e| panic!("{name}.svg: {e}"));
    assert!(s.starts_with("<svg") || s.contains("<svg"), "{name}.svg is not SVG");
    let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
    s
}

/// The text contents of an SVG's <text> elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim().to_string()))
        .collect()
}

fn check(dir: &Path, robots: usize, title: &str, views: &[&str]) {
    for v in views {
        let s = svg(dir, v);
        assert!(s.contains(title), "{v}: title");
        assert!(s.contains("(m)"), "{v}: axis units");
        // one trajectory per robot, each with its legend entry
        let tx = texts(&s);
        for i in 1..=robots {
            assert!(tx.contains(&format!("robot {i}")), "{v}: legend robot {i}");
        }
        assert!(s.matches("<polyline").count() > robots, "{v}: trajectories and path");
        assert!(s.contains("desired path"));
    }
    let phi = svg(dir, "phi");
    assert!(phi.contains("t (s)") && phi.contains("max_j |φ_ij| (m)") && phi.contains("tol_φ"));
    let wd = svg(dir, "omega_dot");
    assert!(wd.contains("dω/dt (1/s)"));
    let gaps = svg(dir, "gaps");
    let tx = texts(&gaps);
    assert!(
        tx.iter().any(|t| t.starts_with("r = ")) && tx.iter().any(|t| t.starts_with("R = ")),
        "r and R lines"
    );
    assert!(gaps.contains("gap 1"));
}

#[test]
fn figures_for_kinematic_pool_and_3d_runs() {
    let d = tempfile::tempdir().unwrap();
    let k = d.path().join("k");
    run_plot("worlds/si-circle.ron", &k);
    check(&k, 3, "si-circle (seed 0)", &["top"]);
    let p = d.path().join("p");
    run_plot("worlds/pool-breakdown.ron", &p);
    check(&p, 3, "pool-breakdown (seed 0)", &["top"]);
    let top = svg(&p, "top");
    assert!(top.contains("pool walls"));
    let cl = svg(&p, "clearance");
    assert!(cl.contains("clearance (m)") && cl.contains("contact (0 m)"));
    assert!(cl.contains("<rect"), "contacts are shaded");
    let l = d.path().join("l");
    run_plot("worlds/lissajous3d.ron", &l);
    check(
        &l,
        10,
        "lissajous3d (seed 1)",
        &["top", "side_xz", "side_yz", "projection"],
    );
    assert!(svg(&l, "side_xz").contains("z (m)"));
    assert!(svg(&l, "depth").contains("z (m)"));
    assert!(!l.join("attitude.svg").exists(), "single integrators have no attitude");
}

#[test]
fn figures_of_a_tank_run_show_the_basin_the_hull_boxes_depth_and_attitude() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path().join("t");
    run_plot("worlds/tank-breakdown.ron", &t);
    let views = ["top", "side_xz", "side_yz", "projection"];
    check(&t, 10, "tank-breakdown (seed 1)", &views);
    for v in views {
        let s = svg(&t, v);
        assert!(
            texts(&s).contains(&"basin (sides, floor, surface)".to_string()),
            "{v}: basin"
        );
        // 12 basin edges, and 12 edges per hull box at the start and at the end
        assert!(s.matches("<polyline").count() >= 12 + 2 * 12 * 10 + 10, "{v}: boxes");
    }
    let depth = svg(&t, "depth");
    let tx = texts(&depth);
    for want in ["z (m)", "t (s)", "surface z = 5 m", "floor z = -5 m", "robot 10"] {
        assert!(tx.contains(&want.to_string()), "depth: {want} in {tx:?}");
    }
    let att = svg(&t, "attitude");
    let tx = texts(&att);
    assert!(tx.iter().any(|x| x.starts_with("tank-breakdown (seed 1): attitude")));
    for want in ["roll (°)", "pitch (°)", "yaw (°)", "pitch (positive: nose down)"] {
        assert!(tx.contains(&want.to_string()), "attitude: {want} in {tx:?}");
    }
    for i in 1..=10 {
        assert!(tx.contains(&format!("robot {i}")), "attitude legend: robot {i}");
    }
    // one line per robot and panel at least (more where an angle wraps round)
    assert!(att.matches("<polyline").count() >= 3 * 10);
    assert!(svg(&t, "clearance").contains("clearance (m)"));
}

#[test]
fn sweep_figures() {
    let d = tempfile::tempdir().unwrap();
    let o = platoon(&[
        "sweep",
        "worlds/sweep-si-disturbance.ron",
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = platoon(&["plot", d.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = svg(d.path(), "success");
    assert!(s.contains("current speed, turbulence σ (m/s)") && s.contains("rate (%)"));
    // a Wilson band per variant, and the claims' panels
    assert!(s.matches("<polygon").count() >= 3, "interval bands");
    let c = texts(&svg(d.path(), "claims"));
    for want in ["claim 1: path convergence", "claim 4: no overlap", "no hull contact"] {
        assert!(c.contains(&want.to_string()), "claims: {want} in {c:?}");
    }
    let tx = texts(&s);
    for c in ["dgvf", "dgvf+observer(2)", "fixed-ordering(kc=1)"] {
        assert!(tx.contains(&c.to_string()), "{c}: {tx:?}");
    }
    let t = svg(d.path(), "thresholds");
    assert!(t.contains("threshold (m/s)"));
}

fn chromium() -> PathBuf {
    for c in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(c).exists() {
            return PathBuf::from(c);
        }
    }
    panic!("Debian's chromium is needed for the replay test: run scripts/test.sh (it installs it) or apt-get install chromium");
}

fn headless(extra: &[&str], url: &str) -> std::process::Output {
    let profile = tempfile::tempdir().unwrap();
    let mut c = Command::new(chromium());
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--window-size=800,800",
    ])
    .arg(format!("--user-data-dir={}", profile.path().display()))
    .args(extra)
    .arg(url);
    c.output().unwrap()
}

#[test]
fn replay_plays_to_the_end_in_headless_chromium() {
    let d = tempfile::tempdir().unwrap();
    let o = platoon(&[
        "run",
        "worlds/pool-breakdown.ron",
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = platoon(&["replay", d.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(d.path().join("replay.html")).unwrap();
    // self-contained: no network, no external script or font
    for bad in ["http://", "https://", "<script src", "<link", "@import", "url("] {
        assert!(!html.contains(bad), "replay.html refers to `{bad}`");
    }
    let url = format!("file://{}", d.path().join("replay.html").display());
    let start = d.path().join("start.png");
    let end = d.path().join("end.png");
    let o = headless(&[&format!("--screenshot={}", start.display())], &url);
    assert!(start.exists(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = headless(
        &["--virtual-time-budget=8000", &format!("--screenshot={}", end.display())],
        &format!("{url}#play"),
    );
    assert!(end.exists(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_ne!(
        std::fs::read(&start).unwrap(),
        std::fs::read(&end).unwrap(),
        "the end looks like the start"
    );
    let o = headless(&["--virtual-time-budget=8000", "--dump-dom"], &format!("{url}#play"));
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(
        dom.contains("<span id=\"time\">t = 40.00 s</span>"),
        "time readout at the end: {}",
        &dom[dom.find("id=\"time\"").unwrap_or(0)..][..60.min(dom.len())]
    );
    assert!(dom.contains("data-done=\"1\""));
    // a 2D run keeps the planar player
    assert!(!dom.contains("value=\"3d\"") && !dom.contains("data-error") && dom.contains("data-ready=\"1\""));
}

#[test]
fn replay_of_a_3d_run_offers_the_three_planes() {
    let d = tempfile::tempdir().unwrap();
    assert!(platoon(&[
        "run",
        "worlds/lissajous3d.ron",
        "--quiet",
        "--out",
        d.path().to_str().unwrap()
    ])
    .status
    .success());
    assert!(platoon(&["replay", d.path().to_str().unwrap()]).status.success());
    let html = std::fs::read_to_string(d.path().join("replay.html")).unwrap();
    assert!(html.contains("\"z\":[") && html.contains("\"dim\":3"));
    for v in ["value=\"xy\"", "value=\"xz\"", "value=\"yz\""] {
        assert!(html.contains(v), "{v}");
    }
    let url = format!("file://{}#play", d.path().join("replay.html").display());
    let o = headless(&["--virtual-time-budget=8000", "--dump-dom"], &url);
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(dom.contains("<span id=\"time\">t = 40.00 s</span>"));
    // the page reports its slowest frame (not asserted: timing is the machine's)
    if let Some(k) = dom.find("data-worst-frame-ms=\"") {
        println!(
            "slowest frame, 10 robots: {} ms",
            &dom[k + 21..k + 21 + dom[k + 21..].find('"').unwrap_or(0)]
        );
    }
}

#[test]
fn a_hundred_vessel_replay_stays_under_20_mb() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("worlds/basin-100.ron")
        .unwrap()
        .replace("sample_rate_hz: 2.0", "sample_rate_hz: 20.0");
    let w = d.path().join("w.ron");
    std::fs::write(
        &w,
        text.replace("../vessels/", &format!("{}/vessels/", env!("CARGO_MANIFEST_DIR"))),
    )
    .unwrap();
    let out = d.path().join("out");
    let o = platoon(&["run", w.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(platoon(&["replay", out.to_str().unwrap()]).status.success());
    let size = std::fs::metadata(out.join("replay.html")).unwrap().len();
    println!("100 vessels, 60 s at 20 Hz: replay.html is {:.1} MB", size as f64 / 1e6);
    assert!(size < 20_000_000, "{size} bytes");
}

/// The JSON object replay.html embeds (`const D=…;`), parsed.
fn embedded(html: &str) -> serde_json::Value {
    let a = html.find("const D=").expect("const D=") + "const D=".len();
    let b = a + html[a..].find(";\nconst K=").expect("end of the data");
    serde_json::from_str(&html[a..b]).unwrap_or_else(|e| panic!("embedded data is not JSON: {e}"))
}

fn numbers(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("{key}: {x}")))
        .collect()
}

/// The page loaded without a script error and reported what a test reads.
fn page(url: &str) -> (String, String) {
    let o = headless(&["--enable-logging=stderr", "--v=0", "--dump-dom"], url);
    let dom = String::from_utf8_lossy(&o.stdout).into_owned();
    let log = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(dom.contains("data-ready=\"1\""), "the script did not finish: {log}");
    assert!(!dom.contains("data-error"), "script error: {dom:.2000}");
    assert!(!log.contains("Uncaught"), "{log}");
    (dom, log)
}

/// `data-NAME="…"` on the body, as a number.
fn body_number(dom: &str, name: &str) -> f64 {
    let key = format!("data-{name}=\"");
    let k = dom.find(&key).unwrap_or_else(|| panic!("{key}")) + key.len();
    dom[k..k + dom[k..].find('"').unwrap()].parse().unwrap()
}

/// Columns of trajectory.csv by name, as numbers (one Vec per column).
fn trajectory_columns(dir: &Path) -> std::collections::HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    header.into_iter().zip(cols).collect()
}

#[test]
fn replay_of_a_tank_run_draws_the_hulls_at_their_recorded_attitude_in_3d() {
    let d = tempfile::tempdir().unwrap();
    let o = platoon(&[
        "run",
        "worlds/tank-lissajous3d.ron",
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = platoon(&["replay", d.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(d.path().join("replay.html")).unwrap();
    for bad in [
        "http://",
        "https://",
        "<script src",
        "<link",
        "@import",
        "url(",
        " src=",
    ] {
        assert!(!html.contains(bad), "replay.html refers to `{bad}`");
    }
    println!("tank-lissajous3d: replay.html is {:.2} MB", html.len() as f64 / 1e6);
    assert!(html.len() < 5_000_000, "{} bytes", html.len());
    // the embedded frames against trajectory.csv: every k-th sample and the last, k the
    // smallest that keeps frames × robots ≤ 50 000
    let v = embedded(&html);
    let csv = trajectory_columns(d.path());
    let n = v["n"].as_u64().unwrap() as usize;
    assert_eq!((n, v["dim"].as_u64()), (10, Some(3)));
    let rows = csv["t"].len();
    let samples = rows / n;
    let stride = (samples * n).div_ceil(50_000);
    let mut ks: Vec<usize> = (0..samples).step_by(stride).collect();
    if *ks.last().unwrap() != samples - 1 {
        ks.push(samples - 1);
    }
    let t = numbers(&v, "t");
    assert_eq!(t.len(), ks.len());
    assert_eq!(v["samples"].as_u64(), Some(samples as u64));
    for (name, col) in [
        ("x", "x"),
        ("z", "z"),
        ("roll", "roll"),
        ("pitch", "pitch"),
        ("yaw", "yaw"),
    ] {
        let e = numbers(&v, name);
        assert_eq!(e.len(), ks.len() * n, "{name}");
        for (f, &k) in ks.iter().enumerate() {
            assert!((t[f] - csv["t"][k * n]).abs() < 1e-9);
            for i in 0..n {
                let want = csv[col][k * n + i];
                // 4 decimals in the page
                assert!(
                    (e[f * n + i] - want).abs() <= 5.1e-5,
                    "{name} frame {f} robot {}: {} vs {want}",
                    i + 1,
                    e[f * n + i]
                );
            }
        }
    }
    assert_eq!(numbers(&v, "basin"), [-20.0, -10.0, -5.0, 20.0, 10.0, 5.0]);
    assert_eq!(numbers(&v, "box"), [0.457, 0.575, 0.254]);
    let url = format!("file://{}", d.path().join("replay.html").display());
    let (dom, _) = page(&url);
    assert!(
        dom.contains("<option value=\"3d\" selected=\"\">3D perspective</option>"),
        "3D view first"
    );
    let painted = body_number(&dom, "painted-pixels");
    let faces = body_number(&dom, "faces");
    println!("3D view: {painted} painted pixels, {faces} hull faces");
    assert!(painted > 20_000.0 && faces >= n as f64, "{painted} px, {faces} faces");
    // drag orbits, the wheel and a pinch zoom, and the page keeps drawing
    let (dom, _) = page(&format!("{url}#gestures"));
    let g: Vec<f64> = {
        let key = "data-gestures=\"";
        let k = dom.find(key).unwrap() + key.len();
        dom[k..k + dom[k..].find('"').unwrap()]
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect()
    };
    assert!(
        g[0] < 0.0 && g[1] < 0.0 && g[2] > 1.0 && (g[3] - 2.0).abs() < 1e-3,
        "{g:?}"
    );
    assert!(body_number(&dom, "painted-pixels") > 20_000.0);
    // played to the end
    let o = headless(&["--virtual-time-budget=8000", "--dump-dom"], &format!("{url}#play"));
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(dom.contains("<span id=\"time\">t = 200.00 s</span>") && dom.contains("data-done=\"1\""));
    assert!(!dom.contains("data-error"));
}

#[test]
fn replay_of_a_3d_single_integrator_run_keeps_every_kth_sample_and_draws_dots() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("worlds/lissajous3d.ron")
        .unwrap()
        .replace("time: (t_end: 40.0)", "time: (t_end: 40.0, sample_rate_hz: 200.0)");
    assert!(text.contains("sample_rate_hz: 200.0"));
    let w = d.path().join("w.ron");
    std::fs::write(&w, text).unwrap();
    let out = d.path().join("out");
    let o = platoon(&["run", w.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(platoon(&["replay", out.to_str().unwrap()]).status.success());
    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    let v = embedded(&html);
    // 8001 samples × 10 robots: every 2nd, 0 … 8000
    assert_eq!(v["samples"].as_u64(), Some(8001));
    assert_eq!(v["stride"].as_f64(), Some(2.0));
    let t = numbers(&v, "t");
    assert_eq!(t.len(), 4001);
    assert_eq!((t[1], t[4000]), (0.01, 40.0));
    assert_eq!(numbers(&v, "z").len(), 40010);
    assert!(v["roll"].as_array().unwrap().is_empty() && v["box"].as_array().unwrap().is_empty());
    assert!(v["basin"].is_null());
    let shipped = d.path().join("shipped");
    assert!(platoon(&[
        "run",
        "worlds/lissajous3d.ron",
        "--quiet",
        "--out",
        shipped.to_str().unwrap()
    ])
    .status
    .success());
    assert!(platoon(&["replay", shipped.to_str().unwrap()]).status.success());
    let size = std::fs::metadata(shipped.join("replay.html")).unwrap().len();
    println!(
        "lissajous3d: replay.html is {:.2} MB ({:.2} MB at 200 Hz, decimated)",
        size as f64 / 1e6,
        html.len() as f64 / 1e6
    );
    let (dom, _) = page(&format!("file://{}", out.join("replay.html").display()));
    let painted = body_number(&dom, "painted-pixels");
    assert!(painted > 5_000.0, "{painted}");
    assert_eq!(body_number(&dom, "faces"), 0.0);
}
