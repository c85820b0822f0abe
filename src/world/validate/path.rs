//! The path section of a world: each parameter within the ranges of [`crate::path`],
//! then the sampled checks of [`crate::path::check`].
//!
//! Not covered: the path's equations and the checks themselves (`crate::path`).

use super::Validator;
use crate::error::Result;
use crate::path::expr::Expr;
use crate::path::{self as p, Path, PeriodicSpline};
use crate::world::PathSpec;
use std::collections::BTreeMap;

const TAU: f64 = 2.0 * std::f64::consts::PI;
/// Why a path's sizes are bounded.
const SIZE_WHY: &str = "smaller loses f32 resolution, larger overflows squares";

/// At most the first 60 characters of an expression, quoted.
fn quote(src: &str) -> String {
    let shown: String = src.chars().take(60).collect();
    let more = if src.chars().count() > 60 { "…" } else { "" };
    format!("\"{shown}{more}\"")
}

impl Validator<'_> {
    /// The path, every parameter within its documented range (bounds and reasons in
    /// [`crate::path`]: sizes in [LENGTH_MIN, LENGTH_MAX] m, periods in [PERIOD_MIN,
    /// PERIOD_MAX] and not so short that |f'| > DF_MAX or |f''| > DDF_MAX), then the
    /// sampled checks of [`crate::path::check`] (finite, closed, bounded, C² for
    /// expressions, not a point or a line). Work is O(samples), at most ~10⁵ evaluations.
    pub(super) fn path(&self, spec: &PathSpec) -> Result<Path> {
        let (path, variant, c2) = match spec {
            PathSpec::Circle { radius, center, period } => (self.circle(*radius, *center, *period)?, "Circle", false),
            PathSpec::Lemniscate { scale, a } => (self.lemniscate(*scale, *a)?, "Lemniscate", false),
            PathSpec::Lissajous3d { ax, ay, az } => (
                Path::Lissajous3d {
                    ax: self.path_length("path.Lissajous3d.ax", *ax, SIZE_WHY)?,
                    ay: self.path_length("path.Lissajous3d.ay", *ay, SIZE_WHY)?,
                    az: self.path_length("path.Lissajous3d.az", *az, SIZE_WHY)?,
                },
                "Lissajous3d",
                false,
            ),
            PathSpec::Expression {
                x,
                y,
                z,
                period,
                params,
            } => (
                self.expression([Some(x), Some(y), z.as_ref()], *period, params)?,
                "Expression",
                true,
            ),
            PathSpec::Waypoints { points, period } => (self.waypoints(points, *period)?, "Waypoints", false),
        };
        self.path_checks(&path, spec, variant, c2)?;
        Ok(path)
    }

    /// A path length (m) in [LENGTH_MIN, LENGTH_MAX].
    fn path_length(&self, field: &str, x: f64, why: &str) -> Result<f64> {
        self.path_range(field, x, p::LENGTH_MIN, p::LENGTH_MAX, "m", why)
    }

    /// A path coordinate (m), |x| ≤ LENGTH_MAX.
    fn path_coord(&self, field: &str, x: f64) -> Result<f64> {
        self.path_range(
            field,
            x,
            -p::LENGTH_MAX,
            p::LENGTH_MAX,
            "m",
            "keeps squares finite and f32 positions at mm resolution",
        )
    }

    /// A period in [max(min, PERIOD_MIN), PERIOD_MAX]; 2π when not given.
    fn path_period(&self, field: &str, t: Option<f64>, min: f64) -> Result<f64> {
        match t {
            Some(t) => self.path_range(
                field,
                t,
                min.max(p::PERIOD_MIN),
                p::PERIOD_MAX,
                "(in w)",
                "a shorter period makes |f'| or |f''| exceed their bounds; a longer one outgrows f64 resolution of w",
            ),
            None => Ok(TAU),
        }
    }

    fn circle(&self, radius: f64, center: (f64, f64), period: Option<f64>) -> Result<Path> {
        let radius = self.path_length("path.Circle.radius", radius, SIZE_WHY)?;
        let center = [
            self.path_coord("path.Circle.center.0", center.0)?,
            self.path_coord("path.Circle.center.1", center.1)?,
        ];
        // |f'| = 2πρ/T ≤ DF_MAX and |f''| = ρ(2π/T)² ≤ DDF_MAX
        let tmin = (TAU * radius / p::DF_MAX).max(TAU * (radius / p::DDF_MAX).sqrt());
        let period = self.path_period("path.Circle.period", period, tmin)?;
        Ok(Path::Circle { radius, center, period })
    }

    fn lemniscate(&self, scale: f64, a: f64) -> Result<Path> {
        let (alo, ahi) = p::LEMNISCATE_A;
        if a <= -1.0 {
            return Err(self.err(
                "path.Lemniscate.a",
                format!("{a} must be > −1 (the denominator 1 + a sin²ω vanishes); the allowed range is [{alo}, {ahi}]"),
            ));
        }
        let a = self.path_range(
            "path.Lemniscate.a",
            a,
            alo,
            ahi,
            "",
            "1 + a sin²w must stay ≥ 0.01, and the narrowest lobe (width ~1/√a) must be resolved",
        )?;
        let scale = self.path_length("path.Lemniscate.scale", scale, SIZE_WHY)?;
        Ok(Path::Lemniscate { scale, a })
    }

    /// Expressions for x, y and optionally z, with their named parameters.
    fn expression(
        &self,
        sources: [Option<&String>; 3],
        period: Option<f64>,
        params: &BTreeMap<String, f64>,
    ) -> Result<Path> {
        for (k, v) in params {
            self.finite(&format!("path.Expression.params.{k}"), *v)?;
            if matches!(k.as_str(), "w" | "pi" | "e") {
                return Err(self.err(
                    format!("path.Expression.params.{k}"),
                    "this name is reserved (w, pi, e)",
                ));
            }
        }
        let mut coords = Vec::new();
        for (name, src) in ["x", "y", "z"].into_iter().zip(sources) {
            if let Some(src) = src {
                let e = Expr::parse(src, params)
                    .map_err(|e| self.err(format!("path.Expression.{name}"), format!("{}: {e}", quote(src))))?;
                coords.push(e);
            }
        }
        let period = match period {
            Some(t) => Some(self.path_period("path.Expression.period", Some(t), 0.0)?),
            None => None,
        };
        Ok(Path::Expression { coords, period })
    }

    fn waypoints(&self, points: &[Vec<f64>], period: Option<f64>) -> Result<Path> {
        let field = "path.Waypoints.points";
        let n = points.len();
        if n < 3 {
            return Err(self.err(
                field,
                format!("a closed waypoint path needs at least 3 points, got {n}"),
            ));
        }
        if n > p::WAYPOINTS_MAX {
            return Err(self.err(
                field,
                format!(
                    "a closed waypoint path takes at most {} points (the checks sample 8 per segment), got {n}",
                    p::WAYPOINTS_MAX
                ),
            ));
        }
        let dim = points[0].len();
        if dim != 2 && dim != 3 {
            return Err(self.err(field, "each waypoint needs 2 or 3 coordinates"));
        }
        let mut pts = Vec::with_capacity(points.len());
        for (k, q) in points.iter().enumerate() {
            let f = format!("{field}[{k}]");
            let v = self.vector(&f, q, dim)?;
            for j in 0..dim {
                self.path_coord(&format!("{f}[{j}]"), v[j])?;
            }
            pts.push(v);
        }
        let period = self.path_period("path.Waypoints.period", period, 0.0)?;
        let s = PeriodicSpline::new(&pts, dim, period).map_err(|e| self.err(field, e.to_string()))?;
        Ok(Path::Spline(s))
    }

    /// The sampled checks of [`crate::path::check`], errors named by the part of the
    /// description they are about.
    fn path_checks(&self, path: &Path, spec: &PathSpec, variant: &str, c2: bool) -> Result<()> {
        p::check(path, c2).map_err(|e| {
            let field = match e.part {
                p::Part::Path => format!("path.{variant}"),
                p::Part::Period => format!("path.{variant}.period"),
                p::Part::Coord(j) => format!("path.Expression.{}", ["x", "y", "z"][j]),
            };
            let msg = match (e.part, spec) {
                (p::Part::Coord(j), PathSpec::Expression { x, y, z, .. }) => {
                    let src = [Some(x), Some(y), z.as_ref()][j].map_or("", |s| s.as_str());
                    format!("{}: {}", quote(src), e.msg)
                }
                _ => e.msg,
            };
            self.err(field, msg)
        })?;
        Ok(())
    }

    /// `x` in [lo, hi] (finite), else an error naming the field, the range and why.
    fn path_range(&self, field: &str, x: f64, lo: f64, hi: f64, unit: &str, why: &str) -> Result<f64> {
        self.finite(field, x)?;
        if x >= lo && x <= hi {
            return Ok(x);
        }
        // plain digits for ordinary magnitudes, exponent form for extreme ones
        let num = |v: f64| {
            if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
                format!("{v}")
            } else {
                format!("{v:e}")
            }
        };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let what = if lo > 0.0 && x <= 0.0 {
            format!("{} must be > 0; the allowed range is", num(x))
        } else {
            format!("{} is outside the allowed range", num(x))
        };
        Err(self.err(field, format!("{what} [{}, {}]{unit} ({why})", num(lo), num(hi))))
    }
}
