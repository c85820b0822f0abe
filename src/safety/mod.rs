//! Physical hull clearance against the virtual safety radius (parry3d, in f64;
//! docs/model.md, "Hull clearance").
//!
//! Covered: hull shapes and poses, the signed clearance of two hulls and of a hull and
//! a pool wall, the monitor that keeps contacts, near misses and minima over a run,
//! and the clearance r guarantees on a path. Not covered: what moves the hulls
//! (`engine`), Rapier's own contact resolution.
//!
//! The paper guarantees |ωᵢ − ωₖ| > r, a statement about virtual coordinates; this
//! module measures what the hulls do. At every monitoring instant (each physics step
//! of a pool world; `safety.rate_hz` for single integrators, their hulls interpolated
//! along the integrator's cubic) it poses each hull in 3D (pool vessels at z = 0 with
//! their yaw; single integrators with the body x axis along their velocity, kept when
//! at rest), keeps the pairs that a uniform-grid broad phase (cells as wide as the
//! reach, robots sorted by cell: O(N log N + K), never all pairs) finds within reach,
//! and measures each pair's **signed clearance**:
//!
//! - separated hulls: the distance, by GJK on the hulls' support maps in f64
//!   (`parry3d-f64`), at unit scale; for polytopes GJK ends on the closest features,
//!   exact to rounding in every test (tests/clearance.rs: 10,000 random 3D pose pairs
//!   against a brute-force vertex–box / edge–edge distance, error ≤ 2e-15 × scale);
//! - hulls within 1e-6 radii of touching or overlapping: a separating-axis test over
//!   face normals and edge cross products decides, and gives minus the penetration
//!   depth (the smallest separating translation, exact for polytopes; parry's EPA
//!   understated it). Planar worlds use tall prisms, so the depth is in-plane.
//!
//! parry's `query::distance` is deliberately not used: for two `Cuboid`s it dispatches
//! to a box–box routine that overstates the distance by up to 0.145 m in some rotated
//! poses (tests/regression/cuboid_distance.rs keeps the poses). Walls are half-spaces;
//! a hull's wall clearance is n·s − d with s its support point along −n, exact.
//!
//! What is recorded, all in metres and seconds:
//! - per pair within `report_distance`, the smallest clearance (when, where);
//! - **contacts**: intervals in which the clearance is at most `margin` (0 by default:
//!   the hulls touch or overlap; plus the plant's position resolution, a few f32 ulps
//!   for Rapier), from the first monitoring instant that touches to the first at which
//!   the hulls have parted by more than [`RELEASE_DISTANCE`] (1 mm, so that a hull
//!   resting on a wall is one contact), with the deepest penetration and the relative
//!   speed just before the touch. Each interval counts once; Rapier's own contact
//!   events start at its prediction distance (about 2 cm), so they are not used;
//! - **near misses**: episodes in which a pair came within `near_miss_distance` without
//!   touching, listed and counted apart from contacts;
//! - moments a pair is virtually safe (|Δω| > r) while its clearance is at most `margin`.
//!
//! It does not know what moves the hulls (kinematics, Rapier): it reads poses only.
//!
//! Files: `clearance.rs` (shapes, poses, [`hull_clearance`], [`guaranteed_clearance`]),
//! `monitor.rs` ([`SafetyMonitor`] and its [`SafetyReport`]), `barrier.rs` (the barrier
//! filter). The world file's `safety` settings are part of the world's schema
//! (`world::SafetySpec`).

mod barrier;
mod clearance;
mod monitor;
mod thrust;

pub use crate::path::{crossings, Crossing};
pub use barrier::{
    BarrierFilter, BarrierInput, BarrierMode, BarrierParams, BarrierReport, BarrierSample, Deadlock, SLACK_WEIGHT,
};
pub use clearance::{
    guaranteed_clearance, hull_clearance, hull_distance, HullPose, HullShape, HullShapeError, QueryFailure, Rotation,
};
pub use monitor::{
    Contact, NearMiss, PairMin, SafetyMonitor, SafetyReport, VirtualOnly, Walls, RELEASE_DISTANCE, WALL,
};
pub use thrust::{box_of, capsule_of, BarrierLevel, HullBound, HullModel, HullState, ThrustBarrier, ThrustParams};
