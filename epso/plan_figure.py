"""A PNG of a plan like the thesis' Figures 4.13-4.15: map, waypoints (x), path, turn points (o).

matplotlib with the Agg backend (no display needed). One panel per robot in a row for up to
``ROW_MAX`` robots; more robots get an overview panel (every path in its robot's palette
colour) followed by the per-robot panels, laid out in a near-square grid, so a 16-robot plan
is a readable page instead of a 9000-pixel strip.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle as CirclePatch  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from epso.metrics import turn_point_indices  # noqa: E402
from epso.palette import hex_color, robot_rgb  # noqa: E402
from epso.planners import Plan  # noqa: E402
from epso.scenario.model import Box, Scenario  # noqa: E402


def draw_map(ax: plt.Axes, scenario: Scenario) -> None:
    """Obstacles and walls in grey on a world-sized, equal-aspect axis."""
    for o in scenario.all_obstacles:
        if isinstance(o, Box):
            patch = Rectangle(o.min, o.max[0] - o.min[0], o.max[1] - o.min[1])
        else:
            patch = CirclePatch(o.center, o.radius)
        patch.set_facecolor("0.35")
        patch.set_edgecolor("none")
        ax.add_patch(patch)
    ax.set_xlim(0, scenario.world.width)
    ax.set_ylim(0, scenario.world.height)
    ax.set_aspect("equal")
    ax.set_xlabel("X [meters]")
    ax.set_ylabel("Y [meters]")


ROW_MAX = 3
"""Up to this many robots the panels sit in one row (the thesis' figures); more get a grid."""
PANEL_IN = 4.6
"""Panel size (inches) in the grid layout."""


def plot_plan(plan: Plan, scenario: Scenario, out: str | Path, turn_threshold_deg: float | None = None) -> Path:
    """Write one PNG with a panel per robot (plus an overview beyond ROW_MAX robots); returns the path."""
    threshold = turn_threshold_deg or float(plan.parameters.get("turn_threshold_deg", 5.0))
    n = len(plan.robots)
    overview = n > ROW_MAX
    panels = n + overview
    cols = panels if not overview else math.ceil(math.sqrt(panels))
    rows = math.ceil(panels / cols)
    size = (5.2 * cols, 5.4) if not overview else (PANEL_IN * cols, PANEL_IN * rows)
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False)
    flat = list(axes.ravel())
    if overview:
        _draw_overview(flat.pop(0), plan, scenario)
    for ax, robot, spec in zip(flat, plan.robots, scenario.robots, strict=False):
        _draw_robot(ax, plan, robot, spec, scenario, threshold)
    for ax in flat[n:]:
        ax.set_visible(False)
    flat[0].legend(loc="upper right", fontsize=7)
    fig.suptitle(f"{plan.scenario}: {plan.planner}", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.98) if overview else (0, 0, 1, 1))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _draw_robot(ax: plt.Axes, plan: Plan, robot, spec, scenario: Scenario, threshold: float) -> None:  # noqa: ANN001
    """One robot's panel: map, waypoints, path, turn points, start, goal and a status title."""
    draw_map(ax, scenario)
    w, p = robot.waypoints, robot.path
    ax.plot(w[:, 0], w[:, 1], "r--", lw=1.0, label="waypoints")
    ax.plot(w[:, 0], w[:, 1], "rx", ms=6)
    ax.plot(p[:, 0], p[:, 1], "b-", lw=2.0, label="path")
    turns = turn_point_indices(p, threshold)
    ax.plot(p[turns, 0], p[turns, 1], "o", mfc="none", mec="tab:orange", ms=8, label="turn points")
    ax.plot(*spec.start, "gs", ms=8, label="start")
    ax.plot(*spec.goal, "k*", ms=12, label="goal")
    status = ("reached" if robot.reached_goal else "NOT reached") + (
        ", collision-free" if robot.collision_free else ", COLLIDES"
    )
    ax.set_title(
        f"{robot.name} ({plan.planner}, seed {plan.seed})\n"
        f"{robot.length_m:.2f} m, {robot.turn_points} turn points, {status}",
        fontsize=9,
    )


def _draw_overview(ax: plt.Axes, plan: Plan, scenario: Scenario) -> None:
    """Every robot's path in its palette colour, start squares and goal stars: who goes where."""
    draw_map(ax, scenario)
    for i, (robot, spec) in enumerate(zip(plan.robots, scenario.robots, strict=True)):
        colour = hex_color(robot_rgb(i))
        ax.plot(robot.path[:, 0], robot.path[:, 1], "-", color=colour, lw=1.6)
        ax.plot(*spec.start, "s", color=colour, ms=5)
        ax.plot(*spec.goal, "*", color=colour, ms=9, mec="k", mew=0.4)
    reached = sum(r.reached_goal for r in plan.robots)
    ax.set_title(f"all {len(plan.robots)} robots ({plan.planner}, seed {plan.seed})\n"
                 f"{reached} reach their goal", fontsize=9)
