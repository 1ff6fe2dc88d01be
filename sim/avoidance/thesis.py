"""``thesis`` (thesis 3.3.2): turn in place in a random direction, escape straight, rejoin the path.

When the front sector sees an obstruction (robot or shelf) within ``thesis_range``, the
robot turns in place in a random direction (the trial's RNG) until the front is free, drives
on for ``escape_distance``, then rejoins its path through the tracker.
"""

from __future__ import annotations

import numpy as np

from sim.avoidance.common import (
    ESCAPE,
    TRACK,
    TURN,
    AvoidanceMode,
    AvoidanceParams,
    AvoidanceState,
    RayGeometry,
    hit_points,
)
from sim.avoidance.registry import register_avoidance


@register_avoidance("thesis")
class ThesisAvoidance(AvoidanceMode):
    """The thesis' random-turn escape."""

    def step(
        self, state: AvoidanceState, distances: np.ndarray, poses: np.ndarray, v: np.ndarray,
        omega: np.ndarray, dt: float, done: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, AvoidanceState]:
        lx, ly, hit = hit_points(distances, self.rays)
        return _thesis(self.params, state, self.rays, lx, ly, hit, v, omega, dt, self.rng, done)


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
        np.zeros(R, bool), st.squeeze, phase != TRACK, st.giving_way,  # active: turning or escaping
    )
    return v_out, omega_out, new
