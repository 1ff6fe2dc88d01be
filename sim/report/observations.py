"""Stored trials as per-robot observations in cells (scenario × planner × layer × parameters).

A trial gives one drive observation per robot in its dynamics' layer (kinematic or physics)
and, once per planning seed, one plan observation per robot in the ``planned`` layer (the
kinematic and MuJoCo trials of a seed share the plan). Each observation says whether the robot
counts as a success there (plan: collision-free and at the goal; drive: arrived) and carries
only the metric values that may be used (metrics.py says which).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.report.load import StoredTrial
from sim.report.metrics import BY_NAME, DYNAMICS_LAYER, drive_values, plan_record, plan_values
from sim.sweep.schema import PLAN_ONLY  # a sweep's dynamics: plan trials plan without driving

UNCHECKED = "plan validity not stored"
"""Flag of a plan observation from a result without the robot's plan record (counted, unverified)."""


@dataclass(frozen=True, order=True)
class Cell:
    """What a group of replicates shares: everything in a spec except the seeds."""

    layer: str
    scenario: str
    planner: str
    avoidance: str
    coordination: str
    params: tuple[tuple[str, str], ...]
    block: str

    def context(self) -> tuple:
        """The cell without its planner: two planners are compared within one context."""
        return (self.layer, self.scenario, self.avoidance, self.coordination, self.params, self.block)

    def params_label(self) -> str:
        """``k=v, ...`` of the non-default parameters, or ``defaults``."""
        return ", ".join(f"{k}={v}" for k, v in self.params) or "defaults"


@dataclass(frozen=True)
class RobotObservation:
    """One robot of one replicate (floor seed, seed) in a cell."""

    cell: Cell
    unit: tuple[int, int]
    robot: str
    ok: bool
    flag: str
    values: Mapping[str, float]


@dataclass(frozen=True)
class ReplicateOutcome:
    """One replicate of a cell: its status and each robot's success there."""

    cell: Cell
    unit: tuple[int, int]
    status: str
    robots: tuple[tuple[str, bool], ...]


def scenario_label(spec: Mapping[str, Any]) -> str:
    """A built-in name, a path's stem, or ``family(params)`` for generated floors."""
    if spec.get("family"):
        fp = spec.get("family_params") or {}
        inner = ",".join(f"{k}={fp[k]}" for k in sorted(fp))
        return f"{spec['family']}({inner})" if inner else str(spec["family"])
    s = str(spec.get("scenario") or "?")
    return Path(s).stem if s.endswith((".yaml", ".yml")) else s


def cell_of(spec: Mapping[str, Any], layer: str) -> Cell:
    """The cell of a spec in a layer; the planned layer keeps only planner parameters."""
    params = spec.get("params") or {}
    keep = {k: v for k, v in params.items() if layer != "planned" or str(k).startswith("planner.")}
    planned = layer == "planned"
    return Cell(
        layer=layer, scenario=scenario_label(spec), planner=str(spec.get("planner")),
        avoidance="-" if planned else str(spec.get("avoidance", "-")),
        coordination=str(spec.get("coordination", "none")),
        params=tuple(sorted((str(k), json.dumps(v)) for k, v in keep.items())),
        block=str(spec.get("block") or ""),
    )


def unit_of(spec: Mapping[str, Any]) -> tuple[int, int]:
    """The replicate: (floor seed or -1, planner/trial seed)."""
    fs = spec.get("floor_seed")
    return (-1 if fs is None else int(fs), int(spec.get("seed", 0)))


def layer_of(spec: Mapping[str, Any]) -> str:
    """kinematic or physics, from the spec's dynamics."""
    return DYNAMICS_LAYER.get(str(spec.get("dynamics", "mujoco")), str(spec.get("dynamics")))


def _plan_ok(robot: Mapping[str, Any]) -> tuple[bool, str]:
    """Whether a robot's plan counts (collision-free and at the goal) and the flag when not."""
    plan = plan_record(robot)
    if "reached_goal" not in plan or "collision_free" not in plan:  # none stored, or explicit paths only
        return True, UNCHECKED
    if not plan.get("reached_goal", False):
        return False, "plan ends short of the goal"
    if not plan.get("collision_free", False):
        return False, "plan not collision-free"
    return True, ""


def _drive_ok(robot: Mapping[str, Any]) -> tuple[bool, str]:
    """Whether a robot arrived *clean* (``reached_clean``: at its goal without touching a shelf or another
    robot), and why not as the flag: a robot that touched something is not a clean arrival in any claim."""
    if not robot.get("reached"):
        return False, str(robot.get("status") or "did not arrive")
    shelf, other = int(robot.get("shelf_contacts") or 0), int(robot.get("robot_contacts") or 0)
    if shelf or other:
        return False, f"reached with contacts (shelf {shelf}, robot {other}): not reached_clean"
    return True, ""


def trial_observations(t: StoredTrial, layer: str) -> tuple[ReplicateOutcome, list[RobotObservation]]:
    """The outcome and per-robot observations of one stored trial in ``layer``."""
    cell, unit = cell_of(t.spec, layer), unit_of(t.spec)
    if t.result is None:
        return ReplicateOutcome(cell, unit, "error", ()), []
    obs, robots = [], []
    for r in t.result.get("robots", []):
        if layer == "planned":
            ok, flag = _plan_ok(r)
            values = {k: v for k, v in plan_values(r, t.result).items() if ok or not BY_NAME[k].success_only}
        else:
            ok, flag = _drive_ok(r)
            values = drive_values(r, ok, t.result)
        name = str(r.get("name"))
        obs.append(RobotObservation(cell, unit, name, ok, flag, values))
        robots.append((name, ok))
    if layer == "planned":
        status = "success" if all(ok for _, ok in robots) else "plan_failed"
    else:
        status = t.status
    return ReplicateOutcome(cell, unit, status, tuple(robots)), obs


def collect(trials: Iterable[StoredTrial]) -> tuple[list[ReplicateOutcome], list[RobotObservation]]:
    """Outcomes and observations of every trial in every layer it belongs to. Plans count once
    per seed: the trials of a seed share one plan; a trial with a result is preferred over an
    error, and one with stored plan records (checkable) over one without."""
    outcomes: list[ReplicateOutcome] = []
    observations: list[RobotObservation] = []
    planned: dict[tuple, tuple[tuple[bool, bool], ReplicateOutcome, list[RobotObservation]]] = {}
    for t in trials:
        plan_only = str(t.spec.get("dynamics")) == PLAN_ONLY
        if not plan_only:
            o, obs = trial_observations(t, layer_of(t.spec))
            outcomes.append(o)
            observations.extend(obs)
        if t.result is None and not plan_only:
            continue
        po, pobs = trial_observations(t, "planned")
        rank = (t.result is not None, t.result is not None and all(o.flag != UNCHECKED for o in pobs))
        prev = planned.get((po.cell, po.unit))
        if prev is None or rank > prev[0]:  # a stored plan beats an error, a checkable one beats both
            planned[(po.cell, po.unit)] = (rank, po, pobs)
    for _, po, pobs in planned.values():
        outcomes.append(po)
        observations.extend(pobs)
    return outcomes, observations
