"""``yield`` (default, ours): the robot later in scenario order yields to an earlier one seen ahead.

When they meet head-on it steps aside (a lateral offset of the look-ahead point towards the
freer side) and creeps; when crossing or following it slows and waits. The other robot keeps
going. A safety stop halts any robot when something lies in its footprint corridor closer
than ``stop_gap`` ahead, so a path that runs into a shelf ends stuck, honestly, instead of
being repaired here. With the map (sim.avoidance.room), the sidestep goes only as far as the
shelves allow; where they leave no room to let the other pass, the yielder reverses out to a
place that does (a passing place: round a corner its rear turns down the way that is open), or
drives on to one ahead while the other waits, and no motion may bring a disc onto a shelf or wall
(a robot wedged on a shelf's corner turns off it).

A tick is one compiled call (numba, plain per-robot loops): ``nothing_near`` (the common case,
kept cheap), else ``yield_tick``; the pair stages are in sim.avoidance.yield_pairs.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from sim.avoidance.common import (
    SQ_AHEAD,
    SQ_ASIDE,
    SQ_REVERSE,
    SQ_WAIT,
    AvoidanceMode,
    AvoidanceParams,
    AvoidanceState,
    RayGeometry,
    corridor_gap,
    ray_hits,
)
from sim.avoidance.registry import register_avoidance
from sim.avoidance.room import MapField, probe_offsets, reverse_turn, shelf_guard, wedge_turn
from sim.avoidance.yield_pairs import YieldConstants, pairs, relative, sidestep, who_yields, yield_constants

AHEAD = np.array([0.0, 1.0, 2.0])
"""Where the map's room is probed, along the heading: here, where the sidestep starts, beyond (hysteresis)."""


@register_avoidance("yield")
class YieldAvoidance(AvoidanceMode):
    """Priority yielding with a step-aside, a wait, a back-off, a reverse-out and a safety stop."""

    def __init__(self, params: AvoidanceParams, rays: RayGeometry, rng: np.random.Generator) -> None:
        super().__init__(params, rays, rng)
        self.k = yield_constants(params, rays.mount_radius)
        self.lat = probe_offsets(params.yield_offset)
        self.field = MapField(np.zeros((0, 4)), np.zeros((0, 3)), present=False)
        """The map, once the trial attaches it (without it: rays only, as before the map was used)."""

    def attach(self, boxes: np.ndarray, circles: np.ndarray, cruise_speed: float) -> None:
        """The trial's shelves and walls: the sidestep room, the reverse-out and the shelf guard use them."""
        self.field = MapField(boxes, circles)

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        k, st, f = self.k, state, self.field
        if nothing_near(st.yielding, st.offset, st.stopped, distances, poses, k.slow_gap + k.radius, k.reach):
            return v, omega, state
        v_out, omega_out, yielding, partner, hold, side, offset, stopped, squeeze, active, giving_way = yield_tick(
            k, self.rays.cos, self.rays.sin, AHEAD, self.lat, f.centre, f.half, f.circles, f.present,
            st.yielding, st.partner, st.hold, st.side, st.offset, st.stopped, st.squeeze,
            distances, poses, v, omega, dt, done)
        return v_out, omega_out, AvoidanceState(yielding, partner, hold, side, offset, st.phase, st.turn_dir,
                                                st.escape_left, stopped, squeeze, active, giving_way)


@numba.njit(cache=True)
def nothing_near(  # noqa: PLR0913
    yielding: np.ndarray, offset: np.ndarray, stopped: np.ndarray, distances: np.ndarray, poses: np.ndarray,
    near_reading: float, reach: float,
) -> bool:
    """Yield mode has nothing to do: not yielding, no ray reading within ``near_reading`` (the
    slow-down distance from the rim), and no two robots within ``reach`` (sensing distance)."""
    R = poses.shape[0]
    for i in range(R):
        if yielding[i] or offset[i] != 0 or stopped[i]:
            return False
        for k in range(distances.shape[1]):
            if distances[i, k] >= 0 and distances[i, k] < near_reading:
                return False
    for i in range(R):
        for j in range(i + 1, R):
            if math.hypot(poses[i, 0] - poses[j, 0], poses[i, 1] - poses[j, 1]) < reach:
                return False
    return True


@numba.njit(cache=True)
def slow_down(
    v: np.ndarray, omega: np.ndarray, v_out: np.ndarray, stopped: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The safety stop and the corridor slow-down on ``v_out``; ω keeps the tracker's curvature."""
    R = v.shape[0]
    v_new, omega_out = np.empty(R), np.empty(R)
    for i in range(R):
        v_new[i] = 0.0 if stopped[i] else min(v_out[i], v[i] * scale[i])
        omega_out[i] = omega[i] * v_new[i] / max(v[i], 1e-6) if v[i] > 1e-6 else omega[i]
    return v_new, omega_out


@numba.njit(cache=True)
def quiet(yielding0: np.ndarray, offset0: np.ndarray, d2: np.ndarray, reach2: float) -> bool:
    """No robot yields or is offset and no two are within ``reach2`` (squared): the stop is all there is.
    Loops, not ``.any()``: numba's lives in numba.np.arraymath, whose import (scipy.linalg, to probe BLAS)
    loading this kernel from the cache would then pay (sim.jit.light)."""
    for i in range(yielding0.shape[0]):
        if yielding0[i] or offset0[i] != 0:
            return False
    for i in range(d2.shape[0]):
        for j in range(d2.shape[1]):
            if d2[i, j] < reach2:
                return False
    return True


@numba.njit(cache=True)
def yield_tick(  # noqa: PLR0913
    K: YieldConstants, cos_k: np.ndarray, sin_k: np.ndarray, ahead: np.ndarray, lat: np.ndarray,
    centre: np.ndarray, half: np.ndarray, circles: np.ndarray, has_map: bool, yielding0: np.ndarray,
    partner0: np.ndarray, hold0: np.ndarray, side0: np.ndarray, offset0: np.ndarray, stopped0: np.ndarray,
    squeeze0: np.ndarray, distances: np.ndarray, poses: np.ndarray, v: np.ndarray, omega: np.ndarray,
    dt: float, done: np.ndarray,
) -> tuple:
    """The full yield step (something is near): safety stop and slow-down, the pairwise yielding,
    the narrow-passage speeds, the shelf guard. Returns (v, ω) and the new state's changed fields, with
    what the monitor reads: ``active`` (yielding or the safety stop) and ``giving_way`` (a narrow-passage episode)."""
    R = v.shape[0]
    lx, ly, hit = ray_hits(distances, cos_k, sin_k, K.mount)
    g = corridor_gap(lx, ly, K.radius - 0.05, K.radius)
    stopped, scale = np.empty(R, np.bool_), np.empty(R)
    for i in range(R):
        stopped[i] = g[i] < K.stop_gap and not done[i]
        scale[i] = min(max((g[i] - K.stop_gap) * (1.0 / max(K.slow_gap - K.stop_gap, 1e-6)), 0.1), 1.0)
    rx, ry, d2 = relative(poses)
    if quiet(yielding0, offset0, d2, K.reach * K.reach):  # nobody within sensing distance: the stop only
        v_out, omega_out = slow_down(v, omega, v, stopped, scale)
        yielding, partner, hold = yielding0.copy(), partner0.copy(), hold0.copy()
        side, offset, squeeze = side0.copy(), offset0.copy(), squeeze0.copy()
    else:
        dist = np.sqrt(d2)
        xj, yj, c, s, vx, vy, conflict, higher = pairs(K, lx, ly, hit, poses, v, rx, ry, dist, done)
        for i in range(R):  # the safety stop also from the fleet's shared positions (a body the fan slips past)
            for j in range(R):
                if (xj[i, j] > 0 and abs(yj[i, j]) < 2.0 * K.radius - 0.05
                        and dist[i, j] - 2.0 * K.radius < K.stop_gap and not done[i]):
                    stopped[i] = True
        yielding, partner, hold, has, gap = who_yields(K, higher, dist, yielding0, partner0, hold0, dt)
        head_on, side, offset, squeeze = sidestep(K, lx, ly, poses, rx, ry, yj, c, s, partner, has, yielding, side0,
                                                  offset0, squeeze0, dt, has_map, ahead, lat, centre, half, circles)
        v_out, omega_out = speeds(K, v, omega, stopped, scale, head_on, side, yielding, partner, has, gap, conflict,
                                  stopped0, rx, ry, c, s, vx, vy)
        squeeze_speeds(K, poses, partner, has, squeeze, side, dist, xj, yj, v_out, omega_out, dt, has_map, centre,
                       half, circles)
    if has_map:  # stand, but keep turning as the tracker wants (a disc turns freely)
        for i in range(R):
            if shelf_guard(poses[i, 0], poses[i, 1], poses[i, 2], v_out[i], dt, K.radius, centre, half, circles):
                v_out[i] = 0.0
                if squeeze[i] == 0:
                    turn = wedge_turn(poses[i, 0], poses[i, 1], poses[i, 2], K.radius, centre, half, circles)
                    omega_out[i] = omega[i] if turn == 0.0 else turn * K.turn_rate
    active, giving_way = np.empty(R, np.bool_), np.empty(R, np.bool_)
    for i in range(R):
        active[i] = yielding[i] or stopped[i]
        giving_way[i] = squeeze[i] > 0
    return v_out, omega_out, yielding, partner, hold, side, offset, stopped, squeeze, active, giving_way


@numba.njit(cache=True)
def speeds(  # noqa: PLR0913
    K: YieldConstants, v: np.ndarray, omega: np.ndarray, stopped: np.ndarray, scale: np.ndarray,
    head_on: np.ndarray, side: np.ndarray, yielding: np.ndarray, partner: np.ndarray, has: np.ndarray,
    gap: np.ndarray, conflict: np.ndarray, stopped0: np.ndarray, rx: np.ndarray, ry: np.ndarray, c: np.ndarray,
    s: np.ndarray, vx: np.ndarray, vy: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Creep when head-on, wait or slow when crossing or following, the safety stop, the back-off."""
    R = v.shape[0]
    v_out = v.copy()
    for i in range(R):
        pj = max(partner[i], 0)
        if head_on[i]:
            v_out[i] = min(v_out[i], K.creep_speed)
        elif yielding[i]:  # wait: stand on a collision course, else slow with the gap
            slow = min(max((gap[i] - K.wait_gap) / max(K.yield_range - K.wait_gap, 1e-6), 0.0), 1.0)
            v_out[i] = 0.0 if conflict[i, pj] else v_out[i] * slow
    v_out, omega_out = slow_down(v, omega, v_out, stopped, scale)
    wide = 2.0 * K.radius + 0.4
    for i in range(R):
        pj = max(partner[i], 0)
        if stopped[i] and head_on[i]:  # a yielder blocked head-on turns in place towards its side
            omega_out[i] = side[i] * K.turn_rate
        if not has[i] or head_on[i]:
            continue
        # deadlock breaker: the partner is halted by its safety stop with us in its way -> back off
        xi = c[pj] * -rx[i, pj] + s[pj] * -ry[i, pj]  # our position in the partner's frame (x ahead of it)
        yi = c[pj] * -ry[i, pj] - s[pj] * -rx[i, pj]
        blocking = stopped0[pj] and xi > 0 and abs(yi) < wide and xi < 2.0 * K.radius + K.slow_gap
        # ... or, standing still, we would be passed closer than touching distance: back off too
        vj2 = vx[pj] * vx[pj] + vy[pj] * vy[pj]
        t = -(rx[i, pj] * vx[pj] + ry[i, pj] * vy[pj]) / max(vj2, 1e-9) if vj2 > 1e-9 else -1.0
        mx, my = rx[i, pj] + max(t, 0.0) * vx[pj], ry[i, pj] + max(t, 0.0) * vy[pj]
        close_pass = t > 0 and math.sqrt(mx * mx + my * my) < 2.0 * K.radius + 0.25
        if blocking or (close_pass and gap[i] < K.wait_gap + 1.0):
            v_out[i], omega_out[i] = -K.backoff_speed, 0.0
    return v_out, omega_out


@numba.njit(cache=True)
def squeeze_speeds(  # noqa: PLR0913
    K: YieldConstants, poses: np.ndarray, partner: np.ndarray, has: np.ndarray, squeeze: np.ndarray,
    side: np.ndarray, dist: np.ndarray, xj: np.ndarray, yj: np.ndarray, v_out: np.ndarray, omega_out: np.ndarray,
    dt: float, has_map: bool, centre: np.ndarray, half: np.ndarray, circles: np.ndarray,
) -> None:
    """Speeds in a narrow-passage episode, in place: the partner waits close by (anywhere while the
    yielder drives on to a passing place ahead: the speeds of that are the head-on creep); the yielder
    reverses straight out (unless a robot is right behind; where the map shuts the way straight back, it
    first turns in place down the way that is open, ``reverse_turn``), then turns 60° off the partner's
    line and creeps aside, then stands. Nothing changes while no robot is in an episode."""
    R = poses.shape[0]
    wide = 2.0 * K.radius + 0.4
    for i in range(R):
        for j in range(R):  # i waits for j backing out or stepping aside for it
            if partner[j] == i and (((squeeze[j] == SQ_REVERSE or squeeze[j] == SQ_ASIDE)
                                     and dist[i, j] - 2.0 * K.radius < K.wait_gap) or squeeze[j] == SQ_AHEAD):
                v_out[i], omega_out[i] = 0.0, 0.0
    for i in range(R):
        pj = max(partner[i], 0)
        if squeeze[i] == SQ_REVERSE:
            behind = False
            for j in range(R):
                if xj[i, j] < 0 and xj[i, j] > -(2.0 * K.radius + 0.4) and abs(yj[i, j]) < wide:
                    behind = behind or not (j == pj and has[i])
            v_out[i], omega_out[i] = 0.0 if behind else -K.backout_speed, 0.0
            turn = reverse_turn(poses[i, 0], poses[i, 1], poses[i, 2], K.radius, centre, half, circles) if has_map \
                else 0.0
            if turn != 0.0:
                v_out[i], omega_out[i] = 0.0, np.sign(turn) * min(K.turn_rate, abs(turn) / dt)
        elif squeeze[i] == SQ_ASIDE:  # heading = facing the partner, turned 60 degrees to our side
            want = poses[pj, 2] + np.pi + side[i] * (np.pi / 3.0)
            err = math.atan2(math.sin(want - poses[i, 2]), math.cos(want - poses[i, 2]))
            turning = abs(err) > 0.15
            v_out[i] = 0.0 if turning else K.creep_speed
            omega_out[i] = np.sign(err) * K.turn_rate if turning else 2.0 * err
        elif squeeze[i] == SQ_WAIT:
            v_out[i], omega_out[i] = 0.0, 0.0
