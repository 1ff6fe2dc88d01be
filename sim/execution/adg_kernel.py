"""The ADG executor's per-tick bookkeeping, compiled (numba, plain loops over robots).

``advance_frontier``: for each robot, the furthest point it may drive to: its next actions whose
precedences (robot j has reached point k) are met and whose injected stall (if any) has run out.
Imports numpy and numba only.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def advance_frontier(offset: np.ndarray, ptr: np.ndarray, dep_robot: np.ndarray, dep_point: np.ndarray,
                     reached: np.ndarray, reached_t: np.ndarray, stall_s: np.ndarray, t: float,
                     frontier: np.ndarray) -> None:
    """Move each robot's ``frontier`` (point index) on while the next action may start (in place).

    Node of robot i's point l is offset[i] + l; its precedences are ptr[node]..ptr[node+1];
    ``stall_s[node]`` > 0 holds the action until that long after the robot reached point l - 1."""
    R = len(frontier)
    for i in range(R):
        n_i = offset[i + 1] - offset[i]
        while frontier[i] + 1 < n_i:
            l = frontier[i] + 1
            node = offset[i] + l
            if stall_s[node] > 0.0 and (reached[i] < l - 1 or t < reached_t[i] + stall_s[node]):
                break
            ok = True
            for e in range(ptr[node], ptr[node + 1]):
                if reached[dep_robot[e]] < dep_point[e]:
                    ok = False
                    break
            if not ok:
                break
            frontier[i] = l


@numba.njit(cache=True)
def update_reached(offset: np.ndarray, arcs: np.ndarray, piece_last: np.ndarray, s: np.ndarray, t: float,
                   reached: np.ndarray, reached_t: np.ndarray) -> None:
    """Robots whose arc length ``s`` along their own path passed further points of their current
    piece (up to its last point ``piece_last``): ``reached`` (point index) and when, in place.
    ``arcs`` holds every robot's points' arc lengths, robot i's from ``offset[i]``."""
    for i in range(len(reached)):
        k = reached[i]
        while k + 1 <= piece_last[i] and arcs[offset[i] + k + 1] <= s[i]:
            k += 1
        if k != reached[i]:
            reached[i] = k
            reached_t[i] = t
