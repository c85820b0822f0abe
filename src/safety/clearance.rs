//! Signed clearance of two posed convex hulls (docs/model.md, "Hull clearance"), and
//! the clearance the safety radius guarantees on a path.
//!
//! Covered: hull shapes at unit scale, poses, the separating-axis test, GJK distances,
//! [`hull_clearance`]. Not covered: walls and the bookkeeping over a run (`monitor`).
//! Exact to rounding for polytopes (tests/clearance.rs: error ≤ 2e-15 × scale against
//! a brute-force distance); lengths in m.

use crate::path::Path;
use crate::vessel::model::Hull;
pub use parry3d_f64::math::Rotation;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, SupportMap};
use std::sync::Arc;

/// A hull's parry shape at unit scale.
#[derive(Debug)]
pub(super) enum Geometry {
    Cuboid(Cuboid),
    Polyhedron(ConvexPolyhedron),
}

/// A hull's features for the separating-axis test (body frame, unit scale): its
/// vertices, face normals and edge directions, each direction once up to sign.
#[derive(Debug)]
struct Features {
    vertices: Vec<Vector>,
    normals: Vec<Vector>,
    edges: Vec<Vector>,
}

impl Features {
    fn of(g: &Geometry) -> Features {
        let axes = [Vector::X, Vector::Y, Vector::Z];
        match g {
            Geometry::Cuboid(c) => {
                let h = c.half_extents;
                let mut vertices = Vec::with_capacity(8);
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            vertices.push(Vector::new(sx * h.x, sy * h.y, sz * h.z));
                        }
                    }
                }
                Features {
                    vertices,
                    normals: axes.to_vec(),
                    edges: axes.to_vec(),
                }
            }
            Geometry::Polyhedron(p) => {
                let mut normals: Vec<Vector> = Vec::new();
                let mut edges: Vec<Vector> = Vec::new();
                let push = |set: &mut Vec<Vector>, d: Vector| {
                    if let Some(d) = d.try_normalize() {
                        if !set.iter().any(|e| e.dot(d).abs() > 1.0 - 1e-12) {
                            set.push(d);
                        }
                    }
                };
                for f in p.faces() {
                    push(&mut normals, f.normal);
                }
                for e in p.edges() {
                    push(&mut edges, e.dir);
                }
                Features {
                    vertices: p.points().to_vec(),
                    normals,
                    edges,
                }
            }
        }
    }

    /// The projection interval of the hull posed at (`q`, `c`) on the axis `n`.
    #[inline]
    fn project(&self, q: Rotation, c: Vector, n: Vector) -> (f64, f64) {
        let nb = q.inverse() * n;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in &self.vertices {
            let x = nb.dot(*v);
            lo = lo.min(x);
            hi = hi.max(x);
        }
        let o = n.dot(c);
        (o + lo, o + hi)
    }
}

/// Separating-axis test of two posed polytopes (unit scale; `c` the offset of b from a):
/// `Err(gap)` with the largest separating gap when apart, `Ok(depth)` with the
/// penetration depth when not. The candidate axes (face normals of both, cross
/// products of their edges) contain every face normal of the Minkowski difference, so
/// both numbers are exact for polytopes; the gap is a lower bound on the distance.
fn separating_axes(f: &Features, qa: Rotation, qb: Rotation, c: Vector) -> Result<f64, f64> {
    let mut depth = f64::INFINITY;
    let mut gap = f64::NEG_INFINITY;
    let mut test = |n: Vector| {
        let (a0, a1) = f.project(qa, Vector::ZERO, n);
        let (b0, b1) = f.project(qb, c, n);
        // the shorter of the two translations along n that separate the intervals
        let d = (a1 - b0).min(b1 - a0);
        depth = depth.min(d);
        gap = gap.max(-d);
    };
    for n in &f.normals {
        test(qa * *n);
        test(qb * *n);
    }
    for ea in &f.edges {
        for eb in &f.edges {
            if let Some(n) = (qa * *ea).cross(qb * *eb).try_normalize() {
                test(n);
            }
        }
    }
    if gap > 0.0 {
        Err(gap)
    } else {
        Ok(depth.max(0.0))
    }
}

/// A hull as a parry shape (f64), with its bounding radius about the body origin.
///
/// The geometry is stored in units of the bounding radius: parry's GJK has absolute
/// tolerances that misjudge millimetre hulls (tests/clearance.rs), so every query runs
/// at unit scale and its result is scaled back.
#[derive(Clone)]
pub struct HullShape {
    pub(super) geometry: Arc<Geometry>,
    features: Arc<Features>,
    /// The length unit of `geometry` (m): the bounding radius.
    pub(super) unit: f64,
    /// Largest distance of a hull point from the body origin (m).
    pub radius: f64,
    /// Human-readable description, e.g. "box 0.3 × 0.12 × 0.06 m".
    pub describe: String,
}

impl std::fmt::Debug for HullShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "HullShape({})", self.describe)
    }
}

/// Why a hull has no [`HullShape`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HullShapeError {
    /// The hull's bounding radius is not positive and finite.
    #[error("the hull's bounding radius is {radius:e} m; it must be positive and finite")]
    Radius {
        /// The bounding radius (m).
        radius: f64,
    },
    /// A points hull spans no 3D convex polyhedron.
    #[error("the hull's points do not span a 3D convex polyhedron")]
    NotPolyhedron,
    /// A plan-view outline spans no polygon.
    #[error("the hull's outline spans no polygon")]
    NoPolygon,
}

impl From<HullShapeError> for crate::error::Error {
    fn from(e: HullShapeError) -> Self {
        crate::error::Error::Model(e.to_string())
    }
}

impl HullShape {
    /// The shape of a hull; an error if a points hull spans no 3D polyhedron.
    pub fn new(h: &Hull) -> Result<HullShape, HullShapeError> {
        match h {
            Hull::Box { length, width, height } => {
                let (a, b, c) = (0.5 * length, 0.5 * width, 0.5 * height);
                let radius = (a * a + b * b + c * c).sqrt();
                let u = unit(radius)?;
                let g = Geometry::Cuboid(Cuboid::new(Vector::new(a / u, b / u, c / u)));
                Ok(HullShape {
                    features: Arc::new(Features::of(&g)),
                    geometry: Arc::new(g),
                    unit: u,
                    radius,
                    describe: format!("box {length} × {width} × {height} m"),
                })
            }
            Hull::Points(p) => {
                let radius = p
                    .iter()
                    .map(|q| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt())
                    .fold(0.0, f64::max);
                let u = unit(radius)?;
                let pts: Vec<Vector> = p.iter().map(|q| Vector::new(q[0] / u, q[1] / u, q[2] / u)).collect();
                let poly = ConvexPolyhedron::from_convex_hull(&pts).ok_or(HullShapeError::NotPolyhedron)?;
                let g = Geometry::Polyhedron(poly);
                Ok(HullShape {
                    features: Arc::new(Features::of(&g)),
                    geometry: Arc::new(g),
                    unit: u,
                    radius,
                    describe: format!("convex hull of {} points", p.len()),
                })
            }
        }
    }

    /// The prism of a plan-view outline (convex, body frame, m) for hulls posed in a plane:
    /// its half-height is ten times the outline's radius, so no penetration depth is ever
    /// measured along z; distances between coplanar prisms are the in-plane distances.
    pub fn prism(outline: &[[f64; 2]], hull: &Hull) -> Result<HullShape, HullShapeError> {
        let radius = outline.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
        let u = unit(radius)?;
        let h = 10.0;
        let describe = HullShape::new(hull)?.describe;
        let geometry = match hull {
            Hull::Box { length, width, .. } => {
                Geometry::Cuboid(Cuboid::new(Vector::new(0.5 * length / u, 0.5 * width / u, h)))
            }
            Hull::Points(_) => {
                let pts: Vec<Vector> = outline
                    .iter()
                    .flat_map(|p| [Vector::new(p[0] / u, p[1] / u, -h), Vector::new(p[0] / u, p[1] / u, h)])
                    .collect();
                Geometry::Polyhedron(ConvexPolyhedron::from_convex_hull(&pts).ok_or(HullShapeError::NoPolygon)?)
            }
        };
        Ok(HullShape {
            features: Arc::new(Features::of(&geometry)),
            geometry: Arc::new(geometry),
            unit: u,
            radius,
            describe,
        })
    }

    fn support(&self) -> &dyn SupportMap {
        match &*self.geometry {
            Geometry::Cuboid(c) => c,
            Geometry::Polyhedron(p) => p,
        }
    }
}

/// The length unit of a hull of bounding radius `r` (m).
fn unit(r: f64) -> Result<f64, HullShapeError> {
    if r.is_finite() && r > 0.0 {
        Ok(r)
    } else {
        Err(HullShapeError::Radius { radius: r })
    }
}

/// A hull's pose: position (m) and attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullPose {
    /// Position of the body origin (m).
    pub p: [f64; 3],
    /// Attitude (body to world).
    pub q: Rotation,
}

impl HullPose {
    /// Planar pose with yaw ψ (rad) at z = 0.
    pub fn planar(x: f64, y: f64, psi: f64) -> Self {
        HullPose {
            p: [x, y, 0.0],
            q: Rotation::from_rotation_z(psi),
        }
    }
    /// Body x axis along `dir` (3D), keeping the previous attitude if `dir` vanishes.
    pub fn along(p: [f64; 3], dir: [f64; 3], prev: Option<Rotation>) -> Self {
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let q = if n > 1e-9 {
            let d = Vector::new(dir[0] / n, dir[1] / n, dir[2] / n);
            Rotation::from_rotation_arc(Vector::X, d)
        } else {
            prev.unwrap_or(Rotation::IDENTITY)
        };
        HullPose { p, q }
    }
    /// Pose relative to `origin`, lengths in `unit` (m): keeps precision far from the
    /// world origin, and queries at unit scale.
    pub(super) fn local(&self, origin: [f64; 3], unit: f64) -> Pose {
        Pose::from_parts(
            Vector::new(
                (self.p[0] - origin[0]) / unit,
                (self.p[1] - origin[1]) / unit,
                (self.p[2] - origin[2]) / unit,
            ),
            self.q,
        )
    }
}

/// A clearance query that the geometry routines could not answer.
#[derive(Clone, Debug, PartialEq)]
pub struct QueryFailure(pub String);

impl std::fmt::Display for QueryFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Signed clearance (m) between two posed hulls of the same shape: their distance when
/// apart, minus the penetration depth when they overlap, 0 when they touch.
///
/// The separating-axis test decides overlap and gives the depth (exact for polytopes);
/// GJK gives the distance of separated hulls. parry's EPA is not used: it understated
/// penetration depths by an order of magnitude in some random 3D poses.
pub fn hull_clearance(h: &HullShape, a: &HullPose, b: &HullPose) -> Result<f64, QueryFailure> {
    let finite = |p: &HullPose| p.p.iter().all(|x| x.is_finite()) && p.q.is_finite();
    if !finite(a) || !finite(b) {
        return Err(QueryFailure(format!("a hull pose is not finite: {a:?}, {b:?}")));
    }
    let u = h.unit;
    let pos12 = a.local(a.p, u).inv_mul(&b.local(a.p, u));
    let g = h.support();
    let dir = (-pos12.translation).try_normalize().unwrap_or(Vector::X);
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(&pos12, g, g, dir));
    let gjk = match gjk::closest_points(&pos12, g, g, f64::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, _) => Some((p1 - p2).length()),
        GJKResult::Intersection => None,
        GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => {
            return Err(QueryFailure(format!(
                "GJK did not converge for hulls at {:?} and {:?}",
                a.p, b.p
            )))
        }
    };
    // well apart (at unit scale): GJK's distance stands; near or in contact the
    // separating-axis test decides and measures the depth
    if let Some(d) = gjk.filter(|&d| d > 1e-6) {
        return Ok(u * d);
    }
    let c = Vector::new((b.p[0] - a.p[0]) / u, (b.p[1] - a.p[1]) / u, (b.p[2] - a.p[2]) / u);
    match separating_axes(&h.features, a.q, b.q, c) {
        Ok(depth) => Ok(-u * depth),
        // separated by an axis: the gap bounds the distance from below
        Err(gap) => Ok(u * gjk.unwrap_or(0.0).max(gap)),
    }
}

/// Signed clearance between two posed hulls, for figures only: a failed query (never
/// seen in the tests) gives NaN, which the figures draw as a gap. Anything that decides
/// (the monitor, the guarantee, tests of a bound) uses [`hull_clearance`] and its error.
pub fn hull_distance(h: &HullShape, a: &HullPose, b: &HullPose) -> f64 {
    hull_clearance(h, a, b).unwrap_or(f64::NAN)
}

/// What r guarantees on this path for this hull: the smallest distance between two
/// hulls placed on the path tangent to it with ω-spacing Δ ∈ [r, span_max], over the
/// whole path: 512 start points over one period (over ω ∈ [0, 20) for an open path)
/// times up to 64 spacings. Returns (clearance, ω, Δ) of the worst placement; a placement
/// whose query fails counts as clearance 0, so the guarantee is never overstated.
pub fn guaranteed_clearance(path: &Path, dim: usize, hull: &HullShape, r: f64, span_max: f64) -> (f64, f64, f64) {
    let t = path.period().unwrap_or(crate::path::OPEN_SPAN);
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
            // a failed query claims no clearance: the guarantee is never overstated
            let c = hull_clearance(hull, &a, &pose(w + d)).unwrap_or(0.0);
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
    use crate::path::crossings;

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
