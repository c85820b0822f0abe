//! Documented ranges of the world file's numeric fields, checked at load (the error
//! names the field, the allowed range and the reason).
//!
//! They keep every product and square finite, keep Rapier's f32 meaningful in pool
//! worlds, and keep the work bounded; `worlds/example.ron` repeats them beside each
//! field. Not covered: the path's own ranges (in [`crate::path`]) and the vessel
//! file's (in [`crate::vessel::vessel_bounds`]).

use crate::error::Bound;

/// Largest number of robots (Explicit or Random): state, sorting and the
/// per-step work grow with N.
pub const MAX_ROBOTS: usize = 100_000;
/// Largest platoon span N·R (in ω): `check` integrates arc lengths over it.
pub const MAX_PLATOON_SPAN: f64 = 1e4;
/// Tries per robot of the random start before the box counts as too small.
pub const RANDOM_TRIES: usize = 1000;

/// A start coordinate (m): robots' positions and the random box.
pub const POSITION: Bound = Bound::sym(
    1e6,
    "x",
    "metres; beyond 10⁶ m squared distances and path errors lose the precision the controller needs",
);
/// A virtual coordinate ω: robots' ω(0), the random ω range, ω*(0), ω̂(0).
pub const OMEGA: Bound = Bound::sym(
    1e6,
    "ω",
    "the virtual coordinate; beyond 10⁶ its rounding error grows past what the integrator's tolerances resolve and the step size collapses",
);
/// A path-convergence gain kⱼ (1/s), one per axis.
pub const GAIN_K: Bound = Bound::closed(
    1e-6,
    1e3,
    "k",
    "1/s, the path-convergence gain; below 10⁻⁶ 1/s convergence takes longer than any run, above 10³ 1/s the system is too stiff to integrate",
);
/// The DGVF coordination gain c (1/s).
pub const GAIN_C: Bound = Bound::closed(
    1e-6,
    1e4,
    "c",
    "1/s, the coordination gain multiplies ω errors; larger values make the system too stiff to integrate",
);
/// The fixed-ordering baseline's consensus gain k_c (1/s).
pub const GAIN_KC: Bound = GAIN_C.named("kc");
/// The fixed-ordering baseline's ω offset between consecutive ids.
pub const SPACING: Bound = Bound::sym(
    1e3,
    "spacing",
    "ω offset between consecutive ids; offsets (i − j)·spacing must stay in the ω range",
);
/// The sensing radius R (in ω).
pub const SENSING_RADIUS: Bound = Bound::above(
    0.0,
    1e3,
    "R",
    "in ω; the platoon span N·R must stay at most 10⁴ for check's arc lengths",
);
/// The safety radius r (in ω).
pub const SAFETY_RADIUS: Bound = Bound::closed(
    1e-6,
    1e3,
    "r",
    "in ω; below 10⁻⁶ the band (r, R) around a robot is finer than the integrator resolves",
);
/// The estimator gain γ₁ (1/s).
pub const GAMMA1: Bound = Bound::closed(
    1e-6,
    1e3,
    "γ₁",
    "1/s, estimator gain; γ₁·λ(L+B) sets the fastest mode, larger values make the system too stiff to integrate",
);
/// The estimator gain γ₂ (1/s).
pub const GAMMA2: Bound = GAMMA1.named("γ₂");
/// The estimator's initial ς̂ᵢ(0), the estimate of dω*/dt (1/s).
pub const VARSIGMA: Bound = Bound::sym(1e3, "ς̂₀", "1/s, the initial estimate of dω*/dt (which is ±1)");
/// A disturbance component, constant, amplitude or offset (m/s).
pub const DISTURBANCE: Bound = Bound::sym(
    1e3,
    "d",
    "m/s; a drift of more than 10³ m/s leaves any path within a fraction of a second",
);
/// A sinusoidal disturbance's frequency (Hz).
pub const FREQUENCY: Bound = Bound::closed(0.0, 1e3, "f", "Hz; each period costs the integrator several steps");
/// A sinusoidal disturbance's phase (rad).
pub const PHASE: Bound = Bound::sym(1e6, "phase", "rad; sin loses precision beyond");
/// The simulated duration (s).
pub const T_END: Bound = Bound::closed(
    1e-3,
    1e5,
    "t_end",
    "s; the run's work grows with it (see also --max-steps)",
);
/// The integrator's relative tolerance.
pub const RTOL: Bound = Bound::closed(
    1e-10,
    0.1,
    "rtol",
    "below 10⁻¹⁰ rounding errors dominate the error estimate and the step size collapses; above 0.1 the solution is not resolved",
);
/// The integrator's absolute tolerance.
pub const ATOL: Bound = Bound::closed(
    1e-12,
    1.0,
    "atol",
    "below 10⁻¹² rounding errors dominate the error estimate and the step size underflows; above 1 small states are not resolved",
);
/// The trajectory's sampling rate (Hz).
pub const SAMPLE_RATE: Bound = Bound::closed(1e-3, 1e4, "sample_rate_hz", "Hz; the trajectory is kept in memory");
/// The integrator's largest step (s).
pub const MAX_STEP: Bound = Bound::closed(1e-6, 1e5, "max_step", "s; each step costs work (see also --max-steps)");
/// The final window of the platoon test (s).
pub const WINDOW: Bound = Bound::above(0.0, 1e5, "final_window_s", "s; at most time.t_end");
/// The span of claim 2's mean rate (s).
pub const RATE_WINDOW: Bound = Bound::closed(0.0, 1e5, "rate_window_s", "s; at most metrics.final_window_s");
/// A tolerance of the platoon test (tol_phi in m, tol_omega_dot in 1/s).
pub const TOLERANCE: Bound = Bound::closed(1e-9, 1e6, "tol", "a tolerance of the platoon test");
/// The smallest |ω̇| counted as moving (1/s).
pub const MIN_SPEED: Bound = Bound::closed(0.0, 1e6, "min_speed", "1/s, the smallest |ω̇| counted as moving");
/// The time of a breakdown event (s).
pub const BREAKDOWN_T: Bound = Bound::closed(0.0, 1e5, "t", "s, within the largest t_end");
/// The disturbance observer's bandwidth ω₀ (1/s).
pub const OBSERVER_BANDWIDTH: Bound = Bound::closed(1e-6, 1e4, "ω₀", "1/s, the observer's error poles");
/// The disturbance observer's update rate in single-integrator worlds (Hz).
pub const OBSERVER_RATE: Bound = Bound::closed(1e-3, 1e4, "rate_hz", "Hz; each tick restarts the integrator");
/// A side of the pool (m).
pub const POOL_SIZE: Bound = Bound::closed(
    0.1,
    2e3,
    "size",
    "m; the walls must lie within ±1000 m of the origin, where Rapier's f32 still resolves 0.1 mm",
);
/// A coordinate of the pool's centre (m).
pub const POOL_CENTER: Bound = Bound::sym(
    1e3,
    "center",
    "m; the walls must lie within ±1000 m of the origin (f32 resolution)",
);
/// Largest |coordinate| of a pool wall (m).
pub const POOL_EXTENT: f64 = 1e3;
/// The pool's physics rate (Hz).
pub const PHYSICS_HZ: Bound = Bound::closed(
    1.0,
    2000.0,
    "physics_hz",
    "Hz; above 2 kHz a hull moves less per step than Rapier's f32 resolves across the pool, and the work grows with the rate",
);
/// The pool's guidance rate (Hz).
pub const GUIDANCE_HZ: Bound = Bound::closed(0.01, 2000.0, "guidance_hz", "Hz, at most physics_hz");
/// The motion capture's position noise σ (m).
pub const POSITION_NOISE: Bound = Bound::closed(
    0.0,
    10.0,
    "position_noise_m",
    "m; larger noise makes −Kφ command speeds far beyond any vessel and collapses the guidance step size",
);
/// The motion capture's heading noise σ (rad).
pub const HEADING_NOISE: Bound = Bound::closed(
    0.0,
    std::f64::consts::PI,
    "heading_noise_rad",
    "rad; at most a half turn",
);
/// The motion capture's latency (s).
pub const LATENCY: Bound = Bound::closed(0.0, 10.0, "latency_s", "s; the fixes of the latency are kept in memory");
/// A pool vessel's initial heading ψ (rad).
pub const HEADING: Bound = Bound::sym(100.0, "ψ", "rad; Rapier's f32 rotation loses precision beyond");
/// The contact margin of the hull clearance checks (m).
pub const MARGIN: Bound = Bound::closed(0.0, 1.0, "margin", "m; a contact is a clearance at most this");
/// The distance within which hull clearances are reported (m).
pub const REPORT_DISTANCE: Bound = Bound::closed(
    0.0,
    100.0,
    "report_distance",
    "m; it sets the broad phase's reach and so the work per instant",
);
/// The near-miss band (m): between the margin and the report distance, which are
/// the world's own, so this range is filled in at load.
pub const NEAR_MISS_DISTANCE: Bound = Bound::closed(
    0.0,
    100.0,
    "near_miss_distance",
    "m; between the margin and the report distance",
);
/// The monitoring rate of single-integrator hulls (Hz).
pub const SAFETY_RATE: Bound = Bound::closed(
    1.0,
    1e4,
    "rate_hz",
    "Hz; single-integrator hulls are measured at this rate",
);

/// The target's rate ν (ω̇* = s ν).
pub const TARGET_RATE: Bound = Bound::closed(
    1e-3,
    100.0,
    "ν",
    "1/s; slower targets need a proportionally longer t_end, faster ones a finer step",
);
