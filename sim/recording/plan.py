"""The plan in a recording (planned and tracked paths, convergence) and plan-only recordings.

Convergence (gbest fitness per waypoint step) is a static line chart per robot, ``/plan/<robot>/
convergence``: it shows on any timeline, so no one has to switch to a planner timeline
(where the robot bodies, having no pose there, would stand at the world origin).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

import sim.recording.style as style
from epso.scenario.model import Scenario, load_scenario
from sim.recording.blueprint import plan_blueprint
from sim.recording.names import check_recording_path, entity_name, trial_recording_id
from sim.recording.scene import PATH_Z, PLANNED_Z, log_scene
from sim.recording.values import property_values
from sim.recording.writer import RrdWriter


def convergence_entity(robot: str) -> str:
    """Entity of a robot's convergence bar chart."""
    return f"/plan/{entity_name(robot)}/convergence"


def plan_convergence(plan: Any) -> dict[str, np.ndarray]:
    """Robot name -> gbest fitness per waypoint step (robots without any are left out)."""
    out = {}
    for robot in getattr(plan, "robots", None) or ():
        fitness = np.asarray(getattr(robot, "convergence", ()) or (), dtype=float).ravel()
        if len(fitness):
            out[robot.name] = fitness
    return out


def log_plan(rec: rr.RecordingStream, plan: Any, scenario: Scenario) -> None:
    """Per robot: planned waypoint polyline, tracked path, and the convergence line chart."""
    if plan is None:
        return
    index = {spec.name: i for i, spec in enumerate(scenario.robots)}
    convergence = plan_convergence(plan)
    for k, robot in enumerate(plan.robots):
        i = index.get(robot.name, k)
        base = f"/world/{entity_name(robot.name)}"
        waypoints, path = _lift(robot.waypoints, PLANNED_Z), _lift(robot.path, PATH_Z)
        if len(waypoints):
            rec.log(
                f"{base}/planned",
                rr.LineStrips3D([waypoints], radii=style.ui(style.PLANNED_PT), colors=[style.planned_color(i)]),
                static=True,
            )
        if len(path):
            rec.log(
                f"{base}/smoothed",
                rr.LineStrips3D([path], radii=style.ui(style.PATH_PT), colors=[style.robot_color(i)]),
                static=True,
            )
        fitness = convergence.get(robot.name)
        if fitness is not None:
            log_convergence(rec, robot.name, fitness, i, style.chart_width(len(plan.robots)))


def convergence_line(fitness: np.ndarray, width: float) -> np.ndarray:
    """(K, 2) chart points of a best-fitness series: step 0..K-1 across ``width``, fitness from
    its lowest (y 0) to its highest (y -CHART_H: a 2D view's y points down, so higher is up).
    The bars started at 0, so a 2 % improvement of a ~50 m fitness was a row of flat bars."""
    f = np.asarray(fitness, dtype=float)
    finite = f[np.isfinite(f)]
    lo, hi = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 0.0)
    x = np.arange(len(f)) * (width / max(len(f) - 1, 1))
    y = -(f - lo) / (hi - lo) * style.CHART_H if hi > lo else np.full(len(f), -style.CHART_H / 2)
    return np.column_stack([x, y])


def log_convergence(rec: rr.RecordingStream, robot: str, fitness: np.ndarray, index: int, width: float) -> None:
    """A robot's best fitness per waypoint step as a line (static, so on any timeline), its
    first and last values labelled (in the dark shade labels read in), the box drawn faint."""
    pts = convergence_line(fitness, width)
    entity = convergence_entity(robot)
    rec.log(entity, rr.LineStrips2D([pts], colors=[style.robot_color(index)], radii=style.ui(1.5)), static=True)
    labels = [f"step 0: {fitness[0]:.3f}", f"step {len(fitness) - 1}: {fitness[-1]:.3f}"]
    rec.log(f"{entity}/ends", rr.Points2D(pts[[0, -1]], colors=[style.label_color(index)], radii=style.ui(2.5),
                                          labels=labels, show_labels=True), static=True)  # fmt: skip
    rec.log(f"{entity}/box", rr.Boxes2D(mins=[[0.0, -style.CHART_H]], sizes=[[width, style.CHART_H]],
                                        colors=[[160, 160, 160]]), static=True)  # fmt: skip


def _lift(xy: Any, z: float) -> np.ndarray:
    """(N, 2) plan points as (N, 3) just above the floor."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([pts, np.full(len(pts), z)])


def record_plan(plan: Any, scenario: Any, path: str | Path) -> Path:
    """Write a recording of just a plan (scene, planned and tracked paths, convergence) to ``path``."""
    check_recording_path(path)  # before any work
    scenario = load_scenario(scenario)
    planner = str(getattr(plan, "planner", "unknown"))
    seed = int(getattr(plan, "seed", 0))
    rid = trial_recording_id(scenario.name, planner, seed) + "-plan"
    writer = RrdWriter(path, rid, plan_blueprint(scenario, list(plan_convergence(plan))))
    rec = writer.stream
    try:
        rec.send_recording_name(f"{scenario.name} {planner} seed {seed} (plan)")
        props: dict[str, Any] = {"scenario": scenario.name, "planner": planner, "seed": seed}
        for key in ("planning_time_s", "parameters"):
            if getattr(plan, key, None) is not None:
                props[key] = getattr(plan, key)
        rec.send_property("plan", rr.AnyValues(**property_values(props)))
        keys = ("reached_goal", "collision_free", "length_m")
        robots = [{"name": r.name, **{k: getattr(r, k) for k in keys if hasattr(r, k)}} for r in plan.robots]
        rec.send_property("result", rr.AnyValues(**property_values({"robots": robots})))
        log_scene(rec, scenario)
        log_plan(rec, plan, scenario)
    except BaseException:
        writer.abort()
        raise
    return writer.close()
