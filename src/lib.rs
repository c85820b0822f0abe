//! `platoon`: simulate robot and vessel platoons steered by distributed guiding
//! vector fields (DGVF), after "Spontaneous-Ordering Platoon Control for Multi-Robot
//! Path Navigation Using Guiding Vector Fields".
//!
//! Data flows one way, one module per stage (ARCHITECTURE.md draws it):
//! world file → [`world`] (validated [`World`], conditions C1–C5) → [`path`] →
//! [`guidance`] (the paper's laws) → [`engine`] (single integrators, pool vessels on
//! rapier2d, with [`vessel`] models and currents) → [`safety`] (hull clearance) →
//! [`sim`] (one loop, the stepping API, the recorded [`Trajectory`]) → [`analysis`]
//! (Definition 2) → [`output`] (run directory, report, figures, replay), [`sweep`].
//! `docs/model.md` has every equation the code implements.
//!
//! ```
//! let world = platoon::load_world(std::path::Path::new("worlds/si-circle.ron"), None).unwrap();
//! let run = platoon::run(&world, &mut |_| {}).unwrap();
//! let m = platoon::evaluate(&run.trajectory, &world.metrics, world.safety_radius, world.sensing_radius);
//! assert!(m.platoon);
//! ```

// Numerical loops index several arrays by the same robot or axis, as the equations do;
// `!(a <= b)` is used on purpose so that NaN fails a test.
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
#[cfg(feature = "cli")]
pub mod cli;
pub mod config;
pub mod engine;
pub mod error;
pub mod guidance;
pub mod log;
pub mod number;
pub mod output;
pub mod path;
pub mod qp;
pub mod safety;
pub mod sim;
pub mod sweep;
pub mod trial;
pub mod vessel;
pub mod world;

pub use analysis::{evaluate, Claims, Metrics};
pub use config::WorkLimits;
pub use error::{Error, Result};
pub use path::{Path, PathPoint};
pub use sim::{run, run_kinematic, Command, Run, Simulation, State};
pub use sim::{RobotSample, Trajectory};
pub use world::{assess, Assessment, Verdict};
pub use world::{load as load_world, LoadOptions, World, WorldFile};

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
