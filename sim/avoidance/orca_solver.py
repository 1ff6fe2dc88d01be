"""Optimal Reciprocal Collision Avoidance (van den Berg, Guy, Lin, Manocha 2011): the math.

Pure numpy/Python, no MuJoCo. Each robot is a disc with a holonomic reference point; for
every neighbour the velocity obstacle truncated at the time horizon ``tau`` gives one
half-plane of permitted velocities (the ORCA line, each robot taking half of the smallest
change ``u`` that resolves the collision), static obstacles give hard half-planes with
full responsibility, and a 2-D linear program picks the permitted velocity nearest the
preferred one inside the speed disc. When the half-planes leave nothing, the 3-D linear
program finds the velocity that violates the soft (robot) lines least (RVO2's fallback).

A line is the row ``(px, py, dx, dy)``: point and unit direction; the permitted side is
the left one, ``det(d, v - p) >= 0``. The algorithm follows the RVO2 library.

Static obstacles: each box or disc near the robot contributes the half-plane of its
nearest point (``v · m <= (d - r) / tau_obs``, m the unit vector to that point): a
conservative stand-in for RVO2's polygon-edge lines that is exact for discs and for the
flat side of a box, and never lets the robot reach the surface within ``tau_obs``.

Differential drive: the controlled point sits ``offset`` metres ahead of the wheel axle
(feedback linearisation), so its velocity maps one-to-one to (v, omega); avoiding with
the radius enlarged by ``offset`` covers the whole body (``unicycle_from_holonomic``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from epso.params import param

EPS = 1e-9


@dataclass(frozen=True)
class OrcaParams:
    """ORCA tuning (SI units): horizons, the neighbour range and the speed disc."""

    time_horizon: float = param(3.0, 0.01, 60.0)
    """tau for other robots: avoid collisions within this many seconds."""
    obstacle_horizon: float = param(1.0, 0.01, 60.0)
    """tau for static obstacles (shorter: a robot may drive towards a wall it will turn from)."""
    neighbour_range: float = param(6.0, 0.0, 100.0)
    """Robots and obstacles farther than this (centre to centre / surface) are ignored."""
    max_speed: float = param(1.0, 0.05, 10.0)
    """Radius of the speed disc of the reference point."""
    offset: float = param(0.1, 0.0, 5.0)
    """Diff drive: the reference point's distance ahead of the axle, added to the radius."""
    safety: float = param(0.05, 0.0, 5.0)
    """Extra radius (m) on top of radius + offset, against tracking and sensing lag."""
    keep_right_rad: float = param(0.4, 0.0, 3.1416)
    """When the preferred velocity is not safe, it is turned this far clockwise before the
    program runs (a keep-right convention): exact symmetry (robots meeting dead centre in a
    circle) otherwise stalls ORCA in a standoff."""


# --------------------------------------------------------------------------- half-planes


def agent_lines(
    pos: np.ndarray, vel: np.ndarray, others_pos: np.ndarray, others_vel: np.ndarray,
    radius_sum: np.ndarray, tau: float, dt: float, responsibility: np.ndarray | float = 0.5,
) -> np.ndarray:
    """ORCA lines (J, 4) of one robot at ``pos`` with velocity ``vel`` against J neighbours.

    ``responsibility`` (scalar or (J,)) is the share of the avoidance this robot takes
    (0.5: reciprocal; 1.0 against a robot that will not avoid).
    Outside contact the line is cut by the truncated cone (the cut-off disc or a leg); in
    contact the cut-off is the disc reached in one step ``dt`` (resolve the overlap now).
    """
    rel_pos = others_pos - pos
    rel_vel = vel - others_vel
    dist2 = (rel_pos * rel_pos).sum(axis=1)
    r2 = radius_sum * radius_sum
    apart = dist2 > r2
    inv = np.where(apart, 1.0 / tau, 1.0 / dt)[:, None]
    w = rel_vel - inv * rel_pos
    w_len = np.sqrt((w * w).sum(axis=1))
    unit_w = w / np.maximum(w_len, EPS)[:, None]
    dot1 = (w * rel_pos).sum(axis=1)
    cutoff = ~apart | ((dot1 < 0) & (dot1 * dot1 > r2 * w_len * w_len))
    # cut-off disc: the smallest change pushes relVel out along w
    direction = np.column_stack([unit_w[:, 1], -unit_w[:, 0]])
    u = ((radius_sum * inv[:, 0]) - w_len)[:, None] * unit_w
    # legs: project relVel on the nearer leg of the cone
    leg = np.sqrt(np.maximum(dist2 - r2, 0.0))
    x, y = rel_pos[:, 0], rel_pos[:, 1]
    left = x * w[:, 1] - y * w[:, 0] > 0
    d_left = np.column_stack([x * leg - y * radius_sum, x * radius_sum + y * leg])
    d_right = -np.column_stack([x * leg + y * radius_sum, -x * radius_sum + y * leg])
    d_leg = np.where(left[:, None], d_left, d_right) / np.maximum(dist2, EPS)[:, None]
    u_leg = (rel_vel * d_leg).sum(axis=1)[:, None] * d_leg - rel_vel
    direction = np.where(cutoff[:, None], direction, d_leg)
    u = np.where(cutoff[:, None], u, u_leg)
    point = vel + np.reshape(np.broadcast_to(responsibility, len(u)), (-1, 1)) * u
    return np.column_stack([point, direction])


def obstacle_lines(pos: np.ndarray, nearest: np.ndarray, radius: float, tau: float) -> np.ndarray:
    """Hard half-planes (M, 4) from the nearest points (M, 2) of static obstacles:
    the speed towards each point is at most (distance - radius) / tau (negative in contact:
    move away)."""
    to = nearest - pos
    d = np.sqrt((to * to).sum(axis=1))
    m = to / np.maximum(d, EPS)[:, None]
    b = (d - radius) / tau
    point = m * b[:, None]
    direction = np.column_stack([-m[:, 1], m[:, 0]])
    return np.column_stack([point, direction])


def nearest_points(pos: np.ndarray, boxes: np.ndarray, circles: np.ndarray, reach: float) -> np.ndarray:
    """Nearest surface point (M, 2) of every box (B, 4: xmin, ymin, xmax, ymax) and disc
    (C, 3: cx, cy, r) within ``reach`` of ``pos``, nearest first."""
    pts = []
    if len(boxes):
        p = np.column_stack([np.clip(pos[0], boxes[:, 0], boxes[:, 2]), np.clip(pos[1], boxes[:, 1], boxes[:, 3])])
        pts.append(p)
    if len(circles):
        to = pos - circles[:, :2]
        d = np.maximum(np.sqrt((to * to).sum(axis=1)), EPS)
        pts.append(circles[:, :2] + to * (circles[:, 2] / d)[:, None])
    if not pts:
        return np.zeros((0, 2))
    p = np.vstack(pts)
    d = np.sqrt(((p - pos) ** 2).sum(axis=1))
    keep = np.flatnonzero(d < reach)
    return p[keep[np.argsort(d[keep], kind="stable")]]


# --------------------------------------------------------------------------- linear programs


def _det(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def _lp1(lines: list, no: int, radius: float, opt: tuple, direction_opt: bool) -> tuple | None:
    """Best point on line ``no`` inside the speed disc and the lines before it, or None."""
    px, py, dx, dy = lines[no]
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:
        return None
    sq = math.sqrt(disc)
    t_left, t_right = -dot - sq, -dot + sq
    for i in range(no):
        qx, qy, ex, ey = lines[i]
        den = _det(dx, dy, ex, ey)
        num = _det(ex, ey, px - qx, py - qy)
        if abs(den) <= EPS:
            if num < 0.0:
                return None
            continue
        t = num / den
        if den >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return None
    if direction_opt:
        t = t_right if opt[0] * dx + opt[1] * dy > 0.0 else t_left
    else:
        t = min(max(dx * (opt[0] - px) + dy * (opt[1] - py), t_left), t_right)
    return (px + t * dx, py + t * dy)


def _lp2(lines: list, radius: float, opt: tuple, direction_opt: bool) -> tuple[tuple, int]:
    """Velocity nearest ``opt`` (or furthest along it) permitted by all lines; the index of
    the first line that made it infeasible (len(lines) when feasible)."""
    ox, oy = opt
    n2 = ox * ox + oy * oy
    if direction_opt:
        result = (ox * radius, oy * radius)
    elif n2 > radius * radius:
        s = radius / math.sqrt(n2)
        result = (ox * s, oy * s)
    else:
        result = (ox, oy)
    for i, (px, py, dx, dy) in enumerate(lines):
        if _det(dx, dy, px - result[0], py - result[1]) > 0.0:
            new = _lp1(lines, i, radius, opt, direction_opt)
            if new is None:
                return result, i
            result = new
    return result, len(lines)


def _lp3(lines: list, n_hard: int, begin: int, radius: float, result: tuple) -> tuple:
    """Velocity that minimises the largest violation of the soft lines from ``begin`` on,
    keeping the first ``n_hard`` (obstacle) lines hard."""
    distance = 0.0
    for i in range(begin, len(lines)):
        px, py, dx, dy = lines[i]
        if _det(dx, dy, px - result[0], py - result[1]) <= distance:
            continue
        proj = list(lines[:n_hard])
        for j in range(n_hard, i):
            qx, qy, ex, ey = lines[j]
            det = _det(dx, dy, ex, ey)
            if abs(det) <= EPS:
                if dx * ex + dy * ey > 0.0:
                    continue
                point = (0.5 * (px + qx), 0.5 * (py + qy))
            else:
                t = _det(ex, ey, px - qx, py - qy) / det
                point = (px + t * dx, py + t * dy)
            nx, ny = ex - dx, ey - dy
            n = math.hypot(nx, ny)
            proj.append((point[0], point[1], nx / n, ny / n))
        new, fail = _lp2(proj, radius, (-dy, dx), True)
        if fail >= len(proj):
            result = new
        distance = _det(dx, dy, px - result[0], py - result[1])
    return result


def solve(lines: np.ndarray, n_hard: int, max_speed: float, preferred: np.ndarray) -> np.ndarray:
    """The new velocity (2,): nearest ``preferred`` within ``max_speed`` that every line
    permits; when none does, the least violation of the robot lines (hard lines first)."""
    rows = [tuple(map(float, r)) for r in lines]
    opt = (float(preferred[0]), float(preferred[1]))
    result, fail = _lp2(rows, max_speed, opt, False)
    if fail < len(rows):
        result = _lp3(rows, n_hard, fail, max_speed, result)
    return np.array(result)


# --------------------------------------------------------------------------- all robots


def orca_velocities(
    params: OrcaParams, pos: np.ndarray, vel: np.ndarray, preferred: np.ndarray, radius: float,
    dt: float, boxes: np.ndarray, circles: np.ndarray, active: np.ndarray | None = None,
    heading_for: np.ndarray | None = None,
) -> np.ndarray:
    """New velocities (R, 2) of all robots' reference points, each robot solving its own
    program against the others' current velocities (shared, as in a fleet) and the static
    obstacles near it. A robot whose preferred velocity is safe keeps it exactly; otherwise
    the program looks for the velocity nearest ``heading_for`` (default: the preferred one).
    Inactive robots (parked) keep their preferred velocity but are still avoided, with the
    whole responsibility on the robot that moves."""
    R = len(pos)
    active = np.ones(R, bool) if active is None else active
    r_eff = radius + params.offset + params.safety
    c, s = math.cos(params.keep_right_rad), math.sin(params.keep_right_rad)
    aim = preferred if heading_for is None else heading_for
    turned = np.asarray(aim, dtype=float) @ np.array([[c, -s], [s, c]])
    out = np.array(preferred, dtype=float)
    for i in np.flatnonzero(active):
        rel = pos - pos[i]
        near = np.flatnonzero(((rel * rel).sum(axis=1) < params.neighbour_range ** 2) & (np.arange(R) != i))
        resp = np.where(active[near], 0.5, 1.0)
        robot = agent_lines(pos[i], vel[i], pos[near], vel[near], np.full(len(near), 2.0 * r_eff),
                            params.time_horizon, dt, resp)
        pts = nearest_points(pos[i], boxes, circles, params.neighbour_range)
        hard = obstacle_lines(pos[i], pts, r_eff, params.obstacle_horizon)
        lines = np.vstack([hard, robot])
        if _permits(lines, preferred[i]) and preferred[i] @ preferred[i] <= params.max_speed ** 2:
            continue  # the preferred velocity is already safe: keep it exactly
        out[i] = solve(lines, len(hard), params.max_speed, turned[i])
    return out


def _permits(lines: np.ndarray, v: np.ndarray) -> bool:
    """True when every half-plane permits velocity v."""
    if not len(lines):
        return True
    d = lines[:, 2] * (lines[:, 1] - v[1]) - lines[:, 3] * (lines[:, 0] - v[0])
    return bool(np.all(d <= 0.0))


def holonomic_from_unicycle(pose: np.ndarray, v: np.ndarray, omega: np.ndarray, offset: float) -> np.ndarray:
    """Velocity (R, 2) of the point ``offset`` ahead of the axle under the twist (v, omega)."""
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    return np.column_stack([v * c - omega * offset * s, v * s + omega * offset * c])


def unicycle_from_holonomic(pose: np.ndarray, vel: np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """The twist (v, omega) (R,) that gives the offset point velocity ``vel`` (R, 2):
    v = u·heading, omega = u·normal / offset (exact inverse of holonomic_from_unicycle)."""
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    v = vel[:, 0] * c + vel[:, 1] * s
    omega = (-vel[:, 0] * s + vel[:, 1] * c) / offset
    return v, omega


def reference_points(pose: np.ndarray, offset: float) -> np.ndarray:
    """Positions (R, 2) of the points ``offset`` ahead of each robot's axle."""
    return pose[:, :2] + offset * np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])


def orca_step(
    params: OrcaParams, poses: np.ndarray, v: np.ndarray, omega: np.ndarray, last: np.ndarray | None,
    radius: float, dt: float, boxes: np.ndarray, circles: np.ndarray, done: np.ndarray,
    target: np.ndarray | None = None, speed: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One tick for diff-drive robots: the tracker's (v, omega) is the preferred velocity of
    each robot's offset point; where it is not safe, ORCA picks the safe velocity nearest
    ``speed`` (R,) towards the tracker's look-ahead point ``target`` (R, 2) (the tracker's
    own speed drops while it steers back to its path, which would stall a crowd). ``last``,
    each robot's previous ORCA velocity, is what the others see, as in a fleet. Velocities
    map back to (v, omega) exactly. Robots that are ``done`` stand still and are avoided by
    the others alone. Returns v, omega and the velocities to pass as ``last`` next tick."""
    pref = holonomic_from_unicycle(poses, v, omega, params.offset)
    pref[done] = 0.0
    vel = pref if last is None else np.where(done[:, None], 0.0, last)
    ref = reference_points(poses, params.offset)
    aim = None
    if target is not None and speed is not None:
        to = target - ref
        dist = np.sqrt((to * to).sum(axis=1))
        aim = to * (np.minimum(speed, dist) / np.maximum(dist, EPS))[:, None]
        aim[done] = 0.0
    new = orca_velocities(params, ref, vel, pref, radius, dt, boxes, circles, active=~done, heading_for=aim)
    v_out, w_out = unicycle_from_holonomic(poses, new, params.offset)
    untouched = np.all(np.abs(new - pref) < 1e-12, axis=1)
    v_out = np.where(untouched, v, v_out)  # nothing to avoid: the tracker's command exactly
    w_out = np.where(untouched, omega, w_out)
    return np.where(done, 0.0, v_out), np.where(done, 0.0, w_out), new
