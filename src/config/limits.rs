//! Limits on the work and memory one run may take, checked at load.
//!
//! Not covered: the estimates themselves, which the world's validation makes from its
//! own numbers (`crate::world`).

/// Limits on the work and memory of one run, checked at load (so `check` refuses what
/// `run` would) from the world's own numbers, and the solver's step budget at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkLimits {
    /// Largest number of solver steps × bodies: integrator steps (accepted and rejected)
    /// × robots for single integrators; physics steps × vessels for pool worlds.
    /// Default 10⁹ (roughly ten minutes of one core).
    pub max_steps: u64,
    /// Largest memory the recorded trajectory (and its CSV text) and the pool's
    /// motion-capture history may take, in bytes. Default 2 GiB.
    pub max_memory_bytes: u64,
}

impl Default for WorkLimits {
    fn default() -> Self {
        WorkLimits {
            max_steps: 1_000_000_000,
            max_memory_bytes: 2 << 30,
        }
    }
}

impl WorkLimits {
    /// No limit (for re-reading a run directory's world.ron, which was already run).
    pub fn unlimited() -> Self {
        WorkLimits {
            max_steps: u64::MAX,
            max_memory_bytes: u64::MAX,
        }
    }
}
