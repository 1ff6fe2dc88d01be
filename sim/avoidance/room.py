"""What the map allows a yielding robot: lateral room for a sidestep, and a guard against shelves.

Pure numpy over a static distance field (``MapField``: the map ``AvoidanceMode.attach``
receives, as epso.geometry's signed distance): probes beside and ahead of each robot say
how far it may step aside, and the guard stops a robot whose next motion would bring its disc
within a few millimetres of a shelf or wall (shallow approaches the rays' footprint corridor misses).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from epso.geometry import signed_distance

PROBE_STEP_M = 0.1
"""Lateral spacing of the room probes."""
GUARD_MARGIN_M = 0.005
"""The guard stops a robot whose predicted centre comes closer than radius + this to a shelf."""
STOP_DECEL = 3.0
"""Deceleration (m/s²) the guard assumes when it looks ahead (the wheels' torque limit)."""


class MapField:
    """The trial's shelves and walls (boxes (B, 4), discs (C, 3)) as a signed distance (epso.geometry)."""

    def __init__(self, boxes: np.ndarray, circles: np.ndarray) -> None:
        self.boxes, self.circles = np.asarray(boxes, float).reshape(-1, 4), np.asarray(circles, float).reshape(-1, 3)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """(N,) signed distance of points (N, 2) to the nearest shelf or wall (inf if none)."""
        return signed_distance(points, self.boxes, self.circles)


def lateral_room(
    field: Any, poses: np.ndarray, side: np.ndarray, ahead: np.ndarray, radius: float, max_offset: float,
    margin: float = 0.05,
) -> np.ndarray:
    """Room (R, A): how far (m, multiples of PROBE_STEP_M up to ``max_offset``) each robot can
    step to ``side`` (+1 left, -1 right) of its heading at each distance ``ahead`` (A,) along it,
    with the disc keeping ``margin`` from every shelf and wall on the way out."""
    R, A = len(poses), len(ahead)
    lat = np.arange(PROBE_STEP_M, max_offset + 1e-9, PROBE_STEP_M)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    fwd = np.stack([c, s], axis=1)
    left = np.stack([-s, c], axis=1) * side[:, None]
    pts = (poses[:, None, None, :2] + ahead[None, :, None, None] * fwd[:, None, None, :]
           + lat[None, None, :, None] * left[:, None, None, :])
    ok = field.signed_distance(pts.reshape(-1, 2)).reshape(R, A, len(lat)) >= radius + margin
    base = field.signed_distance((poses[:, None, :2] + ahead[None, :, None] * fwd[:, None, :]).reshape(-1, 2))
    ok &= (base.reshape(R, A) >= radius + margin)[..., None]
    return np.cumprod(ok, axis=2).sum(axis=2) * PROBE_STEP_M


def shelf_guard(field: Any, poses: np.ndarray, v: np.ndarray, dt: float, radius: float) -> np.ndarray:
    """(R,) True where driving at ``v`` (forward or back) would bring the disc within
    GUARD_MARGIN_M of a shelf or wall before the robot could stop, closer than it is now."""
    reach = np.abs(v) * 2.0 * dt + v * v / (2.0 * STOP_DECEL) + 0.02
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    step = np.sign(v) * reach
    nxt = poses[:, :2] + np.stack([c * step, s * step], axis=1)
    both = field.signed_distance(np.concatenate([poses[:, :2], nxt]))
    now, then = both[: len(v)], both[len(v):]
    return (v != 0) & (then < radius + GUARD_MARGIN_M) & (then < now)
