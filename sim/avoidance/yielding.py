"""``yield`` (default, ours): the robot later in scenario order yields to an earlier one seen ahead.

When they meet head-on it steps aside (a lateral offset of the look-ahead point towards the
freer side) and creeps; when crossing or following it slows and waits. The other robot keeps
going. A safety stop halts any robot when something lies in its footprint corridor closer
than ``stop_gap`` ahead, so a path that runs into a shelf ends stuck (or in contact),
honestly, instead of being repaired here.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sim.avoidance.common import (
    AvoidanceMode,
    AvoidanceParams,
    AvoidanceState,
    RayGeometry,
    classify_hits,
    corridor_gap,
    hit_points,
)
from sim.avoidance.registry import register_avoidance


@register_avoidance("yield")
class YieldAvoidance(AvoidanceMode):
    """Priority yielding with a step-aside, a wait, a back-off and a safety stop."""

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        if _nothing_near(self.params, state, self.rays, distances, poses):
            return v, omega, state
        lx, ly, hit = hit_points(distances, self.rays)
        return _yield(self.params, state, self.rays, lx, ly, hit, poses, v, omega, dt, done)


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


def _yield(
    p: AvoidanceParams,
    st: AvoidanceState,
    rays: RayGeometry,
    lx: np.ndarray,
    ly: np.ndarray,
    hit: np.ndarray,
    poses: np.ndarray,
    v: np.ndarray,
    omega: np.ndarray,
    dt: float,
    done: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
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
    trigger = higher.any(axis=1)
    gap_to = np.where(higher, dist - 2.0 * p.robot_radius, np.inf)
    k_near = gap_to.argmin(axis=1)
    partner_gap = gap_to[idx, k_near]

    hold = np.where(trigger, p.hold_time, np.maximum(st.hold - dt, 0.0))
    yielding = trigger | (st.yielding & (hold > 0))
    partner = np.where(trigger, k_near, np.where(yielding, st.partner, -1))
    pj = np.maximum(partner, 0)
    has = yielding & (partner >= 0)
    if not trigger.all():  # the partner's gap also while only holding
        partner_gap = np.where(trigger, partner_gap, np.where(has, dist[idx, pj] - 2.0 * p.robot_radius, np.inf))

    # head-on: the partner faces us and comes down our line -> step aside; else wait for it
    head_on = has & (np.cos(poses[pj, 2] - poses[:, 2]) < -0.5) & (np.abs(yj[idx, pj]) < wide)
    head_on |= has & (st.offset != 0) & (np.cos(poses[pj, 2] - poses[:, 2]) < -0.5)

    # side: chosen once when the step-aside starts, towards the side with more room
    ray_d = np.sqrt(lx * lx + ly * ly)
    room_r = np.where(ly < 0, ray_d, np.inf).min(axis=1)
    room_l = np.where(ly > 0, ray_d, np.inf).min(axis=1)
    fresh = head_on & (st.side == 0)
    # away from where the partner passes; straight down our line: towards the freer side
    y_partner = yj[idx, pj]
    by_room = np.where(room_l > room_r + 0.5, 1.0, -1.0)
    side = np.where(fresh, np.where(np.abs(y_partner) > 0.2, -np.sign(y_partner), by_room), st.side)
    side = np.where(yielding, side, 0.0)
    target_off = np.where(head_on, side * p.yield_offset, 0.0)
    step = p.offset_rate * dt
    offset = st.offset + np.minimum(np.maximum(target_off - st.offset, -step), step)

    v_out = v.copy()
    v_out = np.where(head_on, np.minimum(v_out, p.creep_speed), v_out)
    wait = yielding & ~head_on
    slow = np.minimum(np.maximum((partner_gap - p.wait_gap) / max(p.yield_range - p.wait_gap, 1e-6), 0.0), 1.0)
    waiting_conflict = wait & conflict[idx, pj]
    v_out = np.where(waiting_conflict, 0.0, np.where(wait, v_out * slow, v_out))
    v_out = np.where(stopped, 0.0, np.minimum(v_out, v * scale))
    omega_out = np.where(v > 1e-6, omega * v_out / np.maximum(v, 1e-6), omega)
    # a yielder blocked head-on turns in place towards its side (a disc turns without touching)
    omega_out = np.where(stopped & head_on, side * p.turn_rate, omega_out)
    # deadlock breaker: the partner is halted by its safety stop with us in its way -> back off
    # our position in the partner's frame (x ahead of it)
    xi = c[pj] * -rel[idx, pj, 0] + s[pj] * -rel[idx, pj, 1]
    yi = c[pj] * -rel[idx, pj, 1] - s[pj] * -rel[idx, pj, 0]
    blocking = has & st.stopped[pj] & (xi > 0) & (np.abs(yi) < wide) & (xi < 2.0 * p.robot_radius + p.slow_gap)
    # ... or, standing still, we would be passed closer than touching distance: back off too
    vj = vel[pj]
    vj2 = (vj * vj).sum(axis=1)
    r_ij = rel[idx, pj]
    t_pass = np.where(vj2 > 1e-9, -(r_ij * vj).sum(axis=1) / np.maximum(vj2, 1e-9), -1.0)
    m_pass = r_ij + np.maximum(t_pass, 0.0)[:, None] * vj
    close_pass = (t_pass > 0) & (np.sqrt((m_pass * m_pass).sum(axis=1)) < 2.0 * p.robot_radius + 0.25)
    blocking |= has & close_pass & (partner_gap < p.wait_gap + 1.0)
    v_out = np.where(blocking & ~head_on, -p.backoff_speed, v_out)
    omega_out = np.where(blocking & ~head_on, 0.0, omega_out)

    new = AvoidanceState(
        yielding, partner, hold, side, offset, st.phase, st.turn_dir, st.escape_left, stopped
    )
    return v_out, omega_out, new


