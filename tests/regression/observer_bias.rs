//! Regression: the observer used the command held from its tick as the input over the
//! whole period, so d̂ carried a bias of T·u̇/2 and an undisturbed run kept an error of
//! about 1 cm. It now integrates the known input over the period.

#[test]
fn observer_adds_no_error_without_disturbance() {
    let text = std::fs::read_to_string("worlds/si-circle.ron").unwrap().replace(
        "    time: (t_end: 60.0),",
        "    time: (t_end: 60.0),\n    observer: (bandwidth: 2.0),",
    );
    let w = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("worlds/x.ron"))
        .unwrap();
    let run = platoon::run(&w, &mut |_| {}).unwrap();
    let m = platoon::evaluate(&run.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert!(m.final_max_abs_phi < 1e-3, "{}", m.final_max_abs_phi);
}
