//! Regression: when no hull came near a wall on the first tick, a coarse bound became
//! the reported minimum wall clearance for the whole run. Now the minimum is exact:
//! checked here against the recorded poses of box hulls (corners against the walls).

#[test]
fn minimum_wall_clearance_matches_the_recorded_poses() {
    let w = platoon::load_world(std::path::Path::new("worlds/pool-circle.ron"), None).unwrap();
    let run = platoon::run(&w, &mut |_| {}).unwrap();
    let reported = run.safety.unwrap().min_wall_clearance_m.unwrap();
    // the same ticks (10 Hz): every 2nd sample at 20 Hz, box 0.30 × 0.12 in a ±2 m pool
    let tr = &run.trajectory;
    let (a, b) = (0.15, 0.06);
    let mut min = f64::INFINITY;
    for k in (0..tr.len() - 1).step_by(2) {
        for (i, s) in tr.at(k).iter().enumerate() {
            let psi = tr.vessels[k * tr.robots + i].heading;
            let (sn, cs) = psi.sin_cos();
            for (u, v) in [(a, b), (a, -b), (-a, b), (-a, -b)] {
                let (x, y) = (s.x[0] + cs * u - sn * v, s.x[1] + sn * u + cs * v);
                min = min.min(2.0 - x.abs()).min(2.0 - y.abs());
            }
        }
    }
    // hulls are at z = 0 with half-height 0.03: the corners in plan view decide
    assert!((reported - min).abs() < 2e-3, "reported {reported}, from poses {min}");
}
