"""Robot-robot metrics of a trial in one compiled sweep over ticks: least centre distance, least
time-to-collision and ticks within a proximity gap, per robot, in memory linear in the robots.

The numpy forms these replace built (ticks x robots x robots) arrays (chunked) or one k-d tree per
tick, which at 500 robots x 35 k ticks took minutes and, with the full-run velocity array, lifted the
result stage above 2 GB. Here each tick's pairs are visited once (i < j, both robots updated) and the
velocity of a tick is made from two rows of positions as it is needed. The arithmetic follows
sim.trial.nav_metrics operation by operation (``disc_ttc``, ``velocities``, the norm of the
difference), so every value is the same float; the least distance is ``sqrt`` of the least squared
distance, which is the least ``sqrt`` because a correctly rounded ``sqrt`` is monotone. NaN positions
(a failed trial) give NaN where numpy's minima did.
Imports numpy and numba only.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def disc_ttc_scalar(px: float, py: float, vx: float, vy: float, rs2: float, horizon: float) -> float:
    """nav_metrics.disc_ttc for one pair: relative position/velocity, squared radius sum, horizon."""
    a = vx * vx + vy * vy
    b = 2.0 * (px * vx + py * vy)
    c = (px * px + py * py) - rs2
    if c <= 0:
        return 0.0
    disc = b * b - 4.0 * a * c
    if disc < 0 or a < 1e-12:
        return horizon
    t = (-b - math.sqrt(max(disc, 0.0))) / (2.0 * a)
    if t < 0:
        return horizon
    return horizon if t > horizon else t  # NaN stays NaN, as np.minimum


@numba.njit(cache=True)
def _tick_velocities(pos: np.ndarray, t: int, dt: float, vel: np.ndarray) -> None:
    """Row ``t`` of nav_metrics.velocities(pos, dt) into ``vel`` (R, 2): backward difference, row 0 = row 1."""
    n = pos.shape[0]
    s = t if t > 0 else (1 if n > 1 else 0)
    for i in range(pos.shape[1]):
        for k in range(2):
            vel[i, k] = (pos[s, i, k] - pos[s - 1 if s > 0 else 0, i, k]) / dt


@numba.njit(cache=True)
def _finite_tick(pos: np.ndarray, t: int, vel: np.ndarray) -> bool:
    """Whether tick ``t``'s positions and the velocities ``vel`` hold no NaN (else the all-pairs path)."""
    for i in range(pos.shape[1]):
        for k in range(2):
            if pos[t, i, k] != pos[t, i, k] or vel[i, k] != vel[i, k]:
                return False
    return True


@numba.njit(cache=True)
def _sep_all_pairs(pos: np.ndarray, t: int, best: np.ndarray) -> None:
    """Tick ``t``'s squared distances into ``best`` over every pair (a NaN sticks, as np.minimum)."""
    R = pos.shape[1]
    for i in range(R):
        xi, yi = pos[t, i, 0], pos[t, i, 1]
        for j in range(i + 1, R):
            dx = xi - pos[t, j, 0]
            dy = yi - pos[t, j, 1]
            d2 = dx * dx + dy * dy
            if d2 < best[i] or d2 != d2:
                best[i] = d2
            if d2 < best[j] or d2 != d2:
                best[j] = d2


@numba.njit(cache=True)
def _sep_scan(pos: np.ndarray, t: int, order: np.ndarray, k: int, step: int, best: np.ndarray) -> None:
    """Robot order[k]'s least squared distance at tick ``t``, scanning the x-sorted robots one way (``step``
    +1 or -1) until the x gap alone exceeds its best so far (fl(dx*dx) <= fl(dx*dx + dy*dy): exact)."""
    i = order[k]
    xi, yi = pos[t, i, 0], pos[t, i, 1]
    m = k + step
    while 0 <= m < order.shape[0]:
        j = order[m]
        dx = xi - pos[t, j, 0]
        if dx * dx > best[i]:
            return
        dy = yi - pos[t, j, 1]
        d2 = dx * dx + dy * dy
        if d2 < best[i]:
            best[i] = d2
        m += step


@numba.njit(cache=True)
def min_separation_sweep(pos: np.ndarray) -> np.ndarray:
    """(R,) least centre-to-centre distance of each robot to any other over positions (T, R, 2); inf alone.
    Per tick a sort by x and a sweep bounded by each robot's best so far (all pairs on a tick with NaN)."""
    R = pos.shape[1]
    best = np.full(R, np.inf)
    none = np.zeros((R, 2))
    for t in range(pos.shape[0]):
        if not _finite_tick(pos, t, none):
            _sep_all_pairs(pos, t, best)
            continue
        order = np.argsort(pos[t, :, 0])
        for k in range(R):
            _sep_scan(pos, t, order, k, 1, best)
            _sep_scan(pos, t, order, k, -1, best)
    return np.sqrt(best)


MARGIN = 1e-6
"""Slack (relative in time, absolute in s and m) of the TTC window: far above the rounding of disc_ttc."""


@numba.njit(cache=True)
def _ttc_all_pairs(pos: np.ndarray, t: int, vel: np.ndarray, geo: np.ndarray, ttc: np.ndarray,
                   near: np.ndarray) -> None:
    """Tick ``t`` over every pair, NaN as numpy has it: a NaN TTC sticks, a NaN gap makes the tick's least
    gap NaN (not near). ``geo`` = (radius sum, its square, proximity gap, horizon)."""
    R = pos.shape[1]
    flag = np.zeros(R, np.bool_)
    bad = np.zeros(R, np.bool_)
    for i in range(R):
        xi, yi, ui, wi = pos[t, i, 0], pos[t, i, 1], vel[i, 0], vel[i, 1]
        for j in range(i + 1, R):
            dx = pos[t, j, 0] - xi
            dy = pos[t, j, 1] - yi
            gap = math.sqrt(dx * dx + dy * dy) - geo[0]
            if gap < geo[2]:
                flag[i] = flag[j] = True
            elif gap != gap:
                bad[i] = bad[j] = True
            tt = disc_ttc_scalar(dx, dy, vel[j, 0] - ui, vel[j, 1] - wi, geo[1], geo[3])
            if tt < ttc[i] or tt != tt:
                ttc[i] = tt
            if tt < ttc[j] or tt != tt:
                ttc[j] = tt
    for i in range(R):
        near[i] += flag[i] and not bad[i]


@numba.njit(cache=True)
def _ttc_scan(pos: np.ndarray, t: int, vel: np.ndarray, order: np.ndarray, k: int, step: int,  # noqa: PLR0913
              reach: float, geo: np.ndarray, ttc: np.ndarray) -> bool:
    """Robot order[k]'s least TTC at tick ``t`` over the x-sorted robots one way (``step`` +/-1), up to the x
    gap no pair can close within its best so far at relative speed <= ``reach``; whether one is near."""
    i = order[k]
    xi, yi, ui, wi = pos[t, i, 0], pos[t, i, 1], vel[i, 0], vel[i, 1]
    found = False
    m = k + step
    while 0 <= m < order.shape[0]:
        j = order[m]
        dx = pos[t, j, 0] - xi
        window = geo[0] + reach * (ttc[i] * (1.0 + MARGIN) + MARGIN) + MARGIN
        if not found:
            window = max(window, geo[0] + geo[2] + MARGIN)
        if abs(dx) > window:
            return found
        dy = pos[t, j, 1] - yi
        if math.sqrt(dx * dx + dy * dy) - geo[0] < geo[2]:
            found = True
        tt = disc_ttc_scalar(dx, dy, vel[j, 0] - ui, vel[j, 1] - wi, geo[1], geo[3])
        if tt < ttc[i]:
            ttc[i] = tt
        m += step
    return found


@numba.njit(cache=True)
def ttc_near_sweep(pos: np.ndarray, dt: float, radius: float, near_gap: float,  # noqa: PLR0913
                   horizon: float) -> tuple[np.ndarray, np.ndarray]:
    """(R,) least time-to-collision (discs of ``radius``, constant velocity, capped at ``horizon``) and
    (R,) count of ticks with another robot's surface closer than ``near_gap``, over positions (T, R, 2).
    Per tick a sort by x and a sweep bounded by the distance each robot's best TTC can still be beaten
    from (radius sum + (own speed + fastest speed) x best); all pairs on a tick with NaN."""
    T, R = pos.shape[0], pos.shape[1]
    rs = 2.0 * radius
    geo = np.array([rs, rs * rs, near_gap, horizon])
    ttc = np.full(R, horizon)
    near = np.zeros(R, np.int64)
    vel = np.zeros((R, 2))
    for t in range(T):
        _tick_velocities(pos, t, dt, vel)
        if not _finite_tick(pos, t, vel):
            _ttc_all_pairs(pos, t, vel, geo, ttc, near)
            continue
        speed = np.sqrt(vel[:, 0] * vel[:, 0] + vel[:, 1] * vel[:, 1])
        fastest = 0.0  # a loop, not speed.max(): that lowering imports scipy.linalg on a cache load
        for k in range(R):
            fastest = max(fastest, speed[k])  # speeds are finite and >= 0 on a finite tick
        order = np.argsort(pos[t, :, 0])
        for k in range(R):
            reach = (speed[order[k]] + fastest) * (1.0 + MARGIN)
            ahead = _ttc_scan(pos, t, vel, order, k, 1, reach, geo, ttc)
            behind = _ttc_scan(pos, t, vel, order, k, -1, reach, geo, ttc)
            near[order[k]] += ahead or behind
    return ttc, near
