//! Sweep throughput: 20 pool-circle cases (60 s each, uniform current 0–0.5 m/s from one
//! direction, DGVF and DGVF with the observer) on all cores; criterion reports cases/s.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::time::Duration;

fn sweep(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("platoon-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/pool-circle.ron");
    let file = dir.join("s.ron");
    std::fs::write(
        &file,
        format!(
            "Sweep(name: \"bench\", base: {:?}, current_speed: Range(start: 0.0, stop: 0.5, steps: 10), controllers: [Dgvf, DgvfObserver(bandwidth: 1.0)])",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let sw = platoon::sweep::load(&file).unwrap();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(sw.cases.len() as u64));
    g.bench_function("pool_circle_60s_cases", |b| {
        b.iter(|| platoon::sweep::run(&sw, (1, 1), &|| {}).unwrap())
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, sweep);
criterion_main!(benches);
