//! Clearance bookkeeping over a run (docs/model.md, "Hull clearance"): per-pair minima,
//! contacts, near misses, virtually safe but physically unsafe moments, and hull–wall
//! clearance.
//!
//! Covered: the broad phase (a uniform grid, O(N log N + K) per instant), the bounds
//! that skip exact queries whose result cannot matter, episodes and the report. Not
//! covered: the clearance of one pair ([`super::hull_clearance`]). Metres and seconds.

use super::clearance::{hull_clearance, Geometry, HullPose, HullShape, QueryFailure};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;
use serde::Serialize;
use std::collections::BTreeMap;

/// A contact: an interval in which a pair's clearance is at most the margin.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Contact {
    /// "hull" (two hulls) or "wall" (a hull and a pool wall).
    pub kind: &'static str,
    /// 1-based robot ids; `b` is 0 for a wall.
    pub a: usize,
    /// Second robot (1-based), 0 for a wall.
    pub b: usize,
    /// First monitoring instant with clearance ≤ margin (s).
    pub start: f64,
    /// First monitoring instant after it at which the hulls have parted by more than
    /// [`RELEASE_DISTANCE`] (s); None: to the end.
    pub end: Option<f64>,
    /// Smallest signed clearance during the contact (m; negative: penetration).
    pub min_clearance_m: f64,
    /// Deepest penetration, max(0, −min_clearance_m) (m).
    pub max_penetration_m: f64,
    /// |vₐ − v_b| at the last instant before the contact (m/s; a wall is at rest).
    pub impact_speed_m_s: f64,
    /// Positions at the start (m): robot a, and robot b or the support point on the wall.
    pub position_a: [f64; 3],
    /// See `position_a`.
    pub position_b: [f64; 3],
}

/// A near miss: a pair came within `near_miss_distance` and parted without touching.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct NearMiss {
    /// "hull" or "wall".
    pub kind: &'static str,
    /// 1-based robot ids; `b` is 0 for a wall.
    pub a: usize,
    /// Second robot (1-based), 0 for a wall.
    pub b: usize,
    /// First instant within the band (s).
    pub start: f64,
    /// First instant out of it (s); None: to the end.
    pub end: Option<f64>,
    /// Smallest clearance (m), above the margin.
    pub min_clearance_m: f64,
    /// When the smallest clearance was seen (s).
    pub t_min: f64,
}

/// Smallest clearance seen for one pair.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PairMin {
    /// 1-based robot ids.
    pub pair: (usize, usize),
    /// Smallest signed clearance (m).
    pub min_clearance_m: f64,
    /// When (s).
    pub t: f64,
    /// Positions then (m).
    pub position_a: [f64; 3],
    /// See `position_a`.
    pub position_b: [f64; 3],
}

/// A moment where |Δω| > r but the hulls are within the margin.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct VirtualOnly {
    /// Time (s).
    pub t: f64,
    /// 1-based robot ids.
    pub pair: (usize, usize),
    /// |ωₐ − ω_b|.
    pub omega_gap: f64,
    /// Signed clearance (m).
    pub clearance_m: f64,
}

/// The `safety` object of the summary.
#[derive(Clone, Debug, Serialize, PartialEq, Default)]
pub struct SafetyReport {
    /// The hull checked.
    pub hull: String,
    /// Monitoring instants.
    pub ticks: u64,
    /// Smallest hull–hull signed clearance over the run (m; negative: penetration).
    pub min_hull_clearance_m: Option<f64>,
    /// Its pair (1-based).
    pub min_hull_clearance_pair: Option<(usize, usize)>,
    /// Its time (s).
    pub min_hull_clearance_t: Option<f64>,
    /// Smallest hull–wall signed clearance (m).
    pub min_wall_clearance_m: Option<f64>,
    /// Hull–hull contact intervals.
    pub hull_contacts: usize,
    /// Hull–wall contact intervals.
    pub wall_contacts: usize,
    /// Near-miss episodes (hull–hull and hull–wall), apart from contacts.
    pub near_misses: usize,
    /// The near-miss band (m).
    pub near_miss_distance_m: f64,
    /// Count of (instant, pair) moments virtually safe but within the margin.
    pub virtual_safe_physically_unsafe: usize,
    /// The first of those moments (at most 200).
    pub virtual_safe_physically_unsafe_moments: Vec<VirtualOnly>,
    /// The contact margin (m).
    pub margin_m: f64,
    /// Position resolution of the plant (m): clearances up to margin + this touch.
    pub touch_resolution_m: f64,
    /// Pairs that came within the report distance, with their minimum.
    pub pairs: Vec<PairMin>,
    /// Every contact, in order of start.
    pub contacts: Vec<Contact>,
    /// The first near misses (at most 1000), in order of start.
    pub near_miss_list: Vec<NearMiss>,
}

impl SafetyReport {
    /// Every contact interval: hull–hull and hull–wall touches, each counted once.
    pub fn contacts_total(&self) -> usize {
        self.hull_contacts + self.wall_contacts
    }
}

/// The walls around the water: the sides [x0, x1] × [y0, y1], and for a basin its
/// floor and free surface.
#[derive(Clone, Copy, Debug)]
pub struct Walls {
    /// (x0, y0) (m).
    pub lo: [f64; 2],
    /// (x1, y1) (m).
    pub hi: [f64; 2],
    /// A basin's floor and surface heights (z0, z1) (m); None for a pool.
    pub floor_surface: Option<[f64; 2]>,
}

impl Walls {
    /// The walls as planes n·x = d, n pointing into the water, and how many there are
    /// (4 sides, then the floor and the surface when present).
    pub(crate) fn planes(&self) -> ([([f64; 3], f64); WALLS], usize) {
        let mut p = [([0.0; 3], 0.0); WALLS];
        p[0] = ([1.0, 0.0, 0.0], self.lo[0]);
        p[1] = ([-1.0, 0.0, 0.0], -self.hi[0]);
        p[2] = ([0.0, 1.0, 0.0], self.lo[1]);
        p[3] = ([0.0, -1.0, 0.0], -self.hi[1]);
        match self.floor_surface {
            Some([z0, z1]) => {
                p[4] = ([0.0, 0.0, 1.0], z0);
                p[5] = ([0.0, 0.0, -1.0], -z1);
                (p, 6)
            }
            None => (p, 4),
        }
    }

    /// The smallest distance from p to a wall (m).
    fn nearest(&self, p: [f64; 3]) -> f64 {
        let sides = (p[0] - self.lo[0])
            .min(self.hi[0] - p[0])
            .min(p[1] - self.lo[1])
            .min(self.hi[1] - p[1]);
        match self.floor_surface {
            Some([z0, z1]) => sides.min(p[2] - z0).min(z1 - p[2]),
            None => sides,
        }
    }
}

/// A contact ends when the clearance exceeds margin + resolution by this much (m): a
/// hull resting on a wall or another hull chatters at Rapier's f32 resolution (gaps of
/// 1e-6 m every few tens of milliseconds under a current), which is one contact, not
/// thirty. Real impacts part by more within a step or two.
pub const RELEASE_DISTANCE: f64 = 1e-3;

/// Keys ≥ WALL name walls (x = x0, x = x1, y = y0, y = y1).
pub const WALL: usize = usize::MAX - 8;

/// Indices of the four walls: x = x0, x = x1, y = y0, y = y1.
const WALLS: usize = 6;

/// An open episode of a pair within the near-miss band.
#[derive(Clone, Copy, Debug)]
struct Episode {
    start: f64,
    min: f64,
    t_min: f64,
    /// Index of the open contact in the report, if touching now.
    contact: Option<usize>,
    /// Whether the episode touched at some point (then it is not a near miss).
    touched: bool,
    /// Last monitoring instant that saw the pair within the band.
    seen: u64,
}

/// Clearance bookkeeping over a run: call [`SafetyMonitor::tick`] at every monitoring
/// instant with every hull's pose and velocity.
pub struct SafetyMonitor {
    hull: HullShape,
    walls: Option<Walls>,
    r: f64,
    margin: f64,
    /// Clearances up to margin + this count as touching: the resolution of the plant's
    /// positions (0 for f64 plants).
    resolution: f64,
    band: f64,
    report: f64,
    order: Vec<usize>,
    pairs: BTreeMap<(usize, usize), PairMin>,
    open: BTreeMap<(usize, usize), Episode>,
    stale: Vec<(usize, usize)>,
    keys: Vec<u64>,
    /// Velocities at the previous instant (impact speeds).
    prev_vel: Vec<[f64; 3]>,
    /// Per robot, a bound on how far any point of its hull has moved since the start
    /// (m): Σ |Δp| + radius·|Δθ| over the instants, and the previous pose.
    travel: Vec<f64>,
    prev_pose: Vec<HullPose>,
    /// Per pair, its last exact clearance and both robots' travel then: the clearance
    /// now is at least that less the travel since, which skips most exact queries.
    last_exact: BTreeMap<(usize, usize), (f64, f64, f64)>,
    failure: Option<(f64, QueryFailure)>,
    out: SafetyReport,
}

impl SafetyMonitor {
    /// A monitor for hulls of one shape, in a pool (walls) or open space.
    pub fn new(
        hull: HullShape,
        walls: Option<Walls>,
        safety_radius: f64,
        margin: f64,
        near_miss_distance: f64,
        report_distance: f64,
    ) -> Self {
        let describe = hull.describe.clone();
        let band = near_miss_distance.max(margin);
        SafetyMonitor {
            hull,
            walls,
            r: safety_radius,
            margin,
            resolution: 0.0,
            band,
            report: report_distance.max(band).max(margin + RELEASE_DISTANCE),
            order: Vec::new(),
            pairs: BTreeMap::new(),
            open: BTreeMap::new(),
            stale: Vec::new(),
            keys: Vec::new(),
            prev_vel: Vec::new(),
            travel: Vec::new(),
            prev_pose: Vec::new(),
            last_exact: BTreeMap::new(),
            failure: None,
            out: SafetyReport {
                hull: describe,
                margin_m: margin,
                near_miss_distance_m: band,
                ..Default::default()
            },
        }
    }

    /// Count clearances up to `margin + resolution` (m) as touching: a plant whose
    /// positions are f32 resolves a contact at a clearance of the order of its position
    /// resolution, not at 0.
    pub fn with_resolution(mut self, resolution: f64) -> Self {
        self.resolution = resolution.max(0.0);
        self.band = self.band.max(self.margin + self.resolution);
        self.report = self
            .report
            .max(self.band)
            .max(self.margin + self.resolution + RELEASE_DISTANCE);
        self.out.touch_resolution_m = self.resolution;
        self
    }

    /// The first clearance query that failed, if any (the run should stop there).
    pub fn failure(&self) -> Option<&(f64, QueryFailure)> {
        self.failure.as_ref()
    }

    /// One monitoring instant: every robot's hull pose, velocity (m/s) and virtual
    /// coordinate (broken robots too: a wreck is still a hull).
    pub fn tick(&mut self, t: f64, poses: &[HullPose], vels: &[[f64; 3]], omegas: &[f64]) {
        let n = poses.len();
        self.out.ticks += 1;
        if self.order.len() != n {
            self.order = (0..n).collect();
        }
        if self.prev_vel.len() != n {
            self.prev_vel = vels.to_vec();
        }
        if self.prev_pose.len() != n {
            self.prev_pose = poses.to_vec();
            self.travel = vec![0.0; n];
        }
        self.update_travel(poses);
        // Uniform grid of cells as wide as the reach, robots ordered by cell (ix, iy);
        // insertion sort keeps it O(N) for coherent motion. A pair can only be within
        // reach if its cells touch, so each robot looks at its own cell and the next one
        // up, then the three cells of the next column: two contiguous runs of the order.
        let reach = 2.0 * self.hull.radius + self.report;
        let keys = self.sort_by_cell(poses, reach);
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
                self.candidate_pair(t, i, j, poses, omegas, reach);
            }
        }
        self.keys = keys;
        self.order = order;
        if let Some(w) = self.walls {
            self.walls_tick(t, poses, w);
        }
        self.close_stale(t);
        self.prev_vel.copy_from_slice(vels);
    }

    /// Add to each robot's travel bound how far any point of its hull moved since the
    /// previous instant, and keep the poses for the next.
    fn update_travel(&mut self, poses: &[HullPose]) {
        for (i, p) in poses.iter().enumerate() {
            let q = &self.prev_pose[i];
            let dp = ((p.p[0] - q.p[0]).powi(2) + (p.p[1] - q.p[1]).powi(2) + (p.p[2] - q.p[2]).powi(2)).sqrt();
            // a point at most `radius` from the origin moves at most 2·radius·sin(θ/2) in a
            // turn by θ; |xyz| of the relative quaternion is sin(θ/2), exact for small θ
            // (2·acos(|q·q'|) loses turns below 1e-7 rad)
            let turn = 2.0 * (q.q.inverse() * p.q).xyz().length().min(1.0);
            self.travel[i] += dp + self.hull.radius * turn;
        }
        self.prev_pose.copy_from_slice(poses);
    }

    /// The broad phase's grid keys of the robots (cells `reach` wide), and `order`
    /// insertion-sorted by them. Returns the keys (taken from `self.keys`; the caller
    /// puts them back).
    fn sort_by_cell(&mut self, poses: &[HullPose], reach: f64) -> Vec<u64> {
        let n = poses.len();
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
        keys
    }

    /// A pair the broad phase found in touching cells: skip it if its centres are beyond
    /// `reach` or a lower bound shows it cannot matter, else measure it exactly and
    /// record it (a failed query is kept as the monitor's failure).
    fn candidate_pair(&mut self, t: f64, i: usize, j: usize, poses: &[HullPose], omegas: &[f64], reach: f64) {
        let d = [
            poses[j].p[0] - poses[i].p[0],
            poses[j].p[1] - poses[i].p[1],
            poses[j].p[2] - poses[i].p[2],
        ];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if d2 > reach * reach {
            return;
        }
        let (a, b) = (i.min(j), i.max(j));
        // the centres' distance less two bounding radii bounds the clearance from
        // below: skip the exact query when the pair can neither come within the
        // near-miss band nor lower a minimum (the results are the same)
        let mut lower = d2.sqrt() - 2.0 * self.hull.radius;
        if let Some(&(c, ta, tb)) = self.last_exact.get(&(a, b)) {
            lower = lower.max(c - (self.travel[a] - ta) - (self.travel[b] - tb));
        }
        if lower > self.band.max(self.margin + self.resolution + RELEASE_DISTANCE)
            && self.out.min_hull_clearance_m.is_some_and(|m| lower >= m)
            && self
                .pairs
                .get(&(a, b))
                .map_or(lower > self.report, |p| lower >= p.min_clearance_m)
        {
            return;
        }
        match hull_clearance(&self.hull, &poses[a], &poses[b]) {
            Ok(c) => {
                self.last_exact.insert((a, b), (c, self.travel[a], self.travel[b]));
                self.hull_pair(t, a, b, c, &poses[a].p, &poses[b].p, omegas)
            }
            Err(e) => {
                self.failure.get_or_insert((t, e));
            }
        }
    }

    /// Episodes whose pair was not seen within the band this instant have ended.
    fn close_stale(&mut self, t: f64) {
        let now = self.out.ticks;
        let mut stale = std::mem::take(&mut self.stale);
        stale.clear();
        stale.extend(self.open.iter().filter(|(_, e)| e.seen != now).map(|(k, _)| *k));
        for k in &stale {
            if let Some(e) = self.open.remove(k) {
                self.end_episode(t, *k, e);
            }
        }
        self.stale = stale;
    }

    fn end_episode(&mut self, t: f64, key: (usize, usize), e: Episode) {
        if let Some(idx) = e.contact {
            self.out.contacts[idx].end = Some(t);
        }
        if !e.touched {
            self.near_miss(key, &e, Some(t));
        }
    }

    /// Count a near miss and list it (the first 1000).
    fn near_miss(&mut self, key: (usize, usize), e: &Episode, end: Option<f64>) {
        self.out.near_misses += 1;
        if self.out.near_miss_list.len() < 1000 {
            let wall = key.1 >= WALL;
            self.out.near_miss_list.push(NearMiss {
                kind: if wall { "wall" } else { "hull" },
                a: key.0 + 1,
                b: if wall { 0 } else { key.1 + 1 },
                start: e.start,
                end,
                min_clearance_m: e.min,
                t_min: e.t_min,
            });
        }
    }

    /// Record a moment at which a pair with |Δω| = `dw` has clearance `c`.
    fn check_virtual(&mut self, t: f64, a: usize, b: usize, dw: f64, c: f64) {
        if dw > self.r && c <= self.margin + self.resolution {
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

    /// Update the episode and contact of `key` with clearance `c` at `t`.
    fn observe(&mut self, t: f64, key: (usize, usize), c: f64, pa: [f64; 3], pb: [f64; 3]) {
        let now = self.out.ticks;
        let touching = c <= self.margin + self.resolution;
        let released = c > self.margin + self.resolution + RELEASE_DISTANCE;
        if c > self.band && released {
            if let Some(e) = self.open.remove(&key) {
                self.end_episode(t, key, e);
            }
            return;
        }
        let e = self.open.entry(key).or_insert(Episode {
            start: t,
            min: c,
            t_min: t,
            contact: None,
            touched: false,
            seen: now,
        });
        e.seen = now;
        if c < e.min {
            e.min = c;
            e.t_min = t;
        }
        match (e.contact, touching) {
            (Some(idx), true) => {
                let ct = &mut self.out.contacts[idx];
                ct.min_clearance_m = ct.min_clearance_m.min(c);
                ct.max_penetration_m = ct.max_penetration_m.max(-c);
            }
            (Some(_), false) if !released => {}
            (Some(idx), false) => {
                self.out.contacts[idx].end = Some(t);
                e.contact = None;
            }
            (None, true) => {
                e.contact = Some(self.out.contacts.len());
                e.touched = true;
                let wall = key.1 >= WALL;
                let va = self.prev_vel[key.0];
                let vb = if wall { [0.0; 3] } else { self.prev_vel[key.1] };
                let dv = [va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]];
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
                    max_penetration_m: (-c).max(0.0),
                    impact_speed_m_s: (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt(),
                    position_a: pa,
                    position_b: pb,
                });
            }
            (None, false) => {}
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
        self.observe(t, (a, b), c, *pa, *pb);
    }

    fn walls_tick(&mut self, t: f64, poses: &[HullPose], w: Walls) {
        // Each wall is a plane n·x = d with n pointing into the water. The clearance of a
        // convex hull is exact and cheap: n·s − d with s its support point along −n.
        let (planes, count) = w.planes();
        let planes = &planes[..count];
        // the geometry by Arc: no allocation per instant
        let (geometry, unit) = (self.hull.geometry.clone(), self.hull.unit);
        let sm: &dyn SupportMap = match &*geometry {
            Geometry::Cuboid(c) => c,
            Geometry::Polyhedron(p) => p,
        };
        for (i, pose) in poses.iter().enumerate() {
            // the centre's distance to the nearest wall less the bounding radius bounds the
            // clearance from below: skip hulls that can neither come within the band nor
            // lower the minimum
            let lower = w.nearest(pose.p) - self.hull.radius;
            if lower > self.band.max(self.margin + self.resolution + RELEASE_DISTANCE)
                && self.out.min_wall_clearance_m.is_some_and(|m| lower >= m)
            {
                continue;
            }
            let local = pose.local(pose.p, unit);
            for (k, (n, d)) in planes.iter().enumerate() {
                let dir = Vector::new(-n[0], -n[1], -n[2]);
                let sp = unit * sm.support_point(&local, dir);
                let s = [pose.p[0] + sp.x, pose.p[1] + sp.y, pose.p[2] + sp.z];
                let c = n[0] * s[0] + n[1] * s[1] + n[2] * s[2] - d;
                if self.out.min_wall_clearance_m.is_none_or(|m| c < m) {
                    self.out.min_wall_clearance_m = Some(c);
                }
                self.observe(t, (i, WALL + k), c, pose.p, s);
            }
        }
    }

    /// Per hull, its smallest clearance now to another hull or a wall (m; negative
    /// when overlapping, +∞ when alone in open water), for a caller reading the state
    /// between ticks. Pairs whose bounding spheres are farther apart than the best so
    /// far are skipped; the check of centres is O(N²), the exact queries few. A query
    /// that fails leaves the entry at the bound from the spheres.
    pub fn clearances(&self, poses: &[HullPose], out: &mut Vec<f64>) {
        let n = poses.len();
        out.clear();
        out.resize(n, f64::INFINITY);
        let rad = self.hull.radius;
        if let Some(w) = self.walls {
            let (geometry, unit) = (self.hull.geometry.clone(), self.hull.unit);
            let sm: &dyn SupportMap = match &*geometry {
                Geometry::Cuboid(c) => c,
                Geometry::Polyhedron(p) => p,
            };
            let (planes, count) = w.planes();
            for (i, pose) in poses.iter().enumerate() {
                let local = pose.local(pose.p, unit);
                for (nrm, d) in &planes[..count] {
                    let sp = unit * sm.support_point(&local, Vector::new(-nrm[0], -nrm[1], -nrm[2]));
                    let c = nrm[0] * (pose.p[0] + sp.x) + nrm[1] * (pose.p[1] + sp.y) + nrm[2] * (pose.p[2] + sp.z) - d;
                    out[i] = out[i].min(c);
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (&poses[i], &poses[j]);
                let centres =
                    ((a.p[0] - b.p[0]).powi(2) + (a.p[1] - b.p[1]).powi(2) + (a.p[2] - b.p[2]).powi(2)).sqrt();
                let lower = centres - 2.0 * rad;
                if lower >= out[i] && lower >= out[j] {
                    continue;
                }
                // a failed query keeps the spheres' bound: a reading for a caller between
                // ticks, never a record (`tick` keeps its failure for the run to stop on)
                let c = hull_clearance(&self.hull, a, b).unwrap_or(lower);
                out[i] = out[i].min(c);
                out[j] = out[j].min(c);
            }
        }
    }

    /// The report; contacts and near misses still open end with the run (end None).
    pub fn finish(mut self) -> SafetyReport {
        for (key, e) in std::mem::take(&mut self.open) {
            if !e.touched {
                self.near_miss(key, &e, None);
            }
        }
        self.out.near_miss_list.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.out.pairs = self.pairs.into_values().collect();
        self.out
    }
}
