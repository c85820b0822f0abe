//! Path bounds and sampled checks end to end: every hostile path of issue 14 (huge or
//! tiny sizes and periods, extreme lemniscate, waypoints at 1e308 or 20 000 of them,
//! collinear waypoints, constant, discontinuous or non-C² expressions, domain errors)
//! is refused within about a second, naming the file and the field; paths at the edges
//! of the documented ranges are accepted; the crossing search agrees with closed forms.

mod common;
use common::platoon;

use platoon::path::{crossings, Path, DF_MAX, LENGTH_MAX, LENGTH_MIN, PERIOD_MAX, WAYPOINTS_MAX};
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// worlds/si-circle.ron with its path replaced.
fn world_with(path: &str) -> String {
    let base = include_str!("../worlds/si-circle.ron");
    assert!(
        base.contains("path: Circle(radius: 0.8),"),
        "test bug: si-circle changed"
    );
    base.replace("path: Circle(radius: 0.8),", &format!("path: {path},"))
}

/// The error of parsing `path` in a world named bad.ron, and how long it took.
fn refused(path: &str) -> (String, Duration) {
    let t = Instant::now();
    let e = platoon::LoadOptions::new()
        .check(false)
        .parse(&world_with(path), std::path::Path::new("bad.ron"))
        .err()
        .unwrap_or_else(|| panic!("accepted: {}", &path[..path.len().min(200)]))
        .to_string();
    (e, t.elapsed())
}

fn assert_refused(path: &str, field: &str, parts: &[&str]) {
    let (e, dt) = refused(path);
    assert!(e.starts_with(&format!("bad.ron: {field}: ")), "wrong field in: {e}");
    for p in parts {
        assert!(e.contains(p), "{p:?} missing in: {e}");
    }
    assert!(dt < Duration::from_secs(2), "took {dt:?}: {e}");
    assert!(e.len() < 600, "message too long: {e}");
}

fn accepted(path: &str) -> platoon::World {
    let t = Instant::now();
    let w = platoon::LoadOptions::new()
        .check(false)
        .parse(&world_with(path), std::path::Path::new("ok.ron"))
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    assert!(t.elapsed() < Duration::from_secs(2), "{path}: took {:?}", t.elapsed());
    w
}

fn ring(n: usize, r: f64) -> String {
    let pts: Vec<String> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            format!("[{:?}, {:?}]", r * t.cos(), r * t.sin())
        })
        .collect();
    format!("Waypoints(points: [{}])", pts.join(", "))
}

#[test]
fn built_in_parameters_outside_their_ranges() {
    for r in ["1e308", "1e-308", "1e-4", "0.0", "-1.0", "20000.0"] {
        assert_refused(
            &format!("Circle(radius: {r})"),
            "path.Circle.radius",
            &["[0.001, 10000] m"],
        );
    }
    assert_refused(
        "Circle(radius: 0.8, period: 1e-9)",
        "path.Circle.period",
        &["[0.001, 1e6]"],
    );
    assert_refused(
        "Circle(radius: 0.8, period: 1e-300)",
        "path.Circle.period",
        &["outside"],
    );
    assert_refused("Circle(radius: 0.8, period: 1e300)", "path.Circle.period", &["outside"]);
    // relative to the radius: |f'| = 2πρ/T ≤ DF_MAX needs T ≥ 2π for ρ = 1e4
    assert_refused(
        "Circle(radius: 10000.0, period: 1.0)",
        "path.Circle.period",
        &["[6.283"],
    );
    assert_refused(
        "Circle(radius: 0.8, center: (1e308, 0.0))",
        "path.Circle.center.0",
        &["1e308"],
    );
    assert_refused(
        "Circle(radius: 5.0, center: (9999.0, 0.0))",
        "path.Circle",
        &["|x| reaches"],
    );
    assert_refused(
        "Lemniscate(scale: 0.8, a: 3e5)",
        "path.Lemniscate.a",
        &["[-0.99, 1000]"],
    );
    assert_refused("Lemniscate(scale: 0.8, a: -0.999)", "path.Lemniscate.a", &["outside"]);
    assert_refused("Lemniscate(scale: 1e5, a: 0.3)", "path.Lemniscate.scale", &["outside"]);
    assert_refused(
        "Lissajous3d(ax: 16.0, ay: 1e-9, az: 2.0)",
        "path.Lissajous3d.ay",
        &["outside"],
    );
}

#[test]
fn edges_of_the_ranges_are_accepted() {
    accepted(&format!("Circle(radius: {LENGTH_MIN})"));
    accepted(&format!("Circle(radius: {LENGTH_MAX})"));
    accepted(&format!("Circle(radius: 0.8, period: {PERIOD_MAX})"));
    // the shortest period the radius allows
    let tmin = 2.0 * PI * 0.8 / DF_MAX;
    let tmin = tmin.max(2.0 * PI * (0.8 / platoon::path::DDF_MAX).sqrt()).max(1e-3);
    accepted(&format!("Circle(radius: 0.8, period: {tmin:?})"));
    accepted("Lemniscate(scale: 0.8, a: 1000.0)");
    accepted("Lemniscate(scale: 1.0, a: -0.99)");
    assert_refused(
        "Lemniscate(scale: 1000.0, a: -0.99)",
        "path.Lemniscate",
        &["max |f'|", "smaller size"],
    );
    // in range parameters, but coordinates up to 5 × scale: the coordinate bound names it
    assert_refused(
        "Lemniscate(scale: 10000.0, a: -0.99)",
        "path.Lemniscate",
        &["|x| reaches"],
    );
    accepted(&ring(WAYPOINTS_MAX, 1.0));
    accepted(&ring(3, 1e-3));
}

#[test]
fn waypoints_out_of_range_or_degenerate() {
    let f = "path.Waypoints.points";
    assert_refused(
        "Waypoints(points: [[1e308, 0.0], [0.0, 1.0], [-1.0, 0.0]])",
        "path.Waypoints.points[0][0]",
        &["1e308", "[-10000, 10000] m"],
    );
    assert_refused(
        "Waypoints(points: [[0.0, 0.0], [0.0, 1e20], [-1.0, 0.0]])",
        "path.Waypoints.points[1][1]",
        &["1e20"],
    );
    let (e, dt) = refused(&ring(20_000, 1.0));
    assert!(
        e.contains(f) && e.contains("at most 10000 points") && e.contains("got 20000"),
        "{e}"
    );
    assert!(dt < Duration::from_secs(2));
    assert_refused(
        "Waypoints(points: [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])",
        f,
        &["all lie on one line"],
    );
    assert_refused(
        "Waypoints(points: [[0.0, 0.0, 1.0], [1.0, 0.0, 2.0], [2.0, 0.0, 3.0]])",
        f,
        &["one line"],
    );
    assert_refused(
        "Waypoints(points: [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])",
        f,
        &["coincide"],
    );
    assert_refused(
        "Waypoints(points: [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], period: 1e-300)",
        "path.Waypoints.period",
        &["outside"],
    );
}

#[test]
fn expressions_out_of_bounds_or_not_paths() {
    let e = |x: &str, y: &str| format!("Expression(x: \"{x}\", y: \"{y}\", period: 6.283185307179586)");
    assert_refused(
        &e("1e308*cos(w)", "sin(w)"),
        "path.Expression.x",
        &["\"1e308*cos(w)\"", "reaches 1.000e308 m"],
    );
    assert_refused(&e("1", "1"), "path.Expression", &["f' ≡ 0", "single point (1, 1)"]);
    assert_refused(&e("cos(w)", "0"), "path.Expression", &["one line"]);
    assert_refused(&e("1e-5*cos(w)", "1e-5*sin(w)"), "path.Expression", &["spans only"]);
    assert_refused(
        &e("100*cos(1000*w)", "100*sin(1000*w)"),
        "path.Expression.period",
        &["max |f'|"],
    );
    assert_refused(
        "Expression(x: \"cos(w)\", y: \"sin(w)\", period: 1e-300)",
        "path.Expression.period",
        &["outside the allowed range"],
    );
    assert_refused(
        &e("(cos(w))^0.5", "sin(w)"),
        "path.Expression.x",
        &["fractional power (0.5) of a negative base", "column 9"],
    );
    assert_refused(
        &e("atan(tan(w))", "sin(w)"),
        "path.Expression.x",
        &["f of x jumps by 3.1416", "C²"],
    );
    assert_refused(
        &e("cos(w)", "sqrt(cos(w)^2)"),
        "path.Expression.y",
        &["f' of y jumps by 2.0000", "kink"],
    );
    assert_refused(
        &e("cos(w)", "sin(w) + 0.001*w"),
        "path.Expression.period",
        &["not closed"],
    );
}

#[test]
fn cli_names_the_file_and_field_and_exits_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (path, field) in [
        ("Circle(radius: 1e308)", "path.Circle.radius"),
        (
            "Expression(x: \"atan(tan(w))\", y: \"sin(w)\", period: 6.283185307179586)",
            "path.Expression.x",
        ),
        (
            "Waypoints(points: [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])",
            "path.Waypoints.points",
        ),
    ] {
        let file = dir.path().join("hostile.ron");
        std::fs::write(&file, world_with(path)).expect("write");
        let t = Instant::now();
        let out = platoon(&["run", file.to_str().expect("utf-8"), "--quiet"]);
        assert!(t.elapsed() < Duration::from_secs(5));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("hostile.ron") && err.contains(field), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        let out = platoon(&["check", file.to_str().expect("utf-8")]);
        assert_eq!(out.status.code(), Some(1));
    }
}

#[test]
fn crossings_against_closed_forms() {
    // lemniscate: f(ω) = f(ω + π) only at ω = π/2 (the origin)
    for (scale, a) in [(0.8, 0.3), (1e-3, 0.0), (1e4, 5.0)] {
        let c = crossings(&Path::Lemniscate { scale, a }, 1e-6 * (1.0 + scale));
        assert_eq!(c.len(), 1, "scale {scale}: {c:?}");
        assert!(
            (c[0].omega.0 - PI / 2.0).abs() < 1e-9 && (c[0].span - PI).abs() < 1e-9,
            "{c:?}"
        );
    }
    // Lissajous 3D: x = a cos(ω/2) = 0 at π, 3π, where y = 0 and z = −a_z
    for s in [1e-3, 1.0, 500.0] {
        let c = crossings(
            &Path::Lissajous3d {
                ax: 16.0 * s,
                ay: 6.0 * s,
                az: 2.0 * s,
            },
            1e-6 * (1.0 + s),
        );
        assert_eq!(c.len(), 1, "{s}: {c:?}");
        assert!((c[0].omega.0 - PI).abs() < 1e-9 && (c[0].omega.1 - 3.0 * PI).abs() < 1e-9);
        assert!((c[0].position[2] + 2.0 * s).abs() < 1e-9 * (1.0 + s));
    }
    // limaçon r = 1/2 + cos θ: its inner loop closes at the origin, where θ = 2π/3 and 4π/3
    let e = |s: &str| platoon::path::Expr::parse(s, &Default::default()).expect("parse");
    let p = Path::Expression {
        coords: vec![e("(0.5 + cos(w))*cos(w)"), e("(0.5 + cos(w))*sin(w)")],
        period: Some(2.0 * PI),
    };
    let c = crossings(&p, 1e-6);
    assert_eq!(c.len(), 1, "{c:?}");
    assert!((c[0].omega.0 - 2.0 * PI / 3.0).abs() < 1e-9 && (c[0].omega.1 - 4.0 * PI / 3.0).abs() < 1e-9);
}

#[test]
fn crossing_search_is_quasi_linear() {
    // a 10 000-waypoint ring samples 80 000 points; all pairs would be 3.2e9
    let n = WAYPOINTS_MAX;
    let pts: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [t.cos(), t.sin(), 0.0]
        })
        .collect();
    let p = Path::Spline(platoon::path::PeriodicSpline::new(&pts, 2, 2.0 * PI).expect("spline"));
    let t = Instant::now();
    assert!(crossings(&p, 1e-6).is_empty());
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
}
