"""A trial without rerun: each robot's planned path (dashed) beside what it drove (solid).

``draw_trial(ax, scenario, result)`` draws onto any matplotlib axis, so the experiments
report reuses it for its path overlays; ``plot_trial(result, scenario, out)`` writes the
``epso-sim trial --plot`` PNG. Both read the result JSON's per-robot ``trajectory``,
``events`` and ``plan`` (docs/design.md, result contract), so a figure needs no re-run.
A realism trial also shows each robot's estimated pose track (dotted, from ``navigation.estimate``)
and the actors' paths in their own colours (the result's ``actors``; epso.palette), over its
low-friction floor patches (light blue, ``parameters.realism.drawn.patches``).
Markers: avoidance switched on (triangle), contact (magenta cross), stop (square), goal (star).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from epso.palette import ACTOR_RGB, PERSON_RGB, hex_color, robot_rgb
from epso.paths import atomic_output
from epso.scenario.model import Scenario

EVENT_MARKERS = {
    "avoid_on": {"marker": "^", "ms": 8, "mfc": "white", "mew": 1.5, "zorder": 5, "label": "avoidance on"},
    "stop": {"marker": "s", "ms": 11, "mfc": "white", "mec": "black", "zorder": 5, "label": "stopped"},
    "contact": {"marker": "X", "ms": 10, "mfc": "#ff00ff", "mec": "black", "zorder": 6, "label": "contact"},
    "goal": {"marker": "*", "ms": 13, "mfc": "gold", "mec": "black", "zorder": 6, "label": "goal reached"},
}
"""How each event kind is marked (``avoid_off`` ends an avoidance span and is not marked);
no fill is a robot colour, and a contact is drawn over the stop that follows it."""
FIGURE_DPI = 110
PATCH_COLOR = "#bcdcf0"
"""Low-friction floor patches: pale blue under everything else."""


@dataclass(frozen=True)
class TrialEvent:
    """Something that happened to a robot, where: the result JSON's ``events`` entries."""

    t: float
    kind: str
    xy: tuple[float, float]


@dataclass(frozen=True, eq=False)
class RobotTrack:
    """One robot in a trial figure: its planned path, driven trajectory, events and status."""

    name: str
    index: int
    status: str
    planned: np.ndarray
    driven: np.ndarray
    events: tuple[TrialEvent, ...] = ()
    estimate: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    """The estimated positions of a realism trial (empty otherwise)."""


def actor_color(kind: str) -> str:
    """An actor's figure colour: people magenta, vehicles and custom actors orange (as in the recording)."""
    return hex_color(PERSON_RGB if kind == "person" else ACTOR_RGB)


def tracks_from_result(result: Mapping[str, Any], scenario: Scenario) -> list[RobotTrack]:
    """The figure's robots from a result-JSON dict (robots missing a field get an empty one)."""
    index = {r.name: i for i, r in enumerate(scenario.robots)}
    tracks = []
    for k, robot in enumerate(result.get("robots", ())):
        plan = robot.get("plan") or {}
        events = tuple(
            TrialEvent(float(e["t"]), str(e["kind"]), (float(e["xy"][0]), float(e["xy"][1])))
            for e in robot.get("events") or ()
        )
        tracks.append(
            RobotTrack(
                name=robot["name"],
                index=index.get(robot["name"], k),
                status=str(robot.get("status") or ("reached" if robot.get("reached") else "not reached")),
                planned=_points(plan.get("path") or plan.get("waypoints")),
                driven=_points(robot.get("trajectory")),
                events=events,
                estimate=_points((robot.get("navigation") or {}).get("estimate")),
            )
        )
    return tracks


def _points(value: Any) -> np.ndarray:
    """A list of [x, y] as an (N, 2) array (empty when absent)."""
    return np.asarray(value if value is not None else [], dtype=float).reshape(-1, 2)


def draw_trial(ax: Any, scenario: Scenario, result: Mapping[str, Any], *, legend: bool = False) -> int:
    """Draw a result-JSON dict's robots on ``ax`` (see ``draw_tracks``); returns how many
    paths and trajectories were drawn (0 when the result stores neither)."""
    draw_n = draw_tracks(ax, scenario, tracks_from_result(result, scenario), legend=legend,
                         actors=result.get("actors") or ())
    draw_patches(ax, floor_patches(result))
    return draw_n


def floor_patches(result: Mapping[str, Any]) -> list[list[float]]:
    """The result's low-friction patches [x0, y0, x1, y1, friction] (none outside realism trials)."""
    return list((((result.get("parameters") or {}).get("realism") or {}).get("drawn") or {}).get("patches") or [])


def draw_patches(ax: Any, patches: Sequence[Sequence[float]]) -> None:
    """Each floor patch as a pale rectangle labelled with its friction."""
    from matplotlib.patches import Rectangle

    for k, (x0, y0, x1, y1, mu) in enumerate(patches):
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color=PATCH_COLOR, zorder=0.5,
                               label="low-friction patch" if k == 0 else None))
        ax.text(0.5 * (x0 + x1), 0.5 * (y0 + y1), f"μ {mu:.2f}", ha="center", va="center", fontsize=6, zorder=0.6)


def draw_actors(ax: Any, actors: Sequence[Mapping[str, Any]]) -> int:
    """Each actor's path (the result's ``actors``) in its kind's colour, with a dot where it ended."""
    drawn = 0
    for a in actors:
        pts = _points(a.get("trajectory"))
        if not len(pts):
            continue
        color = actor_color(str(a.get("kind", "")))
        ax.plot(*pts.T, ls="-", lw=2.5, color=color, label=f"{a.get('name')} ({a.get('kind')})")
        ax.plot(*pts[-1], "o", color=color, ms=8, mec="black")
        drawn += 1
    return drawn


def draw_tracks(ax: Any, scenario: Scenario, tracks: Sequence[RobotTrack], *, legend: bool = True,
                actors: Sequence[Mapping[str, Any]] = ()) -> int:
    """Map, then per robot (its palette colour): planned path dashed, driven trajectory solid,
    estimate dotted, start (dot), goal (ring) and event markers; actors' paths; axes in metres.
    Returns the lines drawn."""
    from epso.plan_figure import draw_map

    draw_map(ax, scenario)
    specs = {r.name: r for r in scenario.robots}
    seen: set[str] = set()
    drawn = 0
    for track in tracks:
        color = hex_color(robot_rgb(track.index))
        if len(track.planned):
            ax.plot(*track.planned.T, ls="--", lw=1.2, color=color, alpha=0.9, label=f"{track.name} planned")
            drawn += 1
        if len(track.driven):
            ax.plot(*track.driven.T, ls="-", lw=2.0, color=color, label=f"{track.name} driven")
            drawn += 1
        if len(track.estimate):
            ax.plot(*track.estimate.T, ls=":", lw=1.6, color=color, label=f"{track.name} estimated")
            drawn += 1
        spec = specs.get(track.name)
        if spec is not None:
            ax.plot(*spec.start, "o", color=color, ms=6)
            ax.plot(*spec.goal, "o", mfc="none", mec=color, ms=10, mew=1.5)
        for event in track.events:
            style = EVENT_MARKERS.get(event.kind)
            if style is None:
                continue
            kw = {k: v for k, v in style.items() if k != "label"}
            kw.setdefault("mec", color)
            ax.plot(*event.xy, ls="none", label=None if event.kind in seen else style["label"], **kw)
            seen.add(event.kind)
    drawn += draw_actors(ax, actors)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    return drawn


TITLE_ROBOTS_PER_LINE = 4
"""Robot statuses per title line: four 'robot12: plan_failed' fit the narrowest (square-world) figure."""


def status_title(result: Mapping[str, Any], tracks: Sequence[RobotTrack]) -> str:
    """Trial name and status, then each robot's status, wrapped (at most four robots a line) so no
    status is clipped off the figure at 8 or 16 robots."""
    head = f"{result.get('scenario', '?')}: {result.get('planner', '?')} seed {result.get('seed', '?')}"
    head += f" ({result.get('dynamics', '?')}) - {result.get('status', '?')}"
    items = [f"{t.name}: {t.status}" for t in tracks]
    rows = [", ".join(items[i:i + TITLE_ROBOTS_PER_LINE]) for i in range(0, len(items), TITLE_ROBOTS_PER_LINE)]
    return "\n".join([head, *rows])


def plot_trial(result: Mapping[str, Any], scenario: Scenario, out: str | Path) -> Path:
    """Write the trial figure (the map with every robot, legend beside it) as PNG; returns the path."""
    from matplotlib.figure import Figure

    tracks = tracks_from_result(result, scenario)
    w, h = scenario.world.width, scenario.world.height
    fig = Figure(figsize=(6.0 * max(1.0, w / h) + 2.2, 6.0 * max(1.0, h / w) + 0.8), dpi=FIGURE_DPI,
                 layout="constrained")  # fmt: skip
    ax = fig.add_subplot()
    draw_tracks(ax, scenario, tracks, actors=result.get("actors") or (), legend=False)
    draw_patches(ax, floor_patches(result))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    ax.set_title(status_title(result, tracks), fontsize=9)
    out = Path(out)
    with atomic_output(out) as tmp:
        fig.savefig(tmp, format="png")
    return out
