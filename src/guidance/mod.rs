//! Guidance: the control laws of the paper, as plain functions over path points and
//! robot states. See docs/model.md, "Guidance for single integrators" (DGVF,
//! estimator, baseline, observer) and "Pool vessels" (guidance of a vessel).
//!
//! Covered: the DGVF path-following and coordination terms, the repulsion α and its
//! neighbour walk, the fixed-ordering baseline's consensus term, the distributed
//! estimator's rates and eigen-analysis, the extended-state disturbance observer, the
//! communication graphs, and the USV guidance law (body-frame references and
//! turn-rate feedforward).
//!
//! Not covered: integration in time (`engine`), any physics engine, world files.

pub(crate) mod dgvf;
pub(crate) mod estimator;
pub(crate) mod graph;
pub(crate) mod observer;
pub(crate) mod usv;

pub use dgvf::{
    alpha, alpha_slope, dgvf_coordination, fixed_ordering_coordination, path_following, repulsion, Blocked,
    PathFollowing,
};
pub use estimator::{estimator_rates, leaderless_components, mode_rate, modes, EstimatorModes, MAX_EIGEN_N};
pub use graph::Graph;
pub use observer::Eso;
pub use usv::{path_turn, usv_reference, PathTurn, UsvReference};
