"""Cooperative A* in space-time: a new route for one robot on the occupancy raster, against the
timed trajectories of the robots planned before it, where waiting on its own path cannot help
(a swap in a corridor with a passing place: step into the bay, let the other pass).

States are (free cell, clock step); each step of ``dt = resolution / speed`` the robot moves
to one of its 8 neighbours or waits. A state is allowed when every earlier robot is at least
the separation away at that step (and halfway through it). The heuristic is the static
distance to the goal, admissible (so the first arrival found is the earliest); once every
earlier robot has parked, states no longer depend on time and are merged.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence

import numpy as np

from epso.coordination.profile import Blocked
from epso.coordination.trajectory import Trajectory
from epso.maps.geodesic import CENTRE_WEIGHT, FreeSpaceGraph, geodesic_field

MOVES = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))
"""(drow, dcol): wait first, then the 4 straight and 4 diagonal moves."""
MOVE_COST = 0.02
"""Extra cost per cell moved, in steps: of two routes arriving at the same time the one that
waits instead of wandering wins (time alone does not tell them apart)."""


def search(
    space: FreeSpaceGraph, start: np.ndarray, goal: np.ndarray, others: Sequence[Trajectory], *,
    speed: float, separation: float, max_expansions: int = 200_000, exact: bool = False, compiled: bool = True,
) -> Trajectory | Blocked:
    """Earliest-arrival route from start to goal (staying there for good) avoiding ``others``.
    ``exact``: guide the search by the raster's breadth-first step count (far fewer expansions on open
    floors) instead of the geodesic bound; see _heuristic for why it is not the default. ``compiled``:
    the numba loop (spacetime_kernel.astar), else the plain loop it is held to (_astar_plain); same result."""
    res = space.resolution
    dt = res / speed
    ny, nx = space.shape
    # start and goal snap to their nearest free cell (a start may sit closer to a shelf than the raster's clearance)
    s_cell, g_cell = (int(space.nearest_free[space.cell_of(p)[0]]) for p in (start, goal))
    if not space.free.flat[s_cell] or not space.free.flat[g_cell]:
        return Blocked((), (float(start[0]), float(start[1])), "the floor has no free cell for it")
    h = _heuristic(space, g_cell, goal, exact)
    last = max((tr.arrival for tr in others), default=0.0)
    n_static = int(np.ceil(last / dt)) + 1
    occ = _positions(others, dt, n_static + 1)  # (n_static + 1, J, 2); the last row: all parked
    sep2 = separation * separation
    centres = space.center_of(np.arange(ny * nx))
    goal_free_from = _goal_free_from(occ, centres[g_cell], sep2)
    if goal_free_from is None:
        return Blocked(_near(occ, centres[g_cell], sep2), tuple(map(float, goal)), "another robot parks at its goal")
    if not _free(occ, centres[[s_cell]], 0, n_static, sep2)[0]:
        return Blocked(_near(occ, centres[s_cell], sep2), tuple(map(float, start)), "its start is taken at time 0")
    args = (space.free, h, occ, centres, s_cell, g_cell, goal_free_from, n_static, sep2, max_expansions)
    cells, n, best = _astar_compiled(*args) if compiled else _astar_plain(*args)
    if cells is not None:
        return _trajectory(cells, n, centres, start, goal, dt)
    stuck_at = centres[best]
    return Blocked(_near(occ, stuck_at, (separation + 2.0) ** 2), (float(stuck_at[0]), float(stuck_at[1])),
                   "no route in space-time gets it past")


def _astar_plain(
    free: np.ndarray, h: np.ndarray, occ: np.ndarray, centres: np.ndarray, s_cell: int, g_cell: int,
    goal_free_from: int, n_static: int, sep2: float, max_expansions: int,
) -> tuple[list[int] | None, int, int]:
    """The A* loop in plain Python, the specification of spacetime_kernel.astar: (route cells from the
    start, arrival step, -1) when it arrives, else (None, -1, the expanded cell of least (h, cell))."""
    nx = free.shape[1]
    came: dict[tuple[int, int], tuple[int, int] | None] = {(s_cell, 0): None}
    heap = [(float(h[s_cell]), 0.0, 0, s_cell)]
    expansions, best = 0, (float(h[s_cell]), s_cell)
    while heap and expansions < max_expansions:
        _, g, n, cell = heapq.heappop(heap)
        expansions += 1
        if cell == g_cell and n >= goal_free_from:
            return _route(came, (cell, min(n, n_static))), n, -1
        best = min(best, (float(h[cell]), cell))
        nbrs = _neighbours(free, cell)
        m = n + 1
        keys = [(c, min(m, n_static)) for c in nbrs]
        fresh = [i for i, k in enumerate(keys) if k not in came]
        if not fresh:
            continue
        cand = np.array([nbrs[i] for i in fresh])
        ok = _free(occ, centres[cand], m, n_static, sep2)
        for i, c, good in zip(fresh, cand, ok, strict=True):
            if good:
                came[keys[i]] = (cell, min(n, n_static))
                cost = g + 1.0 + MOVE_COST * _step_length(cell, int(c), nx)
                heapq.heappush(heap, (cost + float(h[c]), cost, m, int(c)))
    return None, -1, best[1]


def _astar_compiled(
    free: np.ndarray, h: np.ndarray, occ: np.ndarray, centres: np.ndarray, s_cell: int, g_cell: int,
    goal_free_from: int, n_static: int, sep2: float, max_expansions: int,
) -> tuple[list[int] | None, int, int]:
    """_astar_plain's result by the numba loop (imported here, so numba compiles it after sim.jit.cache
    has chosen the cache directory, and epso alone never loads numba unless it searches)."""
    from epso.coordination.spacetime_kernel import astar

    moves = np.array(MOVES, dtype=np.int64)
    nx = free.shape[1]
    lengths = np.array([_step_length(nx + 1, (1 + dr) * nx + 1 + dc, nx) for dr, dc in MOVES])
    cells, n, best = astar(np.ascontiguousarray(free), np.ascontiguousarray(h, dtype=float),
                           np.ascontiguousarray(occ, dtype=float), np.ascontiguousarray(centres, dtype=float),
                           moves, lengths, s_cell, g_cell, goal_free_from, n_static, float(sep2),
                           max_expansions, MOVE_COST)
    return ([int(c) for c in cells], int(n), -1) if len(cells) else (None, -1, int(best))


def _heuristic(space: FreeSpaceGraph, g_cell: int, goal: np.ndarray, exact: bool = False) -> np.ndarray:
    """Steps to the goal, never more than the true number (so the first arrival found is the
    earliest): the larger of the Chebyshev distance (8-connected, one step per move) and the
    geodesic metres divided by the most a metre can cost there and by the diagonal step; with
    ``exact`` also the raster's own breadth-first step count (the corner rule of _neighbours), exact
    without the other robots. The geodesic bound is ~2.5x low on open floors, so the search can spend
    its budget on states that cannot arrive earlier (warehouse floors 0-2 with 8 robots, issue 25);
    the exact count finds as early an arrival, but among equal arrivals it prefers to drive on and
    back off late (corridor-bay: robot-a drove towards robot-b and reversed 1.2 m ahead of it, which a
    differential drive cannot do in time), so it is the fallback (epso.coordination.priority)."""
    ny, nx = space.shape
    rows, cols = np.divmod(np.arange(ny * nx), nx)
    gr, gc = divmod(g_cell, nx)
    cheb = np.maximum(np.abs(rows - gr), np.abs(cols - gc)).astype(float)
    geo = geodesic_field(space, (float(goal[0]), float(goal[1]))).distance
    bound = np.maximum(cheb, geo / ((1.0 + CENTRE_WEIGHT) * np.sqrt(2.0) * space.resolution))
    return np.maximum(bound, step_field(space.free, g_cell).ravel()) if exact else bound


def step_field(free: np.ndarray, cell: int) -> np.ndarray:
    """(ny, nx) clock steps from ``cell`` to every free cell by _neighbours' moves (inf where unreachable):
    a breadth-first wave, one array shift per move direction and step."""
    ny, nx = free.shape
    out = np.full((ny, nx), np.inf)
    r0, c0 = divmod(cell, nx)
    if not free[r0, c0]:
        return out
    front = np.zeros((ny, nx), bool)
    front[r0, c0] = True
    out[r0, c0] = 0.0
    k = 0
    while front.any():
        k += 1
        nxt = np.zeros_like(front)
        for dr, dc in MOVES[1:]:
            src = front
            if dr and dc:  # no diagonal squeeze past a blocked corner
                src = src & _shift(free, 0, dc) & _shift(free, dr, 0)
            nxt |= _shift(src, -dr, -dc)
        front = nxt & free & np.isinf(out)
        out[front] = k
    return out


def _shift(a: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """b[r, c] = a[r + dr, c + dc] (False off the array)."""
    b = np.zeros_like(a)
    ny, nx = a.shape
    b[max(-dr, 0):ny - max(dr, 0), max(-dc, 0):nx - max(dc, 0)] = a[max(dr, 0):ny + min(dr, 0),
                                                                    max(dc, 0):nx + min(dc, 0)]
    return b


def _step_length(a: int, b: int, nx: int) -> float:
    """Cells moved between two neighbouring cells: 0 (wait), 1 or sqrt(2)."""
    dr, dc = abs(a // nx - b // nx), abs(a % nx - b % nx)
    return float(np.hypot(dr, dc))


def _neighbours(free: np.ndarray, cell: int) -> list[int]:
    """The cell itself (wait) and its free 8-neighbours, no diagonal squeeze past a blocked corner."""
    ny, nx = free.shape
    row, col = divmod(cell, nx)
    out = []
    for dr, dc in MOVES:
        r, c = row + dr, col + dc
        if not (0 <= r < ny and 0 <= c < nx) or not free[r, c]:
            continue
        if dr and dc and not (free[row, c] and free[r, col]):
            continue
        out.append(r * nx + c)
    return out


def _free(occ: np.ndarray, pts: np.ndarray, m: int, n_static: int, sep2: float) -> np.ndarray:
    """(P,) bool: each point is at least the separation from every earlier robot at steps m-1 and m."""
    a = occ[min(max(m - 1, 0), n_static)]
    b = occ[min(m, n_static)]
    both = np.concatenate([a, b])
    d2 = ((pts[:, None, :] - both[None]) ** 2).sum(axis=2)
    return d2.min(axis=1) >= sep2


def _positions(others: Sequence[Trajectory], dt: float, steps: int) -> np.ndarray:
    """Positions (steps, J, 2) of the earlier robots at each clock step (J = 0: shape (steps, 1, 2) far away)."""
    if not others:
        return np.full((steps, 1, 2), 1e9)
    t = np.arange(steps) * dt
    return np.stack([tr.at(t) for tr in others], axis=1)


def _goal_free_from(occ: np.ndarray, g: np.ndarray, sep2: float) -> int | None:
    """First step from which no earlier robot comes near the goal again; None if one parks there."""
    busy = (((occ - g) ** 2).sum(axis=2) < sep2).any(axis=1)
    if busy[-1]:
        return None
    idx = np.flatnonzero(busy)
    return int(idx[-1]) + 1 if len(idx) else 0


def _near(occ: np.ndarray, p: np.ndarray, r2: float) -> tuple[int, ...]:
    """Earlier robots that come within sqrt(r2) of p at some step."""
    close = (((occ - p) ** 2).sum(axis=2) < r2).any(axis=0)
    return tuple(int(j) for j in np.flatnonzero(close)) if occ[0, 0, 0] < 1e8 else ()


def _route(came: dict, end: tuple[int, int]) -> list[int]:
    """The cells from the start to state ``end`` by ``came``'s parents."""
    cells = []
    key: tuple[int, int] | None = end
    while key is not None:
        cells.append(key[0])
        key = came[key]
    return cells[::-1]


def _trajectory(
    cells: list[int], n: int, centres: np.ndarray, start: np.ndarray, goal: np.ndarray, dt: float,
) -> Trajectory:
    """The route of ``cells`` (one a step, the last at step ``n``): cell centres at their steps, the
    exact start and goal at its ends."""
    times = (np.arange(len(cells)) + (n - len(cells) + 1)).astype(float) * dt
    pts = centres[np.array(cells)].copy()
    pts[0] = start
    pts = np.vstack([pts, goal])
    times = np.append(times, times[-1] + dt)
    keep = np.ones(len(pts), bool)
    same = np.all(pts[1:] == pts[:-1], axis=1)
    keep[1:-1] = ~(same[:-1] & same[1:])
    return Trajectory(pts[keep], times[keep])
