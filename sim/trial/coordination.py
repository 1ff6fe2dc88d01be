"""Planned coordination in a trial: time the plan in space-time before driving, choose the
tracker that follows the timing, and turn a coordination failure into ``plan_failed``.

``--coordination priority`` runs epso.coordination on the planners' paths; a plan that is
already coordinated (its robots carry ``timing``, e.g. a sweep timed it) is tracked with its
timing whatever ``coordination`` says. When coordination fails (a deadlock), no robot moves:
each tracks its own start, and the trial ends ``plan_failed`` with the message naming the
robots in conflict.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from epso.errors import ParameterError
from epso.registry import unknown_name
from epso.scenario.model import Scenario
from sim.control.pursuit import PursuitParams
from sim.control.tracker import Tracker, make_tracker
from sim.execution import EXECUTIONS, ExecutionContext
from sim.trial.tracks import Tracks

COORDINATION = ("none", "priority")


def check_coordination(coordination: str, priority: str) -> None:
    """InputError naming a bad ``coordination`` or ``priority``."""
    if coordination not in COORDINATION:
        raise unknown_name("coordination", coordination, COORDINATION)
    if priority == "scenario":  # the default: known without loading epso.coordination (a fresh trial's start-up)
        return
    from epso.coordination import PRIORITIES

    if priority not in PRIORITIES:
        raise unknown_name("priority", priority, PRIORITIES)


def coordinate_tracks(scenario: Scenario, tracks: Tracks, coordination: str, priority: str) -> Tracks:
    """The tracks with the plan timed in space-time (``priority``), else unchanged. A plan
    whose paths do not all reach their goals is left as it is: the trial says ``plan_failed``
    for the planner's reason, not for a conflict at a goal the path never reaches."""
    if coordination == "none" or any(tracks.plan_failed):
        return tracks
    if tracks.plan is None:
        raise ParameterError("coordination: needs a planned trial (not explicit paths)")
    from epso.coordination.plans import coordinate_plan

    plan, c = coordinate_plan(scenario, tracks.plan, priority=priority)
    return replace(tracks, paths=[np.asarray(r.path, dtype=float) for r in plan.robots],
                   planner_parameters=dict(plan.parameters), plan=plan,
                   planning_time_s=tracks.planning_time_s + c.planning_time_s,
                   plan_dicts=[r.to_dict() for r in plan.robots])  # the result's plans carry the timing


def coordination_failure(tracks: Tracks) -> str | None:
    """The coordination's failure message when the plan says it could not be coordinated."""
    coord = (tracks.planner_parameters or {}).get("coordination")
    if isinstance(coord, dict) and not coord.get("ok", True):
        return str(coord.get("message") or "coordination failed")
    return None


def hold_at_start(scenario: Scenario, tracks: Tracks) -> Tracks:
    """Tracks for a plan that cannot be executed: every robot's path is its start; all plan_failed."""
    starts = [np.array([r.start], dtype=float) for r in scenario.robots]
    return replace(tracks, paths=starts, plan_failed=[True] * len(starts))


def timings(tracks: Tracks) -> list[Any] | None:
    """Each robot's plan timing, or None when the plan is not timed."""
    plan = tracks.plan
    if plan is None or not plan.robots or any(getattr(r, "timing", None) is None for r in plan.robots):
        return None
    return [r.timing for r in plan.robots]


def make_executor(pp: PursuitParams, tracks: Tracks, dt: float,
                  ctx: ExecutionContext | None = None) -> tuple[Tracker, dict[str, Any]]:
    """Pure pursuit, or the executor of a timed plan (sim.execution: ``auto`` is the ADG for a grid
    plan and the clock for any other, so --coordination priority runs as before); plus its parameters."""
    ctx = ctx or ExecutionContext(mode="auto")
    mode = execution_mode(tracks, ctx)
    if mode is None or (mode == "clock" and not ctx.delays.active and ctx.mode == "auto"):
        return make_tracker(pp, tracks.paths, timings(tracks), dt)
    return EXECUTIONS.get(mode)(pp, tracks, dt, replace(ctx, mode=mode))


def execution_mode(tracks: Tracks, ctx: ExecutionContext) -> str | None:
    """The executor a trial's plan runs with: None for an untimed plan; ``auto`` is adg for a grid plan."""
    if timings(tracks) is None:
        return None
    if ctx.mode != "auto":
        return ctx.mode
    return "adg" if tracks.plan.parameters.get("step_s") is not None else "clock"


def timed_time_limit(tracks: Tracks, default: float) -> float:
    """A time limit that leaves a timed plan room: at least 1.5 x its makespan + 20 s; a grid plan
    (its steps are cells, each a stop, a turn in place and a drive) also GRID_STEP_S per step + 60 s."""
    times = timings(tracks)
    if times is None:
        return default
    limit = max(default, 1.5 * max(float(t[-1]) for t in times) + 20.0)
    step = tracks.plan.parameters.get("step_s")
    if step is not None:
        steps = max(len(t) for t in times)
        limit = max(limit, GRID_STEP_S * steps + 60.0)
    return limit


GRID_STEP_S = 5.0
"""Sim seconds allowed per grid-plan step (a 1 m cell driven from a stop plus a quarter turn: ~3.5 s)."""
