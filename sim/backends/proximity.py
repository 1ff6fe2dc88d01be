"""Static geometry as a distance field, and the gate that says when a contact is possible.

``StaticField`` packs the scenario's shelves and walls once and answers signed distances of
robot centres with epso.geometry's box/circle functions (one implementation, arrays
precomputed). ``ContactGate`` keeps lower bounds of the smallest robot-to-static and
robot-to-robot gaps so a backend reads contacts only in ticks where one could happen.
"""

from __future__ import annotations

import math

import numpy as np

from epso.geometry import box_signed_distance, circle_signed_distance
from epso.scenario.model import Scenario
from sim.backends.base import ROBOT, STATIC


class StaticField:
    """Shelves and walls as arrays, for the signed distance of robot centres (negative inside)."""

    def __init__(self, scenario: Scenario) -> None:
        self.boxes, self.circles = scenario.obstacle_arrays
        self.center = 0.5 * (self.boxes[:, :2] + self.boxes[:, 2:])
        self.half = 0.5 * (self.boxes[:, 2:] - self.boxes[:, :2])

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        """Signed distance (N,) of points (N, 2) to the nearest shelf or wall (inf if none)."""
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        if len(self.boxes):
            d = box_signed_distance(pts, self.boxes, self.center, self.half).min(axis=1)
        else:
            d = np.full(len(pts), np.inf)
        if len(self.circles):
            d = np.minimum(d, circle_signed_distance(pts, self.circles).min(axis=1))
        return d


class ContactGate:
    """Could any robot touch a shelf, wall or robot before the next tick? Nearly free far from everything.

    Keeps scalar lower bounds of the smallest gaps, shrunk each tick by the farthest a robot
    can travel; exact distances are computed again only when a bound falls below the margin.
    (Rounding is monotonic, so the minimum of per-robot bounds shrunk alike equals the shrunk minimum.)
    """

    def __init__(self, field: StaticField, radius: float, max_speed: float, dt: float, n_robots: int) -> None:
        self.field = field
        self.n_robots = n_robots
        self.travel = 2.0 * max_speed * dt
        self.margin = self.travel + 0.05
        self.bound = radius
        self.gap_static = -1.0
        """Lower bound of the smallest gap of any robot to a shelf or wall (m, < 0: unknown)."""
        self.gap_robot = math.inf if n_robots < 2 else -1.0
        """Lower bound of the smallest robot-robot gap."""
        self.eye_big = np.eye(n_robots) * 1e9

    def near(self, pose: np.ndarray, clearance: np.ndarray | None = None) -> bool:
        """True when a touch is possible within a tick; ``clearance`` is the field's distance of the
        robot centres this tick if the caller already has it."""
        travel = self.travel
        self.gap_static -= travel
        self.gap_robot -= 2.0 * travel
        margin = self.margin
        if self.gap_static < margin:
            sd = self.field.signed_distance(pose[:, :2]) if clearance is None else clearance
            self.gap_static = float((sd - self.bound).min())
        if self.gap_robot < margin and self.n_robots > 1:
            self.gap_robot = float((self.separations(pose).min(axis=1) - 2.0 * self.bound).min())
        return self.gap_static < margin or self.gap_robot < margin

    def separations(self, pose: np.ndarray) -> np.ndarray:
        """(R, R) centre distances, +1e9 on the diagonal."""
        diff = pose[:, None, :2] - pose[None, :, :2]
        return np.sqrt((diff**2).sum(axis=2)) + self.eye_big

    def overlaps(self, pose: np.ndarray) -> np.ndarray:
        """(R, 2) touch flags by geometry: a robot disc overlapping a shelf or wall, or another robot."""
        flags = np.zeros((self.n_robots, 2), bool)
        flags[:, STATIC] = self.field.signed_distance(pose[:, :2]) < self.bound
        if self.n_robots > 1:
            flags[:, ROBOT] = (self.separations(pose) < 2.0 * self.bound).any(axis=1)
        return flags
