//! Definition 2 (spontaneous-ordering platoon) measured on recorded states only.
//!
//! Over the final window [t_last − W, t_last], on the robots alive there:
//! 1. path convergence: maxⱼ |φᵢⱼ| ≤ tol_φ;
//! 2. common non-zero speed: |ω̇ᵢ − ω̇ₖ| ≤ tol_ω̇ and |ω̇ᵢ| ≥ min_speed (0.5);
//! 3. adjacent gaps in band: r < ω_{s[k+1]} − ω_{s[k]} < R (sorted ω);
//! 4. never overlapped: over the whole run |ωᵢ − ωₖ| > r for all alive pairs
//!    (samples and the integrator's step monitor).
//!
//! Convergence time: the first sample time from which max |φ| ≤ tol_φ to the end.

use crate::sim::trajectory::{Overlap, Trajectory};
use crate::world::MetricsSpec;
use serde::Serialize;

/// The four claims of Definition 2.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Claims {
    pub path_convergence: bool,
    pub common_speed: bool,
    pub gaps_in_band: bool,
    pub no_overlap: bool,
}

impl Claims {
    pub fn all(&self) -> bool {
        self.path_convergence && self.common_speed && self.gaps_in_band && self.no_overlap
    }
}

/// What the run shows, in the units of the world (m, s, 1/s).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Metrics {
    pub claims: Claims,
    pub platoon: bool,
    pub convergence_time_s: Option<f64>,
    /// 1-based ids of the alive robots by ascending final ω.
    pub ordering: Vec<usize>,
    /// ω gaps between consecutive robots of `ordering`.
    pub final_gaps: Vec<f64>,
    /// ω̇ at the last sample, aligned with `alive`.
    pub final_omega_dot: Vec<f64>,
    /// maxᵢⱼ |φᵢⱼ| over alive robots at the last sample (m).
    pub final_max_abs_phi: f64,
    /// Largest |φ| over the final window (m).
    pub window_max_abs_phi: f64,
    /// Largest |ω̇ᵢ − ω̇ₖ| and smallest |ω̇ᵢ| over the final window.
    pub window_omega_dot_spread: f64,
    pub window_min_abs_omega_dot: f64,
    /// Smallest adjacent gap over the final window; None with fewer than two alive robots.
    pub window_min_gap: Option<f64>,
    /// Largest adjacent gap over the final window; None with fewer than two alive robots.
    pub window_max_gap: Option<f64>,
    /// Smallest |ωᵢ − ωₖ| between alive robots over the run.
    pub min_virtual_gap: Option<f64>,
    /// 1-based ids alive at the end.
    pub alive: Vec<usize>,
    pub overlaps: Vec<Overlap>,
    pub t_final: f64,
    pub window_start_s: f64,
}

/// Evaluate Definition 2 on `traj` with safety radius `r` and sensing radius `big_r`.
pub fn evaluate(traj: &Trajectory, spec: &MetricsSpec, r: f64, big_r: f64) -> Metrics {
    let n = traj.robots;
    let last = traj.len() - 1;
    let t_final = traj.times[last];
    let w0 = t_final - spec.final_window_s;
    let alive_end: Vec<usize> = (0..n).filter(|&i| traj.at(last)[i].alive).collect();
    let mut scratch: Vec<(f64, usize)> = Vec::with_capacity(n);

    let sorted = |k: usize, out: &mut Vec<(f64, usize)>| {
        out.clear();
        out.extend(
            traj.at(k)
                .iter()
                .enumerate()
                .filter(|(_, s)| s.alive)
                .map(|(i, s)| (s.omega, i)),
        );
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    };

    let (mut wphi, mut spread, mut wmin_speed) = (0.0_f64, 0.0_f64, f64::INFINITY);
    let (mut wmin_gap, mut wmax_gap) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut band_ok = true;
    for k in 0..traj.len() {
        if traj.times[k] < w0 - 1e-9 {
            continue;
        }
        let s = traj.at(k);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &i in &alive_end {
            let r = &s[i];
            wphi = wphi.max(r.max_abs_phi());
            // a non-finite ω̇ fails claim 2
            let wd = if r.omega_dot.is_finite() {
                r.omega_dot
            } else {
                f64::INFINITY
            };
            lo = lo.min(wd);
            hi = hi.max(if r.omega_dot.is_finite() { wd } else { f64::INFINITY });
            wmin_speed = wmin_speed.min(if r.omega_dot.is_finite() { wd.abs() } else { 0.0 });
        }
        if !alive_end.is_empty() {
            spread = spread.max(hi - lo);
        }
        sorted(k, &mut scratch);
        for p in scratch.windows(2) {
            let g = p[1].0 - p[0].0;
            wmin_gap = wmin_gap.min(g);
            wmax_gap = wmax_gap.max(g);
            if !(g > r && g < big_r) {
                band_ok = false;
            }
        }
    }

    // Claim 4 over the whole run.
    let mut min_gap = f64::INFINITY;
    for k in 0..traj.len() {
        sorted(k, &mut scratch);
        for p in scratch.windows(2) {
            min_gap = min_gap.min(p[1].0 - p[0].0);
        }
        min_gap = min_gap.min(traj.min_gap_between[k]);
    }
    let no_overlap = min_gap > r && traj.overlaps.is_empty() && traj.stopped.is_none();

    // Convergence time.
    let phi_at = |k: usize| {
        traj.at(k)
            .iter()
            .filter(|s| s.alive)
            .map(|s| s.max_abs_phi())
            .fold(0.0, f64::max)
    };
    let mut convergence_time_s = None;
    for k in (0..traj.len()).rev() {
        if phi_at(k) <= spec.tol_phi {
            convergence_time_s = Some(traj.times[k]);
        } else {
            break;
        }
    }

    sorted(last, &mut scratch);
    let ordering: Vec<usize> = scratch.iter().map(|p| p.1 + 1).collect();
    let final_gaps: Vec<f64> = scratch.windows(2).map(|p| p[1].0 - p[0].0).collect();
    let end = traj.at(last);
    let claims = Claims {
        path_convergence: !alive_end.is_empty() && wphi <= spec.tol_phi && traj.stopped.is_none(),
        common_speed: !alive_end.is_empty()
            && spread <= spec.tol_omega_dot
            && wmin_speed >= spec.min_speed
            && traj.stopped.is_none(),
        gaps_in_band: band_ok && traj.stopped.is_none(),
        no_overlap,
    };
    Metrics {
        claims,
        platoon: claims.all(),
        convergence_time_s,
        ordering,
        final_gaps,
        final_omega_dot: alive_end.iter().map(|&i| end[i].omega_dot).collect(),
        final_max_abs_phi: alive_end.iter().map(|&i| end[i].max_abs_phi()).fold(0.0, f64::max),
        window_max_abs_phi: wphi,
        window_omega_dot_spread: spread,
        window_min_abs_omega_dot: if wmin_speed.is_finite() { wmin_speed } else { 0.0 },
        window_min_gap: wmin_gap.is_finite().then_some(wmin_gap),
        window_max_gap: wmax_gap.is_finite().then_some(wmax_gap),
        min_virtual_gap: min_gap.is_finite().then_some(min_gap),
        alive: alive_end.iter().map(|i| i + 1).collect(),
        overlaps: traj.overlaps.clone(),
        t_final,
        window_start_s: w0.max(0.0),
    }
}
