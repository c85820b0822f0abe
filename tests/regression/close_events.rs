//! Regression: two breakdowns a rounding error apart left a gap shorter than the minimum
//! step and the run failed with "step size underflow".

#[test]
fn breakdowns_a_rounding_error_apart_run() {
    let text = std::fs::read_to_string("worlds/si-circle.ron").unwrap().replace(
        "    time: (t_end: 60.0),",
        "    events: [Breakdown(t: 2.0, robots: [1]), Breakdown(t: 2.000000000000001, robots: [2])],\n    time: (t_end: 10.0),",
    );
    let w = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("worlds/x.ron"))
        .unwrap();
    let run = platoon::run(&w, &mut |_| {}).unwrap();
    let last = run.trajectory.at(run.trajectory.len() - 1);
    assert!(!last[0].alive && !last[1].alive && last[2].alive);
}
