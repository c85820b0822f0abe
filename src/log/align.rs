//! Per-body series onto one time grid (see the module doc of `log`): bodies mapped to
//! robots, each body's samples sorted with duplicated stamps dropped, the grid made of
//! every body's stamps (stamps closer than the smaller of 1 ms and half the typical
//! spacing are one instant), each body interpolated at an instant only between samples at most
//! `max_gap_s` apart, instants where a body cannot be had dropped, and every such event
//! counted in a warning.

use super::{yaw_of, Format, LogPose, ReadOptions, Recording, Series, Stamped, MAX_SAMPLES};
use crate::error::{Error, Result};
use std::path::Path;

/// The robot index of each body (None: not used), and the robots' names.
fn mapping(s: &Series, path: &Path, opt: &ReadOptions) -> Result<(Vec<Option<usize>>, Vec<String>)> {
    let n = s.names.len();
    if opt.map.is_empty() || s.ids_given {
        if !opt.map.is_empty() {
            return Err(Error::invalid(
                path,
                "--map",
                "applies to rigid-body names (Motive, MCAP); a CSV log numbers its robots in its `robot` column",
            ));
        }
        return Ok(((0..n).map(Some).collect(), s.names.clone()));
    }
    let m = opt.map.len();
    let mut names = vec![String::new(); m];
    let mut idx = vec![None; n];
    for (name, id) in &opt.map {
        if !(1..=m).contains(id) || !names[id - 1].is_empty() {
            return Err(Error::invalid(
                path,
                "--map",
                format!("robot {id} of `{name}`: the ids must be 1 to {m}, each once"),
            ));
        }
        let Some(b) = s.names.iter().position(|x| x == name) else {
            return Err(Error::invalid(
                path,
                "--map",
                format!("the log has no rigid body `{name}`; it has: {}", s.names.join(", ")),
            ));
        };
        idx[b] = Some(id - 1);
        names[id - 1] = name.clone();
    }
    Ok((idx, names))
}

/// Sort one body's samples by stamp; returns (out of order, duplicates dropped).
fn tidy(v: &mut Vec<Stamped>) -> (usize, usize) {
    let late = v.windows(2).filter(|w| w[1].t_ns < w[0].t_ns).count();
    v.sort_by_key(|s| s.t_ns);
    let before = v.len();
    v.dedup_by_key(|s| s.t_ns);
    (late, before - v.len())
}

/// Median spacing (ns) of sorted stamps (0 with fewer than two).
fn median_spacing(t: &[i64]) -> i64 {
    if t.len() < 2 {
        return 0;
    }
    let mut d: Vec<i64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = d.len() / 2;
    *d.select_nth_unstable(mid).1
}

/// Where `t` falls in sorted stamps `ts` (cursor `c` moves forward): the sample itself
/// (weight 0) or the bracketing pair (j, weight of j + 1) when at most `gap` apart.
fn locate(ts: &[i64], t: i64, gap: i64, c: &mut usize) -> Option<(usize, f64)> {
    while *c + 1 < ts.len() && ts[*c + 1] <= t {
        *c += 1;
    }
    let j = *c;
    if ts.is_empty() || t < ts[0] {
        return None;
    }
    if ts[j] == t {
        return Some((j, 0.0));
    }
    if j + 1 < ts.len() && ts[j + 1] - ts[j] <= gap {
        return Some((j, (t - ts[j]) as f64 / (ts[j + 1] - ts[j]) as f64));
    }
    None
}

/// nlerp of unit quaternions on the short arc.
fn nlerp(a: [f64; 4], b: [f64; 4], w: f64) -> [f64; 4] {
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    let mut q = [0.0; 4];
    for i in 0..4 {
        q[i] = (1.0 - w) * a[i] + w * s * b[i];
    }
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// A body's pose at a located instant.
fn pose_at(v: &[Stamped], (j, w): (usize, f64)) -> LogPose {
    let a = &v[j];
    if w == 0.0 {
        return LogPose {
            x: a.x,
            q: a.q,
            heading: 0.0,
            omega: a.omega,
            omega_dot: a.omega_dot,
            alive: a.alive,
        };
    }
    let b = &v[j + 1];
    let l = |p: f64, q: f64| (1.0 - w) * p + w * q;
    LogPose {
        x: [l(a.x[0], b.x[0]), l(a.x[1], b.x[1]), l(a.x[2], b.x[2])],
        q: nlerp(a.q, b.q, w),
        heading: 0.0,
        omega: l(a.omega, b.omega),
        omega_dot: l(a.omega_dot, b.omega_dot),
        // a breakdown is a state, not a quantity: the earlier sample's holds
        alive: a.alive,
    }
}

/// Grid instants: every stamp of the used bodies, stamps within `merge` ns of an
/// instant's first joined to it.
fn grid(bodies: &[&Vec<Stamped>], merge: i64) -> Vec<i64> {
    let mut all: Vec<i64> = bodies.iter().flat_map(|v| v.iter().map(|s| s.t_ns)).collect();
    all.sort_unstable();
    let mut g: Vec<i64> = Vec::with_capacity(all.len() / bodies.len().max(1) + 1);
    for t in all {
        if g.last().is_none_or(|&l| t - l > merge) {
            g.push(t);
        }
    }
    g
}

/// Frames missing in a body's series: gaps longer than 1.5 × its median spacing, as
/// (frames missing, gaps, largest gap in ns).
fn dropped_frames(ts: &[i64], med: i64) -> (u64, usize, i64) {
    let (mut frames, mut gaps, mut largest) = (0u64, 0usize, 0i64);
    if med <= 0 {
        return (0, 0, 0);
    }
    for w in ts.windows(2) {
        let d = w[1] - w[0];
        if 2 * d > 3 * med {
            gaps += 1;
            frames += ((d as f64 / med as f64).round() as u64).saturating_sub(1);
            largest = largest.max(d);
        }
    }
    (frames, gaps, largest)
}

/// Put the series on one grid (see the module doc).
pub(crate) fn align(mut s: Series, path: &Path, opt: &ReadOptions) -> Result<Recording> {
    let (idx, names) = mapping(&s, path, opt)?;
    let robots = names.len();
    let mut warnings = std::mem::take(&mut s.warnings);
    for (b, name) in s.names.iter().enumerate() {
        if idx[b].is_none() {
            warnings.push(format!("rigid body `{name}` is not in --map: not used"));
        }
    }
    // body of each robot
    let mut of_robot = vec![0usize; robots];
    for (b, r) in idx.iter().enumerate() {
        if let Some(r) = r {
            of_robot[*r] = b;
        }
    }
    let mut meds = vec![0i64; robots];
    let mut ts: Vec<Vec<i64>> = Vec::with_capacity(robots);
    for r in 0..robots {
        let b = of_robot[r];
        let name = &names[r];
        let (late, dup) = tidy(&mut s.samples[b]);
        if late > 0 {
            warnings.push(format!("{name}: {late} samples out of order (sorted by stamp)"));
        }
        if dup > 0 {
            warnings.push(format!(
                "{name}: {dup} duplicated stamps (the first sample of each kept)"
            ));
        }
        if let Some(om) = s.omega.get_mut(b).filter(|o| !o.is_empty()) {
            let late = om.windows(2).filter(|w| w[1].0 < w[0].0).count();
            om.sort_by_key(|p| p.0);
            let before = om.len();
            om.dedup_by_key(|p| p.0);
            if late + before - om.len() > 0 {
                warnings.push(format!(
                    "{name}/omega: {late} messages out of order, {} duplicated stamps",
                    before - om.len()
                ));
            }
        }
        let t: Vec<i64> = s.samples[b].iter().map(|p| p.t_ns).collect();
        meds[r] = median_spacing(&t);
        let (frames, gaps, largest) = dropped_frames(&t, meds[r]);
        if gaps > 0 {
            warnings.push(format!(
                "{name}: about {frames} frames missing in {gaps} gaps (largest {:.3} s; gaps up to {} s are interpolated, longer ones drop their instants)",
                largest as f64 * 1e-9,
                opt.max_gap_s
            ));
        }
        ts.push(t);
    }
    finish(s, names, of_robot, ts, meds, warnings, path, opt)
}

/// The grid and the poses on it.
#[allow(clippy::too_many_arguments)]
fn finish(
    s: Series,
    names: Vec<String>,
    of_robot: Vec<usize>,
    ts: Vec<Vec<i64>>,
    meds: Vec<i64>,
    mut warnings: Vec<String>,
    path: &Path,
    opt: &ReadOptions,
) -> Result<Recording> {
    let robots = names.len();
    if let Some(r) = (0..robots).find(|&r| ts[r].is_empty()) {
        return Err(Error::invalid(path, "log", format!("{} has no pose at all", names[r])));
    }
    let typical = meds.iter().copied().filter(|&m| m > 0).min().unwrap_or(0);
    let merge = (typical / 2).min(1_000_000);
    let used: Vec<&Vec<Stamped>> = of_robot.iter().map(|&b| &s.samples[b]).collect();
    let g = grid(&used, merge);
    if g.len().saturating_mul(robots) > 2 * MAX_SAMPLES {
        return Err(Error::invalid(
            path,
            "log",
            format!(
                "{} instants × {robots} bodies on the common grid is beyond {} poses: the bodies are stamped apart (merge their stamps or split the log)",
                g.len(),
                2 * MAX_SAMPLES
            ),
        ));
    }
    let gap = (opt.max_gap_s * 1e9).round() as i64;
    let om_sep = separate_omega(&s, &of_robot, &names, &mut warnings);
    let Sampled {
        times,
        mut poses,
        dropped,
        interpolated,
    } = sample_on_grid(&g, &ts, &used, om_sep.as_deref(), gap);
    report_dropped(&mut warnings, &names, &ts, &dropped, &g, gap, opt, interpolated);
    if times.len() < 2 {
        return Err(Error::invalid(
            path,
            "log",
            format!(
                "fewer than two instants at which every body has a pose (within {} s): nothing to judge",
                opt.max_gap_s
            ),
        ));
    }
    unwrap_headings(&mut poses, robots);
    let has_omega = s.has_omega_column || om_sep.is_some();
    Ok(Recording {
        path: path.to_path_buf(),
        format: s.format,
        robots,
        names,
        times,
        poses,
        has_omega,
        has_heading: s.has_heading,
        has_z: s.has_z,
        frame_note: s.frame_note,
        warnings,
    })
}

/// Each used body's separately logged ω series, if every body has one; a log with ω
/// for only some bodies is judged as one without ω, with a warning naming them.
fn separate_omega<'a>(
    s: &'a Series,
    of_robot: &[usize],
    names: &[String],
    warnings: &mut Vec<String>,
) -> Option<Vec<&'a [(i64, f64)]>> {
    let om_sep: Vec<&[(i64, f64)]> = of_robot
        .iter()
        .map(|&b| s.omega.get(b).map_or(&[][..], |v| &v[..]))
        .collect();
    let sep_omega = om_sep.iter().all(|v| !v.is_empty());
    if !sep_omega && om_sep.iter().any(|v| !v.is_empty()) {
        let with: Vec<&str> = (0..om_sep.len())
            .filter(|&r| !om_sep[r].is_empty())
            .map(|r| names[r].as_str())
            .collect();
        warnings.push(format!(
            "ω is logged for {} but not for every body: judged as a log without ω",
            with.join(", ")
        ));
    }
    sep_omega.then_some(om_sep)
}

/// The poses on the common grid: times from the grid's first instant (s), poses
/// instant by instant, and per body the instants dropped because it had no pose (or
/// ω) within `gap` ns, with the count of poses interpolated.
struct Sampled {
    times: Vec<f64>,
    poses: Vec<LogPose>,
    dropped: Vec<usize>,
    interpolated: usize,
}

/// Every body's pose (and ω, when logged apart) at each instant of the grid `g`,
/// interpolated between its stamps `ts`; an instant where one body has none within
/// `gap` ns is left out for all, so every kept instant is a whole platoon.
fn sample_on_grid(
    g: &[i64],
    ts: &[Vec<i64>],
    used: &[&Vec<Stamped>],
    om_sep: Option<&[&[(i64, f64)]]>,
    gap: i64,
) -> Sampled {
    let robots = ts.len();
    let om_ts: Vec<Vec<i64>> = om_sep
        .unwrap_or(&[])
        .iter()
        .map(|v| v.iter().map(|p| p.0).collect())
        .collect();
    let mut cur = vec![0usize; robots];
    let mut ocur = vec![0usize; robots];
    let mut times = Vec::with_capacity(g.len());
    let mut poses: Vec<LogPose> = Vec::with_capacity(g.len() * robots);
    let mut row = vec![LogPose::default(); robots];
    let mut dropped = vec![0usize; robots];
    let mut interpolated = 0usize;
    let t0 = g[0];
    'instants: for &t in g {
        for r in 0..robots {
            let Some(at) = locate(&ts[r], t, gap, &mut cur[r]) else {
                dropped[r] += 1;
                continue 'instants;
            };
            if at.1 != 0.0 {
                interpolated += 1;
            }
            row[r] = pose_at(used[r], at);
            if let Some(om_sep) = om_sep {
                let Some((j, w)) = locate(&om_ts[r], t, gap, &mut ocur[r]) else {
                    dropped[r] += 1;
                    continue 'instants;
                };
                let v = om_sep[r];
                row[r].omega = if w == 0.0 {
                    v[j].1
                } else {
                    (1.0 - w) * v[j].1 + w * v[j + 1].1
                };
            }
        }
        times.push((t - t0) as f64 / 1e9);
        poses.extend_from_slice(&row);
    }
    Sampled {
        times,
        poses,
        dropped,
        interpolated,
    }
}

/// Warnings for dropped instants, vanished bodies and interpolations.
#[allow(clippy::too_many_arguments)]
fn report_dropped(
    warnings: &mut Vec<String>,
    names: &[String],
    ts: &[Vec<i64>],
    dropped: &[usize],
    g: &[i64],
    gap: i64,
    opt: &ReadOptions,
    interpolated: usize,
) {
    let (first, last) = (g[0], g[g.len() - 1]);
    for r in 0..names.len() {
        let (a, b) = (ts[r][0], ts[r][ts[r].len() - 1]);
        if last - b > gap {
            warnings.push(format!(
                "{} vanishes: no pose after t = {:.3} s of {:.3} s; the instants after it are dropped",
                names[r],
                (b - first) as f64 * 1e-9,
                (last - first) as f64 * 1e-9
            ));
        }
        if a - first > gap {
            warnings.push(format!(
                "{} appears late: no pose before t = {:.3} s; the instants before it are dropped",
                names[r],
                (a - first) as f64 * 1e-9
            ));
        }
        if dropped[r] > 0 {
            warnings.push(format!(
                "{} instants dropped: {} had no pose within {} s of them",
                dropped[r], names[r], opt.max_gap_s
            ));
        }
    }
    if interpolated > 0 {
        warnings.push(format!(
            "{interpolated} poses interpolated linearly between samples at most {} s apart",
            opt.max_gap_s
        ));
    }
}

/// Headings from the attitudes, unwrapped per robot along the grid.
fn unwrap_headings(poses: &mut [LogPose], robots: usize) {
    let k = poses.len() / robots.max(1);
    for r in 0..robots {
        let mut prev: Option<f64> = None;
        for i in 0..k {
            let p = &mut poses[i * robots + r];
            let y = yaw_of(p.q);
            p.heading = match prev {
                None => y,
                Some(h) => h + crate::vessel::wrap(y - h),
            };
            prev = Some(p.heading);
        }
    }
}

impl Format {
    /// The format's name as the report gives it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Motive => "motive",
            Format::Mcap => "mcap",
        }
    }
}
