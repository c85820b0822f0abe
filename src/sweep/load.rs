//! Loading a sweep file: every field checked against its limits (naming the field and
//! the allowed range), the job count bounded before anything is allocated, the case
//! grid and bisection list built, and the worlds at the extremes validated.
//!
//! Not covered here: building one job's world ([`super::Sweep::world`]) and running
//! jobs ([`super::run`]).

use super::{
    Case, CaseVariant, CurrentKind, Sweep, SweepFile, Values, Variant, DEFAULT_SUCCESS, FILTER_OFF, FILTER_ON,
    MAX_BISECTION_STEPS, MAX_DIRECTION_DEG, MAX_ENTRIES, MAX_JITTER_M, MAX_JITTER_OMEGA, MAX_JOBS, MAX_PERCENT,
    MAX_SPEED, MAX_VALUES,
};
use crate::error::{Error, Result};
use crate::number::{text, Style};
use std::path::Path;

/// Read and validate a sweep file and its base world (relative to the sweep file).
pub fn load(path: &Path) -> Result<Sweep> {
    let file: SweepFile = crate::config::read_ron(path)?;
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
    let world = crate::world::load(&base_path, None)?;
    // the file as written: a Random start is drawn again for every seed
    let raw: crate::world::WorldFile = crate::config::read_ron(&base_path)?;
    let ck = Checker { path };
    let speeds = ck.axis(
        "current_speed",
        &file.current_speed,
        0.0,
        MAX_SPEED,
        " m/s (the direction axis sets the sign)",
    )?;
    let dirs = ck.axis(
        "current_direction_deg",
        &file.current_direction_deg,
        -MAX_DIRECTION_DEG,
        MAX_DIRECTION_DEG,
        " degrees",
    )?;
    ck.list_lengths(&file)?;
    ck.controllers(&file)?;
    ck.current_kinds(&file)?;
    ck.perturbations(&file)?;
    ck.thresholds(&file)?;
    ck.plant_fields(&file, &world)?;
    ck.start_jitter(&file, &raw)?;
    let success = ck.success(&file)?;
    let seeds = if file.seeds.is_empty() {
        vec![world.seed]
    } else {
        file.seeds.clone()
    };
    let filters = ck.safety_filter(&file)?;
    ck.job_count(&file, speeds.len(), dirs.len(), seeds.len())?;
    let mut variants = Vec::new();
    for c in 0..file.controllers.len() {
        for &f in &filters {
            let mut columns = vec![file.controllers[c].label()];
            if let Some(on) = f {
                columns.push(if on { FILTER_ON } else { FILTER_OFF }.to_string());
            }
            variants.push(CaseVariant {
                controller: c,
                safety_filter: f,
                columns,
            });
        }
    }
    let cases = grid(&file, &variants, &speeds, &dirs, &seeds);
    let mut bisections = Vec::new();
    if file.thresholds.is_some() {
        for v in 0..variants.len() {
            for &seed in &seeds {
                for &d in &dirs {
                    bisections.push((v, seed, d));
                }
            }
        }
    }
    let sw = Sweep {
        base: raw,
        variants,
        success,
        base_path,
        source: path.to_path_buf(),
        file,
        cases,
        bisections,
    };
    sw.validate_corners(&speeds, &dirs, &seeds)?;
    Ok(sw)
}

/// Every case of the grid, in job order: variant, kind, speed, direction, seed,
/// perturbation (the last varying fastest); every variant gets the same cases.
fn grid(file: &SweepFile, variants: &[CaseVariant], speeds: &[f64], dirs: &[f64], seeds: &[u64]) -> Vec<Case> {
    let mut cases = Vec::new();
    for (v, var) in variants.iter().enumerate() {
        let c = var.controller;
        for kind in 0..file.current_kind.len() {
            for &speed in speeds {
                for &direction_deg in dirs {
                    for &seed in seeds {
                        for perturbation in 0..file.perturbations.len() {
                            let index = cases.len();
                            cases.push(Case {
                                index,
                                variant: v,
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
    cases
}

/// The field checks of one sweep file; each error names the field of `path`.
struct Checker<'a> {
    path: &'a Path,
}

impl Checker<'_> {
    /// The arms of the safety-filter axis: [None] without it, else one or two distinct
    /// settings.
    fn safety_filter(&self, file: &SweepFile) -> Result<Vec<Option<bool>>> {
        let Some(list) = &file.safety_filter else {
            return Ok(vec![None]);
        };
        if list.is_empty() || list.len() > 2 || (list.len() == 2 && list[0] == list[1]) {
            return Err(self.bad(
                "safety_filter",
                format!(
                    "{} entries; allowed: [false, true], [true, false], [false] or [true] (each setting once)",
                    list.len()
                ),
            ));
        }
        Ok(list.iter().map(|&b| Some(b)).collect())
    }

    fn bad(&self, f: &str, m: String) -> Error {
        Error::invalid(self.path, f, m)
    }

    /// `v` in [lo, hi] (or (lo, hi] with `open_lo`), finite; each bound names the field
    /// and the allowed range.
    fn within(&self, f: &str, v: f64, lo: f64, hi: f64, open_lo: bool, unit: &str) -> Result<()> {
        let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
        if ok {
            Ok(())
        } else {
            let l = if open_lo { "(" } else { "[" };
            Err(self.bad(
                f,
                format!(
                    "{} is outside the allowed {l}{}, {}]{unit}",
                    text(v, Style::SWEEP_MESSAGE),
                    text(lo, Style::SWEEP_MESSAGE),
                    text(hi, Style::SWEEP_MESSAGE)
                ),
            ))
        }
    }

    /// The values of one axis, each in [lo, hi], at most [`MAX_VALUES`] of them.
    fn axis(&self, f: &str, v: &Values, lo: f64, hi: f64, unit: &str) -> Result<Vec<f64>> {
        match v {
            Values::List(x) => {
                if x.is_empty() {
                    return Err(self.bad(f, "needs at least one value".into()));
                }
                if x.len() > MAX_VALUES {
                    return Err(self.bad(
                        &format!("{f}.List"),
                        format!("{} values; at most {MAX_VALUES} are allowed", x.len()),
                    ));
                }
                for (k, &e) in x.iter().enumerate() {
                    self.within(&format!("{f}.List[{k}]"), e, lo, hi, false, unit)?;
                }
            }
            Values::Range { start, stop, steps } => {
                if !(1..=MAX_VALUES).contains(steps) {
                    return Err(self.bad(
                        &format!("{f}.Range.steps"),
                        format!("{steps} is outside the allowed [1, {MAX_VALUES}] values"),
                    ));
                }
                self.within(&format!("{f}.Range.start"), *start, lo, hi, false, unit)?;
                self.within(&format!("{f}.Range.stop"), *stop, lo, hi, false, unit)?;
            }
        }
        Ok(v.values())
    }

    /// At most [`MAX_VALUES`] seeds; between one and [`MAX_ENTRIES`] controllers, kinds
    /// and perturbations.
    fn list_lengths(&self, file: &SweepFile) -> Result<()> {
        if file.seeds.len() > MAX_VALUES {
            return Err(self.bad(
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
                return Err(self.bad(f, "needs at least one entry".into()));
            }
            if n > MAX_ENTRIES {
                return Err(self.bad(f, format!("{n} entries; at most {MAX_ENTRIES} are allowed")));
            }
        }
        Ok(())
    }

    /// The parameters of each controller variant.
    fn controllers(&self, file: &SweepFile) -> Result<()> {
        for (k, v) in file.controllers.iter().enumerate() {
            match v {
                Variant::Dgvf => {}
                Variant::DgvfObserver { bandwidth } => self.within(
                    &format!("controllers[{k}].DgvfObserver.bandwidth"),
                    *bandwidth,
                    0.0,
                    1e3,
                    true,
                    " 1/s",
                )?,
                Variant::FixedOrdering { kc, spacing, .. } => {
                    self.within(&format!("controllers[{k}].FixedOrdering.kc"), *kc, 0.0, 1e3, true, "")?;
                    self.within(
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
        Ok(())
    }

    /// The parameters of each kind of current.
    fn current_kinds(&self, file: &SweepFile) -> Result<()> {
        for (k, c) in file.current_kind.iter().enumerate() {
            match c {
                CurrentKind::Uniform => {}
                CurrentKind::Gust { frequency_hz, fraction } => {
                    self.within(
                        &format!("current_kind[{k}].Gust.frequency_hz"),
                        *frequency_hz,
                        0.0,
                        100.0,
                        false,
                        " Hz",
                    )?;
                    self.within(
                        &format!("current_kind[{k}].Gust.fraction"),
                        *fraction,
                        0.0,
                        10.0,
                        false,
                        "",
                    )?;
                }
                CurrentKind::Vortex { core_radius } => self.within(
                    &format!("current_kind[{k}].Vortex.core_radius"),
                    *core_radius,
                    0.0,
                    1e4,
                    true,
                    " m",
                )?,
                CurrentKind::Turbulence { correlation_time_s } => self.within(
                    &format!("current_kind[{k}].Turbulence.correlation_time_s"),
                    *correlation_time_s,
                    0.1,
                    1e3,
                    false,
                    " s",
                )?,
                CurrentKind::Push {
                    force_n,
                    duration_s,
                    count,
                } => {
                    self.within(
                        &format!("current_kind[{k}].Push.force_n"),
                        *force_n,
                        0.0,
                        1e3,
                        false,
                        " N",
                    )?;
                    self.within(
                        &format!("current_kind[{k}].Push.duration_s"),
                        *duration_s,
                        0.0,
                        10.0,
                        true,
                        " s",
                    )?;
                    if !(1..=1000).contains(count) {
                        return Err(self.bad(
                            &format!("current_kind[{k}].Push.count"),
                            format!("{count} is outside the allowed [1, 1000]"),
                        ));
                    }
                }
                CurrentKind::MotorFault { scale } => self.within(
                    &format!("current_kind[{k}].MotorFault.scale"),
                    *scale,
                    0.0,
                    1.0,
                    false,
                    "",
                )?,
                CurrentKind::MocapDropout { probability } => self.within(
                    &format!("current_kind[{k}].MocapDropout.probability"),
                    *probability,
                    0.0,
                    0.99,
                    false,
                    "",
                )?,
                CurrentKind::LatencyJitter { jitter_s } => self.within(
                    &format!("current_kind[{k}].LatencyJitter.jitter_s"),
                    *jitter_s,
                    0.0,
                    1.0,
                    false,
                    " s",
                )?,
            }
        }
        Ok(())
    }

    /// Each perturbation's name (a CSV label) and percentages.
    fn perturbations(&self, file: &SweepFile) -> Result<()> {
        for (k, p) in file.perturbations.iter().enumerate() {
            if p.name.is_empty() || p.name.contains([',', '"', '\n', '\r']) {
                return Err(self.bad(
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
                self.within(&format!("perturbations[{k}].{f}"), v, 0.0, MAX_PERCENT, false, " %")?;
            }
        }
        Ok(())
    }

    /// The bisection's upper end, and a tolerance its halvings can reach.
    fn thresholds(&self, file: &SweepFile) -> Result<()> {
        if let Some(t) = &file.thresholds {
            self.within("thresholds.max_speed", t.max_speed, 0.0, MAX_SPEED, true, " m/s")?;
            let least = t.max_speed / 2f64.powi(MAX_BISECTION_STEPS as i32);
            if !(t.tolerance > 0.0) || !t.tolerance.is_finite() {
                return Err(self.bad(
                    "thresholds.tolerance",
                    format!(
                        "{} m/s is {}: the bisection's tolerance is a positive width, at least {} m/s",
                        text(t.tolerance, Style::SWEEP_MESSAGE),
                        if t.tolerance.is_finite() {
                            if t.tolerance < 0.0 {
                                "negative"
                            } else {
                                "zero"
                            }
                        } else {
                            "not a finite number"
                        },
                        text(least, Style::SWEEP_MESSAGE)
                    ),
                ));
            }
            if t.tolerance < least {
                return Err(self.bad(
                    "thresholds.tolerance",
                    format!(
                        "{} m/s is finer than {MAX_BISECTION_STEPS} halvings of the bracket [0, {}] can reach; at least {} m/s is allowed",
                        text(t.tolerance, Style::SWEEP_MESSAGE),
                        text(t.max_speed, Style::SWEEP_MESSAGE),
                        text(least, Style::SWEEP_MESSAGE)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// What depends on the base world's plant: `si_direction` only for single
    /// integrators (with the world's dimension), which take only uniform currents.
    fn plant_fields(&self, file: &SweepFile, world: &crate::World) -> Result<()> {
        let tank = matches!(world.plant, crate::world::Plant::Tank(_));
        if tank {
            // the vessel perturbations change the pool model's l₁…l₇
            if let Some(k) = file
                .perturbations
                .iter()
                .position(|p| p.model_percent > 0.0 || p.mass_percent > 0.0 || p.thrust_percent > 0.0)
            {
                return Err(self.bad(
                    &format!("perturbations[{k}]"),
                    "perturbs a pool vessel's model; tank vehicles take no perturbations (leave every percentage 0)"
                        .into(),
                ));
            }
        }
        let pool = tank || matches!(world.plant, crate::world::Plant::Pool(_));
        if let Some(d) = &file.si_direction {
            if pool {
                return Err(self.bad(
                    "si_direction",
                    "only for single-integrator worlds; pool and tank worlds get a current".into(),
                ));
            }
            if d.len() != world.dim || d.iter().all(|x| *x == 0.0) {
                return Err(self.bad("si_direction", format!("needs {} components, not all zero", world.dim)));
            }
            for (k, &x) in d.iter().enumerate() {
                self.within(&format!("si_direction[{k}]"), x, -1e3, 1e3, false, "")?;
            }
        }
        if tank {
            if let Some(k) = file.current_kind.iter().position(|k| {
                matches!(
                    k,
                    CurrentKind::Push { .. }
                        | CurrentKind::MotorFault { .. }
                        | CurrentKind::MocapDropout { .. }
                        | CurrentKind::LatencyJitter { .. }
                )
            }) {
                return Err(self.bad(
                    &format!("current_kind[{k}]"),
                    "pushes, motor faults, mocap dropouts and latency jitter act on pool worlds; a tank takes Uniform, Gust, Vortex or Turbulence".into(),
                ));
            }
        }
        if !pool && file.current_kind.iter().any(|k| *k != CurrentKind::Uniform) {
            return Err(self.bad(
                "current_kind",
                "single-integrator worlds take only Uniform (a constant dᵢ)".into(),
            ));
        }
        Ok(())
    }

    /// The start jitter: each amount in its range, and only for an `Explicit` base.
    fn start_jitter(&self, file: &SweepFile, raw: &crate::world::WorldFile) -> Result<()> {
        let Some(j) = &file.start_jitter else {
            return Ok(());
        };
        self.within("start_jitter.position_m", j.position_m, 0.0, MAX_JITTER_M, false, " m")?;
        self.within(
            "start_jitter.heading_rad",
            j.heading_rad,
            0.0,
            std::f64::consts::PI,
            false,
            " rad",
        )?;
        self.within("start_jitter.omega", j.omega, 0.0, MAX_JITTER_OMEGA, false, "")?;
        if matches!(raw.robots, crate::world::RobotsSpec::Random { .. }) {
            return Err(self.bad(
                "start_jitter",
                "the base world's start is Random, already drawn per seed; jitter perturbs an Explicit start".into(),
            ));
        }
        Ok(())
    }

    /// The success definition: one to five distinct criteria.
    fn success(&self, file: &SweepFile) -> Result<Vec<super::Criterion>> {
        let Some(s) = &file.success else {
            return Ok(DEFAULT_SUCCESS.to_vec());
        };
        if s.is_empty() {
            return Err(self.bad(
                "success",
                "needs at least one of PathConvergence, CommonSpeed, GapsInBand, NoOverlap, NoContact".into(),
            ));
        }
        for (k, c) in s.iter().enumerate() {
            if s[..k].contains(c) {
                return Err(self.bad(&format!("success[{k}]"), format!("{c:?} is listed twice")));
            }
        }
        Ok(s.clone())
    }

    /// Cases plus bisections, counted before allocating, at most [`MAX_JOBS`].
    fn job_count(&self, file: &SweepFile, n_speeds: usize, n_dirs: usize, n_seeds: usize) -> Result<()> {
        let arms = file.safety_filter.as_ref().map_or(1, Vec::len);
        let n_cases = [
            file.controllers.len() * arms,
            file.current_kind.len(),
            n_speeds,
            n_dirs,
            n_seeds,
            file.perturbations.len(),
        ]
        .iter()
        .fold(1u128, |a, &b| a * b as u128);
        let n_bis = if file.thresholds.is_some() {
            (file.controllers.len() * arms * n_seeds * n_dirs) as u128
        } else {
            0
        };
        if n_cases + n_bis > MAX_JOBS as u128 {
            return Err(self.bad(
                "cases",
                format!(
                    "controllers ({}){} × current_kind ({}) × current_speed ({}) × current_direction_deg ({}) × seeds ({}) × perturbations ({}) = {n_cases} cases{}; at most {MAX_JOBS} jobs are allowed: use fewer values or split the study",
                    file.controllers.len(),
                    if arms > 1 { format!(" × safety_filter ({arms})") } else { String::new() },
                    file.current_kind.len(),
                    n_speeds,
                    n_dirs,
                    n_seeds,
                    file.perturbations.len(),
                    if n_bis > 0 { format!(" and {n_bis} bisections") } else { String::new() },
                ),
            ));
        }
        Ok(())
    }
}

impl Sweep {
    /// Build (and so validate) the worlds at the extremes: every variant, kind and
    /// perturbation at the largest speed, the bisection's upper end, and every seed.
    fn validate_corners(&self, speeds: &[f64], dirs: &[f64], seeds: &[u64]) -> Result<()> {
        let vmax = speeds.iter().copied().fold(0.0, f64::max);
        let (d0, s0) = (dirs[0], seeds[0]);
        for c in 0..self.variants.len() {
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
}
