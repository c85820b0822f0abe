//! Outputs: the run directory (written whole or not at all), the summary and CSV
//! files, reading a run directory back, figures and the HTML replay; a trial's
//! directory (trial.csv, trial.json, figures); a recorded experiment's assessment and
//! comparison (`logs.rs`); a run as MCAP for Foxglove (`mcap.rs`).
//!
//! Not covered: simulation. Figures and replay read recorded files only.

pub(crate) mod logs;
pub(crate) mod mcap;
pub(crate) mod outdir;
#[cfg(feature = "plot")]
pub(crate) mod plot;
// only the command line writes replays
#[cfg_attr(not(feature = "cli"), allow(dead_code))]
pub(crate) mod replay;
pub(crate) mod report;
pub(crate) mod rundir;
pub(crate) mod sweep_format;
pub(crate) mod trial_files;
#[cfg(feature = "plot")]
pub(crate) mod trial_plot;

pub use trial_files::{trial_csv, trial_json, write_trial, TRIAL_CSV_HEADER};
#[cfg(feature = "plot")]
pub use trial_plot::render_trial;

pub use logs::{assess_summary, compare_csv, compare_text, write_assess, write_compare};
pub use mcap::{export_mcap, ExportStats, CHANNELS};
pub use outdir::{install_signal_cleanup, verify, write_atomic, write_atomic_bytes, Manifest, Staging};
#[cfg(feature = "plot")]
pub use plot::{plot_run, plot_sweep, render_compare, render_run};
pub use report::{
    check_text, contacts_csv, log_text, summary, text, to_json, trajectory_csv, write_outputs, Summary, TANK_COLUMNS,
};
pub use rundir::{BarrierRow, ContactRow, RunData, VehicleRow};
