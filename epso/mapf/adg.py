"""The action dependency graph (ADG) of Hönig et al. (2019), "Persistent and robust execution of MAPF
schedules in warehouses" (IEEE RA-L 4(2)): a timed plan made executable without a clock.

Each robot's plan becomes its sequence of distinct points (waits dropped); moving from point k-1 to
k is its action k. Type-1 edges keep each robot's actions in order. Type-2 edges: wherever robot i
is at a location before robot j is there (same cell, or on a continuous plan within ``radius``),
j's action into it may start only after i's action out of it is done (i has reached its next
point). Executed so, two robots never hold one location at once whatever the delays, as long as
the plan's order is kept. Per robot and point the graph keeps, for every other robot, only its
latest such precedence (earlier ones follow along i's own chain). A cycle means the plan's order
cannot be kept: ``check_acyclic`` names the agents. Pure numpy and scipy; no MuJoCo.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from epso.errors import InputError


@dataclass(frozen=True, eq=False)
class ADG:
    """Per robot its distinct points (N_i, 2) with first-arrival and departure times; for robot i's
    action into point l, the precedences ``deps[i][l]``: pairs (robot j, point k) that j must have reached."""

    points: tuple[np.ndarray, ...]
    arrive: tuple[np.ndarray, ...]
    depart: tuple[np.ndarray, ...]
    deps: tuple[tuple[tuple[tuple[int, int], ...], ...], ...]

    @property
    def n_edges(self) -> int:
        """Type-2 edges (precedences between robots)."""
        return sum(len(d) for robot in self.deps for d in robot)

    def csr(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Flat arrays for compiled code: node offset per robot (R+1,), dep pointer per node (N+1,),
        dep robot (E,), dep point (E,); node of (i, l) = offset[i] + l."""
        offset = np.concatenate([[0], np.cumsum([len(p) for p in self.points])]).astype(np.int64)
        counts = [len(d) for robot in self.deps for d in robot]
        ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        flat = [e for robot in self.deps for d in robot for e in d]
        arr = np.array(flat, dtype=np.int64).reshape(-1, 2)
        return offset, ptr, arr[:, 0].copy(), arr[:, 1].copy()


def compress(points: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct consecutive points of a timed path, each with its first arrival and last departure time
    (the final point departs at +inf: the robot stays at its goal)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    t = np.asarray(times, dtype=float)
    keep = np.concatenate([[True], np.any(np.abs(np.diff(p, axis=0)) > 1e-9, axis=1)])
    idx = np.flatnonzero(keep)
    depart = np.append(t[idx[1:] - 1], np.inf)
    return p[idx], t[idx], depart


def build_adg(paths: Sequence[np.ndarray], timings: Sequence[Sequence[float]], radius: float,
              names: Sequence[str] | None = None) -> ADG:
    """The ADG of timed paths: locations closer than ``radius`` count as one (grid plans: half a cell).
    InputError when a robot is to pass a location another has stopped at for good."""
    R = len(paths)
    names = list(names) if names is not None else [str(i) for i in range(R)]
    comp = [compress(p, t) for p, t in zip(paths, timings, strict=True)]
    owner = np.concatenate([np.full(len(c[0]), i) for i, c in enumerate(comp)]).astype(np.int64)
    index = np.concatenate([np.arange(len(c[0])) for c in comp]).astype(np.int64)
    pts = np.concatenate([c[0] for c in comp])
    arr = np.concatenate([c[1] for c in comp])
    dep = np.concatenate([c[2] for c in comp])
    from scipy.spatial import cKDTree  # local: scipy.spatial costs a fresh trial 0.2-0.4 s it rarely needs

    pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray") if len(pts) > 1 else np.zeros((0, 2), int)
    pairs = pairs[owner[pairs[:, 0]] != owner[pairs[:, 1]]]
    a, b = pairs[:, 0], pairs[:, 1]
    first = (arr[a] < arr[b]) | ((arr[a] == arr[b]) & (owner[a] < owner[b]))
    early, late = np.where(first, a, b), np.where(first, b, a)
    latest: dict[tuple[int, int], dict[int, int]] = {}
    for e, l in zip(early.tolist(), late.tolist(), strict=True):
        i, k, j, m = int(owner[e]), int(index[e]), int(owner[l]), int(index[l])
        if not np.isfinite(dep[e]):
            raise InputError(f"plan: agent {names[j]} reaches {tuple(np.round(pts[l], 3))} at t={arr[l]:g} after "
                             f"agent {names[i]} stopped there for good (t={arr[e]:g})")
        if m == 0:
            raise InputError(f"plan: agent {names[j]} starts at {tuple(np.round(pts[l], 3))}, where agent {names[i]} "
                             f"was before (t={arr[e]:g}): conflict at the start")
        per = latest.setdefault((j, m), {})
        per[i] = max(per.get(i, -1), k + 1)
    deps = tuple(tuple(tuple(sorted(latest.get((j, m), {}).items())) for m in range(len(comp[j][0])))
                 for j in range(R))
    adg = ADG(tuple(c[0] for c in comp), tuple(c[1] for c in comp), tuple(c[2] for c in comp), deps)
    check_acyclic(adg, names)
    return adg


def check_acyclic(adg: ADG, names: Sequence[str]) -> None:
    """InputError naming the agents of a dependency cycle (the plan's order cannot be kept)."""
    offset, ptr, dep_robot, dep_point = adg.csr()
    N = int(offset[-1])
    node_robot = np.repeat(np.arange(len(adg.points)), np.diff(offset))
    succ: list[list[int]] = [[] for _ in range(N)]
    indeg = np.zeros(N, dtype=np.int64)
    for n in range(N):
        if n + 1 < N and node_robot[n + 1] == node_robot[n]:
            succ[n].append(n + 1)
            indeg[n + 1] += 1
        for e in range(ptr[n], ptr[n + 1]):
            src = int(offset[dep_robot[e]] + dep_point[e])
            succ[src].append(n)
            indeg[n] += 1
    stack = [n for n in range(N) if indeg[n] == 0]
    done = 0
    while stack:
        n = stack.pop()
        done += 1
        for s in succ[n]:
            indeg[s] -= 1
            if indeg[s] == 0:
                stack.append(s)
    if done < N:
        cycle = _one_cycle(succ, indeg > 0)
        agents = list(dict.fromkeys(names[int(node_robot[n])] for n in cycle))
        raise InputError(f"plan: the action dependency graph has a cycle: agents {' -> '.join(agents[:12])}"
                         + (f" and {len(agents) - 12} more" if len(agents) > 12 else "")
                         + " wait for each other (the plan's order of visits cannot be kept)")


def _one_cycle(succ: list[list[int]], left: np.ndarray) -> list[int]:
    """Nodes of one cycle among the ``left`` nodes (each has a predecessor that is left too)."""
    pred: dict[int, int] = {}
    for n in np.flatnonzero(left).tolist():
        for s in succ[n]:
            if left[s]:
                pred.setdefault(s, n)
    n, seen = int(np.flatnonzero(left)[0]), {}
    while n not in seen:
        seen[n] = len(seen)
        n = pred[n]
    order = list(seen)
    return order[seen[n]:][::-1]

__all__ = ["ADG", "build_adg", "check_acyclic", "compress"]
