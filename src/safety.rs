//! Physical hull clearance (parry3d) against the virtual safety radius.
//!
//! The paper guarantees |ωᵢ − ωₖ| > r, a statement about virtual coordinates; this
//! module measures what the hulls do. Every tick it poses each hull in 3D (pool
//! vessels at z = 0 with their yaw; single integrators aligned with their velocity, or
//! with the path tangent when at rest), keeps the pairs a uniform-grid broad phase
//! (cells as wide as the reach, robots sorted by cell) finds within `report_distance` of
//! touching (O(N log N + K), never all pairs),
//! and measures their exact distance with parry's GJK; walls are half-spaces.
//! It records per pair the smallest clearance (when, where), contacts (distance ≤ 0)
//! with start and end, and the moments a pair is virtually safe (|Δω| > r) while its
//! clearance is below `margin`. Distances in metres; shapes in f32 around a local origin.

use crate::path::Path;
use crate::vessel::Hull;
use parry3d::math::{Pose, Vec3};
use parry3d::query;
use parry3d::shape::{ConvexPolyhedron, Cuboid, Shape};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The hull of single-integrator robots (pool vessels use their vessel file's hull).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Safety")]
pub struct SafetySpec {
    /// A hull given here, or `Vessel("file")` to take it from a vessel file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<HullSource>,
    /// Clearance below which a virtually safe pair counts as physically unsafe (m).
    #[serde(default)]
    pub margin: f64,
    /// Pairs closer than this (m) are measured and listed with their minimum.
    #[serde(default = "d_report")]
    pub report_distance: f64,
}

fn d_report() -> f64 {
    0.5
}

impl Default for SafetySpec {
    fn default() -> Self {
        SafetySpec {
            hull: None,
            margin: 0.0,
            report_distance: d_report(),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub enum HullSource {
    Shape(Hull),
    /// Path of a vessel file, relative to the world file.
    Vessel(String),
}

/// A hull as a parry3d shape, with its bounding radius about the body origin.
#[derive(Clone)]
pub struct HullShape {
    pub shape: Arc<dyn Shape>,
    pub radius: f64,
    pub describe: String,
}

impl std::fmt::Debug for HullShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "HullShape({})", self.describe)
    }
}

impl HullShape {
    pub fn new(h: &Hull) -> Result<HullShape, String> {
        match h {
            Hull::Box { length, width, height } => {
                let (a, b, c) = (0.5 * length, 0.5 * width, 0.5 * height);
                Ok(HullShape {
                    shape: Arc::new(Cuboid::new(Vec3::new(a as f32, b as f32, c as f32))),
                    radius: (a * a + b * b + c * c).sqrt(),
                    describe: format!("box {length} × {width} × {height} m"),
                })
            }
            Hull::Points(p) => {
                let pts: Vec<Vec3> = p
                    .iter()
                    .map(|q| Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32))
                    .collect();
                let poly = ConvexPolyhedron::from_convex_hull(&pts)
                    .ok_or("the hull's points do not span a 3D convex polyhedron")?;
                let radius = p
                    .iter()
                    .map(|q| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt())
                    .fold(0.0, f64::max);
                Ok(HullShape {
                    shape: Arc::new(poly),
                    radius,
                    describe: format!("convex hull of {} points", p.len()),
                })
            }
        }
    }
}

/// A hull's pose: position (m) and attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullPose {
    pub p: [f64; 3],
    pub q: parry3d::math::Rotation,
}

impl HullPose {
    /// Planar pose with yaw ψ at z = 0.
    pub fn planar(x: f64, y: f64, psi: f64) -> Self {
        HullPose {
            p: [x, y, 0.0],
            q: parry3d::math::Rotation::from_rotation_z(psi as f32),
        }
    }
    /// Body x axis along `dir` (3D), keeping the previous attitude if `dir` vanishes.
    pub fn along(p: [f64; 3], dir: [f64; 3], prev: Option<parry3d::math::Rotation>) -> Self {
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let q = if n > 1e-9 {
            let d = Vec3::new((dir[0] / n) as f32, (dir[1] / n) as f32, (dir[2] / n) as f32);
            parry3d::math::Rotation::from_rotation_arc(Vec3::X, d)
        } else {
            prev.unwrap_or(parry3d::math::Rotation::IDENTITY)
        };
        HullPose { p, q }
    }
    /// Pose relative to `origin` (keeps f32 precision far from the world origin).
    fn local(&self, origin: [f64; 3]) -> Pose {
        Pose::from_parts(
            Vec3::new(
                (self.p[0] - origin[0]) as f32,
                (self.p[1] - origin[1]) as f32,
                (self.p[2] - origin[2]) as f32,
            ),
            self.q,
        )
    }
}

/// Exact distance between two posed hulls (0 when touching or overlapping).
pub fn hull_distance(h: &HullShape, a: &HullPose, b: &HullPose) -> f64 {
    let pa = a.local(a.p);
    let pb = b.local(a.p);
    query::distance(&pa, &*h.shape, &pb, &*h.shape)
        .map(|d| d.distance as f64)
        .unwrap_or(f64::NAN)
}

/// A contact interval (distance ≤ 0) between two hulls (b = None: a wall, `wall` its index).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Contact {
    pub kind: &'static str,
    /// 1-based robot ids; `b` is 0 for a wall.
    pub a: usize,
    pub b: usize,
    pub start: f64,
    pub end: Option<f64>,
    pub min_clearance_m: f64,
    pub position_a: [f64; 3],
    pub position_b: [f64; 3],
}

/// Smallest clearance seen for one pair.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PairMin {
    pub pair: (usize, usize),
    pub min_clearance_m: f64,
    pub t: f64,
    pub position_a: [f64; 3],
    pub position_b: [f64; 3],
}

/// A moment where |Δω| > r but the hulls are closer than the margin.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct VirtualOnly {
    pub t: f64,
    pub pair: (usize, usize),
    pub omega_gap: f64,
    pub clearance_m: f64,
}

/// The `safety` object of the summary.
#[derive(Clone, Debug, Serialize, PartialEq, Default)]
pub struct SafetyReport {
    pub hull: String,
    pub ticks: u64,
    pub min_hull_clearance_m: Option<f64>,
    pub min_hull_clearance_pair: Option<(usize, usize)>,
    pub min_hull_clearance_t: Option<f64>,
    pub min_wall_clearance_m: Option<f64>,
    pub hull_contacts: usize,
    pub wall_contacts: usize,
    /// Contact starts reported by Rapier's narrow phase (pool worlds).
    pub rapier_contact_events: usize,
    /// Count of (tick, pair) moments virtually safe but physically closer than the margin.
    pub virtual_safe_physically_unsafe: usize,
    /// The first of those moments (at most 200).
    pub virtual_safe_physically_unsafe_moments: Vec<VirtualOnly>,
    pub margin_m: f64,
    /// Pairs that came within the report distance, with their minimum.
    pub pairs: Vec<PairMin>,
    pub contacts: Vec<Contact>,
}

impl SafetyReport {
    /// Every contact seen: hull–hull, hull–wall, and Rapier's contact starts.
    pub fn contacts_total(&self) -> usize {
        self.hull_contacts + self.wall_contacts + self.rapier_contact_events
    }
}

/// Pool walls as the box [x0, x1] × [y0, y1].
#[derive(Clone, Copy, Debug)]
pub struct Walls {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

/// Per-tick clearance bookkeeping.
pub struct SafetyMonitor {
    hull: HullShape,
    walls: Option<Walls>,
    r: f64,
    margin: f64,
    report: f64,
    order: Vec<usize>,
    pairs: BTreeMap<(usize, usize), PairMin>,
    /// Open contacts: key (robot, robot) or (robot, WALL + k) → (index, parry says
    /// touching, Rapier says touching). A contact ends when neither does.
    open: BTreeMap<(usize, usize), (usize, bool, bool)>,
    seen: Vec<(usize, usize)>,
    stale: Vec<(usize, usize)>,
    keys: Vec<u64>,
    out: SafetyReport,
}

/// Keys ≥ WALL name walls (x = x0, x = x1, y = y0, y = y1).
pub const WALL: usize = usize::MAX - 8;

/// Who reports a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// parry3d distance at a tick
    Parry,
    /// Rapier's narrow phase at a physics step
    Rapier,
}

/// Indices of the four walls: x = x0, x = x1, y = y0, y = y1.
const WALLS: usize = 4;

impl SafetyMonitor {
    pub fn new(hull: HullShape, walls: Option<Walls>, safety_radius: f64, margin: f64, report_distance: f64) -> Self {
        let describe = hull.describe.clone();
        SafetyMonitor {
            hull,
            walls,
            r: safety_radius,
            margin,
            report: report_distance,
            order: Vec::new(),
            pairs: BTreeMap::new(),
            open: BTreeMap::new(),
            seen: Vec::new(),
            stale: Vec::new(),
            keys: Vec::new(),
            out: SafetyReport {
                hull: describe,
                margin_m: margin,
                ..Default::default()
            },
        }
    }

    /// One tick: hull poses and virtual coordinates of every robot (broken ones too: a
    /// wreck is still a hull).
    pub fn tick(&mut self, t: f64, poses: &[HullPose], omegas: &[f64]) {
        let n = poses.len();
        self.out.ticks += 1;
        if self.order.len() != n {
            self.order = (0..n).collect();
        }
        // Uniform grid of cells as wide as the reach, robots ordered by cell (ix, iy);
        // insertion sort keeps it O(N) for coherent motion. A pair can only be within
        // reach if its cells touch, so each robot looks at its own cell and the next one
        // up, then the three cells of the next column: two contiguous runs of the order.
        let reach = 2.0 * self.hull.radius + self.report.max(self.margin);
        let cell = reach.max(1e-9);
        self.keys.clear();
        // cell (ix, iy) packed as (ix + 2³¹)·2³² + (iy + 2³¹): one integer compare orders them
        let pack = |v: f64| ((v / cell).floor().clamp(-2.0e9, 2.0e9) as i64 + (1i64 << 31)) as u64;
        self.keys
            .extend(poses.iter().map(|q| (pack(q.p[0]) << 32) | pack(q.p[1])));
        let keys = std::mem::take(&mut self.keys);
        for p in 1..n {
            let cur = self.order[p];
            let mut q = p;
            while q > 0 && keys[self.order[q - 1]] > keys[cur] {
                self.order[q] = self.order[q - 1];
                q -= 1;
            }
            self.order[q] = cur;
        }
        self.seen.clear();
        let order = std::mem::take(&mut self.order);
        // the next column's run starts at a position that only moves forward with p
        let mut start = 0;
        for p in 0..n {
            let i = order[p];
            let c = keys[i];
            let col = 1u64 << 32;
            let same = order[p + 1..].iter().take_while(|&&j| keys[j] <= c + 1);
            while start < n && keys[order[start]] < c + col - 1 {
                start += 1;
            }
            let next = order[start..].iter().take_while(|&&j| keys[j] <= c + col + 1);
            for &j in same.chain(next) {
                let d = [
                    poses[j].p[0] - poses[i].p[0],
                    poses[j].p[1] - poses[i].p[1],
                    poses[j].p[2] - poses[i].p[2],
                ];
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > reach * reach {
                    continue;
                }
                let (a, b) = (i.min(j), i.max(j));
                let c = hull_distance(&self.hull, &poses[a], &poses[b]);
                self.hull_pair(t, a, b, c, &poses[a].p, &poses[b].p, omegas);
            }
        }
        self.keys = keys;
        self.order = order;
        if let Some(w) = self.walls {
            self.walls_tick(t, poses, w);
        }
        // parry contacts not seen touching this tick have ended
        self.seen.sort_unstable();
        let mut stale = std::mem::take(&mut self.stale);
        stale.clear();
        stale.extend(
            self.open
                .iter()
                .filter(|(k, v)| v.1 && self.seen.binary_search(k).is_err())
                .map(|(k, _)| *k),
        );
        for &k in &stale {
            self.touch(t, k, Source::Parry, false, 0.0, [0.0; 3], [0.0; 3]);
        }
        self.stale = stale;
    }

    /// Record a moment at which a pair with |Δω| = `dw` has clearance `c`.
    pub fn check_virtual(&mut self, t: f64, a: usize, b: usize, dw: f64, c: f64) {
        if dw > self.r && c <= self.margin {
            self.out.virtual_safe_physically_unsafe += 1;
            if self.out.virtual_safe_physically_unsafe_moments.len() < 200 {
                self.out.virtual_safe_physically_unsafe_moments.push(VirtualOnly {
                    t,
                    pair: (a + 1, b + 1),
                    omega_gap: dw,
                    clearance_m: c,
                });
            }
        }
    }

    /// Update the contact of `key` as seen by `source`.
    #[allow(clippy::too_many_arguments)]
    pub fn touch(
        &mut self,
        t: f64,
        key: (usize, usize),
        source: Source,
        touching: bool,
        c: f64,
        pa: [f64; 3],
        pb: [f64; 3],
    ) {
        match self.open.get_mut(&key) {
            Some(e) => {
                match source {
                    Source::Parry => e.1 = touching,
                    Source::Rapier => e.2 = touching,
                }
                let idx = e.0;
                if touching {
                    let ct = &mut self.out.contacts[idx];
                    ct.min_clearance_m = ct.min_clearance_m.min(c);
                } else if !e.1 && !e.2 {
                    self.out.contacts[idx].end = Some(t);
                    self.open.remove(&key);
                }
            }
            None if touching => {
                let wall = key.1 >= WALL;
                self.open.insert(
                    key,
                    (
                        self.out.contacts.len(),
                        source == Source::Parry,
                        source == Source::Rapier,
                    ),
                );
                if wall {
                    self.out.wall_contacts += 1;
                } else {
                    self.out.hull_contacts += 1;
                }
                self.out.contacts.push(Contact {
                    kind: if wall { "wall" } else { "hull" },
                    a: key.0 + 1,
                    b: if wall { 0 } else { key.1 + 1 },
                    start: t,
                    end: None,
                    min_clearance_m: c,
                    position_a: pa,
                    position_b: pb,
                });
            }
            None => {}
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn hull_pair(&mut self, t: f64, a: usize, b: usize, c: f64, pa: &[f64; 3], pb: &[f64; 3], omegas: &[f64]) {
        if self.out.min_hull_clearance_m.is_none_or(|m| c < m) {
            self.out.min_hull_clearance_m = Some(c);
            self.out.min_hull_clearance_pair = Some((a + 1, b + 1));
            self.out.min_hull_clearance_t = Some(t);
        }
        if c <= self.report {
            let e = self.pairs.entry((a, b)).or_insert(PairMin {
                pair: (a + 1, b + 1),
                min_clearance_m: f64::INFINITY,
                t,
                position_a: *pa,
                position_b: *pb,
            });
            if c < e.min_clearance_m {
                *e = PairMin {
                    pair: (a + 1, b + 1),
                    min_clearance_m: c,
                    t,
                    position_a: *pa,
                    position_b: *pb,
                };
            }
        }
        self.check_virtual(t, a, b, (omegas[a] - omegas[b]).abs(), c);
        if c <= 0.0 {
            self.seen.push((a, b));
            self.touch(t, (a, b), Source::Parry, true, c, *pa, *pb);
        }
    }

    fn walls_tick(&mut self, t: f64, poses: &[HullPose], w: Walls) {
        // Each wall is a plane n·x = d with n pointing into the water. The clearance of a
        // convex hull is exact and cheap: n·s − d with s its support point along −n.
        let planes: [([f64; 3], f64); WALLS] = [
            ([1.0, 0.0, 0.0], w.lo[0]),
            ([-1.0, 0.0, 0.0], -w.hi[0]),
            ([0.0, 1.0, 0.0], w.lo[1]),
            ([0.0, -1.0, 0.0], -w.hi[1]),
        ];
        let shape = self.hull.shape.clone();
        let Some(sm) = shape.as_support_map() else { return };
        for (i, pose) in poses.iter().enumerate() {
            // the centre's distance to the nearest wall less the bounding radius bounds the
            // clearance from below: skip hulls that can neither touch nor beat the minimum
            let p = pose.p;
            let lower = (p[0] - w.lo[0])
                .min(w.hi[0] - p[0])
                .min(p[1] - w.lo[1])
                .min(w.hi[1] - p[1])
                - self.hull.radius;
            if lower > 0.0 && self.out.min_wall_clearance_m.is_some_and(|m| lower >= m) {
                continue;
            }
            let local = pose.local(pose.p);
            for (k, (n, d)) in planes.iter().enumerate() {
                let dir = Vec3::new(-n[0] as f32, -n[1] as f32, -n[2] as f32);
                let sp = sm.support_point(&local, dir);
                let s = [
                    pose.p[0] + sp.x as f64,
                    pose.p[1] + sp.y as f64,
                    pose.p[2] + sp.z as f64,
                ];
                let c = n[0] * s[0] + n[1] * s[1] + n[2] * s[2] - d;
                if self.out.min_wall_clearance_m.is_none_or(|m| c < m) {
                    self.out.min_wall_clearance_m = Some(c);
                }
                if c <= 0.0 {
                    let key = (i, WALL + k);
                    self.seen.push(key);
                    self.touch(t, key, Source::Parry, true, c, pose.p, s);
                }
            }
        }
    }

    /// The number of contact starts reported by the physics engine.
    pub fn set_rapier_contacts(&mut self, n: u64) {
        self.out.rapier_contact_events = n as usize;
    }

    pub fn finish(mut self) -> SafetyReport {
        self.out.pairs = self.pairs.into_values().collect();
        self.out
    }
}

/// A self-intersection of a closed path: f(ω₁) = f(ω₂), ω₁ < ω₂ in one period.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Crossing {
    pub omega: (f64, f64),
    pub position: [f64; 3],
    /// min(ω₂ − ω₁, T − (ω₂ − ω₁)): the ω-span that puts two robots at the crossing at once.
    pub span: f64,
}

/// Self-intersections of a closed path: segment pairs of a fine polyline that come
/// within `tol`, refined by Gauss–Newton on |f(ω₁) − f(ω₂)|², deduplicated.
pub fn crossings(path: &Path, tol: f64) -> Vec<Crossing> {
    let Some(t) = path.period() else { return vec![] };
    let m = 2048;
    let pts: Vec<[f64; 3]> = (0..m).map(|k| path.eval(t * k as f64 / m as f64).f).collect();
    let seg_len = (0..m)
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % m]);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    let mut out: Vec<Crossing> = Vec::new();
    for i in 0..m {
        for j in i + 3..m {
            if (j + 3) % m <= i && i < 3 {
                continue;
            }
            let (a, b) = (pts[i], pts[j]);
            let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
            if d2 > (2.0 * seg_len).powi(2) {
                continue;
            }
            // refine
            let (mut u, mut v) = (t * i as f64 / m as f64, t * j as f64 / m as f64);
            for _ in 0..30 {
                let (p, q) = (path.eval(u), path.eval(v));
                let r = [p.f[0] - q.f[0], p.f[1] - q.f[1], p.f[2] - q.f[2]];
                // J = [f'(u), −f'(v)]; solve (JᵀJ) δ = −Jᵀ r
                let (a11, a12, a22) = (dot(&p.df, &p.df), -dot(&p.df, &q.df), dot(&q.df, &q.df));
                let (b1, b2) = (-dot(&p.df, &r), dot(&q.df, &r));
                let det = a11 * a22 - a12 * a12;
                if det.abs() < 1e-14 {
                    break;
                }
                u += (b1 * a22 - a12 * b2) / det;
                v += (a11 * b2 - a12 * b1) / det;
            }
            let (p, q) = (path.eval(u), path.eval(v));
            let gap = ((p.f[0] - q.f[0]).powi(2) + (p.f[1] - q.f[1]).powi(2) + (p.f[2] - q.f[2]).powi(2)).sqrt();
            let (u, v) = (u.rem_euclid(t), v.rem_euclid(t));
            let (u, v) = if u <= v { (u, v) } else { (v, u) };
            let sep = (v - u).min(t - (v - u));
            if gap > tol || sep < 1e-6 * t {
                continue;
            }
            if out
                .iter()
                .any(|c| (c.omega.0 - u).abs() < 1e-6 * t && (c.omega.1 - v).abs() < 1e-6 * t)
            {
                continue;
            }
            out.push(Crossing {
                omega: (u, v),
                position: p.f,
                span: sep,
            });
        }
    }
    out.sort_by(|a, b| a.omega.0.total_cmp(&b.omega.0));
    out
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// What r guarantees on this path for this hull: the smallest distance between two
/// hulls placed on the path tangent to it with ω-spacing Δ ∈ [r, span_max], over the
/// whole path. Returns (clearance, ω, Δ) of the worst placement.
pub fn guaranteed_clearance(path: &Path, dim: usize, hull: &HullShape, r: f64, span_max: f64) -> (f64, f64, f64) {
    let t = path.period().unwrap_or(20.0);
    let pose = |w: f64| {
        let p = path.eval(w);
        if dim == 2 {
            HullPose::planar(p.f[0], p.f[1], p.df[1].atan2(p.df[0]))
        } else {
            HullPose::along(p.f, p.df, None)
        }
    };
    let hi = span_max.max(r);
    let nd = if hi > r { 64 } else { 1 };
    let mut worst = (f64::INFINITY, 0.0, r);
    for k in 0..512 {
        let w = t * k as f64 / 512.0;
        let a = pose(w);
        for m in 0..nd {
            let d = r + (hi - r) * m as f64 / nd.max(1) as f64;
            let c = hull_distance(hull, &a, &pose(w + d));
            if c < worst.0 {
                worst = (c, w, d);
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_side_by_side() {
        let h = HullShape::new(&Hull::Box {
            length: 0.3,
            width: 0.12,
            height: 0.06,
        })
        .unwrap();
        let a = HullPose::planar(0.0, 0.0, 0.0);
        let b = HullPose::planar(1.0, 0.0, 0.0);
        assert!((hull_distance(&h, &a, &b) - 0.7).abs() < 1e-6);
    }

    #[test]
    fn lemniscate_crosses_itself_at_the_origin() {
        let p = Path::Lemniscate { scale: 0.8, a: 0.3 };
        let c = crossings(&p, 1e-6);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].omega.0 - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!((c[0].span - std::f64::consts::PI).abs() < 1e-6);
    }
}
