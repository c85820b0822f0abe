//! A recording against a run: each vessel's position difference over time. At every
//! logged instant t ≥ `after_s` (log times from its first pose, run times from 0) that
//! the run covers, the run's position at t (linear between its samples; exact at a
//! sample) is subtracted from the logged one, over the world's dimension. Reported per
//! vessel: RMS and largest |Δp| and when; the series is kept for a CSV.

use super::Recording;
use crate::error::{Error, Result};
use serde::Serialize;

/// One vessel's difference.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct VesselDifference {
    /// Robot id (1-based).
    pub robot: usize,
    /// Its name in the log.
    pub name: String,
    /// Instants compared.
    pub samples: usize,
    /// RMS of |Δp| (m).
    pub rms_m: f64,
    /// Largest |Δp| (m).
    pub max_m: f64,
    /// When the largest was seen (s).
    pub max_t_s: f64,
}

/// A log compared with a run.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Differences are taken from this time on (s).
    pub after_s: f64,
    /// The compared span (s): from, to.
    pub span_s: [f64; 2],
    /// Per vessel.
    pub vessels: Vec<VesselDifference>,
    /// (t, robot, |Δp|) at every compared instant, robot 1-based.
    #[serde(skip)]
    pub series: Vec<(f64, usize, f64)>,
}

/// Compare `rec` with a run's samples (`times`, `pos[k][i]`) in `dim` dimensions.
pub fn compare(rec: &Recording, times: &[f64], pos: &[Vec<[f64; 3]>], dim: usize, after_s: f64) -> Result<Comparison> {
    let n = rec.robots;
    if pos.first().is_none_or(|p| p.len() != n) {
        return Err(Error::invalid(
            &rec.path,
            "robots",
            format!(
                "the log has {n} robots; the run has {}",
                pos.first().map_or(0, |p| p.len())
            ),
        ));
    }
    if !(after_s.is_finite() && after_s >= 0.0) {
        return Err(Error::invalid(&rec.path, "--after", format!("{after_s}: a time ≥ 0 s")));
    }
    let end = times
        .last()
        .copied()
        .unwrap_or(0.0)
        .min(*rec.times.last().unwrap_or(&0.0));
    let mut sum = vec![0.0; n];
    let mut out: Vec<VesselDifference> = (0..n)
        .map(|i| VesselDifference {
            robot: i + 1,
            name: rec.names[i].clone(),
            samples: 0,
            rms_m: 0.0,
            max_m: 0.0,
            max_t_s: 0.0,
        })
        .collect();
    let mut series = Vec::new();
    let mut j = 0;
    let mut first = None;
    for (k, &t) in rec.times.iter().enumerate() {
        if t < after_s || t > end + 1e-9 {
            continue;
        }
        // a log instant within 1 ns of a run sample is that sample (the log's stamps
        // are whole nanoseconds)
        while j + 1 < times.len() && times[j + 1] <= t + 1e-9 {
            j += 1;
        }
        let w = if j + 1 < times.len() && times[j + 1] > times[j] && t > times[j] + 1e-9 {
            (t - times[j]) / (times[j + 1] - times[j])
        } else {
            0.0
        };
        first.get_or_insert(t);
        for (i, p) in rec.at(k).iter().enumerate() {
            let a = pos[j][i];
            let b = pos[(j + 1).min(times.len() - 1)][i];
            let d = (0..dim)
                .map(|c| (p.x[c] - ((1.0 - w) * a[c] + w * b[c])).powi(2))
                .sum::<f64>()
                .sqrt();
            let v = &mut out[i];
            v.samples += 1;
            sum[i] += d * d;
            if d > v.max_m {
                v.max_m = d;
                v.max_t_s = t;
            }
            series.push((t, i + 1, d));
        }
    }
    let Some(from) = first else {
        return Err(Error::invalid(
            &rec.path,
            "--after",
            format!("no logged instant between {after_s} s and the end of the shorter record ({end} s)"),
        ));
    };
    for (i, v) in out.iter_mut().enumerate() {
        v.rms_m = (sum[i] / v.samples.max(1) as f64).sqrt();
    }
    Ok(Comparison {
        after_s,
        span_s: [from, end],
        vessels: out,
        series,
    })
}
