//! Regression: physics_hz 1e300 panicked with an out-of-bounds index in the motion-capture history (keep = lag + guidance_every + 1 wrapped).
//! Now refused at load by the physics rate's bound, by `check` and `run` alike.

use crate::common;

#[test]
fn refused_at_load_not_a_panic() {
    common::refused_by_check_and_run(
        "pool-circle",
        |t| t.replacen("physics_hz: 200.0", "physics_hz: 1e300", 1),
        &["plant.Pool.physics_hz", "1 ≤ physics_hz ≤ 2000"],
    );
}
