//! Regression: a tank current at the documented 100 m/s limit passed `check`, then the
//! run stopped at its first step with a vehicle at 400 m/s: the quadratic damping at
//! that relative speed was far too fast for the 200 Hz step. The world's validation now
//! bounds the currents' summed top speed by the step (rate × dt ≤ 0.5, as for the
//! linear rates), naming the field and the speed that fits.

use platoon::LoadOptions;
use std::path::Path;

fn with_current(c: &str) -> String {
    std::fs::read_to_string("worlds/tank-lissajous3d.ron")
        .unwrap()
        .replacen(
            "        mocap:",
            &format!("        currents: [{c}],\n        mocap:"),
            1,
        )
}

#[test]
fn a_current_too_fast_for_the_physics_step_is_refused_naming_the_field() {
    let e = LoadOptions::new()
        .check(false)
        .parse(
            &with_current("Uniform(velocity: (100.0, 0.0))"),
            Path::new("worlds/t.ron"),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("plant.Tank.currents") && e.contains("physics_hz") && e.contains("8.802"),
        "{e}"
    );
    // the speed it names fits: sway, D_q = 217 N·s²/m², M = 13.5 + 7.12 kg, at 200 Hz:
    // 0.5 · 200 · 20.62 / 217 − 0.7 m/s (the vehicle's tracker.max_speed) = 8.802 m/s
    let fits: f64 = 0.5 * 200.0 * (13.5 + 7.12) / 217.0 - 0.7;
    assert!((fits - 8.8023).abs() < 1e-4);
    assert!(LoadOptions::new()
        .check(false)
        .parse(
            &with_current(&format!("Uniform(velocity: ({}, 0.0))", fits - 0.01)),
            Path::new("worlds/t.ron")
        )
        .is_ok());
    // the same water is fine at a faster step
    let fast = with_current("Uniform(velocity: (12.0, 0.0))").replace("physics_hz: 200.0", "physics_hz: 400.0");
    assert!(LoadOptions::new()
        .check(false)
        .parse(&fast, Path::new("worlds/t.ron"))
        .is_ok());
}
