"""``yield`` (default, ours): the robot later in scenario order yields to an earlier one seen ahead.

When they meet head-on it steps aside (a lateral offset of the look-ahead point towards the
freer side) and creeps; when crossing or following it slows and waits. The other robot keeps
going. A safety stop halts any robot when something lies in its footprint corridor closer
than ``stop_gap`` ahead, so a path that runs into a shelf ends stuck, honestly, instead of
being repaired here. With the map (sim.avoidance.room), the sidestep goes only as far as the
shelves allow; where they leave no room to let the other pass, the yielder reverses out to a
place that does (a passing place), and no motion may bring a disc onto a shelf or wall.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from sim.avoidance.common import (
    SQ_ASIDE,
    SQ_REVERSE,
    SQ_WAIT,
    AvoidanceMode,
    AvoidanceParams,
    AvoidanceState,
    RayGeometry,
    classify_hits,
    corridor_gap,
    hit_points,
)
from sim.avoidance.registry import register_avoidance
from sim.avoidance.room import MapField, lateral_room, shelf_guard


@register_avoidance("yield")
class YieldAvoidance(AvoidanceMode):
    """Priority yielding with a step-aside, a wait, a back-off, a reverse-out and a safety stop."""

    field: MapField | None = None
    """The map, once the trial attaches it (without it: rays only, as before the map was used)."""

    def attach(self, boxes: np.ndarray, circles: np.ndarray, cruise_speed: float) -> None:
        """The trial's shelves and walls: the sidestep room, the reverse-out and the shelf guard use them."""
        self.field = MapField(boxes, circles)

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        if _nothing_near(self.params, state, self.rays, distances, poses):
            return v, omega, state
        lx, ly, hit = hit_points(distances, self.rays)
        v_out, omega_out, new = _yield(self.params, state, self.rays, lx, ly, hit, poses, v, omega, dt, done,
                                       self.field)
        if self.field is not None:
            blocked = shelf_guard(self.field, poses, v_out, dt, self.params.robot_radius)
            if np.count_nonzero(blocked):  # stand, but keep turning as the tracker wants (a disc turns freely)
                v_out = np.where(blocked, 0.0, v_out)
                omega_out = np.where(blocked & ~new.backing, omega, omega_out)
        return v_out, omega_out, new


def _nothing_near(
    p: AvoidanceParams, st: AvoidanceState, rays: RayGeometry, distances: np.ndarray, poses: np.ndarray
) -> bool:
    """Yield mode has nothing to do: not yielding, no ray reading within the slow-down
    distance, and no two robots within sensing distance (the common case, kept cheap)."""
    count = np.count_nonzero  # far cheaper than .any() / .all() on small arrays
    if count(st.yielding) or count(st.offset) or count(st.stopped):
        return False
    if count((distances >= 0) & (distances < p.slow_gap + p.robot_radius)):
        return False
    R = len(poses)
    if R < 2:
        return True
    reach = rays.mount_radius + p.yield_range + p.robot_radius
    z = poses[:, 0] + 1j * poses[:, 1]
    i, j = _upper(R)
    far = np.abs(z.take(i) - z.take(j)) >= reach
    return count(far) == far.size


def _upper(R: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the pairs i < j."""
    key = _UPPER.get(R)
    if key is None:
        key = _UPPER[R] = np.triu_indices(R, 1)
    return key


_UPPER: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _yield(  # noqa: PLR0913
    p: AvoidanceParams, st: AvoidanceState, rays: RayGeometry, lx: np.ndarray, ly: np.ndarray, hit: np.ndarray,
    poses: np.ndarray, v: np.ndarray, omega: np.ndarray, dt: float, done: np.ndarray, field: Any = None,
) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
    """The full yield step (something is near): safety stop, then the pairwise yielding."""
    R = len(v)
    idle = not st.yielding.any() and not st.offset.any()
    # safety stop and slow-down for anything in the footprint corridor
    g = corridor_gap(lx, ly, p.robot_radius - 0.05, p.robot_radius)
    stopped = (g < p.stop_gap) & ~done
    scale = np.minimum(np.maximum((g - p.stop_gap) * (1.0 / max(p.slow_gap - p.stop_gap, 1e-6)), 0.1), 1.0)
    # other robots: only worth a closer look when one is within sensing distance
    reach = rays.mount_radius + p.yield_range + p.robot_radius
    rel = poses[None, :, :2] - poses[:, None, :2]  # rel[i, j] = p_j - p_i
    dist2 = (rel * rel).sum(axis=2) + np.diag(np.full(R, np.inf))
    if idle and not (dist2 < reach * reach).any():
        v_out = np.where(stopped, 0.0, np.minimum(v, v * scale))
        omega_out = np.where(v > 1e-6, omega * v_out / np.maximum(v, 1e-6), omega)
        if stopped.any() or st.stopped.any():
            st = replace(st, stopped=stopped)
        return v_out, omega_out, st
    pr = _pairs(p, rays, lx, ly, hit, poses, v, rel, dist2, done)
    # the safety stop also from the fleet's shared positions: a body the ray fan slips past
    close = (pr.xj > 0) & (np.abs(pr.yj) < 2.0 * p.robot_radius - 0.05) & (pr.dist - 2.0 * p.robot_radius < p.stop_gap)
    if np.count_nonzero(close):
        stopped = stopped | (close.any(axis=1) & ~done)
    ys = _who_yields(p, st, pr, dt)
    head_on, side, offset, sq = _sidestep(p, st, pr, ys, poses, lx, ly, dt, field)
    v_out, omega_out = _speeds(p, st, pr, ys, v, omega, stopped, scale, head_on, side)
    if np.count_nonzero(sq):
        v_out, omega_out = _squeeze_speeds(p, pr, ys, poses, sq, side, v_out, omega_out)
    new = AvoidanceState(
        ys.yielding, ys.partner, ys.hold, side, offset, st.phase, st.turn_dir, st.escape_left, stopped, sq
    )
    return v_out, omega_out, new


@dataclass(frozen=True, eq=False)
class _Pairs:
    """Robot-pair geometry of one tick: j in i's frame, distances, intent, conflicts, priority."""

    idx: np.ndarray
    c: np.ndarray
    s: np.ndarray
    rel: np.ndarray
    xj: np.ndarray
    yj: np.ndarray
    dist: np.ndarray
    vel: np.ndarray
    conflict: np.ndarray
    higher: np.ndarray
    wide: float


def _pairs(  # noqa: PLR0913
    p: AvoidanceParams, rays: RayGeometry, lx: np.ndarray, ly: np.ndarray, hit: np.ndarray, poses: np.ndarray,
    v: np.ndarray, rel: np.ndarray, dist2: np.ndarray, done: np.ndarray,
) -> _Pairs:
    """Which earlier robot each robot sees ahead, in its lane or on a collision course."""
    R = len(v)
    reach = rays.mount_radius + p.yield_range + p.robot_radius
    idx = np.arange(R)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    # j in i's frame: ahead (x > 0) and how far to the side
    xj = c[:, None] * rel[..., 0] + s[:, None] * rel[..., 1]
    yj = c[:, None] * rel[..., 1] - s[:, None] * rel[..., 0]
    dist = np.sqrt(dist2)
    # seen: a ray hit on j, or j so close that its body must block the fan
    who = classify_hits(lx, ly, hit, poses, p.robot_radius)
    seen = (who[:, :, None] == idx[None, None, :]).any(axis=1) | (dist < 2.0 * p.robot_radius + 1.0)
    # closest approach if both keep their intended speeds and headings (fleet-shared intent)
    vel = np.column_stack([v * c, v * s])
    dv = vel[None, :, :] - vel[:, None, :]
    dv2 = (dv * dv).sum(axis=2)
    tcpa = np.where(dv2 > 1e-9, -(rel * dv).sum(axis=2) / np.maximum(dv2, 1e-9), np.inf)
    miss = rel + np.minimum(np.maximum(tcpa, 0.0), 1e3)[..., None] * dv
    dcpa = np.sqrt((miss * miss).sum(axis=2))
    clear_pass = 2.0 * p.robot_radius + 0.5
    conflict = (tcpa > 0) & (tcpa < p.conflict_horizon) & (dcpa < clear_pass)
    wide = 2.0 * p.robot_radius + 0.4
    in_line = np.abs(yj) < wide
    higher = (idx[None, :] < idx[:, None]) & seen & (xj > 0) & (dist < reach) & (conflict | in_line)
    higher &= ~done[:, None] & ~done[None, :]
    return _Pairs(idx, c, s, rel, xj, yj, dist, vel, conflict, higher, wide)


@dataclass(frozen=True, eq=False)
class _Yielders:
    """Who yields to whom this tick, and the gap to that partner."""

    trigger: np.ndarray
    hold: np.ndarray
    yielding: np.ndarray
    partner: np.ndarray
    pj: np.ndarray
    has: np.ndarray
    partner_gap: np.ndarray


def _who_yields(p: AvoidanceParams, st: AvoidanceState, pr: _Pairs, dt: float) -> _Yielders:
    """A robot yields to the nearest earlier robot that triggers it, and keeps yielding hold_time after."""
    idx, dist = pr.idx, pr.dist
    trigger = pr.higher.any(axis=1)
    gap_to = np.where(pr.higher, dist - 2.0 * p.robot_radius, np.inf)
    k_near = gap_to.argmin(axis=1)
    partner_gap = gap_to[idx, k_near]
    hold = np.where(trigger, p.hold_time, np.maximum(st.hold - dt, 0.0))
    yielding = trigger | (st.yielding & (hold > 0))
    partner = np.where(trigger, k_near, np.where(yielding, st.partner, -1))
    pj = np.maximum(partner, 0)
    has = yielding & (partner >= 0)
    if not trigger.all():  # the partner's gap also while only holding
        partner_gap = np.where(trigger, partner_gap, np.where(has, dist[idx, pj] - 2.0 * p.robot_radius, np.inf))
    return _Yielders(trigger, hold, yielding, partner, pj, has, partner_gap)


def _sidestep(  # noqa: PLR0913
    p: AvoidanceParams, st: AvoidanceState, pr: _Pairs, ys: _Yielders, poses: np.ndarray, lx: np.ndarray,
    ly: np.ndarray, dt: float, field: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Head-on meetings: which side to step to and the offset; with the map, whether the passage
    is too narrow to pass (the ``squeeze`` episode) and whether to reverse out now."""
    idx, pj, has = pr.idx, ys.pj, ys.has
    # head-on: the partner faces us and comes down our line -> step aside; else wait for it
    facing = np.cos(poses[pj, 2] - poses[:, 2]) < -0.5
    head_on = (has & facing & (np.abs(pr.yj[idx, pj]) < pr.wide)) | (has & (st.offset != 0) & facing)
    # side: chosen once when the step-aside starts, towards the side with more room
    ray_d = np.sqrt(lx * lx + ly * ly)
    room_r = np.where(ly < 0, ray_d, np.inf).min(axis=1)
    room_l = np.where(ly > 0, ray_d, np.inf).min(axis=1)
    fresh = head_on & (st.side == 0)
    # away from where the partner passes; straight down our line: towards the freer side
    y_partner = pr.yj[idx, pj]
    by_room = np.where(room_l > room_r + 0.5, 1.0, -1.0)
    side = np.where(fresh, np.where(np.abs(y_partner) > 0.2, -np.sign(y_partner), by_room), st.side)
    side = np.where(ys.yielding, side, 0.0)
    limit = np.full(len(side), p.yield_offset)
    sq = st.squeeze
    if field is not None and (np.count_nonzero(head_on) or np.count_nonzero(sq)):
        side, limit, sq = _map_room(p, st, pr, ys, poses, head_on, fresh, side, field)
    target_off = np.where(head_on & (sq == 0), side * limit, 0.0)
    step = p.offset_rate * dt
    offset = st.offset + np.minimum(np.maximum(target_off - st.offset, -step), step)
    return head_on, side, offset, sq


AHEAD = np.array([0.0, 1.0, 2.0])
"""Where the map's room is probed, along the heading: here, where the sidestep starts, beyond (hysteresis)."""


def _map_room(  # noqa: PLR0913
    p: AvoidanceParams, st: AvoidanceState, pr: _Pairs, ys: _Yielders, poses: np.ndarray, head_on: np.ndarray,
    fresh: np.ndarray, side: np.ndarray, field: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Side, offset limit and the narrow-passage phase from the map's lateral room.

    A head-on yielder with no room to let its partner pass (here or 1 m ahead) reverses out
    until there is room up to 2 m ahead (SQ_REVERSE), turns and drives aside off the partner's
    line (SQ_ASIDE), and waits there (SQ_WAIT) until it no longer yields.
    """
    need = 2.0 * p.robot_radius + p.pass_gap
    sgn = np.where(side == 0, -1.0, side)
    room = lateral_room(field, poses, sgn, AHEAD, p.robot_radius, p.yield_offset)
    other = lateral_room(field, poses, -sgn, AHEAD, p.robot_radius, p.yield_offset)
    # a choice goes where the map has room to pass, if only the other side has it
    flip = (fresh | (st.squeeze == SQ_REVERSE)) & (room.min(axis=1) < need) & (other.min(axis=1) >= need)
    side = np.where(flip, -sgn, np.where(st.squeeze > 0, sgn, side))
    room = np.where(flip[:, None], other, room)
    # our lateral distance from the partner's line (in its frame)
    idx, pj, rel, c, s = pr.idx, ys.pj, pr.rel, pr.c, pr.s
    aside = np.abs(c[pj] * -rel[idx, pj, 1] - s[pj] * -rel[idx, pj, 0]) >= need
    sq = st.squeeze
    sq = np.where((sq == 0) & head_on & (np.abs(st.offset) < 0.3) & (room[:, :2].min(axis=1) < need), SQ_REVERSE, sq)
    sq = np.where((sq == SQ_REVERSE) & (room.min(axis=1) >= need), SQ_ASIDE, sq)
    sq = np.where((sq == SQ_ASIDE) & aside, SQ_WAIT, sq)
    sq = np.where(ys.has, sq, 0)
    limit = np.minimum(p.yield_offset, np.maximum(room[:, 0], np.abs(st.offset)))
    return side, limit, sq


def _squeeze_speeds(  # noqa: PLR0913
    p: AvoidanceParams, pr: _Pairs, ys: _Yielders, poses: np.ndarray, sq: np.ndarray, side: np.ndarray,
    v_out: np.ndarray, omega_out: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Speeds in a narrow-passage episode: the partner waits close by; the yielder reverses straight
    out, then turns 60° off the partner's line and creeps aside, then stands."""
    idx, pj = pr.idx, ys.pj
    active = (sq == SQ_REVERSE) | (sq == SQ_ASIDE)
    waits = ((ys.partner[None, :] == idx[:, None]) & active[None, :]
             & (pr.dist - 2.0 * p.robot_radius < p.wait_gap)).any(axis=1)
    v_out = np.where(waits, 0.0, v_out)
    omega_out = np.where(waits, 0.0, omega_out)
    rev = sq == SQ_REVERSE
    behind = _robot_behind(p, pr, ys, rev)
    v_out = np.where(rev, np.where(behind, 0.0, -p.backout_speed), v_out)
    omega_out = np.where(rev, 0.0, omega_out)
    # aside: heading = facing the partner, turned 60 degrees to our side
    want = poses[pj, 2] + np.pi + side * (np.pi / 3.0)
    err = np.arctan2(np.sin(want - poses[:, 2]), np.cos(want - poses[:, 2]))
    asd = sq == SQ_ASIDE
    turning = np.abs(err) > 0.15
    v_out = np.where(asd, np.where(turning, 0.0, p.creep_speed), v_out)
    omega_out = np.where(asd, np.where(turning, np.sign(err) * p.turn_rate, 2.0 * err), omega_out)
    wait = sq == SQ_WAIT
    return np.where(wait, 0.0, v_out), np.where(wait, 0.0, omega_out)


def _robot_behind(p: AvoidanceParams, pr: _Pairs, ys: _Yielders, backing: np.ndarray) -> np.ndarray:
    """(R,) a robot (other than the partner) right behind a reversing robot: stop reversing."""
    behind = (pr.xj < 0) & (pr.xj > -(2.0 * p.robot_radius + 0.4)) & (np.abs(pr.yj) < pr.wide)
    behind[pr.idx, ys.pj] &= ~ys.has
    return backing & behind.any(axis=1)


def _speeds(  # noqa: PLR0913
    p: AvoidanceParams, st: AvoidanceState, pr: _Pairs, ys: _Yielders, v: np.ndarray, omega: np.ndarray,
    stopped: np.ndarray, scale: np.ndarray, head_on: np.ndarray, side: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Creep when head-on, wait or slow when crossing or following, the safety stop, the back-off."""
    idx, pj, has, c, s, rel = pr.idx, ys.pj, ys.has, pr.c, pr.s, pr.rel
    v_out = v.copy()
    v_out = np.where(head_on, np.minimum(v_out, p.creep_speed), v_out)
    wait = ys.yielding & ~head_on
    slow = np.minimum(np.maximum((ys.partner_gap - p.wait_gap) / max(p.yield_range - p.wait_gap, 1e-6), 0.0), 1.0)
    waiting_conflict = wait & pr.conflict[idx, pj]
    v_out = np.where(waiting_conflict, 0.0, np.where(wait, v_out * slow, v_out))
    v_out = np.where(stopped, 0.0, np.minimum(v_out, v * scale))
    omega_out = np.where(v > 1e-6, omega * v_out / np.maximum(v, 1e-6), omega)
    # a yielder blocked head-on turns in place towards its side (a disc turns without touching)
    omega_out = np.where(stopped & head_on, side * p.turn_rate, omega_out)
    # deadlock breaker: the partner is halted by its safety stop with us in its way -> back off
    # our position in the partner's frame (x ahead of it)
    xi = c[pj] * -rel[idx, pj, 0] + s[pj] * -rel[idx, pj, 1]
    yi = c[pj] * -rel[idx, pj, 1] - s[pj] * -rel[idx, pj, 0]
    wide = pr.wide
    blocking = has & st.stopped[pj] & (xi > 0) & (np.abs(yi) < wide) & (xi < 2.0 * p.robot_radius + p.slow_gap)
    # ... or, standing still, we would be passed closer than touching distance: back off too
    vj = pr.vel[pj]
    vj2 = (vj * vj).sum(axis=1)
    r_ij = rel[idx, pj]
    t_pass = np.where(vj2 > 1e-9, -(r_ij * vj).sum(axis=1) / np.maximum(vj2, 1e-9), -1.0)
    m_pass = r_ij + np.maximum(t_pass, 0.0)[:, None] * vj
    close_pass = (t_pass > 0) & (np.sqrt((m_pass * m_pass).sum(axis=1)) < 2.0 * p.robot_radius + 0.25)
    blocking |= has & close_pass & (ys.partner_gap < p.wait_gap + 1.0)
    v_out = np.where(blocking & ~head_on, -p.backoff_speed, v_out)
    omega_out = np.where(blocking & ~head_on, 0.0, omega_out)
    return v_out, omega_out
