"""``sim.envs.parallel_env(...)``: a PettingZoo ``ParallelEnv``, one agent per robot, all learning.

The same Fleet (the trial's stages) as the single-robot env, every robot's wheels set by its
agent. An agent is done on its goal or a collision (it then stands still and leaves ``agents``);
every agent is truncated at the time limit. Rewards and spaces as docs/gymnasium.md says.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sim.envs.config import make_config
from sim.envs.fleet import Fleet
from sim.envs.render import RENDER_MODES, EnvRenderer, FleetRendering, check_render_mode
from sim.envs.single import SEED_RANGE
from sim.envs.spaces import observe, reward, spaces_for, step_info


class FleetParallelEnv(FleetRendering, ParallelEnv):
    """Every robot of the floor is an agent named after its robot."""

    metadata = {"name": "epso_sim_fleet_v0", "render_modes": list(RENDER_MODES), "render_fps": 25,
                "is_parallelizable": True}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.cfg = make_config(**kwargs)
        self.fleet = Fleet(self.cfg)
        self.possible_agents = [r.name for r in self.fleet.scenario.robots]
        self.agents: list[str] = []
        self._obs_space, self._act_space = spaces_for(self.fleet, self.cfg)
        self._rng = np.random.default_rng()
        self._renderer = EnvRenderer(self.cfg.render_width)

    def observation_space(self, agent: str) -> spaces.Space:
        """The one observation space object every agent shares (PettingZoo wants the same object each call)."""
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        """The one action space object every agent shares."""
        return self._act_space

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        """Episode ``seed`` (None: drawn from the env's generator) on the floor ``options`` pick."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        episode = int(seed) if seed is not None else int(self._rng.integers(SEED_RANGE))
        f = self.fleet
        f.reset(episode, options, None)
        names = [r.name for r in f.scenario.robots]
        if names != self.possible_agents:
            from epso.errors import ParameterError

            raise ParameterError(f"options: floor {f.scenario.name} has robots {', '.join(names)}; the env's agents "
                                 f"are {', '.join(self.possible_agents)}")
        self.agents = list(self.possible_agents)
        self._done = np.zeros(len(names), bool)
        obs = {a: observe(f, i, self.cfg.observation) for i, a in enumerate(self.agents)}
        return obs, {a: {**step_info(f, i), "seed": episode} for i, a in enumerate(self.agents)}

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One tick with every live agent's action (missing ones: stand still); done agents leave ``agents``."""
        f, names = self.fleet, self.possible_agents
        acts = np.zeros((len(names), 2))
        for i, a in enumerate(names):
            if a in actions and not self._done[i]:
                acts[i] = np.asarray(actions[a], dtype=float)
        before = f.distance.copy()
        f.step(f.wheels(acts, self.cfg.action), self._done.copy())
        out: tuple[dict, dict, dict, dict, dict] = ({}, {}, {}, {}, {})
        timed_out = f.timed_out
        for i, a in enumerate(names):
            if self._done[i]:
                continue
            reached, collided = bool(f.reached[i]), bool(f.collided[i])
            term = reached or collided or f.failure is not None
            out[0][a] = observe(f, i, self.cfg.observation)
            out[1][a] = reward(self.cfg.reward, float(before[i]), float(f.distance[i]), reached, collided)
            out[2][a], out[3][a] = term, not term and timed_out
            out[4][a] = step_info(f, i)
            self._done[i] = term or timed_out
        self.agents = [a for i, a in enumerate(names) if not self._done[i]]
        return out

    def close(self) -> None:
        """Free the renderer's GL context; the episode ends (the MuJoCo data is garbage-collected)."""
        self._renderer.close()
        self.agents = []


def parallel_env(render_mode: str | None = None, **kwargs: Any) -> FleetParallelEnv:
    """A PettingZoo ParallelEnv, one agent per robot (the keywords of docs/gymnasium.md)."""
    return FleetParallelEnv(render_mode=render_mode, **kwargs)
