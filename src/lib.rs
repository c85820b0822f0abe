//! `platoon`: simulate robot and vessel platoons steered by distributed guiding
//! vector fields (DGVF), after "Spontaneous-Ordering Platoon Control for Multi-Robot
//! Path Navigation Using Guiding Vector Fields".
//!
//! Data flows one way: world file → [`world`] → [`path`] → [`guidance`] →
//! plant ([`kinematic`]) integrated by [`integrator`] in [`sim`] → [`trajectory`] →
//! [`metrics`] → [`report`] and [`cli`].
//!
//! ```
//! let world = platoon::load_world(std::path::Path::new("worlds/si-circle.ron"), None).unwrap();
//! let run = platoon::run_kinematic(&world, &mut |_| {}).unwrap();
//! let m = platoon::evaluate(&run.trajectory, &world.metrics, world.safety_radius, world.sensing_radius);
//! assert!(m.platoon);
//! ```

// Numerical loops index several arrays by the same robot or axis, as the equations do;
// `!(a <= b)` is used on purpose so that NaN fails a test.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod conditions;
pub mod current;
pub mod error;
pub mod estimator;
pub mod expr;
pub mod graph;
pub mod guidance;
pub mod integrator;
pub mod kinematic;
pub mod metrics;
pub mod observer;
pub mod outdir;
pub mod path;
pub mod plot;
pub mod pool;
pub mod replay;
pub mod report;
pub mod rundir;
pub mod safety;
pub mod sim;
pub mod sweep;
pub mod tracker;
pub mod trajectory;
pub mod vessel;
pub mod world;

pub use conditions::{assess, Assessment, Verdict};
pub use error::{Error, Result};
pub use metrics::{evaluate, Claims, Metrics};
pub use path::{Path, PathPoint};
pub use sim::{run, run_kinematic, Run};
pub use trajectory::{RobotSample, Trajectory};
pub use world::{load as load_world, load_unchecked, parse_unchecked, World, WorldFile};

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
