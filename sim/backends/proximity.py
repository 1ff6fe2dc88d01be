"""Static geometry as a distance field, and the gate that says when a contact is possible.

``StaticField`` packs the scenario's shelves and walls once and answers signed distances of
robot centres with epso.geometry's box/circle functions (one implementation, arrays
precomputed). ``ContactGate`` keeps lower bounds of the smallest robot-to-static and
robot-to-robot gaps so a backend reads contacts only in ticks where one could happen. Its
compiled tests (``gate_near``, ``overlap_flags``) take a point's distance from
sim.avoidance.room's ``map_distance``, the one compiled copy of the per-point field.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from epso.geometry import box_centres, box_signed_distance, circle_signed_distance
from epso.scenario.model import Scenario
from sim.avoidance.room import map_distance
from sim.backends.base import ROBOT, STATIC


class StaticField:
    """Shelves and walls as arrays, for the signed distance of robot centres (negative inside)."""

    def __init__(self, scenario: Scenario) -> None:
        self.boxes, self.circles = scenario.obstacle_arrays
        self.center, self.half = box_centres(self.boxes)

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
    ``gate_near`` and ``overlap_flags`` are the same tests compiled, for the fused tick (sim.trial.fused).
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
        self.circles = np.ascontiguousarray(field.circles, dtype=float).reshape(-1, 3)

    def near(self, pose: np.ndarray, clearance: np.ndarray | None = None) -> bool:
        """True when a touch is possible within a tick; ``clearance`` is the field's distance of the
        robot centres this tick if the caller already has it."""
        travel = self.travel
        self.gap_static -= travel
        self.gap_robot -= 2.0 * travel
        margin = self.margin
        if self.gap_static < margin:
            f = self.field
            self.gap_static = static_gap(pose, self.bound, f.center, f.half, self.circles) if clearance is None \
                else float((clearance - self.bound).min())
        if self.gap_robot < margin and self.n_robots > 1:
            self.gap_robot = robot_gap(pose, self.bound)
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


@numba.njit(cache=True)
def nearest_other(pose: np.ndarray, i: int) -> float:
    """Centre distance from robot ``i`` to the nearest other robot (``ContactGate.separations``' row minimum)."""
    best = 1e9  # the diagonal's entry
    for j in range(pose.shape[0]):
        if j != i:
            dx, dy = pose[i, 0] - pose[j, 0], pose[i, 1] - pose[j, 1]
            best = min(best, math.sqrt(dx * dx + dy * dy))
    return best


@numba.njit(cache=True)
def static_gap(pose: np.ndarray, bound: float, centre: np.ndarray, half: np.ndarray,
               circles: np.ndarray) -> float:  # pragma: no cover (compiled)
    """Smallest gap (m) of any robot disc to a shelf or wall: ``ContactGate.near``'s static bound, compiled
    (numpy's (robots x boxes) array cost 2 ms a tick at 500 robots)."""
    g = np.inf
    for i in range(pose.shape[0]):
        g = min(g, map_distance(pose[i, 0], pose[i, 1], centre, half, circles) - bound)
    return g


@numba.njit(cache=True)
def robot_gap(pose: np.ndarray, bound: float) -> float:  # pragma: no cover (compiled)
    """Smallest gap (m) between two robot discs: ``ContactGate.near``'s robot bound, compiled (each pair
    once; numpy's (R, R) distance matrix cost 9 ms a tick at 500 robots)."""
    best = np.inf
    for i in range(pose.shape[0]):
        xi, yi = pose[i, 0], pose[i, 1]
        for j in range(i + 1, pose.shape[0]):
            dx, dy = xi - pose[j, 0], yi - pose[j, 1]
            best = min(best, dx * dx + dy * dy)
    return math.sqrt(best) - 2.0 * bound


@numba.njit(cache=True)
def gate_near(gaps: np.ndarray, pose: np.ndarray, travel: float, margin: float, bound: float, centre: np.ndarray,
              half: np.ndarray, circles: np.ndarray) -> bool:  # pragma: no cover (compiled)
    """``ContactGate.near`` (no clearance given) on ``gaps`` = (gap_static, gap_robot), updated in place."""
    R = pose.shape[0]
    gaps[0] -= travel
    gaps[1] -= 2.0 * travel
    if gaps[0] < margin:
        gaps[0] = static_gap(pose, bound, centre, half, circles)
    if gaps[1] < margin and R > 1:
        gaps[1] = robot_gap(pose, bound)
    return gaps[0] < margin or gaps[1] < margin


@numba.njit(cache=True)
def overlap_flags(pose: np.ndarray, bound: float, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
                  out: np.ndarray) -> bool:  # pragma: no cover (compiled)
    """``ContactGate.overlaps`` into ``out`` (R, 2); returns whether any flag is set."""
    R, any_set = pose.shape[0], False
    for i in range(R):
        out[i, STATIC] = map_distance(pose[i, 0], pose[i, 1], centre, half, circles) < bound
        out[i, ROBOT] = R > 1 and nearest_other(pose, i) < 2.0 * bound
        any_set = any_set or out[i, STATIC] or out[i, ROBOT]
    return any_set
