"""What every avoidance mode shares: parameters, the ray fan, the per-robot state, ray geometry.

Plain per-robot loops compiled with numba over the ray readings of all robots (R robots, K rays;
-1 = nothing in range).
Ray k leaves the chassis rim at angle ``angles[k]`` off the heading, so its hit point in
the robot frame is (mount + d)·(cos a, sin a). A hit within ``robot_radius + 0.15 m`` of
another robot's centre is that robot (robots share their positions, as in a fleet);
anything else is a static obstacle. ``AvoidanceMode`` is the base class a mode extends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numba
import numpy as np

from epso.params import param

TRACK, TURN, ESCAPE = 0, 1, 2
"""Phases of the thesis behaviour."""
SQ_REVERSE, SQ_ASIDE, SQ_WAIT, SQ_AHEAD = 1, 2, 3, 4
"""Phases of a yielder's narrow-passage episode: reverse out, step aside, wait aside, and drive on to a
passing place ahead (the partner waits) where there is none straight behind."""


@dataclass(frozen=True)
class AvoidanceParams:
    """Distances in metres (gaps from the robot's surface), speeds m/s, rates rad/s."""

    mode: str = "yield"
    robot_radius: float = param(0.35, 0.01, 10.0)
    stop_gap: float = param(0.3, 0.0, 50.0)
    """Safety stop: something this close ahead inside the footprint corridor."""
    slow_gap: float = param(1.0, 0.0, 50.0)
    """Speed ramps down linearly from slow_gap to stop_gap for obstacles in the corridor."""
    yield_range: float = param(4.5, 0.0, 100.0)
    """A higher-priority robot closer than this, ahead, makes a robot yield."""
    yield_offset: float = param(1.1, 0.0, 10.0)
    """Lateral step aside (m) when meeting head-on."""
    offset_rate: float = param(0.8, 0.0, 10.0)
    """How fast the lateral offset builds up and decays (m/s)."""
    creep_speed: float = param(0.3, 0.0, 10.0)
    wait_gap: float = param(1.5, 0.0, 50.0)
    """Crossing or following: wait when the other robot is closer than this."""
    hold_time: float = param(1.0, 0.0, 600.0)
    """Keep yielding this long after the other robot was last seen ahead."""
    conflict_horizon: float = param(5.0, 0.0, 600.0)
    """Yield when the closest approach at the intended velocities comes within this time (s) ..."""
    backoff_speed: float = param(0.2, 0.0, 10.0)
    """... and back off at this speed when the other robot's safety stop is because of us."""
    backout_speed: float = param(0.4, 0.0, 10.0)
    """Head-on in a passage too narrow to step aside (by the map): reverse out at this speed ..."""
    pass_gap: float = param(0.1, 0.0, 10.0)
    """... until there is room for a sidestep of 2 x robot_radius + pass_gap beside and ahead."""
    thesis_range: float = param(1.5, 0.0, 50.0)
    thesis_clear: float = param(2.0, 0.0, 50.0)
    """Thesis mode: turn until the front sector reads nothing closer than this."""
    turn_rate: float = param(0.8, 0.0, 20.0)
    escape_distance: float = param(1.5, 0.0, 50.0)
    escape_speed: float = param(0.5, 0.0, 10.0)


@dataclass(frozen=True, eq=False)
class RayGeometry:
    """The fan in the robot frame: ray angles (K,), their sector (K,), and the rim radius."""

    angles: np.ndarray
    sectors: np.ndarray
    mount_radius: float
    cos: np.ndarray = field(init=False)
    sin: np.ndarray = field(init=False)
    front: np.ndarray = field(init=False)
    """Mask (K,) of the middle sector's rays (the one straight ahead)."""

    def __post_init__(self) -> None:
        a = np.asarray(self.angles, dtype=float)
        object.__setattr__(self, "cos", np.cos(a))
        object.__setattr__(self, "sin", np.sin(a))
        n = int(np.max(self.sectors)) + 1 if len(self.sectors) else 1
        object.__setattr__(self, "front", np.asarray(self.sectors) == n // 2)


@dataclass(frozen=True)
class AvoidanceState:
    """Per robot: whether it is yielding and to whom, the step-aside side and offset, the
    thesis phase with its turn direction and escape distance left, the safety stop, and
    whether it is backing out of a narrow passage; and what the monitor reads, each set by the mode's
    own step: ``active`` (avoidance is changing what the tracker commanded: the avoid_on/off events)
    and ``giving_way`` (driving out of another robot's way: moving counts as progress, and the
    tracker reacquires its path afterwards). The monitor knows no mode's other fields."""

    yielding: np.ndarray  # (R,) bool
    partner: np.ndarray  # (R,) int, -1 none
    hold: np.ndarray  # (R,) seconds of yielding left without a new sighting
    side: np.ndarray  # (R,) +1 left, -1 right, 0 none
    offset: np.ndarray  # (R,) current lateral offset (m, + left)
    phase: np.ndarray  # (R,) int TRACK/TURN/ESCAPE
    turn_dir: np.ndarray  # (R,) +1/-1
    escape_left: np.ndarray  # (R,) metres
    stopped: np.ndarray  # (R,) bool: safety stop active
    squeeze: np.ndarray  # (R,) int: narrow-passage episode, 0 none, SQ_REVERSE, SQ_ASIDE, SQ_WAIT, SQ_AHEAD
    active: np.ndarray  # (R,) bool: avoidance changes the tracker's command (the mode's rule)
    giving_way: np.ndarray  # (R,) bool: driving out of another robot's way (the mode's rule)

    @property
    def backing(self) -> np.ndarray:
        """(R,) bool: in a narrow-passage episode (reversing out, stepping aside, waiting aside, driving on to
        a passing place ahead)."""
        return self.squeeze > 0

    def why_held(self, i: int, names: Sequence[str], stuck: np.ndarray) -> str:
        """What avoidance was doing to robot ``i`` when the trial gave it up as stuck (names the deadlock
        partner), for the monitor's stuck reason: the monitor reads no mode's fields."""
        j = int(self.partner[i])
        if self.yielding[i] and j >= 0 and self.backing[i]:
            return f": deadlocked head-on with {names[j]} (it cannot reverse out of the passage)"
        if self.yielding[i] and j >= 0:
            other = names[j]
            if stuck[j] or self.stopped[j]:
                return f": deadlocked with {other} (yielding to it; it cannot pass either)"
            return f": yielding to {other}"
        yielders = [names[k] for k in np.flatnonzero(self.yielding & (self.partner == i))]
        squeezed = [names[k] for k in np.flatnonzero(self.backing & self.yielding & (self.partner == i))]
        if squeezed:
            return f": deadlocked head-on with {', '.join(squeezed)} (no passing place it could back out to)"
        if yielders and self.stopped[i]:
            return f": deadlocked with {', '.join(yielders)} (its safety stop holds it; they yield to it)"
        if self.stopped[i]:
            return ": its safety stop holds it (something within 0.3 m ahead)"
        return ""


def initial_avoidance(n_robots: int) -> AvoidanceState:
    """No robot avoiding anything."""
    z = np.zeros(n_robots)
    def no() -> np.ndarray:
        return np.zeros(n_robots, bool)

    return AvoidanceState(no(), np.full(n_robots, -1), z, z, z, np.zeros(n_robots, int), np.ones(n_robots), z, no(),
                          np.zeros(n_robots, int), no(), no())


def hit_points(distances: np.ndarray, rays: RayGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hit points in each robot's frame, x (R, K) ahead and y (R, K) to the left, and the mask
    of rays that hit (``ray_hits`` on the fan's cosines and sines)."""
    return ray_hits(distances, rays.cos, rays.sin, rays.mount_radius)


@numba.njit(cache=True)
def ray_hits(
    distances: np.ndarray, cos: np.ndarray, sin: np.ndarray, mount: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``hit_points`` on the fan's ray cosines and sines (K,): rays that hit nothing are put 1e6 m
    away so no distance test selects them."""
    R, K = distances.shape
    lx, ly, hit = np.empty((R, K)), np.empty((R, K)), np.empty((R, K), np.bool_)
    for i in range(R):
        for k in range(K):
            hit[i, k] = distances[i, k] >= 0
            reach = distances[i, k] + mount if hit[i, k] else 1e6
            lx[i, k], ly[i, k] = reach * cos[k], reach * sin[k]
    return lx, ly, hit


@numba.njit(cache=True)
def classify_hits(
    lx: np.ndarray, ly: np.ndarray, hit: np.ndarray, poses: np.ndarray, robot_radius: float
) -> np.ndarray:
    """Index of the robot each ray hit (R, K), -1 for a static obstacle or no hit: the nearest other
    robot's centre (the first if tied), if it is within ``robot_radius + 0.15`` of the hit point."""
    R, K = lx.shape
    near2 = (robot_radius + 0.15) ** 2
    who = np.full((R, K), -1, np.int64)
    for i in range(R):
        c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        for k in range(K):
            if not hit[i, k]:
                continue
            wx = poses[i, 0] + c * lx[i, k] - s * ly[i, k]
            wy = poses[i, 1] + s * lx[i, k] + c * ly[i, k]
            best, near = np.inf, 0
            for j in range(R):
                dx, dy = wx - poses[j, 0], wy - poses[j, 1]
                d2 = dx * dx + dy * dy if j != i else np.inf
                if d2 < best:
                    best, near = d2, j
            if best < near2:
                who[i, k] = near
    return who


@numba.njit(cache=True)
def corridor_gap(lx: np.ndarray, ly: np.ndarray, half_width: float, radius: float) -> np.ndarray:
    """Free distance (R,) ahead of the robot's front inside a corridor of ``half_width``."""
    R, K = lx.shape
    gap = np.empty(R)
    for i in range(R):
        nearest = np.inf
        for k in range(K):
            if lx[i, k] > 0 and abs(ly[i, k]) < half_width:
                nearest = min(nearest, lx[i, k])
        gap[i] = nearest - radius
    return gap


class AvoidanceMode:
    """A reactive behaviour on top of the tracker, registered by name (sim.avoidance.registry).

    Built once per trial with the trial's parameters, ray fan and RNG; ``step`` is called every
    control tick with all robots' readings and returns the adjusted (v, ω) and the new state.
    The state's ``offset`` goes to the next tick's tracker (a lateral shift of the look-ahead
    point) and its ``active`` flags become the avoid_on/avoid_off events.
    """

    name: ClassVar[str] = ""

    def __init__(self, params: AvoidanceParams, rays: RayGeometry, rng: np.random.Generator) -> None:
        self.params, self.rays, self.rng = params, rays, rng

    def initial_state(self, n_robots: int) -> AvoidanceState:
        """The state at the start of a trial (no robot avoiding anything)."""
        return initial_avoidance(n_robots)

    def attach(self, boxes: np.ndarray, circles: np.ndarray, cruise_speed: float) -> None:
        """The trial's map (boxes (B, 4): xmin, ymin, xmax, ymax; discs (C, 3): cx, cy, r) and
        cruise speed, for modes that avoid the map itself (orca); the ray modes ignore it."""

    def see_command(self, target: np.ndarray, remaining: np.ndarray) -> None:
        """This tick's tracker look-ahead points (R, 2) and path left (R,), told before ``step``
        (orca aims there when the tracker's own command is unsafe); the ray modes ignore it."""

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        """Adjust the tracker's (v, ω) (R,) from the readings (R, K) at poses (R, 3); robots that
        are ``done`` (arrived) are left alone."""
        raise NotImplementedError
