//! The thrust-level barrier filter (`safety_filter: Barrier(level: Thrust)`, issue 19's
//! experiment): it keeps the paper's lemniscate free of hull contacts, lets the platoon
//! form and leaves it alone once formed; it keeps basin-100 free of hull contacts; its
//! settings are refused where they mean nothing.

use platoon::{evaluate, run, LoadOptions, World};
use std::path::Path;

fn world(file: &str, filter: &str) -> platoon::Result<World> {
    let text = std::fs::read_to_string(file).unwrap();
    let i = text.rfind(')').unwrap();
    let text = format!(
        "{},\n    safety_filter: {filter},\n)\n",
        text[..i].trim_end().trim_end_matches(',')
    );
    LoadOptions::new().check(false).parse(&text, Path::new(file))
}

#[test]
fn lemniscate_without_contacts_and_with_its_platoon() {
    let w = world("worlds/pool-lemniscate.ron", "Barrier(level: Thrust)").unwrap();
    assert!(w.thrust_barrier.is_some());
    let r = run(&w, &mut |_| {}).unwrap();
    let s = r.safety.as_ref().unwrap();
    assert_eq!(s.hull_contacts, 0, "{:?}", s.contacts);
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert!(m.platoon);
    let b = r.barrier.as_ref().unwrap();
    assert!(b.thrust.is_some());
    assert_eq!(b.ticks, 12000, "one tick per physics step");
    let t_conv = m.convergence_time_s.unwrap();
    // left alone once formed: no step after convergence changed a wrench
    assert!(b.series.iter().filter(|e| e.t >= t_conv).all(|e| e.active == 0));
    assert!(b.active_ticks > 0, "it did act during the approach");
}

#[test]
fn thrust_settings_refused_elsewhere() {
    for (file, filter, field) in [
        (
            "worlds/pool-lemniscate.ron",
            "Barrier(level: Velocity, brake: 2.0)",
            "brake",
        ),
        (
            "worlds/pool-lemniscate.ron",
            "Barrier(level: Velocity, bound: Capsule)",
            "bound",
        ),
        ("worlds/pool-lemniscate.ron", "Barrier(look_ahead: 0.1)", "look_ahead"),
        ("worlds/tank-breakdown.ron", "Barrier(brake: 2.0)", "brake"),
        (
            "worlds/pool-lemniscate.ron",
            "Barrier(level: Thrust, look_ahead: 0.1)",
            "look_ahead",
        ),
        ("worlds/tank-breakdown.ron", "Barrier(level: Thrust)", "level"),
    ] {
        let e = world(file, filter)
            .err()
            .unwrap_or_else(|| panic!("{filter} accepted in {file}"));
        assert!(e.to_string().contains(field), "{filter}: {e}");
    }
}

#[test]
fn thrust_level_is_the_pool_default_and_velocity_elsewhere() {
    let a = world("worlds/pool-circle.ron", "Barrier()").unwrap();
    let b = world("worlds/pool-circle.ron", "Barrier(level: Thrust)").unwrap();
    let c = world("worlds/pool-circle.ron", "Barrier(level: Velocity)").unwrap();
    assert!(a.thrust_barrier.is_some() && c.thrust_barrier.is_none());
    assert_eq!((&a.barrier, a.thrust_barrier), (&b.barrier, b.thrust_barrier));
    for file in ["worlds/tank-breakdown.ron", "worlds/contact-self-intersection.ron"] {
        let d = world(file, "Barrier()").unwrap();
        let v = world(file, "Barrier(level: Velocity)").unwrap();
        assert!(d.thrust_barrier.is_none() && d.barrier.is_some(), "{file}");
        assert_eq!(d.barrier, v.barrier, "{file}");
    }
}

#[test]
fn basin_100_without_hull_contacts() {
    // two vessels start 0.253 m apart, inside each other's centre discs, and turn in
    // place: the corners' rows of overlapping discs keep their hulls apart (issue 19)
    let w = world("worlds/basin-100.ron", "Barrier()").unwrap();
    let r = run(&w, &mut |_| {}).unwrap();
    let s = r.safety.as_ref().unwrap();
    assert_eq!(s.hull_contacts, 0, "{:?}", s.contacts);
    assert!(s.min_hull_clearance_m.unwrap() > 0.0);
}
