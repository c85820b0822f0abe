"""Issue 24: Gymnasium conventions: registered ids, copies, vehicle-sized action
spaces, the tank's body-velocity action, seeds, Rust observation and reward against
numpy, and the vector env against SyncVectorEnv."""

import copy
import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import platoon  # noqa: E402
from platoon._platoon import episode_seed  # noqa: E402
from platoon.gym import PlatoonEnv, default_reward, make_vec  # noqa: E402

TANK = "worlds/tank-lissajous3d.ron"


@pytest.mark.parametrize("action", ["velocity", "surge_yaw_rate", "wrench", "body_velocity"])
def test_check_env_on_a_tank_with_every_action_kind(action):
    env = PlatoonEnv(TANK, controlled=[0, 3], action=action, max_steps=20)
    check_env(env, skip_render_check=True)


def test_registered_id_makes_the_env_and_its_vector_form():
    env = gym.make("platoon.gym:Platoon-v0", world="worlds/si-circle.ron", controlled=[1], max_steps=5)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (3, 9)
    direct = PlatoonEnv("worlds/si-circle.ron", controlled=[1], max_steps=5)
    assert np.array_equal(obs, direct.reset(seed=3)[0])
    envs = gym.make_vec("Platoon-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        world="worlds/si-circle.ron", max_steps=5)
    o, _ = envs.reset(seed=3)
    assert o.shape == (3, 3, 9) and np.array_equal(o[0], obs)


def _vehicle_numbers(path):
    """Thrusters' unit x directions and limits, read from the vehicle file's text."""
    import re
    text = open(path).read()
    dirs = []
    for m in re.finditer(r"direction: \(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\)", text):
        d = np.array([float(x) for x in m.groups()])
        dirs.append(d[0] / np.linalg.norm(d))  # the vehicle takes unit directions
    fwd = float(re.search(r"max_forward: ([0-9.]+)", text).group(1))
    rev = float(re.search(r"max_reverse: ([0-9.]+)", text).group(1))
    cap = float(re.search(r"max_speed: ([0-9.]+)", text).group(1))
    return dirs, fwd, rev, cap


def test_tank_action_bounds_come_from_the_vehicle():
    dirs, fwd, rev, cap = _vehicle_numbers("vessels/bluerov2-heavy.ron")
    env = PlatoonEnv(TANK, controlled=[0], action="wrench")
    surge_hi = sum(max(d * fwd, -d * rev) for d in dirs)
    surge_lo = sum(min(d * fwd, -d * rev) for d in dirs)
    assert env.action_space.high[0, 0] == pytest.approx(surge_hi)
    assert env.action_space.low[0, 0] == pytest.approx(surge_lo)
    v = PlatoonEnv(TANK, controlled=[0]).action_space
    assert v.shape == (1, 3) and 0.3 < v.high[0, 0] <= cap
    b = PlatoonEnv(TANK, controlled=[0], action="body_velocity").action_space
    assert b.shape == (1, 4) and b.high[0, 0] == v.high[0, 0]
    # full surge force moves a vehicle well beyond the USV bounds' 0.084 m/s
    env.reset()
    a = np.array([[env.action_space.high[0, 0], 0.0]])
    for _ in range(30):
        env.step(a)
    assert env.sim.state()["body_velocity"][0, 0] > 0.3
    # pool vessels: twice the motors' range, the moment arm from the vessel file
    p = PlatoonEnv("worlds/pool-circle.ron", action="wrench").action_space
    assert p.high[0, 0] > p.low[0, 0] and p.high[0, 1] == -p.low[0, 1] > 0


def test_single_integrators_refuse_vessel_actions_and_take_max_speed():
    with pytest.raises(ValueError, match="single integrators"):
        PlatoonEnv("worlds/si-circle.ron", action="wrench")
    with pytest.raises(ValueError, match="not for pool vessels"):
        PlatoonEnv("worlds/pool-circle.ron", action="body_velocity")
    assert PlatoonEnv("worlds/si-circle.ron", max_speed=0.5).action_space.high.max() == 0.5


def test_seeds_redraw_random_starts_and_the_sequence_repeats():
    w = "worlds/lissajous3d.ron"  # robots: Random(...)
    env = PlatoonEnv(w, max_steps=3)
    a1 = env.reset(seed=1)[0]
    assert np.array_equal(a1, env.reset(seed=1)[0])
    a2 = env.reset(seed=2)[0]
    assert not np.array_equal(a1[:, :3], a2[:, :3])
    # without a seed: the next seed of the sequence after the last one given
    env.reset(seed=1)
    nxt = env.reset()[0]
    want = platoon.Simulation(platoon.load_world(w, seed=episode_seed(1, 1))).state()["positions"]
    assert np.array_equal(nxt[:, :3], want)
    assert not np.array_equal(nxt, a1)
    other = PlatoonEnv(w, max_steps=3)
    other.reset(seed=1)
    assert np.array_equal(other.reset()[0], nxt)
    # an explicit single-integrator start: the seed changes nothing
    e = PlatoonEnv("worlds/si-circle.ron")
    assert np.array_equal(e.reset(seed=1)[0], e.reset(seed=2)[0])


def test_deepcopy_and_pickle_of_an_env():
    env = PlatoonEnv("worlds/pool-circle.ron", controlled=[1], action="surge_yaw_rate", max_steps=4)
    env.reset(seed=5)
    env.step(env.action_space.sample())
    for c in [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]:
        assert c.action_space == env.action_space and c.sim is None
        assert np.array_equal(c.reset(seed=5)[0], env.reset(seed=5)[0])


@pytest.mark.parametrize("world", ["worlds/pool-circle.ron", "worlds/si-circle.ron", TANK])
def test_rust_observation_and_reward_equal_numpy(world):
    env = PlatoonEnv(world, controlled=[0, 1], max_steps=10)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(10):
        obs, r, term, trunc, info = env.step(rng.uniform(env.action_space.low, env.action_space.high))
        s = env.sim.state()
        want = np.column_stack([s["positions"], s["velocities"], s["omega"], s["omega_dot"],
                                np.linalg.norm(s["phi"], axis=1)])
        assert np.allclose(obs, want, rtol=1e-14, atol=0)
        assert r == pytest.approx(default_reward(s, env), rel=1e-12, abs=1e-12)
        assert info["t"] == s["t"]


def _sync(world, n, **kw):
    return gym.vector.SyncVectorEnv([lambda: PlatoonEnv(world, **kw) for _ in range(n)])


@pytest.mark.parametrize("world, kw", [
    ("worlds/lissajous3d.ron", dict(controlled=[0, 4], max_steps=37)),
    ("worlds/contact-crossing.ron", dict(controlled=[0], max_steps=60, max_speed=1.0)),
])
def test_vector_env_equals_sync_vector_env_bit_for_bit(world, kw):
    n, steps = 3, 1000 if "lissajous" in world else 200
    mine, ref = make_vec(world, n, **kw), _sync(world, n, **kw)
    o1, i1 = mine.reset(seed=11)
    o2, i2 = ref.reset(seed=11)
    assert np.array_equal(o1, o2) and np.array_equal(i1["t"], i2["t"])
    rng = np.random.default_rng(1)
    ends = 0
    for k in range(steps):
        a = rng.uniform(-1.5, 1.5, size=mine.action_space.shape)
        r1 = mine.step(a)
        r2 = ref.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            assert x.dtype == y.dtype and np.array_equal(x, y), k
        assert np.array_equal(r1[4]["t"], r2[4]["t"]), k
        ends += int(np.sum(r1[2] | r1[3]))
        if k == steps // 2:
            o1, _ = mine.reset(seed=[5, None, 7])
            o2, _ = ref.reset(seed=[5, None, 7])
            assert np.array_equal(o1, o2)
    assert ends >= 2 * n  # episodes ended and were reset along the way


def test_vector_env_refuses_a_python_reward():
    with pytest.raises(ValueError, match="reward"):
        make_vec("worlds/si-circle.ron", 2, reward=lambda s, e: 0.0)


def test_vector_env_thread_count_changes_nothing_and_errors_raise():
    w, kw = "worlds/pool-circle.ron", dict(controlled=[0, 1], max_steps=30)
    # 5 environments in shares of 5, 3 + 2, 2 + 2 + 1 and 1 each
    one, *more = [make_vec(w, 5, threads=k, **kw) for k in (1, 2, 3, 8)]
    o1, _ = one.reset(seed=2)
    for other in more:
        assert np.array_equal(o1, other.reset(seed=2)[0])
    rng = np.random.default_rng(3)
    for _ in range(70):
        a = rng.uniform(-1, 1, size=one.action_space.shape)
        ref = one.step(a)[:4]
        for other in more:
            for x, y in zip(ref, other.step(a)[:4]):
                assert np.array_equal(x, y)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        make_vec(w, 2, threads=0)
    bad = np.zeros(one.action_space.shape)
    bad[3, 0, 0] = np.nan
    with pytest.raises(platoon.CommandError, match="robot 0: action.0. is NaN"):
        one.step(bad)
    env = PlatoonEnv(w, **kw)
    env.reset()
    with pytest.raises(platoon.CommandError, match="is NaN"):
        env.step(bad[3])
    # infinities are clipped to the bounds, as np.clip does
    env.step(np.full(env.action_space.shape, np.inf))
