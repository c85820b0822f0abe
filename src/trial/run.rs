//! One trial: the hull in open water on rapier2d, the manoeuvre's motor commands through
//! the vessel's motors (saturation and lag, as in the pool), one log row per physics
//! step, then the metrics.
//!
//! The log's rate is the physics rate (default 200 Hz): each row holds the state at t
//! and the wrench applied from t to t + 1/rate, so no command is lost between rows and
//! a fit sees the same thrust the body felt.

use super::maneuver::{Driver, ManeuverKind, Parameters, TrialSpec};
use super::metrics::{self, Metrics};
use crate::engine::PoolPhysics;
use crate::error::{Error, Result};
use crate::vessel::{wrap, Current, Motors, Vessel, VesselFile};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Version of trial.json's keys and trial.csv's columns.
pub const TRIAL_SCHEMA_VERSION: u32 = 1;

/// One row of trial.csv (docs/outputs.md, "trial.csv").
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Position x (m), as motion capture logs it (with its noise).
    pub x: f64,
    /// Position y (m), as logged.
    pub y: f64,
    /// Heading ψ (rad, unwrapped: continuous through ±π), as logged.
    pub heading: f64,
    /// True surge through the water (m/s).
    pub surge: f64,
    /// True sway through the water (m/s).
    pub sway: f64,
    /// True yaw rate (rad/s).
    pub yaw_rate: f64,
    /// Surge force applied from t to the next row (N).
    pub tau1: f64,
    /// Yaw moment applied from t to the next row (N·m).
    pub tau2: f64,
    /// Left motor thrust (N).
    pub thrust_left: f64,
    /// Right motor thrust (N).
    pub thrust_right: f64,
}

/// A finished trial.
#[derive(Clone, Debug)]
pub struct Trial {
    /// What was asked for.
    pub spec: TrialSpec,
    /// What it ran with.
    pub parameters: Parameters,
    /// The vessel.
    pub vessel: Vessel,
    /// The log, one row per physics step from t = 0 to the duration.
    pub log: Vec<Sample>,
    /// True pose (x, y, ψ unwrapped) of each row.
    pub truth: Vec<[f64; 3]>,
    /// The manoeuvre's metrics, from the true state.
    pub metrics: Metrics,
}

/// trial.json.
#[derive(Clone, Debug, Serialize)]
pub struct TrialFile<'a> {
    /// [`TRIAL_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The manoeuvre.
    pub maneuver: ManeuverKind,
    /// The vessel file the trial read.
    pub vessel_file: String,
    /// Its contents (so `platoon identify` can take the vessel from here).
    pub vessel: &'a VesselFile,
    /// Every parameter, defaults resolved.
    pub parameters: &'a Parameters,
    /// Rows of trial.csv.
    pub samples: usize,
    /// The metrics.
    pub metrics: &'a Metrics,
}

impl Trial {
    /// The contents of trial.json.
    pub fn file(&self) -> TrialFile<'_> {
        TrialFile {
            schema_version: TRIAL_SCHEMA_VERSION,
            maneuver: self.spec.maneuver,
            vessel_file: self.vessel.source.display().to_string(),
            vessel: &self.vessel.file,
            parameters: &self.parameters,
            samples: self.log.len(),
            metrics: &self.metrics,
        }
    }
}

/// What `platoon identify` takes from the trial.json beside a trial.csv.
#[derive(Clone, Debug, Deserialize)]
pub struct TrialHead {
    /// [`TRIAL_SCHEMA_VERSION`] of the platoon that wrote it.
    pub schema_version: u32,
    /// The vessel file the trial read.
    pub vessel_file: String,
    /// Its contents.
    pub vessel: VesselFile,
    /// The trial's parameters (only the current is read).
    pub parameters: HeadParameters,
}

/// The parameters of [`TrialHead`] that identification uses.
#[derive(Clone, Debug, Deserialize)]
pub struct HeadParameters {
    /// Uniform current (m/s).
    pub current: [f64; 2],
}

/// The trial.json beside `log` when `log` is a trial.csv and one is there; errors name
/// trial.json, its line and column.
pub fn trial_beside(log: &std::path::Path) -> Result<Option<TrialHead>> {
    if log.file_name().is_none_or(|n| n != "trial.csv") {
        return Ok(None);
    }
    let p = log.with_file_name("trial.json");
    if !p.is_file() {
        return Ok(None);
    }
    let text = crate::config::read_text(&p)?;
    let head: TrialHead = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: p.clone(),
        line: e.line(),
        col: e.column(),
        msg: format!("not a platoon trial.json: {e}"),
    })?;
    if head.schema_version != TRIAL_SCHEMA_VERSION {
        return Err(Error::invalid(
            &p,
            "schema_version",
            format!(
                "{}: this platoon reads trial.json version {TRIAL_SCHEMA_VERSION}; run the trial again",
                head.schema_version
            ),
        ));
    }
    // the identified vessel keeps these fields: a bad one is this file's, not --out's
    crate::vessel::model::validate_file_at(&head.vessel, &p, "vessel.")?;
    for (i, c) in head.parameters.current.iter().enumerate() {
        if !c.is_finite() || c.abs() > 10.0 {
            return Err(Error::invalid(
                &p,
                format!("parameters.current[{i}]"),
                format!("{}: a trial's current is within ±10 m/s", crate::error::num(*c)),
            ));
        }
    }
    Ok(Some(head))
}

/// Gaussian motion-capture noise (Box–Muller on a seeded ChaCha8).
struct Noise {
    rng: rand_chacha::ChaCha8Rng,
    sp: f64,
    sh: f64,
}

impl Noise {
    fn gaussian(&mut self) -> f64 {
        let u1: f64 = self.rng.random::<f64>().max(1e-300);
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// The measured pose; the draws happen only for a σ > 0, so a noiseless log is exact.
    fn measure(&mut self, pose: [f64; 3]) -> [f64; 3] {
        let mut m = pose;
        if self.sp > 0.0 {
            m[0] += self.sp * self.gaussian();
            m[1] += self.sp * self.gaussian();
        }
        if self.sh > 0.0 {
            m[2] += self.sh * self.gaussian();
        }
        m
    }
}

/// Give the hull body velocities (u, v, r) through the water at heading ψ.
fn set_body(phys: &mut PoolPhysics, body: [f64; 3], current: [f64; 2], psi: f64) {
    let (s, c) = psi.sin_cos();
    let vel = [
        c * body[0] - s * body[1] + current[0],
        s * body[0] + c * body[1] + current[1],
    ];
    phys.set_velocity(0, vel, body[2]);
}

/// Run `spec` on `vessel`: the log and the metrics. Errors name the vessel file and the
/// option, or the time at which the physics left its meaningful range.
pub fn run_trial(vessel: &Vessel, spec: &TrialSpec) -> Result<Trial> {
    let p = spec.resolve(vessel)?;
    let dt = 1.0 / p.physics_hz;
    let n = (p.duration_s * p.physics_hz).round() as usize;
    let currents = if p.current == [0.0; 2] {
        Vec::new()
    } else {
        vec![Current::Uniform(p.current)]
    };
    let mut phys = PoolPhysics::open_water(dt, currents, vec![(vessel.clone(), [0.0; 3])])?;
    let mut driver = Driver::new(spec.maneuver, &p);
    let (body0, thrust0) = driver.initial(vessel);
    set_body(&mut phys, body0, p.current, 0.0);
    let mut motors = Motors { thrust: thrust0 };
    let mut noise = Noise {
        rng: rand_chacha::ChaCha8Rng::seed_from_u64(p.seed ^ 0x6e6f_6973_6500_0001),
        sp: p.position_noise_m,
        sh: p.heading_noise_rad,
    };
    let th = vessel.file.thrusters;
    let mut log = Vec::with_capacity(n + 1);
    let mut truth = Vec::with_capacity(n + 1);
    let (mut psi, mut last) = (0.0, 0.0);
    let lead = phys.position_lead();
    for k in 0..=n {
        let t = k as f64 * dt;
        let mut s = phys.state(0);
        psi += wrap(s.psi - last);
        last = s.psi;
        let act = driver.command(vessel, t, psi, s.r);
        if let Some(b) = act.kick {
            set_body(&mut phys, b, p.current, s.psi);
            s = phys.state(0);
        }
        let cmd = act.cmd.map(|c| c.clamp(th.min_thrust, th.max_thrust));
        motors.step(vessel, cmd, dt);
        let (tau1, tau2) = motors.wrench(vessel);
        // Rapier's substeps leave the body a fraction of a step ahead of its velocities;
        // the logged pose is the one they integrate to by the trapezoid rule
        let h = lead * dt;
        // (the plant takes the body velocities s.u, s.v in that pose's frame)
        let pose = [s.pos[0] - h * s.vel[0], s.pos[1] - h * s.vel[1], psi - h * s.r];
        let m = noise.measure(pose);
        log.push(Sample {
            t,
            x: m[0],
            y: m[1],
            heading: m[2],
            surge: s.u,
            sway: s.v,
            yaw_rate: s.r,
            tau1,
            tau2,
            thrust_left: motors.thrust[0],
            thrust_right: motors.thrust[1],
        });
        truth.push(pose);
        plausible(&s, t)?;
        if k < n {
            phys.step(&[(tau1, tau2)]);
        }
    }
    let metrics = metrics::compute(spec.maneuver, &p, &driver, &log, &truth);
    Ok(Trial {
        spec: spec.clone(),
        parameters: p,
        vessel: vessel.clone(),
        log,
        truth,
        metrics,
    })
}

/// Stop a trial whose physics left the range where f32 means anything.
fn plausible(s: &crate::engine::VesselState, t: f64) -> Result<()> {
    let finite = s.pos.iter().chain(&s.vel).all(|x| x.is_finite()) && s.psi.is_finite() && s.r.is_finite();
    if !finite {
        return Err(Error::Simulation {
            t,
            msg: "the hull's state is not finite (the physics overflowed f32); the trial stops here".into(),
        });
    }
    let d = s.pos[0].hypot(s.pos[1]);
    if d > super::maneuver::trial_bounds::MAX_DISTANCE_M {
        return Err(Error::Simulation {
            t,
            msg: format!(
                "the hull is {d:.0} m from the start, beyond {} m where f32 positions keep mm resolution; shorten --duration or the current",
                super::maneuver::trial_bounds::MAX_DISTANCE_M
            ),
        });
    }
    Ok(())
}
