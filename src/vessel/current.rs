//! Water currents V_c(p, t) (m/s), with the material acceleration
//! DV_c/Dt = ∂V_c/∂t + (∇V_c) ṗ that a body moving through the field sees: in the pool
//! plane ([`Current::sample`]) and in a tank's 3D water ([`Current::sample3`]).
//!
//! Kinds: uniform (in tanks with an optional vertical component); linear shear
//! V = V₀ + G p; depth shear V = V₀ + z ∂V/∂z (tanks only: horizontal water whose
//! speed changes linearly with the world height z); a Lamb–Oseen vortex (a vertical
//! column) V_θ(ρ) = Γ/(2πρ) (1 − e^{−ρ²/ρ_c²}); time-varying gusts
//! V = V₀ + A sin(2πft + φ); and a gridded field read from CSV (`x,y,vx,vy` with
//! bilinear interpolation, or, tanks only, `x,y,z,vx,vy,vz` with trilinear), on a
//! regular grid, clamped at the edges. Several currents add up. The planar kinds act
//! the same at every depth with no vertical component. See docs/model.md, "Currents".
//!
//! Not covered: how the pool applies a current to a hull (`crate::engine`), and the
//! checks that need the pool (its speed over the walls, a gust against physics_hz),
//! which the world's validation makes.

use super::sign_then_range;
use crate::error::{num, Bound, Error, Result};

/// Largest current speed anywhere in the pool (m/s): the identified vessel model and
/// Rapier's f32 forces mean nothing far beyond it (pool currents are below 1 m/s).
pub const SPEED: Bound = Bound::closed(
    0.0,
    100.0,
    "|V|",
    "m/s; the vessel model and Rapier's f32 forces are meaningless far beyond the vessel's own speed",
);
/// A velocity component (m/s) of a Uniform, Shear base, Gust or Grid current.
pub const VELOCITY: Bound = Bound::sym(100.0, "v", "m/s, at most the largest current speed");
/// A Shear gradient component (1/s).
pub const GRADIENT: Bound = Bound::sym(
    100.0,
    "∂V/∂p",
    "1/s; the material acceleration G·ṗ and the speed over the pool must stay representable",
);
/// A Vortex circulation Γ (m²/s).
pub const CIRCULATION: Bound = Bound::sym(1e4, "Γ", "m²/s; the peak speed ≈ 0.64·Γ/(2πρ_c) must stay ≤ 100 m/s");
/// A Vortex core radius ρ_c (m).
pub const CORE_RADIUS: Bound = Bound::closed(
    1e-2,
    1e4,
    "ρ_c",
    "m; a thinner core makes the velocity gradient Γ/(2πρ_c²) explode",
);
/// A Gust frequency (Hz).
pub const FREQUENCY: Bound = Bound::closed(0.0, 100.0, "frequency_hz", "Hz; at most a tenth of physics_hz");
/// A Gust phase (rad).
pub const PHASE: Bound = Bound::sym(1e6, "phase", "rad; sin loses precision beyond");
/// Coordinates of a Grid current's points (m), as the pool's walls.
pub const GRID_COORD: Bound = Bound::sym(1e3, "x", "m, within the pool's ±1000 m");
/// Smallest spacing of a Grid current's points (m).
pub const GRID_MIN_SPACING: f64 = 1e-3;
/// A Turbulence intensity σ (m/s): the stationary standard deviation per axis.
pub const TURBULENCE_INTENSITY: Bound = Bound::closed(0.0, 10.0, "intensity", "m/s, the standard deviation per axis");
/// A Turbulence correlation time τ (s).
pub const CORRELATION_TIME: Bound = Bound::closed(
    0.1,
    1e3,
    "correlation_time_s",
    "s; the series is sampled at τ/20, so a shorter τ needs more samples than a run may hold",
);
/// Most samples of a Turbulence series (t_end / (τ/20)); 16 MB each.
pub const TURBULENCE_MAX_SAMPLES: usize = 1_000_000;
/// Samples of a Turbulence series per correlation time.
pub const TURBULENCE_SAMPLES_PER_TAU: f64 = 20.0;
/// Most currents a pool or tank may hold: each is evaluated for every hull at every
/// physics step, and each grid may hold [`GRID_MAX_POINTS`].
pub const MAX_CURRENTS: usize = 16;
/// Largest number of Grid current points.
pub const GRID_MAX_POINTS: usize = 1_000_000;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A water current as a world file writes it.
///
/// Ranges: velocity components |v| ≤ 100 m/s; Shear gradients |G| ≤ 100 1/s; Vortex
/// |Γ| ≤ 10⁴ m²/s, 10⁻² ≤ ρ_c ≤ 10⁴ m, peak speed 0.64·Γ/(2πρ_c) ≤ 100 m/s; Gust
/// 0 ≤ frequency ≤ min(100, physics_hz/10) Hz; Grid points |x| ≤ 10³ m, at most 10⁶,
/// spaced ≥ 1 mm; every current's speed over the pool ≤ 100 m/s, and the sum of
/// their speeds too; at most [`MAX_CURRENTS`] currents.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum CurrentSpec {
    /// The same velocity everywhere.
    Uniform {
        /// (m/s). Required.
        velocity: (f64, f64),
        /// Vertical component (m/s, world z up); tanks only. Default 0.
        #[serde(default, skip_serializing_if = "is_zero")]
        vertical: f64,
    },
    /// Horizontal water whose velocity changes with the world height z: V = base + z ·
    /// per_metre (tanks only).
    DepthShear {
        /// Velocity at z = 0 (m/s). Required.
        base: (f64, f64),
        /// ∂V/∂z (1/s). Required.
        per_metre: (f64, f64),
    },
    /// V = base + gradient · p, gradient = ((∂Vx/∂x, ∂Vx/∂y), (∂Vy/∂x, ∂Vy/∂y)) in 1/s.
    Shear {
        /// Velocity at the origin (m/s). Required.
        base: (f64, f64),
        /// (1/s). Required.
        gradient: ((f64, f64), (f64, f64)),
    },
    /// Circulation Γ (m²/s, positive counter-clockwise) around `center`, core radius ρ_c (m).
    Vortex {
        /// (m). Required.
        center: (f64, f64),
        /// Γ (m²/s). Required.
        circulation: f64,
        /// ρ_c (m). Required.
        core_radius: f64,
    },
    /// base + amplitude · sin(2π frequency_hz t + phase).
    Gust {
        /// (m/s). Required.
        base: (f64, f64),
        /// (m/s). Required.
        amplitude: (f64, f64),
        /// (Hz). Required.
        frequency_hz: f64,
        /// (rad). Default 0.
        #[serde(default)]
        phase: f64,
    },
    /// A CSV file (relative to the world file) with header `x,y,vx,vy` on a regular grid
    /// (or, in tanks, `x,y,z,vx,vy,vz` on a regular 3D grid).
    Grid {
        /// The CSV file, relative to the world file. Required.
        file: String,
    },
    /// Turbulence: the same horizontal velocity everywhere, each axis an independent
    /// Ornstein–Uhlenbeck process dV = −V/τ dt + σ√(2/τ) dW, stationary from t = 0 (mean
    /// 0, variance σ², autocorrelation e^{−|Δt|/τ}); sampled exactly every τ/20 and
    /// interpolated linearly. Seeded by `seed`, default the world's seed.
    Turbulence {
        /// σ (m/s), 0 ≤ σ ≤ 10. Required.
        intensity: f64,
        /// τ (s), 0.1 ≤ τ ≤ 1000, with t_end/(τ/20) ≤ 10⁶ samples. Required.
        correlation_time_s: f64,
        /// Seed of the series; default the world's seed (mixed with the current's index).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        seed: Option<u64>,
    },
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A validated current.
#[derive(Clone, Debug)]
pub enum Current {
    /// Velocity (m/s).
    Uniform([f64; 2]),
    /// Velocity with a vertical component (m/s; tanks).
    Uniform3([f64; 3]),
    /// V = base + z dz (tanks).
    DepthShear {
        /// Velocity at z = 0 (m/s).
        base: [f64; 2],
        /// ∂V/∂z (1/s).
        dz: [f64; 2],
    },
    /// V = base + g p.
    Shear {
        /// Velocity at the origin (m/s).
        base: [f64; 2],
        /// Gradient ∂Vᵢ/∂pⱼ (1/s).
        g: [[f64; 2]; 2],
    },
    /// Lamb–Oseen vortex.
    Vortex {
        /// Centre (m).
        c: [f64; 2],
        /// Circulation Γ (m²/s).
        gamma: f64,
        /// Core radius ρ_c (m).
        rc: f64,
    },
    /// V = base + amp sin(w t + phase).
    Gust {
        /// (m/s).
        base: [f64; 2],
        /// (m/s).
        amp: [f64; 2],
        /// Angular frequency (rad/s).
        w: f64,
        /// (rad).
        phase: f64,
    },
    /// A gridded field.
    Grid(Grid),
    /// An Ornstein–Uhlenbeck series, realised for the run by [`realise_turbulence`].
    Turbulence(Turbulence),
}

/// An Ornstein–Uhlenbeck current's parameters and its series.
#[derive(Clone, Debug)]
pub struct Turbulence {
    /// σ (m/s).
    pub sigma: f64,
    /// τ (s).
    pub tau: f64,
    /// The spec's seed, if it gives one.
    pub seed: Option<u64>,
    /// Sample spacing (s).
    pub h: f64,
    /// V at k·h (m/s); empty until realised.
    pub series: Vec<[f64; 2]>,
}

impl Turbulence {
    /// Draw the series over [0, t_end] from `seed`: V₀ ~ N(0, σ²) per axis, then the
    /// exact update V_{k+1} = a V_k + σ √(1 − a²) ξ_k, a = e^{−h/τ}, ξ standard normal.
    pub fn realise(&mut self, seed: u64, t_end: f64) {
        use rand::{Rng, SeedableRng};
        let n = (t_end / self.h).ceil() as usize + 2;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed.unwrap_or(seed));
        let mut gauss = || {
            let u1: f64 = rng.random::<f64>().max(1e-300);
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let a = (-self.h / self.tau).exp();
        let b = self.sigma * (1.0 - a * a).sqrt();
        let mut v = [self.sigma * gauss(), self.sigma * gauss()];
        self.series = Vec::with_capacity(n);
        for _ in 0..n {
            self.series.push(v);
            v = [a * v[0] + b * gauss(), a * v[1] + b * gauss()];
        }
    }

    fn eval(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        let n = self.series.len();
        if n < 2 {
            return ([0.0; 2], [0.0; 2]);
        }
        let x = (t / self.h).max(0.0);
        let k = (x.floor() as usize).min(n - 2);
        let s = (x - k as f64).clamp(0.0, 1.0);
        let (p, q) = (self.series[k], self.series[k + 1]);
        (
            [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])],
            [(q[0] - p[0]) / self.h, (q[1] - p[1]) / self.h],
        )
    }
}

/// Realise every Turbulence current of a world over [0, t_end] from the world's
/// `seed` (mixed with the current's index; a current's own seed replaces it); an
/// error naming `field`[k] if its series would exceed [`TURBULENCE_MAX_SAMPLES`].
pub fn realise_turbulence(currents: &mut [Current], seed: u64, t_end: f64, world: &Path, field: &str) -> Result<()> {
    for (k, c) in currents.iter_mut().enumerate() {
        if let Current::Turbulence(tb) = c {
            let n = t_end / tb.h;
            if n > TURBULENCE_MAX_SAMPLES as f64 {
                return Err(Error::invalid(
                    world,
                    format!("{field}[{k}].Turbulence.correlation_time_s"),
                    format!(
                        "τ = {} s over t_end = {} s needs {} samples (one per τ/20); at most {TURBULENCE_MAX_SAMPLES}: use τ ≥ {} s",
                        num(tb.tau),
                        num(t_end),
                        num(n.ceil()),
                        num(TURBULENCE_SAMPLES_PER_TAU * t_end / TURBULENCE_MAX_SAMPLES as f64)
                    ),
                ));
            }
            let s = seed ^ (0x7475_7262_0000_0000 | k as u64);
            tb.realise(s, t_end);
        }
    }
    Ok(())
}

/// Regular grid of velocities, row-major in z, then y, then x; `zs` is empty for a
/// planar grid.
#[derive(Clone, Debug)]
pub struct Grid {
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    v: Vec<[f64; 3]>,
}

impl Current {
    /// Velocity (m/s) and its material acceleration for a point moving at `pdot`.
    #[inline]
    pub fn sample(&self, p: [f64; 2], t: f64, pdot: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let (v, dvdt, g) = self.eval(p, t);
        let a = [
            dvdt[0] + g[0][0] * pdot[0] + g[0][1] * pdot[1],
            dvdt[1] + g[1][0] * pdot[0] + g[1][1] * pdot[1],
        ];
        (v, a)
    }

    /// Velocity (m/s) and its material acceleration (m/s²) at a point of a tank's water
    /// moving at `pdot`; the planar kinds at every depth, without a vertical component.
    #[inline]
    pub fn sample3(&self, p: [f64; 3], t: f64, pdot: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let (v, dvdt, g) = match self {
            Current::Uniform3(v) => (*v, [0.0; 3], [[0.0; 3]; 3]),
            Current::DepthShear { base, dz } => (
                [base[0] + p[2] * dz[0], base[1] + p[2] * dz[1], 0.0],
                [0.0; 3],
                [[0.0, 0.0, dz[0]], [0.0, 0.0, dz[1]], [0.0; 3]],
            ),
            Current::Grid(grid) if !grid.zs.is_empty() => grid.eval3(p),
            _ => {
                let (v, dvdt, g) = self.eval([p[0], p[1]], t);
                (
                    [v[0], v[1], 0.0],
                    [dvdt[0], dvdt[1], 0.0],
                    [[g[0][0], g[0][1], 0.0], [g[1][0], g[1][1], 0.0], [0.0; 3]],
                )
            }
        };
        let mut a = dvdt;
        for (ai, gi) in a.iter_mut().zip(&g) {
            *ai += gi[0] * pdot[0] + gi[1] * pdot[1] + gi[2] * pdot[2];
        }
        (v, a)
    }

    /// Whether the current needs a tank's third dimension (a vertical component, a depth
    /// shear, a 3D grid).
    pub fn is_3d(&self) -> bool {
        match self {
            Current::Uniform3(_) | Current::DepthShear { .. } => true,
            Current::Grid(g) => !g.zs.is_empty(),
            _ => false,
        }
    }

    /// The largest speed this current can have in the box [lo, hi] of a tank (m/s).
    pub fn bound3(&self, lo: [f64; 3], hi: [f64; 3]) -> f64 {
        if !self.is_3d() {
            return self.bound([lo[0], lo[1]], [hi[0], hi[1]]);
        }
        let f = |d: usize, s: usize| lo[d] + (hi[d] - lo[d]) * s as f64 / 16.0;
        let mut m = 0.0_f64;
        for k in 0..=16 {
            for i in 0..=16 {
                for j in 0..=16 {
                    let (v, _) = self.sample3([f(0, i), f(1, j), f(2, k)], 0.0, [0.0; 3]);
                    m = m.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
                }
            }
        }
        m
    }

    /// (V, ∂V/∂t, ∇V) in the plane (3D kinds at z = 0, without their vertical part).
    fn eval(&self, p: [f64; 2], t: f64) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
        match self {
            Current::Uniform(v) => (*v, [0.0; 2], [[0.0; 2]; 2]),
            Current::Uniform3(v) => ([v[0], v[1]], [0.0; 2], [[0.0; 2]; 2]),
            Current::DepthShear { base, .. } => (*base, [0.0; 2], [[0.0; 2]; 2]),
            Current::Shear { base, g } => (
                [
                    base[0] + g[0][0] * p[0] + g[0][1] * p[1],
                    base[1] + g[1][0] * p[0] + g[1][1] * p[1],
                ],
                [0.0; 2],
                *g,
            ),
            Current::Vortex { c, gamma, rc } => {
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                let q = dx * dx + dy * dy;
                // V = k(q)(−dy, dx), k = Γ(1 − e^{−q/ρc²})/(2π q); k → Γ/(2πρc²) at the centre
                let a = 1.0 / (rc * rc);
                let two_pi = 2.0 * std::f64::consts::PI;
                let (k, dk) = if q < 1e-12 {
                    (gamma * a / two_pi, -gamma * a * a / (2.0 * two_pi))
                } else {
                    let e = (-q * a).exp();
                    let k = gamma * (1.0 - e) / (two_pi * q);
                    let dk = gamma * (a * e * q - (1.0 - e)) / (two_pi * q * q);
                    (k, dk)
                };
                // ∂k/∂x = dk·2dx
                let g = [
                    [-dy * dk * 2.0 * dx, -k - dy * dk * 2.0 * dy],
                    [k + dx * dk * 2.0 * dx, dx * dk * 2.0 * dy],
                ];
                ([-k * dy, k * dx], [0.0; 2], g)
            }
            Current::Gust { base, amp, w, phase } => {
                let (s, c) = (w * t + phase).sin_cos();
                (
                    [base[0] + amp[0] * s, base[1] + amp[1] * s],
                    [amp[0] * w * c, amp[1] * w * c],
                    [[0.0; 2]; 2],
                )
            }
            Current::Grid(g) => g.eval(p),
            Current::Turbulence(tb) => {
                let (v, a) = tb.eval(t);
                (v, a, [[0.0; 2]; 2])
            }
        }
    }

    /// Whether the current is the same everywhere at every instant (uniform or a gust),
    /// so that it drifts every vessel alike.
    pub fn is_uniform(&self) -> bool {
        matches!(self, Current::Uniform(_) | Current::Uniform3(_) | Current::Gust { .. })
    }

    /// The largest speed this current can have in the box [lo, hi] (m/s), for C5.
    pub fn bound(&self, lo: [f64; 2], hi: [f64; 2]) -> f64 {
        let mut m = 0.0_f64;
        for i in 0..=16 {
            for j in 0..=16 {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * i as f64 / 16.0,
                    lo[1] + (hi[1] - lo[1]) * j as f64 / 16.0,
                ];
                let v = match self {
                    Current::Gust { base, amp, .. } => [base[0].abs() + amp[0].abs(), base[1].abs() + amp[1].abs()],
                    // |V| beyond 4σ per axis has probability below 10⁻⁴ per sample
                    Current::Turbulence(tb) => [4.0 * tb.sigma, 4.0 * tb.sigma],
                    _ => self.eval(p, 0.0).0,
                };
                m = m.max(v[0].hypot(v[1]));
            }
        }
        m
    }

    /// Validate a spec; `world` names the file in messages, `field` the entry.
    pub fn from_spec(spec: &CurrentSpec, world: &Path, field: &str) -> Result<Current> {
        let e = Entry { world, field };
        Ok(match spec {
            CurrentSpec::Uniform { velocity, vertical } => {
                let v = [
                    e.velocity("Uniform.velocity.0", velocity.0)?,
                    e.velocity("Uniform.velocity.1", velocity.1)?,
                ];
                match e.velocity("Uniform.vertical", *vertical)? {
                    0.0 => Current::Uniform(v),
                    w => Current::Uniform3([v[0], v[1], w]),
                }
            }
            CurrentSpec::DepthShear { base, per_metre } => Current::DepthShear {
                base: [
                    e.velocity("DepthShear.base.0", base.0)?,
                    e.velocity("DepthShear.base.1", base.1)?,
                ],
                dz: [
                    e.within("DepthShear.per_metre.0", per_metre.0, &GRADIENT)?,
                    e.within("DepthShear.per_metre.1", per_metre.1, &GRADIENT)?,
                ],
            },
            CurrentSpec::Shear { base, gradient } => Current::Shear {
                base: [e.velocity("Shear.base.0", base.0)?, e.velocity("Shear.base.1", base.1)?],
                g: [
                    [
                        e.within("Shear.gradient.0.0", gradient.0 .0, &GRADIENT)?,
                        e.within("Shear.gradient.0.1", gradient.0 .1, &GRADIENT)?,
                    ],
                    [
                        e.within("Shear.gradient.1.0", gradient.1 .0, &GRADIENT)?,
                        e.within("Shear.gradient.1.1", gradient.1 .1, &GRADIENT)?,
                    ],
                ],
            },
            CurrentSpec::Vortex {
                center,
                circulation,
                core_radius,
            } => e.vortex(*center, *circulation, *core_radius)?,
            CurrentSpec::Gust {
                base,
                amplitude,
                frequency_hz,
                phase,
            } => e.gust(*base, *amplitude, *frequency_hz, *phase)?,
            CurrentSpec::Grid { file } => {
                let p = world.parent().unwrap_or(Path::new(".")).join(file);
                Current::Grid(Grid::load(&p)?)
            }
            CurrentSpec::Turbulence {
                intensity,
                correlation_time_s,
                seed,
            } => {
                let tau = e.within("Turbulence.correlation_time_s", *correlation_time_s, &CORRELATION_TIME)?;
                Current::Turbulence(Turbulence {
                    sigma: e.within("Turbulence.intensity", *intensity, &TURBULENCE_INTENSITY)?,
                    tau,
                    seed: *seed,
                    h: tau / TURBULENCE_SAMPLES_PER_TAU,
                    series: Vec::new(),
                })
            }
        })
    }
}

/// One current entry being validated: `world` names the file in messages and `field`
/// the entry (e.g. `plant.Pool.currents[0]`), to which each check adds its own field.
struct Entry<'a> {
    world: &'a Path,
    field: &'a str,
}

impl Entry<'_> {
    /// The full field path of `f` in this entry.
    fn name(&self, f: &str) -> String {
        format!("{}.{f}", self.field)
    }

    /// `x` checked against the bound `b`, named as field `f`.
    fn within(&self, f: &str, x: f64, b: &Bound) -> Result<f64> {
        b.check(self.world, &self.name(f), x)
    }

    /// A water velocity component (m/s), within [`VELOCITY`].
    fn velocity(&self, f: &str, x: f64) -> Result<f64> {
        self.within(f, x, &VELOCITY)
    }

    /// A Lamb–Oseen vortex; besides each field's range, its peak speed, which a small
    /// core with a large circulation would push beyond any water's.
    fn vortex(&self, center: (f64, f64), circulation: f64, core_radius: f64) -> Result<Current> {
        let rc = sign_then_range(
            self.world,
            &self.name("Vortex.core_radius"),
            core_radius,
            true,
            &CORE_RADIUS,
        )?;
        let gamma = self.within("Vortex.circulation", circulation, &CIRCULATION)?;
        // peak of Γ/(2πρ)(1 − e^{−ρ²/ρc²}) is 0.6382·Γ/(2πρc), at ρ = 1.1209 ρc
        let peak = 0.6382 * gamma.abs() / (2.0 * std::f64::consts::PI * rc);
        if let Some(m) = SPEED.complaint(peak) {
            return Err(Error::invalid(
                self.world,
                self.name("Vortex.circulation"),
                format!("the vortex's peak speed 0.64·Γ/(2πρ_c): {m}"),
            ));
        }
        Ok(Current::Vortex {
            c: [
                self.within("Vortex.center.0", center.0, &GRID_COORD.named("center"))?,
                self.within("Vortex.center.1", center.1, &GRID_COORD.named("center"))?,
            ],
            gamma,
            rc,
        })
    }

    /// A sinusoidal gust base + amplitude · sin(2π f t + phase); the frequency's sign
    /// is refused before its range.
    fn gust(&self, base: (f64, f64), amplitude: (f64, f64), frequency_hz: f64, phase: f64) -> Result<Current> {
        let f = sign_then_range(
            self.world,
            &self.name("Gust.frequency_hz"),
            frequency_hz,
            false,
            &FREQUENCY,
        )?;
        Ok(Current::Gust {
            base: [
                self.velocity("Gust.base.0", base.0)?,
                self.velocity("Gust.base.1", base.1)?,
            ],
            amp: [
                self.velocity("Gust.amplitude.0", amplitude.0)?,
                self.velocity("Gust.amplitude.1", amplitude.1)?,
            ],
            w: 2.0 * std::f64::consts::PI * f,
            phase: self.within("Gust.phase", phase, &PHASE)?,
        })
    }
}

/// The grid CSV columns, in the order of a row: x, y, z, vx, vy, vz.
const GRID_NAMES: [&str; 6] = ["x", "y", "z", "vx", "vy", "vz"];

/// The columns of x, y, z, vx, vy, vz in a grid CSV header (usize::MAX for z and vz in
/// a planar grid), its width and its text; None unless x, y, vx, vy (and for a 3D grid
/// z and vz) each appear once and nothing else does (an unnamed, `Unnamed: 0` or
/// `index` first column excepted).
fn grid_header(rec: &csv::StringRecord) -> Option<([usize; 6], usize, String)> {
    let names: Vec<&str> = rec.iter().collect();
    let skip = usize::from(matches!(names.first(), Some(&("" | "Unnamed: 0" | "index"))));
    let mut at = [usize::MAX; 6];
    for (c, n) in names.iter().enumerate().skip(skip) {
        let k = GRID_NAMES.iter().position(|w| w == n)?;
        if at[k] != usize::MAX {
            return None;
        }
        at[k] = c;
    }
    let planar = [0, 1, 3, 4].iter().all(|&k| at[k] != usize::MAX);
    let solid = at[2] != usize::MAX && at[5] != usize::MAX;
    let flat = at[2] == usize::MAX && at[5] == usize::MAX;
    (planar && (solid || flat)).then(|| (at, names.len(), names.join(",")))
}

/// The sum of `currents` at p of a tank's water and time t: velocity and material
/// acceleration for a point moving at `pdot` (m/s, m/s²).
#[inline]
pub fn sum_currents3(currents: &[Current], p: [f64; 3], t: f64, pdot: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let (mut v, mut a) = ([0.0; 3], [0.0; 3]);
    for c in currents {
        let (cv, ca) = c.sample3(p, t, pdot);
        for k in 0..3 {
            v[k] += cv[k];
            a[k] += ca[k];
        }
    }
    (v, a)
}

/// The sum of `currents` at p and time t: velocity and material acceleration for a
/// point moving at `pdot` (m/s, m/s²).
#[inline]
pub fn sum_currents(currents: &[Current], p: [f64; 2], t: f64, pdot: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let (mut v, mut a) = ([0.0; 2], [0.0; 2]);
    for c in currents {
        let (cv, ca) = c.sample(p, t, pdot);
        v[0] += cv[0];
        v[1] += cv[1];
        a[0] += ca[0];
        a[1] += ca[1];
    }
    (v, a)
}

impl Grid {
    /// The box the grid's points span (lo, hi; z 0 for a planar grid).
    pub fn extent(&self) -> ([f64; 3], [f64; 3]) {
        let span = |v: &[f64]| match (v.first(), v.last()) {
            (Some(a), Some(b)) => (a.min(*b), a.max(*b)),
            _ => (0.0, 0.0),
        };
        let (x, y, z) = (span(&self.xs), span(&self.ys), span(&self.zs));
        ([x.0, y.0, z.0], [x.1, y.1, z.1])
    }

    /// Read `x,y,vx,vy` rows on a regular grid; every error names the file and line.
    pub fn load(path: &Path) -> Result<Grid> {
        Grid::parse(&crate::config::read_text(path)?, path)
    }

    /// Parse grid CSV text (read with the `csv` crate): a header naming `x`, `y`, `vx`,
    /// `vy` in any order (an unnamed or `Unnamed: 0`/`index` first column, as pandas'
    /// `to_csv` writes, is skipped), then one row per grid point of a regular grid.
    /// A UTF-8 byte-order mark, blank lines and `#` comment lines are allowed. `path`
    /// names errors, with the line and column.
    pub fn parse(text: &str, path: &Path) -> Result<Grid> {
        let perr = |line: usize, col: usize, msg: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            col,
            msg,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // blank and comment lines are dropped before the reader sees them; `lines[k]` is
        // the file's line of record k (the reader's own count skips blank lines)
        let mut lines = Vec::new();
        let mut kept = String::with_capacity(text.len());
        for (k, l) in text.split_inclusive('\n').enumerate() {
            let t = l.trim();
            if !(t.is_empty() || t.starts_with('#')) {
                lines.push(k + 1);
                kept.push_str(l.trim_end_matches(['\n', '\r']));
                kept.push('\n');
            }
        }
        let text = kept;
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        // column of x, y, z, vx, vy, vz in the file, and the header's width
        let mut cols: Option<([usize; 6], usize, String)> = None;
        let mut rows: Vec<[f64; 6]> = Vec::new();
        let mut rec = csv::StringRecord::new();
        let mut record = 0usize;
        loop {
            let line = rd.position().line() as usize;
            match rd.read_record(&mut rec) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => {
                    let l = lines.get(record).copied().unwrap_or(line);
                    return Err(perr(l, 1, format!("not readable as CSV: {e}")));
                }
            }
            let line = lines.get(record).copied().unwrap_or(line);
            record += 1;
            if rec.iter().all(str::is_empty) {
                continue;
            }
            let Some((at, width, header)) = &cols else {
                cols = Some(grid_header(&rec).ok_or_else(|| {
                    perr(
                        line,
                        1,
                        format!(
                            "header must be `x,y,vx,vy` or, for a tank, `x,y,z,vx,vy,vz` (in any order, after an optional unnamed index column), found `{}`",
                            rec.iter().collect::<Vec<_>>().join(",")
                        ),
                    )
                })?);
                continue;
            };
            if rec.len() != *width {
                return Err(perr(
                    line,
                    1,
                    format!("expected {width} values ({header}), found {}", rec.len()),
                ));
            }
            let mut r = [0.0; 6];
            for (j, &c) in at.iter().enumerate() {
                if c == usize::MAX {
                    continue;
                }
                let cell = &rec[c];
                r[j] = cell.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                    perr(
                        line,
                        c + 1,
                        format!("column {} (`{cell}`) is not a finite number", c + 1),
                    )
                })?;
                let b = if j < 3 { GRID_COORD } else { VELOCITY };
                if let Some(m) = b.complaint(r[j]) {
                    return Err(perr(line, c + 1, format!("column {} ({}): {m}", c + 1, GRID_NAMES[j])));
                }
            }
            if rows.len() >= GRID_MAX_POINTS {
                return Err(perr(line, 1, format!("more than {GRID_MAX_POINTS} grid points")));
            }
            rows.push(r);
        }
        let Some((at, ..)) = cols else {
            return Err(perr(1, 1, "no header (x,y,vx,vy) and no data rows".into()));
        };
        Grid::from_rows(rows, at[2] != usize::MAX, path)
    }

    /// The grid from its rows (x, y, z, vx, vy, vz; z and vz 0 unless `solid`): a
    /// regular grid, each point once.
    fn from_rows(rows: Vec<[f64; 6]>, solid: bool, path: &Path) -> Result<Grid> {
        let perr = |line: usize, msg: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            col: 1,
            msg,
        };
        if rows.is_empty() {
            return Err(perr(1, "no data rows".into()));
        }
        let uniq = |j: usize| {
            let mut v: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, ys) = (uniq(0), uniq(1));
        let zs = if solid { uniq(2) } else { Vec::new() };
        let nz = zs.len().max(1);
        if xs.len() < 2 || ys.len() < 2 || (solid && zs.len() < 2) || xs.len() * ys.len() * nz != rows.len() {
            let z = if solid {
                format!(" × {} distinct z", zs.len())
            } else {
                String::new()
            };
            return Err(perr(
                1,
                format!(
                    "the rows do not form a regular grid: {} distinct x × {} distinct y{z} (at least 2 each) but {} rows",
                    xs.len(),
                    ys.len(),
                    rows.len()
                ),
            ));
        }
        for (a, name) in [(&xs, "x"), (&ys, "y"), (&zs, "z")] {
            if let Some(w) = a.windows(2).find(|w| w[1] - w[0] < GRID_MIN_SPACING) {
                return Err(perr(
                    1,
                    format!(
                        "grid {name} values {} and {} are closer than {} m; the velocity gradient between them would explode",
                        num(w[0]),
                        num(w[1]),
                        num(GRID_MIN_SPACING)
                    ),
                ));
            }
        }
        let mut v = vec![[f64::NAN; 3]; rows.len()];
        for r in &rows {
            let i = xs.partition_point(|&x| x < r[0]);
            let j = ys.partition_point(|&y| y < r[1]);
            let k = zs.partition_point(|&z| z < r[2]);
            v[(k * ys.len() + j) * xs.len() + i] = [r[3], r[4], r[5]];
        }
        if v.iter().any(|c| c[0].is_nan()) {
            return Err(perr(1, "a grid point appears twice, so another is missing".into()));
        }
        Ok(Grid { xs, ys, zs, v })
    }

    /// Trilinear interpolation of a 3D grid: (V, ∂V/∂t = 0, ∇V), clamped at the edges
    /// (no gradient across an edge).
    fn eval3(&self, p: [f64; 3]) -> ([f64; 3], [f64; 3], [[f64; 3]; 3]) {
        let axes = [&self.xs, &self.ys, &self.zs];
        let mut idx = [0usize; 3];
        let mut s = [0.0; 3];
        let mut h = [0.0; 3];
        let mut inside = [false; 3];
        for d in 0..3 {
            let a = axes[d];
            let i = (a.partition_point(|&q| q <= p[d]).max(1) - 1).min(a.len() - 2);
            idx[d] = i;
            s[d] = ((p[d] - a[i]) / (a[i + 1] - a[i])).clamp(0.0, 1.0);
            h[d] = a[i + 1] - a[i];
            inside[d] = p[d] >= a[0] && p[d] <= a[a.len() - 1];
        }
        let (nx, ny) = (self.xs.len(), self.ys.len());
        let mut v = [0.0; 3];
        let mut g = [[0.0; 3]; 3];
        for corner in 0..8usize {
            let b = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let w = |d: usize| if b[d] == 1 { s[d] } else { 1.0 - s[d] };
            // ∂w/∂p_d: ±1/h_d
            let dw = |d: usize| if b[d] == 1 { 1.0 / h[d] } else { -1.0 / h[d] };
            let val = self.v[((idx[2] + b[2]) * ny + idx[1] + b[1]) * nx + idx[0] + b[0]];
            let (wx, wy, wz) = (w(0), w(1), w(2));
            for c in 0..3 {
                v[c] += wx * wy * wz * val[c];
                if inside[0] {
                    g[c][0] += dw(0) * wy * wz * val[c];
                }
                if inside[1] {
                    g[c][1] += wx * dw(1) * wz * val[c];
                }
                if inside[2] {
                    g[c][2] += wx * wy * dw(2) * val[c];
                }
            }
        }
        (v, [0.0; 3], g)
    }

    fn eval(&self, p: [f64; 2]) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
        let cell = |a: &[f64], x: f64| {
            let i = (a.partition_point(|&q| q <= x).max(1) - 1).min(a.len() - 2);
            let s = ((x - a[i]) / (a[i + 1] - a[i])).clamp(0.0, 1.0);
            let inside = x >= a[0] && x <= a[a.len() - 1];
            (i, s, a[i + 1] - a[i], inside)
        };
        let (i, s, hx, inx) = cell(&self.xs, p[0]);
        let (j, t, hy, iny) = cell(&self.ys, p[1]);
        let nx = self.xs.len();
        let at = |a: usize, b: usize| self.v[b * nx + a];
        let (v00, v10, v01, v11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let mut v = [0.0; 2];
        let mut g = [[0.0; 2]; 2];
        // a 3D grid in the plane: its bottom layer (pools refuse 3D grids)
        for c in 0..2 {
            v[c] = (1.0 - s) * (1.0 - t) * v00[c] + s * (1.0 - t) * v10[c] + (1.0 - s) * t * v01[c] + s * t * v11[c];
            if inx {
                g[c][0] = ((1.0 - t) * (v10[c] - v00[c]) + t * (v11[c] - v01[c])) / hx;
            }
            if iny {
                g[c][1] = ((1.0 - s) * (v01[c] - v00[c]) + s * (v11[c] - v10[c])) / hy;
            }
        }
        (v, [0.0; 2], g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vortex_gradient_matches_its_velocity() {
        let c = Current::Vortex {
            c: [0.1, -0.2],
            gamma: 0.3,
            rc: 0.5,
        };
        let p = [0.7, 0.4];
        let (_, _, g) = c.eval(p, 0.0);
        let h = 1e-6;
        for k in 0..2 {
            let mut a = p;
            let mut b = p;
            a[k] -= h;
            b[k] += h;
            let (va, vb) = (c.eval(a, 0.0).0, c.eval(b, 0.0).0);
            for comp in 0..2 {
                assert!(((vb[comp] - va[comp]) / (2.0 * h) - g[comp][k]).abs() < 1e-6);
            }
        }
        // solid-body rotation at the centre: speed ≈ Γ ρ / (2π ρc²) for ρ ≪ ρc
        let v = c.eval([0.1 + 1e-3, -0.2], 0.0).0;
        assert!((v[1] - 0.3 * 1e-3 / (2.0 * std::f64::consts::PI * 0.25)).abs() < 1e-8);
    }

    #[test]
    fn grid_bilinear_and_errors_with_lines() {
        let g = Grid::parse("x,y,vx,vy\n0,0,0,0\n1,0,1,0\n0,1,0,2\n1,1,1,2\n", Path::new("g.csv")).unwrap();
        let (v, _, gr) = g.eval([0.25, 0.5]);
        assert!((v[0] - 0.25).abs() < 1e-12 && (v[1] - 1.0).abs() < 1e-12);
        assert!((gr[0][0] - 1.0).abs() < 1e-12 && (gr[1][1] - 2.0).abs() < 1e-12);
        let e = Grid::parse("x,y,vx,vy\n0,0,0,0\n1,0,abc,0\n", Path::new("g.csv"))
            .unwrap_err()
            .to_string();
        // line 3, column 3: where `abc` is
        assert!(e.contains("g.csv:3:3") && e.contains("abc"), "{e}");
        let e = Grid::parse("x,y,u\n", Path::new("g.csv")).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
    }

    /// What pandas writes: a BOM (with `encoding="utf-8-sig"`), an unnamed index
    /// column, columns in its own order; the same grid as the plain file.
    #[test]
    fn grid_csv_as_pandas_writes_it() {
        let plain = Grid::parse("x,y,vx,vy\n0,0,0,0\n1,0,1,0\n0,1,0,2\n1,1,1,2\n", Path::new("g.csv")).unwrap();
        let pandas = "\u{feff},vy,x,vx,y\n0,0,0,0,0\n1,0,1,1,0\n2,2,0,0,1\n3,2,1,1,1\n";
        let g = Grid::parse(pandas, Path::new("p.csv")).unwrap();
        assert_eq!((g.xs.clone(), g.ys.clone(), g.v.clone()), (plain.xs, plain.ys, plain.v));
        let e = Grid::parse("x,y,vx,vy,speed\n0,0,0,0,0\n", Path::new("g.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.csv:1:1") && e.contains("header"), "{e}");
        let e = Grid::parse(",x,y,vx,vy\n0,0,0,1e9,0\n", Path::new("g.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.csv:2:4") && e.contains("vx"), "{e}");
    }
}
