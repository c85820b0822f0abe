"""Cross-entropy search over a linear policy on the vector environment, numpy only.

    .venv/bin/python examples/cem_vec.py [--world worlds/si-circle.ron] [--iters 15]

Robot 1 (index 0) of the world is driven by a linear policy on its own observation
row, v = W · [x, y, vx, vy, |φ|, 1] (desired velocity, clipped to the action space);
the other robots keep the built-in DGVF. Each iteration draws 64 policies from a
Gaussian over W, runs each for one episode in its own environment of a
``platoon.gym.make_vec(world, 64)`` (stepped in Rust on a thread pool), and refits the
Gaussian to the best 8. The printed mean episode return of the population (the default
reward: path error, gap band, touches) rises as the search goes.
"""

import argparse
import time

import numpy as np

from platoon.gym import make_vec

FEATURES = [0, 1, 3, 4, 8]  # x, y, vx, vy, |φ| of the robot's own row


def returns(envs, params, seed, steps):
    """Episode return of each environment under its own policy."""
    obs, _ = envs.reset(seed=seed)
    total = np.zeros(envs.num_envs)
    dim = envs.single_action_space.shape[1]
    for _ in range(steps):
        x = obs[:, 0, FEATURES]
        x = np.concatenate([x, np.ones((len(x), 1))], axis=1)  # bias
        w = params.reshape(len(x), dim, x.shape[1])
        a = np.einsum("eij,ej->ei", w, x)[:, None, :]
        obs, r, term, trunc, _ = envs.step(a)
        total += r
    return total


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", default="worlds/si-circle.ron")
    ap.add_argument("--iters", type=int, default=15)
    ap.add_argument("--steps", type=int, default=60, help="ticks per episode")
    a = ap.parse_args()
    pop, elite = 64, 8
    envs = make_vec(a.world, pop, controlled=[0], max_steps=a.steps)
    dim = envs.single_action_space.shape[1]
    k = dim * (len(FEATURES) + 1)
    rng = np.random.default_rng(0)
    mean, std = np.zeros(k), np.full(k, 1.0)
    t0 = time.perf_counter()
    first = None
    for it in range(a.iters):
        params = mean + std * rng.standard_normal((pop, k))
        ret = returns(envs, params, seed=it, steps=a.steps)
        best = params[np.argsort(ret)[-elite:]]
        mean, std = best.mean(axis=0), best.std(axis=0) + 0.02
        first = ret.mean() if first is None else first
        print(f"iter {it:2d}: mean return {ret.mean():9.3f}, best {ret.max():9.3f}, "
              f"{time.perf_counter() - t0:5.1f} s", flush=True)
    final = returns(make_vec(a.world, 1, controlled=[0], max_steps=a.steps), mean[None, :], seed=100, steps=a.steps)[0]
    print(f"population mean return: {first:.3f} at the first iteration; the final mean policy's return: {final:.3f}")


if __name__ == "__main__":
    main()
