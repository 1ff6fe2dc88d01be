"""What an environment is made of: the floor, the physics, the observation and action forms, the reward.

``EnvConfig`` and ``RewardParams`` are frozen parameter dataclasses (epso.params), so every
keyword a user passes to ``gymnasium.make("epso-sim/Warehouse-v0", ...)`` or
``sim.envs.parallel_env(...)`` is checked by the one validator with the one wording. The
reward's defaults are documented in docs/gymnasium.md "Reward".
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from epso.errors import ParameterError
from epso.params import param, with_overrides
from sim.estimation import ESTIMATORS
from sim.realism.presets import PRESETS

OBSERVATIONS = ("dict", "flat")
ACTIONS = ("wheels", "twist")


@dataclass(frozen=True)
class RewardParams:
    """Reward terms per learning robot and step (docs/gymnasium.md "Reward")."""

    progress: float = param(1.0, -1e6, 1e6)
    """Times the metres the robot came closer to its goal (straight line) this step."""
    collision: float = param(-10.0, -1e6, 1e6)
    """Once, on a touch with a shelf, a wall or another robot (the episode ends)."""
    time: float = param(-0.01, -1e6, 1e6)
    """Every step (a 25 Hz tick): urges the robot on."""
    goal: float = param(10.0, -1e6, 1e6)
    """Once, on coming within the goal tolerance of the goal (the episode ends)."""


@dataclass(frozen=True)
class EnvConfig:
    """One environment: floor, planner and avoidance of the robots that follow, forms of observation and action."""

    scenario: str = "thesis-env1"
    """A built-in name or a scenario file; ``reset(options={"family": ...})`` replaces it for an episode."""
    planner: str = "epso-safe"
    """Plans the paths the robots that do not learn follow (planned once per floor and seed, then cached)."""
    dynamics: str = "mujoco"
    """``mujoco`` or the ``kinematic`` twin (sim.backends)."""
    avoidance: str = "yield"
    """How the robots that follow avoid each other and the learners (sim.avoidance)."""
    observation: str = param("dict", choices=OBSERVATIONS)
    """``dict`` (ranges, goal, velocity) or ``flat`` (the same concatenated in one Box)."""
    action: str = param("wheels", choices=ACTIONS)
    """``wheels`` (left, right rad/s) or ``twist`` (v m/s, ω rad/s), each within the robot's limits."""
    learner: str = ""
    """The robot that learns in the single-robot env ('' : the scenario's first robot)."""
    time_limit_s: float = param(0.0, 0.0, 36_000.0)
    """Episode length in sim seconds (0: the trial's rule, 3 x the longest path at cruise speed, >= 10 s)."""
    family: str = ""
    """A generated family (epso.generate: warehouse, clutter, crossing, thesis-pairs) instead of ``scenario``."""
    floor_seed: int = param(0, 0, 2**31 - 1)
    """The floor seed of ``family`` for the env's own floor (``reset(options=...)`` may pick others)."""
    family_params: dict[str, Any] = field(default_factory=dict)
    """Parameters of the generated family, for the env's floor and the floors ``options`` pick (robots=8, ...)."""
    realism: str = param("", choices=PRESETS)
    """A realism preset (sim.realism: none, nominal, double, harsh; '' : the scenario's block, else none)."""
    localisation: str = param("", choices=ESTIMATORS)
    """The pose estimator (sim.estimation: truth, odometry, ekf, amcl; '' : the scenario's block, else truth)."""
    render_width: int = param(640, 16, 4096)
    """Width in pixels of ``render()``'s top-view image (``render_mode="rgb_array"``; height fitted to the floor)."""
    reward: RewardParams = field(default_factory=RewardParams)


FREE = ("scenario", "family", "planner", "dynamics", "avoidance", "learner")
"""Names checked by their own registries when the env is built (load_scenario, planners, backends, avoidance)."""

DEFAULTED = ("realism", "localisation")
"""Choices whose default '' (the scenario's own realism block) is not a registry name."""


def make_config(**kwargs: Any) -> EnvConfig:
    """EnvConfig from keyword arguments: its fields, ``reward={...}`` and ``family_params={...}``, each
    checked (ParameterError names ``env.<key>`` or ``env.reward.<key>``)."""
    reward = kwargs.pop("reward", None) or {}
    family = kwargs.pop("family_params", None) or {}
    if not isinstance(reward, dict) or not isinstance(family, dict):
        raise ParameterError("env.reward, env.family_params: must be mappings of name to value")
    for k in DEFAULTED:
        if kwargs.get(k) == "":
            del kwargs[k]  # '' is the default: the scenario's realism block
    free = {k: kwargs.pop(k) for k in FREE if k in kwargs}
    for k, v in free.items():
        if not isinstance(v, str):
            raise ParameterError(f"env.{k}: must be a name (got {v!r})")
    known = [k for k in EnvConfig.__dataclass_fields__ if k not in ("reward", "family_params")]
    bad = [k for k in kwargs if k not in known]
    if bad:
        raise ParameterError(f"env.{bad[0]}: unknown environment parameter (known: {', '.join(known)}, "
                             "reward, family_params)")
    base = replace(EnvConfig(), **free, family_params=dict(family))
    numeric = replace(base, reward=RewardParams())
    cfg = with_overrides(numeric, kwargs, "env.", skip_unknown=False) if kwargs else numeric
    return replace(cfg, reward=with_overrides(RewardParams(), reward, "env.reward."))
