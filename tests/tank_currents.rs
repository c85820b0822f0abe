//! 3D water in tanks: a vertical uniform component, depth shear and 3D gridded currents
//! (trilinear), checked against closed forms; a vehicle with its thrusters off drifts
//! with the water at its own depth; sweeps of tank worlds build the world a file with
//! that current would be; pools refuse the 3D kinds naming the field.

use platoon::engine::TankPhysics;
use platoon::sweep::Sweep;
use platoon::vessel::{Current, CurrentSpec, Grid, Vehicle};
use platoon::{load_world, LoadOptions};
use std::path::Path;

fn spec(s: &str) -> Current {
    let c: CurrentSpec = ron::from_str(s).unwrap();
    Current::from_spec(&c, Path::new("w.ron"), "currents[0]").unwrap()
}

/// A linear field V = A p + b written on a 3D grid is reproduced exactly inside by the
/// trilinear interpolation, gradient A; outside it is clamped with no gradient across.
#[test]
fn a_3d_grid_reproduces_a_linear_field_and_its_gradient() {
    let a = [[0.01, -0.02, 0.03], [0.0, 0.015, -0.01], [0.005, 0.0, 0.02]];
    let b = [0.1, -0.05, 0.02];
    let field = |p: [f64; 3]| -> [f64; 3] {
        let mut v = b;
        for (i, vi) in v.iter_mut().enumerate() {
            *vi += a[i][0] * p[0] + a[i][1] * p[1] + a[i][2] * p[2];
        }
        v
    };
    let mut csv = String::from("vz,x,y,z,vx,vy\n");
    for z in [-4.0, -1.5, 0.0] {
        for y in [-3.0, 0.0, 2.0, 5.0] {
            for x in [-6.0, -1.0, 4.0] {
                let v = field([x, y, z]);
                csv += &format!("{},{x},{y},{z},{},{}\n", v[2], v[0], v[1]);
            }
        }
    }
    let g = Current::Grid(Grid::parse(&csv, Path::new("g.csv")).unwrap());
    assert!(g.is_3d());
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = |lo: f64, hi: f64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        lo + (hi - lo) * (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..1000 {
        let p = [rnd(-6.0, 4.0), rnd(-3.0, 5.0), rnd(-4.0, 0.0)];
        let pdot = [rnd(-1.0, 1.0), rnd(-1.0, 1.0), rnd(-1.0, 1.0)];
        let (v, acc) = g.sample3(p, 0.0, pdot);
        let want = field(p);
        for i in 0..3 {
            assert!((v[i] - want[i]).abs() < 1e-12, "{p:?}: {v:?} vs {want:?}");
            let da: f64 = (0..3).map(|j| a[i][j] * pdot[j]).sum();
            assert!((acc[i] - da).abs() < 1e-12, "material acceleration {acc:?}");
        }
    }
    // above the top layer: the top layer's value, no vertical gradient
    let (v, acc) = g.sample3([0.0, 1.0, 3.0], 0.0, [0.0, 0.0, 1.0]);
    let top = field([0.0, 1.0, 0.0]);
    for i in 0..3 {
        assert!((v[i] - top[i]).abs() < 1e-12 && acc[i].abs() < 1e-12);
    }
    // a 3D grid missing a point is refused
    let short: String = csv.lines().take(20).map(|l| format!("{l}\n")).collect();
    let e = Grid::parse(&short, Path::new("g.csv")).unwrap_err().to_string();
    assert!(e.contains("regular grid") && e.contains("distinct z"), "{e}");
}

/// V = base + z ∂V/∂z, and the material acceleration (∂V/∂z) ż of a point moving
/// vertically.
#[test]
fn depth_shear_and_a_vertical_uniform_current_are_their_formulas() {
    let c = spec("DepthShear(base: (0.2, -0.1), per_metre: (0.05, 0.02))");
    let (v, a) = c.sample3([3.0, -2.0, -4.0], 0.0, [0.3, 0.1, -0.5]);
    assert_eq!(v, [0.2 - 0.2, -0.1 - 0.08, 0.0]);
    assert!((a[0] + 0.025).abs() < 1e-15 && (a[1] + 0.01).abs() < 1e-15 && a[2] == 0.0);
    let u = spec("Uniform(velocity: (0.1, 0.0), vertical: -0.05)");
    assert_eq!(
        u.sample3([1.0, 2.0, -3.0], 5.0, [1.0; 3]),
        ([0.1, 0.0, -0.05], [0.0; 3])
    );
    // the planar kinds act at every depth, horizontally
    let w = spec("Vortex(center: (0.0, 0.0), circulation: 1.0, core_radius: 0.5)");
    let (v3, _) = w.sample3([1.0, 0.5, -7.0], 0.0, [0.0; 3]);
    let (v2, _) = w.sample([1.0, 0.5], 0.0, [0.0; 2]);
    assert_eq!(v3, [v2[0], v2[1], 0.0]);
}

/// A neutrally buoyant vehicle with its thrusters off, released at rest at two depths
/// in a depth shear plus a vertical component, ends up moving with the water at its own
/// depth (the model acts on the velocity relative to the water).
#[test]
fn a_drifting_vehicle_moves_with_the_water_at_its_depth() {
    let mut v = Vehicle::load(Path::new("vessels/bluerov2-heavy.ron")).unwrap();
    v.file.volume = v.file.mass / v.file.water_density;
    let currents = vec![
        spec("DepthShear(base: (0.0, 0.0), per_metre: (-0.04, 0.02))"),
        spec("Uniform(velocity: (0.1, 0.0), vertical: 0.0)"),
    ];
    let mut phys = TankPhysics::new(
        [400.0, 400.0, 100.0],
        [0.0, 0.0, -50.0],
        1.0 / 200.0,
        currents,
        vec![(v.clone(), [0.0, 0.0, -10.0, 0.3]), (v, [5.0, 5.0, -40.0, -1.0])],
    )
    .unwrap();
    // 60 s: the deeper one drifts 100 m at 1.7 m/s, inside the ±200 m basin
    for _ in 0..(60.0 * 200.0) as usize {
        phys.step(&[[0.0; 6], [0.0; 6]]);
    }
    for i in 0..2 {
        let s = phys.state(i);
        let z = s.pos[2];
        let water = [0.1 - 0.04 * z, 0.02 * z, 0.0];
        for k in 0..3 {
            assert!(
                (s.vel[k] - water[k]).abs() < 0.01 * 0.1f64.hypot(0.04 * z),
                "vehicle {i} at z = {z}: velocity {:?}, water {water:?}",
                s.vel
            );
        }
    }
}

/// A tank sweep's case is the base world with that current: the same outcome as the
/// world file written by hand.
#[test]
fn a_tank_sweep_case_is_the_world_with_that_current() {
    let dir = tempfile::tempdir().unwrap();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/tank-lissajous3d.ron");
    let s = dir.path().join("s.ron");
    std::fs::write(
        &s,
        format!(
            "Sweep(name: \"t\", base: {:?}, current_speed: List([0.15]), current_direction_deg: List([90.0]), seeds: [1], controllers: [Dgvf])",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let sw = platoon::sweep::load(&s).unwrap();
    let from_sweep = Sweep::outcome(&sw.world(0, 0, 0.15, 90.0, 1, 0).unwrap()).unwrap();
    let text = std::fs::read_to_string(&base).unwrap().replace(
        "        mocap:",
        "        currents: [Uniform(velocity: (0.0, 0.15))],\n        mocap:",
    );
    let by_hand = dir.path().join("w.ron");
    std::fs::write(
        &by_hand,
        text.replace(
            "../vessels",
            base.parent().unwrap().join("../vessels").to_str().unwrap(),
        ),
    )
    .unwrap();
    let w = load_world(&by_hand, None).unwrap();
    let direct = Sweep::outcome(&w).unwrap();
    // cos 90° is not exactly 0: the sweep's current has a 1e-17 m/s x component
    assert_eq!(from_sweep.claims, direct.claims);
    assert_eq!(from_sweep.contacts, direct.contacts);
    let (a, b) = (
        from_sweep.min_hull_clearance_m.unwrap(),
        direct.min_hull_clearance_m.unwrap(),
    );
    assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    // vessel perturbations are for pool vessels
    std::fs::write(
        &s,
        format!(
            "Sweep(name: \"t\", base: {:?}, seeds: [1], perturbations: [(name: \"p\", model_percent: 10.0)])",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let e = platoon::sweep::load(&s).unwrap_err().to_string();
    assert!(e.contains("perturbations[0]") && e.contains("tank"), "{e}");
}

/// Pools refuse the 3D kinds; a tank's current errors name plant.Tank.
#[test]
fn three_d_currents_are_for_tanks_and_errors_name_the_field() {
    let pool = std::fs::read_to_string("worlds/pool-circle.ron").unwrap();
    let tank = std::fs::read_to_string("worlds/tank-lissajous3d.ron").unwrap();
    let with = |text: &str, c: &str| {
        text.replacen(
            "        mocap:",
            &format!("        currents: [{c}],\n        mocap:"),
            1,
        )
    };
    for c in [
        "Uniform(velocity: (0.1, 0.0), vertical: 0.1)",
        "DepthShear(base: (0.1, 0.0), per_metre: (0.01, 0.0))",
    ] {
        let e = LoadOptions::new()
            .check(false)
            .parse(&with(&pool, c), Path::new("worlds/p.ron"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plant.Pool.currents[0]") && e.contains("needs a tank"),
            "{e}"
        );
        assert!(LoadOptions::new()
            .check(false)
            .parse(&with(&tank, c), Path::new("worlds/t.ron"))
            .is_ok());
    }
    let e = LoadOptions::new()
        .check(false)
        .parse(
            &with(&tank, "DepthShear(base: (0.1, 0.0), per_metre: (30.0, 0.0))"),
            Path::new("worlds/t.ron"),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("plant.Tank.currents[0]") && e.contains("speed over the basin"),
        "{e}"
    );
}
