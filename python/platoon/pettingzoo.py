"""A PettingZoo environment on a platoon world: every live robot is an agent.
Needs ``pettingzoo`` (``pip install './python[pettingzoo]'``)::

    from platoon.pettingzoo import PlatoonParallelEnv
    env = PlatoonParallelEnv("worlds/pool-circle.ron", max_steps=100)
    obs, infos = env.reset(seed=0)
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, terminations, truncations, infos = env.step(actions)

Agents
    ``robot_0`` … ``robot_{N-1}`` (0-based, the world's order): ``possible_agents``
    all of them, ``agents`` those still working. A robot that breaks down (the
    world's breakdowns) is terminated at that step and leaves ``agents``; it drifts on
    in the simulation.
Observation (per agent, float64, shape ``(12 + 4K,)``, K = ``neighbours``)
    ``[x, y, z, vx, vy, vz, φx, φy, φz, ω, ω̇, ω̂]`` (m, m/s, m, its virtual coordinate,
    rate and estimate of ω*), then the ω gaps ``ω_j − ω_i`` to its K nearest working
    neighbours below in ω (nearest first, negative) and its K nearest above
    (positive), then their mask (1 where that neighbour exists, 0 where it does not:
    the gap is then 0). 2D worlds have z = 0.
Action (per agent)
    A row of the kind ``action=`` names, as ``Simulation.set_commands`` takes it and
    with the bounds of :class:`platoon.gym.PlatoonEnv` (from the world's vehicle):
    ``"velocity"`` (default), ``"surge_yaw_rate"``, ``"wrench"``, ``"body_velocity"``.
    Actions are clipped to the bounds; an agent left out of the dict keeps the
    built-in DGVF for that tick.
Reward (default, :func:`default_rewards`; pass ``reward=`` to replace it)
    For agent i: − |φᵢ|² − the distance of each of its two ω-adjacent gaps (to the
    nearest working robot below and above) from the band (r, R) − 10 when its hull
    touches another hull or a wall. ``reward(state, env) -> {agent: float}`` replaces
    it (``state`` as ``Simulation.state()`` gives it).
Termination and truncation
    Every agent is terminated when a hull touches (worlds with hulls) or the run stops
    because two robots reached the safety radius r (Claim 4 violated); a broken robot
    alone is terminated. Every agent is truncated at t_end or after ``max_steps``.
Shield
    ``shield=True`` runs the world with its barrier safety filter
    (``World.with_safety_filter()``): every velocity action is filtered so that hulls
    keep apart (only with ``action="velocity"``).
Seeding
    As :class:`platoon.gym.PlatoonEnv`: ``reset(seed=s)`` loads the world with seed s;
    ``reset()`` starts the world as given first, then the next seed of the sequence
    after the last seed given (``platoon._platoon.episode_seed``).
Infos (per agent)
    ``t``; worlds with hulls ``clearance`` (m).
"""

from __future__ import annotations

from typing import Any, Callable, Optional

import numpy as np

try:
    from gymnasium import spaces
    from pettingzoo import ParallelEnv  # type: ignore[import-untyped]
except ImportError:  # pragma: no cover - optional dependency
    raise ImportError("platoon.pettingzoo needs pettingzoo: pip install './python[pettingzoo]'") from None

import platoon
from platoon._platoon import episode_seed

__all__ = ["PlatoonParallelEnv", "default_rewards", "OWN_FEATURES"]

#: Own-state features at the start of each observation.
OWN_FEATURES = 12


def _neighbours(omega: np.ndarray, alive: np.ndarray, i: int, k: int):
    """Gaps to the k nearest working robots below and above robot i in ω, and masks."""
    others = np.flatnonzero(alive)
    others = others[others != i]
    d = omega[others] - omega[i]
    below = np.sort(d[d < 0])[::-1][:k]
    above = np.sort(d[d >= 0])[:k]
    gaps = np.zeros(2 * k)
    mask = np.zeros(2 * k)
    gaps[: below.size] = below
    mask[: below.size] = 1.0
    gaps[k: k + above.size] = above
    mask[k: k + above.size] = 1.0
    return gaps, mask


def default_rewards(state: dict, env: "PlatoonParallelEnv") -> dict:
    """The default per-agent reward (see the module doc)."""
    small, big = env.world.radii
    omega, alive = state["omega"], state["alive"]
    out = {}
    for agent in env.agents:
        i = env.index[agent]
        phi = state["phi"][i]
        r = -float(phi @ phi)
        gaps, mask = _neighbours(omega, alive, i, 1)
        for g, m in zip(np.abs(gaps), mask):
            if m:
                r -= max(small - g, 0.0) + max(g - big, 0.0)
        if "clearance" in state and state["clearance"][i] <= env.margin:
            r -= 10.0
        out[agent] = r
    return out


class PlatoonParallelEnv(ParallelEnv):
    """``PlatoonParallelEnv(world, neighbours=1, action="velocity", reward=None,
    max_steps=None, max_speed=None, shield=False)`` (see the module doc)."""

    metadata = {"name": "platoon_parallel_v0", "render_modes": []}

    def __init__(
        self,
        world,
        neighbours: int = 1,
        action: str = "velocity",
        reward: Optional[Callable[[dict, "PlatoonParallelEnv"], dict]] = None,
        max_steps: Optional[int] = None,
        max_speed: Optional[float] = None,
        shield: bool = False,
    ):
        from platoon.gym import _bounds

        w = world if isinstance(world, platoon.World) else platoon.load_world(world)
        if shield:
            if action != "velocity":
                raise ValueError("shield=True filters velocity commands: use action=\"velocity\"")
            w = w.with_safety_filter()
        if neighbours < 1:
            raise ValueError("neighbours: at least 1")
        self._base = w
        self.world = w
        self.neighbours = int(neighbours)
        self.action = action
        self.reward_fn = reward or default_rewards
        self.max_steps = max_steps
        self.margin = w.contact_margin if w.contact_margin is not None else 0.0
        self.possible_agents = [f"robot_{i}" for i in range(w.robots)]
        self.index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        lo, hi = _bounds(w, action, 1, max_speed, None, None)
        self._low, self._high = lo[0], hi[0]
        size = OWN_FEATURES + 4 * self.neighbours
        self._obs_spaces = {a: spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
                            for a in self.possible_agents}
        self._act_spaces = {a: spaces.Box(self._low.copy(), self._high.copy(), dtype=np.float64)
                            for a in self.possible_agents}
        self.sim: Optional[platoon.Simulation] = None
        self._ticks = 0
        self._resets = 0
        self._seed_base = w.seed
        self._episode = 0

    def observation_space(self, agent):
        return self._obs_spaces[agent]

    def action_space(self, agent):
        return self._act_spaces[agent]

    def _observe(self, s: dict) -> dict:
        k = self.neighbours
        out = {}
        for agent in self.agents:
            i = self.index[agent]
            gaps, mask = _neighbours(s["omega"], s["alive"], i, k)
            out[agent] = np.concatenate([
                s["positions"][i], s["velocities"][i], s["phi"][i],
                [s["omega"][i], s["omega_dot"][i], s["omega_hat"][i]], gaps, mask,
            ]).astype(np.float64)
        return out

    def _infos(self, s: dict) -> dict:
        out: dict[str, dict[str, Any]] = {}
        for agent in self.agents:
            info: dict[str, Any] = {"t": s["t"]}
            if "clearance" in s:
                info["clearance"] = float(s["clearance"][self.index[agent]])
            out[agent] = info
        return out

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._seed_base, self._episode = int(seed), 0
            self.world = self._base.with_seed(int(seed))
        elif self._resets == 0:
            self.world = self._base
        else:
            self._episode += 1
            self.world = self._base.with_seed(episode_seed(self._seed_base, self._episode))
        self._resets += 1
        self.sim = platoon.Simulation(self.world)
        self._ticks = 0
        s = self.sim.state()
        self.agents = [a for a in self.possible_agents if s["alive"][self.index[a]]]
        return self._observe(s), self._infos(s)

    def step(self, actions: dict):
        if self.sim is None:
            raise RuntimeError("call reset() first")
        acting = [a for a in self.agents if a in actions]
        if acting:
            rows = [np.clip(np.asarray(actions[a], dtype=np.float64).reshape(self._low.shape), self._low, self._high)
                    for a in acting]
            self.sim.set_commands([self.index[a] for a in acting], np.array(rows).tolist(), kind=self.action)
        self.sim.step()
        self._ticks += 1
        s = self.sim.state()
        touched = "clearance" in s and bool(np.any(s["clearance"] <= self.margin))
        stopped = self.sim.done and s["t"] < self.world.t_end - 1e-9
        ended = touched or stopped
        out_of_time = not ended and (self.sim.done or (self.max_steps is not None and self._ticks >= self.max_steps))
        obs = self._observe(s)
        rewards = {a: float(r) for a, r in self.reward_fn(s, self).items()}
        terminations = {a: bool(ended or not s["alive"][self.index[a]]) for a in self.agents}
        truncations = {a: bool(out_of_time) for a in self.agents}
        infos = self._infos(s)
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        return obs, rewards, terminations, truncations, infos

    def render(self):
        return None

    def close(self):
        self.sim = None
