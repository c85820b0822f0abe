//! A tank world whose motion-capture history would not fit in the memory limit was
//! refused naming the pool's field, `plant.Pool.mocap.latency_s`.

use platoon::{LoadOptions, WorkLimits};

#[test]
fn a_tank_mocap_history_over_the_memory_limit_names_the_tank_field() {
    let text = std::fs::read_to_string("worlds/tank-disturbance.ron")
        .unwrap()
        .replace("latency_s: 0.02", "latency_s: 5.0")
        .replace("t_end: 200.0", "t_end: 30.0")
        .replace("physics_hz: 200.0", "physics_hz: 2000.0");
    let limits = WorkLimits {
        max_memory_bytes: 1,
        ..WorkLimits::default()
    };
    let err = LoadOptions::new()
        .limits(limits)
        .parse(&text, std::path::Path::new("worlds/tank-disturbance.ron"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("plant.Tank.mocap.latency_s"), "{err}");
    assert!(err.contains("motion-capture history"), "{err}");
}
