//! Sweeps: the paper's disturbance outcome, the observer, thresholds, shards and merge.

mod common;
use common::platoon;

use platoon::engine::PoolPhysics;
use platoon::guidance::Eso;
use platoon::vessel::Current;
use platoon::vessel::Vessel;
use std::path::{Path, PathBuf};

fn worlds() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds")
}

fn write_sweep(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("s.ron");
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn observer_finds_a_constant_current_within_the_time_its_gains_predict() {
    // A hull with no thrust in a uniform current: the through-water velocity (known
    // onboard) and 10 Hz positions give d̂ → V_c with error ∝ (1 + ω₀t)e^{−ω₀t}.
    let v = Vessel::load(Path::new("vessels/huster-0.3.ron"), None, Path::new("w.ron")).unwrap();
    let vc = [0.15, -0.1];
    let mut p = PoolPhysics::new(
        [40.0, 40.0],
        [0.0, 0.0],
        0.005,
        vec![Current::Uniform(vc)],
        vec![(v, [0.0, 0.0, 0.7])],
    );
    let (w0, dt) = (1.0, 0.1);
    let mut eso = Eso::new(1, w0, dt);
    let predicted = 1.0 + (6.64f64 / w0); // (1 + ω₀t)e^{−ω₀t} < 1 % for ω₀t > 6.64
    let mut moved = [0.0; 2];
    let mut first = true;
    for step in 0..=3000 {
        let t = step as f64 * 0.005;
        let s = p.state(0);
        if step % 20 == 0 {
            let d = eso.update(0, &s.pos, (!first).then_some(&moved[..]));
            first = false;
            moved = [0.0; 2];
            let err = (d[0] - vc[0]).hypot(d[1] - vc[1]) / vc[0].hypot(vc[1]);
            if t >= predicted {
                assert!(err < 0.02, "t = {t}: relative error {err}");
            }
        }
        p.step(&[(0.0, 0.0)]);
        // the hull's motion through the water over this step (onboard log and heading)
        let s = p.state(0);
        let (sn, cs) = s.psi.sin_cos();
        moved[0] += 0.005 * (cs * s.u - sn * s.v);
        moved[1] += 0.005 * (sn * s.u + cs * s.v);
    }
}

#[test]
fn the_paper_disturbance_outcome_and_the_observer_on_single_integrators() {
    let out = tempfile::tempdir().unwrap();
    let o = platoon(&[
        "sweep",
        "worlds/sweep-si-disturbance.ron",
        "--quiet",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.path().join("results.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let success = |ctrl: &str, speed: &str| -> Vec<bool> {
        rows.iter()
            .filter(|r| r[1] == ctrl && r[3] == speed)
            .map(|r| r[13] == "1")
            .collect()
    };
    // paper: d = 0.1 platoon; d = 1 and 3 not (DGVF without observer)
    assert!(success("dgvf", "0.1").iter().all(|&s| s));
    assert!(success("dgvf", "1").iter().all(|&s| !s));
    assert!(success("dgvf", "3").iter().all(|&s| !s));
    // with the observer the platoon forms at d = 1 too
    assert!(success("dgvf+observer(2)", "1").iter().all(|&s| s));
}

#[test]
fn on_the_pool_circle_the_observer_raises_the_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("pool-circle.ron");
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, current_direction_deg: List([0.0]), seeds: [0], controllers: [Dgvf, DgvfObserver(bandwidth: 1.0)], thresholds: (max_speed: 0.6, tolerance: 0.02))",
            base.to_str().unwrap()
        ),
    );
    let sw = platoon::sweep::load(&s).unwrap();
    let (plain, _) = sw.threshold(0, 0, 0.0).unwrap();
    let (observed, _) = sw.threshold(1, 0, 0.0).unwrap();
    println!("pool circle, current from 0°: threshold {plain:.3} m/s without observer, {observed:.3} m/s with it");
    assert!(observed > plain + 0.05, "observer {observed} vs plain {plain}");
}

#[test]
fn shards_merge_into_the_whole_run_whatever_the_threads() {
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("si-circle.ron");
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, current_speed: Range(start: 0.0, stop: 0.6, steps: 4), current_direction_deg: List([0.0, 90.0]), seeds: [0, 1], controllers: [Dgvf, DgvfObserver(bandwidth: 2.0)], thresholds: (max_speed: 1.0, tolerance: 0.1))",
            base.to_str().unwrap()
        ),
    );
    let s = s.to_str().unwrap();
    let d = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    assert!(platoon(&["sweep", s, "--quiet", "--threads", "1", "--out", &d("one")])
        .status
        .success());
    assert!(platoon(&["sweep", s, "--quiet", "--threads", "2", "--out", &d("two")])
        .status
        .success());
    for k in 1..=3 {
        let o = platoon(&[
            "sweep",
            s,
            "--quiet",
            "--shard",
            &format!("{k}/3"),
            "--out",
            &d(&format!("shard{k}")),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = platoon(&[
        "merge",
        s,
        &d("shard1"),
        &d("shard2"),
        &d("shard3"),
        "--out",
        &d("merged"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "results.csv",
        "thresholds.csv",
        "table.txt",
        "rates.csv",
        "compare.csv",
        "threshold_stats.csv",
    ] {
        let a = std::fs::read(dir.path().join("one").join(f)).unwrap();
        assert_eq!(
            a,
            std::fs::read(dir.path().join("two").join(f)).unwrap(),
            "{f}: threads"
        );
        assert_eq!(
            a,
            std::fs::read(dir.path().join("merged").join(f)).unwrap(),
            "{f}: merge"
        );
    }
    // a missing shard is an error naming what is missing
    let o = platoon(&["merge", s, &d("shard1"), &d("shard2"), "--out", &d("bad")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("jobs present"));
}

#[test]
fn malformed_sweep_files_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("si-circle.ron");
    let b = base.to_str().unwrap();
    for (body, want) in [
        (
            format!("Sweep(name: \"t\", base: {b:?}, current_speed: List([0.0, ]) seeds: [])"),
            "s.ron:1:",
        ),
        (format!("Sweep(name: \"t\", base: {b:?}, speeds: [1.0])"), "speeds"),
        (
            format!("Sweep(name: \"t\", base: {b:?}, current_speed: List([-0.1]))"),
            "current_speed",
        ),
        (
            format!("Sweep(name: \"t\", base: {b:?}, controllers: [DgvfObserver(bandwidth: 0.0)])"),
            "controllers[0].DgvfObserver.bandwidth",
        ),
        ("Sweep(name: \"t\", base: \"nope.ron\")".to_string(), "nope.ron"),
    ] {
        let s = write_sweep(dir.path(), &body);
        let o = platoon(&[
            "sweep",
            s.to_str().unwrap(),
            "--quiet",
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{body}");
        assert!(
            err.starts_with("error: ") && err.contains(want) && !err.contains("panicked"),
            "{body}: {err}"
        );
    }
    let s = write_sweep(dir.path(), &format!("Sweep(name: \"t\", base: {b:?})"));
    let o = platoon(&["sweep", s.to_str().unwrap(), "--quiet", "--shard", "4/3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
}

#[test]
fn vessel_perturbations_are_seeded_and_change_the_vessel() {
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("pool-circle.ron");
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, seeds: [0, 1], perturbations: [(name: \"nominal\"), (name: \"pm20\", model_percent: 20.0, mass_percent: 20.0, thrust_percent: 20.0)])",
            base.to_str().unwrap()
        ),
    );
    let sw = platoon::sweep::load(&s).unwrap();
    let vessel = |seed: u64, pert: usize| {
        let w = sw.world(0, 0, 0.0, 0.0, seed, pert).unwrap();
        match &w.plant {
            platoon::world::Plant::Pool(p) => p.vessel.file.clone(),
            _ => unreachable!(),
        }
    };
    let nominal = vessel(0, 0);
    let a = vessel(0, 1);
    assert_eq!(a, vessel(0, 1), "same seed, same perturbation");
    assert_ne!(a, vessel(1, 1), "another seed draws other factors");
    assert_ne!(a.model, nominal.model);
    for (x, y) in [
        (a.model.l1, nominal.model.l1),
        (a.mass, nominal.mass),
        (a.thrusters.max_thrust, nominal.thrusters.max_thrust),
    ] {
        assert!((x / y - 1.0).abs() <= 0.2 + 1e-12 && x != y, "{x} vs {y}");
    }
}

/// Run `sweep` on `body`; (exit code, stderr, seconds).
fn sweep_err(dir: &Path, body: &str, extra: &[&str]) -> (Option<i32>, String, f64) {
    let s = write_sweep(dir, body);
    let out = dir.join("o");
    let mut a = vec!["sweep", s.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    let t = std::time::Instant::now();
    let o = platoon(&a);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        t.elapsed().as_secs_f64(),
    )
}

#[test]
fn every_unbounded_sweep_field_is_refused_within_two_seconds_naming_the_sweep_field() {
    let dir = tempfile::tempdir().unwrap();
    let pool = worlds().join("pool-circle.ron");
    let si = worlds().join("si-circle.ron");
    let (p, k) = (pool.to_str().unwrap(), si.to_str().unwrap());
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_direction_deg: Range(start: 0.0, stop: 315.0, steps: 2147483648))"),
            vec![],
            "current_direction_deg.Range.steps: 2147483648",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_direction_deg: Range(start: 0.0, stop: 315.0, steps: 1000000))"),
            vec![],
            "current_direction_deg.Range.steps: 1000000",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_speed: Range(start: 0.0, stop: 0.5, steps: 1000), current_direction_deg: Range(start: 0.0, stop: 315.0, steps: 100))"),
            vec![],
            "cases: controllers (1) × current_kind (1) × current_speed (1000) × current_direction_deg (100)",
        ),
        (format!("Sweep(name: \"t\", base: {k:?})"), vec!["--threads", "1000000"], "--threads: 1000000"),
        (format!("Sweep(name: \"t\", base: {k:?})"), vec!["--threads", "0"], "--threads: 0"),
        (
            format!("Sweep(name: \"t\", base: {p:?}, thresholds: (max_speed: 0.6, tolerance: 1e-300))"),
            vec![],
            "thresholds.tolerance: 1e-300",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, thresholds: (max_speed: 1e308))"),
            vec![],
            "thresholds.max_speed: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_speed: List([0.1, 1e20]))"),
            vec![],
            "current_speed.List[1]: 1e20",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_speed: Range(start: 0.0, stop: 1e308, steps: 3))"),
            vec![],
            "current_speed.Range.stop: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_direction_deg: List([1e300]))"),
            vec![],
            "current_direction_deg.List[0]: 1e300",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_kind: [Gust(frequency_hz: -0.2, fraction: 0.5)])"),
            vec![],
            "current_kind[0].Gust.frequency_hz: -0.2",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_kind: [Gust(frequency_hz: 0.2, fraction: 1e308)])"),
            vec![],
            "current_kind[0].Gust.fraction: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, current_speed: List([0.3]), current_kind: [Vortex(core_radius: 1e308)])"),
            vec![],
            "current_kind[0].Vortex.core_radius: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, perturbations: [(name: \"x\", model_percent: 1e308)])"),
            vec![],
            "perturbations[0].model_percent: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {p:?}, controllers: [DgvfObserver(bandwidth: 1e308)])"),
            vec![],
            "controllers[0].DgvfObserver.bandwidth: 1e308",
        ),
        (
            format!("Sweep(name: \"t\", base: {k:?}, controllers: [FixedOrdering(kc: 1e300, spacing: 0.9, graph: Chain)])"),
            vec![],
            "controllers[0].FixedOrdering.kc: 1e300",
        ),
        (
            format!("Sweep(name: \"t\", base: {k:?}, si_direction: [1e300, 0.0])"),
            vec![],
            "si_direction[0]: 1e300",
        ),
        (
            format!("Sweep(name: \"t\", base: {k:?}, seeds: [{}])", vec!["0"; 10_001].join(",")),
            vec![],
            "seeds: 10001 seeds",
        ),
        // the validator's refusal of a built world is blamed on the sweep field
        (
            format!("Sweep(name: \"t\", base: {k:?}, controllers: [FixedOrdering(kc: 1.0, spacing: 0.9, graph: Edges([(1, 9)]))])"),
            vec![],
            "controllers[0].FixedOrdering.graph.Edges[0]",
        ),
    ];
    for (body, extra, want) in &cases {
        let (code, err, secs) = sweep_err(dir.path(), body, extra);
        println!("{secs:.3} s: {}", err.trim());
        assert_eq!(code, Some(2), "{want}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains("s.ron: ") && err.contains(want),
            "{want}: {err}"
        );
        assert!(
            !err.contains("pool-circle.ron: plant") && !err.contains("panicked"),
            "{err}"
        );
        assert!(secs < 2.0, "{want}: {secs} s");
    }
}

#[test]
fn results_csv_never_holds_nan_or_inf_and_the_largest_speed_runs() {
    let dir = tempfile::tempdir().unwrap();
    let si = worlds().join("si-circle.ron");
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, current_speed: List([0.0, 100.0]), seeds: [0, 1], thresholds: (max_speed: 100.0, tolerance: 1e-9))",
            si.to_str().unwrap()
        ),
    );
    let out = dir.path().join("o");
    let t = std::time::Instant::now();
    let o = platoon(&["sweep", s.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!(
        "sweep with 100 m/s and tolerance 1e-9: {:.2} s",
        t.elapsed().as_secs_f64()
    );
    for f in ["results.csv", "thresholds.csv", "table.txt"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap().to_lowercase();
        assert!(!text.contains("nan") && !text.contains("inf"), "{f}:\n{text}");
    }
    // the bisection stops after at most 40 halvings (plus the two end points)
    let th = std::fs::read_to_string(out.join("thresholds.csv")).unwrap();
    for l in th.lines().skip(1) {
        let runs: u32 = l.rsplit(',').next().unwrap().parse().unwrap();
        assert!((1..=42).contains(&runs), "{l}");
    }
}

#[test]
fn all_new_disturbance_kinds_and_jittered_starts_shard_and_merge_byte_identically() {
    // 2 controllers × 6 kinds × 2 seeds on the pool circle, 30 s each: every new kind,
    // starts drawn per seed, shards and merge equal to one whole run
    let dir = tempfile::tempdir().unwrap();
    let base_text = std::fs::read_to_string(worlds().join("pool-circle.ron"))
        .unwrap()
        .replace("t_end: 60.0", "t_end: 30.0")
        .replace("../vessels/", &format!("{}/vessels/", env!("CARGO_MANIFEST_DIR")));
    std::fs::write(dir.path().join("base.ron"), base_text).unwrap();
    let s = write_sweep(
        dir.path(),
        "Sweep(name: \"t\", base: \"base.ron\", current_speed: List([0.05]), seeds: [0, 1], \
         controllers: [Dgvf, DgvfObserver(bandwidth: 1.0)], \
         current_kind: [Uniform, Turbulence(correlation_time_s: 2.0), Push(force_n: 20.0, count: 3), \
         MotorFault(scale: 0.3), MocapDropout(probability: 0.3), LatencyJitter(jitter_s: 0.2)], \
         start_jitter: (position_m: 0.1, heading_rad: 0.2, omega: 0.05), \
         success: [PathConvergence, GapsInBand, NoContact])",
    );
    let s = s.to_str().unwrap();
    let d = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let o = platoon(&["sweep", s, "--quiet", "--out", &d("one")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for k in 1..=2 {
        let o = platoon(&[
            "sweep",
            s,
            "--quiet",
            "--shard",
            &format!("{k}/2"),
            "--out",
            &d(&format!("s{k}")),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = platoon(&["merge", s, &d("s1"), &d("s2"), "--out", &d("merged")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "results.csv",
        "table.txt",
        "rates.csv",
        "compare.csv",
        "threshold_stats.csv",
    ] {
        assert_eq!(
            std::fs::read(dir.path().join("one").join(f)).unwrap(),
            std::fs::read(dir.path().join("merged").join(f)).unwrap(),
            "{f}: merge"
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("one/results.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 24);
    // starts differ per seed, and every variant and kind runs the same start per seed
    for r in &rows {
        assert!(
            rows.iter().filter(|q| q[5] == r[5]).all(|q| q[19] == r[19]),
            "seed {}: one start",
            r[5]
        );
    }
    let s0 = rows.iter().find(|r| r[5] == "0").unwrap()[19];
    let s1 = rows.iter().find(|r| r[5] == "1").unwrap()[19];
    assert_ne!(s0, s1, "seeds draw their own start");
    // the sweep's own success: path convergence, gaps and no contact (not claim 2 or 4)
    for r in &rows {
        let want = r[7] == "1" && r[9] == "1" && r[12] == "0" && !r[15].is_empty();
        assert_eq!(r[13] == "1", want, "{r:?}");
    }
    let kinds: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[2]).collect();
    assert_eq!(kinds.len(), 6, "{kinds:?}");
    // the disturbances act: not every kind gives the uniform current's outcome
    let outcome = |k: &str| -> Vec<String> {
        rows.iter()
            .filter(|r| r[2] == k)
            .map(|r| format!("{}{}{}", r[14], r[15], r[17]))
            .collect()
    };
    for k in kinds.iter().filter(|k| **k != "uniform") {
        assert_ne!(outcome(k), outcome("uniform"), "{k} changes nothing");
    }
    // rates.csv and compare.csv: one row per cell, one per kind (one pair of variants)
    let rates = std::fs::read_to_string(dir.path().join("one/rates.csv")).unwrap();
    assert_eq!(rates.lines().count(), 1 + 12);
    let cmp = std::fs::read_to_string(dir.path().join("one/compare.csv")).unwrap();
    assert_eq!(cmp.lines().count(), 1 + 6);
}

#[test]
fn a_random_base_draws_its_start_per_seed_and_plan_prints_half_widths() {
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("lissajous3d.ron");
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, seeds: [1, 2], current_speed: List([0.0]), si_direction: [1.0, 1.0, 1.0])",
            base.to_str().unwrap()
        ),
    );
    let sw = platoon::sweep::load(&s).unwrap();
    let a = sw.world(0, 0, 0.0, 0.0, 1, 0).unwrap();
    let b = sw.world(0, 0, 0.0, 0.0, 2, 0).unwrap();
    assert_ne!(a.positions, b.positions);
    assert_ne!(
        platoon::sweep::start_fingerprint(&a),
        platoon::sweep::start_fingerprint(&b)
    );
    let o = platoon(&["sweep", s.to_str().unwrap(), "--plan"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("cells of 2 cases"), "{text}");
    // Wilson half-width at 50 % for n = 2: z√(1/8 + z²/16)/(1 + z²/2)
    let z: f64 = 1.959963984540054;
    let hw = z * (0.125 + z * z / 16.0).sqrt() / (1.0 + z * z / 2.0);
    assert!(
        text.contains(&format!("±{:.1} points at a 50 % rate", 100.0 * hw)),
        "{text}"
    );
    // jitter on a Random start is refused, naming the field
    let s = write_sweep(
        dir.path(),
        &format!(
            "Sweep(name: \"t\", base: {:?}, si_direction: [1.0, 1.0, 1.0], start_jitter: (position_m: 0.1))",
            base.to_str().unwrap()
        ),
    );
    let e = platoon::sweep::load(&s).unwrap_err().to_string();
    assert!(e.contains("start_jitter") && e.contains("Random"), "{e}");
}

#[test]
fn the_safety_filter_axis_runs_every_case_with_and_without_the_filter_on_the_same_draws() {
    // contact-crossing: two vessels meet head-on at the pool's centre and touch
    let dir = tempfile::tempdir().unwrap();
    let base = worlds().join("contact-crossing.ron");
    let body = format!(
        "Sweep(name: \"filter-axis\", base: {:?}, current_speed: List([0.0, 0.05]), seeds: [3, 4], safety_filter: [false, true])",
        base.to_str().unwrap()
    );
    let path = write_sweep(dir.path(), &body);
    let sw = platoon::sweep::load(&path).unwrap();
    let names: Vec<String> = sw.variants.iter().map(|v| v.name()).collect();
    assert_eq!(names, ["dgvf", "dgvf + barrier"]);
    assert_eq!(sw.cases.len(), 2 * 2 * 2);
    for c in sw.cases.iter().filter(|c| c.variant == 0) {
        let off = sw
            .world(0, c.kind, c.speed, c.direction_deg, c.seed, c.perturbation)
            .unwrap();
        let on = sw
            .world(1, c.kind, c.speed, c.direction_deg, c.seed, c.perturbation)
            .unwrap();
        assert!(off.barrier.is_none() && on.barrier.is_some());
        // the same draws: the start, and everything else but the filter
        assert_eq!(
            platoon::sweep::start_fingerprint(&off),
            platoon::sweep::start_fingerprint(&on)
        );
        let (o_off, o_on) = (
            platoon::sweep::Sweep::outcome(&off).unwrap(),
            platoon::sweep::Sweep::outcome(&on).unwrap(),
        );
        assert!(
            o_off.contacts >= 1,
            "seed {} at {} m/s: the head-on meeting touches",
            c.seed,
            c.speed
        );
        assert_eq!(
            o_on.contacts, 0,
            "seed {} at {} m/s: the filter keeps them apart",
            c.seed, c.speed
        );
    }
    // the filter-on arm is the world `run --safety-filter` runs, whatever the seed
    let out = dir.path().join("run");
    let r = platoon(&[
        "run",
        base.to_str().unwrap(),
        "--safety-filter",
        "--seed",
        "4",
        "--quiet",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let case = sw
        .cases
        .iter()
        .find(|c| c.variant == 1 && c.seed == 4 && c.speed == 0.0)
        .unwrap();
    let o = platoon::sweep::Sweep::outcome(&sw.case_world(case).unwrap()).unwrap();
    assert_eq!(s["platoon"].as_bool().unwrap(), o.platoon);
    // the rows and the per-variant files name both columns
    let sweep_out = dir.path().join("sweep");
    let r = platoon(&[
        "sweep",
        path.to_str().unwrap(),
        "--quiet",
        "--out",
        sweep_out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rates = std::fs::read_to_string(sweep_out.join("rates.csv")).unwrap();
    assert!(rates.starts_with("controller,safety_filter,kind,"), "{rates}");
    assert!(
        rates.contains("\ndgvf,none,") && rates.contains("\ndgvf,barrier,"),
        "{rates}"
    );
    let results = std::fs::read_to_string(sweep_out.join("results.csv")).unwrap();
    assert_eq!(results.lines().filter(|l| l.contains(",dgvf + barrier,")).count(), 4);
    // a malformed axis names the field and what is allowed
    for bad in ["[]", "[true, true]", "[false, true, false]"] {
        let p = write_sweep(dir.path(), &body.replace("[false, true]", bad));
        let e = platoon::sweep::load(&p).unwrap_err().to_string();
        assert!(e.contains("safety_filter") && e.contains("allowed"), "{bad}: {e}");
    }
}
