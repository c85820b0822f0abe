//! The DGVF guidance law and the fixed-ordering baseline's coordination term, as plain
//! functions (docs/model.md, "Guidance for single integrators").
//!
//! Covered: the path-following terms, the DGVF coordination term, the repulsion α and
//! its neighbour walk, the baseline's consensus term. Not covered: integrating them in
//! time (`engine::kinematic`), the estimator of ω* (`estimator`), vessels (`usv`).
//!
//! DGVF, with s = ±1 the propagation sign, φ = x − f(ω), K = diag(kⱼ):
//! uᵢ = s f'(ωᵢ) − K φᵢ − d̂ᵢ ([`path_following`]; d̂ᵢ subtracted by the caller),
//! uᵢ^ω = s + Σⱼ kⱼ φᵢⱼ f'ⱼ(ωᵢ) − c (ωᵢ − ω̂ᵢ) + ηᵢ ([`dgvf_coordination`] for the last two),
//! ηᵢ = Σ_{k∈Nᵢ} α(|ωᵢ − ωₖ|) sign(ωᵢ − ωₖ), Nᵢ = {k alive : |ωᵢ − ωₖ| < R} ([`repulsion`]),
//! α(σ) = 1/(σ − r) − 1/(R − r) on (r, R], 0 beyond ([`alpha`]).
//! Fixed-ordering baseline (Yao et al. 2021): the coordination term is
//! −k_c Σ_{j∈Nᶜᵢ}(ωᵢ − ωⱼ − Δ*ᵢⱼ) instead of −c(ωᵢ − ω̂ᵢ) + ηᵢ
//! ([`fixed_ordering_coordination`]).
//! Units: x in m, ω dimensionless path coordinate, velocities in m/s and 1/s. Every
//! function is a few floating-point operations in a fixed order, exact to rounding.

/// A state that puts (or a step that would put) two robots at or across the safety radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blocked {
    /// Robot indices (0-based) of the pair.
    pub pair: (usize, usize),
    /// Their |ωᵢ − ωₖ| in the offending state.
    pub gap: f64,
}

use crate::path::PathPoint;

/// α(σ) for σ > r (docs/model.md, "Guidance for single integrators").
#[inline]
pub fn alpha(sigma: f64, r: f64, big_r: f64) -> f64 {
    if sigma >= big_r {
        0.0
    } else {
        1.0 / (sigma - r) - 1.0 / (big_r - r)
    }
}

/// dα/dσ for σ > r.
#[inline]
pub fn alpha_slope(sigma: f64, r: f64, big_r: f64) -> f64 {
    if sigma >= big_r {
        0.0
    } else {
        let d = sigma - r;
        -1.0 / (d * d)
    }
}

/// The path-following part of DGVF for one robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathFollowing {
    /// uᵢ without the disturbance estimate: s f' − Kφ (m/s).
    pub u: [f64; 3],
    /// φᵢ = xᵢ − f(ωᵢ) (m).
    pub phi: [f64; 3],
    /// s + Σⱼ kⱼ φⱼ f'ⱼ (1/s).
    pub omega_rate: f64,
}

/// The path-following terms of DGVF at the robot's (x, ω) (docs/model.md, "Guidance
/// for single integrators"): s f' − Kφ and s + Σⱼ kⱼ φⱼ f'ⱼ.
#[inline]
pub fn path_following(p: &PathPoint, x: &[f64], k: &[f64; 3], s: f64, dim: usize) -> PathFollowing {
    let mut out = PathFollowing {
        omega_rate: s,
        ..Default::default()
    };
    for j in 0..dim {
        let phi = x[j] - p.f[j];
        out.phi[j] = phi;
        out.u[j] = s * p.df[j] - k[j] * phi;
        out.omega_rate += k[j] * phi * p.df[j];
    }
    out
}

/// ηᵢ for the robots in `order` (ascending ω, alive only): adds into `eta[robot]`.
/// Neighbours are found by walking the sorted order while the gap is below R, so the
/// cost is O(N · neighbours). A consecutive gap at or below r (or out of order) is
/// outside α's domain and returned as [`Blocked`].
#[inline]
pub fn repulsion(
    omega: impl Fn(usize) -> f64,
    order: &[usize],
    r: f64,
    big_r: f64,
    eta: &mut [f64],
) -> Result<(), Blocked> {
    let m = order.len();
    for p in 0..m {
        let i = order[p];
        let wi = omega(i);
        for &k in &order[p + 1..] {
            let sigma = omega(k) - wi;
            if sigma >= big_r {
                break;
            }
            if sigma <= r || sigma.is_nan() {
                // Only a consecutive pair can be the first to reach r.
                return Err(Blocked {
                    pair: (i, k),
                    gap: sigma,
                });
            }
            let a = alpha(sigma, r, big_r);
            eta[i] -= a;
            eta[k] += a;
        }
    }
    Ok(())
}

/// The DGVF coordination term of uᵢ^ω: −c (ωᵢ − ω̂ᵢ) + ηᵢ (1/s).
///
/// `c`: the coordination gain (1/s); `omega`: ωᵢ; `omega_hat`: ω̂ᵢ, the robot's
/// estimate of ω* (ω* itself with the exact estimator); `eta`: ηᵢ from [`repulsion`].
/// docs/model.md, "DGVF".
#[inline]
pub fn dgvf_coordination(c: f64, omega: f64, omega_hat: f64, eta: f64) -> f64 {
    -c * (omega - omega_hat) + eta
}

/// The fixed-ordering baseline's coordination term of robot i (Yao et al. 2021):
/// −k_c Σ_{j∈Nᶜᵢ, j alive} (ωᵢ − ωⱼ − (i − j)·Δ) (1/s).
///
/// `kc`: the consensus gain (1/s); `spacing`: Δ, the ω offset between consecutive ids;
/// `neighbours`: Nᶜᵢ in the communication graph, summed in the order given; `alive`: per
/// robot; `omega`: ωⱼ of robot j. docs/model.md, "Fixed-ordering baseline".
#[inline]
pub fn fixed_ordering_coordination(
    kc: f64,
    spacing: f64,
    i: usize,
    neighbours: &[usize],
    alive: &[bool],
    omega: impl Fn(usize) -> f64,
) -> f64 {
    let wi = omega(i);
    let mut s = 0.0;
    for &j in neighbours {
        if alive[j] {
            s += wi - omega(j) - (i as f64 - j as f64) * spacing;
        }
    }
    -kc * s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_is_continuous_at_big_r_and_blows_up_at_r() {
        assert!(alpha(1.0 - 1e-12, 0.7, 1.0).abs() < 1e-9);
        assert_eq!(alpha(1.2, 0.7, 1.0), 0.0);
        assert!(alpha(0.7 + 1e-9, 0.7, 1.0) > 1e8);
        // slope is the derivative
        let (s, h) = (0.85, 1e-6);
        let fd = (alpha(s + h, 0.7, 1.0) - alpha(s - h, 0.7, 1.0)) / (2.0 * h);
        assert!((fd - alpha_slope(s, 0.7, 1.0)).abs() < 1e-4);
    }

    #[test]
    fn baseline_consensus_skips_dead_neighbours() {
        let w = [0.0, 1.5, 2.0];
        // robot 1 against 0 (offset 1) and 2 (offset −1, dead)
        let u = fixed_ordering_coordination(2.0, 1.0, 1, &[0, 2], &[true, true, false], |j| w[j]);
        assert_eq!(u, -2.0 * (1.5 - 0.0 - 1.0));
        assert_eq!(dgvf_coordination(3.0, 1.0, 0.5, 0.25), -1.5 + 0.25);
    }

    #[test]
    fn repulsion_is_antisymmetric_and_local() {
        let w = [0.0, 0.5, 2.0];
        let mut eta = [0.0; 3];
        repulsion(|i| w[i], &[0, 1, 2], 0.4, 0.6, &mut eta).unwrap();
        let a = alpha(0.5, 0.4, 0.6);
        assert_eq!(eta, [-a, a, 0.0]);
        let mut eta = [0.0; 3];
        let e = repulsion(|i| [0.0, 0.3, 2.0][i], &[0, 1, 2], 0.4, 0.6, &mut eta).unwrap_err();
        assert_eq!(e.pair, (0, 1));
    }
}
