//! Regression: `Random(count: 10000000, …)` aborted with "memory allocation of
//! 240000000 bytes failed" after `check` had accepted the world in 15 s. Now the count
//! is bounded (≤ 100,000) and refused at load, by `check` and `run` alike, at once.

use crate::common;

#[test]
fn refused_at_load_not_an_abort() {
    common::refused_by_check_and_run(
        "bench-circle-1000",
        |t| t.replacen("count: 1000,", "count: 10000000,", 1),
        &["robots.Random.count", "1 ≤ count ≤ 100000"],
    );
}
