"""Observation and action spaces of one learning robot, and its observation and reward from the fleet's state.

Observation (``dict``): ``ranges`` (K,) rangefinder readings from the chassis rim in metres, the
ray range where nothing is within range; ``goal`` (2,) the goal in the robot frame (x ahead, y
left), metres; ``velocity`` (2,) forward speed m/s and yaw rate rad/s. ``flat`` concatenates the
same in that order. With realism (EnvConfig ``realism``/``localisation``) ``ranges`` are the
measured (noisy) readings and ``pose_estimate`` (3,) is the estimator's world-frame x, y (m) and yaw
(rad, wrapped to ±π), last in the flat Box; ``goal`` and ``velocity`` stay the truth's. Actions:
``wheels`` (left, right) rad/s or ``twist`` (v, ω), each within the robot model's limits (docs/gymnasium.md).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from sim.envs.config import EnvConfig, RewardParams
from sim.envs.fleet import Fleet, Limits

VELOCITY_MARGIN = 2.0
"""Velocity bounds are this many times the robot's limits (MuJoCo's measured speed can overshoot a little)."""


def observation_space(lim: Limits, form: str, estimate: bool = False) -> spaces.Space:
    """The Dict (or flat Box) space of one robot's observation (``estimate``: with ``pose_estimate``)."""
    parts = {
        "ranges": spaces.Box(0.0, lim.ray_range, (lim.n_rays,), np.float32),
        "goal": spaces.Box(-lim.goal_bound, lim.goal_bound, (2,), np.float32),
        "velocity": spaces.Box(-VELOCITY_MARGIN * np.array([lim.max_speed, lim.max_omega], np.float32),
                               VELOCITY_MARGIN * np.array([lim.max_speed, lim.max_omega], np.float32), (2,),
                               np.float32),
    }
    if estimate:
        bound = np.array([lim.goal_bound, lim.goal_bound, np.pi], np.float32)
        parts["pose_estimate"] = spaces.Box(-bound, bound, (3,), np.float32)
    if form == "dict":
        return spaces.Dict(parts)
    low = np.concatenate([p.low for p in parts.values()])
    high = np.concatenate([p.high for p in parts.values()])
    return spaces.Box(low, high, dtype=np.float32)


def action_space(lim: Limits, form: str) -> spaces.Box:
    """Wheel speeds (left, right) in ±max_wheel_speed, or (v, ω) in ±(max_speed, max yaw rate)."""
    hi = np.array([lim.max_wheel] * 2 if form == "wheels" else [lim.max_speed, lim.max_omega], np.float32)
    return spaces.Box(-hi, hi, dtype=np.float32)


def observe(fleet: Fleet, i: int, form: str) -> dict[str, np.ndarray] | np.ndarray:
    """Robot ``i``'s observation now, clipped into its space."""
    lim, o = fleet.limits, fleet.obs
    rays = fleet.seen.rays[i]  # as measured (the exact ones without realism)
    ranges = np.where(rays < 0, lim.ray_range, np.minimum(rays, lim.ray_range)).astype(np.float32)
    x, y, yaw = o.pose[i]
    dx, dy = fleet.goals[i, 0] - x, fleet.goals[i, 1] - y
    c, s = np.cos(yaw), np.sin(yaw)
    goal = np.clip([c * dx + s * dy, -s * dx + c * dy], -lim.goal_bound, lim.goal_bound).astype(np.float32)
    vmax = VELOCITY_MARGIN * np.array([lim.max_speed, lim.max_omega])
    velocity = np.clip([o.speed[i], fleet.omega[i]], -vmax, vmax).astype(np.float32)
    parts = {"ranges": ranges, "goal": goal, "velocity": velocity}
    if fleet.estimates:
        ex, ey, eyaw = fleet.seen.pose[i]
        parts["pose_estimate"] = np.clip([ex, ey, np.angle(np.exp(1j * eyaw))], -lim.goal_bound,
                                         lim.goal_bound).astype(np.float32)
    if form == "dict":
        return parts
    return np.concatenate(list(parts.values()))


def reward(r: RewardParams, before: float, after: float, reached: bool, collided: bool) -> float:
    """One robot's reward for a step: progress towards the goal, the time cost, and the one-off terms."""
    return float(r.progress * (before - after) + r.time + (r.collision if collided else 0.0)
                 + (r.goal if reached else 0.0))


def step_info(fleet: Fleet, i: int) -> dict[str, float | bool | str | None]:
    """What ``info`` says about robot ``i`` after a step."""
    return {"distance_m": float(fleet.distance[i]), "reached": bool(fleet.reached[i]),
            "collision": bool(fleet.collided[i]), "sim_time_s": fleet.sim_time, "failure": fleet.failure}


def spaces_for(fleet: Fleet, cfg: EnvConfig) -> tuple[spaces.Space, spaces.Box]:
    """The observation and action spaces of every learning robot (the same for all)."""
    return observation_space(fleet.limits, cfg.observation, fleet.estimates), action_space(fleet.limits, cfg.action)
