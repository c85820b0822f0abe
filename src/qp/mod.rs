//! Small dense convex quadratic programs: the projection of a point onto a polyhedron
//! in a weighted norm, solved exactly by the dual active-set method of Goldfarb and
//! Idnani (1983).
//!
//! ```text
//!   minimise   Σₖ wₖ (xₖ − x₀ₖ)²      (wₖ > 0)
//!   subject to aᵢᵀ x ≤ bᵢ,  i = 1…m
//! ```
//!
//! The barrier safety filter ([`crate::safety`]) solves one such program per robot and
//! guidance tick (2–4 unknowns, a few constraints) or one for the whole fleet, and the
//! tank vehicles' thrust allocation may solve one per physics step: the solver keeps
//! its work space between calls and allocates nothing once it has grown.
//!
//! Method: the weights are scaled away (y = √w ⊙ x, so the objective is ½‖y − y₀‖²);
//! starting from the unconstrained minimum y₀, the most violated constraint is added to
//! the active set, moving along the part of its normal that keeps the active ones
//! tight, and dropping an active constraint whose multiplier would turn negative
//! (Goldfarb–Idnani's partial step). The active normals are kept as an orthonormal
//! basis (modified Gram–Schmidt with one re-orthogonalisation) and an upper triangular
//! factor, rebuilt when a constraint leaves. Each iterate is dual feasible, so the first
//! primal feasible one is optimal; a constraint whose normal lies in the span of the
//! active set with no multiplier to give proves the program infeasible.
//!
//! Accuracy: a constraint counts as met within `1e-10 · (1 + |bᵢ| + ‖aᵢ‖ ‖x‖)`.
//! tests/barrier.rs checks the solutions against an enumeration of every active set on
//! random programs, and the KKT conditions on large ones.
//!
//! Covered: strictly convex programs with diagonal weights and inequality constraints
//! (an equality is two inequalities). Not covered: general Hessians, sparse programs.

/// Why a program has no solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpFailure {
    /// No point satisfies every constraint.
    Infeasible,
    /// The iteration limit (10 (m + n) + 10) was reached: a degenerate program that
    /// rounding made cycle.
    IterationLimit,
    /// A weight, a bound or a normal was not finite, or a weight not positive.
    BadInput,
}

/// A program's constraints aᵢᵀx ≤ bᵢ, stored row by row (reused between calls).
#[derive(Clone, Debug, Default)]
pub struct Constraints {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Constraints {
    /// No constraints on `n` unknowns (keeps the storage).
    pub fn reset(&mut self, n: usize) {
        self.n = n;
        self.a.clear();
        self.b.clear();
    }

    /// Add aᵀx ≤ b (`a` has the program's length).
    pub fn push(&mut self, a: &[f64], b: f64) {
        debug_assert_eq!(a.len(), self.n);
        self.a.extend_from_slice(a);
        self.b.push(b);
    }

    /// Add aᵀx ≤ b for an `a` that is zero but at the given (index, value) entries.
    pub fn push_sparse(&mut self, entries: &[(usize, f64)], b: f64) {
        let start = self.a.len();
        self.a.resize(start + self.n, 0.0);
        for &(k, v) in entries {
            self.a[start + k] += v;
        }
        self.b.push(b);
    }

    /// Remove the last constraint.
    pub fn pop(&mut self) {
        if self.b.pop().is_some() {
            self.a.truncate(self.b.len() * self.n);
        }
    }

    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.b.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.b.is_empty()
    }

    /// Number of unknowns.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Row i: (aᵢ, bᵢ).
    pub fn row(&self, i: usize) -> (&[f64], f64) {
        (&self.a[i * self.n..(i + 1) * self.n], self.b[i])
    }
}

/// The Goldfarb–Idnani solver and its work space.
#[derive(Clone, Debug, Default)]
pub struct QpSolver {
    /// Scaled normals cᵢ = −aᵢ/√w (constraints cᵢᵀy ≥ eᵢ), row by row.
    c: Vec<f64>,
    e: Vec<f64>,
    sqrt_w: Vec<f64>,
    y: Vec<f64>,
    /// Active constraints, their multipliers, and the factors N = Q R of their normals
    /// (Q: n × q orthonormal columns stored as rows, R: q × q upper triangular).
    active: Vec<usize>,
    mult: Vec<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    dual: Vec<f64>,
    qtn: Vec<f64>,
    is_active: Vec<bool>,
    /// Iterations of the last solve.
    pub iterations: usize,
}

impl QpSolver {
    /// Solve the program with weights `w` and centre `x0`; the solution goes into `x`.
    pub fn solve(&mut self, w: &[f64], x0: &[f64], cons: &Constraints, x: &mut [f64]) -> Result<(), QpFailure> {
        let n = x0.len();
        let m = cons.len();
        debug_assert!(w.len() == n && x.len() == n && cons.dim() == n);
        if !w.iter().all(|v| v.is_finite() && *v > 0.0) || !x0.iter().all(|v| v.is_finite()) {
            return Err(QpFailure::BadInput);
        }
        self.sqrt_w.clear();
        self.sqrt_w.extend(w.iter().map(|v| v.sqrt()));
        self.c.clear();
        self.e.clear();
        for i in 0..m {
            let (a, b) = cons.row(i);
            if !b.is_finite() || !a.iter().all(|v| v.is_finite()) {
                return Err(QpFailure::BadInput);
            }
            self.c.extend(a.iter().zip(&self.sqrt_w).map(|(ak, s)| -ak / s));
            self.e.push(-b);
        }
        self.y.clear();
        self.y.extend(x0.iter().zip(&self.sqrt_w).map(|(v, s)| v * s));
        self.active.clear();
        self.mult.clear();
        self.is_active.clear();
        self.is_active.resize(m, false);
        self.q.clear();
        self.r.clear();
        self.z.resize(n, 0.0);
        self.iterations = 0;
        let limit = 10 * (m + n) + 10;
        loop {
            // the most violated constraint, relative to its scale
            let mut worst = None;
            let mut worst_v = 0.0;
            for i in 0..m {
                if self.is_active[i] {
                    continue;
                }
                let (s, scale) = self.slack(i);
                if s < -1e-10 * scale && s / scale < worst_v {
                    worst_v = s / scale;
                    worst = Some(i);
                }
            }
            let Some(p) = worst else { break };
            let mut up = 0.0;
            loop {
                self.iterations += 1;
                if self.iterations > limit {
                    return Err(QpFailure::IterationLimit);
                }
                self.directions(p, n);
                let zz: f64 = self.z.iter().map(|v| v * v).sum();
                let cp = &self.c[p * n..(p + 1) * n];
                let cnorm2: f64 = cp.iter().map(|v| v * v).sum();
                // the largest dual step that keeps every active multiplier ≥ 0
                let mut t1 = f64::INFINITY;
                let mut drop = None;
                for (k, (&d, &u)) in self.dual.iter().zip(&self.mult).enumerate() {
                    if d > 1e-14 && u / d < t1 {
                        t1 = u / d;
                        drop = Some(k);
                    }
                }
                let (s, _) = self.slack(p);
                let full = zz > 1e-20 * cnorm2.max(1e-300);
                if !full && drop.is_none() {
                    return Err(QpFailure::Infeasible);
                }
                let t2 = if full { -s / zz } else { f64::INFINITY };
                let t = t1.min(t2);
                if full {
                    for (yk, zk) in self.y.iter_mut().zip(&self.z) {
                        *yk += t * zk;
                    }
                }
                for (u, d) in self.mult.iter_mut().zip(&self.dual) {
                    *u -= t * d;
                }
                up += t;
                if t2 <= t1 {
                    self.add(p, up, n);
                    break;
                }
                if let Some(k) = drop {
                    self.remove(k, n);
                }
            }
        }
        for ((xk, yk), s) in x.iter_mut().zip(&self.y).zip(&self.sqrt_w) {
            *xk = yk / s;
        }
        Ok(())
    }

    /// Number of constraints active at the last solution.
    pub fn active_count(&self) -> usize {
        self.active.len()
    }

    /// cᵢᵀy − eᵢ (≥ 0 when met) and its scale.
    fn slack(&self, i: usize) -> (f64, f64) {
        let n = self.y.len();
        let ci = &self.c[i * n..(i + 1) * n];
        let dot: f64 = ci.iter().zip(&self.y).map(|(a, b)| a * b).sum();
        let cn: f64 = ci.iter().map(|v| v * v).sum::<f64>().sqrt();
        let yn: f64 = self.y.iter().map(|v| v * v).sum::<f64>().sqrt();
        (dot - self.e[i], 1.0 + self.e[i].abs() + cn * yn)
    }

    /// z = (I − Q Qᵀ) c_p, the primal direction; dual = R⁻¹ Qᵀ c_p.
    fn directions(&mut self, p: usize, n: usize) {
        let qn = self.active.len();
        let cp = &self.c[p * n..(p + 1) * n];
        self.qtn.clear();
        for k in 0..qn {
            let qk = &self.q[k * n..(k + 1) * n];
            self.qtn.push(qk.iter().zip(cp).map(|(a, b)| a * b).sum());
        }
        self.z.copy_from_slice(cp);
        for k in 0..qn {
            let qk = &self.q[k * n..(k + 1) * n];
            let d = self.qtn[k];
            for (zj, qj) in self.z.iter_mut().zip(qk) {
                *zj -= d * qj;
            }
        }
        // back substitution R d = Qᵀ c_p (R stored row-major, qn × qn)
        self.dual.clear();
        self.dual.resize(qn, 0.0);
        for k in (0..qn).rev() {
            let mut v = self.qtn[k];
            for j in k + 1..qn {
                v -= self.r[k * qn + j] * self.dual[j];
            }
            self.dual[k] = v / self.r[k * qn + k];
        }
    }

    /// Constraint p joins the active set with multiplier u.
    fn add(&mut self, p: usize, u: f64, n: usize) {
        self.active.push(p);
        self.mult.push(u);
        self.is_active[p] = true;
        self.refactor(n);
    }

    /// The k-th active constraint leaves.
    fn remove(&mut self, k: usize, n: usize) {
        let p = self.active.remove(k);
        self.mult.remove(k);
        self.is_active[p] = false;
        self.refactor(n);
    }

    /// Q R of the active normals, by modified Gram–Schmidt with one re-orthogonalisation
    /// (programs have few active constraints: rebuilding costs O(n q²)).
    fn refactor(&mut self, n: usize) {
        let qn = self.active.len();
        self.q.clear();
        self.q.resize(qn * n, 0.0);
        self.r.clear();
        self.r.resize(qn * qn, 0.0);
        for k in 0..qn {
            let p = self.active[k];
            let (done, rest) = self.q.split_at_mut(k * n);
            let v = &mut rest[..n];
            v.copy_from_slice(&self.c[p * n..(p + 1) * n]);
            for _pass in 0..2 {
                for j in 0..k {
                    let qj = &done[j * n..(j + 1) * n];
                    let d: f64 = qj.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
                    self.r[j * qn + k] += d;
                    for (vi, qi) in v.iter_mut().zip(qj) {
                        *vi -= d * qi;
                    }
                }
            }
            let norm: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            // a normal in the span of the others only joins with zz > 0, so norm > 0
            let norm = norm.max(1e-300);
            self.r[k * qn + k] = norm;
            v.iter_mut().for_each(|x| *x /= norm);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_onto_a_half_plane() {
        let mut cons = Constraints::default();
        cons.reset(2);
        cons.push(&[1.0, 1.0], 1.0);
        let mut s = QpSolver::default();
        let mut x = [0.0; 2];
        s.solve(&[1.0, 1.0], &[2.0, 2.0], &cons, &mut x).unwrap();
        assert!((x[0] - 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn contradictory_constraints_are_infeasible() {
        let mut cons = Constraints::default();
        cons.reset(2);
        cons.push(&[1.0, 0.0], -1.0);
        cons.push(&[-1.0, 0.0], -1.0);
        let mut s = QpSolver::default();
        let mut x = [0.0; 2];
        assert_eq!(
            s.solve(&[1.0, 1.0], &[0.0, 0.0], &cons, &mut x),
            Err(QpFailure::Infeasible)
        );
    }
}
