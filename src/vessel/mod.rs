//! The vessel and its water: the identified surface-vessel model (hull, mass, damping,
//! thrusters), its vessel file, the onboard velocity tracker and motors, water
//! currents, and underwater vehicles' 6-DOF model (`rov`: docs/model.md,
//! "Underwater vehicles"). See docs/model.md, "Pool vessels" (with its "Tracker" and "Currents").
//!
//! Covered: the model's equations as functions (force, rates), their steady-state
//! envelopes (`envelope`: fastest turn at a surge, top speed), thrust allocation and
//! motor lag, current fields and their material derivative, and the validation of
//! vessel files and current specs.
//!
//! Not covered: rigid-body integration (`engine`), guidance laws (`guidance`).

pub(crate) mod current;
pub(crate) mod envelope;
pub(crate) mod model;
pub(crate) mod rov;
pub(crate) mod tracker;

pub use current::{realise_turbulence, Current, CurrentSpec, Grid, Turbulence};
pub use envelope::{largest_scale, SteadyMotion, SteadyTurn};
pub use model::{
    convex_overlap, vessel_bounds, Hull, Model, Thrusters, TrackerGains, Vessel, VesselFile, VesselOverrides,
};
pub use rov::{
    rov_track, BodyFrame, RovTrackerGains, ThrusterLimits, ThrusterSpec, Vehicle, VehicleFile, ALLOCATION_LEVELS,
};
pub use tracker::{
    track, track_surge_yaw_rate, track_surge_yaw_rate_ff, wrap, Motors, Tracker, TurnReference, MIN_SWAY_MARGIN,
};

use crate::error::{num, Bound, Error, Result};

/// `x` within `b`, except that a finite `x` on the wrong side of zero is refused first
/// as "x must be > 0" (`strict`) or "x must be ≥ 0", which says more than the range.
pub(crate) fn sign_then_range(path: &std::path::Path, field: &str, x: f64, strict: bool, b: &Bound) -> Result<f64> {
    let wrong_side = if strict { x <= 0.0 } else { x < 0.0 };
    if x.is_finite() && wrong_side {
        let sign = if strict { ">" } else { "≥" };
        return Err(Error::invalid(path, field, format!("{} must be {sign} 0", num(x))));
    }
    b.check(path, field, x)
}
