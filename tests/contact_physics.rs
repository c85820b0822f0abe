//! Contact physics of the pool, measured with the exact clearance (not Rapier's own
//! contact data): a head-on impact keeps penetration to millimetres and exchanges
//! momentum as the restitution implies; a hull pressed against a wall by a current for
//! 60 s stays outside it.

use platoon::engine::{PoolPhysics, HULL_RESTITUTION};
use platoon::safety::{hull_clearance, HullPose, HullShape, SafetyMonitor, Walls};
use platoon::vessel::Current;
use platoon::vessel::Vessel;
use std::path::Path;

fn vessel() -> Vessel {
    Vessel::load(Path::new("vessels/huster-0.3.ron"), None, Path::new("w.ron")).unwrap()
}

fn prism(v: &Vessel) -> HullShape {
    HullShape::prism(&v.outline, &v.file.hull).unwrap()
}

fn pose(p: &PoolPhysics, i: usize) -> HullPose {
    let s = p.state(i);
    HullPose::planar(s.pos[0], s.pos[1], s.psi)
}

#[test]
fn head_on_impact_keeps_penetration_small_and_obeys_restitution() {
    // no hydrodynamics: no damping (l1 = l4 = l6 = 0), no added-mass coupling (l2 = 1,
    // l7 = −1: m11 = m22), no thrust. Between the hulls only the contact acts, so momentum
    // must be conserved and the relative speed reversed to e times itself
    let mut v = vessel();
    v.file.model.l1 = 0.0;
    v.file.model.l4 = 0.0;
    v.file.model.l6 = 0.0;
    v.file.model.l2 = 1.0;
    v.file.model.l7 = -1.0;
    let h = prism(&v);
    for v0 in [0.3, 0.6, 1.2] {
        let dt = 1.0 / 200.0;
        let mut p = PoolPhysics::new(
            [40.0, 40.0],
            [0.0, 0.0],
            dt,
            vec![],
            vec![(v.clone(), [-0.3, 0.0, 0.0]), (v.clone(), [0.3, 0.0, 0.0])],
        );
        p.set_velocity(0, [v0, 0.0], 0.0);
        let mut deepest = f64::INFINITY;
        let mut touched = false;
        // nothing acts before the contact, so the speeds before it are the initial ones
        // (Rapier's speculative contact starts to act a step or two before the touch)
        let before = (p.state(0).vel[0], p.state(1).vel[0]);
        for _ in 0..800 {
            let c = hull_clearance(&h, &pose(&p, 0), &pose(&p, 1)).unwrap();
            deepest = deepest.min(c);
            // Rapier stops f32 bodies at a clearance of order its position resolution
            touched |= c <= 1e-6;
            p.step(&[(0.0, 0.0), (0.0, 0.0)]);
        }
        assert!(touched, "v0 = {v0}: the hulls never touched (closest {deepest})");
        let (a0, b0) = before;
        let (a1, b1) = (p.state(0).vel[0], p.state(1).vel[0]);
        let e = (b1 - a1) / (a0 - b0);
        println!(
            "v0 = {v0} m/s: deepest penetration {:.3} mm; after: {a1:.4}, {b1:.4} m/s; restitution {e:.3}; yaw rates {:.2e} {:.2e}",
            -1e3 * deepest,
            p.state(0).r,
            p.state(1).r
        );
        assert!(-deepest < 1e-3, "v0 = {v0}: penetration {deepest}");
        assert!(
            ((a1 + b1) - (a0 + b0)).abs() < 1e-3 * v0,
            "momentum {} → {}",
            a0 + b0,
            a1 + b1
        );
        assert!((e - HULL_RESTITUTION).abs() < 0.05, "v0 = {v0}: restitution {e}");
    }
}

#[test]
fn a_current_presses_a_hull_against_a_wall_for_a_minute() {
    // 0.3 m/s toward the wall x = 2 of a 4 m pool: the drag through the water pushes the
    // hull on the wall with m·|l1|·0.3 ≈ 0.3 N the whole time
    let v = vessel();
    let h = prism(&v);
    let dt = 1.0 / 200.0;
    let mut p = PoolPhysics::new(
        [4.0, 4.0],
        [0.0, 0.0],
        dt,
        vec![Current::Uniform([0.3, 0.0])],
        vec![(v.clone(), [1.5, 0.0, 0.3])],
    );
    let mut min_wall = f64::INFINITY;
    let mut pressed = 0.0;
    let steps = (60.0 / dt) as usize;
    // the monitor as pool runs use it: f32 resolution of a 4 m pool
    let mut monitor = SafetyMonitor::new(
        h.clone(),
        Some(Walls {
            lo: [-2.0; 2],
            hi: [2.0; 2],
            floor_surface: None,
        }),
        0.7,
        0.0,
        0.02,
        0.5,
    )
    .with_resolution(4.0 * f32::EPSILON as f64 * 2.0);
    for k in 0..steps {
        p.step(&[(0.0, 0.0)]);
        let st = p.state(0);
        monitor.tick(k as f64 * dt, &[pose(&p, 0)], &[[st.vel[0], st.vel[1], 0.0]], &[0.0]);
        // exact clearance to the wall x = 2 from the hull's corners (its outline)
        let s = p.state(0);
        let (sn, cs) = s.psi.sin_cos();
        let x_max = v
            .outline
            .iter()
            .map(|q| s.pos[0] + cs * q[0] - sn * q[1])
            .fold(f64::NEG_INFINITY, f64::max);
        let c = 2.0 - x_max;
        min_wall = min_wall.min(c);
        if c < 1e-3 {
            pressed += dt;
        }
    }
    let _ = h;
    println!(
        "pressed for {pressed:.1} s; deepest wall penetration {:.3} mm",
        -1e3 * min_wall.min(0.0)
    );
    assert!(
        pressed > 50.0,
        "the current should hold the hull on the wall: {pressed} s"
    );
    assert!(min_wall > -2e-3, "wall penetration {min_wall}");
}

#[test]
fn impacts_see_the_rigid_mass_not_the_added_mass() {
    // Bow of A into the side of B. Rapier's bodies carry the rigid mass m = 1 kg, so the
    // impact splits momentum 1 : 1, whereas the water would add m11 − m = 0.1 kg to A's
    // surge and m22 − m = 0.8 kg to B's sway (README, "Contacts"). The model holds again
    // from the next step on; this measures what the impact itself does.
    let mut v = vessel();
    let l = v.file.model;
    let (m11, m22) = (1.0 / l.l3, l.l2 / l.l3);
    v.file.model.l1 = 0.0;
    v.file.model.l4 = 0.0;
    v.file.model.l6 = 0.0;
    v.file.model.l2 = 1.0;
    v.file.model.l7 = -1.0;
    let dt = 1.0 / 200.0;
    let v0 = 0.6;
    let mut p = PoolPhysics::new(
        [40.0, 40.0],
        [0.0, 0.0],
        dt,
        vec![],
        vec![
            (v.clone(), [-0.3, 0.0, 0.0]),
            (v.clone(), [0.0, 0.0, std::f64::consts::FRAC_PI_2]),
        ],
    );
    p.set_velocity(0, [v0, 0.0], 0.0);
    for _ in 0..200 {
        p.step(&[(0.0, 0.0), (0.0, 0.0)]);
    }
    let e = HULL_RESTITUTION;
    let split = |ma: f64, mb: f64| ((ma - e * mb) / (ma + mb) * v0, (1.0 + e) * ma / (ma + mb) * v0);
    let (ra, rb) = split(v.file.mass, v.file.mass);
    let (wa, wb) = split(m11, m22);
    let (a1, b1) = (p.state(0).vel[0], p.state(1).vel[0]);
    println!(
        "bow into side at {v0} m/s: Rapier {a1:.3}, {b1:.3} m/s; rigid-mass prediction {ra:.3}, {rb:.3}; \
         with added mass {wa:.3}, {wb:.3}"
    );
    assert!((a1 - ra).abs() < 0.05 * v0 && (b1 - rb).abs() < 0.05 * v0);
}
