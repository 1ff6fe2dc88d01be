"""What besides the plan decides a trial, declared once with epso.params and checked by its one validator.

``TrialSettings`` is a frozen dataclass of ``epso.params.param`` fields (bounds, registry choices,
help), so ``run_trial``'s arguments, a sweep's ``trial.K`` values and any future scenario block
are validated by ``epso.params.with_overrides`` with one wording.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from epso.errors import ParameterError
from epso.params import param, with_overrides
from sim.avoidance import MODES
from sim.backends import BACKENDS
from sim.scene.build import DEFAULT_TIMESTEP, MAX_TIMESTEP

MAX_TIME_LIMIT_S = 36_000.0
"""Longest trial accepted (10 sim-hours): buffers are preallocated for the whole limit."""


@dataclass(frozen=True)
class TrialSettings:
    """Everything besides the plan that decides a trial (stored in the result's parameters)."""

    dynamics: str = param("mujoco", choices=BACKENDS, help="physics backend (sim.backends)")
    avoidance: str = param("yield", choices=MODES, help="reactive avoidance mode (sim.avoidance)")
    control_rate_hz: float = param(25.0, 1.0, 500.0, help="control ticks per simulated second")
    """Nav2's controller default is 20 Hz; 25 Hz keeps the loop well under the physics cost."""
    timestep_s: float = param(DEFAULT_TIMESTEP, 1e-4, MAX_TIMESTEP, help="MuJoCo step (s) of a stable robot")
    """MuJoCo step; chosen by scripts/timestep_study.py (docs/trials.md "Timestep")."""
    time_limit_s: float | None = param(None, 0.01, MAX_TIME_LIMIT_S, help="simulated seconds before a timeout")
    """None: 3 x the longest path at cruise speed (at least 10 s)."""
    stuck_time_s: float = param(20.0, 0.01, MAX_TIME_LIMIT_S, help="seconds without progress that make a robot stuck")
    progress_epsilon_m: float = param(0.1, 0.0, 10.0, help="least progress (m) that counts as moving")
    goal_tolerance_m: float = param(0.5, 0.01, 10.0, help="a robot stopped this close to its goal has reached it")
    """A robot has reached its goal when it stops within this distance of it."""
    drive_anyway: bool = param(False, help="drive robots whose plan does not reach the goal")
    """Drive robots whose plan does not reach the goal (default: they stay put, status plan_failed)."""


TRIAL_KEYS = {"time_limit": "time_limit_s", "control_rate_hz": "control_rate_hz", "stuck_time_s": "stuck_time_s"}
"""``trial.K`` keys a sweep may set (run_trial's keyword names) -> the TrialSettings field each sets."""


def check_settings(**values: Any) -> TrialSettings:
    """TrialSettings with ``values`` (field names) applied; ParameterError naming the first bad one."""
    return with_overrides(TrialSettings(), values)


def check_trial_param(key: str, value: Any, where: str) -> None:
    """One ``trial.K`` value of a sweep, checked by the same validator; ParameterError at ``where`` otherwise."""
    if key not in TRIAL_KEYS:
        raise ParameterError(f"{where}: unknown parameter (use planner.K or trial.K with K in {', '.join(TRIAL_KEYS)})")
    try:
        with_overrides(TrialSettings(), {TRIAL_KEYS[key]: value})
    except ParameterError as exc:
        raise ParameterError(f"{where}: {str(exc).partition(': ')[2]}") from None
