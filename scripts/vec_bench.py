"""Environment steps per second of platoon.gym.make_vec (all environments stepped in
Rust on a thread pool, GIL released) against gymnasium's SyncVectorEnv and
AsyncVectorEnv over PlatoonEnv, for num_envs 1, 8 and 64 on a single-integrator, a
pool and a tank world. A benchmark, not a test:

    .venv/bin/python scripts/vec_bench.py            # the README table (a few minutes)
    .venv/bin/python scripts/vec_bench.py --quick    # num_envs 8 only, shorter runs

The configurations of one row (make_vec, make_vec on one thread, SyncVectorEnv,
AsyncVectorEnv) take turns: ``--rounds`` rounds, each stepping every configuration for
``--seconds`` in an order that rotates from round to round, after a warm-up, with random
actions within the action space and episodes of 200 ticks (so resets are included). Each
rate is the median over the rounds, and "make_vec / Sync" the median of the rounds'
own ratios with its quartiles: on a machine whose second core's speed swings from
second to second (this one, even idle), configurations timed one after another
compare moments, not configurations, while one round's ratio compares two runs a
second apart. "make_vec, 1 thread" steps the same environments on the calling thread
(``threads=1``), which separates the thread pool's gain from the wrapper's. Vehicle
physics steps per second = env steps/s × vehicles × physics steps per tick; for single
integrators robot-ticks per second. The CPU time per env step (this process, all
threads; median over the rounds) shows what the thread pool costs.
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


def prepare(envs):
    """Reset, warm up, and a fixed list of random actions."""
    rng = np.random.default_rng(0)
    acts = [np.asarray(rng.uniform(envs.action_space.low, envs.action_space.high)) for _ in range(64)]
    envs.reset(seed=0)
    for k in range(5):
        envs.step(acts[k % 64])
    return acts


def timed(envs, acts, seconds):
    """Env steps per second and CPU µs per env step over one slice of `seconds`."""
    n, t0, c0 = 0, time.perf_counter(), time.process_time()
    while True:
        envs.step(acts[n % 64])
        n += 1
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    steps = n * envs.num_envs
    return steps / dt, (time.process_time() - c0) / steps * 1e6


def interleaved(configs, rounds, seconds):
    """Per configuration, the rounds' rates and CPU times, the configurations taking
    turns in a rotating order."""
    acts = {k: prepare(e) for k, e in configs.items()}
    out = {k: ([], []) for k in configs}
    keys = list(configs)
    for r in range(rounds):
        for k in keys[r % len(keys):] + keys[: r % len(keys)]:
            rate, cpu = timed(configs[k], acts[k], seconds)
            out[k][0].append(rate)
            out[k][1].append(cpu)
    for e in configs.values():
        e.close()
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seconds", type=float, default=0.4, help="length of one configuration's turn")
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--async-max", type=int, default=8, help="largest num_envs for AsyncVectorEnv (one process each)")
    ap.add_argument("--world", choices=["single-integrator", "pool", "tank"], help="one world only")
    ap.add_argument("--num-envs", type=int, help="one num_envs only")
    a = ap.parse_args()
    sizes = [a.num_envs] if a.num_envs else [8] if a.quick else [1, 8, 64]
    rounds = 3 if a.quick else a.rounds
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start; "
          f"{rounds} rounds of {a.seconds} s per configuration")
    print("| world | num_envs | make_vec env steps/s | make_vec, 1 thread | SyncVectorEnv | AsyncVectorEnv "
          "| make_vec / Sync (quartiles) | vehicle physics steps/s (make_vec) | CPU µs per env step: make_vec, Sync |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, path in WORLDS.items():
        if a.world and not name.startswith(a.world):
            continue
        w = platoon.load_world(path)
        per = w.robots * (w.physics_steps_per_tick or 1)
        for n in sizes:
            configs = {
                "mine": make_vec(path, n, **KW),
                "one": make_vec(path, n, threads=1, **KW),
                "sync": gym.vector.SyncVectorEnv([lambda: PlatoonEnv(path, **KW)] * n),
            }
            if n <= a.async_max:
                configs["async"] = gym.vector.AsyncVectorEnv([lambda: PlatoonEnv(path, **KW)] * n)
            res = interleaved(configs, rounds, a.seconds)
            med = {k: float(np.median(v[0])) for k, v in res.items()}
            cpu = {k: float(np.median(v[1])) for k, v in res.items()}
            ratio = np.array(res["mine"][0]) / np.array(res["sync"][0])
            q1, q2, q3 = np.percentile(ratio, [25, 50, 75])
            asy_s = f"{med['async']:,.0f}" if "async" in med else "not run (one process per env)"
            print(f"| {name} | {n} | {med['mine']:,.0f} | {med['one']:,.0f} | {med['sync']:,.0f} | {asy_s} "
                  f"| {q2:.2f}× ({q1:.2f}–{q3:.2f}) | {med['mine'] * per:,.0f} | {cpu['mine']:.0f}, {cpu['sync']:.0f} |",
                  flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
