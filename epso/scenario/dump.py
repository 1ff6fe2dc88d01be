"""Scenario values back to ordinary scenario YAML (the inverse of ``epso.scenario.model.parse_scenario``).

Generated floors are saved with this, so the text must be stable: keys in schema order,
one flow-style line per obstacle and robot, floats written exactly (``repr``), and a
heading written only when it differs from the default (facing the goal). A scenario's
``realism`` block and ``actors`` are written back too. The YAML loads back to an equal Scenario
(apart from ``source``, which names the file it came from).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import yaml

from epso.scenario.actors import ACTOR_KINDS, ActorSpec
from epso.scenario.model import Box, Obstacle, RobotConfig, RobotSpec, Scenario


def obstacle_to_dict(o: Obstacle) -> dict[str, Any]:
    """One obstacle as its YAML mapping (walls are not obstacles: ``world.walls`` makes them)."""
    if isinstance(o, Box):
        return {"kind": "box", "name": o.name, "min": list(o.min), "max": list(o.max), "height": o.height}
    return {"kind": "circle", "name": o.name, "center": list(o.center), "radius": o.radius, "height": o.height}


def heading_deg_for(r: RobotSpec) -> float | None:
    """``heading_deg`` that loads back to exactly ``r.heading``, or None when it is the default (facing the goal)."""
    if r.heading == math.atan2(r.goal[1] - r.start[1], r.goal[0] - r.start[0]):
        return None
    deg = math.degrees(r.heading)
    for candidate in (round(deg, 9), round(deg, 12), deg):
        if math.radians(candidate) == r.heading:
            return candidate
    return deg


def robot_to_dict(r: RobotSpec) -> dict[str, Any]:
    """One robot entry as its YAML mapping."""
    out: dict[str, Any] = {"name": r.name, "start": list(r.start), "goal": list(r.goal)}
    deg = heading_deg_for(r)
    if deg is not None:
        out["heading_deg"] = deg
    return out


def actor_to_dict(a: ActorSpec) -> dict[str, Any]:
    """One actor entry as its YAML mapping: behaviour, loop, pause and body only where not the default."""
    out: dict[str, Any] = {"name": a.name, "kind": a.kind, "path": [list(p) for p in a.path]}
    if a.behaviour != "waypoints":
        out["behaviour"] = a.behaviour
    if not a.loop:
        out["loop"] = False
    if a.pause_s:
        out["pause_s"] = a.pause_s
    base = None if a.kind == "custom" else ACTOR_KINDS.get(a.kind)
    if base is None or a.body.speed != base.speed:
        out["speed"] = a.body.speed
    if a.body.is_box and base is None:
        out["size"] = [a.body.length, a.body.width]
    elif not a.body.is_box and (base is None or a.body.radius != base.radius):
        out["radius"] = a.body.radius
    return out


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """The scenario as the plain dict a YAML file holds (robot and planner blocks only when not default)."""
    out: dict[str, Any] = {"name": s.name}
    if s.description is not None:
        out["description"] = s.description
    out["world"] = dataclasses.asdict(s.world)
    out["obstacles"] = [obstacle_to_dict(o) for o in s.obstacles]
    out["robots"] = [robot_to_dict(r) for r in s.robots]
    defaults = RobotConfig()
    robot = {k: v for k, v in dataclasses.asdict(s.robot).items() if v != getattr(defaults, k)}
    if robot:
        out["robot"] = robot
    if s.planner:
        out["planner"] = dict(s.planner)
    if s.realism:
        out["realism"] = dict(s.realism)
    if s.actors:
        out["actors"] = [actor_to_dict(a) for a in s.actors]
    return out


def _flow(value: Any) -> str:
    """One YAML flow-style line (``{kind: box, min: [1.0, 2.0]}``)."""
    return yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10**9).strip()


def dump_scenario(s: Scenario, header: str | None = None) -> str:
    """Scenario YAML text; ``header`` lines become ``#`` comments at the top (how the file was made)."""
    data = scenario_to_dict(s)
    lines = [f"# {line}".rstrip() for line in (header or "").splitlines()]
    for key, value in data.items():
        if key in ("obstacles", "robots", "actors"):
            lines.append(f"{key}:" if value else f"{key}: []")
            lines.extend(f"  - {_flow(item)}" for item in value)
        elif isinstance(value, dict):
            lines.append(f"{key}: {_flow(value)}")
        else:
            lines.append(yaml.safe_dump({key: value}, sort_keys=False, width=10**9, allow_unicode=True).strip())
    return "\n".join(lines) + "\n"
