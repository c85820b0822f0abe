//! The tank section of a world: the vehicle file, the basin's box, the physics and
//! guidance rates, motion capture, currents, and the vehicles' start inside the basin
//! and clear of each other.
//!
//! Not covered: the vehicle file's own fields (`crate::vessel::rov`), the basin's
//! simulation (`crate::engine::TankPhysics`).

use super::{RandomDraw, Validator};
use crate::error::{num, Result};
use crate::vessel::rov::Vehicle;
use crate::world::fields::TANK;
use crate::world::{walls_around, world_bounds, Rates, Tank, TankSpec};

/// Redraws of a random start whose vehicles overlap, before giving up.
const MAX_REDRAWS: usize = 10_000;

impl Validator<'_> {
    /// The tank plant; places the vehicles of the start (redrawing a random one that
    /// overlaps another or the basin's sides).
    pub(super) fn tank(
        &self,
        p: &TankSpec,
        dim: usize,
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        random: Option<&mut RandomDraw>,
    ) -> Result<Tank> {
        if dim != 3 {
            return Err(self.err(TANK.path(), format!("the tank is 3D; the path is {dim}-dimensional")));
        }
        if p.vehicle.trim().is_empty() {
            return Err(self.err(
                TANK.field("vehicle"),
                "the vehicle path is empty; give a vehicle file relative to the world file, e.g. \"../vessels/bluerov2-heavy.ron\"",
            ));
        }
        let vehicle = Vehicle::load(&self.dir().join(&p.vehicle))?;
        plausible_vehicle(&vehicle)?;
        let size = [
            self.within(&TANK.size(0), p.size.0, &world_bounds::POOL_SIZE)?,
            self.within(&TANK.size(1), p.size.1, &world_bounds::POOL_SIZE)?,
            self.within(&TANK.size(2), p.size.2, &world_bounds::POOL_SIZE)?,
        ];
        let center = [
            self.within(&TANK.center(0), p.center.0, &world_bounds::POOL_CENTER)?,
            self.within(&TANK.center(1), p.center.1, &world_bounds::POOL_CENTER)?,
            self.within(&TANK.center(2), p.center.2, &world_bounds::POOL_CENTER)?,
        ];
        let (physics_hz, rates) = self.tank_rates(p, &vehicle)?;
        self.mocap(TANK, &p.mocap)?;
        let walls = walls_around([center[0], center[1]], [size[0], size[1]]);
        let z = [center[2] - 0.5 * size[2], center[2] + 0.5 * size[2]];
        let currents = self.currents(&p.currents, (walls.lo, walls.hi), Some(z), physics_hz)?;
        self.water_speed_for_step(&currents, &vehicle, (walls.lo, walls.hi, z), physics_hz)?;
        let h = vehicle.file.hull;
        let radius = 0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        if 2.0 * radius >= size[0].min(size[1]).min(size[2]) {
            return Err(self.err(
                TANK.field("size"),
                format!(
                    "the vehicle ({} × {} × {} m) does not fit in the {} × {} × {} m basin",
                    num(h[0]),
                    num(h[1]),
                    num(h[2]),
                    num(size[0]),
                    num(size[1]),
                    num(size[2])
                ),
            ));
        }
        self.place_vehicles(radius, size, center, positions, headings, random)?;
        Ok(Tank {
            vehicle,
            size,
            center,
            rates,
            mocap: p.mocap.clone(),
            currents,
            headings: headings.to_vec(),
        })
    }

    /// (physics_hz, rates): [`Validator::rates`], and physics fast enough for the
    /// vehicle's damping and tracker rates (rate × dt ≤ 0.5).
    fn tank_rates(&self, p: &TankSpec, v: &Vehicle) -> Result<(f64, Rates)> {
        let (physics_hz, rates) = self.rates(TANK, p.physics_hz, p.guidance_hz)?;
        let f = &v.file;
        let mut fastest = f.tracker.velocity_rate.max(f.tracker.yaw_rate_rate);
        for k in 0..6 {
            fastest = fastest.max(f.linear_damping[k] / v.mass_diag[k]);
        }
        if fastest / physics_hz > 0.5 {
            return Err(self.err(
                TANK.physics_hz(),
                format!(
                    "{} Hz is too slow for the vehicle's fastest rate {} 1/s (rate × dt must stay ≤ 0.5)",
                    num(physics_hz),
                    num(fastest)
                ),
            ));
        }
        Ok((physics_hz, rates))
    }

    /// The quadratic damping at the fastest relative water speed (the currents' top
    /// speeds added up, plus the tracker's max_speed) must stay resolved by the physics
    /// step: D_q,k · |ν_r| / M_k · dt ≤ 0.5 on every axis, as the linear rates are.
    fn water_speed_for_step(
        &self,
        currents: &[crate::vessel::current::Current],
        v: &Vehicle,
        (lo, hi, z): ([f64; 2], [f64; 2], [f64; 2]),
        physics_hz: f64,
    ) -> Result<()> {
        let top: f64 = currents
            .iter()
            .map(|c| c.bound3([lo[0], lo[1], z[0]], [hi[0], hi[1], z[1]]))
            .sum();
        // without currents the tracker's max_speed alone (a 1e6 quadratic damping at
        // 1 m/s is a rate of 10⁵ 1/s, as unresolved as the linear one the rates refuse)
        let rel = top + v.file.tracker.max_speed;
        let rate = (0..3)
            .map(|k| v.file.quadratic_damping[k] * rel / v.mass_diag[k])
            .fold(0.0, f64::max);
        if rate / physics_hz > 0.5 {
            let fits = (0..3)
                .map(|k| 0.5 * physics_hz * v.mass_diag[k] / v.file.quadratic_damping[k].max(1e-300))
                .fold(f64::INFINITY, f64::min)
                - v.file.tracker.max_speed;
            if top == 0.0 {
                return Err(self.err(
                    TANK.physics_hz(),
                    format!(
                        "{} Hz is too slow for the vehicle's quadratic damping at its tracker.max_speed {} m/s: a rate of {} 1/s (D_q |ν| / M; rate × dt must stay ≤ 0.5); raise physics_hz or lower the vehicle's quadratic_damping",
                        num(physics_hz),
                        num(v.file.tracker.max_speed),
                        crate::error::num4(rate)
                    ),
                ));
            }
            return Err(self.err(
                TANK.currents(),
                format!(
                    "the water moves up to {} m/s over the basin; with the vehicle's {} m/s that is a quadratic damping rate of {} 1/s, too fast for physics_hz = {} Hz (rate × dt must stay ≤ 0.5): at this rate the currents may add up to {} m/s, or raise physics_hz",
                    num(top),
                    num(v.file.tracker.max_speed),
                    crate::error::num4(rate),
                    num(physics_hz),
                    crate::error::num4(fits.max(0.0))
                ),
            ));
        }
        Ok(())
    }

    /// Each vehicle's bounding sphere inside the basin and clear of the others'.
    fn place_vehicles(
        &self,
        radius: f64,
        size: [f64; 3],
        center: [f64; 3],
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        mut random: Option<&mut RandomDraw>,
    ) -> Result<()> {
        let inside = |p: &[f64; 3]| (0..3).all(|j| (p[j] - center[j]).abs() < 0.5 * size[j] - radius);
        let n = positions.len();
        for i in 0..n {
            let mut tries = 0;
            loop {
                let clash = (0..i).find(|&j| {
                    let d: f64 = (0..3).map(|k| (positions[i][k] - positions[j][k]).powi(2)).sum();
                    d.sqrt() <= 2.0 * radius
                });
                let ok = inside(&positions[i]) && clash.is_none();
                if ok {
                    break;
                }
                match random.as_deref_mut() {
                    Some(r) if tries < MAX_REDRAWS => {
                        let (mut p, psi) = r.redraw(3);
                        if let Some(f) = &r.near_path {
                            (0..3).for_each(|k| p[k] += f[i][k]);
                        }
                        positions[i] = p;
                        headings[i] = psi;
                        tries += 1;
                    }
                    _ => {
                        let what = match clash {
                            Some(j) => format!(
                                "is within {} m of vehicle {}: their hulls may touch",
                                num(2.0 * radius),
                                j + 1
                            ),
                            None => format!("is not inside the basin with its {} m bounding radius", num(radius)),
                        };
                        // a random start that found no place is the Random section's fault
                        let field = if random.is_some() {
                            "robots.Random".to_string()
                        } else {
                            format!("robots.Explicit[{i}].position")
                        };
                        return Err(self.err(
                            field,
                            format!(
                                "vehicle {} at ({:.3}, {:.3}, {:.3}) {what}",
                                i + 1,
                                positions[i][0],
                                positions[i][1],
                                positions[i][2]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Limits on a vehicle file beyond its fields' own ranges, each with its physical
/// reason (docs/model.md, "Underwater vehicles"); errors name the vehicle file:
/// - gravity 1 ≤ g ≤ 30 m/s² (the Moon's 1.6 to Jupiter's 24.8: weight and buoyancy
///   are what hold a vehicle level; 0 removes both);
/// - the centre of buoyancy inside the hull's box (it is the centroid of the displaced
///   water, which the hull holds);
/// - each principal inertia at most m · (the other two half-extents squared, summed):
///   all the mass at the hull's corners gives no more.
fn plausible_vehicle(v: &Vehicle) -> Result<()> {
    let f = &v.file;
    let bad = |field: String, msg: String| crate::error::Error::invalid(&v.source, field, msg);
    if !(1.0..=30.0).contains(&f.gravity) {
        return Err(bad(
            "gravity".into(),
            format!(
                "{} m/s² is not a body of water's gravity; allowed 1 ≤ gravity ≤ 30 m/s² (the Moon's 1.6 to Jupiter's 24.8): weight and buoyancy keep the vehicle level",
                num(f.gravity)
            ),
        ));
    }
    let half = f.hull.map(|h| 0.5 * h);
    for k in 0..3 {
        if f.center_of_buoyancy[k].abs() > half[k] {
            return Err(bad(
                format!("center_of_buoyancy[{k}]"),
                format!(
                    "{} m lies outside the hull ({} m long on that axis, so within ±{} m): the centre of buoyancy is the centroid of the water the hull displaces",
                    num(f.center_of_buoyancy[k]),
                    num(f.hull[k]),
                    num(half[k])
                ),
            ));
        }
    }
    for k in 0..3 {
        let (a, b) = (half[(k + 1) % 3], half[(k + 2) % 3]);
        let most = f.mass * (a * a + b * b);
        if f.inertia[k] > most {
            return Err(bad(
                format!("inertia[{k}]"),
                format!(
                    "{} kg·m² is more than {} kg inside its {} × {} × {} m hull can have (at most m (a² + b²) = {} kg·m², all the mass at the corners)",
                    num(f.inertia[k]),
                    num(f.mass),
                    num(f.hull[0]),
                    num(f.hull[1]),
                    num(f.hull[2]),
                    crate::error::num4(most)
                ),
            ));
        }
    }
    Ok(())
}
