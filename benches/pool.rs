//! Physics plant benchmarks, 60 s simulated each (real-time factor = 60 s / wall time):
//! rapier2d pools (3 USVs in the 4 m pool, 100 USVs in a 40 m basin) and rapier3d
//! tanks (10 BlueROV2 Heavy on the Lissajous, 100 on a 40 m ring).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;

fn pool(c: &mut Criterion) {
    let mut g = c.benchmark_group("pool");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    for name in ["pool-circle", "basin-100"] {
        let w = platoon::load_world(Path::new(&format!("worlds/{name}.ron")), None).unwrap();
        g.bench_function(format!("{name}_60s"), |b| {
            b.iter(|| platoon::run(&w, &mut |_| {}).unwrap())
        });
    }
    g.finish();
}

fn tank(c: &mut Criterion) {
    let mut g = c.benchmark_group("tank");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    for (name, file) in [
        ("tank-lissajous3d", "worlds/tank-lissajous3d.ron"),
        ("tank-100", "benches/worlds/tank-100.ron"),
    ] {
        let mut w = platoon::load_world(Path::new(file), None).unwrap();
        w.time.t_end = 60.0;
        w.metrics.final_window_s = w.metrics.final_window_s.min(5.0);
        g.bench_function(format!("{name}_60s"), |b| {
            b.iter(|| platoon::run(&w, &mut |_| {}).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, pool, tank);
criterion_main!(benches);
