//! Clearance checking per tick against one physics step, at the same N (10 and 1,000
//! HUSTER-0.3 hulls spread over a basin, about 1 m apart, moving a little each tick).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use platoon::engine::PoolPhysics;
use platoon::safety::{HullPose, HullShape, SafetyMonitor, Walls};
use platoon::vessel::Vessel;
use std::path::Path;
use std::time::Duration;

fn layout(n: usize) -> (f64, Vec<[f64; 3]>) {
    let side = (n as f64).sqrt().ceil() as usize;
    let size = side as f64 * 1.0 + 2.0;
    let poses = (0..n)
        .map(|k| {
            let (i, j) = (k % side, k / side);
            [
                -0.5 * size + 1.5 + i as f64,
                -0.5 * size + 1.5 + j as f64 + 0.1 * (i % 3) as f64,
                0.3 * k as f64,
            ]
        })
        .collect();
    (size, poses)
}

fn safety(c: &mut Criterion) {
    let vessel = Vessel::load(Path::new("vessels/huster-0.3.ron"), None, Path::new("w.ron")).unwrap();
    // pool worlds measure the tall prism of the outline (in-plane penetration)
    let hull = HullShape::prism(&vessel.outline, &vessel.file.hull).unwrap();
    let mut g = c.benchmark_group("safety");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_millis(500));
    for n in [10usize, 1000] {
        let (size, start) = layout(n);
        let walls = Walls {
            lo: [-0.5 * size; 2],
            hi: [0.5 * size; 2],
            floor_surface: None,
        };
        let mut mon = SafetyMonitor::new(hull.clone(), Some(walls), 0.7, 0.0, 0.02, 0.5);
        let omegas: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let vels = vec![[0.3, 0.0, 0.0]; n];
        // 16 precomputed frames of slightly moving hulls: the timed tick sees new poses
        // each iteration without paying for the synthetic motion
        let frames: Vec<Vec<HullPose>> = (0..16)
            .map(|f| {
                let t = 0.1 * f as f64;
                start
                    .iter()
                    .enumerate()
                    .map(|(k, s)| HullPose::planar(s[0] + 0.05 * (t + k as f64).sin(), s[1], s[2] + 0.01 * t))
                    .collect()
            })
            .collect();
        let mut f = 0usize;
        let mut t = 0.0;
        g.bench_with_input(BenchmarkId::new("clearance_tick", n), &n, |b, _| {
            b.iter(|| {
                f = (f + 1) % frames.len();
                t += 0.1;
                mon.tick(t, &frames[f], &vels, &omegas)
            })
        });
        // posing the hulls from (x, y, ψ) is part of a tick too
        let raw: Vec<[f64; 3]> = start.clone();
        let mut poses = frames[0].clone();
        g.bench_with_input(BenchmarkId::new("pose_hulls", n), &n, |b, _| {
            b.iter(|| {
                for (p, s) in poses.iter_mut().zip(&raw) {
                    *p = HullPose::planar(s[0], s[1], s[2]);
                }
            })
        });
        let vs: Vec<_> = start.iter().map(|p| (vessel.clone(), *p)).collect();
        let mut phys = PoolPhysics::new([size, size], [0.0, 0.0], 1.0 / 200.0, vec![], vs);
        let taus = vec![(0.5, 0.005); n];
        g.bench_with_input(BenchmarkId::new("physics_step", n), &n, |b, _| {
            b.iter(|| phys.step(&taus))
        });
    }
    g.finish();
}

criterion_group!(benches, safety);
criterion_main!(benches);
