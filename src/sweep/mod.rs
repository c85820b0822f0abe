//! Robustness sweeps: `platoon sweep SWEEP.ron` runs a base world over a grid of current
//! speeds, directions, kinds of current, seeds, controller variants and vessel-parameter
//! perturbations, in parallel with the `parallel` feature (rayon; sequentially
//! without it, same results), and finds per controller and seed the largest
//! current speed at which the platoon still forms (all four claims, no hull contact) by
//! bisection. Pool worlds get a current; single-integrator worlds a constant
//! dᵢ = speed · `si_direction` rotated by the direction (not normalised: the paper's
//! dᵢ = (d, d, d) is `si_direction: [1, 1, 1]` with speeds [0.1, 1, 3]).
//!
//! Cases and bisections form one job list; `--shard K/N` runs jobs with index ≡ K−1
//! (mod N) and `merge` joins shards into the bytes one whole run writes: rows are keyed
//! by job index and every number is a pure function of the sweep file.
//!
//! Limits (checked at load, naming the field): at most [`MAX_VALUES`] speeds, directions
//! or seeds, [`MAX_ENTRIES`] controllers, kinds or perturbations, and [`MAX_JOBS`] jobs in
//! all; speeds in [0, [`MAX_SPEED`]] m/s, directions in ±[`MAX_DIRECTION_DEG`]°,
//! perturbations up to [`MAX_PERCENT`] %, a bisection tolerance of at least max_speed /
//! 2^[`MAX_BISECTION_STEPS`]. Every world a sweep builds goes through the world
//! validator; what it refuses is reported against the sweep field that made the value.

//!
//! Each seed draws its own start (a `Random` base again, an `Explicit` one perturbed by
//! `start_jitter`), and every variant ([`CaseVariant`]) runs the same cases, so the
//! variants are compared pair by pair: [`rates_csv`] (Wilson intervals), [`compare_csv`]
//! (paired differences, exact McNemar, Holm), [`threshold_stats_csv`] (bootstrap), the
//! statistics in [`stats`], the sample-size [`plan`].
//!
//! The module covers the sweep file (its types and checks, [`load`]), the world of each
//! job, running a shard's jobs ([`run`]), and the rows and table ([`csv`], [`read`],
//! [`table`]). It does not simulate (that is [`crate::sim`]) nor put files in place
//! (that is `output::outdir`).

pub use crate::output::sweep_format::{
    check_case_row, check_threshold_row, csv_rows, CASES_HEADER, MAX_BISECTION_STEPS, THRESHOLDS_HEADER,
};
use crate::world::{GraphSpec, WorldFile};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

mod jobs;
mod load;
mod report;
mod rows;
pub mod stats;
mod worlds;

pub use jobs::run;
pub use load::load;
pub use report::{compare_csv, plan, rates_csv, threshold_stats_csv};
pub use rows::{csv, read, table};
pub use worlds::start_fingerprint;

/// Values per axis (speeds, directions, seeds): a finer grid is a mistake, not a study.
pub const MAX_VALUES: usize = 10_000;
/// Controllers, current kinds, perturbations: each list.
pub const MAX_ENTRIES: usize = 100;
/// Cases plus bisections: about a day of pool runs on one core.
pub const MAX_JOBS: usize = 20_000;
/// Current speed (m/s): 50× the fastest vessel; the validator bounds the rest.
pub const MAX_SPEED: f64 = 100.0;
/// |direction| (degrees).
pub const MAX_DIRECTION_DEG: f64 = 360.0;
/// Perturbation percentages: factors stay ≥ 0.1.
pub const MAX_PERCENT: f64 = 90.0;
/// Upper bound of `--threads`.
pub const MAX_THREADS: usize = 256;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Sweep")]
/// A sweep file as written (RON); [`load`] checks it.
pub struct SweepFile {
    /// Name of the study (progress bar, messages).
    pub name: String,
    /// Base world, relative to the sweep file.
    pub base: String,
    /// Current speeds (m/s), default `[0]`.
    #[serde(default = "d_zero_list")]
    pub current_speed: Values,
    /// Current directions (degrees from +x), default `[0]`.
    #[serde(default = "d_zero_list")]
    pub current_direction_deg: Values,
    /// Kinds of current, default `[Uniform]`.
    #[serde(default = "d_kinds")]
    pub current_kind: Vec<CurrentKind>,
    /// Seeds (random starts, motion-capture noise, perturbations); default the world's.
    #[serde(default)]
    pub seeds: Vec<u64>,
    /// Controller variants, default `[Dgvf]`.
    #[serde(default = "d_controllers")]
    pub controllers: Vec<Variant>,
    /// Vessel-parameter perturbations, default one named `nominal` with none.
    #[serde(default = "d_perturbations")]
    pub perturbations: Vec<Perturbation>,
    /// Single integrators: the direction of dᵢ before rotation by the direction axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub si_direction: Option<Vec<f64>>,
    /// The threshold bisections, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<Thresholds>,
    /// The safety-filter axis: `[false, true]` runs every case without and with the
    /// barrier filter (the base world's `safety_filter`, or the default filter when it
    /// has none) on the same draws; `[true]` only with it. Absent: as the base world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_filter: Option<Vec<bool>>,
    /// An `Explicit` base start perturbed per seed (a `Random` base draws its own start
    /// per seed without it). Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_jitter: Option<StartJitter>,
    /// What counts as success, all of them required; default all four claims and no
    /// contact (`[PathConvergence, CommonSpeed, GapsInBand, NoOverlap, NoContact]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success: Option<Vec<Criterion>>,
}

/// Uniform perturbations of an `Explicit` start drawn per seed: each robot's position
/// by ± `position_m` per axis (m, [0, [`MAX_JITTER_M`]]), its heading by ± `heading_rad`
/// (rad, [0, π]) and its ω by ± `omega` ([0, [`MAX_JITTER_OMEGA`]]). A draw whose ω
/// pairs come within 1.1 r (C1) or whose hulls overlap (each other or a wall) is
/// redrawn, at most [`MAX_JITTER_TRIES`] times.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartJitter {
    /// ± m per axis.
    #[serde(default)]
    pub position_m: f64,
    /// ± rad.
    #[serde(default)]
    pub heading_rad: f64,
    /// ± ω.
    #[serde(default)]
    pub omega: f64,
}

/// Largest start jitter of positions (m).
pub const MAX_JITTER_M: f64 = 100.0;
/// Largest start jitter of ω.
pub const MAX_JITTER_OMEGA: f64 = 100.0;
/// Draws of a jittered start before giving up.
pub const MAX_JITTER_TRIES: usize = 200;

/// One part of a sweep's success definition.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub enum Criterion {
    /// Claim 1: every robot's |φ| within tol_phi at the end.
    PathConvergence,
    /// Claim 2: a common ω̇.
    CommonSpeed,
    /// Claim 3: adjacent ω gaps in (r, R].
    GapsInBand,
    /// Claim 4: no ω pair within r over the run.
    NoOverlap,
    /// No hull–hull or hull–wall contact.
    NoContact,
}

impl Criterion {
    /// Whether outcome `o` meets it.
    pub fn holds(self, o: &Outcome) -> bool {
        match self {
            Criterion::PathConvergence => o.claims.path_convergence,
            Criterion::CommonSpeed => o.claims.common_speed,
            Criterion::GapsInBand => o.claims.gaps_in_band,
            Criterion::NoOverlap => o.claims.no_overlap,
            Criterion::NoContact => o.contacts == 0,
        }
    }
    /// The columns of results.csv it reads: (index, value meaning "holds").
    pub fn column(self) -> usize {
        match self {
            Criterion::PathConvergence => 7,
            Criterion::CommonSpeed => 8,
            Criterion::GapsInBand => 9,
            Criterion::NoOverlap => 10,
            Criterion::NoContact => 12,
        }
    }
}

/// The default success: all four claims and no contact.
pub const DEFAULT_SUCCESS: [Criterion; 5] = [
    Criterion::PathConvergence,
    Criterion::CommonSpeed,
    Criterion::GapsInBand,
    Criterion::NoOverlap,
    Criterion::NoContact,
];

/// One arm of the comparison: what a case varies besides the shared draws (start, noise,
/// disturbance), so every variant runs the same cases: the controller and, with the
/// `safety_filter` axis, the barrier filter off or on. A further axis adds a field
/// here, a column name to [`Sweep::variant_columns`] and its value to `columns`, and
/// everything keyed by variant (rates, comparisons, table, plots) follows.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseVariant {
    /// Index into [`SweepFile::controllers`].
    pub controller: usize,
    /// The barrier filter: off, on, or None (as the base world has it).
    pub safety_filter: Option<bool>,
    /// The values of [`Sweep::variant_columns`], in order (CSV labels).
    pub columns: Vec<String>,
}

/// The label of the filter-off arm (left out of variant names).
pub const FILTER_OFF: &str = "none";
/// The label of the filter-on arm.
pub const FILTER_ON: &str = "barrier";

impl CaseVariant {
    /// The name in results.csv, the table and figures: the column values joined by
    /// ` + `, the filter-off arm's "none" left out (`dgvf`, `dgvf + barrier`).
    pub fn name(&self) -> String {
        let parts: Vec<&str> = self
            .columns
            .iter()
            .enumerate()
            .filter(|(k, c)| *k == 0 || c.as_str() != FILTER_OFF)
            .map(|(_, c)| c.as_str())
            .collect();
        parts.join(" + ")
    }
}

fn d_zero_list() -> Values {
    Values::List(vec![0.0])
}
fn d_kinds() -> Vec<CurrentKind> {
    vec![CurrentKind::Uniform]
}
fn d_controllers() -> Vec<Variant> {
    vec![Variant::Dgvf]
}
fn d_perturbations() -> Vec<Perturbation> {
    vec![Perturbation {
        name: "nominal".into(),
        model_percent: 0.0,
        mass_percent: 0.0,
        thrust_percent: 0.0,
    }]
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// The values of one axis of the grid.
pub enum Values {
    /// These values, in this order.
    List(Vec<f64>),
    /// `steps` values from start to stop inclusive.
    Range {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of values.
        steps: usize,
    },
}

impl Values {
    /// The values, in order.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Values::List(v) => v.clone(),
            Values::Range { start, stop, steps } => match steps {
                0 => vec![],
                1 => vec![*start],
                n => (0..*n)
                    .map(|k| start + (stop - start) * k as f64 / (*n - 1) as f64)
                    .collect(),
            },
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// A kind of current added to pool worlds.
pub enum CurrentKind {
    /// V = speed · (cos θ, sin θ).
    Uniform,
    /// The uniform current plus `fraction` of it oscillating at `frequency_hz`.
    Gust {
        /// Oscillation frequency (Hz).
        frequency_hz: f64,
        /// Amplitude as a fraction of the uniform current.
        fraction: f64,
    },
    /// A gyre at the pool centre whose peak speed is `speed` (θ's cosine sign sets the turn).
    Vortex {
        /// Core radius ρc (m).
        core_radius: f64,
    },
    /// Ornstein–Uhlenbeck turbulence of intensity σ = `speed` (m/s per axis) and
    /// correlation time τ (s, [0.1, 1000]); the direction axis does not act. Pool and tank.
    Turbulence {
        /// τ (s).
        correlation_time_s: f64,
    },
    /// The uniform current plus `count` (1–1000) pushes of `force_n` N ([0, 1000]) for
    /// `duration_s` s ((0, 10]) on random vessels at random times. Pool worlds.
    Push {
        /// Force (N).
        force_n: f64,
        /// Duration (s).
        #[serde(default = "d_push_duration")]
        duration_s: f64,
        /// Number of pushes.
        #[serde(default = "d_one")]
        count: usize,
    },
    /// The uniform current plus one motor of a random vessel with its thrust limits
    /// scaled by `scale` ([0, 1]) from the start. Pool worlds.
    MotorFault {
        /// Factor on the motor's limits.
        scale: f64,
    },
    /// The uniform current plus motion-capture dropouts: each vessel's fix lost with
    /// `probability` ([0, 0.99]) per guidance tick, the last fix held. Pool worlds.
    MocapDropout {
        /// Probability per tick and vessel.
        probability: f64,
    },
    /// The uniform current plus a latency jitter: each fix older by U[0, `jitter_s`] s
    /// ([0, 1]). Pool worlds.
    LatencyJitter {
        /// Largest extra latency (s).
        jitter_s: f64,
    },
}

fn d_push_duration() -> f64 {
    0.5
}
fn d_one() -> usize {
    1
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// A controller variant the sweep compares.
pub enum Variant {
    /// The world's DGVF as it is.
    Dgvf,
    /// DGVF with the disturbance observer of bandwidth ω₀ (1/s).
    DgvfObserver {
        /// Observer bandwidth ω₀ (1/s).
        bandwidth: f64,
    },
    /// The fixed-ordering baseline with the world's k, R, r.
    FixedOrdering {
        /// Coordination gain.
        kc: f64,
        /// Desired spacing in ω.
        spacing: f64,
        /// Communication graph.
        graph: GraphSpec,
    },
}

impl Variant {
    /// The label in results.csv, thresholds.csv and the table.
    pub fn label(&self) -> String {
        match self {
            Variant::Dgvf => "dgvf".into(),
            Variant::DgvfObserver { bandwidth } => format!("dgvf+observer({bandwidth})"),
            Variant::FixedOrdering { kc, .. } => format!("fixed-ordering(kc={kc})"),
        }
    }
}

/// Seeded relative changes of ± percent on l₁…l₇, mass and inertia, and thrust limits.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Perturbation {
    /// Label in results.csv (no commas, quotes or newlines).
    pub name: String,
    /// ± percent on the model coefficients l₁…l₇.
    #[serde(default)]
    pub model_percent: f64,
    /// ± percent on mass and yaw inertia.
    #[serde(default)]
    pub mass_percent: f64,
    /// ± percent on the thrust limits.
    #[serde(default)]
    pub thrust_percent: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
/// The bisection for the threshold current speed.
pub struct Thresholds {
    /// Upper end of the bisection (m/s).
    pub max_speed: f64,
    /// Stop when the bracket is narrower than this (m/s).
    #[serde(default = "d_tol")]
    pub tolerance: f64,
}

fn d_tol() -> f64 {
    0.01
}

/// One case of the grid.
#[derive(Clone, Debug)]
pub struct Case {
    /// Job index (cases come first, then bisections).
    pub index: usize,
    /// Index into [`Sweep::variants`].
    pub variant: usize,
    /// Index into [`SweepFile::controllers`].
    pub controller: usize,
    /// Index into [`SweepFile::current_kind`].
    pub kind: usize,
    /// Current speed (m/s).
    pub speed: f64,
    /// Current direction (degrees).
    pub direction_deg: f64,
    /// Seed of the world.
    pub seed: u64,
    /// Index into [`SweepFile::perturbations`].
    pub perturbation: usize,
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file as read.
    pub file: SweepFile,
    /// Path of the sweep file.
    pub source: PathBuf,
    /// The base world file as written (its start resolved per seed).
    pub base: WorldFile,
    /// Path of the base world.
    pub base_path: PathBuf,
    /// The grid's cases, in job order.
    pub cases: Vec<Case>,
    /// (variant, seed, direction) per bisection job.
    pub bisections: Vec<(usize, u64, f64)>,
    /// The arms compared; cases run variant-major, each variant the same cases.
    pub variants: Vec<CaseVariant>,
    /// The success definition (the sweep's `success`, or [`DEFAULT_SUCCESS`]).
    pub success: Vec<Criterion>,
}

impl Sweep {
    /// The columns naming a variant in rates.csv, compare.csv and threshold_stats.csv:
    /// `controller`, and `safety_filter` when the sweep has that axis.
    pub fn variant_columns(&self) -> Vec<&'static str> {
        if self.file.safety_filter.is_some() {
            vec!["controller", "safety_filter"]
        } else {
            vec!["controller"]
        }
    }
}

/// Outcome of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Definition 2's four claims.
    pub claims: crate::analysis::metrics::Claims,
    /// All four claims hold.
    pub platoon: bool,
    /// Hull–hull and hull–wall contacts.
    pub contacts: usize,
    /// A platoon with no contact.
    pub success: bool,
    /// When max|φ| stayed within tolerance to the end (s), if it did.
    pub convergence_time_s: Option<f64>,
    /// max|φ| at the end (m).
    pub final_max_abs_phi: f64,
    /// RMS of |φ| over the alive robots at the end (m).
    pub final_rms_phi: f64,
    /// Smallest hull–hull clearance (m), worlds with hulls.
    pub min_hull_clearance_m: Option<f64>,
    /// The run stopped before t_end.
    pub stopped: bool,
}

impl Outcome {
    /// The row of a case whose simulation could not finish.
    fn failed() -> Outcome {
        let no = crate::analysis::metrics::Claims {
            path_convergence: false,
            common_speed: false,
            gaps_in_band: false,
            no_overlap: false,
        };
        Outcome {
            claims: no,
            platoon: false,
            contacts: 0,
            success: false,
            convergence_time_s: None,
            final_max_abs_phi: f64::NAN,
            final_rms_phi: f64::NAN,
            min_hull_clearance_m: None,
            stopped: true,
        }
    }
}

/// Rows a run (or shard) produced, keyed by job index.
#[derive(Clone, Debug, Default)]
pub struct Results {
    /// (job, results.csv row).
    pub cases: Vec<(usize, String)>,
    /// (job, thresholds.csv row).
    pub thresholds: Vec<(usize, String)>,
    /// (job, wall seconds).
    pub timing: Vec<(usize, f64)>,
}
