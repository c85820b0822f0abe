//! Tank worlds: BlueROV2 Heavy vehicles on rapier3d following the paper's Lissajous
//! at a slowed target (target.rate), breakdowns, and the world's own checks.

use platoon::output::trajectory_csv;
use platoon::{evaluate, run, LoadOptions, Trajectory, World};
use std::path::Path;

/// A shipped tank world recorded at its physics rate (200 Hz), every step a sample.
fn at_physics_rate(name: &str) -> World {
    let path = format!("worlds/{name}.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let from = "time: (t_end: 200.0)";
    assert!(text.contains(from), "{path}");
    let text = text.replace(from, "time: (t_end: 200.0, sample_rate_hz: 200.0)");
    LoadOptions::new().check(false).parse(&text, Path::new(&path)).unwrap()
}

/// Largest tilt of a working vehicle (deg) and the fraction of working samples above
/// 10°, from trajectory.csv as written: tilt = acos(cos(roll) cos(pitch)), the angle
/// between the body and world z axes, on the rows with alive = 1.
fn tilt_from_csv(csv: &str) -> (f64, f64) {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (alive, roll, pitch) = (col("alive"), col("roll"), col("pitch"));
    let (mut worst, mut above, mut rows) = (0.0_f64, 0usize, 0usize);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f[alive] != "1" {
            continue;
        }
        let (r, p): (f64, f64) = (f[roll].parse().unwrap(), f[pitch].parse().unwrap());
        let tilt = (r.cos() * p.cos()).clamp(-1.0, 1.0).acos().to_degrees();
        worst = worst.max(tilt);
        above += usize::from(tilt > 10.0);
        rows += 1;
    }
    assert!(rows > 0);
    (worst, above as f64 / rows as f64)
}

/// Every working vehicle stays within 10° of level from t = 0, at every physics step.
fn assert_level(tr: &Trajectory) {
    assert!(
        (tr.times[1] - tr.times[0] - 0.005).abs() < 1e-12,
        "not at the physics rate"
    );
    let (worst, above) = tilt_from_csv(&trajectory_csv(tr));
    eprintln!(
        "largest tilt {worst:.2}°, {:.3} % of the samples above 10°",
        100.0 * above
    );
    assert!(worst < 10.0 && above == 0.0, "tilted {worst}°");
}

/// Definition 2 recomputed from the recorded positions and ω alone, for the paper's
/// Lissajous (16 cos(ω/2), −6 sin ω, 2 cos ω) written out here: over [t_end − 20 s,
/// t_end], on `robots`: max |x − f(ω)| ≤ 0.5 m; the 1 s mean rates (ω(t) − ω(t − 1))/1
/// agree within 0.005 and are at least 0.025 in magnitude; sorted ω gaps in (0.4, 0.6).
/// Returns (max |φ|, rate spread, min |rate|, min gap, max gap).
fn definition2(tr: &Trajectory, robots: &[usize]) -> (f64, f64, f64, f64, f64) {
    let n = tr.robots;
    let t_end = *tr.times.last().unwrap();
    let k_of = |t: f64| tr.times.iter().position(|&x| (x - t).abs() < 1e-6).unwrap();
    let (mut phi, mut spread, mut slowest) = (0.0_f64, 0.0_f64, f64::INFINITY);
    let (mut gmin, mut gmax) = (f64::INFINITY, 0.0_f64);
    for k in k_of(t_end - 20.0)..tr.len() {
        let back = k_of(tr.times[k] - 1.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut w: Vec<f64> = Vec::new();
        for &i in robots {
            let s = tr.samples[k * n + i];
            let f = [16.0 * (0.5 * s.omega).cos(), -6.0 * s.omega.sin(), 2.0 * s.omega.cos()];
            for (x, fx) in s.x.iter().zip(f) {
                phi = phi.max((x - fx).abs());
            }
            let rate = s.omega - tr.samples[back * n + i].omega;
            lo = lo.min(rate);
            hi = hi.max(rate);
            slowest = slowest.min(rate.abs());
            w.push(s.omega);
        }
        spread = spread.max(hi - lo);
        w.sort_by(f64::total_cmp);
        for g in w.windows(2) {
            gmin = gmin.min(g[1] - g[0]);
            gmax = gmax.max(g[1] - g[0]);
        }
    }
    (phi, spread, slowest, gmin, gmax)
}

fn assert_platoon(tr: &Trajectory, robots: &[usize]) {
    let (phi, spread, slowest, gmin, gmax) = definition2(tr, robots);
    assert!(phi <= 0.5, "max |φ| = {phi}");
    assert!(
        spread <= 0.005 && slowest >= 0.025,
        "rates: spread {spread}, slowest {slowest}"
    );
    assert!(gmin > 0.4 && gmax < 0.6, "gaps in [{gmin}, {gmax}]");
    // claim 4 over the whole run, from the samples
    for k in 0..tr.len() {
        let mut w: Vec<f64> = robots.iter().map(|&i| tr.samples[k * tr.robots + i].omega).collect();
        w.sort_by(f64::total_cmp);
        assert!(w.windows(2).all(|g| g[1] - g[0] > 0.4), "t = {}", tr.times[k]);
    }
}

#[test]
fn tank_lissajous_converges_keeps_its_gaps_and_no_hull_touches() {
    let w = at_physics_rate("tank-lissajous3d");
    let r = run(&w, &mut |_| {}).unwrap();
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert_platoon(&r.trajectory, &(0..10).collect::<Vec<_>>());
    assert_level(&r.trajectory);
    // the program's verdict agrees with the recomputation
    assert!(m.platoon, "{:?}", m.claims);
    // the levelling loop keeps them level: tilt from the recorded roll and pitch,
    // cos(tilt) = cos(roll) cos(pitch), under 3° over the last 20 s
    let tr = &r.trajectory;
    let k0 = tr.times.iter().position(|&t| t >= 180.0 - 1e-9).unwrap();
    let worst = tr.vehicles[k0 * 10..]
        .iter()
        .map(|v| (v.attitude[0].cos() * v.attitude[1].cos()).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    assert!(worst < 3f64.to_radians(), "tilted {}°", worst.to_degrees());
    let sf = r.safety.as_ref().unwrap();
    assert_eq!(sf.contacts_total(), 0, "{:?}", sf.contacts);
    assert!(sf.min_hull_clearance_m.unwrap() > 0.0 && sf.min_wall_clearance_m.unwrap() > 0.0);
    assert_eq!(r.saturated_fraction.len(), 10);
    // same world and seed: the same run
    let again = run(&w, &mut |_| {}).unwrap();
    assert_eq!(trajectory_csv(&again.trajectory), trajectory_csv(&r.trajectory));
}

/// A broken vehicle's thrusters stop: it sinks at the speed where heave damping
/// balances its net weight, Z_w w + Z_ww w² = W − B (solved here), while the six
/// others keep their platoon, level.
#[test]
fn broken_vehicles_sink_at_their_terminal_speed_and_the_others_platoon_on() {
    let w = at_physics_rate("tank-breakdown");
    let r = run(&w, &mut |_| {}).unwrap();
    let platoon::world::Plant::Tank(t) = &w.plant else {
        panic!()
    };
    let f = &t.vehicle.file;
    let net = f.mass * f.gravity - f.water_density * f.gravity * f.volume;
    let (zl, zq) = (f.linear_damping[2], f.quadratic_damping[2]);
    let terminal = (-zl + (zl * zl + 4.0 * zq * net).sqrt()) / (2.0 * zq);
    let tr = &r.trajectory;
    let n = w.len();
    let at = |t: f64| tr.times.iter().position(|&x| (x - t).abs() < 1e-9).unwrap();
    let (k0, k1) = (at(10.0), at(30.0));
    for robot in [1, 2, 3, 4] {
        let (a, b) = (tr.samples[k0 * n + robot], tr.samples[k1 * n + robot]);
        assert!(!b.alive);
        let sink = (a.x[2] - b.x[2]) / 20.0;
        assert!(
            (sink - terminal).abs() < 0.05 * terminal,
            "robot {}: sinks at {sink} m/s, terminal {terminal} m/s",
            robot + 1
        );
    }
    // the sinking vehicles may reach the floor, and a working one may brush a broken
    // hull drifting in its way (the guidance neither senses nor avoids broken hulls):
    // every touch is a broken vehicle's, walls only on the floor plane (z = −5 m), none
    // between two working vehicles
    let sf = r.safety.as_ref().unwrap();
    let broken = |robot: usize| (2..=5).contains(&robot);
    for c in sf.contacts.iter().filter(|c| c.kind == "hull") {
        assert!(broken(c.a) || broken(c.b), "{c:?}");
    }
    for c in sf.contacts.iter().filter(|c| c.kind != "hull") {
        assert!(c.kind == "wall" && broken(c.a), "{c:?}");
        assert!((c.position_b[2] + 5.0).abs() < 1e-5, "not on the floor: {c:?}");
        // geometry, independent of the monitor: a box touching the floor has its centre
        // between half its height (level) and half its diagonal (tilted) above it
        let h = t.vehicle.file.hull;
        let above = c.position_a[2] + 5.0;
        let diag = 0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        assert!(
            above >= 0.5 * h[2] - 1e-6 && above <= diag,
            "centre {above} m above the floor: {c:?}"
        );
    }
    let m = evaluate(tr, &w.metrics, w.safety_radius, w.sensing_radius);
    assert_eq!(m.alive, vec![1, 6, 7, 8, 9, 10]);
    assert_platoon(tr, &[0, 5, 6, 7, 8, 9]);
    assert!(m.platoon, "{:?}", m.claims);
    assert_level(tr);
}

#[test]
fn bad_tank_worlds_are_refused_naming_the_field() {
    let text = std::fs::read_to_string("worlds/tank-lissajous3d.ron").unwrap();
    let cases = [
        ("size: (40.0, 20.0, 10.0)", "size: (40.0, 20.0, 0.5)", "plant.Tank.size"),
        (
            "vehicle: \"../vessels/bluerov2-heavy.ron\"",
            "vehicle: \"../vessels/none.ron\"",
            "none.ron",
        ),
        // the pools' rate check (issue 23): 25 Hz is no whole multiple of the guidance's
        // 10 Hz; 15 Hz is also below the sampling rate, 20 Hz
        ("physics_hz: 200.0", "physics_hz: 25.0", "plant.Tank.guidance_hz"),
        ("physics_hz: 200.0", "physics_hz: 15.0", "time.sample_rate_hz"),
        ("rate: 0.05", "rate: 0.01", "metrics.min_speed"),
        ("rate_window_s: 1.0", "rate_window_s: 25.0", "metrics.rate_window_s"),
        ("rate_window_s: 1.0", "rate_window_s: -1.0", "metrics.rate_window_s"),
        (
            "mocap:",
            "currents: [DepthShear(base: (0.1, 0.0), per_metre: (NaN, 0.0))], mocap:",
            "plant.Tank.currents[0]",
        ),
    ];
    for (from, to, field) in cases {
        assert!(text.contains(from), "{from}");
        let e = LoadOptions::new()
            .check(false)
            .parse(&text.replace(from, to), Path::new("worlds/t.ron"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{to}: {e}");
    }
}

/// In water sheared with depth (0.06–0.14 m/s over the path's depths) the vehicles
/// still form the platoon, with no hull touch.
#[test]
fn a_depth_sheared_current_leaves_the_platoon() {
    let w = at_physics_rate("tank-depth-shear");
    let r = run(&w, &mut |_| {}).unwrap();
    assert_platoon(&r.trajectory, &(0..10).collect::<Vec<_>>());
    assert_eq!(r.safety.as_ref().unwrap().contacts_total(), 0);
    assert_level(&r.trajectory);
}

/// The second start and the uniform current: platoons, level at every physics step.
#[test]
fn the_second_start_and_the_current_platoon_level() {
    for name in ["tank-lissajous3d-b", "tank-disturbance"] {
        let w = at_physics_rate(name);
        let r = run(&w, &mut |_| {}).unwrap();
        assert_platoon(&r.trajectory, &(0..10).collect::<Vec<_>>());
        assert_level(&r.trajectory);
    }
}

/// One rate check for pools and tanks (issue 23): a tank world that records faster than
/// its physics steps is refused, naming the field, as a pool world is.
#[test]
fn sampling_faster_than_the_physics_is_refused() {
    let path = "worlds/tank-lissajous3d.ron";
    let text = std::fs::read_to_string(path).unwrap();
    let from = "time: (t_end: 200.0)";
    assert!(text.contains(from), "{path}");
    let text = text.replace(from, "time: (t_end: 200.0, sample_rate_hz: 400.0)");
    let e = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new(path))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("time.sample_rate_hz") && e.contains("a tank world records at most once per physics step"),
        "{e}"
    );
}
