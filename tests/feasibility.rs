//! Feasibility in `platoon check` (issue 11, issue 12): the path's demand against the
//! steady envelope of the vessel or vehicle, decided by computations written here
//! (the model's steady equations, an RK4 of the model, the path's own formula).

use platoon::vessel::{Vehicle, Vessel};
use platoon::world::Plant;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn huster() -> Vessel {
    Vessel::load(
        &Path::new(ROOT).join("vessels/huster-0.3.ron"),
        None,
        Path::new("w.ron"),
    )
    .unwrap()
}

/// `platoon check --json` of a world written from `base` with `edits` applied, the
/// vessel paths made absolute; (exit code, the assessment).
fn check(base: &str, edits: &[(&str, &str)]) -> (Option<i32>, serde_json::Value) {
    let mut text = std::fs::read_to_string(Path::new(ROOT).join("worlds").join(base)).unwrap();
    for (a, b) in edits {
        assert!(text.contains(a), "test bug: {a} not in {base}");
        text = text.replace(a, b);
    }
    let text = text.replace("\"../vessels/", &format!("\"{ROOT}/vessels/"));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("w.ron");
    std::fs::write(&file, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(["check", "--json"])
        .arg(&file)
        .output()
        .unwrap();
    let json =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    (out.status.code(), json)
}

fn warnings(a: &serde_json::Value) -> Vec<String> {
    a["facts"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The paper's lemniscate a₀ (cos ω, sin ω cos ω)/(1 + 0.3 sin²ω), and its speed and
/// signed curvature by central differences of positions (independent of the path code).
fn lemniscate(a0: f64, w: f64) -> [f64; 2] {
    let d = 1.0 + 0.3 * w.sin().powi(2);
    [a0 * w.cos() / d, a0 * w.sin() * w.cos() / d]
}

fn speed_and_curvature(a0: f64, w: f64) -> (f64, f64) {
    let h = 1e-4;
    let (p, c, m) = (lemniscate(a0, w + h), lemniscate(a0, w), lemniscate(a0, w - h));
    let d1 = [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)];
    let d2 = [
        (p[0] - 2.0 * c[0] + m[0]) / (h * h),
        (p[1] - 2.0 * c[1] + m[1]) / (h * h),
    ];
    let s = d1[0].hypot(d1[1]);
    (s, (d1[0] * d2[1] - d1[1] * d2[0]) / s.powi(3))
}

/// The model's steady turn at surge u and yaw rate r, solved here: v = l₇ u r/(−l₆),
/// τ₁ = (−l₁u − l₂vr)/l₃, τ₂ = −l₄r/l₅, motors τ₁/2 ∓ τ₂/(2b); returns the larger
/// fraction of a limit either motor uses.
fn usage_at_surge(v: &Vessel, u: f64, r: f64) -> f64 {
    let l = v.model();
    let t = &v.file.thrusters;
    let sway = l.l7 * u * r / -l.l6;
    let tau1 = (-l.l1 * u - l.l2 * sway * r) / l.l3;
    let tau2 = -l.l4 * r / l.l5;
    let motors = [
        0.5 * tau1 - 0.5 * tau2 / t.lateral_offset,
        0.5 * tau1 + 0.5 * tau2 / t.lateral_offset,
    ];
    motors
        .iter()
        .map(|&m| if m >= 0.0 { m / t.max_thrust } else { m / t.min_thrust })
        .fold(0.0, f64::max)
}

/// [`usage_at_surge`] at speed V through the water: u √(1 + (l₇r/l₆)²) = V.
fn usage_of_turn(v: &Vessel, speed: f64, r: f64) -> f64 {
    let l = v.model();
    let k = l.l7 * r / -l.l6;
    usage_at_surge(v, speed / (1.0 + k * k).sqrt(), r)
}

#[test]
fn check_flags_the_small_lemniscate_and_passes_the_circle() {
    // The 0.4 m lemniscate: its lobes turn on 0.111 m, tighter than half the 0.30 m hull.
    let (code, a) = check("pool-lemniscate.ron", &[("scale: 0.8", "scale: 0.4")]);
    assert_eq!(code, Some(0), "a warning, not an invalid world");
    let f = &a["facts"]["feasibility"];
    let r_min = (0..20000)
        .map(|k| {
            1.0 / speed_and_curvature(0.4, k as f64 * std::f64::consts::TAU / 20000.0)
                .1
                .abs()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        (num(&f["min_radius_m"]) - r_min).abs() < 1e-3 * r_min,
        "{} vs {r_min}",
        f["min_radius_m"]
    );
    assert!((num(&f["hull_half_length_m"]) - 0.15).abs() < 1e-12);
    assert!(r_min < 0.15);
    let w = warnings(&a);
    assert!(w.iter().any(|m| m.contains("radius of curvature")), "{w:?}");
    // at ω̇ = 1 the yaw rate κ|f′| does not depend on the scale: the thrust envelope
    // alone would pass it (the run follows it to 0.05 m); the geometry flags it
    assert!(f["feasible"].as_bool().unwrap());

    // The 0.8 m circle at ω̇ = 1: 0.8 m/s turning at 1 rad/s everywhere.
    let (code, a) = check("pool-circle.ron", &[]);
    assert_eq!(code, Some(0));
    let f = &a["facts"]["feasibility"];
    assert!(f["feasible"].as_bool().unwrap(), "{f}");
    assert!(warnings(&a)
        .iter()
        .all(|m| !m.contains("asks for more") && !m.contains("radius")));
    assert!((num(&f["max_speed_m_s"]) - 0.8).abs() < 1e-9 && (num(&f["max_yaw_rate_rad_s"]) - 1.0).abs() < 1e-9);
    // what binds: the tracker's 1.2 m/s over the 0.8 asked, if the thrust allows 1.5×
    let v = huster();
    assert!(usage_of_turn(&v, 1.2, 1.5) < 1.0);
    assert!((num(&f["worst"]["capacity"]) - 1.5).abs() < 1e-9, "{f}");
    assert_eq!(f["worst"]["limited_by"], "tracker speed cap");
}

#[test]
fn the_paper_lemniscate_fits_the_default_vessel_and_not_the_old_one() {
    // Independent: the largest thrust usage over the path at ω̇ = 1, from the path's
    // formula and the model's steady equations here, against the check's worst point.
    let worst_usage = |v: &Vessel| {
        (0..4096)
            .map(|k| {
                let (s, kappa) = speed_and_curvature(0.8, k as f64 * std::f64::consts::TAU / 4096.0);
                usage_of_turn(v, s, kappa * s)
            })
            .fold(0.0, f64::max)
    };
    let v = huster();
    let (_, a) = check("pool-lemniscate.ron", &[]);
    let f = &a["facts"]["feasibility"];
    assert!(f["feasible"].as_bool().unwrap(), "{f}");
    let u = worst_usage(&v);
    println!(
        "default vessel: worst thrust usage {u:.4}, check's {}",
        f["worst"]["thrust_usage"]
    );
    assert!(u < 1.0 && (num(&f["worst"]["thrust_usage"]) - u).abs() < 0.01 * u);
    // the tracker's 3 rad/s cap over the lobes' 2.68 rad/s binds first
    assert_eq!(f["worst"]["limited_by"], "tracker yaw-rate cap");
    assert!(
        (num(&f["margin"]) - (3.0 / 2.680363 - 1.0)).abs() < 1e-4,
        "{}",
        f["margin"]
    );

    // the vessel before issue 11: 1.0 N ahead, 0.5 N astern, m22 = 1.8 kg
    let old = "vessel_overrides: (model: (l1: -1.0, l2: 1.636, l3: 0.909, l4: -1.25, l5: 76.9, l6: -3.333, l7: -0.611), thrusters: (lateral_offset: 0.045, min_thrust: -0.5, max_thrust: 1.0, time_constant: 0.05)),\n        size:";
    let (code, a) = check("pool-lemniscate.ron", &[("size:", old)]);
    assert_eq!(code, Some(0));
    let f = &a["facts"]["feasibility"];
    assert!(!f["feasible"].as_bool().unwrap(), "{f}");
    assert_eq!(f["worst"]["limited_by"], "thrust");
    let mut ov = v.clone();
    ov.file.model = platoon::vessel::Model {
        l1: -1.0,
        l2: 1.636,
        l3: 0.909,
        l4: -1.25,
        l5: 76.9,
        l6: -3.333,
        l7: -0.611,
    };
    ov.file.thrusters.min_thrust = -0.5;
    ov.file.thrusters.max_thrust = 1.0;
    let u = worst_usage(&ov);
    assert!(
        u > 1.0 && (num(&f["worst"]["thrust_usage"]) - u).abs() < 0.01 * u,
        "{u} vs {}",
        f["worst"]["thrust_usage"]
    );
    assert!(warnings(&a).iter().any(|m| m.contains("asks for more than HUSTER-0.3")));
}

/// RK4 of the model u̇ = l₁u + l₂vr + l₃τ₁, v̇ = l₆v + l₇ur, ṙ = l₄r + l₅τ₂ from rest
/// with (τ₁, τ₂) held, for `t_end` s at 1 ms; returns (u, v, r) at the end.
fn rk4_held(v: &Vessel, tau: [f64; 2], t_end: f64) -> [f64; 3] {
    let l = v.model();
    let f = |s: [f64; 3]| {
        [
            l.l1 * s[0] + l.l2 * s[1] * s[2] + l.l3 * tau[0],
            l.l6 * s[1] + l.l7 * s[0] * s[2],
            l.l4 * s[2] + l.l5 * tau[1],
        ]
    };
    let h = 1e-3;
    let mut s = [0.0; 3];
    for _ in 0..(t_end / h) as usize {
        let add = |a: [f64; 3], b: [f64; 3], k: f64| [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]];
        let k1 = f(s);
        let k2 = f(add(s, k1, 0.5 * h));
        let k3 = f(add(s, k2, 0.5 * h));
        let k4 = f(add(s, k3, h));
        for j in 0..3 {
            s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    s
}

#[test]
fn the_steady_turn_envelope_agrees_with_an_rk4_of_the_model_at_the_thrust_limits() {
    let v = huster();
    let t = v.file.thrusters;
    for u in [0.2, 0.4, 0.6, 0.8, 1.0] {
        let turn = v.max_turn_rate(u).unwrap();
        // one motor on its limit
        let on_limit = turn
            .thrust
            .iter()
            .any(|&x| (x - t.max_thrust).abs() < 1e-9 || (x - t.min_thrust).abs() < 1e-9);
        assert!(on_limit, "u = {u}: {:?}", turn.thrust);
        // the motors held at those thrusts: (τ₁, τ₂) = (T_L + T_R, (T_R − T_L) b)
        let tau = [
            turn.thrust[0] + turn.thrust[1],
            (turn.thrust[1] - turn.thrust[0]) * t.lateral_offset,
        ];
        let s = rk4_held(&v, tau, 40.0);
        println!(
            "u = {u}: envelope r = {:.4} rad/s, v = {:.4} m/s; RK4 u = {:.4}, v = {:.4}, r = {:.4}",
            turn.yaw_rate, turn.sway, s[0], s[1], s[2]
        );
        for (got, want) in [(s[0], u), (s[1], turn.sway), (s[2], turn.yaw_rate)] {
            assert!(
                (got - want).abs() < 0.01 * want.abs(),
                "u = {u}: RK4 {got} vs envelope {want}"
            );
        }
        // a faster turn at that surge needs more than the motors give (solved here)
        assert!((usage_at_surge(&v, u, turn.yaw_rate) - 1.0).abs() < 1e-9);
        assert!(usage_at_surge(&v, u, 1.01 * turn.yaw_rate) > 1.0);
    }
    // the demand: a steady turn above 2.7 rad/s at 0.6 m/s, with margin
    let at = v.max_turn_rate(0.6).unwrap();
    assert!(at.yaw_rate > 1.2 * 2.7, "{}", at.yaw_rate);
    // straight-line top speed: l₁u + l₃ 2T_max = 0
    let s = rk4_held(&v, [2.0 * t.max_thrust, 0.0], 40.0);
    assert!((s[0] - v.max_steady_surge()).abs() < 0.01 * s[0]);
}

#[test]
fn a_tank_world_at_rate_1_is_flagged_and_the_shipped_rate_passes() {
    // Independent: the Lissajous (16 cos(ω/2), 6 cos(ω + π/2), 2 cos ω) is fastest at
    // ω = π, |f′| = |(−8, 6, 0)| = 10; the BlueROV2 Heavy's largest steady surge is the
    // root of 13.7 u + 141 u² = X_max with X_max = 4 cos 45° · 40.2 N (the four vectored
    // thrusters, the two pushing astern at their reverse limit).
    let x_max = 4.0 * std::f64::consts::FRAC_1_SQRT_2 * 40.2;
    let u_max = (-13.7 + (13.7f64 * 13.7 + 4.0 * 141.0 * x_max).sqrt()) / (2.0 * 141.0);
    let (code, a) = check("tank-lissajous3d.ron", &[]);
    assert_eq!(code, Some(0));
    let f = &a["facts"]["feasibility"];
    assert!((num(&f["max_speed_m_s"]) - 0.5).abs() < 1e-6, "{f}");
    assert!(
        (num(&f["envelope"]["max_steady_speed_m_s"]) - u_max).abs() < 1e-3 * u_max,
        "{} vs {u_max}",
        f["envelope"]
    );
    assert!(f["feasible"].as_bool().unwrap(), "{f}");
    assert!(warnings(&a).iter().all(|m| !m.contains("asks for more")));

    let (code, a) = check("tank-lissajous3d.ron", &[("rate: 0.05", "rate: 1.0")]);
    assert_eq!(code, Some(0), "a warning only");
    let f = &a["facts"]["feasibility"];
    assert!((num(&f["max_speed_m_s"]) - 10.0).abs() < 1e-4, "{f}");
    assert!(!f["feasible"].as_bool().unwrap(), "{f}");
    // 10 m/s of surge is far beyond u_max and the tracker's 0.7 m/s cap (below u_max):
    // the path fits at ν = 0.7/10
    assert!(0.7 < u_max);
    let nu_fits = num(&f["worst"]["capacity"]);
    assert!((nu_fits - 0.07).abs() < 1e-3 * 0.07, "{nu_fits} vs 0.07");
    assert_eq!(f["worst"]["limited_by"], "tracker speed cap");
    assert!(warnings(&a)
        .iter()
        .any(|m| m.contains("asks for more than BlueROV2 Heavy")));
    // the same computation through the library
    let w = platoon::LoadOptions::new()
        .check(false)
        .load(&Path::new(ROOT).join("worlds/tank-lissajous3d.ron"))
        .unwrap();
    let Plant::Tank(t) = &w.plant else { panic!() };
    let veh: &Vehicle = &t.vehicle;
    assert!((veh.max_steady_surge() - u_max).abs() < 1e-3 * u_max);
}

/// A vehicle file whose tracker caps exceed its steady envelope (the fastest steady
/// speed, u_max as above, and yaw rate on the spot) is warned about by `check`, naming
/// the file and the field; the shipped file's caps are inside it and get no warning.
#[test]
fn tracker_caps_above_the_steady_envelope_are_warned_about() {
    let (_, a) = check("tank-lissajous3d.ron", &[]);
    assert!(
        warnings(&a).iter().all(|m| !m.contains("tracker.max")),
        "{:?}",
        warnings(&a)
    );
    let x_max = 4.0 * std::f64::consts::FRAC_1_SQRT_2 * 40.2;
    let u_max = (-13.7 + (13.7f64 * 13.7 + 4.0 * 141.0 * x_max).sqrt()) / (2.0 * 141.0);
    let dir = tempfile::tempdir().unwrap();
    let vessel = std::fs::read_to_string(Path::new(ROOT).join("vessels/bluerov2-heavy.ron")).unwrap();
    for (from, to, field) in [
        ("max_speed: 0.7", "max_speed: 1.0", "tracker.max_speed"),
        ("max_yaw_rate: 1.0", "max_yaw_rate: 9.0", "tracker.max_yaw_rate"),
    ] {
        assert!(vessel.contains(from));
        let file = dir.path().join("fast.ron");
        std::fs::write(&file, vessel.replace(from, to)).unwrap();
        let (code, a) = check(
            "tank-lissajous3d.ron",
            &[(
                "\"../vessels/bluerov2-heavy.ron\"",
                &format!("{:?}", file.display().to_string()),
            )],
        );
        assert_eq!(code, Some(0), "a warning only");
        let w = warnings(&a);
        let hit: Vec<&String> = w.iter().filter(|m| m.contains(field)).collect();
        assert_eq!(hit.len(), 1, "{w:?}");
        assert!(hit[0].contains("fast.ron"), "{}", hit[0]);
        if field == "tracker.max_speed" {
            assert!(hit[0].contains(&format!("{:.4}", u_max)), "{} vs {u_max}", hit[0]);
        }
    }
}
