//! The barrier safety filter in the loop: the buffers a plant fills at its guidance
//! tick (measured positions and velocities, nominal commands), the filter's call, and
//! which commands it changed. One per run, shared by every plant through the recorder.

use crate::safety::{BarrierFilter, BarrierInput, BarrierReport, Walls};
use crate::world::World;

/// The filter and its per-tick buffers (grown once).
pub(crate) struct Shield {
    filter: BarrierFilter,
    walls: Option<Walls>,
    dim: usize,
    /// Filled by the plant before [`Shield::apply`]: per robot, measured position and
    /// velocity over ground, |φ|, whether the filter sets its velocity, and the nominal
    /// command (replaced by the filtered one).
    pub(crate) positions: Vec<[f64; 3]>,
    pub(crate) velocities: Vec<[f64; 3]>,
    pub(crate) phi: Vec<f64>,
    pub(crate) headings: Vec<f64>,
    pub(crate) controlled: Vec<bool>,
    pub(crate) u: Vec<[f64; 3]>,
    /// After [`Shield::apply`]: whether each command changed.
    pub(crate) changed: Vec<bool>,
}

impl Shield {
    /// The world's filter, if it has one.
    pub(crate) fn of(world: &World) -> Option<Shield> {
        if world.thrust_barrier.is_some() {
            return None; // the pool plant filters the thrust itself
        }
        let params = world.barrier.clone()?;
        let n = world.len();
        let walls = world.plant.walls();
        Some(Shield {
            filter: BarrierFilter::new(params, n),
            walls,
            dim: world.dim,
            positions: vec![[0.0; 3]; n],
            velocities: vec![[0.0; 3]; n],
            phi: vec![0.0; n],
            headings: vec![0.0; n],
            controlled: vec![false; n],
            u: vec![[0.0; 3]; n],
            changed: vec![false; n],
        })
    }

    /// ℓ of the look-ahead form (m; 0 when the robots move in any direction).
    pub(crate) fn look_ahead(&self) -> f64 {
        self.filter.params().look_ahead
    }

    /// Filter the commands in `u` at time t.
    pub(crate) fn apply(&mut self, t: f64) {
        let inp = BarrierInput {
            t,
            dim: self.dim,
            positions: &self.positions,
            velocities: &self.velocities,
            controlled: &self.controlled,
            phi: &self.phi,
            headings: &self.headings,
            walls: self.walls,
        };
        self.filter.filter(&inp, &mut self.u, &mut self.changed);
    }

    /// What the filter did, deadlocks still open ending at `t_end`.
    pub(crate) fn finish(self, t_end: f64) -> BarrierReport {
        self.filter.finish(t_end)
    }
}
