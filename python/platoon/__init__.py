"""platoon: simulate robot and vessel platoons steered by distributed guiding vector
fields (DGVF), from Python, on the Rust core.

Whole runs::

    import platoon
    world = platoon.load_world("worlds/pool-circle.ron")
    result = platoon.run(world)          # the GIL is released while it runs
    result.summary["metrics"]["platoon"]  # the keys of summary.json
    result.trajectory["x"]               # columns of trajectory.csv, numpy arrays
    df = result.to_pandas()              # with pandas installed

Stepping, with your own controller for chosen robots (0-based)::

    sim = platoon.Simulation(world)
    while not sim.done:
        s = sim.state()                  # numpy arrays, one row per robot
        sim.set_commands([0], [[0.2, 0.0]])   # desired velocity for one tick
        sim.step()
    result = sim.finish()                # the same Result as platoon.run

Errors are exceptions: WorldError (a world that cannot be loaded; the message names
the file, the line or field and what is allowed), SimulationError (also for a
Simulation used from another thread than the one that made it), CommandError (a
command out of range, names the robot and field), OutputError (an OSError:
Result.write could not write, names the path). Inputs must be regular files of at
most 1024 MiB (``set_max_input_mb`` raises it).
The Gymnasium environment is ``platoon.gym.PlatoonEnv`` (needs gymnasium).
"""

from ._platoon import (  # noqa: F401
    CommandError,
    OutputError,
    Result,
    Simulation,
    SimulationError,
    World,
    WorldError,
    check,
    load_world,
    run,
    set_max_input_mb,
)

__all__ = [
    "CommandError",
    "OutputError",
    "Result",
    "Simulation",
    "SimulationError",
    "World",
    "WorldError",
    "check",
    "load_world",
    "run",
    "set_max_input_mb",
    "to_pandas",
]


def to_pandas(result, what="trajectory"):
    """A Result's trajectory (or ``what="contacts"``) as a pandas DataFrame."""
    return result.to_pandas(what)
