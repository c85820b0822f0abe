//! Analysis of recorded runs: Definition 2's claims (convergence, ordering, gaps,
//! Claim 4) from the samples of a [`crate::Trajectory`]. See docs/model.md,
//! "Definition 2, measured".
//!
//! Not covered: anything that needs the plant or the guidance; the metrics read
//! recorded states only. The conditions C1–C5 on a world live in `world`.

pub(crate) mod metrics;

pub use metrics::{evaluate, Claims, Metrics};
