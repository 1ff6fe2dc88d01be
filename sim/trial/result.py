"""The result of a trial: per-robot and per-trial values, their JSON form, writing and reading.

``TrialResult.to_dict()`` is the result-JSON contract of docs/trials.md and ``planned_result``
the same contract for a plan-only trial (dynamics ``plan``: no driving, the robots' plan numbers
only); both share ``result_header``. ``write_result`` writes a result atomically; ``load_result``
reads a result file back (also older ones, which get a per-robot status derived from their numbers).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from epso.versions import dependency_versions

if TYPE_CHECKING:
    from epso.planners.result import Plan

SCHEMA = 1
STATUSES = ("success", "collision", "timeout", "stuck", "unstable", "plan_failed")
ROBOT_STATUSES = ("success", "collision", "stuck", "plan_failed", "timeout", "unstable")
"""A robot's own status; ``unstable`` only when the trial went unstable before the robot was done."""
EVENT_KINDS = ("avoid_on", "avoid_off", "contact", "stop", "goal")
PLAN_ONLY = "plan"
"""The ``dynamics`` of a plan-only trial (a sweep's ``dynamics: plan``): planned, never driven."""


def plain_copy(value: Any) -> Any:
    """A copy of nested dicts, lists and tuples (what ``asdict`` makes of a field's value); leaves as they are
    (numbers, strings: immutable)."""
    if isinstance(value, dict):
        return {k: plain_copy(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return type(value)(plain_copy(v) for v in value)
    return value


@dataclass(frozen=True)
class RobotResult:
    """One robot's entry in the result JSON."""

    name: str
    reached: bool
    time_to_goal_s: float | None
    planned_length_m: float
    smoothed_length_m: float | None
    executed_length_m: float
    turn_points_planned: int
    turn_points_executed: int
    tracking_error_rms_m: float
    tracking_error_max_m: float
    min_clearance_m: float
    min_robot_separation_m: float
    shelf_contacts: int
    robot_contacts: int
    energy_j: float
    final_position: tuple[float, float]
    status: str = ""
    """This robot's outcome (ROBOT_STATUSES); "" only in results from before the field."""
    reason: str = ""
    """One line on why."""
    optimal_length_m: float | None = None
    """Standard navigation metrics (sim.trial.standard_metrics, docs/trials.md); None in older results.
    The geodesic optimum start to goal for the robot's disc ..."""
    spl: float | None = None
    """... success weighted by path length, optimal / max(optimal, executed) (Anderson et al. 2018) ..."""
    barn_score: float | None = None
    """... 1_success x OT / clip(time to goal, 2 OT, 8 OT), OT = optimal / max speed (the BARN Challenge) ..."""
    jerk_linear: float | None = None
    """... integral of |d2v/dt2| (m/s^2) ..."""
    jerk_angular: float | None = None
    """... integral of |d2w/dt2| (rad/s^2) ..."""
    min_ttc_s: float | None = None
    """... least time-to-collision with another robot at constant velocity (30 s: never on course) ..."""
    proximity_time_s: float | None = None
    """... seconds within 0.5 m (surface gap) of another robot."""
    trajectory: tuple[tuple[float, float], ...] = ()
    """Driven positions, at most one point per 0.25 m of travel, plus the final point."""
    events: tuple[dict[str, Any], ...] = ()
    """{"t", "kind" (EVENT_KINDS), "xy"} in time order; contacts also say "with" (shelf or robot)."""
    plan: dict[str, Any] | None = None
    """This robot's plan-JSON dict (epso.planners.RobotPlan.to_dict); explicit paths: path and waypoints only."""
    navigation: dict[str, Any] | None = None
    """Realism trials only (sim.realism): localisation error, actor contacts, TTC, jerk, SPL; absent otherwise."""

    def to_dict(self) -> dict[str, Any]:
        """The robot's JSON dict: ``dataclasses.asdict`` without its generic recursion (a sweep's
        results spent 5 ms a trial there), the nested plan and navigation copied as plain containers."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["plan"], d["navigation"] = plain_copy(self.plan), plain_copy(self.navigation)
        if self.navigation is None:
            del d["navigation"]
        d["final_position"] = [float(self.final_position[0]), float(self.final_position[1])]
        d["trajectory"] = [[float(x), float(y)] for x, y in self.trajectory]
        d["events"] = [dict(e) for e in self.events]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any], trial_status: str = "") -> RobotResult:
        """Inverse of ``to_dict``; a result from before per-robot status gets one derived from its
        numbers (collision, success, or the trial's status) and an empty trajectory and events."""
        kw = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        kw["final_position"] = tuple(float(v) for v in d["final_position"])
        kw["trajectory"] = tuple((float(x), float(y)) for x, y in d.get("trajectory", ()))
        kw["events"] = tuple(dict(e) for e in d.get("events", ()))
        if not kw.get("status"):
            contacts = int(d.get("shelf_contacts", 0)) + int(d.get("robot_contacts", 0))
            derived = "collision" if contacts else "success" if d.get("reached") else trial_status
            kw["status"] = derived if derived in ROBOT_STATUSES else "timeout"
            kw["reason"] = "derived from an older result file"
        return cls(**kw)


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What happened in one trial; ``to_dict()`` is the result JSON of docs/trials.md."""

    scenario: str
    planner: str
    seed: int
    dynamics: str
    status: str
    planning_time_s: float
    wall_time_s: float
    sim_time_s: float
    sim_steps: int
    robots: tuple[RobotResult, ...]
    parameters: dict[str, Any]
    message: str = ""
    """One line on why the status is what it is (not in the JSON)."""
    trajectory: np.ndarray | None = field(default=None, repr=False)
    """(T, R, 2) positions per control tick (not in the JSON)."""
    loop_wall_s: float = 0.0
    """Wall time of the stepping loop alone, without planning and scene building (not in the JSON)."""
    loop_cpu_s: float = 0.0
    """CPU time of this process in the stepping loop (steadier than wall time on a busy machine)."""
    setup_time_s: float = 0.0
    """The plan's one-time map set-up (grids, distance fields), reported apart from ``planning_time_s``."""
    versions: dict[str, str] | None = None
    """The dependency versions the result was made with (None: this process's, filled in to_dict)."""
    execution: dict[str, Any] | None = None
    """A timed plan's execution numbers (sim.execution.timed.execution_summary); in the JSON only when set."""
    actors: tuple[dict[str, Any], ...] | None = None
    """The scenario's actors (name, kind, decimated trajectory) of a realism trial; in the JSON only when set."""

    def to_dict(self) -> dict[str, Any]:
        return result_header(self.scenario, self.planner, self.seed, self.dynamics, self.status,
                             self.planning_time_s, self.setup_time_s, self.wall_time_s, self.sim_time_s,
                             self.sim_steps) | {
            "makespan_s": self.makespan_s,
            "sum_of_travel_s": self.sum_of_travel_s,
            "robots": [r.to_dict() for r in self.robots],
            "parameters": self.parameters,
            "versions": dict(self.versions) if self.versions is not None else dependency_versions(),
        } | ({} if self.execution is None else {"execution": self.execution}) | (
            {} if self.actors is None else {"actors": [dict(a) for a in self.actors]})

    @property
    def makespan_s(self) -> float | None:
        """The last robot's time to goal; None unless every robot reached its goal."""
        times = [r.time_to_goal_s for r in self.robots]
        return None if not times or None in times else float(max(times))

    @property
    def sum_of_travel_s(self) -> float | None:
        """The robots' times to goal summed (coordination's other cost); None unless all reached."""
        times = [r.time_to_goal_s for r in self.robots]
        return None if not times or None in times else round(float(sum(times)), 6)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TrialResult:
        """A result JSON dict back as a TrialResult (any schema-1 file, also from before per-robot status)."""
        status = str(d["status"])
        return cls(
            scenario=d["scenario"], planner=d["planner"], seed=int(d["seed"]), dynamics=d["dynamics"],
            status=status, planning_time_s=float(d.get("planning_time_s", 0.0)),
            wall_time_s=float(d.get("wall_time_s", 0.0)), sim_time_s=float(d["sim_time_s"]),
            sim_steps=int(d["sim_steps"]), robots=tuple(RobotResult.from_dict(r, status) for r in d["robots"]),
            parameters=dict(d.get("parameters", {})), message=str(d.get("message", "")),
            setup_time_s=float(d.get("setup_time_s", 0.0)),
            versions=dict(d.get("versions", {})),
            execution=d.get("execution"),
            actors=None if d.get("actors") is None else tuple(dict(a) for a in d["actors"]),
        )

    def robot(self, name: str) -> RobotResult:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)


def result_header(  # noqa: PLR0913
    scenario: str, planner: str, seed: int, dynamics: str, status: str, planning_time_s: float,
    setup_time_s: float, wall_time_s: float, sim_time_s: float, sim_steps: int,
) -> dict[str, Any]:
    """The leading keys of every result JSON, in contract order (driven and plan-only alike)."""
    return {
        "schema": SCHEMA, "scenario": scenario, "planner": planner, "seed": int(seed), "dynamics": dynamics,
        "status": status, "planning_time_s": float(planning_time_s), "setup_time_s": float(setup_time_s),
        "wall_time_s": float(wall_time_s), "sim_time_s": float(sim_time_s), "sim_steps": int(sim_steps),
    }


def planned_result(plan: Plan) -> dict[str, Any]:
    """The result JSON of a plan-only trial: the plan's per-robot numbers, no driving.

    Status is ``success`` when every robot's plan reaches its goal without a collision and
    ``plan_failed`` otherwise; each robot carries its plan-JSON dict under ``plan``.
    """
    robots = []
    for r in plan.robots:
        ok = bool(r.reached_goal and r.collision_free)
        reason = "" if ok else ("plan does not reach the goal" if not r.reached_goal else "plan collides")
        robots.append({"name": r.name, "status": "success" if ok else "plan_failed", "reason": reason,
                       "planned_length_m": float(r.length_m), "turn_points_planned": int(r.turn_points),
                       "plan": r.to_dict()})
    status = "success" if all(r["status"] == "success" for r in robots) else "plan_failed"
    return result_header(plan.scenario, plan.planner, plan.seed, PLAN_ONLY, status, plan.planning_time_s,
                         plan.setup_time_s, plan.planning_time_s + plan.setup_time_s, 0.0, 0) | {
        "robots": robots, "parameters": dict(plan.parameters), "versions": dependency_versions()}


def write_result(result: TrialResult, path: Path | str) -> Path:
    """Write result.json atomically (temp file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".result-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(result.to_json())
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())  # on the disk (or ENOSPC raised) before the rename
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for sharing
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_result(path: Path | str) -> TrialResult:
    """Read a result.json written by ``write_result`` (this version or an older one)."""
    return TrialResult.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
