"""Environment steps per second of platoon.gym.make_vec (all environments stepped in
Rust on a thread pool, GIL released) against gymnasium's SyncVectorEnv and
AsyncVectorEnv over PlatoonEnv, for num_envs 1, 8 and 64 on a single-integrator, a
pool and a tank world. A benchmark, not a test:

    .venv/bin/python scripts/vec_bench.py            # the README table (a few minutes)
    .venv/bin/python scripts/vec_bench.py --quick    # num_envs 8 only, shorter runs

Each figure is the best of three timed runs of at least ``--seconds`` each, after a
warm-up, with random actions within the action space and episodes of 200 ticks (so
resets are included); "make_vec, 1 thread" steps the same environments on the
calling thread (``threads=1``), which separates the thread pool's gain from the
wrapper's. Vehicle physics steps per second = env steps/s × vehicles ×
physics steps per tick; for single integrators robot-ticks per second. The CPU time
per env step (this process, all threads) shows what the thread pool costs: on a
machine shared with other jobs the wall-clock gain of a second thread depends on the
load, the CPU time per step does not.
"""

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import platoon
from platoon.gym import PlatoonEnv, make_vec

WORLDS = {
    "single-integrator (lissajous3d, 10 robots)": "worlds/lissajous3d.ron",
    "pool (pool-circle, 3 USVs)": "worlds/pool-circle.ron",
    "tank (tank-lissajous3d, 10 BlueROV2)": "worlds/tank-lissajous3d.ron",
}
KW = dict(controlled=[0], max_steps=200)


def rate(envs, seconds):
    rng = np.random.default_rng(0)
    acts = [np.asarray(rng.uniform(envs.action_space.low, envs.action_space.high)) for _ in range(64)]
    envs.reset(seed=0)
    for k in range(5):
        envs.step(acts[k % 64])
    best, cpu = 0.0, float("inf")
    for _ in range(3):
        n, t0, c0 = 0, time.perf_counter(), time.process_time()
        while True:
            envs.step(acts[n % 64])
            n += 1
            dt = time.perf_counter() - t0
            if dt >= seconds:
                break
        best = max(best, n * envs.num_envs / dt)
        cpu = min(cpu, (time.process_time() - c0) / (n * envs.num_envs))
    envs.close()
    return best, cpu * 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seconds", type=float, default=1.5)
    ap.add_argument("--async-max", type=int, default=8, help="largest num_envs for AsyncVectorEnv (one process each)")
    a = ap.parse_args()
    sizes = [8] if a.quick else [1, 8, 64]
    secs = 0.5 if a.quick else a.seconds
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start")
    print("| world | num_envs | make_vec env steps/s | make_vec, 1 thread | SyncVectorEnv | AsyncVectorEnv "
          "| make_vec / Sync | vehicle physics steps/s (make_vec) | CPU µs per env step: make_vec, Sync |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, path in WORLDS.items():
        w = platoon.load_world(path)
        per = w.robots * (w.physics_steps_per_tick or 1)
        for n in sizes:
            mine, cpu_mine = rate(make_vec(path, n, **KW), secs)
            one, _ = rate(make_vec(path, n, threads=1, **KW), secs)
            sync, cpu_sync = rate(gym.vector.SyncVectorEnv([lambda: PlatoonEnv(path, **KW)] * n), secs)
            if n <= a.async_max:
                asy, _ = rate(gym.vector.AsyncVectorEnv([lambda: PlatoonEnv(path, **KW)] * n), secs)
                asy_s = f"{asy:,.0f}"
            else:
                asy_s = "not run (one process per env)"
            print(f"| {name} | {n} | {mine:,.0f} | {one:,.0f} | {sync:,.0f} | {asy_s} | {mine / sync:.2f}× "
                  f"| {mine * per:,.0f} | {cpu_mine:.0f}, {cpu_sync:.0f} |",
                  flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
