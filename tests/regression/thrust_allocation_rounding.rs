//! Regression: with the differential thrust saturated, rounding could leave the common
//! mode's interval empty by one ulp and `clamp` panicked (seen with ±5 % thrust limits).

use platoon::vessel::Motors;
use platoon::vessel::Vessel;
use std::path::Path;

#[test]
fn saturated_yaw_with_scaled_limits_does_not_panic() {
    let mut v = Vessel::load(Path::new("vessels/huster-0.3.ron"), None, Path::new("w.ron")).unwrap();
    for k in 0..2000 {
        let f = 0.95 + 0.1 * k as f64 / 2000.0;
        v.file.thrusters.max_thrust = 1.0 * f;
        v.file.thrusters.min_thrust = -0.5 * f;
        let (cmd, _) = Motors::allocate(&v, 0.3 * f, 1.0); // far beyond the yaw limit
        let t = &v.file.thrusters;
        for c in cmd {
            assert!(c >= t.min_thrust - 1e-12 && c <= t.max_thrust + 1e-12, "{c}");
        }
    }
}
