//! One test per bad input of a pool world (SPEC §3): the vessel file it refers to, the
//! `plant: Pool(...)` block, and the currents (including a CSV grid). Every message
//! must name the file and the field (or line and column) and say what is allowed.
//!
//! Each case writes a real temporary directory holding `world.ron`, `vessel.ron` and,
//! where needed, `current.csv`, so the world's relative paths resolve exactly as they do
//! for users. The world is [`WORLD`] (the paper's pool circle) and the vessel [`VESSEL`]
//! (HUSTER-0.3), each with exactly one change.

mod common;
use common::platoon;

use platoon::{load_world, Error, LoadOptions};
use std::path::{Path, PathBuf};

/// A valid pool world (as worlds/pool-circle.ron) whose vessel is `vessel.ron` next to it.
const WORLD: &str = r#"World(
    name: "pool-base",
    path: Circle(radius: 0.8),
    robots: Explicit([
        (position: [1.3, -1.1], omega: 2.4, heading: 1.6),
        (position: [-1.4, 0.9], omega: 0.2, heading: -0.5),
        (position: [0.2, 1.5], omega: 1.3, heading: 3.0),
    ]),
    controller: Dgvf(k: [3.5, 3.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7),
    estimator: Distributed(gamma1: 20.0, gamma2: 4.0, graph: Ring, leaders: [1]),
    target: (omega0: 0.0),
    time: (t_end: 60.0),
    metrics: (final_window_s: 5.0, tol_phi: 0.1, tol_omega_dot: 0.05),
    plant: Pool(
        vessel: "vessel.ron",
        size: (4.0, 4.0),
        physics_hz: 200.0,
        guidance_hz: 10.0,
        mocap: (position_noise_m: 0.002, heading_noise_rad: 0.01, latency_s: 0.02),
    ),
)
"#;

/// A valid vessel (the values of vessels/huster-0.3.ron, without its comments).
const VESSEL: &str = r#"Vessel(
    name: "HUSTER-0.3",
    hull: Box(length: 0.30, width: 0.12, height: 0.06),
    mass: 1.0,
    yaw_inertia: 0.0087,
    model: (
        l1: -1.0,
        l2: 1.636,
        l3: 0.909,
        l4: -1.25,
        l5: 76.9,
        l6: -3.333,
        l7: -0.611,
    ),
    thrusters: (
        lateral_offset: 0.045,
        min_thrust: -0.5,
        max_thrust: 1.0,
        time_constant: 0.05,
    ),
    tracker: (
        surge_rate: 2.5,
        yaw_rate_rate: 8.0,
        heading_gain: 2.5,
        max_surge: 1.2,
        max_yaw_rate: 3.0,
    ),
)
"#;

/// A valid 3 × 2 current grid.
const CSV: &str = "x,y,vx,vy\n-2,-2,0.01,0\n0,-2,0.02,0\n2,-2,0.03,0\n-2,2,0.01,0.01\n0,2,0.02,0.01\n2,2,0.03,0.01\n";

/// Where the world refers to a Grid current (inserted by [`with_grid`]).
const GRID_LINE: &str = "guidance_hz: 10.0,\n        currents: [Grid(file: \"current.csv\")],";

/// `text` with each `(from, to)` applied; every `from` must occur exactly once.
fn mutate(text: &str, changes: &[(&str, &str)]) -> String {
    let mut out = text.to_string();
    for (from, to) in changes {
        assert_eq!(
            out.matches(from).count(),
            1,
            "test bug: {from:?} must occur exactly once in\n{out}"
        );
        out = out.replacen(from, to, 1);
    }
    assert!(
        changes.is_empty() || out != text,
        "test bug: the mutation changes nothing"
    );
    out
}

/// The line (1-based) of `text` holding `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("test bug: {needle:?} not in the text"))
        + 1
}

/// A temporary directory with `world.ron`, `vessel.ron` and (if given) `current.csv`.
struct Case {
    _dir: tempfile::TempDir,
    world: PathBuf,
    vessel: PathBuf,
    csv: PathBuf,
}

fn case(world: &str, vessel: &str, csv: Option<&str>) -> Case {
    let dir = tempfile::tempdir().expect("temp dir");
    let (w, v, c) = (
        dir.path().join("world.ron"),
        dir.path().join("vessel.ron"),
        dir.path().join("current.csv"),
    );
    std::fs::write(&w, world).expect("write world");
    std::fs::write(&v, vessel).expect("write vessel");
    if let Some(text) = csv {
        std::fs::write(&c, text).expect("write csv");
    }
    Case {
        _dir: dir,
        world: w,
        vessel: v,
        csv: c,
    }
}

/// The base world with one vessel change.
fn bad_vessel(from: &str, to: &str) -> Case {
    case(WORLD, &mutate(VESSEL, &[(from, to)]), None)
}

/// The base world with changes, the base vessel.
fn bad_world(changes: &[(&str, &str)]) -> Case {
    case(&mutate(WORLD, changes), VESSEL, None)
}

/// The base world with a Grid current reading `csv`.
fn with_grid(csv: &str) -> Case {
    case(&mutate(WORLD, &[("guidance_hz: 10.0,", GRID_LINE)]), VESSEL, Some(csv))
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "the message does not contain {p:?}:\n  {msg}");
    }
    assert!(!msg.contains("panicked"), "the message looks like a panic:\n  {msg}");
}

/// Loading the case's world must fail; `load_world` and an unchecked load must agree.
fn load_err(c: &Case) -> Error {
    let err = load_world(&c.world, None)
        .err()
        .unwrap_or_else(|| panic!("expected an error, the world was accepted"));
    let unchecked = LoadOptions::new()
        .check(false)
        .load(&c.world)
        .err()
        .unwrap_or_else(|| panic!("the unchecked load accepted what load_world refused: {err}"));
    assert_eq!(err.to_string(), unchecked.to_string());
    println!("{err}");
    err
}

/// An `Invalid` error of `file`, field `field`, message "FILE: FIELD: ..." containing `also`.
fn assert_invalid(err: &Error, file: &Path, field: &str, also: &[&str]) -> String {
    let msg = err.to_string();
    match err {
        Error::Invalid { path, field: f, .. } => {
            assert_eq!(path, file, "wrong file in: {msg}");
            assert_eq!(f, field, "wrong field in: {msg}");
        }
        other => panic!("expected Error::Invalid for {field}, got {other:?}"),
    }
    let prefix = format!("{}: {field}: ", file.display());
    assert!(
        msg.starts_with(&prefix),
        "the message must start with {prefix:?}:\n  {msg}"
    );
    assert_has(&msg, also);
    msg
}

/// A `Parse` error "FILE:LINE:COL: ..." of `file` on `line`, containing `also`.
fn assert_parse(err: &Error, file: &Path, line: usize, also: &[&str]) -> String {
    let msg = err.to_string();
    match err {
        Error::Parse { path, line: l, col, .. } => {
            assert_eq!(path, file, "wrong file in: {msg}");
            assert_eq!(*l, line, "wrong line in: {msg}");
            assert!(*col >= 1, "the column must be 1-based: {msg}");
            let prefix = format!("{}:{line}:{col}: ", file.display());
            assert!(
                msg.starts_with(&prefix),
                "the message must start with {prefix:?}:\n  {msg}"
            );
        }
        other => panic!("expected Error::Parse, got {other:?}"),
    }
    assert_has(&msg, also);
    msg
}

/// A `Read` error naming `file`.
fn assert_read(err: &Error, file: &Path) -> String {
    let msg = err.to_string();
    match err {
        Error::Read { path, .. } => assert_eq!(path, file, "wrong file in: {msg}"),
        other => panic!("expected Error::Read, got {other:?}"),
    }
    assert!(msg.starts_with(&format!("{}: cannot read: ", file.display())), "{msg}");
    assert_has(&msg, &[]);
    msg
}

// ------------------------------------------------------------ positive controls

#[test]
fn base_pool_world_is_valid() {
    let c = case(WORLD, VESSEL, None);
    let w = load_world(&c.world, None).expect("the base pool world must load");
    match &w.plant {
        platoon::world::Plant::Pool(p) => {
            assert_eq!(p.vessel.source, c.vessel);
            assert_eq!(p.rates.guidance_every, 20);
        }
        other => panic!("expected a pool plant, got {other:?}"),
    }
}

#[test]
fn base_pool_world_with_a_grid_current_and_a_vortex_is_valid() {
    let c = with_grid(CSV);
    load_world(&c.world, None).expect("a valid grid current must load");
    let c = bad_world(&[(
        "guidance_hz: 10.0,",
        "guidance_hz: 10.0,\n        currents: [Vortex(center: (0.0, 0.0), circulation: 0.05, core_radius: 0.5)],",
    )]);
    load_world(&c.world, None).expect("a valid vortex must load");
}

// ------------------------------------------------------------ the vessel file

#[test]
fn vessel_l1_zero_is_unstable() {
    let c = bad_vessel("l1: -1.0", "l1: 0.0");
    assert_invalid(&load_err(&c), &c.vessel, "model.l1", &["unstable", "must be < 0"]);
}

#[test]
fn vessel_l1_positive_is_unstable() {
    let c = bad_vessel("l1: -1.0", "l1: 0.3");
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "model.l1",
        &["0.3", "unstable", "must be < 0"],
    );
}

#[test]
fn vessel_l4_zero_is_unstable() {
    let c = bad_vessel("l4: -1.25", "l4: 0.0");
    assert_invalid(&load_err(&c), &c.vessel, "model.l4", &["unstable", "must be < 0"]);
}

#[test]
fn vessel_l4_positive_is_unstable() {
    let c = bad_vessel("l4: -1.25", "l4: 1.25");
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "model.l4",
        &["1.25", "unstable", "must be < 0"],
    );
}

#[test]
fn vessel_l6_zero_is_unstable() {
    let c = bad_vessel("l6: -3.333", "l6: 0.0");
    assert_invalid(&load_err(&c), &c.vessel, "model.l6", &["unstable", "must be < 0"]);
}

#[test]
fn vessel_l6_positive_is_unstable() {
    let c = bad_vessel("l6: -3.333", "l6: 3.333");
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "model.l6",
        &["3.333", "unstable", "must be < 0"],
    );
}

#[test]
fn vessel_mass_zero() {
    let c = bad_vessel("mass: 1.0", "mass: 0.0");
    assert_invalid(&load_err(&c), &c.vessel, "mass", &["out of range"]);
}

#[test]
fn vessel_mass_negative() {
    let c = bad_vessel("mass: 1.0", "mass: -1.0");
    assert_invalid(&load_err(&c), &c.vessel, "mass", &["-1", "out of range"]);
}

#[test]
fn vessel_yaw_inertia_zero() {
    let c = bad_vessel("yaw_inertia: 0.0087", "yaw_inertia: 0.0");
    assert_invalid(&load_err(&c), &c.vessel, "yaw_inertia", &["out of range"]);
}

#[test]
fn vessel_yaw_inertia_negative() {
    let c = bad_vessel("yaw_inertia: 0.0087", "yaw_inertia: -0.0087");
    assert_invalid(&load_err(&c), &c.vessel, "yaw_inertia", &["-0.0087", "out of range"]);
}

#[test]
fn vessel_thrust_limits_equal() {
    let c = bad_vessel("min_thrust: -0.5", "min_thrust: 1.0");
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "thrusters.min_thrust",
        &["must be below max_thrust = 1", "wrong order"],
    );
}

#[test]
fn vessel_thrust_limits_in_the_wrong_order() {
    let c = case(
        WORLD,
        &mutate(
            VESSEL,
            &[
                ("min_thrust: -0.5", "min_thrust: 1.0"),
                ("max_thrust: 1.0", "max_thrust: 0.5"),
            ],
        ),
        None,
    );
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "thrusters.min_thrust",
        &["1 must be below max_thrust = 0.5", "wrong order"],
    );
}

#[test]
fn vessel_motor_time_constant_negative() {
    let c = bad_vessel("time_constant: 0.05", "time_constant: -0.05");
    assert_invalid(
        &load_err(&c),
        &c.vessel,
        "thrusters.time_constant",
        &["-0.05", "must be ≥ 0"],
    );
}

#[test]
fn vessel_unknown_field_is_rejected_by_name() {
    let c = bad_vessel("mass: 1.0,", "mass: 1.0,\n    colour: \"red\",");
    let line = line_of(
        &mutate(VESSEL, &[("mass: 1.0,", "mass: 1.0,\n    colour: \"red\",")]),
        "colour",
    );
    let msg = assert_parse(&load_err(&c), &c.vessel, line, &["colour"]);
    // and it lists what is allowed
    assert_has(&msg, &["yaw_inertia"]);
}

#[test]
fn vessel_unknown_model_field_is_rejected_by_name() {
    let c = bad_vessel("l7: -0.611,", "l7: -0.611,\n        l8: 0.0,");
    let line = line_of(
        &mutate(VESSEL, &[("l7: -0.611,", "l7: -0.611,\n        l8: 0.0,")]),
        "l8",
    );
    assert_parse(&load_err(&c), &c.vessel, line, &["l8"]);
}

#[test]
fn vessel_malformed_ron_gives_line_and_column() {
    // a missing comma after `mass: 1.0`: the error is where the next field starts
    let c = bad_vessel("mass: 1.0,", "mass: 1.0");
    assert_parse(&load_err(&c), &c.vessel, line_of(VESSEL, "yaw_inertia"), &[]);
}

#[test]
fn vessel_malformed_ron_unclosed_gives_line_and_column() {
    let c = bad_vessel("max_yaw_rate: 3.0,\n    ),\n)", "max_yaw_rate: 3.0,\n    ),\n");
    let err = load_err(&c);
    match &err {
        Error::Parse { path, line, .. } => {
            assert_eq!(path, &c.vessel, "{err}");
            assert!(*line >= line_of(VESSEL, "max_yaw_rate"), "{err}");
        }
        other => panic!("expected Error::Parse, got {other:?}"),
    }
}

#[test]
fn vessel_file_missing_names_the_path() {
    let c = bad_world(&[("vessel: \"vessel.ron\"", "vessel: \"no-such-vessel.ron\"")]);
    let missing = c.world.parent().unwrap().join("no-such-vessel.ron");
    let msg = assert_read(&load_err(&c), &missing);
    assert_has(&msg, &["no-such-vessel.ron"]);
}

#[test]
fn vessel_is_resolved_relative_to_the_world_file() {
    // the same vessel file one directory up, referred to as ../vessel.ron
    let dir = tempfile::tempdir().expect("temp dir");
    let sub = dir.path().join("worlds");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(
        dir.path().join("vessel.ron"),
        mutate(VESSEL, &[("l4: -1.25", "l4: 2.0")]),
    )
    .unwrap();
    let world = sub.join("world.ron");
    std::fs::write(&world, mutate(WORLD, &[("\"vessel.ron\"", "\"../vessel.ron\"")])).unwrap();
    let err = load_world(&world, None).unwrap_err();
    assert_invalid(&err, &sub.join("../vessel.ron"), "model.l4", &["unstable"]);
}

// ------------------------------------------------------------ vessel_overrides

#[test]
fn vessel_override_mass_negative_names_the_world() {
    let c = bad_world(&[(
        "vessel: \"vessel.ron\",",
        "vessel: \"vessel.ron\",\n        vessel_overrides: (mass: -2.0),",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.vessel_overrides.mass",
        &["-2", "out of range"],
    );
}

#[test]
fn vessel_override_unstable_model_names_the_world() {
    let c = bad_world(&[(
        "vessel: \"vessel.ron\",",
        "vessel: \"vessel.ron\",\n        vessel_overrides: (model: (l1: -1.0, l2: 1.6, l3: 0.9, l4: -1.2, l5: 77.0, l6: 0.5, l7: -0.6)),",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.vessel_overrides.model.l6",
        &["0.5", "unstable", "must be < 0"],
    );
}

#[test]
fn vessel_override_thrusters_wrong_order_names_the_world() {
    let c = bad_world(&[(
        "vessel: \"vessel.ron\",",
        "vessel: \"vessel.ron\",\n        vessel_overrides: (thrusters: (lateral_offset: 0.045, min_thrust: 2.0, max_thrust: 1.0, time_constant: 0.05)),",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.vessel_overrides.thrusters.min_thrust",
        &["must be below max_thrust = 1"],
    );
}

#[test]
fn vessel_override_unknown_field_is_rejected_by_name() {
    let text = mutate(
        WORLD,
        &[(
            "vessel: \"vessel.ron\",",
            "vessel: \"vessel.ron\",\n        vessel_overrides: (colour: 1.0),",
        )],
    );
    let c = case(&text, VESSEL, None);
    assert_parse(&load_err(&c), &c.world, line_of(&text, "colour"), &["colour", "mass"]);
}

// ------------------------------------------------------------ plant.Pool rates

#[test]
fn physics_step_longer_than_the_guidance_period() {
    let c = bad_world(&[("physics_hz: 200.0", "physics_hz: 5.0")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.physics_hz",
        &["longer than the guidance period", "at least as fast as guidance"],
    );
}

#[test]
fn guidance_hz_does_not_divide_physics_hz() {
    let c = bad_world(&[("guidance_hz: 10.0", "guidance_hz: 30.0")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.guidance_hz",
        &[
            "30 Hz does not divide physics_hz = 200 Hz",
            "whole number of physics steps",
        ],
    );
}

#[test]
fn physics_hz_zero() {
    let c = bad_world(&[("physics_hz: 200.0", "physics_hz: 0.0")]);
    assert_invalid(&load_err(&c), &c.world, "plant.Pool.physics_hz", &["out of range"]);
}

// ------------------------------------------------------------ geometry at the start

#[test]
fn hull_larger_than_the_pool() {
    let c = bad_world(&[("size: (4.0, 4.0)", "size: (0.25, 0.25)")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.size",
        &["the hull (0.300 × 0.120 m) does not fit in the 0.25 × 0.25 m pool"],
    );
}

#[test]
fn vessels_start_overlapping_each_other() {
    // robot 2 a hull width beside robot 1, same heading: the hulls intersect
    let c = bad_world(&[(
        "(position: [-1.4, 0.9], omega: 0.2, heading: -0.5)",
        "(position: [1.35, -1.1], omega: 0.2, heading: 1.6)",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "robots.Explicit[1].position",
        &["vessels 1 and 2 start overlapping each other"],
    );
}

#[test]
fn vessel_starts_over_a_wall() {
    // the bow (0.15 m ahead of the centre) passes x = 2
    let c = bad_world(&[(
        "(position: [0.2, 1.5], omega: 1.3, heading: 3.0)",
        "(position: [1.9, 0.3], omega: 1.3, heading: 0.0)",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "robots.Explicit[2].position",
        &["vessel 3", "touches or crosses a wall", "[-2, 2] × [-2, 2]"],
    );
}

#[test]
fn vessel_starts_outside_the_pool() {
    let c = bad_world(&[("(position: [1.3, -1.1]", "(position: [5.0, -1.1]")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "robots.Explicit[0].position",
        &["vessel 1", "touches or crosses a wall"],
    );
}

// ------------------------------------------------------------ mocap

#[test]
fn mocap_position_noise_negative() {
    let c = bad_world(&[("position_noise_m: 0.002", "position_noise_m: -0.002")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.mocap.position_noise_m",
        &["-0.002", "out of range"],
    );
}

#[test]
fn mocap_heading_noise_negative() {
    let c = bad_world(&[("heading_noise_rad: 0.01", "heading_noise_rad: -0.01")]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.mocap.heading_noise_rad",
        &["-0.01", "out of range"],
    );
}

#[test]
fn mocap_latency_negative() {
    let c = bad_world(&[("latency_s: 0.02", "latency_s: -0.02")]);
    assert_invalid(&load_err(&c), &c.world, "plant.Pool.mocap.latency_s", &["out of range"]);
}

// ------------------------------------------------------------ what a pool world may hold

#[test]
fn pool_world_with_a_3d_path() {
    let c = bad_world(&[
        ("path: Circle(radius: 0.8)", "path: Lissajous3d()"),
        ("[1.3, -1.1]", "[1.3, -1.1, 0.0]"),
        ("[-1.4, 0.9]", "[-1.4, 0.9, 0.0]"),
        ("[0.2, 1.5]", "[0.2, 1.5, 0.0]"),
        ("k: [3.5, 3.5]", "k: [3.5, 3.5, 3.5]"),
    ]);
    assert_invalid(&load_err(&c), &c.world, "plant.Pool", &["planar", "3-dimensional"]);
}

#[test]
fn pool_world_with_disturbances_points_to_currents() {
    let c = bad_world(&[(
        "time: (t_end: 60.0),",
        "disturbances: [(kind: Constant([0.1, 0.1]))],\n    time: (t_end: 60.0),",
    )]);
    assert_invalid(&load_err(&c), &c.world, "disturbances", &["plant.Pool.currents"]);
}

// ------------------------------------------------------------ currents

#[test]
fn grid_csv_bad_number_names_the_csv_and_its_line() {
    // a comment and a blank line count as lines: the bad row is line 5
    let csv = "# current survey\n\nx,y,vx,vy\n-2,-2,0.01,0\n0,-2,abc,0\n2,-2,0.03,0\n-2,2,0.01,0.01\n0,2,0.02,0.01\n2,2,0.03,0.01\n";
    let c = with_grid(csv);
    assert_parse(
        &load_err(&c),
        &c.csv,
        5,
        &["current.csv", "column 3", "`abc`", "not a finite number"],
    );
}

#[test]
fn grid_csv_infinite_number_is_refused() {
    let c = with_grid(&CSV.replacen("0,2,0.02,0.01", "0,2,inf,0.01", 1));
    assert_parse(&load_err(&c), &c.csv, 6, &["`inf`", "not a finite number"]);
}

#[test]
fn grid_csv_wrong_column_count() {
    let c = with_grid(&CSV.replacen("2,-2,0.03,0", "2,-2,0.03", 1));
    assert_parse(&load_err(&c), &c.csv, 4, &["expected 4 values (x,y,vx,vy), found 3"]);
}

#[test]
fn grid_csv_wrong_header() {
    let c = with_grid(&CSV.replacen("x,y,vx,vy", "x,y,u,v", 1));
    assert_parse(&load_err(&c), &c.csv, 1, &["header must be `x,y,vx,vy`", "`x,y,u,v`"]);
}

#[test]
fn grid_csv_wrong_header_after_a_comment() {
    let c = with_grid(&format!("# survey\n{}", CSV.replacen("x,y,vx,vy", "x,y,vx", 1)));
    assert_parse(&load_err(&c), &c.csv, 2, &["header must be `x,y,vx,vy`"]);
}

#[test]
fn grid_csv_not_a_regular_grid() {
    // the corner (2, 2) is missing
    let c = with_grid(&CSV.replacen("2,2,0.03,0.01\n", "", 1));
    assert_parse(
        &load_err(&c),
        &c.csv,
        1,
        &["do not form a regular grid", "3 distinct x × 2 distinct y", "5 rows"],
    );
}

#[test]
fn grid_csv_duplicate_point_is_refused() {
    // 6 rows, 3 × 2 distinct coordinates, but (0, 2) twice and (2, 2) missing
    let c = with_grid(&CSV.replacen("2,2,0.03,0.01", "0,2,0.03,0.01", 1));
    assert_parse(&load_err(&c), &c.csv, 1, &["appears twice", "missing"]);
}

#[test]
fn grid_csv_without_data_rows() {
    let c = with_grid("x,y,vx,vy\n");
    assert_parse(&load_err(&c), &c.csv, 1, &["no data rows"]);
}

#[test]
fn grid_csv_missing_names_the_path() {
    let c = with_grid(CSV);
    std::fs::remove_file(&c.csv).unwrap();
    let msg = assert_read(&load_err(&c), &c.csv);
    assert_has(&msg, &["current.csv"]);
}

#[test]
fn vortex_core_radius_zero() {
    let c = bad_world(&[(
        "guidance_hz: 10.0,",
        "guidance_hz: 10.0,\n        currents: [Uniform(velocity: (0.01, 0.0)), Vortex(center: (0.0, 0.0), circulation: 0.05, core_radius: 0.0)],",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.currents[1].Vortex.core_radius",
        &["must be > 0"],
    );
}

#[test]
fn vortex_core_radius_negative() {
    let c = bad_world(&[(
        "guidance_hz: 10.0,",
        "guidance_hz: 10.0,\n        currents: [Vortex(center: (0.0, 0.0), circulation: 0.05, core_radius: -0.5)],",
    )]);
    assert_invalid(
        &load_err(&c),
        &c.world,
        "plant.Pool.currents[0].Vortex.core_radius",
        &["-0.5", "must be > 0"],
    );
}

// ------------------------------------------------------------ the CLI

#[test]
fn cli_run_unstable_vessel_exits_2_with_one_error_line() {
    let c = bad_vessel("l4: -1.25", "l4: 0.5");
    let out = platoon(&["run", c.world.to_str().expect("utf-8 path"), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "stderr looks like a panic:\n{err}"
    );
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "stderr must be one line:\n{err}");
    let vessel = c.vessel.display().to_string();
    assert!(
        lines[0].starts_with(&format!("error: {vessel}: model.l4: ")),
        "stderr:\n{err}"
    );
    assert_has(lines[0], &["unstable", "must be < 0"]);
    assert!(out.stdout.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
}
