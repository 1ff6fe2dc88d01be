"""People, forklifts and other moving actors of a scenario (the ``actors:`` block): values and checks.

An actor has a kind (``ACTOR_KINDS``: person, forklift, or custom with its own size and speed),
a ``path`` of waypoints (the first is where it starts) and a behaviour: ``waypoints`` walks the
path (``loop`` back to the start or stop at the end, pausing ``pause_s`` at each waypoint),
``social-force`` and ``orca`` head for the path's later points in turn while avoiding robots and
each other (sim.actors). ``check_actor`` rejects paths that leave the world or run through an
obstacle, as robot starts and goals are. Imports only epso.errors, epso.registry and numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from epso.errors import ScenarioError
from epso.registry import Registry

Vec2 = tuple[float, float]


@dataclass(frozen=True)
class ActorKind:
    """The body of an actor: a cylinder of ``radius`` or a box ``length`` × ``width``, and its speed."""

    speed: float
    radius: float = 0.0
    length: float = 0.0
    width: float = 0.0
    height: float = 1.8

    @property
    def is_box(self) -> bool:
        """True for a box body (a vehicle), False for a cylinder (a person)."""
        return self.length > 0

    @property
    def reach(self) -> float:
        """Radius of the disc that holds the body (m)."""
        return math.hypot(0.5 * self.length, 0.5 * self.width) if self.is_box else self.radius


ACTOR_KINDS: Registry[ActorKind] = Registry("actor kind")
ACTOR_KINDS.register("person", ActorKind(speed=1.2, radius=0.3, height=1.75))
ACTOR_KINDS.register("forklift", ActorKind(speed=2.0, length=2.5, width=1.2, height=2.2))
BEHAVIOURS = ("waypoints", "social-force", "orca")


@dataclass(frozen=True)
class ActorSpec:
    """One actor of a scenario."""

    name: str
    kind: str
    body: ActorKind
    path: tuple[Vec2, ...]
    behaviour: str = "waypoints"
    loop: bool = True
    pause_s: float = 0.0

    @property
    def is_person(self) -> bool:
        """True for people (time near a person is measured against these)."""
        return self.kind == "person"


def actor_from_model(m: Any) -> ActorSpec:
    """An ActorSpec from a validated ``ActorModel`` (epso.scenario_schema); custom kinds take their own size."""
    if m.kind == "custom":  # the schema made sure it has a speed and a size
        length, width = m.size if m.size is not None else (0.0, 0.0)
        body = ActorKind(speed=m.speed, radius=m.radius or 0.0, length=length, width=width)
    else:
        base = ACTOR_KINDS.get(m.kind)
        body = ActorKind(speed=m.speed or base.speed, radius=m.radius or base.radius, length=base.length,
                         width=base.width, height=base.height)
    return ActorSpec(m.name, m.kind, body, tuple(tuple(p) for p in m.path), m.behaviour, m.loop, m.pause_s)


def check_actor(scenario: Any, i: int, a: ActorSpec, where: str) -> None:
    """Every waypoint lies in the world clear of obstacles by the actor's size, and so does every leg."""
    clear = a.body.radius if not a.body.is_box else 0.5 * a.body.width
    w = scenario.world
    for k, p in enumerate(a.path):
        field = f"actors[{i}].path[{k}]"
        if not (0 <= p[0] <= w.width and 0 <= p[1] <= w.height):
            raise ScenarioError(f"{where}: {field}: outside the {w.width} x {w.height} m world (got {list(p)})")
        if float(scenario.signed_distance(np.array([p], dtype=float))[0]) <= clear:
            raise ScenarioError(f"{where}: {field}: the {a.kind} {a.name!r} there overlaps an obstacle or wall "
                                f"(needs {clear:g} m clearance; got {list(p)})")
    legs = list(zip(a.path[:-1], a.path[1:], strict=True))
    if a.loop and a.behaviour == "waypoints" and len(a.path) > 2:
        legs.append((a.path[-1], a.path[0]))
    for k, (p, q) in enumerate(legs):
        n = max(2, int(math.dist(p, q) / 0.1) + 1)
        pts = np.linspace(p, q, n)
        if float(scenario.signed_distance(pts).min()) <= clear:
            raise ScenarioError(f"{where}: actors[{i}].path[{k}]: the leg from {list(p)} to {list(q)} runs "
                                f"through an obstacle or wall for the {a.kind} {a.name!r}")


__all__ = ["ACTOR_KINDS", "BEHAVIOURS", "ActorKind", "ActorSpec", "actor_from_model", "check_actor"]
