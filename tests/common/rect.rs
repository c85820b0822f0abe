//! Exact distance between two rectangles in the plane, written for the tests that check
//! the clearance routine: corner–edge distances when a separating axis exists, 0 when
//! the rectangles touch or overlap.
#![allow(dead_code)]

/// Corners of a `length` × `width` rectangle centred at (x, y) with yaw ψ, in order
/// around it.
pub fn corners(x: f64, y: f64, psi: f64, length: f64, width: f64) -> [[f64; 2]; 4] {
    let (s, c) = psi.sin_cos();
    let (a, b) = (0.5 * length, 0.5 * width);
    [(a, b), (-a, b), (-a, -b), (a, -b)].map(|(u, v)| [x + c * u - s * v, y + s * u + c * v])
}

/// Whether an edge normal of either rectangle separates their projections.
pub fn separated(p: &[[f64; 2]; 4], q: &[[f64; 2]; 4]) -> bool {
    for (a, b) in [(p, q), (q, p)] {
        for i in 0..4 {
            let (u, v) = (a[i], a[(i + 1) % 4]);
            let n = [v[1] - u[1], u[0] - v[0]];
            let proj = |r: &[[f64; 2]; 4]| {
                r.iter()
                    .map(|w| n[0] * w[0] + n[1] * w[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |m, x| (m.0.min(x), m.1.max(x)))
            };
            let ((amin, amax), (bmin, bmax)) = (proj(a), proj(b));
            if amax < bmin || bmax < amin {
                return true;
            }
        }
    }
    false
}

/// Exact distance of two rectangles, 0 when they touch or overlap.
pub fn distance(p: &[[f64; 2]; 4], q: &[[f64; 2]; 4]) -> f64 {
    if !separated(p, q) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for (a, b) in [(p, q), (q, p)] {
        for w in a {
            for i in 0..4 {
                let (u, v) = (b[i], b[(i + 1) % 4]);
                let e = [v[0] - u[0], v[1] - u[1]];
                let t = (((w[0] - u[0]) * e[0] + (w[1] - u[1]) * e[1]) / (e[0] * e[0] + e[1] * e[1])).clamp(0.0, 1.0);
                d = d.min((w[0] - u[0] - t * e[0]).hypot(w[1] - u[1] - t * e[1]));
            }
        }
    }
    d
}
