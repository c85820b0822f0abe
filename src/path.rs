//! Desired paths f: ℝ → ℝⁿ (n = 2 or 3) with exact f' and f'' (SPEC §1).
//!
//! Built-ins from the paper, in metres:
//! - circle: f(ω) = c + ρ (cos θ, sin θ), θ = 2πω/T (T = 2π by default);
//! - lemniscate: f(ω) = a (cos ω, sin ω cos ω) / (1 + b sin²ω);
//! - Lissajous 3D: f(ω) = (aₓ cos(ω/2), a_y cos(ω + π/2), a_z cos ω), period 4π;
//!
//! and user paths: expressions in `w` (derivatives by forward AD, see [`crate::expr`])
//! and closed waterways through waypoints (periodic C² cubic spline, knots at
//! cumulative chord length scaled to the period).

use crate::expr::{Expr, Jet};
use std::f64::consts::PI;

/// f, f', f'' at one ω. Unused trailing components (2D) are zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathPoint {
    pub f: [f64; 3],
    pub df: [f64; 3],
    pub ddf: [f64; 3],
}

/// A desired path, ready to evaluate.
#[derive(Clone, Debug)]
pub enum Path {
    Circle { radius: f64, center: [f64; 2], period: f64 },
    Lemniscate { scale: f64, a: f64 },
    Lissajous3d { ax: f64, ay: f64, az: f64 },
    Expression { coords: Vec<Expr>, period: Option<f64> },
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
    pub fn max_arc_length_of_span(&self, span: f64) -> f64 {
        let t = self.period().unwrap_or(2.0 * PI);
        (0..64)
            .map(|k| self.arc_length(t * k as f64 / 64.0, t * k as f64 / 64.0 + span))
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

impl PeriodicSpline {
    /// `points` are the waypoints (2 or 3 coordinates each, at least 3 points, consecutive
    /// points distinct); ω runs over [0, period) once around.
    pub fn new(points: &[[f64; 3]], dim: usize, period: f64) -> Result<Self, String> {
        let m = points.len();
        if m < 3 {
            return Err(format!("a closed waypoint path needs at least 3 points, got {m}"));
        }
        let mut chord = Vec::with_capacity(m);
        for i in 0..m {
            let a = points[i];
            let b = points[(i + 1) % m];
            let d = norm(&[b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
            if d <= 1e-12 {
                return Err(format!(
                    "waypoints {} and {} coincide; consecutive waypoints must differ",
                    i + 1,
                    (i + 1) % m + 1
                ));
            }
            chord.push(d);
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
        let mut a = nalgebra::DMatrix::<f64>::zeros(m, m);
        for i in 0..m {
            let ip = (i + m - 1) % m;
            a[(i, ip)] += h[ip];
            a[(i, i)] += 2.0 * (h[ip] + h[i]);
            a[(i, (i + 1) % m)] += h[i];
        }
        let lu = a.lu();
        let mut m2 = vec![[0.0; 3]; m];
        for j in 0..dim {
            let rhs = nalgebra::DVector::from_fn(m, |i, _| {
                let ip = (i + m - 1) % m;
                let dn = (points[(i + 1) % m][j] - points[i][j]) / h[i];
                let dp = (points[i][j] - points[ip][j]) / h[ip];
                6.0 * (dn - dp)
            });
            let sol = lu.solve(&rhs).ok_or("the spline system is singular")?;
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
}
