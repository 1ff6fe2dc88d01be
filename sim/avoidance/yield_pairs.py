"""The yield mode's per-pair stages, compiled (numba): who sees whom, who yields, the sidestep.

Plain loops over robots i and pairs (i, j), j as seen from i (``rel[i, j] = p_j - p_i``), in the
order of the arithmetic the mode was specified with (sim.avoidance.yielding has the behaviour).
``K`` is the mode's constants (``YieldConstants``); ``field`` arrays are sim.avoidance.room's map.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from sim.avoidance.common import SQ_AHEAD, SQ_ASIDE, SQ_REVERSE, SQ_WAIT, AvoidanceParams, classify_hits
from sim.avoidance.room import creep_fits, lateral_room, passing_place_ahead


class YieldConstants(NamedTuple):
    """AvoidanceParams' numbers the kernels use (a numba-typed record), plus the fan's rim radius."""

    radius: float
    stop_gap: float
    slow_gap: float
    yield_range: float
    yield_offset: float
    offset_rate: float
    creep_speed: float
    wait_gap: float
    hold_time: float
    conflict_horizon: float
    backoff_speed: float
    backout_speed: float
    pass_gap: float
    turn_rate: float
    mount: float
    reach: float
    """Other robots within this centre distance are worth a closer look (rim + yield_range + radius)."""


def yield_constants(p: AvoidanceParams, mount: float) -> YieldConstants:
    """The kernels' constants from the mode's parameters and the fan's rim radius."""
    reach = float(mount + p.yield_range + p.robot_radius)
    return YieldConstants(p.robot_radius, p.stop_gap, p.slow_gap, p.yield_range, p.yield_offset, p.offset_rate,
                          p.creep_speed, p.wait_gap, p.hold_time, p.conflict_horizon, p.backoff_speed,
                          p.backout_speed, p.pass_gap, p.turn_rate, float(mount), reach)


@numba.njit(cache=True)
def relative(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """rel x, y (R, R): p_j - p_i; squared distance (R, R), +inf on the diagonal."""
    R = poses.shape[0]
    rx, ry, d2 = np.empty((R, R)), np.empty((R, R)), np.empty((R, R))
    for i in range(R):
        for j in range(R):
            rx[i, j], ry[i, j] = poses[j, 0] - poses[i, 0], poses[j, 1] - poses[i, 1]
            d2[i, j] = rx[i, j] * rx[i, j] + ry[i, j] * ry[i, j] if i != j else np.inf
    return rx, ry, d2


@numba.njit(cache=True)
def seen_by(K: YieldConstants, lx: np.ndarray, ly: np.ndarray, hit: np.ndarray, poses: np.ndarray,
            dist: np.ndarray) -> np.ndarray:
    """(R, R): a ray of i hit j, or j is so close that its body must block i's fan."""
    R = poses.shape[0]
    who = classify_hits(lx, ly, hit, poses, K.radius)
    seen = np.zeros((R, R), np.bool_)
    for i in range(R):
        for k in range(who.shape[1]):
            if who[i, k] >= 0:
                seen[i, who[i, k]] = True
        for j in range(R):
            seen[i, j] = seen[i, j] or dist[i, j] < 2.0 * K.radius + 1.0
    return seen


@numba.njit(cache=True)
def conflicts(K: YieldConstants, rx: np.ndarray, ry: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """(R, R): the closest approach at the intended velocities (fleet-shared intent) comes within
    ``conflict_horizon`` seconds and closer than a clear pass."""
    R = rx.shape[0]
    clear_pass = 2.0 * K.radius + 0.5
    out = np.zeros((R, R), np.bool_)
    for i in range(R):
        for j in range(R):
            dvx, dvy = vx[j] - vx[i], vy[j] - vy[i]
            dv2 = dvx * dvx + dvy * dvy
            t = -(rx[i, j] * dvx + ry[i, j] * dvy) / max(dv2, 1e-9) if dv2 > 1e-9 else np.inf
            tc = min(max(t, 0.0), 1e3)
            mx, my = rx[i, j] + tc * dvx, ry[i, j] + tc * dvy
            out[i, j] = t > 0 and t < K.conflict_horizon and math.sqrt(mx * mx + my * my) < clear_pass
    return out


@numba.njit(cache=True)
def who_yields(  # noqa: PLR0913
    K: YieldConstants, higher: np.ndarray, dist: np.ndarray, yielding0: np.ndarray, partner0: np.ndarray,
    hold0: np.ndarray, dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each robot yields to the nearest earlier robot that triggers it (``higher[i, j]``), and keeps
    yielding ``hold_time`` after: yielding, partner (-1 none), hold left, whether it has a partner,
    and the gap (m, surface to surface) to that partner (inf without one)."""
    R = dist.shape[0]
    yielding, has = np.zeros(R, np.bool_), np.zeros(R, np.bool_)
    partner, hold, gap = np.full(R, -1, np.int64), np.empty(R), np.full(R, np.inf)
    for i in range(R):
        best, near, trigger = np.inf, 0, False
        for j in range(R):
            if higher[i, j]:
                trigger = True
                if dist[i, j] - 2.0 * K.radius < best:
                    best, near = dist[i, j] - 2.0 * K.radius, j
        hold[i] = K.hold_time if trigger else max(hold0[i] - dt, 0.0)
        yielding[i] = trigger or (yielding0[i] and hold[i] > 0)
        partner[i] = near if trigger else (partner0[i] if yielding[i] else -1)
        has[i] = yielding[i] and partner[i] >= 0
        if trigger:
            gap[i] = best
        elif has[i]:
            gap[i] = dist[i, partner[i]] - 2.0 * K.radius
    return yielding, partner, hold, has, gap


@numba.njit(cache=True)
def choose_side(K: YieldConstants, lx: np.ndarray, ly: np.ndarray, i: int, side0: float, y_partner: float) -> float:
    """The side a fresh step-aside goes to: away from where the partner passes; straight down our
    line, towards the freer side by the rays (+1 left, -1 right)."""
    room_r, room_l = np.inf, np.inf
    for k in range(lx.shape[1]):
        d = math.sqrt(lx[i, k] * lx[i, k] + ly[i, k] * ly[i, k])
        if ly[i, k] < 0:
            room_r = min(room_r, d)
        if ly[i, k] > 0:
            room_l = min(room_l, d)
    if abs(y_partner) > 0.2:
        return -np.sign(y_partner)
    return 1.0 if room_l > room_r + 0.5 else -1.0


@numba.njit(cache=True)
def head_min(a: np.ndarray, w: int) -> float:
    """``a[:w].min()`` as numba computes it (the first NaN wins), in a loop: numba's lives in numba.np.arraymath,
    whose import (scipy.linalg, to probe BLAS) loading this kernel from the cache would then pay (sim.jit.light)."""
    n = min(w, a.shape[0])
    if n <= 0:
        raise ValueError("zero-size array to reduction operation minimum which has no identity")
    m = a[0]
    if math.isnan(m):
        return m
    for k in range(1, n):
        if math.isnan(a[k]):
            return a[k]
        if a[k] < m:
            m = a[k]
    return m


@numba.njit(cache=True)
def ahead_phase(  # noqa: PLR0913
    K: YieldConstants, pose: np.ndarray, side: float, sq: int, squeeze0: int, need: float, apart: float,
    toward: float, lat: np.ndarray, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> tuple[int, float]:
    """A fresh reverse-out becomes a drive on to a passing place ahead (SQ_AHEAD, and its side) where nothing
    straight behind is one but one lies ahead short of the partner (``apart``, centre distance) by 2r + 1 m,
    facing the partner down its line (within 20 degrees); while driving on it is looked for again, and
    gone (passed, or the partner too close), the yielder reverses out instead (SQ_REVERSE)."""
    limit = apart - 2.0 * K.radius - 1.0
    if not ((sq == SQ_REVERSE and squeeze0 == 0) or sq == SQ_AHEAD):
        return sq, side
    if limit > 0 and math.cos(pose[2] - toward) > 0.94:
        there, way = passing_place_ahead(pose[0], pose[1], pose[2], need, K.radius, limit, lat, centre, half, circles)
        if there >= 0:
            return SQ_AHEAD, way
    return SQ_REVERSE, side


@numba.njit(cache=True)
def map_room(  # noqa: PLR0913
    K: YieldConstants, pose: np.ndarray, side: float, fresh: bool, head_on: bool, has: bool, lateral: float,
    squeeze0: int, offset0: float, apart: float, toward: float, ahead: np.ndarray, lat: np.ndarray,
    centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> tuple[float, float, int]:
    """Side, offset limit and narrow-passage phase of one head-on (or squeezing) yielder by the map.

    With no room to let its partner pass (here or 1 m ahead) it reverses out until there is room here
    and 1 m ahead (SQ_REVERSE), turns and drives aside off the partner's line (SQ_ASIDE: ``aside`` is
    its distance from that line, ``lateral`` signed, + left of the partner), and waits there (SQ_WAIT)
    until it no longer yields; or it drives on to a passing place ahead (SQ_AHEAD, ``ahead_phase``).
    ``toward`` is the heading that faces the partner along its line (the creep aside turns off it).
    """
    need = 2.0 * K.radius + K.pass_gap
    aside = abs(lateral)
    sgn = -1.0 if side == 0 else side
    room = lateral_room(pose[0], pose[1], pose[2], sgn, ahead, lat, K.radius, centre, half, circles)
    other = lateral_room(pose[0], pose[1], pose[2], -sgn, ahead, lat, K.radius, centre, half, circles)
    # a choice goes where the map has room to pass, if only the other side has it
    # (reversing: by the window that ends the reverse, so a bay on the other side is found too)
    w = 2 if squeeze0 == SQ_REVERSE else len(ahead)
    if (fresh or squeeze0 == SQ_REVERSE) and head_min(room, w) < need and head_min(other, w) >= need:
        side, room = -sgn, other
    elif squeeze0 > 0:
        side = sgn
    sq = squeeze0
    if sq == 0 and head_on and abs(offset0) < 0.3 and min(room[0], room[1]) < need:
        sq = SQ_REVERSE
    sq, side = ahead_phase(K, pose, side, sq, squeeze0, need, apart, toward, lat, centre, half, circles)
    off = -side * lateral  # how far to the creep's side of the partner's line (left of it is right of ``toward``)
    if sq == SQ_AHEAD and creep_fits(pose[0], pose[1], toward, side, need, K.radius, centre, half, circles, off):
        sq = SQ_ASIDE
    # out of the reverse where the disc's way aside fits (here and 1 m on, where the 60 degree turn
    # aside ends): asking 2 m as well kept a bay narrower than 2 m + 2r out of reach (issue 23 item 13)
    # ... and where the creep aside itself (60 degrees off the partner's line) fits: round a corner the two differ
    if sq == SQ_REVERSE and min(room[0], room[1]) >= need and creep_fits(pose[0], pose[1], toward, side, need,
                                                                          K.radius, centre, half, circles, off):
        sq = SQ_ASIDE
    if sq == SQ_ASIDE and aside >= need:
        sq = SQ_WAIT
    if not has:
        sq = 0
    return side, min(K.yield_offset, max(room[0], abs(offset0))), sq


@numba.njit(cache=True)
def pairs(  # noqa: PLR0913
    K: YieldConstants, lx: np.ndarray, ly: np.ndarray, hit: np.ndarray, poses: np.ndarray, v: np.ndarray,
    rx: np.ndarray, ry: np.ndarray, dist: np.ndarray, done: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """j in i's frame (xj ahead, yj to the left), headings' cos/sin and intended velocities (R,),
    conflicts, and ``higher[i, j]``: j is earlier, seen ahead within reach, in i's lane or on a
    collision course, and neither has arrived."""
    R = poses.shape[0]
    c, s = np.empty(R), np.empty(R)
    for i in range(R):
        c[i], s[i] = math.cos(poses[i, 2]), math.sin(poses[i, 2])
    xj, yj = np.empty((R, R)), np.empty((R, R))
    for i in range(R):
        for j in range(R):
            xj[i, j] = c[i] * rx[i, j] + s[i] * ry[i, j]
            yj[i, j] = c[i] * ry[i, j] - s[i] * rx[i, j]
    seen = seen_by(K, lx, ly, hit, poses, dist)
    vx, vy = v * c, v * s
    conflict = conflicts(K, rx, ry, vx, vy)
    wide = 2.0 * K.radius + 0.4
    higher = np.zeros((R, R), np.bool_)
    for i in range(R):
        for j in range(i):
            higher[i, j] = (seen[i, j] and xj[i, j] > 0 and dist[i, j] < K.reach
                            and (conflict[i, j] or abs(yj[i, j]) < wide) and not done[i] and not done[j])
    return xj, yj, c, s, vx, vy, conflict, higher


@numba.njit(cache=True)
def sidestep(  # noqa: PLR0913
    K: YieldConstants, lx: np.ndarray, ly: np.ndarray, poses: np.ndarray, rx: np.ndarray, ry: np.ndarray,
    yj: np.ndarray, c: np.ndarray, s: np.ndarray, partner: np.ndarray, has: np.ndarray, yielding: np.ndarray,
    side0: np.ndarray, offset0: np.ndarray, squeeze0: np.ndarray, dt: float, has_map: bool, ahead: np.ndarray,
    lat: np.ndarray, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Head-on meetings (the partner faces us and comes down our line): the side to step to, the new
    offset, and with the map the narrow-passage phase (``map_room``). Returns head_on, side, offset, squeeze."""
    R = poses.shape[0]
    wide, step = 2.0 * K.radius + 0.4, K.offset_rate * dt
    head_on, side, offset = np.zeros(R, np.bool_), np.empty(R), np.empty(R)
    squeeze = squeeze0.copy()
    for i in range(R):
        pj = max(partner[i], 0)
        facing = math.cos(poses[pj, 2] - poses[i, 2]) < -0.5
        head_on[i] = (has[i] and facing and abs(yj[i, pj]) < wide) or (has[i] and offset0[i] != 0 and facing)
        fresh = head_on[i] and side0[i] == 0
        side[i] = choose_side(K, lx, ly, i, side0[i], yj[i, pj]) if fresh else side0[i]
        if not yielding[i]:
            side[i] = 0.0
        limit = K.yield_offset
        if has_map and (head_on[i] or squeeze0[i] != 0):
            lateral = c[pj] * -ry[i, pj] - s[pj] * -rx[i, pj]
            apart = math.sqrt(rx[i, pj] * rx[i, pj] + ry[i, pj] * ry[i, pj])
            side[i], limit, squeeze[i] = map_room(K, poses[i], side[i], fresh, head_on[i], has[i], lateral, squeeze0[i],
                                                  offset0[i], apart, poses[pj, 2] + np.pi, ahead, lat, centre,
                                                  half, circles)
        target = side[i] * limit if head_on[i] and squeeze[i] == 0 else 0.0
        offset[i] = offset0[i] + min(max(target - offset0[i], -step), step)
    return head_on, side, offset, squeeze
