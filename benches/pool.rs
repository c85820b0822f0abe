//! Pool plant (rapier2d) benchmarks: 3 USVs in the 4 m pool and 100 USVs in a 40 m
//! basin, 60 s simulated each. Real-time factor = 60 s / wall time.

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

criterion_group!(benches, pool);
criterion_main!(benches);
