"""``orca``: Optimal Reciprocal Collision Avoidance (van den Berg et al. 2011) on top of the tracker.

Each robot's offset point (sim.avoidance.orca_solver) is steered by ORCA against the other robots (their
positions and last ORCA velocities shared, as in a fleet) and the shelves and walls near it
(hard half-planes of their nearest points). Where the tracker's own command is safe it is
kept exactly; where not, ORCA aims at the tracker's look-ahead point at cruise speed. ORCA knows
only the fleet and the map, so the rangefinders keep yield's safety stop: something unmapped (a
person, a forklift, a pallet) in the footprint corridor closer than ``stop_gap`` ahead halts the
robot (it no longer drives into it). The math is sim.avoidance.orca_solver; this module only adapts
it to the avoidance registry.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from epso.geometry import signed_distance
from sim.avoidance.common import AvoidanceMode, AvoidanceParams, AvoidanceState, RayGeometry, corridor_gap, ray_hits
from sim.avoidance.orca_solver import OrcaParams, orca_step
from sim.avoidance.registry import register_avoidance

KNOWN_M = 0.15
"""A ray hit within this of a shelf or wall, or of another robot's rim, is something ORCA already avoids."""


@register_avoidance("orca")
class OrcaAvoidance(AvoidanceMode):
    """ORCA for the diff-drive fleet; ``active`` (avoid_on/off events) where it changed the command."""

    def __init__(self, params: AvoidanceParams, rays: RayGeometry, rng: np.random.Generator) -> None:
        super().__init__(params, rays, rng)
        self.orca = OrcaParams()
        self.boxes, self.circles = np.zeros((0, 4)), np.zeros((0, 3))
        self.target: np.ndarray | None = None
        self.remaining: np.ndarray | None = None
        self.last: np.ndarray | None = None

    def attach(self, boxes: np.ndarray, circles: np.ndarray, cruise_speed: float) -> None:
        """The trial's shelves and walls and the cruise speed (the radius of ORCA's speed disc)."""
        self.boxes, self.circles = boxes, circles
        self.orca = replace(self.orca, max_speed=cruise_speed)

    def see_command(self, target: np.ndarray, remaining: np.ndarray) -> None:
        """This tick's tracker look-ahead points (R, 2) and path left (R,): where to aim when unsafe."""
        self.target, self.remaining = target, remaining

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        """ORCA's (v, ω) for every robot; ``yielding`` and ``active`` mark the robots whose command it changed."""
        left = np.full(len(v), np.inf) if self.remaining is None else self.remaining
        speed = np.minimum(self.orca.max_speed, np.maximum(left, 0.1))
        v2, w2, self.last = orca_step(self.orca, poses, v, omega, self.last, self.params.robot_radius, dt,
                                      self.boxes, self.circles, done, self.target, speed)
        stopped = self.blocked(distances, poses, done)
        if stopped.any():  # halted: no forward motion, no turn; the others see it standing
            v2, w2 = np.where(stopped, np.minimum(v2, 0.0), v2), np.where(stopped, 0.0, w2)
            self.last = np.where(stopped[:, None], 0.0, self.last)
        changed = (np.abs(v2 - v) > 1e-9) | (np.abs(w2 - omega) > 1e-9)
        yielding = changed & ~done & ~stopped
        return v2, w2, replace(state, yielding=yielding, stopped=stopped, active=yielding | stopped)

    def blocked(self, distances: np.ndarray, poses: np.ndarray, done: np.ndarray) -> np.ndarray:
        """(R,) robots whose rays see something ORCA does not know (neither the map nor a robot of the
        fleet) in their footprint corridor closer than ``stop_gap`` ahead: yield's safety stop
        (sim.avoidance.yielding), kept to the unmapped so ORCA's own avoidance is unchanged."""
        r, gap = self.params.robot_radius, self.params.stop_gap
        lx, ly, _ = ray_hits(distances, self.rays.cos, self.rays.sin, self.rays.mount_radius)
        stop = (corridor_gap(lx, ly, r - 0.05, r) < gap) & ~done
        for i in np.flatnonzero(stop):  # rare: something is close ahead; is it known?
            ahead = (lx[i] > 0) & (np.abs(ly[i]) < r - 0.05) & (lx[i] - r < gap)
            c, sn = np.cos(poses[i, 2]), np.sin(poses[i, 2])
            x, y = lx[i, ahead], ly[i, ahead]
            pts = poses[i, :2] + np.column_stack([c * x - sn * y, sn * x + c * y])
            stop[i] = self.unknown(pts, np.delete(poses[:, :2], i, axis=0)).any()
        return stop

    def unknown(self, pts: np.ndarray, others: np.ndarray) -> np.ndarray:
        """(N,) ray hits (N, 2) further than KNOWN_M from the map and from the rims of robots at ``others``."""
        r = self.params.robot_radius
        gaps = np.sqrt(((pts[:, None, :] - others[None, :, :]) ** 2).sum(axis=2)).min(axis=1, initial=np.inf)
        return (gaps > r + KNOWN_M) & (signed_distance(pts, self.boxes, self.circles) > KNOWN_M)
