"""What besides the plan decides a trial, checked once: dynamics, avoidance, rates, limits."""

from __future__ import annotations

import math
from dataclasses import dataclass

from epso.errors import ParameterError
from sim.avoidance import check_avoidance
from sim.backends import backend_names
from sim.scene.build import DEFAULT_TIMESTEP, MAX_TIMESTEP

MAX_TIME_LIMIT_S = 36_000.0
"""Longest trial accepted (10 sim-hours): buffers are preallocated for the whole limit."""


@dataclass(frozen=True)
class TrialSettings:
    """Everything besides the plan that decides a trial (stored in the result's parameters)."""

    dynamics: str = "mujoco"
    avoidance: str = "yield"
    control_rate_hz: float = 25.0
    """Nav2's controller default is 20 Hz; 25 Hz keeps the loop well under the physics cost."""
    timestep_s: float = DEFAULT_TIMESTEP
    """MuJoCo step; chosen by scripts/timestep_study.py (docs/trials.md "Timestep")."""
    time_limit_s: float | None = None
    """None: 3 x the longest path at cruise speed (at least 10 s)."""
    stuck_time_s: float = 20.0
    progress_epsilon_m: float = 0.1
    goal_tolerance_m: float = 0.5
    """A robot has reached its goal when it stops within this distance of it."""
    drive_anyway: bool = False
    """Drive robots whose plan does not reach the goal (default: they stay put, status plan_failed)."""


def check_settings(  # noqa: PLR0913
    dynamics: str, avoidance: str, time_limit: float | None, rate: float, stuck: float, drive_anyway: bool = False,
    timestep: float = DEFAULT_TIMESTEP,
) -> TrialSettings:
    """TrialSettings from run_trial's arguments; InputError naming the first bad one."""
    names = backend_names()
    if dynamics not in names:
        raise ParameterError(f"dynamics: must be one of {', '.join(names)} (got {dynamics!r})")
    check_avoidance(avoidance)
    if time_limit is not None and not (math.isfinite(time_limit) and 0 < time_limit <= MAX_TIME_LIMIT_S):
        raise ParameterError(
            f"time_limit: must be a positive number of seconds up to {MAX_TIME_LIMIT_S:g} (got {time_limit!r})"
        )
    if not (1.0 <= rate <= 500.0):
        raise ParameterError(f"control_rate_hz: must be between 1 and 500 (got {rate!r})")
    if not stuck > 0:
        raise ParameterError(f"stuck_time_s: must be positive (got {stuck!r})")
    if not (isinstance(timestep, (int, float)) and 0 < timestep <= MAX_TIMESTEP):
        raise ParameterError(f"timestep_s: must be in (0, {MAX_TIMESTEP:g}] s for a stable robot (got {timestep!r})")
    return TrialSettings(dynamics=dynamics, avoidance=avoidance, control_rate_hz=float(rate),
                         timestep_s=float(timestep), time_limit_s=time_limit, stuck_time_s=float(stuck),
                         drive_anyway=bool(drive_anyway))
