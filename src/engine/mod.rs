//! Engines: what moves the robots, one per kind of plant (`world::Plant`).
//!
//! - [`Kinematic`]: single integrators ẋᵢ = uᵢ + dᵢ closed with the guidance law and
//!   the distributed estimator, one stiff ODE system, integrated by [`Ode23s`].
//! - [`PoolPhysics`]: surface vessels as rapier2d rigid bodies in a walled pool, driven
//!   by (τ₁, τ₂) per vessel; the only user of rapier2d. It knows nothing of DGVF.
//! - [`TankPhysics`]: underwater vehicles as rapier3d bodies in a closed basin.
//!
//! Their constructors fail with a [`PhysicsError`].
//!
//! See docs/model.md, "Guidance for single integrators" and "Pool vessels".
//!
//! Not covered: sensing, guidance ticks and recording (`sim`), clearance (`safety`).

pub(crate) mod integrator;
pub(crate) mod kinematic;
pub(crate) mod pool2d;
pub(crate) mod tank3d;

pub use integrator::{hermite, hermite_dot, Ode23s, Stats, StiffSystem, Stop, DEFAULT_MAX_STEPS};
pub use kinematic::{Kinematic, Layout};
pub use pool2d::{PoolPhysics, VesselState, HULL_FRICTION, HULL_RESTITUTION};
pub use tank3d::{euler_zyx, qrot, qrot_t, TankPhysics, VehicleState, TANK_FRICTION, TANK_RESTITUTION};

/// Why a physics world could not be built from its bodies.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PhysicsError {
    /// A vessel's plan-view outline is no convex polygon once in f32 (Rapier's type).
    #[error("vessel {vessel} ({name}): its hull outline {outline:?} spans no convex polygon in f32")]
    Outline {
        /// The vessel, from 1.
        vessel: usize,
        /// Its file's name.
        name: String,
        /// The outline (m, body frame).
        outline: Vec<[f64; 2]>,
    },
    /// A vehicle's hull does not fit the basin.
    #[error(
        "vehicle {vehicle} ({name}): its hull ({} × {} × {} m) does not fit the basin ({} × {} × {} m)",
        hull[0], hull[1], hull[2], basin[0], basin[1], basin[2]
    )]
    DoesNotFit {
        /// The vehicle, from 1.
        vehicle: usize,
        /// Its file's name.
        name: String,
        /// Hull length, width, height (m).
        hull: [f64; 3],
        /// Basin x, y, depth (m).
        basin: [f64; 3],
    },
}

/// At t = 0, as the simulation reports a plant it cannot start.
impl From<PhysicsError> for crate::error::Error {
    fn from(e: PhysicsError) -> Self {
        crate::error::Error::Simulation {
            t: 0.0,
            msg: e.to_string(),
        }
    }
}
