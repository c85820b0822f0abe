"""Issue 24: the PettingZoo ParallelEnv: PettingZoo's own API and seed tests, what an
agent observes, breakdowns, termination, the barrier shield."""

import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

import platoon  # noqa: E402
from platoon.pettingzoo import PlatoonParallelEnv  # noqa: E402

WORLDS = ["worlds/pool-circle.ron", "worlds/tank-lissajous3d.ron", "worlds/si-circle.ron"]


@pytest.mark.parametrize("world", WORLDS)
def test_pettingzoo_api_and_seed_tests(world):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PettingZoo warns about a wrong set of keys
        parallel_api_test(PlatoonParallelEnv(world, max_steps=25), num_cycles=40)
    parallel_seed_test(lambda: PlatoonParallelEnv(world, max_steps=15, neighbours=2), num_cycles=15)


def test_observation_is_own_state_and_neighbour_gaps():
    env = PlatoonParallelEnv("worlds/lissajous3d.ron", neighbours=2, max_steps=3)
    obs, infos = env.reset(seed=4)
    s = env.sim.state()
    n = env.world.robots
    order = np.argsort(s["omega"])  # all robots work at the start
    for i in range(n):
        o = obs[f"robot_{i}"]
        assert o.shape == (12 + 8,)
        assert np.array_equal(o[:3], s["positions"][i]) and np.array_equal(o[6:9], s["phi"][i])
        assert o[9] == s["omega"][i] and o[11] == s["omega_hat"][i]
        rank = int(np.flatnonzero(order == i)[0])
        below = [s["omega"][order[rank - d]] - s["omega"][i] for d in (1, 2) if rank - d >= 0]
        above = [s["omega"][order[rank + d]] - s["omega"][i] for d in (1, 2) if rank + d < n]
        want_gaps = below + [0.0] * (2 - len(below)) + above + [0.0] * (2 - len(above))
        want_mask = [1.0] * len(below) + [0.0] * (2 - len(below)) + [1.0] * len(above) + [0.0] * (2 - len(above))
        assert np.allclose(o[12:16], want_gaps, rtol=0, atol=1e-15), i
        assert np.array_equal(o[16:20], want_mask), i
    assert env.observation_space("robot_0").contains(obs["robot_0"])


def test_a_broken_vessel_leaves_the_agents():
    env = PlatoonParallelEnv("worlds/pool-breakdown.ron")
    env.reset()
    left_at = None
    while env.agents:
        before = list(env.agents)
        obs, rew, term, trunc, info = env.step({})
        alive = env.sim.state()["alive"]
        gone = [a for a in before if a not in env.agents]
        if gone and not any(trunc.values()):
            assert all(not alive[env.index[a]] and term[a] for a in gone)
            assert all(alive[env.index[a]] for a in env.agents)
            left_at = info[before[0]]["t"]
            break
    assert left_at is not None, "no vessel broke down"
    # the simulation's own record: that robot's alive flag drops at that instant
    tick = env.sim.tick_period
    tr = env.sim.finish().trajectory
    first_dead = tr["t"][tr["alive"] == 0].min()
    # the breakdown at a tick's instant shows in the state after the next tick
    assert left_at - tick - 1e-9 <= first_dead <= left_at + 1e-9


def _to_centre(env, obs):
    acts = {}
    for a in env.agents:
        p = obs[a][:2]
        acts[a] = -0.5 * p / max(np.linalg.norm(p), 1e-9)
    return acts


def test_touch_terminates_everyone_and_the_shield_prevents_it():
    w = "worlds/contact-self-intersection.ron"
    bare = PlatoonParallelEnv(w, max_steps=80)
    obs, _ = bare.reset()
    ended_by_touch = False
    while bare.agents:
        obs, rew, term, trunc, info = bare.step(_to_centre(bare, obs))
        if any(term.values()):
            assert all(term.values()) and not bare.agents
            assert min(i["clearance"] for i in info.values()) <= bare.margin
            assert min(rew.values()) <= -10.0
            ended_by_touch = True
    assert ended_by_touch
    shielded = PlatoonParallelEnv(w, max_steps=80, shield=True)
    assert shielded.world.safety_filter
    obs, _ = shielded.reset()
    while shielded.agents:
        obs, rew, term, trunc, info = shielded.step(_to_centre(shielded, obs))
        assert not any(term.values())
    assert all(trunc.values())
    assert shielded.sim.finish().summary["safety"]["hull_contacts"] == 0


def test_rewards_default_and_replaced():
    env = PlatoonParallelEnv("worlds/si-circle.ron", max_steps=2)
    env.reset()
    _, rew, *_ = env.step({})
    s = env.sim.state()
    small, big = env.world.radii
    om = s["omega"]
    for a, r in rew.items():
        i = env.index[a]
        want = -float(s["phi"][i] @ s["phi"][i])
        for j in range(len(om)):
            if j != i:
                g = abs(om[j] - om[i])
                adjacent = not any(min(om[i], om[j]) < om[m] < max(om[i], om[j]) for m in range(len(om)))
                # only the nearest below and above count
                if adjacent:
                    want -= max(small - g, 0) + max(g - big, 0)
        assert r == pytest.approx(want, rel=1e-12, abs=1e-12)
    mine = PlatoonParallelEnv("worlds/si-circle.ron", reward=lambda s, e: {a: 1.0 for a in e.agents})
    mine.reset()
    assert set(mine.step({})[1].values()) == {1.0}
