"""What besides the plan decides a trial, declared once with epso.params and checked by its one validator.

``TrialSettings`` is a frozen dataclass of ``epso.params.param`` fields (bounds, registry choices,
help), so ``run_trial``'s arguments, a sweep's ``trial.K`` values and any future scenario block
are validated by ``epso.params.with_overrides`` with one wording.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from epso.errors import ParameterError
from epso.params import param, with_overrides
from sim.avoidance import MODES, AvoidanceParams
from sim.backends import BACKENDS
from sim.control.pursuit import PursuitParams
from sim.execution.context import Delays
from sim.scene.build import DEFAULT_TIMESTEP, MAX_TIMESTEP, MIN_TIMESTEP

MAX_TIME_LIMIT_S = 36_000.0
"""Longest trial accepted (10 sim-hours); the per-tick buffers grow with the ticks run, up to it."""


@dataclass(frozen=True)
class TrialSettings:
    """Everything besides the plan that decides a trial (stored in the result's parameters)."""

    dynamics: str = param("mujoco", choices=BACKENDS, help="physics backend (sim.backends)")
    avoidance: str = param("yield", choices=MODES, help="reactive avoidance mode (sim.avoidance)")
    control_rate_hz: float = param(25.0, 1.0, 500.0, help="control ticks per simulated second")
    """Nav2's controller default is 20 Hz; 25 Hz keeps the loop well under the physics cost."""
    timestep_s: float = param(DEFAULT_TIMESTEP, MIN_TIMESTEP, MAX_TIMESTEP, help="MuJoCo step (s) of a stable robot")
    """MuJoCo step; chosen by scripts/studies/timestep_study.py (docs/trials.md "Timestep")."""
    time_limit_s: float | None = param(None, 0.01, MAX_TIME_LIMIT_S, help="simulated seconds before a timeout")
    """None: 3 x the longest path at cruise speed (at least 10 s)."""
    stuck_time_s: float = param(20.0, 0.01, MAX_TIME_LIMIT_S, help="seconds without progress that make a robot stuck")
    progress_epsilon_m: float = param(0.1, 0.0, 10.0, help="least progress (m) that counts as moving")
    goal_tolerance_m: float = param(0.5, 0.01, 10.0, help="a robot stopped this close to its goal has reached it")
    """A robot has reached its goal when it stops within this distance of it."""
    drive_anyway: bool = param(False, help="drive robots whose plan does not reach the goal")
    """Drive robots whose plan does not reach the goal (default: they stay put, status plan_failed)."""


TRIAL_KEYS = {"time_limit": "time_limit_s", "control_rate_hz": "control_rate_hz", "stuck_time_s": "stuck_time_s"}
"""``trial.K`` keys a sweep may set -> the TrialSettings field each sets."""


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


def split_trial_params(params: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the other keys, TrialSettings fields) of flat ``--param`` keys: each ``trial.K`` is checked as a
    sweep's is (``check_trial_param``) and named by the field it sets (``trial.time_limit``: ``time_limit_s``)."""
    rest = {k: v for k, v in params.items() if not k.startswith("trial.")}
    trial = {}
    for name, value in params.items():
        if name.startswith("trial."):
            check_trial_param(name[len("trial."):], value, name)
            trial[TRIAL_KEYS[name[len("trial."):]]] = value
    return rest, trial


@dataclass(frozen=True)
class RunSettings:
    """Everything ``run_trial`` is run with besides scenario, planner, seed, plan and observer.

    ``trial`` is the loop's TrialSettings (stored as the result's ``parameters.trial``); the rest
    choose the stages: planner overrides, controller and avoidance parameters, space-time
    coordination, the executor of a timed plan and its delays, and the realism of the robot.
    Build one with ``run_settings(**flat)``; dm_control's ``Environment(physics, task, ...)``
    and playground's ``load(name, config)`` take their configuration the same way.
    """

    trial: TrialSettings = field(default_factory=TrialSettings)
    planner: Mapping[str, Any] = field(default_factory=dict)
    """Planner overrides (``epso.planners.plan(..., **planner)``; the planner validates them)."""
    pursuit: PursuitParams | None = None
    """None: the robot's cruise and top speed with PursuitParams' defaults."""
    avoidance_params: AvoidanceParams | None = None
    """None: AvoidanceParams' defaults (the mode is ``trial.avoidance``)."""
    coordination: str = "none"
    """``priority`` times the plan in space-time first (sim.trial.coordination)."""
    priority: str = "scenario"
    """Planning order of the coordination (epso.coordination.PRIORITIES)."""
    execution: str = "auto"
    """Executor of a timed plan (sim.execution: auto, adg, clock)."""
    delays: Delays | None = None
    """Injected delays of a timed plan (sim.execution.Delays)."""
    realism: str | None = None
    """Realism preset (sim.realism; None: the scenario's ``realism:`` block, else the perfect robot)."""
    localisation: str | None = None
    """Localisation estimator (None: the scenario's, else ground truth)."""
    realism_params: Mapping[str, Any] | None = None
    """Realism overrides (the ``realism.K`` of ``--param``)."""


_TRIAL_FIELDS = tuple(f.name for f in fields(TrialSettings))
_RUN_FIELDS = tuple(f.name for f in fields(RunSettings) if f.name != "trial")


def run_settings(**values: Any) -> RunSettings:
    """RunSettings from flat keys: TrialSettings fields checked by their one validator, the other
    RunSettings fields as given (None: the default); ParameterError naming an unknown key."""
    given = {k: v for k, v in values.items() if v is not None}  # None: the default (all of them are)
    trial = {k: v for k, v in given.items() if k in _TRIAL_FIELDS}
    rest = {k: v for k, v in given.items() if k not in _TRIAL_FIELDS}
    for key, value in values.items():
        if key not in _TRIAL_FIELDS and key not in _RUN_FIELDS:
            known = ", ".join((*_TRIAL_FIELDS, *_RUN_FIELDS))
            raise ParameterError(f"{key}: unknown parameter (got {value!r}; known: {known})")
    return RunSettings(trial=check_settings(**trial), **rest)
