//! Hull clearance: parry distances against closed forms, the clearance r guarantees on
//! the circle, and contacts found exactly where the geometry forces them.

use platoon::safety::{guaranteed_clearance, hull_distance, HullPose, HullShape};
use platoon::vessel::Hull;
use platoon::{evaluate, load_world, run, LoadOptions, Path};
use std::path::Path as FsPath;
use std::process::Command;

const L: f64 = 0.3;
const W: f64 = 0.12;
const H: f64 = 0.06;

fn hull() -> HullShape {
    HullShape::new(&Hull::Box {
        length: L,
        width: W,
        height: H,
    })
    .unwrap()
}

fn d(a: HullPose, b: HullPose) -> f64 {
    hull_distance(&hull(), &a, &b)
}

#[test]
fn box_distances_match_closed_forms() {
    let h = hull();
    let o = HullPose::planar(0.0, 0.0, 0.0);
    // separated along x (end to end), y (side by side), z (stacked)
    assert!((d(o, HullPose::planar(1.0, 0.0, 0.0)) - (1.0 - L)).abs() < 1e-6);
    assert!((d(o, HullPose::planar(0.0, 0.5, 0.0)) - (0.5 - W)).abs() < 1e-6);
    let up = HullPose {
        p: [0.0, 0.0, 0.2],
        q: o.q,
    };
    assert!((hull_distance(&h, &o, &up) - (0.2 - H)).abs() < 1e-6);
    // parallel but offset diagonally: corner to corner
    let (dx, dy) = (0.5, 0.3);
    let expect = ((dx - L).powi(2) + (dy - W).powi(2)).sqrt();
    assert!((d(o, HullPose::planar(dx, dy, 0.0)) - expect).abs() < 1e-6);
    // touching end to end, and overlapping
    assert!(d(o, HullPose::planar(L, 0.0, 0.0)).abs() < 1e-6);
    // overlapping boxes at one height: lifting one by its height H separates them, and
    // no in-plane move as short does (the overlap is 0.2 m along x), so the depth is H
    assert!((d(o, HullPose::planar(0.1, 0.02, 0.3)) + H).abs() < 1e-9);
    // rotated by 90°: the other's end (half-width W/2 across) faces this one's side
    let x = 0.4;
    assert!((d(o, HullPose::planar(x, 0.0, std::f64::consts::FRAC_PI_2)) - (x - L / 2.0 - W / 2.0)).abs() < 1e-6);
    // rotated by θ = 10°, ahead on the axis: its rear corner (−L/2, W/2) comes nearest, at
    // x − (L/2) cos θ − (W/2) sin θ, with |y| = |−(L/2) sin θ + (W/2) cos θ| ≤ W/2 facing our end
    let (x, th) = (0.6, 10f64.to_radians());
    let corner = x - 0.5 * L * th.cos() - 0.5 * W * th.sin();
    assert!((-0.5 * L * th.sin() + 0.5 * W * th.cos()).abs() <= W / 2.0);
    assert!((d(o, HullPose::planar(x, 0.0, th)) - (corner - L / 2.0)).abs() < 1e-6);
    // far from the origin: shapes are posed relative to one hull
    let far = 1.0e4;
    assert!((d(HullPose::planar(far, far, 0.0), HullPose::planar(far + 1.0, far, 0.0)) - (1.0 - L)).abs() < 1e-5);
}

#[test]
fn on_the_circle_r_guarantees_the_chord_less_the_hull() {
    // Hulls tangent to a circle of radius ρ at ω and ω + r: the inner front corner of one
    // faces the inner rear corner of the other across the chord, so the clearance is
    // 2ρ sin(r/2) − L cos(r/2) − W sin(r/2).
    for (rho, r) in [(0.8, 0.7), (2.0, 0.4), (1.5, 0.5)] {
        let p = Path::Circle {
            radius: rho,
            center: [0.0, 0.0],
            period: 2.0 * std::f64::consts::PI,
        };
        let (c, _, spacing) = guaranteed_clearance(&p, 2, &hull(), r, 2.0 * r);
        let expect = 2.0 * rho * (r / 2.0).sin() - L * (r / 2.0).cos() - W * (r / 2.0).sin();
        assert!((c - expect).abs() < 1e-5, "ρ = {rho}, r = {r}: {c} vs {expect}");
        assert!((spacing - r).abs() < 1e-12);
    }
}

fn safety_of(name: &str) -> platoon::safety::SafetyReport {
    let w = load_world(FsPath::new(&format!("worlds/{name}.ron")), None).unwrap();
    run(&w, &mut |_| {}).unwrap().safety.unwrap()
}

#[test]
fn contact_worlds_show_contacts() {
    let s = safety_of("contact-crossing");
    assert!(s.hull_contacts >= 1, "{s:?}");
    // the two vessels were π apart in ω: virtually safe, physically touching
    assert!(s.virtual_safe_physically_unsafe >= 1);
    let s = safety_of("contact-self-intersection");
    assert!(s.hull_contacts >= 3, "{s:?}");
    assert!(s.contacts.iter().all(|c| (c.a, c.b) == (1, 5)), "{:?}", s.contacts);
    assert!(s.virtual_safe_physically_unsafe >= 1);
    let s = safety_of("contact-drifting-wreck");
    assert!(
        s.contacts
            .iter()
            .any(|c| c.kind == "hull" && (c.a == 3 || c.b == 3) && c.start > 1.0),
        "{:?}",
        s.contacts
    );
}

#[test]
fn a_world_built_to_be_safe_has_no_contact() {
    // si-circle with hulls: r = 0.7 on the 0.8 m circle guarantees 0.226 m between hulls
    // on the path, and the robots' transients stay apart.
    let text = std::fs::read_to_string("worlds/si-circle.ron").unwrap().replace(
        "    time: (t_end: 60.0),",
        "    time: (t_end: 60.0),\n    safety: (hull: Vessel(\"../vessels/huster-0.3.ron\"), margin: 0.05),",
    );
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, FsPath::new("worlds/si-circle.ron"))
        .unwrap();
    let r = run(&w, &mut |_| {}).unwrap();
    let s = r.safety.unwrap();
    assert_eq!(s.hull_contacts, 0);
    assert_eq!(s.virtual_safe_physically_unsafe, 0);
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert!(m.platoon);
    assert!(s.min_hull_clearance_m.unwrap() > 0.05);
    // at the end the robots sit on the circle, hulls along the tangent, ω-adjacent pairs
    // Δ apart: the chord less the hull, 2ρ sin(Δ/2) − L cos(Δ/2) − W sin(Δ/2), which at
    // Δ = r is the 0.2257 m that r guarantees
    let rho = 0.8;
    let chord = |g: f64| 2.0 * rho * (g / 2.0).sin() - L * (g / 2.0).cos() - W * (g / 2.0).sin();
    assert!((chord(0.7) - 0.2257).abs() < 1e-4);
    let last = r.trajectory.at(r.trajectory.len() - 1);
    let mut order: Vec<usize> = (0..last.len()).collect();
    order.sort_by(|&a, &b| last[a].omega.total_cmp(&last[b].omega));
    let pose = |i: usize| {
        let p = w.path.eval(last[i].omega);
        HullPose::planar(last[i].x[0], last[i].x[1], p.df[1].atan2(p.df[0]))
    };
    for k in 0..order.len() - 1 {
        let (a, b) = (order[k], order[k + 1]);
        let gap = last[b].omega - last[a].omega;
        let measured = d(pose(a), pose(b));
        assert!(
            (measured - chord(gap)).abs() < 2e-3 && measured >= chord(0.7) - 2e-3,
            "robots {} and {}: gap {gap}, clearance {measured} vs {}",
            a + 1,
            b + 1,
            chord(gap)
        );
    }
}

#[test]
fn fail_on_contact_exits_3_and_writes_contacts_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args([
            "run",
            "worlds/contact-self-intersection.ron",
            "--quiet",
            "--fail-on-contact",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let csv = std::fs::read_to_string(dir.path().join("contacts.csv")).unwrap();
    assert!(csv.starts_with("kind,a,b,start,end,min_clearance_m"));
    assert!(csv.lines().count() >= 4);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    for k in [
        "min_hull_clearance_m",
        "min_wall_clearance_m",
        "hull_contacts",
        "wall_contacts",
        "virtual_safe_physically_unsafe",
    ] {
        assert!(json["safety"].get(k).is_some(), "safety.{k}");
    }
    let ok = Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(["run", "worlds/pool-circle.ron", "--quiet", "--fail-on-contact"])
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0));
}

#[test]
fn check_warns_about_a_crossing_the_platoon_can_reach() {
    let out = Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(["check", "worlds/contact-self-intersection.ron"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("self-intersection at (0.0000, 0.0000"), "{text}");
    assert!(text.contains("warning: the path crosses itself"), "{text}");
    let out = Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(["check", "worlds/pool-circle.ron"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("hull clearance guaranteed by r: 0.2257"), "{text}");
    assert!(!text.contains("warning"));
}
