//! Regression: a pool's or tank's currents were bounded one by one (speed ≤ 100 m/s
//! each) but not in number or in sum: 50 DepthShear currents passed `check` and the run
//! failed at its first step with the vehicle at 400 m/s, and any number of 10⁶-point
//! grids could be loaded. Now at most 16 currents, and their speeds' sum ≤ 100 m/s.

use crate::common::refused_by_check_and_run;

/// `text` with its currents replaced by `with` (and a tank's vehicle path made absolute).
fn currents(text: String, with: &str) -> String {
    let text = text.replace(
        "\"../vessels/bluerov2-heavy.ron\"",
        &format!("\"{}/vessels/bluerov2-heavy.ron\"", env!("CARGO_MANIFEST_DIR")),
    );
    let start = text.find("currents: [").expect("a world with currents");
    let end = start + text[start..].find(']').expect("the list's end") + 1;
    format!("{}currents: [{with}]{}", &text[..start], &text[end..])
}

#[test]
fn too_many_currents_are_refused() {
    let many = vec!["Uniform(velocity: (0.001, 0.0))"; 17].join(", ");
    for world in ["tank-depth-shear", "pool-breakdown"] {
        refused_by_check_and_run(world, |t| currents(t, &many), &["currents: 17 currents; at most 16"]);
    }
}

#[test]
fn currents_whose_speeds_sum_past_the_limit_are_refused() {
    refused_by_check_and_run(
        "tank-depth-shear",
        |t| {
            currents(
                t,
                &vec!["DepthShear(base: (2.0, 2.0), per_metre: (1.0, 1.0))"; 16].join(", "),
            )
        },
        &[
            "plant.Tank.currents: the sum of the 16 currents' largest speeds over the basin",
            "allowed 0 ≤ |V| ≤ 100",
        ],
    );
    refused_by_check_and_run(
        "pool-breakdown",
        |t| currents(t, "Uniform(velocity: (60.0, 0.0)), Uniform(velocity: (0.0, 60.0))"),
        &["plant.Pool.currents: the sum of the 2 currents' largest speeds over the pool: 120 is out of range"],
    );
}
