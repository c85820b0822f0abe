//! Building the world of one sweep job from the base world: the controller variant,
//! the current (pool) or constant disturbance (single integrators) at the job's speed
//! and direction, and the seeded vessel perturbation; errors of the world validator are
//! blamed on the sweep field that made the value. Also the job list of a shard and the
//! sweep's fingerprint.
//!
//! Not covered here: checking the sweep file ([`super::load`]) and running jobs.

use super::{Case, CurrentKind, Sweep, Values, Variant};
use crate::error::{Error, Result};
use crate::number::{text, Style};
use crate::world::{BarrierSpec, ControllerSpec, ObserverSpec, PlantSpec, PoolSpec, SafetyFilterSpec, WorldFile};
use rand::{Rng, SeedableRng};
use std::path::Path;

/// What one job varies: the indices into the sweep's lists and the values.
#[derive(Clone, Copy, Debug)]
struct Knobs {
    controller: usize,
    kind: usize,
    speed: f64,
    seed: u64,
    pert: usize,
}

impl Sweep {
    /// The sweep field that produced `speed`.
    fn speed_field(&self, speed: f64) -> String {
        match &self.file.current_speed {
            Values::List(v) => match v.iter().position(|x| *x == speed) {
                Some(i) => format!("current_speed.List[{i}]"),
                None => "thresholds.max_speed".into(),
            },
            Values::Range { start, stop, .. } => {
                if speed == *stop {
                    "current_speed.Range.stop".into()
                } else if speed == *start {
                    "current_speed.Range.start".into()
                } else if self.file.thresholds.as_ref().is_some_and(|t| t.max_speed == speed) {
                    "thresholds.max_speed".into()
                } else {
                    "current_speed.Range".into()
                }
            }
        }
    }

    /// An error of the world validator on a world this sweep built, blamed on the sweep
    /// field that made the offending value (the base world itself was valid).
    fn blame(&self, e: Error, j: &Knobs) -> Error {
        let Knobs {
            controller,
            kind,
            speed,
            seed,
            pert,
        } = *j;
        let Error::Invalid { path, field, msg } = e else {
            return e;
        };
        let (n_cur, n_dist) = (
            match &self.base.plant {
                PlantSpec::Pool(p) => p.currents.len(),
                PlantSpec::Tank(t) => t.currents.len(),
                PlantSpec::SingleIntegrator => 0,
            },
            self.base.disturbances.len(),
        );
        let cur = match &self.base.plant {
            PlantSpec::Tank(_) => crate::world::fields::TANK.current(n_cur),
            _ => crate::world::fields::POOL.current(n_cur),
        };
        let sf = if let Some(rest) = field.strip_prefix(&cur) {
            match &self.file.current_kind[kind] {
                CurrentKind::Gust { .. } if rest.contains("frequency_hz") => {
                    format!("current_kind[{kind}].Gust.frequency_hz")
                }
                CurrentKind::Gust { .. } if rest.contains("amplitude") => format!("current_kind[{kind}].Gust.fraction"),
                CurrentKind::Vortex { .. } if rest.contains("core_radius") => {
                    format!("current_kind[{kind}].Vortex.core_radius")
                }
                _ => self.speed_field(speed),
            }
        } else if field.starts_with(&format!("disturbances[{n_dist}]")) {
            self.speed_field(speed)
        } else if field.starts_with("observer") {
            format!("controllers[{controller}].DgvfObserver.bandwidth")
        } else if let Some(rest) = field.strip_prefix("controller.FixedOrdering") {
            format!("controllers[{controller}].FixedOrdering{rest}")
        } else if field.starts_with("safety_filter") && self.file.safety_filter.is_some() {
            "safety_filter".into()
        } else if field.contains("vessel") && pert > 0 {
            format!("perturbations[{pert}]")
        } else if let Some(i) = self.file.seeds.iter().position(|s| *s == seed) {
            format!("seeds[{i}]")
        } else {
            "base".into()
        };
        // a path without a file name (never one the validator reports) names no file here
        let base = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Error::invalid(
            &self.source,
            sf,
            format!(
                "the world built for {} (speed {} m/s, seed {seed}) is refused by the world validator: {base}: {field}: {msg}",
                self.file.controllers[controller].label(),
                text(speed, Style::SWEEP_MESSAGE)
            ),
        )
    }

    /// Job indices of shard (k, n), k in 1..=n: those ≡ k − 1 (mod n).
    pub fn jobs(&self, shard: (usize, usize)) -> Vec<usize> {
        let total = self.cases.len() + self.bisections.len();
        (0..total).filter(|j| j % shard.1 == shard.0 - 1).collect()
    }

    /// A fingerprint of what the jobs compute (sweep, base world, crate version), so
    /// `merge` refuses shards of another sweep. An error if the sweep or the base world
    /// cannot be written as RON (an empty text would make all such sweeps alike).
    pub fn fingerprint(&self) -> Result<String> {
        let ron_text = |what: &str, r: std::result::Result<String, ron::Error>| {
            r.map_err(|e| {
                Error::invalid(
                    &self.source,
                    what,
                    format!("cannot be written as RON for the sweep's fingerprint: {e}"),
                )
            })
        };
        let text = format!(
            "{}\n{}\n{}",
            env!("CARGO_PKG_VERSION"),
            ron_text("sweep", ron::to_string(&self.file))?,
            ron_text("base", ron::to_string(&self.base))?
        );
        let h = fnv64(&text);
        Ok(format!("{h:016x} {} jobs", self.cases.len() + self.bisections.len()))
    }

    /// The world of one case: the base world with variant `variant` (an index into
    /// [`Sweep::variants`]: its controller and safety filter), current kind `kind` at
    /// `speed` (m/s) towards `dir_deg`, `seed`, and perturbation `pert`, validated.
    pub fn world(
        &self,
        variant: usize,
        kind: usize,
        speed: f64,
        dir_deg: f64,
        seed: u64,
        pert: usize,
    ) -> Result<crate::World> {
        let controller = self.variants[variant].controller;
        let j = Knobs {
            controller,
            kind,
            speed,
            seed,
            pert,
        };
        let mut f = self.base.clone();
        f.seed = seed;
        self.set_controller(&mut f, controller);
        match self.variants[variant].safety_filter {
            Some(false) => f.safety_filter = None,
            Some(true) if f.safety_filter.is_none() => {
                f.safety_filter = Some(SafetyFilterSpec::Barrier(BarrierSpec::default()));
            }
            _ => {}
        }
        let th = dir_deg.to_radians();
        let (s, c) = th.sin_cos();
        match &mut f.plant {
            PlantSpec::Pool(p) => {
                self.add_current(&mut p.currents, [p.center.0, p.center.1], kind, speed, (s, c));
                self.add_fault(p, kind);
                self.perturb_vessel(p, &j)?;
            }
            PlantSpec::Tank(t) => self.add_current(&mut t.currents, [t.center.0, t.center.1], kind, speed, (s, c)),
            PlantSpec::SingleIntegrator => self.add_si_drift(&mut f, speed, s, c),
        }
        let w = crate::world::LoadOptions::new()
            .check(false)
            .from_file(f.clone(), &self.base_path)
            .map_err(|e| self.blame(e, &j))?;
        match (&self.file.start_jitter, &f.robots) {
            (Some(jit), crate::world::RobotsSpec::Explicit(list)) => self.jittered(f.clone(), list, jit, w, seed),
            _ => Ok(w),
        }
    }

    /// The world `f` with its explicit start `list` perturbed by `jit`, drawn from `seed`:
    /// redrawn while two ω come closer than min(1.1 r, the base's closest pair) or the
    /// validator refuses the start (hulls overlapping each other or a wall).
    fn jittered(
        &self,
        f: WorldFile,
        list: &[crate::world::RobotStart],
        jit: &super::StartJitter,
        base: crate::World,
        seed: u64,
    ) -> Result<crate::World> {
        if jit.position_m == 0.0 && jit.heading_rad == 0.0 && jit.omega == 0.0 {
            return Ok(base);
        }
        let min_gap = (1.1 * base.safety_radius).min(closest_omega_pair(&base.omegas));
        let pool = !matches!(f.plant, PlantSpec::SingleIntegrator);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6a69_7474_6572_0001);
        let mut last = String::new();
        for _ in 0..super::MAX_JITTER_TRIES {
            let mut g = f.clone();
            let mut u = |a: f64| a * (2.0 * rng.random::<f64>() - 1.0);
            g.robots = crate::world::RobotsSpec::Explicit(
                list.iter()
                    .map(|r| crate::world::RobotStart {
                        position: r.position.iter().map(|x| x + u(jit.position_m)).collect(),
                        omega: r.omega + u(jit.omega),
                        heading: pool.then(|| r.heading.unwrap_or(0.0) + u(jit.heading_rad)),
                    })
                    .collect(),
            );
            match crate::world::LoadOptions::new()
                .check(false)
                .from_file(g, &self.base_path)
            {
                Ok(w) if closest_omega_pair(&w.omegas) >= min_gap => return Ok(w),
                Ok(_) => last = format!("two ω closer than {}", text(min_gap, Style::SWEEP_MESSAGE)),
                Err(e) => last = e.to_string(),
            }
        }
        Err(Error::invalid(
            &self.source,
            "start_jitter",
            format!(
                "no start for seed {seed} within {} draws keeps every ω pair at least {} apart and the hulls clear (last: {last}); use a smaller jitter",
                super::MAX_JITTER_TRIES,
                text(min_gap, Style::SWEEP_MESSAGE)
            ),
        ))
    }

    /// Controller variant `controller` in place of the base world's controller.
    fn set_controller(&self, f: &mut WorldFile, controller: usize) {
        let (k, big_r, r) = match &f.controller {
            ControllerSpec::Dgvf {
                k,
                sensing_radius,
                safety_radius,
                ..
            }
            | ControllerSpec::FixedOrdering {
                k,
                sensing_radius,
                safety_radius,
                ..
            } => (k.clone(), *sensing_radius, *safety_radius),
        };
        match &self.file.controllers[controller] {
            Variant::Dgvf => f.observer = None,
            Variant::DgvfObserver { bandwidth } => {
                let rate = match &f.plant {
                    PlantSpec::Pool(p) => p.guidance_hz,
                    PlantSpec::Tank(t) => t.guidance_hz,
                    PlantSpec::SingleIntegrator => 10.0,
                };
                f.observer = Some(ObserverSpec {
                    bandwidth: *bandwidth,
                    rate_hz: rate,
                });
            }
            Variant::FixedOrdering { kc, spacing, graph } => {
                f.controller = ControllerSpec::FixedOrdering {
                    k,
                    kc: *kc,
                    spacing: *spacing,
                    graph: graph.clone(),
                    sensing_radius: big_r,
                    safety_radius: r,
                };
                f.estimator = crate::world::EstimatorSpec::Exact;
                f.observer = None;
            }
        }
    }

    /// A pool or tank world's extra current of kind `kind` at `speed` towards
    /// (cos θ, sin θ) = (c, s); a vortex at the basin's centre.
    fn add_current(
        &self,
        currents: &mut Vec<crate::vessel::current::CurrentSpec>,
        center: [f64; 2],
        kind: usize,
        speed: f64,
        (s, c): (f64, f64),
    ) {
        use crate::vessel::current::CurrentSpec;
        let v = (speed * c, speed * s);
        match &self.file.current_kind[kind] {
            CurrentKind::Uniform => currents.push(CurrentSpec::Uniform {
                velocity: v,
                vertical: 0.0,
            }),
            CurrentKind::Gust { frequency_hz, fraction } => currents.push(CurrentSpec::Gust {
                base: v,
                amplitude: (fraction * v.0, fraction * v.1),
                frequency_hz: *frequency_hz,
                phase: 0.0,
            }),
            CurrentKind::Vortex { core_radius } => currents.push(CurrentSpec::Vortex {
                center: (center[0], center[1]),
                // Lamb–Oseen peak speed 0.638 Γ/(2π ρc) at ρ ≈ 1.12 ρc
                circulation: c.signum() * speed * 2.0 * std::f64::consts::PI * core_radius / 0.638_1,
                core_radius: *core_radius,
            }),
            CurrentKind::Turbulence { correlation_time_s } => currents.push(CurrentSpec::Turbulence {
                intensity: speed,
                correlation_time_s: *correlation_time_s,
                seed: None,
            }),
            // a uniform current with a fault the plant draws from the world's seed
            CurrentKind::Push { .. }
            | CurrentKind::MotorFault { .. }
            | CurrentKind::MocapDropout { .. }
            | CurrentKind::LatencyJitter { .. } => currents.push(CurrentSpec::Uniform {
                velocity: v,
                vertical: 0.0,
            }),
        }
    }

    /// The fault of kind `kind` in a pool world (pushes, a motor fault, mocap dropouts
    /// or latency jitter), drawn by the world from its seed.
    fn add_fault(&self, p: &mut PoolSpec, kind: usize) {
        match &self.file.current_kind[kind] {
            CurrentKind::Push {
                force_n,
                duration_s,
                count,
            } => {
                p.pushes = Some(crate::world::faults::PushSpec {
                    count: *count,
                    force_n: *force_n,
                    duration_s: *duration_s,
                    start_s: 0.0,
                    end_s: None,
                })
            }
            CurrentKind::MotorFault { scale } => {
                p.motor_fault = Some(crate::world::faults::MotorFaultSpec {
                    scale: *scale,
                    t_s: 0.0,
                    vessel: None,
                    motor: None,
                })
            }
            CurrentKind::MocapDropout { probability } => p.mocap.dropout_probability = *probability,
            CurrentKind::LatencyJitter { jitter_s } => p.mocap.latency_jitter_s = *jitter_s,
            _ => {}
        }
    }

    /// Perturbation `j.pert` of a pool world's vessel: seeded relative changes of the
    /// model, mass and inertia, and thrust limits, as vessel overrides.
    fn perturb_vessel(&self, p: &mut PoolSpec, j: &Knobs) -> Result<()> {
        let (seed, pert) = (j.seed, j.pert);
        let pt = &self.file.perturbations[pert];
        if pt.model_percent > 0.0 || pt.mass_percent > 0.0 || pt.thrust_percent > 0.0 {
            let dir = self.base_path.parent().unwrap_or(Path::new("."));
            let vessel =
                crate::vessel::model::Vessel::load(&dir.join(&p.vessel), p.vessel_overrides.as_ref(), &self.base_path)
                    .map_err(|e| self.blame(e, j))?;
            let mut v = vessel.file;
            let mut rng =
                rand_chacha::ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ pert as u64);
            let mut factor = |pc: f64| 1.0 + pc / 100.0 * (2.0 * rng.random::<f64>() - 1.0);
            let m = &mut v.model;
            for l in [
                &mut m.l1, &mut m.l2, &mut m.l3, &mut m.l4, &mut m.l5, &mut m.l6, &mut m.l7,
            ] {
                *l *= factor(pt.model_percent);
            }
            v.mass *= factor(pt.mass_percent);
            v.yaw_inertia *= factor(pt.mass_percent);
            let ft = factor(pt.thrust_percent);
            v.thrusters.max_thrust *= ft;
            v.thrusters.min_thrust *= ft;
            p.vessel_overrides = Some(crate::vessel::model::VesselOverrides {
                hull: None,
                mass: Some(v.mass),
                yaw_inertia: Some(v.yaw_inertia),
                model: Some(v.model),
                thrusters: Some(v.thrusters),
                tracker: None,
            });
        }
        Ok(())
    }

    /// A single-integrator world's constant dᵢ = speed · `si_direction` rotated by θ
    /// (none at speed 0).
    fn add_si_drift(&self, f: &mut WorldFile, speed: f64, s: f64, c: f64) {
        let dim = match &f.robots {
            crate::world::RobotsSpec::Explicit(v) => v.first().map_or(2, |r| r.position.len()),
            crate::world::RobotsSpec::Random { box_min, .. } => box_min.len(),
        };
        let mut d = self.file.si_direction.clone().unwrap_or_else(|| {
            let mut v = vec![0.0; dim];
            v[0] = 1.0;
            v
        });
        let (x, y) = (d[0], d[1]);
        d[0] = c * x - s * y;
        d[1] = s * x + c * y;
        if speed > 0.0 {
            f.disturbances.push(crate::world::DisturbanceSpec {
                robots: crate::world::RobotSelection::All,
                kind: crate::world::DisturbanceKind::Constant(d.iter().map(|v| v * speed).collect()),
            });
        }
    }

    /// The world of case `c`.
    pub fn case_world(&self, c: &Case) -> Result<crate::World> {
        self.world(c.variant, c.kind, c.speed, c.direction_deg, c.seed, c.perturbation)
    }
}

/// The smallest gap between two of `omegas` (+∞ for fewer than two).
fn closest_omega_pair(omegas: &[f64]) -> f64 {
    let mut w = omegas.to_vec();
    w.sort_by(f64::total_cmp);
    w.windows(2).map(|p| p[1] - p[0]).fold(f64::INFINITY, f64::min)
}

/// FNV-1a, 64 bit.
pub(super) fn fnv64(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A hash of a world's resolved start (positions, ω, headings), 16 hex digits.
pub fn start_fingerprint(w: &crate::World) -> String {
    let mut t = String::new();
    for (i, (p, o)) in w.positions.iter().zip(&w.omegas).enumerate() {
        let h = w.plant.headings().get(i).copied();
        t.push_str(&format!("{:?};{:?};{:?}\n", &p[..w.dim], o, h));
    }
    format!("{:016x}", fnv64(&t))
}
