//! The single-integrator plant ẋᵢ = uᵢ + dᵢ, ω̇ᵢ = uᵢ^ω closed with a guidance law,
//! plus the distributed estimator, as one stiff ODE system (docs/model.md, "Guidance
//! for single integrators").
//!
//! Covered: the right-hand side (the laws come from [`crate::guidance`]), its time
//! derivative and Jacobian, the structured linear solves the integrator asks for, and
//! the step admissibility at the safety radius. Not covered: the integrator itself
//! ([`crate::engine::integrator`]), sensing, recording and hull clearance (`sim`, `safety`).
//!
//! State per robot: (xᵢ ∈ ℝⁿ in m, ωᵢ[, ω̂ᵢ, ς̂ᵢ]). Broken-down robots have zero
//! derivative and are removed from every interaction.
//!
//! The implicit solves exploit the structure of J, so one solve costs O(N·b):
//! - the estimator block is independent of (x, ω): eliminating ς̂ leaves the SPD system
//!   (I + β(L+B)) Δω̂ = r_ω̂ + hd r_ς̂ with β = hdγ₁ + (hd)²γ₁γ₂, solved by Jacobi-
//!   preconditioned conjugate gradients (to a residual of 10⁻¹⁴ of the right-hand side);
//! - each xᵢ block is diagonal, (1 + hd kⱼ) Δxⱼ − hd aⱼ Δωᵢ = r_xⱼ with aⱼ = s f''ⱼ + kⱼ f'ⱼ,
//!   so Δx is eliminated into the ω rows;
//! - what remains couples ω only through the repulsion (a Laplacian weighted by
//!   −α'(σ) = 1/(σ−r)²) between ω-neighbours, a band matrix in sorted-ω order,
//!   factored as LDLᵀ. For the fixed-ordering baseline the consensus Laplacian's
//!   entries that fall outside a small band are left out of the iteration matrix
//!   (a W-method approximation the error control absorbs).

use crate::engine::integrator::{Blocked, StiffSystem};
use crate::guidance::dgvf::{self as guidance, dgvf_coordination, fixed_ordering_coordination, path_following};
use crate::guidance::estimator::estimator_rates;
use crate::guidance::graph::Graph;
use crate::world::{Controller, Estimator, World};

/// Offsets inside one robot's block of the state vector.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// Dimension n of positions (2 or 3).
    pub dim: usize,
    /// State entries per robot: n + 1, plus 2 with estimator states.
    pub stride: usize,
}

impl Layout {
    #[inline]
    /// Index of robot i's position xᵢ (n entries).
    pub fn x(&self, i: usize) -> usize {
        i * self.stride
    }
    #[inline]
    /// Index of robot i's ωᵢ.
    pub fn w(&self, i: usize) -> usize {
        i * self.stride + self.dim
    }
    #[inline]
    /// Index of robot i's ω̂ᵢ (with estimator states only).
    pub fn hat(&self, i: usize) -> usize {
        i * self.stride + self.dim + 1
    }
    #[inline]
    /// Index of robot i's ς̂ᵢ (with estimator states only).
    pub fn sig(&self, i: usize) -> usize {
        i * self.stride + self.dim + 2
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct JRow {
    /// kⱼ f'ⱼ = ∂ω̇/∂xⱼ
    kfp: [f64; 3],
    /// s f''ⱼ + kⱼ f'ⱼ = ∂ẋⱼ/∂ω
    a: [f64; 3],
    /// local ∂ω̇/∂ω (without the coupling terms)
    jww: f64,
    /// kⱼ in the robot's x rows of J (0 when frozen or commanded from outside).
    kx: [f64; 3],
}

/// Symmetric band matrix with LDLᵀ factorisation; `a[p(b+1)+d]` holds entry (p, p−d).
#[derive(Clone, Debug, Default)]
struct Band {
    m: usize,
    b: usize,
    a: Vec<f64>,
}

impl Band {
    fn reset(&mut self, m: usize, b: usize) {
        self.m = m;
        self.b = b;
        self.a.clear();
        self.a.resize(m * (b + 1), 0.0);
    }
    #[inline]
    fn at(&mut self, p: usize, q: usize) -> &mut f64 {
        let (p, q) = if p >= q { (p, q) } else { (q, p) };
        &mut self.a[p * (self.b + 1) + (p - q)]
    }
    #[inline]
    fn get(&self, p: usize, q: usize) -> f64 {
        self.a[p * (self.b + 1) + (p - q)]
    }
    fn factor(&mut self) -> bool {
        let (m, b) = (self.m, self.b);
        let w = b + 1;
        for p in 0..m {
            let lo = p.saturating_sub(b);
            for j in lo..p {
                let mut s = self.a[p * w + (p - j)];
                for k in lo..j {
                    s -= self.a[p * w + (p - k)] * self.a[k * w] * self.a[j * w + (j - k)];
                }
                self.a[p * w + (p - j)] = s / self.a[j * w];
            }
            let orig = self.a[p * w];
            let mut d = orig;
            for k in lo..p {
                let l = self.a[p * w + (p - k)];
                d -= l * l * self.a[k * w];
            }
            if !(d > 1e-12 * orig.abs()) {
                return false;
            }
            self.a[p * w] = d;
        }
        true
    }
    fn solve(&self, x: &mut [f64]) {
        let (m, b) = (self.m, self.b);
        for p in 0..m {
            let mut s = x[p];
            for k in p.saturating_sub(b)..p {
                s -= self.get(p, k) * x[k];
            }
            x[p] = s;
        }
        for p in 0..m {
            x[p] /= self.get(p, p);
        }
        for p in (0..m).rev() {
            let mut s = x[p];
            for q in p + 1..(p + b + 1).min(m) {
                s -= self.get(q, p) * x[q];
            }
            x[p] = s;
        }
    }
}

/// Largest band kept for the fixed-ordering consensus coupling.
const BASELINE_BAND: usize = 4;

/// The closed-loop single-integrator system of a world.
pub struct Kinematic<'w> {
    world: &'w World,
    /// Where each robot's states are in the state vector.
    pub layout: Layout,
    n: usize,
    s: f64,
    k: [f64; 3],
    est: Option<(f64, f64, &'w Graph, &'w [bool])>,
    /// Robots not broken down.
    pub alive: Vec<bool>,
    /// Alive robots by ascending ω (fixed between events for DGVF: its ω never cross).
    pub order: Vec<usize>,
    eta: Vec<f64>,
    dist: Vec<[f64; 3]>,
    ddist: Vec<[f64; 3]>,
    jrows: Vec<JRow>,
    pairs: Vec<(usize, usize, f64)>,
    band: Band,
    bw: Vec<f64>,
    hd: f64,
    cg: [Vec<f64>; 5],
    /// Positions are parameters (measured), not states: the onboard virtual-coordinate
    /// dynamics of a guidance tick.
    frozen: bool,
    /// kⱼ in the x rows of J (0 when frozen).
    kx: [f64; 3],
    /// Disturbance compensation d̂ᵢ subtracted from uᵢ (observer), held between updates.
    pub compensation: Vec<[f64; 3]>,
    /// Velocities given from outside in place of the guidance law, per robot.
    command: Vec<Option<[f64; 3]>>,
}

impl<'w> Kinematic<'w> {
    /// The state layout of a world's system, and whether robots carry estimator states.
    pub fn layout_of(world: &World) -> (Layout, bool) {
        let est = matches!(
            (&world.controller, &world.estimator),
            (Controller::Dgvf { .. }, Estimator::Distributed { .. })
        );
        let dim = world.dim;
        (
            Layout {
                dim,
                stride: dim + 1 + if est { 2 } else { 0 },
            },
            est,
        )
    }

    /// The closed-loop system of a single-integrator world.
    pub fn new(world: &'w World) -> Self {
        let n = world.len();
        let dim = world.dim;
        let est = match (&world.controller, &world.estimator) {
            (
                Controller::Dgvf { .. },
                Estimator::Distributed {
                    gamma1,
                    gamma2,
                    graph,
                    leaders,
                    ..
                },
            ) => Some((*gamma1, *gamma2, graph, leaders.as_slice())),
            _ => None,
        };
        let stride = dim + 1 + if est.is_some() { 2 } else { 0 };
        let mut sys = Kinematic {
            world,
            layout: Layout { dim, stride },
            n,
            s: world.direction,
            k: world.gains(),
            est,
            alive: vec![true; n],
            order: (0..n).collect(),
            eta: vec![0.0; n],
            dist: vec![[0.0; 3]; n],
            ddist: vec![[0.0; 3]; n],
            jrows: vec![JRow::default(); n],
            pairs: Vec::with_capacity(4 * n),
            band: Band::default(),
            bw: vec![0.0; n],
            hd: 0.0,
            cg: std::array::from_fn(|_| vec![0.0; n]),
            frozen: false,
            kx: world.gains(),
            compensation: vec![[0.0; 3]; n],
            command: vec![None; n],
        };
        // Full sort once (the start may be in any order); `resort` keeps it O(N) after.
        let y = sys.initial_state();
        let l = sys.layout;
        sys.order
            .sort_unstable_by(|&a, &b| y[l.w(a)].total_cmp(&y[l.w(b)]).then(a.cmp(&b)));
        sys
    }

    /// The onboard guidance of a plant with its own dynamics: (ω, ω̂, ς̂) evolve,
    /// positions are held at the last measurement ([`Kinematic::set_position`]).
    pub fn guidance(world: &'w World) -> Self {
        let mut s = Kinematic::new(world);
        s.frozen = true;
        s.kx = [0.0; 3];
        s
    }

    /// Robot i moves at `v` (plus its disturbance) instead of the guidance law's
    /// velocity, until changed (`None`: the law again). Its ω keeps its own dynamics.
    pub fn set_command(&mut self, i: usize, v: Option<[f64; 3]>) {
        self.command[i] = v;
    }

    /// Hold robot i's measured position in `y`.
    pub fn set_position(&self, y: &mut [f64], i: usize, p: &[f64]) {
        let l = self.layout;
        y[l.x(i)..l.x(i) + l.dim].copy_from_slice(&p[..l.dim]);
    }

    /// Whether robots carry estimator states (ω̂, ς̂).
    pub fn has_estimator_states(&self) -> bool {
        self.est.is_some()
    }

    /// The state at t = 0: the world's positions and ω, and the estimator's ω̂₀, ς̂₀.
    pub fn initial_state(&self) -> Vec<f64> {
        let l = self.layout;
        let mut y = vec![0.0; self.n * l.stride];
        for i in 0..self.n {
            y[l.x(i)..l.x(i) + l.dim].copy_from_slice(&self.world.positions[i][..l.dim]);
            y[l.w(i)] = self.world.omegas[i];
            if let Estimator::Distributed {
                omega_hat0,
                varsigma_hat0,
                ..
            } = &self.world.estimator
            {
                if self.est.is_some() {
                    y[l.hat(i)] = *omega_hat0;
                    y[l.sig(i)] = *varsigma_hat0;
                }
            }
        }
        y
    }

    /// ω* at time t.
    #[inline]
    pub fn omega_star(&self, t: f64) -> f64 {
        self.world.omega_star0 + self.s * t
    }

    /// ω̂ᵢ as the guidance sees it.
    #[inline]
    pub fn omega_hat(&self, t: f64, y: &[f64], i: usize) -> f64 {
        if self.est.is_some() {
            y[self.layout.hat(i)]
        } else {
            self.omega_star(t)
        }
    }

    /// Sort the alive robots by ω (insertion sort from the previous order: O(N) when
    /// the order is unchanged, as it is for DGVF).
    pub fn resort(&mut self, y: &[f64]) {
        let l = self.layout;
        let alive = &self.alive;
        self.order.retain(|&i| alive[i]);
        let key = |i: usize| (y[l.w(i)], i);
        for p in 1..self.order.len() {
            let cur = self.order[p];
            let kc = key(cur);
            let mut q = p;
            while q > 0 {
                let kp = key(self.order[q - 1]);
                if kp.0 > kc.0 || (kp.0 == kc.0 && kp.1 > kc.1) {
                    self.order[q] = self.order[q - 1];
                    q -= 1;
                } else {
                    break;
                }
            }
            self.order[q] = cur;
        }
    }

    /// Robots stop and leave every interaction.
    pub fn break_down(&mut self, robots: &[usize], y: &[f64]) {
        for &i in robots {
            self.alive[i] = false;
        }
        self.resort(y);
    }

    fn fill_disturbances(&mut self, t: f64, with_rate: bool) {
        for v in self.dist.iter_mut() {
            *v = [0.0; 3];
        }
        if with_rate {
            for v in self.ddist.iter_mut() {
                *v = [0.0; 3];
            }
        }
        for d in &self.world.disturbances {
            let (v, dv) = d.at(t);
            for i in 0..self.n {
                if d.robots[i] {
                    for j in 0..3 {
                        self.dist[i][j] += v[j];
                        if with_rate {
                            self.ddist[i][j] += dv[j];
                        }
                    }
                }
            }
        }
    }
}

impl StiffSystem for Kinematic<'_> {
    fn len(&self) -> usize {
        self.n * self.layout.stride
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Blocked> {
        let l = self.layout;
        let w = self.world;
        dy.fill(0.0);
        if !w.disturbances.is_empty() && !self.frozen {
            self.fill_disturbances(t, false);
        }
        if dgvf_gain(&w.controller).is_some() {
            for &i in &self.order {
                self.eta[i] = 0.0;
            }
            guidance::repulsion(
                |i| y[l.w(i)],
                &self.order,
                w.safety_radius,
                w.sensing_radius,
                &mut self.eta,
            )?;
        }
        let ws = self.omega_star(t);
        for i in 0..self.n {
            if !self.alive[i] {
                continue;
            }
            let wi = y[l.w(i)];
            if !wi.is_finite() {
                return Err(Blocked {
                    pair: (i, i),
                    gap: f64::NAN,
                });
            }
            let p = w.path.eval(wi);
            let pf = path_following(&p, &y[l.x(i)..l.x(i) + l.dim], &self.k, self.s, l.dim);
            if !self.frozen {
                match self.command[i] {
                    None => {
                        for j in 0..l.dim {
                            dy[l.x(i) + j] = pf.u[j] - self.compensation[i][j] + self.dist[i][j];
                        }
                    }
                    Some(v) => {
                        for j in 0..l.dim {
                            dy[l.x(i) + j] = v[j] + self.dist[i][j];
                        }
                    }
                }
            }
            let coord = match &w.controller {
                Controller::Dgvf { c, .. } => dgvf_coordination(*c, wi, self.omega_hat(t, y, i), self.eta[i]),
                Controller::FixedOrdering { kc, spacing, graph, .. } => {
                    fixed_ordering_coordination(*kc, *spacing, i, graph.neighbours(i), &self.alive, |j| y[l.w(j)])
                }
            };
            dy[l.w(i)] = pf.omega_rate + coord;
            if let Some((g1, g2, graph, leaders)) = self.est {
                let (dhat, dsig) = estimator_rates(
                    g1,
                    g2,
                    i,
                    leaders[i],
                    ws,
                    y[l.sig(i)],
                    graph.neighbours(i),
                    &self.alive,
                    |j| y[l.hat(j)],
                );
                dy[l.hat(i)] = dhat;
                dy[l.sig(i)] = dsig;
            }
        }
        Ok(())
    }

    fn dfdt(&mut self, t: f64, _y: &[f64], out: &mut [f64]) {
        let l = self.layout;
        out.fill(0.0);
        let any = !self.world.disturbances.is_empty() && !self.frozen;
        if any {
            self.fill_disturbances(t, true);
        }
        let exact_rate = match (dgvf_gain(&self.world.controller), self.est) {
            (Some(c), None) => c * self.s,
            _ => 0.0,
        };
        for i in 0..self.n {
            if !self.alive[i] {
                continue;
            }
            if any {
                for j in 0..l.dim {
                    out[l.x(i) + j] = self.ddist[i][j];
                }
            }
            out[l.w(i)] = exact_rate;
            if let Some((g1, g2, _, leaders)) = self.est {
                if leaders[i] {
                    out[l.hat(i)] = g1 * self.s;
                    out[l.sig(i)] = g1 * g2 * self.s;
                }
            }
        }
    }

    fn jacobian(&mut self, _t: f64, y: &[f64]) {
        let l = self.layout;
        let w = self.world;
        let c = dgvf_gain(&w.controller).unwrap_or(0.0);
        for &i in &self.order {
            let p = w.path.eval(y[l.w(i)]);
            let free = self.command[i].is_none();
            let mut row = JRow {
                jww: -c,
                kx: if free { self.kx } else { [0.0; 3] },
                ..Default::default()
            };
            for j in 0..l.dim {
                let phi = y[l.x(i) + j] - p.f[j];
                if !self.frozen {
                    row.kfp[j] = self.k[j] * p.df[j];
                    if free {
                        row.a[j] = self.s * p.ddf[j] + self.k[j] * p.df[j];
                    }
                }
                row.jww += self.k[j] * (phi * p.ddf[j] - p.df[j] * p.df[j]);
            }
            self.jrows[i] = row;
        }
        self.pairs.clear();
        match &w.controller {
            Controller::Dgvf { .. } => {
                let (r, big_r) = (w.safety_radius, w.sensing_radius);
                for p in 0..self.order.len() {
                    let wp = y[l.w(self.order[p])];
                    for q in p + 1..self.order.len() {
                        let sigma = y[l.w(self.order[q])] - wp;
                        if sigma >= big_r {
                            break;
                        }
                        self.pairs.push((p, q, -guidance::alpha_slope(sigma, r, big_r)));
                    }
                }
            }
            Controller::FixedOrdering { kc, graph, .. } => {
                // positions of robots in the current order
                for v in self.bw.iter_mut() {
                    *v = f64::NAN;
                }
                for (p, &i) in self.order.iter().enumerate() {
                    self.bw[i] = p as f64;
                }
                for &i in &self.order {
                    for &j in graph.neighbours(i) {
                        if j > i && self.alive[j] {
                            let (p, q) = (self.bw[i] as usize, self.bw[j] as usize);
                            self.pairs.push((p.min(q), p.max(q), *kc));
                        }
                    }
                }
            }
        }
    }

    fn factor(&mut self, hd: f64) -> bool {
        self.hd = hd;
        let m = self.order.len();
        let cap = match dgvf_gain(&self.world.controller) {
            Some(_) => usize::MAX,
            None => BASELINE_BAND,
        };
        let b = self
            .pairs
            .iter()
            .map(|&(p, q, _)| q - p)
            .filter(|&d| d <= cap)
            .max()
            .unwrap_or(0);
        self.band.reset(m, b);
        let dim = self.layout.dim;
        for (p, &i) in self.order.iter().enumerate() {
            let r = &self.jrows[i];
            let mut d = 1.0 - hd * r.jww;
            for j in 0..dim {
                d -= hd * hd * r.kfp[j] * r.a[j] / (1.0 + hd * r.kx[j]);
            }
            *self.band.at(p, p) = d;
        }
        for &(p, q, wgt) in &self.pairs {
            *self.band.at(p, p) += hd * wgt;
            *self.band.at(q, q) += hd * wgt;
            if q - p <= b {
                *self.band.at(q, p) -= hd * wgt;
            }
        }
        self.band.factor()
    }

    fn solve(&mut self, b: &[f64], x: &mut [f64]) {
        let l = self.layout;
        let hd = self.hd;
        x.copy_from_slice(b);
        let c = dgvf_gain(&self.world.controller).unwrap_or(0.0);
        if let Some((g1, g2, graph, leaders)) = self.est {
            let beta = hd * g1 + hd * hd * g1 * g2;
            let [rhs, z, res, dir, aux] = &mut self.cg;
            for &i in &self.order {
                rhs[i] = b[l.hat(i)] + hd * b[l.sig(i)];
            }
            cg_solve(&self.order, &self.alive, graph, leaders, beta, rhs, z, res, dir, aux);
            // ς̂ from its row; aux = (L+B) z
            apply_lb(&self.order, &self.alive, graph, leaders, z, aux);
            for &i in &self.order {
                x[l.hat(i)] = z[i];
                x[l.sig(i)] = b[l.sig(i)] - hd * g1 * g2 * aux[i];
            }
        }
        for (p, &i) in self.order.iter().enumerate() {
            let r = &self.jrows[i];
            let mut rho = b[l.w(i)];
            for j in 0..l.dim {
                rho += hd * r.kfp[j] * b[l.x(i) + j] / (1.0 + hd * r.kx[j]);
            }
            if self.est.is_some() {
                rho += hd * c * x[l.hat(i)];
            }
            self.bw[p] = rho;
        }
        let m = self.order.len();
        self.band.solve(&mut self.bw[..m]);
        for (p, &i) in self.order.iter().enumerate() {
            let dw = self.bw[p];
            let r = &self.jrows[i];
            x[l.w(i)] = dw;
            for j in 0..l.dim {
                x[l.x(i) + j] = (b[l.x(i) + j] + hd * r.a[j] * dw) / (1.0 + hd * r.kx[j]);
            }
        }
    }

    fn admissible(&mut self, y0: &[f64], y1: &[f64]) -> Result<(), Blocked> {
        if dgvf_gain(&self.world.controller).is_none() {
            return Ok(());
        }
        let l = self.layout;
        let r = self.world.safety_radius;
        for p in self.order.windows(2) {
            let g0 = y0[l.w(p[1])] - y0[l.w(p[0])];
            let g1 = y1[l.w(p[1])] - y1[l.w(p[0])];
            // Approach r at most geometrically: a step may close at most 3/4 of the margin.
            if !(g1 - r >= 0.25 * (g0 - r)) || g1 - r <= 1e-9 * r {
                return Err(Blocked {
                    pair: (p[0], p[1]),
                    gap: g1,
                });
            }
        }
        Ok(())
    }
}

/// The DGVF coordination gain c; None for the fixed-ordering baseline (no c, no
/// repulsion, no ordering to keep).
#[inline]
fn dgvf_gain(controller: &Controller) -> Option<f64> {
    match controller {
        Controller::Dgvf { c, .. } => Some(*c),
        Controller::FixedOrdering { .. } => None,
    }
}

/// aux = (L + B) z over alive robots.
fn apply_lb(order: &[usize], alive: &[bool], g: &Graph, leaders: &[bool], z: &[f64], out: &mut [f64]) {
    for &i in order {
        let mut s = if leaders[i] { z[i] } else { 0.0 };
        for &j in g.neighbours(i) {
            if alive[j] {
                s += z[i] - z[j];
            }
        }
        out[i] = s;
    }
}

/// Solve (I + β(L+B)) z = rhs on the alive robots by Jacobi-preconditioned CG.
#[allow(clippy::too_many_arguments)]
fn cg_solve(
    order: &[usize],
    alive: &[bool],
    g: &Graph,
    leaders: &[bool],
    beta: f64,
    rhs: &[f64],
    z: &mut [f64],
    res: &mut [f64],
    dir: &mut [f64],
    aux: &mut [f64],
) {
    let diag = |i: usize| {
        let deg = g.neighbours(i).iter().filter(|&&j| alive[j]).count() as f64;
        1.0 + beta * (deg + if leaders[i] { 1.0 } else { 0.0 })
    };
    let mut rz = 0.0;
    let mut bnorm = 0.0;
    for &i in order {
        let d = diag(i);
        z[i] = rhs[i] / d;
    }
    apply_lb(order, alive, g, leaders, z, aux);
    for &i in order {
        res[i] = rhs[i] - z[i] - beta * aux[i];
        dir[i] = res[i] / diag(i);
        rz += res[i] * dir[i];
        bnorm += rhs[i] * rhs[i];
    }
    let tol = 1e-28 * bnorm.max(1e-300);
    for _ in 0..(4 * order.len() + 50) {
        let rr: f64 = order.iter().map(|&i| res[i] * res[i]).sum();
        if rr <= tol {
            break;
        }
        apply_lb(order, alive, g, leaders, dir, aux);
        let mut pap = 0.0;
        for &i in order {
            aux[i] = dir[i] + beta * aux[i];
            pap += dir[i] * aux[i];
        }
        if !(pap > 0.0) {
            break;
        }
        let a = rz / pap;
        let mut rz_new = 0.0;
        for &i in order {
            z[i] += a * dir[i];
            res[i] -= a * aux[i];
            rz_new += res[i] * res[i] / diag(i);
        }
        let beta_cg = rz_new / rz;
        rz = rz_new;
        for &i in order {
            dir[i] = res[i] / diag(i) + beta_cg * dir[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_ldlt_solves_tridiagonal() {
        let mut b = Band::default();
        b.reset(4, 1);
        for p in 0..4 {
            *b.at(p, p) = 4.0;
        }
        for p in 1..4 {
            *b.at(p, p - 1) = -1.0;
        }
        let dense = |x: &[f64]| -> Vec<f64> {
            (0..4)
                .map(|p| 4.0 * x[p] - if p > 0 { x[p - 1] } else { 0.0 } - if p < 3 { x[p + 1] } else { 0.0 })
                .collect()
        };
        assert!(b.factor());
        let mut x = vec![1.0, 2.0, 3.0, 4.0];
        b.solve(&mut x);
        let back = dense(&x);
        for (u, v) in back.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((u - v).abs() < 1e-12);
        }
    }
}
