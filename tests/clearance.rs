//! Hull clearance against independent computations written here: a brute-force
//! box–box distance (vertex–box and edge–edge, exact for separated convex polytopes),
//! a 15-axis separating-axis penetration depth (exact for boxes), and a plain 2D
//! rectangle distance for the planar prisms of pool worlds. Random poses of every
//! attitude, near-touching placements and extreme scales.

#[path = "common/rect.rs"]
mod rect;

use platoon::safety::{hull_clearance, HullPose, HullShape, Rotation};
use platoon::vessel::Hull;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, k: f64) -> V {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// A box: centre, orthonormal axes (columns of the rotation), half-extents.
struct BoxG {
    c: V,
    ax: [V; 3],
    h: V,
}

impl BoxG {
    fn from_pose(p: &HullPose, h: V) -> Self {
        let q = p.q;
        let col = |v: V| {
            let r = q * parry3d_f64::math::Vector::new(v[0], v[1], v[2]);
            [r.x, r.y, r.z]
        };
        BoxG {
            c: p.p,
            ax: [col([1.0, 0.0, 0.0]), col([0.0, 1.0, 0.0]), col([0.0, 0.0, 1.0])],
            h,
        }
    }
    fn vertices(&self) -> Vec<V> {
        let mut v = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let mut p = self.c;
                    for (k, s) in [sx, sy, sz].into_iter().enumerate() {
                        p = add(p, scale(self.ax[k], s * self.h[k]));
                    }
                    v.push(p);
                }
            }
        }
        v
    }
    fn edges(&self) -> Vec<(V, V)> {
        let v = self.vertices();
        let mut e = Vec::new();
        for i in 0..8 {
            for b in 0..3 {
                let j = i ^ (1 << b);
                if i < j {
                    e.push((v[i], v[j]));
                }
            }
        }
        e
    }
    /// Distance from a point to the solid box (0 inside), by clamping in the box frame.
    fn point_distance(&self, p: V) -> f64 {
        let d = sub(p, self.c);
        let mut s = 0.0;
        for k in 0..3 {
            let x = dot(d, self.ax[k]);
            let e = (x.abs() - self.h[k]).max(0.0);
            s += e * e;
        }
        s.sqrt()
    }
    fn project(&self, n: V) -> (f64, f64) {
        let c = dot(self.c, n);
        let r: f64 = (0..3).map(|k| self.h[k] * dot(self.ax[k], n).abs()).sum();
        (c - r, c + r)
    }
}

fn segment_distance(p1: V, q1: V, p2: V, q2: V) -> f64 {
    // closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9)
    let (d1, d2, r) = (sub(q1, p1), sub(q2, p2), sub(p1, p2));
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let c = dot(d1, r);
    let b = dot(d1, d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-300 {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    norm(sub(add(p1, scale(d1, s)), add(p2, scale(d2, t))))
}

/// Signed clearance by brute force: distance when apart, −(SAT penetration) when not.
fn brute_force(a: &BoxG, b: &BoxG) -> f64 {
    let mut axes: Vec<V> = a.ax.iter().chain(b.ax.iter()).copied().collect();
    for i in 0..3 {
        for j in 0..3 {
            let c = cross(a.ax[i], b.ax[j]);
            let n = norm(c);
            if n > 1e-9 {
                axes.push(scale(c, 1.0 / n));
            }
        }
    }
    let mut depth = f64::INFINITY;
    for n in &axes {
        let (a0, a1) = a.project(*n);
        let (b0, b1) = b.project(*n);
        // the shorter of the two translations along n that separate the intervals
        depth = depth.min((a1 - b0).min(b1 - a0));
    }
    if depth > 0.0 {
        return -depth;
    }
    let mut d = f64::INFINITY;
    for v in a.vertices() {
        d = d.min(b.point_distance(v));
    }
    for v in b.vertices() {
        d = d.min(a.point_distance(v));
    }
    for (p1, q1) in a.edges() {
        for (p2, q2) in b.edges() {
            d = d.min(segment_distance(p1, q1, p2, q2));
        }
    }
    d
}

fn random_rotation(rng: &mut ChaCha8Rng) -> Rotation {
    // uniform quaternion (Shoemake)
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    Rotation::from_xyzw(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    )
    .normalize()
}

fn boxed(l: f64, w: f64, h: f64) -> (HullShape, V) {
    let s = HullShape::new(&Hull::Box {
        length: l,
        width: w,
        height: h,
    })
    .unwrap();
    (s, [0.5 * l, 0.5 * w, 0.5 * h])
}

#[test]
fn random_3d_poses_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst = 0.0f64;
    let mut overlapping = 0;
    for case in 0..10_000 {
        // extreme scales: millimetre to hectometre hulls, same shape ratio as the pool boats
        let k = [1e-3, 1.0, 3.0, 100.0][case % 4];
        let (shape, h) = boxed(0.30 * k, 0.12 * k, 0.06 * k);
        let a = HullPose {
            p: [rng.random_range(-5.0..5.0) * k, rng.random_range(-5.0..5.0) * k, 0.0],
            q: random_rotation(&mut rng),
        };
        let off = [
            rng.random_range(-0.4..0.4) * k,
            rng.random_range(-0.4..0.4) * k,
            rng.random_range(-0.2..0.2) * k,
        ];
        let b = HullPose {
            p: add(a.p, off),
            q: random_rotation(&mut rng),
        };
        let got = hull_clearance(&shape, &a, &b).unwrap();
        let want = brute_force(&BoxG::from_pose(&a, h), &BoxG::from_pose(&b, h));
        overlapping += usize::from(want < 0.0);
        let err = (got - want).abs() / k;
        worst = worst.max(err);
        assert!(
            err < 1e-9,
            "case {case}: {got} vs brute force {want} (scale {k}): {a:?} {b:?}"
        );
    }
    println!("10,000 random 3D pose pairs: max error {worst:.2e} × scale, {overlapping} overlapping");
    assert!(overlapping > 500, "the sample must exercise penetration too");
}

#[test]
fn random_planar_poses_match_brute_force_and_are_symmetric() {
    // the parry trap: planar yaw-only pairs within ±0.4 m, where query::distance on two
    // Cuboids is off by up to 0.145 m in about 5 % of cases
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (shape, h) = boxed(0.30, 0.12, 0.06);
    for case in 0..10_000 {
        let a = HullPose::planar(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-4.0..4.0),
        );
        let b = HullPose::planar(
            a.p[0] + rng.random_range(-0.4..0.4),
            a.p[1] + rng.random_range(-0.4..0.4),
            rng.random_range(-4.0..4.0),
        );
        let got = hull_clearance(&shape, &a, &b).unwrap();
        let back = hull_clearance(&shape, &b, &a).unwrap();
        let want = brute_force(&BoxG::from_pose(&a, h), &BoxG::from_pose(&b, h));
        assert!((got - want).abs() < 1e-9, "case {case}: {got} vs {want}");
        assert!((got - back).abs() < 1e-9, "case {case}: not symmetric, {got} vs {back}");
    }
}

#[test]
fn planar_prisms_give_the_in_plane_distance_and_penetration() {
    // pool worlds measure coplanar hulls as tall prisms of their outline: the distance is
    // the rectangles' distance, and the penetration is the in-plane one, not the height
    let hull = Hull::Box {
        length: 0.30,
        width: 0.12,
        height: 0.06,
    };
    let outline = [[0.15, -0.06], [0.15, 0.06], [-0.15, 0.06], [-0.15, -0.06]];
    let prism = HullShape::prism(&outline, &hull).unwrap();
    let tall = [0.15, 0.06, 1e3];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut deep = 0;
    for case in 0..10_000 {
        let (xa, ya, psia): (f64, f64, f64) = (
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-4.0..4.0),
        );
        let (xb, yb, psib) = (
            xa + rng.random_range(-0.4..0.4),
            ya + rng.random_range(-0.4..0.4),
            rng.random_range(-4.0..4.0),
        );
        let (a, b) = (HullPose::planar(xa, ya, psia), HullPose::planar(xb, yb, psib));
        let got = hull_clearance(&prism, &a, &b).unwrap();
        let want = rect::distance(
            &rect::corners(xa, ya, psia, 0.30, 0.12),
            &rect::corners(xb, yb, psib, 0.30, 0.12),
        );
        if want > 0.0 {
            assert!((got - want).abs() < 1e-9, "case {case}: {got} vs {want}");
        } else {
            // in-plane SAT depth of the rectangles: a box test with a height no overlap reaches
            let depth = brute_force(&BoxG::from_pose(&a, tall), &BoxG::from_pose(&b, tall));
            assert!(
                got <= 0.0 && (got - depth).abs() < 1e-9,
                "case {case}: {got} vs {depth}"
            );
            deep += usize::from(depth < -0.06);
        }
    }
    assert!(deep > 100, "some overlaps must be deeper than the hull height: {deep}");
}

#[test]
fn near_touching_placements() {
    // slide b toward a along a random direction to a target clearance from 1 µm to 1 cm
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (shape, h) = boxed(0.30, 0.12, 0.06);
    for case in 0..2_000 {
        let a = HullPose {
            p: [0.0; 3],
            q: random_rotation(&mut rng),
        };
        let q = random_rotation(&mut rng);
        let dir = {
            let v = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ];
            scale(v, 1.0 / norm(v))
        };
        let target = 10f64.powf(rng.random_range(-6.0..-2.0));
        let at = |s: f64| HullPose { p: scale(dir, s), q };
        let d = |s: f64| brute_force(&BoxG::from_pose(&a, h), &BoxG::from_pose(&at(s), h));
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..80 {
            let m = 0.5 * (lo + hi);
            if d(m) > target {
                hi = m;
            } else {
                lo = m;
            }
        }
        let b = at(hi);
        let want = d(hi);
        let got = hull_clearance(&shape, &a, &b).unwrap();
        assert!(
            (got - want).abs() < 1e-9,
            "case {case}: {got} vs {want} (target {target})"
        );
    }
}

#[test]
fn the_same_pose_pair_at_every_scale() {
    // parry's GJK has absolute tolerances: at millimetre scale it once reported 0.093 for
    // a scaled distance of 0.056; queries now run at unit scale
    let q1 = Rotation::from_xyzw(
        0.017541511030593943,
        -0.37290106062115014,
        -0.45238470938074965,
        0.8099291136246922,
    );
    let q2 = Rotation::from_xyzw(
        -0.00406793921142019,
        0.46680555098383986,
        -0.46341732736523683,
        -0.7532067512568557,
    );
    for k in [1e-3, 1e-2, 1e-1, 1.0, 1e3] {
        let (shape, h) = boxed(0.30 * k, 0.12 * k, 0.06 * k);
        let f = k / 1e-3;
        let a = HullPose {
            p: [-0.0026733515423355892 * f, 0.003458131614958795 * f, 0.0],
            q: q1,
        };
        let b = HullPose {
            p: [
                -0.0024625668889337723 * f,
                0.0035520806648236566 * f,
                0.0001590358042335117 * f,
            ],
            q: q2,
        };
        let got = hull_clearance(&shape, &a, &b).unwrap();
        let want = brute_force(&BoxG::from_pose(&a, h), &BoxG::from_pose(&b, h));
        assert!((got - want).abs() < 1e-12 * f.max(1.0), "scale {k}: {got} vs {want}");
    }
}

#[test]
fn penetration_is_the_smallest_separating_translation() {
    // an upper bound that needs no theorem about candidate axes: the support-function gap
    // min over many directions n of (max_A n·x − min_B n·y) is ≥ the depth and tends to it
    let dirs: Vec<V> = (0..20_000)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 20_000.0;
            let phi = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
            let r = (1.0 - z * z).sqrt();
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (shape, h) = boxed(0.30, 0.12, 0.06);
    let mut checked = 0;
    while checked < 100 {
        let a = HullPose {
            p: [0.0; 3],
            q: random_rotation(&mut rng),
        };
        let b = HullPose {
            p: [
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.05..0.05),
            ],
            q: random_rotation(&mut rng),
        };
        let got = hull_clearance(&shape, &a, &b).unwrap();
        if got >= 0.0 {
            continue;
        }
        checked += 1;
        let (ga, gb) = (BoxG::from_pose(&a, h), BoxG::from_pose(&b, h));
        let gap = |n: V| {
            let n = scale(n, 1.0 / norm(n));
            let (a0, a1) = ga.project(n);
            let (b0, b1) = gb.project(n);
            (a1 - b0).min(b1 - a0)
        };
        // the gap is piecewise linear on the sphere with several local minima: a
        // derivative-free local search from each of the 30 best sampled directions
        let mut starts: Vec<(V, f64)> = dirs.iter().map(|n| (*n, gap(*n))).collect();
        starts.sort_by(|x, y| x.1.total_cmp(&y.1));
        let mut sampled = f64::INFINITY;
        for &(n0, g0) in starts.iter().take(30) {
            let (mut best, mut value) = (n0, g0);
            let mut step = 0.05;
            while step > 1e-10 {
                let mut improved = false;
                for _ in 0..40 {
                    let t = [
                        best[0] + step * rng.random_range(-1.0..1.0),
                        best[1] + step * rng.random_range(-1.0..1.0),
                        best[2] + step * rng.random_range(-1.0..1.0),
                    ];
                    let g = gap(t);
                    if g < value {
                        (best, value, improved) = (scale(t, 1.0 / norm(t)), g, true);
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            sampled = sampled.min(value);
        }
        assert!(
            sampled >= -got - 1e-12,
            "depth {} above the searched bound {sampled}",
            -got
        );
        assert!(
            sampled + got < 1e-7,
            "depth {} below the searched bound {sampled}",
            -got
        );
    }
}

#[test]
fn the_monitor_minimum_is_the_exact_minimum_under_slow_turns() {
    // A hull turning 2e-8 rad per instant toward its neighbour: the monitor skips exact
    // queries on a bound of how far each hull moved, which must count such turns (the
    // chord 2R sin(θ/2) from the relative quaternion; 2 acos(|q·q'|) is noise there).
    use platoon::safety::SafetyMonitor;
    let (shape, _) = boxed(0.30, 0.12, 0.06);
    let a = HullPose::planar(0.0, 0.0, 0.0);
    let at = |k: usize, sign: f64| HullPose::planar(0.36, 0.05, sign * 2e-8 * k as f64);
    let steps = 200_000;
    // turn the way that closes the gap
    let sign =
        if hull_clearance(&shape, &a, &at(steps, 1.0)).unwrap() < hull_clearance(&shape, &a, &at(0, 1.0)).unwrap() {
            1.0
        } else {
            -1.0
        };
    let mut m = SafetyMonitor::new(shape.clone(), None, 0.4, 0.0, 0.02, 0.5);
    let mut exact = f64::INFINITY;
    for k in 0..=steps {
        let b = at(k, sign);
        exact = exact.min(hull_clearance(&shape, &a, &b).unwrap());
        m.tick(k as f64, &[a, b], &[[0.0; 3]; 2], &[0.0, 1.0]);
    }
    let r = m.finish();
    let reported = r.min_hull_clearance_m.unwrap();
    assert!(
        exact < hull_clearance(&shape, &a, &at(0, sign)).unwrap() - 1e-5,
        "the turn must close the gap"
    );
    assert!((reported - exact).abs() < 1e-12, "monitor {reported} vs exact {exact}");
}
