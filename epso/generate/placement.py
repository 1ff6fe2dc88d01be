"""Shared placement helpers for families: draft floors, free-space candidates, start/goal pairs.

Candidates are occupancy-grid cell centres in the largest connected free region for the
inflated robot, re-checked against the exact geometry, so pairs drawn from them are
clear and mutually reachable by construction (the guarantees are still checked after).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from epso.errors import GenerationError
from epso.maps.reachability import free_regions
from epso.scenario.model import Obstacle, Scenario, World

GRID_M = 0.1
"""Raster used to find free space (the reachability check's resolution on floors up to 200 m)."""
CANDIDATE_STRIDE = 4
"""Every 4th cell in x and y is a candidate point (0.4 m lattice): fewer, tidier coordinates."""
TRIES_PER_ROBOT = 200


def mm(x: float) -> float:
    """A coordinate rounded to the millimetre, so saved YAML stays short and exact."""
    return round(float(x), 3)


def draft_scenario(world: World, obstacles: Iterable[Obstacle]) -> Scenario:
    """A robot-less Scenario of the floor so far (for rasters and exact clearance; not validated)."""
    return Scenario(name="draft", world=world, obstacles=tuple(obstacles), robots=())


def free_candidates(draft: Scenario, clearance: float) -> np.ndarray:
    """Cell centres (N, 2) on a 0.4 m lattice in the largest region free for a disc of ``clearance``.

    The raster is exact at cell centres, so every candidate clears the obstacles by more than
    ``clearance`` and any two candidates are joined by free cells.
    """
    labels = free_regions(draft.world, draft.obstacles, GRID_M, clearance)
    if labels.max() == 0:
        return np.empty((0, 2))
    biggest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    keep = labels == biggest
    keep[:, np.arange(keep.shape[1]) % CANDIDATE_STRIDE != 2] = False
    keep[np.arange(keep.shape[0]) % CANDIDATE_STRIDE != 2, :] = False
    rows, cols = np.nonzero(keep)
    return np.round(np.column_stack([(cols + 0.5) * GRID_M, (rows + 0.5) * GRID_M]), 3)


def place_pairs(
    rng: np.random.Generator, candidates: np.ndarray, n: int, separation: float, min_distance: float, what: str
) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """``n`` (start, goal) pairs from ``candidates``: starts (and goals) ``separation`` apart, each
    goal at least ``min_distance`` in a straight line from its start. GenerationError when it cannot."""
    start_ok = np.ones(len(candidates), dtype=bool)
    goal_ok = np.ones(len(candidates), dtype=bool)
    pairs = []
    for i in range(n):
        for _ in range(TRIES_PER_ROBOT):
            if not start_ok.any():
                raise GenerationError(f"{what}: no free room left for robot {i + 1} of {n}")
            start = candidates[rng.choice(np.flatnonzero(start_ok))]
            ok = goal_ok & (np.linalg.norm(candidates - start, axis=1) >= min_distance)
            if ok.any():
                goal = candidates[rng.choice(np.flatnonzero(ok))]
                break
        else:
            raise GenerationError(f"{what}: cannot place robot {i + 1} of {n} ({TRIES_PER_ROBOT} tries)")
        start_ok &= np.linalg.norm(candidates - start, axis=1) >= separation
        goal_ok &= np.linalg.norm(candidates - goal, axis=1) >= separation
        pairs.append(((mm(start[0]), mm(start[1])), (mm(goal[0]), mm(goal[1]))))
    return pairs


def robot_entries(pairs: list[tuple[tuple[float, float], tuple[float, float]]],
                  headings: list[float | None] | None = None) -> list[dict]:
    """Scenario ``robots`` entries robot1..robotN (heading_deg only when given)."""
    out = []
    for i, (start, goal) in enumerate(pairs):
        entry = {"name": f"robot{i + 1}", "start": list(start), "goal": list(goal)}
        if headings is not None and headings[i] is not None:
            entry["heading_deg"] = headings[i]
        out.append(entry)
    return out
