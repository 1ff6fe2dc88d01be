"""Scenario files: the YAML schema, its checks, and the loaded, immutable Scenario value.

The schema is validated with pydantic (unknown keys are errors); the loaded value is a
frozen dataclass that answers geometric questions exactly from its primitives. The loader
checks geometry only: the ``planner:`` block is kept as given and checked by epso.planners
(which knows every planner's parameters) when a plan is made or ``validate`` runs.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import ValidationError

from epso.errors import ScenarioError
from epso.files import parse_yaml, read_text
from epso.geometry import (  # noqa: F401  (the two distance functions are re-exported: callers import them here)
    as_points,
    box_signed_distance,
    circle_signed_distance,
    signed_distance,
)
from epso.paths import SCENARIOS_DIR
from epso.scenario.actors import ActorSpec, actor_from_model, check_actor
from epso.scenario.schema import (  # noqa: F401  (limits re-exported: callers read them here)
    MAX_OBSTACLES,
    MAX_ROBOTS,
    MAX_WORLD_M,
    NAME_PATTERN,
    BoxModel,
    ScenarioModel,
    Vec2,
    describe_validation_error,
    validation_problems,
)

# --------------------------------------------------------------------------- values


@dataclass(frozen=True)
class World:
    width: float
    height: float
    walls: bool
    wall_thickness: float


@dataclass(frozen=True)
class Box:
    """Axis-aligned box obstacle (a shelf, station or wall) in metres."""

    name: str
    min: Vec2
    max: Vec2
    height: float = 2.0
    kind: Literal["box"] = "box"
    is_wall: bool = False


@dataclass(frozen=True)
class Circle:
    """Round obstacle (a round shelf) in metres."""

    name: str
    center: Vec2
    radius: float
    height: float = 2.0
    kind: Literal["circle"] = "circle"


Obstacle = Box | Circle


@dataclass(frozen=True)
class RobotSpec:
    """One robot's task: where it starts, where it goes, and the initial heading (radians)."""

    name: str
    start: Vec2
    goal: Vec2
    heading: float


@dataclass(frozen=True)
class RobotConfig:
    """Physical robot parameters shared by all robots of a scenario (SI units)."""

    radius: float = 0.35
    wheel_radius: float = 0.1
    track: float = 0.5
    mass: float = 40.0
    cruise_speed: float = 1.0
    max_speed: float = 1.5
    rays_per_sector: int = 5
    sectors: int = 3
    sector_deg: float = 60.0
    ray_range: float = 5.0


@dataclass(frozen=True)
class Scenario:
    """A loaded, checked scenario. Geometry queries are exact (from the primitives)."""

    name: str
    world: World
    obstacles: tuple[Obstacle, ...]
    robots: tuple[RobotSpec, ...]
    robot: RobotConfig = field(default_factory=RobotConfig)
    planner: dict[str, Any] = field(default_factory=dict)
    description: str | None = None
    source: Path | None = None
    realism: dict[str, Any] = field(default_factory=dict)
    """The ``realism:`` block as given (checked by sim.realism when a trial runs)."""
    actors: tuple[ActorSpec, ...] = ()

    @property
    def walls(self) -> tuple[Box, ...]:
        """The four boundary walls (inside the world), or none when walls are off."""
        return wall_boxes(self.world)

    @property
    def all_obstacles(self) -> tuple[Obstacle, ...]:
        """Walls then obstacles: everything a robot can hit."""
        return self.walls + self.obstacles

    @cached_property
    def obstacle_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Walls and obstacles packed once: boxes (M, 4) = xmin, ymin, xmax, ymax; circles (K, 3) = cx, cy, r.
        The one packing every distance field uses (the scenario's queries, sim's static field); read, never edit."""
        return _primitive_arrays(self.all_obstacles)

    def is_occupied(self, points: Any) -> np.ndarray:
        """True where a point lies inside (or on) any raw, uninflated obstacle or wall."""
        return self.signed_distance(points) <= 0.0

    def clearance(self, points: Any) -> np.ndarray:
        """Metres from each point to the nearest obstacle surface (0 inside obstacles)."""
        return np.maximum(self.signed_distance(points), 0.0)

    def signed_distance(self, points: Any) -> np.ndarray:
        """Signed distance to the nearest obstacle surface: negative inside, positive in free space."""
        return signed_distance(points, *self.obstacle_arrays)

    def in_world(self, points: Any) -> np.ndarray:
        """True where a point lies inside the world rectangle."""
        pts = as_points(points)
        return (
            (pts[:, 0] >= 0)
            & (pts[:, 0] <= self.world.width)
            & (pts[:, 1] >= 0)
            & (pts[:, 1] <= self.world.height)
        )

    def robot_index(self, name: str) -> int:
        """Index of the robot called ``name`` (scenario order is priority order)."""
        for i, r in enumerate(self.robots):
            if r.name == name:
                return i
        raise KeyError(name)


# --------------------------------------------------------------------------- geometry


def _primitive_arrays(obstacles: tuple[Obstacle, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Pack obstacles as arrays: boxes (M, 4) = xmin, ymin, xmax, ymax; circles (K, 3) = cx, cy, r."""
    boxes = [(*o.min, *o.max) for o in obstacles if isinstance(o, Box)]
    circles = [(*o.center, o.radius) for o in obstacles if isinstance(o, Circle)]
    return np.array(boxes, dtype=float).reshape(-1, 4), np.array(circles, dtype=float).reshape(-1, 3)


def wall_boxes(world: World) -> tuple[Box, ...]:
    """The boundary walls as boxes of ``wall_thickness`` lying inside the world."""
    if not world.walls:
        return ()
    w, h, t = world.width, world.height, world.wall_thickness
    return (
        Box("wall-bottom", (0.0, 0.0), (w, t), is_wall=True),
        Box("wall-top", (0.0, h - t), (w, h), is_wall=True),
        Box("wall-left", (0.0, 0.0), (t, h), is_wall=True),
        Box("wall-right", (w - t, 0.0), (w, h), is_wall=True),
    )


# --------------------------------------------------------------------------- loading


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names mapped to their files in models/scenarios."""
    return {p.stem: p for p in sorted(SCENARIOS_DIR.glob("*.yaml"))}


def resolve_scenario_path(name_or_path: str | Path) -> Path:
    """A path that exists, or the file of a built-in scenario name; InputError otherwise."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or os.path.lexists(path) or "/" in text:
        return path  # read_text says why it cannot be read (missing, a directory, a symlink loop)
    builtins = builtin_scenarios()
    if text in builtins:
        return builtins[text]
    known = ", ".join(builtins) or "none"
    raise ScenarioError(f"{text}: no such scenario file or built-in scenario (built-ins: {known})")


def load_scenario(name_or_path: str | Path | Scenario) -> Scenario:
    """Load and check a scenario from a YAML path or a built-in name (e.g. ``thesis-env1``)."""
    if isinstance(name_or_path, Scenario):
        return name_or_path
    path = resolve_scenario_path(name_or_path)
    return parse_scenario(read_text(path, ScenarioError, "scenario file"), source=path)


def parse_scenario(text: str, source: Path | str | None = None) -> Scenario:
    """Parse YAML text into a checked Scenario; ``source`` names the file in error messages."""
    where = str(source) if source is not None else "<scenario>"
    raw = parse_yaml(text, where, ScenarioError, max_items={"obstacles": MAX_OBSTACLES, "robots": MAX_ROBOTS})
    return scenario_from_dict(raw, where=where, source=Path(source) if source else None)


def scenario_problems(name_or_path: str | Path) -> list[str]:
    """Every problem of a scenario file, one line each (``validate --all-errors``): all schema errors,
    or the first geometric one when the schema passes; empty when the scenario loads."""
    path = resolve_scenario_path(name_or_path)
    raw = parse_yaml(read_text(path, ScenarioError, "scenario file"), str(path), ScenarioError,
                     max_items={"obstacles": MAX_OBSTACLES, "robots": MAX_ROBOTS})
    try:
        ScenarioModel.model_validate(raw)
    except ValidationError as exc:
        return [f"{path}: {line}" for line in validation_problems(exc)]
    try:
        scenario_from_dict(raw, where=str(path), source=path)
    except ScenarioError as exc:
        return [str(exc)]
    return []


def scenario_from_dict(
    raw: dict[str, Any], where: str = "<scenario>", source: Path | None = None
) -> Scenario:
    """Validate a plain dict (as read from YAML) and build the Scenario value."""
    try:
        model = ScenarioModel.model_validate(raw)
    except ValidationError as exc:
        raise ScenarioError(f"{where}: {describe_validation_error(exc)}") from None
    scenario = _build(model, source)
    _check_semantics(scenario, where)
    return scenario


def _build(model: ScenarioModel, source: Path | None) -> Scenario:
    world = World(**model.world.model_dump())
    obstacles: list[Obstacle] = []
    for i, o in enumerate(model.obstacles):
        name = o.name or f"{o.kind}-{i + 1}"
        if isinstance(o, BoxModel):
            obstacles.append(Box(name, tuple(o.min), tuple(o.max), o.height))
        else:
            obstacles.append(Circle(name, tuple(o.center), o.radius, o.height))
    robots = []
    for r in model.robots:
        if r.heading_deg is None:
            heading = math.atan2(r.goal[1] - r.start[1], r.goal[0] - r.start[0])
        else:
            heading = math.radians(r.heading_deg)
        robots.append(RobotSpec(r.name, tuple(r.start), tuple(r.goal), heading))
    return Scenario(
        name=model.name,
        world=world,
        obstacles=tuple(obstacles),
        robots=tuple(robots),
        robot=RobotConfig(**model.robot.model_dump()),
        planner=dict(model.planner),
        description=model.description,
        source=source,
        realism=dict(model.realism),
        actors=tuple(actor_from_model(a) for a in model.actors),
    )


def _check_semantics(s: Scenario, where: str) -> None:
    """Checks that need more than one field: containment, uniqueness, free starts and goals."""
    w = s.world
    if w.walls and 2 * w.wall_thickness >= min(w.width, w.height):
        raise ScenarioError(f"{where}: world.wall_thickness: walls fill the world (got {w.wall_thickness})")
    for i, o in enumerate(s.obstacles):
        _check_obstacle(o, i, w, where)
    names = [r.name for r in s.robots]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise ScenarioError(f"{where}: robots[{i}].name: duplicate robot name (got {n!r})")
    for i, r in enumerate(s.robots):
        for key in ("start", "goal"):
            _check_free_point(s, getattr(r, key), f"robots[{i}].{key}", where)
    for key in ("start", "goal"):
        _check_no_overlap(s, key, where)
    for i, a in enumerate(s.actors):
        check_actor(s, i, a, where)
    if s.robot.max_speed < s.robot.cruise_speed:
        raise ScenarioError(
            f"{where}: robot.max_speed: below cruise_speed {s.robot.cruise_speed} (got {s.robot.max_speed})"
        )
    if s.robot.wheel_radius > 0.75 * s.robot.radius:
        raise ScenarioError(
            f"{where}: robot.wheel_radius: at most 0.75 x radius = {0.75 * s.robot.radius:g} m, "
            f"or the robot tips (got {s.robot.wheel_radius})"
        )
    if s.robot.sectors * s.robot.sector_deg > 360:
        raise ScenarioError(
            f"{where}: robot.sectors: sectors x sector_deg exceeds 360 degrees "
            f"(got {s.robot.sectors} x {s.robot.sector_deg})"
        )


def _check_free_point(s: Scenario, p: Vec2, field_name: str, where: str) -> None:
    """A start or goal lies in the world and the robot's disc there touches no wall or obstacle."""
    w, radius = s.world, s.robot.radius
    if not (0 <= p[0] <= w.width and 0 <= p[1] <= w.height):
        raise ScenarioError(f"{where}: {field_name}: outside the {w.width} x {w.height} m world (got {list(p)})")
    pts = as_points([p])
    walls, _ = _primitive_arrays(s.walls)
    if len(walls) and float(box_signed_distance(pts, walls).min()) <= radius:
        t = w.wall_thickness
        raise ScenarioError(
            f"{where}: {field_name}: too close to the wall: walls lie inside the world ({t:g} m thick), so the "
            f"robot centre needs more than {t + radius:g} m from the world edge (got {list(p)})"
        )
    clear = float(s.signed_distance(pts)[0])
    if clear <= radius:
        what = "inside an obstacle" if clear <= 0 else f"within the robot radius {radius} m of an obstacle"
        raise ScenarioError(f"{where}: {field_name}: {what} (got {list(p)})")


def _check_no_overlap(s: Scenario, key: str, where: str) -> None:
    """No two robots' discs overlap at their starts (key="start") or at their goals (key="goal")."""
    pts = np.array([getattr(r, key) for r in s.robots], dtype=float)
    gap = 2 * s.robot.radius
    for j in range(1, len(pts)):
        d = np.linalg.norm(pts[:j] - pts[j], axis=1)
        close = np.flatnonzero(d < gap)
        if len(close):
            i = int(close[0])
            a, b = s.robots[i], s.robots[j]
            raise ScenarioError(
                f"{where}: robots[{j}].{key}: {b.name}'s {key} overlaps {a.name}'s {key}: {d[i]:.2f} m apart, "
                f"two robots of radius {s.robot.radius:g} m need at least {gap:g} m (got {list(getattr(b, key))})"
            )


def _check_obstacle(o: Obstacle, i: int, w: World, where: str) -> None:
    if isinstance(o, Box):
        if not (o.min[0] < o.max[0] and o.min[1] < o.max[1]):
            raise ScenarioError(
                f"{where}: obstacles[{i}].max: must exceed min in x and y (got min {list(o.min)}, max {list(o.max)})"
            )
        lo, hi = o.min, o.max
        field_name = "min" if (lo[0] < 0 or lo[1] < 0) else "max"
    else:
        lo = (o.center[0] - o.radius, o.center[1] - o.radius)
        hi = (o.center[0] + o.radius, o.center[1] + o.radius)
        field_name = "center"
    eps = 1e-9
    if lo[0] < -eps or lo[1] < -eps or hi[0] > w.width + eps or hi[1] > w.height + eps:
        value = list(getattr(o, field_name))
        raise ScenarioError(
            f"{where}: obstacles[{i}].{field_name}: obstacle {o.name!r} extends outside the "
            f"{w.width} x {w.height} m world (got {value})"
        )


def scenario_summary(s: Scenario) -> str:
    """A few human lines: size, obstacles, robots with start, goal and straight-line distance."""
    w = s.world
    n_box = sum(isinstance(o, Box) for o in s.obstacles)
    n_circle = len(s.obstacles) - n_box
    lines = [
        f"scenario {s.name}: {w.width:g} x {w.height:g} m, walls {'on' if w.walls else 'off'}, "
        f"{n_box} box and {n_circle} round obstacle(s), {len(s.robots)} robot(s)",
    ]
    for r in s.robots[:SUMMARY_ROBOTS]:
        dist = math.dist(r.start, r.goal)
        lines.append(
            f"  {r.name}: start ({r.start[0]:g}, {r.start[1]:g}) -> goal ({r.goal[0]:g}, {r.goal[1]:g}), "
            f"straight line {dist:.2f} m, heading {math.degrees(r.heading):.0f} deg"
        )
    if len(s.robots) > SUMMARY_ROBOTS:
        lines.append(f"  ... and {len(s.robots) - SUMMARY_ROBOTS} more robot(s)")
    return "\n".join(lines)


SUMMARY_ROBOTS = 20
"""The summary lists this many robots (a MAPF fleet of hundreds is summarised)."""
