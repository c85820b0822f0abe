//! The tank vehicles' thrust allocation under saturation (docs/model.md, "Underwater
//! vehicles"): against a brute-force computation of the same priority rule on random
//! wrenches, with the configuration matrix and its pseudo-inverse built here from the
//! vehicle file; and a vehicle driven far beyond its limits, held level while its surge
//! saturates.

use platoon::engine::TankPhysics;
use platoon::vessel::{rov_track, Vehicle};
use rand::{Rng, SeedableRng};
use std::path::Path;

fn bluerov() -> Vehicle {
    Vehicle::load(Path::new("vessels/bluerov2-heavy.ron")).unwrap()
}

/// Columns of T (τ = T f) from the file: FRD → FLU (y and z flip), unit direction d,
/// moment p × d.
fn config(v: &Vehicle) -> Vec<[f64; 6]> {
    v.file
        .thrusters
        .iter()
        .map(|t| {
            let p = [t.position[0], -t.position[1], -t.position[2]];
            let d = [t.direction[0], -t.direction[1], -t.direction[2]];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = [d[0] / n, d[1] / n, d[2] / n];
            [
                d[0],
                d[1],
                d[2],
                p[1] * d[2] - p[2] * d[1],
                p[2] * d[0] - p[0] * d[2],
                p[0] * d[1] - p[1] * d[0],
            ]
        })
        .collect()
}

/// x with (T Tᵀ) x = b, by Gaussian elimination with partial pivoting (6 × 6).
fn solve_gram(t: &[[f64; 6]], b: [f64; 6]) -> [f64; 6] {
    let mut a = [[0.0; 7]; 6];
    for i in 0..6 {
        for j in 0..6 {
            a[i][j] = t.iter().map(|c| c[i] * c[j]).sum();
        }
        a[i][6] = b[i];
    }
    for c in 0..6 {
        let p = (c..6).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap();
        a.swap(c, p);
        assert!(a[c][c].abs() > 1e-9, "the BlueROV2 Heavy actuates all six axes");
        let pivot = a[c];
        for row in a.iter_mut().skip(c + 1) {
            let f = row[c] / pivot[c];
            for (x, p) in row.iter_mut().zip(pivot).skip(c) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        let s: f64 = (r + 1..6).map(|j| a[r][j] * x[j]).sum();
        x[r] = (a[r][6] - s) / a[r][r];
    }
    x
}

/// The minimum-norm thrusts T⁺τ = Tᵀ (T Tᵀ)⁻¹ τ.
fn pinv(t: &[[f64; 6]], tau: [f64; 6]) -> Vec<f64> {
    let x = solve_gram(t, tau);
    t.iter().map(|c| (0..6).map(|j| c[j] * x[j]).sum()).collect()
}

fn wrench(t: &[[f64; 6]], f: &[f64]) -> [f64; 6] {
    std::array::from_fn(|j| t.iter().zip(f).map(|(c, fk)| c[j] * fk).sum())
}

/// The priority rule by brute force: T⁺τ when within the limits, else per level (roll
/// and pitch, heave, yaw, surge and sway) the largest s ∈ [0, 1] with f + s T⁺τ_level
/// within them, found by bisection on feasibility (the feasible s form an interval
/// [0, s*]: the box is convex and contains f). Returns the thrusts and the scales.
fn brute_force(t: &[[f64; 6]], tau: [f64; 6], lo: f64, hi: f64) -> (Vec<f64>, Option<[f64; 4]>) {
    let full = pinv(t, tau);
    let within = |f: &[f64]| f.iter().all(|&x| x >= lo - 1e-12 && x <= hi + 1e-12);
    if within(&full) {
        return (full, None);
    }
    let levels: [&[usize]; 4] = [&[3, 4], &[2], &[5], &[0, 1]];
    let mut f = vec![0.0; t.len()];
    let mut scales = [0.0; 4];
    for (k, rows) in levels.iter().enumerate() {
        let mut part = [0.0; 6];
        for &j in rows.iter() {
            part[j] = tau[j];
        }
        let d = pinv(t, part);
        let at = |s: f64| -> Vec<f64> { f.iter().zip(&d).map(|(a, b)| a + s * b).collect() };
        let s = if within(&at(1.0)) {
            1.0
        } else {
            let (mut a, mut b) = (0.0, 1.0);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if within(&at(m)) {
                    a = m;
                } else {
                    b = m;
                }
            }
            a
        };
        scales[k] = s;
        f = at(s);
    }
    (f, Some(scales))
}

/// 10,000 seeded random wrenches, from well inside the limits to ten times beyond
/// them: the allocation gives the brute force's thrusts within 1 mN, stays within every
/// thruster's limits, says saturated exactly when a level was scaled, and the wrench it
/// produces has each level's rows at that level's scale of the demand.
#[test]
fn allocation_matches_brute_force_on_random_wrenches() {
    let v = bluerov();
    let t = config(&v);
    let (lo, hi) = (-v.file.limits.max_reverse, v.file.limits.max_forward);
    let reach = [130.0, 130.0, 180.0, 20.0, 20.0, 20.0];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let mut f = vec![0.0; t.len()];
    let (mut saturated, mut scaled_all_levels) = (0, 0);
    for case in 0..10_000 {
        let size: f64 = 10f64.powf(rng.random_range(-1.5..1.0));
        let tau: [f64; 6] = std::array::from_fn(|k| size * reach[k] * rng.random_range(-1.0..1.0));
        let sat = v.allocate(&tau, &mut f);
        let (want, scales) = brute_force(&t, tau, lo, hi);
        for (k, (a, b)) in f.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() < 1e-3,
                "case {case}, thruster {k}: {a} vs {b} (τ = {tau:?})"
            );
            assert!(*a >= lo && *a <= hi, "case {case}: thrust {a} beyond the limits");
        }
        assert_eq!(sat, scales.is_some_and(|s| s.iter().any(|&x| x < 1.0)), "case {case}");
        if let Some(s) = scales {
            saturated += 1;
            scaled_all_levels += usize::from(s[3] < 1.0 && s[0] < 1.0);
            let got = wrench(&t, &f);
            let levels: [&[usize]; 4] = [&[3, 4], &[2], &[5], &[0, 1]];
            for (k, rows) in levels.iter().enumerate() {
                for &j in rows.iter() {
                    let scale = 1.0 + reach[j];
                    assert!(
                        (got[j] - s[k] * tau[j]).abs() < 1e-6 * scale,
                        "case {case}, row {j}: {} vs {} × {}",
                        got[j],
                        s[k],
                        tau[j]
                    );
                }
            }
        }
    }
    eprintln!("{saturated} of 10000 saturated, {scaled_all_levels} down to roll and pitch");
    // the cases cover both sides and the deepest saturation
    assert!(saturated > 2000 && saturated < 9000 && scaled_all_levels > 100);
}

/// Tilt (rad) of a unit quaternion (x, y, z, w): the angle between the body and world
/// z axes, acos(R₂₂).
fn tilt(q: [f64; 4]) -> f64 {
    (1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1])).clamp(-1.0, 1.0).acos()
}

/// The world's up in the body frame, Rᵀ e_z: the third row of R.
fn up(q: [f64; 4]) -> [f64; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    [
        2.0 * (x * z - y * w),
        2.0 * (y * z + x * w),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

/// One vehicle asked for 20 m/s of surge (a surge force of about 800 N against the
/// 130 N the thrusters give), for 30 s, through the tracker, an allocation and the
/// motor lag. Returns (largest tilt (rad), fraction of steps saturated, final surge).
fn drive_flat_out(allocate: impl Fn(&Vehicle, &[f64; 6], &mut [f64]) -> bool) -> (f64, f64, f64) {
    let v = bluerov();
    let mut phys = TankPhysics::new(
        [400.0, 400.0, 100.0],
        [0.0, 0.0, -50.0],
        1.0 / 200.0,
        vec![],
        vec![(v.clone(), [-150.0, 0.0, -50.0, 0.0])],
    )
    .unwrap();
    let dt = phys.dt;
    let k = 1.0 - (-dt / v.file.limits.time_constant).exp();
    let mut cmd = vec![0.0; v.thrusters.len()];
    let mut thrust = vec![0.0; v.thrusters.len()];
    let (mut worst, mut sat, steps) = (0.0_f64, 0usize, (30.0 / dt) as usize);
    for _ in 0..steps {
        let s = phys.state(0);
        let tau = rov_track(&v, &s.nu, [20.0, 0.0, 0.0, 0.0], s.nu_c, [0.0; 3], up(s.quat));
        assert!(tau[0] > 500.0);
        sat += usize::from(allocate(&v, &tau, &mut cmd));
        for (f, c) in thrust.iter_mut().zip(&cmd) {
            *f += k * (c - *f);
        }
        phys.step(&[v.wrench(&thrust)]);
        worst = worst.max(tilt(phys.state(0).quat));
    }
    (worst, sat as f64 / steps as f64, phys.state(0).nu[0])
}

/// Far beyond its limits the vehicle stays within 1° of level while surge saturates
/// (every step) and it runs at its top speed; clipping each thrust of the
/// pseudo-inverse on its own instead (the allocation before issue 21, written out
/// here) breaks the cancellation of the horizontal thrusters' lever arm and pitches it
/// far more.
#[test]
fn a_wrench_far_beyond_the_limits_saturates_surge_and_keeps_roll_and_pitch() {
    let (worst, sat, u) = drive_flat_out(|v, tau, out| v.allocate(tau, out));
    eprintln!(
        "priorities: tilt ≤ {:.3}°, saturated {:.1} %, surge {u:.3} m/s",
        worst.to_degrees(),
        100.0 * sat
    );
    assert!(worst < 1f64.to_radians(), "tilted {}°", worst.to_degrees());
    assert!(sat > 0.99, "saturated {sat}");
    // top speed with the surge force the scaled allocation gives: all four horizontal
    // thrusters at ±F/(4 cos 45°), the reverse limit binding first, minus the trim
    let v = bluerov();
    let f = 4.0 * std::f64::consts::FRAC_1_SQRT_2 * v.file.limits.max_reverse;
    let (xl, xq) = (v.file.linear_damping[0], v.file.quadratic_damping[0]);
    let top = (-xl + (xl * xl + 4.0 * xq * f).sqrt()) / (2.0 * xq);
    assert!((u - top).abs() < 0.03 * top, "surge {u} m/s, top {top} m/s");
    let t = config(&v);
    let (lo, hi) = (-v.file.limits.max_reverse, v.file.limits.max_forward);
    let (clip_worst, _, _) = drive_flat_out(|_, tau, out| {
        let f = pinv(&t, *tau);
        let mut clipped = false;
        for (o, x) in out.iter_mut().zip(f) {
            *o = x.clamp(lo, hi);
            clipped |= *o != x;
        }
        clipped
    });
    eprintln!("per-thruster clipping: tilt up to {:.1}°", clip_worst.to_degrees());
    assert!(clip_worst > 5.0 * worst.max(1e-3), "{clip_worst} vs {worst}");
}
