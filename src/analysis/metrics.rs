//! Definition 2 (spontaneous-ordering platoon) measured on recorded states only
//! (docs/model.md, "Definition 2, measured").
//!
//! Covered: the four claims, the convergence time, the final ordering and gaps. Not
//! covered: the world's conditions C1–C5 (`world`), hull clearance (`safety`). Units:
//! m, s, 1/s; tolerances are the world's `metrics` settings, compared as given.
//!
//! Over the final window [t_last − W, t_last], on the robots alive there:
//! 1. path convergence: maxⱼ |φᵢⱼ| ≤ tol_φ;
//! 2. common non-zero speed: |ω̇ᵢ − ω̇ₖ| ≤ tol_ω̇ and |ω̇ᵢ| ≥ min_speed (0.5), on the
//!    sampled ω̇ or, with `rate_window_s` W > 0, on the mean rate (ω(t) − ω(t − W))/W
//!    (ω linear between samples, as it is recorded; W shortened to t near the start);
//! 3. adjacent gaps in band: r < ω_{s[k+1]} − ω_{s[k]} < R (sorted ω);
//! 4. never overlapped: over the whole run |ωᵢ − ωₖ| > r for all alive pairs
//!    (samples and the integrator's step monitor).
//!
//! Convergence time: the first sample time from which max |φ| ≤ tol_φ to the end.

use crate::sim::trajectory::{Overlap, Trajectory};
use crate::world::PlatoonTest;
use serde::Serialize;

/// The four claims of Definition 2.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Claims {
    /// Claim 1: every robot alive at the end stays within tol_φ of the path over the window.
    pub path_convergence: bool,
    /// Claim 2: their ω̇ agree within tol_ω̇ and are at least `min_speed` in magnitude.
    pub common_speed: bool,
    /// Claim 3: every adjacent ω gap lies in (r, R) over the window.
    pub gaps_in_band: bool,
    /// Claim 4: no pair's |ωᵢ − ωₖ| reached r over the whole run (samples and steps).
    pub no_overlap: bool,
}

impl Claims {
    /// All four claims hold.
    pub fn all(&self) -> bool {
        self.path_convergence && self.common_speed && self.gaps_in_band && self.no_overlap
    }
}

/// What the run shows, in the units of the world (m, s, 1/s).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Metrics {
    /// The four claims of Definition 2.
    pub claims: Claims,
    /// Whether the run is a platoon: all four claims hold.
    pub platoon: bool,
    /// First sample time from which max |φ| ≤ tol_φ to the end (s); None if not at the end.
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
    /// Smallest |ω̇ᵢ| over the final window (1/s; 0 if some ω̇ was not finite).
    pub window_min_abs_omega_dot: f64,
    /// Smallest adjacent gap over the final window; None with fewer than two alive robots.
    pub window_min_gap: Option<f64>,
    /// Largest adjacent gap over the final window; None with fewer than two alive robots.
    pub window_max_gap: Option<f64>,
    /// Smallest |ωᵢ − ωₖ| between alive robots over the run.
    pub min_virtual_gap: Option<f64>,
    /// 1-based ids alive at the end.
    pub alive: Vec<usize>,
    /// Every instant a pair reached r, as the integrator's step monitor saw it.
    pub overlaps: Vec<Overlap>,
    /// Time of the last sample (s).
    pub t_final: f64,
    /// Start of the final window (s), at least 0.
    pub window_start_s: f64,
}

/// Evaluate Definition 2 on `traj` with safety radius `r` and sensing radius `big_r`.
pub fn evaluate(traj: &Trajectory, spec: &PlatoonTest, r: f64, big_r: f64) -> Metrics {
    let n = traj.robots;
    let last = traj.len() - 1;
    let t_final = traj.times[last];
    let w0 = t_final - spec.final_window_s;
    let alive_end: Vec<usize> = (0..n).filter(|&i| traj.at(last)[i].alive).collect();
    let mut scratch: Vec<(f64, usize)> = Vec::with_capacity(n);

    let win = window(traj, w0, &alive_end, (r, big_r), spec.rate_window_s, &mut scratch);

    // Claim 4 over the whole run.
    let min_gap = min_gap_over_run(traj, &mut scratch);
    let no_overlap = min_gap > r && traj.overlaps.is_empty() && traj.stopped.is_none();

    let convergence_time_s = convergence_time(traj, spec.tol_phi);

    sorted(traj, last, &mut scratch);
    let ordering: Vec<usize> = scratch.iter().map(|p| p.1 + 1).collect();
    let final_gaps: Vec<f64> = scratch.windows(2).map(|p| p[1].0 - p[0].0).collect();
    let end = traj.at(last);
    let claims = Claims {
        path_convergence: !alive_end.is_empty() && win.max_abs_phi <= spec.tol_phi && traj.stopped.is_none(),
        common_speed: !alive_end.is_empty()
            && win.spread <= spec.tol_omega_dot
            && win.min_speed >= spec.min_speed
            && traj.stopped.is_none(),
        gaps_in_band: win.band_ok && traj.stopped.is_none(),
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
        window_max_abs_phi: win.max_abs_phi,
        window_omega_dot_spread: win.spread,
        window_min_abs_omega_dot: if win.min_speed.is_finite() { win.min_speed } else { 0.0 },
        window_min_gap: win.min_gap.is_finite().then_some(win.min_gap),
        window_max_gap: win.max_gap.is_finite().then_some(win.max_gap),
        min_virtual_gap: min_gap.is_finite().then_some(min_gap),
        alive: alive_end.iter().map(|i| i + 1).collect(),
        overlaps: traj.overlaps.clone(),
        t_final,
        window_start_s: w0.max(0.0),
    }
}

/// The alive robots of sample k as (ω, robot), by ascending ω (ties by index).
fn sorted(traj: &Trajectory, k: usize, out: &mut Vec<(f64, usize)>) {
    out.clear();
    out.extend(
        traj.at(k)
            .iter()
            .enumerate()
            .filter(|(_, s)| s.alive)
            .map(|(i, s)| (s.omega, i)),
    );
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
}

/// Extremes over the final window (claims 1–3).
struct Window {
    /// Largest |φ| of the robots alive at the end (m).
    max_abs_phi: f64,
    /// Largest max ω̇ − min ω̇ among them (1/s); a non-finite ω̇ makes it +∞.
    spread: f64,
    /// Smallest |ω̇| among them (1/s); 0 for a non-finite ω̇, +∞ with none.
    min_speed: f64,
    /// Smallest and largest adjacent gap of the alive robots (±∞ with none).
    min_gap: f64,
    max_gap: f64,
    /// Every adjacent gap in (r, R).
    band_ok: bool,
}

/// Claims 1–3 measured over the samples at or after `w0` (10⁻⁹ s slack), on the robots
/// alive at the end (φ, ω̇) and on every robot alive at each sample (gaps).
fn window(
    traj: &Trajectory,
    w0: f64,
    alive_end: &[usize],
    (r, big_r): (f64, f64),
    rate_window: f64,
    scratch: &mut Vec<(f64, usize)>,
) -> Window {
    let (mut wphi, mut spread, mut wmin_speed) = (0.0_f64, 0.0_f64, f64::INFINITY);
    let (mut wmin_gap, mut wmax_gap) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut band_ok = true;
    let mut lag = 0;
    for k in 0..traj.len() {
        if traj.times[k] < w0 - 1e-9 {
            continue;
        }
        let s = traj.at(k);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let back = (rate_window > 0.0).then(|| lagged(traj, k, rate_window, &mut lag));
        for &i in alive_end {
            let r = &s[i];
            wphi = wphi.max(r.max_abs_phi());
            let rate = match back {
                Some((j, a, span)) if span > 0.0 => {
                    let (p, q) = (traj.at(j)[i].omega, traj.at((j + 1).min(k))[i].omega);
                    (r.omega - ((1.0 - a) * p + a * q)) / span
                }
                _ => r.omega_dot,
            };
            // a non-finite ω̇ fails claim 2
            let wd = if rate.is_finite() { rate } else { f64::INFINITY };
            lo = lo.min(wd);
            hi = hi.max(wd);
            wmin_speed = wmin_speed.min(if rate.is_finite() { wd.abs() } else { 0.0 });
        }
        if !alive_end.is_empty() {
            spread = spread.max(hi - lo);
        }
        sorted(traj, k, scratch);
        for p in scratch.windows(2) {
            let g = p[1].0 - p[0].0;
            wmin_gap = wmin_gap.min(g);
            wmax_gap = wmax_gap.max(g);
            if !(g > r && g < big_r) {
                band_ok = false;
            }
        }
    }
    Window {
        max_abs_phi: wphi,
        spread,
        min_speed: wmin_speed,
        min_gap: wmin_gap,
        max_gap: wmax_gap,
        band_ok,
    }
}

/// The instant t_k − W between samples j and j + 1 as (j, weight of j + 1, span), the
/// span shortened to t_k − t_0 near the start. `lag` is the search's cursor (times
/// ascend, so over the window it only moves forward).
fn lagged(traj: &Trajectory, k: usize, w: f64, lag: &mut usize) -> (usize, f64, f64) {
    let t = &traj.times;
    let target = (t[k] - w).max(t[0]);
    while *lag + 1 < k && t[*lag + 1] <= target {
        *lag += 1;
    }
    let j = (*lag).min(k);
    let a = if j < k && t[j + 1] > t[j] {
        ((target - t[j]) / (t[j + 1] - t[j])).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (j, a, t[k] - target)
}

/// Smallest adjacent ω gap over every sample, and the integrator's smallest gap between
/// samples (+∞ when never two robots alive).
fn min_gap_over_run(traj: &Trajectory, scratch: &mut Vec<(f64, usize)>) -> f64 {
    let mut min_gap = f64::INFINITY;
    for k in 0..traj.len() {
        sorted(traj, k, scratch);
        for p in scratch.windows(2) {
            min_gap = min_gap.min(p[1].0 - p[0].0);
        }
        min_gap = min_gap.min(traj.min_gap_between[k]);
    }
    min_gap
}

/// The first sample time from which max |φ| ≤ `tol_phi` (alive robots) to the end.
fn convergence_time(traj: &Trajectory, tol_phi: f64) -> Option<f64> {
    let phi_at = |k: usize| {
        traj.at(k)
            .iter()
            .filter(|s| s.alive)
            .map(|s| s.max_abs_phi())
            .fold(0.0, f64::max)
    };
    let mut convergence_time_s = None;
    for k in (0..traj.len()).rev() {
        if phi_at(k) <= tol_phi {
            convergence_time_s = Some(traj.times[k]);
        } else {
            break;
        }
    }
    convergence_time_s
}
