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
    lx, ly, hit = hit_points(distances, rays)
    if params.mode == "thesis":
        return _thesis(params, state, rays, lx, ly, hit, v, omega, dt, rng, done)
    return _yield(params, state, rays, lx, ly, hit, poses, v, omega, dt, done)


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
    # other robots: only worth classifying hits when one is within sensing distance
    reach = rays.mount_radius + p.yield_range + p.robot_radius + 0.15
    dxy = poses[:, None, :2] - poses[None, :, :2]
    sep2 = (dxy * dxy).sum(axis=2) + np.diag(np.full(R, np.inf))
    if idle and not (sep2 < reach * reach).any():
        v_out = np.where(stopped, 0.0, np.minimum(v, v * scale))
        omega_out = np.where(v > 1e-6, omega * v_out / np.maximum(v, 1e-6), omega)
        if stopped.any() or st.stopped.any():
            st = replace(st, stopped=stopped)
        return v_out, omega_out, st

    idx = np.arange(R)
    who = classify_hits(lx, ly, hit, poses, p.robot_radius)
    wide = 2.0 * p.robot_radius + 0.4
    gap = lx - p.robot_radius
    # a robot seen ahead that has priority (lower index) and is within yield range
    higher = (who >= 0) & (who < idx[:, None]) & (lx > 0) & (np.abs(ly) < wide) & (gap < p.yield_range)
    seen = higher.any(axis=1) & ~done
    gap_r = np.where(higher, gap, np.inf)
    k_near = gap_r.argmin(axis=1)
    partner_gap = gap_r[idx, k_near]
    partner_seen = np.where(seen, who[idx, k_near], -1)

    hold = np.where(seen, p.hold_time, np.maximum(st.hold - dt, 0.0))
    yielding = seen | (st.yielding & (hold > 0))
    partner = np.where(seen, partner_seen, np.where(yielding, st.partner, -1))

    # the partner's relative heading: head-on when it faces us
    pj = np.maximum(partner, 0)
    head_on = yielding & (partner >= 0) & (np.cos(poses[pj, 2] - poses[:, 2]) < -0.5)

    # side: chosen once when the step-aside starts, towards the side with more room
    dist = np.sqrt(lx * lx + ly * ly)
    room_r = np.where(ly < 0, dist, np.inf).min(axis=1)
    room_l = np.where(ly > 0, dist, np.inf).min(axis=1)
    fresh = head_on & (st.side == 0)
    side = np.where(fresh, np.where(room_l > room_r + 0.5, 1.0, -1.0), st.side)
    side = np.where(yielding, side, 0.0)
    target_off = np.where(head_on, side * p.yield_offset, 0.0)
    step = p.offset_rate * dt
    offset = st.offset + np.minimum(np.maximum(target_off - st.offset, -step), step)

    v_out = v.copy()
    creep = head_on & (partner_gap > p.stop_gap)
    v_out = np.where(creep, np.minimum(v_out, p.creep_speed), v_out)
    cross = yielding & ~head_on
    slow = np.minimum(np.maximum((partner_gap - p.wait_gap) / max(p.yield_range - p.wait_gap, 1e-6), 0.0), 1.0)
    slow = np.where(np.isfinite(partner_gap), slow, 1.0)
    v_out = np.where(cross, v_out * slow, v_out)
    v_out = np.where(stopped, 0.0, np.minimum(v_out, v * scale))
    omega_out = np.where(v > 1e-6, omega * v_out / np.maximum(v, 1e-6), omega)
    # a yielder blocked head-on turns in place towards its side (a disc turns without touching)
    omega_out = np.where(stopped & head_on, side * p.turn_rate, omega_out)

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
