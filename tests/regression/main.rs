//! Regression tests, one module per fixed bug. One test binary links the crate once
//! (thirty binaries each linked it, which cost CI minutes).

#[path = "../common/mod.rs"]
mod common;
#[path = "../outdir_util/mod.rs"]
mod outdir_util;
#[path = "../common/rect.rs"]
mod rect;

mod bisection_tolerance_hang;
mod close_events;
mod collinear_waypoints;
mod constant_closed_path;
mod cuboid_distance;
mod current_count_and_sum;
mod deep_expression;
mod expression_chain_stack_overflow;
mod expression_domain_message;
mod expression_unicode_column;
mod hostile2;
mod identify_out_is_log;
mod identify_robot_ids;
mod identify_time_gap;
mod identify_zero_estimate_nan;
mod mocap_history_index;
mod observer_bias;
mod path_not_c2;
mod physics_hz_allocation;
mod random_count_allocation;
mod replay_bare_inf;
mod sigterm_temporaries;
mod single_robot_gaps;
mod stale_outputs;
mod sweep_range_steps_abort;
mod sweep_threads_abort;
mod tank_current_step;
mod tank_memory_field;
mod thrust_allocation_rounding;
mod tiny_circle_self_intersection;
mod wall_clearance;
mod waypoints_dense_lu;
