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
