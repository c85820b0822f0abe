//! Vessel files (RON): hull, rigid-body mass and yaw inertia, the identified model
//! l₁…l₇ (docs/model.md, "Pool vessels"), twin thrusters and tracker gains; their
//! validation, and the model's force and rates.
//!
//! Not covered: the tracker and motors that use these numbers (`tracker`), and the
//! rigid-body integration in the pool (`crate::engine`).
//!
//! Identified model on the velocity relative to the water (u surge, v sway, r yaw rate):
//! u̇ = l₁u + l₂vr + l₃τ₁, ṙ = l₄r + l₅τ₂, v̇ = l₆v + l₇ur, with
//! l₁ = −d₁₁/m₁₁, l₂ = m₂₂/m₁₁, l₃ = 1/m₁₁, l₄ = −d₃₃/m₃₃, l₅ = 1/m₃₃, l₆ = −d₂₂/m₂₂, l₇ = −m₁₁/m₂₂.
//! A rigid body already has u̇ = Fₓ/m + vr, v̇ = F_y/m − ur, ṙ = N/I_z, so the
//! hydrodynamic force that makes it obey the model is (body frame, N and N·m)
//! Fₓ = m(l₁u + l₂vr + l₃τ₁ − vr), F_y = m(l₆v + l₇ur + ur), N = I_z(l₄r + l₅τ₂),
//! see [`Vessel::body_force`].

use crate::error::{num, Bound, Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The hull's shape, in the body frame.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Hull {
    /// A box (m), x forward; each side in [10⁻³, 10³] m.
    Box {
        /// Along x (m).
        length: f64,
        /// Along y (m).
        width: f64,
        /// Along z (m).
        height: f64,
    },
    /// A convex hull of body-frame points (m): x forward, y to port, z up; 4 to 10,000
    /// points, each coordinate |p| ≤ 10³ m.
    Points(Vec<[f64; 3]>),
}

/// The identified model's coefficients (docs/model.md, "Pool vessels"). All required.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// −d₁₁/m₁₁ (1/s), surge damping: −10³ ≤ l1 < 0.
    pub l1: f64,
    /// m₂₂/m₁₁, 0 ≤ l2 ≤ 100.
    pub l2: f64,
    /// 1/m₁₁ (1/kg), 10⁻⁶ ≤ l3 ≤ 10³.
    pub l3: f64,
    /// −d₃₃/m₃₃ (1/s), yaw damping: −10³ ≤ l4 < 0.
    pub l4: f64,
    /// 1/m₃₃ (1/(kg·m²)), 10⁻⁹ ≤ l5 ≤ 10⁹.
    pub l5: f64,
    /// −d₂₂/m₂₂ (1/s), sway damping: −10³ ≤ l6 < 0.
    pub l6: f64,
    /// −m₁₁/m₂₂, −100 ≤ l7 ≤ 0.
    pub l7: f64,
}

/// Twin propellers, one each side of the centre line. All required.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Thrusters {
    /// Lateral offset b of each propeller from the centre line (m): τ₂ = (T_R − T_L)·b;
    /// 10⁻³ ≤ b ≤ 100.
    pub lateral_offset: f64,
    /// Lowest thrust of each motor (N), below max_thrust, |T| ≤ 10⁶.
    pub min_thrust: f64,
    /// Highest thrust of each motor (N), ≥ 10⁻⁶, |T| ≤ 10⁶.
    pub max_thrust: f64,
    /// First-order motor lag (s); 0 for none; 0 ≤ τ_m ≤ 100.
    pub time_constant: f64,
}

/// Gains and limits of the onboard velocity tracker (docs/model.md, "Tracker").
/// All required.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackerGains {
    /// Decay rate of the surge-speed error (1/s); 0 < λ ≤ 10³.
    pub surge_rate: f64,
    /// Decay rate of the yaw-rate error (1/s); 0 < λ ≤ 10³.
    pub yaw_rate_rate: f64,
    /// Desired yaw rate per radian of heading error (1/s); 0 < k ≤ 10³.
    pub heading_gain: f64,
    /// Largest surge speed asked for (m/s), 0 < u_max ≤ 100; faster references are
    /// scaled down keeping direction.
    pub max_surge: f64,
    /// Largest yaw rate asked for (rad/s), 0 < r_max ≤ 100.
    pub max_yaw_rate: f64,
}

/// A vessel file (RON) as written.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Vessel")]
pub struct VesselFile {
    /// Name of the vessel, for reports. Required.
    pub name: String,
    /// The hull's shape. Required.
    pub hull: Hull,
    /// Rigid-body mass m (kg), 10⁻³ ≤ m ≤ 10⁶.
    pub mass: f64,
    /// Rigid-body yaw inertia I_z (kg·m²), 10⁻⁹ ≤ I_z ≤ 10⁸.
    pub yaw_inertia: f64,
    /// The identified model. Required.
    pub model: Model,
    /// The propellers. Required.
    pub thrusters: Thrusters,
    /// The velocity tracker. Required.
    pub tracker: TrackerGains,
}

/// Fields a world may override in the vessel it refers to; each replaces the vessel
/// file's field whole and is checked as the file's is. Each defaults to none (the
/// file's own).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct VesselOverrides {
    /// Replaces `hull`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<Hull>,
    /// Replaces `mass` (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Replaces `yaw_inertia` (kg·m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_inertia: Option<f64>,
    /// Replaces `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// Replaces `thrusters`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrusters: Option<Thrusters>,
    /// Replaces `tracker`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracker: Option<TrackerGains>,
}

/// A validated vessel.
#[derive(Clone, Debug)]
pub struct Vessel {
    /// The vessel file it was read from.
    pub source: PathBuf,
    /// The file's contents, with the world's overrides applied.
    pub file: VesselFile,
    /// Hull outline in the body frame (x forward, y port), counter-clockwise convex polygon (m).
    pub outline: Vec<[f64; 2]>,
    /// Hull height (m) for 3D posing.
    pub height: f64,
}

impl Vessel {
    /// The identified model.
    pub fn model(&self) -> &Model {
        &self.file.model
    }

    /// Body-frame hydrodynamic and thrust force (Fₓ, F_y, N) that makes the rigid
    /// body obey the identified model on the water-relative velocity (u, v, r).
    #[inline]
    pub fn body_force(&self, u: f64, v: f64, r: f64, tau1: f64, tau2: f64) -> [f64; 3] {
        let l = &self.file.model;
        let (m, iz) = (self.file.mass, self.file.yaw_inertia);
        [
            m * (l.l1 * u + l.l2 * v * r + l.l3 * tau1 - v * r),
            m * (l.l6 * v + l.l7 * u * r + u * r),
            iz * (l.l4 * r + l.l5 * tau2),
        ]
    }

    /// (u̇, v̇, ṙ) of the identified model.
    #[inline]
    pub fn model_rates(&self, u: f64, v: f64, r: f64, tau1: f64, tau2: f64) -> [f64; 3] {
        let l = &self.file.model;
        [
            l.l1 * u + l.l2 * v * r + l.l3 * tau1,
            l.l6 * v + l.l7 * u * r,
            l.l4 * r + l.l5 * tau2,
        ]
    }

    /// Axis-aligned extent of the outline in the body frame (min, max) (m).
    pub fn extent(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.outline {
            for j in 0..2 {
                lo[j] = lo[j].min(p[j]);
                hi[j] = hi[j].max(p[j]);
            }
        }
        (lo, hi)
    }

    /// The outline placed at pose (x, y, ψ).
    pub fn outline_at(&self, pose: [f64; 3]) -> Vec<[f64; 2]> {
        let (s, c) = pose[2].sin_cos();
        self.outline
            .iter()
            .map(|p| [pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]])
            .collect()
    }

    /// Radius of the circle around the body origin that contains the hull (m).
    pub fn bounding_radius(&self) -> f64 {
        self.outline.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max)
    }

    /// Load `path` and apply `overrides`; errors name `path` (or `world` for overrides).
    pub fn load(path: &Path, overrides: Option<&VesselOverrides>, world: &Path) -> Result<Vessel> {
        let mut file: VesselFile = crate::config::read_ron(path)?;
        validate(&file, path, "")?;
        if let Some(o) = overrides {
            if let Some(h) = &o.hull {
                file.hull = h.clone();
            }
            if let Some(m) = o.mass {
                file.mass = m;
            }
            if let Some(i) = o.yaw_inertia {
                file.yaw_inertia = i;
            }
            if let Some(m) = o.model {
                file.model = m;
            }
            if let Some(t) = o.thrusters {
                file.thrusters = t;
            }
            if let Some(t) = o.tracker {
                file.tracker = t;
            }
            validate(&file, world, "plant.Pool.vessel_overrides.")?;
        }
        let hull_overridden = overrides.is_some_and(|o| o.hull.is_some());
        let (outline, height) = outline(&file.hull).map_err(|m| {
            if hull_overridden {
                Error::invalid(world, "plant.Pool.vessel_overrides.hull", m)
            } else {
                Error::invalid(path, "hull", m)
            }
        })?;
        Ok(Vessel {
            source: path.to_path_buf(),
            file,
            outline,
            height,
        })
    }
}

/// Documented ranges of the vessel file's numeric fields (see the field docs).
pub mod vessel_bounds {
    use crate::error::Bound;
    /// Rigid-body mass (kg).
    pub const MASS: Bound = Bound::closed(1e-3, 1e6, "m", "kg; Rapier's f32 mass and forces stay meaningful");
    /// Rigid-body yaw inertia (kg·m²).
    pub const YAW_INERTIA: Bound = Bound::closed(1e-9, 1e8, "I_z", "kg·m²; Rapier's f32 inertia stays meaningful");
    /// A damping coefficient l₁, l₄ or l₆ (1/s).
    pub const DAMPING: Bound = Bound::below(
        -1e3,
        0.0,
        "l",
        "1/s, −d/m: negative (damping; ≥ 0 makes the model unstable), and above −10³ 1/s so Rapier's explicit step can follow it",
    );
    /// The mass ratio l₂.
    pub const L2: Bound = Bound::closed(0.0, 100.0, "l2", "m₂₂/m₁₁, a mass ratio: positive and at most 100");
    /// The mass ratio l₇.
    pub const L7: Bound = Bound::closed(
        -100.0,
        0.0,
        "l7",
        "−m₁₁/m₂₂, a negative mass ratio of magnitude at most 100",
    );
    /// l₃ = 1/m₁₁ (1/kg).
    pub const L3: Bound = Bound::closed(
        1e-6,
        1e3,
        "l3",
        "1/kg, 1/m₁₁: at least 10⁻⁶ (a hull of at most 1000 t) and at most 10³ (at least 1 g)",
    );
    /// l₅ = 1/m₃₃ (1/(kg·m²)).
    pub const L5: Bound = Bound::closed(
        1e-9,
        1e9,
        "l5",
        "1/(kg·m²), 1/m₃₃: at least 10⁻⁹ (a turn a thrust can start) and finite in f32 products",
    );
    /// The propellers' lateral offset b (m).
    pub const LATERAL_OFFSET: Bound = Bound::closed(
        1e-3,
        100.0,
        "b",
        "m, propeller offset from the centre line: at least 1 mm, or the motors cannot turn the hull",
    );
    /// A motor thrust limit (N).
    pub const THRUST: Bound = Bound::sym(1e6, "T", "N per motor; Rapier's f32 forces stay meaningful");
    /// The motor lag τ_m (s).
    pub const TIME_CONSTANT: Bound = Bound::closed(0.0, 100.0, "τ_m", "s, motor lag; 0 for none");
    /// A tracker rate or gain (1/s).
    pub const RATE: Bound = Bound::above(
        0.0,
        1e3,
        "λ",
        "1/s, a tracker decay rate; at most 10³ 1/s (and rate·dt ≤ 0.5 at the physics rate)",
    );
    /// The largest surge speed asked for (m/s).
    pub const MAX_SURGE: Bound = Bound::above(0.0, 100.0, "u_max", "m/s, the largest surge speed asked for");
    /// The largest yaw rate asked for (rad/s).
    pub const MAX_YAW_RATE: Bound = Bound::above(0.0, 100.0, "r_max", "rad/s, the largest yaw rate asked for");
    /// A side of a box hull (m).
    pub const HULL_SIZE: Bound = Bound::closed(1e-3, 1e3, "size", "m; from a millimetre to the pool's ±1000 m");
    /// A coordinate of a hull point (m).
    pub const HULL_POINT: Bound = Bound::sym(1e3, "p", "m, body-frame coordinates within the pool's scale");
    /// Most points of a hull of points.
    pub const MAX_HULL_POINTS: usize = 10_000;
}

/// Where a vessel's fields are checked: the file that names them in errors, and the
/// prefix of their names (`plant.Pool.vessel_overrides.` for a world's overrides).
struct Fields<'a> {
    path: &'a Path,
    prefix: &'a str,
}

impl Fields<'_> {
    fn name(&self, field: &str) -> String {
        format!("{}{field}", self.prefix)
    }
    fn within(&self, field: &str, x: f64, b: &Bound) -> Result<f64> {
        b.check(self.path, &self.name(field), x)
    }
    fn err(&self, field: &str, msg: String) -> Error {
        Error::invalid(self.path, self.name(field), msg)
    }
}

/// Every field of `f` within its range, as [`Vessel::load`] checks a file at `path`.
pub(crate) fn validate_file(f: &VesselFile, path: &Path) -> Result<()> {
    validate_file_at(f, path, "")
}

/// [`validate_file`] for a vessel held in field `prefix` of another file (`vessel.`
/// of a trial.json), so errors name that file and field.
pub(crate) fn validate_file_at(f: &VesselFile, path: &Path, prefix: &str) -> Result<()> {
    validate(f, path, prefix)?;
    outline(&f.hull)
        .map(|_| ())
        .map_err(|m| Error::invalid(path, format!("{prefix}hull"), m))
}

/// Every field of `f` within its range, in the order of the file.
fn validate(f: &VesselFile, path: &Path, prefix: &str) -> Result<()> {
    let at = Fields { path, prefix };
    at.within("mass", f.mass, &vessel_bounds::MASS)?;
    at.within("yaw_inertia", f.yaw_inertia, &vessel_bounds::YAW_INERTIA)?;
    validate_model(&at, &f.model)?;
    validate_thrusters(&at, &f.thrusters)?;
    validate_tracker(&at, &f.tracker)?;
    validate_hull(&at, &f.hull)
}

fn validate_model(at: &Fields, l: &Model) -> Result<()> {
    for (name, v) in [("l1", l.l1), ("l4", l.l4), ("l6", l.l6)] {
        if v.is_finite() && v >= 0.0 {
            return Err(at.err(
                &format!("model.{name}"),
                format!(
                    "{} makes the model unstable: {name} = −d/m must be < 0 (damping)",
                    num(v)
                ),
            ));
        }
        at.within(&format!("model.{name}"), v, &vessel_bounds::DAMPING.named(name))?;
    }
    at.within("model.l2", l.l2, &vessel_bounds::L2)?;
    at.within("model.l3", l.l3, &vessel_bounds::L3)?;
    at.within("model.l5", l.l5, &vessel_bounds::L5)?;
    at.within("model.l7", l.l7, &vessel_bounds::L7)?;
    Ok(())
}

fn validate_thrusters(at: &Fields, t: &Thrusters) -> Result<()> {
    at.within(
        "thrusters.lateral_offset",
        t.lateral_offset,
        &vessel_bounds::LATERAL_OFFSET,
    )?;
    at.within(
        "thrusters.min_thrust",
        t.min_thrust,
        &vessel_bounds::THRUST.named("min_thrust"),
    )?;
    at.within(
        "thrusters.max_thrust",
        t.max_thrust,
        &vessel_bounds::THRUST.named("max_thrust"),
    )?;
    if t.max_thrust < 1e-6 {
        return Err(at.err(
            "thrusters.max_thrust",
            format!(
                "{} must be ≥ 1e-6 N (below it there is no forward thrust to speak of, and a trial's metrics are unbounded)",
                num(t.max_thrust)
            ),
        ));
    }
    if t.min_thrust >= t.max_thrust {
        return Err(at.err(
            "thrusters.min_thrust",
            format!(
                "{} must be below max_thrust = {} (limits in the wrong order?)",
                num(t.min_thrust),
                num(t.max_thrust)
            ),
        ));
    }
    crate::vessel::sign_then_range(
        at.path,
        &at.name("thrusters.time_constant"),
        t.time_constant,
        false,
        &vessel_bounds::TIME_CONSTANT,
    )?;
    Ok(())
}

fn validate_tracker(at: &Fields, g: &TrackerGains) -> Result<()> {
    at.within(
        "tracker.surge_rate",
        g.surge_rate,
        &vessel_bounds::RATE.named("surge_rate"),
    )?;
    at.within(
        "tracker.yaw_rate_rate",
        g.yaw_rate_rate,
        &vessel_bounds::RATE.named("yaw_rate_rate"),
    )?;
    at.within(
        "tracker.heading_gain",
        g.heading_gain,
        &vessel_bounds::RATE.named("heading_gain"),
    )?;
    at.within("tracker.max_surge", g.max_surge, &vessel_bounds::MAX_SURGE)?;
    at.within("tracker.max_yaw_rate", g.max_yaw_rate, &vessel_bounds::MAX_YAW_RATE)?;
    Ok(())
}

fn validate_hull(at: &Fields, h: &Hull) -> Result<()> {
    match h {
        Hull::Box { length, width, height } => {
            at.within("hull.Box.length", *length, &vessel_bounds::HULL_SIZE.named("length"))?;
            at.within("hull.Box.width", *width, &vessel_bounds::HULL_SIZE.named("width"))?;
            at.within("hull.Box.height", *height, &vessel_bounds::HULL_SIZE.named("height"))?;
        }
        Hull::Points(p) => {
            if p.len() > vessel_bounds::MAX_HULL_POINTS {
                return Err(at.err(
                    "hull.Points",
                    format!(
                        "{} points: at most {} are allowed",
                        p.len(),
                        vessel_bounds::MAX_HULL_POINTS
                    ),
                ));
            }
            for (k, q) in p.iter().enumerate() {
                for (j, v) in q.iter().enumerate() {
                    at.within(&format!("hull.Points[{k}][{j}]"), *v, &vessel_bounds::HULL_POINT)?;
                }
            }
        }
    }
    Ok(())
}

/// The hull's plan-view outline (convex, counter-clockwise) and height.
pub(crate) fn outline(h: &Hull) -> std::result::Result<(Vec<[f64; 2]>, f64), String> {
    match h {
        Hull::Box { length, width, height } => {
            let (a, b) = (0.5 * length, 0.5 * width);
            Ok((vec![[a, -b], [a, b], [-a, b], [-a, -b]], *height))
        }
        Hull::Points(p) => {
            if p.len() < 4 {
                return Err(format!("a hull of points needs at least 4 points, got {}", p.len()));
            }
            let zmin = p.iter().map(|q| q[2]).fold(f64::INFINITY, f64::min);
            let zmax = p.iter().map(|q| q[2]).fold(f64::NEG_INFINITY, f64::max);
            let hull = convex_hull_2d(p.iter().map(|q| [q[0], q[1]]).collect());
            if hull.len() < 3 {
                return Err("the hull's points are collinear in plan view".into());
            }
            Ok((hull, (zmax - zmin).max(1e-3)))
        }
    }
}

/// Whether two convex polygons overlap or touch (separating-axis test).
pub fn convex_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    for (p, q) in [(a, b), (b, a)] {
        for k in 0..p.len() {
            let (e0, e1) = (p[k], p[(k + 1) % p.len()]);
            let n = [e1[1] - e0[1], e0[0] - e1[0]];
            let proj = |s: &[[f64; 2]]| {
                s.iter()
                    .map(|v| v[0] * n[0] + v[1] * n[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
            };
            let (a0, a1) = proj(p);
            let (b0, b1) = proj(q);
            if a1 < b0 || b1 < a0 {
                return false;
            }
        }
    }
    true
}

/// Andrew's monotone chain; counter-clockwise, no repeated points.
fn convex_hull_2d(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_body_plus_force_equals_identified_model() {
        // u̇ = Fₓ/m + vr, v̇ = F_y/m − ur, ṙ = N/I must reproduce the model's rates.
        let v = Vessel {
            source: PathBuf::new(),
            file: VesselFile {
                name: "t".into(),
                hull: Hull::Box {
                    length: 0.3,
                    width: 0.12,
                    height: 0.06,
                },
                mass: 1.0,
                yaw_inertia: 0.0087,
                model: Model {
                    l1: -1.0,
                    l2: 1.6,
                    l3: 0.9,
                    l4: -1.0,
                    l5: 77.0,
                    l6: -3.3,
                    l7: -0.6,
                },
                thrusters: Thrusters {
                    lateral_offset: 0.05,
                    min_thrust: -0.5,
                    max_thrust: 1.0,
                    time_constant: 0.05,
                },
                tracker: TrackerGains {
                    surge_rate: 2.0,
                    yaw_rate_rate: 8.0,
                    heading_gain: 2.5,
                    max_surge: 1.0,
                    max_yaw_rate: 2.0,
                },
            },
            outline: vec![],
            height: 0.06,
        };
        let (u, vv, r, t1, t2) = (0.7, -0.1, 0.8, 0.5, 0.01);
        let f = v.body_force(u, vv, r, t1, t2);
        let rb = [f[0] / 1.0 + vv * r, f[1] / 1.0 - u * r, f[2] / 0.0087];
        let m = v.model_rates(u, vv, r, t1, t2);
        for j in 0..3 {
            assert!((rb[j] - m[j]).abs() < 1e-12);
        }
    }

    #[test]
    fn hull_of_points() {
        let h = convex_hull_2d(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]);
        assert_eq!(h.len(), 4);
    }
}
