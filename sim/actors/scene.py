"""Actors in the MuJoCo scene: one mocap body each (kinematic: placed every tick, never pushed).

A person is a cylinder, a forklift a box, in ACTOR_RGB; their geoms collide with robot chassis
(so a robot driving into one is stopped by it, as by a wall) and are seen by the rangefinders.
"""

from __future__ import annotations

import mujoco

from epso.palette import ACTOR_RGB, PERSON_RGB, rgba01
from epso.scenario.actors import ActorSpec

COLLIDE_ACTOR = 2
"""The shelves' collision bit: robot chassis (conaffinity 7) meet actors, wheels and the floor do not."""


def actor_rgb(a: ActorSpec) -> tuple[int, int, int]:
    """The colour an actor is drawn in (people magenta, vehicles orange)."""
    return PERSON_RGB if a.is_person else ACTOR_RGB


def add_actors(spec: mujoco.MjSpec, actors: tuple[ActorSpec, ...]) -> list[str]:
    """One mocap body ``actor/<name>`` with one geom per actor, at its path's first point; body names."""
    names = []
    for a in actors:
        b = a.body
        x, y = a.path[0]
        body = spec.worldbody.add_body(name=f"actor_{a.name}", pos=[x, y, 0.5 * b.height], mocap=True)
        size = [0.5 * b.length, 0.5 * b.width, 0.5 * b.height] if b.is_box else [b.radius, 0.5 * b.height, 0.0]
        kind = mujoco.mjtGeom.mjGEOM_BOX if b.is_box else mujoco.mjtGeom.mjGEOM_CYLINDER
        body.add_geom(name=f"actor_{a.name}", type=kind,
                      size=size, rgba=list(rgba01(actor_rgb(a))), contype=COLLIDE_ACTOR, conaffinity=0,
                      friction=[0.6, 0.005, 0.0001])
        names.append(body.name)
    return names
