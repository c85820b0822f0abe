//! Running sweep jobs: one case (simulate, judge, format its results.csv row) or one
//! bisection (the threshold speed and its thresholds.csv row), a shard's jobs in
//! parallel with the `parallel` feature (rayon) and one after another without it; the
//! rows are collected in job order either way, so the results do not depend on threads.
//!
//! Not covered here: writing or reading the files ([`super::csv`], [`super::read`]).

use super::{Case, CurrentKind, Outcome, Results, Sweep, MAX_BISECTION_STEPS};
use crate::error::{Error, Result};
#[cfg(feature = "parallel")]
use rayon::prelude::*;

impl Sweep {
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

    /// Whether `o` is a success by this sweep's definition (every criterion holds; a
    /// case whose simulation could not finish never is).
    pub fn judge(&self, o: &Outcome) -> bool {
        o.final_max_abs_phi.is_finite() && self.success.iter().all(|c| c.holds(o))
    }

    /// Variant `variant`'s largest speed in [0, max] with success, by bisection (first
    /// kind and perturbation).
    pub fn threshold(&self, variant: usize, seed: u64, dir: f64) -> Result<(f64, usize)> {
        let t = self
            .file
            .thresholds
            .as_ref()
            .map_or((1.0, 0.01), |t| (t.max_speed, t.tolerance));
        let ok = |v: f64| -> Result<bool> {
            match Sweep::outcome(&self.world(variant, 0, v, dir, seed, 0)?) {
                Ok(o) => Ok(self.judge(&o)),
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

/// The label of a current kind in results.csv and thresholds.csv.
pub(super) fn kind_label(k: &CurrentKind) -> String {
    match k {
        CurrentKind::Uniform => "uniform".into(),
        CurrentKind::Gust { frequency_hz, fraction } => format!("gust({frequency_hz}Hz;{fraction})"),
        CurrentKind::Vortex { core_radius } => format!("vortex({core_radius}m)"),
        CurrentKind::Turbulence { correlation_time_s } => format!("turbulence({correlation_time_s}s)"),
        CurrentKind::Push {
            force_n,
            duration_s,
            count,
        } => format!("push({count}x{force_n}N;{duration_s}s)"),
        CurrentKind::MotorFault { scale } => format!("motor-fault({scale})"),
        CurrentKind::MocapDropout { probability } => format!("dropout({probability})"),
        CurrentKind::LatencyJitter { jitter_s } => format!("jitter({jitter_s}s)"),
    }
}

/// A number, or an empty field when there is none (or it is not finite: a case that
/// could not finish).
use crate::output::report::float_text;

fn opt(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map_or(String::new(), crate::output::report::float_text)
}

impl Sweep {
    /// The first seven columns of case `c`'s row: a pure function of the sweep file.
    pub fn case_prefix(&self, c: &Case) -> String {
        let f = &self.file;
        format!(
            "{},{},{},{},{},{},{}",
            c.index,
            self.variants[c.variant].name(),
            kind_label(&f.current_kind[c.kind]),
            float_text(c.speed),
            float_text(c.direction_deg),
            c.seed,
            f.perturbations[c.perturbation].name
        )
    }

    /// The first five columns of bisection job `j`'s row.
    pub fn threshold_prefix(&self, j: usize) -> String {
        let (v, seed, dir) = self.bisections[j - self.cases.len()];
        format!(
            "{j},{},{seed},{},{}",
            self.variants[v].name(),
            float_text(dir),
            kind_label(&self.file.current_kind[0])
        )
    }
}

/// One job's output: (job, case row, threshold row, wall seconds).
type Row = (usize, Option<String>, Option<String>, f64);

/// Run the jobs of shard (k, n) (k in 1..=n); `progress` after each job.
pub fn run(sweep: &Sweep, shard: (usize, usize), progress: &(dyn Fn() + Sync)) -> Result<Results> {
    let mine = sweep.jobs(shard);
    // an indexed iterator collected into a Vec keeps the job order, in parallel or not
    #[cfg(feature = "parallel")]
    let out: Vec<Result<Row>> = mine.par_iter().map(|&j| job(sweep, j, progress)).collect();
    #[cfg(not(feature = "parallel"))]
    let out: Vec<Result<Row>> = mine.iter().map(|&j| job(sweep, j, progress)).collect();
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

/// Run job `j` (a case or a bisection) and time it; `progress` after it.
fn job(sweep: &Sweep, j: usize, progress: &(dyn Fn() + Sync)) -> Result<Row> {
    let t0 = std::time::Instant::now();
    let r = if j < sweep.cases.len() {
        let c = &sweep.cases[j];
        // a world that cannot be simulated is a failed case, not a failed sweep
        let w = sweep.case_world(c)?;
        let mut o = match Sweep::outcome(&w) {
            Ok(o) => o,
            Err(Error::Simulation { .. }) => Outcome::failed(),
            Err(e) => return Err(e),
        };
        o.success = sweep.judge(&o);
        let start = super::worlds::start_fingerprint(&w);
        (j, Some(case_row(sweep, c, &o, &start)), None)
    } else {
        let (v, seed, dir) = sweep.bisections[j - sweep.cases.len()];
        let (v, runs) = sweep.threshold(v, seed, dir)?;
        let row = format!("{},{},{runs}", sweep.threshold_prefix(j), float_text(v));
        (j, None, Some(row))
    };
    progress();
    Ok((r.0, r.1, r.2, t0.elapsed().as_secs_f64()))
}

/// The results.csv row of case `c` with outcome `o`.
fn case_row(sweep: &Sweep, c: &Case, o: &Outcome, start: &str) -> String {
    let b = |x: bool| u8::from(x);
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{start}",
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
    )
}
