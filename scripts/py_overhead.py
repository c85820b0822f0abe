"""Python overhead of Simulation.step() beyond the native step, for ten robots.

    .venv/bin/python scripts/py_overhead.py

Native per-tick cost: platoon.run on the same world (one Rust call, no Python in the
loop) divided by its tick count. Stepped: the same world through sim.step() from
Python. The difference per tick is the binding's overhead; a step() on a finished
simulation (no work) and state() are timed too.
"""

import time

import platoon

world = platoon.load_world("worlds/lissajous3d.ron")  # 10 robots


def best(f, repeat=5):
    return min(f() for _ in range(repeat))


def whole():
    t = time.perf_counter()
    platoon.run(world)
    return time.perf_counter() - t


def stepped():
    sim = platoon.Simulation(world)
    n = 0
    t = time.perf_counter()
    while not sim.done:
        sim.step()
        n += 1
    sim.finish()
    dt = time.perf_counter() - t
    stepped.ticks = n
    return dt


tw, ts = best(whole, 9), best(stepped, 9)
n = stepped.ticks
sim = platoon.Simulation(world)
sim.advance_to(world.t_end)
k = 100_000
t = time.perf_counter()
for _ in range(k):
    sim.step()
noop = (time.perf_counter() - t) / k
t = time.perf_counter()
for _ in range(10_000):
    sim.state()
state = (time.perf_counter() - t) / 10_000
print(f"{world.name}: {world.robots} robots, {n} ticks")
print(f"native run: {tw / n * 1e6:.2f} µs per tick; stepped from Python: {ts / n * 1e6:.2f} µs per tick")
print(f"overhead per tick: {(ts - tw) / n * 1e6:.2f} µs; step() with no work: {noop * 1e6:.2f} µs; state(): {state * 1e6:.2f} µs")

# The Gymnasium wrapper (observation, default reward and termination in Rust): one
# PlatoonEnv.step against one sim.step on the same world, per tick.
try:
    import numpy as np

    from platoon.gym import PlatoonEnv
except ImportError:  # gymnasium not installed
    pass
else:
    env = PlatoonEnv(world, controlled=[0])

    def env_steps():
        env.reset()
        a = np.zeros(env.action_space.shape)
        k = 0
        t = time.perf_counter()
        done = False
        while not done:
            _, _, term, trunc, _ = env.step(a)
            done = term or trunc
            k += 1
        env_steps.ticks = k
        return time.perf_counter() - t

    te = best(env_steps, 5)
    k = env_steps.ticks
    print(f"PlatoonEnv.step: {te / k * 1e6:.2f} µs per tick (sim.step alone {ts / n * 1e6:.2f} µs): "
          f"wrapper {(te / k - ts / n) * 1e6:.2f} µs per tick")
