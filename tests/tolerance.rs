//! The Lissajous 3D result does not depend on the integrator's tolerance or step cap:
//! the final ordering and adjacent gaps of the default run agree with a run at a much
//! tighter tolerance and with a run whose steps are capped at 2 ms.

use platoon::{evaluate, load_world, run_kinematic, Metrics, World};
use std::path::Path;

fn world() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/lissajous3d.ron");
    load_world(&path, None).expect("worlds/lissajous3d.ron loads and satisfies C1–C5")
}

fn metrics(w: &World) -> (Metrics, platoon::engine::Stats) {
    let run = run_kinematic(w, &mut |_| {}).expect("the run completes");
    assert!(
        run.trajectory.stopped.is_none(),
        "run stopped early: {:?}",
        run.trajectory.stopped
    );
    let m = evaluate(&run.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    (m, run.stats)
}

/// Same ordering, and every final adjacent gap within `tol`.
fn assert_same_platoon(label: &str, base: &Metrics, other: &Metrics, tol: f64) {
    assert_eq!(base.ordering, other.ordering, "{label}: the final ordering differs");
    assert_eq!(base.final_gaps.len(), other.final_gaps.len(), "{label}");
    let worst = base
        .final_gaps
        .iter()
        .zip(&other.final_gaps)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    assert!(
        worst <= tol,
        "{label}: final gaps differ by up to {worst:.3e} (> {tol:e})\n  default: {:?}\n  other:   {:?}",
        base.final_gaps,
        other.final_gaps
    );
    eprintln!(
        "{label}: ordering {:?}, largest final-gap difference {worst:.3e}",
        base.ordering
    );
}

#[test]
fn lissajous3d_final_gaps_do_not_depend_on_tolerance() {
    let w = world();
    let (base, base_stats) = metrics(&w);
    assert!(base.platoon, "the default run forms a platoon: {base:?}");

    let mut tight = w.clone();
    tight.time.rtol = 1e-9;
    tight.time.atol = 1e-10;
    let (m, stats) = metrics(&tight);
    eprintln!("default: {base_stats:?}\ntight:   {stats:?}");
    assert!(
        stats.steps > base_stats.steps,
        "a tighter tolerance takes more steps ({} vs {})",
        stats.steps,
        base_stats.steps
    );
    assert!(m.platoon, "the tight-tolerance run forms a platoon: {m:?}");
    assert_same_platoon("rtol 1e-9, atol 1e-10", &base, &m, 1e-3);
}

#[test]
fn lissajous3d_final_gaps_do_not_depend_on_max_step() {
    let w = world();
    let (base, _) = metrics(&w);

    let mut capped = w.clone();
    capped.time.max_step = 0.002;
    let (m, stats) = metrics(&capped);
    eprintln!("max_step 0.002: {stats:?}");
    assert!(
        stats.steps >= (w.time.t_end / 0.002) as u64,
        "max_step = 2 ms bounds the step: {} steps over {} s",
        stats.steps,
        w.time.t_end
    );
    assert!(m.platoon, "the capped run forms a platoon: {m:?}");
    assert_same_platoon("max_step 0.002 s", &base, &m, 1e-3);
}
