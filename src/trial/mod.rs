//! Manoeuvring trials of one pool vessel in open water, and identification of its model
//! l₁…l₇ from a log (docs/model.md, "Trials and identification").
//!
//! Covered:
//! - `platoon trial`: one hull on the pool's rapier2d plant ([`crate::engine::PoolPhysics`]
//!   without walls), no guidance, driven by prescribed motor thrusts or the vessel's
//!   yaw-rate tracker: turning circle, zig-zag, spiral and reverse spiral, acceleration,
//!   stopping, free decay, and a seeded random excitation; optionally in a uniform
//!   current and with motion-capture noise on the logged pose. The metrics of each
//!   manoeuvre come from the simulator's true state ([`run_trial`], [`Trial`]).
//! - `platoon identify`: reading a trial log, a pool run's `trajectory.csv` or a lab's CSV
//!   ([`read_log`]); body velocities from the positions and heading by the
//!   Savitzky–Golay slope, each step taken in the body frame; the model's three
//!   equations filtered by a smooth modulating kernel and fitted by linear least
//!   squares, with standard errors that allow for the filter's correlation; refusal of
//!   terms the log does not excite ([`identify`]); the identified vessel file
//!   ([`vessel_ron`]).
//! - The readable reports of both ([`trial_text`], [`identify_text`]).
//!
//! Not covered: writing the trial's output directory, its CSV and figures
//! (`crate::output`), the command line (`crate::cli`), guidance and the platoon loop
//! (`crate::sim`).

pub(crate) mod filter;
pub(crate) mod identify;
pub(crate) mod log;
pub(crate) mod maneuver;
pub(crate) mod metrics;
pub(crate) mod report;
pub(crate) mod run;

pub use identify::{identify, vessel_ron, Equation, Estimate, Identification, IdentifyOptions, VelocitySource};
pub use log::{parse_log, read_log, Log, LogFormat};
pub use maneuver::{trial_bounds, ManeuverKind, Parameters, TrialSpec};
pub use metrics::{
    Decay, DecayFit, Excitation, Metrics, SpeedChange, Spiral, SpiralRow, SteadyTurn, Stopping, TurningCircle, Zigzag,
};
pub use report::{identify_text, trial_text};
pub use run::{run_trial, trial_beside, HeadParameters, Sample, Trial, TrialFile, TrialHead, TRIAL_SCHEMA_VERSION};
