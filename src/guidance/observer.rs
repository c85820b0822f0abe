//! Extended state observer of the disturbance velocity (beyond the paper;
//! docs/model.md, "Disturbance observer").
//!
//! Covered: one discrete observer per robot and axis, fed measured positions and the
//! known input's displacement. Not covered: where the measurements come from (`sim`)
//! and how the estimate is used (guidance commands u − d̂).
//!
//! For ẋ = u + d with d slowly varying, from measured positions x̃ at period T:
//! eₖ = x̃ₖ − x̂ₖ, x̂ₖ₊₁ = x̂ₖ + ∫ₖ^{k+1} u dt + T(d̂ₖ + 2ω₀eₖ), d̂ₖ₊₁ = d̂ₖ + Tω₀²eₖ,
//! with ∫u dt the known input over the period (not the input held from the tick, which
//! would bias d̂ by T·u̇/2).
//! The continuous error dynamics ë + 2ω₀ė + ω₀²e = ḋ have a double pole at −ω₀, so a
//! constant d is estimated with error ∝ (1 + ω₀t)e^{−ω₀t} (2 % after ≈ 5.8/ω₀ s);
//! ω₀T ≤ 0.5 keeps the Euler discretisation close to that. Units: m, m/s, ω₀ in rad/s.

/// One observer per robot and axis.
#[derive(Clone, Debug)]
pub struct Eso {
    w0: f64,
    dt: f64,
    xhat: Vec<[f64; 3]>,
    dhat: Vec<[f64; 3]>,
    started: Vec<bool>,
    err: Vec<[f64; 3]>,
}

impl Eso {
    /// Observers for `n` robots with bandwidth ω₀ = `w0` (rad/s) and period T = `dt` (s).
    pub fn new(n: usize, w0: f64, dt: f64) -> Self {
        Eso {
            w0,
            dt,
            xhat: vec![[0.0; 3]; n],
            dhat: vec![[0.0; 3]; n],
            started: vec![false; n],
            err: vec![[0.0; 3]; n],
        }
    }

    /// Take the measurement x̃ of robot i (the first one initialises x̂ = x̃, d̂ = 0).
    pub fn measure(&mut self, i: usize, x: &[f64]) {
        if !self.started[i] {
            self.started[i] = true;
            self.xhat[i][..x.len()].copy_from_slice(x);
        }
        for (j, xj) in x.iter().enumerate() {
            self.err[i][j] = xj - self.xhat[i][j];
        }
    }

    /// The current estimate d̂ᵢ (m/s).
    pub fn estimate(&self, i: usize) -> [f64; 3] {
        self.dhat[i]
    }

    /// Advance robot i's observer over one period, in which the known input moved it by
    /// `moved` = ∫u dt (m).
    pub fn predict(&mut self, i: usize, moved: &[f64]) {
        let (t, w0) = (self.dt, self.w0);
        for (j, mj) in moved.iter().enumerate() {
            let e = self.err[i][j];
            self.xhat[i][j] += mj + t * (self.dhat[i][j] + 2.0 * w0 * e);
            self.dhat[i][j] += t * w0 * w0 * e;
        }
    }

    /// One observer tick for robot i: advance over the last period (`moved` = ∫u dt over
    /// it, None at the first tick), take the measurement x̃, return d̂.
    pub fn update(&mut self, i: usize, x: &[f64], moved: Option<&[f64]>) -> [f64; 3] {
        if let (true, Some(m)) = (self.started[i], moved) {
            self.predict(i, m);
        }
        self.measure(i, x);
        self.estimate(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_disturbance_is_found_at_the_designed_rate() {
        // ẋ = u + d integrated exactly between samples, u a known sinusoid.
        let (w0, dt, d) = (1.0, 0.1, 0.3);
        let mut eso = Eso::new(1, w0, dt);
        let mut x = 0.0;
        let mut moved = None;
        for k in 0..200 {
            let t = k as f64 * dt;
            let est = eso.update(0, &[x], moved.as_ref().map(std::slice::from_ref));
            let du = 0.5 * (t.cos() - (t + dt).cos()); // ∫ 0.5 sin over the period
            x += dt * d + du;
            moved = Some(du);
            let err = (est[0] - d).abs();
            if t > 8.0 / w0 {
                assert!(err < 0.02 * d, "t = {t}: error {err}");
            }
        }
    }
}
