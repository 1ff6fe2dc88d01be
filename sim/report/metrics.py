"""The metrics a report summarises: where each comes from and when a value may be used.

A metric is either a property of the plan (``plan``: one value per planned robot, whatever the
dynamics) or of the drive (``drive``: one value per driven robot). ``success_only`` metrics are
used only where the robot succeeded in its layer: driven metrics of robots that reached their
goal (a robot that stopped half way has driven less and looks better), plan metrics of plans
that are collision-free and reach the goal. Planning time counts for every plan: a plan that
failed cost its computation too. The margin is the equivalence margin of claims on the metric.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

LAYERS = ("planned", "kinematic", "physics")
"""Planned results (the plans themselves), the kinematic twin's drives, MuJoCo's drives."""
DYNAMICS_LAYER = {"kinematic": "kinematic", "mujoco": "physics"}


@dataclass(frozen=True)
class Metric:
    """One reported quantity: its label, unit, source and default equivalence margin."""

    name: str
    label: str
    unit: str
    source: Literal["plan", "drive"]
    success_only: bool = False
    margin_relative: float | None = None
    margin_absolute: float | None = None
    digits: int = 2
    """Decimals the report prints."""

    @property
    def is_count(self) -> bool:
        """Turn points and contacts: integer counts, often equal across seeds for good reasons
        (zero contacts), so their zero spread is not a replicate warning."""
        return self.unit == ""

    def layers(self) -> tuple[str, ...]:
        """The result layers in which this metric exists."""
        return ("planned",) if self.source == "plan" else ("kinematic", "physics")


_PCT = {"margin_relative": 0.01}
_TURN = {"margin_absolute": 1.0}
METRICS: tuple[Metric, ...] = (
    Metric("planned_length_m", "planned length (path tracked)", "m", "plan", success_only=True, **_PCT),
    Metric("turn_points_planned", "turn points, thesis counting", "", "plan", success_only=True, **_TURN),
    Metric("turn_points_resampled", "turn points, 1 m resampled", "", "plan", success_only=True, **_TURN),
    Metric("max_curvature_1pm", "max curvature", "1/m", "plan", success_only=True, digits=3, **_PCT),
    Metric("plan_clearance_m", "planned min clearance", "m", "plan", success_only=True, **_PCT),
    Metric("planning_time_s", "planning time (computation, whole plan)", "s", "plan", digits=3, **_PCT),
    Metric("setup_time_s", "map set-up time (one-time per map and process, not planning)", "s", "plan", digits=3,
           **_PCT),
    Metric("executed_length_m", "driven length", "m", "drive", success_only=True, **_PCT),
    Metric("time_to_goal_s", "travel time (sim)", "s", "drive", success_only=True, **_PCT),
    Metric("computation_plus_travel_s", "computation + travel (closest analogue of the thesis' execution time)", "s",
           "drive", success_only=True, **_PCT),
    Metric("turn_points_executed", "driven turn points, 1 m resampled", "", "drive", success_only=True, **_TURN),
    Metric("tracking_error_rms_m", "tracking error rms", "m", "drive", margin_absolute=0.01, digits=3),
    Metric("tracking_error_max_m", "tracking error max", "m", "drive", margin_absolute=0.01, digits=3),
    Metric("min_clearance_m", "driven min clearance", "m", "drive", margin_absolute=0.01),
    Metric("shelf_contacts", "shelf contacts", "", "drive", margin_absolute=0.5),
    Metric("robot_contacts", "robot contacts", "", "drive", margin_absolute=0.5),
    Metric("energy_j", "wheel energy", "J", "drive", success_only=True, **_PCT),
    Metric("avoidance_activations", "avoidance activations (events)", "", "drive", margin_absolute=1.0),
    # the navigation benchmarks' standard metrics (sim.trial.standard_metrics, docs/trials.md)
    Metric("spl", "SPL (success weighted by path length)", "1", "drive", margin_absolute=0.01, digits=3),
    Metric("barn_score", "BARN score", "1", "drive", margin_absolute=0.01, digits=3),
    Metric("jerk_linear", "integrated linear jerk", "m/s2", "drive", success_only=True, **_PCT),
    Metric("jerk_angular", "integrated angular jerk", "rad/s2", "drive", success_only=True, **_PCT),
    Metric("min_ttc_s", "min time-to-collision (robots)", "s", "drive", margin_absolute=0.1),
    Metric("proximity_time_s", "time within 0.5 m of a robot", "s", "drive", margin_absolute=0.1),
)
DERIVED = {"avoidance_activations", "computation_plus_travel_s"}
"""Drive metrics derived from other fields (the robot's ``events``; planning plus travel time) rather than read."""
BY_NAME: Mapping[str, Metric] = {m.name: m for m in METRICS}


def plan_values(robot: Mapping[str, Any], result: Mapping[str, Any]) -> dict[str, float]:
    """The plan metrics of one robot of a result; from its ``plan`` record when stored, else from
    the result's own planned fields (older results have no resampled turns or curvature)."""
    plan = plan_record(robot)
    length = plan.get("length_m")
    if length is None:
        length = robot.get("smoothed_length_m") if robot.get("smoothed_length_m") is not None \
            else robot.get("planned_length_m")
    raw = {
        "planned_length_m": length,
        "turn_points_planned": plan.get("turn_points", robot.get("turn_points_planned")),
        "turn_points_resampled": plan.get("turn_points_resampled"),
        "max_curvature_1pm": plan.get("max_curvature_1pm"),
        "plan_clearance_m": plan.get("min_clearance_m"),
        "planning_time_s": result.get("planning_time_s"),
        "setup_time_s": result.get("setup_time_s"),
    }
    return {k: float(v) for k, v in raw.items() if _finite(v)}


def plan_record(robot: Mapping[str, Any]) -> Mapping[str, Any]:
    """A robot's plan-JSON record: its ``plan`` field, or the robot itself in a plan-only result."""
    if robot.get("plan"):
        return robot["plan"]
    return robot if "length_m" in robot and "reached_goal" in robot else {}


def drive_values(robot: Mapping[str, Any], arrived: bool, result: Mapping[str, Any] | None = None) -> dict[str, float]:
    """The drive metrics of one robot; arrived-only metrics are left out for a robot that did not arrive.
    ``computation_plus_travel_s`` is the trial's planning time plus the robot's travel time (with ``result``)."""
    out = {}
    plan_s, travel = (result or {}).get("planning_time_s"), robot.get("time_to_goal_s")
    if arrived and _finite(plan_s) and _finite(travel):
        out["computation_plus_travel_s"] = float(plan_s) + float(travel)
    if isinstance(robot.get("events"), list):  # Table 4.9 blames the avoidance turns: count them
        out["avoidance_activations"] = float(sum(e.get("kind") == "avoid_on" for e in robot["events"]))
    for m in METRICS:
        if m.source != "drive" or (m.success_only and not arrived) or m.name in DERIVED:
            continue
        v = robot.get(m.name)
        if _finite(v):
            out[m.name] = float(v)
    return out


def _finite(v: Any) -> bool:
    """True for a real finite number (JSON may hold null, inf as a string, or nothing)."""
    return isinstance(v, int | float) and not isinstance(v, bool) and v == v and abs(v) != float("inf")
