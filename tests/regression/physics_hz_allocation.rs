//! Regression: physics_hz 1e9 aborted on an allocation after 27 s, 1e12 tried to allocate 2.9 TB, 1e20 overflowed a vector's capacity; check called each valid.
//! Now refused at load by the physics rate's bound, by `check` and `run` alike.

use crate::common;

#[test]
fn refused_at_load_not_a_panic() {
    for hz in ["1e9", "1e12", "1e20"] {
        common::refused_by_check_and_run(
            "pool-circle",
            |t| t.replacen("physics_hz: 200.0", &format!("physics_hz: {hz}"), 1),
            &["plant.Pool.physics_hz", "1 ≤ physics_hz ≤ 2000"],
        );
    }
}
