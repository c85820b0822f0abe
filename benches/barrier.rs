//! The barrier safety filter's cost per guidance tick, against the whole tick it sits in.
//!
//! `barrier/filter_tick/N`: one filtering of N HUSTER-0.3 commands (decentralised), the
//! hulls about 0.6 m apart on a grid with commands aimed at their neighbours, so that
//! most programs are solved. `barrier/run_tick/WORLD[+filter]`: a whole run divided by
//! its guidance ticks (physics steps, safety monitor, recording and guidance), without
//! and with `--safety-filter`, on pool-circle (3 vessels) and basin-100 (100 vessels).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use platoon::safety::{BarrierFilter, BarrierInput, BarrierMode, BarrierParams, Walls};
use std::path::Path;
use std::time::Duration;

fn params() -> BarrierParams {
    BarrierParams {
        gain: 2.0,
        margin: 0.02,
        lag: 0.5,
        disturbance: 0.0,
        relative_disturbance: 0.0,
        radius: 0.2571,
        max_speed: Some(1.2),
        look_ahead: 0.1,
        max_yaw_rate: Some(3.0),
        mode: BarrierMode::Decentralised,
        deadlock_fraction: 0.1,
        deadlock_time: 2.0,
        off_path: 0.1,
    }
}

fn filter_tick(c: &mut Criterion) {
    let mut g = c.benchmark_group("barrier");
    g.sample_size(30)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [10usize, 100] {
        let side = (n as f64).sqrt().ceil() as usize;
        let pos: Vec<[f64; 3]> = (0..n)
            .map(|k| [0.6 * (k % side) as f64, 0.6 * (k / side) as f64, 0.0])
            .collect();
        let size = 0.6 * side as f64 + 2.0;
        let walls = Walls {
            lo: [-1.0; 2],
            hi: [size - 1.0; 2],
            floor_surface: None,
        };
        let heads: Vec<f64> = (0..n).map(|k| 0.7 * k as f64).collect();
        let vel: Vec<[f64; 3]> = heads.iter().map(|h| [0.3 * h.cos(), 0.3 * h.sin(), 0.0]).collect();
        let nominal: Vec<[f64; 3]> = heads.iter().map(|h| [0.8 * h.cos(), 0.8 * h.sin(), 0.0]).collect();
        let (ctrl, phi) = (vec![true; n], vec![1.0; n]);
        let mut f = BarrierFilter::new(params(), n);
        let mut u = nominal.clone();
        let mut changed = Vec::new();
        g.bench_with_input(BenchmarkId::new("filter_tick", n), &n, |b, _| {
            b.iter(|| {
                u.copy_from_slice(&nominal);
                let inp = BarrierInput {
                    t: 0.0,
                    dim: 2,
                    positions: &pos,
                    velocities: &vel,
                    controlled: &ctrl,
                    phi: &phi,
                    headings: &heads,
                    walls: Some(walls),
                };
                f.filter(&inp, &mut u, &mut changed);
                std::hint::black_box(&u);
            })
        });
    }
    g.finish();
}

fn run_tick(c: &mut Criterion) {
    let mut g = c.benchmark_group("barrier");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_millis(500));
    for name in ["pool-circle", "basin-100"] {
        let w = platoon::load_world(Path::new(&format!("worlds/{name}.ron")), None).unwrap();
        let wf = platoon::world::with_safety_filter(&w).unwrap();
        let ticks = (w.time.t_end * 10.0).round();
        for (label, world) in [(name.to_string(), &w), (format!("{name}+filter"), &wf)] {
            g.bench_function(format!("run_60s/{label} ({ticks} ticks)"), |b| {
                b.iter(|| platoon::run(world, &mut |_| {}).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, filter_tick, run_tick);
criterion_main!(benches);
