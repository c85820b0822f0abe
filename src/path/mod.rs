//! Desired paths f: ℝ → ℝⁿ (n = 2 or 3) with exact f' and f'' (docs/model.md, "Paths").
//!
//! Covered: evaluating a path ([`Path::eval`]), its arc length, curvature and derivative
//! bounds, the sampled checks a world's path must pass ([`check`]), and its
//! self-intersections ([`crossings`]). Not covered: parsing world files (`world`),
//! anything that moves along the path (`guidance`, `engine`).
//!
//! Built-ins from the paper, in metres:
//! - circle: f(ω) = c + ρ (cos θ, sin θ), θ = 2πω/T (T = 2π by default);
//! - lemniscate: f(ω) = a (cos ω, sin ω cos ω) / (1 + b sin²ω);
//! - Lissajous 3D: f(ω) = (aₓ cos(ω/2), a_y cos(ω + π/2), a_z cos ω), period 4π;
//!
//! and user paths: expressions in `w` (derivatives by forward AD, see [`Expr`])
//! and closed waterways through waypoints (periodic C² cubic spline, knots at
//! cumulative chord length scaled to the period).
//!
//! Accuracy: f, f', f'' are exact to rounding for every kind (closed forms, jets, the
//! spline's own cubic); arc length is composite 5-point Gauss–Legendre (≥ 512 pieces
//! per period); the checks and crossings are sampled (4096 samples per period, 8 per
//! waypoint), crossings refined by Gauss–Newton to `tol` (m).

pub(crate) mod expr;
pub use expr::{DomainError, Expr, ExprError, Jet, MAX_DEPTH, MAX_TOKENS};

use serde::Serialize;
use std::f64::consts::PI;

/// f, f', f'' at one ω. Unused trailing components (2D) are zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathPoint {
    /// f(ω) (m).
    pub f: [f64; 3],
    /// f'(ω) (m per unit of ω).
    pub df: [f64; 3],
    /// f''(ω) (m per unit of ω²).
    pub ddf: [f64; 3],
}

/// A desired path, ready to evaluate.
#[derive(Clone, Debug)]
pub enum Path {
    /// c + ρ (cos θ, sin θ), θ = 2πω/T.
    Circle {
        /// ρ (m).
        radius: f64,
        /// c (m).
        center: [f64; 2],
        /// T, in ω.
        period: f64,
    },
    /// `scale` (cos ω, sin ω cos ω) / (1 + `a` sin²ω), period 2π.
    Lemniscate {
        /// Size (m).
        scale: f64,
        /// Shape: 0 gives Gerono's lemniscate.
        a: f64,
    },
    /// (`ax` cos(ω/2), `ay` cos(ω + π/2), `az` cos ω), period 4π.
    Lissajous3d {
        /// Semi-axis along x (m).
        ax: f64,
        /// Semi-axis along y (m).
        ay: f64,
        /// Semi-axis along z (m).
        az: f64,
    },
    /// One expression in `w` per coordinate.
    Expression {
        /// x, y[, z] (m).
        coords: Vec<Expr>,
        /// The period in ω if the path is closed.
        period: Option<f64>,
    },
    /// A closed waterway through waypoints.
    Spline(PeriodicSpline),
}

impl Path {
    /// Dimension n of the path's space.
    pub fn dim(&self) -> usize {
        match self {
            Path::Circle { .. } | Path::Lemniscate { .. } => 2,
            Path::Lissajous3d { .. } => 3,
            Path::Expression { coords, .. } => coords.len(),
            Path::Spline(s) => s.dim,
        }
    }

    /// Period in ω if the path is closed.
    pub fn period(&self) -> Option<f64> {
        match self {
            Path::Circle { period, .. } => Some(*period),
            Path::Lemniscate { .. } => Some(2.0 * PI),
            Path::Lissajous3d { .. } => Some(4.0 * PI),
            Path::Expression { period, .. } => *period,
            Path::Spline(s) => Some(s.period),
        }
    }

    /// f(ω), f'(ω), f''(ω).
    #[inline]
    pub fn eval(&self, w: f64) -> PathPoint {
        match self {
            Path::Circle { radius, center, period } => {
                let k = 2.0 * PI / period;
                let (s, c) = (k * w).sin_cos();
                PathPoint {
                    f: [center[0] + radius * c, center[1] + radius * s, 0.0],
                    df: [-radius * k * s, radius * k * c, 0.0],
                    ddf: [-radius * k * k * c, -radius * k * k * s, 0.0],
                }
            }
            Path::Lemniscate { scale, a } => {
                let w = Jet::variable(w);
                let (s, c) = (w.sin(), w.cos());
                let inv = (Jet::constant(1.0) + s * s * *a).recip();
                let x = c * inv * *scale;
                let y = s * c * inv * *scale;
                PathPoint {
                    f: [x.v, y.v, 0.0],
                    df: [x.d, y.d, 0.0],
                    ddf: [x.dd, y.dd, 0.0],
                }
            }
            Path::Lissajous3d { ax, ay, az } => {
                let (s2, c2) = (0.5 * w).sin_cos();
                let (s1, c1) = w.sin_cos();
                // cos(ω + π/2) = −sin ω
                PathPoint {
                    f: [ax * c2, -ay * s1, az * c1],
                    df: [-0.5 * ax * s2, -ay * c1, -az * s1],
                    ddf: [-0.25 * ax * c2, ay * s1, -az * c1],
                }
            }
            Path::Expression { coords, .. } => {
                let mut p = PathPoint::default();
                for (j, e) in coords.iter().enumerate() {
                    let v = e.eval(w);
                    p.f[j] = v.v;
                    p.df[j] = v.d;
                    p.ddf[j] = v.dd;
                }
                p
            }
            Path::Spline(s) => s.eval(w),
        }
    }

    /// Arc length ∫ₐᵇ |f'(ω)| dω (composite 5-point Gauss–Legendre).
    pub fn arc_length(&self, a: f64, b: f64) -> f64 {
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let (lo, hi, sign) = if b >= a { (a, b, 1.0) } else { (b, a, -1.0) };
        if hi == lo {
            return 0.0;
        }
        let scale = self.period().unwrap_or(2.0 * PI);
        let pieces = (((hi - lo) / scale) * 512.0).ceil().clamp(16.0, 1.0e6) as usize;
        let h = (hi - lo) / pieces as f64;
        let mut total = 0.0;
        for k in 0..pieces {
            let mid = lo + (k as f64 + 0.5) * h;
            for (x, wt) in X.iter().zip(W.iter()) {
                let p = self.eval(mid + 0.5 * h * x);
                total += wt * norm(&p.df) * 0.5 * h;
            }
        }
        sign * total
    }

    /// Curvature κ = |f' × f''| / |f'|³ (1/m).
    pub fn curvature(&self, w: f64) -> f64 {
        let p = self.eval(w);
        let (a, b) = (p.df, p.ddf);
        let cx = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        norm(&cx) / norm(&a).powi(3)
    }

    /// Largest |f'| and |f''| sampled over one period (or over [-50, 50] for open paths).
    pub fn derivative_bounds(&self) -> (f64, f64) {
        let (lo, hi) = match self.period() {
            Some(t) => (0.0, t),
            None => (-50.0, 50.0),
        };
        let n = 4096;
        let (mut m1, mut m2) = (0.0_f64, 0.0_f64);
        for k in 0..=n {
            let p = self.eval(lo + (hi - lo) * k as f64 / n as f64);
            m1 = m1.max(norm(&p.df));
            m2 = m2.max(norm(&p.ddf));
        }
        (m1, m2)
    }

    /// Largest arc length of any ω-span of width `span` (sampled start points).
    ///
    /// On a closed path a span of whole periods adds whole lengths whatever its start,
    /// so only the remainder is integrated: the work is bounded by one period's.
    pub fn max_arc_length_of_span(&self, span: f64) -> f64 {
        let t = self.period().unwrap_or(2.0 * PI);
        let (laps, rest) = match self.period() {
            Some(p) if span >= p => ((span / p).floor(), span - (span / p).floor() * p),
            _ => (0.0, span),
        };
        let whole = if laps > 0.0 {
            laps * self.arc_length(0.0, t)
        } else {
            0.0
        };
        whole
            + (0..64)
                .map(|k| self.arc_length(t * k as f64 / 64.0, t * k as f64 / 64.0 + rest))
                .fold(0.0, f64::max)
    }
}

#[inline]
pub(crate) fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Periodic cubic spline through closed waypoints, C² everywhere.
///
/// On segment i of length hᵢ with u = ω − tᵢ and second derivatives Mᵢ:
/// S(u) = Mᵢ(hᵢ−u)³/(6hᵢ) + Mᵢ₊₁u³/(6hᵢ) + (yᵢ/hᵢ − Mᵢhᵢ/6)(hᵢ−u) + (yᵢ₊₁/hᵢ − Mᵢ₊₁hᵢ/6)u,
/// with the cyclic system hᵢ₋₁Mᵢ₋₁ + 2(hᵢ₋₁+hᵢ)Mᵢ + hᵢMᵢ₊₁ = 6(Δᵢ − Δᵢ₋₁), Δᵢ = (yᵢ₊₁−yᵢ)/hᵢ.
#[derive(Clone, Debug)]
pub struct PeriodicSpline {
    dim: usize,
    period: f64,
    /// knots t₀ = 0 < … < t_m = period (m + 1 values)
    knots: Vec<f64>,
    /// points (m rows of 3), closing back to row 0
    y: Vec<[f64; 3]>,
    /// second derivatives at the knots (m rows)
    m2: Vec<[f64; 3]>,
}

/// Why waypoints give no [`PeriodicSpline`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SplineError {
    /// Fewer than 3 waypoints.
    #[error("a closed waypoint path needs at least 3 points, got {got}")]
    TooFewPoints {
        /// How many were given.
        got: usize,
    },
    /// Every waypoint at one place (or not finite).
    #[error("the waypoints all coincide")]
    AllCoincide,
    /// Two consecutive waypoints at one place (1-based numbers).
    #[error(
        "waypoints {first} and {second} coincide (within 1e-9 of the path's size); consecutive waypoints must differ"
    )]
    Coincident {
        /// The first waypoint, from 1.
        first: usize,
        /// The next one, from 1.
        second: usize,
    },
    /// The waypoints on one line.
    #[error("the waypoints all lie on one line (the farthest is {offset:.3e} m off it): a closed spline through them doubles back on itself, with f' = 0 where it turns; add a waypoint off the line")]
    Collinear {
        /// Distance of the farthest waypoint from the line (m).
        offset: f64,
    },
    /// Chord lengths so uneven that a knot interval rounds to zero.
    #[error("the waypoints' spacing is too uneven to place the knots in the period")]
    UnevenSpacing,
    /// The cyclic system has no finite solution.
    #[error("the spline system is singular")]
    Singular,
}

impl From<SplineError> for crate::error::Error {
    fn from(e: SplineError) -> Self {
        crate::error::Error::Model(e.to_string())
    }
}

impl PeriodicSpline {
    /// `points` are the waypoints (2 or 3 coordinates each, at least 3 points, consecutive
    /// points distinct, not all on one line); ω runs over [0, period) once around.
    /// Work and memory are O(m): the cyclic tridiagonal system is solved by the Thomas
    /// algorithm with a Sherman–Morrison correction for the two corner entries.
    pub fn new(points: &[[f64; 3]], dim: usize, period: f64) -> Result<Self, SplineError> {
        let m = points.len();
        if m < 3 {
            return Err(SplineError::TooFewPoints { got: m });
        }
        let extent = bbox_diagonal(points.iter());
        if !(extent.is_finite() && extent > 0.0) {
            return Err(SplineError::AllCoincide);
        }
        let mut chord = Vec::with_capacity(m);
        for i in 0..m {
            let d = dist(&points[i], &points[(i + 1) % m]);
            // relative to the path's size, so tiny and huge waterways are treated alike
            if d <= 1e-9 * extent {
                return Err(SplineError::Coincident {
                    first: i + 1,
                    second: (i + 1) % m + 1,
                });
            }
            chord.push(d);
        }
        if let Some(off) = collinear(points, extent) {
            return Err(SplineError::Collinear { offset: off });
        }
        let total: f64 = chord.iter().sum();
        let mut knots = Vec::with_capacity(m + 1);
        let mut acc = 0.0;
        knots.push(0.0);
        for d in &chord {
            acc += d;
            knots.push(period * acc / total);
        }
        knots[m] = period;
        let h: Vec<f64> = (0..m).map(|i| knots[i + 1] - knots[i]).collect();
        if h.iter().any(|&x| !(x > 0.0)) {
            return Err(SplineError::UnevenSpacing);
        }
        let solver = CyclicTridiagonal::new(&h);
        let mut m2 = vec![[0.0; 3]; m];
        let mut rhs = vec![0.0; m];
        for j in 0..dim {
            for i in 0..m {
                let ip = (i + m - 1) % m;
                let dn = (points[(i + 1) % m][j] - points[i][j]) / h[i];
                let dp = (points[i][j] - points[ip][j]) / h[ip];
                rhs[i] = 6.0 * (dn - dp);
            }
            let sol = solver.solve(&rhs);
            if sol.iter().any(|x| !x.is_finite()) {
                return Err(SplineError::Singular);
            }
            for i in 0..m {
                m2[i][j] = sol[i];
            }
        }
        Ok(PeriodicSpline {
            dim,
            period,
            knots,
            y: points.to_vec(),
            m2,
        })
    }

    /// Number of waypoints.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Always false (a spline has at least 3 waypoints).
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    #[inline]
    fn eval(&self, w: f64) -> PathPoint {
        let m = self.y.len();
        let t = w.rem_euclid(self.period);
        let i = (self.knots.partition_point(|&k| k <= t).max(1) - 1).min(m - 1);
        let h = self.knots[i + 1] - self.knots[i];
        let u = t - self.knots[i];
        let v = h - u;
        let i1 = (i + 1) % m;
        let mut p = PathPoint::default();
        for j in 0..self.dim {
            let (mi, mj) = (self.m2[i][j], self.m2[i1][j]);
            let (yi, yj) = (self.y[i][j], self.y[i1][j]);
            let a = yi / h - mi * h / 6.0;
            let b = yj / h - mj * h / 6.0;
            p.f[j] = mi * v * v * v / (6.0 * h) + mj * u * u * u / (6.0 * h) + a * v + b * u;
            p.df[j] = -mi * v * v / (2.0 * h) + mj * u * u / (2.0 * h) - a + b;
            p.ddf[j] = mi * v / h + mj * u / h;
        }
        p
    }
}

/// The spline's cyclic system hᵢ₋₁Mᵢ₋₁ + 2(hᵢ₋₁+hᵢ)Mᵢ + hᵢMᵢ₊₁ = rᵢ (indices mod m):
/// symmetric and strictly diagonally dominant, so elimination without pivoting is stable.
/// Sherman–Morrison: A = T + u vᵀ with T tridiagonal, u = (γ, 0…0, h_{m−1}),
/// v = (1, 0…0, h_{m−1}/γ), γ = −b₀; then x = y − z (vᵀy)/(1 + vᵀz), T y = r, T z = u.
struct CyclicTridiagonal {
    /// sub-, main and super-diagonal of T
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    gamma: f64,
    corner: f64,
    z: Vec<f64>,
}

impl CyclicTridiagonal {
    fn new(h: &[f64]) -> Self {
        let m = h.len();
        let a: Vec<f64> = (0..m).map(|i| h[(i + m - 1) % m]).collect();
        let mut b: Vec<f64> = (0..m).map(|i| 2.0 * (h[(i + m - 1) % m] + h[i])).collect();
        let c: Vec<f64> = h.to_vec();
        // corners: A[0][m−1] = a₀ = h_{m−1}, A[m−1][0] = c_{m−1} = h_{m−1}
        let corner = h[m - 1];
        let gamma = -b[0];
        b[0] -= gamma;
        b[m - 1] -= corner * corner / gamma;
        let mut s = CyclicTridiagonal {
            a,
            b,
            c,
            gamma,
            corner,
            z: Vec::new(),
        };
        let mut u = vec![0.0; m];
        u[0] = gamma;
        u[m - 1] = corner;
        s.z = s.thomas(&u);
        s
    }
    fn thomas(&self, r: &[f64]) -> Vec<f64> {
        let m = r.len();
        let mut cp = vec![0.0; m];
        let mut x = vec![0.0; m];
        let mut beta = self.b[0];
        x[0] = r[0] / beta;
        for i in 1..m {
            cp[i] = self.c[i - 1] / beta;
            beta = self.b[i] - self.a[i] * cp[i];
            x[i] = (r[i] - self.a[i] * x[i - 1]) / beta;
        }
        for i in (0..m - 1).rev() {
            let next = x[i + 1];
            x[i] -= cp[i + 1] * next;
        }
        x
    }
    fn solve(&self, r: &[f64]) -> Vec<f64> {
        let m = r.len();
        let mut y = self.thomas(r);
        let vy = y[0] + self.corner * y[m - 1] / self.gamma;
        let vz = self.z[0] + self.corner * self.z[m - 1] / self.gamma;
        let f = vy / (1.0 + vz);
        for i in 0..m {
            y[i] -= f * self.z[i];
        }
        y
    }
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    // scaled, so huge or tiny coordinates neither overflow nor underflow
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let s = d[0].abs().max(d[1].abs()).max(d[2].abs());
    if s == 0.0 || !s.is_finite() {
        return s;
    }
    s * ((d[0] / s).powi(2) + (d[1] / s).powi(2) + (d[2] / s).powi(2)).sqrt()
}

/// Diagonal of the bounding box of some points.
fn bbox_diagonal<'a>(pts: impl Iterator<Item = &'a [f64; 3]>) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in pts {
        for j in 0..3 {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    dist(&lo, &hi)
}

/// If every point lies within 1e-9 · `extent` of one line, the largest distance off it.
fn collinear(pts: &[[f64; 3]], extent: f64) -> Option<f64> {
    let p0 = pts[0];
    let far = pts
        .iter()
        .copied()
        .fold(p0, |b, p| if dist(&p0, &p) > dist(&p0, &b) { p } else { b });
    let len = dist(&p0, &far);
    if len == 0.0 {
        return Some(0.0);
    }
    let u = [(far[0] - p0[0]) / len, (far[1] - p0[1]) / len, (far[2] - p0[2]) / len];
    let mut off = 0.0_f64;
    for p in pts {
        let d = [p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]];
        let t = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
        let q = [p0[0] + t * u[0], p0[1] + t * u[1], p0[2] + t * u[2]];
        off = off.max(dist(p, &q));
    }
    (off <= 1e-9 * extent).then_some(off)
}

// ---------------------------------------------------------------------------------
// Bounds on paths. Every built-in parameter, waypoint and sampled expression value is
// held to these, so that squares and products stay far from f64 overflow, f32 (hulls,
// Rapier) keeps millimetre resolution, and the sampled checks below resolve the path.

/// Smallest length (m) of a path's size (radius, scale, semi-axis, bounding box):
/// below it, f32 hull poses and 1e-9-relative tolerances lose their meaning.
pub const LENGTH_MIN: f64 = 1e-3;
/// Largest length (m) of a path's size and largest |coordinate|: squares stay ≤ 1e8 and
/// f32 positions keep ~1 mm resolution.
pub const LENGTH_MAX: f64 = 1e4;
/// Largest |f'| (m per unit of ω): bounds the speed a robot at |ω̇| ~ 1 is asked for,
/// hence the solver's step count. A circle needs period ≥ 2π radius / DF_MAX.
pub const DF_MAX: f64 = 1e4;
/// Largest |f''| (m per unit of ω²); a circle needs period ≥ 2π √(radius / DDF_MAX).
pub const DDF_MAX: f64 = 1e8;
/// Period range in ω: below PERIOD_MIN the checks' ω resolution (~1e-12 relative)
/// degrades; above PERIOD_MAX robots' ω grow past what f64 resolves per step.
pub const PERIOD_MIN: f64 = 1e-3;
/// See [`PERIOD_MIN`].
pub const PERIOD_MAX: f64 = 1e6;
/// Most waypoints: the checks sample 8 points per segment.
pub const WAYPOINTS_MAX: usize = 10_000;
/// Range of the lemniscate's `a`: 1 + a sin²ω stays ≥ 0.01 and its narrowest lobe
/// (width ~ 1/√a rad) spans ≥ 20 of the checks' samples.
pub const LEMNISCATE_A: (f64, f64) = (-0.99, 1e3);
/// ω range sampled for an open path.
pub const OPEN_SPAN: f64 = 20.0;

/// Which part of the path's description a problem is in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Part {
    /// the path as a whole
    Path,
    /// coordinate 0, 1, 2 (x, y, z) of an expression path
    Coord(usize),
    /// the period
    Period,
}

/// A path that fails the sampled checks: where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct PathIssue {
    /// Which part of the description the problem is in.
    pub part: Part,
    /// What is wrong, with the ω where it was found.
    pub msg: String,
}

/// What the sampled checks measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathScale {
    /// bounding-box diagonal of the samples (m)
    pub extent: f64,
    /// Largest sampled |f'| (m per unit of ω).
    pub max_df: f64,
    /// Largest sampled |f''| (m per unit of ω²).
    pub max_ddf: f64,
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn samples_per_period(path: &Path) -> usize {
    match path {
        Path::Spline(s) => (8 * s.len()).max(4096),
        _ => 4096,
    }
}

fn issue(part: Part, msg: String) -> PathIssue {
    PathIssue { part, msg }
}

/// Sampled checks of a path over one period (or [0, OPEN_SPAN] if open), in this order:
/// f, f', f'' finite (an expression names the operation that leaves its domain), the
/// declared period closes the path, coordinates within ±LENGTH_MAX, not a point
/// (f' ≡ 0) nor smaller than LENGTH_MIN, not on a line, |f'| ≤ DF_MAX, |f''| ≤ DDF_MAX,
/// and (if `c2`) no jump in f, f' or f'' (see `c2_check`). Work: O(samples).
pub fn check(path: &Path, c2: bool) -> Result<PathScale, PathIssue> {
    let (lo, hi) = match path.period() {
        Some(t) => (0.0, t),
        None => (0.0, OPEN_SPAN),
    };
    let m = samples_per_period(path);
    let at = |k: usize| lo + (hi - lo) * k as f64 / m as f64;
    let pts: Vec<PathPoint> = (0..=m).map(|k| path.eval(at(k))).collect();
    let dim = path.dim();
    let range = format!("[{lo}, {hi}]");
    for (k, p) in pts.iter().enumerate() {
        if let Some(e) = non_finite(path, at(k), p, &range) {
            return Err(e);
        }
    }
    let mx = Maxima::of(&pts, dim);
    if let (Path::Expression { .. }, Some(t)) = (path, path.period()) {
        check_closed(path, t, &mx)?;
    }
    let extent = check_size(path, &pts, &mx, at, &range)?;
    check_rates(path, &mx, at)?;
    if c2 {
        c2_check(path, &pts, lo, hi, &range)?;
    }
    Ok(PathScale {
        extent,
        max_df: mx.df.0,
        max_ddf: mx.ddf.0,
    })
}

/// The largest sampled |fⱼ| (value, axis, sample), |f'| and |f''| (value, sample): the
/// first sample attaining each.
struct Maxima {
    f: (f64, usize, usize),
    df: (f64, usize),
    ddf: (f64, usize),
}

impl Maxima {
    fn of(pts: &[PathPoint], dim: usize) -> Maxima {
        let (mut fmax, mut f1, mut f2) = ((0.0_f64, 0, 0), (0.0_f64, 0), (0.0_f64, 0));
        for (k, p) in pts.iter().enumerate() {
            for j in 0..dim {
                if p.f[j].abs() > fmax.0 {
                    fmax = (p.f[j].abs(), j, k);
                }
            }
            let (a, b) = (dist(&[0.0; 3], &p.df), dist(&[0.0; 3], &p.ddf));
            if a > f1.0 {
                f1 = (a, k);
            }
            if b > f2.0 {
                f2 = (b, k);
            }
        }
        Maxima {
            f: fmax,
            df: f1,
            ddf: f2,
        }
    }
}

/// An expression path with a declared period `t` closes: f(w + t) = f(w) at 257 points
/// of one period, within 10⁻⁹ of the largest |f| plus the rounding of w + t.
fn check_closed(path: &Path, t: f64, mx: &Maxima) -> Result<(), PathIssue> {
    for k in 0..=256 {
        let w = t * k as f64 / 256.0;
        let (a, b) = (path.eval(w), path.eval(w + t));
        let gap = dist(&a.f, &b.f);
        let tol = 1e-9 * mx.f.0 + 8.0 * f64::EPSILON * (w.abs() + t) * mx.df.0;
        if !(gap <= tol) {
            return Err(issue(
                Part::Period,
                format!(
                    "f(w + {t}) differs from f(w) by {gap:.3e} m at w = {w}: the path is not closed with this period"
                ),
            ));
        }
    }
    Ok(())
}

/// Coordinates within ±LENGTH_MAX, not a point (f' ≡ 0), not smaller than LENGTH_MIN,
/// not on a line. Returns the samples' bounding-box diagonal (m).
fn check_size(
    path: &Path,
    pts: &[PathPoint],
    mx: &Maxima,
    at: impl Fn(usize) -> f64,
    range: &str,
) -> Result<f64, PathIssue> {
    let dim = path.dim();
    let fmax = mx.f;
    if fmax.0 > LENGTH_MAX {
        return Err(issue(
            part_of(path, fmax.1),
            format!(
                "|{}| reaches {:.3e} m at w = {:.6}; coordinates must stay within ±{LENGTH_MAX:e} m (keeps squares finite and f32 positions at mm resolution)",
                AXES[fmax.1],
                fmax.0,
                at(fmax.2)
            ),
        ));
    }
    let extent = bbox_diagonal(pts.iter().map(|p| &p.f));
    if mx.df.0 == 0.0 {
        let p = pts[0].f;
        return Err(issue(
            Part::Path,
            format!(
                "f' ≡ 0 over {range}: the path is the single point ({}), not a path",
                p[..dim].iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    if extent < LENGTH_MIN {
        return Err(issue(
            Part::Path,
            format!(
                "the path spans only {extent:.3e} m over {range}; allowed sizes are [{LENGTH_MIN:e}, {LENGTH_MAX:e}] m"
            ),
        ));
    }
    if !matches!(path, Path::Spline(_)) {
        let fs: Vec<[f64; 3]> = pts.iter().map(|p| p.f).collect();
        if let Some(off) = collinear(&fs, extent) {
            return Err(issue(
                Part::Path,
                format!("the path lies on one line (at most {off:.3e} m off it) over {range}: it doubles back on itself, with f' = 0 where it turns; it is not a 2D or 3D path"),
            ));
        }
    }
    Ok(extent)
}

/// |f'| ≤ DF_MAX and |f''| ≤ DDF_MAX (each with 10⁻⁹ relative slack), with a hint at
/// what to change.
fn check_rates(path: &Path, mx: &Maxima, at: impl Fn(usize) -> f64) -> Result<(), PathIssue> {
    let (f1, f2) = (mx.df, mx.ddf);
    // a built-in with a fixed period is fixed through its size parameters instead
    let (where_t, hint) = match path {
        Path::Lemniscate { .. } | Path::Lissajous3d { .. } => (Part::Path, "use a smaller size (or a milder a)"),
        _ if path.period().is_some() => (Part::Period, "use a longer period or a smaller path"),
        _ => (Part::Path, "use a slower or smaller path"),
    };
    if f1.0 > DF_MAX * (1.0 + 1e-9) {
        return Err(issue(
            where_t,
            format!(
                "max |f'| = {:.3e} m per unit of w (at w = {:.6}) exceeds {DF_MAX:e}: the path is too fast for its period; {hint}",
                f1.0,
                at(f1.1)
            ),
        ));
    }
    if f2.0 > DDF_MAX * (1.0 + 1e-9) {
        return Err(issue(
            where_t,
            format!(
                "max |f''| = {:.3e} m per unit of w² (at w = {:.6}) exceeds {DDF_MAX:e}: the path turns too sharply for its period; {hint}",
                f2.0,
                at(f2.1)
            ),
        ));
    }
    Ok(())
}

fn non_finite(path: &Path, w: f64, p: &PathPoint, range: &str) -> Option<PathIssue> {
    let bad = |j: usize| !(p.f[j].is_finite() && p.df[j].is_finite() && p.ddf[j].is_finite());
    let j = (0..path.dim()).find(|&j| bad(j))?;
    Some(match path {
        Path::Expression { coords, .. } => {
            let why = match coords[j].domain_error(w) {
                Some(d) => format!("{} (at column {})", d.msg, d.col),
                None => "a value that is not finite".into(),
            };
            issue(
                Part::Coord(j),
                format!(
                    "f, f' or f'' is not finite at w = {w}, where the expression leaves its domain: {why}; they must be finite over {range}"
                ),
            )
        }
        _ => issue(Part::Path, format!("f, f' or f'' is not finite at w = {w}")),
    })
}

/// No jump in f, f' or f'' (C²), sampled. On each sample interval the change of f and
/// f' is compared with the trapezoid of the exact next derivative (smooth: error
/// O(h³)), and f'' with its own change; the 16 worst intervals per coordinate and order
/// are bisected 40 times, following the half that changes more. A jump keeps its size
/// as the interval shrinks to ~1e-12 of a sample step; a smooth function's change
/// vanishes with it. A jump counts if it exceeds 1e-7 of the largest |f|, |f'| or
/// |f''| and 1000 times the change the largest next derivative could explain.
fn c2_check(path: &Path, pts: &[PathPoint], lo: f64, hi: f64, range: &str) -> Result<(), PathIssue> {
    let m = pts.len() - 1;
    let h = (hi - lo) / m as f64;
    let at = |k: usize| lo + (hi - lo) * k as f64 / m as f64;
    let dim = path.dim();
    let g = |p: &PathPoint, q: usize, j: usize| match q {
        0 => p.f[j],
        1 => p.df[j],
        _ => p.ddf[j],
    };
    const ORDER: [&str; 3] = ["f", "f'", "f''"];
    for q in 0..3 {
        let scale = pts
            .iter()
            .flat_map(|p| (0..dim).map(move |j| g(p, q, j).abs()))
            .fold(0.0, f64::max);
        if scale == 0.0 {
            continue;
        }
        let tau = 1e-7 * scale;
        let slope = match q {
            0 => pts.iter().map(|p| dist(&[0.0; 3], &p.df)).fold(0.0, f64::max),
            1 => pts.iter().map(|p| dist(&[0.0; 3], &p.ddf)).fold(0.0, f64::max),
            _ => (0..m)
                .flat_map(|k| (0..dim).map(move |j| (g(&pts[k + 1], 2, j) - g(&pts[k], 2, j)).abs() / h))
                .fold(0.0, f64::max),
        };
        for j in 0..dim {
            let mut worst: Vec<(f64, usize)> = (0..m)
                .filter_map(|k| {
                    let (a, b) = (&pts[k], &pts[k + 1]);
                    let dg = g(b, q, j) - g(a, q, j);
                    let e = if q < 2 {
                        (dg - 0.5 * h * (g(a, q + 1, j) + g(b, q + 1, j))).abs()
                    } else {
                        dg.abs()
                    };
                    (e > tau).then_some((e, k))
                })
                .collect();
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            worst.truncate(16);
            for &(_, k) in &worst {
                let (mut a, mut b) = (at(k), at(k + 1));
                let (mut ga, mut gb) = (g(&pts[k], q, j), g(&pts[k + 1], q, j));
                for _ in 0..40 {
                    let mid = 0.5 * (a + b);
                    if !(mid > a && mid < b) {
                        break;
                    }
                    let p = path.eval(mid);
                    if let Some(e) = non_finite(path, mid, &p, range) {
                        return Err(e);
                    }
                    let gm = g(&p, q, j);
                    if (gm - ga).abs() >= (gb - gm).abs() {
                        (b, gb) = (mid, gm);
                    } else {
                        (a, ga) = (mid, gm);
                    }
                }
                let jump = (gb - ga).abs();
                if jump > tau && jump > 1e3 * (b - a) * slope {
                    let what = match q {
                        0 => "the path is discontinuous there (a pole or a branch switch, e.g. of atan(tan(w)))",
                        1 => "the path has a kink there (e.g. sqrt or a fractional power at 0)",
                        _ => "the curvature jumps there",
                    };
                    return Err(issue(
                        part_of(path, j),
                        format!(
                            "{}{} jumps by {jump:.4e} at w ≈ {:.9}: {what}; paths must be C² (f, f' and f'' continuous over {range})",
                            ORDER[q],
                            if dim > 1 { format!(" of {}", AXES[j]) } else { String::new() },
                            0.5 * (a + b)
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn part_of(path: &Path, j: usize) -> Part {
    match path {
        Path::Expression { .. } => Part::Coord(j),
        _ => Part::Path,
    }
}

// ---------------------------------------------------------------------------------
// Self-intersections.

/// A self-intersection of a closed path: f(ω₁) = f(ω₂), ω₁ < ω₂ in one period.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Crossing {
    /// (ω₁, ω₂) in [0, T), ω₁ < ω₂.
    pub omega: (f64, f64),
    /// f(ω₁) (m).
    pub position: [f64; 3],
    /// min(ω₂ − ω₁, T − (ω₂ − ω₁)): the ω-span that puts two robots at the crossing at once.
    pub span: f64,
}

/// Most crossings reported (a path that runs over itself would give one per sample).
pub const MAX_CROSSINGS: usize = 64;

/// Self-intersections of a closed path. The path is sampled (2048 points, or 8 per
/// waypoint), the samples are sorted into grid cells as wide as twice the longest
/// polyline segment, and only pairs in neighbouring cells that are far apart along the
/// curve (more than three cell widths of polyline between them) are candidates:
/// O(m log m + candidates). Each candidate is refined by Gauss–Newton on
/// |f(ω₁) − f(ω₂)|²; one within `tol` (m) and 1e-3 of a segment is a crossing.
/// Candidates near a crossing already found are skipped, so work stays bounded.
/// Distances are scaled, so they neither overflow nor underflow.
pub fn crossings(path: &Path, tol: f64) -> Vec<Crossing> {
    let Some(t) = path.period() else { return vec![] };
    if !(t.is_finite() && t > 0.0) {
        return vec![];
    }
    let m = match path {
        Path::Spline(s) => (8 * s.len()).max(2048),
        _ => 2048,
    };
    let pts: Vec<[f64; 3]> = (0..m).map(|k| path.eval(t * k as f64 / m as f64).f).collect();
    if pts.iter().any(|p| p.iter().any(|x| !x.is_finite())) {
        return vec![];
    }
    let mut cum = vec![0.0; m + 1];
    let mut seg_max = 0.0_f64;
    for k in 0..m {
        let s = dist(&pts[k], &pts[(k + 1) % m]);
        seg_max = seg_max.max(s);
        cum[k + 1] = cum[k] + s;
    }
    if !(seg_max > 0.0) {
        return vec![];
    }
    let total = cum[m];
    let reach = 2.0 * seg_max;
    let mut cand = crossing_candidates(&pts, &cum, total, reach);
    // lexicographic order (as an all-pairs scan would meet them)
    cand.sort_unstable();
    let tol = tol.min(1e-3 * seg_max);
    let step = t / m as f64;
    let mut out: Vec<Crossing> = Vec::new();
    let mut refined = 0usize;
    for (i, j) in cand {
        let (u0, v0) = (t * i as f64 / m as f64, t * j as f64 / m as f64);
        if out.len() >= MAX_CROSSINGS || refined >= 16 * MAX_CROSSINGS {
            break;
        }
        // a start this close to a known crossing converges to it
        if out.iter().any(|c| {
            (circ(c.omega.0, u0, t) < 4.0 * step && circ(c.omega.1, v0, t) < 4.0 * step)
                || (circ(c.omega.1, u0, t) < 4.0 * step && circ(c.omega.0, v0, t) < 4.0 * step)
        }) {
            continue;
        }
        refined += 1;
        let (u, v) = gauss_newton_crossing(path, u0, v0);
        let (p, q) = (path.eval(u), path.eval(v));
        let gap = dist(&p.f, &q.f);
        let (u, v) = (u.rem_euclid(t), v.rem_euclid(t));
        let (u, v) = if u <= v { (u, v) } else { (v, u) };
        let sep = (v - u).min(t - (v - u));
        if !(gap <= tol) || !(sep >= 1e-6 * t) {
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
    out.sort_by(|a, b| a.omega.0.total_cmp(&b.omega.0));
    out
}

/// Sample pairs (i < j) of the closed polyline `pts` (cumulative length `cum`, total
/// `total`) within `reach` of each other, in neighbouring grid cells `reach` wide, and
/// more than 3·reach apart along the curve (both ways round). Unordered.
fn crossing_candidates(pts: &[[f64; 3]], cum: &[f64], total: f64, reach: f64) -> Vec<(usize, usize)> {
    let lo = pts.iter().fold([f64::INFINITY; 3], |a, p| {
        [a[0].min(p[0]), a[1].min(p[1]), a[2].min(p[2])]
    });
    let cell = |p: &[f64; 3]| -> [i64; 3] {
        // `as` saturates, so no cell index can overflow
        [0, 1, 2].map(|j| ((p[j] - lo[j]) / reach).floor() as i64)
    };
    let mut order: Vec<([i64; 3], usize)> = pts.iter().enumerate().map(|(k, p)| (cell(p), k)).collect();
    order.sort_unstable();
    let mut cand: Vec<(usize, usize)> = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let c = cell(p);
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    let start = order.partition_point(|e| e.0 < key);
                    for &(k2, j) in &order[start..] {
                        if k2 != key {
                            break;
                        }
                        if j <= i || dist(p, &pts[j]) > reach {
                            continue;
                        }
                        let along = cum[j] - cum[i];
                        if along.min(total - along) <= 3.0 * reach {
                            continue;
                        }
                        cand.push((i, j));
                    }
                }
            }
        }
    }
    cand
}

/// Gauss–Newton on |f(u) − f(v)|² from (u0, v0), at most 30 iterations; stops early
/// when the tangents are parallel (relative to their size) or the system is not finite.
fn gauss_newton_crossing(path: &Path, u0: f64, v0: f64) -> (f64, f64) {
    let (mut u, mut v) = (u0, v0);
    for _ in 0..30 {
        let (p, q) = (path.eval(u), path.eval(v));
        let r = [p.f[0] - q.f[0], p.f[1] - q.f[1], p.f[2] - q.f[2]];
        // J = [f'(u), −f'(v)]; solve (JᵀJ) δ = −Jᵀ r
        let (a11, a12, a22) = (dot(&p.df, &p.df), -dot(&p.df, &q.df), dot(&q.df, &q.df));
        let (b1, b2) = (-dot(&p.df, &r), dot(&q.df, &r));
        let det = a11 * a22 - a12 * a12;
        // parallel tangents (relative to their size): no unique nearest pair
        if !(det.abs() > 1e-14 * (a11 * a22).max(f64::MIN_POSITIVE)) || !det.is_finite() {
            break;
        }
        u += (b1 * a22 - a12 * b2) / det;
        v += (a11 * b2 - a12 * b1) / det;
    }
    (u, v)
}

/// Distance of a and b on the circle of circumference t.
fn circ(a: f64, b: f64, t: f64) -> f64 {
    let d = (a - b).rem_euclid(t);
    d.min(t - d)
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lemniscate_derivatives_against_finite_difference_of_exact_values() {
        // Check the jets by central differences of f and f' (test-only cross-check).
        let p = Path::Lemniscate { scale: 0.8, a: 0.3 };
        let h = 1e-5;
        for k in 0..20 {
            let w = k as f64 * 0.37;
            let (a, b, c) = (p.eval(w - h), p.eval(w), p.eval(w + h));
            for j in 0..2 {
                assert!(((c.f[j] - a.f[j]) / (2.0 * h) - b.df[j]).abs() < 1e-8);
                assert!(((c.df[j] - a.df[j]) / (2.0 * h) - b.ddf[j]).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn circle_length_and_curvature() {
        let p = Path::Circle {
            radius: 0.8,
            center: [0.0, 0.0],
            period: 2.0 * PI,
        };
        assert!((p.arc_length(0.0, 2.0 * PI) - 2.0 * PI * 0.8).abs() < 1e-10);
        assert!((p.curvature(1.3) - 1.0 / 0.8).abs() < 1e-12);
    }

    #[test]
    fn spline_interpolates_and_is_c2_across_knots() {
        let pts = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        let s = PeriodicSpline::new(&pts, 2, 2.0 * PI).unwrap();
        for (i, q) in pts.iter().enumerate() {
            let p = s.eval(s.knots[i]);
            assert!((p.f[0] - q[0]).abs() < 1e-12 && (p.f[1] - q[1]).abs() < 1e-12);
        }
        for i in 0..4 {
            let t = s.knots[i];
            let (a, b) = (s.eval(t - 1e-9), s.eval(t + 1e-9));
            for j in 0..2 {
                assert!((a.df[j] - b.df[j]).abs() < 1e-6);
                assert!((a.ddf[j] - b.ddf[j]).abs() < 1e-6);
            }
        }
        // periodic
        let (a, b) = (s.eval(0.3), s.eval(0.3 + 2.0 * PI));
        assert!((a.f[0] - b.f[0]).abs() < 1e-12);
    }

    #[test]
    fn cyclic_solve_matches_a_dense_solve() {
        // independent: nalgebra's dense LU on the same cyclic matrix
        let h = [0.3, 1.7, 0.2, 0.9, 1.1, 0.5, 2.0];
        let m = h.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(m, m);
        for i in 0..m {
            let ip = (i + m - 1) % m;
            a[(i, ip)] += h[ip];
            a[(i, i)] += 2.0 * (h[ip] + h[i]);
            a[(i, (i + 1) % m)] += h[i];
        }
        let r: Vec<f64> = (0..m).map(|i| ((i * 7 + 3) % 5) as f64 - 2.0).collect();
        let dense = a.lu().solve(&nalgebra::DVector::from_vec(r.clone())).unwrap();
        let fast = CyclicTridiagonal::new(&h).solve(&r);
        for i in 0..m {
            assert!((dense[i] - fast[i]).abs() < 1e-12, "{i}: {} vs {}", dense[i], fast[i]);
        }
        let three = CyclicTridiagonal::new(&h[..3]).solve(&r[..3]);
        let mut a3 = nalgebra::DMatrix::<f64>::zeros(3, 3);
        for i in 0..3 {
            let ip = (i + 2) % 3;
            a3[(i, ip)] += h[ip];
            a3[(i, i)] += 2.0 * (h[ip] + h[i]);
            a3[(i, (i + 1) % 3)] += h[i];
        }
        let d3 = a3.lu().solve(&nalgebra::DVector::from_vec(r[..3].to_vec())).unwrap();
        assert!((0..3).all(|i| (d3[i] - three[i]).abs() < 1e-12));
    }

    #[test]
    fn many_waypoints_on_a_circle_give_the_circle() {
        let n = WAYPOINTS_MAX;
        let pts: Vec<[f64; 3]> = (0..n)
            .map(|k| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        let s = PeriodicSpline::new(&pts, 2, 2.0 * PI).unwrap();
        for k in 0..100 {
            let w = 0.0637 * k as f64;
            let p = s.eval(w);
            // chord-length knots on a regular polygon: ω is the polar angle
            assert!(
                (p.f[0] - w.cos()).abs() < 1e-9 && (p.f[1] - w.sin()).abs() < 1e-9,
                "{w}"
            );
            assert!((p.ddf[0] + w.cos()).abs() < 1e-4, "{w}: {}", p.ddf[0]);
        }
        let path = Path::Spline(s);
        assert!(check(&path, false).is_ok());
        assert!(crossings(&path, 1e-6).is_empty());
    }

    #[test]
    fn collinear_and_coincident_waypoints_are_refused() {
        let line = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [3.0, 3.0, 0.0], [2.0, 2.0, 0.0]];
        let e = PeriodicSpline::new(&line, 2, 2.0 * PI).unwrap_err();
        assert!(matches!(e, SplineError::Collinear { .. }) && e.to_string().contains("one line"));
        let tiny = [[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [1e-3, 1e-3, 0.0]];
        assert!(PeriodicSpline::new(&tiny, 2, 2.0 * PI).is_ok());
        let dup = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let e = PeriodicSpline::new(&dup, 2, 2.0 * PI).unwrap_err();
        assert_eq!(e, SplineError::Coincident { first: 2, second: 3 });
        assert!(e.to_string().contains("coincide"));
    }

    fn expr_path(x: &str, y: &str, period: Option<f64>) -> Path {
        let e = |s: &str| Expr::parse(s, &Default::default()).unwrap();
        Path::Expression {
            coords: vec![e(x), e(y)],
            period,
        }
    }

    #[test]
    fn c2_check_finds_jumps_and_kinks_where_they_are() {
        let t = Some(2.0 * PI);
        let e = check(&expr_path("atan(tan(w))", "sin(w)", t), true).unwrap_err();
        assert_eq!(e.part, Part::Coord(0));
        assert!(e.msg.starts_with("f of x jumps by 3.1416"), "{}", e.msg);
        let e = check(&expr_path("cos(w)", "sqrt(cos(w)^2)", t), true).unwrap_err();
        assert!(e.msg.starts_with("f' of y jumps by 2.0000"), "{}", e.msg);
        // kinks of |cos| are at π/2 and 3π/2
        let at: f64 = e
            .msg
            .split("w ≈ ")
            .nth(1)
            .unwrap()
            .split(':')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((at - PI / 2.0).abs() < 1e-6 || (at - 1.5 * PI).abs() < 1e-6, "{at}");
        // f'' jumps: s|s| (s = sin(w − 0.1)) is C¹ but not C² where s = 0
        let e = check(&expr_path("cos(w)", "sin(w-0.1)*sqrt(sin(w-0.1)^2)", t), true).unwrap_err();
        assert!(e.msg.starts_with("f'' of y jumps"), "{}", e.msg);
        // smooth paths with sharp but resolved features pass
        for (x, y) in [
            ("cos(w)", "sin(w)"),
            ("cos(w)/(1+100*sin(w)^2)", "sin(w)*cos(w)/(1+100*sin(w)^2)"),
            ("(2+cos(7*w))*cos(w)", "(2+cos(7*w))*sin(w)"),
            ("sin(w)^3", "cos(w) - cos(w)^4"),
            ("1e4*cos(w)/2", "1e-3*sin(w)"),
        ] {
            assert!(
                check(&expr_path(x, y, t), true).is_ok(),
                "{x}, {y}: {:?}",
                check(&expr_path(x, y, t), true)
            );
        }
    }

    #[test]
    fn degenerate_and_unbounded_paths_are_named() {
        let t = Some(2.0 * PI);
        let e = check(&expr_path("1", "1", t), true).unwrap_err();
        assert!(e.msg.contains("f' ≡ 0"), "{}", e.msg);
        let e = check(&expr_path("cos(w)", "2*cos(w)", t), true).unwrap_err();
        assert!(e.msg.contains("one line"), "{}", e.msg);
        let e = check(&expr_path("1e308*cos(w)", "sin(w)", t), true).unwrap_err();
        assert_eq!(e.part, Part::Coord(0));
        let e = check(&expr_path("cos(w)", "sin(w)", Some(2.0)), true).unwrap_err();
        assert_eq!(e.part, Part::Period);
        let e = check(&expr_path("(cos(w))^0.5", "sin(w)", t), true).unwrap_err();
        assert!(e.msg.contains("fractional power (0.5) of a negative base"), "{}", e.msg);
        // a circle of period 1e-3: |f'| = 2π·0.8/1e-3 ≈ 5e3 but |f''| ≈ 3e7 — inside the bounds
        let c = Path::Circle {
            radius: 0.8,
            center: [0.0, 0.0],
            period: 1e-3,
        };
        assert!(check(&c, false).is_ok());
        let c = Path::Circle {
            radius: 1e4,
            center: [0.0, 0.0],
            period: 1.0,
        };
        assert_eq!(check(&c, false).unwrap_err().part, Part::Period);
    }

    #[test]
    fn crossings_of_the_paper_paths() {
        let p = Path::Lemniscate { scale: 0.8, a: 0.3 };
        let c = crossings(&p, 1e-6);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].omega.0 - PI / 2.0).abs() < 1e-9 && (c[0].omega.1 - 1.5 * PI).abs() < 1e-9);
        assert!((c[0].span - PI).abs() < 1e-9);
        assert!(norm(&c[0].position) < 1e-12);
        // Lissajous 3D crosses itself at ω = π and 3π, at (0, 0, −a_z)
        let p = Path::Lissajous3d {
            ax: 16.0,
            ay: 6.0,
            az: 2.0,
        };
        let c = crossings(&p, 1e-6);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].omega.0 - PI).abs() < 1e-9 && (c[0].omega.1 - 3.0 * PI).abs() < 1e-9);
        assert!((c[0].span - 2.0 * PI).abs() < 1e-9);
        let q = c[0].position;
        assert!(
            q[0].abs() < 1e-9 && q[1].abs() < 1e-9 && (q[2] + 2.0).abs() < 1e-9,
            "{q:?}"
        );
    }

    #[test]
    fn circles_of_any_allowed_size_do_not_cross_themselves() {
        for r in [1e-4, LENGTH_MIN, 0.01, 0.8, 15.0, 198.9, LENGTH_MAX] {
            for t in [1e-3, 2.0 * PI, 1250.0, PERIOD_MAX] {
                for tol in [1e-6, 1e-6 * (1.0 + 2.0 * PI * r / t)] {
                    let c = Path::Circle {
                        radius: r,
                        center: [-3.0, 7.0],
                        period: t,
                    };
                    assert!(crossings(&c, tol).is_empty(), "radius {r}, period {t}");
                }
            }
        }
    }

    #[test]
    fn crossing_search_of_a_path_that_runs_over_itself_stays_bounded() {
        // period 4π for a 2π-periodic circle: every point is a "crossing"
        let p = expr_path("cos(w)", "sin(w)", Some(4.0 * PI));
        let c = crossings(&p, 1e-6);
        assert!(!c.is_empty() && c.len() <= MAX_CROSSINGS);
        assert!(c.iter().all(|c| (c.span - 2.0 * PI).abs() < 1e-6));
    }
}
