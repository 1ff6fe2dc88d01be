"""The compiled A* loop of epso.coordination.spacetime.search: the same states, moves, heap order and
``came`` parents as the plain loop there (``spacetime._astar_plain``), which is its specification and the
reference it is tested against (tests/epso/test_spacetime_kernel.py: byte-equal routes on recorded cases).

A state (cell, step) is the key ``cell * (n_static + 1) + step``; ``came`` maps a key to its parent's key
(-1 for the start). The heap holds (f, g, n, cell) rows as float64 (n and cell are exact in a double), so
it pops the very entries heapq pops from the plain loop's tuples: both are min-heaps of one lexicographic
order, and entries equal in all four fields are the same entry.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import types


@numba.njit(cache=True)
def _before(a: np.ndarray, b: np.ndarray) -> bool:
    """Row a sorts before row b: the lexicographic order of the plain loop's (f, g, n, cell) tuples."""
    for k in range(4):
        if a[k] != b[k]:
            return a[k] < b[k]
    return False


@numba.njit(cache=True)
def _push(heap: np.ndarray, size: int, f: float, g: float, n: int, cell: int) -> np.ndarray:
    """Add (f, g, n, cell) at index ``size`` and sift it up; returns the heap (grown when full)."""
    if size == heap.shape[0]:
        grown = np.empty((2 * size, 4))
        grown[:size] = heap
        heap = grown
    heap[size, 0], heap[size, 1], heap[size, 2], heap[size, 3] = f, g, float(n), float(cell)
    i = size
    while i > 0:
        up = (i - 1) // 2
        if not _before(heap[i], heap[up]):
            break
        for k in range(4):
            heap[i, k], heap[up, k] = heap[up, k], heap[i, k]
        i = up
    return heap


@numba.njit(cache=True)
def _pop(heap: np.ndarray, size: int) -> tuple[float, float, int, int]:
    """Remove the least row of ``heap[:size]`` (the caller shrinks size by one) and return it."""
    f, g, n, cell = heap[0, 0], heap[0, 1], int(heap[0, 2]), int(heap[0, 3])
    last = size - 1
    heap[0] = heap[last]
    i = 0
    while True:
        lo, left, right = i, 2 * i + 1, 2 * i + 2
        if left < last and _before(heap[left], heap[lo]):
            lo = left
        if right < last and _before(heap[right], heap[lo]):
            lo = right
        if lo == i:
            break
        for k in range(4):
            heap[i, k], heap[lo, k] = heap[lo, k], heap[i, k]
        i = lo
    return f, g, n, cell


@numba.njit(cache=True)
def _clear(occ: np.ndarray, ia: int, ib: int, x: float, y: float, sep2: float) -> bool:
    """(x, y) is at least the separation from every earlier robot at rows ia and ib (spacetime._free)."""
    for row in (ia, ib):
        for j in range(occ.shape[1]):
            dx, dy = x - occ[row, j, 0], y - occ[row, j, 1]
            if dx * dx + dy * dy < sep2:
                return False
    return True


@numba.njit(cache=True)
def astar(
    free: np.ndarray, h: np.ndarray, occ: np.ndarray, centres: np.ndarray, moves: np.ndarray, lengths: np.ndarray,
    s_cell: int, g_cell: int, goal_free_from: int, n_static: int, sep2: float, max_expansions: int, move_cost: float,
) -> tuple[np.ndarray, int, int]:
    """(route cells from the start, arrival step, best cell): the plain loop's search; an empty route if
    the budget or the states ran out (then best is the cell nearest the goal by h, lowest index on ties)."""
    ny, nx = free.shape
    width = n_static + 1
    came = numba.typed.Dict.empty(key_type=types.int64, value_type=types.int64)
    came[s_cell * width] = -1
    heap = _push(np.empty((1024, 4)), 0, h[s_cell], 0.0, 0, s_cell)
    size, expansions, best = 1, 0, s_cell
    while size > 0 and expansions < max_expansions:
        _, g, n, cell = _pop(heap, size)
        size -= 1
        expansions += 1
        if cell == g_cell and n >= goal_free_from:
            return _route(came, cell * width + min(n, n_static), width), n, best
        if h[cell] < h[best] or (h[cell] == h[best] and cell < best):
            best = cell
        m = n + 1
        ia, ib, parent = min(max(m - 1, 0), n_static), min(m, n_static), cell * width + min(n, n_static)
        row, col = cell // nx, cell % nx
        for k in range(moves.shape[0]):
            dr, dc = moves[k, 0], moves[k, 1]
            r, c = row + dr, col + dc
            if not (0 <= r < ny and 0 <= c < nx) or not free[r, c]:
                continue
            if dr != 0 and dc != 0 and not (free[row, c] and free[r, col]):
                continue  # spacetime._neighbours' corner rule
            nb = r * nx + c
            key = nb * width + ib
            if key in came or not _clear(occ, ia, ib, centres[nb, 0], centres[nb, 1], sep2):
                continue
            came[key] = parent
            cost = g + 1.0 + move_cost * lengths[k]
            heap = _push(heap, size, cost + h[nb], cost, m, nb)
            size += 1
    return np.empty(0, np.int64), -1, best


@numba.njit(cache=True)
def _route(came: dict, end: int, width: int) -> np.ndarray:
    """The cells from the start to state ``end`` by ``came``'s parents."""
    back = []
    key = end
    while key != -1:
        back.append(key // width)
        key = came[key]
    out = np.empty(len(back), np.int64)
    for i in range(len(back)):
        out[i] = back[len(back) - 1 - i]
    return out
