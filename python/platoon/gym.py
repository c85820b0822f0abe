"""Gymnasium environments on a platoon world: your policy drives chosen robots, the
others keep the built-in DGVF, and the Rust core's physics, safety monitor and
metrics stay in the loop. Needs ``gymnasium`` (``pip install './python[gym]'``).

``PlatoonEnv(world, controlled=[0])`` is one environment; ``make_vec(world, num_envs,
**kwargs)`` steps ``num_envs`` of them in Rust on a thread pool (see
:class:`PlatoonVectorEnv`). Importing this module registers the id ``Platoon-v0``::

    env = gymnasium.make("platoon.gym:Platoon-v0", world="worlds/pool-circle.ron")
    envs = gymnasium.make_vec("platoon.gym:Platoon-v0", num_envs=8,
                              vectorization_mode="vector_entry_point", world="worlds/pool-circle.ron")

(the ``platoon.gym:`` prefix imports this module first; after ``import platoon.gym``
plain ``"Platoon-v0"`` works). Every keyword argument of :class:`PlatoonEnv` passes
through; ``world`` is required.

Observation
    An array of shape (N, 9), one row per robot (all robots, in the world's order):
    position (x, y, z, m), velocity over ground (m/s, 3), ω, ω̇ and φ's norm |φ| (m).
    2D worlds have z = 0 and a zero z velocity. Computed in Rust.
Action
    One row per controlled robot, of the kind ``action=`` names (the commands of
    ``Simulation.set_commands``), clipped to the action space (±inf to its bounds; a
    NaN raises ``platoon.CommandError``):
    ``"velocity"`` (default): desired velocity (m/s, world frame, ``dim`` numbers);
    vessels and tank vehicles take it in place of the DGVF velocity, through their
    guidance law and tracker (tank vehicles: z is the heave command).
    ``"surge_yaw_rate"`` (vessels, tank vehicles): surge (m/s) and yaw rate (rad/s).
    ``"wrench"`` (vessels, tank vehicles): surge force τ₁ (N) and yaw moment (N·m).
    ``"body_velocity"`` (tank vehicles): surge, sway, heave (m/s, body frame FLU) and
    yaw rate (rad/s), held by the vehicle's tracker (roll and pitch stay levelled).
    Bounds come from the world's vehicle (:meth:`platoon.World.action_bounds`): the
    tracker's speed and yaw-rate caps (tank vehicles: within what the thrusters hold
    steady), the motors' or thrusters' force limits. Single integrators have no
    vehicle: their velocity is bounded by ``max_speed`` (default 2 m/s).
    ``max_speed`` (velocity) and ``low``/``high`` override the bounds.
Reward (default, :func:`default_reward`, computed in Rust; pass ``reward=`` to replace it)
    − Σ over controlled robots of |φ|² (path error, m²)
    − Σ over ω-adjacent pairs of alive robots of the distance of their gap from the
    band (r, R)
    − 10 for each robot whose hull touches another hull or a wall (clearance ≤ margin).
Termination
    ``terminated`` when a hull touches (worlds with hulls) or the run stops because two
    robots reached the safety radius r (Claim 4 violated); ``truncated`` at t_end or
    after ``max_steps`` ticks.
Info
    ``t``, ``omega_hat``, ``alive``; worlds with hulls ``clearance`` (m); tank worlds
    ``attitude`` (N × 3: roll, pitch, yaw, rad, as in trajectory.csv).
Seeding
    ``reset(seed=s)`` loads the world again with seed ``s``: the same seed gives the
    same episode. ``reset()`` without a seed starts the world as given at the first
    reset and then, at each further reset, loads it with the next seed of a fixed
    sequence after the last seed given (``platoon._platoon.episode_seed(s, k)`` for
    episode k), so episodes differ and the whole sequence repeats.
    What a seed changes: a random start (``robots: Random(...)``) is drawn again;
    for an explicit start only what the world draws from its seed changes: motion
    capture noise, dropouts and latency jitter, turbulent currents, pushes and motor
    faults. A noiseless single-integrator world with an explicit start gives the same
    episode for every seed. An episode's world is validated as a file is and its start
    checked against C1 (ω gaps above r, distinct positions); the paper's other
    conditions were checked once on the world given (``platoon.check(world.with_seed(s))``
    assesses one seed's world in full).
Copying
    ``copy.deepcopy(env)`` and pickling work (the world travels as its RON text);
    the copy starts without an episode: call ``reset`` on it.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, Sequence

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode
    from gymnasium.vector.utils import batch_space
except ImportError:  # pragma: no cover - optional dependency
    raise ImportError("platoon.gym needs gymnasium: pip install './python[gym]'") from None

import platoon
from platoon._platoon import OBS_FEATURES, _Env, _VecEnv

__all__ = ["OBS_FEATURES", "PlatoonEnv", "PlatoonVectorEnv", "default_reward", "make_vec"]

DEFAULT_MAX_SPEED = 2.0
ACTIONS = ("velocity", "surge_yaw_rate", "wrench", "body_velocity")


def default_reward(state: dict, env: "PlatoonEnv") -> float:
    """Path error of the controlled robots, gap band, touches (see the module doc).

    The environments compute this in Rust; this is the same formula in numpy, for
    reading and for building your own on top of it.
    """
    phi = state["phi"][env.controlled]
    r = -float(np.sum(phi * phi))
    omega = np.sort(state["omega"][state["alive"]])
    if omega.size > 1:
        small, big = env.world.radii
        gaps = np.diff(omega)
        r -= float(np.sum(np.clip(small - gaps, 0, None) + np.clip(gaps - big, 0, None)))
    if "clearance" in state:
        r -= 10.0 * float(np.sum(state["clearance"] <= env.margin))
    return r


def _bounds(world, action, k, max_speed, low, high):
    if action not in ACTIONS:
        raise ValueError(f"action={action!r}: one of {list(ACTIONS)}")
    b = world.action_bounds(action)
    if action == "velocity" and (b is None or max_speed is not None):
        s = DEFAULT_MAX_SPEED if max_speed is None else float(max_speed)
        b = ([-s] * world.dim, [s] * world.dim)
    lo, hi = b
    width = len(lo)
    lo = np.broadcast_to(np.asarray(low if low is not None else lo, dtype=np.float64), (k, width))
    hi = np.broadcast_to(np.asarray(high if high is not None else hi, dtype=np.float64), (k, width))
    return np.array(lo), np.array(hi)


class PlatoonEnv(gym.Env):
    """Gymnasium environment: ``PlatoonEnv(world, controlled=[0])`` (see the module doc).

    ``world``: a path to a world file, RON text or a :class:`platoon.World`.
    ``controlled``: 0-based indices of the robots the policy drives.
    ``reward``: ``reward(state, env) -> float`` in place of :func:`default_reward`
    (``state`` as ``Simulation.state()`` gives it).
    ``max_speed``, ``low``, ``high``: action bounds (see the module doc).
    ``max_steps``: truncate after this many ticks.
    ``action``: "velocity", "surge_yaw_rate", "wrench" or "body_velocity".

    ``env.sim`` is the episode's simulation (``state()``, ``done``, ``finish()``);
    ``env.world`` the episode's world (the world loaded with the episode's seed).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        world,
        controlled: Sequence[int] = (0,),
        reward: Optional[Callable[[dict, "PlatoonEnv"], float]] = None,
        max_speed: Optional[float] = None,
        max_steps: Optional[int] = None,
        action: str = "velocity",
        low=None,
        high=None,
    ):
        super().__init__()
        self._args = dict(controlled=controlled, reward=reward, max_speed=max_speed, max_steps=max_steps,
                          action=action, low=low, high=high)
        self.world = world if isinstance(world, platoon.World) else platoon.load_world(world)
        self._base = self.world
        self.controlled = np.array(sorted(set(int(i) for i in controlled)), dtype=np.int64)
        n = self.world.robots
        if self.controlled.size == 0 or self.controlled.min() < 0 or self.controlled.max() >= n:
            raise ValueError(f"controlled={list(controlled)}: indices in 0..{n - 1}, at least one")
        self.reward_fn = reward
        self.max_steps = max_steps
        self.margin = self.world.contact_margin if self.world.contact_margin is not None else 0.0
        self.action = action
        lo, hi = _bounds(self.world, action, self.controlled.size, max_speed, low, high)
        self.action_space = spaces.Box(lo, hi, dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n, OBS_FEATURES), dtype=np.float64)
        self._core = _Env(self._base, self.controlled.tolist(), action, lo.ravel().tolist(), hi.ravel().tolist(),
                          max_steps)
        self._started = False

    @property
    def sim(self):
        """The episode's simulation (``state()``, ``done``, ``ticks``, ``finish()``); None before reset."""
        return self._core if self._started else None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        obs = self._core.reset(None if seed is None else int(seed))
        self._started = True
        self.world = self._core.world or self._base
        return obs, self._core.info()

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() first")
        a = np.ascontiguousarray(np.asarray(action, dtype=np.float64).reshape(self.action_space.shape))
        obs, reward, terminated, truncated = self._core.step(a)
        if self.reward_fn is not None:
            reward = float(self.reward_fn(self._core.state(), self))
        return obs, reward, terminated, truncated, self._core.info()

    def finish(self):
        """End the episode and return its :class:`platoon.Result` (summary, files)."""
        r = self._core.finish()
        self._started = False
        return r

    def close(self):
        self._started = False

    # copies and pickles carry the configuration; the copy starts without an episode
    def __getstate__(self):
        return {"world": self._base, "args": self._args}

    def __setstate__(self, state):
        self.__init__(state["world"], **state["args"])


class PlatoonVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` :class:`PlatoonEnv` stepped together in Rust.

    Each ``step`` releases the GIL and steps every environment on a thread pool
    (``threads``: the calling thread and ``threads - 1`` workers, each stepping the
    same contiguous share of the environments every step; default one per core; 1
    steps them all on the calling thread), writing observations, rewards, terminations and truncations into
    preallocated numpy buffers (returned as copies unless ``copy=False``: then the
    same buffers come back every step, overwritten by the next).

    Autoreset: gymnasium's next-step mode (``AutoresetMode.NEXT_STEP``, as
    ``SyncVectorEnv`` by default): an environment that terminated or truncated is
    reset by the following ``step``, whose action for it is ignored and which
    returns its first observation with reward 0, not terminated nor truncated. The
    reset follows :class:`PlatoonEnv`'s seed rule (the next seed of its sequence).

    Seeding: ``reset(seed=s)`` seeds environment i with ``s + i`` (a list gives one
    seed per environment), as ``SyncVectorEnv`` does; the result equals
    ``SyncVectorEnv([lambda: PlatoonEnv(world, **kwargs)] * num_envs)`` bit for bit.
    Infos: ``t`` (and its mask ``_t``). Only the default reward (it is computed in
    Rust): ``reward=`` is refused.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, world, num_envs: int, *, threads: Optional[int] = None, copy: bool = True, **kwargs: Any):
        if kwargs.get("reward") is not None:
            raise ValueError("make_vec computes the default reward in Rust; a reward= function needs SyncVectorEnv")
        self._proto = proto = PlatoonEnv(world, **kwargs)
        self.num_envs = int(num_envs)
        self.single_observation_space = proto.observation_space
        self.single_action_space = proto.action_space
        self.observation_space = batch_space(proto.observation_space, self.num_envs)
        self.action_space = batch_space(proto.action_space, self.num_envs)
        self.copy = copy
        box = proto.action_space
        assert isinstance(box, spaces.Box)
        lo, hi = box.low, box.high
        self._core = _VecEnv(proto._base, self.num_envs, proto.controlled.tolist(), proto.action,
                             lo.ravel().tolist(), hi.ravel().tolist(), proto.max_steps, threads)
        n = proto.world.robots
        self._obs = np.zeros((self.num_envs, n, OBS_FEATURES), dtype=np.float64)
        self._rewards = np.zeros(self.num_envs, dtype=np.float64)
        self._terminated = np.zeros(self.num_envs, dtype=np.bool_)
        self._truncated = np.zeros(self.num_envs, dtype=np.bool_)
        self._t = np.zeros(self.num_envs, dtype=np.float64)
        self._mask = np.ones(self.num_envs, dtype=np.bool_)
        self._started = False

    def _out(self, a):
        return a.copy() if self.copy else a

    def _info(self):
        return {"t": self._out(self._t), "_t": self._mask.copy()}

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [None if s is None else int(s) for s in seed]
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(
                int(seed) if isinstance(seed, (int, np.integer)) else None)
        self._core.reset(seeds, self._obs, self._t)
        self._started = True
        return self._out(self._obs), self._info()

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() first")
        a = np.ascontiguousarray(np.asarray(actions, dtype=np.float64).reshape(self.action_space.shape))
        self._core.step(a, self._obs, self._rewards, self._terminated, self._truncated, self._t)
        return (self._out(self._obs), self._out(self._rewards), self._out(self._terminated),
                self._out(self._truncated), self._info())

    def close_extras(self, **kwargs):
        self._started = False


def make_vec(world, num_envs: int, **kwargs: Any) -> PlatoonVectorEnv:
    """A :class:`PlatoonVectorEnv` of ``num_envs`` environments; keyword arguments are
    :class:`PlatoonEnv`'s, plus ``threads`` and ``copy``."""
    return PlatoonVectorEnv(world, num_envs, **kwargs)


def _vector_entry_point(num_envs: int = 1, **kwargs: Any) -> PlatoonVectorEnv:
    kwargs.pop("render_mode", None)
    world = kwargs.pop("world")
    return make_vec(world, num_envs, **kwargs)


if "Platoon-v0" not in gym.registry:
    gym.register(id="Platoon-v0", entry_point="platoon.gym:PlatoonEnv",
                 vector_entry_point="platoon.gym:_vector_entry_point")
