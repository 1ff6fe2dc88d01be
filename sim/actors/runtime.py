"""The actors of a running trial: move them each tick, place their mocap bodies, count their contacts.

``Actors.step`` runs every actor's behaviour against the robots' true state, writes the mocap
poses the next physics steps (and rangefinders) see, and records the positions. Contacts with
actors are counted apart from shelf and robot contacts, geometrically (robot disc against the
actor's cylinder or oriented box, within CONTACT_GAP_M), as rising edges per robot and actor.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from epso.scenario.actors import ActorSpec
from sim.actors.behaviours import BEHAVIOURS, ActorState, World

CONTACT_GAP_M = 0.01
"""A robot touches an actor when their surfaces are this close (MuJoCo's contacts begin at 0)."""


class Actors:
    """Every actor of one trial (A actors) and the mocap rows of their bodies."""

    def __init__(self, actors: tuple[ActorSpec, ...], model: Any, data: Any, robot_radius: float,
                 boxes: np.ndarray, circles: np.ndarray, n_robots: int) -> None:
        import mujoco

        self.specs, self.data, self.radius = actors, data, robot_radius
        self.boxes, self.circles = boxes, circles
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"actor_{a.name}") for a in actors]
        self.mocap = np.array([model.body_mocapid[i] for i in ids], dtype=int)
        self.states = [ActorState(a, np.asarray(a.path[0], dtype=float)) for a in actors]
        self.yaw = np.array([_first_yaw(a) for a in actors])
        self.reach = np.array([a.body.reach for a in actors])
        self.person = np.array([a.is_person for a in actors], dtype=bool)
        self.history: list[np.ndarray] = []
        self.yaw_history: list[np.ndarray] = []
        """Each tick's headings (A,), beside ``history``'s positions: a box's gap depends on it."""
        self.touching = np.zeros((n_robots, len(actors)), bool)
        self.contacts = np.zeros(n_robots, dtype=int)
        self.events: list[tuple[int, int]] = []
        """(robot, actor) of every contact that began, in time order."""
        self._place()

    @property
    def positions(self) -> np.ndarray:
        """(A, 2) positions now."""
        return np.array([s.pos for s in self.states]).reshape(-1, 2)

    def step(self, robot_pos: np.ndarray, robot_vel: np.ndarray, dt: float) -> np.ndarray:
        """Move every actor one tick; place the mocap bodies; count contacts; the robots now in contact (R,)."""
        pos = self.positions
        vel = np.array([s.vel for s in self.states]).reshape(-1, 2)
        for i, s in enumerate(self.states):
            others = np.arange(len(self.states)) != i
            world = World(robot_pos, robot_vel, self.radius, pos[others], vel[others], self.reach[others],
                          self.boxes, self.circles)
            BEHAVIOURS.get(s.spec.behaviour)(s, world, dt)
            if float(np.hypot(*s.vel)) > 0.05:
                self.yaw[i] = math.atan2(s.vel[1], s.vel[0])
        self._place()
        self.history.append(self.positions)
        self.yaw_history.append(self.yaw.copy())
        gap = self.gaps(robot_pos)
        now = gap <= CONTACT_GAP_M
        began = now & ~self.touching
        for r, a in zip(*np.nonzero(began), strict=True):
            self.events.append((int(r), int(a)))
        self.contacts += began.sum(axis=1)
        self.touching = now
        return began.any(axis=1)

    def gaps(self, robot_pos: np.ndarray, tick: int | None = None) -> np.ndarray:
        """(R, A) surface gaps between every robot disc and every actor body, now or where the actors were at
        recorded ``tick`` (an index into ``history``: metrics taken after the run must not use where they ended)."""
        where, yaw = (self.positions, self.yaw) if tick is None else (self.history[tick], self.yaw_history[tick])
        out = np.empty((len(robot_pos), len(self.states)))
        for j, s in enumerate(self.states):
            rel = robot_pos - where[j]
            b = s.spec.body
            if b.is_box:
                c, sn = math.cos(yaw[j]), math.sin(yaw[j])
                local = np.column_stack([rel[:, 0] * c + rel[:, 1] * sn, -rel[:, 0] * sn + rel[:, 1] * c])
                q = np.abs(local) - np.array([0.5 * b.length, 0.5 * b.width])
                d = np.hypot(*np.maximum(q, 0.0).T) + np.minimum(q.max(axis=1), 0.0)
            else:
                d = np.hypot(rel[:, 0], rel[:, 1]) - b.radius
            out[:, j] = d - self.radius
        return out

    def _place(self) -> None:
        """Write every actor's position and heading into its mocap body."""
        for j, s in enumerate(self.states):
            m = self.mocap[j]
            self.data.mocap_pos[m, :2] = s.pos
            half = 0.5 * self.yaw[j]
            self.data.mocap_quat[m] = [math.cos(half), 0.0, 0.0, math.sin(half)]

    def trajectory(self) -> np.ndarray:
        """(T, A, 2) positions per tick."""
        return np.array(self.history).reshape(-1, len(self.states), 2)


def _first_yaw(a: ActorSpec) -> float:
    """Heading along the path's first leg (0 for a single point)."""
    if len(a.path) < 2:
        return 0.0
    (x0, y0), (x1, y1) = a.path[0], a.path[1]
    return math.atan2(y1 - y0, x1 - x0)
