"""A PNG of a plan like the thesis' Figures 4.13-4.15: map, waypoints (x), path, turn points (o).

matplotlib with the Agg backend (no display needed); one panel per robot.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle as CirclePatch  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from epso.metrics import turn_point_indices  # noqa: E402
from epso.planners import Plan  # noqa: E402
from epso.scenario import Box, Scenario  # noqa: E402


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


def plot_plan(plan: Plan, scenario: Scenario, out: str | Path, turn_threshold_deg: float | None = None) -> Path:
    """Write one PNG with a panel per robot; returns the path written."""
    threshold = turn_threshold_deg or float(plan.parameters.get("turn_threshold_deg", 5.0))
    n = len(plan.robots)
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 5.4), squeeze=False)
    for ax, robot, spec in zip(axes[0], plan.robots, scenario.robots, strict=True):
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
    axes[0][0].legend(loc="upper right", fontsize=7)
    fig.suptitle(f"{plan.scenario}: {plan.planner}", fontsize=11)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
