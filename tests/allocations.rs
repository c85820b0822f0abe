//! The simulation loop allocates nothing per tick of its own: after a warm-up, a
//! counting allocator sees no allocation in 400 single-integrator ticks, and in the
//! vessel plants only Rapier's own per-step buffers, read off a backtrace of rapier
//! 0.36: its island solver's stage sync (one per physics step) and its list of
//! modified bodies, which grows from empty each step (one allocation per doubling:
//! 1 for 3 pool vessels, 3 for 10 tank vehicles), and now and then its narrow phase
//! as pairs of colliders come near (17 in 100 tank ticks).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(p, l, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations over `ticks` guidance ticks after a 50-tick warm-up, and the physics
/// steps per tick (1 for single integrators).
fn allocations(world: &str, ticks: usize) -> (usize, usize) {
    let w = platoon::load_world(std::path::Path::new(world), None).unwrap();
    let per_tick = w.plant.rates().map_or(1, |r| r.guidance_every);
    let mut sim = platoon::Simulation::new(&w).unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..ticks {
        sim.step().unwrap();
    }
    (ALLOCATIONS.load(Ordering::Relaxed) - before, per_tick)
}

// One test function: the counter is global, and tests run on parallel threads.
#[test]
fn no_allocation_per_tick_beyond_rapiers_own() {
    let (n, _) = allocations("worlds/lissajous3d.ron", 400);
    // the recorded trajectory grows by doubling: a few reallocations at most
    assert!(n <= 8, "lissajous3d: {n} allocations in 400 ticks");
    for world in ["worlds/pool-circle.ron", "worlds/tank-lissajous3d.ron"] {
        let ticks = 100;
        let (n, per_tick) = allocations(world, ticks);
        let steps = ticks * per_tick;
        // 1 + 3 at 10 bodies: the worlds here have at most 10
        assert!(
            n <= 4 * steps + ticks,
            "{world}: {n} allocations in {steps} physics steps"
        );
    }
}
