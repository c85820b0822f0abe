//! Kinematic DGVF benchmarks (criterion, no plots): `cargo bench --bench kinematic`.
//!
//! - `lissajous3d_40s`: the full 40 s run of worlds/lissajous3d.ron (target < 20 ms).
//! - `scaling_from_start/N`: N = 100, 1 000 (and 10 000 with `PLATOON_BENCH_FULL=1`) robots
//!   on a 2D circle of period T = 1.25·N·R (so C4, T > N·R, holds) and radius T/2π
//!   (|f'| = 1), DGVF k = [1, 1], c = 10/N (c·N fixed, so the platoon's compression and
//!   the stiffness of α do not change with N), R = 1, r = 0.7, exact ω*, random start
//!   (within 1 m of each robot's path point, ω uniform in [0, 1.2·N] with gaps ≥ 1.1 r),
//!   2 s at 1 Hz recording. worlds/bench-circle-1000.ron is this world for N = 1 000.
//! - `scaling_settled/N`: the same world continued for 2 s from the state it reaches at
//!   t = 2 s (the platoon has jammed; ω* continues from 2), N = 100, 1 000, 10 000.
//!
//! Throughput is reported in robot-seconds simulated per wall second, so linear cost in N
//! shows as a constant throughput. One run of each scaling case is also timed outside
//! criterion and printed with the solver's statistics at the end ("one-run figures").
//! From start, N = 10 000 takes about a minute per run, so by default it is timed once
//! (it has to be run anyway to reach the settled state) and not sampled by criterion.

use criterion::{BenchmarkId, Criterion, Throughput};
use platoon::engine::Kinematic;
use platoon::engine::Stats;
use platoon::{run_kinematic, LoadOptions, World};
use std::cell::OnceCell;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

const SIZES: [usize; 3] = [100, 1_000, 10_000];
/// Simulated seconds per scaling run (from start and settled alike).
const T_END: f64 = 2.0;
/// Sensing radius R; the period is `PERIOD_PER_ROBOT`·N·R.
const BIG_R: f64 = 1.0;
const PERIOD_PER_ROBOT: f64 = 1.25;

/// The scaling world for `n` robots as world-file text (worlds/bench-circle-1000.ron is
/// this text for n = 1 000, apart from comments).
fn circle_world_text(n: usize) -> String {
    let period = PERIOD_PER_ROBOT * n as f64 * BIG_R;
    let radius = period / (2.0 * std::f64::consts::PI);
    let omega_max = 1.2 * n as f64;
    // c·N fixed: the consensus pull on the platoon's ends, c·(ω − ω*) ~ c·N, and so the
    // settled gaps and the stiffness of α there do not change with N.
    let c = 10.0 / n as f64;
    format!(
        "World(
    name: \"bench-circle-{n}\",
    seed: 1,
    path: Circle(radius: {radius}, period: {period}),
    robots: Random(
        count: {n},
        box_min: [-1.0, -1.0],
        box_max: [1.0, 1.0],
        omega_min: 0.0,
        omega_max: {omega_max},
        near_path: true,
    ),
    controller: Dgvf(k: [1.0, 1.0], c: {c}, sensing_radius: {BIG_R}, safety_radius: 0.7),
    estimator: Exact,
    target: (omega0: 0.0),
    time: (t_end: {T_END}, sample_rate_hz: 1.0),
    metrics: (final_window_s: 1.0),
)
"
    )
}

fn circle_world(n: usize) -> World {
    let text = circle_world_text(n);
    LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(&format!("<bench-circle-{n}>")))
        .unwrap_or_else(|e| panic!("bench world for N = {n}: {e}"))
}

/// One timed run outside criterion.
#[derive(Clone, Copy)]
struct OneRun {
    wall: Duration,
    stats: Stats,
    /// Kinematic::new alone (sorts the robots by ω), part of `wall`.
    setup: Duration,
}

impl OneRun {
    fn measure(world: &World) -> (OneRun, platoon::Run) {
        let t0 = Instant::now();
        drop(black_box(Kinematic::new(world)));
        let setup = t0.elapsed();
        let t0 = Instant::now();
        let run = run_kinematic(world, &mut |_| {}).expect("scaling run");
        let wall = t0.elapsed();
        if let Some((t, why)) = &run.trajectory.stopped {
            panic!("scaling run stopped at t = {t}: {why}");
        }
        (
            OneRun {
                wall,
                stats: run.stats,
                setup,
            },
            run,
        )
    }
}

/// A scaling case: the world from its random start, and continued from t = T_END.
struct Case {
    n: usize,
    start: World,
    start_run: OneRun,
    settled: World,
    settled_run: OneRun,
}

impl Case {
    fn prepare(n: usize) -> Case {
        eprintln!("preparing N = {n}: one run from the start, then one from the settled state");
        let start = circle_world(n);
        let (start_run, run) = OneRun::measure(&start);
        // Continue from the final state: the last sample is the integrator's state at t_end.
        let traj = &run.trajectory;
        let last = traj.at(traj.len() - 1);
        let t_last = *traj.times.last().expect("samples");
        let mut settled = start.clone();
        settled.positions = last.iter().map(|s| s.x).collect();
        settled.omegas = last.iter().map(|s| s.omega).collect();
        settled.omega_star0 = start.omega_star0 + start.direction * t_last;
        let (settled_run, _) = OneRun::measure(&settled);
        Case {
            n,
            start,
            start_run,
            settled,
            settled_run,
        }
    }
}

fn lissajous(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/lissajous3d.ron");
    let world = platoon::load_world(&path, None).expect("worlds/lissajous3d.ron");
    c.bench_function("lissajous3d_40s", |b| {
        b.iter(|| run_kinematic(black_box(&world), &mut |_| {}).expect("lissajous3d run"))
    });
}

fn scaling(c: &mut Criterion, cases: &[OnceCell<Case>], sizes: &[usize], full: bool) {
    let case = |k: usize| cases[k].get_or_init(|| Case::prepare(SIZES[k]));
    let robot_seconds = |n: usize| Throughput::Elements((n as f64 * T_END).round() as u64);

    let mut g = c.benchmark_group("scaling_from_start");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for (k, &n) in SIZES.iter().enumerate() {
        if !sizes.contains(&n) || (n >= 10_000 && !full) {
            continue;
        }
        g.throughput(robot_seconds(n));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            let w = &case(k).start;
            b.iter(|| run_kinematic(black_box(w), &mut |_| {}).expect("run"))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("scaling_settled");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for (k, &n) in SIZES.iter().enumerate() {
        if !sizes.contains(&n) {
            continue;
        }
        g.throughput(robot_seconds(n));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            let w = &case(k).settled;
            b.iter(|| run_kinematic(black_box(w), &mut |_| {}).expect("run"))
        });
    }
    g.finish();
}

fn print_one_runs(cases: &[OnceCell<Case>]) {
    let prepared: Vec<&Case> = cases.iter().filter_map(|c| c.get()).collect();
    if prepared.is_empty() {
        return;
    }
    println!(
        "\none-run figures ({T_END} s simulated per run; wall/sim-s = wall / {T_END}; \
         µs/step·robot = wall / (steps·N))"
    );
    println!(
        "{:>6} {:>8} {:>10} {:>11} {:>7} {:>6} {:>8} {:>13} {:>9}",
        "N", "start", "wall", "wall/sim-s", "steps", "rej", "f-evals", "µs/step·robot", "setup"
    );
    for c in prepared {
        for (label, r) in [("random", c.start_run), ("settled", c.settled_run)] {
            let w = r.wall.as_secs_f64();
            println!(
                "{:>6} {:>8} {:>9.4}s {:>10.4}s {:>7} {:>6} {:>8} {:>13.4} {:>8.2}ms",
                c.n,
                label,
                w,
                w / T_END,
                r.stats.steps,
                r.stats.rejected,
                r.stats.rhs_evals,
                1e6 * w / (r.stats.steps.max(1) as f64 * c.n as f64),
                1e3 * r.setup.as_secs_f64(),
            );
        }
    }
    let first = cases.iter().find_map(|c| c.get());
    if let Some(a) = first {
        for b in cases.iter().filter_map(|c| c.get()).skip(1) {
            let ratio = |x: OneRun, y: OneRun| y.wall.as_secs_f64() / x.wall.as_secs_f64();
            println!(
                "N ×{:.0} (from {} to {}): cost ×{:.1} from start, ×{:.1} settled",
                b.n as f64 / a.n as f64,
                a.n,
                b.n,
                ratio(a.start_run, b.start_run),
                ratio(a.settled_run, b.settled_run)
            );
        }
    }
}

fn main() {
    // `cargo bench` passes --bench; without it (`cargo test --benches`) criterion only
    // checks that each benchmark runs once, so skip the minute-long N = 10 000 start.
    let args: Vec<String> = std::env::args().collect();
    let benchmarking = args.iter().any(|a| a == "--bench") && !args.iter().any(|a| a == "--test");
    let full = std::env::var_os("PLATOON_BENCH_FULL").is_some_and(|v| v != "0");
    let sizes: Vec<usize> = SIZES.iter().copied().filter(|&n| benchmarking || n < 10_000).collect();

    // The shipped CLI world is the N = 1 000 bench world.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/bench-circle-1000.ron");
    let shipped = platoon::load_world(&file, None).expect("worlds/bench-circle-1000.ron");
    let generated = circle_world(1_000);
    assert!(
        shipped.omegas == generated.omegas
            && shipped.positions == generated.positions
            && shipped.time == generated.time,
        "worlds/bench-circle-1000.ron differs from the bench's N = 1 000 world"
    );

    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    let cases: [OnceCell<Case>; 3] = Default::default();
    lissajous(&mut c);
    scaling(&mut c, &cases, &sizes, full);
    c.final_summary();
    print_one_runs(&cases);
}
