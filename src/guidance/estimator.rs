//! The distributed estimator of ω*: its rates, and the analysis of its error modes
//! (docs/model.md, "Estimator of the virtual target ω*").
//!
//! Covered: the rates of one robot ([`estimator_rates`]), the eigenvalues of L + B and
//! the slowest decay rate ([`modes`]), leaderless components. Not covered: the
//! integration in time and its linear solves, which live in [`crate::engine::kinematic`].
//!
//! eᵢ = Σ_{j∈Nᶜᵢ}(ω̂ⱼ − ω̂ᵢ) + bᵢ(ω* − ω̂ᵢ), ω̂̇ᵢ = γ₁eᵢ + ς̂ᵢ, ς̂̇ᵢ = γ₁γ₂eᵢ (γ in 1/s).
//! With χ = ω̂ − ω*, ζ = ς̂ − ω̇* the error obeys χ̇ = −γ₁(L+B)χ + ζ, ζ̇ = −γ₁γ₂(L+B)χ.
//! In the eigenbasis of the symmetric L + B each eigenvalue λ gives the mode
//! s² + γ₁λ s + γ₁γ₂λ = 0, stable for every γ₁, γ₂ > 0 iff λ > 0. The slowest decay
//! rate is min over λ of −max Re(root) (1/s), computed without cancellation when
//! b² ≫ 4c; the eigenvalues come from a dense symmetric eigen-decomposition (nalgebra,
//! accurate to rounding relative to the largest), up to [`MAX_EIGEN_N`] robots.

use crate::guidance::graph::Graph;

/// The estimator's rates for robot i: (dω̂ᵢ/dt, dς̂ᵢ/dt) = (γ₁eᵢ + ς̂ᵢ, γ₁γ₂eᵢ) with
/// eᵢ = bᵢ(ω* − ω̂ᵢ) + Σ_{j∈Nᶜᵢ, j alive}(ω̂ⱼ − ω̂ᵢ), the leader term first and the
/// neighbours in the order given.
///
/// `gamma1`, `gamma2`: γ₁ (1/s), γ₂ (1/s); `leader`: bᵢ, whether robot i hears ω*;
/// `omega_star`: ω*(t); `varsigma_hat`: ς̂ᵢ; `alive`: per robot; `omega_hat`: ω̂ⱼ of
/// robot j (ω̂ᵢ at j = i). docs/model.md, "Distributed estimator".
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn estimator_rates(
    gamma1: f64,
    gamma2: f64,
    i: usize,
    leader: bool,
    omega_star: f64,
    varsigma_hat: f64,
    neighbours: &[usize],
    alive: &[bool],
    omega_hat: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let hi = omega_hat(i);
    let mut e = if leader { omega_star - hi } else { 0.0 };
    for &j in neighbours {
        if alive[j] {
            e += omega_hat(j) - hi;
        }
    }
    (gamma1 * e + varsigma_hat, gamma1 * gamma2 * e)
}

/// Eigen-analysis of L + B and the estimator's error modes.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EstimatorModes {
    /// Eigenvalues of L + B, ascending.
    pub eigenvalues: Vec<f64>,
    /// Slowest exponential decay rate of the estimation error (1/s).
    pub slowest_rate: f64,
}

/// Decay rate of the mode s² + γ₁λ s + γ₁γ₂λ (1/s); 0 for λ ≤ 0.
pub fn mode_rate(lambda: f64, gamma1: f64, gamma2: f64) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    let b = gamma1 * lambda;
    let c = gamma1 * gamma2 * lambda;
    let disc = b * b - 4.0 * c;
    if disc >= 0.0 {
        // the slow root (b − √disc)/2 as 2c/(b + √disc): no cancellation when b² ≫ 4c
        2.0 * c / (b + disc.sqrt())
    } else {
        0.5 * b
    }
}

/// Largest robot count for which `check` computes the dense eigen-decomposition.
pub const MAX_EIGEN_N: usize = 2000;

/// Components of the graph (robot indices) that contain no robot hearing ω*.
pub fn leaderless_components(graph: &Graph, leaders: &[bool]) -> Vec<Vec<usize>> {
    let keep = vec![true; graph.len()];
    graph
        .components(&keep)
        .into_iter()
        .filter(|c| !c.iter().any(|&i| leaders[i]))
        .collect()
}

/// Eigenvalues of L + B and the slowest rate (None above [`MAX_EIGEN_N`] robots).
pub fn modes(graph: &Graph, leaders: &[bool], gamma1: f64, gamma2: f64) -> Option<EstimatorModes> {
    if graph.len() > MAX_EIGEN_N {
        return None;
    }
    let m = graph.laplacian_plus(leaders);
    let mut eigenvalues: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    eigenvalues.sort_by(f64::total_cmp);
    let slowest_rate = eigenvalues
        .iter()
        .map(|&l| mode_rate(l, gamma1, gamma2))
        .fold(f64::INFINITY, f64::min);
    Some(EstimatorModes {
        eigenvalues,
        slowest_rate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_leader_mode_closed_form() {
        // One robot hearing ω*: λ = 1, s² + 20 s + 80 → roots −10 ± √20.
        let g = Graph::chain(1);
        let m = modes(&g, &[true], 20.0, 4.0).unwrap();
        assert!((m.eigenvalues[0] - 1.0).abs() < 1e-12);
        assert!((m.slowest_rate - (10.0 - 20f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn slow_mode_without_cancellation() {
        // b = 10⁶, c = 10⁻²: roots ≈ −c/b = −10⁻⁸ (the naive formula gives 0)
        let r = mode_rate(1.0, 1e6, 1e-8);
        assert!((r - 1e-8).abs() < 1e-15, "{r}");
        assert!(r > 0.0);
    }

    #[test]
    fn rates_of_a_leader_with_one_neighbour() {
        let hat = [1.0, 1.5];
        let (dh, ds) = estimator_rates(2.0, 3.0, 0, true, 2.0, 0.5, &[1], &[true, true], |j| hat[j]);
        // e = (2 − 1) + (1.5 − 1) = 1.5
        assert_eq!((dh, ds), (2.0 * 1.5 + 0.5, 6.0 * 1.5));
    }

    #[test]
    fn leaderless_component_found() {
        let g = Graph::from_edges(4, &[(0, 1), (2, 3)]);
        assert_eq!(
            leaderless_components(&g, &[true, false, false, false]),
            vec![vec![2, 3]]
        );
    }
}
