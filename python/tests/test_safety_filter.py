"""The barrier safety filter from Python: a world's filter, and the filter as a shield
for commands a Python controller gives."""

import numpy as np

import platoon


def _crash_course(world):
    """Every robot driven at 0.5 m/s toward the origin for 8 s; the run's summary."""
    sim = platoon.Simulation(world)
    n = world.robots
    while sim.time < 8.0 and not sim.done:
        x = np.asarray(sim.state()["positions"])[:, :2]
        d = -x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-9)
        sim.set_commands(list(range(n)), (0.5 * d).tolist())
        sim.step()
    return sim.finish().summary


def test_the_filter_shields_python_commands():
    w = platoon.load_world("worlds/contact-self-intersection.ron")
    assert not w.safety_filter
    bare = _crash_course(w)
    assert bare["safety"]["hull_contacts"] > 0
    shielded_world = w.with_safety_filter()
    assert shielded_world.safety_filter and shielded_world.with_seed(3).safety_filter
    shielded = _crash_course(shielded_world)
    assert shielded["safety"]["hull_contacts"] == 0
    assert shielded["safety"]["min_hull_clearance_m"] > 0
    assert shielded["safety_filter"]["active_ticks"] > 0


def test_a_world_with_the_filter_reports_it():
    w = platoon.load_world("worlds/contact-self-intersection.ron").with_safety_filter()
    s = platoon.run(w).summary
    assert s["safety"]["hull_contacts"] == 0
    assert s["safety_filter"]["params"]["mode"] == "Decentralised"
