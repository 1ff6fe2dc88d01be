"""``epso-sim/Warehouse-v0``: one robot learns to drive to its goal; the others follow their plans.

A ``gymnasium.Env`` over sim.envs.fleet.Fleet: the same scene, physics backend, tracker,
avoidance and monitor a trial runs. ``reset(seed=s)`` makes episode s (the followers' plans and
the avoidance's random stream come from s), so two resets with one seed give the same episode;
``options`` picks a generated floor (``family``, ``floor_seed``, ``family_params``), a scenario,
or a ``plan_seed``. Terminated on the goal, a collision or a physics failure; truncated at the
time limit.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from epso.registry import unknown_name
from sim.envs.config import EnvConfig, make_config
from sim.envs.fleet import Fleet
from sim.envs.render import RENDER_MODES, EnvRenderer, FleetRendering, check_render_mode
from sim.envs.spaces import observe, reward, spaces_for, step_info

SEED_RANGE = 2**31
"""A reset without a seed draws the episode's seed from the env's np_random in [0, SEED_RANGE)."""


class WarehouseEnv(FleetRendering, gym.Env):
    """One learning robot (``learner``, default the first) among planned, avoiding followers."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 25}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.cfg: EnvConfig = make_config(**kwargs)
        self.fleet = Fleet(self.cfg)
        self.observation_space, self.action_space = spaces_for(self.fleet, self.cfg)
        self._renderer = EnvRenderer(self.cfg.render_width)
        self.seed_used: int | None = None
        self._index = 0

    def _learner(self) -> int:
        """Index of the learning robot on the episode's floor."""
        names = [r.name for r in self.fleet.scenario.robots]
        if not self.cfg.learner:
            return 0
        if self.cfg.learner not in names:
            raise unknown_name("env.learner", self.cfg.learner, names)
        return names.index(self.cfg.learner)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Episode ``seed`` (None: drawn from np_random) on the floor ``options`` pick; returns (obs, info)."""
        super().reset(seed=seed)
        episode = int(seed) if seed is not None else int(self.np_random.integers(SEED_RANGE))
        self.fleet.scenario = self.fleet.floor(episode, options)
        self._index = self._learner()
        self.fleet.reset(episode, options, [self._index], self.fleet.scenario)
        self.seed_used = episode
        info = {**step_info(self.fleet, self._index), "scenario": self.fleet.scenario.name, "seed": episode}
        return observe(self.fleet, self._index, self.cfg.observation), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One 25 Hz control tick with the learner's action; (obs, reward, terminated, truncated, info)."""
        f, i = self.fleet, self._index
        before = float(f.distance[i])
        f.step(f.wheels(np.asarray(action, dtype=float), self.cfg.action))
        reached, collided = bool(f.reached[i]), bool(f.collided[i])
        r = reward(self.cfg.reward, before, float(f.distance[i]), reached, collided)
        terminated = reached or collided or f.failure is not None
        truncated = not terminated and f.timed_out
        return observe(f, i, self.cfg.observation), r, terminated, truncated, step_info(f, i)

    def close(self) -> None:
        """Free the renderer's GL context (the MuJoCo data is garbage-collected)."""
        self._renderer.close()
        super().close()
