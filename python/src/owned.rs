//! A [`platoon::Simulation`] together with the [`World`] it borrows, in one value that
//! can move between threads (a pyclass cannot carry a lifetime).

use platoon::{Run, Simulation, State, World};
use std::sync::Arc;

/// A simulation owning its world through an `Arc`.
///
/// Invariant: `sim` borrows the `World` inside `world`'s allocation, which never moves
/// and lives while `world` does; `sim` is declared first, so it is dropped first, and
/// no method hands out the `'static` reference (or the `Simulation<'static>` itself).
pub struct OwnedSim {
    sim: Option<Simulation<'static>>,
    world: Arc<World>,
}

impl OwnedSim {
    /// A simulation of `world` at t = 0.
    pub fn new(world: Arc<World>) -> platoon::Result<Self> {
        // SAFETY: see the invariant above; the reference is only used by `sim`, which
        // never outlives `world`.
        let w: &'static World = unsafe { &*Arc::as_ptr(&world) };
        Ok(OwnedSim {
            sim: Some(Simulation::new(w)?),
            world,
        })
    }
    /// The world simulated.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }
    /// Whether `finish` was called.
    pub fn finished(&self) -> bool {
        self.sim.is_none()
    }
    /// The simulation to step or command, unless finished.
    pub fn with_mut<R>(&mut self, f: impl FnOnce(&mut Simulation<'_>) -> R) -> Option<R> {
        // the closure is handed a reborrow; it cannot move the Simulation<'static> out
        self.sim.as_mut().map(f)
    }
    /// Whether the run has ended (a finished simulation has).
    pub fn done(&self) -> bool {
        self.sim.as_ref().is_none_or(|s| s.done())
    }
    /// The state into `out`; false when finished.
    pub fn state_into(&self, out: &mut State) -> bool {
        match &self.sim {
            Some(s) => {
                s.state_into(out);
                true
            }
            None => false,
        }
    }
    /// End the run (None when already finished).
    pub fn finish(&mut self) -> Option<platoon::Result<Run>> {
        self.sim.take().map(|s| s.finish())
    }
}
