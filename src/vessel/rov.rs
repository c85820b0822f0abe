//! Underwater vehicles: Fossen's 6-DOF model, the vehicle file, thrust allocation and
//! the low-level tracker (docs/model.md, "Underwater vehicles").
//!
//! Body frame x forward, y to port, z up (FLU), origin at the centre of gravity on
//! principal axes; world frame z up. ν = (u, v, w, p, q, r) in the body frame,
//! ν_r = ν − ν_c relative to the water (the current is irrotational: ω_r = ω).
//!
//! (M_RB + M_A) ν̇ = τ + g(η) − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r + M_A ν̇_c
//!
//! - M_RB = diag(m, m, m, I_x, I_y, I_z), M_A = diag of the added masses (positive).
//! - C_RB(ν)ν = (m ω×v, ω×(Iω)); C_A(ν_r)ν_r = (ω×(A v_r), v_r×(A v_r) + ω×(Bω)),
//!   A, B the linear and angular added masses. Both are skew: they do no work.
//! - D(ν_r)ν_r = D_l ν_r + D_q |ν_r| ν_r, diagonal, positive coefficients.
//! - g(η): weight W = m g at the centre of gravity, buoyancy B = ρ g ∇ at r_b, both
//!   along the world vertical: force Rᵀ(0, 0, B − W), moment r_b × Rᵀ(0, 0, B).
//! - ν̇_c: the water's acceleration seen from the body, Rᵀ DV_c/Dt − ω × v_c.
//!
//! Published parameters use Fossen's NED/FRD frames (x forward, y starboard, z down);
//! a file says which frame it uses and [`Vehicle::load`] converts once: y and z flip
//! for positions, directions, forces and moments (diagonal coefficients keep their
//! values). Units: SI (kg, m, s, N, N·m, rad).

use crate::config::read_ron;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The frame a vehicle file's vectors are written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BodyFrame {
    /// Fossen's x forward, y starboard, z down (published models).
    Frd,
    /// x forward, y port, z up (this crate's).
    Flu,
}

/// One thruster: where it sits, which way it pushes, how hard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSpec {
    /// Position relative to the centre of gravity (m, file frame).
    pub position: [f64; 3],
    /// Direction of a positive thrust (file frame; normalised at load).
    pub direction: [f64; 3],
}

/// Thruster limits, shared by all thrusters of a vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterLimits {
    /// Largest forward thrust (N), > 0.
    pub max_forward: f64,
    /// Largest reverse thrust (N, as a positive number), ≥ 0.
    pub max_reverse: f64,
    /// Spin-up time constant of a first-order lag (s), ≥ 0 (0: no lag).
    pub time_constant: f64,
}

/// Gains of the low-level tracker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RovTrackerGains {
    /// Rate at which surge, sway and heave errors decay (1/s). Default 2.
    #[serde(default = "default_velocity_rate")]
    pub velocity_rate: f64,
    /// Rate at which the yaw-rate error decays (1/s). Default 4.
    #[serde(default = "default_yaw_rate_rate")]
    pub yaw_rate_rate: f64,
    /// Heading gain toward the horizontal direction of motion (1/s). Default 1.5.
    #[serde(default = "default_heading_gain")]
    pub heading_gain: f64,
    /// Largest speed the tracker asks for (m/s). Default 1.
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    /// Largest yaw rate the tracker asks for (rad/s). Default 1.
    #[serde(default = "default_max_yaw_rate")]
    pub max_yaw_rate: f64,
    /// Roll and pitch held level at this rate λ (1/s; critically damped, both poles at
    /// −λ) by the thrusters; 0 (the default) leaves them to the restoring moments.
    /// 0 ≤ λ ≤ 100. A layout that cannot produce roll or pitch moments ignores it.
    #[serde(default)]
    pub level_rate: f64,
}

fn default_velocity_rate() -> f64 {
    2.0
}
fn default_yaw_rate_rate() -> f64 {
    4.0
}
fn default_heading_gain() -> f64 {
    1.5
}
fn default_max_speed() -> f64 {
    1.0
}
fn default_max_yaw_rate() -> f64 {
    1.0
}

impl Default for RovTrackerGains {
    fn default() -> Self {
        RovTrackerGains {
            velocity_rate: default_velocity_rate(),
            yaw_rate_rate: default_yaw_rate_rate(),
            heading_gain: default_heading_gain(),
            max_speed: default_max_speed(),
            max_yaw_rate: default_max_yaw_rate(),
            level_rate: 0.0,
        }
    }
}

fn default_density() -> f64 {
    1000.0
}
fn default_gravity() -> f64 {
    9.81
}

/// A vehicle file as written (RON `Vehicle(..)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Vehicle")]
pub struct VehicleFile {
    /// Name.
    pub name: String,
    /// Frame of every vector below.
    pub frame: BodyFrame,
    /// Hull as a box: length (x), width (y), height (z), m, centred on the centre of
    /// gravity.
    pub hull: [f64; 3],
    /// Mass m (kg), in [1e-3, 1e5].
    pub mass: f64,
    /// Displaced volume ∇ (m³), in [1e-6, 1e3].
    pub volume: f64,
    /// Water density ρ (kg/m³). Default 1000.
    #[serde(default = "default_density")]
    pub water_density: f64,
    /// Gravity g (m/s²). Default 9.81.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Principal moments of inertia about the centre of gravity (I_x, I_y, I_z), kg·m².
    pub inertia: [f64; 3],
    /// Added masses (X_u̇, Y_v̇, Z_ẇ in kg; K_ṗ, M_q̇, N_ṙ in kg·m²), as positive numbers.
    pub added_mass: [f64; 6],
    /// Linear damping (N·s/m ×3, N·m·s ×3), ≥ 0.
    pub linear_damping: [f64; 6],
    /// Quadratic damping (N·s²/m² ×3, N·m·s² ×3), ≥ 0.
    pub quadratic_damping: [f64; 6],
    /// Centre of buoyancy relative to the centre of gravity (m, file frame).
    pub center_of_buoyancy: [f64; 3],
    /// Thrusters.
    pub thrusters: Vec<ThrusterSpec>,
    /// Their limits.
    pub limits: ThrusterLimits,
    /// Tracker gains (defaults as documented on [`RovTrackerGains`]).
    #[serde(default)]
    pub tracker: RovTrackerGains,
}

/// A validated vehicle, everything in the body frame FLU.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// Where it was read from.
    pub source: PathBuf,
    /// The file as read.
    pub file: VehicleFile,
    /// Diagonal of M_RB + M_A.
    pub mass_diag: [f64; 6],
    /// Centre of buoyancy (m, FLU).
    pub r_b: [f64; 3],
    /// Thruster positions and unit directions (FLU).
    pub thrusters: Vec<([f64; 3], [f64; 3])>,
    /// Thruster configuration matrix T (6 × thrusters): τ = T f.
    pub config: Vec<[f64; 6]>,
    /// Pseudo-inverse of T (thrusters × 6) for allocation.
    pub allocation: Vec<[f64; 6]>,
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn flu(frame: BodyFrame, v: [f64; 3]) -> [f64; 3] {
    match frame {
        BodyFrame::Flu => v,
        BodyFrame::Frd => [v[0], -v[1], -v[2]],
    }
}

/// `v` within [lo, hi] (in `unit`), else an error naming the vehicle file's `field`.
fn check_range(path: &Path, field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::invalid(
            path,
            field,
            format!(
                "{} is out of range; allowed {} ≤ {field} ≤ {} ({unit})",
                crate::error::num(v),
                crate::error::num(lo),
                crate::error::num(hi)
            ),
        ))
    }
}

/// The vehicle's body, motor limits and tracker gains, each within a range no real
/// vehicle leaves, checked in the order of the file.
fn check_body(file: &VehicleFile, path: &Path) -> Result<()> {
    let range = |field: &str, v: f64, lo: f64, hi: f64, unit: &str| check_range(path, field, v, lo, hi, unit);
    range("mass", file.mass, 1e-3, 1e5, "kg")?;
    range("volume", file.volume, 1e-6, 1e3, "m³")?;
    range("water_density", file.water_density, 1.0, 1e4, "kg/m³")?;
    range("gravity", file.gravity, 0.0, 100.0, "m/s²")?;
    for (k, h) in file.hull.iter().enumerate() {
        range(&format!("hull[{k}]"), *h, 1e-3, 100.0, "m")?;
    }
    for (k, i) in file.inertia.iter().enumerate() {
        range(&format!("inertia[{k}]"), *i, 1e-6, 1e6, "kg·m²")?;
    }
    for (name, v, hi) in [
        ("added_mass", &file.added_mass, 1e5),
        ("linear_damping", &file.linear_damping, 1e6),
        ("quadratic_damping", &file.quadratic_damping, 1e6),
    ] {
        for (k, x) in v.iter().enumerate() {
            range(&format!("{name}[{k}]"), *x, 0.0, hi, "SI, ≥ 0")?;
        }
    }
    for (k, x) in file.center_of_buoyancy.iter().enumerate() {
        range(&format!("center_of_buoyancy[{k}]"), *x, -10.0, 10.0, "m")?;
    }
    range("limits.max_forward", file.limits.max_forward, 1e-6, 1e5, "N")?;
    range("limits.max_reverse", file.limits.max_reverse, 0.0, 1e5, "N")?;
    range("limits.time_constant", file.limits.time_constant, 0.0, 10.0, "s")?;
    let g = &file.tracker;
    range("tracker.velocity_rate", g.velocity_rate, 1e-3, 100.0, "1/s")?;
    range("tracker.yaw_rate_rate", g.yaw_rate_rate, 1e-3, 100.0, "1/s")?;
    range("tracker.heading_gain", g.heading_gain, 0.0, 100.0, "1/s")?;
    range("tracker.max_speed", g.max_speed, 1e-3, 100.0, "m/s")?;
    range("tracker.max_yaw_rate", g.max_yaw_rate, 1e-3, 100.0, "rad/s")?;
    range("tracker.level_rate", g.level_rate, 0.0, 100.0, "1/s")
}

/// Each thruster's position and unit direction in the body frame (FLU), and the
/// configuration matrix of their rows (direction, moment arm × direction).
#[allow(clippy::type_complexity)]
fn thruster_layout(file: &VehicleFile, path: &Path) -> Result<(Vec<([f64; 3], [f64; 3])>, Vec<[f64; 6]>)> {
    if file.thrusters.is_empty() || file.thrusters.len() > 32 {
        return Err(Error::invalid(
            path,
            "thrusters",
            format!("{} thrusters; allowed 1 to 32", file.thrusters.len()),
        ));
    }
    let mut thrusters = Vec::with_capacity(file.thrusters.len());
    let mut config = Vec::with_capacity(file.thrusters.len());
    for (k, t) in file.thrusters.iter().enumerate() {
        for j in 0..3 {
            check_range(
                path,
                &format!("thrusters[{k}].position[{j}]"),
                t.position[j],
                -100.0,
                100.0,
                "m",
            )?;
            check_range(
                path,
                &format!("thrusters[{k}].direction[{j}]"),
                t.direction[j],
                -1e3,
                1e3,
                "–",
            )?;
        }
        let d = flu(file.frame, t.direction);
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(n > 1e-9) {
            return Err(Error::invalid(
                path,
                format!("thrusters[{k}].direction"),
                "must not be zero",
            ));
        }
        let d = [d[0] / n, d[1] / n, d[2] / n];
        let p = flu(file.frame, t.position);
        let m = cross(p, d);
        config.push([d[0], d[1], d[2], m[0], m[1], m[2]]);
        thrusters.push((p, d));
    }
    Ok((thrusters, config))
}

impl Vehicle {
    /// Read and validate a vehicle file; errors name the file and field.
    pub fn load(path: &Path) -> Result<Vehicle> {
        let file: VehicleFile = read_ron(path)?;
        Vehicle::from_file(file, path)
    }

    /// Validate a vehicle file already read: the body's numbers, then the thruster
    /// layout, which must be able to steer surge, sway, heave and yaw.
    pub fn from_file(file: VehicleFile, path: &Path) -> Result<Vehicle> {
        check_body(&file, path)?;
        let (thrusters, config) = thruster_layout(&file, path)?;
        let allocation = pseudo_inverse(&config).ok_or_else(|| {
            Error::invalid(
                path,
                "thrusters",
                "the layout cannot produce surge, sway, heave and yaw independently (its configuration matrix has rank < 4 on them)",
            )
        })?;
        let m = file.mass;
        let i = file.inertia;
        let a = file.added_mass;
        Ok(Vehicle {
            source: path.to_path_buf(),
            mass_diag: [m + a[0], m + a[1], m + a[2], i[0] + a[3], i[1] + a[4], i[2] + a[5]],
            r_b: flu(file.frame, file.center_of_buoyancy),
            thrusters,
            config,
            allocation,
            file,
        })
    }

    /// Weight W = m g and buoyancy B = ρ g ∇ (N).
    pub fn weight_buoyancy(&self) -> (f64, f64) {
        let f = &self.file;
        (f.mass * f.gravity, f.water_density * f.gravity * f.volume)
    }

    /// ν̇ of the model. `nu`: body velocity; `nu_c`: the water's velocity in the body
    /// frame (linear; angular ignored); `nu_c_dot`: its rate seen from the body; `up`:
    /// the world's vertical in the body frame (Rᵀ e_z); `tau`: thrust forces and
    /// moments (body frame).
    pub fn accel(&self, nu: &[f64; 6], nu_c: [f64; 3], nu_c_dot: [f64; 3], up: [f64; 3], tau: &[f64; 6]) -> [f64; 6] {
        let f = &self.file;
        let v = [nu[0], nu[1], nu[2]];
        let w = [nu[3], nu[4], nu[5]];
        let vr = [v[0] - nu_c[0], v[1] - nu_c[1], v[2] - nu_c[2]];
        let m = f.mass;
        let ia = f.inertia;
        let a = &f.added_mass;
        let iw = [ia[0] * w[0], ia[1] * w[1], ia[2] * w[2]];
        let av = [a[0] * vr[0], a[1] * vr[1], a[2] * vr[2]];
        let bw = [a[3] * w[0], a[4] * w[1], a[5] * w[2]];
        // Coriolis–centripetal, rigid body and added mass
        let crb_l = cross(w, v);
        let crb_a = cross(w, iw);
        let ca_l = cross(w, av);
        let ca_a1 = cross(vr, av);
        let ca_a2 = cross(w, bw);
        let rel = [vr[0], vr[1], vr[2], w[0], w[1], w[2]];
        let (wt, b) = self.weight_buoyancy();
        let fb = [up[0] * b, up[1] * b, up[2] * b];
        let mb = cross(self.r_b, fb);
        let restoring = [
            up[0] * (b - wt),
            up[1] * (b - wt),
            up[2] * (b - wt),
            mb[0],
            mb[1],
            mb[2],
        ];
        let mut out = [0.0; 6];
        for k in 0..6 {
            let coriolis = if k < 3 {
                m * crb_l[k] + ca_l[k]
            } else {
                crb_a[k - 3] + ca_a1[k - 3] + ca_a2[k - 3]
            };
            let damping = f.linear_damping[k] * rel[k] + f.quadratic_damping[k] * rel[k].abs() * rel[k];
            let added = if k < 3 { a[k] * nu_c_dot[k] } else { 0.0 };
            out[k] = (tau[k] + restoring[k] - coriolis - damping + added) / self.mass_diag[k];
        }
        out
    }

    /// Kinetic energy ½ νᵀ(M_RB + M_A)ν (J).
    pub fn kinetic_energy(&self, nu: &[f64; 6]) -> f64 {
        (0..6).map(|k| 0.5 * self.mass_diag[k] * nu[k] * nu[k]).sum()
    }

    /// Thrusts that give `tau` (body forces and moments) within every thruster's limits,
    /// keeping priorities under saturation (docs/model.md, "Underwater vehicles"):
    /// when the pseudo-inverse T⁺τ is within the limits it is the answer; otherwise the
    /// wrench is served level by level in [`ALLOCATION_LEVELS`] order (roll and pitch,
    /// heave, yaw, surge and sway), each level's part T⁺τ_level added at the largest
    /// scale s ∈ [0, 1] that keeps every thrust within its limits, so a level keeps its
    /// direction and no later level changes what an earlier one got (T T⁺ = I on the
    /// actuated rows). Returns whether any level was scaled down (saturated).
    /// No allocation: two passes over the pseudo-inverse per level.
    pub fn allocate(&self, tau: &[f64; 6], out: &mut [f64]) -> bool {
        let l = &self.file.limits;
        let (lo, hi) = (-l.max_reverse, l.max_forward);
        let mut inside = true;
        for (k, row) in self.allocation.iter().enumerate() {
            let f: f64 = (0..6).map(|j| row[j] * tau[j]).sum();
            inside &= (lo..=hi).contains(&f);
            out[k] = f;
        }
        if inside {
            return false;
        }
        out.iter_mut().for_each(|f| *f = 0.0);
        let mut saturated = false;
        for level in ALLOCATION_LEVELS {
            let part = |row: &[f64; 6]| -> f64 { level.iter().map(|&j| row[j] * tau[j]).sum() };
            let mut s = 1.0_f64;
            for (row, &f) in self.allocation.iter().zip(out.iter()) {
                let d = part(row);
                if d > 0.0 {
                    s = s.min((hi - f) / d);
                } else if d < 0.0 {
                    s = s.min((lo - f) / d);
                }
            }
            let s = s.max(0.0);
            saturated |= s < 1.0;
            if s > 0.0 {
                for (row, f) in self.allocation.iter().zip(out.iter_mut()) {
                    *f = (*f + s * part(row)).clamp(lo, hi);
                }
            }
        }
        saturated
    }

    /// τ = T f for thrusts `f`.
    pub fn wrench(&self, f: &[f64]) -> [f64; 6] {
        let mut tau = [0.0; 6];
        for (col, &fk) in self.config.iter().zip(f) {
            for j in 0..6 {
                tau[j] += col[j] * fk;
            }
        }
        tau
    }
}

/// The allocation's priority levels under saturation, first served first: roll and
/// pitch (rows 3, 4), heave (2), yaw (5), surge and sway (0, 1).
pub const ALLOCATION_LEVELS: [&[usize]; 4] = [&[3, 4], &[2], &[5], &[0, 1]];

/// Moore–Penrose pseudo-inverse Tᵀ(TTᵀ)⁻¹ of a 6 × n configuration matrix given by
/// columns, on the rows it can actuate: rows (roll, pitch) that the layout cannot
/// produce are dropped; None when surge, sway, heave or yaw is among them.
fn pseudo_inverse(cols: &[[f64; 6]]) -> Option<Vec<[f64; 6]>> {
    // rows kept: those whose Gram matrix stays well conditioned, greedily
    let gram = |rows: &[usize]| -> Vec<Vec<f64>> {
        rows.iter()
            .map(|&i| rows.iter().map(|&j| cols.iter().map(|c| c[i] * c[j]).sum()).collect())
            .collect()
    };
    let mut rows: Vec<usize> = Vec::new();
    for r in 0..6 {
        let mut trial = rows.clone();
        trial.push(r);
        if invert(&gram(&trial)).is_some() {
            rows = trial;
        } else if matches!(r, 0 | 1 | 2 | 5) {
            return None;
        }
    }
    let g = invert(&gram(&rows))?;
    // T⁺ = Tᵀ G⁻¹ on the kept rows; zero on the dropped ones
    Some(
        cols.iter()
            .map(|c| {
                let mut out = [0.0; 6];
                for (a, &ra) in rows.iter().enumerate() {
                    out[ra] = rows.iter().enumerate().map(|(b, &rb)| c[rb] * g[b][a]).sum();
                }
                out
            })
            .collect(),
    )
}

/// Inverse of a small SPD matrix by Gauss–Jordan with pivoting; None if singular
/// (pivot below 1e-9 of the largest diagonal).
fn invert(m: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = m.len();
    let scale = (0..n).map(|i| m[i][i].abs()).fold(0.0, f64::max).max(1e-300);
    let mut a: Vec<Vec<f64>> = m.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if !(a[p][c].abs() > 1e-9 * scale) {
            return None;
        }
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for j in 0..n {
            a[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..n {
            if r != c {
                let f = a[r][c];
                for j in 0..n {
                    a[r][j] -= f * a[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    Some(inv)
}

/// The tracker's generalised force for a desired body velocity `nu_d` (surge, sway,
/// heave, yaw rate): feedback linearisation of [`Vehicle::accel`], so that each
/// controlled error decays at its rate without saturation or motor lag. Roll φ and
/// pitch θ (from `up`, the world's up in the body frame: φ = atan2(u_y, u_z),
/// θ = atan2(−u_x, √(u_y² + u_z²))) are held level with ṗ = −2λp − λ²φ,
/// q̇ = −2λq − λ²θ when `tracker.level_rate` λ > 0, else left to the restoring moments.
pub fn rov_track(
    veh: &Vehicle,
    nu: &[f64; 6],
    nu_d: [f64; 4],
    nu_c: [f64; 3],
    nu_c_dot: [f64; 3],
    up: [f64; 3],
) -> [f64; 6] {
    let g = &veh.file.tracker;
    // the model's acceleration with no thrust, to be cancelled on the controlled axes
    let free = veh.accel(nu, nu_c, nu_c_dot, up, &[0.0; 6]);
    let lam = g.level_rate;
    let (roll, pitch) = (up[1].atan2(up[2]), (-up[0]).atan2(up[1].hypot(up[2])));
    let want = [
        -g.velocity_rate * (nu[0] - nu_d[0]),
        -g.velocity_rate * (nu[1] - nu_d[1]),
        -g.velocity_rate * (nu[2] - nu_d[2]),
        -2.0 * lam * nu[3] - lam * lam * roll,
        -2.0 * lam * nu[4] - lam * lam * pitch,
        -g.yaw_rate_rate * (nu[5] - nu_d[3]),
    ];
    let mut tau = [0.0; 6];
    for k in 0..6 {
        if lam > 0.0 || !matches!(k, 3 | 4) {
            tau[k] = veh.mass_diag[k] * (want[k] - free[k]);
        }
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn bluerov() -> Vehicle {
        Vehicle::load(Path::new("vessels/bluerov2-heavy.ron")).unwrap()
    }

    /// The pseudo-inverse allocates any surge/sway/heave/yaw wrench exactly when
    /// unsaturated: T T⁺ τ = τ on the actuated rows.
    #[test]
    fn allocation_reproduces_the_wrench() {
        let v = bluerov();
        let tau = [10.0, -5.0, 8.0, 0.0, 0.0, 1.5];
        let mut f = vec![0.0; v.thrusters.len()];
        assert!(!v.allocate(&tau, &mut f));
        let back = v.wrench(&f);
        for k in [0, 1, 2, 5] {
            assert!((back[k] - tau[k]).abs() < 1e-9, "{k}: {} vs {}", back[k], tau[k]);
        }
    }

    /// C_RB and C_A do no work: d/dt ½νᵀMν = νᵀ(τ + g − D) only.
    #[test]
    fn coriolis_terms_do_no_work() {
        let mut v = bluerov();
        v.file.linear_damping = [0.0; 6];
        v.file.quadratic_damping = [0.0; 6];
        v.file.gravity = 0.0;
        let nu = [0.3, -0.2, 0.1, 0.4, -0.7, 0.9];
        let a = v.accel(&nu, [0.0; 3], [0.0; 3], [0.0, 0.0, 1.0], &[0.0; 6]);
        let power: f64 = (0..6).map(|k| v.mass_diag[k] * nu[k] * a[k]).sum();
        assert!(power.abs() < 1e-12, "{power}");
    }
}
