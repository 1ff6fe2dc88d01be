"""Navigation-quality metrics of a driven trial, from per-tick arrays: pure numpy (and epso's geodesic map).

Minimum time-to-collision under constant velocity against other robots and against actors,
time within PERSON_NEAR_M of a person, integrated linear and angular jerk, SPL (success weighted
by the geodesic optimum over the driven length, Anderson et al. 2018), and localisation error.
Shared by the realism trials (sim.realism) and the energy study (issue 26): one home for each.
"""

from __future__ import annotations

from typing import Any

import numpy as np

PERSON_NEAR_M = 0.5
"""Surface gap under which a robot counts as close to a person."""
TAUT_POINTS = 150
"""Cells of the optimal path kept for pulling it taut (the line-of-sight checks grow with their square)."""
TTC_HORIZON_S = 30.0
"""Times to collision beyond this are reported as the horizon (nothing on course)."""


def disc_ttc(rel_pos: np.ndarray, rel_vel: np.ndarray, radius_sum: np.ndarray | float) -> np.ndarray:
    """Time (s) until two discs at relative position/velocity (..., 2) touch at constant velocity:
    0 when they overlap now, TTC_HORIZON_S when they never do (or later than that)."""
    a = (rel_vel * rel_vel).sum(-1)
    b = 2.0 * (rel_pos * rel_vel).sum(-1)
    c = (rel_pos * rel_pos).sum(-1) - np.asarray(radius_sum) ** 2
    disc = b * b - 4 * a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2 * a)
    t = np.where((disc < 0) | (a < 1e-12) | (t < 0), TTC_HORIZON_S, t)
    return np.where(c <= 0, 0.0, np.minimum(t, TTC_HORIZON_S))


def velocities(pos: np.ndarray, dt: float) -> np.ndarray:
    """(T, N, 2) velocities by backward differences of positions (T, N, 2) (the first row repeats)."""
    v = np.diff(pos, axis=0, prepend=pos[:1]) / dt
    if len(v) > 1:
        v[0] = v[1]
    return v


def min_ttc(pos: np.ndarray, vel: np.ndarray, other_pos: np.ndarray, other_vel: np.ndarray,
            radius_sum: np.ndarray, same: bool) -> np.ndarray:
    """(R,) least time-to-collision over the trial of each robot (T, R, 2) against others (T, M, 2)."""
    R = pos.shape[1]
    if other_pos.shape[1] == 0 or len(pos) == 0:
        return np.full(R, TTC_HORIZON_S)
    rel_p = other_pos[:, None, :, :] - pos[:, :, None, :]
    rel_v = other_vel[:, None, :, :] - vel[:, :, None, :]
    ttc = disc_ttc(rel_p, rel_v, np.asarray(radius_sum)[None, None, :])
    if same:
        ttc[:, np.arange(R), np.arange(R)] = TTC_HORIZON_S
    return ttc.min(axis=(0, 2))


BLOCK_COLUMNS = 64
"""Robots per block of the per-tick metrics' (T, R) temporaries (integrated jerk's were +0.78 GB at 500 robots
x 40 k ticks; the executed lengths' +0.7 GB)."""


def column_blocks(n_columns: int) -> list[slice]:
    """Near-equal column blocks of at most BLOCK_COLUMNS, each >= 32 wide beyond one block, so a (T, R) sum
    down the ticks adds each column in the same order as on the whole array: the same floats, small
    temporaries (one block, the whole array, up to 64 robots)."""
    parts = np.array_split(np.arange(n_columns), max(1, -(-n_columns // BLOCK_COLUMNS)))
    return [slice(int(c[0]), int(c[-1]) + 1) for c in parts if len(c)]


def integrated_jerk(speed: np.ndarray, yaw: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(R,) ∫|d²v/dt²| dt (m/s³·s) and ∫|d²ω/dt²| dt (rad/s³·s) from forward speed and yaw (T, R), over
    column_blocks (the same floats as on the whole array, small temporaries)."""
    R = speed.shape[1]
    lin, ang = np.zeros(R), np.zeros(R)
    if len(speed) < 4:
        return lin, ang
    for s in column_blocks(R):
        omega = np.diff(np.unwrap(yaw[:, s], axis=0), axis=0) / dt
        lin[s] = np.abs(np.diff(speed[:, s], n=2, axis=0)).sum(axis=0) / dt
        ang[s] = np.abs(np.diff(omega, n=2, axis=0)).sum(axis=0) / dt
    return lin, ang


def time_near(gaps: np.ndarray, dt: float, limit: float = PERSON_NEAR_M) -> np.ndarray:
    """(R,) seconds each robot spent within ``limit`` of any of the bodies whose gaps are (T, R, M)."""
    if gaps.shape[-1] == 0:
        return np.zeros(gaps.shape[1])
    return (gaps.min(axis=2) < limit).sum(axis=0) * dt


def localisation_error(truth: np.ndarray, estimate: np.ndarray) -> dict[str, np.ndarray]:
    """Position error of the estimate (T, R, ≥2) against the truth: RMS, max and final per robot (m)."""
    e = np.hypot(*(estimate[..., :2] - truth[..., :2]).transpose(2, 0, 1))
    if len(e) == 0:
        z = np.zeros(truth.shape[1])
        return {"rms_m": z, "max_m": z, "final_m": z}
    return {"rms_m": np.sqrt((e * e).mean(axis=0)), "max_m": e.max(axis=0), "final_m": e[-1]}


def optimal_length(scenario: Any, start: tuple[float, float], goal: tuple[float, float], clearance: float,
                   resolution: float = 0.2) -> float:
    """Shortest free length (m) from start to goal for a disc of ``clearance``: Dijkstra over epso's
    8-connected free-space graph with pure edge lengths (epso.maps.geodesic weighs edges near shelves up),
    then the cell path pulled taut (each point joined to the farthest later one in free line of sight
    on epso's distance field), so the 8-connected detour (up to ~8 %) is gone; inf when unreachable."""
    key = (scenario.world, scenario.obstacles, tuple(start), tuple(goal), float(clearance), float(resolution))
    if key not in _OPTIMA:
        if len(_OPTIMA) > 256:
            _OPTIMA.clear()
        _OPTIMA[key] = _optimal_length(scenario, start, goal, clearance, resolution)
    return _OPTIMA[key]


_OPTIMA: dict[tuple, float] = {}
"""Optimal lengths already computed in this process (sweeps repeat the same map and tasks)."""


def _optimal_length(scenario: Any, start: tuple[float, float], goal: tuple[float, float], clearance: float,
                    resolution: float) -> float:
    """The uncached optimal_length: Dijkstra from the goal, the cell path, then pulled taut."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    from epso.planners.mapcache import map_cache

    cache = map_cache(scenario, 0.1)
    space = cache.space(clearance, resolution)
    g = space.graph.tocoo()
    length = np.hypot(*(space.center_of(g.row) - space.center_of(g.col)).T)
    graph = csr_matrix((length, (g.row, g.col)), shape=g.shape)
    a, b = (int(space.nearest_free[space.cell_of(np.asarray(p, dtype=float))[0]]) for p in (start, goal))
    dist, pred = dijkstra(graph, directed=False, indices=b, return_predecessors=True)
    if not np.isfinite(dist[a]):
        return float("inf")
    cells = [a]
    while cells[-1] != b:
        cells.append(int(pred[cells[-1]]))
    cells = cells[:: max(1, len(cells) // TAUT_POINTS)] + [b]
    pts = np.vstack([np.asarray(start, float), space.center_of(np.array(cells)), np.asarray(goal, float)])
    return _taut_length(cache.grid, pts, clearance)


def _taut_length(grid: Any, pts: np.ndarray, clearance: float) -> float:
    """Length of the polyline ``pts`` with every point joined straight to the farthest later point it sees."""
    total, i = 0.0, 0
    while i < len(pts) - 1:
        free = grid.segment_free(np.repeat(pts[i:i + 1], len(pts) - i - 1, axis=0), pts[i + 1:], clearance * 0.95)
        j = i + 1 + (int(np.flatnonzero(free)[-1]) if free.any() else 0)
        total += float(np.hypot(*(pts[j] - pts[i])))
        i = j
    return total


def spl(success: np.ndarray, optimal: np.ndarray, driven: np.ndarray) -> np.ndarray:
    """(R,) success weighted by path length: S · l* / max(l*, l)."""
    return np.where(success, optimal / np.maximum(np.maximum(optimal, driven), 1e-9), 0.0)


__all__ = ["PERSON_NEAR_M", "TTC_HORIZON_S", "disc_ttc", "integrated_jerk", "localisation_error", "min_ttc",
           "optimal_length", "spl", "time_near", "velocities"]
