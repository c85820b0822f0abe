//! The pool section of a world: the vessel file, the pool's box, the physics and
//! guidance rates, motion capture, currents, and the hulls' start clear of the walls
//! and of each other.
//!
//! Not covered: the vessel file's own fields (`crate::vessel`), the pool's simulation
//! (`crate::engine`).

use super::{RandomDraw, Validator};
use crate::error::{num, Result};
use crate::vessel::current::Current;
use crate::vessel::model::Vessel;
use crate::world::fields::{Section, POOL, TANK};
use crate::world::{walls_around, world_bounds, MocapSpec, Pool, PoolSpec, Rates};
use std::collections::HashMap;

/// Uniform grid of the hulls already placed, by cell.
type Cells = HashMap<(i64, i64), Vec<usize>>;

impl Validator<'_> {
    /// The pool plant; places the hulls of the start (redrawing a random one that
    /// overlaps).
    pub(super) fn pool(
        &self,
        p: &PoolSpec,
        dim: usize,
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        random: Option<&mut RandomDraw>,
    ) -> Result<Pool> {
        let vessel = self.pool_vessel(p, dim)?;
        let (size, center) = self.pool_box(p)?;
        let (physics_hz, rates) = self.pool_rates(p, &vessel)?;
        self.mocap(POOL, &p.mocap)?;
        let walls = walls_around(center, size);
        let (wlo, whi) = (walls.lo, walls.hi);
        let currents = self.currents(&p.currents, (wlo, whi), None, physics_hz)?;
        // Geometry at the start: hull inside the pool, clear of the walls and of each other.
        let (lo, hi) = vessel.extent();
        if hi[0] - lo[0] >= size[0].min(size[1]) || hi[1] - lo[1] >= size[0].min(size[1]) {
            return Err(self.err(
                POOL.field("size"),
                format!(
                    "the hull ({:.3} × {:.3} m) does not fit in the {} × {} m pool",
                    hi[0] - lo[0],
                    hi[1] - lo[1],
                    num(size[0]),
                    num(size[1])
                ),
            ));
        }
        self.place_hulls(&vessel, wlo, whi, positions, headings, random)?;
        Ok(Pool {
            vessel,
            size,
            center,
            rates,
            mocap: p.mocap.clone(),
            currents,
            headings: headings.to_vec(),
            // drawn in `seeded_disturbances` once the seed and t_end are known
            pushes: Vec::new(),
            motor_fault: None,
        })
    }

    /// The vessel file, relative to the world file, with the world's overrides.
    fn pool_vessel(&self, p: &PoolSpec, dim: usize) -> Result<Vessel> {
        if dim != 2 {
            return Err(self.err(
                POOL.path(),
                format!("the pool is planar; the path is {dim}-dimensional"),
            ));
        }
        if p.vessel.trim().is_empty() {
            return Err(self.err(
                POOL.field("vessel"),
                "the vessel path is empty; give a vessel file relative to the world file, e.g. \"../vessels/huster-0.3.ron\"",
            ));
        }
        let vessel_path = self.dir().join(&p.vessel);
        if vessel_path.is_dir() {
            return Err(self.err(
                POOL.field("vessel"),
                format!(
                    "\"{}\" is a directory; give a vessel file (RON) relative to the world file",
                    p.vessel
                ),
            ));
        }
        Vessel::load(&vessel_path, p.vessel_overrides.as_ref(), self.path)
    }

    /// (size, center) of the pool, its walls within ±POOL_EXTENT of the origin.
    fn pool_box(&self, p: &PoolSpec) -> Result<([f64; 2], [f64; 2])> {
        let size = [
            self.within(&POOL.size(0), p.size.0, &world_bounds::POOL_SIZE)?,
            self.within(&POOL.size(1), p.size.1, &world_bounds::POOL_SIZE)?,
        ];
        let center = [
            self.within(&POOL.center(0), p.center.0, &world_bounds::POOL_CENTER)?,
            self.within(&POOL.center(1), p.center.1, &world_bounds::POOL_CENTER)?,
        ];
        for j in 0..2 {
            let reach = center[j].abs() + 0.5 * size[j];
            if reach > world_bounds::POOL_EXTENT {
                return Err(self.err(
                    POOL.size(j),
                    format!(
                        "walls at {} ± {} m reach {} m from the origin; at most {} m is allowed (Rapier's f32 resolution)",
                        num(center[j]),
                        num(0.5 * size[j]),
                        num(reach),
                        num(world_bounds::POOL_EXTENT)
                    ),
                ));
            }
        }
        Ok((size, center))
    }

    /// (physics_hz, rates): [`Validator::rates`], and physics fast enough for the
    /// vessel's rates.
    fn pool_rates(&self, p: &PoolSpec, vessel: &Vessel) -> Result<(f64, Rates)> {
        let (physics_hz, rates) = self.rates(POOL, p.physics_hz, p.guidance_hz)?;
        self.stiffness(physics_hz, vessel)?;
        Ok((physics_hz, rates))
    }

    /// The physics and guidance rates of a pool or tank (`section`), one check for both:
    /// each within its range, physics at least as fast as guidance and as sampling, a
    /// whole number of physics steps per guidance tick.
    pub(super) fn rates(&self, section: Section, physics_hz: f64, guidance_hz: f64) -> Result<(f64, Rates)> {
        let physics_hz = self.within(&section.physics_hz(), physics_hz, &world_bounds::PHYSICS_HZ)?;
        let guidance_hz = self.within(&section.guidance_hz(), guidance_hz, &world_bounds::GUIDANCE_HZ)?;
        if physics_hz < guidance_hz {
            return Err(self.err(
                section.physics_hz(),
                format!(
                    "the physics step 1/{} s is longer than the guidance period 1/{} s; physics must run at least as fast as guidance",
                    num(physics_hz),
                    num(guidance_hz)
                ),
            ));
        }
        if self.sample_rate > physics_hz {
            return Err(self.err(
                "time.sample_rate_hz",
                format!(
                    "{} Hz: a {} world records at most once per physics step ({} Hz)",
                    num(self.sample_rate),
                    section.name().to_lowercase(),
                    num(physics_hz)
                ),
            ));
        }
        let ratio = physics_hz / guidance_hz;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(self.err(
                section.guidance_hz(),
                format!(
                    "{} Hz does not divide physics_hz = {} Hz; the guidance period must be a whole number of physics steps",
                    num(guidance_hz),
                    num(physics_hz)
                ),
            ));
        }
        let rates = Rates {
            physics_dt: 1.0 / physics_hz,
            guidance_every: ratio.round() as usize,
        };
        Ok((physics_hz, rates))
    }

    /// Rapier's step is explicit: the vessel's fastest rate times dt must stay small.
    fn stiffness(&self, physics_hz: f64, vessel: &Vessel) -> Result<()> {
        let dt = 1.0 / physics_hz;
        let (l, g) = (&vessel.file.model, &vessel.file.tracker);
        for (name, rate) in [
            ("model.l1", -l.l1),
            ("model.l4", -l.l4),
            ("model.l6", -l.l6),
            ("tracker.surge_rate", g.surge_rate),
            ("tracker.yaw_rate_rate", g.yaw_rate_rate),
        ] {
            if rate * dt > 0.5 {
                return Err(self.err(
                    POOL.physics_hz(),
                    format!(
                        "{} Hz is too slow for the vessel's {name} = {} 1/s: rate·dt = {} must stay ≤ 0.5 for Rapier's explicit step to be stable and accurate; raise physics_hz to at least {} Hz",
                        num(physics_hz),
                        num(rate),
                        num(rate * dt),
                        num((2.0 * rate).ceil())
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The motion capture of a pool or tank (`section`), errors naming that section.
    pub(super) fn mocap(&self, section: Section, m: &MocapSpec) -> Result<()> {
        self.within(
            &section.mocap("position_noise_m"),
            m.position_noise_m,
            &world_bounds::POSITION_NOISE,
        )?;
        self.within(
            &section.mocap("heading_noise_rad"),
            m.heading_noise_rad,
            &world_bounds::HEADING_NOISE,
        )?;
        self.within(&section.mocap("latency_s"), m.latency_s, &world_bounds::LATENCY)?;
        for (f, x, hi) in [
            ("dropout_probability", m.dropout_probability, 0.99),
            ("latency_jitter_s", m.latency_jitter_s, 1.0),
        ] {
            if !(x.is_finite() && (0.0..=hi).contains(&x)) {
                return Err(self.err(section.mocap(f), format!("{} is outside the allowed [0, {hi}]", num(x))));
            }
        }
        Ok(())
    }

    /// The currents of a pool (`tank` None) or of a tank (its basin's z range): at most
    /// [`MAX_CURRENTS`](crate::vessel::current::MAX_CURRENTS) of them, each as
    /// [`Self::current`] checks it, and the sum of their largest speeds over the water
    /// within the one current's range (they add).
    pub(super) fn currents(
        &self,
        specs: &[crate::vessel::current::CurrentSpec],
        water: ([f64; 2], [f64; 2]),
        tank: Option<[f64; 2]>,
        physics_hz: f64,
    ) -> Result<Vec<Current>> {
        use crate::vessel::current::{MAX_CURRENTS, SPEED};
        let section = if tank.is_some() { TANK } else { POOL };
        if specs.len() > MAX_CURRENTS {
            return Err(self.err(
                section.currents(),
                format!(
                    "{} currents; at most {MAX_CURRENTS} (each is evaluated for every hull at every physics step, and a grid holds up to 10⁶ points)",
                    specs.len()
                ),
            ));
        }
        let mut out = Vec::with_capacity(specs.len());
        let mut total = 0.0;
        for (k, c) in specs.iter().enumerate() {
            let (cur, top) = self.current(k, c, water, tank, physics_hz)?;
            total += top;
            out.push(cur);
        }
        if out.len() > 1 {
            if let Some(msg) = SPEED.complaint(total) {
                return Err(self.err(
                    section.currents(),
                    format!(
                        "the sum of the {} currents' largest speeds over the {}: {msg}",
                        out.len(),
                        if tank.is_some() { "basin" } else { "pool" }
                    ),
                ));
            }
        }
        Ok(out)
    }

    /// Current `k` of a pool (`tank` None) or of a tank (its basin's z range): its own
    /// ranges, its speed over the water [wlo, whi], and a gust slow enough for the
    /// physics rate. A pool refuses the 3D kinds. Also gives that largest speed.
    fn current(
        &self,
        k: usize,
        c: &crate::vessel::current::CurrentSpec,
        (wlo, whi): ([f64; 2], [f64; 2]),
        tank: Option<[f64; 2]>,
        physics_hz: f64,
    ) -> Result<(Current, f64)> {
        let section = if tank.is_some() { TANK } else { POOL };
        let field = section.current(k);
        let cur = Current::from_spec(c, self.path, &field)?;
        if let Current::Grid(g) = &cur {
            // outside its points a grid holds its edge values: one wholly outside the
            // water is a misplaced grid (units, offset), not a current
            let (lo, hi) = g.extent();
            let (zlo, zhi) = tank.map_or((0.0, 0.0), |z| (z[0], z[1]));
            let planar = lo[2] == 0.0 && hi[2] == 0.0;
            let apart = lo[0] > whi[0] || hi[0] < wlo[0] || lo[1] > whi[1] || hi[1] < wlo[1];
            let apart_z = !planar && (lo[2] > zhi || hi[2] < zlo);
            if apart || apart_z {
                return Err(self.err(
                    format!("{field}.Grid.file"),
                    format!(
                        "the grid's points span x ∈ [{}, {}], y ∈ [{}, {}]{} m, wholly outside the {} (x ∈ [{}, {}], y ∈ [{}, {}]{}): outside its points a grid holds its edge values; give the grid in the world's frame and metres",
                        num(lo[0]), num(hi[0]), num(lo[1]), num(hi[1]),
                        if planar { String::new() } else { format!(", z ∈ [{}, {}]", num(lo[2]), num(hi[2])) },
                        if tank.is_some() { "basin" } else { "pool" },
                        num(wlo[0]), num(whi[0]), num(wlo[1]), num(whi[1]),
                        tank.map_or(String::new(), |z| format!(", z ∈ [{}, {}]", num(z[0]), num(z[1])))
                    ),
                ));
            }
        }
        // the water the hulls can meet: speeds the vessel model and f32 represent
        let top = match tank {
            Some(z) => cur.bound3([wlo[0], wlo[1], z[0]], [whi[0], whi[1], z[1]]),
            None if cur.is_3d() => {
                return Err(self.err(
                    field,
                    "a vertical component, a DepthShear or a 3D grid (x,y,z,vx,vy,vz) needs a tank (plant: Tank); a pool's water is the plane".to_string(),
                ))
            }
            None => cur.bound(wlo, whi),
        };
        if let Some(msg) = crate::vessel::current::SPEED.complaint(top) {
            return Err(self.err(
                field,
                format!(
                    "the current's speed over the {}: {msg}",
                    if tank.is_some() { "basin" } else { "pool" }
                ),
            ));
        }
        if let Current::Gust { w, .. } = &cur {
            let f = w / (2.0 * std::f64::consts::PI);
            if f > 0.1 * physics_hz {
                return Err(self.err(
                    format!("{field}.Gust.frequency_hz"),
                    format!(
                        "{} Hz is above a tenth of physics_hz = {} Hz: the physics would alias the gust",
                        num(f),
                        num(physics_hz)
                    ),
                ));
            }
        }
        Ok((cur, top))
    }

    /// Every hull inside the walls and clear of the others. A random start redraws a
    /// robot that fails (from the same stream, so a start without overlaps is drawn
    /// exactly as before); an explicit start is refused. A uniform grid of cells
    /// twice the hull's radius keeps this linear in the number of robots.
    fn place_hulls(
        &self,
        vessel: &Vessel,
        wlo: [f64; 2],
        whi: [f64; 2],
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        mut random: Option<&mut RandomDraw>,
    ) -> Result<()> {
        let inside = |o: &[[f64; 2]]| {
            o.iter()
                .all(|q| q[0] > wlo[0] && q[0] < whi[0] && q[1] > wlo[1] && q[1] < whi[1])
        };
        let n = positions.len();
        if random.is_none() {
            // explicit: walls first, as the first error a user sees
            for i in 0..n {
                if !inside(&vessel.outline_at([positions[i][0], positions[i][1], headings[i]])) {
                    return Err(self.err(
                        format!("robots.Explicit[{i}].position"),
                        format!(
                            "vessel {} at ({:.3}, {:.3}) touches or crosses a wall of the pool [{}, {}] × [{}, {}]",
                            i + 1,
                            positions[i][0],
                            positions[i][1],
                            num(wlo[0]),
                            num(whi[0]),
                            num(wlo[1]),
                            num(whi[1])
                        ),
                    ));
                }
            }
        }
        let cell = (2.0 * vessel.bounding_radius()).max(1e-6);
        let key = |p: &[f64; 3]| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
        let mut grid: Cells = HashMap::new();
        let mut outlines: Vec<Vec<[f64; 2]>> = Vec::with_capacity(n);
        for j in 0..n {
            let mut tries = 0;
            loop {
                let o = vessel.outline_at([positions[j][0], positions[j][1], headings[j]]);
                let (kx, ky) = key(&positions[j]);
                let hit = lowest_overlap(&grid, &outlines, (kx, ky), &o);
                let walls_ok = inside(&o);
                if walls_ok && hit.is_none() {
                    grid.entry((kx, ky)).or_default().push(j);
                    outlines.push(o);
                    break;
                }
                let Some(r) = random.as_deref_mut() else {
                    // explicit starts passed the wall check above, so `hit` is Some here
                    let i = hit.unwrap_or(0);
                    return Err(self.err(
                        format!("robots.Explicit[{j}].position"),
                        format!("vessels {} and {} start overlapping each other", i + 1, j + 1),
                    ));
                };
                tries += 1;
                if tries > world_bounds::RANDOM_TRIES {
                    return Err(self.err(
                        "robots.Random",
                        format!(
                            "could not place {} hulls clear of each other and of the walls in the box [{}, {}] × [{}, {}] ({} tries for robot {}); enlarge box_min/box_max or lower count",
                            r.count,
                            num(r.lo[0]),
                            num(r.hi[0]),
                            num(r.lo[1]),
                            num(r.hi[1]),
                            world_bounds::RANDOM_TRIES,
                            j + 1
                        ),
                    ));
                }
                let (mut q, h) = r.redraw(2);
                if let Some(f) = &r.near_path {
                    q[0] += f[j][0];
                    q[1] += f[j][1];
                }
                positions[j] = q;
                headings[j] = h;
            }
        }
        Ok(())
    }
}

/// The lowest id among the placed hulls in the 3 × 3 cells around `cell` that the
/// outline `o` overlaps, so messages do not depend on the grid.
fn lowest_overlap(grid: &Cells, outlines: &[Vec<[f64; 2]>], cell: (i64, i64), o: &[[f64; 2]]) -> Option<usize> {
    let (kx, ky) = cell;
    let mut hit: Option<usize> = None;
    for dx in -1..=1 {
        for dy in -1..=1 {
            if let Some(v) = grid.get(&(kx + dx, ky + dy)) {
                for &i in v {
                    if hit.is_none_or(|h| i < h) && crate::vessel::model::convex_overlap(&outlines[i], o) {
                        hit = Some(i);
                    }
                }
            }
        }
    }
    hit
}
