//! Issue 14, bounds with reasons and bounded work: every hostile number of a world or
//! vessel file is refused at load, by `check` (exit 1) and `run` (exit 2) alike, within
//! a second, with the file, the field, the allowed range and no 309-digit numbers.
//!
//! Each case is a shipped world with one edit, written to a temporary directory (the
//! vessel path made absolute so the world still finds it).

mod common;
use common::platoon;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `world` (a shipped file) with each `(from, to)` applied once, written to a temp dir.
fn edited(dir: &Path, world: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(Path::new(ROOT).join("worlds").join(world)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "test bug: {from:?} not in {world}");
        text = text.replacen(from, to, 1);
    }
    let vessel = format!("\"{ROOT}/vessels/huster-0.3.ron\"");
    text = text.replace("\"../vessels/huster-0.3.ron\"", &vessel);
    let out = dir.join(world);
    std::fs::write(&out, text).unwrap();
    out
}

/// `check` must exit 1 and `run` exit 2, both quickly, naming the file, the field and
/// each of `also` on stderr; nothing may print a long digit run or a panic.
fn refused(world: &str, edits: &[(&str, &str)], field: &str, also: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = edited(dir.path(), world, edits);
    let f = file.to_str().unwrap();
    for (cmd, code) in [("check", 1), ("run", 2)] {
        let started = Instant::now();
        let out = platoon(&[cmd, f, "--quiet"][..if cmd == "run" { 3 } else { 2 }]);
        let took = started.elapsed();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{cmd} {world} {edits:?}: {err}");
        assert!(err.contains(f), "{cmd}: the file is not named: {err}");
        assert!(
            err.contains(&format!(": {field}: ")),
            "{cmd}: the field {field} is not named: {err}"
        );
        for a in also {
            assert!(err.contains(a), "{cmd}: {a:?} missing from: {err}");
        }
        assert!(!err.contains("panicked") && !err.contains("0000000000"), "{cmd}: {err}");
        assert!(took < Duration::from_secs(2), "{cmd} took {took:?}");
    }
}

#[test]
fn coordination_gain_1e308() {
    refused(
        "si-circle.ron",
        &[("c: 2.0", "c: 1e308")],
        "controller.Dgvf.c",
        &["1e308 is out of range", "allowed 1e-6 ≤ c ≤ 10000", "too stiff"],
    );
}

#[test]
fn estimator_gains_1e308() {
    refused(
        "si-circle.ron",
        &[("gamma1: 20.0", "gamma1: 1e308")],
        "estimator.Distributed.gamma1",
        &["1e308", "1e-6 ≤ γ₁ ≤ 1000"],
    );
    refused(
        "si-circle.ron",
        &[("gamma2: 4.0", "gamma2: -1e308")],
        "estimator.Distributed.gamma2",
        &["-1e308", "1e-6 ≤ γ₂ ≤ 1000"],
    );
}

#[test]
fn omegas_near_1e16_that_made_the_step_size_collapse() {
    refused(
        "si-circle.ron",
        &[("omega: 0.3", "omega: 1e16")],
        "robots.Explicit[0].omega",
        &["1e16", "|ω| ≤ 1e6"],
    );
    refused(
        "si-circle.ron",
        &[("omega0: 0.0", "omega0: 1e308")],
        "target.omega0",
        &["1e308", "|omega0| ≤ 1e6"],
    );
    refused(
        "si-circle.ron",
        &[("leaders: [1]", "leaders: [1], omega_hat0: -1e308")],
        "estimator.Distributed.omega_hat0",
        &["|omega_hat0| ≤ 1e6"],
    );
    refused(
        "si-circle.ron",
        &[("leaders: [1]", "leaders: [1], varsigma_hat0: 1e20")],
        "estimator.Distributed.varsigma_hat0",
        &["1e20", "|ς̂₀| ≤ 1000"],
    );
}

#[test]
fn sensing_radius_that_made_check_take_minutes() {
    refused(
        "si-circle.ron",
        &[("sensing_radius: 1.0", "sensing_radius: 6e5")],
        "controller.Dgvf.sensing_radius",
        &["600000 is out of range", "0 < R ≤ 1000"],
    );
    // within R's range but N·R too long for the arc-length integrals
    refused(
        "basin-100.ron",
        &[("sensing_radius: 1.0", "sensing_radius: 200.0")],
        "controller.Dgvf.sensing_radius",
        &["N·R = 100·200 = 20000", "exceeds 10000"],
    );
}

#[test]
fn tolerances_that_underflowed_the_step_size() {
    refused(
        "si-circle.ron",
        &[("t_end: 60.0", "t_end: 60.0, atol: 1e-300")],
        "time.atol",
        &["1e-300", "1e-12 ≤ atol ≤ 1"],
    );
    refused(
        "si-circle.ron",
        &[("t_end: 60.0", "t_end: 60.0, rtol: 1e-300")],
        "time.rtol",
        &["1e-10 ≤ rtol ≤ 0.1"],
    );
    refused(
        "si-circle.ron",
        &[("t_end: 60.0", "t_end: 1e300")],
        "time.t_end",
        &["1e300", "0.001 ≤ t_end ≤ 100000"],
    );
}

#[test]
fn random_count_of_ten_million() {
    refused(
        "basin-100.ron",
        &[("count: 100", "count: 10000000")],
        "robots.Random.count",
        &["10000000 is out of range", "1 ≤ count ≤ 100000"],
    );
}

#[test]
fn random_box_of_1e308() {
    refused(
        "lissajous3d.ron",
        &[("box_min: [-18.0, -8.0, -4.0]", "box_min: [-1e308, -8.0, -4.0]")],
        "robots.Random.box_min[0]",
        &["-1e308", "|x| ≤ 1e6"],
    );
}

#[test]
fn physics_rates_that_aborted_or_panicked() {
    for hz in ["1e9", "1e12", "1e20", "1e300"] {
        refused(
            "pool-circle.ron",
            &[("physics_hz: 200.0", &format!("physics_hz: {hz}"))],
            "plant.Pool.physics_hz",
            &[&format!("{hz} is out of range"), "1 ≤ physics_hz ≤ 2000"],
        );
    }
}

#[test]
fn mocap_noise_and_heading() {
    refused(
        "pool-circle.ron",
        &[("position_noise_m: 0.002", "position_noise_m: 1e308")],
        "plant.Pool.mocap.position_noise_m",
        &["1e308", "0 ≤ position_noise_m ≤ 10"],
    );
    refused(
        "pool-circle.ron",
        &[("heading: 1.6", "heading: 1e308")],
        "robots.Explicit[0].heading",
        &["1e308", "|ψ| ≤ 100"],
    );
}

#[test]
fn currents_beyond_f32() {
    let with = |c: &str| {
        format!("mocap: (position_noise_m: 0.002, heading_noise_rad: 0.01, latency_s: 0.02),\n        currents: [{c}],")
    };
    let mocap = "mocap: (position_noise_m: 0.002, heading_noise_rad: 0.01, latency_s: 0.02),";
    refused(
        "pool-circle.ron",
        &[(mocap, &with("Uniform(velocity: (1e308, 0.0))"))],
        "plant.Pool.currents[0].Uniform.velocity.0",
        &["1e308", "|v| ≤ 100"],
    );
    refused(
        "pool-circle.ron",
        &[(
            mocap,
            &with("Shear(base: (0.0, 0.0), gradient: ((0.0, 1e308), (0.0, 0.0)))"),
        )],
        "plant.Pool.currents[0].Shear.gradient.0.1",
        &["1e308", "|∂V/∂p| ≤ 100"],
    );
    // in range component by component, but 50 m/s per metre over a 4 m pool is too fast
    refused(
        "pool-circle.ron",
        &[(
            mocap,
            &with("Shear(base: (0.0, 0.0), gradient: ((0.0, 60.0), (0.0, 0.0)))"),
        )],
        "plant.Pool.currents[0]",
        &["speed over the pool", "0 ≤ |V| ≤ 100"],
    );
    refused(
        "pool-circle.ron",
        &[(
            mocap,
            &with("Vortex(center: (0.0, 0.0), circulation: 1e308, core_radius: 0.5)"),
        )],
        "plant.Pool.currents[0].Vortex.circulation",
        &["1e308", "|Γ| ≤ 10000"],
    );
    refused(
        "pool-circle.ron",
        &[(
            mocap,
            &with("Vortex(center: (0.0, 0.0), circulation: 5000.0, core_radius: 0.5)"),
        )],
        "plant.Pool.currents[0].Vortex.circulation",
        &["peak speed", "0 ≤ |V| ≤ 100"],
    );
    refused(
        "pool-circle.ron",
        &[(
            mocap,
            &with("Gust(base: (0.0, 0.0), amplitude: (0.1, 0.0), frequency_hz: 1e300)"),
        )],
        "plant.Pool.currents[0].Gust.frequency_hz",
        &["1e300", "0 ≤ frequency_hz ≤ 100"],
    );
}

#[test]
fn grid_current_velocity_1e308() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("current.csv"),
        "x,y,vx,vy\n-2,-2,0,0\n2,-2,1e308,0\n-2,2,0,0\n2,2,0,0\n",
    )
    .unwrap();
    let mocap = "mocap: (position_noise_m: 0.002, heading_noise_rad: 0.01, latency_s: 0.02),";
    let file = edited(
        dir.path(),
        "pool-circle.ron",
        &[(
            mocap,
            &format!("{mocap}\n        currents: [Grid(file: \"current.csv\")],"),
        )],
    );
    let out = platoon(&["check", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("current.csv:3:3") && err.contains("column 3 (vx)") && err.contains("|v| ≤ 100"),
        "{err}"
    );
}

#[test]
fn vessel_model_1e308() {
    let dir = tempfile::tempdir().unwrap();
    for (from, to, field, range) in [
        ("l1: -1.0", "l1: -1e308", "model.l1", "-1000 ≤ l1 < 0"),
        ("l2: 1.3636", "l2: 1e308", "model.l2", "0 ≤ l2 ≤ 100"),
        ("mass: 1.0", "mass: 1e308", "mass", "0.001 ≤ m ≤ 1e6"),
        (
            "max_thrust: 2.0",
            "max_thrust: 1e308",
            "thrusters.max_thrust",
            "|max_thrust| ≤ 1e6",
        ),
    ] {
        let text = std::fs::read_to_string(Path::new(ROOT).join("vessels/huster-0.3.ron"))
            .unwrap()
            .replacen(from, to, 1);
        let vessel = dir.path().join("v.ron");
        std::fs::write(&vessel, text).unwrap();
        let world = std::fs::read_to_string(Path::new(ROOT).join("worlds/pool-circle.ron"))
            .unwrap()
            .replace("\"../vessels/huster-0.3.ron\"", "\"v.ron\"");
        let wf = dir.path().join("w.ron");
        std::fs::write(&wf, world).unwrap();
        let out = platoon(&["check", wf.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("v.ron") && err.contains(&format!(": {field}: ")) && err.contains(range),
            "{err}"
        );
        assert!(!err.contains("0000000000"), "{err}");
    }
}

#[test]
fn vessel_rates_too_fast_for_the_physics_step() {
    refused(
        "pool-circle.ron",
        &[
            ("physics_hz: 200.0", "physics_hz: 10.0"),
            ("t_end: 60.0", "t_end: 60.0, sample_rate_hz: 10.0"),
        ],
        "plant.Pool.physics_hz",
        &["yaw_rate_rate", "rate·dt", "≤ 0.5"],
    );
}

#[test]
fn seed_that_is_not_an_integer() {
    let dir = tempfile::tempdir().unwrap();
    let file = edited(dir.path(), "basin-100.ron", &[("seed: 3", "seed: 1.5")]);
    let out = platoon(&["check", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("basin-100.ron:") && err.contains("the seed must be a non-negative integer"),
        "{err}"
    );
    assert!(!err.contains("Expected comma"), "{err}");
    let file = edited(dir.path(), "basin-100.ron", &[("seed: 3", "seed: -4")]);
    let err = String::from_utf8_lossy(&platoon(&["check", file.to_str().unwrap()]).stderr).into_owned();
    assert!(err.contains("the seed must be a non-negative integer"), "{err}");
}

#[test]
fn empty_vessel_path() {
    refused(
        "pool-circle.ron",
        &[("vessel: \"../vessels/huster-0.3.ron\"", "vessel: \"\"")],
        "plant.Pool.vessel",
        &["the vessel path is empty"],
    );
}

#[test]
fn every_seed_of_the_basin_is_valid() {
    // before: 13 of seeds 0–19 drew overlapping hulls ("robots.Explicit[77]…")
    for seed in 0..=40 {
        let s = seed.to_string();
        let out = platoon(&["check", "worlds/basin-100.ron", "--seed", &s]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "seed {seed}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn random_box_too_small_for_the_hulls_names_random() {
    // 100 hulls of 0.3 m in a 1 m box cannot avoid each other
    refused(
        "basin-100.ron",
        &[
            ("box_min: [-18.0, -18.0]", "box_min: [-0.5, -0.5]"),
            ("box_max: [18.0, 18.0]", "box_max: [0.5, 0.5]"),
        ],
        "robots.Random",
        &[
            "could not place 100 hulls",
            "[-0.5, 0.5] × [-0.5, 0.5]",
            "enlarge box_min/box_max or lower count",
        ],
    );
}

#[test]
fn check_prints_no_inf_or_nan_at_extreme_accepted_gains() {
    let dir = tempfile::tempdir().unwrap();
    // the slowest estimator mode ≈ γ₂ = 1e-6 1/s: a naive root formula printed 0.0000
    let file = edited(
        dir.path(),
        "si-circle.ron",
        &[
            ("gamma1: 20.0, gamma2: 4.0", "gamma1: 1000.0, gamma2: 0.000001"),
            ("c: 2.0", "c: 1000.0"),
        ],
    );
    let out = platoon(&["check", file.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for bad in ["inf", "NaN", "0.0000 1/s"] {
        assert!(!text.contains(bad), "{bad} in:\n{text}");
    }
    assert!(text.contains("e-7 1/s") || text.contains("e-6 1/s"), "{text}");
}

#[test]
fn work_limits_refuse_past_the_defaults_and_can_be_raised() {
    use platoon::{LoadOptions, WorkLimits};
    let p = Path::new(ROOT).join("worlds/pool-circle.ron");
    assert!(LoadOptions::new().load(&p).is_ok());
    let small = WorkLimits {
        max_steps: 1000,
        ..WorkLimits::default()
    };
    let e = LoadOptions::new().limits(small).load(&p).unwrap_err().to_string();
    // 60 s at 200 Hz for 3 vessels = 36,000 body steps
    assert!(
        e.contains("plant.Pool.physics_hz") && e.contains("36000") && e.contains("--max-steps"),
        "{e}"
    );
    let small = WorkLimits {
        max_memory_bytes: 1000,
        ..WorkLimits::default()
    };
    let e = LoadOptions::new().limits(small).load(&p).unwrap_err().to_string();
    assert!(e.contains("time.sample_rate_hz") && e.contains("--max-memory"), "{e}");
    // a memory estimate independent of the program: 60 s × 20 Hz + 2 samples, 3 robots
    let raised = WorkLimits {
        max_memory_bytes: 1202 * 3 * 600,
        ..WorkLimits::default()
    };
    assert!(LoadOptions::new().limits(raised).load(&p).is_ok());
}

#[test]
fn the_solver_step_budget_stops_a_run() {
    use platoon::{LoadOptions, WorkLimits};
    let p = Path::new(ROOT).join("worlds/si-circle.ron");
    // si-circle takes about 2,100 integrator steps for 3 robots
    let w = LoadOptions::new()
        .limits(WorkLimits {
            max_steps: 3 * 500,
            ..WorkLimits::default()
        })
        .load(&p)
        .unwrap();
    let e = platoon::run(&w, &mut |_| {})
        .expect_err("the budget must stop the run")
        .to_string();
    assert!(e.contains("budget of 500 steps") && e.contains("--max-steps"), "{e}");
}
