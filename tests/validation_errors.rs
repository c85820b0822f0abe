//! One test per validation error of a world file: every message must name the file and
//! the field (or line and column) and, where relevant, what is allowed.
//!
//! Each bad world is [`BASE`] (a valid 2D circle with three robots) with exactly one
//! change. Structural errors go through `LoadOptions::parse` with `check(false)` and
//! the file name `bad.ron`; the paper's conditions (C1, C3, C4) through `load_world` on a real temporary file and
//! through `assess(&world).require()`. The CLI is exercised end to end at the bottom.

mod common;
use common::platoon;

use platoon::{assess, load_world, Error, LoadOptions};
use std::path::{Path, PathBuf};
use std::process::Output;

/// A valid world: the pool circle with three single integrators (as si-circle.ron).
const BASE: &str = r#"World(
    name: "base",
    path: Circle(radius: 0.8),
    robots: Explicit([
        (position: [1.5, -1.2], omega: 0.3),
        (position: [-1.4, 1.0], omega: 2.6),
        (position: [0.2, 1.7], omega: 1.4),
    ]),
    controller: Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7),
    estimator: Distributed(gamma1: 20.0, gamma2: 4.0, graph: Ring, leaders: [1]),
    target: (omega0: 0.0),
    time: (t_end: 60.0),
    metrics: (final_window_s: 5.0, tol_phi: 0.1, tol_omega_dot: 0.05),
)
"#;

const BAD: &str = "bad.ron";

/// BASE with the single occurrence of `from` replaced by `to`.
fn mutate(from: &str, to: &str) -> String {
    assert_eq!(
        BASE.matches(from).count(),
        1,
        "test bug: {from:?} must occur exactly once in BASE"
    );
    let out = BASE.replacen(from, to, 1);
    assert_ne!(out, BASE, "test bug: the mutation changes nothing");
    out
}

/// The line (1-based) of BASE holding `needle`.
fn base_line(needle: &str) -> usize {
    BASE.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("test bug: {needle:?} not in BASE"))
        + 1
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "the message does not contain {p:?}:\n  {msg}");
    }
    assert!(!msg.contains("panicked"), "the message looks like a panic:\n  {msg}");
}

/// `from` → `to` must fail validation as an `Invalid` error for `field`, with a message
/// starting "bad.ron: field: " and containing every part of `also`.
fn invalid(from: &str, to: &str, field: &str, also: &[&str]) -> String {
    let text = mutate(from, to);
    let err = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(BAD))
        .err()
        .unwrap_or_else(|| panic!("expected an error, the world was accepted:\n{text}"));
    let msg = err.to_string();
    match &err {
        Error::Invalid { path, field: f, .. } => {
            assert_eq!(path, Path::new(BAD), "{msg}");
            assert_eq!(f, field, "wrong field in: {msg}");
        }
        other => panic!("expected Error::Invalid for {field}, got {other:?}"),
    }
    assert!(
        msg.starts_with(&format!("{BAD}: {field}: ")),
        "the message must start with the file and the field:\n  {msg}"
    );
    assert_has(&msg, also);
    msg
}

/// `from` → `to` must fail to parse (RON or schema) with a message "bad.ron:LINE:COL: ..."
/// on line `line`, containing every part of `also`.
fn parse_fails(from: &str, to: &str, line: usize, also: &[&str]) -> String {
    let text = mutate(from, to);
    let err = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(BAD))
        .err()
        .unwrap_or_else(|| panic!("expected an error, the world was accepted:\n{text}"));
    let msg = err.to_string();
    match &err {
        Error::Parse { path, line: l, col, .. } => {
            assert_eq!(path, Path::new(BAD), "{msg}");
            assert_eq!(*l, line, "wrong line in: {msg}");
            assert!(*col >= 1, "column must be 1-based: {msg}");
            assert!(
                msg.starts_with(&format!("{BAD}:{line}:{col}: ")),
                "the message must start with file:line:column:\n  {msg}"
            );
        }
        other => panic!("expected Error::Parse, got {other:?}"),
    }
    assert_has(&msg, also);
    msg
}

/// Write `text` to a temporary bad.ron; the directory lives as long as the guard.
fn temp_world(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(BAD);
    std::fs::write(&path, text).expect("write temp world");
    (dir, path)
}

/// `from` → `to` parses but fails the paper's condition `name` on `field`: both
/// `load_world` and `assess(..).require()` must say so, naming the file.
fn condition_fails(from: &str, to: &str, name: &str, field: &str, also: &[&str]) -> String {
    let text = mutate(from, to);
    let (_dir, path) = temp_world(&text);
    let world = LoadOptions::new()
        .check(false)
        .load(&path)
        .expect("the world itself is well-formed");
    let a = assess(&world);
    assert!(!a.ok(), "assess accepted the world:\n{text}");
    let v = a.verdicts.iter().find(|v| !v.ok).expect("a failed verdict");
    assert_eq!(v.name, name, "wrong condition failed: {v:?}");
    assert_eq!(v.field, field, "wrong field: {v:?}");
    let req = a.require().expect_err("require() must fail").to_string();

    let err = load_world(&path, None).expect_err("load_world must refuse the world");
    let msg = err.to_string();
    assert_eq!(msg, req, "load_world and require() disagree");
    match &err {
        Error::Invalid { path: p, field: f, .. } => {
            assert_eq!(p, &path);
            assert_eq!(f, field);
        }
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
    assert!(
        msg.starts_with(&format!("{}: {field}: condition {name} fails: ", path.display())),
        "the message must name the file, the field and the condition:\n  {msg}"
    );
    assert_has(&msg, also);
    msg
}

// ------------------------------------------------------------------- the base world

#[test]
fn base_world_is_valid() {
    let w = LoadOptions::new()
        .check(false)
        .parse(BASE, Path::new(BAD))
        .expect("BASE parses");
    assert_eq!(w.len(), 3);
    assert_eq!(w.dim, 2);
    assert!(assess(&w).ok());
    let (_dir, path) = temp_world(BASE);
    load_world(&path, None).expect("BASE satisfies C1-C5");
}

// ------------------------------------------------------------------ controller radii

#[test]
fn safety_radius_equal_to_sensing_radius() {
    invalid(
        "safety_radius: 0.7",
        "safety_radius: 1.0",
        "controller.Dgvf.safety_radius",
        &["r = 1", "smaller than sensing_radius R = 1"],
    );
}

#[test]
fn safety_radius_above_sensing_radius() {
    invalid(
        "safety_radius: 0.7",
        "safety_radius: 1.5",
        "controller.Dgvf.safety_radius",
        &["r = 1.5", "smaller than sensing_radius R = 1"],
    );
}

#[test]
fn sensing_radius_zero() {
    invalid(
        "sensing_radius: 1.0",
        "sensing_radius: 0.0",
        "controller.Dgvf.sensing_radius",
        &["out of range"],
    );
}

#[test]
fn safety_radius_negative() {
    invalid(
        "safety_radius: 0.7",
        "safety_radius: -0.7",
        "controller.Dgvf.safety_radius",
        &["-0.7 is out of range", "1e-6 ≤ r ≤ 1000"],
    );
}

#[test]
fn fixed_ordering_safety_radius_above_sensing_radius() {
    invalid(
        "Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7)",
        "FixedOrdering(k: [3.5, 3.5], kc: 1.0, spacing: 0.8, graph: Chain, sensing_radius: 1.0, safety_radius: 1.2)",
        "controller.FixedOrdering.safety_radius",
        &["smaller than sensing_radius"],
    );
}

// --------------------------------------------------------------------------- gains

#[test]
fn gain_k_zero() {
    invalid(
        "k: [3.5, 3.5]",
        "k: [3.5, 0.0]",
        "controller.Dgvf.k[1]",
        &["out of range"],
    );
}

#[test]
fn gain_k_negative() {
    invalid(
        "k: [3.5, 3.5]",
        "k: [-3.5, 3.5]",
        "controller.Dgvf.k[0]",
        &["-3.5 is out of range", "1e-6 ≤ k ≤ 1000"],
    );
}

#[test]
fn gain_c_zero() {
    invalid("c: 2.0", "c: 0.0", "controller.Dgvf.c", &["out of range"]);
}

#[test]
fn gain_c_negative() {
    invalid(
        "c: 2.0",
        "c: -2.0",
        "controller.Dgvf.c",
        &["-2 is out of range", "1e-6 ≤ c ≤ 10000"],
    );
}

#[test]
fn gain_kc_zero() {
    invalid(
        "Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7)",
        "FixedOrdering(k: [3.5, 3.5], kc: 0.0, spacing: 0.8, graph: Chain, sensing_radius: 1.0, safety_radius: 0.7)",
        "controller.FixedOrdering.kc",
        &["out of range"],
    );
}

#[test]
fn fixed_ordering_k_negative() {
    invalid(
        "Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7)",
        "FixedOrdering(k: [3.5, -1.0], kc: 1.0, spacing: 0.8, graph: Chain, sensing_radius: 1.0, safety_radius: 0.7)",
        "controller.FixedOrdering.k[1]",
        &["out of range"],
    );
}

#[test]
fn gain_gamma1_zero() {
    invalid(
        "gamma1: 20.0",
        "gamma1: 0.0",
        "estimator.Distributed.gamma1",
        &["out of range"],
    );
}

#[test]
fn gain_gamma2_negative() {
    invalid(
        "gamma2: 4.0",
        "gamma2: -4.0",
        "estimator.Distributed.gamma2",
        &["-4 is out of range", "1e-6 ≤ γ₂ ≤ 1000"],
    );
}

// -------------------------------------------------------------------- C4: room on path

#[test]
fn c4_closed_path_period_cannot_hold_platoon() {
    // N·R = 3 · 1.0 = 3 > period 2.5
    condition_fails(
        "Circle(radius: 0.8)",
        "Circle(radius: 0.8, period: 2.5)",
        "C4",
        "path",
        &["period 2.5000", "N·R = 3·1 = 3.0000", "fewer robots"],
    );
}

#[test]
fn c4_expression_path_period_cannot_hold_platoon() {
    // The same circle as an expression with period 2π but ω scaled: f(w) = f(w + 2.5).
    condition_fails(
        "Circle(radius: 0.8)",
        r#"Expression(x: "0.8 * cos(2 * pi * w / 2.5)", y: "0.8 * sin(2 * pi * w / 2.5)", period: 2.5)"#,
        "C4",
        "path",
        &["cannot hold the platoon", "N·R"],
    );
}

// ------------------------------------------------------------------- C1: the start

#[test]
fn c1_two_omegas_within_safety_radius() {
    // |0.8 − 0.3| = 0.5 ≤ r = 0.7
    condition_fails(
        "omega: 2.6",
        "omega: 0.8",
        "C1",
        "robots.omega",
        &["robots 1 and 2", "≤ r = 0.7", "more than r apart"],
    );
}

#[test]
fn c1_two_omegas_equal() {
    condition_fails(
        "omega: 1.4",
        "omega: 0.3",
        "C1",
        "robots.omega",
        &["robots 1 and 3", "≤ r = 0.7"],
    );
}

#[test]
fn c1_two_robots_at_the_same_position() {
    condition_fails(
        "position: [0.2, 1.7]",
        "position: [1.5, -1.2]",
        "C1",
        "robots.position",
        &["robots 1 and 3", "same position"],
    );
}

// ------------------------------------------------------------ C3: estimator graph

#[test]
fn c3_component_without_leader_is_listed() {
    // Edges 1–2 and nothing for 3: robot 3 alone hears no leader.
    condition_fails(
        "graph: Ring, leaders: [1]",
        "graph: Edges([(1, 2)]), leaders: [1]",
        "C3",
        "estimator.Distributed.leaders",
        &["robots {3}", "no robot hears ω*", "add one of them to leaders"],
    );
}

#[test]
fn c3_two_robot_component_without_leader_is_listed() {
    // Edge 2–3 only, leader 1: the component {2, 3} hears nobody.
    condition_fails(
        "graph: Ring, leaders: [1]",
        "graph: Edges([(2, 3)]), leaders: [1]",
        "C3",
        "estimator.Distributed.leaders",
        &["robots {2, 3}", "no robot hears ω*"],
    );
}

#[test]
fn c3_no_leader_at_all() {
    condition_fails(
        "leaders: [1]",
        "leaders: []",
        "C3",
        "estimator.Distributed.leaders",
        &["robots {1, 2, 3}"],
    );
}

// -------------------------------------------------------------- expression paths

const EXPR_CIRCLE: &str = r#"Expression(x: "0.8 * cos(w)", y: "0.8 * sin(w)", period: 6.283185307179586)"#;

#[test]
fn expression_circle_is_valid() {
    let text = mutate("Circle(radius: 0.8)", EXPR_CIRCLE);
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(BAD))
        .expect("expression circle parses");
    assert!(assess(&w).ok());
}

#[test]
fn expression_x_does_not_parse() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * cos(w)", "0.8 * cos(w"),
        "path.Expression.x",
        &["\"0.8 * cos(w\"", "at column 12", "expected ')'"],
    );
}

#[test]
fn expression_y_does_not_parse() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * sin(w)", "0.8 * * sin(w)"),
        "path.Expression.y",
        &["at column 7", "unexpected '*'"],
    );
}

#[test]
fn expression_y_trailing_garbage() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * sin(w)", "0.8 * sin(w) w"),
        "path.Expression.y",
        &["at column 14", "unexpected 'w'"],
    );
}

#[test]
fn expression_unknown_name() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * sin(w)", "0.8 * sin(q)"),
        "path.Expression.y",
        &["at column 11", "unknown name 'q'", "known names: w, pi, e"],
    );
}

#[test]
fn expression_unknown_name_lists_params() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE
            .replace("0.8 * cos(w)", "rad * cos(w)")
            .replace("period:", r#"params: {"radius": 0.8}, period:"#),
        "path.Expression.x",
        &["at column 1", "unknown name 'rad'", "radius"],
    );
}

#[test]
fn expression_unknown_function() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * cos(w)", "0.8 * cosine(w)"),
        "path.Expression.x",
        &["at column 7", "unknown function 'cosine'", "allowed: sin cos"],
    );
}

#[test]
fn expression_non_smooth_function_refused() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * cos(w)", "0.8 * abs(cos(w))"),
        "path.Expression.x",
        &["unknown function 'abs'", "C²"],
    );
}

#[test]
fn expression_empty() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * cos(w)", ""),
        "path.Expression.x",
        &["at column 1", "expression ends"],
    );
}

#[test]
fn expression_reserved_param_name() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("period:", r#"params: {"pi": 3.0}, period:"#),
        "path.Expression.params.pi",
        &["reserved", "w, pi, e"],
    );
}

#[test]
fn expression_param_nan() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("period:", r#"params: {"a": NaN}, period:"#),
        "path.Expression.params.a",
        &["NaN is not a finite number"],
    );
}

#[test]
fn expression_period_does_not_close_the_path() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("period: 6.283185307179586", "period: 3.0"),
        "path.Expression.period",
        &["f(w + 3)", "not closed with this period"],
    );
}

#[test]
fn expression_period_zero() {
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("period: 6.283185307179586", "period: 0.0"),
        "path.Expression.period",
        &["must be > 0"],
    );
}

#[test]
fn expression_not_finite_on_the_path() {
    // ln(w) is -inf at w = 0.
    invalid(
        "Circle(radius: 0.8)",
        &EXPR_CIRCLE.replace("0.8 * cos(w)", "ln(w)"),
        "path.Expression.x",
        &["not finite at w = 0"],
    );
}

// ---------------------------------------------------------------- other paths

#[test]
fn circle_radius_zero() {
    invalid(
        "Circle(radius: 0.8)",
        "Circle(radius: 0.0)",
        "path.Circle.radius",
        &["must be > 0"],
    );
}

#[test]
fn circle_period_negative() {
    invalid(
        "Circle(radius: 0.8)",
        "Circle(radius: 0.8, period: -1.0)",
        "path.Circle.period",
        &["must be > 0"],
    );
}

#[test]
fn lemniscate_denominator_vanishes() {
    invalid(
        "Circle(radius: 0.8)",
        "Lemniscate(scale: 0.8, a: -1.0)",
        "path.Lemniscate.a",
        &["must be > −1"],
    );
}

#[test]
fn lissajous_axis_zero() {
    invalid(
        "Circle(radius: 0.8)",
        "Lissajous3d(ax: 0.0)",
        "path.Lissajous3d.ax",
        &["must be > 0"],
    );
}

#[test]
fn waypoints_too_few() {
    invalid(
        "Circle(radius: 0.8)",
        "Waypoints(points: [[0.0, 0.0], [1.0, 0.0]])",
        "path.Waypoints.points",
        &["at least 3 points, got 2"],
    );
}

#[test]
fn waypoints_empty() {
    invalid(
        "Circle(radius: 0.8)",
        "Waypoints(points: [])",
        "path.Waypoints.points",
        &["at least 3 points, got 0"],
    );
}

#[test]
fn waypoints_coincide() {
    invalid(
        "Circle(radius: 0.8)",
        "Waypoints(points: [[1.0, 0.0], [0.0, 1.0], [0.0, 1.0], [-1.0, 0.0]])",
        "path.Waypoints.points",
        &["waypoints 2 and 3 coincide"],
    );
}

#[test]
fn waypoints_wrong_dimension() {
    invalid(
        "Circle(radius: 0.8)",
        "Waypoints(points: [[1.0], [0.0], [-1.0]])",
        "path.Waypoints.points",
        &["2 or 3 coordinates"],
    );
}

#[test]
fn waypoints_mixed_dimension() {
    invalid(
        "Circle(radius: 0.8)",
        "Waypoints(points: [[1.0, 0.0], [0.0, 1.0, 0.5], [-1.0, 0.0]])",
        "path.Waypoints.points[1]",
        &["has 3 components; the path is 2-dimensional"],
    );
}

// ----------------------------------------------------------- NaN and inf anywhere

#[test]
fn nan_in_position() {
    invalid(
        "position: [-1.4, 1.0]",
        "position: [-1.4, NaN]",
        "robots.Explicit[1].position[1]",
        &["NaN is not a finite number"],
    );
}

#[test]
fn inf_in_position() {
    invalid(
        "position: [1.5, -1.2]",
        "position: [inf, -1.2]",
        "robots.Explicit[0].position[0]",
        &["inf is not a finite number"],
    );
}

#[test]
fn nan_in_omega() {
    invalid(
        "omega: 1.4",
        "omega: NaN",
        "robots.Explicit[2].omega",
        &["not a finite number"],
    );
}

#[test]
fn inf_in_gain_c() {
    invalid("c: 2.0", "c: inf", "controller.Dgvf.c", &["inf is not a finite number"]);
}

#[test]
fn nan_in_gain_k() {
    invalid(
        "k: [3.5, 3.5]",
        "k: [NaN, 3.5]",
        "controller.Dgvf.k[0]",
        &["NaN is not a finite number"],
    );
}

#[test]
fn negative_inf_in_gain_k() {
    invalid(
        "k: [3.5, 3.5]",
        "k: [3.5, -inf]",
        "controller.Dgvf.k[1]",
        &["-inf is not a finite number"],
    );
}

#[test]
fn inf_in_sensing_radius() {
    invalid(
        "sensing_radius: 1.0",
        "sensing_radius: inf",
        "controller.Dgvf.sensing_radius",
        &["inf is not a finite number"],
    );
}

#[test]
fn nan_in_gamma1() {
    invalid(
        "gamma1: 20.0",
        "gamma1: NaN",
        "estimator.Distributed.gamma1",
        &["NaN is not a finite number"],
    );
}

#[test]
fn nan_in_circle_radius() {
    invalid(
        "Circle(radius: 0.8)",
        "Circle(radius: NaN)",
        "path.Circle.radius",
        &["NaN is not a finite number"],
    );
}

#[test]
fn inf_in_circle_center() {
    invalid(
        "Circle(radius: 0.8)",
        "Circle(radius: 0.8, center: (0.0, inf))",
        "path.Circle.center.1",
        &["inf is not a finite number"],
    );
}

#[test]
fn nan_in_target_omega0() {
    invalid(
        "target: (omega0: 0.0)",
        "target: (omega0: NaN)",
        "target.omega0",
        &["NaN is not a finite number"],
    );
}

#[test]
fn inf_in_t_end() {
    invalid(
        "t_end: 60.0",
        "t_end: inf",
        "time.t_end",
        &["inf is not a finite number"],
    );
}

#[test]
fn nan_in_tol_phi() {
    invalid(
        "tol_phi: 0.1",
        "tol_phi: NaN",
        "metrics.tol_phi",
        &["NaN is not a finite number"],
    );
}

#[test]
fn nan_in_disturbance() {
    invalid(
        "    time:",
        "    disturbances: [(kind: Constant([0.1, NaN]))],\n    time:",
        "disturbances[0].kind.Constant[1]",
        &["NaN is not a finite number"],
    );
}

#[test]
fn inf_in_breakdown_time() {
    invalid(
        "    time:",
        "    events: [Breakdown(t: inf, robots: [2])],\n    time:",
        "events[0].Breakdown.t",
        &["inf is not a finite number"],
    );
}

// ------------------------------------------------------------- RON and schema errors

#[test]
fn malformed_ron_carries_line_and_column() {
    // A missing comma between two fields of the controller.
    let line = base_line("controller: Dgvf");
    parse_fails("c: 2.0,", "c: 2.0", line, &[]);
}

#[test]
fn malformed_ron_unclosed_list() {
    let line = base_line("controller: Dgvf");
    parse_fails("k: [3.5, 3.5]", "k: [3.5, 3.5", line, &[]);
}

#[test]
fn malformed_ron_string_for_number() {
    let line = base_line("time: (t_end");
    parse_fails("t_end: 60.0", "t_end: \"sixty\"", line, &[]);
}

#[test]
fn unknown_top_level_field_is_named() {
    let line = base_line("name: \"base\"");
    parse_fails(
        "name: \"base\",",
        "name: \"base\",\n    colour: \"red\",",
        line + 1,
        &["colour"],
    );
}

#[test]
fn unknown_controller_field_is_named() {
    let line = base_line("controller: Dgvf");
    parse_fails("c: 2.0,", "c: 2.0, gain: 1.0,", line, &["gain"]);
}

#[test]
fn unknown_time_field_is_named() {
    let line = base_line("time: (t_end");
    parse_fails("t_end: 60.0", "t_end: 60.0, dt: 0.01", line, &["dt"]);
}

#[test]
fn unknown_path_variant_is_named() {
    let line = base_line("path: Circle");
    parse_fails(
        "Circle(radius: 0.8)",
        "Square(side: 0.8)",
        line,
        &[
            "Square",
            "Circle",
            "Lemniscate",
            "Lissajous3d",
            "Expression",
            "Waypoints",
        ],
    );
}

#[test]
fn unknown_graph_variant_is_named() {
    let line = base_line("estimator: Distributed");
    parse_fails("graph: Ring", "graph: Star", line, &["Star"]);
}

#[test]
fn missing_required_field_is_named() {
    let line = base_line("controller: Dgvf");
    parse_fails("c: 2.0, ", "", line, &["c"]);
}

#[test]
fn missing_file_names_the_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("no-such-world.ron");
    let err = load_world(&path, None).expect_err("a missing file must be an error");
    let msg = err.to_string();
    assert!(matches!(err, Error::Read { .. }), "{err:?}");
    assert!(msg.starts_with(&format!("{}: cannot read: ", path.display())), "{msg}");
    let err = LoadOptions::new()
        .check(false)
        .load(&path)
        .expect_err("a missing file must be an error");
    assert!(err.to_string().contains("no-such-world.ron"), "{err}");
}

// ------------------------------------------------------------- robot ids in range

#[test]
fn leader_id_out_of_range() {
    invalid(
        "leaders: [1]",
        "leaders: [4]",
        "estimator.Distributed.leaders[0]",
        &["robot id 4 is out of range; ids run from 1 to 3"],
    );
}

#[test]
fn leader_id_zero() {
    invalid(
        "leaders: [1]",
        "leaders: [0]",
        "estimator.Distributed.leaders[0]",
        &["robot id 0 is out of range; ids run from 1 to 3"],
    );
}

#[test]
fn breakdown_robot_id_out_of_range() {
    invalid(
        "    time:",
        "    events: [Breakdown(t: 2.0, robots: [2, 4])],\n    time:",
        "events[0].Breakdown.robots[1]",
        &["robot id 4 is out of range; ids run from 1 to 3"],
    );
}

#[test]
fn breakdown_time_negative() {
    invalid(
        "    time:",
        "    events: [Breakdown(t: -1.0, robots: [2])],\n    time:",
        "events[0].Breakdown.t",
        &["out of range"],
    );
}

#[test]
fn estimator_edge_id_out_of_range() {
    invalid(
        "graph: Ring",
        "graph: Edges([(1, 2), (3, 7)])",
        "estimator.Distributed.graph.Edges[1]",
        &["robot id 7 is out of range; ids run from 1 to 3"],
    );
}

#[test]
fn estimator_edge_self_loop() {
    invalid(
        "graph: Ring",
        "graph: Edges([(1, 2), (2, 2)])",
        "estimator.Distributed.graph.Edges[1]",
        &["self-loop on robot 2"],
    );
}

#[test]
fn fixed_ordering_edge_id_out_of_range() {
    invalid(
        "Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7)",
        "FixedOrdering(k: [3.5, 3.5], kc: 1.0, spacing: 0.8, graph: Edges([(0, 1)]), sensing_radius: 1.0, safety_radius: 0.7)",
        "controller.FixedOrdering.graph.Edges[0]",
        &["robot id 0 is out of range; ids run from 1 to 3"],
    );
}

#[test]
fn disturbance_robot_id_out_of_range() {
    invalid(
        "    time:",
        "    disturbances: [(robots: Only([5]), kind: Constant([0.1, 0.1]))],\n    time:",
        "disturbances[0].robots.Only[0]",
        &["robot id 5 is out of range; ids run from 1 to 3"],
    );
}

// --------------------------------------------------------------- vector lengths

#[test]
fn gain_vector_too_short_for_3d_path() {
    // The path becomes 3D; k keeps 2 entries (k is checked before the positions).
    invalid(
        "Circle(radius: 0.8)",
        r#"Expression(x: "0.8 * cos(w)", y: "0.8 * sin(w)", z: "0.1 * sin(w)", period: 6.283185307179586)"#,
        "controller.Dgvf.k",
        &["has 2 components; the path is 3-dimensional"],
    );
}

#[test]
fn gain_vector_too_long_for_2d_path() {
    invalid(
        "k: [3.5, 3.5]",
        "k: [3.5, 3.5, 3.5]",
        "controller.Dgvf.k",
        &["has 3 components; the path is 2-dimensional"],
    );
}

#[test]
fn position_too_short() {
    invalid(
        "position: [0.2, 1.7]",
        "position: [0.2]",
        "robots.Explicit[2].position",
        &["has 1 components; the path is 2-dimensional"],
    );
}

#[test]
fn disturbance_vector_wrong_length() {
    invalid(
        "    time:",
        "    disturbances: [(kind: Sinusoid(amplitude: [0.1, 0.1, 0.1], frequency_hz: 0.5))],\n    time:",
        "disturbances[0].kind.Sinusoid.amplitude",
        &["has 3 components; the path is 2-dimensional"],
    );
}

#[test]
fn disturbance_frequency_negative() {
    invalid(
        "    time:",
        "    disturbances: [(kind: Sinusoid(amplitude: [0.1, 0.1], frequency_hz: -0.5))],\n    time:",
        "disturbances[0].kind.Sinusoid.frequency_hz",
        &["out of range"],
    );
}

// ------------------------------------------------------------------ robots

#[test]
fn explicit_robots_empty() {
    invalid(
        &explicit_block(),
        "robots: Explicit([])",
        "robots.Explicit",
        &["at least one robot"],
    );
}

const RANDOM: &str =
    "robots: Random(count: 3, box_min: [-1.8, -1.8], box_max: [1.8, 1.8], omega_min: 0.0, omega_max: 4.0)";

fn explicit_block() -> String {
    let start = BASE.find("robots: Explicit(").expect("test bug");
    let len = BASE[start..].find("]),").expect("test bug") + "]),".len() - 1;
    BASE[start..start + len].to_string()
}

#[test]
fn random_robots_are_valid() {
    let text = mutate(&explicit_block(), RANDOM);
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(BAD))
        .expect("random start parses");
    assert_eq!(w.len(), 3);
    assert!(assess(&w).ok());
}

#[test]
fn random_count_zero() {
    invalid(
        &explicit_block(),
        &RANDOM.replace("count: 3", "count: 0"),
        "robots.Random.count",
        &["must be ≥ 1"],
    );
}

#[test]
fn random_box_inverted() {
    invalid(
        &explicit_block(),
        &RANDOM.replace("box_max: [1.8, 1.8]", "box_max: [1.8, -2.0]"),
        "robots.Random.box_max[1]",
        &["-2 is below box_min -1.8"],
    );
}

#[test]
fn random_min_gap_not_above_safety_radius() {
    invalid(
        &explicit_block(),
        &RANDOM.replace("omega_max: 4.0", "omega_max: 4.0, min_gap: 0.7"),
        "robots.Random.min_gap",
        &["must exceed the safety radius r = 0.7", "C1"],
    );
}

#[test]
fn random_omega_span_too_small() {
    // 3 robots 0.77 apart need a span of 1.54.
    invalid(
        &explicit_block(),
        &RANDOM.replace("omega_max: 4.0", "omega_max: 1.0"),
        "robots.Random.omega_max",
        &["[0, 1] cannot hold 3 robots", "C1"],
    );
}

#[test]
fn random_box_wrong_length() {
    invalid(
        &explicit_block(),
        &RANDOM.replace("box_min: [-1.8, -1.8]", "box_min: [-1.8, -1.8, -1.8]"),
        "robots.Random.box_min",
        &["has 3 components; the path is 2-dimensional"],
    );
}

// ------------------------------------------------------------ time and metrics

#[test]
fn final_window_longer_than_t_end() {
    invalid(
        "final_window_s: 5.0",
        "final_window_s: 70.0",
        "metrics.final_window_s",
        &["70 exceeds time.t_end = 60"],
    );
}

#[test]
fn t_end_zero() {
    invalid("t_end: 60.0", "t_end: 0.0", "time.t_end", &["out of range"]);
}

#[test]
fn rtol_zero() {
    invalid("t_end: 60.0", "t_end: 60.0, rtol: 0.0", "time.rtol", &["out of range"]);
}

#[test]
fn max_step_negative() {
    invalid(
        "t_end: 60.0",
        "t_end: 60.0, max_step: -0.1",
        "time.max_step",
        &["out of range"],
    );
}

#[test]
fn sample_rate_zero() {
    invalid(
        "t_end: 60.0",
        "t_end: 60.0, sample_rate_hz: 0.0",
        "time.sample_rate_hz",
        &["out of range"],
    );
}

#[test]
fn sample_count_beyond_memory() {
    // 60 s at 1 GHz asks for 6·10¹⁰ samples (trajectory times alone: 480 GB).
    let text = mutate("t_end: 60.0", "t_end: 60.0, sample_rate_hz: 1e9");
    let err = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(BAD))
        .expect_err("a world asking for 6e10 samples must be rejected");
    let msg = err.to_string();
    match &err {
        Error::Invalid { field, .. } => assert!(field.starts_with("time."), "{msg}"),
        other => panic!("expected Error::Invalid on a time field, got {other:?}"),
    }
    assert!(msg.starts_with(&format!("{BAD}: time.")), "{msg}");
    assert_has(&msg, &["sample"]);
}

#[test]
fn min_speed_negative() {
    invalid(
        "tol_omega_dot: 0.05",
        "tol_omega_dot: 0.05, min_speed: -0.5",
        "metrics.min_speed",
        &["out of range"],
    );
}

#[test]
fn tol_omega_dot_zero() {
    invalid(
        "tol_omega_dot: 0.05",
        "tol_omega_dot: 0.0",
        "metrics.tol_omega_dot",
        &["out of range"],
    );
}

// ------------------------------------------------------------------ the CLI

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// stderr is exactly one line "error: ..." containing `parts`, with no panic text.
fn assert_one_line_error(out: &Output, parts: &[&str]) {
    let err = text(&out.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "stderr looks like a panic:\n{err}"
    );
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "stderr must be one line:\n{err}");
    assert!(lines[0].starts_with("error: "), "stderr:\n{err}");
    for p in parts {
        assert!(lines[0].contains(p), "stderr lacks {p:?}:\n{err}");
    }
}

#[test]
fn cli_check_invalid_field_exits_1_and_names_the_field() {
    let (_dir, path) = temp_world(&mutate("c: 2.0", "c: 0.0"));
    let out = platoon(&["check", path.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert_one_line_error(&out, &[BAD, "controller.Dgvf.c", "out of range"]);
}

#[test]
fn cli_check_failed_condition_exits_1_and_names_the_field() {
    let (_dir, path) = temp_world(&mutate("omega: 2.6", "omega: 0.8"));
    let out = platoon(&["check", path.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let so = text(&out.stdout);
    assert!(so.contains("C1 FAIL"), "{so}");
    assert!(so.contains("[robots.omega]"), "{so}");
    assert!(so.contains("valid: no"), "{so}");
    assert!(!text(&out.stderr).contains("panicked"));
}

#[test]
fn cli_check_malformed_exits_1_with_line_and_column() {
    let (_dir, path) = temp_world(&mutate("c: 2.0,", "c: 2.0"));
    let out = platoon(&["check", path.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let line = base_line("controller: Dgvf");
    assert_one_line_error(&out, &[&format!("{BAD}:{line}:")]);
}

#[test]
fn cli_run_missing_file_exits_2() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("no-such-world.ron");
    let out = platoon(&["run", path.to_str().expect("utf-8 path"), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert_one_line_error(&out, &["no-such-world.ron", "cannot read"]);
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
}

#[test]
fn cli_run_malformed_file_exits_2() {
    let (_dir, path) = temp_world(&mutate("c: 2.0,", "c: 2.0"));
    let out = platoon(&["run", path.to_str().expect("utf-8 path"), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let line = base_line("controller: Dgvf");
    assert_one_line_error(&out, &[&format!("{BAD}:{line}:")]);
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
}

#[test]
fn cli_run_invalid_field_exits_2() {
    let (_dir, path) = temp_world(&mutate("gamma1: 20.0", "gamma1: NaN"));
    let out = platoon(&["run", path.to_str().expect("utf-8 path"), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert_one_line_error(&out, &[BAD, "estimator.Distributed.gamma1", "not a finite"]);
}

#[test]
fn cli_run_failed_condition_exits_2() {
    let (_dir, path) = temp_world(&mutate("graph: Ring", "graph: Edges([(2, 3)])"));
    let out = platoon(&["run", path.to_str().expect("utf-8 path"), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert_one_line_error(&out, &[BAD, "estimator.Distributed.leaders", "C3", "robots {2, 3}"]);
}

#[test]
fn cli_check_si_circle_exits_0() {
    let out = platoon(&["check", "worlds/si-circle.ron"]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(text(&out.stdout).contains("valid: yes"));
}

#[test]
fn cli_check_and_run_example_exit_0() {
    let out = platoon(&["check", "worlds/example.ron"]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let out = platoon(&["run", "worlds/example.ron", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(text(&out.stdout).contains("spontaneous-ordering platoon"));
}

#[test]
fn cli_run_help_lists_options() {
    let out = platoon(&["run", "--help"]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let help = text(&out.stdout);
    for opt in ["--out", "--json", "--seed", "--quiet"] {
        assert!(help.contains(opt), "run --help lacks {opt}:\n{help}");
    }
}
