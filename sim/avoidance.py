"""Reactive avoidance from the rangefinders, applied on top of the path tracker each tick.

Pure numpy over the ray readings of all robots (R robots, K rays; -1 = nothing in range).
Ray k leaves the chassis rim at angle ``angles[k]`` off the heading, so its hit point in
the robot frame is (mount + d)·(cos a, sin a). A hit within ``robot_radius + 0.15 m`` of
another robot's centre is that robot (robots share their positions, as in a fleet);
anything else is a static obstacle.

Modes:

- ``yield`` (default, ours): the robot later in scenario order yields to an earlier one
  seen ahead: when they meet head-on it steps aside (a lateral offset of the look-ahead
  point towards the freer side) and creeps; when crossing or following it slows and
  waits. The other robot keeps going. A safety stop halts any robot when something lies in
  its footprint corridor closer than ``stop_gap`` ahead, so a path that runs into a shelf
  ends stuck (or in contact), honestly, instead of being repaired here.
- ``thesis`` (thesis 3.3.2): when the front sector sees an obstruction (robot or shelf)
  within ``thesis_range``, the robot turns in place in a random direction (trial RNG)
  until the front is free, drives on for ``escape_distance``, then rejoins its path.
- ``none``: the tracker's command unchanged (for tests and diagnostics).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

MODES = ("yield", "thesis", "none")

TRACK, TURN, ESCAPE = 0, 1, 2
"""Phases of the thesis behaviour."""


@dataclass(frozen=True)
class AvoidanceParams:
    """Distances in metres (gaps from the robot's surface), speeds m/s, rates rad/s."""

    mode: str = "yield"
    robot_radius: float = 0.35
    stop_gap: float = 0.3
    """Safety stop: something this close ahead inside the footprint corridor."""
    slow_gap: float = 1.0
    """Speed ramps down linearly from slow_gap to stop_gap for obstacles in the corridor."""
    yield_range: float = 4.5
    """A higher-priority robot closer than this, ahead, makes a robot yield."""
    yield_offset: float = 1.1
    """Lateral step aside (m) when meeting head-on."""
    offset_rate: float = 0.8
    """How fast the lateral offset builds up and decays (m/s)."""
    creep_speed: float = 0.3
    wait_gap: float = 1.5
    """Crossing or following: wait when the other robot is closer than this."""
    hold_time: float = 1.0
    """Keep yielding this long after the other robot was last seen ahead."""
    conflict_horizon: float = 5.0
    """Yield when the closest approach at the intended velocities comes within this time (s) ..."""
    backoff_speed: float = 0.2
    """... and back off at this speed when the other robot's safety stop is because of us."""
    thesis_range: float = 1.5
    thesis_clear: float = 2.0
    """Thesis mode: turn until the front sector reads nothing closer than this."""
    turn_rate: float = 0.8
    escape_distance: float = 1.5
    escape_speed: float = 0.5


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
    thesis phase with its turn direction and escape distance left."""

    yielding: np.ndarray  # (R,) bool
    partner: np.ndarray  # (R,) int, -1 none
    hold: np.ndarray  # (R,) seconds of yielding left without a new sighting
    side: np.ndarray  # (R,) +1 left, -1 right, 0 none
    offset: np.ndarray  # (R,) current lateral offset (m, + left)
    phase: np.ndarray  # (R,) int TRACK/TURN/ESCAPE
    turn_dir: np.ndarray  # (R,) +1/-1
    escape_left: np.ndarray  # (R,) metres
    stopped: np.ndarray  # (R,) bool: safety stop active

    @property
    def active(self) -> np.ndarray:
        """(R,) bool: avoidance is changing what the tracker commanded."""
        return self.yielding | (self.phase != TRACK) | self.stopped


def initial_avoidance(n_robots: int) -> AvoidanceState:
    """No robot avoiding anything."""
    z = np.zeros(n_robots)
    return AvoidanceState(
        np.zeros(n_robots, bool), np.full(n_robots, -1), z, z, z, np.zeros(n_robots, int), np.ones(n_robots),
        z, np.zeros(n_robots, bool),
    )


def hit_points(distances: np.ndarray, rays: RayGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hit points in each robot's frame, x (R, K) ahead and y (R, K) to the left, and the mask
    of rays that hit; rays that hit nothing are put 1e6 m away so no distance test selects them."""
    hit = distances >= 0
    reach = np.where(hit, distances + rays.mount_radius, 1e6)
    return reach * rays.cos, reach * rays.sin, hit


def classify_hits(
    lx: np.ndarray, ly: np.ndarray, hit: np.ndarray, poses: np.ndarray, robot_radius: float
) -> np.ndarray:
    """Index of the robot each ray hit (R, K), -1 for a static obstacle or no hit."""
    R = len(poses)
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    wx = poses[:, 0:1] + c * lx - s * ly
    wy = poses[:, 1:2] + s * lx + c * ly
    dx = wx[..., None] - poses[:, 0]
    dy = wy[..., None] - poses[:, 1]
    d2 = dx * dx + dy * dy + _self_mask(R)
    near = d2.argmin(axis=2)
    dmin = np.take_along_axis(d2, near[..., None], axis=2)[..., 0]
    return np.where(hit & (dmin < (robot_radius + 0.15) ** 2), near, -1)


def _self_mask(R: int) -> np.ndarray:
    """(R, 1, R) with +inf where a robot would match itself."""
    m = np.zeros((R, 1, R))
    m[np.arange(R), 0, np.arange(R)] = np.inf
    return m


def corridor_gap(lx: np.ndarray, ly: np.ndarray, half_width: float, radius: float) -> np.ndarray:
    """Free distance (R,) ahead of the robot's front inside a corridor of ``half_width``."""
    inside = (lx > 0) & (np.abs(ly) < half_width)
    return np.where(inside, lx, np.inf).min(axis=1) - radius


def avoid_step(
    params: AvoidanceParams,
    state: AvoidanceState,
    rays: RayGeometry,
    distances: np.ndarray,
    poses: np.ndarray,
    v: np.ndarray,
    omega: np.ndarray,
    dt: float,
    rng: np.random.Generator,
    done: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
    """Adjust the tracker's (v, ω) for every robot; returns new v, ω and state.

    The lateral offset in the returned state is meant for the next tick's tracker call.
    Robots that are ``done`` (arrived) are left alone.
    """
    if params.mode == "none":
        return v, omega, state
    if params.mode not in MODES:
        raise ValueError(f"unknown avoidance mode {params.mode!r}")
    done = np.zeros(len(v), bool) if done is None else done
    if params.mode == "yield" and _nothing_near(params, state, rays, distances, poses):
        return v, omega, state
    lx, ly, hit = hit_points(distances, rays)
    if params.mode == "thesis":
        return _thesis(params, state, rays, lx, ly, hit, v, omega, dt, rng, done)
    return _yield(params, state, rays, lx, ly, hit, poses, v, omega, dt, done)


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


def _thesis(
    p: AvoidanceParams,
    st: AvoidanceState,
    rays: RayGeometry,
    lx: np.ndarray,
    ly: np.ndarray,
    hit: np.ndarray,
    v: np.ndarray,
    omega: np.ndarray,
    dt: float,
    rng: np.random.Generator,
    done: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
    R = len(v)
    if not hit.any() and not (st.phase != TRACK).any():
        return v, omega, st
    dist = np.where(rays.front & hit, np.sqrt(lx * lx + ly * ly) - rays.mount_radius, np.inf)
    front_min = dist.min(axis=1)
    blocked = (front_min < p.thesis_range) & ~done
    clear = front_min >= p.thesis_clear

    phase = st.phase.copy()
    turn_dir = st.turn_dir.copy()
    escape_left = st.escape_left.copy()
    # start turning: from tracking or escaping whenever the front is blocked
    start = blocked & (phase != TURN)
    if start.any():
        draws = rng.choice(np.array([-1.0, 1.0]), size=R)
        turn_dir = np.where(start, draws, turn_dir)
    phase = np.where(start, TURN, phase)
    # done turning: front clear -> drive straight on
    finish = (phase == TURN) & clear & ~start
    phase = np.where(finish, ESCAPE, phase)
    escape_left = np.where(finish, p.escape_distance, escape_left)
    # escaping: count down the distance, then rejoin the path
    esc = phase == ESCAPE
    escape_left = np.where(esc, escape_left - p.escape_speed * dt, escape_left)
    phase = np.where(esc & (escape_left <= 0), TRACK, phase)
    phase = np.where(done, TRACK, phase)

    v_out = np.where(phase == TURN, 0.0, np.where(phase == ESCAPE, p.escape_speed, v))
    omega_out = np.where(phase == TURN, turn_dir * p.turn_rate, np.where(phase == ESCAPE, 0.0, omega))
    new = AvoidanceState(
        st.yielding, st.partner, st.hold, st.side, st.offset, phase, turn_dir, escape_left,
        np.zeros(R, bool),
    )
    return v_out, omega_out, new
