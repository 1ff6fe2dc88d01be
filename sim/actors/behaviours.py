"""How actors move, one registered behaviour each: a waypoint loop, the social force model, ORCA.

Every behaviour is a step ``(ActorState, World, dt) -> None`` that updates one actor's position
and velocity in place. ``World`` holds what actors see: the robots' true positions and
velocities, the other actors, the static map. People see; they do not use the robots' sensors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from epso.registry import Registry
from epso.scenario.actors import ActorSpec

BEHAVIOURS: Registry[Any] = Registry("actor behaviour")
ARRIVE_M = 0.3
"""An actor is at a waypoint within this distance."""


@dataclass
class ActorState:
    """One actor's moving state."""

    spec: ActorSpec
    pos: np.ndarray
    vel: np.ndarray = field(default_factory=lambda: np.zeros(2))
    target: int = 1
    """Index of the waypoint it heads for (len(path) = done when not looping)."""
    wait: float = 0.0
    """Seconds left of a pause."""


@dataclass(frozen=True, eq=False)
class World:
    """What an actor reacts to this tick."""

    robot_pos: np.ndarray
    robot_vel: np.ndarray
    robot_radius: float
    actor_pos: np.ndarray
    actor_vel: np.ndarray
    actor_reach: np.ndarray
    boxes: np.ndarray
    circles: np.ndarray


def _goal(a: ActorState) -> np.ndarray | None:
    """The waypoint ``a`` heads for, advancing (and pausing) when it is there; None when done."""
    path = a.spec.path
    if len(path) < 2 or a.target >= len(path):
        return None
    g = np.asarray(path[a.target], dtype=float)
    if float(np.hypot(*(g - a.pos))) < ARRIVE_M:
        a.wait = a.spec.pause_s
        a.target += 1
        if a.target >= len(path) and a.spec.loop:
            a.target = 0 if a.spec.behaviour == "waypoints" else 1
        return None if a.target >= len(path) else np.asarray(path[a.target], dtype=float)
    return g


def _preferred(a: ActorState) -> np.ndarray:
    """Velocity straight for the current goal at the actor's speed (zero while paused or done)."""
    g = _goal(a)
    if a.wait > 0 or g is None:
        return np.zeros(2)
    to = g - a.pos
    d = float(np.hypot(*to))
    return to / max(d, 1e-9) * min(a.spec.body.speed, d / 0.5)


@BEHAVIOURS.register("waypoints")
def waypoints(a: ActorState, w: World, dt: float) -> None:
    """Walk the path at constant speed, blind to robots (a forklift on its route, a hurried person)."""
    a.wait = max(0.0, a.wait - dt)
    a.vel = _preferred(a)
    a.pos = a.pos + a.vel * dt


SF_TAU, SF_A, SF_B, SF_WALL_A, SF_WALL_B = 0.5, 2.0, 0.3, 5.0, 0.1
"""Helbing & Molnár (1995) social force: relaxation time, agent repulsion strength and range, wall ditto."""


@BEHAVIOURS.register("social-force")
def social_force(a: ActorState, w: World, dt: float) -> None:
    """Helbing's social force: drive to the preferred velocity, exponential repulsion from robots,
    other actors and the nearest points of shelves and walls."""
    a.wait = max(0.0, a.wait - dt)
    force = (_preferred(a) - a.vel) / SF_TAU
    me = a.spec.body.reach
    others = [(w.robot_pos, np.full(len(w.robot_pos), w.robot_radius)), (w.actor_pos, w.actor_reach)]
    for pos, reach in others:
        rel = a.pos - pos
        d = np.hypot(rel[:, 0], rel[:, 1])
        keep = d > 1e-6
        if keep.any():
            gap = d[keep] - reach[keep] - me
            force = force + (SF_A * np.exp(-gap / SF_B) / d[keep]) @ rel[keep]
    from sim.avoidance.orca_solver import nearest_points

    pts = nearest_points(a.pos, w.boxes, w.circles, 2.0)
    if len(pts):
        rel = a.pos - pts
        d = np.maximum(np.hypot(rel[:, 0], rel[:, 1]), 1e-6)
        force += ((SF_WALL_A * np.exp(-(d - me) / SF_WALL_B)) / d) @ rel
    a.vel = _clip(a.vel + force * dt, a.spec.body.speed)
    a.pos = a.pos + a.vel * dt


@BEHAVIOURS.register("orca")
def orca(a: ActorState, w: World, dt: float) -> None:
    """ORCA (sim.avoidance.orca_solver) against robots (taking the whole responsibility: robots may not yield) and
    other actors (half each), with the static map as hard constraints."""
    from sim.avoidance.orca_solver import OrcaParams, agent_lines, nearest_points, obstacle_lines, solve

    a.wait = max(0.0, a.wait - dt)
    pref = _preferred(a)
    me = a.spec.body.reach
    pos = np.vstack([w.robot_pos, w.actor_pos])
    vel = np.vstack([w.robot_vel, w.actor_vel])
    reach = np.concatenate([np.full(len(w.robot_pos), w.robot_radius), w.actor_reach])
    resp = np.concatenate([np.ones(len(w.robot_pos)), np.full(len(w.actor_pos), 0.5)])
    d = np.hypot(*(pos - a.pos).T) if len(pos) else np.zeros(0)
    near = (d > 1e-6) & (d < 6.0)
    p = OrcaParams(max_speed=a.spec.body.speed)
    lines = agent_lines(a.pos, a.vel, pos[near], vel[near], reach[near] + me + 0.1, p.time_horizon, dt, resp[near])
    hard = obstacle_lines(a.pos, nearest_points(a.pos, w.boxes, w.circles, 3.0), me, p.obstacle_horizon)
    a.vel = solve(np.vstack([hard, lines]), len(hard), a.spec.body.speed, pref) if len(lines) + len(hard) else pref
    a.pos = a.pos + a.vel * dt


def _clip(v: np.ndarray, vmax: float) -> np.ndarray:
    """``v`` scaled down to at most ``vmax`` long."""
    s = float(math.hypot(v[0], v[1]))
    return v if s <= vmax else v * (vmax / s)
