"""What the map allows a yielding robot: lateral room for a sidestep, and a guard against shelves.

Per-robot kernels (numba, called from the yield kernel) over a static distance field
(``MapField``: the map ``AvoidanceMode.attach`` receives, as epso.geometry's signed distance,
whose per-point formulas are compiled here unchanged): probes beside and ahead of a robot say
how far it may step aside, and the guard stops a robot whose next motion would bring its disc
within a few millimetres of a shelf or wall (shallow approaches the rays' footprint corridor misses).
``map_distance`` is the one compiled point distance of the project: sim.backends.proximity's contact
gate takes it from here (this package imports nothing of sim, so the backends may import it).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from epso.geometry import box_centres, box_point_distance, circle_point_distance

PROBE_STEP_M = 0.1
"""Lateral spacing of the room probes."""
GUARD_MARGIN_M = 0.005
"""The guard stops a robot whose predicted centre comes closer than radius + this to a shelf."""
STOP_DECEL = 3.0
"""Deceleration (m/s²) the guard assumes when it looks ahead (the wheels' torque limit)."""
ROOM_MARGIN_M = 0.05
"""The disc keeps this much from every shelf and wall on its way out to the side."""

_box = numba.njit(cache=True)(box_point_distance)
_circle = numba.njit(cache=True)(circle_point_distance)


class MapField:
    """The trial's shelves and walls (boxes (B, 4), discs (C, 3)) as the kernels take them: box centres
    and half-sizes (B, 2) each, discs (C, 3); ``present`` is False for a mode that has no map attached."""

    def __init__(self, boxes: np.ndarray, circles: np.ndarray, present: bool = True) -> None:
        self.boxes, self.circles = np.asarray(boxes, float).reshape(-1, 4), np.asarray(circles, float).reshape(-1, 3)
        self.centre, self.half = (np.ascontiguousarray(a) for a in box_centres(self.boxes))
        self.present = present


def probe_offsets(max_offset: float) -> np.ndarray:
    """Lateral offsets (L,) of the room probes: PROBE_STEP_M, 2 PROBE_STEP_M, ... up to ``max_offset``."""
    return np.arange(PROBE_STEP_M, max_offset + 1e-9, PROBE_STEP_M)


@numba.njit(cache=True)
def map_distance(x: float, y: float, centre: np.ndarray, half: np.ndarray, circles: np.ndarray) -> float:
    """Signed distance of the point (x, y) to the nearest shelf or wall (inf if none)."""
    d = np.inf
    for b in range(centre.shape[0]):
        d = min(d, _box(x, y, centre[b, 0], centre[b, 1], half[b, 0], half[b, 1]))
    for c in range(circles.shape[0]):
        d = min(d, _circle(x, y, circles[c, 0], circles[c, 1], circles[c, 2]))
    return d


@numba.njit(cache=True)
def lateral_room(  # noqa: PLR0913
    x: float, y: float, heading: float, side: float, ahead: np.ndarray, lat: np.ndarray, radius: float,
    centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> np.ndarray:
    """Room (A,): how far (m, a multiple of PROBE_STEP_M, up to the last of the offsets ``lat``) a robot at
    (x, y, heading) can step to ``side`` (+1 left, -1 right) at each distance ``ahead`` along its heading,
    with the disc keeping ROOM_MARGIN_M from every shelf and wall there and on the way out."""
    c, s = math.cos(heading), math.sin(heading)
    lx, ly = -s * side, c * side
    need = radius + ROOM_MARGIN_M
    room = np.zeros(len(ahead))
    for a in range(len(ahead)):
        bx, by = x + ahead[a] * c, y + ahead[a] * s
        if map_distance(bx, by, centre, half, circles) < need:
            continue
        n = 0
        while n < len(lat) and map_distance(bx + lat[n] * lx, by + lat[n] * ly, centre, half, circles) >= need:
            n += 1
        room[a] = n * PROBE_STEP_M
    return room


@numba.njit(cache=True)
def shelf_guard(  # noqa: PLR0913
    x: float, y: float, heading: float, v: float, dt: float, radius: float,
    centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> bool:
    """True where driving at ``v`` (forward or back) would bring the disc within GUARD_MARGIN_M of a
    shelf or wall before the robot could stop, closer than it is now."""
    if v == 0:
        return False
    reach = abs(v) * 2.0 * dt + v * v / (2.0 * STOP_DECEL) + 0.02
    step = np.sign(v) * reach
    then = map_distance(x + math.cos(heading) * step, y + math.sin(heading) * step, centre, half, circles)
    return then < radius + GUARD_MARGIN_M and then < map_distance(x, y, centre, half, circles)


REVERSE_LOOK_M = 6.0
"""How far back the reverse-out looks for the way out (a longer free run counts as this)."""
REVERSE_STEP_RAD = math.pi / 36.0
"""Angular spacing (5 degrees) of the directions the reverse-out weighs when the way straight back is shut."""
CREEP_ANGLE = math.pi / 3.0
"""The step aside's creep: 60 degrees off the line towards the partner (sim.avoidance.yielding.squeeze_speeds)."""


@numba.njit(cache=True)
def free_run(  # noqa: PLR0913
    x: float, y: float, heading: float, radius: float, limit: float, centre: np.ndarray, half: np.ndarray,
    circles: np.ndarray,
) -> float:
    """How far (m, PROBE_STEP_M steps and ``limit`` itself) the disc at (x, y) can move along ``heading``
    keeping ROOM_MARGIN_M from every shelf and wall (or, where it is closer already, getting no closer)."""
    c, s = math.cos(heading), math.sin(heading)
    need = min(radius + ROOM_MARGIN_M, map_distance(x, y, centre, half, circles))
    n = int(math.ceil(limit / PROBE_STEP_M - 1e-9))
    run = 0.0
    for k in range(1, n + 1):
        d = min(k * PROBE_STEP_M, limit)
        if map_distance(x + d * c, y + d * s, centre, half, circles) < need:
            break
        run = d
    return run


@numba.njit(cache=True)
def reverse_turn(  # noqa: PLR0913
    x: float, y: float, heading: float, radius: float, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> float:
    """The turn (rad, + counter-clockwise) that points a reversing robot's rear down the longest way back
    within 90 degrees, where the way straight back is shut within REVERSE_LOOK_M and another is at least
    1 m and REVERSE_LOOK_M / 2 longer (a corner of an L: the rear follows the corridor round it); 0 where
    straight back is open or nothing is better (a dead end: the robot stands, as before)."""
    back = heading + math.pi
    run0 = free_run(x, y, back, radius, REVERSE_LOOK_M, centre, half, circles)
    if run0 >= REVERSE_LOOK_M:
        return 0.0
    best, turn = run0, 0.0
    for k in range(1, 19):
        for sgn in (1.0, -1.0):
            r = free_run(x, y, back + sgn * k * REVERSE_STEP_RAD, radius, REVERSE_LOOK_M, centre, half, circles)
            if r > best + 1e-9:
                best, turn = r, sgn * k * REVERSE_STEP_RAD
    return turn if best >= max(run0 + 1.0, 0.5 * REVERSE_LOOK_M) else 0.0


@numba.njit(cache=True)
def creep_fits(  # noqa: PLR0913
    x: float, y: float, heading: float, side: float, need: float, radius: float, centre: np.ndarray,
    half: np.ndarray, circles: np.ndarray, off: float = 0.0,
) -> bool:
    """The step aside's creep from (x, y) (CREEP_ANGLE off ``heading``, the line, to ``side``, until ``need`` off
    the line; ``off`` is how far to that side of it the robot is already) keeps the disc clear of the map all
    the way (from the line's other side the creep is the longer: round a corner the robot's sides and the
    line's differ)."""
    length = max(need - off, 0.0) / math.sin(CREEP_ANGLE)
    return free_run(x, y, heading + side * CREEP_ANGLE, radius, length, centre, half, circles) >= length - 1e-9


@numba.njit(cache=True)
def passing_place_ahead(  # noqa: PLR0913
    x: float, y: float, heading: float, need: float, radius: float, limit: float, lat: np.ndarray,
    centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> tuple[float, float]:
    """Where a robot at (x, y, heading) with no room beside it can get out of the way ahead of it: the
    distance (m, PROBE_STEP_M steps up to ``limit``, along the free way ahead) to the first place where the
    creep aside fits (``creep_fits``), and its side; (-1, 0) if there is none, or if a passing place lies
    straight behind it (the reverse-out's, preferred as before: ``lateral_room`` of ``need`` beside it)."""
    back = heading + math.pi
    run = free_run(x, y, back, radius, 4.0 * limit, centre, half, circles)
    here = np.zeros(1)
    for k in range(int(run / PROBE_STEP_M) + 1):
        bx, by = x + k * PROBE_STEP_M * math.cos(back), y + k * PROBE_STEP_M * math.sin(back)
        for sgn in (1.0, -1.0):
            if lateral_room(bx, by, heading, sgn, here, lat, radius, centre, half, circles)[0] >= need:
                return -1.0, 0.0
    run = free_run(x, y, heading, radius, limit, centre, half, circles)
    for k in range(int(run / PROBE_STEP_M + 1e-9) + 1):
        ax, ay = x + k * PROBE_STEP_M * math.cos(heading), y + k * PROBE_STEP_M * math.sin(heading)
        for sgn in (1.0, -1.0):
            if creep_fits(ax, ay, heading, sgn, need, radius, centre, half, circles):
                return k * PROBE_STEP_M, sgn
    return -1.0, 0.0


WEDGE_TURN_RAD = math.pi / 6.0
"""A robot the shelf guard stops weighs the ways this far either side of its heading."""


@numba.njit(cache=True)
def wedge_turn(  # noqa: PLR0913
    x: float, y: float, heading: float, radius: float, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> float:
    """Which way (+1 counter-clockwise, -1, or 0: as the tracker wants) a robot the shelf guard stops turns in
    place: towards the side whose way ahead (WEDGE_TURN_RAD off the heading) runs 2r further than straight on,
    and further than the other side's. A robot wedged on a shelf's corner by a tracker that cuts it (leaving
    a bay) turns off the corner instead of standing against it for good."""
    look = 4.0 * radius
    on = free_run(x, y, heading, radius, look, centre, half, circles)
    left = free_run(x, y, heading + WEDGE_TURN_RAD, radius, look, centre, half, circles)
    right = free_run(x, y, heading - WEDGE_TURN_RAD, radius, look, centre, half, circles)
    if max(left, right) < on + 2.0 * radius:
        return 0.0
    return 1.0 if left > right else -1.0
