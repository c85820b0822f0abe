//! The guidance law of a surface vessel (docs/model.md, "Guidance of a vessel").
//!
//! Covered: the body-frame velocity reference and the turn-rate feedforward a vessel
//! holds between guidance ticks. Not covered: the DGVF velocity itself (`dgvf`), the
//! tracker that follows the reference and the thrusters (`vessel::tracker`).
//!
//! A vessel cannot take the DGVF velocity uᵢ directly: it carries it onboard as a
//! velocity reference and a turn rate, held between guidance ticks.
//! - Reference: uᵢ (world frame, from the motion-capture fix) as the vessel's own
//!   heading sees it, vʳ = R(ψ_now − ψ_meas) uᵢ: the onboard tracker steers from its
//!   own heading, so the fix's heading error turns the reference with it.
//! - Turn-rate feedforward: the rate at which V_d = s f′(ω) − Kφ turns along the
//!   motion, r_ff = (V_d × V̇_d)/|V_d|², with V̇_d = s f″ ω̇ − K(ẋ − f′ ω̇) and ẋ the
//!   hull's velocity over ground. Zero when |V_d|² ≤ 10⁻¹² (no direction to turn).
//!
//! Units: m/s, rad, rad/s.

use crate::path::PathPoint;

/// What a vessel's onboard tracker holds until the next guidance tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UsvReference {
    /// Desired velocity over ground in the vessel's onboard frame at the tick (m/s).
    pub velocity: [f64; 2],
    /// Turn rate of the reference (rad/s), fed forward between ticks.
    pub turn_rate: f64,
}

/// The USV guidance law for one vessel.
///
/// `u`: the DGVF velocity (world frame, disturbance estimate already subtracted);
/// `p`: the path at the vessel's ω; `omega_rate`: ω̇ᵢ; `over_ground`: ẋ; `k`: the gains;
/// `s`: the direction ±1; `psi_meas`: measured heading; `psi_now`: onboard heading.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn usv_reference(
    u: [f64; 2],
    p: &PathPoint,
    omega_rate: f64,
    over_ground: [f64; 2],
    k: &[f64; 3],
    s: f64,
    psi_meas: f64,
    psi_now: f64,
) -> UsvReference {
    let (sn, c) = (psi_meas - psi_now).sin_cos();
    let velocity = [c * u[0] + sn * u[1], -sn * u[0] + c * u[1]];
    let wd = omega_rate;
    let xd = over_ground;
    let vdot = [
        s * p.ddf[0] * wd - k[0] * (xd[0] - p.df[0] * wd),
        s * p.ddf[1] * wd - k[1] * (xd[1] - p.df[1] * wd),
    ];
    let n2 = u[0] * u[0] + u[1] * u[1];
    let turn_rate = if n2 > 1e-12 {
        (u[0] * vdot[1] - u[1] * vdot[0]) / n2
    } else {
        0.0
    };
    UsvReference { velocity, turn_rate }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a circle of radius ρ at unit ω̇ and on the path (φ = 0, ẋ = f′), the
    /// reference turns at the path's own rate |f′|/ρ, and with the true heading the
    /// body-frame reference is the world velocity itself.
    #[test]
    fn turn_rate_on_a_circle_is_speed_over_radius() {
        let rho = 1.7;
        let w: f64 = 0.4;
        let p = PathPoint {
            f: [rho * w.cos(), rho * w.sin(), 0.0],
            df: [-rho * w.sin(), rho * w.cos(), 0.0],
            ddf: [-rho * w.cos(), -rho * w.sin(), 0.0],
        };
        let u = [p.df[0], p.df[1]];
        let r = usv_reference(u, &p, 1.0, u, &[1.0; 3], 1.0, 0.3, 0.3);
        assert!((r.turn_rate - 1.0).abs() < 1e-12, "{}", r.turn_rate);
        assert_eq!(r.velocity, u);
    }
}
