"""Path-velocity decomposition: time one robot along its fixed path, waiting where needed,
against the timed trajectories of the robots planned before it.

The path is sampled every ``speed * dt`` metres, so in each clock step of ``dt`` the robot
either advances one sample (at the reference speed) or waits. A sample is forbidden at a
step when a robot planned earlier is within the separation of it then (robots parked at
their goals forbid it from their arrival on, for good). The earliest arrival that can stay
at the goal for good is found by sweeping the reachable set forward in time (one numpy
operation per step over all samples), and the waits are pushed as early as possible when
the profile is read back (departure delays rather than stops on the floor).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from epso.coordination.trajectory import Trajectory, along

NEVER = np.iinfo(np.int64).max


@dataclass(frozen=True)
class Blocked:
    """Why a robot could not be timed: the robots (indices into ``others``) in its way,
    where along its path it got stuck, and one line saying so."""

    robots: tuple[int, ...]
    where: tuple[float, float]
    reason: str


@dataclass(frozen=True, eq=False)
class _Forbidden:
    """Forbidden (step, sample) cells, the step from which each sample is blocked for good,
    and which robot comes near each sample at all (for naming conflicts)."""

    cells: np.ndarray  # (T, K) bool
    parked_from: np.ndarray  # (K,) int step, NEVER when no robot parks near it
    touch: np.ndarray  # (J, K) bool


def _forbidden(pts: np.ndarray, others: Sequence[Trajectory], dt: float, sep: float, steps: int) -> _Forbidden:
    """Every cell within ``sep`` (plus one sample of sweep) of a robot planned before."""
    K = len(pts)
    ds = float(np.linalg.norm(pts[1] - pts[0])) if K > 1 else 0.0
    from scipy.spatial import cKDTree  # local: keeps scipy.spatial out of a fresh trial's start-up

    tree = cKDTree(pts)
    cells = np.zeros((steps, K), bool)
    parked_from = np.full(K, NEVER, dtype=np.int64)
    touch = np.zeros((len(others), K), bool)
    for j, tr in enumerate(others):
        n_end = min(int(np.ceil(tr.arrival / dt)) + 1, steps)
        pos = tr.at(np.arange(n_end) * dt)
        pairs = tree.sparse_distance_matrix(cKDTree(pos), sep + ds, output_type="ndarray")
        if len(pairs):
            cells[pairs["j"], pairs["i"]] = True
            touch[j, pairs["i"]] = True
        park = np.asarray(tree.query_ball_point(tr.points[-1], sep + ds), dtype=np.int64)
        if len(park):
            parked_from[park] = np.minimum(parked_from[park], n_end - 1)
            touch[j, park] = True
    return _Forbidden(cells, parked_from, touch)


def time_along_path(
    path: np.ndarray, others: Sequence[Trajectory], *, speed: float, dt: float, separation: float,
) -> Trajectory | Blocked:
    """The robot's trajectory along ``path`` keeping ``separation`` from every trajectory in
    ``others`` at every step, arriving as early as it can; or why it cannot."""
    pts = along(path, speed * dt)
    K = len(pts)
    last = max((tr.arrival for tr in others), default=0.0)
    steps = int(np.ceil(last / dt)) + K + 2
    fb = _forbidden(pts, others, dt, separation, steps)
    goal_busy = np.flatnonzero(fb.cells[:, K - 1])
    if fb.parked_from[K - 1] != NEVER:
        return _blocked(fb, pts, K - 1, "another robot parks at its goal")
    n_goal = int(goal_busy[-1]) + 1 if len(goal_busy) else 0
    reach = np.zeros((steps, K), bool)
    reach[0, 0] = not fb.cells[0, 0] and fb.parked_from[0] > 0
    if not reach[0, 0]:
        return _blocked(fb, pts, 0, "its start is taken at time 0")
    free = ~fb.cells
    parked = fb.parked_from
    first_parked = int(parked.min())
    count = np.count_nonzero
    for n in range(1, steps):
        prev, cur = reach[n - 1], reach[n]
        np.logical_or(prev[1:], prev[:-1], out=cur[1:])
        cur[0] = prev[0]
        cur &= free[n]
        if n >= first_parked:
            cur &= parked > n
        if cur[K - 1] and n >= n_goal:
            return _read_back(reach, n, pts, dt)
        if not count(cur):
            return _blocked(fb, pts, _frontier(reach[:n]), "it is caught where it cannot wait")
    return _blocked(fb, pts, _frontier(reach), "no wait lets it pass")


def _frontier(reach: np.ndarray) -> int:
    """The furthest sample the robot could reach at any step."""
    hit = np.flatnonzero(reach.any(axis=0))
    return int(hit[-1]) if len(hit) else 0


def _read_back(reach: np.ndarray, n_end: int, pts: np.ndarray, dt: float) -> Trajectory:
    """The profile ending at (n_end, last sample): walk back, advancing whenever the cell
    behind was reachable (so waits come as early as possible); waits keep only their ends."""
    k = len(pts) - 1
    ks = np.empty(n_end + 1, dtype=np.int64)
    ks[n_end] = k
    for n in range(n_end, 0, -1):
        if k > 0 and reach[n - 1, k - 1]:
            k -= 1
        ks[n - 1] = k
    keep = np.ones(n_end + 1, bool)
    same = ks[1:] == ks[:-1]
    keep[1:-1] = ~(same[:-1] & same[1:])  # inside a wait: only its first and last step
    n = np.flatnonzero(keep)
    return Trajectory(pts[ks[n]], n * dt)


def _blocked(fb: _Forbidden, pts: np.ndarray, k: int, why: str) -> Blocked:
    """The robots that come near the samples just beyond ``k`` (or at it), named as the conflict."""
    ahead = slice(k, min(k + 25, len(pts)))
    robots = tuple(int(j) for j in np.flatnonzero(fb.touch[:, ahead].any(axis=1)))
    if not robots:
        robots = tuple(int(j) for j in np.flatnonzero(fb.touch.any(axis=1)))
    x, y = pts[k]
    return Blocked(robots, (float(x), float(y)), why)
