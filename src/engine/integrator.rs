//! Adaptive linearly-implicit integration (Rosenbrock 2(3), the Shampine–Reichelt
//! "ode23s" triple) with step control that never steps across the safety radius
//! (docs/model.md, "Guidance for single integrators").
//!
//! Covered: the step, its error estimate and step-size control, the step budget and the
//! collapse detector, cubic Hermite interpolation of accepted steps. Not covered: the
//! system (a [`StiffSystem`], e.g. [`crate::engine::kinematic`]) and its linear algebra.
//! Accuracy: each accepted step's error estimate is at most atol + rtol·max(|yₙ|, |yₙ₊₁|)
//! in every component; the method is second order, and between steps the state is
//! read from the cubic Hermite interpolant of (y, f) at both ends.
//!
//! With W = I − h d J, d = 1/(2+√2), e₃₂ = 6+√2, T = ∂f/∂t:
//! k₁ = W⁻¹(f(tₙ,yₙ) + h d T), k₂ = W⁻¹(f(tₙ+h/2, yₙ+h k₁/2) − k₁) + k₁,
//! yₙ₊₁ = yₙ + h k₂ (order 2, L-stable), k₃ = W⁻¹(f(tₙ₊₁,yₙ₊₁) − e₃₂(k₂ − f₁) − 2(k₁ − f₀) + h d T),
//! error ≈ h/6 (k₁ − 2k₂ + k₃). f(tₙ₊₁, yₙ₊₁) is reused as the next f₀.
//! The repulsion α makes the platoon stiff once gaps settle near r; an L-stable step
//! is limited by accuracy, not stability. The linear solves are the system's own
//! (structured, O(N) per solve), see [`crate::engine::kinematic`].

pub use crate::guidance::Blocked;

/// What a stiff system offers the integrator.
pub trait StiffSystem {
    /// Length of the state vector.
    fn len(&self) -> usize;
    /// Whether the state vector is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// dy = f(t, y); Err if the state lies outside the model's domain.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Blocked>;
    /// out = ∂f/∂t at (t, y).
    fn dfdt(&mut self, t: f64, y: &[f64], out: &mut [f64]);
    /// Evaluate and keep the Jacobian ∂f/∂y at (t, y).
    fn jacobian(&mut self, t: f64, y: &[f64]);
    /// Factor W = I − hd·J; false if W is not safely invertible.
    fn factor(&mut self, hd: f64) -> bool;
    /// x = W⁻¹ b.
    fn solve(&mut self, b: &[f64], x: &mut [f64]);
    /// Whether the step y0 → y1 may be accepted (approach to the safety radius).
    fn admissible(&mut self, y0: &[f64], y1: &[f64]) -> Result<(), Blocked>;
}

/// Why integration stopped before the requested time.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// The trajectory reaches the safety radius: no step however small avoids it.
    SafetyRadius {
        /// Time reached (s).
        t: f64,
        /// The pair that reaches r, and its gap.
        blocked: Blocked,
    },
    /// Step size underflow or non-finite state for another reason.
    Failure {
        /// Time reached (s).
        t: f64,
        /// What went wrong, with its likely causes.
        msg: String,
    },
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected attempts (error too large or a stage outside the domain).
    pub rejected: u64,
    /// Evaluations of f.
    pub rhs_evals: u64,
    /// Jacobian evaluations (one per step).
    pub jacobians: u64,
    /// Linear solves with W.
    pub solves: u64,
}

/// The ode23s integrator with its buffers (allocated once per system size).
pub struct Ode23s {
    /// Relative error tolerance per step.
    pub rtol: f64,
    /// Absolute error tolerance per step (units of the state).
    pub atol: f64,
    /// Largest step (s).
    pub h_max: f64,
    /// Step budget: attempted steps (accepted and rejected) over the integrator's life;
    /// past it `advance` stops with [`Stop::Failure`]. Default [`DEFAULT_MAX_STEPS`].
    pub max_steps: u64,
    /// Accepted steps in a row shorter than [`STALL_STEP`].
    stalled: u64,
    h: f64,
    /// Work done so far.
    pub stats: Stats,
    f0: Vec<f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    tv: Vec<f64>,
    tmp: Vec<f64>,
    ynew: Vec<f64>,
    fresh: bool,
}

/// Default step budget of [`Ode23s`] (a run's own budget comes from its world's limits).
pub const DEFAULT_MAX_STEPS: u64 = 100_000_000;
/// A step shorter than this (s) resolves nothing a run records.
pub const STALL_STEP: f64 = 1e-7;
/// So many accepted steps in a row below [`STALL_STEP`] mean the step size collapsed.
pub const STALL_COUNT: u64 = 100_000;

/// What usually makes the step size collapse, for the error message.
const COLLAPSE_CAUSES: &str = "likely causes: a state far from the path's scale (robots' omega, target.omega0, estimator omega_hat0 or varsigma_hat0), gains near their limits, or time.rtol/time.atol too tight";

const D: f64 = 0.292_893_218_813_452_5; // 1/(2+√2)
const E32: f64 = 7.414_213_562_373_095; // 6+√2

impl Ode23s {
    /// An integrator for systems of `n` states, with tolerances `rtol`, `atol` and steps of at
    /// most `h_max` s.
    pub fn new(n: usize, rtol: f64, atol: f64, h_max: f64) -> Self {
        let z = || vec![0.0; n];
        Ode23s {
            rtol,
            atol,
            h_max,
            max_steps: DEFAULT_MAX_STEPS,
            stalled: 0,
            h: 0.0,
            stats: Stats::default(),
            f0: z(),
            f1: z(),
            f2: z(),
            k1: z(),
            k2: z(),
            k3: z(),
            tv: z(),
            tmp: z(),
            ynew: z(),
            fresh: true,
        }
    }

    /// Forget f(t, y) (call after changing the system at an event).
    pub fn restart(&mut self) {
        self.fresh = true;
    }

    /// Advance (t, y) to `t_stop`. `on_step(t0, y0, f0, t1, y1, f1)` sees every accepted step.
    pub fn advance<S: StiffSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_stop: f64,
        on_step: impl FnMut(f64, &[f64], &[f64], f64, &[f64], &[f64]) -> Result<(), Stop>,
    ) -> Result<(), Stop> {
        self.advance_until(sys, t, y, t_stop, f64::INFINITY, on_step)
    }

    /// [`Ode23s::advance`] that also returns after the first accepted step reaching
    /// `pause`. Steps are not shortened to `pause` (only to `t_stop`), so calling it
    /// again with the same `t_stop` continues exactly as one uninterrupted `advance`.
    pub fn advance_until<S: StiffSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_stop: f64,
        pause: f64,
        mut on_step: impl FnMut(f64, &[f64], &[f64], f64, &[f64], &[f64]) -> Result<(), Stop>,
    ) -> Result<(), Stop> {
        self.start(sys, *t, y)?;
        while *t < t_stop {
            let remaining = t_stop - *t;
            if remaining <= 1e-12 * t.abs().max(1.0) {
                // closer than any step can resolve (two events a rounding error apart)
                *t = t_stop;
                break;
            }
            let proposed = self.h.min(self.h_max);
            let mut h = proposed;
            if h >= remaining || remaining - h < 1e-9 * remaining.max(1.0) {
                h = remaining;
            }
            sys.jacobian(*t, y);
            sys.dfdt(*t, y, &mut self.tv);
            self.stats.jacobians += 1;
            let (err, h, rejected) = self.accepted_step(sys, *t, y, h)?;
            self.check_stall(*t, h, remaining)?;
            let t1 = if h == remaining { t_stop } else { *t + h };
            on_step(*t, y, &self.f0, t1, &self.ynew, &self.f2)?;
            y.copy_from_slice(&self.ynew);
            std::mem::swap(&mut self.f0, &mut self.f2);
            *t = t1;
            self.stats.steps += 1;
            let grow = if err > 0.0 {
                (0.9 * err.powf(-1.0 / 3.0)).min(5.0)
            } else {
                5.0
            };
            self.h = if rejected { h.min(h * grow) } else { h * grow };
            if h == remaining && !rejected {
                // A step cut short by t_stop says nothing about the next one.
                self.h = self.h.max(proposed);
            }
            if *t >= pause {
                break;
            }
        }
        Ok(())
    }

    /// f₀ = f(t, y) after a restart, and the first step size: 1 % of the time over
    /// which y changes by its own size, clamped to [10⁻⁶, 0.1] s (10⁻³ s when f₀ = 0).
    fn start<S: StiffSystem>(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), Stop> {
        let n = sys.len();
        if self.fresh {
            sys.rhs(t, y, &mut self.f0)
                .map_err(|b| Stop::SafetyRadius { t, blocked: b })?;
            self.stats.rhs_evals += 1;
            self.fresh = false;
        }
        if self.h <= 0.0 {
            let (mut ny, mut nf) = (0.0_f64, 0.0_f64);
            for i in 0..n {
                let sc = self.atol + self.rtol * y[i].abs();
                ny = ny.max(y[i].abs() / sc);
                nf = nf.max(self.f0[i].abs() / sc);
            }
            self.h = if nf > 0.0 {
                (0.01 * ny.max(1.0) / nf).clamp(1e-6, 0.1)
            } else {
                1e-3
            };
        }
        Ok(())
    }

    /// Step-size control: try steps from (t, y), starting at `h` and shrinking it, until
    /// one is accepted (its stages in `ynew`, `f2`). Returns (error norm, the step size
    /// taken, whether any attempt was rejected). Stops on the step budget, or when h
    /// falls below 10⁻¹² max(|t|, 1) s: at the safety radius if the last rejection was
    /// a block, else as a step-size underflow.
    fn accepted_step<S: StiffSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        mut h: f64,
    ) -> Result<(f64, f64, bool), Stop> {
        let h_min = 1e-12 * t.abs().max(1.0);
        let mut rejected = false;
        let mut last_block: Option<Blocked> = None;
        loop {
            if self.stats.steps + self.stats.rejected >= self.max_steps {
                return Err(Stop::Failure {
                    t,
                    msg: format!(
                        "the integrator used its budget of {} steps (step size now {} s); {COLLAPSE_CAUSES}; or raise --max-steps",
                        crate::error::num(self.max_steps as f64),
                        crate::error::num(h)
                    ),
                });
            }
            if h < h_min {
                return Err(match last_block {
                    Some(b) => Stop::SafetyRadius { t, blocked: b },
                    None => Stop::Failure {
                        t,
                        msg: format!("step size underflow (h = {h:.3e} s); {COLLAPSE_CAUSES}"),
                    },
                });
            }
            let hd = h * D;
            if !sys.factor(hd) {
                h *= 0.5;
                rejected = true;
                continue;
            }
            match self.try_step(sys, t, y, h, hd) {
                Ok(err) if err <= 1.0 => return Ok((err, h, rejected)),
                Ok(err) => {
                    self.stats.rejected += 1;
                    rejected = true;
                    h *= if err.is_finite() {
                        (0.9 * err.powf(-1.0 / 3.0)).max(0.2)
                    } else {
                        0.2
                    };
                }
                Err(b) => {
                    self.stats.rejected += 1;
                    rejected = true;
                    last_block = Some(b);
                    h *= 0.25;
                }
            }
        }
    }

    /// Count accepted steps shorter than [`STALL_STEP`] (and not cut short by the stop
    /// time); [`STALL_COUNT`] in a row stop the run: a collapse crawls for hours, so it
    /// is stopped while it is still cheap.
    fn check_stall(&mut self, t: f64, h: f64, remaining: f64) -> Result<(), Stop> {
        if h < STALL_STEP && h < remaining {
            self.stalled += 1;
            if self.stalled >= STALL_COUNT {
                return Err(Stop::Failure {
                    t,
                    msg: format!(
                        "the step size collapsed to {} s for {} steps in a row; {COLLAPSE_CAUSES}",
                        crate::error::num(h),
                        crate::error::num(STALL_COUNT as f64)
                    ),
                });
            }
        } else {
            self.stalled = 0;
        }
        Ok(())
    }

    /// One attempt; Ok(scaled error norm) or Err when a stage leaves the domain.
    fn try_step<S: StiffSystem>(&mut self, sys: &mut S, t: f64, y: &[f64], h: f64, hd: f64) -> Result<f64, Blocked> {
        let n = y.len();
        for i in 0..n {
            self.tmp[i] = self.f0[i] + hd * self.tv[i];
        }
        sys.solve(&self.tmp, &mut self.k1);
        for i in 0..n {
            self.ynew[i] = y[i] + 0.5 * h * self.k1[i];
        }
        self.stats.rhs_evals += 1;
        sys.rhs(t + 0.5 * h, &self.ynew, &mut self.f1)?;
        for i in 0..n {
            self.tmp[i] = self.f1[i] - self.k1[i];
        }
        sys.solve(&self.tmp, &mut self.k2);
        for i in 0..n {
            self.k2[i] += self.k1[i];
            self.ynew[i] = y[i] + h * self.k2[i];
        }
        sys.admissible(y, &self.ynew)?;
        self.stats.rhs_evals += 1;
        sys.rhs(t + h, &self.ynew, &mut self.f2)?;
        for i in 0..n {
            self.tmp[i] =
                self.f2[i] - E32 * (self.k2[i] - self.f1[i]) - 2.0 * (self.k1[i] - self.f0[i]) + hd * self.tv[i];
        }
        sys.solve(&self.tmp, &mut self.k3);
        self.stats.solves += 3;
        let mut err = 0.0_f64;
        for i in 0..n {
            let e = h / 6.0 * (self.k1[i] - 2.0 * self.k2[i] + self.k3[i]);
            let sc = self.atol + self.rtol * y[i].abs().max(self.ynew[i].abs());
            let r = e.abs() / sc;
            if !(r <= err) {
                err = if r.is_nan() { f64::INFINITY } else { r.max(err) };
            }
        }
        Ok(err)
    }
}

/// Cubic Hermite interpolation between (t0, y0, f0) and (t1, y1, f1) at t.
#[inline]
pub fn hermite(t0: f64, y0: f64, f0: f64, t1: f64, y1: f64, f1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    if h <= 0.0 {
        return y1;
    }
    let s = (t - t0) / h;
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * y0 + (s3 - 2.0 * s2 + s) * h * f0 + (-2.0 * s3 + 3.0 * s2) * y1 + (s3 - s2) * h * f1
}

/// Time derivative of the same cubic Hermite interpolant at t.
#[inline]
pub fn hermite_dot(t0: f64, y0: f64, f0: f64, t1: f64, y1: f64, f1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    if h <= 0.0 {
        return f1;
    }
    let s = (t - t0) / h;
    (6.0 * s * s - 6.0 * s) * (y0 - y1) / h + (3.0 * s * s - 4.0 * s + 1.0) * f0 + (3.0 * s * s - 2.0 * s) * f1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = −λ (y − cos t) − sin t, exact y = cos t + (y0 − 1) e^{−λt}: stiff for λ = 1e4.
    struct Prothero {
        lambda: f64,
        j: f64,
        w: f64,
    }
    impl StiffSystem for Prothero {
        fn len(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Blocked> {
            dy[0] = -self.lambda * (y[0] - t.cos()) - t.sin();
            Ok(())
        }
        fn dfdt(&mut self, t: f64, _y: &[f64], out: &mut [f64]) {
            out[0] = -self.lambda * t.sin() - t.cos();
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64]) {
            self.j = -self.lambda;
        }
        fn factor(&mut self, hd: f64) -> bool {
            self.w = 1.0 - hd * self.j;
            true
        }
        fn solve(&mut self, b: &[f64], x: &mut [f64]) {
            x[0] = b[0] / self.w;
        }
        fn admissible(&mut self, _a: &[f64], _b: &[f64]) -> Result<(), Blocked> {
            Ok(())
        }
    }

    #[test]
    fn stiff_scalar_matches_closed_form_with_few_steps() {
        let mut sys = Prothero {
            lambda: 1e4,
            j: 0.0,
            w: 1.0,
        };
        let mut ode = Ode23s::new(1, 1e-6, 1e-8, 1.0);
        let mut y = vec![2.0];
        let mut t = 0.0;
        ode.advance(&mut sys, &mut t, &mut y, 10.0, |_, _, _, _, _, _| Ok(()))
            .unwrap();
        let exact = 10f64.cos() + (2.0 - 1.0) * (-1e4 * 10.0f64).exp();
        assert!((y[0] - exact).abs() < 1e-5, "{} vs {exact}", y[0]);
        // An explicit Runge–Kutta method needs over 10⁴·10/3 ≈ 33,000 steps for stability alone.
        assert!(ode.stats.steps < 10_000, "{:?}", ode.stats);
    }

    #[test]
    fn step_budget_stops_with_a_named_cause() {
        let mut sys = Prothero {
            lambda: 1e4,
            j: 0.0,
            w: 1.0,
        };
        let mut ode = Ode23s::new(1, 1e-6, 1e-8, 1.0);
        ode.max_steps = 50;
        let (mut y, mut t) = (vec![2.0], 0.0);
        let e = ode.advance(&mut sys, &mut t, &mut y, 1e3, |_, _, _, _, _, _| Ok(()));
        match e {
            Err(Stop::Failure { msg, .. }) => assert!(
                msg.contains("budget of 50 steps") && msg.contains("--max-steps"),
                "{msg}"
            ),
            other => panic!("expected a budget failure, got {other:?}"),
        }
        assert_eq!(ode.stats.steps + ode.stats.rejected, 50);
    }

    /// y' = cos(10⁹ t): accuracy forces h ≈ 1e-9 s, far below anything recorded.
    struct Fast;
    impl StiffSystem for Fast {
        fn len(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), Blocked> {
            dy[0] = (1e9 * t).cos();
            Ok(())
        }
        fn dfdt(&mut self, t: f64, _y: &[f64], out: &mut [f64]) {
            out[0] = -1e9 * (1e9 * t).sin();
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64]) {}
        fn factor(&mut self, _hd: f64) -> bool {
            true
        }
        fn solve(&mut self, b: &[f64], x: &mut [f64]) {
            x[0] = b[0];
        }
        fn admissible(&mut self, _a: &[f64], _b: &[f64]) -> Result<(), Blocked> {
            Ok(())
        }
    }

    #[test]
    fn collapsed_step_size_stops_early() {
        let mut ode = Ode23s::new(1, 1e-8, 1e-12, 1.0);
        let (mut y, mut t) = (vec![0.0], 0.0);
        let started = std::time::Instant::now();
        let e = ode.advance(&mut Fast, &mut t, &mut y, 10.0, |_, _, _, _, _, _| Ok(()));
        match e {
            Err(Stop::Failure { msg, .. }) => assert!(msg.contains("collapsed"), "{msg}"),
            other => panic!("expected a collapse failure, got {other:?}"),
        }
        assert!(t < 1e-3, "stopped at t = {t}");
        assert!(started.elapsed().as_secs_f64() < 5.0);
    }

    #[test]
    fn hermite_is_exact_for_cubics() {
        let p = |t: f64| 2.0 * t * t * t - t + 1.0;
        let dp = |t: f64| 6.0 * t * t - 1.0;
        let v = hermite(1.0, p(1.0), dp(1.0), 3.0, p(3.0), dp(3.0), 2.3);
        assert!((v - p(2.3)).abs() < 1e-12);
    }
}
