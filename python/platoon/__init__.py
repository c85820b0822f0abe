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

A Simulation can be used from any thread, one thread at a time (``step`` and
``advance_to`` release the GIL; a second thread meanwhile gets a SimulationError).

Errors are exceptions: WorldError (a world that cannot be loaded; the message names
the file, the line or field and what is allowed, and the attributes ``file``,
``line``, ``column``, ``field`` and ``message`` hold those parts), SimulationError,
CommandError (a command out of range, names the robot and field), OutputError (an
OSError: Result.write could not write, names the path). Inputs must be regular files
of at most 1024 MiB (``set_max_input_mb`` raises it).

Optional modules: ``platoon.gym`` (PlatoonEnv, make_vec; ``pip install
'./python[gym]'``), ``platoon.pettingzoo`` (PlatoonParallelEnv; ``[pettingzoo]``),
``Result.to_pandas`` (``[pandas]``).
"""

from typing import Any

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


def to_pandas(result: Result, what: str = "trajectory") -> Any:
    """A Result's trajectory (or ``what="contacts"``) as a pandas DataFrame."""
    return result.to_pandas(what)
