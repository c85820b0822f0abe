//! Regression: parry's `query::distance` on two `Cuboid`s overstated the clearance of
//! rotated pool hulls (0.239 m reported for an exact 0.1308 m in pool-circle at
//! t = 1.80 s; 0.1506 m for 0.0149 m in contact-drifting-wreck at t = 3.3 s).
//! The exact distance of these poses is computed here from the rectangles' corners.

use crate::rect;

use platoon::safety::{hull_clearance, HullPose, HullShape};
use platoon::vessel::Hull;

#[test]
fn pool_circle_pair_2_3_at_1_8_s() {
    let hull = Hull::Box {
        length: 0.30,
        width: 0.12,
        height: 0.06,
    };
    let outline = [[0.15, -0.06], [0.15, 0.06], [-0.15, 0.06], [-0.15, -0.06]];
    for shape in [
        HullShape::new(&hull).unwrap(),
        HullShape::prism(&outline, &hull).unwrap(),
    ] {
        let (pa, psia) = ((-0.07982, 0.80088), 0.22450);
        let (pb, psib) = ((-0.26077, 1.08217), -2.31024);
        let a = HullPose::planar(pa.0, pa.1, psia);
        let b = HullPose::planar(pb.0, pb.1, psib);
        let want = rect::distance(
            &rect::corners(pa.0, pa.1, psia, 0.30, 0.12),
            &rect::corners(pb.0, pb.1, psib, 0.30, 0.12),
        );
        assert!((want - 0.13081).abs() < 1e-4, "{want}");
        for (x, y) in [(&a, &b), (&b, &a)] {
            let got = hull_clearance(&shape, x, y).unwrap();
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }
}
