"""``orca``: Optimal Reciprocal Collision Avoidance (van den Berg et al. 2011) on top of the tracker.

Each robot's offset point (sim.avoidance.orca_solver) is steered by ORCA against the other robots (their
positions and last ORCA velocities shared, as in a fleet) and the shelves and walls near it
(hard half-planes of their nearest points). Where the tracker's own command is safe it is
kept exactly; where not, ORCA aims at the tracker's look-ahead point at cruise speed. The
math is sim.avoidance.orca_solver; this module only adapts it to the avoidance registry.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sim.avoidance.common import AvoidanceMode, AvoidanceParams, AvoidanceState, RayGeometry
from sim.avoidance.orca_solver import OrcaParams, orca_step
from sim.avoidance.registry import register_avoidance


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
        changed = (np.abs(v2 - v) > 1e-9) | (np.abs(w2 - omega) > 1e-9)
        changed &= ~done
        return v2, w2, replace(state, yielding=changed, active=changed)
