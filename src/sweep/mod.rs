//! Robustness sweeps: `platoon sweep SWEEP.ron` runs a base world over a grid of current
//! speeds, directions, kinds of current, seeds, controller variants and vessel-parameter
//! perturbations, in parallel (rayon), and finds per controller and seed the largest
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

use crate::error::{Error, Result};
pub use crate::output::sweep_files::{
    check_case_row, check_threshold_row, csv_rows, CASES_HEADER, MAX_BISECTION_STEPS, THRESHOLDS_HEADER,
};
use crate::world::{ControllerSpec, GraphSpec, ObserverSpec, PlantSpec, WorldFile};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// A number for messages: 1e308 as `1e308`, not 309 digits.
pub fn show(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepFile {
    pub name: String,
    /// Base world, relative to the sweep file.
    pub base: String,
    #[serde(default = "d_zero_list")]
    pub current_speed: Values,
    #[serde(default = "d_zero_list")]
    pub current_direction_deg: Values,
    #[serde(default = "d_kinds")]
    pub current_kind: Vec<CurrentKind>,
    /// Seeds (random starts, motion-capture noise, perturbations); default the world's.
    #[serde(default)]
    pub seeds: Vec<u64>,
    #[serde(default = "d_controllers")]
    pub controllers: Vec<Variant>,
    #[serde(default = "d_perturbations")]
    pub perturbations: Vec<Perturbation>,
    /// Single integrators: the direction of dᵢ before rotation by the direction axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub si_direction: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<Thresholds>,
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
pub enum Values {
    List(Vec<f64>),
    /// `steps` values from start to stop inclusive.
    Range {
        start: f64,
        stop: f64,
        steps: usize,
    },
}

impl Values {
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
pub enum CurrentKind {
    /// V = speed · (cos θ, sin θ).
    Uniform,
    /// The uniform current plus `fraction` of it oscillating at `frequency_hz`.
    Gust { frequency_hz: f64, fraction: f64 },
    /// A gyre at the pool centre whose peak speed is `speed` (θ's cosine sign sets the turn).
    Vortex { core_radius: f64 },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Variant {
    /// The world's DGVF as it is.
    Dgvf,
    /// DGVF with the disturbance observer of bandwidth ω₀ (1/s).
    DgvfObserver { bandwidth: f64 },
    /// The fixed-ordering baseline with the world's k, R, r.
    FixedOrdering { kc: f64, spacing: f64, graph: GraphSpec },
}

impl Variant {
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
    pub name: String,
    #[serde(default)]
    pub model_percent: f64,
    #[serde(default)]
    pub mass_percent: f64,
    #[serde(default)]
    pub thrust_percent: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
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
    pub index: usize,
    pub controller: usize,
    pub kind: usize,
    pub speed: f64,
    pub direction_deg: f64,
    pub seed: u64,
    pub perturbation: usize,
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub file: SweepFile,
    pub source: PathBuf,
    pub base: WorldFile,
    pub base_path: PathBuf,
    pub cases: Vec<Case>,
    /// (controller, seed, direction) per bisection job.
    pub bisections: Vec<(usize, u64, f64)>,
}

/// Outcome of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub claims: crate::analysis::metrics::Claims,
    pub platoon: bool,
    pub contacts: usize,
    pub success: bool,
    pub convergence_time_s: Option<f64>,
    pub final_max_abs_phi: f64,
    pub final_rms_phi: f64,
    pub min_hull_clearance_m: Option<f64>,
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

pub fn load(path: &Path) -> Result<Sweep> {
    let file: SweepFile = crate::config::read_ron(path)?;
    let bad = |f: &str, m: String| Error::invalid(path, f, m);
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
    let world = crate::world::load(&base_path, None)?;
    // each bound names the field and the allowed range
    let within = |f: &str, v: f64, lo: f64, hi: f64, open_lo: bool, unit: &str| -> Result<()> {
        let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
        if ok {
            Ok(())
        } else {
            let l = if open_lo { "(" } else { "[" };
            Err(bad(
                f,
                format!(
                    "{} is outside the allowed {l}{}, {}]{unit}",
                    show(v),
                    show(lo),
                    show(hi)
                ),
            ))
        }
    };
    let axis = |f: &str, v: &Values, lo: f64, hi: f64, unit: &str| -> Result<Vec<f64>> {
        match v {
            Values::List(x) => {
                if x.is_empty() {
                    return Err(bad(f, "needs at least one value".into()));
                }
                if x.len() > MAX_VALUES {
                    return Err(bad(
                        &format!("{f}.List"),
                        format!("{} values; at most {MAX_VALUES} are allowed", x.len()),
                    ));
                }
                for (k, &e) in x.iter().enumerate() {
                    within(&format!("{f}.List[{k}]"), e, lo, hi, false, unit)?;
                }
            }
            Values::Range { start, stop, steps } => {
                if !(1..=MAX_VALUES).contains(steps) {
                    return Err(bad(
                        &format!("{f}.Range.steps"),
                        format!("{steps} is outside the allowed [1, {MAX_VALUES}] values"),
                    ));
                }
                within(&format!("{f}.Range.start"), *start, lo, hi, false, unit)?;
                within(&format!("{f}.Range.stop"), *stop, lo, hi, false, unit)?;
            }
        }
        Ok(v.values())
    };
    let speeds = axis(
        "current_speed",
        &file.current_speed,
        0.0,
        MAX_SPEED,
        " m/s (the direction axis sets the sign)",
    )?;
    let dirs = axis(
        "current_direction_deg",
        &file.current_direction_deg,
        -MAX_DIRECTION_DEG,
        MAX_DIRECTION_DEG,
        " degrees",
    )?;
    if file.seeds.len() > MAX_VALUES {
        return Err(bad(
            "seeds",
            format!("{} seeds; at most {MAX_VALUES} are allowed", file.seeds.len()),
        ));
    }
    for (f, n) in [
        ("controllers", file.controllers.len()),
        ("current_kind", file.current_kind.len()),
        ("perturbations", file.perturbations.len()),
    ] {
        if n == 0 {
            return Err(bad(f, "needs at least one entry".into()));
        }
        if n > MAX_ENTRIES {
            return Err(bad(f, format!("{n} entries; at most {MAX_ENTRIES} are allowed")));
        }
    }
    for (k, v) in file.controllers.iter().enumerate() {
        match v {
            Variant::Dgvf => {}
            Variant::DgvfObserver { bandwidth } => within(
                &format!("controllers[{k}].DgvfObserver.bandwidth"),
                *bandwidth,
                0.0,
                1e3,
                true,
                " 1/s",
            )?,
            Variant::FixedOrdering { kc, spacing, .. } => {
                within(&format!("controllers[{k}].FixedOrdering.kc"), *kc, 0.0, 1e3, true, "")?;
                within(
                    &format!("controllers[{k}].FixedOrdering.spacing"),
                    *spacing,
                    0.0,
                    1e3,
                    true,
                    "",
                )?;
            }
        }
    }
    for (k, c) in file.current_kind.iter().enumerate() {
        match c {
            CurrentKind::Uniform => {}
            CurrentKind::Gust { frequency_hz, fraction } => {
                within(
                    &format!("current_kind[{k}].Gust.frequency_hz"),
                    *frequency_hz,
                    0.0,
                    100.0,
                    false,
                    " Hz",
                )?;
                within(
                    &format!("current_kind[{k}].Gust.fraction"),
                    *fraction,
                    0.0,
                    10.0,
                    false,
                    "",
                )?;
            }
            CurrentKind::Vortex { core_radius } => within(
                &format!("current_kind[{k}].Vortex.core_radius"),
                *core_radius,
                0.0,
                1e4,
                true,
                " m",
            )?,
        }
    }
    for (k, p) in file.perturbations.iter().enumerate() {
        if p.name.is_empty() || p.name.contains([',', '"', '\n', '\r']) {
            return Err(bad(
                &format!("perturbations[{k}].name"),
                format!(
                    "{:?}: a CSV label, non-empty without commas, quotes or newlines",
                    p.name
                ),
            ));
        }
        for (f, v) in [
            ("model_percent", p.model_percent),
            ("mass_percent", p.mass_percent),
            ("thrust_percent", p.thrust_percent),
        ] {
            within(&format!("perturbations[{k}].{f}"), v, 0.0, MAX_PERCENT, false, " %")?;
        }
    }
    if let Some(t) = &file.thresholds {
        within("thresholds.max_speed", t.max_speed, 0.0, MAX_SPEED, true, " m/s")?;
        let least = t.max_speed / 2f64.powi(MAX_BISECTION_STEPS as i32);
        if !(t.tolerance.is_finite() && t.tolerance >= least) {
            return Err(bad(
                "thresholds.tolerance",
                format!(
                    "{} m/s is finer than {MAX_BISECTION_STEPS} halvings of the bracket [0, {}] can reach; at least {} m/s is allowed",
                    show(t.tolerance),
                    show(t.max_speed),
                    show(least)
                ),
            ));
        }
    }
    let pool = matches!(world.file.plant, PlantSpec::Pool(_));
    if let Some(d) = &file.si_direction {
        if pool {
            return Err(bad(
                "si_direction",
                "only for single-integrator worlds; pool worlds get a current".into(),
            ));
        }
        if d.len() != world.dim || d.iter().all(|x| *x == 0.0) {
            return Err(bad(
                "si_direction",
                format!("needs {} components, not all zero", world.dim),
            ));
        }
        for (k, &x) in d.iter().enumerate() {
            within(&format!("si_direction[{k}]"), x, -1e3, 1e3, false, "")?;
        }
    }
    if !pool && file.current_kind.iter().any(|k| *k != CurrentKind::Uniform) {
        return Err(bad(
            "current_kind",
            "single-integrator worlds take only Uniform (a constant dᵢ)".into(),
        ));
    }
    let seeds = if file.seeds.is_empty() {
        vec![world.seed]
    } else {
        file.seeds.clone()
    };
    // count before allocating
    let n_cases = [
        file.controllers.len(),
        file.current_kind.len(),
        speeds.len(),
        dirs.len(),
        seeds.len(),
        file.perturbations.len(),
    ]
    .iter()
    .fold(1u128, |a, &b| a * b as u128);
    let n_bis = if file.thresholds.is_some() {
        (file.controllers.len() * seeds.len() * dirs.len()) as u128
    } else {
        0
    };
    if n_cases + n_bis > MAX_JOBS as u128 {
        return Err(bad(
            "cases",
            format!(
                "controllers ({}) × current_kind ({}) × current_speed ({}) × current_direction_deg ({}) × seeds ({}) × perturbations ({}) = {n_cases} cases{}; at most {MAX_JOBS} jobs are allowed: use fewer values or split the study",
                file.controllers.len(),
                file.current_kind.len(),
                speeds.len(),
                dirs.len(),
                seeds.len(),
                file.perturbations.len(),
                if n_bis > 0 { format!(" and {n_bis} bisections") } else { String::new() },
            ),
        ));
    }
    let mut cases = Vec::new();
    for c in 0..file.controllers.len() {
        for kind in 0..file.current_kind.len() {
            for &speed in &speeds {
                for &direction_deg in &dirs {
                    for &seed in &seeds {
                        for perturbation in 0..file.perturbations.len() {
                            let index = cases.len();
                            cases.push(Case {
                                index,
                                controller: c,
                                kind,
                                speed,
                                direction_deg,
                                seed,
                                perturbation,
                            });
                        }
                    }
                }
            }
        }
    }
    let mut bisections = Vec::new();
    if file.thresholds.is_some() {
        for c in 0..file.controllers.len() {
            for &seed in &seeds {
                for &d in &dirs {
                    bisections.push((c, seed, d));
                }
            }
        }
    }
    let sw = Sweep {
        base: world.file.clone(),
        base_path,
        source: path.to_path_buf(),
        file,
        cases,
        bisections,
    };
    sw.validate_corners(&speeds, &dirs, &seeds)?;
    Ok(sw)
}

impl Sweep {
    /// Build (and so validate) the worlds at the extremes: every controller, kind and
    /// perturbation at the largest speed, the bisection's upper end, and every seed.
    fn validate_corners(&self, speeds: &[f64], dirs: &[f64], seeds: &[u64]) -> Result<()> {
        let vmax = speeds.iter().copied().fold(0.0, f64::max);
        let (d0, s0) = (dirs[0], seeds[0]);
        for c in 0..self.file.controllers.len() {
            for k in 0..self.file.current_kind.len() {
                for p in 0..self.file.perturbations.len() {
                    self.world(c, k, vmax, d0, s0, p)?;
                }
            }
            if let Some(t) = &self.file.thresholds {
                self.world(c, 0, t.max_speed, d0, s0, 0)?;
            }
        }
        for &seed in seeds.iter().skip(1) {
            self.world(0, 0, speeds[0], d0, seed, 0)?;
        }
        Ok(())
    }

    /// The sweep field that produced `speed`.
    fn speed_field(&self, speed: f64) -> String {
        match &self.file.current_speed {
            Values::List(v) => match v.iter().position(|x| *x == speed) {
                Some(i) => format!("current_speed.List[{i}]"),
                None => "thresholds.max_speed".into(),
            },
            Values::Range { start, stop, .. } => {
                if speed == *stop {
                    "current_speed.Range.stop".into()
                } else if speed == *start {
                    "current_speed.Range.start".into()
                } else if self.file.thresholds.as_ref().is_some_and(|t| t.max_speed == speed) {
                    "thresholds.max_speed".into()
                } else {
                    "current_speed.Range".into()
                }
            }
        }
    }

    /// An error of the world validator on a world this sweep built, blamed on the sweep
    /// field that made the offending value (the base world itself was valid).
    #[allow(clippy::too_many_arguments)]
    fn blame(&self, e: Error, controller: usize, kind: usize, speed: f64, seed: u64, pert: usize) -> Error {
        let Error::Invalid { path, field, msg } = e else {
            return e;
        };
        let (n_cur, n_dist) = (
            match &self.base.plant {
                PlantSpec::Pool(p) => p.currents.len(),
                PlantSpec::SingleIntegrator => 0,
            },
            self.base.disturbances.len(),
        );
        let cur = format!("plant.Pool.currents[{n_cur}]");
        let sf = if let Some(rest) = field.strip_prefix(&cur) {
            match &self.file.current_kind[kind] {
                CurrentKind::Gust { .. } if rest.contains("frequency_hz") => {
                    format!("current_kind[{kind}].Gust.frequency_hz")
                }
                CurrentKind::Gust { .. } if rest.contains("amplitude") => format!("current_kind[{kind}].Gust.fraction"),
                CurrentKind::Vortex { .. } if rest.contains("core_radius") => {
                    format!("current_kind[{kind}].Vortex.core_radius")
                }
                _ => self.speed_field(speed),
            }
        } else if field.starts_with(&format!("disturbances[{n_dist}]")) {
            self.speed_field(speed)
        } else if field.starts_with("observer") {
            format!("controllers[{controller}].DgvfObserver.bandwidth")
        } else if let Some(rest) = field.strip_prefix("controller.FixedOrdering") {
            format!("controllers[{controller}].FixedOrdering{rest}")
        } else if field.contains("vessel") && pert > 0 {
            format!("perturbations[{pert}]")
        } else if let Some(i) = self.file.seeds.iter().position(|s| *s == seed) {
            format!("seeds[{i}]")
        } else {
            "base".into()
        };
        let base = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Error::invalid(
            &self.source,
            sf,
            format!(
                "the world built for {} (speed {} m/s, seed {seed}) is refused by the world validator: {base}: {field}: {msg}",
                self.file.controllers[controller].label(),
                show(speed)
            ),
        )
    }

    /// Job indices of shard (k, n), k in 1..=n: those ≡ k − 1 (mod n).
    pub fn jobs(&self, shard: (usize, usize)) -> Vec<usize> {
        let total = self.cases.len() + self.bisections.len();
        (0..total).filter(|j| j % shard.1 == shard.0 - 1).collect()
    }

    /// A fingerprint of what the jobs compute (sweep, base world, crate version), so
    /// `merge` refuses shards of another sweep.
    pub fn fingerprint(&self) -> String {
        let text = format!(
            "{}\n{}\n{}",
            env!("CARGO_PKG_VERSION"),
            ron::to_string(&self.file).unwrap_or_default(),
            ron::to_string(&self.base).unwrap_or_default()
        );
        // FNV-1a, 64 bit
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x} {} jobs", self.cases.len() + self.bisections.len())
    }

    /// The world of one case.
    pub fn world(
        &self,
        controller: usize,
        kind: usize,
        speed: f64,
        dir_deg: f64,
        seed: u64,
        pert: usize,
    ) -> Result<crate::World> {
        let mut f = self.base.clone();
        f.seed = seed;
        let (k, big_r, r) = match &f.controller {
            ControllerSpec::Dgvf {
                k,
                sensing_radius,
                safety_radius,
                ..
            }
            | ControllerSpec::FixedOrdering {
                k,
                sensing_radius,
                safety_radius,
                ..
            } => (k.clone(), *sensing_radius, *safety_radius),
        };
        match &self.file.controllers[controller] {
            Variant::Dgvf => f.observer = None,
            Variant::DgvfObserver { bandwidth } => {
                let rate = match &f.plant {
                    PlantSpec::Pool(p) => p.guidance_hz,
                    PlantSpec::SingleIntegrator => 10.0,
                };
                f.observer = Some(ObserverSpec {
                    bandwidth: *bandwidth,
                    rate_hz: rate,
                });
            }
            Variant::FixedOrdering { kc, spacing, graph } => {
                f.controller = ControllerSpec::FixedOrdering {
                    k,
                    kc: *kc,
                    spacing: *spacing,
                    graph: graph.clone(),
                    sensing_radius: big_r,
                    safety_radius: r,
                };
                f.estimator = crate::world::EstimatorSpec::Exact;
                f.observer = None;
            }
        }
        let th = dir_deg.to_radians();
        let (s, c) = th.sin_cos();
        match &mut f.plant {
            PlantSpec::Pool(p) => {
                use crate::vessel::current::CurrentSpec;
                let v = (speed * c, speed * s);
                match &self.file.current_kind[kind] {
                    CurrentKind::Uniform => p.currents.push(CurrentSpec::Uniform { velocity: v }),
                    CurrentKind::Gust { frequency_hz, fraction } => p.currents.push(CurrentSpec::Gust {
                        base: v,
                        amplitude: (fraction * v.0, fraction * v.1),
                        frequency_hz: *frequency_hz,
                        phase: 0.0,
                    }),
                    CurrentKind::Vortex { core_radius } => p.currents.push(CurrentSpec::Vortex {
                        center: p.center,
                        // Lamb–Oseen peak speed 0.638 Γ/(2π ρc) at ρ ≈ 1.12 ρc
                        circulation: c.signum() * speed * 2.0 * std::f64::consts::PI * core_radius / 0.638_1,
                        core_radius: *core_radius,
                    }),
                }
                let pt = &self.file.perturbations[pert];
                if pt.model_percent > 0.0 || pt.mass_percent > 0.0 || pt.thrust_percent > 0.0 {
                    let dir = self.base_path.parent().unwrap_or(Path::new("."));
                    let vessel = crate::vessel::model::Vessel::load(
                        &dir.join(&p.vessel),
                        p.vessel_overrides.as_ref(),
                        &self.base_path,
                    )
                    .map_err(|e| self.blame(e, controller, kind, speed, seed, pert))?;
                    let mut v = vessel.file;
                    let mut rng =
                        rand_chacha::ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ pert as u64);
                    let mut factor = |pc: f64| 1.0 + pc / 100.0 * (2.0 * rng.random::<f64>() - 1.0);
                    let m = &mut v.model;
                    for l in [
                        &mut m.l1, &mut m.l2, &mut m.l3, &mut m.l4, &mut m.l5, &mut m.l6, &mut m.l7,
                    ] {
                        *l *= factor(pt.model_percent);
                    }
                    v.mass *= factor(pt.mass_percent);
                    v.yaw_inertia *= factor(pt.mass_percent);
                    let ft = factor(pt.thrust_percent);
                    v.thrusters.max_thrust *= ft;
                    v.thrusters.min_thrust *= ft;
                    p.vessel_overrides = Some(crate::vessel::model::VesselOverrides {
                        hull: None,
                        mass: Some(v.mass),
                        yaw_inertia: Some(v.yaw_inertia),
                        model: Some(v.model),
                        thrusters: Some(v.thrusters),
                        tracker: None,
                    });
                }
            }
            PlantSpec::SingleIntegrator => {
                let dim = match &f.robots {
                    crate::world::RobotsSpec::Explicit(v) => v.first().map_or(2, |r| r.position.len()),
                    crate::world::RobotsSpec::Random { box_min, .. } => box_min.len(),
                };
                let mut d = self.file.si_direction.clone().unwrap_or_else(|| {
                    let mut v = vec![0.0; dim];
                    v[0] = 1.0;
                    v
                });
                let (x, y) = (d[0], d[1]);
                d[0] = c * x - s * y;
                d[1] = s * x + c * y;
                if speed > 0.0 {
                    f.disturbances.push(crate::world::DisturbanceSpec {
                        robots: crate::world::RobotSelection::All,
                        kind: crate::world::DisturbanceKind::Constant(d.iter().map(|v| v * speed).collect()),
                    });
                }
            }
        }
        crate::world::from_file(f, &self.base_path, None)
            .map_err(|e| self.blame(e, controller, kind, speed, seed, pert))
    }

    /// Simulate one world and judge it.
    pub fn outcome(world: &crate::World) -> Result<Outcome> {
        let run = crate::sim::run(world, &mut |_| {})?;
        let m = crate::analysis::metrics::evaluate(
            &run.trajectory,
            &world.metrics,
            world.safety_radius,
            world.sensing_radius,
        );
        let contacts = run.safety.as_ref().map_or(0, |s| s.contacts_total());
        let tr = &run.trajectory;
        let last = tr.at(tr.len().saturating_sub(1));
        let alive: Vec<_> = last.iter().filter(|s| s.alive).collect();
        let rms = if alive.is_empty() {
            0.0
        } else {
            (alive
                .iter()
                .map(|s| s.phi.iter().map(|v| v * v).sum::<f64>())
                .sum::<f64>()
                / alive.len() as f64)
                .sqrt()
        };
        Ok(Outcome {
            claims: m.claims,
            platoon: m.platoon,
            contacts,
            success: m.platoon && contacts == 0,
            convergence_time_s: m.convergence_time_s,
            final_max_abs_phi: m.final_max_abs_phi,
            final_rms_phi: rms,
            min_hull_clearance_m: run.safety.as_ref().and_then(|s| s.min_hull_clearance_m),
            stopped: tr.stopped.is_some(),
        })
    }

    fn case_world(&self, c: &Case) -> Result<crate::World> {
        self.world(c.controller, c.kind, c.speed, c.direction_deg, c.seed, c.perturbation)
    }

    /// Largest speed in [0, max] with success, by bisection (first kind and perturbation).
    pub fn threshold(&self, controller: usize, seed: u64, dir: f64) -> Result<(f64, usize)> {
        let t = self
            .file
            .thresholds
            .as_ref()
            .map_or((1.0, 0.01), |t| (t.max_speed, t.tolerance));
        let ok = |v: f64| -> Result<bool> {
            match Sweep::outcome(&self.world(controller, 0, v, dir, seed, 0)?) {
                Ok(o) => Ok(o.success),
                Err(Error::Simulation { .. }) => Ok(false),
                Err(e) => Err(e),
            }
        };
        let mut runs = 1;
        if !ok(0.0)? {
            return Ok((0.0, runs));
        }
        runs += 1;
        if ok(t.0)? {
            return Ok((t.0, runs));
        }
        let (mut lo, mut hi) = (0.0, t.0);
        let mut halvings = 0;
        while hi - lo > t.1 && halvings < MAX_BISECTION_STEPS {
            halvings += 1;
            let mid = 0.5 * (lo + hi);
            if !(lo < mid && mid < hi) {
                break; // float precision reached
            }
            runs += 1;
            if ok(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((lo, runs))
    }
}

/// Rows a run (or shard) produced, keyed by job index.
#[derive(Clone, Debug, Default)]
pub struct Results {
    pub cases: Vec<(usize, String)>,
    pub thresholds: Vec<(usize, String)>,
    pub timing: Vec<(usize, f64)>,
}

fn kind_label(k: &CurrentKind) -> String {
    match k {
        CurrentKind::Uniform => "uniform".into(),
        CurrentKind::Gust { frequency_hz, fraction } => format!("gust({frequency_hz}Hz;{fraction})"),
        CurrentKind::Vortex { core_radius } => format!("vortex({core_radius}m)"),
    }
}

/// A number, or an empty field when there is none (or it is not finite: a case that
/// could not finish).
fn opt(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite()).map_or(String::new(), |x| format!("{x}"))
}

impl Sweep {
    /// The first seven columns of case `c`'s row: a pure function of the sweep file.
    pub fn case_prefix(&self, c: &Case) -> String {
        let f = &self.file;
        format!(
            "{},{},{},{},{},{},{}",
            c.index,
            f.controllers[c.controller].label(),
            kind_label(&f.current_kind[c.kind]),
            c.speed,
            c.direction_deg,
            c.seed,
            f.perturbations[c.perturbation].name
        )
    }

    /// The first five columns of bisection job `j`'s row.
    pub fn threshold_prefix(&self, j: usize) -> String {
        let (c, seed, dir) = self.bisections[j - self.cases.len()];
        format!(
            "{j},{},{seed},{dir},{}",
            self.file.controllers[c].label(),
            kind_label(&self.file.current_kind[0])
        )
    }
}

/// Run the jobs of shard (k, n) (k in 1..=n); `progress` after each job.
pub fn run(sweep: &Sweep, shard: (usize, usize), progress: &(dyn Fn() + Sync)) -> Result<Results> {
    let (k, n) = shard;
    let _ = (k, n);
    let mine = sweep.jobs(shard);
    // (job, case row, threshold row, wall seconds)
    type Row = (usize, Option<String>, Option<String>, f64);
    let out: Vec<Result<Row>> = mine
        .par_iter()
        .map(|&j| {
            let t0 = std::time::Instant::now();
            let r = if j < sweep.cases.len() {
                let c = &sweep.cases[j];
                // a world that cannot be simulated is a failed case, not a failed sweep
                let o = match Sweep::outcome(&sweep.case_world(c)?) {
                    Ok(o) => o,
                    Err(Error::Simulation { .. }) => Outcome::failed(),
                    Err(e) => return Err(e),
                };
                let b = |x: bool| u8::from(x);
                let row = format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    sweep.case_prefix(c),
                    b(o.claims.path_convergence),
                    b(o.claims.common_speed),
                    b(o.claims.gaps_in_band),
                    b(o.claims.no_overlap),
                    b(o.platoon),
                    o.contacts,
                    b(o.success),
                    opt(o.convergence_time_s),
                    opt(Some(o.final_max_abs_phi)),
                    opt(Some(o.final_rms_phi)),
                    opt(o.min_hull_clearance_m),
                    b(o.stopped)
                );
                (j, Some(row), None)
            } else {
                let (c, seed, dir) = sweep.bisections[j - sweep.cases.len()];
                let (v, runs) = sweep.threshold(c, seed, dir)?;
                let row = format!("{},{v},{runs}", sweep.threshold_prefix(j));
                (j, None, Some(row))
            };
            progress();
            Ok((r.0, r.1, r.2, t0.elapsed().as_secs_f64()))
        })
        .collect();
    let mut res = Results::default();
    for o in out {
        let (j, c, t, w) = o?;
        if let Some(c) = c {
            res.cases.push((j, c));
        }
        if let Some(t) = t {
            res.thresholds.push((j, t));
        }
        res.timing.push((j, w));
    }
    Ok(res)
}

/// The CSV texts (results, thresholds, timing) of `res`, rows by job index.
pub fn csv(res: &Results) -> (String, String, String) {
    let mut c = res.cases.clone();
    c.sort_by_key(|r| r.0);
    let mut t = res.thresholds.clone();
    t.sort_by_key(|r| r.0);
    let mut w = res.timing.clone();
    w.sort_by_key(|r| r.0);
    let join = |h: &str, rows: &[(usize, String)]| {
        let mut s = String::from(h);
        s.push('\n');
        for (_, r) in rows {
            s.push_str(r);
            s.push('\n');
        }
        s
    };
    let mut timing = String::from("job,wall_s\n");
    for (j, s) in &w {
        let _ = writeln!(timing, "{j},{s:.6}");
    }
    (join(CASES_HEADER, &c), join(THRESHOLDS_HEADER, &t), timing)
}

/// Read back rows written by [`csv`] (for `merge`), checking each as [`run`] would
/// have written it for this sweep: the directory's manifest, the header, the width,
/// every field's type and range, that the identifying columns match the job, and that
/// no job appears twice.
pub fn read(dir: &Path, sweep: &Sweep) -> Result<Results> {
    crate::output::outdir::verify(dir, Some("sweep"))?;
    let idp = dir.join("sweep.id");
    let id = std::fs::read_to_string(&idp).map_err(|source| Error::Read {
        path: idp.clone(),
        source,
    })?;
    if id.trim() != sweep.fingerprint() {
        return Err(Error::invalid(
            &idp,
            "fingerprint",
            format!(
                "these rows come from another sweep ({}), not {} ({})",
                id.trim(),
                sweep.source.display(),
                sweep.fingerprint()
            ),
        ));
    }
    let mut res = Results::default();
    let rd = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p).map_err(|source| Error::Read { path: p, source })
    };
    let total = sweep.cases.len() + sweep.bisections.len();
    let mut first_line = std::collections::HashMap::new();
    for (name, header, dest) in [
        ("results.csv", CASES_HEADER, 0),
        ("thresholds.csv", THRESHOLDS_HEADER, 1),
    ] {
        let text = rd(name)?;
        let path = dir.join(name);
        for (line, c) in csv_rows(&path, &text, header)? {
            let bad = |msg: String| Error::Parse {
                path: path.clone(),
                line,
                col: 1,
                msg,
            };
            let j = c[0]
                .parse::<usize>()
                .map_err(|_| bad("row does not start with a job index".into()))?;
            let is_case = j < sweep.cases.len();
            if j >= total || is_case != (dest == 0) {
                return Err(bad(format!("job {j} does not belong in {name} of this sweep")));
            }
            if let Some(first) = first_line.insert(j, line) {
                return Err(bad(format!(
                    "job {j} appears twice in this shard (first on line {first})"
                )));
            }
            let (prefix, width) = if dest == 0 {
                check_case_row(&c).map_err(bad)?;
                (sweep.case_prefix(&sweep.cases[j]), 7)
            } else {
                check_threshold_row(&c).map_err(bad)?;
                if let Some(t) = &sweep.file.thresholds {
                    let v: f64 = c[5].parse().unwrap_or(f64::NAN);
                    if v > t.max_speed {
                        return Err(bad(format!(
                            "threshold {} m/s above the sweep's max_speed {}",
                            c[5], t.max_speed
                        )));
                    }
                }
                (sweep.threshold_prefix(j), 5)
            };
            let got = c[..width].join(",");
            if got != prefix {
                return Err(bad(format!(
                    "`{got}` does not match job {j} of this sweep (`{prefix}`)"
                )));
            }
            let row = c.join(",");
            if dest == 0 {
                res.cases.push((j, row));
            } else {
                res.thresholds.push((j, row));
            }
        }
    }
    let tp = dir.join("timing.csv");
    let text = rd("timing.csv")?;
    let mut timed = std::collections::HashSet::new();
    for (line, c) in csv_rows(&tp, &text, "job,wall_s")? {
        let bad = |msg: String| Error::Parse {
            path: tp.clone(),
            line,
            col: 1,
            msg,
        };
        let j = c[0]
            .parse::<usize>()
            .ok()
            .filter(|j| first_line.contains_key(j))
            .ok_or_else(|| bad(format!("`{}` is not a job of this shard", c[0])))?;
        let w = c[1]
            .parse::<f64>()
            .ok()
            .filter(|w| w.is_finite() && *w >= 0.0)
            .ok_or_else(|| bad(format!("`{}` must be a finite number of seconds ≥ 0", c[1])))?;
        if !timed.insert(j) {
            return Err(bad(format!("job {j} appears twice")));
        }
        res.timing.push((j, w));
    }
    Ok(res)
}

/// Success rate by controller and speed, and threshold spread by controller.
pub fn table(sweep: &Sweep, res: &Results) -> String {
    let f = &sweep.file;
    let speeds = f.current_speed.values();
    let mut o = String::new();
    let _ = write!(
        o,
        "success rate (all four claims, no contact) by controller and current speed (m/s):\n{:<28}",
        "controller"
    );
    for s in &speeds {
        let _ = write!(o, " {s:>6.3}");
    }
    o.push('\n');
    let mut rows = res.cases.clone();
    rows.sort_by_key(|r| r.0);
    for (ci, c) in f.controllers.iter().enumerate() {
        let _ = write!(o, "{:<28}", c.label());
        for &s in &speeds {
            let (mut n, mut ok) = (0, 0);
            for (j, line) in &rows {
                let case = &sweep.cases[*j];
                if case.controller == ci && case.speed == s {
                    n += 1;
                    ok += usize::from(line.split(',').nth(13) == Some("1"));
                }
            }
            if n == 0 {
                let _ = write!(o, " {:>6}", "-");
            } else {
                let _ = write!(o, " {:>5.0}%", 100.0 * ok as f64 / n as f64);
            }
        }
        o.push('\n');
    }
    if !res.thresholds.is_empty() {
        let _ = writeln!(
            o,
            "threshold current speed (largest with success, bisection per seed and direction):"
        );
        for (ci, c) in f.controllers.iter().enumerate() {
            let v: Vec<f64> = res
                .thresholds
                .iter()
                .filter(|(j, _)| sweep.bisections[*j - sweep.cases.len()].0 == ci)
                .filter_map(|(_, l)| l.split(',').nth(5).and_then(|x| x.parse().ok()))
                .collect();
            if v.is_empty() {
                continue;
            }
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let _ = writeln!(
                o,
                "  {:<28} mean {mean:.3} m/s, sd {sd:.3}, min {lo:.3}, max {hi:.3} ({} bisections)",
                c.label(),
                v.len()
            );
        }
    }
    o
}
