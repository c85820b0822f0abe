//! The vessel and its water: the identified surface-vessel model (hull, mass, damping,
//! thrusters), its vessel file, the onboard velocity tracker and motors, and water
//! currents. See `docs/model.md` (pool model, tracker, currents).
//!
//! Covered: the model's equations as functions (force, rates), thrust allocation and
//! motor lag, current fields and their material derivative.
//!
//! Not covered: rigid-body integration (`plant`), guidance laws (`guidance`).

pub(crate) mod current;
pub(crate) mod model;
pub(crate) mod rov;
pub(crate) mod tracker;

pub use current::{Current, CurrentSpec, Grid};
pub use model::*;
pub use rov::{rov_track, BodyFrame, RovTrackerGains, ThrusterLimits, ThrusterSpec, Vehicle, VehicleFile};
pub use tracker::{track, track_surge_yaw_rate, wrap, Motors};
