"""The static part of a recording: world frame, floor, walls, shelves, goals and robot bodies."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import rerun as rr

import sim.recording.style as style
from epso.scenario.model import Box, Circle, Scenario
from sim.recording.names import entity_name

FLOOR_THICKNESS = 0.05
PLANNED_Z = 0.02
"""Height of the planner's waypoint polylines: the lowest layer above the floor."""
PATH_Z = 0.08
"""Height of the tracked paths: above every planned polyline, so where the two coincide the
dark waypoint line never paints over the path in pieces (both at one height z-fought)."""
GOAL_Z = 0.12
"""Height of the goal dots: above every path."""
ROBOT_HEIGHT = 0.3
LABEL_Z = ROBOT_HEIGHT - 0.02
"""The label's dot: marker-sized and just under the marker, so from above it is hidden and its
label sits where the marker's own did (a small dot put the label over the marker)."""


def log_scene(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Static geometry: world frame, floor, walls, shelves (boxes and round shelves), goals."""
    rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    w, h = scenario.world.width, scenario.world.height
    rec.log(
        "/world/floor",
        rr.Boxes3D(
            centers=[[w / 2, h / 2, -FLOOR_THICKNESS / 2]],
            half_sizes=[[w / 2, h / 2, FLOOR_THICKNESS / 2]],
            colors=[style.FLOOR_COLOR],
            fill_mode="solid",
        ),
        static=True,
    )
    if scenario.walls:
        centers, half = box_arrays(scenario.walls)
        rec.log(
            "/world/walls",
            rr.Boxes3D(centers=centers, half_sizes=half, colors=[style.WALL_COLOR], fill_mode="solid"),
            static=True,
        )
    shelves = _shelf_parts(scenario)
    if shelves:
        rec.log("/world/shelves", *shelves, static=True)
    _log_goals(rec, scenario)


def _shelf_parts(scenario: Scenario) -> list[Any]:
    """Boxes3D for box shelves and Cylinders3D for round ones, labelled (shown on hover)."""
    boxes = [o for o in scenario.obstacles if isinstance(o, Box)]
    circles = [o for o in scenario.obstacles if isinstance(o, Circle)]
    parts: list[Any] = []
    if boxes:
        centers, half = box_arrays(boxes)
        parts.append(
            rr.Boxes3D(centers=centers, half_sizes=half, labels=[b.name for b in boxes],
                       colors=[style.SHELF_COLOR], fill_mode="solid", show_labels=False)
        )  # fmt: skip
    if circles:
        parts.append(
            rr.Cylinders3D(
                centers=[[c.center[0], c.center[1], c.height / 2] for c in circles],
                radii=[c.radius for c in circles],
                lengths=[c.height for c in circles],
                labels=[c.name for c in circles],
                colors=[style.SHELF_COLOR],
                fill_mode="solid",
                show_labels=False,
            )
        )
    return parts


def _log_goals(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Each goal as a robot-coloured dot; its label shows on hover only, so it never sits
    on top of the robot's own label when the robot arrives."""
    for i, spec in enumerate(scenario.robots):
        rec.log(
            f"/world/{entity_name(spec.name)}/goal",
            rr.Points3D(
                [[spec.goal[0], spec.goal[1], GOAL_Z]],
                radii=style.ui(style.GOAL_PT),
                colors=[style.robot_color(i)],
                labels=[f"{spec.name} goal"],
                show_labels=False,
            ),
            static=True,
        )


def box_arrays(boxes: Iterable[Box]) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half sizes (N, 3) of boxes standing on the floor."""
    b = np.array([(*o.min, *o.max, o.height) for o in boxes], dtype=float)
    centers = np.column_stack([(b[:, 0] + b[:, 2]) / 2, (b[:, 1] + b[:, 3]) / 2, b[:, 4] / 2])
    half = np.column_stack([(b[:, 2] - b[:, 0]) / 2, (b[:, 3] - b[:, 1]) / 2, b[:, 4] / 2])
    return centers, half


def log_robot_bodies(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Static parts that move with each pose (body, heading axes, a UI-sized labelled marker)
    and the styles of the per-step trail and rays."""
    r = scenario.robot.radius
    for i, spec in enumerate(scenario.robots):
        base = f"/world/{entity_name(spec.name)}"
        color = style.robot_color(i)
        rec.log(f"{base}/pose", rr.TransformAxes3D(axis_length=1.5 * r), static=True)
        rec.log(
            f"{base}/pose/body",
            rr.Cylinders3D(centers=[[0.0, 0.0, 0.0]], radii=[r], lengths=[ROBOT_HEIGHT], colors=[color],
                           fill_mode="solid"),
            static=True,
        )  # fmt: skip
        rec.log(
            f"{base}/pose/marker",
            rr.Points3D([[0.0, 0.0, ROBOT_HEIGHT]], radii=style.ui(style.MARKER_PT), colors=[color],
                        labels=[spec.name], show_labels=False),
            static=True,
        )  # fmt: skip
        rec.log(  # the shown label: the viewer writes it in its point's colour, so a dark shade
            f"{base}/pose/label",
            rr.Points3D([[0.0, 0.0, LABEL_Z]], radii=style.ui(style.MARKER_PT), colors=[style.label_color(i)],
                        labels=[spec.name], show_labels=True),
            static=True,
        )  # fmt: skip
        rec.log(
            f"{base}/trail",
            rr.Points3D.from_fields(radii=style.ui(style.TRAIL_PT), colors=[style.trail_color(i)]),
            static=True,
        )
        rec.log(
            f"{base}/rays",
            rr.Arrows3D.from_fields(radii=style.ui(style.RAY_PT), colors=[style.ray_color(i)]),
            static=True,
        )


LEGEND_COLUMNS = 4
"""Robots per row of the colour key."""


def legend_positions(n: int) -> np.ndarray:
    """(n, 2) places of the colour key's dots: LEGEND_COLUMNS per row, rows downwards (2D y is down)."""
    k = np.arange(n)
    return np.column_stack([4.0 * (k % LEGEND_COLUMNS), 1.0 * (k // LEGEND_COLUMNS)])


def log_legend(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """The colour key (``/legend``): a dot in each robot's colour, labelled with its name."""
    n = len(scenario.robots)
    rec.log(
        "/legend",
        rr.Points2D(legend_positions(n), radii=style.ui(style.MARKER_PT), labels=[r.name for r in scenario.robots],
                    colors=[style.robot_color(i) for i in range(n)], show_labels=False),
        static=True,
    )  # fmt: skip
    rec.log(  # labels in the dark shade (the viewer writes a label in its point's colour)
        "/legend/names",
        rr.Points2D(legend_positions(n) + [0.9, 0.0], radii=style.ui(0.5), labels=[r.name for r in scenario.robots],
                    colors=[style.label_color(i) for i in range(n)], show_labels=True),
        static=True,
    )  # fmt: skip

